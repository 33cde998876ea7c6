//! The rhythm measurement of issue 11, on all the development data:
//!
//! - the ballroom dances of `../shared/data/dances` against their music's beats: tempo
//!   found, the music's tempo, their ratio, F-measure at ±70 ms at the music's beat level
//!   and at the best of half/beat/double;
//! - the CMU dances: tempo, and the salsa partners' beats within 2 frames of each other;
//! - the procedural dancer of onbeat-samples at 70-180 BPM in 2/4 and in 3/4 (accented
//!   downbeat, sway over the bar of three): tempo and F against its true beats;
//! - the stepping dancer of onbeat-samples (waltz, salsa, rumba figures and a step on
//!   every beat) at 70-180 BPM: tempo and F against its beats;
//! - the procedural dancer with its arms hitting the half beats too (`hits` 0.5-1) at
//!   70-180 BPM: the level where the hips and the arms repeat at different levels; and
//!   with still hips, the arms alone pumping on the beats.
//!
//! `cargo run --release -p onbeat-rhythm --example dances_eval`

use onbeat_testdata::{agreement, cmu, dances, seconds, ANALYSIS_FPS};

use onbeat_rhythm::evaluate::{f_measure, f_measure_any_level};
use onbeat_rhythm::{Rhythm, RhythmParams};
use onbeat_samples::{
    dancer_beat_frames, stepper, stepper_beat_frames, DancerParams, StepperParams,
};

/// mir_eval's default beat tolerance.
const TOL: f64 = 0.07;

/// Which evidence chose the level, and the top tempo candidates
/// (BPM:support*steps*prior).
fn evidence(r: &Rhythm) -> String {
    let c: Vec<String> = r
        .tempo_candidates
        .iter()
        .take(3)
        .map(|c| {
            format!(
                "{:.0}:{:.2}*{:.2}*{:.2}",
                c.bpm, c.salience, c.steps, c.prior
            )
        })
        .collect();
    let e = &r.level_evidence;
    format!(
        "{} (steps {} periodicity {:.0} +steps {:.0}) {}",
        e.decided_by,
        e.step_bpm.map_or("-".to_string(), |b| format!("{b:.0}")),
        e.periodicity_bpm,
        e.with_steps_bpm,
        c.join(" ")
    )
}

/// A procedural clip's result against its true beats (seconds) at `bpm`: the tempo
/// found, the F-measure, and whether the level is right (within 4 %).
fn against_truth(r: &Rhythm, truth: &[f64], bpm: f64) -> (f64, f64, bool) {
    let found = 60.0 * r.fps / r.afpr;
    let f = f_measure(&seconds(&r.beats, ANALYSIS_FPS), truth, TOL);
    (found, f, (found / bpm - 1.0).abs() <= 0.04)
}

