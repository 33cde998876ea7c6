//! The user's tempo range: one type and one rule for motion (this crate) and music
//! (onbeat-music), so that both accept the same ranges.

use std::fmt;

/// Slowest and fastest tempo a user may ask for, BPM. Wider than any music or dance: a
/// slow waltz is ~90 BPM at the beat level, drum and bass ~175; the limits only stop
/// nonsense (a 1 BPM range would search periods of a minute, 5000 BPM periods shorter
/// than a frame at 30 fps), which is why they are the same for motion and music.
pub const SUPPORTED_BPM: (f64, f64) = (10.0, 1000.0);

/// A tempo range in BPM: the beat period is searched only in it and the tempo prior is
/// centred at its geometric middle. Plain data; [`TempoRange::check`] is the one check,
/// run by the `check` of the parameters that hold it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TempoRange {
    pub min_bpm: f64,
    pub max_bpm: f64,
}

/// Why a tempo range was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TempoRangeError {
    pub range: TempoRange,
    problem: &'static str,
}

impl fmt::Display for TempoRangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let TempoRange { min_bpm, max_bpm } = self.range;
        write!(f, "{min_bpm}-{max_bpm} BPM; {}", self.problem)
    }
}

impl std::error::Error for TempoRangeError {}

impl TempoRange {
    /// `min_bpm..max_bpm`.
    pub fn new(min_bpm: f64, max_bpm: f64) -> Self {
        TempoRange { min_bpm, max_bpm }
    }

    /// Both ends positive and finite, the minimum below the maximum, both within
    /// [`SUPPORTED_BPM`].
    pub fn check(&self) -> Result<(), TempoRangeError> {
        let (lo, hi) = (self.min_bpm, self.max_bpm);
        let problem = if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
            "both ends must be positive and finite"
        } else if lo >= hi {
            "the minimum must be below the maximum"
        } else if lo < SUPPORTED_BPM.0 || hi > SUPPORTED_BPM.1 {
            "supported tempi are 10-1000 BPM"
        } else {
            return Ok(());
        };
        Err(TempoRangeError {
            range: *self,
            problem,
        })
    }

    /// The geometric middle, where a user's range centres the tempo prior.
    pub fn center_bpm(&self) -> f64 {
        (self.min_bpm * self.max_bpm).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_rule_for_every_range() {
        assert!(TempoRange::new(90.0, 150.0).check().is_ok());
        assert!(TempoRange::new(10.0, 1000.0).check().is_ok());
        for (lo, hi, says) in [
            (150.0, 90.0, "below the maximum"),
            (0.0, 90.0, "positive and finite"),
            (f64::NAN, 90.0, "positive and finite"),
            (90.0, f64::INFINITY, "positive and finite"),
            (5.0, 90.0, "10-1000"),
            (90.0, 2000.0, "10-1000"),
        ] {
            let e = TempoRange::new(lo, hi).check().unwrap_err().to_string();
            assert!(e.contains(says), "{lo}-{hi}: {e}");
        }
        assert!((TempoRange::new(60.0, 240.0).center_bpm() - 120.0).abs() < 1e-12);
    }
}
