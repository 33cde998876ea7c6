//! `Progress` and `Cancelled`: a long native call watched and stopped from Python.
//!
//! The add-on runs `transfer(..., progress=p)` on a worker thread (the call releases the
//! GIL for its whole work), polls `p.fraction`/`p.stage` from Blender's modal timer and
//! calls `p.cancel()` on Esc; the work stops at its next check (between stages, between
//! GPDM iterations) and the call raises `Cancelled`.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    onbeat_native,
    Cancelled,
    PyException,
    "The run was cancelled through its Progress (Progress.cancel())."
);

/// Progress of one run, and its cancel switch. Thread-safe: poll it from any thread.
#[pyclass(name = "Progress", module = "onbeat_native", frozen)]
pub struct PyProgress(pub onbeat_progress::Progress);

#[pymethods]
impl PyProgress {
    #[new]
    fn new() -> Self {
        PyProgress(onbeat_progress::Progress::new())
    }

    /// Asks the run to stop at its next check; it then raises `Cancelled`.
    fn cancel(&self) {
        self.0.cancel();
    }

    #[getter]
    fn cancelled(&self) -> bool {
        self.0.is_cancelled()
    }

    /// Fraction done, 0..1, never decreasing.
    #[getter]
    fn fraction(&self) -> f64 {
        self.0.fraction()
    }

    /// The stage running now ("rhythm", "features", "GPDM training"...).
    #[getter]
    fn stage(&self) -> String {
        self.0.stage()
    }
}

/// Runs `f` (GIL released by the caller) inside `progress`'s scope when there is one.
pub fn within<T>(progress: Option<&onbeat_progress::Progress>, f: impl FnOnce() -> T) -> T {
    match progress {
        Some(p) => onbeat_progress::scope(p, f),
        None => f(),
    }
}

/// The error to raise for a failed call: `Cancelled` when it failed because it was
/// cancelled, else `err` as is.
pub fn cancelled_or(progress: Option<&onbeat_progress::Progress>, err: PyErr) -> PyErr {
    match progress {
        Some(p) if p.is_cancelled() => Cancelled::new_err("cancelled"),
        _ => err,
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProgress>()?;
    m.add("Cancelled", m.py().get_type::<Cancelled>())?;
    Ok(())
}
