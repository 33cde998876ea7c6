//! A learned GPDM: its parameters, the JSON model format, and mean/variance prediction.

use crate::error::GpdmError;
use crate::kernels::{DynamicsKernel, PoseKernel};
use crate::lbfgs::StopReason;
use crate::linalg::{cholesky_in_place, gemm, spd_inverse_from_cholesky, CholeskyScratch};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The JSON model of the issue (field names are part of the CLI's interface).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpdmModel {
    /// The N x D centred training matrix, one frame a row.
    pub data: Vec<Vec<f64>>,
    /// The column means removed from the data.
    pub mean: Vec<f64>,
    /// Latent points, N x d, one frame a row.
    pub latent: Vec<Vec<f64>>,
    pub kernel_pose: PoseKernel,
    pub kernel_dynamics: DynamicsKernel,
    /// Per-dimension scales w (length D).
    pub scales: Vec<f64>,
    /// Dynamics weight lambda (1 = GPDM, D/d = balanced).
    pub balance: f64,
    /// Objective at the returned parameters.
    pub objective: f64,
    /// Objective at the initial point.
    pub objective_initial: f64,
    /// Optimiser iterations.
    pub iterations: usize,
    /// Training wall-clock seconds.
    pub seconds: f64,
    /// `[iteration, seconds since start, objective]` for every iteration (0 = start).
    pub trace: Vec<[f64; 3]>,
    /// Why training stopped.
    #[serde(default)]
    pub stop_reason: Option<StopReason>,
    /// Clip frames per training frame: training frame i is clip frame `i * frame_stride`
    /// (1 unless a long clip was subsampled to bound training cost).
    #[serde(default = "one")]
    pub frame_stride: usize,
    /// Objective evaluations (with gradient or not) during training.
    #[serde(default)]
    pub evaluations: usize,
}

fn one() -> usize {
    1
}

impl GpdmModel {
    /// The fields every JSON model has (the issue's; `stop_reason`, `frame_stride` and
    /// `evaluations` came later and may be missing from an older file): the one list
    /// the format's tests, the library's and the CLI's, check a written model against.
    pub const REQUIRED_KEYS: [&'static str; 12] = [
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
    ];
}

/// A learned GPDM ready for prediction.
#[derive(Clone, Debug)]
pub struct Gpdm {
    model: GpdmModel,
    /// Centred data, N x D.
    y: DMatrix<f64>,
    mean: DVector<f64>,
    latent: DMatrix<f64>,
    /// K_Y^-1.
    kinv: DMatrix<f64>,
    /// K_Y^-1 Y (N x D).
    alpha: DMatrix<f64>,
    /// K_X^-1 X_out ((N-1) x d), for the dynamics mean `mu_X`.
    dyn_b: DMatrix<f64>,
}

fn rows_to_matrix(rows: &[Vec<f64>], what: &'static str) -> Result<DMatrix<f64>, GpdmError> {
    let n = rows.len();
    let c = rows.first().map_or(0, |r| r.len());
    let mut m = DMatrix::zeros(n, c);
    for (i, r) in rows.iter().enumerate() {
        if r.len() != c {
            return Err(GpdmError::Shape(format!(
                "{what}: row {i} has {} values, row 0 has {c}",
                r.len()
            )));
        }
        for (j, v) in r.iter().enumerate() {
            if !v.is_finite() {
                return Err(GpdmError::NonFinite {
                    what,
                    row: i,
                    column: j,
                });
            }
            m[(i, j)] = *v;
        }
    }
    Ok(m)
}