fn main() -> Result<(), String> {
    let params = RhythmParams::new();
    println!("== ballroom dances (../shared/data/dances), F at ±70 ms against the music's beats");
    println!(
        "{:11} {:12} {:>7} {:>7} {:>6} {:>5} {:>6} {:>6} {:>5} {:>6}  evidence",
        "clip", "dance", "music", "found", "ratio", "level", "F", "F-any", "at", "chance"
    );
    let dances = dances::load_all(ANALYSIS_FPS)?;
    let (mut sum_f, mut sum_any, mut right) = (0.0, 0.0, 0);
    let mut own_afpr = Vec::new();
    for d in &dances {
        let r = params
            .extract(&d.positions)
            .map_err(|e| format!("{}: {e}", d.name))?;
        let est = seconds(&r.beats, ANALYSIS_FPS);
        let f = f_measure(&est, &d.beats_s, TOL);
        let (fa, at) = f_measure_any_level(&est, &d.beats_s, TOL);
        own_afpr.push(r.afpr);
        let bpm = 60.0 * r.fps / r.afpr;
        let ratio = bpm / d.music_bpm;
        let ok = (ratio - 1.0).abs() <= 0.04;
        right += usize::from(ok);
        sum_f += f;
        sum_any += fa;
        // F of beats at the music's tempo with a random phase: the window's share of a
        // beat period, 2 * 70 ms / period.
        let chance = (2.0 * TOL * d.music_bpm / 60.0).min(1.0);
        println!(
            "{:11} {:12} {:>7.1} {:>7.1} {:>6.2} {:>5} {:>6.3} {:>6.3} {:>5} {:>6.3}  {}",
            d.name,
            d.kind,
            d.music_bpm,
            bpm,
            ratio,
            if ok { "yes" } else { "no" },
            f,
            fa,
            at,
            chance,
            evidence(&r)
        );
    }
    let n = dances.len() as f64;
    println!(
        "mean F {:.3}, mean F at any level {:.3}, level within 4 % of the music's on {right}/{}",
        sum_f / n,
        sum_any / n,
        dances.len()
    );
    println!("(DANCE_W_5: librosa's 167.8 BPM is the double of the waltz's ~84 BPM beat)");
    // The same dances on a named rig: the arms known, the signals treat them apart.
    let (mut named_f, mut named_right, mut moved) = (0.0, 0, Vec::new());
    for (d, own) in dances.iter().zip(own_afpr) {
        let r = params
            .extract(&dances::with_rig_names(&d.positions))
            .map_err(|e| format!("{}: {e}", d.name))?;
        named_f += f_measure(&seconds(&r.beats, ANALYSIS_FPS), &d.beats_s, TOL);
        let bpm = 60.0 * r.fps / r.afpr;
        named_right += usize::from((bpm / d.music_bpm - 1.0).abs() <= 0.04);
        if (r.afpr / own - 1.0).abs() > 0.04 {
            moved.push(format!("{} {bpm:.1}", d.name));
        }
    }
    println!(
        "with the arm and leg markers named as a rig's: mean F {:.3}, level right on \
         {named_right}/{}, tempo moved by more than 4 % on [{}]",
        named_f / n,
        dances.len(),
        moved.join(", ")
    );

    println!("\n== CMU dances (../shared/data/cmu)");
    println!(
        "{:13} {:>6} {:>7} {:>5}  evidence",
        "clip", "frames", "BPM", "beats"
    );
    let mut salsa: Vec<Vec<usize>> = Vec::new();
    for &(name, file) in cmu::DANCES {
        let pos = cmu::positions(file, ANALYSIS_FPS)?;
        let r = params.extract(&pos).map_err(|e| format!("{name}: {e}"))?;
        println!(
            "{name:13} {:>6} {:>7.1} {:>5}  {}",
            r.frames,
            60.0 * r.fps / r.afpr,
            r.beats.len(),
            evidence(&r)
        );
        if name.starts_with("salsa") {
            salsa.push(r.beats);
        }
    }
    if let [a, b] = salsa.as_slice() {
        println!(
            "salsa partners: {:.0} % of 60_10's beats within 2 frames of 61_10's, {:.0} % the other way",
            100.0 * agreement(a, b, 2),
            100.0 * agreement(b, a, 2)
        );
    }

    println!("\n== procedural dancer (onbeat-samples), 24 s, F at ±70 ms against its beats");
    println!(
        "{:5} {:>5} {:>7} {:>6} {:>6}  evidence",
        "metre", "BPM", "found", "ratio", "F"
    );
    let (mut ok2, mut tot) = (0, 0);
    for (metre, bar, accent) in [("2/4", 2, 0.0), ("3/4", 3, 0.5)] {
        for (k, bpm) in (70..=180).step_by(10).enumerate() {
            let dancer = dancer_24s(bpm, k).beats_per_bar(bar).accent(accent);
            let (r, found, f, ok) = dancer_result(&params, dancer, bpm)?;
            let ratio = found / bpm as f64;
            ok2 += usize::from(ok);
            tot += 1;
            println!(
                "{metre:5} {bpm:>5} {found:>7.1} {ratio:>6.2} {f:>6.3}  {}",
                evidence(&r)
            );
        }
    }
    println!("dancer: level right on {ok2}/{tot}");

    println!(
        "\n== stepping dancer (onbeat-samples), 24 s, F at ±70 ms against its beats (holds included)"
    );
    let (mut right, mut tot, mut sum_f) = (0, 0, 0.0);
    for figure in STEPPER_FIGURES {
        let mut cells = Vec::new();
        for (k, bpm) in (70..=180).step_by(10).enumerate() {
            let p = StepperParams::new()
                .bpm(bpm as f64)
                .figure(figure)
                .noise(0.003)
                .seed(k as u64 + 1)
                .check()
                .map_err(|e| e.to_string())?;
            let truth: Vec<f64> = stepper_beat_frames(&p)
                .iter()
                .map(|f| f / p.fps())
                .collect();
            let r = params
                .extract(&stepper(&p).positions())
                .map_err(|e| e.to_string())?;
            let (found, f, ok) = against_truth(&r, &truth, bpm as f64);
            right += usize::from(ok);
            tot += 1;
            sum_f += f;
            cells.push(cell(bpm, found, f, ok));
        }
        println!("{figure:9} {}", cells.join(" "));
    }
    println!(
        "stepper: level right on {right}/{tot}, mean F {:.2} (! marks a wrong level)",
        sum_f / tot as f64
    );

    println!(
        "\n== procedural dancer with arm hits (2/4): the hips dip on the beats, the arms pump \
         on the beats and, by `hits`, on the half beats"
    );
    for hits in [0.5, 0.75, 1.0] {
        let (right, row) = dancer_row(&params, |bpm, k| dancer_24s(bpm, k).hits(hits))?;
        println!("hits {hits:4} {right:2}/12  {row}");
    }
    // The mirror case: the hips neither dip nor sway, and the arms alone pump on the
    // beats (their one vote must still find the beat).
    let (right, row) = dancer_row(&params, |bpm, k| dancer_24s(bpm, k).depth(0.0).sway(0.0))?;
    println!("arms only {right:2}/12  {row}");
    Ok(())
}

