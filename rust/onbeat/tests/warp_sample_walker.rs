//! Warp of the procedural walker (onbeat-samples) through an uneven time map: the ground
//! covered is kept and each foot is, at every output frame, where the target's foot is at
//! the mapped time, so a planted foot stays planted however the step is slowed.

use onbeat_motion::Motion;
use onbeat_retime::{warp_motion, Interpolation, TimeMap, ValidMotion, WarpParams};
use onbeat_samples::{joint, walker, WalkerParams};

/// Foot position of frame `f` (fractional) of `m`, by interpolating the FK positions.
fn foot_at(
    positions: &onbeat_motion::JointPositions,
    foot: usize,
    f: f64,
) -> nalgebra::Vector3<f64> {
    let n = positions.frames();
    let f = f.clamp(0.0, (n - 1) as f64);
    let i = f.floor() as usize;
    let j = (i + 1).min(n - 1);
    let u = f - i as f64;
    positions.frame(i)[foot] * (1.0 - u) + positions.frame(j)[foot] * u
}

fn warp(target: &Motion) -> (Motion, TimeMap) {
    let d = target.duration();
    // Slow to a third, then three times as fast, then back to normal speed.
    let pairs = [(0.5, 0.5), (1.0, 2.0), (2.5, 2.5), (d - 1.0, d - 1.0)];
    let map = TimeMap::new(&pairs, Interpolation::MonotoneCubic, d).unwrap();
    let out = warp_motion(
        ValidMotion::check(target).unwrap(),
        &map,
        &WarpParams::new(30.0, target.up.unit()).check().unwrap(),
    )
    .unwrap();
    (out, map)
}

#[test]
fn the_warped_walker_keeps_its_feet_and_its_ground() {
    let params = WalkerParams::new().frames(241).check().unwrap();
    let target = walker(&params);
    let (out, map) = warp(&target);
    let (tp, op) = (target.positions(), out.positions());
    let mut worst: f64 = 0.0;
    for k in 0..out.frames() {
        let f = map.target_time(k as f64 / out.fps) * target.fps;
        for foot in [
            joint::LEFT_FOOT,
            joint::RIGHT_FOOT,
            joint::LEFT_TOE,
            joint::RIGHT_TOE,
        ] {
            let expect = foot_at(&tp, foot, f);
            worst = worst.max((op.frame(k)[foot] - expect).norm());
        }
    }
    // Between two frames FK of slerped rotations and lerped positions differ by at most a
    // few millimetres for a walk at 30 fps; a sliding foot would be centimetres off.
    eprintln!("warped walker: worst foot offset from the target at the mapped time {worst:.5} m");
    assert!(
        worst < 0.005,
        "a foot is {worst} m from where the target's is"
    );

    let root = |m: &Motion, i: usize| m.poses[i].translations[joint::HIPS];
    let covered_target = root(&target, target.frames() - 1) - root(&target, 0);
    let covered_out = root(&out, out.frames() - 1) - root(&out, 0);
    assert!(covered_target.norm() > 5.0);
    assert!((covered_out - covered_target).norm() < 1e-9);
}
