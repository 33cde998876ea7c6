//! The GPDM negative log posterior and its analytic gradient.
//!
//! This is exactly the objective of Wang, Fleet & Hertzmann's reference code (constants
//! included, so values can be compared with it):
//!
//! ```text
//! L = D N/2 ln 2pi + D/2 ln|K_Y| + 1/2 sum_k w_k^2 y_k^T K_Y^-1 y_k - N sum_k ln w_k
//!   + sum_k w_k^2/(2 kappa^2) - D ln 2 + D/2 ln(2 pi kappa^2)          (W prior)
//!   + sum ln(pose kernel params)
//!   + lambda [ d(N-1)/2 ln 2pi + d/2 ln|K_X| + 1/2 tr(K_X^-1 X_out X_out^T)
//!              + d/2 ln 2pi + 1/2 |x_1|^2 ]
//!   + sum ln(dynamics kernel params)
//! ```
//!
//! The optimisation variables are packed as `[X (column-major N x d), ln pose params (3),
//! ln dynamics params (4)]`; the scales `w` are held fixed here and updated in closed form
//! by the trainer. One evaluation costs two Cholesky factorisations and two SPD inverses
//! (`~ N^3` flops for each pair: a third each for `L`, `L^-1` and `L^-T L^-1`) plus
//! `~ 4 N^2 D` for the pose data term; every buffer lives in [`Objective`] so evaluations
//! do not allocate.

use crate::error::GpdmError;
use crate::kernels::{flushed_exp, DynamicsKernel, PoseKernel};
use crate::linalg::{
    cholesky_in_place, gemm, gemm_nt, spd_inverse_from_cholesky, syrk_nt, CholeskyScratch,
};
use nalgebra::{DMatrix, DVector};

/// Variance of the Gaussian prior on each scale w_k (the reference code's kappa^2).
pub const KAPPA_SQUARED: f64 = 1e6;

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// Number of kernel parameters after X in the packed vector.
pub const KERNEL_PARAMS: usize = PoseKernel::COUNT + DynamicsKernel::COUNT;

/// Pack latent points and kernels into the optimiser's vector.
pub fn pack(x: &DMatrix<f64>, pose: &PoseKernel, dynamics: &DynamicsKernel) -> Vec<f64> {
    let mut z = x.as_slice().to_vec();
    z.extend_from_slice(&pose.to_log());
    z.extend_from_slice(&dynamics.to_log());
    z
}

/// Unpack the optimiser's vector (inverse of [`pack`]).
pub fn unpack(z: &[f64], n: usize, q: usize) -> (DMatrix<f64>, PoseKernel, DynamicsKernel) {
    let x = DMatrix::from_column_slice(n, q, &z[..n * q]);
    let pose = PoseKernel::from_log(&z[n * q..n * q + PoseKernel::COUNT]);
    let dynamics = DynamicsKernel::from_log(&z[n * q + PoseKernel::COUNT..]);
    (x, pose, dynamics)
}

/// Buffers of the pose term (allocated once).
struct PoseWs {
    /// alpha*exp(..), N x N; later G_Y o RBF.
    rbf: DMatrix<f64>,
    /// K_Y, then its Cholesky factor.
    k: DMatrix<f64>,
    /// K_Y^-1, then G_Y = dL/dK_Y.
    kinv: DMatrix<f64>,
    /// K_Y^-1 Y W, N x D.
    a: DMatrix<f64>,
    chol: CholeskyScratch,
    /// This term's gradient (full packed length).
    grad: Vec<f64>,
}

/// Buffers of the dynamics term, (N-1) x (N-1) and (N-1) x d (allocated once).
struct DynWs {
    rbf: DMatrix<f64>,
    dot: DMatrix<f64>,
    k: DMatrix<f64>,
    kinv: DMatrix<f64>,
    x_in: DMatrix<f64>,
    x_out: DMatrix<f64>,
    /// K_X^-1 X_out.
    b: DMatrix<f64>,
    /// G_X X_in.
    gx_xin: DMatrix<f64>,
    chol: CholeskyScratch,
    grad: Vec<f64>,
}

