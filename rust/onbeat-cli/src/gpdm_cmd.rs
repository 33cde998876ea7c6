//! `onbeat gpdm TARGET ... -o MODEL.json`: learn a GPDM of a motion (or of a `.csv`
//! matrix) and write the JSON model (data, mean, latent, kernels, scales, balance,
//! objective, objective_initial, iterations, seconds, trace).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use nalgebra::DMatrix;
use onbeat::gpdm::{training_matrix, Channels, GpdmRetimeError};
use onbeat::onbeat_gpdm::{read_matrix_csv, GpdmError, GpdmParams};
use onbeat::{load, Axis, Error, LoadOptions};

#[derive(Clone, Copy, ValueEnum)]
pub enum ChannelsArg {
    /// Joint rotations, root height and root velocity (what `--method gpdm` re-times).
    Angles,
    /// Joint positions relative to the root (the paper's representation).
    Positions,
}

#[derive(Args)]
pub struct GpdmArgs {
    /// Target motion (.bvh, .amc) or a .csv matrix (one frame a row, no header).
    target: PathBuf,
    /// Inclusive frame range A:B of the file.
    #[arg(long, value_name = "A:B")]
    frames: Option<String>,
    /// The file's real frame rate, overriding its header.
    #[arg(long, value_name = "F")]
    input_fps: Option<f64>,
    /// Resample to R frames per second first (default: the file's own rate).
    #[arg(long, value_name = "R")]
    fps: Option<f64>,
    /// What to model.
    #[arg(long, value_enum, default_value = "angles")]
    channels: ChannelsArg,
    /// Latent dimension d.
    #[arg(long, value_name = "d", default_value_t = 3)]
    latent_dim: usize,
    /// Balanced GPDM (dynamics term weighted by D/d).
    #[arg(long)]
    balanced: bool,
    /// L-BFGS iteration budget.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    max_iterations: usize,
    /// Relative objective decrease per 25-iteration cycle below which training stops
    /// (0: run the whole budget).
    #[arg(long, value_name = "T", default_value_t = 1e-2)]
    tolerance: f64,
    /// ASF skeleton of an AMC file (default: the subject's .asf beside it).
    #[arg(long, value_name = "PATH")]
    asf: Option<PathBuf>,
    /// World up axis of the file (default: detected for BVH, Y for AMC).
    #[arg(long, ignore_case = true, value_parser = crate::common::names::<Axis>(&Axis::NAMES))]
    up: Option<Axis>,
    /// Where to write the JSON model.
    #[arg(short = 'o', long = "output", value_name = "MODEL.json")]
    output: PathBuf,
}

fn parse_frames(s: &str) -> Result<(usize, usize), Error> {
    let bad = || Error::Option {
        name: "frames",
        reason: format!("'{s}' is not A:B with frame numbers A <= B"),
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let a: usize = a.trim().parse().map_err(|_| bad())?;
    let b: usize = b.trim().parse().map_err(|_| bad())?;
    if a > b {
        return Err(bad());
    }
    Ok((a, b))
}

/// The file's extension is `ext` (either case).
fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// The training matrix (one frame a row) of a motion file or a `.csv` matrix (taken as
/// the pose vectors as they are; the trainer centres them), rows `frames` of the file.
fn training_data(args: &GpdmArgs, name: &str) -> Result<DMatrix<f64>, Error> {
    let frames = args.frames.as_deref().map(parse_frames).transpose()?;
    let gpdm_err = |source: GpdmError| Error::Gpdm {
        input: name.to_string(),
        source: GpdmRetimeError::Model(source),
    };
    let range = |n: usize| match frames {
        None => Ok((0, n.saturating_sub(1))),
        Some((a, b)) if b < n => Ok((a, b)),
        Some((a, b)) => Err(Error::Option {
            name: "frames",
            reason: format!("{name}: frames {a}:{b} are not inside its {n} frames"),
        }),
    };
    if has_extension(&args.target, "csv") {
        let y = read_matrix_csv(&args.target).map_err(gpdm_err)?;
        let (a, b) = range(y.nrows())?;
        return Ok(y.rows(a, b - a + 1).clone_owned());
    }
    let loading = LoadOptions {
        input_fps: args.input_fps,
        asf: args.asf.clone(),
        up: args.up,
    };
    let mut motion = load(&args.target, &loading)?;
    let (a, b) = range(motion.frames())?;
    motion.poses = motion.poses[a..=b].to_vec();
    if let Some(fps) = args.fps {
        motion = motion.resample(fps)?;
    }
    let channels = match args.channels {
        ChannelsArg::Angles => Channels::Angles,
        ChannelsArg::Positions => Channels::Positions,
    };
    // ASF/AMC joints sit at their bone's start, CMU's positions at the bone's end.
    let bone_ends = has_extension(&args.target, "amc");
    training_matrix(&motion, channels, bone_ends).map_err(|source| Error::Gpdm {
        input: name.to_string(),
        source,
    })
}

/// Runs the subcommand; a summary goes to stderr.
pub fn run(args: GpdmArgs) -> Result<(), Error> {
    let name = args.target.display().to_string();
    let y = training_data(&args, &name)?;
    let gpdm_err = |source: GpdmError| Error::Gpdm {
        input: name.clone(),
        source: GpdmRetimeError::Model(source),
    };
    let model = GpdmParams::new()
        .latent_dim(args.latent_dim)
        .balanced(args.balanced)
        .max_iterations(args.max_iterations)
        .tolerance(args.tolerance)
        .fit(&y)
        .map_err(gpdm_err)?;
    let json = model.to_json().map_err(gpdm_err)?;
    std::fs::write(&args.output, json).map_err(|e| Error::Output {
        path: args.output.display().to_string(),
        reason: e.to_string(),
    })?;
    let m = model.model();
    eprintln!(
        "{name}: {} x {} training matrix, objective {:.3} -> {:.3} in {} iterations, {:.3} s ({:?}); wrote {}",
        y.nrows(),
        y.ncols(),
        m.objective_initial,
        m.objective,
        m.iterations,
        m.seconds,
        m.stop_reason,
        args.output.display()
    );
    Ok(())
}
