//! Beat hits of one transfer: the feature points found again on the written output
//! against their matched beats.
//!
//! `cargo run --release -p onbeat --example hits -- SOURCE TARGET [SOURCE_FPS [cubic|quintic|steady]]`

use std::path::PathBuf;

use onbeat::files::{analysis_positions, load_motion, transfer_files};
use onbeat::{beat_hits, Interpolation, TransferOptions};

fn main() -> Result<(), onbeat::Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (source, target) = (PathBuf::from(&args[0]), PathBuf::from(&args[1]));
    let mut builder = TransferOptions::builder();
    if let Some(fps) = args.get(2) {
        builder = builder.source_fps(fps.parse().expect("a number"));
    }
    match args.get(3).map(String::as_str) {
        Some("cubic") => builder = builder.interpolation(Interpolation::MonotoneCubic),
        Some("quintic") => builder = builder.interpolation(Interpolation::MonotoneQuintic),
        Some("steady") => builder = builder.interpolation(Interpolation::Steady),
        _ => {}
    }
    let options = builder.build()?;
    let out = std::env::temp_dir().join("onbeat-hits.bvh");
    let t = transfer_files(&source, &target, Some(&out), &options)?;
    let written = load_motion(&out, None, None, None)?;
    let hits = beat_hits(&analysis_positions(&written, 30.0)?, &t.matches, &options)?;
    println!("matches (point, beat): {:?}", t.matches);
    println!("output points: {:?}", hits.points);
    println!(
        "offsets {:?}, mean |offset| {:.2}, max {}",
        hits.offsets, hits.mean, hits.max
    );
    Ok(())
}
