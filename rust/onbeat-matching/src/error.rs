//! Errors of the matching stage.

use std::fmt;

/// Which input sequence an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sequence {
    /// The source's beats (rhythm points) `U`.
    Beats,
    /// The target's feature points `V`.
    FeaturePoints,
}

impl fmt::Display for Sequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sequence::Beats => f.write_str("beats"),
            Sequence::FeaturePoints => f.write_str("feature points"),
        }
    }
}

/// Why feature points could not be matched to beats.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MatchError {
    /// One of the sequences is empty: there is nothing to match.
    #[error("no {0} to match: the {0} sequence is empty")]
    Empty(Sequence),
    /// A sequence is not strictly increasing (unsorted or with a repeated frame), so the
    /// order the matching must preserve is undefined.
    #[error(
        "the {which} must be strictly increasing frame numbers, but entry {index} ({value}) \
         does not come after entry {prev_index} ({prev})",
        prev_index = index - 1
    )]
    NotIncreasing {
        which: Sequence,
        index: usize,
        prev: usize,
        value: usize,
    },
    /// Fewer beats than feature points: an order-preserving one-to-one assignment is
    /// impossible.
    #[error(
        "the source has only {beats} beats for the target's {points} feature points; every \
         feature point needs a beat of its own. Extend the source's beats by its beat period \
         (--extend-beats), use a longer source, or a shorter target"
    )]
    TooFewBeats { beats: usize, points: usize },
    /// The playback speed range of the paced matching is not `0 < min <= 1 <= max`.
    #[error("playback speed range {min}..{max}: need finite 0 < --min-speed <= 1 <= --max-speed")]
    BadSpeedRange { min: f64, max: f64 },
    /// A weight of the paced matching's cost is negative or not finite.
    #[error("the paced matching's {name} weight is {value}: it must be finite and >= 0")]
    BadWeight { name: &'static str, value: f64 },
}
