//! Prints, per frame at 30 fps, the feet's horizontal separation, both feet's heights and
//! speeds, and the walk-preset feature curve of one clip, to inspect by eye.
//!
//! Run: `cargo run --release -p onbeat-features --example dump_clip -- 131_01.bvh`

use onbeat_features::{FeatureParams, Preset};
use onbeat_testdata::{cmu, ANALYSIS_FPS};

fn main() {
    let file = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "131_01.bvh".to_string());
    // At the clip's true rate and with its skeleton (onbeat-testdata's table).
    let pos = match cmu::positions(&file, ANALYSIS_FPS) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let find = |names: &[&str]| {
        names
            .iter()
            .find_map(|n| pos.names.iter().position(|m| m == n))
    };
    let (Some(l), Some(r)) = (
        find(&["lfoot", "LeftAnkle", "LeftFoot"]),
        find(&["rfoot", "RightAnkle", "RightFoot"]),
    ) else {
        eprintln!("{file}: no feet found in {:?}", pos.names);
        std::process::exit(1);
    };
    let up = pos.up.index();
    let feat = match FeatureParams::preset(Preset::Walk).extract(&pos) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{file}: {e}");
            std::process::exit(1);
        }
    };
    println!("frame  sep  hL  hR  vL  vR  effort span density curve point");
    for i in 0..pos.frames() {
        let (a, b) = (pos.frame(i)[l], pos.frame(i)[r]);
        let mut d = a - b;
        d[up] = 0.0;
        let speed = |j: usize| {
            if i + 1 < pos.frames() {
                (pos.frame(i + 1)[j] - pos.frame(i)[j]).norm() * pos.fps
            } else {
                0.0
            }
        };
        println!(
            "{i:4} {:6.2} {:6.2} {:6.2} {:6.2} {:6.2} {:5.2} {:5.2} {:5.2} {:5.2} {}",
            d.norm(),
            a[up],
            b[up],
            speed(l),
            speed(r),
            feat.effort[i],
            feat.span[i],
            feat.density[i],
            feat.curve[i],
            if feat.points.contains(&i) { "*" } else { "" }
        );
    }
}
