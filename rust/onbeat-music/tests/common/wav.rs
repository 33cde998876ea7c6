//! A minimal WAV writer (16-bit PCM or 32-bit float), so the decoding tests know every
//! byte of what they decode.

use std::path::Path;

/// Write interleaved `channels`-channel samples as 16-bit PCM WAV.
pub fn write_pcm16(path: &Path, samples: &[f32], rate: u32, channels: u16) {
    let data: Vec<u8> = samples
        .iter()
        .flat_map(|s| ((s.clamp(-1.0, 1.0) * 32767.0).round() as i16).to_le_bytes())
        .collect();
    write(path, &data, rate, channels, 1, 16);
}

/// Write interleaved samples as 32-bit IEEE float WAV.
pub fn write_f32(path: &Path, samples: &[f32], rate: u32, channels: u16) {
    let data: Vec<u8> = samples.iter().flat_map(|s| s.to_le_bytes()).collect();
    write(path, &data, rate, channels, 3, 32);
}

fn write(path: &Path, data: &[u8], rate: u32, channels: u16, format: u16, bits: u16) {
    let block = channels * bits / 8;
    let mut out = Vec::with_capacity(44 + data.len());
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    out.extend_from_slice(&16u32.to_le_bytes());
    out.extend_from_slice(&format.to_le_bytes());
    out.extend_from_slice(&channels.to_le_bytes());
    out.extend_from_slice(&rate.to_le_bytes());
    out.extend_from_slice(&(rate * block as u32).to_le_bytes());
    out.extend_from_slice(&block.to_le_bytes());
    out.extend_from_slice(&bits.to_le_bytes());
    out.extend_from_slice(b"data");
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    std::fs::write(path, out).expect("write wav");
}
