//! MAP learning: the `GpdmParams` builder and the training loop.
//!
//! Training alternates L-BFGS over (X, ln kernel parameters) with the closed-form scale
//! update `w_k = sqrt(N / (y_k^T K_Y^-1 y_k + 1/kappa^2))`, as the reference code
//! alternates SCG with the same W step. The curvature memory is kept across W steps (W
//! only changes the data term's weights, the curvature in X barely moves).
//!
//! Stopping rule. The MAP objective has no finite minimum in the noise precisions (they
//! grow while the latent points spread), so "run to convergence" means "run until the
//! relative decrease per cycle is negligible". We stop a cycle of `cycle_iterations`
//! L-BFGS steps when it lowered the objective by less than `tolerance` relative to
//! `|objective|`, or when the projected gradient vanishes, or at `max_iterations`.
//! A second guard stops *before* the model degenerates: on noise-free data the pose noise
//! precision hits its bound and the latent points then drift apart until consecutive
//! frames are uncorrelated under the pose kernel, and poses between them collapse to the
//! mean (measured on a synthetic periodic motion: held-out error 0.021 at 50 iterations,
//! 0.028 at 100, 0.099 at 300, 1.14 = the data rms at 500, with the mean correlation
//! `exp(-inverse_width/2 |x_{t+1}-x_t|^2)` of consecutive points 0.95, 0.92, 0.48, 0.00).
//! When that correlation falls, and below `min_neighbour_correlation` (0.9), training
//! stops and returns the previous cycle's parameters (never the untrained start). On the real walk it stays at
//! ~0.99 throughout, so the guard does not fire there.
//!
//! The default tolerance (1e-2 per 25-iteration cycle) was chosen by measuring held-out
//! interpolation error (`examples/stopping.rs`, numbers in the crate README): on the
//! paper's walk the error of poses predicted between two learned latent points is flat
//! from ~25 iterations on for the plain GPDM (0.0083-0.0095) and *grows* for the
//! balanced GPDM beyond ~200 iterations (0.0086 -> 0.014 at 1000) while the objective
//! keeps falling; 1e-2 stops at 100-150 iterations, at the low end of both curves.

use crate::error::GpdmError;
use crate::init::{centre, pca_latent};
use crate::kernels::{DynamicsKernel, PoseKernel, PARAM_MAX, PARAM_MIN};
use crate::lbfgs::{Lbfgs, LbfgsOptions, StopReason};
use crate::model::{matrix_to_rows, neighbour_correlation, Gpdm, GpdmModel};
use crate::objective::{pack, unpack, Objective};
use nalgebra::DMatrix;
use onbeat_params::ParamGuard;
use std::time::Instant;

/// The largest iteration budget the check accepts. Training stops by its tolerance
/// after 100-150 iterations on the paper's walk and degenerates past a few hundred on
/// noise-free data (module doc), and the longest budget any measurement here uses is
/// 3000 (`examples/stopping.rs`). A budget beyond this is a mistake, not a wish: with
/// `tolerance` 0 (or 5e-324) it trained for minutes (Python fuzz, seed 1, call 225236:
/// 2^31 iterations) instead of saying so.
pub const MAX_ITERATIONS: usize = 10_000;

/// Checked learning parameters ([`GpdmParams::check`]): the type that trains.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidGpdmParams {
    latent_dim: usize,
    balanced: bool,
    max_iterations: usize,
    cycle_iterations: usize,
    tolerance: f64,
    memory: usize,
    optimize_scales: bool,
    min_neighbour_correlation: f64,
    max_training_frames: usize,
    parallel: Option<bool>,
}

/// Learning parameters (unchecked: setters that cannot fail; [`GpdmParams::check`] makes
/// the [`ValidGpdmParams`] that train, the convention of [`onbeat_params::ParamGuard`]).
#[derive(Clone, Debug, PartialEq)]
pub struct GpdmParams(ValidGpdmParams);

