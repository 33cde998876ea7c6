//! Resampling, fractional sampling and slicing.

mod common;

#[test]
fn resample_at_own_rate_is_an_exact_copy() {
    let m = common::load_clip("02_01.amc");
    assert_eq!(m.resample(120.0).unwrap(), m);
}

#[test]
fn resample_120_to_30_takes_every_fourth_frame() {
    let m = common::load_clip("02_01.amc"); // 343 frames: 0, 4, ..., 340
    let r = m.resample(30.0).unwrap();
    assert_eq!(r.fps, 30.0);
    assert_eq!(r.frames(), 86);
    let (a, b) = (m.positions(), r.positions());
    let nj = a.joints();
    for i in 0..r.frames() {
        for j in 0..nj {
            let d = (b.data[i * nj + j] - a.data[4 * i * nj + j]).norm();
            assert!(d < 1e-9, "frame {i} joint {j}: {d}");
        }
    }
    // Duration kept within one output frame.
    assert!((m.duration() - r.duration()).abs() < 1.0 / 30.0);
    // Upsampling: every output frame lies within the clip.
    let up = m.resample(200.0).unwrap();
    assert!(up.duration() <= m.duration() + 1e-12);
    assert!(m.duration() - up.duration() < 1.0 / 200.0);
    assert!(m.resample(0.0).is_err() && m.resample(f64::NAN).is_err());
}

#[test]
fn sample_at_interpolates_and_clamps() {
    let m = common::load_clip("60_10_scaled.bvh");
    assert_eq!(m.sample_at(-3.0), m.poses[0]);
    assert_eq!(m.sample_at(1e9), m.poses[m.frames() - 1]);
    assert_eq!(m.sample_at(7.0), m.poses[7]);
    let half = m.sample_at(10.5);
    for j in 0..m.skeleton.len() {
        let t = (m.poses[10].translations[j] + m.poses[11].translations[j]) / 2.0;
        assert!((half.translations[j] - t).norm() < 1e-12);
        // The slerp midpoint is equally far from both ends.
        let (a, b) = (&m.poses[10].rotations[j], &m.poses[11].rotations[j]);
        let (da, db) = (half.rotations[j].angle_to(a), half.rotations[j].angle_to(b));
        assert!((da - db).abs() < 1e-9 && (da + db - a.angle_to(b)).abs() < 1e-9);
    }
}

#[test]
fn slice_cuts_frames() {
    let m = common::load_clip("02_01.amc");
    let s = m.slice(14..150).unwrap();
    assert_eq!(s.frames(), 136);
    assert_eq!(s.poses[0], m.poses[14]);
    assert!(m.slice(10..10).is_err() && m.slice(0..344).is_err());
}

#[test]
fn validate_catches_broken_motions() {
    let m = common::load_clip("02_01.amc");
    let mut bad = m.clone();
    bad.poses[3].translations[0].x = f64::NAN;
    let err = bad.validate().unwrap_err().to_string();
    assert!(err.contains("frame 3") && err.contains("root"), "{err}");
    let mut bad = m.clone();
    bad.poses[5].rotations.pop();
    assert!(bad.validate().unwrap_err().to_string().contains("frame 5"));
    let mut bad = m.clone();
    bad.skeleton.joints[2].parent = Some(7);
    assert!(bad.validate().is_err());
    let mut bad = m;
    bad.fps = 0.0;
    assert!(bad.validate().is_err());
}

#[test]
fn scaling_scales_positions_only() {
    let m = common::load_clip("02_01.amc");
    let asf = onbeat_motion::parse_asf(&common::read("02.asf"), "02.asf").unwrap();
    let k = asf.metres_per_unit();
    assert!((k - 0.0254 / 0.45).abs() < 1e-15);
    let s = m.scaled(k).unwrap();
    let (a, b) = (m.positions(), s.positions());
    for (p, q) in a.data.iter().zip(&b.data) {
        assert!((p * k - q).norm() < 1e-12);
    }
    // Subject 02 is about 1.7 m tall: hips roughly 0.9 m above the lowest toe.
    let up = 1;
    let f0 = b.frame(0);
    let lowest = f0.iter().map(|p| p[up]).fold(f64::INFINITY, f64::min);
    let hips = f0[0][up] - lowest;
    assert!(hips > 0.7 && hips < 1.1, "{hips}");
    assert!(m.scaled(0.0).is_err() && m.scaled(f64::INFINITY).is_err());
}

/// The one slerp against its definition (within 4e-12 rad), `a * exp(t * log(a^-1 b))` on the shorter arc,
/// from nearly equal rotations (1e-12 rad apart, nalgebra's refusal and the nlerp path)
/// to nearly opposite ones.
#[test]
fn slerp_follows_the_geodesic() {
    use nalgebra::{UnitQuaternion, Vector3};
    use onbeat_motion::resample::slerp;
    let mut state = 99u64;
    let mut unit = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let axis =
            |u: &mut dyn FnMut() -> f64| Vector3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize();
        let a = UnitQuaternion::from_scaled_axis(axis(&mut unit) * 3.0 * unit());
        let angle = [
            1e-12,
            1e-7,
            1e-3,
            0.05,
            1.0,
            3.1,
            std::f64::consts::PI - 1e-5,
        ][k % 7];
        let mut b = a * UnitQuaternion::from_scaled_axis(axis(&mut unit) * angle);
        if k % 2 == 1 {
            // The same rotation with the other sign: still the shorter arc.
            b = UnitQuaternion::new_unchecked(-b.into_inner());
        }
        for t in [0.0, 0.25, 0.5, 0.9, 1.0] {
            let want = a * UnitQuaternion::from_scaled_axis((a.inverse() * b).scaled_axis() * t);
            let got = slerp(&a, &b, t);
            worst = worst.max(got.angle_to(&want));
        }
    }
    // 1.0e-12 rad measured: nalgebra takes sin(angle) as sqrt(1 - cos^2), which loses
    // digits at small angles, and the reference's own log/exp rounds too.
    assert!(
        worst < 4e-12,
        "largest deviation from the geodesic {worst:e} rad"
    );
}
