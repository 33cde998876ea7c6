//! Short-term PCA (Xu, Takagi & Yoneyama 2009): the rhythm curve of a motion.
//!
//! The motion is cut into windows of `W` frames with 50 % overlap. In each window the 3J-dim
//! pose vectors are centred on the window mean and projected on their first principal
//! direction, taken from the smaller of two eigenproblems with the same top eigenvalue
//! `s^2`: the `W x W` Gram matrix `X X^T` (top eigenvector `u`: the coefficient curve
//! `C = s u`, the direction `B = X^T u / s`) when the window is shorter than the pose vector
//! (2 s at 30 fps is 60 frames, fewer than 3J for a real skeleton), else the `3J x 3J`
//! covariance `X^T X` (top eigenvector `B`, `C = X B`). An eigenproblem costs the cube of
//! its size: at 120 fps the window is 240 frames, and its 240 x 240 Gram matrix made the
//! analysis of a 3-minute clip of two joints take 20 s (a fuzz finding), where their
//! 6 x 6 covariance takes milliseconds.
//!
//! Consecutive directions are kept consistent (`B_k . B_{k-1} >= 0`, else both `B_k` and
//! `C_k` are negated), and the curves are joined by overlap-add with a Hann cross-fade
//! whose weights sum to one in every overlap, so the joined curve has no jump (and hence
//! no false extremum) at a window border. The first half of the first window and the last
//! half of the last window get full weight, where no other window covers them.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// The start frame of every window: hop `W/2`, and a last window aligned to the clip's
/// end so that every frame is covered by a full window.
pub(crate) fn window_starts(frames: usize, window: usize) -> Vec<usize> {
    let hop = (window / 2).max(1);
    let mut starts = Vec::new();
    let mut s = 0;
    while s + window <= frames {
        starts.push(s);
        s += hop;
    }
    if let Some(&last) = starts.last() {
        if last + window < frames {
            starts.push(frames - window);
        }
    }
    starts
}

/// The joined ST-PCA curve: one value per frame. `poses` is frame-major with `dim`
/// values per frame. Callers guarantee `frames >= window >= 2`.
pub(crate) fn stpca_curve(poses: &[f64], dim: usize, window: usize) -> Vec<f64> {
    let frames = poses.len() / dim;
    let starts = window_starts(frames, window);
    let mut acc = vec![0.0; frames];
    let mut wsum = vec![0.0; frames];
    let mut prev_dir: Option<DVector<f64>> = None;
    let n_windows = starts.len();
    for (k, &start) in starts.iter().enumerate() {
        let (mut coeffs, mut dir) =
            first_component(&poses[start * dim..(start + window) * dim], dim, window);
        if let Some(prev) = &prev_dir {
            if dir.dot(prev) < 0.0 {
                dir.neg_mut();
                coeffs.iter_mut().for_each(|c| *c = -*c);
            }
        }
        for (n, c) in coeffs.iter().enumerate() {
            let w = hann_weight(n, window, k == 0, k + 1 == n_windows);
            acc[start + n] += w * c;
            wsum[start + n] += w;
        }
        prev_dir = Some(dir);
    }
    acc.iter()
        .zip(&wsum)
        .map(|(a, w)| if *w > 1e-12 { a / w } else { 0.0 })
        .collect()
}

/// Periodic Hann weight `sin^2(pi (n + 1/2) / W)`: with hop `W/2` the weights of two
/// overlapping windows sum to one. The outer half of the first and of the last window
/// get weight one (no other window covers those frames).
fn hann_weight(n: usize, window: usize, first: bool, last: bool) -> f64 {
    let half = window as f64 / 2.0;
    let x = n as f64 + 0.5;
    if (first && x < half) || (last && x > half) {
        return 1.0;
    }
    let s = (std::f64::consts::PI * x / window as f64).sin();
    // Keep a small floor so that a frame covered by one window only (an irregular last
    // hop) is never divided by zero.
    (s * s).max(1e-6)
}

/// First principal component of one window: the coefficient curve (length `window`) and
/// the unit direction (length `dim`). A window without motion gives zeros.
fn first_component(block: &[f64], dim: usize, window: usize) -> (Vec<f64>, DVector<f64>) {
    first_component_by(block, dim, window, dim < window)
}

/// [`first_component`] from the covariance (`by_covariance`) or from the Gram matrix.
fn first_component_by(
    block: &[f64],
    dim: usize,
    window: usize,
    by_covariance: bool,
) -> (Vec<f64>, DVector<f64>) {
    let mut mean = vec![0.0; dim];
    for row in block.chunks(dim) {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v;
        }
    }
    mean.iter_mut().for_each(|m| *m /= window as f64);
    let x = DMatrix::from_fn(window, dim, |i, j| block[i * dim + j] - mean[j]);
    let (lambda, top) = if by_covariance {
        top_eigenpair(x.transpose() * &x)
    } else {
        top_eigenpair(&x * x.transpose())
    };
    // Relative threshold: rounding noise of a still pose is not a movement.
    let energy: f64 = block.iter().map(|v| v * v).sum();
    if lambda <= 1e-20 * energy.max(1e-300) {
        return (vec![0.0; window], DVector::zeros(dim));
    }
    if by_covariance {
        let coeffs = (&x * &top).iter().copied().collect();
        (coeffs, top)
    } else {
        let s = lambda.sqrt();
        let dir = x.transpose() * &top / s;
        let coeffs = (top * s).iter().copied().collect();
        (coeffs, dir)
    }
}

