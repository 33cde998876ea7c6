//! Training and synthesis behaviour: monotone decrease, latent structure of a periodic
//! motion, seeded determinism, JSON round trip.

use nalgebra::DMatrix;
use onbeat_gpdm::{read_matrix_csv, Gpdm, GpdmParams, SegmentSampler};

const WALK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/gpdm/walk_02_01_pos_y.csv"
);

/// A periodic "motion": 12 channels, two harmonics of one phase, period 30 frames.
fn periodic(frames: usize) -> DMatrix<f64> {
    DMatrix::from_fn(frames, 12, |t, j| {
        let phi = std::f64::consts::TAU * t as f64 / 30.0;
        let j = j as f64;
        (1.0 + 0.1 * j) * (phi + 0.5 * j).sin() + 0.3 * (2.0 * phi + 0.9 * j).cos()
    })
}

#[test]
fn training_decreases_the_objective_monotonically() {
    let y = read_matrix_csv(WALK).unwrap().rows(0, 60).clone_owned();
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

#[test]
fn recovers_a_periodic_latent_structure() {
    // Three cycles, trained on the even frames.
    let all = periodic(90);
    let rms = (all.iter().map(|v| v * v).sum::<f64>() / all.len() as f64).sqrt();
    let (init_mean, _, _) = held_out(&all, &GpdmParams::new().max_iterations(0));
    let (mean, worst, x) = held_out(&all, &GpdmParams::new());
    assert!(mean < 0.1 * rms, "mean held-out error {mean} vs rms {rms}");
    assert!(
        mean < 0.5 * init_mean,
        "trained {mean} vs PCA start {init_mean}"
    );
    assert!(
        worst < 0.25 * rms,
        "worst held-out error {worst} vs rms {rms}"
    );
    // The latent path is closed: one period (15 training frames) later it comes back
    // near its start, much nearer than half a period away.
    let d_period = (x.row(0) - x.row(15)).norm();
    let d_half = (x.row(0) - x.row(7)).norm();
    assert!(
        d_period < 0.5 * d_half,
        "period distance {d_period} vs half period {d_half}"
    );
}

#[test]
fn same_seed_same_synthesis_and_json_round_trip() {
    let y = read_matrix_csv(WALK).unwrap().rows(0, 50).clone_owned();
    let model = GpdmParams::new().max_iterations(40).fit(&y).unwrap();
    let keys = [(0.0, 0), (20.0, 30), (49.0, 45)];
    let a = SegmentSampler::new()
        .seed(7)
        .sample_path(&model, &keys)
        .unwrap();
    let b = SegmentSampler::new()
        .seed(7)
        .sample_path(&model, &keys)
        .unwrap();
    let c = SegmentSampler::new()
        .seed(8)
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
    for key in [
        "data",
        "mean",
        "latent",
        "kernel_pose",
        "kernel_dynamics",
        "scales",
        "balance",
        "objective",
        "objective_initial",
        "iterations",
        "seconds",
        "trace",
    ] {
        assert!(value.get(key).is_some(), "missing {key}");
    }
}

#[test]
fn rejects_bad_input() {
    let mut y = periodic(20);
    y[(3, 4)] = f64::NAN;
    let err = GpdmParams::new().fit(&y).unwrap_err().to_string();
    assert!(err.contains("row 3") && err.contains("column 4"), "{err}");
    assert!(GpdmParams::new().latent_dim(0).fit(&periodic(20)).is_err());
    assert!(GpdmParams::new().fit(&periodic(3)).is_err());
    let model = GpdmParams::new()
        .max_iterations(5)
        .fit(&periodic(20))
        .unwrap();
    assert!(model.predict(&[0.0, f64::INFINITY, 0.0]).is_err());
    assert!(model.predict(&[0.0, 0.0]).is_err());
    assert!(SegmentSampler::new()
        .sample(&model, 0.0, 40.0, 10, 0)
        .is_err());
    assert!(SegmentSampler::new()
        .step_size(0.0)
        .sample(&model, 0.0, 5.0, 10, 0)
        .is_err());
}

#[test]
fn long_clips_are_subsampled_and_sampled_in_clip_frames() {
    let y = periodic(90);
    let model = GpdmParams::new()
        .max_training_frames(30)
        .max_iterations(30)
        .fit(&y)
        .unwrap();
    assert_eq!(model.frame_stride(), 3);
    assert_eq!(model.latent().nrows(), 30);
    assert_eq!(model.last_clip_frame(), 87.0);
    let path = SegmentSampler::new()
        .sample_path(&model, &[(0.0, 0), (45.0, 20), (87.0, 40)])
        .unwrap();
    let p = SegmentSampler::path_point(&model, 45.0);
    assert!((path[(20, 0)] - p[0]).abs() < 1e-12);
    // Clip frame 45 is training frame 15.
    assert!((p[1] - model.latent()[(15, 1)]).abs() < 1e-12);
    assert!(SegmentSampler::new()
        .sample(&model, 0.0, 88.0, 5, 0)
        .is_err());
}
