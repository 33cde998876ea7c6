//! Wall time per pipeline stage, for the report and the benchmarks.

use std::time::Instant;

use serde::ser::{Serialize, SerializeMap, Serializer};

/// Seconds spent per stage, in the order they ran (`load_source`, `rhythm`, ...).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Timings(pub Vec<(String, f64)>);

impl Timings {
    /// Runs `f` and records its wall time under `stage`.
    pub fn time<T>(&mut self, stage: &str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.0
            .push((stage.to_string(), start.elapsed().as_secs_f64()));
        out
    }

    /// Seconds of `stage`, if it ran.
    pub fn get(&self, stage: &str) -> Option<f64> {
        self.0.iter().find(|(s, _)| s == stage).map(|(_, t)| *t)
    }

    /// Sum over every stage.
    pub fn total(&self) -> f64 {
        self.0.iter().map(|(_, t)| t).sum()
    }

    /// These stages, then `later`'s (a caller's loading before the pipeline's stages).
    pub fn then(mut self, later: Timings) -> Timings {
        self.0.extend(later.0);
        self
    }
}

impl Serialize for Timings {
    /// `{stage: seconds, ..., total}`, stages in the order they ran.
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len() + 1))?;
        for (stage, seconds) in &self.0 {
            map.serialize_entry(stage, seconds)?;
        }
        map.serialize_entry("total", &self.total())?;
        map.end()
    }
}
