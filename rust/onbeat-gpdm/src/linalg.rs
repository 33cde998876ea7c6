//! Dense symmetric positive definite kernels: Cholesky, inverse, products.
//!
//! The objective needs the full inverse of two N x N kernel matrices per evaluation (its
//! gradient contracts `K^-1` with every `dK/dtheta`), so this is the cost centre of
//! training. The factorisation and the inverse are faer's (`llt::factor::cholesky_in_place`
//! and `llt::inverse::inverse`, sequential, on views of the caller's nalgebra storage, with
//! the scratch memory allocated once per matrix size so that an evaluation does not
//! allocate); the products stay on `matrixmultiply`'s packed GEMM, which nalgebra uses too.
//!
//! Why faer and not the blocked Cholesky/inverse this module had before (issue 8: keep
//! hand-written code only where it is measurably better): on the pose kernel matrices of
//! the walk, factorisation + inverse, best / median ms on the shared 2-core machine
//! (`cargo run --release -p onbeat-gpdm --features compare-libraries --example
//! vs_libraries -- linalg`, which keeps the old code as `blocked.rs` for the comparison):
//! N = 136: blocked 0.416 / 0.483, faer 0.24 0.357 / 0.634, nalgebra 1.74 / 7.9;
//! N = 500: blocked 55.1 / 85.3, faer 45.8 / 78.6, nalgebra 517 / 652;
//! N = 1000: blocked 703 / 855, faer 469 / 618, nalgebra 7695 / 10018.
//! Accuracy `max |A A^-1 - I|` with noise precision 1e4 (late training): blocked 1.1e-10 to
//! 3.2e-10, faer 7.6e-11 to 1.7e-10, nalgebra 8.5e-12 to 2.6e-11 (~1e-14 for all three at
//! the start of training). nalgebra is 4-17x slower; faer is level at N = 136 and 1.2-1.5x
//! faster at N >= 500.
//!
//! The objective agrees between the two implementations to rounding: on the periodic
//! training test's data, value and gradient relative differences 4e-16 / 1.4e-15 at the PCA
//! start and 8e-12 / 6e-10 at the trained point, where the pose noise precision sits at
//! its bound 1e6 and `K_Y` is ill-conditioned (noise-free data). Such differences change
//! the L-BFGS path after some 36 iterations (the trace agrees to 1e-9 until then) and the
//! training ends in a different local optimum: neither implementation's optimum is
//! systematically better (`tests/training.rs` documents the sweep over 24 variants of the
//! periodic signal).
//!
//! A matrix that is not positive definite (a pivot `<= 0` or NaN, faer's
//! `LltError::NonPositivePivot`) gives `None`; no regularisation is added (the jitter is
//! the kernels' noise term, a parameter of the model).

use nalgebra::DMatrix;

/// Column-block width of [`syrk_nt`].
const BLOCK: usize = 64;

/// `C = alpha * op(A) * op(B) + beta * C` on strided column-major storage (public for
/// `examples/vs_libraries`, whose blocked factorisation calls it too).
///
/// # Safety
/// The pointers must address matrices of the given shapes and strides, and C must not
/// overlap A or B.
#[allow(clippy::too_many_arguments)]
pub unsafe fn dgemm_raw(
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
    gemm_whole(alpha, a, b, false, beta, c)
}

/// `C = alpha * A * B^T + beta * C` for whole column-major matrices.
pub fn gemm_nt(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    gemm_whole(alpha, a, b, true, beta, c)
}

/// [`gemm`] (`transposed` false) and [`gemm_nt`] (true): B or B^T read through its
/// strides, without a copy.
fn gemm_whole(
    alpha: f64,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    transposed: bool,
    beta: f64,
    c: &mut DMatrix<f64>,
) {
    let (m, k) = (a.nrows(), a.ncols());
    // op(B) is k x n with row stride rsb and column stride csb.
    let (bk, n, rsb, csb) = if transposed {
        (b.ncols(), b.nrows(), b.nrows() as isize, 1)
    } else {
        (b.nrows(), b.ncols(), 1, b.nrows() as isize)
    };
    assert_eq!(k, bk);
    assert_eq!((c.nrows(), c.ncols()), (m, n));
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
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            1,
            m as isize,
        )
    }
}

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{MatMut, MatRef, Par};

/// faer's scratch memory for the factorisation and the inverse of matrices up to
/// `n x n`. Allocate once per matrix size.
pub struct CholeskyScratch {
    n: usize,
    stack: MemBuffer,
}

impl CholeskyScratch {
    /// Scratch for matrices up to `n x n`.
    pub fn new(n: usize) -> Self {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default())
            .or(llt::inverse::inverse_scratch::<f64>(n, Par::Seq));
        CholeskyScratch {
            n,
            stack: MemBuffer::new(req),
        }
    }
}

/// The leading `n x n` block of a column-major matrix as a faer view.
fn block_mut(a: &mut DMatrix<f64>, n: usize) -> MatMut<'_, f64> {
    let ld = a.nrows();
    assert!(n <= ld && n <= a.ncols());
    let len = if n == 0 { 0 } else { ld * (n - 1) + n };
    MatMut::from_column_major_slice_with_stride_mut(&mut a.as_mut_slice()[..len], n, n, ld)
}