/// Per-evaluation buffers. The two terms share only the (read-only) distances, so they
/// can run on two threads.
struct Workspace {
    /// Squared latent distances, N x N.
    sq: DMatrix<f64>,
    pose: PoseWs,
    dynamics: DynWs,
}

/// In automatic mode, every this many gradient evaluations the slower mode is re-timed.
pub const AUTO_PROBE: usize = 32;

/// How many threads an evaluation uses.
#[derive(Clone, Copy, Debug)]
enum Threads {
    One,
    Two,
    Auto(AutoThreads),
}

/// Moving averages of the wall seconds per gradient evaluation on one and two threads
/// (NaN until measured).
#[derive(Clone, Copy, Debug)]
struct AutoThreads {
    one: f64,
    two: f64,
    count: usize,
}

impl Default for AutoThreads {
    fn default() -> Self {
        AutoThreads {
            one: f64::NAN,
            two: f64::NAN,
            count: 0,
        }
    }
}

impl AutoThreads {
    /// Whether the next gradient evaluation should use two threads.
    fn choose(&self) -> bool {
        if self.one.is_nan() {
            return false;
        }
        if self.two.is_nan() {
            return true;
        }
        let faster_two = self.two < self.one;
        if self.count % AUTO_PROBE == AUTO_PROBE - 1 {
            !faster_two
        } else {
            faster_two
        }
    }

    fn record(&mut self, two: bool, seconds: f64) {
        let avg = if two { &mut self.two } else { &mut self.one };
        *avg = if avg.is_nan() {
            seconds
        } else {
            0.75 * *avg + 0.25 * seconds
        };
        self.count += 1;
    }
}

/// Below this many frames the two terms run on one thread (a thread costs ~20-50 us).
const PARALLEL_MIN_FRAMES: usize = 48;

/// The GPDM objective for one training matrix, with the current scales `w`.
pub struct Objective {
    /// Centred training poses, N x D.
    y: DMatrix<f64>,
    /// Y W (columns scaled by w).
    yw: DMatrix<f64>,
    scales: DVector<f64>,
    q: usize,
    balance: f64,
    /// y_k^T K_Y^-1 y_k at the last evaluated point (for the closed-form W update).
    quad: DVector<f64>,
    ws: Workspace,
    evaluations: usize,
    threads: Threads,
    /// Point and value of the last successful evaluation (for the free W step);
    /// `last_valid` is false after a failed evaluation or a change of scales.
    last_z: Vec<f64>,
    last_value: f64,
    last_valid: bool,
}

/// The parts of the objective at one point (for reports and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveParts {
    /// Pose likelihood incl. W prior and pose kernel prior.
    pub pose: f64,
    /// Weighted dynamics likelihood incl. dynamics kernel prior.
    pub dynamics: f64,
}

