//! Latent initialisation by PCA, as in the reference code.
//!
//! `X = Y U_d diag(1/sqrt(ev_d))`: the centred data projected on its first `d` principal
//! directions and whitened to unit variance (eigenvalues of `cov(Y)` with `N - 1`). The
//! objective is invariant to the sign of each latent axis; signs are fixed (largest
//! loading positive) only so that runs are reproducible.

use crate::error::GpdmError;
use nalgebra::{DMatrix, DVector};

/// Column means of `y`.
pub fn column_means(y: &DMatrix<f64>) -> DVector<f64> {
    let n = y.nrows().max(1) as f64;
    DVector::from_iterator(y.ncols(), y.column_iter().map(|c| c.sum() / n))
}

/// `y` minus its column means, and the means.
pub fn centre(y: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let mean = column_means(y);
    let mut c = y.clone();
    for (k, mut col) in c.column_iter_mut().enumerate() {
        col.add_scalar_mut(-mean[k]);
    }
    (c, mean)
}

/// Whitened PCA latent points (N x d) of centred data `y`.
pub fn pca_latent(y: &DMatrix<f64>, d: usize) -> Result<DMatrix<f64>, GpdmError> {
    let (n, dim) = (y.nrows(), y.ncols());
    if d > dim.min(n - 1) {
        return Err(GpdmError::InvalidParameter {
            name: "latent_dim",
            problem: format!(
                "{d} latent dimensions need at least {d} pose dimensions and {} frames (have {dim} and {n})",
                d + 1
            ),
        });
    }
    let cov = (y.transpose() * y) / ((n - 1) as f64);
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut order: Vec<usize> = (0..dim).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut x = DMatrix::zeros(n, d);
    for (c, &k) in order.iter().take(d).enumerate() {
        let ev = eig.eigenvalues[k];
        let floor = 1e-12 * eig.eigenvalues[order[0]].abs().max(1e-300);
        if ev.is_nan() || ev <= floor {
            return Err(GpdmError::Shape(format!(
                "the training poses span fewer than {d} dimensions (principal variance {c} is {ev:e})"
            )));
        }
        let mut u = eig.eigenvectors.column(k).clone_owned();
        let imax = u.iamax();
        if u[imax] < 0.0 {
            u.neg_mut();
        }
        let proj = y * u / ev.sqrt();
        x.column_mut(c).copy_from(&proj);
    }
    Ok(x)
}
