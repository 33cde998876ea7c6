//! The samples through forward kinematics: the properties their answers rely on.

use onbeat_motion::JointPositions;
use onbeat_samples::{
    dancer, dancer_beat_frames, joint, walker, walker_step_frames, DancerParams, ValidWalkerParams,
    WalkerParams,
};

/// Sum over joints of the root-relative displacement between frames `a` and `b`.
fn relative_motion(p: &JointPositions, a: usize, b: usize) -> f64 {
    let rel = p.relative_to_root();
    rel.frame(a)
        .iter()
        .zip(rel.frame(b))
        .map(|(x, y)| (x - y).norm())
        .sum()
}

#[test]
fn walker_is_still_relative_to_the_root_at_its_step_moments() {
    // An integer step period puts the key moments on frames 8, 24, ...
    let params = WalkerParams::new()
        .frames(160)
        .step_period(16.0)
        .check()
        .unwrap();
    let pos = walker(&params).positions();
    let typical: f64 = (1..pos.frames())
        .map(|i| relative_motion(&pos, i - 1, i))
        .sum::<f64>()
        / 159.0;
    for t in walker_step_frames(&params) {
        let i = t as usize;
        if i == 0 || i + 1 >= pos.frames() {
            continue;
        }
        // At a stationary point the motion over one frame is second order: far below the
        // clip's mean, and below that of the frames a quarter step away.
        let here = relative_motion(&pos, i, i + 1).max(relative_motion(&pos, i - 1, i));
        let quarter = relative_motion(&pos, i + 4, i + 5);
        println!("step {t}: {here:.4} vs mean {typical:.4}, quarter step on {quarter:.4}");
        assert!(here < 0.3 * typical, "step {t}: {here} vs {typical}");
        assert!(here < 0.3 * quarter, "step {t}: {here} vs {quarter}");
    }
}

#[test]
fn walker_is_human_sized_upright_and_steps_forward() {
    let params = ValidWalkerParams::default();
    let pos = walker(&params).positions();
    let head = joint::HEAD;
    let (lt, rt) = (joint::LEFT_TOE, joint::RIGHT_TOE);
    for i in 0..pos.frames() {
        let f = pos.frame(i);
        assert!(f[head].y > 1.4 && f[head].y < 1.8, "head at {}", f[head].y);
        // Toes stay near the ground (no flying, no sinking deep).
        for toe in [lt, rt] {
            assert!(f[toe].y > -0.1 && f[toe].y < 0.35, "toe at {}", f[toe].y);
        }
    }
    // At a left step the left foot is ahead of the right, at a right step behind.
    let steps = walker_step_frames(&params);
    for (k, t) in steps.iter().enumerate() {
        let f = pos.frame(t.round() as usize);
        let ahead = f[joint::LEFT_FOOT].z - f[joint::RIGHT_FOOT].z;
        let expect = if k % 2 == 0 { 1.0 } else { -1.0 };
        assert!(
            ahead * expect > 0.3 * params.stride() / 2.0,
            "step {k}: {ahead}"
        );
    }
}

#[test]
fn dancer_feet_stay_planted_and_hips_dip_on_the_beats() {
    let params = DancerParams::new().seconds(8.0).check().unwrap();
    let pos = dancer(&params).positions();
    let first = pos.frame(0).to_vec();
    for i in 0..pos.frames() {
        let f = pos.frame(i);
        for foot in [joint::LEFT_FOOT, joint::RIGHT_FOOT] {
            let drift = (f[foot] - first[foot]).norm();
            // The sway twists the legs slightly; the feet move by millimetres.
            assert!(drift < 0.03, "frame {i}: foot moved {drift}");
        }
    }
    let hips: Vec<f64> = (0..pos.frames())
        .map(|i| pos.frame(i)[joint::HIPS].y)
        .collect();
    let top = hips.iter().cloned().fold(f64::MIN, f64::max);
    for b in dancer_beat_frames(&params) {
        let i = b.round() as usize;
        assert!(
            hips[i] < top - 0.8 * params.depth(),
            "beat {b}: hips {}",
            hips[i]
        );
    }
}

#[test]
fn hands_accent_the_beat() {
    let params = DancerParams::new().seconds(8.0).sway(0.0).check().unwrap();
    let pos = dancer(&params).positions().relative_to_root();
    let beats = dancer_beat_frames(&params);
    // Hands are higher (relative to the hips) on the beat than half-way between beats.
    for w in beats.windows(2) {
        let on = pos.frame(w[0].round() as usize)[joint::LEFT_HAND].y;
        let off = pos.frame(((w[0] + w[1]) / 2.0).round() as usize)[joint::LEFT_HAND].y;
        assert!(on > off + 0.05, "beat {}: {on} vs {off}", w[0]);
    }
}

#[test]
fn samples_survive_a_bvh_round_trip() {
    use onbeat_motion::{parse_bvh, write_bvh, LoadOptions};
    let w = WalkerParams::new()
        .frames(40)
        .noise(0.01)
        .seed(3)
        .check()
        .unwrap();
    let d = DancerParams::new().seconds(2.0).check().unwrap();
    for motion in [walker(&w), dancer(&d)] {
        motion.validate().unwrap();
        let mut bytes = Vec::new();
        write_bvh(&motion, &mut bytes).unwrap();
        let back = parse_bvh(&bytes, "sample.bvh", &LoadOptions::default()).unwrap();
        assert_eq!(back.frames(), motion.frames());
        assert!((back.fps - motion.fps).abs() < 1e-6 * motion.fps);
        let (a, b) = (motion.positions(), back.positions());
        let worst = a
            .data
            .iter()
            .zip(&b.data)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max);
        // The writer rounds angles and positions to a few decimals.
        assert!(worst < 1e-3, "{}: worst joint error {worst} m", motion.name);
    }
}
