//! JSON forms of the results, with the field names the command-line contract fixes
//! (`beats`, `features`, transfer report). Other tools read these: add fields, rename
//! none.

use serde_json::{json, Map, Value};

use onbeat_features::Features;
use onbeat_rhythm::Rhythm;

use crate::transfer::{Timings, Transfer};

/// `{fps, frames, candidates, beats, period, afpr, tempo_bpm, curve}`.
pub fn rhythm_json(r: &Rhythm) -> Value {
    json!({
        "fps": r.fps,
        "frames": r.frames,
        "candidates": r.candidates,
        "beats": r.beats,
        "period": r.period,
        "afpr": r.afpr,
        "tempo_bpm": r.tempo_bpm,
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
    let mut m = Map::new();
    for (stage, s) in &t.0 {
        m.insert(stage.clone(), json!(s));
    }
    m.insert("total".into(), json!(t.total()));
    Value::Object(m)
}

/// The transfer report: `beats`, `feature_points`, `matches` ([target feature frame,
/// source beat frame]), `output_frames`, `output_fps`, `seconds` per stage, and the
/// details (period, AFPR, tempo, weights, method, the target time of every output frame).
pub fn transfer_json(t: &Transfer, method: &str, source: &str, target: &str) -> Value {
    json!({
        "source": source,
        "target": target,
        "method": method,
        "fps": t.fps,
        "beats": t.beats,
        "source_beats": t.rhythm.beats,
        "candidates": t.rhythm.candidates,
        "period": t.rhythm.period,
        "afpr": t.rhythm.afpr,
        "tempo_bpm": t.rhythm.tempo_bpm,
        "feature_points": t.features.points,
        "weights": t.features.weights,
        "matches": t.matches.iter().map(|&(v, u)| [v, u]).collect::<Vec<_>>(),
        "output_frames": t.output_frames(),
        "output_fps": t.output_fps(),
        "target_times": t.target_times,
        "variance": t.variance,
        "gpdm": t.gpdm,
        "seconds": timings_json(&t.timings),
    })
}
