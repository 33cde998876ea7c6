//! Continuing a short target by its GPDM's own dynamics (issue 12, `Continuation::Dynamics`)
//! instead of looping it: what a dynamical model can do that a loop cannot, a
//! continuation with no repeated clip in it.
//!
//! 1. The target is brought to the analysis rate R and encoded as onbeat-retime's
//!    [`ChannelEncoding`] (the columns rescaled as the GPDM re-timing does). At most
//!    [`DynamicsParams::training_frames`] rows are kept, every k-th one counted back from
//!    the *last* frame, so that the last latent point is the target's last frame (the
//!    GPDM's own subsampling counts from the first).
//! 2. A GPDM is learned on those rows and its mean dynamics `x_{t+1} = mu_X(x_t)` is run
//!    forward from the last latent point, one step per training frame (k frames at R),
//!    as many steps as the output needs past the target's end.
//! 3. Every latent point is decoded by the mean prediction `mu_Y(x)`. The mismatch of the
//!    first one with the target's last frame (`y_last - mu_Y(x_last)`, channel space) is
//!    added and faded out by a raised cosine over [`DynamicsParams::blend_seconds`]: the
//!    join is exact in pose and its velocity is the model's.
//! 4. The channels are decoded from the target's last root position and heading: the
//!    root's horizontal velocity and heading rate are channels (in the heading frame), so
//!    the continuation walks on where the target stopped, as the loop's copies do.
//!
//! The known risk of a GPDM's mean dynamics is that it decays to a fixed point (a still
//! pose) after a cycle or two; [`DynamicsSummary`] measures it (the continuation's motion
//! per second against the target's, and when it goes still) so the report can say so.
//!
//! Measured (`PACE_SWEEP_CONTINUE=dynamics cargo run --release -p onbeat --example
//! pace_sweep -- gpdm`, 9 development pairs, against the loop): it does not die out
//! (energy 0.78-1.22 x the target's, never still) and its one join jumps about as much as
//! a loop's (pose jump max 1.03 vs 0.95 x the target's largest change; velocity jump max
//! 1.57 vs 1.06, 1.32 or less on 8 of the 9 pairs), but it drifts off the target's poses: nearest-pose error p95 median 3.05 % (max 5.89 %) of
//! body height against the loop's 0.68 % (1.13 %), foot sliding 1.28 x the target's at
//! the median (loop 0.95), acceleration p99 max 2.22 x (loop 1.56), and its feature
//! points are fewer and less regular (186 matched key moments against 234). So it is not
//! the default; `onbeat`'s `ContinueWith::Dynamics` chooses it.

use nalgebra::DMatrix;
use onbeat_gpdm::{GpdmError, ValidGpdmParams};
use onbeat_motion::{JointPositions, Motion};

use crate::cycle::{rms, Continuation, Continued};
use crate::gpdm::{column_scales, TRAINING_FRAMES};
use crate::{ChannelEncoding, GpdmRetimeError, Heading, RetimeError, RootStart, ValidMotion};

/// A window's mean joint speed below this share of the target's mean counts as still.
const STILL_SHARE: f64 = 0.1;

/// The window over which stillness is judged, seconds.
const STILL_WINDOW: f64 = 0.5;

/// How [`continue_dynamics`] continues a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsParams {
    /// The analysis rate R the model is learned at (frames per second, > 0).
    pub fps: f64,
    /// Most frames the GPDM is trained on (>= 3; a longer target is subsampled).
    pub training_frames: usize,
    /// Length of the fade of the first latent point's mismatch, seconds (>= 0).
    pub blend_seconds: f64,
}

impl DynamicsParams {
    /// The GPDM re-timing's training bound, a 0.25 s blend (the loop's) at rate `fps`.
    pub fn new(fps: f64) -> Self {
        DynamicsParams {
            fps,
            training_frames: TRAINING_FRAMES,
            blend_seconds: 0.25,
        }
    }

    fn check(&self) -> Result<(), GpdmRetimeError> {
        let bad = |name, problem: String| -> GpdmRetimeError {
            GpdmError::InvalidParameter { name, problem }.into()
        };
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(bad(
                "fps",
                format!("{} frames per second: must be finite and > 0", self.fps),
            ));
        }
        if self.training_frames < 3 {
            return Err(bad(
                "training_frames",
                format!("{} is below 3", self.training_frames),
            ));
        }
        if !(self.blend_seconds.is_finite() && self.blend_seconds >= 0.0) {
            return Err(bad(
                "blend_seconds",
                format!("{}: must be finite and >= 0", self.blend_seconds),
            ));
        }
        Ok(())
    }
}

