//! Warp against GPDM re-timing (issue 12) on the development pairs: the salsas 60_10 and
//! 61_10 onto the CMU walks/runs 02_01, 131_01, 35_18, and the procedural dancer onto the
//! procedural walker; then a long target (a 40 s procedural walk onto a 40 s dance) for
//! the time a continued target costs.
//!
//! Per pair and method: matched feature points found again on the output within 1 frame
//! of their beats, nearest-pose error p50/p95 (RMS joint distance, root-relative, to the
//! nearest target frame, in % of the target's body height), the largest acceleration at
//! a join over the target's largest acceleration times the local playback speed squared
//! (> 1 is a jump), the largest velocity jump at a join against the target's largest
//! frame-to-frame velocity change, and wall-clock seconds of the re-timing.
//!
//! `cargo run --release -p onbeat --example gpdm_quality [-- SEED]`

use std::time::Instant;

use onbeat::gpdm::{retime_gpdm, GpdmPoses, GpdmRetimeParams};
use onbeat::sample::{make_sample, Sample};
use onbeat::{analyse_features, analyse_rhythm, analysis_positions, beat_hits, match_to_beats};
use onbeat::{JointPositions, Motion, TimeMap, TransferOptions, ValidMotion};
use onbeat_retime::{warp_motion, WarpParams};
use onbeat_testdata::{acceleration, segment_speed};