fn block_ref(a: &DMatrix<f64>, n: usize) -> MatRef<'_, f64> {
    let ld = a.nrows();
    assert!(n <= ld && n <= a.ncols());
    let len = if n == 0 { 0 } else { ld * (n - 1) + n };
    MatRef::from_column_major_slice_with_stride(&a.as_slice()[..len], n, n, ld)
}

/// In-place lower Cholesky factorisation of the leading `n x n` block of `a`
/// (column-major, leading dimension `a.nrows()`); only the lower triangle is read, the
/// strict upper one is scratch. Returns the log-determinant, or `None` when the matrix
/// is not positive definite.
pub fn cholesky_in_place(
    a: &mut DMatrix<f64>,
    n: usize,
    scratch: &mut CholeskyScratch,
) -> Option<f64> {
    assert!(
        n <= scratch.n,
        "scratch for {} x {}, matrix {n} x {n}",
        scratch.n,
        scratch.n
    );
    let mut l = block_mut(a, n);
    let stack = MemStack::new(&mut scratch.stack);
    llt::factor::cholesky_in_place(
        l.as_mut(),
        Default::default(),
        Par::Seq,
        stack,
        Default::default(),
    )
    .ok()?;
    Some((0..n).map(|i| 2.0 * l[(i, i)].ln()).sum())
}

/// Inverse of an SPD matrix from its lower Cholesky factor `l` (leading `n x n` block,
/// from [`cholesky_in_place`] with the same scratch size): `inv = L^-T L^-1`, full
/// (both triangles) in the leading `n x n` block of `inv`.
pub fn spd_inverse_from_cholesky(
    l: &DMatrix<f64>,
    n: usize,
    scratch: &mut CholeskyScratch,
    inv: &mut DMatrix<f64>,
) {
    assert!(
        n <= scratch.n,
        "scratch for {} x {}, matrix {n} x {n}",
        scratch.n,
        scratch.n
    );
    let stack = MemStack::new(&mut scratch.stack);
    llt::inverse::inverse(block_mut(inv, n), block_ref(l, n), Par::Seq, stack);
    mirror_lower_block(inv, n);
}

/// Copy the lower triangle of the leading `n x n` block onto the upper one.
pub fn mirror_lower_block(a: &mut DMatrix<f64>, n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            a[(j, i)] = a[(i, j)];
        }
    }
}

/// `C = alpha * A A^T + beta * C` for symmetric C (n x n, A n x k): only the lower block
/// triangle is multiplied (GEMM per column block), then mirrored: ~2/3 of the full GEMM
/// at n = 136, 1/2 for large n.
pub fn syrk_nt(alpha: f64, a: &DMatrix<f64>, beta: f64, c: &mut DMatrix<f64>) {
    let (n, k) = (a.nrows(), a.ncols());
    assert_eq!((c.nrows(), c.ncols()), (n, n));
    let ap = a.as_ptr();
    let cp = c.as_mut_ptr();
    let mut j0 = 0;
    while j0 < n {
        let j1 = (j0 + BLOCK).min(n);
        // SAFETY: a and c are distinct; indices inside their shapes.
        unsafe {
            dgemm_raw(
                n - j0,
                j1 - j0,
                k,
                alpha,
                ap.add(j0),
                1,
                n as isize,
                ap.add(j0),
                n as isize,
                1,
                beta,
                cp.add(j0 + j0 * n),
                1,
                n as isize,
            );
        }
        j0 = j1;
    }
    mirror_lower_block(c, n);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.4);
        &b * b.transpose() + DMatrix::identity(n, n) * (n as f64 * 0.1)
    }

    #[test]
    fn cholesky_and_inverse_match_nalgebra() {
        for n in [1, 5, 64, 65, 150, 200] {
            let a = spd(n);
            // A larger storage than the block, as the objective's buffers may be.
            let mut l = DMatrix::from_element(n + 3, n + 2, f64::NAN);
            l.view_mut((0, 0), (n, n)).copy_from(&a);
            let mut scratch = CholeskyScratch::new(n);
            let logdet = cholesky_in_place(&mut l, n, &mut scratch).unwrap();
            let reference = a.clone().cholesky().unwrap();
            let lref = reference.l();
            for j in 0..n {
                for i in j..n {
                    assert!((l[(i, j)] - lref[(i, j)]).abs() < 1e-10);
                }
            }
            let det_ref: f64 = (0..n).map(|i| 2.0 * lref[(i, i)].ln()).sum();
            assert!((logdet - det_ref).abs() < 1e-9);
            let mut inv = DMatrix::zeros(n + 3, n + 3);
            spd_inverse_from_cholesky(&l, n, &mut scratch, &mut inv);
            let inv = inv.view((0, 0), (n, n)).clone_owned();
            let err = (&a * &inv - DMatrix::identity(n, n)).amax();
            assert!(err < 1e-9, "n={n} err={err}");
            let b = DMatrix::from_fn(n, 7, |i, j| ((i * 3 + j * 5) % 11) as f64 - 5.0);
            let mut c = a.clone();
            syrk_nt(-0.5, &b, 2.0, &mut c);
            let expected = &a * 2.0 - &b * b.transpose() * 0.5;
            assert!((c - expected).amax() < 1e-9);
        }
    }

    #[test]
    fn cholesky_rejects_indefinite_and_nan() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(cholesky_in_place(&mut a, 2, &mut CholeskyScratch::new(2)).is_none());
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, f64::NAN]);
        assert!(cholesky_in_place(&mut a, 2, &mut CholeskyScratch::new(2)).is_none());
    }
}
