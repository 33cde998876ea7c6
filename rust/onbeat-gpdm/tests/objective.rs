//! The objective against the reference code's values and a direct dense computation, and
//! its gradient against finite differences.

use nalgebra::{DMatrix, DVector};
use onbeat_gpdm::init::{centre, pca_latent};
use onbeat_gpdm::objective::{pack, Objective, KAPPA_SQUARED};
use onbeat_gpdm::{read_matrix_csv, DynamicsKernel, PoseKernel};

fn walk() -> DMatrix<f64> {
    let y = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("the shared GPDM walk matrix");
    assert_eq!((y.nrows(), y.ncols()), (136, 90));
    centre(&y).0
}

/// The formula of the issue, term by term, with nalgebra's own Cholesky and inverse.
fn dense_objective(
    y: &DMatrix<f64>,
    x: &DMatrix<f64>,
    w: &DVector<f64>,
    p: &PoseKernel,
    k: &DynamicsKernel,
    lambda: f64,
) -> f64 {
    let (n, d) = (y.nrows(), y.ncols());
    let q = x.ncols();
    let ln2pi = (2.0 * std::f64::consts::PI).ln();
    let sq = |a: usize, b: usize| (x.row(a) - x.row(b)).norm_squared();
    let ky = DMatrix::from_fn(n, n, |i, j| {
        p.amplitude * (-p.inverse_width / 2.0 * sq(i, j)).exp()
            + if i == j { 1.0 / p.noise_precision } else { 0.0 }
    });
    let kyi = ky.clone().try_inverse().unwrap();
    let mut l = d as f64 * n as f64 / 2.0 * ln2pi + d as f64 / 2.0 * ky.determinant().ln();
    for c in 0..d {
        let yk = y.column(c);
        l += 0.5 * w[c] * w[c] * (yk.transpose() * &kyi * yk)[(0, 0)];
        l -= n as f64 * w[c].ln();
        l += w[c] * w[c] / (2.0 * KAPPA_SQUARED);
    }
    l += -(d as f64) * 2f64.ln()
        + d as f64 / 2.0 * (2.0 * std::f64::consts::PI * KAPPA_SQUARED).ln();
    l += p.amplitude.ln() + p.inverse_width.ln() + p.noise_precision.ln();
    let m = n - 1;
    let kx = DMatrix::from_fn(m, m, |i, j| {
        k.linear * x.row(i).dot(&x.row(j))
            + k.amplitude * (-k.inverse_width / 2.0 * sq(i, j)).exp()
            + if i == j { 1.0 / k.noise_precision } else { 0.0 }
    });
    let kxi = kx.clone().try_inverse().unwrap();
    let xout = x.rows(1, m);
    let dynamics = q as f64 * m as f64 / 2.0 * ln2pi
        + q as f64 / 2.0 * kx.determinant().ln()
        + 0.5 * (&kxi * xout * xout.transpose()).trace()
        + q as f64 / 2.0 * ln2pi
        + 0.5 * x.row(0).norm_squared();
    l += lambda * dynamics;
    l += k.linear.ln() + k.amplitude.ln() + k.inverse_width.ln() + k.noise_precision.ln();
    l
}

#[test]
fn initial_objective_equals_the_reference_code() {
    let y = walk();
    let x = pca_latent(&y, 3).unwrap();
    let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    for (balance, expected) in [(1.0, 8608.470), (30.0, 14859.342)] {
        let mut obj = Objective::new(y.clone(), 3, balance).unwrap();
        let v = obj.evaluate(&z, None).unwrap();
        assert!(
            (v - expected).abs() < 5e-3,
            "balance {balance}: {v} vs {expected}"
        );
    }
}

#[test]
fn objective_equals_dense_formula_off_the_start() {
    // A small problem away from the defaults, with non-unit W, so every term matters.
    let y = walk().rows(0, 40).clone_owned();
    let (y, _) = centre(&y);
    let mut x = pca_latent(&y, 3).unwrap();
    x[(3, 1)] += 0.3;
    let p = PoseKernel {
        amplitude: 1.7,
        inverse_width: 0.6,
        noise_precision: 20.0,
    };
    let k = DynamicsKernel {
        linear: 0.4,
        amplitude: 0.8,
        inverse_width: 1.9,
        noise_precision: 35.0,
    };
    let w = DVector::from_fn(y.ncols(), |i, _| 0.5 + 0.01 * i as f64);
    let mut obj = Objective::new(y.clone(), 3, 2.5).unwrap();
    obj.set_scales(&w).unwrap();
    let v = obj.evaluate(&pack(&x, &p, &k), None).unwrap();
    let direct = dense_objective(&y, &x, &w, &p, &k, 2.5);
    assert!(
        (v - direct).abs() < 1e-7 * direct.abs().max(1.0),
        "{v} vs {direct}"
    );
}

