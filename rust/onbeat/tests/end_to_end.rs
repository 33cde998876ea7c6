//! End to end: the feature points found again on the re-timed output (same weights, same
//! analysis rate) land on the beats they were matched to.

use std::path::{Path, PathBuf};

use onbeat::sample::{make_sample, Sample};
use onbeat::{analysis_positions, beat_hits, load, save_bvh, transfer, transfer_motions};
use onbeat::{Interpolation, Length, LoadOptions, MatchCost, Preset, Transfer, TransferOptions};

/// A CMU clip of the development data ($ONBEAT_DATA or ../shared/data).
fn cmu(name: &str) -> PathBuf {
    onbeat_testdata::cmu::path(name)
}

/// 60_10 (60 fps data, its header says 120) onto 02_01, written to `out`.
fn salsa_onto_walk(options: &TransferOptions, out: &Path) -> Transfer {
    let at_60 = LoadOptions {
        input_fps: Some(60.0),
        ..LoadOptions::default()
    };
    let source = load(&cmu("60_10_scaled.bvh"), &at_60).unwrap();
    let target = load(&cmu("02_01.amc"), &LoadOptions::default()).unwrap();
    let t = transfer_motions(&source, &target, options).unwrap();
    save_bvh(&t.motion, out).unwrap();
    t
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("onbeat-e2e-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn salsa_onto_walk_puts_feature_points_on_beats() {
    for interpolation in [
        Interpolation::MonotoneQuintic,
        Interpolation::MonotoneCubic,
        Interpolation::Linear,
    ] {
        // The paper's output (the target's own span, every feature point on its nearest
        // beat) under each time map: the whole-length default is tested in length_pace.rs.
        let options = TransferOptions::builder()
            .preset(Preset::Walk)
            .interpolation(interpolation)
            .length(Length::Target)
            .match_cost(MatchCost::Distance)
            .check()
            .unwrap();
        let dir = scratch("salsa");
        let out = dir.join("out.bvh");
        let t = salsa_onto_walk(&options, &out);
        assert!(t.matches.len() >= 3, "only {} matches", t.matches.len());
        assert_eq!(t.output_fps(), 30.0);
        // The output shares the source's timeline: the last matched beat is inside it.
        let last_beat = t.matches.last().unwrap().1;
        assert!(t.output_frames() > last_beat);

        // Found again on the output as written to disk and read back.
        let written = load(&out, &LoadOptions::default()).unwrap();
        assert_eq!(written.frames(), t.output_frames());
        let positions = analysis_positions(&written, options.fps()).unwrap();
        let hits = beat_hits(&positions, &t.matches, &options).unwrap();
        eprintln!(
            "60_10 -> 02_01 ({interpolation:?}): {} matches, beat-hit offsets {:?}, mean {:.2}, max {}",
            t.matches.len(),
            hits.offsets,
            hits.mean,
            hits.max
        );
        assert!(hits.max <= 1, "offsets {:?}", hits.offsets);
    }
}

#[test]
fn written_output_reads_back_as_the_same_motion() {
    let options = TransferOptions::builder().check().unwrap();
    let dir = scratch("readback");
    let out = dir.join("out.bvh");
    let t = salsa_onto_walk(&options, &out);
    let back = load(&out, &LoadOptions::default()).unwrap();
    assert_eq!(back.frames(), t.motion.frames());
    assert!((back.fps - t.motion.fps).abs() < 1e-6);
    let (a, b) = (t.motion.positions(), back.positions());
    let worst = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    // ASF units (0.45 m per unit scaled to metres or kept): far below a millimetre.
    assert!(worst < 1e-4, "FK differs by {worst}");
}

#[test]
fn in_memory_transfer_of_samples_hits_the_beats() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(16.0), None, 3).unwrap();
    // At 60 fps (the analysis runs at 30): the walker steps every 16 frames, 3.75 steps/s.
    let walker = make_sample(Sample::Walker, Some(6.0), Some(60.0), 3).unwrap();
    let options = TransferOptions::builder().check().unwrap();
    let t = transfer(
        &dancer.positions().check().unwrap(),
        &walker.positions().check().unwrap(),
        &walker,
        &options,
    )
    .unwrap();
    assert!(t.matches.len() >= 5);
    // Time map exact at every matched pair.
    for &(v, u) in &t.matches {
        let s = t.time_map.target_time(u as f64 / 30.0);
        assert!((s - v as f64 / 30.0).abs() < 1e-9);
    }
    assert_eq!(t.target_times.len(), t.output_frames());
    let positions = analysis_positions(&t.motion, 30.0).unwrap();
    let hits = beat_hits(&positions, &t.matches, &options).unwrap();
    eprintln!(
        "dancer -> walker: {} matches, offsets {:?}, mean {:.2}",
        t.matches.len(),
        hits.offsets,
        hits.mean
    );
    assert!(hits.max <= 1, "offsets {:?}", hits.offsets);
    for stage in ["rhythm", "features", "matching", "retime"] {
        assert!(t.timings.get(stage).is_some(), "no timing for {stage}");
    }
    // Positions of another clip than the motion are refused.
    let shorter = make_sample(Sample::Walker, Some(3.0), Some(60.0), 3).unwrap();
    let err = transfer(
        &dancer.positions().check().unwrap(),
        &shorter.positions().check().unwrap(),
        &walker,
        &options,
    )
    .unwrap_err();
    assert!(err.to_string().contains("same clip"), "{err}");
}
