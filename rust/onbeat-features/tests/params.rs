//! Presets, weight validation and the errors of extraction.

use nalgebra::Vector3;
use onbeat_features::{FeatureError, FeatureParams, Preset};
use onbeat_motion::{Axis, JointPositions, PositionsError};

fn positions(frames: usize, f: impl Fn(usize) -> [Vector3<f64>; 2]) -> JointPositions {
    JointPositions {
        fps: 30.0,
        up: Axis::Y,
        root: 0,
        names: vec!["Hips".into(), "Hand".into()],
        data: (0..frames).flat_map(f).collect(),
    }
}

/// A hand circling the root with a speed that dips twice per turn.
fn swinging(frames: usize) -> JointPositions {
    positions(frames, |i| {
        let t = i as f64 / 10.0;
        let a = (t * std::f64::consts::PI).sin();
        [
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(a.sin(), 1.0 - a.cos(), 0.2),
        ]
    })
}

#[test]
fn presets_parse_and_print() {
    for p in Preset::ALL {
        assert_eq!(p.to_string().parse::<Preset>().unwrap(), p);
    }
    assert_eq!(" Jog ".parse::<Preset>().unwrap(), Preset::Run);
    let err = "salsa".parse::<Preset>().unwrap_err();
    assert!(err.to_string().contains("salsa"), "{err}");
}

#[test]
fn preset_weights_are_valid_and_as_documented() {
    for p in Preset::ALL {
        let w = FeatureParams::preset(p).weights_of();
        assert!(FeatureParams::weights(w).check().is_ok(), "{p}: {w:?}");
    }
    let walk = FeatureParams::preset(Preset::Walk).weights_of();
    let run = FeatureParams::preset(Preset::Run).weights_of();
    let dance = FeatureParams::preset(Preset::Dance).weights_of();
    assert!(walk[0] > run[0], "a walk has the larger a1");
    assert!(run[2] > walk[2], "a jog has more a3");
    assert!(dance[0] > 0.5, "dance a1 above 0.5");
}

#[test]
fn weights_are_validated() {
    assert!(FeatureParams::weights([0.2, 0.3, 0.5]).check().is_ok());
    assert!(FeatureParams::weights([1.0, 0.0, 0.0]).check().is_ok());
    // Within the 1e-6 tolerance.
    assert!(FeatureParams::weights([0.3333333, 0.3333333, 0.3333333])
        .check()
        .is_ok());
    for bad in [
        [0.5, 0.5, 0.5],
        [1.2, -0.1, -0.1],
        [f64::NAN, 0.5, 0.5],
        [f64::INFINITY, 0.0, 0.0],
        [0.0, 0.0, 0.0],
    ] {
        let err = FeatureParams::weights(bad).check().unwrap_err();
        assert!(matches!(err, FeatureError::Weights { .. }), "{bad:?}");
    }
    let w = FeatureParams::weights([0.2, 0.3, 0.5]).check().unwrap();
    assert_eq!(w.weights(), [0.2, 0.3, 0.5]);
    // Extraction checks the parameters before the positions.
    let err = FeatureParams::weights([0.5, 0.5, 0.5])
        .extract(&swinging(30))
        .unwrap_err();
    assert!(matches!(err, FeatureError::Weights { .. }), "{err}");
}

#[test]
fn filter_parameters_are_validated() {
    let p = FeatureParams::preset(Preset::Walk);
    for (bad, name) in [
        (p.with_smoothing(-0.1), "smoothing"),
        (p.with_smoothing(f64::NAN), "smoothing"),
        (p.with_min_separation(10.0), "min_separation"),
        (p.with_min_prominence(1.5), "min_prominence"),
    ] {
        let err = bad.check().unwrap_err();
        assert!(
            matches!(err, FeatureError::Param { name: n, .. } if n == name),
            "{err}"
        );
    }
    let q = p.with_min_prominence(0.3).check().unwrap();
    assert_eq!(q.min_prominence(), 0.3);
}

