//! `onbeat`: beats of a source, feature points of a target, and the transfer of one onto
//! the other, from motion files (BVH, CMU ASF/AMC); the source may also be music
//! (WAV/FLAC/OGG), a beats file (.txt/.beats/.csv) or `--bpm B [--offset S]`. Errors go to
//! stderr with exit status 1; `--json` results go to stdout.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use onbeat::report::{features_json, rhythm_json, timings_json};
use onbeat::sample::{make_sample, Sample};
use onbeat::{
    analyse_features, analyse_source, analysis_positions, file_name, load, parse_tempo_range,
    parse_weights, save_bvh, transfer_from_motion, Axis, BeatEdit, BpmGrid, ContinueWith,
    DanceMusic, Error, Interpolation, Length, LevelEvidence, LoadOptions, MatchCost, Method,
    Motion, Preset, Source, SourceBeats, SourceKind, SourceRhythm, Timings, TransferOptions,
    TransferParams, TransferReport, DEFAULT_MAX_SPEED, DEFAULT_MIN_SPEED,
};

mod gpdm_cmd;

#[derive(Parser)]
#[command(
    name = "onbeat",
    version,
    about = "Rhythmical motion transfer: put a target motion's key moments on a source's beats"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Beats of a source: a rhythmic motion (ST-PCA rhythm curve, candidates, reference
    /// period), music, a beats file or a BPM grid.
    Beats(BeatsArgs),
    /// Feature points of a motion (weighted weight effort, motion span, motion density).
    Features(FeaturesArgs),
    /// Re-time TARGET so that its feature points land on SOURCE's beats; writes BVH.
    Transfer(TransferArgs),
    /// Write a procedural sample: a motion as BVH (a walker or a bouncing dancer) or a
    /// song with exactly known beats as WAV.
    Sample(SampleArgs),
    /// Learn a GPDM of TARGET (a motion or a .csv matrix) and write it as JSON.
    Gpdm(gpdm_cmd::GpdmArgs),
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

#[derive(Args)]
struct Analysis {
    /// Analysis rate R in frames per second (default: 30).
    #[arg(long, value_name = "R")]
    fps: Option<f64>,
    /// World up axis of the files (default: detected for BVH, Y for AMC).
    #[arg(long, ignore_case = true, value_parser = names::<Axis>(&Axis::NAMES))]
    up: Option<Axis>,
}

#[derive(Args)]
struct WeightsArgs {
    /// Feature weight preset (default: walk).
    #[arg(long, conflicts_with = "weights", ignore_case = true,
          value_parser = names::<Preset>(&Preset::NAMES))]
    preset: Option<Preset>,
    /// Feature weights a1,a2,a3 (weight effort, motion span, motion density), summing to 1.
    #[arg(long, value_name = "A1,A2,A3", allow_hyphen_values = true)]
    weights: Option<String>,
}

#[derive(Args)]
struct RhythmArgs {
    /// ST-PCA window in analysis frames (default: 2 s).
    #[arg(long, value_name = "W")]
    window: Option<usize>,
    /// Allowed tempo range in BPM, e.g. 90:150 (motion and music sources).
    #[arg(long, value_name = "MIN:MAX")]
    tempo_range: Option<String>,
    /// Instead of a SOURCE file: an exact beat grid at B beats per minute.
    #[arg(long, value_name = "B")]
    bpm: Option<f64>,
    /// Time of the grid's first beat, seconds (with --bpm).
    #[arg(long, value_name = "S", requires = "bpm", allow_hyphen_values = true)]
    offset: Option<f64>,
    /// Use every Nth beat of the source (2: half the tempo).
    #[arg(long, value_name = "N")]
    beat_every: Option<usize>,
    /// Shift every beat of the source by this many seconds (negative: earlier).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    nudge: Option<f64>,
    /// The music a dance SOURCE was danced to (.wav .flac .ogg .mp3, or a beats file):
    /// its beats decide the beat level and phase, and the dance's own beats are reported
    /// beside them with their offsets (a check of the dance against its music).
    #[arg(long, value_name = "SONG")]
    music: Option<PathBuf>,
    /// Where the music's time 0 plays on the dance's clock, seconds (default 0: the
    /// music starts with the dance's first frame; negative: before it).
    #[arg(long, value_name = "S", requires = "music", allow_hyphen_values = true)]
    music_offset: Option<f64>,
}

