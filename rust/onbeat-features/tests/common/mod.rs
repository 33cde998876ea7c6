//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod steps;

use std::path::Path;

use onbeat_motion::{load, JointPositions, LoadOptions};

/// The CMU clips, beside the repository (never copied into it).
pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cmu");

/// Load a CMU clip at 30 fps and run FK. The 131_* BVHs are CMU 120 fps.
pub fn load_at_30(file: &str) -> JointPositions {
    let mut opts = LoadOptions::default();
    if file.starts_with("131_") {
        opts.input_fps = Some(120.0);
    }
    let path = Path::new(DATA).join(file);
    let motion = load(&path, &opts)
        .and_then(|m| m.resample(30.0))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    motion.positions()
}
