//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod steps;

use onbeat_motion::JointPositions;

/// Load a CMU clip at its true rate with its skeleton (onbeat-testdata's table), resample
/// it to 30 fps and run FK.
pub fn load_at_30(file: &str) -> JointPositions {
    onbeat_testdata::cmu::positions(file, 30.0).unwrap_or_else(|e| panic!("{e}"))
}
