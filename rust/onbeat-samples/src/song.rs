//! Music with exactly known beats, synthesized from sines and seeded noise: kick (a
//! falling sine), snare (noise + tone), hi-hat (differentiated noise), a bass line and
//! sustained chords. The beat times are the truth; every sound starts on its sample.
//!
//! The music crate's tests measure beat tracking on it, and the demo and the facade's and
//! command line's tests retime onto it: one synthesizer, so "a song with known beats"
//! means the same thing everywhere. [`song`] is the simple case (steady tempo, 4/4,
//! drums); [`render`] plays any beat times in any [`Style`]; [`write_wav`] writes 16-bit
//! PCM or float WAV.

use std::path::Path;

/// A seeded xorshift64* generator (same seed, same music).
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [-1, 1).
    fn uniform(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 40) as f32 / (1u64 << 23) as f32) - 1.0
    }
}

/// What to play.
#[derive(Clone, Debug)]
pub struct Style {
    pub meter: usize,
    /// Drums on (kick/snare/hat); off leaves bass and chords (a drumless waltz).
    pub drums: bool,
    /// Swing ratio of the hi-hat's off-beat eighths (0.5 straight, 0.667 triplet swing).
    pub swing: f64,
    /// White noise level relative to full scale (0 = none).
    pub noise: f32,
    /// Seconds of a quiet pad before the band comes in (no beats there).
    pub intro: f64,
}

/// Beat times of a tempo curve `bpm(t)` from `start` up to `end` seconds.
pub fn beats_from_tempo(start: f64, end: f64, bpm: impl Fn(f64) -> f64) -> Vec<f64> {
    let mut t = start;
    let mut out = Vec::new();
    while t < end {
        out.push(t);
        // Integrate the tempo over the beat (midpoint rule, two steps).
        let p1 = 60.0 / bpm(t);
        let p2 = 60.0 / bpm(t + 0.5 * p1);
        t += p2;
    }
    out
}

fn add(buf: &mut [f32], at: f64, rate: f64, sound: &[f32]) {
    let s = (at * rate).round() as usize;
    for (i, v) in sound.iter().enumerate() {
        if let Some(b) = buf.get_mut(s + i) {
            *b += v;
        }
    }
}

fn kick(rate: f64) -> Vec<f32> {
    let n = (0.3 * rate) as usize;
    let mut phase = 0.0f64;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let f = 45.0 + 90.0 * (-t / 0.03).exp();
            phase += 2.0 * std::f64::consts::PI * f / rate;
            (0.8 * phase.sin() * (-t / 0.15).exp()) as f32
        })
        .collect()
}

fn snare(rate: f64, rng: &mut Rng) -> Vec<f32> {
    let n = (0.25 * rate) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            (0.4 * rng.uniform() as f64 * (-t / 0.07).exp()
                + 0.3 * (2.0 * std::f64::consts::PI * 190.0 * t).sin() * (-t / 0.05).exp())
                as f32
        })
        .collect()
}

fn hat(rate: f64, rng: &mut Rng) -> Vec<f32> {
    let n = (0.08 * rate) as usize;
    let mut prev = 0.0f32;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let x = rng.uniform();
            let d = x - prev;
            prev = x;
            0.12 * d * (-t / 0.025).exp() as f32
        })
        .collect()
}

fn tone(rate: f64, freq: f64, len: f64, amp: f64, attack: f64, decay: f64) -> Vec<f32> {
    let n = (len * rate) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate;
            let env = (t / attack).min(1.0) * (-t / decay).exp() * ((len - t) / 0.01).min(1.0);
            let w = 2.0 * std::f64::consts::PI * freq * t;
            (amp * env * (w.sin() + 0.3 * (2.0 * w).sin())) as f32
        })
        .collect()
}

/// Render `beats` (the truth) in `style` at `rate` Hz; `len` seconds in all.
pub fn render(beats: &[f64], style: &Style, rate: u32, len: f64, seed: u64) -> Vec<f32> {
    let r = rate as f64;
    let mut buf = vec![0.0f32; (len * r) as usize];
    let mut rng = Rng::new(seed);
    let k = kick(r);
    let roots = [55.0, 43.65, 49.0, 41.2]; // A1 F1 G1 E1: a four-bar progression
    if style.intro > 0.0 {
        let pad = tone(r, 220.0, style.intro, 0.02, 1.0, 100.0);
        add(&mut buf, 0.0, r, &pad);
    }
    for (i, &b) in beats.iter().enumerate() {
        let pos = i % style.meter;
        let bar = i / style.meter;
        let next = beats
            .get(i + 1)
            .copied()
            .unwrap_or(b + (b - beats[i.max(1) - 1]).max(0.3));
        let period = next - b;
        let root = roots[bar % 4];
        if style.drums {
            if pos == 0 || (style.meter == 4 && pos == 2) {
                add(&mut buf, b, r, &k);
            }
            if (style.meter == 4 && pos % 2 == 1) || (style.meter == 3 && pos > 0) {
                let s = snare(r, &mut rng);
                add(&mut buf, b, r, &s);
            }
            let h = hat(r, &mut rng);
            add(&mut buf, b, r, &h);
            let h = hat(r, &mut rng);
            add(&mut buf, b + style.swing * period, r, &h);
        }
        // Bass: the root on every beat (an octave up on the off-beats of the bar).
        let f = if pos == 0 { root } else { root * 2.0 };
        let bass = tone(r, f * 2.0, 0.9 * period, 0.25, 0.004, 0.3);
        add(&mut buf, b, r, &bass);
        // Chords: a triad on the bar start, held for the bar; in a drumless piece the
        // chord is repeated (softer) on the other beats, as a waltz accompaniment is.
        if pos == 0 || !style.drums {
            let amp = if pos == 0 { 0.06 } else { 0.035 };
            for ratio in [4.0, 5.0, 6.0] {
                let c = tone(
                    r,
                    root * 2.0 * ratio,
                    0.95 * period * if style.drums { style.meter as f64 } else { 1.0 },
                    amp,
                    0.01,
                    0.8,
                );
                add(&mut buf, b, r, &c);
            }
        }
    }
    if style.noise > 0.0 {
        for v in &mut buf {
            *v += style.noise * rng.uniform();
        }
    }
    let peak = buf.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-9);
    for v in &mut buf {
        *v *= 0.8 / peak;
    }
    buf
}

