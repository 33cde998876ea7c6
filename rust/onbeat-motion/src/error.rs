//! The one error type of the crate. Every message names where the problem is (file and
//! 1-based line for parse errors, frame and joint where they apply) and what is wrong, so
//! that a user can fix a file without a debugger.

use std::path::PathBuf;

/// Everything that can go wrong while reading, checking or writing a motion.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// A syntax problem at a given line: an unexpected or missing keyword or token.
    #[error("{file} line {line}: {message}")]
    Syntax {
        file: String,
        line: usize,
        message: String,
    },

    /// A value that is not a number, or not a finite one (NaN, inf).
    #[error("{file} line {line}: {context}: '{token}' is not a finite number")]
    BadNumber {
        file: String,
        line: usize,
        /// What the value was for, e.g. "frame 3, joint hip Xposition".
        context: String,
        token: String,
    },

    /// A motion line with a wrong number of values.
    #[error("{file} line {line}: frame {frame}: expected {expected} values, got {got}")]
    ValueCount {
        file: String,
        line: usize,
        /// 0-based frame index.
        frame: usize,
        expected: usize,
        got: usize,
    },

    /// The file ends before all the frames its header announces.
    #[error("{file} line {line}: truncated motion: the header announces {expected} frames, the file holds {got}")]
    Truncated {
        file: String,
        line: usize,
        expected: usize,
        got: usize,
    },

    /// An up axis name that is not x, y or z.
    #[error("up axis must be 'x', 'y' or 'z', not '{0}'")]
    UnknownAxis(String),

    /// A motion without frames.
    #[error("{file}: the motion has no frames")]
    NoFrames { file: String },

    /// A channel name that is not one of X/Y/Z position/rotation.
    #[error("{file} line {line}: joint {joint}: unknown channel '{name}'")]
    UnknownChannel {
        file: String,
        line: usize,
        joint: String,
        name: String,
    },

    /// A rotation order or degree of freedom that is not understood.
    #[error("{file} line {line}: {joint}: unknown rotation order or degree of freedom '{order}'")]
    UnknownRotationOrder {
        file: String,
        line: usize,
        joint: String,
        order: String,
    },

    /// A `{` without its `}` or the other way round.
    #[error("{file} line {line}: unbalanced braces: {message}")]
    UnbalancedBraces {
        file: String,
        line: usize,
        message: String,
    },

    /// No ASF skeleton could be found for an AMC file.
    #[error("{file}: no ASF skeleton found; tried {}", format_paths(tried))]
    SkeletonNotFound { file: String, tried: Vec<PathBuf> },

    /// A file extension no reader handles.
    #[error("{}: unknown motion format (expected .bvh or .amc)", path.display())]
    UnknownFormat { path: PathBuf },

    /// A motion that is not self-consistent (found by `Motion::validate`), or an
    /// operation that cannot be done on it.
    #[error("{name}: {message}")]
    Invalid { name: String, message: String },
}

fn format_paths(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl MotionError {
    pub(crate) fn syntax(file: &str, line: usize, message: impl Into<String>) -> Self {
        MotionError::Syntax {
            file: file.to_string(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(name: &str, message: impl Into<String>) -> Self {
        MotionError::Invalid {
            name: name.to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        MotionError::Io {
            path: path.into(),
            source,
        }
    }
}
