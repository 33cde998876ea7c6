//! Rhythm of a procedural dancer with a known, slightly drifting tempo.

mod common;

use common::{dancer, fraction_near};
use onbeat_rhythm::RhythmParams;

fn true_interval(beats: &[f64]) -> f64 {
    (beats[beats.len() - 1] - beats[0]) / (beats.len() - 1) as f64
}

#[test]
fn afpr_within_3_percent_of_the_truth_at_several_tempi() {
    // Feet planted, hips dipping on every beat: the level is the motion's own
    // repetition (see onbeat_rhythm::tempo); 90 BPM is also tested with a user range.
    for (k, bpm) in [120.0, 150.0, 180.0, 210.0].into_iter().enumerate() {
        let (pos, beats) = dancer(bpm, 0.03, 30.0, 30.0, 0.004, 7 + k as u64);
        let r = RhythmParams::new().extract(&pos).expect("extract");
        let truth = true_interval(&beats);
        let err = (r.afpr - truth).abs() / truth;
        assert!(
            err < 0.03,
            "{bpm} BPM: AFPR {:.3} vs true {truth:.3} ({:.1} %), P {:.3}, candidates {:?}",
            r.afpr,
            100.0 * err,
            r.period,
            r.tempo_candidates
        );
        let p_err = (r.period - truth).abs() / truth;
        assert!(
            p_err < 0.03,
            "{bpm} BPM: period {:.3} vs {truth:.3}",
            r.period
        );
    }
}

#[test]
fn beats_land_on_the_true_beats() {
    let (pos, truth) = dancer(150.0, 0.03, 30.0, 30.0, 0.004, 3);
    let r = RhythmParams::new().extract(&pos).expect("extract");
    let frac = fraction_near(&r.beats, &truth);
    assert!(
        frac > 0.9,
        "only {:.0} % of beats near a true beat",
        100.0 * frac
    );
    // and the beats cover the clip: no long gap
    let max_gap = r.beats.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
    assert!(
        (max_gap as f64) < 1.5 * r.period,
        "gap {max_gap} for P {}",
        r.period
    );
}

#[test]
fn tempo_range_is_honoured() {
    // A 90 BPM bounce: by default its octave class is reported at 180 BPM; the user's
    // range 60-110 selects 90.
    let (pos, beats) = dancer(90.0, 0.03, 30.0, 30.0, 0.004, 11);
    let truth = true_interval(&beats);
    let r = RhythmParams::new()
        .tempo_range(60.0, 110.0)
        .extract(&pos)
        .expect("extract");
    assert!((60.0..=110.0).contains(&r.tempo_bpm), "{}", r.tempo_bpm);
    assert!(
        (r.afpr - truth).abs() / truth < 0.03,
        "AFPR {} vs {truth}",
        r.afpr
    );
    // And a range an octave up gives the double tempo, inside the range.
    let r = RhythmParams::new()
        .tempo_range(150.0, 220.0)
        .extract(&pos)
        .expect("extract");
    assert!((150.0..=220.0).contains(&r.tempo_bpm), "{}", r.tempo_bpm);
    assert!(
        (r.afpr - truth / 2.0).abs() / (truth / 2.0) < 0.03,
        "AFPR {}",
        r.afpr
    );
}

#[test]
fn extraction_is_deterministic_and_serialisable() {
    let (pos, _) = dancer(130.0, 0.02, 12.0, 30.0, 0.004, 5);
    let a = RhythmParams::new().extract(&pos).expect("extract");
    let b = RhythmParams::new().extract(&pos).expect("extract");
    assert_eq!(a, b);
    assert_eq!(a.curve.len(), a.frames);
    assert!(a.candidates.windows(2).all(|w| w[0] < w[1]));
    assert!(a.beats.windows(2).all(|w| w[0] < w[1]));
    assert!((a.tempo_bpm - 60.0 * a.fps / a.period).abs() < 1e-9);
}

#[test]
fn analysis_rate_is_taken_into_account() {
    // The same dancer sampled at 60 fps: the tempo in BPM is the same, periods double.
    let (p30, _) = dancer(150.0, 0.02, 20.0, 30.0, 0.003, 9);
    let (p60, _) = dancer(150.0, 0.02, 20.0, 60.0, 0.003, 9);
    let a = RhythmParams::new().extract(&p30).expect("30 fps");
    let b = RhythmParams::new().extract(&p60).expect("60 fps");
    assert_eq!(a.window, 60);
    assert_eq!(b.window, 120);
    assert!(
        (a.tempo_bpm - b.tempo_bpm).abs() / a.tempo_bpm < 0.03,
        "{} vs {}",
        a.tempo_bpm,
        b.tempo_bpm
    );
}
