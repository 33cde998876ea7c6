//! Music, beats files and BPM grids as the rhythm source, from outside: the built binary
//! on a song it synthesizes itself (`onbeat sample song`, exactly known beats), good
//! inputs and bad ones.

use std::path::{Path, PathBuf};

mod common;

use common::{fails, floats, json, p, succeeds};

fn scratch(test: &str) -> PathBuf {
    common::scratch("onbeat-music-cli", test)
}

fn ints(v: &serde_json::Value) -> Vec<i64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_i64().unwrap())
        .collect()
}

/// A 120 BPM song of `seconds` and its true beats (read back from the beats file the
/// sample command writes beside it).
fn song(dir: &Path, bpm: &str, seconds: &str) -> (PathBuf, PathBuf, Vec<f64>) {
    let wav = dir.join(format!("song{bpm}.wav"));
    let truth = dir.join(format!("song{bpm}.txt"));
    succeeds(&[
        "sample",
        "song",
        "--bpm",
        bpm,
        "--seconds",
        seconds,
        "-o",
        p(&wav),
        "--beats-file",
        p(&truth),
    ]);
    let times = std::fs::read_to_string(&truth)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.trim().parse::<f64>().unwrap())
        .collect();
    (wav, truth, times)
}

fn walker(dir: &Path, seconds: &str) -> PathBuf {
    let path = dir.join(format!("walker{seconds}.bvh"));
    succeeds(&["sample", "walker", "--seconds", seconds, "-o", p(&path)]);
    path
}

/// Re-finds the feature points on `out` (same weights) and returns, per match of the
/// report, the distance in analysis frames from its beat to the nearest one.
fn hits(out: &Path, report: &serde_json::Value) -> Vec<i64> {
    let again = json(&succeeds(&[
        "features",
        p(out),
        "--preset",
        "walk",
        "--json",
    ]));
    let points = ints(&again["points"]);
    report["matches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let beat = m[1].as_i64().unwrap();
            points.iter().map(|q| (q - beat).abs()).min().unwrap()
        })
        .collect()
}

/// The check: `onbeat transfer SONG TARGET` puts the re-found feature points of
/// the output within one analysis frame of the song's beats, and the beats it matched
/// against are the song's true ones.
#[test]
fn a_walk_retimed_to_a_song_lands_on_its_beats() {
    let dir = scratch("song");
    let (wav, _, truth) = song(&dir, "120", "16");
    let w = walker(&dir, "8");
    let out = dir.join("walk-song.bvh");
    let r = json(&succeeds(&[
        "transfer",
        p(&wav),
        p(&w),
        "--preset",
        "walk",
        "-o",
        p(&out),
        "--json",
    ]));
    assert_eq!(r["kind"], "music");
    assert!(
        (r["tempo_bpm"].as_f64().unwrap() - 120.0).abs() < 2.0,
        "{}",
        r["tempo_bpm"]
    );
    let found = floats(&r["beat_times"]);
    // Every true beat found within 70 ms (the F-measure window), none invented.
    let near = |t: f64, set: &[f64]| set.iter().any(|s| (s - t).abs() <= 0.07);
    let recall = truth.iter().filter(|t| near(**t, &found)).count() as f64 / truth.len() as f64;
    let precision = found.iter().filter(|t| near(**t, &truth)).count() as f64 / found.len() as f64;
    assert!(
        recall >= 0.95 && precision >= 0.95,
        "recall {recall}, precision {precision}"
    );
    // The analysis-frame beats are the beat times rounded at 30 fps.
    let fps = r["fps"].as_f64().unwrap();
    let source_beats = ints(&r["source_beats"]);
    for (b, t) in source_beats.iter().zip(&found) {
        assert_eq!(*b, (t * fps).round() as i64);
    }
    let d = hits(&out, &r);
    let within = d.iter().filter(|x| **x <= 1).count() as f64 / d.len() as f64;
    eprintln!(
        "walker onto a 120 BPM song: {} matches, {:.0} % within 1 frame, offsets {d:?}",
        d.len(),
        100.0 * within
    );
    assert!(d.len() >= 8, "{} matches", d.len());
    assert!(
        within >= 0.9,
        "{:.2} of the hits within 1 frame: {d:?}",
        within
    );
    // Every matched beat is a true beat.
    for m in r["matches"].as_array().unwrap() {
        let beat = m[1].as_f64().unwrap() / fps;
        assert!(
            near(beat, &truth),
            "matched beat at {beat} s is no true beat"
        );
    }
}

