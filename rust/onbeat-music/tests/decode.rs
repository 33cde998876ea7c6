//! Decoding of each format against known frame counts. WAV files are written here byte
//! by byte; FLAC, OGG/Vorbis, Opus and MP3 are encoded from them with Debian's `flac`,
//! `oggenc` (vorbis-tools), `opusenc` (opus-tools, libopus's reference encoder) and
//! `lame` when installed (scripts/install-music-tools), and
//! skipped with a message where they are not.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use onbeat_music::read_audio;

/// A 1.5 s stereo test signal: a 440 Hz tone left, 660 Hz right.
fn stereo(rate: u32) -> Vec<f32> {
    let n = (1.5 * rate as f64) as usize;
    (0..n)
        .flat_map(|i| {
            let t = i as f64 / rate as f64;
            [
                (0.5 * (2.0 * std::f64::consts::PI * 440.0 * t).sin()) as f32,
                (0.25 * (2.0 * std::f64::consts::PI * 660.0 * t).sin()) as f32,
            ]
        })
        .collect()
}

fn encode(tool: &str, args: &[&str], out: &Path) -> Option<PathBuf> {
    match Command::new(tool).args(args).output() {
        Ok(o) if o.status.success() && out.exists() => Some(out.to_path_buf()),
        Ok(o) => panic!("{tool} failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(_) => {
            eprintln!("SKIPPED: `{tool}` is not installed (scripts/install-music-tools)");
            None
        }
    }
}

/// The test signal at `rate` as 16-bit stereo `a.wav` in a fresh scratch directory for
/// `test`, then `tool` run with `args` (`WAV` and `OUT` standing for the two paths) to
/// make `a.EXT`: `(wav, encoded)`, or `None` when the tool is not installed.
fn encoded(
    test: &str,
    rate: u32,
    tool: &str,
    ext: &str,
    args: &[&str],
) -> Option<(PathBuf, PathBuf)> {
    let dir = common::scratch(test);
    let wav = dir.join("a.wav");
    common::wav::write_pcm16(&wav, &stereo(rate), rate, 2);
    let out = dir.join(format!("a.{ext}"));
    let args: Vec<&str> = args
        .iter()
        .map(|&a| match a {
            "WAV" => wav.to_str().unwrap(),
            "OUT" => out.to_str().unwrap(),
            a => a,
        })
        .collect();
    let f = encode(tool, &args, &out)?;
    Some((wav, f))
}

#[test]
fn wav_pcm16_stereo_is_mixed_down_with_exact_frames() {
    let dir = common::scratch("wav16");
    let rate = 44100;
    let s = stereo(rate);
    let path = dir.join("a.wav");
    common::wav::write_pcm16(&path, &s, rate, 2);
    let a = read_audio(&path).unwrap();
    assert_eq!(a.rate, rate);
    assert_eq!(a.channels, 2);
    assert_eq!(a.samples.len(), s.len() / 2);
    // The mixdown is the mean of the channels (to 16-bit precision).
    for (i, m) in a.samples.iter().enumerate().step_by(997) {
        let want = 0.5 * (s[2 * i] + s[2 * i + 1]);
        assert!((m - want).abs() < 1e-4, "frame {i}: {m} vs {want}");
    }
}

#[test]
fn wav_float_mono_at_an_odd_rate() {
    let dir = common::scratch("wavf");
    let rate = 11025;
    let s: Vec<f32> = stereo(rate).iter().step_by(2).cloned().collect();
    let path = dir.join("a.WAV");
    common::wav::write_f32(&path, &s, rate, 1);
    let a = read_audio(&path).unwrap();
    assert_eq!((a.rate, a.channels, a.samples.len()), (rate, 1, s.len()));
    assert_eq!(a.samples, s);
}

#[test]
fn flac_has_the_frames_of_its_source() {
    let Some((wav, f)) = encoded(
        "flac",
        48000,
        "flac",
        "flac",
        &["-s", "-f", "-o", "OUT", "WAV"],
    ) else {
        return;
    };
    let a = read_audio(&f).unwrap();
    let w = read_audio(&wav).unwrap();
    assert_eq!((a.rate, a.channels), (48000, 2));
    assert_eq!(a.samples.len(), 72000);
    // Lossless: the same samples.
    assert_eq!(a.samples, w.samples);
}

#[test]
fn ogg_vorbis_has_the_frames_of_its_source() {
    let args = ["-Q", "-q", "4", "-o", "OUT", "WAV"];
    let Some((_, f)) = encoded("ogg", 44100, "oggenc", "ogg", &args) else {
        return;
    };
    let a = read_audio(&f).unwrap();
    assert_eq!((a.rate, a.channels), (44100, 2));
    assert_eq!(a.samples.len(), 66150);
}

