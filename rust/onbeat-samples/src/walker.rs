//! A procedural walker whose feature points are at a known phase.
//!
//! Every joint angle is a function of `sin(phi)`, of `max(0, +-cos(phi))^2` or of
//! `cos(2 phi)`, where `phi = pi * t / step_period` is the gait phase (one cycle = two
//! steps). All of these have zero time-derivative at `phi = pi/2 + k pi`, so at those
//! instants every joint stands still relative to the root: weight effort and motion
//! density are exactly zero there (and positive elsewhere). Those instants are the feet's
//! double-support moments (legs at their widest, hips lowest), the low-effort key moment of
//! each step, and they are what [`walker_step_frames`] returns.

use std::f64::consts::PI;

use nalgebra::Vector3;
use onbeat_motion::{Axis, Motion};

use onbeat_params::ParamGuard;

use crate::error::{check_range, SampleError};
use crate::noise::Jitter;
use crate::rig::{rest_pose, rx, ry, rz};
use crate::skeleton::{human_skeleton, joint, HIP_HEIGHT, SHIN, THIGH};

/// Checked parameters of [`walker`] ([`WalkerParams::check`]; the defaults are valid).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidWalkerParams {
    fps: f64,
    frames: usize,
    step_period: f64,
    stride: f64,
    noise: f64,
    seed: u64,
}

impl Default for ValidWalkerParams {
    /// 10 s at 30 fps, a step every 16 frames (about 112 steps/min), 1.4 m strides.
    fn default() -> Self {
        ValidWalkerParams {
            fps: 30.0,
            frames: 300,
            step_period: 16.0,
            stride: 1.4,
            noise: 0.0,
            seed: 0,
        }
    }
}

impl ValidWalkerParams {
    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// Frames per step (half a gait cycle).
    pub fn step_period(&self) -> f64 {
        self.step_period
    }
    /// Distance covered per gait cycle (two steps), metres.
    pub fn stride(&self) -> f64 {
        self.stride
    }
    /// Standard deviation of the per-frame rotation jitter, radians.
    pub fn noise(&self) -> f64 {
        self.noise
    }
    /// Seed of the jitter.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// Parameters of [`walker`] (unchecked): setters that cannot fail, [`WalkerParams::check`]
/// the one check (the convention of [`onbeat_params::ParamGuard`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WalkerParams(ValidWalkerParams);

impl WalkerParams {
    /// The defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Checks every parameter (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidWalkerParams, SampleError> {
        ParamGuard::check(self)
    }
    onbeat_params::plain_setters!(
        wrapped;
        seed: u64,
        fps: f64,
        frames: usize,
        step_period: f64,
        stride: f64,
        noise: f64,
    );
}

impl ParamGuard for WalkerParams {
    type Checked = ValidWalkerParams;
    type Error = SampleError;

    /// Checks: fps in (0, 1000], at least 2 frames, a step of at least 4 frames (so a
    /// step's key moment is resolved), a stride in [0, 3] m (the leg swing is derived from
    /// it and a longer stride cannot be reached by the legs), noise in [0, 0.5] rad.
    fn check_ref(&self) -> Result<&ValidWalkerParams, SampleError> {
        let p = &self.0;
        check_range("fps", p.fps, f64::MIN_POSITIVE, 1000.0, "in (0, 1000]")?;
        check_range("frames", p.frames as f64, 2.0, f64::MAX, "at least 2")?;
        check_range("step_period", p.step_period, 4.0, 1e6, "in [4, 1e6] frames")?;
        check_range("stride", p.stride, 0.0, 3.0, "in [0, 3] metres")?;
        check_range("noise", p.noise, 0.0, 0.5, "in [0, 0.5] radians")?;
        Ok(p)
    }

