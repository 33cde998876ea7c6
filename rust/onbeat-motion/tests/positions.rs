//! Checked joint positions: what the check refuses (named), resampling, and the bound on
//! a resampling's size.

use nalgebra::Vector3;
use onbeat_motion::{resampled_frames, JointPositions, PositionsError, MAX_FRAMES};

fn two_joints(fps: f64, frames: usize) -> JointPositions {
    onbeat_testdata::two_joint_line(fps, frames, ["hip", "hand"])
}

#[test]
fn bad_positions_are_named() {
    let mut p = two_joints(30.0, 10);
    p.data[7].y = f64::NAN;
    let e = p.check().unwrap_err();
    assert!(
        matches!(&e, PositionsError::NonFinite { frame: 3, joint: 1, name, .. } if name == "hand"),
        "{e}"
    );
    assert!(e.to_string().contains("frame 3") && e.to_string().contains("hand"));
    let mut p = two_joints(30.0, 10);
    p.data.pop();
    assert!(matches!(p.check(), Err(PositionsError::Malformed(_))));
    let mut p = two_joints(30.0, 10);
    p.data.clear();
    assert!(matches!(p.check(), Err(PositionsError::Malformed(_))));
    let mut p = two_joints(30.0, 10);
    p.root = 2;
    assert!(matches!(p.check(), Err(PositionsError::Malformed(_))));
    let p = two_joints(0.0, 10);
    assert_eq!(p.check(), Err(PositionsError::BadFps { fps: 0.0 }));
}

#[test]
fn resampling_keeps_the_timeline() {
    let p = two_joints(120.0, 121).check().unwrap();
    let q = p.at_rate(30.0).unwrap();
    assert_eq!(q.frames(), 31);
    for k in 0..31 {
        let t = k as f64 / 30.0;
        assert!((q.frame(k)[1] - Vector3::new(t, 1.0, 2.0 * t)).norm() < 1e-12);
    }
    assert_eq!(q.at_rate(30.0).unwrap(), q);
}

/// The binding's fuzzer found `features(positions, fps=1e9)` aborting the process on
/// a huge allocation (replay indices 36896 and 48373): now an error naming the rates.
#[test]
fn a_rate_that_would_make_too_many_frames_is_refused() {
    let p = two_joints(60.0, 61).check().unwrap();
    let msg = p.at_rate(1e9).unwrap_err().to_string();
    assert!(
        msg.contains("1000000000 fps") && msg.contains("61 frames at 60 fps"),
        "{msg}"
    );
    assert!(p.at_rate(f64::INFINITY).is_err());
    assert!(p.at_rate(0.0).is_err());
    // The largest allowed output is still made.
    assert_eq!(resampled_frames(61, 60.0, 1000.0).unwrap(), 1001);
    assert!(resampled_frames(3, 1.0, MAX_FRAMES as f64).is_err());
    assert_eq!(
        resampled_frames(3, 1.0, (MAX_FRAMES / 2 - 1) as f64).unwrap(),
        MAX_FRAMES - 1
    );
}
