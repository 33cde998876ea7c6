//! `onbeat features TARGET`: the weighted feature points of a motion.

use std::path::PathBuf;

use clap::Args;
use onbeat::report::{features_json, timings_json};
use onbeat::{analyse_features, analysis_positions, file_name, Error, Timings, TransferOptions};

use crate::common::{
    analysis, load_timed, print_json, weight_opts, Analysis, FileArgs, WeightsArgs,
};

#[derive(Args)]
pub(crate) struct FeaturesArgs {
    /// Target motion (.bvh or .amc).
    target: PathBuf,
    #[command(flatten)]
    weights: WeightsArgs,
    #[command(flatten)]
    file: FileArgs,
    #[command(flatten)]
    analysis: Analysis,
    /// Print one JSON object to stdout.
    #[arg(long)]
    json: bool,
}

pub(crate) fn features(a: FeaturesArgs) -> Result<(), Error> {
    let mut b = analysis(TransferOptions::builder(), &a.analysis);
    b = weight_opts(b, &a.weights)?;
    let options = b.check()?;
    let mut timings = Timings::default();
    let loading = a.file.loading(&a.analysis);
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
