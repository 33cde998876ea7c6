//! The binding's only contact with onbeat's Rust API: plain Rust in, plain Rust out, no
//! Python types (this code runs with the GIL released).

use std::path::Path;

use onbeat::sample::{make_sample, Sample};
use onbeat::{
    parse_named, BeatEdit, BpmGrid, ContinueWith, DanceMusic, Features, Interpolation, Length,
    MatchCost, Method, Motion, MusicBeats, MusicParams, Preset, Rhythm, Source, SourceBeats,
    SourceRhythm, TransferOptions, TransferReport, DEFAULT_MAX_SPEED, DEFAULT_MIN_SPEED,
};
use onbeat_motion::ValidPositions;

use crate::error::BindError;

/// Options shared by the stages, named as the CLI names them; `None` leaves onbeat's
/// default (written once: [`TransferOptions::default`]).
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// One of [`Method::NAMES`].
    pub method: Option<String>,
    /// The time map: one of [`Interpolation::NAMES`].
    pub interpolation: Option<String>,
    /// One of [`Preset::NAMES`].
    pub preset: Option<String>,
    pub weights: Option<Vec<f64>>,
    pub window: Option<usize>,
    /// The analysis rate R.
    pub fps: Option<f64>,
    pub output_fps: Option<f64>,
    pub tempo_range: Option<(f64, f64)>,
    pub extend_beats: Option<bool>,
    pub seed: Option<u64>,
    /// How long the output is (converted from Python's str or number in `stages.rs`).
    pub length: Option<Length>,
    /// One of [`MatchCost::NAMES`].
    pub match_cost: Option<String>,
    pub min_speed: Option<f64>,
    pub max_speed: Option<f64>,
    /// One of [`ContinueWith::NAMES`].
    pub continue_with: Option<String>,
}

