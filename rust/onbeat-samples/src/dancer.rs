//! A procedural dancer bouncing on the beats of a slowly drifting tempo.
//!
//! The beat phase is `theta(t) = theta0 + 2 pi f0 (t + drift T / (2 pi) (cos psi -
//! cos(2 pi t / T + psi)))`, so the instantaneous tempo is
//! `bpm (1 + drift sin(2 pi t / T + psi))`: it wanders by +-`drift` around `bpm` over a
//! period of `drift_period` seconds, as a real dancer's does. A beat is `theta = 2 pi k`.
//! On each beat the hips dip (the knees bend with the feet planted), the torso leans and
//! the head nods, and the arms pump, all shaped by a sharp bump of the beat phase that
//! peaks on the beat. A gentle sway of the torso and pelvis over each bar (by default two
//! beats; three for a waltz) keeps the motion from being a pure metronome, and an optional
//! accent deepens the dip on each bar's first beat (the metre seen in the body). With
//! `hits` the arms pump on the half beats as well (street dance's arm hits on the "and"
//! over a bounce on the beat): the arms then repeat at twice the tempo of the hips.

use std::f64::consts::TAU;

use nalgebra::Vector3;
use onbeat_motion::{Axis, Motion};

use onbeat_params::ParamGuard;

use crate::error::{check_clip, check_range, SampleError};
use crate::noise::Jitter;
use crate::rig::{rest_pose, rx, ry, rz};
use crate::skeleton::{human_skeleton, joint, HIP_HEIGHT, SHIN, THIGH};

/// Checked parameters of [`dancer`] ([`DancerParams::check`]; the defaults are valid).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidDancerParams {
    fps: f64,
    seconds: f64,
    bpm: f64,
    drift: f64,
    drift_period: f64,
    depth: f64,
    sway: f64,
    beats_per_bar: u32,
    accent: f64,
    hits: f64,
    noise: f64,
    seed: u64,
}

impl Default for ValidDancerParams {
    /// 20 s at 30 fps, 120 BPM drifting by +-3 % over 8 s, 8 cm dips, 0.08 rad sway.
    fn default() -> Self {
        ValidDancerParams {
            fps: 30.0,
            seconds: 20.0,
            bpm: 120.0,
            drift: 0.03,
            drift_period: 8.0,
            depth: 0.08,
            sway: 0.08,
            beats_per_bar: 2,
            accent: 0.0,
            hits: 0.0,
            noise: 0.0,
            seed: 0,
        }
    }
}

impl ValidDancerParams {
    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }
    /// Length of the clip, seconds.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }
    /// Number of frames: `round(seconds * fps)`.
    pub fn frames(&self) -> usize {
        (self.seconds * self.fps).round() as usize
    }
    /// Base tempo, beats per minute.
    pub fn bpm(&self) -> f64 {
        self.bpm
    }
    /// Relative tempo drift amplitude (0.03 = +-3 %).
    pub fn drift(&self) -> f64 {
        self.drift
    }
    /// Period of the tempo drift, seconds.
    pub fn drift_period(&self) -> f64 {
        self.drift_period
    }
    /// How far the hips dip on a beat, metres.
    pub fn depth(&self) -> f64 {
        self.depth
    }
    /// Amplitude of the half-tempo torso sway, radians.
    pub fn sway(&self) -> f64 {
        self.sway
    }
    /// Beats per bar: the torso sway spans one bar (2 = the half-tempo sway, 3 = a
    /// waltz's bar of three).
    pub fn beats_per_bar(&self) -> u32 {
        self.beats_per_bar
    }
    /// How much deeper the dip on the first beat of each bar is (0.5 = 50 % deeper): the
    /// downbeat a waltzer marks with the "down" of down-up-up.
    pub fn accent(&self) -> f64 {
        self.accent
    }
    /// How much of the arms' pump moves on the half beats (the "and" counts) instead of
    /// the beats, in [0, 1]: 0 pumps on every beat only, 1 hits every half beat equally
    /// (the eighth-note arm hits of street dance over a bounce on the beat).
    pub fn hits(&self) -> f64 {
        self.hits
    }
    /// Standard deviation of the per-frame rotation jitter, radians.
    pub fn noise(&self) -> f64 {
        self.noise
    }
    /// Seed of the beat and drift phases and of the jitter.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// Parameters of [`dancer`] (unchecked): setters that cannot fail, [`DancerParams::check`]
/// the one check (the convention of [`onbeat_params::ParamGuard`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DancerParams(ValidDancerParams);

impl DancerParams {
    /// The defaults.
    pub fn new() -> Self {
        Self::default()
    }
    /// Checks every parameter (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidDancerParams, SampleError> {
        ParamGuard::check(self)
    }
    onbeat_params::plain_setters!(
        wrapped;
        seed: u64,
        fps: f64,
        seconds: f64,
        bpm: f64,
        drift: f64,
        drift_period: f64,
        depth: f64,
        sway: f64,
        beats_per_bar: u32,
        accent: f64,
        hits: f64,
        noise: f64,
    );
}

impl ParamGuard for DancerParams {
    type Checked = ValidDancerParams;
    type Error = SampleError;

