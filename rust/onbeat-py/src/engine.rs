//! The binding's only contact with onbeat's Rust API: plain Rust in, plain Rust out, no
//! Python types (this code runs with the GIL released).

use std::path::Path;
use std::str::FromStr;

use onbeat::sample::{make_sample, Sample};
use onbeat::{parse_preset, Features, Method, Rhythm, TransferOptions};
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

fn to_options(o: &Options) -> Result<TransferOptions, String> {
    let err = |e: onbeat::Error| e.to_string();
    let mut b = TransferOptions::builder()
        .method(Method::from_str(&o.method).map_err(err)?)
        .fps(o.fps)
        .extend_beats(o.extend_beats)
        .seed(o.seed);
    b = match &o.weights {
        Some(w) => {
            let w: [f64; 3] = w.as_slice().try_into().map_err(|_| {
                format!("weights: expected 3 numbers (a1, a2, a3), got {}", w.len())
            })?;
            b.weights(w)
        }
        None => b.preset(parse_preset(&o.preset).map_err(err)?),
    };
    if let Some(w) = o.window {
        b = b.window(w);
    }
    if let Some(f) = o.output_fps {
        b = b.output_fps(f);
    }
    if let Some((lo, hi)) = o.tempo_range {
        b = b.tempo_range(lo, hi);
    }
    b.build().map_err(err)
}

fn rhythm_out(r: Rhythm) -> RhythmOut {
    RhythmOut {
        fps: r.fps,
        frames: r.frames,
        curve: r.curve,
        candidates: r.candidates,
        beats: r.beats,
        period: r.period,
        afpr: r.afpr,
        tempo_bpm: r.tempo_bpm,
    }
}

fn features_out(f: Features) -> FeaturesOut {
    FeaturesOut {
        fps: f.fps,
        frames: f.frames,
        curve: f.curve,
        effort: f.effort,
        span: f.span,
        density: f.density,
        points: f.points,
        weights: f.weights,
    }
}

pub fn rhythm(positions: &JointPositions, opts: &Options) -> Result<RhythmOut, String> {
    let o = to_options(opts)?;
    onbeat::analyse_rhythm(positions, &o, "positions")
        .map(rhythm_out)
        .map_err(|e| e.to_string())
}

pub fn features(positions: &JointPositions, opts: &Options) -> Result<FeaturesOut, String> {
    let o = to_options(opts)?;
    onbeat::analyse_features(positions, &o, "positions")
        .map(features_out)
        .map_err(|e| e.to_string())
}

pub fn transfer(
    source: &JointPositions,
    target_positions: &JointPositions,
    target: &Motion,
    opts: &Options,
) -> Result<TransferOut, String> {
    let o = to_options(opts)?;
    let t = onbeat::transfer(source, target_positions, target, &o).map_err(|e| e.to_string())?;
    Ok(TransferOut {
        motion: t.motion,
        rhythm: rhythm_out(t.rhythm),
        features: features_out(t.features),
        matches: t.matches,
        time_map: t.target_times,
        variance: t.variance,
        timings: t.timings.0,
    })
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
    let which = match kind {
        "dancer" => Sample::Dancer { bpm },
        "walker" => Sample::Walker,
        other => {
            return Err(format!(
                "sample: unknown sample '{other}': choose 'dancer' or 'walker'"
            ))
        }
    };
    let motion = make_sample(which, seconds, None, seed).map_err(|e| e.to_string())?;
    onbeat_motion::bvh_write::save_bvh(&motion, path).map_err(|e| e.to_string())
}
