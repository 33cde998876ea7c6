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
//! (`~ 2 N^3` flops in total with the blocked inverse) plus `~ 4 N^2 D` for the pose
//! data term; every buffer lives in [`Objective`] so evaluations do not allocate.

use crate::error::GpdmError;
use crate::kernels::{DynamicsKernel, PoseKernel};
use crate::linalg::{cholesky_in_place, gemm, gemm_nt, spd_inverse_from_cholesky, CholeskyScratch};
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

/// Per-evaluation buffers (allocated once).
struct Workspace {
    /// Squared latent distances, N x N.
    sq: DMatrix<f64>,
    /// Pose RBF part alpha*exp(..), N x N; later reused for G_Y o RBF.
    rbf_y: DMatrix<f64>,
    /// K_Y, then its Cholesky factor.
    k_y: DMatrix<f64>,
    /// K_Y^-1, then G_Y = dL/dK_Y.
    kinv_y: DMatrix<f64>,
    /// Scratch for L^-1 (N x N; also used for the dynamics block).
    linv: DMatrix<f64>,
    /// K_Y^-1 Y W, N x D.
    a: DMatrix<f64>,
    /// Dynamics blocks, (N-1) x (N-1).
    rbf_x: DMatrix<f64>,
    dot_x: DMatrix<f64>,
    k_x: DMatrix<f64>,
    kinv_x: DMatrix<f64>,
    linv_x: DMatrix<f64>,
    /// X_in, X_out and K_X^-1 X_out, (N-1) x d.
    x_in: DMatrix<f64>,
    x_out: DMatrix<f64>,
    b: DMatrix<f64>,
    /// G_X X_in, (N-1) x d.
    gx_xin: DMatrix<f64>,
    /// Cholesky scratch (shared by both kernels: they are factorised one after the other).
    chol: CholeskyScratch,
}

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
        let ws = Workspace {
            sq: DMatrix::zeros(n, n),
            rbf_y: DMatrix::zeros(n, n),
            k_y: DMatrix::zeros(n, n),
            kinv_y: DMatrix::zeros(n, n),
            linv: DMatrix::zeros(n, n),
            a: DMatrix::zeros(n, d),
            rbf_x: DMatrix::zeros(m, m),
            dot_x: DMatrix::zeros(m, m),
            k_x: DMatrix::zeros(m, m),
            kinv_x: DMatrix::zeros(m, m),
            linv_x: DMatrix::zeros(m, m),
            x_in: DMatrix::zeros(m, q),
            x_out: DMatrix::zeros(m, q),
            b: DMatrix::zeros(m, q),
            gx_xin: DMatrix::zeros(m, q),
            chol: CholeskyScratch::new(n),
        };
        Ok(Objective {
            yw: y.clone(),
            y,
            scales: DVector::from_element(d, 1.0),
            q,
            balance,
            quad: DVector::zeros(d),
            ws,
            evaluations: 0,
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
        for (k, wk) in w.iter().enumerate() {
            let src = self.y.column(k);
            self.yw.column_mut(k).copy_from(&(src * *wk));
        }
        Ok(())
    }

    /// Closed-form optimal scales at `z` (the W step of the alternation):
    /// `w_k = sqrt(N / (y_k^T K_Y^-1 y_k + 1/kappa^2))`, the exact minimiser of the
    /// objective in w for fixed X and kernels. Applies them and returns the new value.
    pub fn update_scales(&mut self, z: &[f64]) -> Result<f64, GpdmError> {
        self.evaluate(z, None)?;
        let n = self.frames() as f64;
        let w = self.quad.map(|qk| (n / (qk + 1.0 / KAPPA_SQUARED)).sqrt());
        self.set_scales(&w)?;
        self.evaluate(z, None)
    }

    /// Value at `z`, and the gradient into `grad` when given.
    pub fn evaluate(&mut self, z: &[f64], grad: Option<&mut [f64]>) -> Result<f64, GpdmError> {
        self.evaluate_parts(z, grad).map(|p| p.pose + p.dynamics)
    }

    /// Like [`Objective::evaluate`] but returns the pose and dynamics parts separately.
    pub fn evaluate_parts(
        &mut self,
        z: &[f64],
        mut grad: Option<&mut [f64]>,
    ) -> Result<ObjectiveParts, GpdmError> {
        let n = self.frames();
        let d = self.pose_dim();
        let q = self.q;
        let m = n - 1;
        assert_eq!(z.len(), self.len(), "packed parameter vector length");
        self.evaluations += 1;
        if let Some(i) = z.iter().position(|v| !v.is_finite()) {
            return Err(GpdmError::NonFinite {
                what: "parameter vector",
                row: i,
                column: 0,
            });
        }
        let xs = &z[..n * q];
        let pose = PoseKernel::from_log(&z[n * q..n * q + 3]);
        let dynk = DynamicsKernel::from_log(&z[n * q + 3..n * q + 7]);
        if let Some(g) = grad.as_deref_mut() {
            assert_eq!(g.len(), z.len(), "gradient length");
            g.fill(0.0);
        }
        let ws = &mut self.ws;

        // Squared distances between all latent points (symmetric: half computed).
        for j in 0..n {
            for i in j..n {
                let mut s = 0.0;
                for c in 0..q {
                    let t = xs[i + c * n] - xs[j + c * n];
                    s += t * t;
                }
                ws.sq[(i, j)] = s;
            }
        }
        mirror_lower(&mut ws.sq, n);

        // ---- pose term ----
        let half_gamma = -0.5 * pose.inverse_width;
        for j in 0..n {
            for i in j..n {
                ws.rbf_y[(i, j)] = pose.amplitude * (half_gamma * ws.sq[(i, j)]).exp();
            }
        }
        mirror_lower(&mut ws.rbf_y, n);
        ws.k_y.copy_from(&ws.rbf_y);
        let noise_y = 1.0 / pose.noise_precision;
        for i in 0..n {
            ws.k_y[(i, i)] += noise_y;
        }
        let logdet_y = cholesky_in_place(&mut ws.k_y, n, &mut ws.chol)
            .ok_or(GpdmError::NotPositiveDefinite { which: "pose" })?;
        spd_inverse_from_cholesky(&ws.k_y, n, &ws.chol, &mut ws.linv, &mut ws.kinv_y);
        gemm(1.0, &ws.kinv_y, &self.yw, 0.0, &mut ws.a);
        let mut fit = 0.0;
        for k in 0..d {
            let qk: f64 = self
                .yw
                .column(k)
                .iter()
                .zip(ws.a.column(k).iter())
                .map(|(u, v)| u * v)
                .sum();
            fit += qk;
            let wk = self.scales[k];
            self.quad[k] = qk / (wk * wk);
        }
        let dn = d as f64;
        let nn = n as f64;
        let sum_ln_w: f64 = self.scales.iter().map(|w| w.ln()).sum();
        let sum_w2: f64 = self.scales.iter().map(|w| w * w).sum();
        let pose_value = dn * nn / 2.0 * LN_2PI + dn / 2.0 * logdet_y + 0.5 * fit - nn * sum_ln_w
            + sum_w2 / (2.0 * KAPPA_SQUARED)
            - dn * std::f64::consts::LN_2
            + dn / 2.0 * (LN_2PI + KAPPA_SQUARED.ln())
            + z[n * q..n * q + 3].iter().sum::<f64>();

        if let Some(g) = grad.as_deref_mut() {
            // G_Y = 1/2 (D K^-1 - A A^T), in place of K^-1.
            ws.kinv_y.scale_mut(0.5 * dn);
            gemm_nt(-0.5, &ws.a, &ws.a, 1.0, &mut ws.kinv_y);
            let gy = &ws.kinv_y;
            // H = G o RBF; dL/dln amplitude = sum H, dL/dln gamma = sum H (-gamma/2 r^2).
            let mut sum_h = 0.0;
            let mut sum_hr = 0.0;
            for ((h, gv), s) in ws.rbf_y.iter_mut().zip(gy.iter()).zip(ws.sq.iter()) {
                *h *= gv;
                sum_h += *h;
                sum_hr += *h * s;
            }
            let trace_g: f64 = (0..n).map(|i| gy[(i, i)]).sum();
            let o = n * q;
            g[o] = sum_h + 1.0;
            g[o + 1] = half_gamma * sum_hr + 1.0;
            g[o + 2] = -trace_g * noise_y + 1.0;
            // dL/dx_i = -2 gamma sum_j H_ij (x_i - x_j).
            add_rbf_latent_gradient(&ws.rbf_y, xs, n, n, q, pose.inverse_width, g);
        }

        // ---- dynamics term ----
        for c in 0..q {
            for i in 0..m {
                ws.x_in[(i, c)] = xs[i + c * n];
                ws.x_out[(i, c)] = xs[i + 1 + c * n];
            }
        }
        gemm_nt(1.0, &ws.x_in, &ws.x_in, 0.0, &mut ws.dot_x);
        let half_gamma_x = -0.5 * dynk.inverse_width;
        for j in 0..m {
            for i in j..m {
                ws.rbf_x[(i, j)] = dynk.amplitude * (half_gamma_x * ws.sq[(i, j)]).exp();
            }
        }
        mirror_lower(&mut ws.rbf_x, m);
        for j in 0..m {
            for i in 0..m {
                ws.k_x[(i, j)] = ws.rbf_x[(i, j)] + dynk.linear * ws.dot_x[(i, j)];
            }
        }
        let noise_x = 1.0 / dynk.noise_precision;
        for i in 0..m {
            ws.k_x[(i, i)] += noise_x;
        }
        let logdet_x = cholesky_in_place(&mut ws.k_x, m, &mut ws.chol)
            .ok_or(GpdmError::NotPositiveDefinite { which: "dynamics" })?;
        spd_inverse_from_cholesky(&ws.k_x, m, &ws.chol, &mut ws.linv_x, &mut ws.kinv_x);
        gemm(1.0, &ws.kinv_x, &ws.x_out, 0.0, &mut ws.b);
        let fit_x: f64 = ws.x_out.iter().zip(ws.b.iter()).map(|(u, v)| u * v).sum();
        let x1_sq: f64 = (0..q).map(|c| xs[c * n] * xs[c * n]).sum();
        let qf = q as f64;
        let lambda = self.balance;
        let dyn_value = lambda
            * (qf * (m as f64) / 2.0 * LN_2PI
                + qf / 2.0 * logdet_x
                + 0.5 * fit_x
                + qf / 2.0 * LN_2PI
                + 0.5 * x1_sq)
            + z[n * q + 3..].iter().sum::<f64>();

        if let Some(g) = grad {
            // G_X = lambda/2 (d K_X^-1 - B B^T).
            ws.kinv_x.scale_mut(0.5 * lambda * qf);
            gemm_nt(-0.5 * lambda, &ws.b, &ws.b, 1.0, &mut ws.kinv_x);
            let gx = &ws.kinv_x;
            let mut sum_h = 0.0;
            let mut sum_hr = 0.0;
            let mut sum_lin = 0.0;
            for j in 0..m {
                for i in 0..m {
                    let gv = gx[(i, j)];
                    let h = ws.rbf_x[(i, j)] * gv;
                    ws.rbf_x[(i, j)] = h;
                    sum_h += h;
                    sum_hr += h * ws.sq[(i, j)];
                    sum_lin += gv * ws.dot_x[(i, j)];
                }
            }
            let trace_g: f64 = (0..m).map(|i| gx[(i, i)]).sum();
            let o = n * q + 3;
            g[o] = dynk.linear * sum_lin + 1.0;
            g[o + 1] = sum_h + 1.0;
            g[o + 2] = half_gamma_x * sum_hr + 1.0;
            g[o + 3] = -trace_g * noise_x + 1.0;
            // X_out: lambda K_X^-1 X_out; X_in: 2 c G_X X_in + RBF part.
            gemm(1.0, gx, &ws.x_in, 0.0, &mut ws.gx_xin);
            for c in 0..q {
                for i in 0..m {
                    g[i + 1 + c * n] += lambda * ws.b[(i, c)];
                    g[i + c * n] += 2.0 * dynk.linear * ws.gx_xin[(i, c)];
                }
                g[c * n] += lambda * xs[c * n];
            }
            add_rbf_latent_gradient(&ws.rbf_x, xs, n, m, q, dynk.inverse_width, g);
        }
        Ok(ObjectiveParts {
            pose: pose_value,
            dynamics: dyn_value,
        })
    }
}

/// Copy the lower triangle of the leading `n x n` block onto the upper one.
fn mirror_lower(a: &mut DMatrix<f64>, n: usize) {
    for j in 0..n {
        for i in j + 1..n {
            a[(j, i)] = a[(i, j)];
        }
    }
}

/// Add `dL/dx_i = -2 gamma sum_j H_ij (x_i - x_j)` for the first `m` latent points, where
/// `H = G o RBF` is symmetric `m x m` and `xs` is the column-major `n x q` latent matrix.
fn add_rbf_latent_gradient(
    h: &DMatrix<f64>,
    xs: &[f64],
    n: usize,
    m: usize,
    q: usize,
    gamma: f64,
    g: &mut [f64],
) {
    for i in 0..m {
        // Row i of symmetric H = column i.
        let col = h.column(i);
        let row_sum: f64 = col.iter().sum();
        for c in 0..q {
            let xc = &xs[c * n..c * n + m];
            let hx: f64 = col.iter().zip(xc).map(|(a, b)| a * b).sum();
            g[i + c * n] += -2.0 * gamma * (row_sum * xc[i] - hx);
        }
    }
}