#[derive(Args)]
struct BeatsArgs {
    /// Source: a motion (.bvh, .amc), music (.wav .flac .ogg) or a beats file (.txt
    /// .beats .csv); omit it with --bpm.
    #[arg(required_unless_present = "bpm", conflicts_with = "bpm")]
    source: Option<PathBuf>,
    /// Length of a --bpm grid, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, requires = "bpm")]
    seconds: f64,
    /// The file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    input_fps: Option<f64>,
    /// ASF skeleton of an AMC file (default: the subject's .asf beside it).
    #[arg(long, value_name = "PATH")]
    asf: Option<PathBuf>,
    #[command(flatten)]
    analysis: Analysis,
    #[command(flatten)]
    rhythm: RhythmArgs,
    /// Print one JSON object to stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct FeaturesArgs {
    /// Target motion (.bvh or .amc).
    target: PathBuf,
    #[command(flatten)]
    weights: WeightsArgs,
    /// The file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    input_fps: Option<f64>,
    /// ASF skeleton of an AMC file (default: the subject's .asf beside it).
    #[arg(long, value_name = "PATH")]
    asf: Option<PathBuf>,
    #[command(flatten)]
    analysis: Analysis,
    /// Print one JSON object to stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct TransferArgs {
    /// SOURCE TARGET: the rhythm source (a motion .bvh/.amc, music .wav/.flac/.ogg, or a
    /// beats file .txt/.beats/.csv) and the target motion to re-time (.bvh or .amc). With
    /// --bpm only TARGET.
    #[arg(value_name = "SOURCE] [TARGET", num_args = 1..=2, required = true)]
    inputs: Vec<PathBuf>,
    /// Output BVH (the target's skeleton, on the source's timeline).
    #[arg(short, long, value_name = "OUT.bvh")]
    output: PathBuf,
    /// Re-timing method: warp (time map + slerp, the default) or gpdm (latent-space
    /// re-synthesis).
    #[arg(long, ignore_case = true, value_parser = names::<Method>(&Method::NAMES))]
    method: Option<Method>,
    #[command(flatten)]
    weights: WeightsArgs,
    /// The source file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    source_fps: Option<f64>,
    /// The target file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    target_fps: Option<f64>,
    /// ASF skeleton of an AMC source.
    #[arg(long, value_name = "PATH")]
    source_asf: Option<PathBuf>,
    /// ASF skeleton of an AMC target.
    #[arg(long, value_name = "PATH")]
    target_asf: Option<PathBuf>,
    #[command(flatten)]
    analysis: Analysis,
    /// Output frame rate (default: R).
    #[arg(long, value_name = "F")]
    output_fps: Option<f64>,
    #[command(flatten)]
    rhythm: RhythmArgs,
    /// When the source has fewer beats than the target has feature points, extend its
    /// beats by its period instead of failing.
    #[arg(long)]
    extend_beats: bool,
    /// Time map between matched pairs: steady (the default: steady speed around each
    /// pair, changing smoothly between them), linear (constant speed between pairs),
    /// cubic (monotone, Fritsch–Carlson) or quintic (monotone, steady at each pair).
    #[arg(long, ignore_case = true,
          value_parser = names::<Interpolation>(&Interpolation::NAMES))]
    interpolation: Option<Interpolation>,
    /// How long the output is: source (the default: as long as the music or the dance; a
    /// shorter target is looped when it is cyclic, its last pose held when not), target
    /// (until the target ends, the paper's output) or a number of SECONDS.
    #[arg(long, value_name = "source|target|SECONDS", value_parser = parse_length)]
    length: Option<Length>,
    /// The matching's cost: pace (the default: keep the playback speed near the
    /// target's own, inside --min-speed..--max-speed, a step skipping a beat rather than
    /// rushing) or distance (the paper's (u - v)^2: each key moment on its nearest beat).
    #[arg(long, ignore_case = true, value_parser = names::<MatchCost>(&MatchCost::NAMES))]
    match_cost: Option<MatchCost>,
    /// How a target shorter than the output goes on past its end: loop (the default: a
    /// cyclic target looped at a matched loop point, a non-cyclic one's last pose held)
    /// or dynamics (the target's GPDM's mean dynamics run on from its last frame: no
    /// repeated clip, but it drifts off the target's poses; the report's continuation
    /// gives its seam, energy and when it goes still).
    #[arg(long, ignore_case = true, value_parser = names::<ContinueWith>(&ContinueWith::NAMES))]
    continue_with: Option<ContinueWith>,
    /// Slowest playback speed the pace cost allows, target seconds per output second,
    /// 0 < S <= 1 (default: 0.67).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    min_speed: Option<f64>,
    /// Fastest playback speed the pace cost allows, S >= 1 (default: 1.5). When no
    /// choice of beats keeps inside the range, it is widened and the report says so.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    max_speed: Option<f64>,
    /// Write the report (beats, feature points, matches, timings) as JSON here.
    #[arg(long, value_name = "REPORT.json")]
    report: Option<PathBuf>,
    /// Seed of every random choice (default: 0).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Print the report to stdout as well.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum SampleKind {
    Walker,
    Dancer,
    /// 4/4 drums, bass and chords at --bpm (WAV, 22.05 kHz), first beat at 0.5 s.
    Song,
}

