//! onbeat-music's readers as fuzz targets: the beats-file parser in its four dialects
//! (plain lists, CSV, Audacity label tracks, `.beats` with beat-in-bar numbers) and the
//! audio decoder on generated and mutated WAV bytes.
//!
//! Why one target per beats dialect although one parser reads them all: each dialect
//! reaches other branches (header skipping, `\`-lines, the downbeat column), and the
//! figures per dialect show each was fed 10^6 inputs. The seeds are the real beat times
//! of `dances/beats.json` ($ONBEAT_DATA or `../shared/data`) written in each dialect.
//!
//! Accepted inputs are checked against what the readers promise (beats finite, >= 0 and
//! strictly increasing, downbeats among the beats; audio finite at a supported rate): a
//! broken promise panics, which the runner records as a finding.

use crate::mutate::random_number;
use crate::rng::Rng;
use std::sync::OnceLock;

/// Keywords the mutator inserts into beats files.
pub const BEATS_DICTIONARY: &[&str] = &[
    ",", ";", "\t", "#", "\\", "\u{feff}", "\"", "time", "beat", "label", "nan", "inf", "-1", "1",
    "2", "1.0", "0", "1e999", "\r\n", "\n",
];

/// A beats-file dialect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dialect {
    Plain,
    Csv,
    Audacity,
    Numbered,
}

/// The real beat lists (the dances' music), a few excerpts of each; empty when the
/// shared data is not there.
fn real_beats() -> &'static [Vec<f64>] {
    static BEATS: OnceLock<Vec<Vec<f64>>> = OnceLock::new();
    BEATS.get_or_init(|| {
        let Some(text) = crate::targets::read("dances/beats.json") else {
            return Vec::new();
        };
        let Ok(json) = serde_json::from_slice::<serde_json::Value>(&text) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        if let Some(clips) = json.as_object() {
            for clip in clips.values().take(4) {
                let Some(times) = clip["beat_times_s"].as_array() else {
                    continue;
                };
                let times: Vec<f64> = times.iter().filter_map(|t| t.as_f64()).collect();
                for n in [3, 12, 40] {
                    out.push(times.iter().copied().take(n).collect());
                }
            }
        }
        out
    })
}

/// Beat times: usually increasing at a plausible tempo, sometimes odd (equal, falling,
/// negative, huge).
fn beat_times(rng: &mut Rng) -> Vec<f64> {
    let n = if rng.one_in(100) {
        rng.range(500, 5000)
    } else {
        rng.range(0, 40)
    };
    let period = 60.0 / (40.0 + 200.0 * rng.unit());
    let mut t = rng.unit() * 2.0 - if rng.one_in(20) { 1.0 } else { 0.0 };
    (0..n)
        .map(|_| {
            let now = t;
            // One-off odd values (a huge one is not carried on: formatting 1e300 with
            // six decimals is slow and would dominate the run).
            match rng.below(40) {
                0 => return now - period,
                1 => return 1e300,
                2 => return now,
                _ => {}
            }
            t += period * (0.9 + 0.2 * rng.unit());
            now
        })
        .collect()
}

/// A time as text: fixed, short, exponent, or a broken number.
fn time_text(t: f64, rng: &mut Rng) -> String {
    match rng.below(40) {
        0 => String::from_utf8_lossy(&random_number(rng)).into_owned(),
        1 => format!("{t:e}"),
        2 => format!("{t}"),
        3 => format!("\"{t:.3}\""),
        _ => format!("{t:.6}"),
    }
}

