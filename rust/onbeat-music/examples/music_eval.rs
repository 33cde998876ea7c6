//! Beat-tracking scores of onbeat-music on the whole development set: the synthesized
//! clips and (when fluidsynth is installed) the MIDI renders ("r-") and the dance styles
//! ("g-", `tests/common/genres.rs`; "x-": its styles known to fail), with F (+-70 ms), CMLt,
//! AMLt, the mean signed offset of the matched beats, the tempo and the meter.
//!
//! `cargo run --release -p onbeat-music --example music_eval [OUT_DIR]`: OUT_DIR (if
//! given) keeps the renders and a `truth/NAME.txt` per clip for the librosa comparison
//! (scripts/music-measure).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::time::Instant;

use onbeat_music::{Audio, MusicParams};
use onbeat_rhythm::evaluate;

fn main() {
    let out: Option<PathBuf> = std::env::args().nth(1).map(PathBuf::from);
    let dir = out.clone().unwrap_or_else(|| common::scratch("eval"));
    std::fs::create_dir_all(dir.join("truth")).unwrap();
    let follow = std::env::var("ONBEAT_FOLLOW")
        .map(|v| v != "0")
        .unwrap_or(true);
    let params = MusicParams::new().follow_tempo(follow).check().unwrap();
    println!(
        "{:<16} {:>6} {:>6} {:>6} {:>8} {:>7} {:>7} {:>5}",
        "clip", "F", "CMLt", "AMLt", "off ms", "bpm", "true", "meter"
    );
    let mut rows = Vec::new();
    let mut analysis_s = 0.0;
    let mut audio_s = 0.0;
    for c in common::set::all() {
        let truth = c.beats.clone();
        let audio = Audio::from_mono(c.samples, c.rate).unwrap();
        if out.is_some() {
            common::wav::write_pcm16(
                &dir.join(format!("{}.wav", c.name)),
                &audio.samples,
                c.rate,
                1,
            );
        }
        let t0 = Instant::now();
        let r = params.analyze(&audio).unwrap();
        analysis_s += t0.elapsed().as_secs_f64();
        audio_s += audio.seconds();
        rows.push((c.name.to_string(), truth, r, c.meter));
    }
    match common::renders::unavailable() {
        Some(why) => println!("renders skipped: {why}"),
        None => {
            let renders = common::renders::all().into_iter().map(|p| ("r", p));
            let styles = common::genres::all().into_iter().map(|p| ("g", p));
            let limits = common::genres::known_limits().into_iter().map(|p| ("x", p));
            for (group, p) in renders.chain(styles).chain(limits) {
                let wav = common::renders::render(&p, &dir, 44100).expect("render");
                let audio = onbeat_music::read_audio(&wav).unwrap();
                let t0 = Instant::now();
                let r = params.analyze(&audio).unwrap();
                analysis_s += t0.elapsed().as_secs_f64();
                audio_s += audio.seconds();
                rows.push((format!("{group}-{}", p.name), p.beats.clone(), r, p.meter));
            }
        }
    }
    let mut sum = (0.0, 0.0, 0.0, 0.0);
    for (name, truth, r, meter) in &rows {
        let s = evaluate::score(&r.beat_times, truth);
        let true_bpm = 60.0 * (truth.len() - 1) as f64 / (truth[truth.len() - 1] - truth[0]);
        println!(
            "{:<16} {:>6.3} {:>6.3} {:>6.3} {:>8.1} {:>7.1} {:>7.1} {:>5}",
            name,
            s.f,
            s.cmlt,
            s.amlt,
            1000.0 * s.mean_offset,
            r.tempo_bpm,
            true_bpm,
            format!(
                "{}/{}",
                r.meter.map(|m| m.to_string()).unwrap_or("-".into()),
                meter
            )
        );
        sum.0 += s.f;
        sum.1 += s.cmlt;
        sum.2 += s.amlt;
        sum.3 += s.mean_offset;
        let text: String = truth.iter().map(|t| format!("{t:.6}\n")).collect();
        std::fs::write(
            dir.join("truth").join(format!("{}.txt", truth_name(name))),
            text,
        )
        .unwrap();
        let est: String = r.beat_times.iter().map(|t| format!("{t:.6}\n")).collect();
        std::fs::write(
            dir.join("truth")
                .join(format!("{}.onbeat.txt", truth_name(name))),
            est,
        )
        .unwrap();
    }
    let n = rows.len() as f64;
    println!(
        "{:<16} {:>6.3} {:>6.3} {:>6.3} {:>8.1}",
        "mean",
        sum.0 / n,
        sum.1 / n,
        sum.2 / n,
        1000.0 * sum.3 / n
    );
    println!(
        "analysis (no decoding): {:.3} s for {:.0} s of audio = {:.0}x real time",
        analysis_s,
        audio_s,
        audio_s / analysis_s
    );
}

/// The clip's file name: the group prefix of a render ("r-") or a style ("g-") dropped.
fn truth_name(name: &str) -> &str {
    name.strip_prefix("r-")
        .or_else(|| name.strip_prefix("g-"))
        .unwrap_or(name)
}
