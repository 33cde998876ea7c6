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

/// The dancer with arm hits (README.md, "The dancer with arm hits"): with the arms'
/// pump shared between the beats and the half beats the hips' bounce is the beat at
/// every tempo; with the arms pumping on every half beat only, from 120 BPM (below it
/// the arms' double wins, a known limit the level report shows as its alternative).
/// Before a hand was kept from being taken for a planted dancer's second foot, the arms'
/// pumps counted as steps and put these dancers at 2-4 times their tempo.
#[test]
fn arm_hits_on_the_half_beats_keep_the_hips_level() {
    for (hits, bpms) in [(0.5, [80.0, 120.0, 170.0]), (1.0, [120.0, 140.0, 160.0])] {
        for (k, bpm) in bpms.into_iter().enumerate() {
            let params = DancerParams::new()
                .bpm(bpm)
                .seconds(24.0)
                .noise(0.01)
                .hits(hits)
                .seed(k as u64 + 1)
                .check()
                .expect("dancer params");
            let r = RhythmParams::new()
                .extract(&dancer(&params).positions())
                .expect("extract");
            let found = 60.0 * r.fps / r.afpr;
            assert!(
                (found / bpm - 1.0).abs() <= 0.04,
                "hits {hits}, {bpm} BPM: found {found:.1} ({})",
                r.level_evidence.describe()
            );
            assert!(
                r.level_evidence.step_bpm.is_none(),
                "no steps: feet planted"
            );
        }
    }
}