impl Objective {
    /// New objective on centred data `y` (N x D, N >= 3) with latent dimension `q` and
    /// dynamics weight `balance` (1 for the GPDM, D/q for the balanced GPDM); W = 1.
    pub fn new(y: DMatrix<f64>, q: usize, balance: f64) -> Result<Self, GpdmError> {
        let (n, d) = (y.nrows(), y.ncols());
        if n < 3 {
            return Err(GpdmError::Shape(format!(
                "need at least 3 training frames, got {n}"
            )));
        }
        if d == 0 || q == 0 {
            return Err(GpdmError::Shape(format!(
                "pose dimension {d} and latent dimension {q} must be positive"
            )));
        }
        if !(balance.is_finite() && balance > 0.0) {
            return Err(GpdmError::InvalidParameter {
                name: "balance",
                problem: format!("{balance} is not a positive finite number"),
            });
        }
        for j in 0..d {
            for i in 0..n {
                if !y[(i, j)].is_finite() {
                    return Err(GpdmError::NonFinite {
                        what: "training matrix",
                        row: i,
                        column: j,
                    });
                }
            }
        }
        let m = n - 1;
        let len = n * q + KERNEL_PARAMS;
        let ws = Workspace {
            sq: DMatrix::zeros(n, n),
            pose: PoseWs {
                rbf: DMatrix::zeros(n, n),
                k: DMatrix::zeros(n, n),
                kinv: DMatrix::zeros(n, n),
                a: DMatrix::zeros(n, d),
                chol: CholeskyScratch::new(n),
                grad: vec![0.0; len],
            },
            dynamics: DynWs {
                rbf: DMatrix::zeros(m, m),
                dot: DMatrix::zeros(m, m),
                k: DMatrix::zeros(m, m),
                kinv: DMatrix::zeros(m, m),
                x_in: DMatrix::zeros(m, q),
                x_out: DMatrix::zeros(m, q),
                b: DMatrix::zeros(m, q),
                gx_xin: DMatrix::zeros(m, q),
                chol: CholeskyScratch::new(m),
                grad: vec![0.0; len],
            },
        };
        // Serial by default: on a loaded machine the second thread waits for a core and
        // an evaluation takes longer than on one thread (measured: 2.98 ms vs 1.2 ms at
        // N = 136 under a load of 3 on 2 cores). The trainer uses `set_auto_threads`.
        let threads = Threads::One;
        Ok(Objective {
            yw: y.clone(),
            y,
            scales: DVector::from_element(d, 1.0),
            q,
            balance,
            quad: DVector::zeros(d),
            ws,
            evaluations: 0,
            threads,
            last_z: vec![0.0; len],
            last_value: f64::NAN,
            last_valid: false,
        })
    }

    /// Number of training frames N.
    pub fn frames(&self) -> usize {
        self.y.nrows()
    }

    /// Pose dimension D.
    pub fn pose_dim(&self) -> usize {
        self.y.ncols()
    }

    /// Latent dimension d.
    pub fn latent_dim(&self) -> usize {
        self.q
    }

    /// Length of the packed parameter vector.
    pub fn len(&self) -> usize {
        self.frames() * self.q + KERNEL_PARAMS
    }

    /// Always false (there is at least one frame); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The dynamics weight lambda.
    pub fn balance(&self) -> f64 {
        self.balance
    }

    /// The centred training matrix.
    pub fn data(&self) -> &DMatrix<f64> {
        &self.y
    }

    /// Current scales w.
    pub fn scales(&self) -> &DVector<f64> {
        &self.scales
    }

    /// Objective evaluations so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Run the pose and dynamics terms on two threads (default off; worth it on an idle
    /// multi-core machine). The result is identical either way.
    pub fn set_parallel(&mut self, on: bool) {
        self.threads = if on { Threads::Two } else { Threads::One };
    }

    /// Choose one or two threads per evaluation by measurement: the wall time of
    /// gradient evaluations is tracked for both modes (a moving average), the faster mode
    /// is used and the other one is re-timed every [`AUTO_PROBE`]-th evaluation, so a
    /// machine whose load changes is followed. The result is identical either way.
    pub fn set_auto_threads(&mut self) {
        self.threads = Threads::Auto(AutoThreads::default());
    }

