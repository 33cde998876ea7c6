//! WAV writing for the tests (onbeat-samples' writer), panicking on failure.

use std::path::Path;

use onbeat_samples::song::{write_wav, WavFormat};

/// Write interleaved `channels`-channel samples as 16-bit PCM WAV.
pub fn write_pcm16(path: &Path, samples: &[f32], rate: u32, channels: u16) {
    write_wav(path, samples, rate, channels, WavFormat::Pcm16).expect("write wav");
}

/// Write interleaved samples as 32-bit IEEE float WAV.
pub fn write_f32(path: &Path, samples: &[f32], rate: u32, channels: u16) {
    write_wav(path, samples, rate, channels, WavFormat::Float32).expect("write wav");
}
