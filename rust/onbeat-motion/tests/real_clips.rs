//! Every CMU clip of the shared data directory loads, keeps rigid bones, and stands up.

mod common;

use onbeat_motion::{Axis, Motion};

fn all_clips() -> Vec<Motion> {
    let mut paths = common::clips("bvh");
    paths.extend(common::clips("amc"));
    assert!(
        paths.len() >= 30,
        "expected the CMU clips, found {}",
        paths.len()
    );
    paths.iter().map(|p| common::load_path(p)).collect()
}

/// Distance between each joint and its parent stays constant over all frames.
fn assert_rigid(m: &Motion) {
    let pos = m.positions();
    let nj = pos.joints();
    for (j, joint) in m.skeleton.joints.iter().enumerate() {
        let Some(p) = joint.parent else { continue };
        // With position channels on a non-root joint the length may change by design.
        if m.skeleton.joints[j]
            .channels
            .iter()
            .any(|c| !c.is_rotation())
        {
            continue;
        }
        let len0 = (pos.data[j] - pos.data[p]).norm();
        for f in 0..pos.frames() {
            let len = (pos.data[f * nj + j] - pos.data[f * nj + p]).norm();
            assert!(
                (len - len0).abs() <= 1e-9 * len0.max(1.0),
                "{}: joint {} frame {f}: length {len} vs {len0}",
                m.name,
                joint.name
            );
        }
    }
}

fn lowest_foot_and_head(m: &Motion) -> (Vec<usize>, Vec<usize>) {
    let find = |words: &[&str]| -> Vec<usize> {
        m.skeleton
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| {
                let n = j.name.to_ascii_lowercase();
                words.iter().any(|w| n.contains(w)) && !n.contains("end")
            })
            .map(|(i, _)| i)
            .collect()
    };
    (find(&["foot", "ankle", "toe"]), find(&["head"]))
}

#[test]
fn every_clip_loads_validates_and_has_rigid_bones() {
    let clips = all_clips();
    for m in &clips {
        m.validate().unwrap_or_else(|e| panic!("{e}"));
        assert!(m.frames() > 50, "{}: {} frames", m.name, m.frames());
        assert!(
            m.skeleton.len() >= 20,
            "{}: {} joints",
            m.name,
            m.skeleton.len()
        );
        assert_rigid(m);
    }
}

#[test]
fn frame_counts_and_rates_match_the_sources() {
    // Counts from SOURCES.md; BVH rates from their Frame Time headers (snapped), AMC 120.
    for (name, frames, fps) in [
        ("002_01.bvh", 171, 60.0),
        ("131_01.bvh", 994, 120.0),
        ("60_10_scaled.bvh", 1197, 120.0),
        ("02_01.amc", 343, 120.0),
        ("lambada.amc", 2180, 120.0),
        ("charleston1.amc", 506, 120.0),
    ] {
        let m = common::load_clip(name);
        assert_eq!(m.frames(), frames, "{name}");
        assert_eq!(m.fps, fps, "{name}");
    }
    let m = common::load_clip("60_10_scaled.bvh");
    assert_eq!(m.skeleton.len(), 43); // 42 joints below the root
    let channels: usize = m.skeleton.joints.iter().map(|j| j.channels.len()).sum();
    assert_eq!(channels, 132);
}

#[test]
fn up_axis_is_detected_and_skeletons_stand_upright() {
    for m in all_clips() {
        // All of these are Y-up in world space, 002_* included: its rig is Z-up at rest
        // but every frame rotates the root by -90 degrees about X (see below).
        assert_eq!(m.up, Axis::Y, "{}", m.name);
        let (feet, heads) = lowest_foot_and_head(&m);
        assert!(!feet.is_empty() && !heads.is_empty(), "{}", m.name);
        let pos = m.positions();
        let up = m.up.index();
        let upright = (0..pos.frames())
            .filter(|&f| {
                let fr = pos.frame(f);
                let head = heads
                    .iter()
                    .map(|&j| fr[j][up])
                    .fold(f64::NEG_INFINITY, f64::max);
                let foot = feet
                    .iter()
                    .map(|&j| fr[j][up])
                    .fold(f64::INFINITY, f64::min);
                head > foot
            })
            .count();
        assert!(
            upright as f64 >= 0.9 * pos.frames() as f64,
            "{}: head above feet in only {upright} of {} frames",
            m.name,
            pos.frames()
        );
    }
}

