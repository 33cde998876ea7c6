//! Errors of rhythm extraction. Every variant names the offending frame, joint or
//! parameter so that a user can fix the input without reading the code.

use thiserror::Error;

/// Why rhythm points could not be extracted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RhythmError {
    /// A parameter is out of range (builder validation).
    #[error("invalid rhythm parameter `{name}`: {reason}")]
    BadParam { name: &'static str, reason: String },

    /// The joint positions cannot be analysed (naming the frame, joint and value).
    #[error(transparent)]
    Positions(#[from] onbeat_motion::PositionsError),

    /// The clip is shorter than one analysis window.
    #[error("clip has {frames} frames, shorter than one analysis window of {window} frames ({seconds:.2} s at {fps} fps)")]
    TooShort {
        frames: usize,
        window: usize,
        seconds: f64,
        fps: f64,
    },

    /// The rhythm curve has no local extremum: the motion is (nearly) constant.
    #[error("the rhythm curve of {frames} frames has no local extremum: the motion is constant or nearly so")]
    NoExtrema { frames: usize },

    /// Too few beats could be placed in the clip for the requested tempo range.
    #[error("only {beats} beat(s) fit in {frames} frames for the tempo range {min_bpm}-{max_bpm} BPM; at least 2 are needed")]
    TooFewBeats {
        beats: usize,
        frames: usize,
        min_bpm: f64,
        max_bpm: f64,
    },
}