impl Default for GpdmParams {
    fn default() -> Self {
        GpdmParams(ValidGpdmParams {
            latent_dim: 3,
            balanced: false,
            max_iterations: 1000,
            cycle_iterations: 25,
            tolerance: 1e-2,
            memory: 10,
            optimize_scales: true,
            min_neighbour_correlation: 0.9,
            max_training_frames: 1000,
            parallel: None,
        })
    }
}

impl GpdmParams {
    /// Defaults: d = 3, plain GPDM, 1000 iterations, W step every 25, tolerance 1e-2.
    pub fn new() -> Self {
        Self::default()
    }

    /// Latent dimension d (>= 1).
    pub fn latent_dim(mut self, d: usize) -> Self {
        self.0.latent_dim = d;
        self
    }

    /// Balanced GPDM: weight the dynamics term by D/d (smoother latent paths).
    pub fn balanced(mut self, on: bool) -> Self {
        self.0.balanced = on;
        self
    }

    /// Total L-BFGS iteration budget (0 = return the initial point; at most
    /// [`MAX_ITERATIONS`]).
    pub fn max_iterations(mut self, n: usize) -> Self {
        self.0.max_iterations = n;
        self
    }

    /// L-BFGS iterations between two closed-form W steps (>= 1).
    pub fn cycle_iterations(mut self, n: usize) -> Self {
        self.0.cycle_iterations = n;
        self
    }

    /// Relative objective decrease per cycle below which training stops (>= 0; 0 runs
    /// the whole budget).
    pub fn tolerance(mut self, t: f64) -> Self {
        self.0.tolerance = t;
        self
    }

    /// L-BFGS memory (>= 1).
    pub fn memory(mut self, m: usize) -> Self {
        self.0.memory = m;
        self
    }

    /// Whether to run the W steps (off: W = 1 throughout, for comparisons).
    pub fn optimize_scales(mut self, on: bool) -> Self {
        self.0.optimize_scales = on;
        self
    }

    /// Overfitting guard: stop (keeping the previous cycle) when the mean pose-kernel
    /// correlation of consecutive latent points falls below this (in [0, 1); 0 = off).
    pub fn min_neighbour_correlation(mut self, c: f64) -> Self {
        self.0.min_neighbour_correlation = c;
        self
    }

    /// Longest training set trained densely. A longer clip is subsampled to every k-th
    /// frame (k the smallest stride that fits), because the dense GPDM costs `O(N^3)` time
    /// and `O(N^2)` memory per evaluation (measured in the crate README: N = 1000 is
    /// about 50x the cost of N = 136 per evaluation). Must be >= 3.
    pub fn max_training_frames(mut self, n: usize) -> Self {
        self.0.max_training_frames = n;
        self
    }

    /// Evaluate the pose and dynamics terms on two threads (true) or one (false) (see
    /// [`Objective::set_parallel`]; same result). Unset (the default), the trainer
    /// measures both and uses the faster ([`Objective::set_auto_threads`]).
    pub fn parallel(mut self, on: bool) -> Self {
        self.0.parallel = Some(on);
        self
    }

    /// Checks the parameters (see [`onbeat_params::ParamGuard`]).
    pub fn check(self) -> Result<ValidGpdmParams, GpdmError> {
        ParamGuard::check(self)
    }

    /// Checks the parameters and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidGpdmParams, GpdmError> {
        ParamGuard::check_ref(self)
    }

    /// Checks the parameters, then [`ValidGpdmParams::fit`].
    pub fn fit(&self, y: &DMatrix<f64>) -> Result<Gpdm, GpdmError> {
        self.check_ref()?.fit(y)
    }
}

impl ParamGuard for GpdmParams {
    type Checked = ValidGpdmParams;
    type Error = GpdmError;

