//! Prints parse throughput (MB/s) of the largest BVH and AMC clips of the shared CMU data
//! and FK time per frame. Run with
//! `cargo run --release -p onbeat-motion --example throughput [DATA_DIR]` (default: the
//! `cmu` directory of $ONBEAT_DATA or ../shared/data).

use std::path::PathBuf;
use std::time::Instant;

use onbeat_motion::{parse_amc, parse_asf, parse_bvh, LoadOptions, Motion};

fn largest(dir: &PathBuf, ext: &str) -> Option<PathBuf> {
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)))
        .max_by_key(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0))
}

/// Runs `f` repeatedly for about half a second; returns the best time per run in seconds.
fn best_time(mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    let start = Instant::now();
    let mut runs = 0;
    while runs < 3 || start.elapsed().as_secs_f64() < 0.5 {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
        runs += 1;
    }
    best
}

fn report_fk(m: &Motion) {
    let t = best_time(|| {
        std::hint::black_box(m.positions());
    });
    println!(
        "  FK: {} frames x {} joints in {:.2} ms = {:.2} us/frame",
        m.frames(),
        m.skeleton.len(),
        t * 1e3,
        t * 1e6 / m.frames() as f64
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(onbeat_testdata::cmu::dir, PathBuf::from);
    let opts = LoadOptions::default();
    if let Some(path) = largest(&dir, "bvh") {
        let data = std::fs::read(&path)?;
        let name = file_name(&path);
        let mut motion = None;
        let t = best_time(|| motion = Some(parse_bvh(&data, &name, &opts)));
        let m = motion.ok_or("no run")??;
        println!(
            "BVH {name}: {:.2} MB in {:.2} ms = {:.0} MB/s (up {:?}, {} fps)",
            data.len() as f64 / 1e6,
            t * 1e3,
            data.len() as f64 / 1e6 / t,
            m.up,
            m.fps
        );
        report_fk(&m);
    }
    if let Some(path) = largest(&dir, "amc") {
        let data = std::fs::read(&path)?;
        let asf_path = onbeat_motion::find_asf(&path, None)?;
        let asf = parse_asf(&std::fs::read(&asf_path)?, "asf")?;
        let name = file_name(&path);
        let mut motion = None;
        let t = best_time(|| motion = Some(parse_amc(&data, &name, &asf, &opts)));
        let m = motion.ok_or("no run")??;
        println!(
            "AMC {name}: {:.2} MB in {:.2} ms = {:.0} MB/s",
            data.len() as f64 / 1e6,
            t * 1e3,
            data.len() as f64 / 1e6 / t
        );
        report_fk(&m);
    }
    Ok(())
}

/// The file name of `path`, for the printed lines.
fn file_name(path: &std::path::Path) -> String {
    path.file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned()
}