/// Opus decodes at 48 kHz whatever the source's rate, with the encoder's pre-skip
/// dropped: the same length as the source, and the same signal (lossy, so compared by
/// correlation) in either container extension.
#[test]
fn ogg_opus_has_the_frames_and_the_signal_of_its_source() {
    let args = ["--quiet", "--bitrate", "96", "WAV", "OUT"];
    let Some((wav, f)) = encoded("opus", 48000, "opusenc", "opus", &args) else {
        return;
    };
    let w = read_audio(&wav).unwrap();
    let as_ogg = f.with_extension("ogg");
    std::fs::copy(&f, &as_ogg).unwrap();
    for path in [&f, &as_ogg] {
        let a = read_audio(path).unwrap();
        assert_eq!((a.rate, a.channels), (48000, 2));
        assert_eq!(a.samples.len(), 72000, "{}", path.display());
        let dot = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(a, b)| (a * b) as f64).sum::<f64>();
        let corr = dot(&a.samples, &w.samples)
            / (dot(&a.samples, &a.samples) * dot(&w.samples, &w.samples)).sqrt();
        assert!(corr > 0.99, "{}: correlation {corr:.4}", path.display());
    }
}

/// A damaged Opus file (bytes overwritten after its headers, or cut short) decodes what
/// it can or fails naming the file: never a panic.
#[test]
fn a_damaged_opus_file_fails_by_name_or_decodes_what_it_can() {
    let args = ["--quiet", "WAV", "OUT"];
    let Some((_, f)) = encoded("opus-bad", 48000, "opusenc", "opus", &args) else {
        return;
    };
    let good = std::fs::read(&f).unwrap();
    for (k, step) in [7usize, 31, 97, 401].into_iter().enumerate() {
        let mut bad = good.clone();
        for i in (300..bad.len()).step_by(step) {
            bad[i] ^= 0x5a;
        }
        let cut = good[..good.len() * (k + 1) / 5].to_vec();
        for (what, bytes) in [("overwritten", bad), ("cut", cut)] {
            match onbeat_music::decode_audio_bytes(bytes, Some("opus"), "bad.opus") {
                Ok(a) => assert!(a.samples.iter().all(|v| v.is_finite()), "{what} {step}"),
                Err(e) => assert!(e.to_string().contains("bad.opus"), "{what} {step}: {e}"),
            }
        }
    }
}

/// A 44.1 kHz source comes back at 48 kHz, Opus's only rate here, as long as it was.
#[test]
fn ogg_opus_from_another_rate_keeps_its_duration() {
    let args = ["--quiet", "WAV", "OUT"];
    let Some((_, f)) = encoded("opus44", 44100, "opusenc", "opus", &args) else {
        return;
    };
    let a = read_audio(&f).unwrap();
    assert_eq!(a.rate, 48000);
    assert!((a.seconds() - 1.5).abs() < 0.002, "{} s", a.seconds());
}

#[test]
fn mp3_decodes_with_the_feature_and_is_refused_clearly_without() {
    let args = ["--quiet", "-b", "128", "WAV", "OUT"];
    let Some((_, f)) = encoded("mp3", 44100, "lame", "mp3", &args) else {
        return;
    };
    let r = read_audio(&f);
    if cfg!(feature = "mp3") {
        let a = r.unwrap();
        assert_eq!((a.rate, a.channels), (44100, 2));
        // LAME's gapless header lets the decoder trim the encoder delay and padding.
        assert_eq!(a.samples.len(), 66150);
    } else {
        let e = r.unwrap_err().to_string();
        assert!(e.contains("a.mp3") && e.contains("mp3"), "{e}");
    }
}

