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
