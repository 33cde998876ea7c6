//! What every command shares: the analysis, rhythm and weight options, loading a
//! source, and writing JSON.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::Args;
use onbeat::{
    analysis_positions, file_name, load, parse_tempo_range, parse_weights, Axis, BeatEdit, BpmGrid,
    DanceMusic, Error, LoadOptions, Motion, Preset, Source, SourceBeats, Timings, TransferOptions,
    TransferParams,
};

#[derive(Args)]
pub(crate) struct Analysis {
    /// Analysis rate R in frames per second (default: 30).
    #[arg(long, value_name = "R")]
    pub(crate) fps: Option<f64>,
    /// World up axis of the files (default: detected for BVH, Y for AMC).
    #[arg(long, ignore_case = true, value_parser = names::<Axis>(&Axis::NAMES))]
    pub(crate) up: Option<Axis>,
}

#[derive(Args)]
pub(crate) struct WeightsArgs {
    /// Feature weight preset (default: walk).
    #[arg(long, conflicts_with = "weights", ignore_case = true,
          value_parser = names::<Preset>(&Preset::NAMES))]
    pub(crate) preset: Option<Preset>,
    /// Feature weights a1,a2,a3 (weight effort, motion span, motion density), summing to 1.
    #[arg(long, value_name = "A1,A2,A3", allow_hyphen_values = true)]
    pub(crate) weights: Option<String>,
}

#[derive(Args)]
pub(crate) struct RhythmArgs {
    /// ST-PCA window in analysis frames (default: 2 s).
    #[arg(long, value_name = "W")]
    pub(crate) window: Option<usize>,
    /// Allowed tempo range in BPM, e.g. 90:150 (motion and music sources).
    #[arg(long, value_name = "MIN:MAX")]
    pub(crate) tempo_range: Option<String>,
    /// Instead of a SOURCE file: an exact beat grid at B beats per minute.
    #[arg(long, value_name = "B")]
    pub(crate) bpm: Option<f64>,
    /// Time of the grid's first beat, seconds (with --bpm).
    #[arg(long, value_name = "S", requires = "bpm", allow_hyphen_values = true)]
    pub(crate) offset: Option<f64>,
    /// Use every Nth beat of the source (2: half the tempo).
    #[arg(long, value_name = "N")]
    pub(crate) beat_every: Option<usize>,
    /// Shift every beat of the source by this many seconds (negative: earlier).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) nudge: Option<f64>,
    /// The music a dance SOURCE was danced to (.wav .flac .ogg .mp3, or a beats file):
    /// its beats decide the beat level and phase, and the dance's own beats are reported
    /// beside them with their offsets (a check of the dance against its music).
    #[arg(long, value_name = "SONG")]
    pub(crate) music: Option<PathBuf>,
    /// Where the music's time 0 plays on the dance's clock, seconds (default 0: the
    /// music starts with the dance's first frame; negative: before it).
    #[arg(long, value_name = "S", requires = "music", allow_hyphen_values = true)]
    pub(crate) music_offset: Option<f64>,
}

/// A value parser taking the names an enum owns (`NAMES`, parsed by its `FromStr`), so
/// the choices clap lists are the enum's own, in any case.
pub(crate) fn names<T>(names: &'static [&'static str]) -> impl TypedValueParser<Value = T>
where
    T: std::str::FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}

pub(crate) fn analysis(b: TransferParams, a: &Analysis) -> TransferParams {
    match a.fps {
        Some(fps) => b.fps(fps),
        None => b,
    }
}

/// What one motion file cannot say of itself (`beats` and `features`; `transfer` has a
/// pair of these per input, named after it).
#[derive(Args)]
pub(crate) struct FileArgs {
    /// The file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    pub(crate) input_fps: Option<f64>,
    /// ASF skeleton of an AMC file (default: the subject's .asf beside it).
    #[arg(long, value_name = "PATH")]
    pub(crate) asf: Option<PathBuf>,
}

impl FileArgs {
    /// The loader's options for this file under the analysis options `a`.
    pub(crate) fn loading(&self, a: &Analysis) -> LoadOptions {
        load_options(self.input_fps, self.asf.as_ref(), a)
    }
}

/// What the loader needs to know of one input file that the file cannot say.
pub(crate) fn load_options(
    input_fps: Option<f64>,
    asf: Option<&PathBuf>,
    a: &Analysis,
) -> LoadOptions {
    LoadOptions {
        input_fps,
        asf: asf.cloned(),
        up: a.up,
    }
}

