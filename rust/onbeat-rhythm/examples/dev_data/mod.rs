//! The development data of the rhythm measurements, read from `../shared/data` (never
//! copied into the repository): the ballroom dances with their music's beats, and the CMU
//! dances. Shared by the `dances_eval` example and the `dances` test through `#[path]`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use onbeat_motion::{load, JointPositions, LoadOptions};

/// The analysis rate (ALGORITHM.md: everything is analysed at 30 fps).
pub const FPS: f64 = 30.0;

/// `../shared/data/SUB` from the repository root.
pub fn shared(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(sub)
}

/// One ballroom dance with its music's beats.
pub struct Dance {
    pub name: String,
    pub kind: String,
    pub music_bpm: f64,
    pub beats_s: Vec<f64>,
    pub positions: JointPositions,
}

/// Load a motion at its real rate and resample it to the analysis rate.
pub fn positions(
    path: &Path,
    asf: Option<PathBuf>,
    fps: Option<f64>,
) -> Result<JointPositions, String> {
    let options = LoadOptions {
        input_fps: fps,
        asf,
        up: None,
    };
    let motion = load(path, &options).map_err(|e| format!("{}: {e}", path.display()))?;
    let motion = motion
        .resample(FPS)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(motion.positions())
}

/// Every clip of `../shared/data/dances` in `beats.json`, sorted by name.
pub fn dances() -> Result<Vec<Dance>, String> {
    let dir = shared("dances");
    let text = std::fs::read_to_string(dir.join("beats.json"))
        .map_err(|e| format!("{}: {e}", dir.join("beats.json").display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("beats.json: {e}"))?;
    let obj = json.as_object().ok_or("beats.json: not an object")?;
    let mut out = Vec::new();
    for (name, v) in obj {
        let beats_s: Vec<f64> = v["beat_times_s"]
            .as_array()
            .ok_or(format!("beats.json: {name} has no beat_times_s"))?
            .iter()
            .filter_map(|b| b.as_f64())
            .collect();
        let positions = positions(&dir.join(format!("{name}.bvh")), None, v["fps"].as_f64())?;
        out.push(Dance {
            name: name.clone(),
            kind: v["dance"].as_str().unwrap_or("").to_string(),
            music_bpm: v["bpm"].as_f64().unwrap_or(f64::NAN),
            beats_s,
            positions,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// (clip, file, ASF skeleton, real frame rate) of the CMU dances.
pub const CMU_DANCES: &[(&str, &str, Option<&str>, f64)] = &[
    ("salsa 60_10", "60_10_scaled.bvh", None, 60.0),
    ("salsa 61_10", "61_10_scaled.bvh", None, 60.0),
    (
        "charleston1",
        "charleston1.amc",
        Some("charleston.asf"),
        120.0,
    ),
    (
        "charleston2",
        "charleston2.amc",
        Some("charleston.asf"),
        120.0,
    ),
    ("lambada", "lambada.amc", Some("lambada.asf"), 120.0),
    ("modern 05_02", "05_02.amc", Some("05.asf"), 120.0),
    ("modern 05_03", "05_03.amc", Some("05.asf"), 120.0),
    ("modern 05_04", "05_04.amc", Some("05.asf"), 120.0),
    ("modern 05_05", "05_05.amc", Some("05.asf"), 120.0),
    ("modern 05_11", "05_11.amc", Some("05.asf"), 120.0),
    ("modern 05_16", "05_16.amc", Some("05.asf"), 120.0),
];

/// A CMU clip at the analysis rate.
pub fn cmu(file: &str, asf: Option<&str>, fps: f64) -> Result<JointPositions, String> {
    let dir = shared("cmu");
    positions(&dir.join(file), asf.map(|a| dir.join(a)), Some(fps))
}

/// Fraction of `a`'s beats with one of `b`'s within `tol` frames.
pub fn agreement(a: &[usize], b: &[usize], tol: usize) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let hits = a
        .iter()
        .filter(|&&x| b.iter().any(|&y| x.abs_diff(y) <= tol))
        .count();
    hits as f64 / a.len() as f64
}

/// Beat frames at the analysis rate as seconds.
pub fn seconds(beats: &[usize]) -> Vec<f64> {
    beats.iter().map(|&b| b as f64 / FPS).collect()
}