    /// Replace the scales w (all must be positive and finite).
    pub fn set_scales(&mut self, w: &DVector<f64>) -> Result<(), GpdmError> {
        if w.len() != self.pose_dim() {
            return Err(GpdmError::Shape(format!(
                "{} scales for {} pose dimensions",
                w.len(),
                self.pose_dim()
            )));
        }
        if let Some(k) = w.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(GpdmError::InvalidParameter {
                name: "scales",
                problem: format!("w[{k}] = {} is not positive and finite", w[k]),
            });
        }
        self.scales.copy_from(w);
        // The cached value belongs to the old scales (update_scales refreshes it).
        self.last_valid = false;
        for (k, wk) in w.iter().enumerate() {
            let src = self.y.column(k);
            self.yw.column_mut(k).copy_from(&(src * *wk));
        }
        Ok(())
    }

    /// Closed-form optimal scales at `z` (the W step of the alternation):
    /// `w_k = sqrt(N / (y_k^T K_Y^-1 y_k + 1/kappa^2))`, the exact minimiser of the
    /// objective in w for fixed X and kernels. Applies them and returns the new value.
    ///
    /// Costs no evaluation when `z` was the last point evaluated (the usual case after an
    /// L-BFGS run): `y_k^T K_Y^-1 y_k` does not depend on w, and the objective depends on
    /// w only through `sum_k (w_k^2 (y_k^T K^-1 y_k + 1/kappa^2)/2 - N ln w_k)`.
    pub fn update_scales(&mut self, z: &[f64]) -> Result<f64, GpdmError> {
        let value = if self.last_valid && self.last_z.as_slice() == z {
            self.last_value
        } else {
            self.evaluate(z, None)?
        };
        let n = self.frames() as f64;
        let w_terms = |w: &DVector<f64>, quad: &DVector<f64>| -> f64 {
            w.iter()
                .zip(quad.iter())
                .map(|(wk, qk)| 0.5 * wk * wk * (qk + 1.0 / KAPPA_SQUARED) - n * wk.ln())
                .sum()
        };
        let before = w_terms(&self.scales, &self.quad);
        let w = self.quad.map(|qk| (n / (qk + 1.0 / KAPPA_SQUARED)).sqrt());
        let after = w_terms(&w, &self.quad);
        self.set_scales(&w)?;
        let new_value = value - before + after;
        self.last_value = new_value;
        self.last_valid = true;
        Ok(new_value)
    }

    /// Value at `z`, and the gradient into `grad` when given.
    pub fn evaluate(&mut self, z: &[f64], grad: Option<&mut [f64]>) -> Result<f64, GpdmError> {
        self.evaluate_parts(z, grad).map(|p| p.pose + p.dynamics)
    }

    /// Like [`Objective::evaluate`] but returns the pose and dynamics parts separately.
    pub fn evaluate_parts(
        &mut self,
        z: &[f64],
        grad: Option<&mut [f64]>,
    ) -> Result<ObjectiveParts, GpdmError> {
        let n = self.frames();
        let q = self.q;
        assert_eq!(z.len(), self.len(), "packed parameter vector length");
        self.evaluations += 1;
        self.last_valid = false;
        if let Some(i) = z.iter().position(|v| !v.is_finite()) {
            return Err(GpdmError::NonFinite {
                what: "parameter vector",
                row: i,
                column: 0,
            });
        }
        let xs = &z[..n * q];
        if let Some(g) = grad.as_deref() {
            assert_eq!(g.len(), z.len(), "gradient length");
        }
        let Workspace {
            sq,
            pose: pose_ws,
            dynamics: dyn_ws,
        } = &mut self.ws;

        // Squared distances between all latent points: only the lower triangle is
        // computed and read (everything downstream works on lower triangles).
        {
            let sqs = sq.as_mut_slice();
            for j in 0..n {
                for i in j..n {
                    let mut s = 0.0;
                    for c in 0..q {
                        let t = xs[i + c * n] - xs[j + c * n];
                        s += t * t;
                    }
                    sqs[i + j * n] = s;
                }
            }
        }
        let sq = &*sq;
        let want = grad.is_some();
        let pose_ln = &z[n * q..n * q + 3];
        let dyn_ln = &z[n * q + 3..n * q + 7];
        let (yw, scales, quad, balance) = (&self.yw, &self.scales, &mut self.quad, self.balance);
        let two = n >= PARALLEL_MIN_FRAMES
            && match &self.threads {
                Threads::One => false,
                Threads::Two => true,
                Threads::Auto(a) => a.choose(),
            };
        let started = std::time::Instant::now();
        let (pose_value, dyn_value) = if two {
            std::thread::scope(|scope| {
                let handle =
                    scope.spawn(|| dynamics_term(dyn_ws, sq, xs, dyn_ln, n, q, balance, want));
                let p = pose_term(pose_ws, sq, xs, pose_ln, yw, scales, quad, n, q, want);
                let d = match handle.join() {
                    Ok(d) => d,
                    Err(panic) => std::panic::resume_unwind(panic),
                };
                (p, d)
            })
        } else {
            (
                pose_term(pose_ws, sq, xs, pose_ln, yw, scales, quad, n, q, want),
                dynamics_term(dyn_ws, sq, xs, dyn_ln, n, q, balance, want),
            )
        };
        if let (Threads::Auto(a), true) = (&mut self.threads, want && n >= PARALLEL_MIN_FRAMES) {
            a.record(two, started.elapsed().as_secs_f64());
        }
        let (pose_value, dyn_value) = (pose_value?, dyn_value?);
        if let Some(g) = grad {
            for ((o, a), b) in g.iter_mut().zip(&pose_ws.grad).zip(&dyn_ws.grad) {
                *o = a + b;
            }
        }
        self.last_z.copy_from_slice(z);
        self.last_value = pose_value + dyn_value;
        self.last_valid = true;
        Ok(ObjectiveParts {
            pose: pose_value,
            dynamics: dyn_value,
        })
    }
}

