//! Rhythm of every dance clip in `../shared/data/cmu`: tempo, AFPR, the tempo candidates
//! and their scores, and the time of `extract` on the longest clip.
//!
//! `cargo run --release -p onbeat-rhythm --example dances`

use std::time::Instant;

use onbeat_motion::JointPositions;
use onbeat_rhythm::RhythmParams;
use onbeat_testdata::{cmu, ANALYSIS_FPS};

fn main() {
    let params = RhythmParams::new();
    println!(
        "{:13} {:>6} {:>8} {:>7} {:>8} {:>7} {:>5}  tempo candidates (BPM:salience*prior)",
        "clip", "frames", "P", "BPM", "AFPR", "BPM", "beats"
    );
    let mut longest: Option<(String, JointPositions)> = None;
    let mut salsa: Vec<Vec<usize>> = Vec::new();
    for &(name, file) in cmu::DANCES {
        let pos = match cmu::positions(file, ANALYSIS_FPS) {
            Ok(p) => p,
            Err(e) => {
                println!("{name:13} cannot load: {e}");
                continue;
            }
        };
        match params.extract(&pos) {
            Ok(r) => {
                let cands: Vec<String> = r
                    .tempo_candidates
                    .iter()
                    .take(5)
                    .map(|c| format!("{:.0}:{:.2}*{:.2}", c.bpm, c.salience, c.prior))
                    .collect();
                println!(
                    "{name:13} {:>6} {:>8.2} {:>7.1} {:>8.2} {:>7.1} {:>5}  {}",
                    r.frames,
                    r.period,
                    r.tempo_bpm,
                    r.afpr,
                    60.0 * r.fps / r.afpr,
                    r.beats.len(),
                    cands.join("  ")
                );
            }
            Err(e) => println!("{name:13} {e}"),
        }
        if name.starts_with("salsa") {
            if let Ok(r) = params.extract(&pos) {
                salsa.push(r.beats);
            }
        }
        if longest
            .as_ref()
            .is_none_or(|(_, l)| l.frames() < pos.frames())
        {
            longest = Some((name.to_string(), pos));
        }
    }
    if let [a, b] = salsa.as_slice() {
        let near = |x: &[usize], y: &[usize]| {
            x.iter()
                .filter(|&&u| y.iter().any(|&v| u.abs_diff(v) <= 2))
                .count() as f64
                / x.len().max(1) as f64
        };
        println!(
            "salsa partners: {:.0} % of 60_10's beats within 2 frames of 61_10's, {:.0} % the other way",
            100.0 * near(a, b),
            100.0 * near(b, a)
        );
    }
    if let Some((name, pos)) = longest {
        let runs = 20;
        let start = Instant::now();
        for _ in 0..runs {
            let _ = params.extract(&pos);
        }
        let ms = start.elapsed().as_secs_f64() * 1e3 / runs as f64;
        println!(
            "extract on the longest dance ({name}, {} frames at {} fps): {ms:.2} ms per call (mean of {runs})",
            pos.frames(),
            pos.fps
        );
    }
}