/// A steady song: its samples (mono), rate and true beat times.
#[derive(Debug, Clone, PartialEq)]
pub struct Song {
    pub samples: Vec<f32>,
    pub rate: u32,
    /// The true beats, seconds: the first at `first_beat`, then every `60 / bpm` s.
    pub beat_times: Vec<f64>,
}

/// `seconds` of 4/4 drums, bass and chords at a steady `bpm` from `first_beat` s, at
/// `rate` Hz, the noise seeded by `seed`. Beats run to half a beat before the end (a last
/// beat cut off after a few milliseconds would be no beat a listener hears).
pub fn song(
    bpm: f64,
    seconds: f64,
    first_beat: f64,
    rate: u32,
    seed: u64,
) -> Result<Song, crate::SampleError> {
    use crate::error::check_range;
    check_range("bpm", bpm, 20.0, 400.0, "20..400 BPM")?;
    check_range("seconds", seconds, 1.0, 3600.0, "1..3600 s")?;
    check_range(
        "first_beat",
        first_beat,
        0.0,
        seconds - 1e-3,
        "a time inside the song, s",
    )?;
    check_range("rate", rate as f64, 8000.0, 192_000.0, "8000..192000 Hz")?;
    let period = 60.0 / bpm;
    let beat_times = beats_from_tempo(first_beat, seconds - 0.5 * period, |_| bpm);
    let style = Style {
        meter: 4,
        drums: true,
        swing: 0.5,
        noise: 0.0,
        intro: 0.0,
    };
    let samples = render(&beat_times, &style, rate, seconds, seed);
    Ok(Song {
        samples,
        rate,
        beat_times,
    })
}

/// Sample format of [`write_wav`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WavFormat {
    /// 16-bit PCM (samples clamped to [-1, 1]).
    Pcm16,
    /// 32-bit IEEE float.
    Float32,
}

/// Writes interleaved `channels`-channel samples as a WAV file.
pub fn write_wav(
    path: &Path,
    samples: &[f32],
    rate: u32,
    channels: u16,
    format: WavFormat,
) -> std::io::Result<()> {
    let (code, bits, data): (u16, u16, Vec<u8>) = match format {
        WavFormat::Pcm16 => (
            1,
            16,
            samples
                .iter()
                .flat_map(|s| ((s.clamp(-1.0, 1.0) * 32767.0).round() as i16).to_le_bytes())
                .collect(),
        ),
        WavFormat::Float32 => (
            3,
            32,
            samples.iter().flat_map(|s| s.to_le_bytes()).collect(),
        ),
    };
    let block = channels * bits / 8;
    let mut out = Vec::with_capacity(44 + data.len());
    out.extend_from_slice(b"RIFF");
    out.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"WAVEfmt ");
    out.extend_from_slice(&16u32.to_le_bytes());
    out.extend_from_slice(&code.to_le_bytes());
    out.extend_from_slice(&channels.to_le_bytes());
    out.extend_from_slice(&rate.to_le_bytes());
    out.extend_from_slice(&(rate * block as u32).to_le_bytes());
    out.extend_from_slice(&block.to_le_bytes());
    out.extend_from_slice(&bits.to_le_bytes());
    out.extend_from_slice(b"data");
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(&data);
    std::fs::write(path, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_song_has_its_beats_where_it_says_and_bad_values_are_named() {
        let s = song(120.0, 4.0, 0.25, 22050, 1).unwrap();
        assert_eq!(s.samples.len(), 4 * 22050);
        assert_eq!(s.beat_times.len(), 7, "{:?}", s.beat_times);
        for (k, t) in s.beat_times.iter().enumerate() {
            assert!((t - (0.25 + 0.5 * k as f64)).abs() < 1e-9);
            // Each beat starts a kick: the 5 ms after it are louder than the 5 ms before.
            let i = (t * 22050.0).round() as usize;
            let rms = |a: usize, b: usize| {
                (s.samples[a..b].iter().map(|v| v * v).sum::<f32>() / (b - a) as f32).sqrt()
            };
            assert!(
                rms(i, i + 110) > 2.0 * rms(i.saturating_sub(110), i),
                "beat {k}"
            );
        }
        assert_eq!(song(120.0, 4.0, 0.25, 22050, 1).unwrap(), s, "seeded");
        let e = song(f64::NAN, 4.0, 0.0, 22050, 1).unwrap_err().to_string();
        assert!(e.contains("bpm") && e.contains("BPM"), "{e}");
        assert!(song(120.0, 4.0, 5.0, 22050, 1).is_err());
    }
}
