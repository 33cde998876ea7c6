//! Gaussian process dynamical models (Wang, Fleet & Hertzmann 2008): MAP learning and
//! latent-space re-timing.
//!
//! - [`objective`]: the reference code's exact negative log posterior and its gradient;
//! - [`lbfgs`]: bounded L-BFGS with a strong-Wolfe line search;
//! - [`fit`]: [`GpdmParams`] (builder) -> [`Gpdm`], alternating with the closed-form W step;
//! - [`model`]: the JSON model and mean/variance prediction;
//! - [`hmc`]: the seeded hybrid Monte Carlo sampler of re-timed latent segments (its
//!   reliability term's local model in `reliability`);
//! - [`csv`]: numeric CSV matrices (exchange with other GPDM code).

pub mod csv;
pub mod error;
pub mod fit;
pub mod hmc;
pub mod init;
pub mod kernels;
pub mod lbfgs;
pub mod linalg;
pub mod model;
pub mod objective;
pub(crate) mod reliability;

pub use csv::{parse_matrix_csv, read_matrix_csv};
pub use error::GpdmError;
pub use fit::{GpdmParams, ValidGpdmParams, MAX_ITERATIONS};
pub use hmc::{SegmentSampler, ValidSegmentSampler};
pub use kernels::{DynamicsKernel, PoseKernel};
pub use model::{Gpdm, GpdmModel};
pub use objective::Objective;
