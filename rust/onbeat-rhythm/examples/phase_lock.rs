//! Can the motion's beats be the music's beats? The ceiling of the phase on the ballroom
//! development set (`../shared/data/dances`), measured without any beat tracking:
//!
//! - **tempo ratio**: the frequency of the strongest component of the feet's speed near
//!   the music's beat (0.8-1.25 of it, Hann-windowed DFT over the whole clip), divided by
//!   the music's tempo. 1.00 means the feet move at the music's beat rate; the waltzes'
//!   bar shows the same way at 1/3.
//! - **phase lock**: the vector strength of the feet's speed dips against the music's
//!   beat phase (interpolated between librosa's beats), in 5 s windows
//!   (`sum (mean - x) e^{2 pi i phase} / sum |x - mean|`): `window` is the mean strength
//!   of the windows, `coherent` the strength of their mean (how far the windows agree on
//!   one phase), `phase` the mean phase in degrees (0 = the dips on the music's beats).
//!   Beats placed by any one rule on the motion can only match the music's beats where
//!   the windows agree on a phase.
//!
//! `cargo run --release -p onbeat-rhythm --example phase_lock`

use std::f64::consts::PI;

use onbeat_rhythm::signals::motion_signals;
use onbeat_rhythm::RhythmParams;
use onbeat_testdata::{dances, ANALYSIS_FPS};

/// Beat phase (beats, fractional) at `t` seconds from the beat times, if inside them.
fn beat_phase(beats: &[f64], t: f64) -> Option<f64> {
    let k = beats.partition_point(|&b| b <= t);
    if k == 0 || k >= beats.len() {
        return None;
    }
    let (a, b) = (beats[k - 1], beats[k]);
    Some((k - 1) as f64 + (t - a) / (b - a))
}

/// Vector strength (re, im) of the dips of `x[lo..hi]` against the beat phase.
fn lock(x: &[f64], beats: &[f64], fps: f64, lo: usize, hi: usize) -> (f64, f64) {
    let mean = x[lo..hi].iter().sum::<f64>() / (hi - lo) as f64;
    let (mut re, mut im, mut w) = (0.0, 0.0, 0.0);
    for (i, v) in x.iter().enumerate().take(hi).skip(lo) {
        if let Some(ph) = beat_phase(beats, i as f64 / fps) {
            let a = 2.0 * PI * ph;
            re += (mean - v) * a.cos();
            im += (mean - v) * a.sin();
            w += (v - mean).abs();
        }
    }
    if w > 0.0 {
        (re / w, im / w)
    } else {
        (0.0, 0.0)
    }
}

/// Frequency ratio (to `bpm`) of the strongest DFT component of `x` in 0.8-1.25 `bpm`.
fn tempo_ratio(x: &[f64], fps: f64, bpm: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, v)| (v - mean) * (0.5 - 0.5 * (2.0 * PI * i as f64 / (n - 1) as f64).cos()))
        .collect();
    let mut best = (0.0, 1.0);
    let mut r = 0.8;
    while r <= 1.25 {
        let f = r * bpm / 60.0 / fps;
        let (mut re, mut im) = (0.0, 0.0);
        for (i, v) in y.iter().enumerate() {
            let a = 2.0 * PI * f * i as f64;
            re += v * a.cos();
            im -= v * a.sin();
        }
        let m = re.hypot(im);
        if m > best.0 {
            best = (m, r);
        }
        r += 0.002;
    }
    best.1
}

fn main() -> Result<(), String> {
    let fps = ANALYSIS_FPS;
    println!("feet's speed against the music's beats (librosa), 5 s windows");
    println!(
        "{:11} {:>6} {:>7} {:>7} {:>9} {:>6}  window phases (deg)",
        "clip", "music", "ratio", "window", "coherent", "phase"
    );
    for d in dances::load_all(fps)? {
        // DANCE_W_5: librosa's beats are at the double of the waltz's beat.
        let (beats, bpm): (Vec<f64>, f64) = if d.music_bpm > 150.0 {
            (
                d.beats_s.iter().copied().step_by(2).collect(),
                d.music_bpm / 2.0,
            )
        } else {
            (d.beats_s.clone(), d.music_bpm)
        };
        let r = RhythmParams::new()
            .extract(&d.positions)
            .map_err(|e| format!("{}: {e}", d.name))?;
        let signals = motion_signals(&d.positions.without_root_horizontal(), &r.curve);
        let feet = &signals
            .iter()
            .find(|s| s.name == "feet")
            .ok_or_else(|| format!("{}: no feet signal", d.name))?
            .values;
        let win = (5.0 * fps) as usize;
        let zs: Vec<(f64, f64)> = (0..feet.len() / win)
            .map(|k| lock(feet, &beats, fps, k * win, (k + 1) * win))
            .collect();
        let nw = zs.len() as f64;
        let window = zs.iter().map(|z| z.0.hypot(z.1)).sum::<f64>() / nw;
        let (mr, mi) = zs
            .iter()
            .fold((0.0, 0.0), |a, z| (a.0 + z.0 / nw, a.1 + z.1 / nw));
        let phases: Vec<String> = zs
            .iter()
            .map(|z| format!("{:4.0}", z.1.atan2(z.0).to_degrees()))
            .collect();
        println!(
            "{:11} {:>6.1} {:>7.3} {:>7.2} {:>9.2} {:>6.0}  {}",
            d.name,
            bpm,
            tempo_ratio(feet, fps, bpm),
            window,
            mr.hypot(mi),
            mi.atan2(mr).to_degrees(),
            phases.join(" ")
        );
    }
    Ok(())
}
