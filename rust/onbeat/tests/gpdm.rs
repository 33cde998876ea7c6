//! End to end with `--method gpdm`: salsa 60_10 -> walk 02_01 re-timed in the latent
//! space of a GPDM of the walk. The feature points found again on the output land within
//! one frame of their beats, the segments join without an acceleration spike, and the
//! same seed gives the same output.
//!
//! "No spike" is measured against the target's own largest acceleration *at the playback
//! speed of the segments meeting at the join*: re-timing a segment s times faster scales
//! every acceleration in it by s^2 (the warp does exactly that), so only an excess over
//! `own_max * s^2` is a jump.

use std::path::{Path, PathBuf};

use onbeat::files::{analysis_positions, load_motion};
use onbeat::gpdm_method::retime_gpdm;
use onbeat::{analyse_features, analyse_rhythm, beat_hits, match_to_beats, JointPositions};
use onbeat::{Preset, TransferOptions};
use onbeat_gpdm::GpdmParams;

const CMU: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cmu");

fn cmu(name: &str) -> PathBuf {
    Path::new(CMU).join(name)
}

/// Sum over joints of |second difference| of root-relative positions at frame i.
fn acceleration(p: &JointPositions, i: usize) -> f64 {
    let rel = p.relative_to_root();
    let (a, b, c) = (rel.frame(i - 1), rel.frame(i), rel.frame(i + 1));
    a.iter()
        .zip(b)
        .zip(c)
        .map(|((x, y), z)| (x - 2.0 * y + z).norm())
        .sum()
}

#[test]
fn gpdm_transfer_hits_the_beats_without_jumps_at_joins() {
    let options = TransferOptions::builder()
        .source_fps(60.0)
        .preset(Preset::Walk)
        .seed(3)
        .build()
        .unwrap();
    let fps = options.fps();
    let source = load_motion(&cmu("60_10_scaled.bvh"), options.source_fps(), None, None).unwrap();
    let target = load_motion(&cmu("02_01.amc"), None, None, None).unwrap();
    let sp = analysis_positions(&source, fps).unwrap();
    let tp = analysis_positions(&target, fps).unwrap();
    let rhythm = analyse_rhythm(&sp, &options, "60_10").unwrap();
    let features = analyse_features(&tp, &options, "02_01").unwrap();
    let matched = match_to_beats(&rhythm, &features, &options, "60_10", "02_01").unwrap();
    assert!(matched.matches.len() >= 3, "{:?}", matched.matches);

    let out = retime_gpdm(
        &target,
        &matched.matches,
        &options,
        &GpdmParams::new(),
        "02_01",
    )
    .unwrap();
    let motion = &out.retimed.motion;
    let variance = out.retimed.variance.as_ref().unwrap();
    assert_eq!(variance.len(), motion.frames());
    assert!(variance.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(out.objective() < out.gpdm.model().objective_initial);

    let op = analysis_positions(motion, fps).unwrap();
    let hits = beat_hits(&op, &matched.matches, &options).unwrap();
    let own_max = (1..tp.frames() - 1)
        .map(|i| acceleration(&tp, i))
        .fold(0.0, f64::max);
    // Playback speed (target frames per output frame) of each segment; slope 1 outside.
    let m = &matched.matches;
    let speed = |k: usize| -> f64 {
        if k == 0 || k >= m.len() {
            1.0
        } else {
            (m[k].0 - m[k - 1].0) as f64 / (m[k].1 - m[k - 1].1) as f64
        }
    };
    let mut join_max: f64 = 0.0;
    let mut worst_ratio: f64 = 0.0;
    for (k, &(_, u)) in m.iter().enumerate() {
        if u >= 1 && u + 1 < op.frames() {
            let a = acceleration(&op, u);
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
    assert!(
        worst_ratio <= 1.0,
        "join acceleration {worst_ratio} x the speed-scaled own max"
    );

    // Same seed, same synthesis.
    let again = retime_gpdm(
        &target,
        &matched.matches,
        &options,
        &GpdmParams::new(),
        "02_01",
    )
    .unwrap();
    assert_eq!(again.retimed.motion, *motion);
}
