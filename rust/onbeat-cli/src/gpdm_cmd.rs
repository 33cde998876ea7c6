//! `onbeat gpdm TARGET ... -o MODEL.json`: learn a GPDM of a motion (or of a `.csv`
//! matrix) and write the JSON model (data, mean, latent, kernels, scales, balance,
//! objective, objective_initial, iterations, seconds, trace).

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use onbeat::gpdm_method::onbeat_gpdm::GpdmParams;
use onbeat::gpdm_method::{training_matrix, Channels, TrainingInput};
use onbeat::{Axis, Error};

#[derive(Clone, Copy, ValueEnum)]
pub enum ChannelsArg {
    /// Joint rotations, root height and root velocity (what `--method gpdm` re-times).
    Angles,
    /// Joint positions relative to the root (the paper's representation).
    Positions,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum GpdmUp {
    X,
    Y,
    Z,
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
    #[arg(long, value_enum)]
    up: Option<GpdmUp>,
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

/// Runs the subcommand; a summary goes to stderr.
pub fn run(args: GpdmArgs) -> Result<(), Error> {
    let frames = args.frames.as_deref().map(parse_frames).transpose()?;
    let up = args.up.map(|u| match u {
        GpdmUp::X => Axis::X,
        GpdmUp::Y => Axis::Y,
        GpdmUp::Z => Axis::Z,
    });
    let input = TrainingInput {
        frames,
        input_fps: args.input_fps,
        fps: args.fps,
        asf: args.asf.as_deref(),
        up,
    };
    let channels = match args.channels {
        ChannelsArg::Angles => Channels::Angles,
        ChannelsArg::Positions => Channels::Positions,
    };
    let name = args.target.display().to_string();
    let fail = |reason: String| Error::Output {
        path: name.clone(),
        reason,
    };
    let y = training_matrix(&args.target, channels, &input).map_err(|e| fail(e.to_string()))?;
    let model = GpdmParams::new()
        .latent_dim(args.latent_dim)
        .balanced(args.balanced)
        .max_iterations(args.max_iterations)
        .tolerance(args.tolerance)
        .fit(&y)
        .map_err(|e| fail(format!("GPDM: {e}")))?;
    let json = model.to_json().map_err(|e| fail(e.to_string()))?;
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
