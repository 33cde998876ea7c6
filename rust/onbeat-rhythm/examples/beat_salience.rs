//! Is the beat a periodicity of the motion? The comb contrast of each motion signal
//! ([`onbeat_rhythm::tempo::comb_salience`], before the estimator clips it at zero),
//! averaged over the signals with their weights, at the beat, at its half and double,
//! and its largest value at the bar and figure periods (15-45 BPM).
//!
//! On the ballroom dances the beat is the music's (W_5 at its ~84 BPM beat, half of
//! librosa's), on the CMU dances the tempo found, on the procedural dancers (bouncing
//! and stepping) their own.
//! README.md ("Measured in session 12") reads the table.
//!
//! `cargo run --release -p onbeat-rhythm --example beat_salience`

use onbeat_motion::JointPositions;
use onbeat_rhythm::signals::motion_signals;
use onbeat_rhythm::tempo::comb_salience;
use onbeat_rhythm::RhythmParams;
use onbeat_samples::{dancer, stepper, DancerParams, StepperParams};
use onbeat_testdata::{cmu, dances, ANALYSIS_FPS};

/// Weighted mean comb contrast of the clip's signals at each of `bpms` (a signal it
/// cannot be measured on counts as not periodic there).
fn salience(pos: &JointPositions, curve: &[f64], bpms: &[f64]) -> Vec<f64> {
    let signals = motion_signals(&pos.without_root_horizontal(), curve);
    let total: f64 = signals.iter().map(|s| s.weight).sum();
    let mut out = vec![0.0; bpms.len()];
    for s in &signals {
        if let Some(values) = comb_salience(&s.values, pos.fps, bpms) {
            for (o, v) in out.iter_mut().zip(values) {
                *o += s.weight * v / total;
            }
        }
    }
    out
}

/// One table row at the beat `beat_bpm`, or at the tempo found when it is `None`;
/// returns whether the beat's salience is positive.
fn row(name: &str, pos: &JointPositions, beat_bpm: Option<f64>) -> Result<bool, String> {
    let r = RhythmParams::new()
        .extract(pos)
        .map_err(|e| format!("{name}: {e}"))?;
    let beat_bpm = beat_bpm.unwrap_or(60.0 * r.fps / r.afpr);
    let bars: Vec<f64> = (150..=450).map(|b| b as f64 / 10.0).collect();
    let mut bpms = vec![beat_bpm, 0.5 * beat_bpm, 2.0 * beat_bpm];
    bpms.extend(&bars);
    let sal = salience(pos, &r.curve, &bpms);
    let (beat, half, double) = (sal[0], sal[1], sal[2]);
    let (bar_bpm, bar) = bars.iter().copied().zip(sal[3..].iter().copied()).fold(
        (0.0, f64::NEG_INFINITY),
        |m, x| if x.1 > m.1 { x } else { m },
    );
    println!(
        "{name:13} {beat_bpm:>6.1} {beat:>7.3} {half:>7.3} {double:>7.3} {bar_bpm:>6.1} {bar:>6.3}  {:>6.1}",
        beat_bpm / bar_bpm
    );
    Ok(beat > 0.0)
}

fn main() -> Result<(), String> {
    println!(
        "{:13} {:>6} {:>7} {:>7} {:>7} {:>6} {:>6}  {:>6}",
        "clip", "beat", "at beat", "half", "double", "bar", "at bar", "beats/bar"
    );
    let (mut positive, mut real) = (0, 0);
    for d in dances::load_all(ANALYSIS_FPS)? {
        let beat = d.beat_bpm();
        positive += row(&d.name, &d.positions, Some(beat))? as usize;
        real += 1;
    }
    for &(name, file) in cmu::DANCES {
        let pos = cmu::positions(file, ANALYSIS_FPS)?;
        positive += row(name, &pos, None)? as usize;
        real += 1;
    }
    println!("real dances with a positive salience at the beat: {positive} of {real}");
    let mut positive = 0;
    for bpm in [70.0, 90.0, 120.0, 150.0, 180.0] {
        let p = DancerParams::new()
            .bpm(bpm)
            .seconds(24.0)
            .noise(0.01)
            .seed(1)
            .check()
            .map_err(|e| e.to_string())?;
        positive += row(&format!("dancer {bpm}"), &dancer(&p).positions(), Some(bpm))? as usize;
    }
    println!("procedural dancer with a positive salience at the beat: {positive} of 5");
    let mut positive = 0;
    for figure in ["xxx", "xxx.xxx.", ".xxx", "xx"] {
        for bpm in [90.0, 150.0] {
            let p = StepperParams::new()
                .bpm(bpm)
                .figure(figure)
                .noise(0.003)
                .seed(1)
                .check()
                .map_err(|e| e.to_string())?;
            let name = format!("step {figure} {bpm}");
            positive += row(&name, &stepper(&p).positions(), Some(bpm))? as usize;
        }
    }
    println!("stepping dancer with a positive salience at the beat: {positive} of 8");
    Ok(())
}
