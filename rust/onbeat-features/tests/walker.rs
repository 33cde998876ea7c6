//! Feature points of the procedural walker sit at its known step phase.

use onbeat_features::{FeatureParams, Preset};
use onbeat_samples::{walker, walker_step_frames, ValidWalkerParams, WalkerParams};
use onbeat_testdata::with_floor_root;

/// Every feature point within `tol` frames of a step key moment (steps just outside the
/// clip included, as `step_period * (k + 1/2)` for any integer `k`), no two points on one
/// step, and every step at least 2 frames inside the clip with its point.
fn check(params: &ValidWalkerParams, preset: Preset, tol: f64) {
    let pos = walker(params).positions();
    let f = FeatureParams::preset(preset).extract(&pos).unwrap();
    let period = params.step_period();
    let last = (params.frames() - 1) as f64;
    let mut seen = Vec::new();
    for &v in &f.points {
        let k = (v as f64 / period - 0.5).round();
        let t = period * (k + 0.5);
        assert!(
            (v as f64 - t).abs() <= tol,
            "{preset}: point {v}, nearest step {t}"
        );
        assert!(
            !seen.contains(&k),
            "{preset}: two points on step {t}: {:?}",
            f.points
        );
        seen.push(k);
    }
    for t in walker_step_frames(params) {
        if t < 2.0 || t > last - 2.0 {
            continue;
        }
        assert!(
            f.points.iter().any(|&v| (v as f64 - t).abs() <= tol),
            "{preset}: step {t} has no point in {:?}",
            f.points
        );
    }
}

#[test]
fn points_on_the_step_phase_without_noise() {
    for period in [12.0, 15.5, 16.0, 18.25] {
        let p = WalkerParams::new()
            .frames(200)
            .step_period(period)
            .check()
            .unwrap();
        // The nearest frame: half a frame at most.
        check(&p, Preset::Walk, 0.5 + 1e-9);
        check(&p, Preset::Run, 0.5 + 1e-9);
    }
}

#[test]
fn points_on_the_step_phase_with_noise() {
    for seed in 0..4 {
        let p = WalkerParams::new()
            .frames(240)
            .step_period(16.5)
            .noise(0.005)
            .seed(seed)
            .check()
            .unwrap();
        check(&p, Preset::Walk, 2.0);
    }
}

#[test]
fn at_sixty_fps_the_phase_holds_in_frames() {
    let p = WalkerParams::new()
        .fps(60.0)
        .frames(300)
        .step_period(33.0)
        .check()
        .unwrap();
    check(&p, Preset::Walk, 0.5 + 1e-9);
}

/// A game rig's root left at the origin under the walking body (Unreal's mannequin
/// without root motion): the root is left out and the hips take its place, so the
/// feature points are those of the walker with its hips as the root. Relative to the
/// static root the walk's travel counted as effort on every joint.
#[test]
fn a_root_left_on_the_floor_changes_no_feature_point() {
    let p = WalkerParams::new()
        .frames(240)
        .step_period(16.5)
        .check()
        .unwrap();
    let pos = walker(&p).positions();
    let floor_rooted = with_floor_root(&pos, false);
    for preset in [Preset::Walk, Preset::Run] {
        let own = FeatureParams::preset(preset).extract(&pos).unwrap();
        let other = FeatureParams::preset(preset)
            .extract(&floor_rooted)
            .unwrap();
        assert_eq!(other.points, own.points, "{preset}");
    }
}
