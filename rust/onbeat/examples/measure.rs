//! Prints the figures the issue asks for, measured in-process on the real CMU clips:
//! transfer wall time 60_10 -> 02_01 (median of runs), parse throughput on the largest
//! clip, end-to-end beat-hit offsets, and the AFPR of every dance clip.
//!
//! `cargo run --release -p onbeat --example measure`

use std::path::PathBuf;
use std::time::Instant;

use onbeat::{
    analyse_rhythm, analysis_positions, beat_hits, load, save_bvh, transfer_motions, LoadOptions,
    TransferOptions,
};

/// A CMU clip of the development data ($ONBEAT_DATA or ../shared/data).
fn cmu(name: &str) -> PathBuf {
    onbeat_testdata::cmu::path(name)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), onbeat::Error> {
    let options = TransferOptions::builder().check()?;
    let at_60 = LoadOptions {
        input_fps: Some(60.0),
        ..LoadOptions::default()
    };
    let out = std::env::temp_dir().join("onbeat-measure.bvh");
    let (source, target) = (cmu("60_10_scaled.bvh"), cmu("02_01.amc"));
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..20 {
        let start = Instant::now();
        let t = transfer_motions(
            &load(&source, &at_60)?,
            &load(&target, &LoadOptions::default())?,
            &options,
        )?;
        save_bvh(&t.motion, &out)?;
        times.push(start.elapsed().as_secs_f64());
        last = Some(t);
    }
    let t = last.expect("ran at least once");
    println!(
        "transfer 60_10 -> 02_01 (load, analyse, warp, write): median {:.1} ms over 20 runs",
        1e3 * median(times)
    );
    for (stage, s) in &t.timings.0 {
        println!("  {stage:12} {:.2} ms", 1e3 * s);
    }
    let written = load(&out, &LoadOptions::default())?;
    let hits = beat_hits(&analysis_positions(&written, 30.0)?, &t.matches, &options)?;
    println!(
        "beat hits: {} matches, offsets {:?}, mean |offset| {:.2}, max {} frames",
        t.matches.len(),
        hits.offsets,
        hits.mean,
        hits.max
    );

    // Parse throughput on the largest clip.
    let cmu_dir = onbeat_testdata::cmu::dir();
    let largest = std::fs::read_dir(&cmu_dir)
        .map_err(|e| onbeat::Error::Output {
            path: cmu_dir.display().to_string(),
            reason: e.to_string(),
        })?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("bvh" | "amc")))
        .max_by_key(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0))
        .expect("clips present");
    let bytes = std::fs::metadata(&largest).map(|m| m.len()).unwrap_or(0) as f64;
    let mut parse = Vec::new();
    for _ in 0..10 {
        let start = Instant::now();
        load(&largest, &LoadOptions::default())?;
        parse.push(start.elapsed().as_secs_f64());
    }
    let p = median(parse);
    println!(
        "parse {}: {:.2} MB in {:.1} ms = {:.0} MB/s",
        largest.display(),
        bytes / 1e6,
        1e3 * p,
        bytes / 1e6 / p
    );

    // AFPR of every dance clip.
    let dances: [(&str, Option<f64>); 11] = [
        ("60_10_scaled.bvh", Some(60.0)),
        ("61_10_scaled.bvh", Some(60.0)),
        ("05_02.amc", None),
        ("05_03.amc", None),
        ("05_04.amc", None),
        ("05_05.amc", None),
        ("05_11.amc", None),
        ("05_16.amc", None),
        ("lambada.amc", None),
        ("charleston1.amc", None),
        ("charleston2.amc", None),
    ];
    println!("dance clips (analysis at 30 fps):");
    for (name, fps) in dances {
        let loading = LoadOptions {
            input_fps: fps,
            ..LoadOptions::default()
        };
        let rhythm = load(&cmu(name), &loading)
            .map_err(onbeat::Error::from)
            .and_then(|m| analysis_positions(&m, options.fps()))
            .and_then(|p| analyse_rhythm(&p, &options, name));
        match rhythm {
            Ok(r) => println!(
                "  {name:18} {:4} frames  {:3} beats  period {:6.2}  AFPR {:6.2} frames  {:6.1} BPM",
                r.frames,
                r.beats.len(),
                r.period,
                r.afpr,
                r.tempo_bpm
            ),
            Err(e) => println!("  {name:18} error: {e}"),
        }
    }
    Ok(())
}