    /// Checks: fps in (0, 1000], at least 2 frames, bpm in [20, 400], drift in
    /// [0, 0.5] (beyond that the tempo could stall), a positive drift period, a dip in
    /// [0, 0.4] m (what the bent legs can reach), sway in [0, 1] rad, 1-12 beats per
    /// bar, an accent in [0, 1] (with the dip, still within 0.4 m), hits in [0, 1],
    /// noise in [0, 0.5].
    fn check_ref(&self) -> Result<&ValidDancerParams, SampleError> {
        let p = &self.0;
        check_clip(p.fps, p.seconds, p.bpm)?;
        check_range("drift", p.drift, 0.0, 0.5, "in [0, 0.5]")?;
        check_range(
            "drift_period",
            p.drift_period,
            1e-3,
            1e6,
            "in [0.001, 1e6] s",
        )?;
        check_range("depth", p.depth, 0.0, 0.4, "in [0, 0.4] metres")?;
        check_range("sway", p.sway, 0.0, 1.0, "in [0, 1] radians")?;
        check_range(
            "beats_per_bar",
            f64::from(p.beats_per_bar),
            1.0,
            12.0,
            "in 1..=12",
        )?;
        check_range("accent", p.accent, 0.0, 1.0, "in [0, 1]")?;
        check_range(
            "depth * (1 + accent)",
            p.depth * (1.0 + p.accent),
            0.0,
            0.4,
            "at most 0.4 metres",
        )?;
        check_range("hits", p.hits, 0.0, 1.0, "in [0, 1]")?;
        check_range("noise", p.noise, 0.0, 0.5, "in [0, 0.5] radians")?;
        Ok(p)
    }

