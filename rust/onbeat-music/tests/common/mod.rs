//! Test music with exactly known beats (synthesized and rendered) and helpers.
#![allow(dead_code)]

pub mod genres;
pub mod midi;
pub mod renders;
pub mod set;
pub mod synth;
pub mod wav;

use std::path::PathBuf;

/// A fresh scratch directory under the target dir for one test.
pub fn scratch(name: &str) -> PathBuf {
    let base = std::env::var_os("CARGO_TARGET_TMPDIR")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let d = base.join(format!("onbeat-music-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

pub use onbeat_testdata::cpu_seconds;

/// The examples' song: `seconds` of 118 BPM (beats from 0.5 s to half a second before
/// the end) in 4/4 with drums and swing 0.5, `noise` as given, rendered at `rate` with
/// seed 9.
pub fn song(rate: u32, seconds: f64, noise: f32) -> onbeat_music::Audio {
    let beats = synth::beats_from_tempo(0.5, seconds - 0.5, |_| 118.0);
    let st = synth::Style {
        meter: 4,
        drums: true,
        swing: 0.5,
        noise,
        intro: 0.0,
    };
    onbeat_music::Audio::from_mono(synth::render(&beats, &st, rate, seconds, 9), rate)
        .expect("a rendered song is valid audio")
}

/// Mean CPU seconds of the process per run of `f`, over `reps` runs: the examples'
/// timing loop.
pub fn cpu_per_run<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let c0 = cpu_seconds();
    for _ in 0..reps {
        std::hint::black_box(f());
    }
    (cpu_seconds() - c0) / reps as f64
}