/// Rows of a matrix as vectors (for the JSON model).
pub(crate) fn matrix_to_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl Gpdm {
    /// Build from a model (validates shapes and values, factorises K_Y once).
    pub fn from_model(model: GpdmModel) -> Result<Self, GpdmError> {
        let y = rows_to_matrix(&model.data, "data")?;
        let latent = rows_to_matrix(&model.latent, "latent")?;
        let (n, d) = (y.nrows(), y.ncols());
        if latent.nrows() != n || n < 2 || latent.ncols() == 0 {
            return Err(GpdmError::Shape(format!(
                "{} latent rows for {n} data rows",
                latent.nrows()
            )));
        }
        if model.mean.len() != d || model.scales.len() != d {
            return Err(GpdmError::Shape(format!(
                "mean has {} and scales {} values for {d} pose dimensions",
                model.mean.len(),
                model.scales.len()
            )));
        }
        if model.frame_stride == 0 {
            return Err(GpdmError::InvalidParameter {
                name: "frame_stride",
                problem: "must be at least 1".into(),
            });
        }
        if !model.kernel_pose.is_valid() || !model.kernel_dynamics.is_valid() {
            return Err(GpdmError::InvalidParameter {
                name: "kernel",
                problem: "kernel parameters must be finite and in [1e-6, 1e6]".into(),
            });
        }
        let mut k = pose_gram(&latent, &model.kernel_pose);
        let mut scratch = CholeskyScratch::new(n);
        cholesky_in_place(&mut k, n, &mut scratch)
            .ok_or(GpdmError::NotPositiveDefinite { which: "pose" })?;
        let mut kinv = DMatrix::zeros(n, n);
        spd_inverse_from_cholesky(&k, n, &mut scratch, &mut kinv);
        let mut alpha = DMatrix::zeros(n, d);
        gemm(1.0, &kinv, &y, 0.0, &mut alpha);
        // Dynamics: K_X over x_1..x_{N-1}, B = K_X^-1 X_out.
        let m = n - 1;
        let q = latent.ncols();
        let dk = model.kernel_dynamics;
        let mut kx = DMatrix::from_fn(m, m, |i, j| {
            let s: f64 = (0..q)
                .map(|c| (latent[(i, c)] - latent[(j, c)]).powi(2))
                .sum();
            let dot: f64 = (0..q).map(|c| latent[(i, c)] * latent[(j, c)]).sum();
            dk.noise_free(dot, s)
        });
        for i in 0..m {
            kx[(i, i)] += 1.0 / dk.noise_precision;
        }
        let mut scratch_x = CholeskyScratch::new(m);
        cholesky_in_place(&mut kx, m, &mut scratch_x)
            .ok_or(GpdmError::NotPositiveDefinite { which: "dynamics" })?;
        let mut kinv_x = DMatrix::zeros(m, m);
        spd_inverse_from_cholesky(&kx, m, &mut scratch_x, &mut kinv_x);
        let x_out = latent.rows(1, m).clone_owned();
        let mut dyn_b = DMatrix::zeros(m, q);
        gemm(1.0, &kinv_x, &x_out, 0.0, &mut dyn_b);
        let mean = DVector::from_column_slice(&model.mean);
        Ok(Gpdm {
            dyn_b,
            model,
            y,
            mean,
            latent,
            kinv,
            alpha,
        })
    }

    /// Read a JSON model.
    pub fn from_json(text: &str) -> Result<Self, GpdmError> {
        Self::from_model(serde_json::from_str(text)?)
    }

    /// The JSON model.
    pub fn to_json(&self) -> Result<String, GpdmError> {
        Ok(serde_json::to_string(&self.model)?)
    }

    /// The model's parameters and training record.
    pub fn model(&self) -> &GpdmModel {
        &self.model
    }

    /// Latent points (N x d).
    pub fn latent(&self) -> &DMatrix<f64> {
        &self.latent
    }

    /// Centred training data (N x D).
    pub fn data(&self) -> &DMatrix<f64> {
        &self.y
    }

    /// Data mean (length D).
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// Clip frames per training frame (see [`GpdmModel::frame_stride`]).
    pub fn frame_stride(&self) -> usize {
        self.model.frame_stride
    }

    /// Last clip frame covered by the training frames.
    pub fn last_clip_frame(&self) -> f64 {
        ((self.latent.nrows() - 1) * self.model.frame_stride) as f64
    }

    /// Latent dimension d.
    pub fn latent_dim(&self) -> usize {
        self.latent.ncols()
    }

    /// Pose dimension D.
    pub fn pose_dim(&self) -> usize {
        self.y.ncols()
    }

    /// Mean pose-kernel correlation `exp(-inverse_width/2 |x_{t+1} - x_t|^2)` of
    /// consecutive latent points: near 1 when the model can interpolate between frames
    /// (what re-timing does), near 0 when consecutive frames have become unrelated.
    pub fn neighbour_correlation(&self) -> f64 {
        neighbour_correlation(&self.latent, self.model.kernel_pose.inverse_width)
    }

    /// Dynamics mean `mu_X(x) = X_out^T K_X^-1 k_X(x)` (the expected next latent point,
    /// one training frame later) and its Jacobian `d mu / dx` (q x q, row = output).
    pub fn dynamics_mean(&self, x: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
        let q = self.latent_dim();
        let m = self.dyn_b.nrows();
        let dk = &self.model.kernel_dynamics;
        let mut mu = vec![0.0; q];
        let mut jac = DMatrix::zeros(q, q);
        // The sampler calls this at every leapfrog step of every frame (67 % of a GPDM
        // transfer's time): the kernel's gradient is computed once per training point and
        // coordinate, not once per output coordinate as well (same values, same order of
        // accumulation, so the same bits).
        let mut xi = vec![0.0; q];
        let mut dk_dx = vec![0.0; q];
        for i in 0..m {
            let mut sq = 0.0;
            let mut dot = 0.0;
            for (c, xc) in x.iter().enumerate().take(q) {
                xi[c] = self.latent[(i, c)];
                sq += (xc - xi[c]).powi(2);
                dot += xc * xi[c];
            }
            let e = dk.amplitude * crate::kernels::flushed_exp(-0.5 * dk.inverse_width * sq);
            let k = dk.linear * dot + e;
            for c in 0..q {
                // d k_i / d x_c = linear x_i,c - gamma e_i (x_c - x_i,c).
                dk_dx[c] = dk.linear * xi[c] - dk.inverse_width * e * (x[c] - xi[c]);
            }
            for a in 0..q {
                let b = self.dyn_b[(i, a)];
                mu[a] += b * k;
                for c in 0..q {
                    jac[(a, c)] += b * dk_dx[c];
                }
            }
        }
        (mu, jac)
    }

    /// K_Y^-1 (for samplers that need the predictive variance's gradient).
    pub(crate) fn kinv(&self) -> &DMatrix<f64> {
        &self.kinv
    }

    /// Mean pose `mu(x) = mean + Y^T K^-1 k(x)` and predictive variance
    /// `sigma^2(x) = k(x, x) - k(x)^T K^-1 k(x)` (the per-frame reliability) at `x`.
    pub fn predict(&self, x: &[f64]) -> Result<(DVector<f64>, f64), GpdmError> {
        let xs = DMatrix::from_row_slice(1, x.len(), x);
        let (poses, var) = self.predict_many(&xs)?;
        Ok((poses.row(0).transpose(), var[0]))
    }

    /// [`Gpdm::predict`] for many latent points (rows of `xs`); poses one a row.
    pub fn predict_many(&self, xs: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>), GpdmError> {
        let q = self.latent_dim();
        if xs.ncols() != q {
            return Err(GpdmError::Shape(format!(
                "latent points have {} coordinates, the model {q}",
                xs.ncols()
            )));
        }
        for i in 0..xs.nrows() {
            for c in 0..q {
                if !xs[(i, c)].is_finite() {
                    return Err(GpdmError::NonFinite {
                        what: "latent point",
                        row: i,
                        column: c,
                    });
                }
            }
        }
        let kx = self.cross_kernel(xs);
        // poses = Kx^T alpha  (T x D).
        let poses = kx.transpose() * &self.alpha;
        let mut out = poses;
        for (k, mut col) in out.column_iter_mut().enumerate() {
            col.add_scalar_mut(self.mean[k]);
        }
        let v = &self.kinv * &kx;
        let s0 = self.model.kernel_pose.self_variance();
        let var = (0..xs.nrows())
            .map(|t| (s0 - kx.column(t).dot(&v.column(t))).max(0.0))
            .collect();
        Ok((out, var))
    }

    /// `k_Y(x_i, xs_t)` for all training points i and query rows t (N x T).
    pub(crate) fn cross_kernel(&self, xs: &DMatrix<f64>) -> DMatrix<f64> {
        let pose = &self.model.kernel_pose;
        let (n, t, q) = (self.latent.nrows(), xs.nrows(), self.latent_dim());
        DMatrix::from_fn(n, t, |i, j| {
            let mut s = 0.0;
            for c in 0..q {
                let d = self.latent[(i, c)] - xs[(j, c)];
                s += d * d;
            }
            pose.rbf(s)
        })
    }
}

/// K_Y over latent points (with noise on the diagonal).
pub(crate) fn pose_gram(x: &DMatrix<f64>, pose: &PoseKernel) -> DMatrix<f64> {
    let (n, q) = (x.nrows(), x.ncols());
    let mut k = DMatrix::from_fn(n, n, |i, j| {
        let mut s = 0.0;
        for c in 0..q {
            let d = x[(i, c)] - x[(j, c)];
            s += d * d;
        }
        pose.rbf(s)
    });
    for i in 0..n {
        k[(i, i)] += 1.0 / pose.noise_precision;
    }
    k
}

/// See [`Gpdm::neighbour_correlation`].
pub(crate) fn neighbour_correlation(x: &DMatrix<f64>, inverse_width: f64) -> f64 {
    let n = x.nrows();
    if n < 2 {
        return 1.0;
    }
    (0..n - 1)
        .map(|t| {
            crate::kernels::flushed_exp(
                -0.5 * inverse_width * (x.row(t + 1) - x.row(t)).norm_squared(),
            )
        })
        .sum::<f64>()
        / (n - 1) as f64
}
