//! GPDM re-timing (residual form, the default) of the procedural walker onto beats that
//! alternately rush and slow its steps: the properties issue 12 asks of it, against the
//! warp through the same time map.
//!
//! - feature points found again on the output sit where the warp's do (within 1 frame);
//! - poses stay near the walker's (nearest-pose error p95 under 2 % of body height);
//! - joins do not jump: the acceleration at every join is no larger than the walker's own
//!   largest, scaled by the local playback speed squared (re-timing a stretch s times
//!   faster scales its accelerations by s^2);
//! - the model changes something (the output is not the warp), the same seed gives the
//!   same output and another seed another one; the variance is reported per frame.

use onbeat_features::{FeatureParams, Preset};
use onbeat_motion::Motion;
use onbeat_retime::{
    retime_gpdm, warp_motion, GpdmPoses, GpdmRetimeParams, Interpolation, TimeMap,
    ValidGpdmRetimeParams, ValidMotion, WarpParams,
};
use onbeat_samples::{walker, walker_step_frames, WalkerParams};
use onbeat_testdata::{acceleration, segment_speed};

const FPS: f64 = 30.0;

fn target() -> (Motion, Vec<usize>) {
    let params = WalkerParams::new()
        .frames(181)
        .noise(0.004)
        .seed(2)
        .check()
        .unwrap();
    let steps = walker_step_frames(&params)
        .iter()
        .map(|f| f.round() as usize)
        .collect();
    (walker(&params), steps)
}

/// Steps matched to beats whose intervals are the walker's times 0.8, 1.25, 1.0, 1.4 in
/// turn (playback speeds 1.25, 0.8, 1, 0.71).
fn matches(steps: &[usize]) -> Vec<(usize, usize)> {
    let factors = [0.8, 1.25, 1.0, 1.4];
    let mut u = steps[0] as f64 + 4.0;
    let mut out = vec![(steps[0], u.round() as usize)];
    for (k, w) in steps.windows(2).enumerate() {
        u += (w[1] - w[0]) as f64 * factors[k % factors.len()];
        out.push((w[1], u.round() as usize));
    }
    out
}

fn points(m: &Motion) -> Vec<usize> {
    FeatureParams::preset(Preset::Walk)
        .extract(&m.positions())
        .unwrap()
        .points
}

