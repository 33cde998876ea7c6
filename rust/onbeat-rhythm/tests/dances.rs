//! Rhythm of real dances against their music's beats (../shared/data/dances, read in
//! place), and of the procedural dancer at 70-180 BPM in 2/4 and 3/4: the measurements of
//! `examples/dances_eval.rs`, held so that they cannot fall unnoticed.

use onbeat_testdata::dances::with_rig_names;
use onbeat_testdata::variants::{mirrored, scaled, turned, windows};
use onbeat_testdata::{dances, seconds, with_floor_root, ANALYSIS_FPS};

use onbeat_rhythm::evaluate::f_measure;
use onbeat_rhythm::RhythmParams;
use onbeat_samples::{dancer, dancer_beat_frames, DancerParams};

/// mir_eval's beat tolerance.
const TOL: f64 = 0.07;

/// Mean F at ±70 ms over the twelve ballroom dances, and how many land within 4 % of
/// their music's tempo. Measured 0.252 and 6/12 since session 16 (the bar of four at a
/// quarter weight in the metrical support: the same levels, and in 30 s windows of these
/// clips 24 of 44 levels right instead of 18; W_30's period moved from 86.2 to 88.3 BPM
/// and its F from 0.473 to 0.407, R_5's from 0.275 to 0.224); 0.260 and 6/12 before
/// (waltzes W_10/14/20/30, rumbas R_4/R_5; 0.278 with the same levels while the
/// salience's steps pulled tempi to multiples of 15 BPM; with the step weight centred on
/// the merged step interval: 0.244 and 5/12; the extractor before issue 11: 0.267 and
/// 0/12). The F figures are at chance level
/// (random-phase beats at the music's tempo score 0.257 on average): the foot events,
/// hip dips and speed dips of these clips keep no fixed phase to the music's beats
/// (vector strength 0.01-0.28 over a clip), so the test holds the level count and keeps
/// the F from falling further; it cannot certify the phase.
#[test]
fn ballroom_dances_keep_their_level_and_f_measure() {
    let dances = dances::load_all(ANALYSIS_FPS).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(dances.len(), 12);
    let params = RhythmParams::new();
    let mut sum_f = 0.0;
    let mut right = Vec::new();
    for d in &dances {
        let r = params.extract(&d.positions).expect(&d.name);
        let est = seconds(&r.beats, ANALYSIS_FPS);
        sum_f += f_measure(&est, &d.beats_s, TOL);
        let bpm = 60.0 * r.fps / r.afpr;
        if (bpm / d.music_bpm - 1.0).abs() <= 0.04 {
            right.push(d.name.as_str());
        }
    }
    let mean = sum_f / dances.len() as f64;
    assert!(mean >= 0.25, "mean F {mean:.3} fell below 0.25");
    assert!(
        right.len() >= 6,
        "beat level right on {}/12 only: {right:?}",
        right.len()
    );
}

/// The dancer bounces on every beat with planted feet, so no steps: the level is the
/// motion's own repetition, at every tempo (the old 155 BPM prior doubled 70-100 BPM),
/// and in 3/4 (sway over the bar of three, a deeper dip on its first beat) too.
#[test]
fn procedural_dancer_level_and_beats_at_70_to_180_bpm_in_2_4_and_3_4() {
    for (bar, accent) in [(2, 0.0), (3, 0.5)] {
        for (k, bpm) in [70.0, 90.0, 110.0, 140.0, 180.0].into_iter().enumerate() {
            let p = DancerParams::new()
                .bpm(bpm)
                .seconds(24.0)
                .noise(0.01)
                .beats_per_bar(bar)
                .accent(accent)
                .seed(20 + k as u64)
                .check()
                .expect("dancer params");
            let truth: Vec<f64> = dancer_beat_frames(&p).iter().map(|f| f / p.fps()).collect();
            let r = RhythmParams::new()
                .extract(&dancer(&p).positions())
                .expect("extract");
            let found = 60.0 * r.fps / r.afpr;
            assert!(
                (found / bpm - 1.0).abs() < 0.03,
                "{bar} beats a bar, {bpm} BPM: found {found:.1}; evidence {:?}, candidates {:?}",
                r.level_evidence,
                r.tempo_candidates
            );
            let f = f_measure(&seconds(&r.beats, ANALYSIS_FPS), &truth, TOL);
            assert!(f >= 0.95, "{bar} beats a bar, {bpm} BPM: F {f:.3}");
        }
    }
}

/// A root on the floor is left out and the hips take its place (onbeat-motion,
/// `JointPositions::rooted_at_hips`), so the ballroom dances keep their tempo and its
/// evidence to the frame. Taken for the hips, a
/// floor root under them flattened the hips' height and voided the steps: 7 of the 12
/// tempi moved by more than 4 % and the level was right on 2/12 instead of 6/12 (the
/// waltzes at their 2/3 level, 56-60 BPM); a root left at the origin also left the body's
/// travel in the signals (W_20 at 117, T_5 at 193, R_7 at 40 BPM).
#[test]
fn a_floor_root_changes_no_tempo() {
    let params = RhythmParams::new();
    for d in dances::load_all(ANALYSIS_FPS).unwrap_or_else(|e| panic!("{e}")) {
        let own = params.extract(&d.positions).expect(&d.name);
        for follow in [true, false] {
            let r = params
                .extract(&with_floor_root(&d.positions, follow))
                .expect(&d.name);
            assert_eq!(
                (r.afpr, &r.beats, &r.level_evidence.decided_by),
                (own.afpr, &own.beats, &own.level_evidence.decided_by),
                "{} (floor root following the hips: {follow})",
                d.name
            );
        }
    }
}

