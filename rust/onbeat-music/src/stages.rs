//! The analysis stage by stage, for the benches only (`examples/music_bench.rs`): each
//! function is one stage of [`crate::ValidMusicParams::analyze`], called the same way,
//! so that its cost can be timed alone. Not a stable API.

use crate::onset;
use crate::params::ValidMusicParams;
use crate::tempo;

/// Decimation of rates above 32 kHz: (samples, new rate).
pub fn decimate(x: &[f32], rate: f64) -> (Vec<f32>, f64) {
    crate::decimate::decimate(x, rate)
}

/// STFT, power, mel bands and log of decimated audio: (frames x bands, bands).
pub fn log_mel(x: &[f32], rate: f64) -> (Vec<f32>, usize) {
    let (hop, window) = onset::framing(rate);
    let bank = onset::bank(rate, window);
    (onset::log_mel(x, hop, window, &bank), bank.len())
}

/// Spectral flux of a log-mel spectrogram: the onset envelope.
pub fn flux(logmel: &[f32], bands: usize) -> Vec<f64> {
    onset::flux(logmel, bands)
}

/// Broadband spectral flux (the median over the bands): the envelope the beats are
/// placed on.
pub fn broadband_flux(logmel: &[f32], bands: usize) -> Vec<f64> {
    onset::flux_median(logmel, bands)
}

/// Spectral flux across two frames (23 ms): the envelope the tempo is read from.
pub fn tempo_flux(logmel: &[f32], bands: usize) -> Vec<f64> {
    onset::flux_over(logmel, bands, onset::TEMPO_LAG)
}

/// Spectral flux of the bands below [`onset::LOW_HZ`]: the low envelope the beats are
/// checked against (`crate::syncopation`).
pub fn low_flux(logmel: &[f32], rate: f64) -> Vec<f64> {
    let (_, window) = onset::framing(rate);
    let bank = onset::bank(rate, window);
    onset::flux_low(logmel, bank.len(), onset::low_bands(&bank, rate, window))
}

/// The check of the beats against the low band: the beat frames, a quarter beat moved
/// when the low band says they sit a sixteenth off.
pub fn on_the_low_band(frames: Vec<usize>, low: &[f64], periods: &[f64]) -> Vec<usize> {
    crate::syncopation::on_the_low_band(frames, low, periods)
}

/// Global tempo from the 8 s tempogram: (BPM, candidates).
pub fn global_tempo(env: &[f64], fps: f64, params: &ValidMusicParams) -> (f64, Vec<(f64, f64)>) {
    tempo::global(env, fps, params)
}

/// Local tempo path (4 s tempogram + Viterbi) around `bpm`: the per-frame periods.
pub fn local_periods(env: &[f64], fps: f64, bpm: f64, params: &ValidMusicParams) -> Vec<f64> {
    let (lo, hi) = params.tempo_range();
    let (column_times, local_bpm) = tempo::local_path(env, fps, bpm, lo, hi);
    tempo::Tempo {
        bpm,
        candidates: Vec::new(),
        alternatives: Vec::new(),
        regrouped_from: None,
        column_times,
        local_bpm,
    }
    .periods(env.len(), fps)
}

/// The DP's local score (the broadband envelope smoothed per local period).
pub fn local_score(env: &[f64], periods: &[f64]) -> Vec<f64> {
    crate::track::local_score(env, periods)
}

/// The beat DP (onbeat-rhythm's) and the trimming: beat frames.
pub fn beats(local: &[f64], periods: &[f64], params: &ValidMusicParams) -> Vec<usize> {
    let frames = onbeat_rhythm::beats::track_local(local, periods, params.tightness());
    crate::track::trim(local, frames)
}
