//! Sweeps the feature weights over the CMU walks and jogs (default filters) and prints,
//! per weight triple, the reference steps hit within 3 frames, the points further than
//! 3 frames from any step, and the mean distance, summed over each group of clips.
//!
//! Run: `cargo run --release -p onbeat-features --example weights_sweep`

use onbeat_features::FeatureParams;
use onbeat_motion::ValidPositions;
use onbeat_testdata::{cmu, ANALYSIS_FPS};

#[path = "../tests/common/steps.rs"]
mod reference;
use reference::reference_steps;

fn clip(file: &str) -> Option<(ValidPositions, Vec<usize>)> {
    let pos = cmu::positions(file, ANALYSIS_FPS).ok()?.check().ok()?;
    let steps = reference_steps(&pos);
    Some((pos, steps))
}

fn main() {
    let walks = [
        "02_01.amc",
        "02_02.amc",
        "35_01.amc",
        "35_02.amc",
        "35_03.amc",
        "35_04.amc",
        "35_05.amc",
        "03_01.amc",
        "05_01.amc",
        "131_01.bvh",
    ];
    let jogs = [
        "02_03.amc",
        "35_17.amc",
        "35_18.amc",
        "35_20.amc",
        "35_21.amc",
        "35_22.amc",
        "35_23.amc",
    ];
    for (group, files) in [("walks", &walks[..]), ("jogs", &jogs[..])] {
        let clips: Vec<_> = files.iter().filter_map(|f| clip(f)).collect();
        let total: usize = clips.iter().map(|(_, s)| s.len()).sum();
        println!("\n{group}: {} clips, {total} reference steps", clips.len());
        println!("  a1   a2   a3   hit  extra  points  mean|d|");
        for a2 in [0.0, 0.1, 0.2] {
            for k in 0..=10 {
                let a1 = k as f64 / 10.0;
                let a3 = 1.0 - a1 - a2;
                if a3 < -1e-9 {
                    continue;
                }
                let Ok(params) = FeatureParams::weights([a1, a2, a3.max(0.0)]).check() else {
                    continue;
                };
                let (mut hit, mut extra, mut points, mut dsum) = (0, 0, 0, 0usize);
                for (pos, steps) in &clips {
                    let Ok(f) = params.extract(pos) else { continue };
                    for &v in &f.points {
                        let d = steps.iter().map(|&s| s.abs_diff(v)).min().unwrap_or(99);
                        dsum += d;
                        extra += usize::from(d > 3);
                    }
                    points += f.points.len();
                    hit += steps
                        .iter()
                        .filter(|&&s| f.points.iter().any(|&v| v.abs_diff(s) <= 3))
                        .count();
                }
                println!(
                    "  {a1:.1}  {a2:.1}  {a3:.1}  {hit:4}  {extra:5}  {points:6}  {:7.2}",
                    dsum as f64 / points.max(1) as f64
                );
            }
        }
    }
}
