//! The log predictive variance `ln sigma^2(u)` of a latent point and its local quadratic
//! model, for the sampler's reliability term (`rho/2 ln sigma^2`, [`crate::hmc`]).
//!
//! Why a local model. The exact term costs a product with `K_Y^-1` per latent point, `N^2`
//! per point and energy evaluation; a segment's chain evaluates the energy about a
//! thousand times (80 proposals of 12 leapfrog steps), so on a 40 s target (1200 frames,
//! N = 172) sampling took about 35 s of CPU. The sampled points stay within a fraction
//! of a frame's step of their anchors (the anchor term's scale `tau`), where the second
//! order Taylor model of `ln sigma^2` around the anchor is what the chain sees: computed
//! once per anchor (`N^2 q`), it makes an energy evaluation `O(q^2)` per point for this
//! term. Its Hessian is replaced by its positive semi-definite part, so the model never
//! has a direction in which the energy falls without bound (a concave direction of the
//! true term is a ridge the anchor term keeps the chain off anyway).

use nalgebra::{DMatrix, SymmetricEigen};

use crate::model::Gpdm;

/// `ln sigma^2` at an anchor, its gradient and the PSD part of its Hessian (in latent
/// coordinates).
#[derive(Clone, Debug)]
pub(crate) struct LocalLogVariance {
    pub value: f64,
    pub gradient: Vec<f64>,
    pub hessian: DMatrix<f64>,
}

/// `ln sigma^2(u)`, its gradient and its (full) Hessian.
///
/// With `k_i = k_Y(u, x_i)`, `w = K^-1 k`, `dk_i/du = -gamma k_i (u - x_i)`:
/// `sigma^2 = s0 - k^T w`, `d sigma^2 = -2 dk^T w`,
/// `d2 sigma^2 = -2 (dk^T K^-1 dk + sum_i w_i d2k_i)` with
/// `d2k_i = k_i (gamma^2 (u - x_i)(u - x_i)^T - gamma I)`; then
/// `d ln s = d s / s` and `d2 ln s = d2 s / s - d ln s d ln s^T`.
pub(crate) fn log_variance_derivatives(gpdm: &Gpdm, u: &[f64]) -> (f64, Vec<f64>, DMatrix<f64>) {
    let x = gpdm.latent();
    let (n, q) = (x.nrows(), x.ncols());
    let pose = &gpdm.model().kernel_pose;
    let gamma = pose.inverse_width;
    let k = gpdm.cross_kernel(&DMatrix::from_row_slice(1, q, u));
    let kinv = gpdm.kinv();
    let w = kinv * &k;
    let var = (pose.self_variance() - k.dot(&w)).max(1e-300);
    let dk = DMatrix::from_fn(n, q, |i, c| -gamma * k[i] * (u[c] - x[(i, c)]));
    let kd = kinv * &dk;
    let g_var: Vec<f64> = (0..q).map(|c| -2.0 * dk.column(c).dot(&w)).collect();
    let mut h = DMatrix::zeros(q, q);
    for a in 0..q {
        for b in 0..q {
            let mut s = dk.column(a).dot(&kd.column(b));
            for i in 0..n {
                let (da, db) = (u[a] - x[(i, a)], u[b] - x[(i, b)]);
                let delta = if a == b { gamma } else { 0.0 };
                s += w[i] * k[i] * (gamma * gamma * da * db - delta);
            }
            h[(a, b)] = -2.0 * s;
        }
    }
    let g: Vec<f64> = g_var.iter().map(|v| v / var).collect();
    let mut hl = h / var;
    for a in 0..q {
        for b in 0..q {
            hl[(a, b)] -= g[a] * g[b];
        }
    }
    (var.ln(), g, hl)
}

/// The local model at `u` (see the module doc).
pub(crate) fn local_log_variance(gpdm: &Gpdm, u: &[f64]) -> LocalLogVariance {
    let (value, gradient, h) = log_variance_derivatives(gpdm, u);
    let sym = (&h + h.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let clamped = eig.eigenvalues.map(|l| l.max(0.0));
    let hessian =
        &eig.eigenvectors * DMatrix::from_diagonal(&clamped) * eig.eigenvectors.transpose();
    LocalLogVariance {
        value,
        gradient,
        hessian,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GpdmParams;

    #[test]
    fn derivatives_match_finite_differences_of_the_predictive_variance() {
        let y = DMatrix::from_fn(40, 6, |t, j| {
            let phi = std::f64::consts::TAU * t as f64 / 20.0;
            (phi + j as f64).sin() + 0.2 * (2.0 * phi + 0.3 * j as f64).cos()
        });
        // Few iterations (see the sampler's gradient test: round-off of sigma^2).
        let gpdm = GpdmParams::new().max_iterations(5).fit(&y).unwrap();
        let x = gpdm.latent();
        let ln_var = |u: &[f64]| gpdm.predict(u).unwrap().1.ln();
        for t in [3usize, 11, 27] {
            // Between two training points, off the path.
            let u: Vec<f64> = (0..3)
                .map(|c| 0.5 * (x[(t, c)] + x[(t + 1, c)]) + 0.01 * (c as f64 - 1.0))
                .collect();
            let (value, g, h) = log_variance_derivatives(&gpdm, &u);
            assert!((value - ln_var(&u)).abs() < 1e-9);
            let step = 1e-4;
            for a in 0..3 {
                let mut up = u.clone();
                up[a] += step;
                let mut um = u.clone();
                um[a] -= step;
                let fd = (ln_var(&up) - ln_var(&um)) / (2.0 * step);
                assert!(
                    (fd - g[a]).abs() <= 1e-4 * g[a].abs().max(1.0),
                    "point {t} gradient {a}: analytic {} vs finite {fd}",
                    g[a]
                );
                let (gp, gm) = (
                    log_variance_derivatives(&gpdm, &up).1,
                    log_variance_derivatives(&gpdm, &um).1,
                );
                for b in 0..3 {
                    let fd = (gp[b] - gm[b]) / (2.0 * step);
                    assert!(
                        (fd - h[(a, b)]).abs() <= 1e-3 * h[(a, b)].abs().max(1.0),
                        "point {t} Hessian ({a}, {b}): analytic {} vs finite {fd}",
                        h[(a, b)]
                    );
                }
            }
            let local = local_log_variance(&gpdm, &u);
            let eig = SymmetricEigen::new(local.hessian.clone());
            assert!(eig.eigenvalues.iter().all(|l| *l >= -1e-9 * h.norm()));
        }
    }
}