    fn check_ref(&self) -> Result<&ValidGpdmParams, GpdmError> {
        let p = &self.0;
        if p.latent_dim == 0 {
            return Err(GpdmError::InvalidParameter {
                name: "latent_dim",
                problem: "must be at least 1".into(),
            });
        }
        if p.max_iterations > MAX_ITERATIONS {
            return Err(GpdmError::InvalidParameter {
                name: "max_iterations",
                problem: format!(
                    "{} is above {MAX_ITERATIONS} (training stops by its tolerance after \
                     a few hundred)",
                    p.max_iterations
                ),
            });
        }
        if p.cycle_iterations == 0 || p.memory == 0 {
            return Err(GpdmError::InvalidParameter {
                name: "cycle_iterations/memory",
                problem: "must be at least 1".into(),
            });
        }
        if p.max_training_frames < 3 {
            return Err(GpdmError::InvalidParameter {
                name: "max_training_frames",
                problem: format!("{} is below 3", p.max_training_frames),
            });
        }
        if !(0.0..1.0).contains(&p.min_neighbour_correlation) {
            return Err(GpdmError::InvalidParameter {
                name: "min_neighbour_correlation",
                problem: format!("{} is not in [0, 1)", p.min_neighbour_correlation),
            });
        }
        if !(p.tolerance.is_finite() && p.tolerance >= 0.0) {
            return Err(GpdmError::InvalidParameter {
                name: "tolerance",
                problem: format!("{} is not a finite number >= 0", p.tolerance),
            });
        }
        Ok(p)
    }

    fn check(self) -> Result<ValidGpdmParams, GpdmError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

/// The defaults of [`GpdmParams::new`], which pass its check.
impl Default for ValidGpdmParams {
    fn default() -> Self {
        GpdmParams::default().0
    }
}

impl ValidGpdmParams {
    /// Longest training set trained densely ([`GpdmParams::max_training_frames`]).
    pub fn max_training_frames(&self) -> usize {
        self.max_training_frames
    }

    /// The same parameters trained on at most `frames` frames (never below the 3 the
    /// check asks for, so the result stays valid): a caller's own bound on the cost.
    pub fn capped(&self, frames: usize) -> ValidGpdmParams {
        ValidGpdmParams {
            max_training_frames: self.max_training_frames.min(frames.max(3)),
            ..self.clone()
        }
    }

    /// The training data's own checks: finite values, enough frames for the latent
    /// dimension.
    fn check_data(&self, y: &DMatrix<f64>) -> Result<(), GpdmError> {
        for j in 0..y.ncols() {
            if let Some(i) = y.column(j).iter().position(|v| !v.is_finite()) {
                return Err(GpdmError::NonFinite {
                    what: "training matrix",
                    row: i,
                    column: j,
                });
            }
        }
        if y.nrows() < self.latent_dim + 2 || y.nrows() < 3 {
            return Err(GpdmError::Shape(format!(
                "{} training frames are too few for {} latent dimensions",
                y.nrows(),
                self.latent_dim
            )));
        }
        Ok(())
    }

