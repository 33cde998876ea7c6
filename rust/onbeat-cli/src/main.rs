//! `onbeat`: beats of a source, feature points of a target, and the transfer of one onto
//! the other, from motion files (BVH, CMU ASF/AMC). Errors go to stderr with exit
//! status 1; `--json` results go to stdout.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use onbeat::files::{beats_file, display_name, features_file, save_motion, transfer_files};
use onbeat::report::{features_json, rhythm_json, timings_json, transfer_json};
use onbeat::sample::{make_sample, Sample};
use onbeat::{
    parse_preset, parse_tempo_range, parse_weights, Axis, Error, Interpolation, Method,
    TransferOptions, TransferOptionsBuilder,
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

#[derive(Clone, Copy, ValueEnum)]
enum UpArg {
    X,
    Y,
    Z,
}

impl From<UpArg> for Axis {
    fn from(u: UpArg) -> Axis {
        match u {
            UpArg::X => Axis::X,
            UpArg::Y => Axis::Y,
            UpArg::Z => Axis::Z,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum InterpArg {
    /// Steady speed around each pair, changing smoothly between them.
    Steady,
    /// Constant speed between pairs.
    Linear,
    /// Monotone cubic (Fritsch–Carlson).
    Cubic,
    /// Monotone quintic with a steady speed at each pair.
    Quintic,
}

#[derive(Args)]
struct Analysis {
    /// Analysis rate R in frames per second.
    #[arg(long, value_name = "R", default_value_t = 30.0)]
    fps: f64,
    /// World up axis of the files (default: detected for BVH, Y for AMC).
    #[arg(long, value_enum)]
    up: Option<UpArg>,
}

#[derive(Args)]
struct WeightsArgs {
    /// Feature weight preset.
    #[arg(long, value_name = "walk|run|dance", conflicts_with = "weights")]
    preset: Option<String>,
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
    /// Re-timing method: warp (time map + slerp) or gpdm (latent-space re-synthesis).
    #[arg(long, default_value = "warp")]
    method: String,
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
    /// Time map between matched pairs.
    #[arg(long, value_enum, default_value = "steady")]
    interpolation: InterpArg,
    /// Write the report (beats, feature points, matches, timings) as JSON here.
    #[arg(long, value_name = "REPORT.json")]
    report: Option<PathBuf>,
    /// Seed of every random choice.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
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

fn analysis(mut b: TransferOptionsBuilder, a: &Analysis) -> TransferOptionsBuilder {
    b = b.fps(a.fps);
    if let Some(up) = a.up {
        b = b.up(up.into());
    }
    b
}

fn rhythm_opts(
    mut b: TransferOptionsBuilder,
    a: &RhythmArgs,
) -> Result<TransferOptionsBuilder, Error> {
    if let Some(w) = a.window {
        b = b.window(w);
    }
    if let Some(r) = &a.tempo_range {
        let (lo, hi) = parse_tempo_range(r)?;
        b = b.tempo_range(lo, hi);
    }
    Ok(b)
}

fn weight_opts(
    b: TransferOptionsBuilder,
    a: &WeightsArgs,
) -> Result<TransferOptionsBuilder, Error> {
    Ok(match (&a.preset, &a.weights) {
        (_, Some(w)) => b.weights(parse_weights(w)?),
        (Some(p), None) => b.preset(parse_preset(p)?),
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
    if let Some(f) = a.input_fps {
        b = b.source_fps(f);
    }
    if let Some(p) = &a.asf {
        b = b.source_asf(p);
    }
    let options = b.build()?;
    let (rhythm, timings) = beats_file(&a.source, &options)?;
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
    if let Some(f) = a.input_fps {
        b = b.target_fps(f);
    }
    if let Some(p) = &a.asf {
        b = b.target_asf(p);
    }
    let options = b.build()?;
    let (features, timings) = features_file(&a.target, &options)?;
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
    let method: Method = a.method.parse()?;
    let mut b = analysis(TransferOptions::builder().method(method), &a.analysis);
    b = weight_opts(b, &a.weights)?;
    b = rhythm_opts(b, &a.rhythm)?;
    if let Some(f) = a.source_fps {
        b = b.source_fps(f);
    }
    if let Some(f) = a.target_fps {
        b = b.target_fps(f);
    }
    if let Some(p) = &a.source_asf {
        b = b.source_asf(p);
    }
    if let Some(p) = &a.target_asf {
        b = b.target_asf(p);
    }
    if let Some(f) = a.output_fps {
        b = b.output_fps(f);
    }
    b = b
        .extend_beats(a.extend_beats)
        .seed(a.seed)
        .interpolation(match a.interpolation {
            InterpArg::Steady => Interpolation::Steady,
            InterpArg::Linear => Interpolation::Linear,
            InterpArg::Cubic => Interpolation::MonotoneCubic,
            InterpArg::Quintic => Interpolation::MonotoneQuintic,
        });
    let options = b.build()?;
    let t = transfer_files(&a.source, &a.target, Some(&a.output), &options)?;
    let report = transfer_json(
        &t,
        method.name(),
        &display_name(&a.source),
        &display_name(&a.target),
    );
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
    save_motion(&motion, &a.output)?;
    eprintln!(
        "onbeat: wrote {} ({} frames at {} fps)",
        a.output.display(),
        motion.frames(),
        motion.fps
    );
    Ok(())
}
