//! Do the salsa partners 60_10 / 61_10 share their timing, and at which beat level can
//! their beats agree? (issue 11, session 15; README.md "Session 15").
//!
//! 1. The correlation of the partners' motion signals (each high-passed over ±0.5 s and
//!    standardised) at lags of -10..10 analysis frames: a sharp peak at lag 0 says the
//!    two recordings move together frame by frame.
//! 2. The beats each partner's motion gives when its tempo is pinned to a narrow range
//!    (`RhythmParams::tempo_range`, ±0.25 BPM around each trial tempo) at the 180 BPM
//!    level and at the 90 BPM level: the share of 60_10's beats within 2 frames of
//!    61_10's. It separates what the tempo decision costs the agreement from what the
//!    beat-strength envelope does.
//!
//! `cargo run --release -p onbeat-rhythm --example partners`

use onbeat_motion::JointPositions;
use onbeat_rhythm::signals::motion_signals;
use onbeat_rhythm::RhythmParams;
use onbeat_testdata::{agreement, cmu, ANALYSIS_FPS};

/// `v` minus its moving mean over `2 w + 1` frames, standardised.
fn high_passed(v: &[f64], w: usize) -> Vec<f64> {
    let d: Vec<f64> = (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(w), (i + w + 1).min(v.len()));
            v[i] - v[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    d.iter().map(|x| (x - mean) / sd.max(1e-12)).collect()
}

/// Mean product of `u[i]` and `v[i + lag]` over the frames both have.
fn correlation(u: &[f64], v: &[f64], lag: i64) -> f64 {
    let pairs: Vec<f64> = (0..u.len() as i64)
        .filter_map(|i| {
            let j = i + lag;
            (j >= 0 && (j as usize) < v.len()).then(|| u[i as usize] * v[j as usize])
        })
        .collect();
    pairs.iter().sum::<f64>() / pairs.len().max(1) as f64
}

/// The beats of `pos` with its tempo pinned to `bpm` ± 0.25.
fn pinned_beats(pos: &JointPositions, bpm: f64) -> Result<(f64, Vec<usize>), String> {
    let r = RhythmParams::new()
        .tempo_range(bpm - 0.25, bpm + 0.25)
        .extract(pos)
        .map_err(|e| e.to_string())?;
    Ok((60.0 * r.fps / r.afpr, r.beats))
}

fn main() -> Result<(), String> {
    let a = cmu::positions("60_10_scaled.bvh", ANALYSIS_FPS)?;
    let b = cmu::positions("61_10_scaled.bvh", ANALYSIS_FPS)?;
    let params = RhythmParams::new();
    let ra = params.extract(&a).map_err(|e| e.to_string())?;
    let rb = params.extract(&b).map_err(|e| e.to_string())?;
    let sa = motion_signals(&a.without_root_horizontal(), &ra.curve);
    let sb = motion_signals(&b.without_root_horizontal(), &rb.curve);
    println!("== correlation of the partners' signals at lags -10..10 frames (30 fps)");
    for (x, y) in sa.iter().zip(&sb) {
        let (u, v) = (high_passed(&x.values, 15), high_passed(&y.values, 15));
        let cells: Vec<String> = (-10..=10)
            .step_by(2)
            .map(|lag| format!("{lag}:{:+.2}", correlation(&u, &v, lag)))
            .collect();
        println!("{:10} {}", x.name, cells.join(" "));
    }
    println!(
        "\n== beats within 2 frames of the partner's, both tempi pinned (found: {:.1} / {:.1} BPM)",
        60.0 * ra.fps / ra.afpr,
        60.0 * rb.fps / rb.afpr
    );
    for (level, bpms) in [("180", 168..=192), ("90", 84..=96)] {
        let mut cells = Vec::new();
        let mut sum = 0.0;
        for bpm in bpms.clone() {
            let (fa, ba) = pinned_beats(&a, f64::from(bpm))?;
            let (fb, bb) = pinned_beats(&b, f64::from(bpm))?;
            let agree = agreement(&ba, &bb, 2);
            sum += agree;
            cells.push(format!("{bpm}:{:.0}%({fa:.0}/{fb:.0})", 100.0 * agree));
        }
        let n = bpms.count() as f64;
        println!(
            "level {level:>3}: mean {:.0} %  {}",
            100.0 * sum / n,
            cells.join(" ")
        );
    }
    Ok(())
}
