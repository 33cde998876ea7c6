//! `onbeat`: beats of a source, feature points of a target, and the transfer of one onto
//! the other, from motion files (BVH, CMU ASF/AMC). Errors go to stderr with exit
//! status 1; `--json` results go to stdout.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use onbeat::report::{features_json, rhythm_json, timings_json};
use onbeat::sample::{make_sample, Sample};
use onbeat::{
    analyse_features, analyse_rhythm, analysis_positions, load, parse_tempo_range, parse_weights,
    save_bvh, transfer_motions, Axis, Error, Interpolation, LoadOptions, Method, Motion, Preset,
    Timings, TransferOptions, TransferParams, TransferReport,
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
    /// Beats of a rhythmic motion (ST-PCA rhythm curve, candidates, reference period).
    Beats(BeatsArgs),
    /// Feature points of a motion (weighted weight effort, motion span, motion density).
    Features(FeaturesArgs),
    /// Re-time TARGET so that its feature points land on SOURCE's beats; writes BVH.
    Transfer(TransferArgs),
    /// Write a procedural sample motion as BVH (a walker or a bouncing dancer).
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
    /// Allowed tempo range in BPM, e.g. 90:150.
    #[arg(long, value_name = "MIN:MAX")]
    tempo_range: Option<String>,
}

#[derive(Args)]
struct BeatsArgs {
    /// Source motion (.bvh or .amc).
    source: PathBuf,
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
    /// Rhythmic source motion (.bvh or .amc).
    source: PathBuf,
    /// Target motion to re-time (.bvh or .amc).
    target: PathBuf,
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
}

#[derive(Args)]
struct SampleArgs {
    /// Which sample.
    #[arg(value_enum)]
    kind: SampleKind,
    /// Output BVH.
    #[arg(short, long, value_name = "OUT.bvh")]
    output: PathBuf,
    /// Tempo of the dancer in beats per minute.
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

/// The file name of a path, for messages.
fn display_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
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

fn beats(a: BeatsArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    b = rhythm_opts(b, &a.rhythm)?;
    let options = b.check()?;
    let mut timings = Timings::default();
    let loading = load_options(a.input_fps, a.asf.as_ref(), &a.analysis);
    let motion = load_timed(&mut timings, "load", &a.source, &loading)?;
    let positions = timings.time("positions", || analysis_positions(&motion, options.fps()))?;
    let rhythm = timings.time("rhythm", || {
        analyse_rhythm(&positions, &options, &motion.name)
    })?;
    if a.json {
        let mut v = rhythm_json(&rhythm);
        v["file"] = display_name(&a.source).into();
        v["seconds"] = timings_json(&timings);
        print_json(&v)
    } else {
        println!(
            "{}: {} frames at {} fps",
            display_name(&a.source),
            rhythm.frames,
            rhythm.fps
        );
        println!("candidates: {}", rhythm.candidates.len());
        println!("beats ({}): {:?}", rhythm.beats.len(), rhythm.beats);
        println!(
            "period {:.2} frames ({:.1} BPM), AFPR {:.2} frames",
            rhythm.period, rhythm.tempo_bpm, rhythm.afpr
        );
        Ok(())
    }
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
        v["file"] = display_name(&a.target).into();
        v["seconds"] = timings_json(&timings);
        print_json(&v)
    } else {
        println!(
            "{}: {} frames at {} fps",
            display_name(&a.target),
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
    b = b.extend_beats(a.extend_beats);
    let options = b.check()?;
    let mut loads = Timings::default();
    let source_loading = load_options(a.source_fps, a.source_asf.as_ref(), &a.analysis);
    let target_loading = load_options(a.target_fps, a.target_asf.as_ref(), &a.analysis);
    let source = load_timed(&mut loads, "load_source", &a.source, &source_loading)?;
    let target = load_timed(&mut loads, "load_target", &a.target, &target_loading)?;
    let mut t = transfer_motions(&source, &target, &options)?;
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
            "onbeat: {} beats, {} feature points, {} matched; wrote {} ({} frames at {} fps)",
            t.beats.len(),
            t.features.points.len(),
            t.matches.len(),
            a.output.display(),
            t.output_frames(),
            t.output_fps()
        );
    }
    Ok(())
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
