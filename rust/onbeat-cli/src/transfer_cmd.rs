//! `onbeat transfer SOURCE TARGET -o OUT.bvh`: the whole pipeline, with its report.

use std::path::PathBuf;

use clap::Args;
use onbeat::{
    save_bvh, transfer_from_motion, ContinueWith, Error, Interpolation, Length, MatchCost, Method,
    Timings, TransferOptions, TransferReport, DEFAULT_MAX_SPEED, DEFAULT_MIN_SPEED,
};

use crate::common::{
    analysis, beat_edit, load_options, load_source, load_timed, names, print_json, rhythm_opts,
    weight_opts, write_json, Analysis, RhythmArgs, WeightsArgs,
};

#[derive(Args)]
pub(crate) struct TransferArgs {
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

pub(crate) fn transfer(a: TransferArgs) -> Result<(), Error> {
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