#[test]
fn gradient_matches_finite_differences() {
    let y = walk().rows(10, 30).clone_owned();
    let (y, _) = centre(&y);
    let mut x = pca_latent(&y, 3).unwrap();
    x[(5, 2)] -= 0.2;
    let p = PoseKernel {
        amplitude: 1.3,
        inverse_width: 0.8,
        noise_precision: 9.0,
    };
    let k = DynamicsKernel {
        linear: 0.6,
        amplitude: 0.3,
        inverse_width: 1.4,
        noise_precision: 12.0,
    };
    let z = pack(&x, &p, &k);
    let mut obj = Objective::new(y.clone(), 3, 4.0).unwrap();
    obj.set_scales(&DVector::from_fn(y.ncols(), |i, _| 0.8 + 0.02 * i as f64))
        .unwrap();
    let mut g = vec![0.0; z.len()];
    obj.evaluate(&z, Some(&mut g)).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..z.len() {
        let h = 1e-5;
        let mut zp = z.clone();
        zp[i] += h;
        let fp = obj.evaluate(&zp, None).unwrap();
        zp[i] -= 2.0 * h;
        let fm = obj.evaluate(&zp, None).unwrap();
        let fd = (fp - fm) / (2.0 * h);
        let err = (fd - g[i]).abs() / g[i].abs().max(1.0);
        worst = worst.max(err);
        assert!(
            err < 1e-5,
            "component {i}: analytic {} vs finite {fd}",
            g[i]
        );
    }
    assert!(worst > 0.0);
}

#[test]
fn scale_update_is_the_exact_minimiser_in_w() {
    let y = walk().rows(0, 30).clone_owned();
    let (y, _) = centre(&y);
    let x = pca_latent(&y, 3).unwrap();
    let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    let mut obj = Objective::new(y.clone(), 3, 1.0).unwrap();
    let before = obj.evaluate(&z, None).unwrap();
    let after = obj.update_scales(&z).unwrap();
    assert!(after < before);
    // The closed-form value equals a fresh evaluation at the new scales.
    let fresh = obj.evaluate(&z, None).unwrap();
    assert!(
        (after - fresh).abs() < 1e-8 * fresh.abs(),
        "{after} vs {fresh}"
    );
    // And it also holds when the cache cannot be used (a different last point).
    let mut z2 = z.clone();
    z2[0] += 0.01;
    obj.evaluate(&z2, None).unwrap();
    let again = obj.update_scales(&z).unwrap();
    assert!((again - obj.evaluate(&z, None).unwrap()).abs() < 1e-8 * fresh.abs());
    let w = obj.scales().clone();
    for k in [0, 7, 50] {
        for f in [0.99, 1.01] {
            let mut w2 = w.clone();
            w2[k] *= f;
            obj.set_scales(&w2).unwrap();
            assert!(obj.evaluate(&z, None).unwrap() > after);
        }
    }
}

#[test]
fn parallel_and_serial_evaluations_agree() {
    let y = walk();
    let x = pca_latent(&y, 3).unwrap();
    let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    let mut a = Objective::new(y.clone(), 3, 1.0).unwrap();
    let mut b = Objective::new(y, 3, 1.0).unwrap();
    a.set_parallel(true);
    b.set_parallel(false);
    let (mut ga, mut gb) = (vec![0.0; z.len()], vec![0.0; z.len()]);
    let va = a.evaluate(&z, Some(&mut ga)).unwrap();
    let vb = b.evaluate(&z, Some(&mut gb)).unwrap();
    assert_eq!(va, vb);
    assert_eq!(ga, gb);
}

#[test]
fn automatic_threads_give_the_serial_result() {
    let y = walk();
    let x = pca_latent(&y, 3).unwrap();
    let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    let mut a = Objective::new(y.clone(), 3, 1.0).unwrap();
    let mut b = Objective::new(y, 3, 1.0).unwrap();
    a.set_auto_threads();
    let (mut ga, mut gb) = (vec![0.0; z.len()], vec![0.0; z.len()]);
    let vb = b.evaluate(&z, Some(&mut gb)).unwrap();
    // Enough evaluations to use both modes and a probe.
    for _ in 0..2 * onbeat_gpdm::objective::AUTO_PROBE {
        let va = a.evaluate(&z, Some(&mut ga)).unwrap();
        assert_eq!(va, vb);
        assert_eq!(ga, gb);
    }
}
