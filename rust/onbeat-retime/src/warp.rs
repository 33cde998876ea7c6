//! Warp re-timing: resample a target motion at fractional target times.
//!
//! Each output frame shows the target at the time a [`TimeMap`] gives it. Joint rotations
//! are interpolated by slerp and translations by lerp, except the root's horizontal
//! motion: it is taken as a per-frame velocity in the root's heading frame (heading = yaw
//! of the root rotation about the up vector) and integrated back over the target time
//! each output frame advances. A step shown more slowly therefore covers the same ground
//! (the root does not drift while the feet are planted), and when the target is held
//! still (before its start, after its end) the root stands still.

use nalgebra::{UnitQuaternion, Vector2, Vector3};

use onbeat_motion::{Motion, Pose};
use onbeat_params::ParamGuard;

use crate::heading::Heading;
use crate::time_map::TimeMap;
use crate::valid_motion::ValidMotion;
use crate::{Result, RetimeError};

/// Checked parameters of [`warp_motion`] ([`WarpParams::check`]): the type that warps,
/// so that a caller checks its rate, up vector and duration once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidWarpParams {
    pub(crate) fps: f64,
    pub(crate) up: Vector3<f64>,
    pub(crate) duration: Option<f64>,
}

/// Parameters of [`warp_motion`] (unchecked; setters that cannot fail, the convention
/// of [`onbeat_params::ParamGuard`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarpParams(ValidWarpParams);

impl WarpParams {
    /// Output at `fps` frames per second, `up` the world up vector of the target (a
    /// [`Motion`] gives `motion.up.unit()`), full duration.
    pub fn new(fps: f64, up: Vector3<f64>) -> Self {
        Self(ValidWarpParams {
            fps,
            up,
            duration: None,
        })
    }

    /// Output duration in seconds; `None` (the default) plays until the map reaches the
    /// target's end ([`TimeMap::output_end`]).
    pub fn duration(mut self, seconds: Option<f64>) -> Self {
        self.0.duration = seconds;
        self
    }

    /// Checks the parameters (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidWarpParams> {
        ParamGuard::check(self)
    }

    /// Checks the parameters and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidWarpParams> {
        ParamGuard::check_ref(self)
    }
}

impl ParamGuard for WarpParams {
    type Checked = ValidWarpParams;
    type Error = RetimeError;

    fn check_ref(&self) -> Result<&ValidWarpParams> {
        let p = &self.0;
        if !(p.fps.is_finite() && p.fps > 0.0) {
            return Err(RetimeError::BadOutputFps(p.fps));
        }
        Heading::new(p.up)?;
        if let Some(d) = p.duration {
            if !(d.is_finite() && d >= 0.0) {
                return Err(RetimeError::BadOutputDuration(d));
            }
        }
        Ok(p)
    }