/// Writes `times` in `dialect` (the generators' and the seeds' common form).
pub fn write_beats(times: &[f64], dialect: Dialect, rng: &mut Rng) -> Vec<u8> {
    let mut out = String::new();
    if rng.one_in(20) {
        out.push('\u{feff}');
    }
    if rng.one_in(4) {
        out.push_str("# beats\n");
    }
    let sep = if rng.one_in(3) { ";" } else { "," };
    let meter = rng.range(2, 4);
    match dialect {
        Dialect::Csv if !rng.one_in(4) => {
            out.push_str(&format!("time{sep}label\n"));
        }
        _ => {}
    }
    for (k, &t) in times.iter().enumerate() {
        let time = time_text(t, rng);
        match dialect {
            Dialect::Plain => out.push_str(&time),
            Dialect::Csv => out.push_str(&format!("{time}{sep}b{k}")),
            Dialect::Audacity => {
                out.push_str(&format!("{time}\t{time}\t{}", k % meter + 1));
                if rng.one_in(3) {
                    out.push_str("\n\\\t100.000000\t2000.000000");
                }
            }
            Dialect::Numbered => {
                let beat = if rng.one_in(30) {
                    String::from_utf8_lossy(&random_number(rng)).into_owned()
                } else {
                    (k % meter + 1).to_string()
                };
                out.push_str(&format!("{time} {beat}"));
            }
        }
        if rng.one_in(15) {
            out.push_str("  # note");
        }
        out.push('\n');
        if rng.one_in(25) {
            out.push('\n');
        }
    }
    out.into_bytes()
}

fn seeds(dialect: Dialect) -> Vec<Vec<u8>> {
    let mut rng = Rng::new(7);
    real_beats()
        .iter()
        .map(|times| write_beats(times, dialect, &mut rng))
        .collect()
}

pub fn plain_seeds() -> Vec<Vec<u8>> {
    seeds(Dialect::Plain)
}
pub fn csv_seeds() -> Vec<Vec<u8>> {
    seeds(Dialect::Csv)
}
pub fn audacity_seeds() -> Vec<Vec<u8>> {
    seeds(Dialect::Audacity)
}
pub fn numbered_seeds() -> Vec<Vec<u8>> {
    seeds(Dialect::Numbered)
}

pub fn generate_plain(rng: &mut Rng) -> Vec<u8> {
    write_beats(&beat_times(rng), Dialect::Plain, rng)
}
pub fn generate_csv(rng: &mut Rng) -> Vec<u8> {
    write_beats(&beat_times(rng), Dialect::Csv, rng)
}
pub fn generate_audacity(rng: &mut Rng) -> Vec<u8> {
    write_beats(&beat_times(rng), Dialect::Audacity, rng)
}
pub fn generate_numbered(rng: &mut Rng) -> Vec<u8> {
    write_beats(&beat_times(rng), Dialect::Numbered, rng)
}

/// `parse_beats` on the input (non-UTF-8 is an I/O error before the parser, as in
/// `read_beats_file`), its promises checked on success.
pub fn call_beats(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    match onbeat_music::parse_beats(text, "fuzz.txt") {
        Ok(b) => {
            assert!(b.beat_times.len() >= 2, "fewer than 2 beats accepted");
            assert!(
                b.beat_times.iter().all(|t| t.is_finite() && *t >= 0.0),
                "a beat time is negative or not finite"
            );
            assert!(
                b.beat_times.windows(2).all(|w| w[0] < w[1]),
                "beat times not strictly increasing"
            );
            assert!(
                b.downbeat_times
                    .iter()
                    .all(|d| b.beat_times.binary_search_by(|t| t.total_cmp(d)).is_ok()),
                "a downbeat is not a beat"
            );
            true
        }
        Err(e) => {
            std::hint::black_box(e.to_string());
            false
        }
    }
}

/// Largest sample data a generated WAV carries (bounds the time of one decode).
const MAX_WAV_DATA: usize = 48 << 10;