/// Per frame of `out`: RMS joint distance (root-relative) to the nearest frame of `of`.
fn nearest_errors(out: &Motion, of: &Motion) -> Vec<f64> {
    let (a, b) = (
        out.positions().relative_to_root(),
        of.positions().relative_to_root(),
    );
    (0..a.frames())
        .map(|i| {
            (0..b.frames())
                .map(|j| {
                    let s: f64 = a
                        .frame(i)
                        .iter()
                        .zip(b.frame(j))
                        .map(|(x, y)| (x - y).norm_squared())
                        .sum();
                    (s / a.frame(i).len() as f64).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn params(seed: u64) -> GpdmRetimeParams {
    GpdmRetimeParams::new(FPS, FPS, Interpolation::default(), seed)
}

fn valid(m: &Motion) -> ValidMotion<'_> {
    ValidMotion::check(m).unwrap()
}

fn checked(seed: u64) -> ValidGpdmRetimeParams {
    params(seed).check().unwrap()
}

#[test]
fn residual_gpdm_keeps_the_warps_hits_poses_and_smooth_joins() {
    let (walk, steps) = target();
    let m = matches(&steps);
    let pairs: Vec<(f64, f64)> = m
        .iter()
        .map(|&(v, u)| (v as f64 / FPS, u as f64 / FPS))
        .collect();
    let map = TimeMap::new(&pairs, Interpolation::default(), walk.duration()).unwrap();
    let warp = warp_motion(
        ValidMotion::check(&walk).unwrap(),
        &map,
        &WarpParams::new(FPS, walk.up.unit()).check().unwrap(),
    )
    .unwrap();
    let out = retime_gpdm(valid(&walk), &m, &checked(7)).unwrap();
    let motion = &out.motion;
    assert_eq!(motion.frames(), warp.frames());
    assert_eq!(out.variance.len(), motion.frames());
    assert!(out.variance.iter().all(|v| v.is_finite() && *v >= 0.0));

    // Hits: each beat's nearest feature point on the output is the warp's, within 1.
    let (gp, wp) = (points(motion), points(&warp));
    let nearest = |p: &[usize], u: usize| -> i64 {
        p.iter()
            .map(|&f| f as i64 - u as i64)
            .min_by_key(|d| d.abs())
            .unwrap()
    };
    for &(_, u) in &m {
        let (g, w) = (nearest(&gp, u), nearest(&wp, u));
        assert!(
            (g - w).abs() <= 1,
            "beat {u}: gpdm offset {g}, warp {w} (points {gp:?} / {wp:?})"
        );
    }

    // Poses near the walker's.
    let height = {
        let p = walk.positions();
        let up = walk.up.unit();
        let ys: Vec<f64> = p.frame(0).iter().map(|x| x.dot(&up)).collect();
        ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min)
    };
    let mut err = nearest_errors(motion, &walk);
    err.sort_by(f64::total_cmp);
    let p95 = err[(err.len() - 1) * 95 / 100] / height;
    assert!(
        p95 < 0.02,
        "nearest-pose error p95 {:.3} % of body height",
        100.0 * p95
    );

    // Joins: no acceleration above the walker's own largest at the local speed squared.
    let rel = motion.positions().relative_to_root();
    let own = walk.positions().relative_to_root();
    let own_max = (1..own.frames() - 1)
        .map(|i| acceleration(&own, i))
        .fold(0.0, f64::max);
    let speed = |k: usize| segment_speed(&m, k);
    for (k, &(_, u)) in m.iter().enumerate() {
        if u >= 1 && u + 1 < rel.frames() {
            let s = speed(k).max(speed(k + 1));
            let a = acceleration(&rel, u);
            assert!(
                a <= own_max * s * s,
                "join at output frame {u}: acceleration {a} > own max {own_max} x speed^2 {}",
                s * s
            );
        }
    }

    // The model does something, seeded.
    let changed = (0..motion.frames())
        .map(|i| {
            motion.poses[i]
                .rotations
                .iter()
                .zip(&warp.poses[i].rotations)
                .map(|(a, b)| a.angle_to(b))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(
        changed > 1e-6,
        "the GPDM output is the warp's ({changed} rad)"
    );
    let again = retime_gpdm(valid(&walk), &m, &checked(7)).unwrap();
    assert_eq!(again.motion, *motion);
    assert_eq!(again.variance, out.variance);
    let other = retime_gpdm(valid(&walk), &m, &checked(8)).unwrap();
    assert_ne!(other.motion, *motion);
}

#[test]
fn residual_poses_stay_nearer_the_target_than_the_plain_mean_prediction() {
    let (walk, steps) = target();
    let m = matches(&steps);
    let residual = retime_gpdm(valid(&walk), &m, &checked(3)).unwrap();
    let plain_params = params(3).poses(GpdmPoses::Mean).check().unwrap();
    let plain = retime_gpdm(valid(&walk), &m, &plain_params).unwrap();
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let (r, p) = (
        mean(nearest_errors(&residual.motion, &walk)),
        mean(nearest_errors(&plain.motion, &walk)),
    );
    assert!(r < p, "residual {r} vs plain mean prediction {p}");
}

#[test]
fn a_long_target_is_learned_on_a_bounded_subsample() {
    let walk = walker(&WalkerParams::new().frames(1201).check().unwrap());
    let steps: Vec<usize> = (0..)
        .map(|k| 8 + 16 * k)
        .take_while(|&f| f < 1190)
        .collect();
    let m: Vec<(usize, usize)> = steps.iter().map(|&v| (v, v + 3)).collect();
    let p = params(1).training_frames(150);
    let out = retime_gpdm(valid(&walk), &m, &p.clone().check().unwrap()).unwrap();
    let rows = out.gpdm.latent().nrows();
    assert!(rows <= 150, "{rows} training frames");
    assert!(out.gpdm.frame_stride() > 1);
    assert_eq!(out.variance.len(), out.motion.frames());
    let err = p.training_frames(2).check().unwrap_err().to_string();
    assert!(err.contains("training_frames"), "{err}");
}