    /// Learn a GPDM of the poses `y` (N x D, one frame a row, not necessarily centred).
    pub fn fit(&self, y: &DMatrix<f64>) -> Result<Gpdm, GpdmError> {
        self.check_data(y)?;
        let start = Instant::now();
        let stride = y.nrows().div_ceil(self.max_training_frames).max(1);
        let subsampled;
        let y = if stride > 1 {
            let rows = y.nrows().div_ceil(stride);
            subsampled = DMatrix::from_fn(rows, y.ncols(), |i, j| y[(i * stride, j)]);
            &subsampled
        } else {
            y
        };
        let (yc, mean) = centre(y);
        let q = self.latent_dim;
        let n = yc.nrows();
        let balance = if self.balanced {
            yc.ncols() as f64 / q as f64
        } else {
            1.0
        };
        let x0 = pca_latent(&yc, q)?;
        let mut objective = Objective::new(yc, q, balance)?;
        match self.parallel {
            Some(on) => objective.set_parallel(on),
            None => objective.set_auto_threads(),
        }
        let mut z = pack(&x0, &PoseKernel::default(), &DynamicsKernel::default());
        let len = z.len();
        let mut lower = vec![f64::NEG_INFINITY; len];
        let mut upper = vec![f64::INFINITY; len];
        for i in n * q..len {
            lower[i] = PARAM_MIN.ln();
            upper[i] = PARAM_MAX.ln();
        }
        let initial = objective.evaluate(&z, None)?;
        let mut trace = vec![[0.0, start.elapsed().as_secs_f64(), initial]];
        let mut optimiser = Lbfgs::new(LbfgsOptions {
            memory: self.memory,
            ..LbfgsOptions::default()
        });
        let mut iterations = 0usize;
        let mut value = initial;
        let mut reason = StopReason::MaxIterations;
        let correlation = |z: &[f64]| {
            neighbour_correlation(
                &DMatrix::from_column_slice(n, q, &z[..n * q]),
                z[n * q + 1].exp(),
            )
        };
        let mut last_correlation = correlation(&z);
        while iterations < self.max_iterations {
            let cycle_start = value;
            let saved = (
                z.clone(),
                objective.scales().clone(),
                iterations,
                trace.len(),
            );
            let budget = self.cycle_iterations.min(self.max_iterations - iterations);
            let max_iterations = self.max_iterations;
            let mut record = |v: f64| {
                iterations += 1;
                trace.push([iterations as f64, start.elapsed().as_secs_f64(), v]);
                onbeat_progress::report("GPDM training", iterations as f64 / max_iterations as f64);
            };
            // Checked per evaluation (a line search may evaluate several times per
            // iteration), so a cancel stops training within one objective evaluation.
            let mut f = |zz: &[f64], g: &mut [f64]| {
                if onbeat_progress::cancelled() {
                    return Err(GpdmError::Cancelled);
                }
                objective.evaluate(zz, Some(g))
            };
            let run = optimiser.run(&mut f, &mut z, &lower, &upper, budget, &mut record)?;
            value = run.value;
            if self.optimize_scales {
                value = objective.update_scales(&z)?;
            }
            let c = correlation(&z);
            // Never roll back to the untrained start: the guard is against degeneration
            // late in training, not a verdict on the data.
            if c < self.min_neighbour_correlation && c < last_correlation && saved.2 > 0 {
                let (z0, w0, it0, len0) = saved;
                z = z0;
                objective.set_scales(&w0)?;
                iterations = it0;
                trace.truncate(len0);
                reason = StopReason::Correlation;
                break;
            }
            last_correlation = c;
            let decrease = cycle_start - value;
            if run.reason == StopReason::Gradient && decrease.abs() <= 1e-12 * value.abs() {
                reason = StopReason::Gradient;
                break;
            }
            if run.reason == StopReason::LineSearch && decrease <= 0.0 {
                reason = StopReason::LineSearch;
                break;
            }
            if decrease <= self.tolerance * value.abs().max(1.0) {
                reason = StopReason::Objective;
                break;
            }
        }
        let final_value = objective.evaluate(&z, None)?;
        if let Some(last) = trace.last_mut() {
            last[2] = final_value;
        }
        let (x, pose, dynamics) = unpack(&z, n, q);
        let model = GpdmModel {
            data: matrix_to_rows(objective.data()),
            mean: mean.iter().copied().collect(),
            latent: matrix_to_rows(&x),
            kernel_pose: pose,
            kernel_dynamics: dynamics,
            scales: objective.scales().iter().copied().collect(),
            balance,
            objective: final_value,
            objective_initial: initial,
            iterations,
            seconds: start.elapsed().as_secs_f64(),
            trace,
            stop_reason: Some(reason),
            frame_stride: stride,
            evaluations: objective.evaluations(),
        };
        Gpdm::from_model(model)
    }
}