#[test]
fn features_are_normalised_and_weighted() {
    let pos = swinging(60);
    let params = FeatureParams::weights([0.5, 0.2, 0.3]);
    let f = params.extract(&pos).unwrap();
    assert_eq!(f.frames, 60);
    for series in [&f.effort, &f.span, &f.density, &f.curve] {
        assert_eq!(series.len(), 60);
        assert!(series.iter().all(|v| (0.0..=1.0).contains(v)));
    }
    for name in [&f.effort, &f.span, &f.density] {
        let hi = name.iter().cloned().fold(0.0, f64::max);
        let lo = name.iter().cloned().fold(1.0, f64::min);
        assert!((hi - 1.0).abs() < 1e-12 && lo.abs() < 1e-12);
    }
    for i in 0..60 {
        let y = 0.5 * f.effort[i] + 0.2 * f.span[i] + 0.3 * f.density[i];
        assert!((f.curve[i] - y).abs() < 1e-12);
    }
    // Points are local minima of the curve.
    assert!(!f.points.is_empty());
    for &i in &f.points {
        assert!(f.curve[i] <= f.curve[i - 1] && f.curve[i] <= f.curve[i + 1]);
    }
}

#[test]
fn the_root_motion_does_not_matter() {
    // Moving the whole body (root included) changes nothing: features are root-relative.
    let pos = swinging(60);
    let mut moved = pos.clone();
    for (k, p) in moved.data.iter_mut().enumerate() {
        let i = k / 2;
        *p += Vector3::new(0.03 * i as f64, 0.0, -0.01 * i as f64);
    }
    let params = FeatureParams::preset(Preset::Walk);
    let (a, b) = (
        params.extract(&pos).unwrap(),
        params.extract(&moved).unwrap(),
    );
    assert_eq!(a.points, b.points);
    for (x, y) in a.curve.iter().zip(&b.curve) {
        assert!((x - y).abs() < 1e-9);
    }
}

#[test]
fn bad_inputs_are_clear_errors() {
    let params = FeatureParams::preset(Preset::Walk);

    let err = params.extract(&swinging(2)).unwrap_err();
    assert_eq!(
        err,
        FeatureError::TooFewFrames {
            frames: 2,
            needed: 3
        }
    );

    let mut nan = swinging(30);
    nan.data[2 * 7 + 1].y = f64::NAN;
    let err = params.extract(&nan).unwrap_err();
    assert!(
        matches!(
            &err,
            FeatureError::Positions(PositionsError::NonFinite { frame: 7, name, .. }) if name == "Hand"
        ),
        "{err}"
    );
    assert!(err.to_string().contains("frame 7"), "{err}");

    let still = positions(30, |_| [Vector3::zeros(), Vector3::new(0.0, 1.0, 0.0)]);
    let err = params.extract(&still).unwrap_err();
    assert_eq!(err, FeatureError::NoMinima { frames: 30 });

    // A hand that only ever speeds up has no calm moment of effort.
    let monotone = positions(30, |i| {
        let a = 0.001 * (i * i) as f64;
        [Vector3::zeros(), Vector3::new(a.sin(), a.cos(), 0.0)]
    });
    let effort_only = FeatureParams::weights([1.0, 0.0, 0.0]);
    assert!(matches!(
        effort_only.extract(&monotone).unwrap_err(),
        FeatureError::NoMinima { .. }
    ));

    let mut ragged = swinging(30);
    ragged.data.pop();
    assert!(matches!(
        params.extract(&ragged).unwrap_err(),
        FeatureError::Positions(PositionsError::Malformed(_))
    ));

    let mut fps = swinging(30);
    fps.fps = 0.0;
    assert_eq!(
        params.extract(&fps).unwrap_err(),
        FeatureError::Positions(PositionsError::BadFps { fps: 0.0 })
    );
}

#[test]
fn a_short_spike_does_not_raise_the_bar_for_every_valley() {
    // A hand circling the root whose speed dips (never to zero, unevenly) every 10
    // frames, then the same with a two-frame glitch (the hand thrown 30 units away and
    // back): the glitch's speed dwarfs the swing's, but the valleys away from it stay.
    let clean = positions(200, |i| {
        let t = i as f64 / 10.0;
        let pi = std::f64::consts::PI;
        let a = 0.8 * (t * pi).sin() + (1.0 + 0.3 * (0.37 * t).sin()) * 0.2 * pi * t;
        [
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(a.sin(), 1.0 - a.cos(), 0.2),
        ]
    });
    let mut glitch = clean.clone();
    for frame in [100, 101] {
        glitch.data[frame * 2 + 1].z += 30.0;
    }
    let params = FeatureParams::preset(Preset::Walk);
    let a = params.extract(&clean).unwrap().points;
    let b = params.extract(&glitch).unwrap().points;
    assert!(a.len() >= 15, "{a:?}");
    let far = |p: &&usize| !(94..=107).contains(*p);
    let (a, b): (Vec<_>, Vec<_>) = (
        a.iter().filter(far).collect(),
        b.iter().filter(far).collect(),
    );
    assert_eq!(a, b);
}
