//! Procedural sample motions (from onbeat-samples), so the demo and the tests can make
//! their own inputs.

use onbeat_motion::Motion;
use onbeat_samples::{dancer, walker, DancerParams, ValidWalkerParams, WalkerParams};

use crate::error::{Error, Result};

/// Which sample to make.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// A procedural walker (no rhythm of its own: a target).
    Walker,
    /// A dancer bouncing at `bpm`, slightly drifting (a source).
    Dancer { bpm: f64 },
}

/// Makes the sample; `seconds` and `fps` default to the sample's own defaults, `seed`
/// drives its (small) noise.
pub fn make_sample(
    sample: Sample,
    seconds: Option<f64>,
    fps: Option<f64>,
    seed: u64,
) -> Result<Motion> {
    match sample {
        Sample::Walker => {
            let mut b = WalkerParams::new().seed(seed);
            if let Some(f) = fps {
                b = b.fps(f);
            }
            if let Some(s) = seconds {
                let f = fps.unwrap_or(ValidWalkerParams::default().fps());
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::option("seconds", format!("{s}: must be > 0")));
                }
                b = b.frames((s * f).round() as usize + 1);
            }
            Ok(walker(&b.check()?))
        }
        Sample::Dancer { bpm } => {
            let mut b = DancerParams::new().bpm(bpm).seed(seed);
            if let Some(f) = fps {
                b = b.fps(f);
            }
            if let Some(s) = seconds {
                b = b.seconds(s);
            }
            Ok(dancer(&b.check()?))
        }
    }
}