/// The pose term (with the W prior and the pose kernel prior); its gradient goes to
/// `ws.grad` when `want_grad`. Also stores `y_k^T K_Y^-1 y_k` in `quad`.
#[allow(clippy::too_many_arguments)]
fn pose_term(
    ws: &mut PoseWs,
    sq: &DMatrix<f64>,
    xs: &[f64],
    ln_params: &[f64],
    yw: &DMatrix<f64>,
    scales: &DVector<f64>,
    quad: &mut DVector<f64>,
    n: usize,
    q: usize,
    want_grad: bool,
) -> Result<f64, GpdmError> {
    let d = yw.ncols();
    let pose = PoseKernel::from_log(ln_params);
    let half_gamma = -0.5 * pose.inverse_width;
    let noise = 1.0 / pose.noise_precision;
    // Lower triangles only: the Cholesky factorisation reads only the lower triangle of
    // K (the strict upper one is scratch), and the gradient mirrors H at the end.
    {
        let (rbf, k, sqs) = (ws.rbf.as_mut_slice(), ws.k.as_mut_slice(), sq.as_slice());
        for j in 0..n {
            let c = j * n;
            for i in j..n {
                let v = pose.amplitude * flushed_exp(half_gamma * sqs[c + i]);
                rbf[c + i] = v;
                k[c + i] = v;
            }
            k[c + j] += noise;
        }
    }
    let logdet = cholesky_in_place(&mut ws.k, n, &mut ws.chol)
        .ok_or(GpdmError::NotPositiveDefinite { which: "pose" })?;
    spd_inverse_from_cholesky(&ws.k, n, &mut ws.chol, &mut ws.kinv);
    gemm(1.0, &ws.kinv, yw, 0.0, &mut ws.a);
    let mut fit = 0.0;
    for k in 0..d {
        let qk: f64 = yw
            .column(k)
            .iter()
            .zip(ws.a.column(k).iter())
            .map(|(u, v)| u * v)
            .sum();
        fit += qk;
        let wk = scales[k];
        quad[k] = qk / (wk * wk);
    }
    let dn = d as f64;
    let nn = n as f64;
    let sum_ln_w: f64 = scales.iter().map(|w| w.ln()).sum();
    let sum_w2: f64 = scales.iter().map(|w| w * w).sum();
    let value = dn * nn / 2.0 * LN_2PI + dn / 2.0 * logdet + 0.5 * fit - nn * sum_ln_w
        + sum_w2 / (2.0 * KAPPA_SQUARED)
        - dn * std::f64::consts::LN_2
        + dn / 2.0 * (LN_2PI + KAPPA_SQUARED.ln())
        + ln_params.iter().sum::<f64>();
    if want_grad {
        let g = &mut ws.grad;
        g.fill(0.0);
        // G_Y = 1/2 (D K^-1 - A A^T), in place of K^-1.
        ws.kinv.scale_mut(0.5 * dn);
        syrk_nt(-0.5, &ws.a, 1.0, &mut ws.kinv);
        let gy = &ws.kinv;
        // H = G o RBF; dL/dln amplitude = sum H, dL/dln gamma = sum H (-gamma/2 r^2).
        // Lower triangle (G_Y and RBF are symmetric), off-diagonal entries counted twice.
        let (sum_h, sum_hr) = {
            let (hs, gs, ss) = (ws.rbf.as_mut_slice(), gy.as_slice(), sq.as_slice());
            let (mut diag_h, mut off_h, mut off_hr) = (0.0, 0.0, 0.0);
            for j in 0..n {
                let c = j * n;
                let h = hs[c + j] * gs[c + j];
                hs[c + j] = h;
                diag_h += h;
                for i in j + 1..n {
                    let h = hs[c + i] * gs[c + i];
                    hs[c + i] = h;
                    off_h += h;
                    off_hr += h * ss[c + i];
                }
            }
            (diag_h + 2.0 * off_h, 2.0 * off_hr)
        };
        let trace_g: f64 = (0..n).map(|i| gy[(i, i)]).sum();
        let o = n * q;
        g[o] = sum_h + 1.0;
        g[o + 1] = half_gamma * sum_hr + 1.0;
        g[o + 2] = -trace_g * noise + 1.0;
        // dL/dx_i = -2 gamma sum_j H_ij (x_i - x_j).
        add_rbf_latent_gradient(&ws.rbf, xs, n, n, q, pose.inverse_width, g);
    }
    Ok(value)
}

