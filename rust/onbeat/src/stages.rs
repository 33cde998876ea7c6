//! The analysis stages on in-memory data: rhythm of a source, features of a target, and
//! bringing joint positions to the analysis rate.

use onbeat_features::{FeatureParams, Features};
use onbeat_motion::{JointPositions, Motion};
use onbeat_rhythm::{Rhythm, RhythmParams};

use crate::error::{Error, Result};
use crate::options::{TransferOptions, Weights};

/// Rates closer than this are the same rate (no resampling).
const SAME_RATE: f64 = 1e-9;

/// The beats of `positions` (any rate; brought to the analysis rate first). `input` names
/// the data in errors (a file name, or "source").
pub fn analyse_rhythm(
    positions: &JointPositions,
    options: &TransferOptions,
    input: &str,
) -> Result<Rhythm> {
    let positions = at_rate(positions, options.fps(), input)?;
    let mut params = RhythmParams::new();
    if let Some(w) = options.window() {
        params = params.window(w);
    }
    if let Some((a, b)) = options.tempo_range() {
        params = params.tempo_range(a, b);
    }
    params.extract(&positions).map_err(|source| Error::Rhythm {
        input: input.to_string(),
        source,
    })
}

/// The feature points of `positions` (any rate; brought to the analysis rate first).
pub fn analyse_features(
    positions: &JointPositions,
    options: &TransferOptions,
    input: &str,
) -> Result<Features> {
    let positions = at_rate(positions, options.fps(), input)?;
    feature_params(options, input)?
        .extract(&positions)
        .map_err(|source| Error::Features {
            input: input.to_string(),
            source,
        })
}

pub(crate) fn feature_params(options: &TransferOptions, input: &str) -> Result<FeatureParams> {
    match options.weights() {
        Weights::Preset(p) => Ok(FeatureParams::preset(p)),
        Weights::Custom(w) => FeatureParams::weights(w).map_err(|source| Error::Features {
            input: input.to_string(),
            source,
        }),
    }
}

/// Global joint positions of `motion` at the analysis rate `fps`: the motion is resampled
/// first (rotations by slerp, so bones keep their lengths) unless it is already at `fps`.
pub fn analysis_positions(motion: &Motion, fps: f64) -> Result<JointPositions> {
    if (motion.fps - fps).abs() <= SAME_RATE * fps {
        Ok(motion.positions())
    } else {
        Ok(motion.resample(fps)?.positions())
    }
}

/// `positions` at `fps`: unchanged when already at that rate, else linearly interpolated
/// (positions of a rigid skeleton between two close frames; a [`onbeat_motion::Motion`]
/// is better resampled by slerp before FK: [`analysis_positions`]).
pub fn at_rate(positions: &JointPositions, fps: f64, input: &str) -> Result<JointPositions> {
    check_positions(positions, input)?;
    if (positions.fps - fps).abs() <= SAME_RATE * fps {
        return Ok(positions.clone());
    }
    let joints = positions.joints();
    let n = positions.frames();
    let duration = (n - 1) as f64 / positions.fps;
    let out_frames = (duration * fps + 1e-9).floor() as usize + 1;
    let mut data = Vec::with_capacity(out_frames * joints);
    for k in 0..out_frames {
        let f = (k as f64 / fps * positions.fps).min((n - 1) as f64);
        let i = (f.floor() as usize).min(n - 1);
        let j = (i + 1).min(n - 1);
        let u = f - i as f64;
        let (a, b) = (positions.frame(i), positions.frame(j));
        data.extend(a.iter().zip(b).map(|(p, q)| p + (q - p) * u));
    }
    Ok(JointPositions {
        fps,
        up: positions.up,
        root: positions.root,
        names: positions.names.clone(),
        data,
    })
}

/// Checks what the stages rely on: joints, whole frames, a valid rate and root, finite
/// values.
pub fn check_positions(p: &JointPositions, input: &str) -> Result<()> {
    let bad = |reason: String| Error::Positions {
        input: input.to_string(),
        reason,
    };
    let joints = p.joints();
    if joints == 0 {
        return Err(bad("no joints".into()));
    }
    if !p.data.len().is_multiple_of(joints) {
        return Err(bad(format!(
            "{} positions is not a whole number of frames of {joints} joints",
            p.data.len()
        )));
    }
    if p.frames() == 0 {
        return Err(bad("no frames".into()));
    }
    if !(p.fps.is_finite() && p.fps > 0.0) {
        return Err(bad(format!("frame rate {} must be finite and > 0", p.fps)));
    }
    if p.root >= joints {
        return Err(bad(format!("root index {} but {joints} joints", p.root)));
    }
    if let Some(k) = p.data.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(bad(format!(
            "frame {}, joint '{}': position is not finite",
            k / joints,
            p.names[k % joints]
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use onbeat_motion::Axis;

    fn line(fps: f64, frames: usize) -> JointPositions {
        JointPositions {
            fps,
            up: Axis::Y,
            root: 0,
            names: vec!["a".into(), "b".into()],
            data: (0..frames)
                .flat_map(|i| {
                    let t = i as f64 / fps;
                    [Vector3::new(t, 0.0, 0.0), Vector3::new(t, 1.0, 2.0 * t)]
                })
                .collect(),
        }
    }

    #[test]
    fn resampling_positions_keeps_the_timeline() {
        let p = line(120.0, 121);
        let q = at_rate(&p, 30.0, "x").unwrap();
        assert_eq!(q.frames(), 31);
        for k in 0..31 {
            let t = k as f64 / 30.0;
            assert!((q.frame(k)[1] - Vector3::new(t, 1.0, 2.0 * t)).norm() < 1e-12);
        }
        assert_eq!(at_rate(&q, 30.0, "x").unwrap(), q);
    }

    #[test]
    fn malformed_positions_are_named() {
        let mut p = line(30.0, 10);
        p.data[7].y = f64::NAN;
        let msg = at_rate(&p, 30.0, "clip.bvh").unwrap_err().to_string();
        assert!(
            msg.contains("clip.bvh") && msg.contains("frame 3") && msg.contains("'b'"),
            "{msg}"
        );
        let mut p = line(30.0, 10);
        p.data.pop();
        assert!(at_rate(&p, 30.0, "x").is_err());
        let mut p = line(30.0, 10);
        p.data.clear();
        assert!(at_rate(&p, 30.0, "x").is_err());
    }
}
