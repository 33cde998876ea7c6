//! Time of each analysis stage on a synthesized 3.5-minute song (no decoding):
//! `cargo run --release -p onbeat-music --example stages`.

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use onbeat_music::{tempo, MusicParams, OnsetEnvelope};

fn main() {
    let rate: u32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(44100);
    let len = 210.0;
    let audio = common::song(rate, len, 0.0);
    let p = MusicParams::new().check().unwrap();
    let reps = 5;
    let w0 = Instant::now();
    let cpu = common::cpu_per_run(reps, || p.analyze(&audio).unwrap());
    let wall = w0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "whole analysis of {len} s at {rate} Hz: {cpu:.3} s CPU ({:.0}x real time), {wall:.3} s wall ({:.0}x)",
        len / cpu,
        len / wall
    );
    let onset_cpu = common::cpu_per_run(reps, || OnsetEnvelope::of(&audio));
    let env = OnsetEnvelope::of(&audio);
    let tempo_cpu = common::cpu_per_run(reps, || tempo::estimate(&env.values, env.fps, &p));
    println!(
        "CPU per stage: onset envelope {onset_cpu:.3} s, tempo {tempo_cpu:.3} s, the rest {:.3} s",
        cpu - onset_cpu - tempo_cpu
    );
    for _ in 0..1 {
        let t0 = Instant::now();
        let env = OnsetEnvelope::of(&audio);
        let t1 = Instant::now();
        let tp = tempo::estimate(&env.values, env.fps, &p);
        let t2 = Instant::now();
        let r = p.analyze(&audio).unwrap();
        let t3 = Instant::now();
        println!(
            "onset {:.3} s, tempo {:.3} s, whole analysis {:.3} s ({:.0}x real time); {} beats, {:.1} BPM",
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            (t3 - t2).as_secs_f64(),
            len / (t3 - t2).as_secs_f64(),
            r.beat_times.len(),
            tp.bpm
        );
    }
}
