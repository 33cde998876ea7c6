//! Every bad input gives a clear error naming the file (or parameter, or line) and the
//! reason; none panics.

mod common;

use onbeat_music::{read_audio, read_beats_file, Audio, BpmGrid, MusicError, MusicParams};

fn params() -> onbeat_music::ValidMusicParams {
    MusicParams::new().check().unwrap()
}

#[test]
fn a_missing_file_is_named() {
    let e = read_audio(std::path::Path::new("/no/such/song.flac")).unwrap_err();
    assert!(matches!(e, MusicError::Unreadable { .. }), "{e:?}");
    assert!(e.to_string().contains("/no/such/song.flac"), "{e}");
}

#[test]
fn a_text_file_called_wav_is_unsupported() {
    let dir = common::scratch("notaudio");
    let p = dir.join("notes.wav");
    std::fs::write(&p, "these are not samples\n".repeat(100)).unwrap();
    let e = read_audio(&p).unwrap_err();
    assert!(matches!(e, MusicError::Unsupported { .. }), "{e:?}");
    assert!(e.to_string().contains("notes.wav"), "{e}");
}

#[test]
fn an_empty_file_is_unsupported() {
    let dir = common::scratch("empty");
    let p = dir.join("empty.ogg");
    std::fs::write(&p, b"").unwrap();
    let e = read_audio(&p).unwrap_err();
    assert!(e.to_string().contains("empty.ogg"), "{e}");
}

#[test]
fn a_truncated_wav_decodes_what_is_there() {
    let dir = common::scratch("trunc");
    let p = dir.join("t.wav");
    let s: Vec<f32> = (0..44100)
        .map(|i| ((i as f32) * 0.01).sin() * 0.5)
        .collect();
    common::wav::write_pcm16(&p, &s, 44100, 1);
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    match read_audio(&p) {
        Ok(a) => assert!(a.samples.len() < 44100 && a.samples.len() > 20000),
        Err(e) => assert!(e.to_string().contains("t.wav"), "{e}"),
    }
}

#[test]
fn silence_gives_no_beats_with_a_message() {
    let a = Audio::from_mono(vec![0.0; 22050 * 10], 22050).unwrap();
    let e = params().analyze(&a).unwrap_err();
    assert!(matches!(e, MusicError::Silent { .. }), "{e:?}");
    assert!(e.to_string().contains("silent"), "{e}");
}

#[test]
fn a_constant_tone_without_onsets_gives_no_beats() {
    let a = Audio::from_mono(
        (0..22050 * 8)
            .map(|i| (0.3 * (i as f64 * 0.05).sin()) as f32)
            .collect(),
        22050,
    )
    .unwrap();
    let e = params().analyze(&a).unwrap_err();
    // Not silent (the tone is loud), but without onsets: no rhythm, said so.
    assert!(matches!(e, MusicError::NoRhythm { .. }), "{e:?}");
    assert!(e.to_string().contains("no rhythm"), "{e}");
}

#[test]
fn a_too_short_clip_is_refused() {
    let a = Audio::from_mono(vec![0.1; 22050], 22050).unwrap();
    let e = params().analyze(&a).unwrap_err();
    assert!(matches!(e, MusicError::TooShort { .. }), "{e:?}");
    assert!(e.to_string().contains("1.00 s"), "{e}");
}

#[test]
fn nan_samples_and_bad_rates_are_refused() {
    let mut s = vec![0.0f32; 1000];
    s[500] = f32::NAN;
    let e = Audio::from_mono(s, 22050).unwrap_err();
    assert!(e.to_string().contains("sample 500"), "{e}");
    let e = Audio::from_mono(vec![0.0; 10], 0).unwrap_err();
    assert!(e.to_string().contains("sample rate 0"), "{e}");
}

#[test]
fn bad_parameters_are_named() {
    let e = MusicParams::new()
        .tempo_range(0.0, 100.0)
        .check()
        .unwrap_err();
    assert!(e.to_string().contains("tempo_range"), "{e}");
}

#[test]
fn beats_file_errors_name_the_file_and_line() {
    let dir = common::scratch("beatsfile");
    let p = dir.join("b.beats");
    std::fs::write(&p, "0.5 1\n1.0 2\n0.9 3\n").unwrap();
    let e = read_beats_file(&p).unwrap_err();
    assert!(
        e.to_string().contains("b.beats") && e.to_string().contains("line 3"),
        "{e}"
    );
    let e = read_beats_file(&dir.join("missing.txt")).unwrap_err();
    assert!(e.to_string().contains("missing.txt"), "{e}");
}

#[test]
fn a_bad_grid_is_refused() {
    assert!(BpmGrid::new(-5.0, 0.0)
        .unwrap_err()
        .to_string()
        .contains("-5 BPM"));
}
