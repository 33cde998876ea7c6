//! Training and synthesis behaviour: monotone decrease, latent structure of a periodic
//! motion, seeded determinism, JSON round trip.

use nalgebra::DMatrix;
use onbeat_gpdm::{read_matrix_csv, Gpdm, GpdmModel, GpdmParams, SegmentSampler};

/// A periodic "motion": 12 channels, two harmonics of one phase, period 30 frames,
/// starting at `phase` (radians).
fn periodic(frames: usize, phase: f64) -> DMatrix<f64> {
    DMatrix::from_fn(frames, 12, |t, j| {
        let phi = std::f64::consts::TAU * t as f64 / 30.0 + phase;
        let j = j as f64;
        (1.0 + 0.1 * j) * (phi + 0.5 * j).sin() + 0.3 * (2.0 * phi + 0.9 * j).cos()
    })
}

#[test]
fn training_decreases_the_objective_monotonically() {
    let y = read_matrix_csv(onbeat_testdata::gpdm_walk_csv())
        .unwrap()
        .rows(0, 60)
        .clone_owned();
    let model = GpdmParams::new().max_iterations(60).fit(&y).unwrap();
    let m = model.model();
    assert!(
        m.objective < m.objective_initial - 1000.0,
        "{} vs {}",
        m.objective,
        m.objective_initial
    );
    assert_eq!(m.trace.len(), m.iterations + 1);
    for w in m.trace.windows(2) {
        assert!(w[1][2] <= w[0][2] + 1e-6 * w[0][2].abs(), "{w:?}");
        assert!(w[1][1] >= w[0][1]);
    }
    // The kernels stay inside the documented bounds.
    assert!(model.model().kernel_pose.is_valid() && model.model().kernel_dynamics.is_valid());
}

/// Mean and worst error of odd frames predicted from the midpoints of their even
/// neighbours' latent points, for a model trained on the even frames.
fn held_out(all: &DMatrix<f64>, params: &GpdmParams) -> (f64, f64, DMatrix<f64>) {
    let n = all.nrows() / 2;
    let train = DMatrix::from_fn(n, all.ncols(), |i, j| all[(2 * i, j)]);
    let model = params.fit(&train).unwrap();
    let x = model.latent().clone();
    let (mut worst, mut mean) = (0.0f64, 0.0);
    for i in 0..n - 1 {
        let mid: Vec<f64> = (0..3).map(|c| 0.5 * (x[(i, c)] + x[(i + 1, c)])).collect();
        let (pose, var) = model.predict(&mid).unwrap();
        assert!(var.is_finite() && var >= 0.0);
        let truth = all.row(2 * i + 1).transpose();
        let err = (pose - truth).norm() / (all.ncols() as f64).sqrt();
        worst = worst.max(err);
        mean += err / (n - 1) as f64;
    }
    (mean, worst, x)
}

/// Training on a noise-free periodic signal must find its structure: held-out frames
/// predicted well, and much better than from the PCA start; the latent path closed.
///
/// The improvement over the PCA start is a property of the method, not of one training
/// path: a rounding-level change of the linear algebra (1e-12 relative in the objective,
/// the blocked Cholesky replaced by faer's) sends L-BFGS to a different local optimum on
/// this noise-free data after ~36 iterations, with a different held-out error. Measured
/// over 24 variants (90, 80, 100 frames at period 30, 90 frames at periods 25 and 36, 120
/// at 40; phases 0, 0.7, 1.4, 2.1) with both implementations, the ratio trained / PCA-start
/// error ranged over 0.19-0.70 (median 0.32; the phase-0 case of this test: 0.48 blocked,
/// 0.53 faer), the worst held-out error over 0.011-0.23 of the rms, the closure ratio
/// below 0.21. So the test trains four phases and asserts the improvement on their mean
/// ratio (below 0.5; measured 0.34 blocked, 0.36 faer) and a bound of 0.75 on each
/// (above the worst 0.70 seen in the sweep), beside the absolute bounds on each.
#[test]
fn recovers_a_periodic_latent_structure() {
    let mut ratios = Vec::new();
    for phase in [0.0, 0.7, 1.4, 2.1] {
        // Three cycles, trained on the even frames.
        let all = periodic(90, phase);
        let rms = (all.iter().map(|v| v * v).sum::<f64>() / all.len() as f64).sqrt();
        let (init_mean, _, _) = held_out(&all, &GpdmParams::new().max_iterations(0));
        let (mean, worst, x) = held_out(&all, &GpdmParams::new());
        assert!(
            mean < 0.1 * rms,
            "phase {phase}: mean held-out error {mean} vs rms {rms}"
        );
        assert!(
            mean < 0.75 * init_mean,
            "phase {phase}: trained {mean} vs PCA start {init_mean}"
        );
        assert!(
            worst < 0.25 * rms,
            "phase {phase}: worst held-out error {worst} vs rms {rms}"
        );
        // The latent path is closed: one period (15 training frames) later it comes back
        // near its start, much nearer than half a period away.
        let d_period = (x.row(0) - x.row(15)).norm();
        let d_half = (x.row(0) - x.row(7)).norm();
        assert!(
            d_period < 0.5 * d_half,
            "phase {phase}: period distance {d_period} vs half period {d_half}"
        );
        ratios.push(mean / init_mean);
    }
    let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        mean_ratio < 0.5,
        "trained / PCA-start held-out error {ratios:?}, mean {mean_ratio}"
    );
}

