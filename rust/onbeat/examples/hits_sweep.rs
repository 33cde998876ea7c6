//! Beat hits over many source/target pairs of CMU clips: every dance onto every walk and
//! run, the feature points found again on the written output against their matched beats.
//! Prints one line per pair and the totals (pairs with a miss of more than one analysis
//! frame, matched points off by more than one frame).
//!
//! `cargo run --release -p onbeat --example hits_sweep [-- steady|linear|cubic|quintic]`

use std::path::PathBuf;

use onbeat::{
    analysis_positions, beat_hits, load, save_bvh, transfer_motions, Interpolation, LoadOptions,
    TransferOptions,
};

/// Dances (with the rate their files should be read at, where the header is wrong).
const SOURCES: [(&str, Option<f64>); 4] = [
    ("60_10_scaled.bvh", Some(60.0)),
    ("61_10_scaled.bvh", Some(60.0)),
    ("lambada.amc", None),
    ("charleston1.amc", None),
];

/// Walks and runs.
const TARGETS: [&str; 8] = [
    "02_01.amc",
    "02_02.amc",
    "02_03.amc",
    "35_01.amc",
    "35_18.amc",
    "131_01.bvh",
    "131_02.bvh",
    "002_01.bvh",
];

fn main() -> Result<(), onbeat::Error> {
    let interpolation = match std::env::args().nth(1).as_deref() {
        Some("cubic") => Interpolation::MonotoneCubic,
        Some("quintic") => Interpolation::MonotoneQuintic,
        Some("steady") => Interpolation::Steady,
        Some("linear") => Interpolation::Linear,
        _ => Interpolation::default(),
    };
    // The CMU clips of $ONBEAT_DATA or ../shared/data.
    let data = onbeat_testdata::cmu::dir();
    let out = std::env::temp_dir().join("onbeat-hits-sweep.bvh");
    let (mut pairs, mut missed_pairs, mut points, mut missed_points) = (0, 0, 0, 0);
    let mut sum_abs = 0i64;
    let mut peaks = Vec::new();
    for (source, fps) in SOURCES {
        for target in TARGETS {
            let options = TransferOptions::builder()
                .interpolation(interpolation)
                .check()?;
            let (s, t): (PathBuf, PathBuf) = (data.join(source), data.join(target));
            let source_loading = LoadOptions {
                input_fps: fps,
                ..LoadOptions::default()
            };
            let run = || -> Result<_, onbeat::Error> {
                let (s, t) = (
                    load(&s, &source_loading)?,
                    load(&t, &LoadOptions::default())?,
                );
                let transfer = transfer_motions(&s, &t, &options)?;
                save_bvh(&transfer.motion, &out)?;
                Ok(transfer)
            };
            let transfer = match run() {
                Ok(transfer) => transfer,
                Err(e) => {
                    println!("{source:>18} -> {target:<11} failed: {e}");
                    continue;
                }
            };
            let written = load(&out, &LoadOptions::default())?;
            let hits = beat_hits(
                &analysis_positions(&written, options.fps())?,
                &transfer.matches,
                &options,
            )?;
            let missed = hits.offsets.iter().filter(|d| d.abs() > 1).count();
            // Peak playback speed (target seconds per output second) over output frames.
            let peak = transfer
                .target_times
                .windows(2)
                .map(|w| (w[1] - w[0]) * transfer.fps)
                .fold(0.0, f64::max);
            peaks.push(peak);
            pairs += 1;
            points += hits.offsets.len();
            missed_points += missed;
            sum_abs += hits.offsets.iter().map(|d| d.abs().min(10)).sum::<i64>();
            if missed > 0 {
                missed_pairs += 1;
            }
            println!(
                "{source:>18} -> {target:<11} {:>2} matches, {missed} off by >1, max {:>2}, \
                 peak speed {peak:.2}: {:?}",
                hits.offsets.len(),
                hits.max,
                hits.offsets
            );
        }
    }
    peaks.sort_by(f64::total_cmp);
    println!(
        "peak playback speed per pair: median {:.2}, max {:.2}",
        peaks.get(peaks.len() / 2).copied().unwrap_or(0.0),
        peaks.last().copied().unwrap_or(0.0)
    );
    println!(
        "{interpolation:?}: {missed_pairs} of {pairs} pairs miss by more than 1 frame; \
         {missed_points} of {points} matched points; mean |offset| (capped at 10) {:.3}",
        sum_abs as f64 / points.max(1) as f64
    );
    Ok(())
}
