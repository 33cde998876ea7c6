//! Cross-check on the dancer of onbeat-samples (an independent generator on a full
//! human rig with a known drifting tempo): the tempo and the beats are found.

mod common;

use common::fraction_near;
use onbeat_rhythm::RhythmParams;
use onbeat_samples::{dancer, dancer_beat_frames, DancerParams};

#[test]
fn samples_dancer_tempo_and_beats() {
    for (k, bpm) in [120.0, 140.0, 170.0, 200.0].into_iter().enumerate() {
        let params = DancerParams::new()
            .bpm(bpm)
            .seconds(24.0)
            .noise(0.01)
            .seed(k as u64 + 1)
            .check()
            .expect("dancer params");
        let pos = dancer(&params).positions();
        let truth = dancer_beat_frames(&params);
        let interval = (truth[truth.len() - 1] - truth[0]) / (truth.len() - 1) as f64;
        let r = RhythmParams::new().extract(&pos).expect("extract");
        let err = (r.afpr - interval).abs() / interval;
        assert!(
            err < 0.03,
            "{bpm} BPM: AFPR {:.3} vs {interval:.3}; candidates {:?}",
            r.afpr,
            r.tempo_candidates
        );
        let frac = fraction_near(&r.beats, &truth);
        assert!(
            frac >= 0.9,
            "{bpm} BPM: {:.0} % of beats within 1.5 frames of a true beat",
            100.0 * frac
        );
    }
}

/// The dancer with arm hits (README.md, "The dancer with arm hits"): the hips dip on the
/// beats while the arms pump on the beats and, by `hits`, on the half beats, up to every
/// half beat alike. The hips' bounce is the beat from 100 BPM: the speed that votes is
/// the body's without the arms (`signals.rs`), where before the overall speed followed
/// the arms too and put 70-110 BPM at double tempo at hits 1, 70-100 BPM at hits 0.75.
/// Over five seeds at 70-180 BPM the level is right on 46 and 49 of 60 (before: 40 and
/// 35); 70-80 BPM stay at double tempo and 90 BPM is a seed's toss (README, "Session
/// 14"). Before a hand was kept from being taken for a planted dancer's second foot,
/// the arms' pumps counted as steps and put these dancers at 2-4 times their tempo.
/// With still hips (no dip, no sway), the arms alone pumping on the beats keep their
/// beat: the hands and the curve decide when the body's signals are silent.
#[test]
fn arm_hits_on_the_half_beats_keep_the_hips_level() {
    // (dip depth m, sway rad, hits, tempi): the dancer's own dip and sway, or none.
    let cases = [
        (0.08, 0.08, 0.5, [80.0, 120.0, 170.0]),
        (0.08, 0.08, 0.75, [100.0, 110.0, 150.0]),
        (0.08, 0.08, 1.0, [100.0, 110.0, 140.0]),
        (0.0, 0.0, 0.0, [70.0, 110.0, 160.0]),
    ];
    for (depth, sway, hits, bpms) in cases {
        for (k, bpm) in bpms.into_iter().enumerate() {
            let params = DancerParams::new()
                .bpm(bpm)
                .seconds(24.0)
                .noise(0.01)
                .hits(hits)
                .depth(depth)
                .sway(sway)
                .seed(k as u64 + 1)
                .check()
                .expect("dancer params");
            let r = RhythmParams::new()
                .extract(&dancer(&params).positions())
                .expect("extract");
            let found = 60.0 * r.fps / r.afpr;
            assert!(
                (found / bpm - 1.0).abs() <= 0.04,
                "depth {depth}, hits {hits}, {bpm} BPM: found {found:.1} ({})",
                r.level_evidence.describe()
            );
            assert!(
                r.level_evidence.step_bpm.is_none(),
                "no steps: feet planted"
            );
        }
    }
}
