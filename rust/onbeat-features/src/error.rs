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
    /// The joint positions cannot be analysed (naming the frame, joint and value).
    #[error(transparent)]
    Positions(#[from] onbeat_motion::PositionsError),
    /// Fewer frames than a local minimum needs (one frame with a neighbour on each side).
    #[error("{frames} frames are too few to find feature points: at least {needed} are needed")]
    TooFewFrames { frames: usize, needed: usize },
    /// The feature curve has no local minimum (a still or monotone clip).
    #[error(
        "the feature curve of {frames} frames has no local minimum: the clip is still or \
         changes monotonically, so it has no key moments to re-time"
    )]
    NoMinima { frames: usize },
}