fn push_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn push_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// A WAV file: PCM 8/16/24/32-bit, IEEE float 32/64 or WAVE_FORMAT_EXTENSIBLE, 1-8
/// channels, common and odd rates, a sine with occasional non-finite float samples,
/// optional extra chunks, header sizes usually right and sometimes lying.
pub fn wav(rng: &mut Rng) -> Vec<u8> {
    let (format, bits): (u16, u16) = match rng.below(8) {
        0 => (1, 8),
        1 | 2 => (1, 16),
        3 => (1, 24),
        4 => (1, 32),
        5 => (3, 32),
        6 => (3, 64),
        _ => (0xFFFE, *rng.pick(&[16u16, 24, 32])),
    };
    let channels = if rng.one_in(20) {
        rng.range(0, 40) as u16
    } else {
        rng.range(1, 2) as u16
    };
    let rate: u32 = if rng.one_in(20) {
        *rng.pick(&[0, 1, 999, 768_001, u32::MAX, 7])
    } else {
        *rng.pick(&[8000, 11025, 16000, 22050, 44100, 48000, 96000])
    };
    let block = (channels as usize * bits as usize / 8).max(1);
    let frames = rng.range(0, MAX_WAV_DATA / block);
    let mut data = Vec::with_capacity(frames * block);
    let freq = 50.0 + 2000.0 * rng.unit();
    for i in 0..frames {
        let v = (i as f64 * freq / rate.max(1) as f64 * std::f64::consts::TAU).sin() * 0.5;
        for _ in 0..channels.max(1) {
            match (format, bits) {
                (3, 32) => {
                    let v = if rng.one_in(5000) { f32::NAN } else { v as f32 };
                    data.extend_from_slice(&v.to_le_bytes());
                }
                (3, _) => {
                    let v = if rng.one_in(5000) { f64::INFINITY } else { v };
                    data.extend_from_slice(&v.to_le_bytes());
                }
                (_, 8) => data.push(((v + 1.0) * 127.5) as u8),
                (_, 16) => data.extend_from_slice(&((v * 32767.0) as i16).to_le_bytes()),
                (_, 24) => data.extend_from_slice(&((v * 8_388_607.0) as i32).to_le_bytes()[..3]),
                _ => data.extend_from_slice(&((v * 2_147_483_647.0) as i32).to_le_bytes()),
            }
        }
    }
    data.truncate(MAX_WAV_DATA);
    let mut fmt = Vec::new();
    push_u16(&mut fmt, format);
    push_u16(&mut fmt, channels);
    push_u32(&mut fmt, rate);
    push_u32(&mut fmt, rate.wrapping_mul(block as u32));
    push_u16(&mut fmt, block as u16);
    push_u16(&mut fmt, bits);
    if format == 0xFFFE {
        push_u16(&mut fmt, 22);
        push_u16(&mut fmt, bits);
        push_u32(&mut fmt, if channels == 1 { 4 } else { 3 });
        // KSDATAFORMAT_SUBTYPE_PCM (or IEEE float, 3).
        push_u32(&mut fmt, if rng.one_in(4) { 3 } else { 1 });
        fmt.extend_from_slice(&[
            0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71,
        ]);
    }
    let lie = |n: usize, rng: &mut Rng| -> u32 {
        if rng.one_in(15) {
            *rng.pick(&[0, 1, u32::MAX, u32::MAX - 7, 0x7FFF_FFFF, n as u32 * 2])
        } else {
            n as u32
        }
    };
    let mut body = b"WAVE".to_vec();
    body.extend_from_slice(b"fmt ");
    let n = lie(fmt.len(), rng);
    push_u32(&mut body, n);
    body.extend_from_slice(&fmt);
    if rng.one_in(4) {
        let text = b"INFOISFT\x06\x00\x00\x00onbeat";
        body.extend_from_slice(b"LIST");
        push_u32(&mut body, text.len() as u32);
        body.extend_from_slice(text);
    }
    body.extend_from_slice(b"data");
    let n = lie(data.len(), rng);
    push_u32(&mut body, n);
    body.extend_from_slice(&data);
    let mut out = b"RIFF".to_vec();
    let n = lie(body.len(), rng);
    push_u32(&mut out, n);
    out.extend_from_slice(&body);
    out
}

/// Two generated WAVs of each common layout, as the seeds of the WAV target (there is
/// no music in the shared data: its songs are copyrighted).
pub fn wav_seeds() -> Vec<Vec<u8>> {
    let mut rng = Rng::new(11);
    (0..16).map(|_| wav(&mut rng)).collect()
}

/// The decoder on the input as a `.wav` file, its promises checked on success.
pub fn call_wav(data: &[u8]) -> bool {
    match onbeat_music::decode_audio_bytes(data.to_vec(), Some("wav"), "fuzz.wav") {
        Ok(a) => {
            assert!(
                (1000..=768_000).contains(&a.rate),
                "audio accepted at {} Hz",
                a.rate
            );
            assert!(
                a.samples.iter().all(|v| v.is_finite()),
                "a non-finite sample accepted"
            );
            true
        }
        Err(e) => {
            std::hint::black_box(e.to_string());
            false
        }
    }
}
