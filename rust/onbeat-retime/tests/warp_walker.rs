//! Warp of a procedural walker: the ground covered is kept and planted feet stay planted,
//! whatever the time map does to the speed.

use nalgebra::{UnitQuaternion, Vector3};
use onbeat_motion::{Axis, ChannelKind, Joint, Motion, Pose, Skeleton};
use onbeat_retime::{warp_motion, Interpolation, TimeMap, ValidMotion, WarpParams};

const LEG: f64 = 0.9;
const FPS: f64 = 60.0;
/// Swing amplitude (radians) and step frequency (rad/s) of the hip angle.
const AMP: f64 = 0.4;
const OMEGA: f64 = 2.0 * std::f64::consts::PI;

fn theta(t: f64) -> f64 {
    AMP * (OMEGA * t).sin()
}

fn theta_rate(t: f64) -> f64 {
    AMP * OMEGA * (OMEGA * t).cos()
}

/// A root and two legs (hip joints with the foot as end site). Leg 1's hip angle is
/// `theta`, leg 2's `-theta`; the leg whose angle decreases is on the ground, and the root
/// advances along +X so that the stance foot does not move: `x' = L cos(theta) |theta'|`
/// (integrated finely here). The walker faces +X after a fixed yaw, Y-up.
fn walker(seconds: f64) -> Motion {
    let frames = (seconds * FPS) as usize + 1;
    let leg = |name: &str, z: f64| Joint {
        name: name.into(),
        parent: Some(0),
        offset: Vector3::new(0.0, 0.0, z),
        channels: vec![ChannelKind::Zrotation],
        end_site: Some(Vector3::new(0.0, -LEG, 0.0)),
    };
    let skeleton = Skeleton {
        joints: vec![
            Joint {
                name: "root".into(),
                parent: None,
                offset: Vector3::zeros(),
                channels: vec![
                    ChannelKind::Xposition,
                    ChannelKind::Yposition,
                    ChannelKind::Zposition,
                    ChannelKind::Yrotation,
                ],
                end_site: None,
            },
            leg("left", 0.1),
            leg("right", -0.1),
        ],
    };
    let mut x = 0.0;
    let mut t_prev = 0.0;
    let poses = (0..frames)
        .map(|i| {
            let t = i as f64 / FPS;
            let steps = 200;
            for s in 0..steps {
                let tm = t_prev + (t - t_prev) * (s as f64 + 0.5) / steps as f64;
                x += LEG * theta(tm).cos() * theta_rate(tm).abs() * (t - t_prev) / steps as f64;
            }
            t_prev = t;
            // Rotating the legs about Z by -theta moves the foot towards +X (forward) for
            // theta > 0.
            let hip = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
            Pose {
                translations: vec![
                    Vector3::new(x, LEG * theta(t).cos(), 0.0),
                    Vector3::new(0.0, 0.0, 0.1),
                    Vector3::new(0.0, 0.0, -0.1),
                ],
                rotations: vec![UnitQuaternion::identity(), hip(theta(t)), hip(-theta(t))],
            }
        })
        .collect();
    Motion {
        name: "walker".into(),
        skeleton,
        fps: FPS,
        up: Axis::Y,
        poses,
    }
}

/// World position of each leg's foot.
fn feet(m: &Motion, frame: usize) -> [Vector3<f64>; 2] {
    let p = &m.poses[frame];
    let foot = |j: usize| {
        p.translations[0]
            + p.rotations[0]
                * (m.skeleton.joints[j].offset
                    + p.rotations[j] * m.skeleton.joints[j].end_site.unwrap())
    };
    [foot(1), foot(2)]
}

fn uneven_map(duration: f64) -> TimeMap {
    // Slow (x0.5) then fast (x2) then normal, with cubic speed changes.
    let pairs = [(0.5, 0.5), (1.0, 1.5), (2.0, 2.0), (3.0, 3.0)];
    TimeMap::new(&pairs, Interpolation::MonotoneCubic, duration).unwrap()
}

/// `target` warped through `map` at `fps`, full duration (checked inputs).
fn warp(target: &Motion, map: &TimeMap, fps: f64) -> Motion {
    let params = WarpParams::new(fps, target.up.unit()).check().unwrap();
    warp_motion(ValidMotion::check(target).unwrap(), map, &params).unwrap()
}

