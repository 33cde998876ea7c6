//! Errors of GPDM learning and synthesis.
//!
//! Every variant names what was wrong and where (file, line, row, column, frame), so a
//! user can fix the input without reading the code.

use thiserror::Error;

/// Everything that can go wrong in this crate.
#[derive(Debug, Error)]
pub enum GpdmError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A CSV field is not a finite number.
    #[error("{path}:{line}: column {column}: {problem}")]
    Csv {
        path: String,
        line: usize,
        column: usize,
        problem: String,
    },
    /// The training matrix or an argument has the wrong shape.
    #[error("shape: {0}")]
    Shape(String),
    /// A value is NaN or infinite.
    #[error("non-finite value in {what} at row {row}, column {column}")]
    NonFinite {
        what: &'static str,
        row: usize,
        column: usize,
    },
    /// A learning or sampling parameter is out of its valid range.
    #[error("invalid parameter {name}: {problem}")]
    InvalidParameter { name: &'static str, problem: String },
    /// A kernel matrix is not positive definite (numerically): the parameters are degenerate.
    #[error("the {which} kernel matrix is not positive definite")]
    NotPositiveDefinite { which: &'static str },
    /// The run was cancelled by its caller (see the onbeat-progress crate).
    #[error("cancelled")]
    Cancelled,
    /// A JSON model could not be (de)serialised.
    #[error("model JSON: {0}")]
    Json(#[from] serde_json::Error),
}