    fn check(self) -> Result<ValidWalkerParams, SampleError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

/// The walk cycle's shape constants (radians unless noted).
const KNEE_SWING: f64 = 1.0;
const KNEE_STANCE: f64 = 0.2;
const PELVIS_YAW: f64 = 0.1;
const CHEST_COUNTER_YAW: f64 = 0.06;
const PELVIS_ROLL: f64 = 0.04;
const ARM_SWING: f64 = 0.35;
const ARM_ABDUCTION: f64 = 0.1;
const ELBOW_REST: f64 = 0.25;
const ELBOW_SWING: f64 = 0.2;

/// Hip flexion, knee flexion and ankle angle of a leg at its own phase `phi`.
/// The leg swings forward while `cos(phi) > 0` (swing: the knee bends most) and carries
/// the body while `cos(phi) < 0` (stance: a slight bend); the ankle keeps the foot flat.
fn leg(phi: f64, swing: f64) -> (f64, f64, f64) {
    let hip = swing * phi.sin();
    let c = phi.cos();
    let knee = KNEE_SWING * c.max(0.0).powi(2) + KNEE_STANCE * (-c).max(0.0).powi(2);
    (hip, knee, hip - knee)
}

/// A walk along +Z at a steady speed: legs swing, knees bend, arms counter-swing, the
/// pelvis twists against the chest and the hips bob twice per cycle (lowest at double
/// support). Deterministic given the parameters.
pub fn walker(params: &ValidWalkerParams) -> Motion {
    let skeleton = human_skeleton();
    let leg_len = THIGH + SHIN;
    let step_len = params.stride / 2.0;
    // Legs straight at double support, feet step_len apart: 2 L sin(A) = step length.
    let swing = (step_len / (2.0 * leg_len)).clamp(0.0, 0.9).asin();
    let dip = leg_len * (1.0 - swing.cos());
    let speed = params.stride / (2.0 * params.step_period);
    let mut jitter = Jitter::new(params.seed, params.noise);

    let poses = (0..params.frames)
        .map(|t| {
            let phi = PI * t as f64 / params.step_period;
            let s = phi.sin();
            let mut pose = rest_pose(&skeleton);
            let height = HIP_HEIGHT - dip / 2.0 + dip / 2.0 * (2.0 * phi).cos();
            pose.translations[joint::HIPS] = Vector3::new(0.0, height, speed * t as f64);
            pose.rotations[joint::HIPS] = ry(-PELVIS_YAW * s) * rz(PELVIS_ROLL * s);
            pose.rotations[joint::CHEST] = ry(CHEST_COUNTER_YAW * s);

            let legs = [
                (phi, joint::LEFT_UP_LEG, joint::LEFT_LEG, joint::LEFT_FOOT),
                (
                    phi + PI,
                    joint::RIGHT_UP_LEG,
                    joint::RIGHT_LEG,
                    joint::RIGHT_FOOT,
                ),
            ];
            for (p, up, low, foot) in legs {
                let (hip, knee, ankle) = leg(p, swing);
                pose.rotations[up] = rx(-hip);
                pose.rotations[low] = rx(knee);
                pose.rotations[foot] = rx(ankle);
            }

            // Each arm swings with the opposite leg.
            let arms = [
                (-s, 1.0, joint::LEFT_ARM, joint::LEFT_FORE_ARM),
                (s, -1.0, joint::RIGHT_ARM, joint::RIGHT_FORE_ARM),
            ];
            for (a, side, arm, fore) in arms {
                pose.rotations[arm] = rz(side * ARM_ABDUCTION) * rx(-ARM_SWING * a);
                pose.rotations[fore] = rx(-(ELBOW_REST + ELBOW_SWING * (1.0 + a) / 2.0));
            }
            jitter.apply(&mut pose);
            pose
        })
        .collect();

    Motion {
        name: "walker".to_string(),
        skeleton,
        fps: params.fps,
        up: Axis::Y,
        poses,
    }
}

/// The frames (fractional) of the walker's step key moments: double support, where every
/// joint is still relative to the root, at `step_period * (k + 1/2)` for every `k` with
/// the moment inside the clip. Left heel strikes are the even entries, right the odd.
pub fn walker_step_frames(params: &ValidWalkerParams) -> Vec<f64> {
    let last = (params.frames - 1) as f64;
    (0..)
        .map(|k| params.step_period * (k as f64 + 0.5))
        .take_while(|&t| t <= last)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_rejects_bad_values() {
        assert!(WalkerParams::new().fps(f64::NAN).check().is_err());
        assert!(WalkerParams::new().frames(1).check().is_err());
        assert!(WalkerParams::new().step_period(2.0).check().is_err());
        assert!(WalkerParams::new().stride(-1.0).check().is_err());
        let err = WalkerParams::new().noise(2.0).check().unwrap_err();
        assert!(err.to_string().contains("noise"), "{err}");
        assert!(WalkerParams::new().check().is_ok());
    }

    #[test]
    fn step_frames_are_half_a_period_apart_from_the_start() {
        let p = WalkerParams::new()
            .frames(50)
            .step_period(10.0)
            .check()
            .unwrap();
        assert_eq!(walker_step_frames(&p), vec![5.0, 15.0, 25.0, 35.0, 45.0]);
    }

    #[test]
    fn walker_has_one_pose_per_frame_and_moves_forward() {
        let p = ValidWalkerParams::default();
        let m = walker(&p);
        assert_eq!(m.frames(), p.frames());
        let z0 = m.poses[0].translations[joint::HIPS].z;
        let z1 = m.poses[p.frames() - 1].translations[joint::HIPS].z;
        let cycles = (p.frames() - 1) as f64 / (2.0 * p.step_period());
        assert!((z1 - z0 - cycles * p.stride()).abs() < 1e-9);
    }
}
