//! A procedural dancer that steps a figure on the beats, its body moving over the whole
//! figure: the beat is where the feet land, not a bounce.
//!
//! The bouncing [`crate::dancer`] dips on every beat, so every signal of its body repeats
//! at the beat. Real dances do not: on 20 of 23 real clips the comb contrast of the body's
//! signals is negative at the beat and positive only at the bar or figure (onbeat-rhythm's
//! README, "the beat is not a periodicity of real dance motion"), and the level is decided
//! by the steps. This dancer has that structure, so that the level decision can be tested
//! on tempi, metres and step patterns that the development clips do not cover:
//!
//! - the feet step on the beats marked `x` in a figure such as `xxx` (a waltz: a step on
//!   every beat of a bar of three), `xxx.xxx.` (salsa on 1: quick-quick-slow, a hold on 4
//!   and 8) or `.xxx` (rumba: steps on 2, 3, 4, held through 1); each step is a forward
//!   or backward move of one leg, the feet alternating from step to step, landing on the
//!   beat after a swing of [`ValidStepperParams::swing`] beats;
//! - the torso, the head and the arms move over the figure only: a sum of its first
//!   three harmonics with seeded phases, as a dancer's styling repeats with the figure.
//!
//! The tempo is steady (music's is); the first beat falls at a seeded phase. The true
//! beats, holds included, are [`stepper_beat_frames`].

use std::f64::consts::{PI, TAU};

use onbeat_motion::{Axis, Motion};

use onbeat_params::ParamGuard;

use crate::error::{check_clip, check_range, SampleError};
use crate::noise::Jitter;
use crate::rig::{rest_pose, rx, ry, rz};
use crate::skeleton::{human_skeleton, joint};

/// Checked parameters of [`stepper`] ([`StepperParams::check`]; the defaults are valid).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidStepperParams {
    fps: f64,
    seconds: f64,
    bpm: f64,
    figure: String,
    swing: f64,
    noise: f64,
    seed: u64,
}

impl Default for ValidStepperParams {
    /// 24 s at 30 fps, salsa on 1 (`xxx.xxx.`) at 180 BPM, half-beat swings.
    fn default() -> Self {
        ValidStepperParams {
            fps: 30.0,
            seconds: 24.0,
            bpm: 180.0,
            figure: "xxx.xxx.".to_string(),
            swing: 0.5,
            noise: 0.0,
            seed: 0,
        }
    }
}

impl ValidStepperParams {
    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }
    /// Length, seconds.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }
    /// Number of frames.
    pub fn frames(&self) -> usize {
        (self.seconds * self.fps).round() as usize
    }
    /// Tempo of the beats, BPM.
    pub fn bpm(&self) -> f64 {
        self.bpm
    }
    /// The figure: one character per beat, `x` a step landing on it, `.` a hold.
    pub fn figure(&self) -> &str {
        &self.figure
    }
    /// How long a step's swing takes, in beats (it ends on the beat).
    pub fn swing(&self) -> f64 {
        self.swing
    }
    /// Standard deviation of the per-frame rotation jitter, radians.
    pub fn noise(&self) -> f64 {
        self.noise
    }
    /// Seed of the beat phase, the styling's phases and the jitter.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// Parameters of [`stepper`] (unchecked): setters that cannot fail,
/// [`StepperParams::check`] the one check (the convention of [`ParamGuard`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepperParams(ValidStepperParams);

impl StepperParams {
    /// The defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Checks every parameter (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidStepperParams, SampleError> {
        ParamGuard::check(self)
    }
    /// The figure: `x` for a beat with a step, `.` for a hold.
    pub fn figure(mut self, figure: &str) -> Self {
        self.0.figure = figure.to_string();
        self
    }
    onbeat_params::plain_setters!(
        wrapped;
        seed: u64,
        fps: f64,
        seconds: f64,
        bpm: f64,
        swing: f64,
        noise: f64,
    );
}

impl ParamGuard for StepperParams {
    type Checked = ValidStepperParams;
    type Error = SampleError;

    /// Checks: fps in (0, 1000], at least 2 frames, bpm in [20, 400], a figure of 1-16
    /// beats of `x` and `.` with at least one step, a swing in [0.1, 1] beat (a step
    /// must take some time and end before the next beat's), noise in [0, 0.5] rad.
    fn check_ref(&self) -> Result<&ValidStepperParams, SampleError> {
        let p = &self.0;
        check_clip(p.fps, p.seconds, p.bpm)?;
        check_range(
            "figure length",
            p.figure.chars().count() as f64,
            1.0,
            16.0,
            "1 to 16 beats",
        )?;
        if let Some((i, _)) = p
            .figure
            .char_indices()
            .find(|(_, c)| !matches!(c, 'x' | '.'))
        {
            return Err(SampleError::Invalid {
                name: "figure character",
                value: i as f64,
                expected: "'x' (a step) or '.' (a hold) at every beat",
            });
        }
        check_range(
            "figure steps",
            p.figure.matches('x').count() as f64,
            1.0,
            16.0,
            "at least one 'x'",
        )?;
        check_range("swing", p.swing, 0.1, 1.0, "in [0.1, 1] beat")?;
        check_range("noise", p.noise, 0.0, 0.5, "in [0, 0.5] radians")?;
        Ok(p)
    }