/// The same dances on a named rig: with their arm and leg markers named as a rig's
/// joints (shoulders to hands, knees to toes) the signals know the arms, the hands and
/// the feet by name (`signals.rs`: the speed that votes is the body's without the arms,
/// the feet are the named ones), and no tempo may move by more than 4 %.
/// Taking the ST-PCA curve without the arms as well put W_14 and W_30 at their 4/3 level
/// (117-120 BPM) and T_5 at 192 BPM: the level count fell from 6/12 to 4/12.
#[test]
fn naming_the_joints_moves_no_tempo() {
    let params = RhythmParams::new();
    let mut sum_f = 0.0;
    let dances = dances::load_all(ANALYSIS_FPS).unwrap_or_else(|e| panic!("{e}"));
    for d in &dances {
        let own = params.extract(&d.positions).expect(&d.name);
        let named = with_rig_names(&d.positions);
        assert_ne!(named.names, d.positions.names, "{}: joints named", d.name);
        let r = params.extract(&named).expect(&d.name);
        sum_f += f_measure(&seconds(&r.beats, ANALYSIS_FPS), &d.beats_s, TOL);
        assert!(
            (r.afpr / own.afpr - 1.0).abs() <= 0.04,
            "{}: {:.1} BPM with the joints named, {:.1} without ({})",
            d.name,
            60.0 * r.fps / r.afpr,
            60.0 * own.fps / own.afpr,
            r.level_evidence.describe()
        );
    }
    let mean = sum_f / dances.len() as f64;
    assert!(mean >= 0.25, "mean F {mean:.3} with the joints named");
}

/// A dance's beats do not depend on its units, its heading or its handedness: every
/// threshold of the extractor is relative to the body (the leg's length, the hips'
/// height, a signal's own scale) and every signal is a speed, a height or a principal
/// component, so the same dance in metres instead of centimetres, turned about the up
/// axis or mirrored gives the same beats to the frame (`examples/invariance.rs`: all 18
/// real dances long enough to cut). A threshold in centimetres, or a horizontal axis
/// read as "forward", would fail here.
#[test]
fn units_heading_and_handedness_change_no_beat() {
    let params = RhythmParams::new();
    let all = dances::load_all(ANALYSIS_FPS).unwrap_or_else(|e| panic!("{e}"));
    for d in all
        .iter()
        .filter(|d| ["DANCE_R_4", "DANCE_T_5", "DANCE_W_20"].contains(&d.name.as_str()))
    {
        let own = params.extract(&d.positions).expect(&d.name);
        let changes = [
            ("in metres", scaled(&d.positions, 0.01)),
            ("turned 40 degrees", turned(&d.positions, 40.0)),
            ("mirrored", mirrored(&d.positions)),
        ];
        for (what, pos) in &changes {
            let r = params.extract(pos).expect(&d.name);
            assert_eq!(r.beats, own.beats, "{} {what}", d.name);
            assert!(
                (r.period / own.period - 1.0).abs() < 1e-9,
                "{} {what}: period {} against {}",
                d.name,
                r.period,
                own.period
            );
        }
    }
}

/// The waltzes keep their beat in any 30 s of them, not only over the whole clip: their
/// motion repeats at the bar of three, which supports the beat (three to the bar) and
/// the 4/3 level (four to the bar) alike when the bar of four counts as much as the bar
/// of three. With the bar of four at half weight 10 of the 17 windows (30 s every 7.5 s)
/// were at the beat (five at 117-122 BPM); with it at a quarter, two metrical levels up,
/// 16 (`examples/invariance.rs`; W_5 at its ~84 BPM beat, half of librosa's).
#[test]
fn waltzes_keep_their_beat_in_every_half_minute() {
    let params = RhythmParams::new();
    let all = dances::load_all(ANALYSIS_FPS).unwrap_or_else(|e| panic!("{e}"));
    let (mut right, mut total, mut wrong) = (0, 0, Vec::new());
    for d in all.iter().filter(|d| d.kind.starts_with("waltz")) {
        let beat = d.beat_bpm();
        for (from, window) in windows(&d.positions, 30.0) {
            let r = params.extract(&window).expect(&d.name);
            let bpm = 60.0 * r.fps / r.afpr;
            if (bpm / beat - 1.0).abs() <= 0.04 {
                right += 1;
            } else {
                wrong.push(format!(
                    "{} from {:.1} s: {bpm:.1}",
                    d.name,
                    from as f64 / d.positions.fps
                ));
            }
            total += 1;
        }
    }
    assert_eq!(total, 17, "windows of the five waltzes");
    assert!(
        right >= 15,
        "{right} of {total} windows at the beat: {wrong:?}"
    );
}
