//! `OnbeatError`: the one exception the module raises for bad input or a failed stage.
//!
//! It subclasses `ValueError` (callers that already catch bad values keep working) and
//! carries the same message as the CLI. Heavy work runs under [`guarded`], so a panic in
//! Rust becomes an `OnbeatError` too instead of a `PanicException` that would take the
//! add-on (or Blender) down.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    onbeat_native,
    OnbeatError,
    PyValueError,
    "An onbeat input or stage failed; the message names the file, frame or joint and the problem."
);

/// An error with onbeat's message as an `OnbeatError`.
pub fn onbeat_err(message: impl std::fmt::Display) -> PyErr {
    OnbeatError::new_err(message.to_string())
}

/// Runs `f`, turning a panic into an error message (the GIL is not held: no Python here).
pub fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let detail = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(format!(
                "{what}: internal error in onbeat ({detail}); please report it"
            ))
        }
    }
}