/// What the dynamics continuation did, and how much it still moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsSummary {
    /// Frames at R per dynamics step (the training subsampling).
    pub stride: usize,
    /// Dynamics steps run past the last latent point.
    pub steps: usize,
    /// Mean joint speed (root-relative positions, at R) of the continuation over the
    /// target's own: 1 moves as much as the target, near 0 has gone still.
    pub energy: f64,
    /// Seconds after the target's end from which every [`STILL_WINDOW`] of the
    /// continuation moves less than [`STILL_SHARE`] of the target's mean speed (`None`:
    /// it never goes still within the continuation).
    pub still_after: Option<f64>,
}

/// `checked` continued to at least `frames` frames (at its own rate) by its GPDM's mean
/// dynamics (see the module doc); unchanged when it is long enough already. More than
/// onbeat-motion's `MAX_FRAMES` is an error, as for the loop.
pub fn continue_dynamics(
    checked: ValidMotion<'_>,
    frames: usize,
    params: &DynamicsParams,
) -> Result<Continued, GpdmRetimeError> {
    params.check()?;
    let motion = checked.motion();
    let n = motion.frames();
    if frames > n && frames > onbeat_motion::MAX_FRAMES {
        return Err(RetimeError::TooManyFrames {
            name: motion.name.clone(),
            frames,
            fps: motion.fps,
            max: onbeat_motion::MAX_FRAMES,
        }
        .into());
    }
    if frames <= n {
        return Ok(Continued {
            motion: motion.clone(),
            continuation: Continuation::None,
            joins: Vec::new(),
            original_frames: n,
        });
    }
    let r = params.fps;
    let up = motion.up.unit();
    let heading = Heading::new(up)?;
    let at_r = checked.resample(r)?;
    let valid = ValidMotion::made_from_checked(&at_r);
    let encoding = ChannelEncoding::fit(valid, up)?;
    let mut y = encoding.encode(valid)?;
    let scales = column_scales(encoding.columns(), &y);
    for (k, s) in scales.iter().enumerate() {
        y.column_mut(k).unscale_mut(*s);
    }
    let nr = y.nrows();
    // Every `stride`-th row counted back from the last: the last latent point is the
    // target's last frame at R.
    let stride = nr.div_ceil(params.training_frames).max(1);
    let rows = (nr - 1) / stride + 1;
    let first = nr - 1 - (rows - 1) * stride;
    let train = DMatrix::from_fn(rows, y.ncols(), |i, j| y[(first + i * stride, j)]);
    let gpdm = ValidGpdmParams::default()
        .capped(params.training_frames)
        .fit(&train)?;

    // Seconds of continuation needed after the last frame at R (which is at most 1/R
    // before the target's last frame), and the steps that cover them (one spare).
    let t_last = (nr - 1) as f64 / r;
    let end = (n - 1) as f64 / motion.fps;
    let needed = end - t_last + (frames - n) as f64 / motion.fps;
    let dt = stride as f64 / r;
    let steps = (needed / dt).ceil() as usize + 1;
    let q = gpdm.latent_dim();
    let mut latent = DMatrix::zeros(steps + 1, q);
    let mut x: Vec<f64> = gpdm.latent().row(rows - 1).iter().copied().collect();
    for k in 0..=steps {
        if k > 0 {
            x = gpdm.dynamics_mean(&x).0;
        }
        if let Some(c) = x.iter().position(|v| !v.is_finite()) {
            return Err(GpdmError::NonFinite {
                what: "latent dynamics",
                row: k,
                column: c,
            }
            .into());
        }
        for (c, v) in x.iter().enumerate() {
            latent[(k, c)] = *v;
        }
    }
    let (mut poses, _) = gpdm.predict_many(&latent)?;
    // The first point's mismatch with the target's last frame, faded out.
    let blend = params.blend_seconds;
    for c in 0..poses.ncols() {
        let offset = train[(rows - 1, c)] - poses[(0, c)];
        for k in 0..=steps {
            let s = k as f64 * dt;
            let w = if s < blend {
                0.5 * (1.0 + (std::f64::consts::PI * s / blend).cos())
            } else if k == 0 {
                1.0
            } else {
                0.0
            };
            poses[(k, c)] += offset * w;
        }
    }
    for (k, s) in scales.iter().enumerate() {
        poses.column_mut(k).scale_mut(*s);
    }
    let last = &at_r.poses[nr - 1];
    let start = RootStart {
        position: last.translations[0],
        yaw: heading.yaw(&last.rotations[0]),
    };
    let decoded = encoding.decode(&poses, r / stride as f64, &start)?;

    let mut out = motion.clone();
    for i in n..frames {
        let s = i as f64 / motion.fps - t_last;
        out.poses.push(decoded.sample_at(s / dt));
    }
    let summary = summarise(&out, n, r, stride, steps)?;
    Ok(Continued {
        motion: out,
        continuation: Continuation::Dynamics(summary),
        joins: vec![n],
        original_frames: n,
    })
}

