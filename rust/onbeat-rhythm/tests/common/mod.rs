//! Test helpers: a procedural dancer with a known, drifting tempo, and the CMU clips.
#![allow(dead_code)]

use std::f64::consts::PI;

use nalgebra::Vector3;
use onbeat_motion::{Axis, JointPositions};

/// A dancer bouncing at `bpm` (drifting by +-`drift` of it over 8 s): hips lowest on every
/// beat, arms swinging to their extremes on the beats, feet stepping alternately with a
/// contact on every beat, plus seeded Gaussian noise of `noise` metres. Returns the
/// positions (Y up, metres) and the true beat times in frames.
pub fn dancer(
    bpm: f64,
    drift: f64,
    seconds: f64,
    fps: f64,
    noise: f64,
    seed: u64,
) -> (JointPositions, Vec<f64>) {
    let frames = (seconds * fps).round() as usize;
    let names = [
        "hips",
        "spine",
        "head",
        "lshoulder",
        "lhand",
        "rshoulder",
        "rhand",
        "lknee",
        "lfoot",
        "rknee",
        "rfoot",
    ];
    let mut rng = Gauss::new(seed);
    let mut data = Vec::with_capacity(frames * names.len());
    let mut phase = 0.0;
    let mut beats = Vec::new();
    for i in 0..frames {
        let t = i as f64 / fps;
        if i > 0 {
            let prev = phase;
            let tempo = bpm * (1.0 + drift * (2.0 * PI * t / 8.0).sin());
            phase += tempo / 60.0 / fps;
            // A beat at each integer phase crossing, by linear interpolation.
            if phase.floor() > prev.floor() {
                let k = phase.floor();
                beats.push(i as f64 - 1.0 + (k - prev) / (phase - prev));
            }
        } else {
            beats.push(0.0);
        }
        let bounce = 0.05 * (1.0 + (2.0 * PI * phase).cos()) / 2.0;
        let hip = Vector3::new(0.3 * t, 1.0 - bounce, 0.1 * t); // travels: removed by analysis
        let swing = -0.25 * (PI * phase).cos();
        let lift_l = 0.12 * (PI * phase).sin().max(0.0);
        let lift_r = 0.12 * (-(PI * phase).sin()).max(0.0);
        let step = 0.1 * (PI * phase).cos();
        let rel = [
            Vector3::zeros(),
            Vector3::new(0.0, 0.3, 0.0),
            Vector3::new(0.0, 0.7, 0.0),
            Vector3::new(-0.2, 0.5, 0.0),
            Vector3::new(-0.3, 0.2, swing),
            Vector3::new(0.2, 0.5, 0.0),
            Vector3::new(0.3, 0.2, -swing),
            Vector3::new(-0.1, -0.5 + lift_l * 0.5, step * 0.5),
            Vector3::new(-0.1, -1.0 + bounce + lift_l, step),
            Vector3::new(0.1, -0.5 + lift_r * 0.5, -step * 0.5),
            Vector3::new(0.1, -1.0 + bounce + lift_r, -step),
        ];
        for r in rel {
            let n = Vector3::new(rng.next(), rng.next(), rng.next()) * noise;
            data.push(hip + r + n);
        }
    }
    let pos = JointPositions {
        fps,
        up: Axis::Y,
        root: 0,
        names: names.iter().map(|s| s.to_string()).collect(),
        data,
    };
    (pos, beats)
}

/// Seeded standard normal numbers (SplitMix64 + Box-Muller): tests need no RNG crate.
pub struct Gauss(u64);

impl Gauss {
    pub fn new(seed: u64) -> Self {
        Gauss(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    pub fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// A CMU clip (true rate and skeleton from onbeat-testdata) at the 30 fps analysis rate.
pub fn cmu_positions(file: &str) -> JointPositions {
    onbeat_testdata::cmu::positions(file, onbeat_testdata::ANALYSIS_FPS)
        .unwrap_or_else(|e| panic!("cannot load {e}"))
}

/// The fraction of `beats` (analysis frames) within 1.5 frames of a true beat (`truth`,
/// fractional frames): the tests' measure of beat placement.
pub fn fraction_near(beats: &[usize], truth: &[f64]) -> f64 {
    let near = beats
        .iter()
        .filter(|&&b| truth.iter().any(|&t| (b as f64 - t).abs() <= 1.5))
        .count();
    near as f64 / beats.len() as f64
}
