//! Rhythm points of a motion: short-term PCA, candidate extrema, and beats refined around
//! a reference period (ALGORITHM.md section 1).
//!
//! ```text
//! positions -> (root horizontal removed) -> ST-PCA curve -> candidates (extrema)
//!           -> motion signals -> tempogram + prior -> reference period P
//!           -> beat strength envelope -> DP beats -> AFPR
//! ```
//!
//! Entry point: [`RhythmParams::check`] then [`ValidRhythmParams::extract`] (or
//! [`RhythmParams::extract`], which checks first).

pub mod beats;
pub mod error;
pub mod evaluate;
pub mod extract;
pub mod extrema;
pub mod level;
pub mod params;
pub mod signals;
mod steps;
mod stpca;
pub mod tempo;
pub mod tempo_range;
pub mod tempogram;

pub use error::RhythmError;
pub use extract::Rhythm;
pub use level::{LevelAlternative, LevelEvidence};
pub use params::{RhythmParams, ValidRhythmParams};
pub use tempo::{TempoCandidate, TempoEstimate};
pub use tempo_range::{TempoRange, TempoRangeError, TempoSettings, SUPPORTED_BPM};
