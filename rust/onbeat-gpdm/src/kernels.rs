//! The two GPDM covariance functions and their parameters.
//!
//! Both kernels are written as in Wang, Fleet & Hertzmann's reference code, with the
//! noise as a *precision* (`delta / noise_precision`) and the RBF width as an *inverse*
//! width, because the priors `prod 1/theta` of the paper are placed on those quantities.
//! The optimiser works on the logarithms of the parameters, which keeps them positive and
//! makes the `sum ln theta` prior linear.

use serde::{Deserialize, Serialize};

/// Lower bound of every kernel parameter (the issue's `[1e-6, 1e6]`).
pub const PARAM_MIN: f64 = 1e-6;
/// Upper bound of every kernel parameter.
pub const PARAM_MAX: f64 = 1e6;

/// `exp(a)` with results below `e^-600` (~1e-261) flushed to zero. Such kernel values
/// are invisible next to the unit-scale diagonal, but glibc's `exp` takes a slow path
/// near the subnormal range and subnormal operands slow every later product by orders
/// of magnitude; late in training, when latent points spread, many entries get there.
#[inline]
pub fn flushed_exp(a: f64) -> f64 {
    if a < -600.0 {
        0.0
    } else {
        a.exp()
    }
}

/// Pose (latent -> pose) kernel: `amplitude * exp(-inverse_width/2 |x-x'|^2) + delta / noise_precision`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseKernel {
    pub amplitude: f64,
    pub inverse_width: f64,
    pub noise_precision: f64,
}

/// Dynamics (x_{t-1} -> x_t) kernel:
/// `linear * x.x' + amplitude * exp(-inverse_width/2 |x-x'|^2) + delta / noise_precision`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicsKernel {
    pub linear: f64,
    pub amplitude: f64,
    pub inverse_width: f64,
    pub noise_precision: f64,
}

impl Default for PoseKernel {
    /// The reference code's start: (1, 1, e).
    fn default() -> Self {
        PoseKernel {
            amplitude: 1.0,
            inverse_width: 1.0,
            noise_precision: std::f64::consts::E,
        }
    }
}

impl Default for DynamicsKernel {
    /// The reference code's start: linear 0.9, amplitude 0.1, inverse width 1, precision e.
    fn default() -> Self {
        DynamicsKernel {
            linear: 0.9,
            amplitude: 0.1,
            inverse_width: 1.0,
            noise_precision: std::f64::consts::E,
        }
    }
}

impl PoseKernel {
    /// Number of parameters.
    pub const COUNT: usize = 3;

    /// Logarithms in the optimiser's order: amplitude, inverse width, noise precision.
    pub fn to_log(&self) -> [f64; 3] {
        [
            self.amplitude.ln(),
            self.inverse_width.ln(),
            self.noise_precision.ln(),
        ]
    }

    /// Inverse of [`PoseKernel::to_log`].
    pub fn from_log(l: &[f64]) -> Self {
        PoseKernel {
            amplitude: l[0].exp(),
            inverse_width: l[1].exp(),
            noise_precision: l[2].exp(),
        }
    }

    /// Noise-free covariance between two latent points at squared distance `sq`.
    #[inline]
    pub fn rbf(&self, sq: f64) -> f64 {
        self.amplitude * flushed_exp(-0.5 * self.inverse_width * sq)
    }

    /// Prior variance k(x, x) of a new point (signal plus noise).
    pub fn self_variance(&self) -> f64 {
        self.amplitude + 1.0 / self.noise_precision
    }

    /// Whether all parameters are finite and inside `[PARAM_MIN, PARAM_MAX]`.
    pub fn is_valid(&self) -> bool {
        [self.amplitude, self.inverse_width, self.noise_precision]
            .iter()
            .all(|v| v.is_finite() && (PARAM_MIN..=PARAM_MAX).contains(v))
    }
}

impl DynamicsKernel {
    /// Number of parameters.
    pub const COUNT: usize = 4;

    /// Logarithms in the optimiser's order: linear, amplitude, inverse width, noise precision.
    pub fn to_log(&self) -> [f64; 4] {
        [
            self.linear.ln(),
            self.amplitude.ln(),
            self.inverse_width.ln(),
            self.noise_precision.ln(),
        ]
    }

    /// Inverse of [`DynamicsKernel::to_log`].
    pub fn from_log(l: &[f64]) -> Self {
        DynamicsKernel {
            linear: l[0].exp(),
            amplitude: l[1].exp(),
            inverse_width: l[2].exp(),
            noise_precision: l[3].exp(),
        }
    }

    /// Noise-free covariance between x and x' (`dot` = x.x', `sq` = |x-x'|^2).
    #[inline]
    pub fn noise_free(&self, dot: f64, sq: f64) -> f64 {
        self.linear * dot + self.amplitude * flushed_exp(-0.5 * self.inverse_width * sq)
    }

    /// Whether all parameters are finite and inside `[PARAM_MIN, PARAM_MAX]`.
    pub fn is_valid(&self) -> bool {
        [
            self.linear,
            self.amplitude,
            self.inverse_width,
            self.noise_precision,
        ]
        .iter()
        .all(|v| v.is_finite() && (PARAM_MIN..=PARAM_MAX).contains(v))
    }
}
