//! The one error type of the pipeline. Each variant says which input (a file name, or
//! "source"/"target" for in-memory data) and which stage failed, and carries the stage's
//! own error, which names the line, frame, joint or parameter.

use onbeat_features::FeatureError;
use onbeat_matching::MatchError;
use onbeat_motion::MotionError;
use onbeat_music::MusicError;
use onbeat_retime::{GpdmRetimeError, RetimeError};
use onbeat_rhythm::RhythmError;
use onbeat_samples::SampleError;
use thiserror::Error;

/// Everything that can go wrong in onbeat's pipeline.
#[derive(Debug, Error)]
pub enum Error {
    /// Reading, checking, resampling or writing a motion (the message names the file).
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// Beat extraction failed on `input`.
    #[error("{input}: rhythm: {source}")]
    Rhythm {
        input: String,
        #[source]
        source: RhythmError,
    },
    /// Reading or tracking a music source or a beats file (the message names the file,
    /// the line, the parameter).
    #[error(transparent)]
    Music(#[from] MusicError),
    /// Beat times given as a list (markers, a beats list, a grid) cannot be used.
    #[error("{input}: beats: {reason}")]
    Beats { input: String, reason: String },
    /// Feature extraction failed on `input`.
    #[error("{input}: features: {source}")]
    Features {
        input: String,
        #[source]
        source: FeatureError,
    },
    /// Feature points could not be matched to beats.
    #[error("matching {target}'s feature points to {source_name}'s beats: {source}")]
    Matching {
        source_name: String,
        target: String,
        #[source]
        source: MatchError,
    },
    /// Re-timing `input` failed.
    #[error("{input}: re-timing: {source}")]
    Retime {
        input: String,
        #[source]
        source: RetimeError,
    },
    /// The GPDM re-timing method failed on `input`.
    #[error("{input}: {source}")]
    Gpdm {
        input: String,
        #[source]
        source: GpdmRetimeError,
    },
    /// An option is out of range or inconsistent with another.
    #[error("invalid option {name}: {reason}")]
    Option { name: &'static str, reason: String },
    /// Joint positions given in memory are malformed.
    #[error("{input}: joint positions: {reason}")]
    Positions { input: String, reason: String },
    /// A sample parameter is out of range.
    #[error(transparent)]
    Sample(#[from] SampleError),
    /// The caller cancelled the run (onbeat-progress) between or inside stages.
    #[error("cancelled")]
    Cancelled,
    /// Writing a report or other output failed.
    #[error("{path}: {reason}")]
    Output { path: String, reason: String },
}

/// Result type of the pipeline.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn option(name: &'static str, reason: impl Into<String>) -> Self {
        Error::Option {
            name,
            reason: reason.into(),
        }
    }
}
