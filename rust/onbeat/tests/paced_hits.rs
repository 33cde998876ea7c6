//! Issue 12: with the default continued, paced output the matched feature points are
//! found again on the output within 1 analysis frame of their beats, on real CMU clips
//! (the salsas 60_10/61_10, read at their true 60 fps, onto the walks 002_01 and
//! 131_01). Before the output's key moments were fed back into the pairs, 57 of 74 were
//! (002_01: one point of every loop copy 2 frames early, in stretches played at 0.8x).

use onbeat::{analysis_positions, beat_hits, transfer_motions, TransferOptions};

#[test]
fn paced_continued_output_keeps_the_matched_points_on_their_beats() {
    let options = TransferOptions::builder().check().unwrap();
    let (mut within, mut total) = (0, 0);
    for source in ["60_10_scaled.bvh", "61_10_scaled.bvh"] {
        let s = onbeat_testdata::cmu::motion(source).unwrap();
        for target in ["002_01.bvh", "131_01.bvh"] {
            let t = onbeat_testdata::cmu::motion(target).unwrap();
            let out = transfer_motions(&s, &t, &options).unwrap();
            assert!(out.output_seconds() >= out.source_seconds - 1.0 / out.output_fps());
            let positions = analysis_positions(&out.motion, options.fps()).unwrap();
            let hits = beat_hits(&positions, &out.matches, &options).unwrap();
            let ok = hits.offsets.iter().filter(|d| d.abs() <= 1).count();
            eprintln!(
                "{source} -> {target}: {ok}/{} {:?}",
                hits.offsets.len(),
                hits.offsets
            );
            // No point is moved far: the matches stay ordered on both axes.
            assert!(out
                .matches
                .windows(2)
                .all(|w| w[0].0 < w[1].0 && w[0].1 < w[1].1));
            within += ok;
            total += hits.offsets.len();
        }
    }
    let share = within as f64 / total as f64;
    assert!(share >= 0.95, "{within}/{total} within 1 frame");
}