#[test]
fn same_seed_same_synthesis_and_json_round_trip() {
    let y = read_matrix_csv(onbeat_testdata::gpdm_walk_csv())
        .unwrap()
        .rows(0, 50)
        .clone_owned();
    let model = GpdmParams::new().max_iterations(40).fit(&y).unwrap();
    let keys = [(0.0, 0), (20.0, 30), (49.0, 45)];
    let a = SegmentSampler::new()
        .seed(7)
        .check()
        .unwrap()
        .sample_path(&model, &keys)
        .unwrap();
    let b = SegmentSampler::new()
        .seed(7)
        .check()
        .unwrap()
        .sample_path(&model, &keys)
        .unwrap();
    let c = SegmentSampler::new()
        .seed(8)
        .check()
        .unwrap()
        .sample_path(&model, &keys)
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a.nrows(), 46);
    // Key frames are the learned latent points.
    for (t, f) in keys {
        let p = SegmentSampler::path_point(&model, t);
        for c in 0..3 {
            assert!((a[(f, c)] - p[c]).abs() < 1e-12);
        }
    }
    let json = model.to_json().unwrap();
    let back = Gpdm::from_json(&json).unwrap();
    let (p1, v1) = model.predict_many(&a).unwrap();
    let (p2, v2) = back.predict_many(&a).unwrap();
    assert!((p1 - p2).amax() < 1e-9);
    assert!(v1.iter().zip(&v2).all(|(x, y)| (x - y).abs() < 1e-9));
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in GpdmModel::REQUIRED_KEYS {
        assert!(value.get(key).is_some(), "missing {key}");
    }
}

#[test]
fn rejects_bad_input() {
    let mut y = periodic(20, 0.0);
    y[(3, 4)] = f64::NAN;
    let err = GpdmParams::new().fit(&y).unwrap_err().to_string();
    assert!(err.contains("row 3") && err.contains("column 4"), "{err}");
    assert!(GpdmParams::new()
        .latent_dim(0)
        .fit(&periodic(20, 0.0))
        .is_err());
    assert!(GpdmParams::new().fit(&periodic(3, 0.0)).is_err());
    // An iteration budget past the bound is refused by name, before any training
    // (2^31 with a zero tolerance trained for minutes); the bound itself is accepted.
    let err = GpdmParams::new()
        .max_iterations(1 << 31)
        .check()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("max_iterations") && err.contains("2147483648"),
        "{err}"
    );
    assert!(GpdmParams::new()
        .max_iterations(onbeat_gpdm::MAX_ITERATIONS)
        .check()
        .is_ok());
    let model = GpdmParams::new()
        .max_iterations(5)
        .fit(&periodic(20, 0.0))
        .unwrap();
    assert!(model.predict(&[0.0, f64::INFINITY, 0.0]).is_err());
    assert!(model.predict(&[0.0, 0.0]).is_err());
    let sampler = SegmentSampler::new().check().unwrap();
    assert!(sampler.sample(&model, 0.0, 40.0, 10, 0).is_err());
    assert!(SegmentSampler::new().step_size(0.0).check().is_err());
}

#[test]
fn long_clips_are_subsampled_and_sampled_in_clip_frames() {
    let y = periodic(90, 0.0);
    let model = GpdmParams::new()
        .max_training_frames(30)
        .max_iterations(30)
        .fit(&y)
        .unwrap();
    assert_eq!(model.frame_stride(), 3);
    assert_eq!(model.latent().nrows(), 30);
    assert_eq!(model.last_clip_frame(), 87.0);
    let sampler = SegmentSampler::new().check().unwrap();
    let path = sampler
        .sample_path(&model, &[(0.0, 0), (45.0, 20), (87.0, 40)])
        .unwrap();
    let p = SegmentSampler::path_point(&model, 45.0);
    assert!((path[(20, 0)] - p[0]).abs() < 1e-12);
    // Clip frame 45 is training frame 15.
    assert!((p[1] - model.latent()[(15, 1)]).abs() < 1e-12);
    assert!(sampler.sample(&model, 0.0, 88.0, 5, 0).is_err());
}
