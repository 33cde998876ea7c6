//! onbeat's pipeline: from a rhythmic source motion and a target motion to the target
//! re-timed so that its feature points land on the source's beats.
//!
//! Stages (ALGORITHM.md sections 1-4), each usable on in-memory data:
//! [`analyse_rhythm`] (ST-PCA beats of the source), [`analyse_features`] (weighted
//! feature points of the target), [`match_to_beats`] (order-preserving DP), [`retime`]
//! (time map and warp), and [`transfer`] for all of them. [`files`] holds the helpers the
//! command line uses, [`report`] the JSON forms, [`sample`] the procedural inputs.

pub mod error;
pub mod files;
pub mod gpdm_method;
pub mod options;
pub mod report;
pub mod sample;
pub mod stages;
pub mod transfer;

pub use error::{Error, Result};
pub use options::{
    parse_preset, parse_tempo_range, parse_weights, Method, TransferOptions,
    TransferOptionsBuilder, Weights,
};
pub use stages::{analyse_features, analyse_rhythm, at_rate, check_positions};
pub use transfer::{
    beat_hits, match_to_beats, retime, retime_reporting, transfer, BeatHits, Matched, Retimed,
    Timings, Transfer,
};

pub use onbeat_features::{Features, Preset};
pub use onbeat_motion::{Axis, JointPositions, Motion};
pub use onbeat_retime::{Interpolation, TimeMap};
pub use onbeat_rhythm::Rhythm;