    fn check(self) -> Result<ValidStepperParams, SampleError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

/// Hip flexion of a planted leg, radians: the foot stands this far forward or back.
const STEP_ANGLE: f64 = 0.22;
/// Knee bend at the middle of a swing, radians (the foot clears the floor).
const SWING_KNEE: f64 = 0.35;
/// Amplitudes of the styling over the figure, radians: torso yaw, torso lean, head, arms.
const TORSO_YAW: f64 = 0.2;
const TORSO_LEAN: f64 = 0.06;
const HEAD_TURN: f64 = 0.15;
const ARM_MOVE: f64 = 0.5;
/// Harmonics of the figure in the styling.
const HARMONICS: usize = 3;

/// One step: the leg (0 left, 1 right), its landing time (seconds) and the hip flexion
/// it moves from and to.
#[derive(Debug, Clone, Copy)]
struct Step {
    leg: usize,
    land: f64,
    from: f64,
    to: f64,
}

/// Time of the first beat at or after 0 s, seconds (seeded, inside the first beat).
fn first_beat(params: &ValidStepperParams, jitter: &mut Jitter) -> f64 {
    jitter.unit() * 60.0 / params.bpm
}

/// Every step from one figure before the clip to its end, in time order.
fn steps(params: &ValidStepperParams, t0: f64) -> Vec<Step> {
    let beat = 60.0 / params.bpm;
    let figure: Vec<bool> = params.figure.chars().map(|c| c == 'x').collect();
    let n = figure.len() as i64;
    let last = (params.seconds / beat).ceil() as i64 + 1;
    let mut angle = [STEP_ANGLE, -STEP_ANGLE];
    let mut leg = 0;
    let mut out = Vec::new();
    for k in -n..=last {
        if !figure[k.rem_euclid(n) as usize] {
            continue;
        }
        let to = -angle[leg];
        out.push(Step {
            leg,
            land: t0 + k as f64 * beat,
            from: angle[leg],
            to,
        });
        angle[leg] = to;
        leg = 1 - leg;
    }
    out
}

/// Hip flexion and knee bend of `leg` at `t`.
fn leg_at(steps: &[Step], leg: usize, t: f64, swing: f64) -> (f64, f64) {
    let mut hip = steps
        .iter()
        .find(|s| s.leg == leg)
        .map_or(STEP_ANGLE, |s| s.from);
    for s in steps.iter().filter(|s| s.leg == leg) {
        if t >= s.land {
            hip = s.to;
            continue;
        }
        if t > s.land - swing {
            let u = (t - (s.land - swing)) / swing;
            let smooth = u * u * (3.0 - 2.0 * u);
            let knee = SWING_KNEE * (PI * u).sin().powi(2);
            return (s.from + (s.to - s.from) * smooth, knee);
        }
        break;
    }
    (hip, 0.05)
}

/// The seeded styling: for each of `count` channels, the harmonics' phases.
fn styling_phases(jitter: &mut Jitter, count: usize) -> Vec<[f64; HARMONICS]> {
    (0..count)
        .map(|_| std::array::from_fn(|_| TAU * jitter.unit()))
        .collect()
}

/// A channel of the styling at figure phase `phi` (0..1 over the figure): harmonics of
/// falling weight, in [-1, 1] roughly.
fn styling(phases: &[f64; HARMONICS], phi: f64) -> f64 {
    phases
        .iter()
        .enumerate()
        .map(|(h, p)| (TAU * (h + 1) as f64 * phi + p).sin() / (h + 1) as f64)
        .sum::<f64>()
        / 1.8
}

/// A dancer stepping its figure on the beats, in place, facing +Z. Deterministic given
/// the parameters (seed included).
pub fn stepper(params: &ValidStepperParams) -> Motion {
    let skeleton = human_skeleton();
    let mut jitter = Jitter::new(params.seed, params.noise);
    let t0 = first_beat(params, &mut jitter);
    let style = styling_phases(&mut jitter, 8);
    let steps = steps(params, t0);
    let beat = 60.0 / params.bpm;
    let swing = params.swing * beat;
    let figure = params.figure.chars().count() as f64 * beat;
    let poses = (0..params.frames())
        .map(|i| {
            let t = i as f64 / params.fps;
            let phi = (t - t0) / figure;
            let mut pose = rest_pose(&skeleton);
            let legs = [
                (joint::LEFT_UP_LEG, joint::LEFT_LEG, joint::LEFT_FOOT),
                (joint::RIGHT_UP_LEG, joint::RIGHT_LEG, joint::RIGHT_FOOT),
            ];
            for (leg, (up, low, foot)) in legs.into_iter().enumerate() {
                let (hip, knee) = leg_at(&steps, leg, t, swing);
                pose.rotations[up] = rx(-hip);
                pose.rotations[low] = rx(knee);
                pose.rotations[foot] = rx(hip - knee);
            }
            // The hips stay put (a planted foot must not slide): the styling turns the
            // spine and the chest above them.
            pose.rotations[joint::SPINE] = ry(0.5 * TORSO_YAW * styling(&style[0], phi));
            pose.rotations[joint::CHEST] =
                ry(TORSO_YAW * styling(&style[1], phi)) * rx(TORSO_LEAN * styling(&style[2], phi));
            pose.rotations[joint::HEAD] = ry(HEAD_TURN * styling(&style[3], phi));
            for (side, arm, fore, a, b) in [
                (1.0, joint::LEFT_ARM, joint::LEFT_FORE_ARM, 4, 5),
                (-1.0, joint::RIGHT_ARM, joint::RIGHT_FORE_ARM, 6, 7),
            ] {
                pose.rotations[arm] = rz(side * (0.3 + 0.5 * ARM_MOVE * styling(&style[a], phi)))
                    * rx(-(0.4 + ARM_MOVE * styling(&style[b], phi)));
                pose.rotations[fore] = rx(-(0.9 + 0.5 * ARM_MOVE * styling(&style[a], phi)));
            }
            jitter.apply(&mut pose);
            pose
        })
        .collect();
    Motion {
        name: "stepper".to_string(),
        skeleton,
        fps: params.fps,
        up: Axis::Y,
        poses,
    }
}

/// The true beats of [`stepper`] as fractional frames inside the clip, holds included:
/// the music's beats, of which the figure's `x` are the landings.
pub fn stepper_beat_frames(params: &ValidStepperParams) -> Vec<f64> {
    let mut jitter = Jitter::new(params.seed, params.noise);
    let t0 = first_beat(params, &mut jitter);
    let beat = 60.0 / params.bpm;
    let last = (params.frames() - 1) as f64 / params.fps;
    (0..)
        .map(|k| t0 + k as f64 * beat)
        .take_while(|&t| t <= last)
        .map(|t| t * params.fps)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_rejects_bad_values() {
        assert!(StepperParams::new().bpm(f64::NAN).check().is_err());
        assert!(StepperParams::new().figure("").check().is_err());
        assert!(StepperParams::new().figure("....").check().is_err());
        let err = StepperParams::new().figure("xx-x").check().unwrap_err();
        assert!(err.to_string().contains("figure character"), "{err}");
        assert!(StepperParams::new().swing(0.0).check().is_err());
        assert!(StepperParams::new().noise(1.0).check().is_err());
        assert!(StepperParams::new().figure("xxx").check().is_ok());
    }

    #[test]
    fn beats_are_a_steady_grid_inside_the_clip() {
        let p = StepperParams::new().bpm(120.0).seed(3).check().unwrap();
        let beats = stepper_beat_frames(&p);
        assert!(beats[0] >= 0.0 && beats[0] < 15.0, "{beats:?}");
        assert!(beats.windows(2).all(|w| (w[1] - w[0] - 15.0).abs() < 1e-9));
        assert!(*beats.last().unwrap() <= (p.frames() - 1) as f64);
    }

    /// A foot stands still on the beats it lands on and on the holds, and moves in the
    /// half beat before a landing; the same seed gives the same motion.
    #[test]
    fn feet_land_on_the_figure_s_beats() {
        let p = StepperParams::new()
            .bpm(90.0)
            .figure("xxx.")
            .seed(5)
            .check()
            .unwrap();
        let m = stepper(&p);
        assert_eq!(m, stepper(&p));
        let pos = m.positions();
        let feet = |i: usize| [joint::LEFT_FOOT, joint::RIGHT_FOOT].map(|j| pos.frame(i)[j]);
        let speed = |i: usize| {
            let (a, b) = (feet(i), feet(i + 1));
            (a[0] - b[0]).norm() + (a[1] - b[1]).norm()
        };
        let beats = stepper_beat_frames(&p);
        let quarter = (p.fps() * 60.0 / p.bpm() / 4.0) as usize;
        for (k, b) in beats.iter().enumerate().skip(1).take(12) {
            let b = b.ceil() as usize;
            assert!(speed(b) < 1e-9, "beat {k} at frame {b}: feet still");
            // Beat 0 is the figure's first; its fourth beat is the hold.
            let steps_here = k % 4 != 3;
            assert_eq!(speed(b - quarter) > 1e-4, steps_here, "beat {k}");
        }
    }
}
