//! Feature points of real CMU walks and jogs: about one per step, on the step.

mod common;

use common::{load_at_30, steps::reference_steps};
use onbeat_features::{FeatureParams, Preset};

/// Every feature point lies within `tol` frames of a reference step, and every reference
/// step at least `edge` frames inside the clip has a feature point within `tol` frames.
fn check(file: &str, preset: Preset, tol: usize) {
    let pos = load_at_30(file);
    let steps = reference_steps(&pos);
    let f = FeatureParams::preset(preset).extract(&pos).unwrap();
    println!("{file}: points {:?}, reference steps {steps:?}", f.points);
    for &v in &f.points {
        let d = steps.iter().map(|&s| s.abs_diff(v)).min().unwrap();
        assert!(
            d <= tol,
            "{file}: point {v} is {d} frames from a step {steps:?}"
        );
    }
    let edge = 4;
    for &s in steps
        .iter()
        .filter(|&&s| s >= edge && s + edge < pos.frames())
    {
        assert!(
            f.points.iter().any(|&v| v.abs_diff(s) <= tol),
            "{file}: step {s} has no point in {:?}",
            f.points
        );
    }
    // About one point per step, not two.
    for w in f.points.windows(2) {
        let gap = w[1] - w[0];
        let min_step = steps.windows(2).map(|s| s[1] - s[0]).min().unwrap();
        assert!(
            gap * 3 >= min_step * 2,
            "{file}: points {w:?} too close for steps {steps:?}"
        );
    }
}

#[test]
fn walk_02_01_one_point_per_step() {
    check("02_01.amc", Preset::Walk, 3);
}

#[test]
fn jog_35_18_one_point_per_step() {
    check("35_18.amc", Preset::Run, 3);
}

#[test]
fn jog_02_03_one_point_per_step() {
    check("02_03.amc", Preset::Run, 3);
}

#[test]
fn walk_35_01_double_minima_are_filtered() {
    // Raw minima come in pairs 3-4 frames apart here; the separation filter keeps one.
    check("35_01.amc", Preset::Walk, 3);
    let pos = load_at_30("35_01.amc");
    let raw = FeatureParams::preset(Preset::Walk)
        .with_min_separation(0.0)
        .with_min_prominence(0.0)
        .extract(&pos)
        .unwrap();
    let filtered = FeatureParams::preset(Preset::Walk).extract(&pos).unwrap();
    assert!(raw.points.len() > filtered.points.len());
}

#[test]
fn start_walk_stop_131_01_jitter_is_filtered() {
    // Standing stretches at both ends give many jitter minima without the filters.
    let pos = load_at_30("131_01.bvh");
    let raw = FeatureParams::preset(Preset::Walk)
        .with_min_separation(0.0)
        .with_min_prominence(0.0)
        .extract(&pos)
        .unwrap();
    let f = FeatureParams::preset(Preset::Walk).extract(&pos).unwrap();
    println!(
        "131_01: {} raw minima, {} points {:?}",
        raw.points.len(),
        f.points.len(),
        f.points
    );
    assert!(f.points.len() * 2 < raw.points.len());
    // The last 40 frames are standing still: at most one key moment there.
    let tail = f.points.iter().filter(|&&v| v + 40 >= pos.frames()).count();
    assert!(tail <= 1, "{:?}", f.points);
}