    fn check(self) -> Result<ValidDancerParams, SampleError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

/// The seeded phases of the beat (`theta0`) and of the drift (`psi`).
fn phases(params: &ValidDancerParams) -> (f64, f64, Jitter) {
    let mut jitter = Jitter::new(params.seed, params.noise);
    let theta0 = TAU * jitter.unit();
    let psi = TAU * jitter.unit();
    (theta0, psi, jitter)
}

/// Beat phase at `t` seconds (see the module documentation).
fn beat_phase(params: &ValidDancerParams, theta0: f64, psi: f64, t: f64) -> f64 {
    let f0 = params.bpm / 60.0;
    let w = TAU / params.drift_period;
    theta0 + TAU * f0 * (t + params.drift / w * (psi.cos() - (w * t + psi).cos()))
}

/// A sharp bump of the beat phase: 1 on the beat, 0 half-way between beats, flat (zero
/// velocity) at both, so the lowest point of each dip is exactly on the beat.
fn bump(theta: f64) -> f64 {
    ((1.0 + theta.cos()) / 2.0).powi(4)
}

/// A bouncing dancer at a slowly drifting tempo, standing in place, facing +Z.
/// Deterministic given the parameters (seed included).
pub fn dancer(params: &ValidDancerParams) -> Motion {
    let skeleton = human_skeleton();
    let (theta0, psi, mut jitter) = phases(params);
    let leg_len = (THIGH + SHIN) / 2.0;
    let poses = (0..params.frames())
        .map(|i| {
            let t = i as f64 / params.fps;
            let theta = beat_phase(params, theta0, psi, t);
            let bar = f64::from(params.beats_per_bar);
            // The downbeat (beat phase a multiple of one bar) dips deeper by `accent`.
            let b = bump(theta) * (1.0 + params.accent * bump(theta / bar));
            let sway = params.sway * (theta / bar).sin();
            // The arms pump on the beats and, by `hits`, on every half beat.
            let arm = (1.0 - params.hits) * b + params.hits * bump(2.0 * theta);
            let mut pose = rest_pose(&skeleton);

            // Dip with the feet planted: thigh forward by a, knee back by 2a, ankle
            // forward by a drops the hip by 2 L (1 - cos a) and keeps it over the foot.
            let drop = params.depth * b;
            let a = (1.0 - drop / (2.0 * leg_len)).clamp(-1.0, 1.0).acos();
            pose.translations[joint::HIPS] = Vector3::new(0.0, HIP_HEIGHT - drop, 0.0);
            pose.rotations[joint::HIPS] = ry(0.5 * sway);
            for (up, low, foot) in [
                (joint::LEFT_UP_LEG, joint::LEFT_LEG, joint::LEFT_FOOT),
                (joint::RIGHT_UP_LEG, joint::RIGHT_LEG, joint::RIGHT_FOOT),
            ] {
                pose.rotations[up] = ry(-0.5 * sway) * rx(-a);
                pose.rotations[low] = rx(2.0 * a);
                pose.rotations[foot] = rx(-a);
            }

            pose.rotations[joint::SPINE] = rz(0.5 * sway);
            pose.rotations[joint::CHEST] = ry(sway) * rx(0.15 * b);
            pose.rotations[joint::HEAD] = rx(0.2 * b);
            for (side, shoulder, upper, fore) in [
                (
                    1.0,
                    joint::LEFT_SHOULDER,
                    joint::LEFT_ARM,
                    joint::LEFT_FORE_ARM,
                ),
                (
                    -1.0,
                    joint::RIGHT_SHOULDER,
                    joint::RIGHT_ARM,
                    joint::RIGHT_FORE_ARM,
                ),
            ] {
                pose.rotations[shoulder] = rz(side * 0.1 * arm);
                pose.rotations[upper] = rz(side * (0.2 + 0.15 * arm)) * rx(-(0.3 + 0.6 * arm));
                pose.rotations[fore] = rx(-(0.7 + 0.7 * arm));
            }
            jitter.apply(&mut pose);
            pose
        })
        .collect();
    Motion {
        name: "dancer".to_string(),
        skeleton,
        fps: params.fps,
        up: Axis::Y,
        poses,
    }
}

/// The true beats of [`dancer`] as fractional frames, in the clip `[0, frames - 1]`:
/// the instants where the beat phase crosses a multiple of 2 pi (the bottom of each dip),
/// found by bisection on the monotone phase to 1e-9 frames.
pub fn dancer_beat_frames(params: &ValidDancerParams) -> Vec<f64> {
    let (theta0, psi, _) = phases(params);
    let end = (params.frames() - 1) as f64 / params.fps;
    let phase = |t: f64| beat_phase(params, theta0, psi, t);
    let first = (phase(0.0) / TAU).ceil() as i64;
    let last = (phase(end) / TAU).floor() as i64;
    (first..=last)
        .map(|k| {
            let target = TAU * k as f64;
            let (mut lo, mut hi) = (0.0, end);
            while (hi - lo) * params.fps > 1e-9 {
                let mid = 0.5 * (lo + hi);
                if phase(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi) * params.fps
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beats_follow_the_drifting_tempo() {
        let p = ValidDancerParams::default();
        let beats = dancer_beat_frames(&p);
        let period = p.fps() * 60.0 / p.bpm();
        // 20 s at 120 BPM: 40 beats, give or take one at the ends.
        assert!((39..=41).contains(&beats.len()), "{}", beats.len());
        for w in beats.windows(2) {
            let d = w[1] - w[0];
            // The interval stays within the drift band (a little slack for the
            // averaging over one interval).
            assert!(d > period / (1.0 + p.drift()) - 1e-6, "{d}");
            assert!(d < period / (1.0 - p.drift()) + 1e-6, "{d}");
        }
        // And it does drift: not every interval is the same.
        let min = beats
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::MAX, f64::min);
        let max = beats.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!(max - min > 0.02 * period, "{min} {max}");
    }

    #[test]
    fn hips_are_lowest_on_the_beats() {
        let p = DancerParams::new().drift(0.0).check().unwrap();
        let m = dancer(&p);
        let h: Vec<f64> = m
            .poses
            .iter()
            .map(|q| q.translations[joint::HIPS].y)
            .collect();
        for &b in &dancer_beat_frames(&p) {
            let i = b.round() as usize;
            if i == 0 || i + 1 >= h.len() {
                continue;
            }
            assert!(
                h[i] <= h[i - 1] && h[i] <= h[i + 1],
                "beat {b}: {:?}",
                &h[i - 1..=i + 1]
            );
            assert!(h[i] < HIP_HEIGHT - 0.5 * p.depth());
        }
    }

    #[test]
    fn builder_rejects_bad_values() {
        assert!(DancerParams::new().bpm(0.0).check().is_err());
        assert!(DancerParams::new().drift(0.9).check().is_err());
        assert!(DancerParams::new().seconds(f64::INFINITY).check().is_err());
        assert!(DancerParams::new().seconds(0.01).check().is_err());
        assert!(DancerParams::new().hits(1.5).check().is_err());
        assert!(DancerParams::new().hits(f64::NAN).check().is_err());
        assert!(DancerParams::new().check().is_ok());
    }

    /// The forearm's bend follows the arms' pump: with `hits` 1 it peaks on the half
    /// beats as on the beats, while the hips still dip on the beats only.
    #[test]
    fn hits_put_the_arms_on_the_half_beats() {
        let bend = |hits: f64| {
            let p = DancerParams::new().drift(0.0).hits(hits).check().unwrap();
            let m = dancer(&p);
            let beats = dancer_beat_frames(&p);
            let at = |f: f64| {
                let q = &m.poses[f.round() as usize].rotations[joint::LEFT_FORE_ARM];
                q.angle()
            };
            let (b, h) = (beats[5], 0.5 * (beats[5] + beats[6]));
            (at(b), at(h))
        };
        let (on, half) = bend(0.0);
        assert!(on > half + 0.5, "pump on the beat only: {on} {half}");
        let (on, half) = bend(1.0);
        assert!(on > 1.2 && half > 1.2, "on both: {on} {half}");
    }

    #[test]
    fn same_seed_same_motion_other_seed_other_phase() {
        let p = DancerParams::new().noise(0.01).seed(5).check().unwrap();
        assert_eq!(dancer(&p), dancer(&p));
        let q = DancerParams::new().noise(0.01).seed(6).check().unwrap();
        assert_ne!(dancer_beat_frames(&p)[0], dancer_beat_frames(&q)[0]);
    }
}
