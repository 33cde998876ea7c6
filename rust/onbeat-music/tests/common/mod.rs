//! Test music with exactly known beats (synthesized and rendered) and helpers.
#![allow(dead_code)]

pub mod midi;
pub mod renders;
pub mod set;
pub mod synth;
pub mod wav;

use std::path::PathBuf;

/// A fresh scratch directory under the target dir for one test.
pub fn scratch(name: &str) -> PathBuf {
    let base = std::env::var_os("CARGO_TARGET_TMPDIR")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let d = base.join(format!("onbeat-music-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// CPU seconds (user + system) used by this process so far, from /proc/self/stat (Linux;
/// 0 elsewhere). The benches report it beside wall time because the machine is shared:
/// wall time under load says little about the code.
pub fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11).and_then(|v| v.parse().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|v| v.parse().ok()).unwrap_or(0.0);
    ticks / 100.0
}
