//! Dense symmetric positive definite kernels: Cholesky, inverse, products.
//!
//! The objective needs the full inverse of two N x N kernel matrices per evaluation (its
//! gradient contracts `K^-1` with every `dK/dtheta`), so this is the cost centre of
//! training. nalgebra's Cholesky is unblocked and its inverse solves against a dense
//! identity; here both are blocked so that almost all flops go through `matrixmultiply`'s
//! packed GEMM kernel, and all storage is caller-owned so that an evaluation does not
//! allocate.

use nalgebra::DMatrix;

/// Panel width of the blocked algorithms.
const BLOCK: usize = 64;

/// `C = alpha * op(A) * op(B) + beta * C` on strided column-major storage.
///
/// # Safety
/// The pointers must address matrices of the given shapes and strides, and C must not
/// overlap A or B.
#[allow(clippy::too_many_arguments)]
unsafe fn dgemm_raw(
    m: usize,
    n: usize,
    k: usize,
    alpha: f64,
    a: *const f64,
    rsa: isize,
    csa: isize,
    b: *const f64,
    rsb: isize,
    csb: isize,
    beta: f64,
    c: *mut f64,
    rsc: isize,
    csc: isize,
) {
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: forwarded from the caller's contract.
    unsafe { matrixmultiply::dgemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc) }
}

/// `C = alpha * A * B + beta * C` for whole column-major matrices.
pub fn gemm(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    assert_eq!(a.ncols(), b.nrows());
    assert_eq!((c.nrows(), c.ncols()), (a.nrows(), b.ncols()));
    let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
    // SAFETY: shapes checked above; c is a distinct &mut so it cannot alias a or b.
    unsafe {
        dgemm_raw(
            m,
            n,
            k,
            alpha,
            a.as_ptr(),
            1,
            m as isize,
            b.as_ptr(),
            1,
            k as isize,
            beta,
            c.as_mut_ptr(),
            1,
            m as isize,
        )
    }
}

/// `C = alpha * A * B^T + beta * C` for whole column-major matrices.
pub fn gemm_nt(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    assert_eq!(a.ncols(), b.ncols());
    assert_eq!((c.nrows(), c.ncols()), (a.nrows(), b.nrows()));
    let (m, k, n) = (a.nrows(), a.ncols(), b.nrows());
    // SAFETY: shapes checked above; c is a distinct &mut.
    unsafe {
        dgemm_raw(
            m,
            n,
            k,
            alpha,
            a.as_ptr(),
            1,
            m as isize,
            b.as_ptr(),
            n as isize,
            1,
            beta,
            c.as_mut_ptr(),
            1,
            m as isize,
        )
    }
}

/// In-place lower Cholesky factorisation of the leading `n x n` block of `a`
/// (column-major, leading dimension `a.nrows()`); the strict upper triangle is left as is.
/// Returns the log-determinant, or `None` when the matrix is not positive definite.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> Option<f64> {
    let ld = a.nrows();
    assert!(n <= ld && n <= a.ncols());
    let data = a.as_mut_slice();
    let mut logdet = 0.0;
    let mut k0 = 0;
    while k0 < n {
        let k1 = (k0 + BLOCK).min(n);
        // Unblocked right-looking factorisation of the panel (rows k0..n, cols k0..k1).
        for j in k0..k1 {
            let ajj = data[j + j * ld];
            if ajj.is_nan() || ajj <= 0.0 {
                return None;
            }
            let ljj = ajj.sqrt();
            logdet += 2.0 * ljj.ln();
            data[j + j * ld] = ljj;
            let inv = 1.0 / ljj;
            for v in &mut data[j + 1 + j * ld..n + j * ld] {
                *v *= inv;
            }
            for c in j + 1..k1 {
                let f = data[c + j * ld];
                if f != 0.0 {
                    let (left, right) = data.split_at_mut(c * ld);
                    let src = &left[c + j * ld..n + j * ld];
                    let dst = &mut right[c..n];
                    for (d, s) in dst.iter_mut().zip(src) {
                        *d -= f * s;
                    }
                }
            }
        }
        // Trailing update A22 -= L21 L21^T (both triangles: GEMM is faster than SYRK here).
        if k1 < n {
            let m = n - k1;
            let base = data.as_mut_ptr();
            // SAFETY: L21 occupies columns k0..k1, C = A22 columns k1..n: disjoint regions
            // of the same allocation, all inside the n x n leading block.
            unsafe {
                let l21 = base.add(k1 + k0 * ld) as *const f64;
                dgemm_raw(
                    m,
                    m,
                    k1 - k0,
                    -1.0,
                    l21,
                    1,
                    ld as isize,
                    l21,
                    ld as isize,
                    1,
                    1.0,
                    base.add(k1 + k1 * ld),
                    1,
                    ld as isize,
                );
            }
        }
        k0 = k1;
    }
    Some(logdet)
}