#[test]
fn stance_foot_stays_planted_in_the_warped_walker() {
    let target = walker(4.0);
    // Sanity: the synthetic walker itself does not slide.
    let stance_slip = |m: &Motion, map_time: &dyn Fn(usize) -> f64| {
        let mut worst: f64 = 0.0;
        for k in 1..m.frames() {
            let (s0, s1) = (map_time(k - 1), map_time(k));
            let mid = 0.5 * (s0 + s1);
            // Leg 1 is in stance while theta decreases, leg 2 while it increases; skip the
            // turning points where the stance changes.
            if theta_rate(mid).abs() < 0.3 * AMP * OMEGA {
                continue;
            }
            let stance = if theta_rate(mid) < 0.0 { 0 } else { 1 };
            let a = feet(m, k - 1)[stance];
            let b = feet(m, k)[stance];
            worst = worst.max(((b - a).x.powi(2) + (b - a).z.powi(2)).sqrt());
        }
        worst
    };
    let own = stance_slip(&target, &|k| k as f64 / FPS);
    assert!(own < 1e-3, "walker itself slides by {own}");

    let map = uneven_map(target.duration());
    let out = warp(&target, &map, 30.0);
    let slip = stance_slip(&out, &|k| map.target_time(k as f64 / 30.0));
    // Moving foot covers ~0.05 per output frame; a planted one must stay within
    // interpolation error.
    assert!(slip < 2e-3, "stance foot slides by {slip} per frame");
}

#[test]
fn warped_walker_covers_the_same_ground() {
    let target = walker(4.0);
    let map = uneven_map(target.duration());
    let out = warp(&target, &map, 30.0);
    let last = |m: &Motion| m.poses.last().unwrap().translations[0];
    let first = |m: &Motion| m.poses[0].translations[0];
    let covered_target = (last(&target) - first(&target)).x;
    let covered_out = (last(&out) - first(&out)).x;
    assert!(covered_target > 1.0);
    assert!(
        (covered_out - covered_target).abs() < 1e-9,
        "{covered_out} vs {covered_target}"
    );
    // Each output frame's root is where the target's root is at the mapped time.
    for k in 0..out.frames() {
        let s = map.target_time(k as f64 / 30.0) * FPS;
        let i = s.floor() as usize;
        let u = s - i as f64;
        let j = (i + 1).min(target.frames() - 1);
        let expect =
            target.poses[i].translations[0] * (1.0 - u) + target.poses[j].translations[0] * u;
        assert!((out.poses[k].translations[0] - expect).norm() < 1e-9);
    }
    // The output lasts until the mapped target reaches its end.
    assert!((out.duration() - map.output_end()).abs() <= 1.0 / 30.0);
}

#[test]
fn warping_with_the_identity_map_reproduces_the_target() {
    let target = walker(2.0);
    let pairs = [(0.0, 0.0), (target.duration(), target.duration())];
    let map = TimeMap::new(&pairs, Interpolation::Linear, target.duration()).unwrap();
    let out = warp(&target, &map, FPS);
    assert_eq!(out.frames(), target.frames());
    for (a, b) in target.poses.iter().zip(&out.poses) {
        for (p, q) in a.rotations.iter().zip(&b.rotations) {
            assert!(p.angle_to(q) < 1e-9);
        }
        for (p, q) in a.translations.iter().zip(&b.translations) {
            assert!((p - q).norm() < 1e-9);
        }
    }
}

#[test]
fn bad_motion_is_an_error_not_a_panic() {
    let mut target = walker(1.0);
    target.poses[3].rotations[1] =
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    let err = ValidMotion::check(&target).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("frame 3") && msg.contains("left"), "{msg}");
    let mut empty = walker(1.0);
    empty.poses.clear();
    assert!(ValidMotion::check(&empty).is_err());
}

/// The warp samples poses with onbeat-motion's sampler (the one of resampling): every
/// joint but the root's translation is `sample_at` of the warped time, bit for bit.
#[test]
fn warp_poses_are_the_motion_sampler() {
    let m = walker(2.0);
    let times: Vec<f64> = (0..90).map(|i| 0.013 + i as f64 * 0.0211).collect();
    let out = onbeat_retime::warp_at(ValidMotion::check(&m).unwrap(), &times, 45.0, Vector3::y())
        .unwrap();
    for (k, &t) in times.iter().enumerate() {
        let want = m.sample_at(t * m.fps);
        let got = &out.poses[k];
        assert_eq!(got.rotations[1..], want.rotations[1..], "frame {k}");
        assert_eq!(got.translations[1..], want.translations[1..], "frame {k}");
    }
}

/// The warp's parameters are checked once, before any motion is touched, each error
/// naming the value.
#[test]
fn bad_warp_parameters_are_refused_by_their_check() {
    let up = nalgebra::Vector3::y();
    let rate = WarpParams::new(0.0, up).check().unwrap_err().to_string();
    assert!(rate.contains("frame rate") && rate.contains('0'), "{rate}");
    let length = WarpParams::new(30.0, up)
        .duration(Some(f64::NAN))
        .check()
        .unwrap_err()
        .to_string();
    assert!(length.contains("duration"), "{length}");
    let zero = WarpParams::new(30.0, nalgebra::Vector3::zeros()).check();
    assert!(zero.unwrap_err().to_string().contains("up vector"));
    let fine = WarpParams::new(30.0, up)
        .duration(Some(2.0))
        .check()
        .unwrap();
    assert_eq!((fine.fps(), fine.duration()), (30.0, Some(2.0)));
}