fn to_options(o: &Options) -> Result<TransferOptions, onbeat::Error> {
    let mut b = TransferOptions::builder();
    if let Some(m) = &o.method {
        b = b.method(parse_named::<Method>("method", m)?);
    }
    if let Some(i) = &o.interpolation {
        b = b.interpolation(parse_named::<Interpolation>("interpolation", i)?);
    }
    if let Some(w) = &o.weights {
        let w: [f64; 3] = w.as_slice().try_into().map_err(|_| onbeat::Error::Option {
            name: "weights",
            reason: format!("expected 3 numbers (a1, a2, a3), got {}", w.len()),
        })?;
        b = b.weights(w);
    } else if let Some(p) = &o.preset {
        b = b.preset(parse_named::<Preset>("preset", p)?);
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
    if let Some(l) = o.length {
        b = b.length(l);
    }
    if let Some(c) = &o.match_cost {
        b = b.match_cost(parse_named::<MatchCost>("match_cost", c)?);
    }
    if let Some(c) = &o.continue_with {
        b = b.continue_with(parse_named::<ContinueWith>("continue_with", c)?);
    }
    if o.min_speed.is_some() || o.max_speed.is_some() {
        b = b.speed_range(
            o.min_speed.unwrap_or(DEFAULT_MIN_SPEED),
            o.max_speed.unwrap_or(DEFAULT_MAX_SPEED),
        );
    }
    b.check()
}

pub fn rhythm(positions: &ValidPositions, opts: &Options) -> Result<Rhythm, BindError> {
    let o = to_options(opts)?;
    Ok(onbeat::analyse_rhythm(positions, &o, "positions")?)
}

/// The rhythm of a dance with its music (`path`, a sound or beats file, its time 0 at
/// `offset` seconds of the dance): the music's beats inside the dance, and the check.
pub fn dance_rhythm(
    positions: &ValidPositions,
    path: &Path,
    offset: f64,
    opts: &Options,
) -> Result<SourceRhythm, BindError> {
    let o = to_options(opts)?;
    let music = DanceMusic::from_file(path, offset, &o)?;
    Ok(onbeat::analyse_source(
        Source::Dance(positions, &music),
        &Default::default(),
        &o,
        "positions",
        0.0,
    )?)
}

pub fn features(positions: &ValidPositions, opts: &Options) -> Result<Features, BindError> {
    let o = to_options(opts)?;
    Ok(onbeat::analyse_features(positions, &o, "positions")?)
}

/// The rhythm source of a transfer, as Python gave it (converted to the facade's
/// [`Source`] in one place: [`transfer_from`]).
#[derive(Debug, Clone)]
pub enum SourceArg {
    /// Global joint positions of a rhythmic motion.
    Positions(ValidPositions),
    /// A dance and the music it was danced to (a sound or beats file, its time 0 at
    /// `offset` seconds of the dance): the music's beats are used, the dance's checked.
    Dance {
        positions: ValidPositions,
        music: std::path::PathBuf,
        offset: f64,
    },
    /// A sound file, decoded and tracked by the core.
    Music(std::path::PathBuf),
    /// A beats file (.txt, .beats, .csv).
    BeatsFile(std::path::PathBuf),
    /// Beat times in seconds, and the source's length (default: the last beat plus one
    /// interval).
    Beats {
        times: Vec<f64>,
        duration: Option<f64>,
    },
    /// An exact grid.
    Grid { bpm: f64, offset: f64 },
}

/// The facade's transfer from any source, its beats thinned (`every`) and shifted
/// (`nudge`, seconds).
pub fn transfer_from(
    source: &SourceArg,
    every: Option<usize>,
    nudge: Option<f64>,
    target_positions: &ValidPositions,
    target: &Motion,
    opts: &Options,
) -> Result<(TransferReport, Motion), BindError> {
    let o = to_options(opts)?;
    let edit = BeatEdit::new()
        .every(every.unwrap_or(1))
        .nudge(nudge.unwrap_or(0.0))
        .check()?;
    let beats;
    let music;
    let (src, name) = match source {
        SourceArg::Positions(p) => (Source::Motion(p), "source".to_string()),
        SourceArg::Dance {
            positions,
            music: path,
            offset,
        } => {
            music = DanceMusic::from_file(path, *offset, &o)?;
            (Source::Dance(positions, &music), "source".to_string())
        }
        SourceArg::Music(path) => {
            beats = SourceBeats::from_music_file(path, &o)?;
            (Source::Beats(&beats), onbeat::file_name(path))
        }
        SourceArg::BeatsFile(path) => {
            beats = SourceBeats::from_beats_file(path)?;
            (Source::Beats(&beats), onbeat::file_name(path))
        }
        SourceArg::Beats { times, duration } => {
            beats = SourceBeats::from_times(times.clone(), *duration, "source_beats")?;
            (Source::Beats(&beats), "source_beats".to_string())
        }
        SourceArg::Grid { bpm, offset } => (
            Source::Grid(BpmGrid::new(*bpm, *offset).map_err(onbeat::Error::from)?),
            format!("{bpm} BPM"),
        ),
    };
    let t = onbeat::transfer_from(src, &name, &edit, target_positions, target, &o)?;
    Ok((TransferReport::of(&t), t.motion))
}

/// Beats of a sound file (onbeat-music's tracker), the tempo searched in `tempo_range`.
pub fn music_beats(
    path: &Path,
    tempo_range: Option<(f64, f64)>,
    follow_tempo: Option<bool>,
) -> Result<MusicBeats, BindError> {
    let mut params = MusicParams::new();
    if let Some(follow) = follow_tempo {
        params = params.follow_tempo(follow);
    }
    if let Some((lo, hi)) = tempo_range {
        params = params.tempo_range(lo, hi);
    }
    let valid = params.check().map_err(onbeat::Error::from)?;
    Ok(valid.analyze_file(path).map_err(onbeat::Error::from)?)
}

pub fn match_points(
    beats: &[usize],
    points: &[usize],
    extend: bool,
    period: Option<f64>,
) -> Result<Vec<(usize, usize)>, BindError> {
    let beats = if extend && beats.len() < points.len() {
        let period = period.ok_or_else(|| {
            BindError::Input(
                "match_points: extend_beats needs the beat period (period=...)".to_string(),
            )
        })?;
        if !(period.is_finite() && period > 0.0) {
            return Err(BindError::Input(format!(
                "match_points: period must be a positive number, got {period}"
            )));
        }
        onbeat::beats_to_match(beats, period, points.len(), true)
    } else {
        beats.to_vec()
    };
    Ok(onbeat_matching::match_points(&beats, points)?)
}

pub fn sample(
    kind: &str,
    path: &Path,
    bpm: f64,
    seconds: Option<f64>,
    seed: u64,
) -> Result<(), BindError> {
    let which = match kind {
        "dancer" => Sample::Dancer { bpm },
        "walker" => Sample::Walker,
        "song" => {
            onbeat::sample::make_song(bpm, seconds.unwrap_or(20.0), seed, path)?;
            return Ok(());
        }
        other => {
            return Err(BindError::Input(format!(
                "sample: unknown sample '{other}': choose 'dancer', 'walker' or 'song'"
            )))
        }
    };
    let motion = make_sample(which, seconds, None, seed)?;
    Ok(onbeat::save_bvh(&motion, path)?)
}