/// MP3 and Vorbis are decoded in pieces on the cores, each piece's decoder warmed up on
/// the packets before it: the samples must equal the one-thread decoding's to the bit,
/// for any number of pieces.
#[test]
fn lossy_streams_decode_to_the_same_bits_on_one_thread_and_several() {
    let mut cases = vec![("ogg", "oggenc", vec!["-Q", "-q", "4", "-o", "OUT", "WAV"])];
    if cfg!(feature = "mp3") {
        cases.push(("mp3", "lame", vec!["--quiet", "-b", "64", "WAV", "OUT"]));
    }
    for (ext, tool, args) in cases {
        let Some((_, f)) = encoded(&format!("pieces-{ext}"), 44100, tool, ext, &args) else {
            continue;
        };
        let bytes = std::fs::read(&f).unwrap();
        let one =
            onbeat_music::decode::decode_audio_bytes_on(bytes.clone(), Some(ext), ext, 1).unwrap();
        // (LAME resamples 64 kbit/s stereo to 24 kHz: the duration, not the count.)
        assert!(one.seconds() > 1.45, "{ext}: {} s", one.seconds());
        for threads in [2, 3, 7] {
            let many =
                onbeat_music::decode::decode_audio_bytes_on(bytes.clone(), Some(ext), ext, threads)
                    .unwrap();
            assert_eq!(
                one.samples.len(),
                many.samples.len(),
                "{ext}, {threads} threads"
            );
            let differ = one
                .samples
                .iter()
                .zip(&many.samples)
                .position(|(a, b)| a.to_bits() != b.to_bits());
            assert_eq!(
                differ, None,
                "{ext}, {threads} threads: first differing sample"
            );
            assert_eq!((one.rate, one.channels), (many.rate, many.channels));
        }
    }
}

/// `samples` (interleaved, `channels`) as 16-bit big-endian PCM in an AIFF file: the FORM
/// container, a COMM chunk (the rate as an 80-bit extended float) and an SSND chunk.
fn write_aiff16(path: &Path, samples: &[f32], rate: u32, channels: u16) {
    let frames = samples.len() as u32 / channels as u32;
    // 80-bit IEEE extended: sign and 15-bit exponent (bias 16383), 64-bit mantissa with
    // its integer bit explicit.
    let exp = 31 - rate.leading_zeros();
    let mut rate80 = [0u8; 10];
    rate80[..2].copy_from_slice(&((16383 + exp) as u16).to_be_bytes());
    rate80[2..].copy_from_slice(&((rate as u64) << (63 - exp)).to_be_bytes());
    let mut comm = Vec::new();
    comm.extend_from_slice(&channels.to_be_bytes());
    comm.extend_from_slice(&frames.to_be_bytes());
    comm.extend_from_slice(&16u16.to_be_bytes());
    comm.extend_from_slice(&rate80);
    let mut ssnd = vec![0u8; 8]; // offset, block size
    for s in samples {
        let v = (s.clamp(-1.0, 1.0) * 32767.0).round() as i16;
        ssnd.extend_from_slice(&v.to_be_bytes());
    }
    let mut body = b"AIFF".to_vec();
    for (id, chunk) in [(b"COMM", &comm), (b"SSND", &ssnd)] {
        body.extend_from_slice(id);
        body.extend_from_slice(&(chunk.len() as u32).to_be_bytes());
        body.extend_from_slice(chunk);
    }
    let mut file = b"FORM".to_vec();
    file.extend_from_slice(&(body.len() as u32).to_be_bytes());
    file.extend_from_slice(&body);
    std::fs::write(path, file).unwrap();
}

/// AIFF (the studio's other PCM container) gives the WAV's samples.
#[test]
fn aiff_gives_the_samples_of_the_same_wav() {
    let dir = common::scratch("aiff");
    let rate = 48000;
    let s = stereo(rate);
    let (wav, aiff) = (dir.join("a.wav"), dir.join("a.aiff"));
    common::wav::write_pcm16(&wav, &s, rate, 2);
    write_aiff16(&aiff, &s, rate, 2);
    let (a, w) = (read_audio(&aiff).unwrap(), read_audio(&wav).unwrap());
    assert_eq!((a.rate, a.channels), (48000, 2));
    assert_eq!(a.samples.len(), 72000);
    assert_eq!(a.samples, w.samples);
}

/// Audio this build does not decode (AAC in M4A, WebM, WMA, ...) is still music: refused by
/// name with the formats that are read, not taken for a motion or a beats file.
#[test]
fn other_audio_formats_are_refused_with_the_formats_that_are_read() {
    let dir = common::scratch("m4a");
    for ext in ["m4a", "webm", "WMA"] {
        let path = dir.join(format!("song.{ext}"));
        std::fs::write(&path, b"not decoded").unwrap();
        assert!(onbeat_music::is_music_path(&path), "{ext} is a sound file");
        let e = read_audio(&path).unwrap_err().to_string();
        assert!(e.contains(&format!("song.{ext}")), "{e}");
        assert!(e.contains("wav, wave, aif, aiff, flac, ogg"), "{e}");
    }
    assert!(!onbeat_music::is_music_path(Path::new("walk.bvh")));
    assert!(onbeat_music::music_extensions().contains(&"aiff"));
    assert!(onbeat_music::music_extensions().contains(&"opus"));
    assert_eq!(
        onbeat_music::music_extensions().contains(&"mp3"),
        cfg!(feature = "mp3")
    );
}
