//! Errors of feature extraction.

/// Why features could not be extracted, or parameters were refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureError {
    /// The weights must each lie in [0, 1] and sum to 1.
    #[error(
        "feature weights {weights:?} are invalid: each must be a finite number in [0, 1] \
         and they must sum to 1 (they sum to {sum})"
    )]
    Weights { weights: [f64; 3], sum: f64 },
    /// A tuning parameter out of range.
    #[error("feature parameter {name} = {value} is invalid: expected {expected}")]
    Param {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// An unknown preset name.
    #[error("unknown feature preset {0:?}: expected walk, run or dance")]
    UnknownPreset(String),
    /// The positions have no joints or a data length that is not a whole number of
    /// frames.
    #[error("joint positions are malformed: {0}")]
    Malformed(String),
    /// The frame rate is not a positive finite number.
    #[error("frame rate {0} is invalid: expected a positive finite number")]
    Fps(f64),
    /// Fewer frames than a local minimum needs (one frame with a neighbour on each side).
    #[error("{frames} frames are too few to find feature points: at least {needed} are needed")]
    TooFewFrames { frames: usize, needed: usize },
    /// A position that is NaN or infinite.
    #[error("joint {joint:?} at frame {frame} has a non-finite position {value:?}")]
    NonFinite {
        frame: usize,
        joint: String,
        value: [f64; 3],
    },
    /// The feature curve has no local minimum (a still or monotone clip).
    #[error(
        "the feature curve of {frames} frames has no local minimum: the clip is still or \
         changes monotonically, so it has no key moments to re-time"
    )]
    NoMinima { frames: usize },
}