/// Inverse of an SPD matrix from its lower Cholesky factor `l` (leading `n x n` block):
/// `inv = L^-T L^-1`. `linv` is scratch (same size as `inv`) and ends up holding `L^-1`.
pub fn spd_inverse_from_cholesky(
    l: &DMatrix<f64>,
    n: usize,
    linv: &mut DMatrix<f64>,
    inv: &mut DMatrix<f64>,
) {
    let ld = l.nrows();
    let ldi = linv.nrows();
    assert!(n <= ldi && inv.nrows() == ldi);
    let ls = l.as_slice();
    let li = linv.as_mut_slice();
    // Column j of L^-1 by forward substitution in axpy form (contiguous inner loops).
    for j in 0..n {
        let col = &mut li[j * ldi..j * ldi + n];
        for v in &mut col[..j] {
            *v = 0.0;
        }
        col[j] = 1.0;
        for v in &mut col[j + 1..] {
            *v = 0.0;
        }
        for k in j..n {
            let vk = col[k] / ls[k + k * ld];
            col[k] = vk;
            if vk != 0.0 {
                let lcol = &ls[k + 1 + k * ld..n + k * ld];
                for (c, lv) in col[k + 1..].iter_mut().zip(lcol) {
                    *c -= vk * lv;
                }
            }
        }
    }
    // inv = L^-T L^-1, exploiting that row blocks of L^-1 below the diagonal vanish:
    // inv[:, J] = sum over row blocks P >= J of (L^-1[P, :])^T L^-1[P, J].
    let lip = linv.as_ptr();
    let ip = inv.as_mut_ptr();
    let mut j0 = 0;
    while j0 < n {
        let j1 = (j0 + BLOCK).min(n);
        // Rows j0..n of L^-1 are the only ones with nonzeros in columns j0..j1.
        // SAFETY: linv and inv are distinct matrices; all indices are inside n x n.
        unsafe {
            dgemm_raw(
                n,
                j1 - j0,
                n - j0,
                1.0,
                lip.add(j0),
                ldi as isize,
                1,
                lip.add(j0 + j0 * ldi),
                1,
                ldi as isize,
                0.0,
                ip.add(j0 * ldi),
                1,
                ldi as isize,
            );
        }
        j0 = j1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.4);
        &b * b.transpose() + DMatrix::identity(n, n) * (n as f64 * 0.1)
    }

    #[test]
    fn blocked_cholesky_and_inverse_match_nalgebra() {
        for n in [1, 5, 64, 65, 150] {
            let a = spd(n);
            let mut l = a.clone();
            let logdet = cholesky_in_place(&mut l, n).unwrap();
            let reference = a.clone().cholesky().unwrap();
            let lref = reference.l();
            for j in 0..n {
                for i in j..n {
                    assert!((l[(i, j)] - lref[(i, j)]).abs() < 1e-10);
                }
            }
            let det_ref: f64 = (0..n).map(|i| 2.0 * lref[(i, i)].ln()).sum();
            assert!((logdet - det_ref).abs() < 1e-9);
            let mut linv = DMatrix::zeros(n, n);
            let mut inv = DMatrix::zeros(n, n);
            spd_inverse_from_cholesky(&l, n, &mut linv, &mut inv);
            let err = (&a * &inv - DMatrix::identity(n, n)).amax();
            assert!(err < 1e-9, "n={n} err={err}");
        }
    }

    #[test]
    fn cholesky_rejects_indefinite() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(cholesky_in_place(&mut a, 2).is_none());
    }
}
