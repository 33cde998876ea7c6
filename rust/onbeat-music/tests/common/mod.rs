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
