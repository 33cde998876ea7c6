//! Errors of the re-timing stage. Each names the offending pair, frame or column.

use thiserror::Error;

/// What can go wrong while building a time map, warping or encoding channels.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RetimeError {
    #[error("time map needs at least one matched pair, got none")]
    NoPairs,
    #[error("time map pair {index} is not finite: target {target}, output {output}")]
    NonFinitePair {
        index: usize,
        target: f64,
        output: f64,
    },
    #[error(
        "time map pairs must increase strictly in both target and output time: pair {index} \
         (target {target}, output {output}) does not come after the previous pair \
         (target {prev_target}, output {prev_output})"
    )]
    NotIncreasing {
        index: usize,
        target: f64,
        output: f64,
        prev_target: f64,
        prev_output: f64,
    },
    #[error("target duration must be finite and >= 0, got {0}")]
    BadDuration(f64),
    #[error(
        "the slowest lead-in speed must be in [0, 1] (target seconds per output second), got {0}"
    )]
    BadSpeed(f64),
    #[error("motion '{name}' has no frames")]
    EmptyMotion { name: String },
    #[error("motion '{name}' has no joints")]
    NoJoints { name: String },
    #[error("motion '{name}': frame rate must be finite and > 0, got {fps}")]
    BadFps { name: String, fps: f64 },
    #[error("output frame rate must be finite and > 0, got {0}")]
    BadOutputFps(f64),
    #[error("output duration must be finite and >= 0, got {0}")]
    BadOutputDuration(f64),
    #[error("up vector must be finite and non-zero, got [{0}, {1}, {2}]")]
    BadUp(f64, f64, f64),
    #[error("motion '{name}', frame {frame}: pose has {got} joints, the skeleton {expected}")]
    PoseSize {
        name: String,
        frame: usize,
        got: usize,
        expected: usize,
    },
    #[error("motion '{name}', frame {frame}, joint '{joint}': value is not finite")]
    NonFiniteMotion {
        name: String,
        frame: usize,
        joint: String,
    },
    #[error("input lengths differ: {what}: {a} vs {b}")]
    LengthMismatch { what: String, a: usize, b: usize },
    #[error("channel matrix has {got} columns, the encoding expects {expected}")]
    ColumnCount { got: usize, expected: usize },
    #[error("channel matrix row {row}, column {column} ({what}) is not finite")]
    NonFiniteChannel {
        row: usize,
        column: usize,
        what: String,
    },
    #[error("unknown time map '{0}': choose steady, linear, cubic or quintic")]
    UnknownInterpolation(String),
    #[error("time {time} at output frame {frame} is not finite")]
    NonFiniteTime { frame: usize, time: f64 },
    #[error("frame map: {0}")]
    FrameMap(String),
    #[error("keys of {curve}: key {index}: {problem}")]
    Keys {
        curve: String,
        index: usize,
        problem: String,
    },
    #[error(
        "motion '{name}': continuing it to {frames} frames at {fps} fps is more than the \
         {max} frames allowed (is its frame rate right?)"
    )]
    TooManyFrames {
        name: String,
        frames: usize,
        fps: f64,
        max: usize,
    },
    #[error(
        "the output would have {frames} frames at {fps} fps, more than the {max} allowed \
         (is the output frame rate right?)"
    )]
    OutputTooLong { frames: usize, fps: f64, max: usize },
}
