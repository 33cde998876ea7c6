//! Measures how well the feature points of real walks and jogs match their steps, for
//! several key-moment filters. The reference steps are the maxima of the horizontal
//! distance between the two feet (the double-support moments, legs widest apart), found
//! by `tests/common/steps.rs`. Each variant runs with the clip's preset weights.
//!
//! Run: `cargo run --release -p onbeat-features --example measure_real`

use onbeat_features::{FeatureParams, Preset};
use onbeat_testdata::{cmu, ANALYSIS_FPS};

#[path = "../tests/common/steps.rs"]
mod reference;
use reference::reference_steps as steps;

fn main() {
    let clips = [
        ("02_01.amc", Preset::Walk),
        ("35_18.amc", Preset::Run),
        ("131_01.bvh", Preset::Walk),
        ("02_03.amc", Preset::Run),
        ("02_02.amc", Preset::Walk),
        ("35_01.amc", Preset::Walk),
        ("35_17.amc", Preset::Run),
        ("35_02.amc", Preset::Walk),
        ("35_03.amc", Preset::Walk),
        ("35_04.amc", Preset::Walk),
        ("35_05.amc", Preset::Walk),
        ("35_20.amc", Preset::Run),
        ("35_21.amc", Preset::Run),
        ("35_22.amc", Preset::Run),
        ("35_23.amc", Preset::Run),
        ("03_01.amc", Preset::Walk),
        ("05_01.amc", Preset::Walk),
        ("131_02.bvh", Preset::Walk),
    ];
    // (name, smoothing in frames at 30 fps, min prominence, min separation in s)
    let variants: [(&str, f64, f64, f64); 12] = [
        ("raw", 0.0, 0.0, 0.0),
        ("prom 0.05", 0.0, 0.05, 0.0),
        ("prom 0.10", 0.0, 0.10, 0.0),
        ("prom 0.20", 0.0, 0.20, 0.0),
        ("sep 0.20s", 0.0, 0.0, 0.2),
        ("smooth 1f", 1.0, 0.0, 0.0),
        ("smooth 2f", 2.0, 0.0, 0.0),
        ("sm2f+prom.1", 2.0, 0.1, 0.0),
        ("sm1.5f+prom.1", 1.5, 0.1, 0.0),
        ("sm3f+prom.1", 3.0, 0.1, 0.0),
        ("prom.1+sep.2", 0.0, 0.1, 0.2),
        ("prom.2+sep.2", 0.0, 0.2, 0.2),
    ];
    for (file, preset) in clips {
        let pos = match cmu::positions(file, ANALYSIS_FPS) {
            Ok(p) => p.check().expect("FK positions are valid"),
            Err(e) => {
                println!("{e}");
                continue;
            }
        };
        let st = steps(&pos);
        println!(
            "\n{file} ({preset}): {} frames at 30 fps, {} reference steps (ends extended) {:?}",
            pos.frames(),
            st.len(),
            st
        );
        for &(name, smoothing, prominence, separation) in &variants {
            let params = FeatureParams::preset(preset)
                .with_smoothing(smoothing / 30.0)
                .with_min_prominence(prominence)
                .with_min_separation(separation)
                .check()
                .expect("valid filter settings");
            match params.extract(&pos) {
                Ok(feat) => {
                    // Distance from each point to the nearest step, and steps hit.
                    let dist: Vec<usize> = feat
                        .points
                        .iter()
                        .map(|&v| st.iter().map(|&s| s.abs_diff(v)).min().unwrap_or(99))
                        .collect();
                    let mean = dist.iter().sum::<usize>() as f64 / dist.len() as f64;
                    let extra = dist.iter().filter(|&&d| d > 3).count();
                    let hit = st
                        .iter()
                        .filter(|&&s| feat.points.iter().any(|&v| v.abs_diff(s) <= 3))
                        .count();
                    println!(
                        "  {name:>13}: {:2} points ({extra} > 3 f from a step), mean |point - step| {mean:4.1} f, steps hit (<= 3 f): {hit}/{}  {:?}",
                        feat.points.len(),
                        st.len(),
                        feat.points
                    );
                }
                Err(e) => println!("  {name:>13}: {e}"),
            }
        }
    }

    // The presets' weights, with the default filters, on every clip.
    println!("\nPresets with the default filters: points, mean |point - step|, steps hit (<= 3 f)");
    for (file, _) in clips {
        let Ok(pos) = cmu::positions(file, ANALYSIS_FPS) else {
            continue;
        };
        let pos = pos.check().expect("FK positions are valid");
        let st = steps(&pos);
        let mut line = format!("  {file:>11} ({} steps):", st.len());
        for preset in Preset::ALL {
            match FeatureParams::preset(preset).extract(&pos) {
                Ok(f) => {
                    let dist: Vec<usize> = f
                        .points
                        .iter()
                        .map(|&v| st.iter().map(|&s| s.abs_diff(v)).min().unwrap_or(99))
                        .collect();
                    let mean = dist.iter().sum::<usize>() as f64 / dist.len() as f64;
                    let hit = st
                        .iter()
                        .filter(|&&s| f.points.iter().any(|&v| v.abs_diff(s) <= 3))
                        .count();
                    line += &format!(
                        "  {preset}: {:2} pts {mean:4.1} f {hit}/{}",
                        f.points.len(),
                        st.len()
                    );
                }
                Err(e) => line += &format!("  {preset}: {e}"),
            }
        }
        println!("{line}");
    }
}
