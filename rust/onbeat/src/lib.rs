//! onbeat's pipeline: from a rhythmic source motion and a target motion to the target
//! re-timed so that its feature points land on the source's beats.
//!
//! Stages (ALGORITHM.md sections 1-4), each usable on in-memory data:
//! [`analyse_rhythm`] (ST-PCA beats of the source; [`analyse_source`] for any [`Source`]:
//! a motion, music, beat times or a BPM grid), [`analyse_features`] (weighted
//! feature points of the target), [`match_to_beats`] (order-preserving DP), [`retime`]
//! (time map and warp, or the GPDM method of [`onbeat_retime::gpdm`]; a short target
//! continued to the output's length by [`continuation`]), and [`transfer()`]
//! (or [`transfer_motions`]) for all of them: the one pipeline, on in-memory data. Files
//! are read and written where files are the point: onbeat-motion's loaders
//! ([`load()`], [`save_bvh`]) and the command line. [`report`] holds the one report the CLI
//! and the Python binding share, [`sample`] the procedural inputs.

pub mod beat_hits;
pub mod continuation;
pub mod defaults;
pub mod error;
mod gpdm_hits;
pub mod matching;
pub mod music_check;
pub mod options;
mod refine;
pub mod report;
pub mod retiming;
pub mod sample;
pub mod source;
pub mod speed;
pub mod stages;
pub mod timings;
pub mod transfer;

pub use beat_hits::{beat_hits, BeatHits};
pub use continuation::{original_time, ContinuationReport, Seam};
pub use defaults::{defaults, Defaults};
pub use error::{Error, Result};
pub use matching::{beats_to_match, match_to_beats, match_until, MatchEnd, Matched};
pub use music_check::{DanceMusic, MusicCheck};
pub use options::{
    parse_named, parse_tempo_range, parse_weights, ContinueWith, Length, MatchCost, Method,
    TransferOptions, TransferParams, DEFAULT_MAX_SPEED, DEFAULT_MIN_SPEED,
};
pub use report::TransferReport;
pub use retiming::{retime, retime_to, Retimed};
pub use source::{
    analyse_source, BeatEdit, Onset, Source, SourceBeats, SourceKind, SourceRhythm, ValidBeatEdit,
};
pub use speed::SpeedSummary;
pub use stages::{analyse_features, analyse_rhythm, analysis_positions, check_positions};
pub use timings::Timings;
pub use transfer::{transfer, transfer_from, transfer_from_motion, transfer_motions, Transfer};

pub use onbeat_features::{Features, Preset};
pub use onbeat_motion::input::file_name;
pub use onbeat_motion::{
    load, save_bvh, Axis, JointPositions, LoadOptions, Motion, MotionError, ValidPositions,
};
pub use onbeat_music::{BpmGrid, MusicBeats, MusicError, MusicParams};
pub use onbeat_retime::{gpdm, onbeat_gpdm, GpdmSummary, Interpolation, TimeMap, ValidMotion};
pub use onbeat_rhythm::Rhythm;
pub use onbeat_rhythm::{LevelAlternative, LevelEvidence};