/// Median over frames of the joints' extent along up.
fn body_height(p: &JointPositions) -> f64 {
    let up = p.up.unit();
    let mut h: Vec<f64> = (0..p.frames())
        .map(|i| {
            let (lo, hi) = p.frame(i).iter().fold((f64::MAX, f64::MIN), |(lo, hi), x| {
                (lo.min(x.dot(&up)), hi.max(x.dot(&up)))
            });
            hi - lo
        })
        .collect();
    h.sort_by(f64::total_cmp);
    h[h.len() / 2]
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// Per output frame: RMS joint distance (root-relative) to the nearest target frame.
fn nearest_errors(out: &JointPositions, target: &JointPositions) -> Vec<f64> {
    let (a, b) = (out.relative_to_root(), target.relative_to_root());
    (0..a.frames())
        .map(|i| {
            let f = a.frame(i);
            (0..b.frames())
                .map(|j| {
                    let s: f64 = f
                        .iter()
                        .zip(b.frame(j))
                        .map(|(x, y)| (x - y).norm_squared())
                        .sum();
                    (s / f.len() as f64).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

struct Row {
    hits: usize,
    points: usize,
    p50: f64,
    p95: f64,
    join_acc: f64,
    join_vel: f64,
    seconds: f64,
}

struct Pair {
    name: String,
    source: Motion,
    target: Motion,
}

fn measure(
    out: &Motion,
    target: &Motion,
    tp: &JointPositions,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    seconds: f64,
) -> Row {
    let fps = options.fps();
    let op = analysis_positions(out, fps).expect("output positions");
    let hits = beat_hits(&op, matches, options).expect("hits");
    let height = body_height(tp);
    // Against the target at its own rate (at least the analysis rate): at 30 fps a fast
    // step moves far between two frames, and a pose between them would count as an error.
    let fine = analysis_positions(target, target.fps.max(fps)).expect("target positions");
    let mut err = nearest_errors(&op, &fine);
    let (p50, p95) = (
        100.0 * percentile(&mut err, 0.5) / height,
        100.0 * percentile(&mut err, 0.95) / height,
    );
    let (rel, trel) = (op.relative_to_root(), tp.relative_to_root());
    let own_acc = (1..trel.frames() - 1)
        .map(|i| acceleration(&trel, i))
        .fold(0.0, f64::max);
    // Playback speed (target frames per output frame) of the segments around pair k.
    let speed = |k: usize| segment_speed(matches, k);
    let (mut join_acc, mut join_vel): (f64, f64) = (0.0, 0.0);
    for (k, &(_, u)) in matches.iter().enumerate() {
        if u >= 1 && u + 1 < rel.frames() {
            let s = speed(k).max(speed(k + 1));
            join_acc = join_acc.max(acceleration(&rel, u) / (own_acc * s * s));
            // The velocity jump at a join is the second difference there; against the
            // target's own largest, at the local speed (first order in it).
            join_vel = join_vel.max(acceleration(&rel, u) / (own_acc * s));
        }
    }
    Row {
        hits: hits.offsets.iter().filter(|d| d.abs() <= 1).count(),
        points: hits.offsets.len(),
        p50,
        p95,
        join_acc,
        join_vel,
        seconds,
    }
}

fn print(name: &str, method: &str, r: &Row) {
    println!(
        "{name:<26} {method:<13} hits {:>3}/{:<3} ({:>5.1} %)  pose err p50 {:.3} % p95 {:.3} %  \
         join acc/own {:.2}  join vel/own {:.2}  {:.2} s",
        r.hits,
        r.points,
        100.0 * r.hits as f64 / r.points.max(1) as f64,
        r.p50,
        r.p95,
        r.join_acc,
        r.join_vel,
        r.seconds
    );
}

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("a seed"))
        .unwrap_or(1);
    let mut pairs = Vec::new();
    for source in ["60_10_scaled.bvh", "61_10_scaled.bvh"] {
        for target in ["02_01.amc", "131_01.bvh", "35_18.amc"] {
            pairs.push(Pair {
                name: format!("{} -> {}", &source[..5], target),
                source: onbeat_testdata::cmu::motion(source).expect("source"),
                target: onbeat_testdata::cmu::motion(target).expect("target"),
            });
        }
    }
    pairs.push(Pair {
        name: "dancer -> walker".into(),
        source: make_sample(Sample::Dancer { bpm: 110.0 }, Some(16.0), None, 3).expect("dancer"),
        target: make_sample(Sample::Walker, Some(6.0), Some(60.0), 3).expect("walker"),
    });
    pairs.push(Pair {
        name: "long: dancer -> walker 40s".into(),
        source: make_sample(Sample::Dancer { bpm: 110.0 }, Some(50.0), None, 5).expect("dancer"),
        target: make_sample(Sample::Walker, Some(40.0), None, 5).expect("walker"),
    });
    let options = TransferOptions::builder()
        .seed(seed)
        .check()
        .expect("options");
    let fps = options.fps();
    let mut totals = [(0usize, 0usize, 0.0f64, 0.0f64); 3];
    for pair in &pairs {
        let sp = analysis_positions(&pair.source, fps).expect("source positions");
        let tp = analysis_positions(&pair.target, fps).expect("target positions");
        let rhythm = analyse_rhythm(&sp, &options, "source").expect("rhythm");
        let features = analyse_features(&tp, &options, "target").expect("features");
        let matched =
            match_to_beats(&rhythm, &features, &options, "source", "target").expect("match");
        let m = &matched.matches;
        let clock = Instant::now();
        let pairs_s: Vec<(f64, f64)> = m
            .iter()
            .map(|&(v, u)| (v as f64 / fps, u as f64 / fps))
            .collect();
        let map =
            TimeMap::new(&pairs_s, options.interpolation(), pair.target.duration()).expect("map");
        let warp = warp_motion(
            ValidMotion::check(&pair.target).expect("target"),
            &map,
            &WarpParams::new(options.output_fps(), pair.target.up.unit())
                .check()
                .expect("warp parameters"),
        )
        .expect("warp");
        let rows = [
            ("warp", warp, clock.elapsed().as_secs_f64()),
            run(pair, m, &options, GpdmPoses::Mean),
            run(pair, m, &options, GpdmPoses::Residual),
        ];
        for (k, (method, motion, seconds)) in rows.iter().enumerate() {
            let row = measure(motion, &pair.target, &tp, m, &options, *seconds);
            print(&pair.name, method, &row);
            let t = &mut totals[k];
            t.0 += row.hits;
            t.1 += row.points;
            t.2 = t.2.max(row.p95);
            t.3 = t.3.max(row.join_acc);
        }
    }
    for (k, method) in ["warp", "gpdm mean", "gpdm residual"].iter().enumerate() {
        let t = totals[k];
        println!(
            "all pairs {method:<13}: hits {}/{} ({:.1} %), worst pose err p95 {:.3} %, worst join acc/own {:.2}",
            t.0,
            t.1,
            100.0 * t.0 as f64 / t.1.max(1) as f64,
            t.2,
            t.3
        );
    }
}

fn run(
    pair: &Pair,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    poses: GpdmPoses,
) -> (&'static str, Motion, f64) {
    let params = GpdmRetimeParams::new(
        options.fps(),
        options.output_fps(),
        options.interpolation(),
        options.seed(),
    )
    .poses(poses)
    .check()
    .expect("GPDM parameters");
    let clock = Instant::now();
    let out = retime_gpdm(
        ValidMotion::check(&pair.target).expect("target"),
        matches,
        &params,
    )
    .expect("gpdm");
    println!(
        "  ({poses:?}: {} training frames (stride {}), trained in {:.2} s, {} iterations)",
        out.gpdm.latent().nrows(),
        out.gpdm.frame_stride(),
        out.gpdm.model().seconds,
        out.gpdm.model().iterations
    );
    let name = match poses {
        GpdmPoses::Mean => "gpdm mean",
        GpdmPoses::Residual => "gpdm residual",
    };
    (name, out.motion, clock.elapsed().as_secs_f64())
}