#[derive(Args)]
struct SampleArgs {
    /// Which sample.
    #[arg(value_enum)]
    kind: SampleKind,
    /// Output BVH (WAV for the song).
    #[arg(short, long, value_name = "OUT.bvh")]
    output: PathBuf,
    /// The song's true beat times as a beats file (one time in seconds per line).
    #[arg(long, value_name = "BEATS.txt")]
    beats_file: Option<PathBuf>,
    /// Tempo of the dancer or the song in beats per minute.
    #[arg(long, default_value_t = 120.0)]
    bpm: f64,
    /// Length in seconds (default: the sample's own).
    #[arg(long)]
    seconds: Option<f64>,
    /// Frame rate (default: the sample's own, 30).
    #[arg(long)]
    fps: Option<f64>,
    /// Seed of the sample's noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("onbeat: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Beats(a) => beats(a),
        Command::Features(a) => features(a),
        Command::Transfer(a) => transfer(a),
        Command::Sample(a) => sample(a),
        Command::Gpdm(a) => gpdm_cmd::run(a),
    }
}

fn analysis(b: TransferParams, a: &Analysis) -> TransferParams {
    match a.fps {
        Some(fps) => b.fps(fps),
        None => b,
    }
}

/// What the loader needs to know of one input file that the file cannot say.
fn load_options(input_fps: Option<f64>, asf: Option<&PathBuf>, a: &Analysis) -> LoadOptions {
    LoadOptions {
        input_fps,
        asf: asf.cloned(),
        up: a.up,
    }
}

/// Loads `path` under `stage` in `timings`.
fn load_timed(
    timings: &mut Timings,
    stage: &str,
    path: &Path,
    options: &LoadOptions,
) -> Result<Motion, Error> {
    Ok(timings.time(stage, || load(path, options))?)
}

fn rhythm_opts(mut b: TransferParams, a: &RhythmArgs) -> Result<TransferParams, Error> {
    if let Some(w) = a.window {
        b = b.window(w);
    }
    if let Some(r) = &a.tempo_range {
        let (lo, hi) = parse_tempo_range(r)?;
        b = b.tempo_range(lo, hi);
    }
    Ok(b)
}