/// The weighted dynamics term (with the dynamics kernel prior); gradient to `ws.grad`.
#[allow(clippy::too_many_arguments)]
fn dynamics_term(
    ws: &mut DynWs,
    sq: &DMatrix<f64>,
    xs: &[f64],
    ln_params: &[f64],
    n: usize,
    q: usize,
    lambda: f64,
    want_grad: bool,
) -> Result<f64, GpdmError> {
    let m = n - 1;
    let dynk = DynamicsKernel::from_log(ln_params);
    for c in 0..q {
        for i in 0..m {
            ws.x_in[(i, c)] = xs[i + c * n];
            ws.x_out[(i, c)] = xs[i + 1 + c * n];
        }
    }
    gemm_nt(1.0, &ws.x_in, &ws.x_in, 0.0, &mut ws.dot);
    let half_gamma = -0.5 * dynk.inverse_width;
    let noise = 1.0 / dynk.noise_precision;
    // Lower triangles only (as in the pose term); `sq` is N x N, the others m x m.
    {
        let (rbf, k, dot, sqs) = (
            ws.rbf.as_mut_slice(),
            ws.k.as_mut_slice(),
            ws.dot.as_slice(),
            sq.as_slice(),
        );
        for j in 0..m {
            let c = j * m;
            for i in j..m {
                let v = dynk.amplitude * flushed_exp(half_gamma * sqs[i + j * n]);
                rbf[c + i] = v;
                k[c + i] = v + dynk.linear * dot[c + i];
            }
            k[c + j] += noise;
        }
    }
    let logdet = cholesky_in_place(&mut ws.k, m, &mut ws.chol)
        .ok_or(GpdmError::NotPositiveDefinite { which: "dynamics" })?;
    spd_inverse_from_cholesky(&ws.k, m, &mut ws.chol, &mut ws.kinv);
    gemm(1.0, &ws.kinv, &ws.x_out, 0.0, &mut ws.b);
    let fit: f64 = ws.x_out.iter().zip(ws.b.iter()).map(|(u, v)| u * v).sum();
    let x1_sq: f64 = (0..q).map(|c| xs[c * n] * xs[c * n]).sum();
    let qf = q as f64;
    let value = lambda
        * (qf * (m as f64) / 2.0 * LN_2PI
            + qf / 2.0 * logdet
            + 0.5 * fit
            + qf / 2.0 * LN_2PI
            + 0.5 * x1_sq)
        + ln_params.iter().sum::<f64>();
    if want_grad {
        let g = &mut ws.grad;
        g.fill(0.0);
        // G_X = lambda/2 (d K_X^-1 - B B^T).
        ws.kinv.scale_mut(0.5 * lambda * qf);
        gemm_nt(-0.5 * lambda, &ws.b, &ws.b, 1.0, &mut ws.kinv);
        let gx = &ws.kinv;
        // Lower triangle, off-diagonal entries counted twice (all three are symmetric).
        let (sum_h, sum_hr, sum_lin) = {
            let (hs, gs, dot, ss) = (
                ws.rbf.as_mut_slice(),
                gx.as_slice(),
                ws.dot.as_slice(),
                sq.as_slice(),
            );
            let (mut diag_h, mut diag_lin) = (0.0, 0.0);
            let (mut off_h, mut off_hr, mut off_lin) = (0.0, 0.0, 0.0);
            for j in 0..m {
                let c = j * m;
                let gv = gs[c + j];
                let h = hs[c + j] * gv;
                hs[c + j] = h;
                diag_h += h;
                diag_lin += gv * dot[c + j];
                for i in j + 1..m {
                    let gv = gs[c + i];
                    let h = hs[c + i] * gv;
                    hs[c + i] = h;
                    off_h += h;
                    off_hr += h * ss[i + j * n];
                    off_lin += gv * dot[c + i];
                }
            }
            (diag_h + 2.0 * off_h, 2.0 * off_hr, diag_lin + 2.0 * off_lin)
        };
        let trace_g: f64 = (0..m).map(|i| gx[(i, i)]).sum();
        let o = n * q + 3;
        g[o] = dynk.linear * sum_lin + 1.0;
        g[o + 1] = sum_h + 1.0;
        g[o + 2] = half_gamma * sum_hr + 1.0;
        g[o + 3] = -trace_g * noise + 1.0;
        // X_out: lambda K_X^-1 X_out; X_in: 2 c G_X X_in + RBF part.
        gemm(1.0, gx, &ws.x_in, 0.0, &mut ws.gx_xin);
        for c in 0..q {
            for i in 0..m {
                g[i + 1 + c * n] += lambda * ws.b[(i, c)];
                g[i + c * n] += 2.0 * dynk.linear * ws.gx_xin[(i, c)];
            }
            g[c * n] += lambda * xs[c * n];
        }
        add_rbf_latent_gradient(&ws.rbf, xs, n, m, q, dynk.inverse_width, g);
    }
    Ok(value)
}

