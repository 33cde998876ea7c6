//! Bad input gives clear errors, never a panic.

mod common;

use common::dancer;
use nalgebra::Vector3;
use onbeat_motion::{Axis, JointPositions, PositionsError};
use onbeat_rhythm::{RhythmError, RhythmParams};

#[test]
fn clip_shorter_than_one_window() {
    let (pos, _) = dancer(120.0, 0.0, 1.5, 30.0, 0.0, 1); // 45 frames < 60
    let err = RhythmParams::new().extract(&pos).unwrap_err();
    assert!(
        matches!(
            err,
            RhythmError::TooShort {
                frames: 45,
                window: 60,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("45 frames"), "{err}");
}

#[test]
fn constant_motion_has_no_extrema() {
    let pos = JointPositions {
        fps: 30.0,
        up: Axis::Y,
        root: 0,
        names: vec!["hips".into(), "head".into()],
        data: (0..200)
            .flat_map(|i| {
                // Travelling without moving: the horizontal root motion is removed.
                let x = i as f64 * 0.01;
                [Vector3::new(x, 1.0, 0.3), Vector3::new(x, 1.7, 0.3)]
            })
            .collect(),
    };
    let err = RhythmParams::new().extract(&pos).unwrap_err();
    assert!(
        matches!(err, RhythmError::NoExtrema { frames: 200 }),
        "{err}"
    );
}

#[test]
fn nan_is_rejected_with_frame_and_joint() {
    let (mut pos, _) = dancer(120.0, 0.0, 10.0, 30.0, 0.0, 1);
    let j = pos.joints();
    pos.data[17 * j + 4].y = f64::NAN;
    let err = RhythmParams::new().extract(&pos).unwrap_err();
    assert!(
        matches!(
            &err,
            RhythmError::Positions(PositionsError::NonFinite {
                frame: 17,
                joint: 4,
                name,
                value,
            }) if name == "lhand" && value[1].is_nan()
        ),
        "{err}"
    );
    assert!(err.to_string().contains("frame 17") && err.to_string().contains("lhand"));
    pos.data[17 * j + 4].y = f64::INFINITY;
    assert!(matches!(
        RhythmParams::new().extract(&pos),
        Err(RhythmError::Positions(PositionsError::NonFinite { .. }))
    ));
}

#[test]
fn bad_parameters_are_named() {
    let (pos, _) = dancer(120.0, 0.0, 10.0, 30.0, 0.0, 1);
    let cases = [
        (RhythmParams::new().window(2), "window"),
        (RhythmParams::new().tempo_range(150.0, 100.0), "tempo_range"),
        (
            RhythmParams::new().tempo_range(f64::NAN, 100.0),
            "tempo_range",
        ),
        (RhythmParams::new().tempo_range(0.0, 100.0), "tempo_range"),
        (RhythmParams::new().tightness(-1.0), "tightness"),
        (RhythmParams::new().tempo_prior(120.0, 0.0), "tempo_prior"),
    ];
    for (params, name) in cases {
        match params.extract(&pos) {
            Err(RhythmError::BadParam { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: expected BadParam, got {other:?}"),
        }
    }
}

#[test]
fn bad_frame_rate_and_malformed_positions() {
    let (mut pos, _) = dancer(120.0, 0.0, 10.0, 30.0, 0.0, 1);
    pos.fps = 0.0;
    assert!(matches!(
        RhythmParams::new().extract(&pos),
        Err(RhythmError::Positions(PositionsError::BadFps { .. }))
    ));
    pos.fps = 30.0;
    pos.data.pop();
    assert!(matches!(
        RhythmParams::new().extract(&pos),
        Err(RhythmError::Positions(PositionsError::Malformed(_)))
    ));
    let empty = JointPositions {
        fps: 30.0,
        up: Axis::Y,
        root: 0,
        names: vec![],
        data: vec![],
    };
    assert!(matches!(
        RhythmParams::new().extract(&empty),
        Err(RhythmError::Positions(PositionsError::Malformed(_)))
    ));
}

#[test]
fn window_parameter_is_used() {
    let (pos, _) = dancer(150.0, 0.0, 3.0, 30.0, 0.002, 1); // 90 frames
    let r = RhythmParams::new()
        .window(40)
        .extract(&pos)
        .expect("40-frame window");
    assert_eq!(r.window, 40);
    let err = RhythmParams::new().window(120).extract(&pos).unwrap_err();
    assert!(
        matches!(
            err,
            RhythmError::TooShort {
                frames: 90,
                window: 120,
                ..
            }
        ),
        "{err}"
    );
}
