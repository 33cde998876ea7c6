//! The binding's only contact with onbeat's Rust API: plain Rust in, plain Rust out, no
//! Python types (this code runs with the GIL released).

use std::path::Path;

use onbeat_motion::{JointPositions, Motion};

/// Options shared by the stages, named as the CLI names them.
#[derive(Debug, Clone)]
pub struct Options {
    pub method: String,
    pub preset: String,
    pub weights: Option<Vec<f64>>,
    pub window: Option<usize>,
    /// The analysis rate R.
    pub fps: f64,
    pub output_fps: Option<f64>,
    pub tempo_range: Option<(f64, f64)>,
    pub extend_beats: bool,
    pub seed: u64,
}

pub struct RhythmOut {
    pub fps: f64,
    pub frames: usize,
    pub curve: Vec<f64>,
    pub candidates: Vec<usize>,
    pub beats: Vec<usize>,
    pub period: f64,
    pub afpr: f64,
    pub tempo_bpm: f64,
}

pub struct FeaturesOut {
    pub fps: f64,
    pub frames: usize,
    pub curve: Vec<f64>,
    pub effort: Vec<f64>,
    pub span: Vec<f64>,
    pub density: Vec<f64>,
    pub points: Vec<usize>,
    pub weights: [f64; 3],
}

pub struct TransferOut {
    pub motion: Motion,
    pub rhythm: RhythmOut,
    pub features: FeaturesOut,
    pub matches: Vec<(usize, usize)>,
    /// Target time (seconds from its first frame) of every output frame.
    pub time_map: Vec<f64>,
    pub variance: Option<Vec<f64>>,
    pub timings: Vec<(String, f64)>,
}

const PENDING: &str = "this stage of onbeat's Rust core is not available in this build yet";

pub fn rhythm(_positions: &JointPositions, _opts: &Options) -> Result<RhythmOut, String> {
    Err(format!("rhythm: {PENDING}"))
}

pub fn features(_positions: &JointPositions, _opts: &Options) -> Result<FeaturesOut, String> {
    Err(format!("features: {PENDING}"))
}

pub fn transfer(
    _source: &JointPositions,
    _target_positions: &JointPositions,
    _target: &Motion,
    _opts: &Options,
) -> Result<TransferOut, String> {
    Err(format!("transfer: {PENDING}"))
}

pub fn match_points(
    beats: &[usize],
    points: &[usize],
    extend: bool,
    period: Option<f64>,
) -> Result<Vec<(usize, usize)>, String> {
    let beats = if extend && beats.len() < points.len() {
        let period =
            period.ok_or("match_points: extend_beats needs the beat period (period=...)")?;
        if !(period.is_finite() && period > 0.0) {
            return Err(format!(
                "match_points: period must be a positive number, got {period}"
            ));
        }
        onbeat_matching::extend_beats(beats, period, points.len())
    } else {
        beats.to_vec()
    };
    onbeat_matching::match_points(&beats, points).map_err(|e| e.to_string())
}

pub fn sample(
    kind: &str,
    path: &Path,
    bpm: f64,
    seconds: Option<f64>,
    seed: u64,
) -> Result<(), String> {
    let motion = match kind {
        "dancer" => {
            let mut b = onbeat_samples::DancerParams::builder().bpm(bpm).seed(seed);
            if let Some(s) = seconds {
                b = b.seconds(s);
            }
            onbeat_samples::dancer(&b.build().map_err(|e| e.to_string())?)
        }
        "walker" => {
            let b = onbeat_samples::WalkerParams::builder().seed(seed);
            onbeat_samples::walker(&b.build().map_err(|e| e.to_string())?)
        }
        other => {
            return Err(format!(
                "sample: unknown sample '{other}': choose 'dancer' or 'walker'"
            ))
        }
    };
    onbeat_motion::bvh_write::save_bvh(&motion, path).map_err(|e| e.to_string())
}
