//! Errors of the music front end. Every variant names the file (or "samples" for audio
//! handed over in memory), the line of a beats file, or the parameter, and the reason,
//! so that a user can fix the input without reading the code.

use thiserror::Error;

/// Why beats could not be read or found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MusicError {
    /// The file could not be opened or read.
    #[error("cannot read `{path}`: {reason}")]
    Unreadable { path: String, reason: String },

    /// The file is not a supported audio format (or its codec is not compiled in).
    #[error("`{path}` is not a supported audio file: {reason}")]
    Unsupported { path: String, reason: String },

    /// The audio stream is corrupt past recovery.
    #[error("cannot decode `{path}`: {reason}")]
    Decode { path: String, reason: String },

    /// A parameter is out of range (checked by [`crate::MusicParams::check`]).
    #[error("invalid music parameter `{name}`: {reason}")]
    BadParam { name: &'static str, reason: String },

    /// Audio handed over in memory is malformed (rate, NaN/inf samples).
    #[error("invalid audio from {source_name}: {reason}")]
    BadAudio { source_name: String, reason: String },

    /// The clip is too short to find a tempo in.
    #[error("`{source_name}` lasts {seconds:.2} s; at least {min_seconds:.1} s of music are needed to find beats")]
    TooShort {
        source_name: String,
        seconds: f64,
        min_seconds: f64,
    },

    /// The audio is silent (or constant): there are no onsets, hence no beats.
    #[error("`{source_name}` is silent (peak level {peak_db:.0} dBFS): no beats found")]
    Silent { source_name: String, peak_db: f64 },

    /// There is sound but (almost) no onset in it, so no rhythm to find (a steady tone,
    /// a drone): reported instead of beats placed on noise.
    #[error("`{source_name}` has no rhythm: {onsets} onset(s) found, at least {min_onsets} are needed to find beats")]
    NoRhythm {
        source_name: String,
        onsets: usize,
        min_onsets: usize,
    },

    /// The tracker placed fewer than two beats.
    #[error("only {beats} beat(s) found in `{source_name}`; at least 2 are needed")]
    TooFewBeats { source_name: String, beats: usize },

    /// A line of a beats file cannot be used.
    #[error("`{path}` line {line}: {reason}")]
    BeatsFile {
        path: String,
        line: usize,
        reason: String,
    },

    /// A BPM grid's settings are out of range.
    #[error("invalid BPM grid: {0}")]
    BadGrid(String),
}
