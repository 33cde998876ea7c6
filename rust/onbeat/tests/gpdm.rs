//! End to end with `--method gpdm`: salsa 60_10 -> walk 02_01 re-timed in the latent
//! space of a GPDM of the walk. The feature points found again on the output land within
//! one frame of their beats, the segments join without an acceleration spike, and the
//! same seed gives the same output.
//!
//! "No spike" is measured against the target's own largest acceleration *at the playback
//! speed of the segments meeting at the join*: re-timing a segment s times faster scales
//! every acceleration in it by s^2 (the warp does exactly that), so only an excess over
//! `own_max * s^2` is a jump.

use std::path::PathBuf;

use onbeat::gpdm::{retime_gpdm, GpdmRetimeParams};
use onbeat::{analyse_features, analyse_rhythm, analysis_positions, beat_hits, match_to_beats};
use onbeat::{load, JointPositions, LoadOptions, ValidMotion};
use onbeat::{transfer_motions, Method, Preset, TransferOptions};
use onbeat_testdata::{acceleration, segment_speed};

/// A CMU clip of the development data ($ONBEAT_DATA or ../shared/data).
fn cmu(name: &str) -> PathBuf {
    onbeat_testdata::cmu::path(name)
}

/// Mean over frames of `p` of the RMS joint distance (root-relative) to the nearest frame
/// of `reference`: are the output poses poses of the target?
fn nearest_pose_error(p: &JointPositions, reference: &JointPositions) -> f64 {
    let (a, b) = (p.relative_to_root(), reference.relative_to_root());
    let mut total = 0.0;
    for i in 0..a.frames() {
        let f = a.frame(i);
        total += (0..b.frames())
            .map(|j| {
                let g = b.frame(j);
                let s: f64 = f.iter().zip(g).map(|(x, y)| (x - y).norm_squared()).sum();
                (s / f.len() as f64).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
    }
    total / a.frames() as f64
}

/// Horizontal path length of the root over frames `from..=to`.
fn root_travel(p: &JointPositions, from: usize, to: usize) -> f64 {
    let up = p.up.unit();
    let h = |i: usize| {
        let r = p.frame(i)[p.root];
        r - up * up.dot(&r)
    };
    (from..to).map(|i| (h(i + 1) - h(i)).norm()).sum()
}

#[test]
fn gpdm_transfer_hits_the_beats_without_jumps_at_joins() {
    // The salsa's beats at salsa's tempo, as this test was measured with (160-220 BPM,
    // the user's override): the default level of the rhythm extractor put 60_10 at 92
    // BPM after issue 11, and re-timing the walk onto beats twice as far apart is a
    // different test (its GPDM output then strays 7x as far from the walk's poses as the
    // warp's, 0.69 vs 0.097: a shortfall of the GPDM re-timing on slow beats, left open).
    let options = TransferOptions::builder()
        .tempo_range(160.0, 220.0)
        .preset(Preset::Walk)
        .seed(3)
        .check()
        .unwrap();
    let fps = options.fps();
    let at_60 = LoadOptions {
        input_fps: Some(60.0),
        ..LoadOptions::default()
    };
    let source = load(&cmu("60_10_scaled.bvh"), &at_60).unwrap();
    let target = load(&cmu("02_01.amc"), &LoadOptions::default()).unwrap();
    let params = GpdmRetimeParams::new(
        fps,
        options.output_fps(),
        options.interpolation(),
        options.seed(),
    )
    .check()
    .unwrap();
    let sp = analysis_positions(&source, fps).unwrap();
    let tp = analysis_positions(&target, fps).unwrap();
    let rhythm = analyse_rhythm(&sp, &options, "60_10").unwrap();
    let features = analyse_features(&tp, &options, "02_01").unwrap();
    let matched = match_to_beats(&rhythm, &features, &options, "60_10", "02_01").unwrap();
    assert!(matched.matches.len() >= 3, "{:?}", matched.matches);

    let out = retime_gpdm(
        ValidMotion::check(&target).unwrap(),
        &matched.matches,
        &params,
    )
    .unwrap();
    let motion = &out.motion;
    let variance = &out.variance;
    assert_eq!(variance.len(), motion.frames());
    assert!(variance.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(out.objective() < out.gpdm.model().objective_initial);

    let op = analysis_positions(motion, fps).unwrap();
    let hits = beat_hits(&op, &matched.matches, &options).unwrap();
    let (trel, orel) = (tp.relative_to_root(), op.relative_to_root());
    let own_max = (1..trel.frames() - 1)
        .map(|i| acceleration(&trel, i))
        .fold(0.0, f64::max);
    // Playback speed (target frames per output frame) of each segment; slope 1 outside.
    let m = &matched.matches;
    let speed = |k: usize| segment_speed(m, k);
    let mut join_max: f64 = 0.0;
    let mut worst_ratio: f64 = 0.0;
    for (k, &(_, u)) in m.iter().enumerate() {
        if u >= 1 && u + 1 < op.frames() {
            let a = acceleration(&orel, u);
            let s = speed(k).max(speed(k + 1));
            join_max = join_max.max(a);
            worst_ratio = worst_ratio.max(a / (own_max * s * s));
        }
    }
    eprintln!(
        "gpdm 60_10 -> 02_01: {} matches, offsets {:?}, objective {:.1} in {:.3} s ({} iterations), \
         join acceleration max {join_max:.3} (target's own max {own_max:.3}, worst join / \
         (own max * speed^2) {worst_ratio:.3}), variance max {:.2e}",
        matched.matches.len(),
        hits.offsets,
        out.objective(),
        out.training_seconds(),
        out.gpdm.model().iterations,
        variance.iter().cloned().fold(0.0, f64::max)
    );
    assert!(hits.max <= 1, "offsets {:?}", hits.offsets);

    // Content kept: output poses are as close to the walk's poses as the warp's (within
    // a factor 2; measured 0.087 vs 0.067), and the root covers the ground the walk
    // covers over the same target span (no sliding from re-timed velocities).
    let warp = onbeat::retime(&target, &matched.matches, &options, "02_01").unwrap();
    let wp = analysis_positions(&warp.motion, fps).unwrap();
    let (gpdm_err, warp_err) = (nearest_pose_error(&op, &tp), nearest_pose_error(&wp, &tp));
    let times = &out.target_times;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let target_travel = root_travel(
        &tp,
        (t0 * fps).round() as usize,
        (t1 * fps).round() as usize,
    );
    let output_travel = root_travel(&op, 0, op.frames() - 1);
    eprintln!(
        "nearest-pose error gpdm {gpdm_err:.4} warp {warp_err:.4}; root travel output {output_travel:.3} \
         target {target_travel:.3}"
    );
    assert!(gpdm_err <= 2.0 * warp_err, "{gpdm_err} vs warp {warp_err}");
    assert!(
        (output_travel - target_travel).abs() <= 0.1 * target_travel,
        "output travels {output_travel}, the target {target_travel}"
    );
    assert!(
        worst_ratio <= 1.0,
        "join acceleration {worst_ratio} x the speed-scaled own max"
    );

    // Same seed, same synthesis.
    let again = retime_gpdm(
        ValidMotion::check(&target).unwrap(),
        &matched.matches,
        &params,
    )
    .unwrap();
    assert_eq!(again.motion, *motion);
}

/// Matched points found again on `t`'s output within 1 analysis frame of their beats.
fn within_one(t: &onbeat::Transfer, options: &TransferOptions) -> (usize, Vec<i64>) {
    let out = analysis_positions(&t.motion, options.fps()).unwrap();
    let hits = beat_hits(&out, &t.matches, options).unwrap();
    let within = hits.offsets.iter().filter(|d| d.abs() <= 1).count();
    (within, hits.offsets)
}

#[test]
fn a_paced_gpdm_transfer_hits_every_beat_the_warp_hits() {
    // The salsa onto the walk looped to the salsa's length (the paced matching, the
    // default): the warp's pairs are refined on its output; before the GPDM had them too
    // (and kept the warp's segments where its change moved a point), three points next to
    // a loop join showed 3 frames early.
    let source = onbeat_testdata::cmu::motion("60_10_scaled.bvh").unwrap();
    let target = onbeat_testdata::cmu::motion("02_01.amc").unwrap();
    let options = |method| {
        TransferOptions::builder()
            .method(method)
            .seed(1)
            .check()
            .unwrap()
    };
    let (warp_options, gpdm_options) = (options(Method::Warp), options(Method::Gpdm));
    let warp = transfer_motions(&source, &target, &warp_options).unwrap();
    let gpdm = transfer_motions(&source, &target, &gpdm_options).unwrap();
    assert_eq!(gpdm.continuation.kind, "loop");
    let (w, w_offsets) = within_one(&warp, &warp_options);
    let (g, g_offsets) = within_one(&gpdm, &gpdm_options);
    eprintln!("warp {w}: {w_offsets:?}\ngpdm {g}: {g_offsets:?}");
    assert!(g >= w, "gpdm {g} vs warp {w} within 1 frame");
    assert!(10 * g >= 9 * g_offsets.len(), "{g_offsets:?}");
}