/// The procedural dancer of the tables: 24 s at `bpm`, jitter 0.01 rad, the `k`-th seed.
fn dancer_24s(bpm: u32, k: usize) -> DancerParams {
    DancerParams::new()
        .bpm(f64::from(bpm))
        .seconds(24.0)
        .noise(0.01)
        .seed(k as u64 + 1)
}

/// One cell of a 70-180 BPM row: the true and the found tempo (`!` for a wrong level)
/// and F.
fn cell(bpm: u32, found: f64, f: f64, ok: bool) -> String {
    format!("{bpm}:{found:.0}{} F{f:.2}", if ok { "" } else { "!" })
}

/// The procedural dancer made by `make(bpm, k)` at 70-180 BPM (the `k`-th of them): how
/// many levels are right, and the row of [`cell`]s.
fn dancer_row(
    params: &RhythmParams,
    make: impl Fn(u32, usize) -> DancerParams,
) -> Result<(usize, String), String> {
    let (mut right, mut cells) = (0, Vec::new());
    for (k, bpm) in (70..=180).step_by(10).enumerate() {
        let (_, found, f, ok) = dancer_result(params, make(bpm, k), bpm)?;
        right += usize::from(ok);
        cells.push(cell(bpm, found, f, ok));
    }
    Ok((right, cells.join(" ")))
}

/// The rhythm of `dancer` and [`against_truth`]'s figures against its beats.
fn dancer_result(
    params: &RhythmParams,
    dancer: DancerParams,
    bpm: u32,
) -> Result<(Rhythm, f64, f64, bool), String> {
    let p = dancer.check().map_err(|e| e.to_string())?;
    let truth: Vec<f64> = dancer_beat_frames(&p).iter().map(|f| f / p.fps()).collect();
    let r = params
        .extract(&onbeat_samples::dancer(&p).positions())
        .map_err(|e| e.to_string())?;
    let (found, f, ok) = against_truth(&r, &truth, f64::from(bpm));
    Ok((r, found, f, ok))
}

/// The stepping dancer's figures: a bar of three stepped on every beat (waltz), salsa
/// on 1 (holds on 4 and 8), rumba (hold on 1), a step on every beat.
const STEPPER_FIGURES: [&str; 4] = ["xxx", "xxx.xxx.", ".xxx", "xx"];
