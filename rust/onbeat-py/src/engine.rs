//! The binding's only contact with onbeat's Rust API: plain Rust in, plain Rust out, no
//! Python types (this code runs with the GIL released).

use std::path::Path;
use std::str::FromStr;

use onbeat::sample::{make_sample, Sample};
use onbeat::{parse_preset, Features, Interpolation, Method, Rhythm, TransferOptions};
use onbeat_motion::{JointPositions, Motion};

/// Options shared by the stages, named as the CLI names them; `None` leaves onbeat's
/// default (the CLI's, kept in one place: [`TransferOptions::default`]).
#[derive(Debug, Clone, Default)]
pub struct Options {
    pub method: Option<String>,
    /// The warp's time map: steady, linear, cubic or quintic.
    pub interpolation: Option<String>,
    pub preset: Option<String>,
    pub weights: Option<Vec<f64>>,
    pub window: Option<usize>,
    /// The analysis rate R.
    pub fps: Option<f64>,
    pub output_fps: Option<f64>,
    pub tempo_range: Option<(f64, f64)>,
    pub extend_beats: Option<bool>,
    pub seed: Option<u64>,
}

pub struct TransferOut {
    pub motion: Motion,
    pub rhythm: Rhythm,
    pub features: Features,
    pub matches: Vec<(usize, usize)>,
    /// Target time (seconds from its first frame) of every output frame.
    pub time_map: Vec<f64>,
    pub variance: Option<Vec<f64>>,
    pub timings: Vec<(String, f64)>,
}

/// The time map by its CLI name.
fn parse_interpolation(name: &str) -> Result<Interpolation, String> {
    match name {
        "steady" => Ok(Interpolation::Steady),
        "linear" => Ok(Interpolation::Linear),
        "cubic" => Ok(Interpolation::MonotoneCubic),
        "quintic" => Ok(Interpolation::MonotoneQuintic),
        other => Err(format!(
            "interpolation: unknown time map '{other}': choose steady, linear, cubic or quintic"
        )),
    }
}

fn to_options(o: &Options) -> Result<TransferOptions, String> {
    let err = |e: onbeat::Error| e.to_string();
    let mut b = TransferOptions::builder();
    if let Some(m) = &o.method {
        b = b.method(Method::from_str(m).map_err(err)?);
    }
    if let Some(i) = &o.interpolation {
        b = b.interpolation(parse_interpolation(i)?);
    }
    if let Some(w) = &o.weights {
        let w: [f64; 3] = w
            .as_slice()
            .try_into()
            .map_err(|_| format!("weights: expected 3 numbers (a1, a2, a3), got {}", w.len()))?;
        b = b.weights(w);
    } else if let Some(p) = &o.preset {
        b = b.preset(parse_preset(p).map_err(err)?);
    }
    if let Some(w) = o.window {
        b = b.window(w);
    }
    if let Some(f) = o.fps {
        b = b.fps(f);
    }
    if let Some(f) = o.output_fps {
        b = b.output_fps(f);
    }
    if let Some((lo, hi)) = o.tempo_range {
        b = b.tempo_range(lo, hi);
    }
    if let Some(e) = o.extend_beats {
        b = b.extend_beats(e);
    }
    if let Some(s) = o.seed {
        b = b.seed(s);
    }
    b.build().map_err(err)
}

pub fn rhythm(positions: &JointPositions, opts: &Options) -> Result<Rhythm, String> {
    let o = to_options(opts)?;
    onbeat::analyse_rhythm(positions, &o, "positions").map_err(|e| e.to_string())
}

pub fn features(positions: &JointPositions, opts: &Options) -> Result<Features, String> {
    let o = to_options(opts)?;
    onbeat::analyse_features(positions, &o, "positions").map_err(|e| e.to_string())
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
        rhythm: t.rhythm,
        features: t.features,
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