fn weight_opts(b: TransferParams, a: &WeightsArgs) -> Result<TransferParams, Error> {
    Ok(match (&a.preset, &a.weights) {
        (_, Some(w)) => b.weights(parse_weights(w)?),
        (Some(p), None) => b.preset(*p),
        (None, None) => b,
    })
}

fn print_json(v: &serde_json::Value) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer(&mut out, v)
        .map_err(|e| e.to_string())
        .and_then(|()| writeln!(out).map_err(|e| e.to_string()))
        .map_err(|reason| Error::Output {
            path: "stdout".into(),
            reason,
        })
}

/// A source as loaded: a motion's positions at the analysis rate, beats known as times,
/// or a grid. Which one follows the file's extension (music, beats file, else motion).
enum Loaded {
    Motion(onbeat::ValidPositions),
    Dance(onbeat::ValidPositions, DanceMusic),
    Beats(SourceBeats),
    Grid(BpmGrid),
}

impl Loaded {
    fn source(&self) -> Source<'_> {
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
fn load_source(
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

fn not_a_dance(what: &str) -> Error {
    Error::Option {
        name: "music",
        reason: format!(
            "--music gives the music of a dance SOURCE, but the source is {what}, whose \
             beats are used as they are: drop --music, or give the dance as SOURCE"
        ),
    }
}

fn beat_edit(r: &RhythmArgs) -> Result<onbeat::ValidBeatEdit, Error> {
    BeatEdit::new()
        .every(r.beat_every.unwrap_or(1))
        .nudge(r.nudge.unwrap_or(0.0))
        .check()
}

fn beats(a: BeatsArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    b = rhythm_opts(b, &a.rhythm)?;
    let options = b.check()?;
    let edit = beat_edit(&a.rhythm)?;
    let mut timings = Timings::default();
    let loading = load_options(a.input_fps, a.asf.as_ref(), &a.analysis);
    let (loaded, name) = load_source(
        &mut timings,
        "load",
        a.source.as_deref(),
        &a.rhythm,
        &loading,
        &options,
    )?;
    // A grid printed on its own spans --seconds.
    let loaded = match loaded {
        Loaded::Grid(g) => Loaded::Beats(SourceBeats::from_grid(&g, a.seconds)?),
        other => other,
    };
    let SourceRhythm {
        rhythm,
        kind,
        beat_times,
        downbeat_times,
        music_check,
        ..
    } = timings.time("rhythm", || {
        analyse_source(loaded.source(), &edit, &options, &name, 0.0)
    })?;
    if a.json {
        let mut v = rhythm_json(&rhythm);
        v["file"] = name.into();
        v["kind"] = kind.name().into();
        v["beat_times"] = beat_times.into();
        v["downbeat_times"] = downbeat_times.into();
        v["music_check"] = serde_json::to_value(&music_check).unwrap_or_default();
        v["seconds"] = timings_json(&timings);
        print_json(&v)
    } else {
        println!(
            "{name} ({}): {} frames at {} fps",
            kind.name(),
            rhythm.frames,
            rhythm.fps
        );
        println!("candidates: {}", rhythm.candidates.len());
        println!("beats ({}): {:?}", rhythm.beats.len(), rhythm.beats);
        println!(
            "period {:.2} frames ({:.1} BPM), AFPR {:.2} frames",
            rhythm.period, rhythm.tempo_bpm, rhythm.afpr
        );
        if music_check.is_none() && matches!(kind, SourceKind::Motion | SourceKind::Music) {
            for line in level_lines(&rhythm.level_evidence) {
                println!("{line}");
            }
        }
        if let Some(check) = &music_check {
            println!("beats decided by {}", rhythm.level_evidence.decided_by);
            // The music's other levels, and the range that takes the best of them.
            for line in level_lines(&rhythm.level_evidence).into_iter().skip(1) {
                println!("{line}");
            }
            println!("{}", check.summary());
            let ms: Vec<String> = check
                .offsets
                .iter()
                .map(|o| format!("{:+.0}", 1000.0 * o))
                .collect();
            println!(
                "the motion's beats from the nearest music beat, ms: [{}]",
                ms.join(", ")
            );
        }
        Ok(())
    }
}

/// The beat level's evidence for a terminal: why this level, the other metrical levels
/// with their share of the score, and the flag that takes the best of them.
fn level_lines(e: &LevelEvidence) -> Vec<String> {
    let mut lines = vec![format!("level: {}", e.describe())];
    if let Some(best) = e.alternatives.first() {
        let others: Vec<String> = e
            .alternatives
            .iter()
            .map(|a| format!("{} {:.0} BPM ({:.2})", a.relation, a.bpm, a.relative_score))
            .collect();
        lines.push(format!(
            "other levels (score over the chosen one's): {}",
            others.join(", ")
        ));
        lines.push(format!(
            "to take the {} instead: --tempo-range {:.0}:{:.0}",
            best.relation, best.tempo_range.0, best.tempo_range.1
        ));
    }
    lines
}

fn features(a: FeaturesArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    b = weight_opts(b, &a.weights)?;
    let options = b.check()?;
    let mut timings = Timings::default();
    let loading = load_options(a.input_fps, a.asf.as_ref(), &a.analysis);
    let motion = load_timed(&mut timings, "load", &a.target, &loading)?;
    let positions = timings.time("positions", || analysis_positions(&motion, options.fps()))?;
    let features = timings.time("features", || {
        analyse_features(&positions, &options, &motion.name)
    })?;
    if a.json {
        let mut v = features_json(&features);
        v["file"] = file_name(&a.target).into();
        v["seconds"] = timings_json(&timings);
        print_json(&v)
    } else {
        println!(
            "{}: {} frames at {} fps",
            file_name(&a.target),
            features.frames,
            features.fps
        );
        println!("weights: {:?}", features.weights);
        println!(
            "feature points ({}): {:?}",
            features.points.len(),
            features.points
        );
        Ok(())
    }
}

fn transfer(a: TransferArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    if let Some(m) = a.method {
        b = b.method(m);
    }
    if let Some(i) = a.interpolation {
        b = b.interpolation(i);
    }
    if let Some(s) = a.seed {
        b = b.seed(s);
    }
    b = weight_opts(b, &a.weights)?;
    b = rhythm_opts(b, &a.rhythm)?;
    if let Some(f) = a.output_fps {
        b = b.output_fps(f);
    }
    if let Some(l) = a.length {
        b = b.length(l);
    }
    if let Some(c) = a.match_cost {
        b = b.match_cost(c);
    }
    if let Some(c) = a.continue_with {
        b = b.continue_with(c);
    }
    b = b.speed_range(
        a.min_speed.unwrap_or(DEFAULT_MIN_SPEED),
        a.max_speed.unwrap_or(DEFAULT_MAX_SPEED),
    );
    b = b.extend_beats(a.extend_beats);
    let options = b.check()?;
    let edit = beat_edit(&a.rhythm)?;
    let (source_path, target_path) = match (a.rhythm.bpm, a.inputs.as_slice()) {
        (None, [source, target]) => (Some(source.as_path()), target.as_path()),
        (Some(_), [target]) => (None, target.as_path()),
        (None, _) => {
            return Err(Error::Option {
                name: "SOURCE",
                reason: "give SOURCE and TARGET (or --bpm B and TARGET)".into(),
            })
        }
        (Some(_), _) => {
            return Err(Error::Option {
                name: "bpm",
                reason: "--bpm replaces SOURCE: give only TARGET".into(),
            })
        }
    };
    let mut loads = Timings::default();
    let source_loading = load_options(a.source_fps, a.source_asf.as_ref(), &a.analysis);
    let target_loading = load_options(a.target_fps, a.target_asf.as_ref(), &a.analysis);
    let (source, source_name) = load_source(
        &mut loads,
        "load_source",
        source_path,
        &a.rhythm,
        &source_loading,
        &options,
    )?;
    let target = load_timed(&mut loads, "load_target", target_path, &target_loading)?;
    let mut t = transfer_from_motion(source.source(), &source_name, &edit, &target, &options)?;
    let mut timings = loads.then(t.timings);
    timings.time("write", || save_bvh(&t.motion, &a.output))?;
    t.timings = timings;
    let report = TransferReport::of(&t).to_json();
    if let Some(path) = &a.report {
        write_json(path, &report)?;
    }
    if a.json {
        print_json(&report)?;
    } else {
        eprintln!(
            "onbeat: {} beats ({}), {} feature points, {} matched; wrote {} ({} frames at {} fps)",
            t.beats.len(),
            t.kind.name(),
            t.features.points.len(),
            t.matches.len(),
            a.output.display(),
            t.output_frames(),
            t.output_fps()
        );
        let c = &t.continuation;
        match c.kind {
            "loop" => eprintln!(
                "onbeat: the target ({:.2} s) is looped over {:.2}-{:.2} s to fill {:.2} s \
                 ({} joins)",
                t.target_seconds,
                c.loop_start.unwrap_or(0.0),
                c.loop_end.unwrap_or(0.0),
                t.output_seconds(),
                c.joins.len()
            ),
            "hold" => eprintln!(
                "onbeat: the target ({:.2} s) is not cyclic: its last pose is held from {:.2} s \
                 to {:.2} s",
                t.target_seconds,
                c.held_from.unwrap_or(0.0),
                t.output_seconds()
            ),
            _ => {}
        }
        let sp = &t.speed;
        if sp.waiting_frames > 0 {
            eprintln!(
                "onbeat: the first pose waits {:.2} s for the first beat (the target has too \
                 little motion before its first key moment to fill the intro at {}x)",
                sp.waiting_frames as f64 / t.output_fps(),
                sp.min_speed
            );
        }
        eprintln!(
            "onbeat: playback speed p5 {:.2}, median {:.2}, p95 {:.2}, max {:.2}; {:.0} % of \
             frames within {}..{}{}",
            sp.p5,
            sp.p50,
            sp.p95,
            sp.max,
            100.0 * sp.inside,
            sp.min_speed,
            sp.max_speed,
            match (sp.widened, sp.bounds) {
                (true, Some([lo, hi])) =>
                    format!(" (no choice of beats fitted: widened to {lo:.2}..{hi:.2})"),
                _ => String::new(),
            }
        );
    }
    Ok(())
}

/// `--length`: source, target or a number of seconds (checked with the other options).
fn parse_length(s: &str) -> Result<Length, Error> {
    s.parse()
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(v).map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    std::fs::write(path, text + "\n").map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

fn sample(a: SampleArgs) -> Result<(), Error> {
    let kind = match a.kind {
        SampleKind::Walker => Sample::Walker,
        SampleKind::Dancer => Sample::Dancer { bpm: a.bpm },
        SampleKind::Song => return song(&a),
    };
    let motion = make_sample(kind, a.seconds, a.fps, a.seed)?;
    save_bvh(&motion, &a.output)?;
    eprintln!(
        "onbeat: wrote {} ({} frames at {} fps)",
        a.output.display(),
        motion.frames(),
        motion.fps
    );
    Ok(())
}

/// The sample song: WAV, and its true beats as a beats file when asked.
fn song(a: &SampleArgs) -> Result<(), Error> {
    let seconds = a.seconds.unwrap_or(20.0);
    let song = onbeat::sample::make_song(a.bpm, seconds, a.seed, &a.output)?;
    if let Some(path) = &a.beats_file {
        write_beats(path, &song.beat_times)?;
    }
    eprintln!(
        "onbeat: wrote {} ({seconds} s at {} Hz, {} beats at {} BPM)",
        a.output.display(),
        song.rate,
        song.beat_times.len(),
        a.bpm
    );
    Ok(())
}

fn write_beats(path: &Path, times: &[f64]) -> Result<(), Error> {
    let text: String = times.iter().map(|t| format!("{t:.6}\n")).collect();
    std::fs::write(path, format!("# beat times, seconds\n{text}")).map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}