/// [`DynamicsSummary`] of `continued` (the target's `n` frames, then the continuation).
fn summarise(
    continued: &Motion,
    n: usize,
    r: f64,
    stride: usize,
    steps: usize,
) -> Result<DynamicsSummary, GpdmRetimeError> {
    let end = (n - 1) as f64 / continued.fps;
    let p: JointPositions = continued.resample(r)?.positions().relative_to_root();
    let speeds: Vec<f64> = (0..p.frames().saturating_sub(1))
        .map(|i| rms(p.frame(i), p.frame(i + 1)) * r)
        .collect();
    let split = ((end * r).floor() as usize).min(speeds.len());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let own = mean(&speeds[..split]).max(1e-12);
    let after = &speeds[split..];
    let window = ((STILL_WINDOW * r).round() as usize).max(1);
    // The first window start from which no later window moves: scanned from the end.
    let mut still_from = None;
    if after.len() >= window {
        for s in (0..=after.len() - window).rev() {
            if mean(&after[s..s + window]) < STILL_SHARE * own {
                still_from = Some(s);
            } else {
                break;
            }
        }
    }
    Ok(DynamicsSummary {
        stride,
        steps,
        energy: mean(after) / own,
        still_after: still_from.map(|s| s as f64 / r),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};
    use onbeat_motion::{Axis, Joint, Pose, Skeleton};

    /// A walker-like figure: the root moves along x, two legs swing with period 1 s (one
    /// forward and back, one sideways, a quarter period apart, with a second harmonic),
    /// at 60 fps for `seconds`.
    fn swinging(seconds: f64) -> Motion {
        let joint = |name: &str, parent: Option<usize>, offset: Vector3<f64>| Joint {
            name: name.into(),
            parent,
            offset,
            channels: vec![],
            end_site: Some(Vector3::new(0.0, -0.5, 0.0)),
        };
        let skeleton = Skeleton {
            joints: vec![
                joint("root", None, Vector3::zeros()),
                joint("left", Some(0), Vector3::new(0.2, -0.1, 0.0)),
                joint("right", Some(0), Vector3::new(-0.2, -0.1, 0.0)),
            ],
        };
        let fps = 60.0;
        let frames = (seconds * fps) as usize + 1;
        let poses = (0..frames)
            .map(|i| {
                let t = i as f64 / fps;
                let a = 0.6 * (std::f64::consts::TAU * t).sin();
                Pose {
                    translations: vec![
                        Vector3::new(t, 1.0 + 0.03 * (2.0 * std::f64::consts::TAU * t).cos(), 0.0),
                        Vector3::new(0.2, -0.1, 0.0),
                        Vector3::new(-0.2, -0.1, 0.0),
                    ],
                    rotations: vec![
                        UnitQuaternion::identity(),
                        UnitQuaternion::from_euler_angles(
                            a,
                            0.2 * (2.0 * std::f64::consts::TAU * t).sin(),
                            0.0,
                        ),
                        UnitQuaternion::from_axis_angle(
                            &Vector3::z_axis(),
                            0.4 * (std::f64::consts::TAU * t).cos(),
                        ),
                    ],
                }
            })
            .collect();
        Motion {
            name: "swinging".into(),
            skeleton,
            fps,
            up: Axis::Y,
            poses,
        }
    }

    #[test]
    fn covers_the_length_and_is_deterministic() {
        let m = swinging(3.0);
        let v = ValidMotion::check(&m).unwrap();
        let params = DynamicsParams::new(30.0);
        let a = continue_dynamics(v, 400, &params).unwrap();
        let b = continue_dynamics(v, 400, &params).unwrap();
        assert_eq!(a.motion.frames(), 400);
        assert_eq!(a, b);
        assert_eq!(a.joins, vec![m.frames()]);
        assert_eq!(&a.motion.poses[..m.frames()], &m.poses[..]);
        assert!(matches!(a.continuation, Continuation::Dynamics(_)));
        let short = continue_dynamics(v, 10, &params).unwrap();
        assert_eq!(short.continuation, Continuation::None);
    }

    #[test]
    fn bad_parameters_are_named() {
        let m = swinging(1.0);
        let v = ValidMotion::check(&m).unwrap();
        let mut params = DynamicsParams::new(30.0);
        params.blend_seconds = f64::NAN;
        let err = continue_dynamics(v, 200, &params).unwrap_err().to_string();
        assert!(err.contains("blend_seconds"), "{err}");
    }
}
