//! `OnbeatError`: the one exception the module raises for bad input or a failed stage.
//!
//! It subclasses `ValueError` (callers that already catch bad values keep working) and
//! carries the same message as the CLI. Every Rust error keeps its own type up to the
//! boundary ([`BindError`], one `From` per error) and is mapped to Python once, in
//! `From<BindError> for PyErr`. Heavy work runs under [`guarded`], so a panic in Rust
//! becomes an `OnbeatError` too instead of a `PanicException` that would take the add-on
//! (or Blender) down.

use std::panic::{catch_unwind, AssertUnwindSafe};

use onbeat::onbeat_gpdm::GpdmError;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;
use thiserror::Error;

create_exception!(
    onbeat_native,
    OnbeatError,
    PyValueError,
    "An onbeat input or stage failed; the message names the file, frame or joint and the problem."
);

/// Everything the binding's functions can fail with, each with its own type.
#[derive(Debug, Error)]
pub enum BindError {
    /// A pipeline stage or option (names the input and the stage).
    #[error(transparent)]
    Onbeat(#[from] onbeat::Error),
    /// Reading, checking or writing a motion.
    #[error(transparent)]
    Motion(#[from] onbeat::MotionError),
    /// Matching points to beats on their own (`match_points`).
    #[error(transparent)]
    Matching(#[from] onbeat_matching::MatchError),
    /// The GPDM on its own (`gpdm_fit`, `gpdm_predict`): `what` is the function.
    #[error("{what}: {source}")]
    Gpdm {
        what: &'static str,
        #[source]
        source: GpdmError,
    },
    /// An array or argument given from Python does not have the documented form (the
    /// message names the argument, frame, joint or bone).
    #[error("{0}")]
    Input(String),
    /// A panic caught at the boundary (a bug: the message asks for a report).
    #[error("{what}: internal error in onbeat ({detail}); please report it")]
    Panic { what: String, detail: String },
}

impl From<BindError> for PyErr {
    /// The one mapping to Python: every error is an `OnbeatError` with its message.
    fn from(e: BindError) -> PyErr {
        OnbeatError::new_err(e.to_string())
    }
}

/// An input problem (the binding's own argument checks) as an `OnbeatError`.
pub fn onbeat_err(message: impl std::fmt::Display) -> PyErr {
    BindError::Input(message.to_string()).into()
}

/// Runs `f`, turning a panic into [`BindError::Panic`] (the GIL is not held: no Python
/// here).
pub fn guarded<T, E>(what: &str, f: impl FnOnce() -> Result<T, E>) -> Result<T, BindError>
where
    BindError: From<E>,
{
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result.map_err(BindError::from),
        Err(payload) => {
            let detail = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(BindError::Panic {
                what: what.to_string(),
                detail,
            })
        }
    }
}
