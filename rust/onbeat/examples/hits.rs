//! Beat hits of one transfer: the feature points found again on the written output
//! against their matched beats.
//!
//! `cargo run --release -p onbeat --example hits -- SOURCE TARGET [SOURCE_FPS [cubic|quintic|steady]]`

use std::path::PathBuf;

use onbeat::{
    analysis_positions, beat_hits, load, save_bvh, transfer_motions, Interpolation, LoadOptions,
    TransferOptions,
};

fn main() -> Result<(), onbeat::Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (source, target) = (PathBuf::from(&args[0]), PathBuf::from(&args[1]));
    let source_loading = LoadOptions {
        input_fps: args.get(2).map(|f| f.parse().expect("a number")),
        ..LoadOptions::default()
    };
    let mut builder = TransferOptions::builder();
    if let Some(name) = args.get(3) {
        builder = builder.interpolation(name.parse::<Interpolation>().expect("a time map"));
    }
    let options = builder.check()?;
    let out = std::env::temp_dir().join("onbeat-hits.bvh");
    let source = load(&source, &source_loading)?;
    let target = load(&target, &LoadOptions::default())?;
    let t = transfer_motions(&source, &target, &options)?;
    save_bvh(&t.motion, &out)?;
    let written = load(&out, &LoadOptions::default())?;
    let hits = beat_hits(&analysis_positions(&written, 30.0)?, &t.matches, &options)?;
    println!("matches (point, beat): {:?}", t.matches);
    println!("output points: {:?}", hits.points);
    println!(
        "offsets {:?}, mean |offset| {:.2}, max {}",
        hits.offsets, hits.mean, hits.max
    );
    Ok(())
}