    fn check(self) -> Result<ValidWarpParams> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidWarpParams {
    /// Output frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// World up vector of the target.
    pub fn up(&self) -> Vector3<f64> {
        self.up
    }

    /// Output duration in seconds (`None`: until the map reaches the target's end).
    pub fn duration(&self) -> Option<f64> {
        self.duration
    }

    /// Output frames for `map`: [`output_frames`] of its duration.
    pub fn frames(&self, map: &TimeMap) -> Result<usize> {
        output_frames(self.duration.unwrap_or_else(|| map.output_end()), self.fps)
    }
}

/// Frames of an output of `duration` seconds at `fps`: `floor(duration * fps) + 1`,
/// refused past onbeat-motion's `MAX_FRAMES` as every resampling is, so that an absurd
/// output rate is an error, not an allocation that aborts the process (Python fuzz,
/// `transfer` seed 1 call 9672: a 2.9 s output at 10^9 fps, 28 GB).
pub fn output_frames(duration: f64, fps: f64) -> Result<usize> {
    // A tolerance so that a duration of exactly k frames is not lost to rounding.
    let frames = ((duration * fps + 1e-9).floor() as usize).saturating_add(1);
    if frames > onbeat_motion::MAX_FRAMES {
        return Err(RetimeError::OutputTooLong {
            frames,
            fps,
            max: onbeat_motion::MAX_FRAMES,
        });
    }
    Ok(frames)
}

/// Re-times `target` through `map` (output seconds -> target seconds): the output has
/// `floor(duration * fps) + 1` frames at `params.fps()`, frame `k` showing the target at
/// `map.target_time(k / fps)`.
pub fn warp_motion(
    target: ValidMotion<'_>,
    map: &TimeMap,
    params: &ValidWarpParams,
) -> Result<Motion> {
    let frames = params.frames(map)?;
    let times = map.sample(params.fps, frames);
    warp_checked(&target, &times, params.fps, params.up)
}

/// Resamples `target` at the given target times (seconds, one per output frame; usually
/// non-decreasing) into a motion at `fps` on the target's own skeleton.
pub fn warp_at(
    target: ValidMotion<'_>,
    times: &[f64],
    fps: f64,
    up: Vector3<f64>,
) -> Result<Motion> {
    let params = WarpParams::new(fps, up).check()?;
    warp_checked(&target, times, params.fps, params.up)
}

/// [`warp_at`] after its rate check (done once by the caller).
fn warp_checked(target: &Motion, times: &[f64], fps: f64, up: Vector3<f64>) -> Result<Motion> {
    for (frame, &time) in times.iter().enumerate() {
        if !time.is_finite() {
            return Err(RetimeError::NonFiniteTime { frame, time });
        }
    }
    let heading = Heading::new(up)?;
    let frames: Vec<f64> = times.iter().map(|&s| s * target.fps).collect();
    let mut poses: Vec<Pose> = frames.iter().map(|&f| target.sample_at(f)).collect();

    let root_positions: Vec<Vector3<f64>> =
        target.poses.iter().map(|p| p.translations[0]).collect();
    let root_rotations: Vec<UnitQuaternion<f64>> =
        target.poses.iter().map(|p| p.rotations[0]).collect();
    let root = warp_root_translation(&root_positions, &root_rotations, &frames, &heading)?;
    for (pose, r) in poses.iter_mut().zip(root) {
        pose.translations[0] = r;
    }
    Ok(target.with_poses(fps, poses))
}

/// The root translation at fractional target frames `frames` (in target frames, not
/// seconds): height by lerp, horizontal motion by integrating the target's per-frame
/// velocity expressed in its heading frame.
///
/// Over each target frame interval `i -> i + 1` the root moves by `d_i` in the frame of its
/// heading `yaw_i`; an output frame that advances target time over a part of that interval
/// moves by the same part of `d_i`, turned back by the heading. With the target's own
/// headings this retraces the target's ground path exactly at any speed; the same
/// velocity form is what the channel encoding stores, where the heading may be new.
pub fn warp_root_translation(
    positions: &[Vector3<f64>],
    rotations: &[UnitQuaternion<f64>],
    frames: &[f64],
    heading: &Heading,
) -> Result<Vec<Vector3<f64>>> {
    if positions.len() != rotations.len() {
        return Err(RetimeError::LengthMismatch {
            what: "root positions and root rotations".into(),
            a: positions.len(),
            b: rotations.len(),
        });
    }
    let n = positions.len();
    if n == 0 {
        return Err(RetimeError::EmptyMotion {
            name: "root track".into(),
        });
    }
    let horizontal: Vec<Vector2<f64>> = positions.iter().map(|p| heading.horizontal(p)).collect();
    let yaw: Vec<f64> = rotations.iter().map(|q| heading.yaw(q)).collect();
    // Per interval: the local velocity and, for the integration, its world form.
    let world_step: Vec<Vector2<f64>> = (0..n.saturating_sub(1))
        .map(|i| {
            let local = heading.to_local(yaw[i], &(horizontal[i + 1] - horizontal[i]));
            heading.to_world(yaw[i], &local)
        })
        .collect();
    let integrate = |a: f64, b: f64| -> Vector2<f64> {
        let (lo, hi, sign) = if a <= b { (a, b, 1.0) } else { (b, a, -1.0) };
        let last = (n - 1) as f64;
        let (lo, hi) = (lo.clamp(0.0, last), hi.clamp(0.0, last));
        let mut sum = Vector2::zeros();
        let mut i = lo.floor() as usize;
        while (i as f64) < hi && i < world_step.len() {
            let overlap = hi.min(i as f64 + 1.0) - lo.max(i as f64);
            if overlap > 0.0 {
                sum += world_step[i] * overlap;
            }
            i += 1;
        }
        sum * sign
    };

    let mut out = Vec::with_capacity(frames.len());
    let mut current = Vector2::zeros();
    for (k, &f) in frames.iter().enumerate() {
        if k == 0 {
            current = lerp_at(&horizontal, f);
        } else {
            current += integrate(frames[k - 1], f);
        }
        let height = {
            let (i, u) = split_frame(f, n);
            let j = (i + 1).min(n - 1);
            (1.0 - u) * heading.height(&positions[i]) + u * heading.height(&positions[j])
        };
        out.push(heading.compose(&current, height));
    }
    Ok(out)
}

/// Integer frame and fraction of a fractional frame, clamped to `0..n`.
fn split_frame(f: f64, n: usize) -> (usize, f64) {
    let last = (n.max(1) - 1) as f64;
    let f = f.clamp(0.0, last);
    let i = f.floor();
    (i as usize, f - i)
}

fn lerp_at(v: &[Vector2<f64>], f: f64) -> Vector2<f64> {
    let (i, u) = split_frame(f, v.len());
    let j = (i + 1).min(v.len() - 1);
    v[i] * (1.0 - u) + v[j] * u
}