/// The same song's beats as a beats file, as a grid and halved: each gives `kind`
/// "beats", lands on its own beats, and `--beat-every 2` / `--nudge` move them as said.
#[test]
fn beats_files_grids_and_the_beat_edits() {
    let dir = scratch("grid");
    let (_, truth_file, truth) = song(&dir, "100", "8");
    let w = walker(&dir, "6");
    let out = dir.join("o.bvh");
    let r = json(&succeeds(&[
        "transfer",
        p(&truth_file),
        p(&w),
        "-o",
        p(&out),
        "--json",
    ]));
    assert_eq!(r["kind"], "beats");
    assert_eq!(floats(&r["beat_times"]), truth);
    assert!((r["tempo_bpm"].as_f64().unwrap() - 100.0).abs() < 1e-3);
    let d = hits(&out, &r);
    assert!(
        d.iter().filter(|x| **x <= 1).count() as f64 >= 0.9 * d.len() as f64,
        "{d:?}"
    );

    let g = json(&succeeds(&[
        "transfer",
        "--bpm",
        "90",
        "--offset",
        "0.2",
        p(&w),
        "-o",
        p(&out),
        "--json",
        "--beat-every",
        "2",
        "--nudge",
        "0.1",
    ]));
    assert_eq!(g["kind"], "beats");
    let times = floats(&g["beat_times"]);
    for (k, t) in times.iter().enumerate() {
        assert!(
            (t - (0.3 + k as f64 * 4.0 / 3.0)).abs() < 1e-9,
            "beat {k} at {t}"
        );
    }
    assert!((g["tempo_bpm"].as_f64().unwrap() - 45.0).abs() < 1e-6);
    // The grid spans the output (a grid has no end: `--length source` is the target's
    // length), its beats clipped to it, one period apart.
    let end = g["output_seconds"].as_f64().unwrap();
    assert!(times.last().unwrap() <= &(end + 1e-9));
    assert!(times.last().unwrap() + 4.0 / 3.0 > end);
    let beats = ints(&g["beats"]);
    assert!(beats.len() >= g["matches"].as_array().unwrap().len() && beats.len() >= 3);
    for w in beats.windows(2) {
        assert!((w[1] - w[0] - 40).abs() <= 1, "{beats:?}");
    }

    let b = json(&succeeds(&[
        "beats",
        p(&truth_file),
        "--nudge=-0.05",
        "--json",
    ]));
    assert_eq!(b["kind"], "beats");
    let shifted = floats(&b["beat_times"]);
    assert!((shifted[0] - (truth[0] - 0.05)).abs() < 1e-9);
    let g = json(&succeeds(&[
        "beats",
        "--bpm",
        "120",
        "--seconds",
        "4",
        "--json",
    ]));
    assert_eq!(
        floats(&g["beat_times"]),
        vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
    );
}

/// Motion sources get `kind` and `beat_times` too.
#[test]
fn motion_sources_report_kind_and_beat_times() {
    let dir = scratch("motion");
    let d = dir.join("dancer.bvh");
    succeeds(&["sample", "dancer", "--seconds", "10", "-o", p(&d)]);
    let b = json(&succeeds(&["beats", p(&d), "--json"]));
    assert_eq!(b["kind"], "motion");
    let frames = ints(&b["beats"]);
    let times = floats(&b["beat_times"]);
    assert_eq!(frames.len(), times.len());
    for (f, t) in frames.iter().zip(&times) {
        assert!((*f as f64 / 30.0 - t).abs() < 1e-12);
    }
    let half = json(&succeeds(&["beats", p(&d), "--beat-every", "2", "--json"]));
    assert_eq!(
        ints(&half["beats"]),
        frames.iter().step_by(2).copied().collect::<Vec<_>>()
    );
}

#[test]
fn bad_music_and_beats_inputs_are_named() {
    let dir = scratch("bad");
    let w = walker(&dir, "4");
    let out = dir.join("o.bvh");
    let bad_wav = dir.join("noise.wav");
    std::fs::write(&bad_wav, b"RIFF1234WAVEnot really").unwrap();
    let err = fails(&["transfer", p(&bad_wav), p(&w), "-o", p(&out)]);
    assert!(err.contains("noise.wav"), "{err}");
    let err = fails(&["beats", p(&dir.join("missing.flac"))]);
    assert!(err.contains("missing.flac"), "{err}");
    // A sound in a format the binary does not decode is named as a sound, with the
    // formats it reads (Opus, and MP3: the CLI turns its decoder on), as the source and
    // as a dance's music; never taken for a motion or a beats file.
    let m4a = dir.join("song.m4a");
    std::fs::write(&m4a, b"....ftypM4A ").unwrap();
    for args in [
        vec!["beats", p(&m4a)],
        vec!["beats", p(&w), "--music", p(&m4a)],
    ] {
        let err = fails(&args);
        assert!(
            err.contains("song.m4a") && err.contains("flac, ogg, oga, opus, mp3"),
            "{err}"
        );
    }
    let empty = dir.join("empty.txt");
    std::fs::write(&empty, "# nothing here\n").unwrap();
    let err = fails(&["transfer", p(&empty), p(&w), "-o", p(&out)]);
    assert!(
        err.contains("empty.txt") && err.contains("0 beat(s)"),
        "{err}"
    );
    let broken = dir.join("broken.beats");
    std::fs::write(&broken, "0.5\n1.0\nhello\n").unwrap();
    let err = fails(&["transfer", p(&broken), p(&w), "-o", p(&out)]);
    assert!(
        err.contains("broken.beats") && err.contains("line 3"),
        "{err}"
    );
    let silent = dir.join("silent.wav");
    let (_, _, _) = song(&dir, "120", "4");
    // A silent WAV: a real file of zeros.
    let mut bytes = std::fs::read(dir.join("song120.wav")).unwrap();
    for b in bytes.iter_mut().skip(44) {
        *b = 0;
    }
    std::fs::write(&silent, bytes).unwrap();
    let err = fails(&["transfer", p(&silent), p(&w), "-o", p(&out)]);
    assert!(
        err.contains("silent.wav") && err.contains("silent"),
        "{err}"
    );
    let err = fails(&["transfer", "--bpm", "0", p(&w), "-o", p(&out)]);
    assert!(err.contains("BPM"), "{err}");
    let err = fails(&["transfer", "--bpm", "120", p(&w), p(&w), "-o", p(&out)]);
    assert!(err.contains("bpm"), "{err}");
    let err = fails(&["transfer", p(&w), "-o", p(&out)]);
    assert!(err.contains("SOURCE"), "{err}");
    let err = fails(&[
        "transfer",
        "--bpm",
        "120",
        p(&w),
        "-o",
        p(&out),
        "--beat-every",
        "0",
    ]);
    assert!(err.contains("beat-every"), "{err}");
}
