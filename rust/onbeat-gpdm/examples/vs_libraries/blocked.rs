//! The blocked Cholesky factorisation and SPD inverse that `src/linalg.rs` had before it
//! moved to faer (issue 8), kept here only so that `vs_libraries` can still measure it
//! against the libraries: blocked right-looking, every flop outside the `BLOCK x BLOCK`
//! diagonal blocks in `matrixmultiply`'s GEMM, caller-owned storage.

use nalgebra::DMatrix;
use onbeat_gpdm::linalg::dgemm_raw;

/// Panel width of the blocked algorithms.
const BLOCK: usize = 64;

/// Scratch of the blocked factorisation: the inverses of the diagonal blocks of L (kept
/// for the inverse) and a panel copy. Allocate once per matrix size.
pub struct CholeskyScratch {
    /// Row block I holds inv(L[I, I]) in its first `BLOCK` columns (n x BLOCK).
    diag_inv: DMatrix<f64>,
    /// Panel copy (n x BLOCK).
    panel: DMatrix<f64>,
}

impl CholeskyScratch {
    /// Scratch for matrices up to `n x n`.
    pub fn new(n: usize) -> Self {
        CholeskyScratch {
            diag_inv: DMatrix::zeros(n.max(1), BLOCK),
            panel: DMatrix::zeros(n.max(1), BLOCK),
        }
    }
}

/// Unblocked Cholesky of the `nb x nb` diagonal block at `k0` (in place, lower).
fn factor_diagonal_block(data: &mut [f64], ld: usize, k0: usize, nb: usize) -> Option<f64> {
    let mut logdet = 0.0;
    let k1 = k0 + nb;
    for j in k0..k1 {
        let ajj = data[j + j * ld];
        if ajj.is_nan() || ajj <= 0.0 {
            return None;
        }
        let ljj = ajj.sqrt();
        logdet += 2.0 * ljj.ln();
        data[j + j * ld] = ljj;
        let inv = 1.0 / ljj;
        for v in &mut data[j + 1 + j * ld..k1 + j * ld] {
            *v *= inv;
        }
        for c in j + 1..k1 {
            let f = data[c + j * ld];
            if f != 0.0 {
                let (left, right) = data.split_at_mut(c * ld);
                let src = &left[c + j * ld..k1 + j * ld];
                let dst = &mut right[c..k1];
                for (d, s) in dst.iter_mut().zip(src) {
                    *d -= f * s;
                }
            }
        }
    }
    Some(logdet)
}

/// Inverse of the lower triangular `nb x nb` block of `data` at `k0` into rows
/// `k0..k0+nb`, columns `0..nb` of `out` (zero above the diagonal).
fn invert_diagonal_block(data: &[f64], ld: usize, k0: usize, nb: usize, out: &mut DMatrix<f64>) {
    let ldo = out.nrows();
    let o = out.as_mut_slice();
    for j in 0..nb {
        let col = &mut o[k0 + j * ldo..k0 + nb + j * ldo];
        col.fill(0.0);
        col[j] = 1.0;
        for k in j..nb {
            let vk = col[k] / data[k0 + k + (k0 + k) * ld];
            col[k] = vk;
            if vk != 0.0 {
                let lcol = &data[k0 + k + 1 + (k0 + k) * ld..k0 + nb + (k0 + k) * ld];
                for (c, lv) in col[k + 1..].iter_mut().zip(lcol) {
                    *c -= vk * lv;
                }
            }
        }
    }
}