/// The largest eigenvalue of a symmetric matrix and its unit eigenvector.
fn top_eigenpair(m: DMatrix<f64>) -> (f64, DVector<f64>) {
    if m.is_empty() {
        return (0.0, DVector::zeros(m.nrows()));
    }
    let eig = SymmetricEigen::new(m);
    let (best, &lambda) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap_or((0, &0.0));
    (lambda, eig.eigenvectors.column(best).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_cover_every_frame() {
        for frames in [60, 61, 89, 90, 91, 200] {
            let starts = window_starts(frames, 60);
            assert_eq!(starts[0], 0);
            assert_eq!(starts.last().map(|s| s + 60), Some(frames));
        }
    }

    #[test]
    fn hann_weights_sum_to_one_in_overlap() {
        for n in 0..30 {
            let a = hann_weight(n + 30, 60, false, false);
            let b = hann_weight(n, 60, false, false);
            assert!((a + b - 1.0).abs() < 1e-12, "n={n}: {a}+{b}");
        }
    }

    #[test]
    fn curve_follows_a_one_dimensional_oscillation() {
        // One joint moving along a fixed direction: the curve is the oscillation itself
        // (up to sign and offset), with no break at window borders.
        let frames = 300;
        let dim = 3;
        let poses: Vec<f64> = (0..frames)
            .flat_map(|i| {
                let v = (i as f64 * 0.3).sin();
                [v, 2.0 * v, 0.5]
            })
            .collect();
        let curve = stpca_curve(&poses, dim, 60);
        let truth: Vec<f64> = (0..frames).map(|i| (i as f64 * 0.3).sin()).collect();
        let dot: f64 = curve.iter().zip(&truth).map(|(a, b)| a * b).sum();
        let na: f64 = curve.iter().map(|a| a * a).sum::<f64>().sqrt();
        let nb: f64 = truth.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(
            dot.abs() / (na * nb) > 0.99,
            "correlation {}",
            dot / (na * nb)
        );
    }

    #[test]
    fn joining_makes_no_false_extrema_at_window_borders() {
        // Two joints whose principal direction rotates slowly (so every window has its
        // own direction) oscillating at 1.9 s: every extremum is a real turn, one per
        // half cycle, none at the window borders (multiples of 30 frames).
        let frames = 600;
        let poses: Vec<f64> = (0..frames)
            .flat_map(|i| {
                let t = i as f64 / 30.0;
                let v = (2.0 * std::f64::consts::PI * t / 1.9).sin();
                let a = 0.3 * t; // direction angle drifts
                [
                    v * a.cos(),
                    v * a.sin(),
                    0.0,
                    0.5 * v * a.sin(),
                    -0.5 * v * a.cos(),
                    1.0,
                ]
            })
            .collect();
        let curve = stpca_curve(&poses, 6, 60);
        let ex = crate::extrema::local_extrema(&curve, 1e-9);
        let half_cycles = (frames as f64 / 30.0) / (1.9 / 2.0);
        assert!(
            (ex.len() as f64 - half_cycles).abs() <= 1.5,
            "{} extrema for {half_cycles:.1} half cycles",
            ex.len()
        );
        for w in ex.windows(2) {
            let gap = w[1].frame - w[0].frame;
            assert!(
                (24..=33).contains(&gap),
                "extrema {} and {}: not one half cycle apart",
                w[0].frame,
                w[1].frame
            );
        }
    }

    #[test]
    fn covariance_and_gram_give_the_same_component() {
        // A window of 12 frames of 2 joints: both eigenproblems are possible; the curve
        // and direction agree up to their joint sign.
        let (dim, window) = (6, 12);
        let block: Vec<f64> = (0..window * dim)
            .map(|k| ((k / dim) as f64 * 0.4 + (k % dim) as f64).sin() * (1.0 + (k % dim) as f64))
            .collect();
        let (c1, d1) = first_component_by(&block, dim, window, true);
        let (c2, d2) = first_component_by(&block, dim, window, false);
        let sign = d1.dot(&d2).signum();
        assert!((d1.dot(&d2).abs() - 1.0).abs() < 1e-9);
        for (a, b) in c1.iter().zip(&c2) {
            assert!((a - sign * b).abs() < 1e-9 * c1.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        }
        assert!(c1.iter().any(|v| v.abs() > 1e-3));
    }
}
