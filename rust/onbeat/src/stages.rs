//! The analysis stages on in-memory data: rhythm of a source, features of a target, and
//! bringing joint positions to the analysis rate.

use onbeat_features::Features;
use onbeat_motion::{JointPositions, Motion, ValidPositions};
use onbeat_rhythm::Rhythm;

use crate::error::{Error, Result};
use crate::options::TransferOptions;

/// Rates closer than this are the same rate (no resampling).
const SAME_RATE: f64 = 1e-9;

/// The beats of `positions` (checked, any rate; brought to the analysis rate first).
/// `input` names the data in errors (a file name, or "source").
pub fn analyse_rhythm(
    positions: &ValidPositions,
    options: &TransferOptions,
    input: &str,
) -> Result<Rhythm> {
    options
        .rhythm()
        .extract(&at_analysis_rate(positions, options, input)?)
        .map_err(|source| Error::Rhythm {
            input: input.to_string(),
            source,
        })
}

/// The feature points of `positions` (checked, any rate; brought to the analysis rate
/// first).
pub fn analyse_features(
    positions: &ValidPositions,
    options: &TransferOptions,
    input: &str,
) -> Result<Features> {
    options
        .features()
        .extract(&at_analysis_rate(positions, options, input)?)
        .map_err(|source| Error::Features {
            input: input.to_string(),
            source,
        })
}

/// `positions` at the analysis rate, the error naming `input` (a rate that would make
/// more frames than onbeat-motion's `MAX_FRAMES`).
fn at_analysis_rate(
    positions: &ValidPositions,
    options: &TransferOptions,
    input: &str,
) -> Result<ValidPositions> {
    positions
        .at_rate(options.fps())
        .map_err(|e| Error::Positions {
            input: input.to_string(),
            reason: e.to_string(),
        })
}

/// Checks joint positions handed to the facade (the one check of onbeat-motion's
/// [`JointPositions::check`]), the error naming `input`.
pub fn check_positions(positions: JointPositions, input: &str) -> Result<ValidPositions> {
    positions.check().map_err(|e| Error::Positions {
        input: input.to_string(),
        reason: e.to_string(),
    })
}

/// Global joint positions of `motion` at the analysis rate `fps`, checked: the motion is
/// resampled first (rotations by slerp, so bones keep their lengths) unless it is already
/// at `fps`. `fps` is a checked rate ([`TransferOptions::fps`]).
pub fn analysis_positions(motion: &Motion, fps: f64) -> Result<ValidPositions> {
    let positions = if (motion.fps - fps).abs() <= SAME_RATE * fps {
        motion.positions()
    } else {
        motion.resample(fps)?.positions()
    };
    check_positions(positions, name_or(&motion.name, "motion"))
}

pub(crate) fn name_or<'a>(name: &'a str, default: &'a str) -> &'a str {
    if name.is_empty() {
        default
    } else {
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(fps: f64, frames: usize) -> JointPositions {
        onbeat_testdata::two_joint_line(fps, frames, ["a", "b"])
    }

    #[test]
    fn malformed_positions_are_named() {
        let mut p = line(30.0, 10);
        p.data[7].y = f64::NAN;
        let msg = check_positions(p, "clip.bvh").unwrap_err().to_string();
        assert!(
            msg.contains("clip.bvh") && msg.contains("frame 3") && msg.contains("`b`"),
            "{msg}"
        );
        let mut p = line(30.0, 10);
        p.data.pop();
        assert!(check_positions(p, "x").is_err());
        let mut p = line(30.0, 10);
        p.data.clear();
        assert!(check_positions(p, "x").is_err());
    }
}