/// In-place lower Cholesky factorisation of the leading `n x n` block of `a`
/// (column-major, leading dimension `a.nrows()`); the strict upper triangle is left as is.
/// Returns the log-determinant, or `None` when the matrix is not positive definite.
///
/// Blocked right-looking: only the `BLOCK x BLOCK` diagonal blocks are factorised and
/// inverted unblocked; the panel solve `L21 = A21 inv(L11)^T` and the trailing update
/// `A22 -= L21 L21^T` are GEMMs.
pub fn cholesky_in_place(
    a: &mut DMatrix<f64>,
    n: usize,
    scratch: &mut CholeskyScratch,
) -> Option<f64> {
    let ld = a.nrows();
    assert!(n <= ld && n <= a.ncols() && n <= scratch.panel.nrows());
    let data = a.as_mut_slice();
    let mut logdet = 0.0;
    let mut k0 = 0;
    let ldp = scratch.panel.nrows();
    while k0 < n {
        let k1 = (k0 + BLOCK).min(n);
        let nb = k1 - k0;
        logdet += factor_diagonal_block(data, ld, k0, nb)?;
        invert_diagonal_block(data, ld, k0, nb, &mut scratch.diag_inv);
        if k1 < n {
            let m = n - k1;
            // Panel copy, then L21 = A21 inv(L11)^T.
            {
                let p = scratch.panel.as_mut_slice();
                for c in 0..nb {
                    p[c * ldp..c * ldp + m]
                        .copy_from_slice(&data[k1 + (k0 + c) * ld..n + (k0 + c) * ld]);
                }
            }
            let ldd = scratch.diag_inv.nrows();
            let base = data.as_mut_ptr();
            // SAFETY: panel and diag_inv are separate allocations; the output is the
            // panel's rows of `a`; the trailing update reads columns k0..k1 and writes
            // columns k1..n of `a`, disjoint regions; all inside the n x n block.
            unsafe {
                dgemm_raw(
                    m,
                    nb,
                    nb,
                    1.0,
                    scratch.panel.as_ptr(),
                    1,
                    ldp as isize,
                    scratch.diag_inv.as_ptr().add(k0),
                    ldd as isize,
                    1,
                    0.0,
                    base.add(k1 + k0 * ld),
                    1,
                    ld as isize,
                );
                let l21 = base.add(k1 + k0 * ld) as *const f64;
                dgemm_raw(
                    m,
                    m,
                    nb,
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

/// Inverse of an SPD matrix from its lower Cholesky factor `l` (leading `n x n` block)
/// and the scratch of that factorisation: `inv = L^-T L^-1`. `linv` ends up holding `L^-1`.
pub fn spd_inverse_from_cholesky(
    l: &DMatrix<f64>,
    n: usize,
    scratch: &CholeskyScratch,
    linv: &mut DMatrix<f64>,
    inv: &mut DMatrix<f64>,
) {
    let ld = l.nrows();
    let ldi = linv.nrows();
    assert!(n <= ldi && inv.nrows() == ldi);
    let ldd = scratch.diag_inv.nrows();
    let dinv = scratch.diag_inv.as_ptr();
    let lp = l.as_ptr();
    // Blocked forward substitution L Z = I, one column block J at a time:
    // Z[J,J] = inv(L[J,J]); below, R = -L[.., J] Z[J,J], then for each row block I:
    // Z[I,J] = inv(L[I,I]) R[I] and R[below I] -= L[below I, I] Z[I,J].
    {
        let li = linv.as_mut_slice();
        for j in 0..n {
            li[j * ldi..j * ldi + n].fill(0.0);
        }
    }
    let mut tmp = [0.0f64; BLOCK * BLOCK];
    let lip = linv.as_mut_ptr();
    let mut j0 = 0;
    while j0 < n {
        let j1 = (j0 + BLOCK).min(n);
        let nj = j1 - j0;
        // SAFETY: every pointer below addresses the n x n leading blocks of l, linv,
        // diag_inv (n x BLOCK) or the local tmp (BLOCK x BLOCK); outputs never overlap
        // their inputs (different matrices, or disjoint row ranges of linv).
        unsafe {
            for c in 0..nj {
                for r in c..nj {
                    *lip.add(j0 + r + (j0 + c) * ldi) = *dinv.add(j0 + r + c * ldd);
                }
            }
            if j1 < n {
                dgemm_raw(
                    n - j1,
                    nj,
                    nj,
                    -1.0,
                    lp.add(j1 + j0 * ld),
                    1,
                    ld as isize,
                    lip.add(j0 + j0 * ldi),
                    1,
                    ldi as isize,
                    0.0,
                    lip.add(j1 + j0 * ldi),
                    1,
                    ldi as isize,
                );
            }
            let mut i0 = j1;
            while i0 < n {
                let i1 = (i0 + BLOCK).min(n);
                let ni = i1 - i0;
                for c in 0..nj {
                    for r in 0..ni {
                        tmp[r + c * BLOCK] = *lip.add(i0 + r + (j0 + c) * ldi);
                    }
                }
                dgemm_raw(
                    ni,
                    nj,
                    ni,
                    1.0,
                    dinv.add(i0),
                    1,
                    ldd as isize,
                    tmp.as_ptr(),
                    1,
                    BLOCK as isize,
                    0.0,
                    lip.add(i0 + j0 * ldi),
                    1,
                    ldi as isize,
                );
                if i1 < n {
                    dgemm_raw(
                        n - i1,
                        nj,
                        ni,
                        -1.0,
                        lp.add(i1 + i0 * ld),
                        1,
                        ld as isize,
                        lip.add(i0 + j0 * ldi),
                        1,
                        ldi as isize,
                        1.0,
                        lip.add(i1 + j0 * ldi),
                        1,
                        ldi as isize,
                    );
                }
                i0 = i1;
            }
        }
        j0 = j1;
    }
    // inv = L^-T L^-1, lower triangle by column blocks, then mirrored:
    // inv[J.., J] = (L^-1[J.., J..])^T L^-1[J.., J] (rows of L^-1 above J vanish in J).
    let lip = linv.as_ptr();
    let ip = inv.as_mut_ptr();
    let mut j0 = 0;
    while j0 < n {
        let j1 = (j0 + BLOCK).min(n);
        // SAFETY: linv and inv are distinct matrices; all indices are inside n x n.
        unsafe {
            dgemm_raw(
                n - j0,
                j1 - j0,
                n - j0,
                1.0,
                lip.add(j0 + j0 * ldi),
                ldi as isize,
                1,
                lip.add(j0 + j0 * ldi),
                1,
                ldi as isize,
                0.0,
                ip.add(j0 + j0 * ldi),
                1,
                ldi as isize,
            );
        }
        j0 = j1;
    }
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
