//! The reports: what the command line prints as JSON and what the Python binding returns
//! as a dict, from the same serde types, so the two cannot drift apart. The field names
//! are a contract other tools read: add fields, rename none.

use serde::Serialize;
use serde_json::{json, Value};

use onbeat_features::Features;
use onbeat_retime::GpdmSummary;
use onbeat_rhythm::{LevelEvidence, Rhythm};

use crate::continuation::ContinuationReport;
use crate::music_check::MusicCheck;
use crate::options::Method;
use crate::source::SourceKind;
use crate::speed::SpeedSummary;
use crate::timings::Timings;
use crate::transfer::Transfer;

/// `{fps, frames, candidates, beats, period, afpr, tempo_bpm, level_evidence, curve}`.
pub fn rhythm_json(r: &Rhythm) -> Value {
    json!({
        "fps": r.fps,
        "frames": r.frames,
        "candidates": r.candidates,
        "beats": r.beats,
        "period": r.period,
        "afpr": r.afpr,
        "tempo_bpm": r.tempo_bpm,
        "level_evidence": r.level_evidence,
        "curve": r.curve,
    })
}

/// `{fps, frames, points, curve, effort, span, density, weights}`.
pub fn features_json(f: &Features) -> Value {
    json!({
        "fps": f.fps,
        "frames": f.frames,
        "points": f.points,
        "curve": f.curve,
        "effort": f.effort,
        "span": f.span,
        "density": f.density,
        "weights": f.weights,
    })
}

/// `{stage: seconds, ..., total}`.
pub fn timings_json(t: &Timings) -> Value {
    serde_json::to_value(t).unwrap_or(Value::Null)
}

/// The report of one transfer: `onbeat transfer --report/--json` writes it, the binding's
/// `transfer` returns it as a dict (with the output channels beside it). Frames are
/// analysis frames at `fps` unless named otherwise.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TransferReport {
    /// The source's and the target's names (file names, or "source"/the target's name).
    pub source: String,
    pub target: String,
    /// The re-timing method.
    pub method: Method,
    /// The source's kind: "motion", "music" or "beats" (a beats file, a list, markers,
    /// a BPM grid).
    pub kind: SourceKind,
    /// The source's beats in seconds (after `--beat-every`/`--nudge`, before any
    /// extension): sub-frame for music and beat lists, `frame / fps` for a motion.
    pub beat_times: Vec<f64>,
    /// Bar starts, seconds, when the source knows them (else empty).
    pub downbeat_times: Vec<f64>,
    /// A dance given with its music (`--music`): the motion's own beats against the
    /// music's, whose beats were used (else null).
    pub music_check: Option<MusicCheck>,
    /// The analysis rate R.
    pub fps: f64,
    /// The beats matched against: the source's, extended by its period with
    /// `extend_beats` when it had fewer beats than the target feature points.
    pub beats: Vec<usize>,
    /// The source's own beats (before any extension).
    pub source_beats: Vec<usize>,
    /// Beat candidates (extrema of the rhythm curve).
    pub candidates: Vec<usize>,
    /// Reference period (frames), average frames per rhythm, tempo.
    pub period: f64,
    pub afpr: f64,
    pub tempo_bpm: f64,
    /// Which evidence chose the beat level and how the other levels scored (for a dance
    /// with its music, `decided_by` names the music).
    pub level_evidence: LevelEvidence,
    /// The source's rhythm curve, one value per analysis frame (for music the onset
    /// envelope at the analysis rate, for beat lists 1 on the beats and 0 elsewhere).
    pub rhythm_curve: Vec<f64>,
    /// The target's feature points, the weights that found them and the feature curve.
    pub feature_points: Vec<usize>,
    pub weights: [f64; 3],
    pub feature_curve: Vec<f64>,
    /// Pairs `[target feature frame, beat frame]`.
    pub matches: Vec<[usize; 2]>,
    /// Output frames and rate (the output shares the source's timeline).
    pub output_frames: usize,
    pub output_fps: f64,
    /// Target seconds shown at every output frame.
    pub target_times: Vec<f64>,
    /// Per-output-frame predictive variance (GPDM only, else null).
    pub variance: Option<Vec<f64>>,
    /// The learned model's summary (GPDM only, else null).
    pub gpdm: Option<GpdmSummary>,
    /// Seconds per stage, in the order they ran, and `total`.
    pub seconds: Timings,
    /// How long the output was asked to be: "source", "target" or a number of seconds.
    pub length: String,
    /// The output's, the source's and the target's own length, seconds (first to last
    /// frame; a grid's source length is the target's).
    pub output_seconds: f64,
    pub source_seconds: f64,
    pub target_seconds: f64,
    /// How the target was continued past its end: `kind` none/loop/hold, the loop,
    /// the joins in output seconds with their seams, where a held pose starts.
    pub continuation: ContinuationReport,
    /// The matching's cost: "pace" or "distance".
    pub match_cost: &'static str,
    /// Playback speed (target seconds per output second) at every output frame.
    pub playback_speed: Vec<f64>,
    /// Its range (min, p5, p50, p95, max), the share inside the bounds, the bounds asked
    /// for and used, whether they were widened, the frames holding a pose.
    pub speed: SpeedSummary,
}

impl TransferReport {
    /// The report of `t`.
    pub fn of(t: &Transfer) -> Self {
        TransferReport {
            source: t.source_name.clone(),
            target: t.target_name.clone(),
            method: t.method,
            kind: t.kind,
            beat_times: t.beat_times.clone(),
            downbeat_times: t.downbeat_times.clone(),
            music_check: t.music_check.clone(),
            fps: t.fps,
            beats: t.beats.clone(),
            source_beats: t.rhythm.beats.clone(),
            candidates: t.rhythm.candidates.clone(),
            period: t.rhythm.period,
            afpr: t.rhythm.afpr,
            tempo_bpm: t.rhythm.tempo_bpm,
            level_evidence: t.rhythm.level_evidence.clone(),
            rhythm_curve: t.rhythm.curve.clone(),
            feature_points: t.features.points.clone(),
            weights: t.features.weights,
            feature_curve: t.features.curve.clone(),
            matches: t.matches.iter().map(|&(v, u)| [v, u]).collect(),
            output_frames: t.output_frames(),
            output_fps: t.output_fps(),
            target_times: t.target_times.clone(),
            variance: t.variance.clone(),
            gpdm: t.gpdm.clone(),
            seconds: t.timings.clone(),
            length: t.length.to_string(),
            output_seconds: t.output_seconds(),
            source_seconds: t.source_seconds,
            target_seconds: t.target_seconds,
            continuation: t.continuation.clone(),
            match_cost: t.match_cost.name(),
            playback_speed: t.playback_speed.clone(),
            speed: t.speed.clone(),
        }
    }

    /// The report as a JSON value.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }
}