/// Loads `path` under `stage` in `timings`.
pub(crate) fn load_timed(
    timings: &mut Timings,
    stage: &str,
    path: &Path,
    options: &LoadOptions,
) -> Result<Motion, Error> {
    Ok(timings.time(stage, || load(path, options))?)
}

pub(crate) fn rhythm_opts(mut b: TransferParams, a: &RhythmArgs) -> Result<TransferParams, Error> {
    if let Some(w) = a.window {
        b = b.window(w);
    }
    if let Some(r) = &a.tempo_range {
        let (lo, hi) = parse_tempo_range(r)?;
        b = b.tempo_range(lo, hi);
    }
    Ok(b)
}

pub(crate) fn weight_opts(b: TransferParams, a: &WeightsArgs) -> Result<TransferParams, Error> {
    Ok(match (&a.preset, &a.weights) {
        (_, Some(w)) => b.weights(parse_weights(w)?),
        (Some(p), None) => b.preset(*p),
        (None, None) => b,
    })
}

pub(crate) fn print_json(v: &serde_json::Value) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer(&mut out, v)
        .map_err(|e| e.to_string())
        .and_then(|()| writeln!(out).map_err(|e| e.to_string()))
        .map_err(|reason| Error::Output {
            path: "stdout".into(),
            reason,
        })
}

pub(crate) fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    std::fs::write(path, text + "\n").map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// A source as loaded: a motion's positions at the analysis rate, beats known as times,
/// or a grid. Which one follows the file's extension (music, beats file, else motion).
pub(crate) enum Loaded {
    Motion(onbeat::ValidPositions),
    Dance(onbeat::ValidPositions, DanceMusic),
    Beats(SourceBeats),
    Grid(BpmGrid),
}

impl Loaded {
    pub(crate) fn source(&self) -> Source<'_> {
        match self {
            Loaded::Motion(p) => Source::Motion(p),
            Loaded::Dance(p, m) => Source::Dance(p, m),
            Loaded::Beats(b) => Source::Beats(b),
            Loaded::Grid(g) => Source::Grid(*g),
        }
    }
}

/// Loads `path` (or the `--bpm` grid when there is no path) under `stage`; motions are
/// brought to the analysis rate (timed as `positions`). Returns it and its name.
pub(crate) fn load_source(
    timings: &mut Timings,
    stage: &str,
    path: Option<&Path>,
    r: &RhythmArgs,
    loading: &LoadOptions,
    options: &TransferOptions,
) -> Result<(Loaded, String), Error> {
    let Some(path) = path else {
        if r.music.is_some() {
            return Err(not_a_dance("the --bpm grid"));
        }
        let bpm = r.bpm.unwrap_or(120.0);
        let grid = BpmGrid::new(bpm, r.offset.unwrap_or(0.0))?;
        return Ok((Loaded::Grid(grid), format!("{bpm} BPM")));
    };
    let name = file_name(path);
    let is_motion = !(onbeat_music::is_music_path(path) || onbeat_music::is_beats_path(path));
    if r.music.is_some() && !is_motion {
        return Err(not_a_dance(&name));
    }
    let loaded = if !is_motion {
        Loaded::Beats(timings.time(stage, || SourceBeats::from_file(path, options))?)
    } else {
        let motion = load_timed(timings, stage, path, loading)?;
        let positions = timings.time("positions", || analysis_positions(&motion, options.fps()))?;
        match &r.music {
            None => Loaded::Motion(positions),
            Some(song) => {
                let offset = r.music_offset.unwrap_or(0.0);
                let music = timings.time("load_music", || {
                    DanceMusic::from_file(song, offset, options)
                })?;
                Loaded::Dance(positions, music)
            }
        }
    };
    Ok((loaded, name))
}

pub(crate) fn not_a_dance(what: &str) -> Error {
    Error::Option {
        name: "music",
        reason: format!(
            "--music gives the music of a dance SOURCE, but the source is {what}, whose \
             beats are used as they are: drop --music, or give the dance as SOURCE"
        ),
    }
}

pub(crate) fn beat_edit(r: &RhythmArgs) -> Result<onbeat::ValidBeatEdit, Error> {
    BeatEdit::new()
        .every(r.beat_every.unwrap_or(1))
        .nudge(r.nudge.unwrap_or(0.0))
        .check()
}
