//! Prints how long feature extraction takes on walker clips of growing length.
//!
//! Run: `cargo run --release -p onbeat-features --example features_timing`

use std::time::Instant;

use onbeat_features::{FeatureParams, Preset};
use onbeat_samples::{walker, WalkerParams};

fn main() {
    println!("{:>8} {:>7} {:>12}", "frames", "joints", "time (ms)");
    for frames in [300, 3_000, 30_000] {
        let Ok(params) = WalkerParams::new().frames(frames).noise(0.005).check() else {
            return;
        };
        let pos = walker(&params).positions();
        let reps = if frames <= 3_000 { 20 } else { 2 };
        let start = Instant::now();
        let mut points = 0;
        for _ in 0..reps {
            match FeatureParams::preset(Preset::Walk).extract(&pos) {
                Ok(f) => points = f.points.len(),
                Err(e) => {
                    eprintln!("{e}");
                    return;
                }
            }
        }
        let ms = start.elapsed().as_secs_f64() * 1e3 / reps as f64;
        println!(
            "{frames:>8} {:>7} {ms:>12.3}  ({points} points)",
            pos.joints()
        );
    }
}