#[test]
fn z_up_data_is_detected() {
    // (002_01.bvh is no example: its OFFSETs put the hips 105 cm up Z, but its bone
    // frames are rolled so that the legs run along +Y at rest, and every frame rotates the
    // root -90 degrees about X: FK gives a Y-up figure. Detection works on FK frames.)
    // A Y-up clip turned Z-up (root rotated +90 degrees about X) is detected as such.
    let mut turned = common::load_clip("60_10_scaled.bvh");
    let turn = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::x_axis(),
        std::f64::consts::FRAC_PI_2,
    );
    for p in &mut turned.poses {
        p.translations[0] = turn * p.translations[0];
        p.rotations[0] = turn * p.rotations[0];
    }
    assert_eq!(onbeat_motion::detect_up(&turned), Axis::Z);
}

#[test]
fn up_override_wins_over_detection() {
    let path = common::data_dir().join("002_01.bvh");
    let opts = onbeat_motion::LoadOptions {
        up: Some(Axis::Y),
        ..Default::default()
    };
    assert_eq!(onbeat_motion::load(&path, &opts).unwrap().up, Axis::Y);
    let opts = onbeat_motion::LoadOptions {
        input_fps: Some(60.0),
        ..Default::default()
    };
    let salsa = onbeat_motion::load(&common::data_dir().join("60_10_scaled.bvh"), &opts).unwrap();
    assert_eq!(salsa.fps, 60.0);
}

#[test]
fn asf_is_found_beside_the_amc_or_reported() {
    let dir = common::data_dir();
    let c = onbeat_motion::find_asf(&dir.join("charleston1.amc"), None).unwrap();
    assert_eq!(c.file_name().unwrap(), "charleston.asf");
    let c = onbeat_motion::find_asf(&dir.join("02_01.amc"), None).unwrap();
    assert_eq!(c.file_name().unwrap(), "02.asf");
    let c = onbeat_motion::find_asf(&dir.join("lambada.amc"), None).unwrap();
    assert_eq!(c.file_name().unwrap(), "lambada.asf");
    let err = onbeat_motion::find_asf(&dir.join("77_01.amc"), None).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("77_01.asf") && msg.contains("77.asf"), "{msg}");
    // An explicit skeleton is used as given: subject 93's skeleton for charleston.
    let opts = onbeat_motion::LoadOptions {
        asf: Some(dir.join("93.asf")),
        ..Default::default()
    };
    let m = onbeat_motion::load(&dir.join("charleston1.amc"), &opts).unwrap();
    let default = common::load_clip("charleston1.amc");
    assert!(common::max_position_diff(&m, &default) < 1e-9);
}

#[test]
fn every_asf_parses_with_its_bones_and_units() {
    for path in common::clips("asf") {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let asf = onbeat_motion::parse_asf(&std::fs::read(&path).unwrap(), &name)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(asf.bones.len(), 30, "{name}");
        assert_eq!(asf.length_unit, 0.45, "{name}");
        assert!(asf.degrees);
        let femur = &asf.bones[asf.find("lfemur").unwrap()];
        assert_eq!(femur.dofs.len(), 3);
        assert_eq!(femur.limits.len(), 3);
        assert!(
            (femur.limits[0].0 + 160f64.to_radians()).abs() < 1e-12,
            "{name}"
        );
        assert!((femur.direction.norm() - 1.0).abs() < 1e-6);
        // Parents come first.
        for (i, b) in asf.bones.iter().enumerate() {
            assert!(b.parent.is_none_or(|p| p < i), "{name}: {}", b.name);
        }
    }
}