/// Add `dL/dx_i = -2 gamma sum_j H_ij (x_i - x_j)` for the first `m` latent points, where
/// `H = G o RBF` is symmetric `m x m` (only its lower triangle is read) and `xs` is the
/// column-major `n x q` latent matrix. Each pair `i > j` adds `t = H_ij (x_i - x_j)` to
/// point i and `-t` to point j (the diagonal terms vanish).
fn add_rbf_latent_gradient(
    h: &DMatrix<f64>,
    xs: &[f64],
    n: usize,
    m: usize,
    q: usize,
    gamma: f64,
    g: &mut [f64],
) {
    let ld = h.nrows();
    let hs = h.as_slice();
    let f = -2.0 * gamma;
    for c in 0..q {
        let xc = &xs[c * n..c * n + m];
        let gc = &mut g[c * n..c * n + m];
        for j in 0..m {
            let col = &hs[j + 1 + j * ld..m + j * ld];
            let xj = xc[j];
            let (head, tail) = gc.split_at_mut(j + 1);
            let mut acc = 0.0;
            for ((gi, hv), xi) in tail.iter_mut().zip(col).zip(&xc[j + 1..]) {
                let t = hv * (xi - xj);
                *gi += f * t;
                acc += t;
            }
            head[j] -= f * acc;
        }
    }
}
