//! A dance given with its music (`--music`), from outside: the music's beats decide
//! level and phase, the dance's own beats are reported beside them with their offsets,
//! and bad combinations fail with a message. The dance is the procedural dancer, whose
//! beats are known, the music a synthesized song or a beats file.

use std::path::{Path, PathBuf};

mod common;

use common::{fails, floats, json, p, succeeds};

fn scratch(test: &str) -> PathBuf {
    common::scratch("onbeat-dance-music-cli", test)
}

fn dancer(dir: &Path, bpm: &str, seconds: &str) -> PathBuf {
    let path = dir.join(format!("dancer{bpm}.bvh"));
    succeeds(&[
        "sample",
        "dancer",
        "--bpm",
        bpm,
        "--seconds",
        seconds,
        "-o",
        p(&path),
    ]);
    path
}

/// A beats file of `n` beats `period` apart from `first`.
fn beats_file(dir: &Path, name: &str, first: f64, period: f64, n: usize) -> (PathBuf, Vec<f64>) {
    let times: Vec<f64> = (0..n).map(|i| first + i as f64 * period).collect();
    let path = dir.join(name);
    let text: Vec<String> = times.iter().map(|t| format!("{t:.6}")).collect();
    std::fs::write(&path, text.join("\n")).unwrap();
    (path, times)
}

fn beats_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["beats"];
    all.extend_from_slice(args);
    all.push("--json");
    json(&succeeds(&all))
}

/// The music's beats inside the dance are the beats; the dance's own beats (what
/// `beats DANCE` gives alone) are in the check, with their offsets and level.
#[test]
fn the_music_decides_and_the_dance_is_checked_against_it() {
    let dir = scratch("decides");
    let dance = dancer(&dir, "120", "12");
    let alone = beats_json(&[p(&dance)]);
    // Music at 2/3 of the dance's tempo (80 BPM), first beat at 0.3 s, longer than
    // the dance: the beats used are the music's inside the dance's 12 s.
    let (song, times) = beats_file(&dir, "song80.txt", 0.3, 0.75, 24);
    let r = beats_json(&[p(&dance), "--music", p(&song)]);
    let used = floats(&r["beat_times"]);
    let inside: Vec<f64> = times.iter().copied().filter(|t| *t <= 12.0).collect();
    assert_eq!(used.len(), inside.len());
    for (u, t) in used.iter().zip(&inside) {
        assert!((u - t).abs() < 1e-9, "{u} against {t}");
    }
    assert!((r["tempo_bpm"].as_f64().unwrap() - 80.0).abs() < 0.5);
    let check = &r["music_check"];
    assert_eq!(check["decided_by"], "music");
    assert_eq!(
        floats(&check["motion_beat_times"]),
        floats(&alone["beat_times"])
    );
    let ratio = check["tempo_ratio"].as_f64().unwrap();
    assert!((ratio - 1.5).abs() < 0.05, "ratio {ratio}");
    assert_eq!(check["level"], "none");
    assert_eq!(
        check["offsets"].as_array().unwrap().len(),
        check["motion_beat_times"].as_array().unwrap().len()
    );
    // Every offset is the distance to the nearest music beat: at most half a period.
    assert!(floats(&check["offsets"])
        .iter()
        .all(|o| o.abs() <= 0.375 + 1e-9));
}

/// Music at the dance's own tempo, on its own beats: the beat level, every motion beat
/// within the window, F near 1; shifted by --music-offset, the used beats move with it.
#[test]
fn music_on_the_dances_beats_checks_at_the_beat_level_and_offset_shifts_it() {
    let dir = scratch("level");
    let dance = dancer(&dir, "100", "12");
    let alone = beats_json(&[p(&dance)]);
    let own = floats(&alone["beat_times"]);
    let period = 0.6;
    let first = own[0] - period * (own[0] / period).floor();
    let n = (12.0 / period) as usize + 1;
    let (song, _) = beats_file(&dir, "song100.txt", first, period, n);
    let r = beats_json(&[p(&dance), "--music", p(&song)]);
    let check = &r["music_check"];
    assert_eq!(check["level"], "beat");
    let f = check["f_measure"].as_f64().unwrap();
    assert!(f >= 0.9, "F {f}: {check}");
    let median = check["median_offset"].as_f64().unwrap();
    assert!(median.abs() <= 0.035, "median offset {median}");

    let shifted = beats_json(&[p(&dance), "--music", p(&song), "--music-offset", "0.2"]);
    let a = floats(&r["beat_times"]);
    let b = floats(&shifted["beat_times"]);
    assert!(
        (b[0] - (a[0] + 0.2)).abs() < 1e-9,
        "{} against {}",
        b[0],
        a[0]
    );
    assert_eq!(shifted["music_check"]["offset"].as_f64(), Some(0.2));
}

/// `transfer DANCE TARGET --music SONG` puts the target on the music's beats and writes
/// the check in the report.
#[test]
fn transfer_with_the_dances_music_matches_against_the_music() {
    let dir = scratch("transfer");
    let dance = dancer(&dir, "120", "10");
    let (song, times) = beats_file(&dir, "song90.txt", 0.4, 60.0 / 90.0, 16);
    let walk = dir.join("walk.bvh");
    succeeds(&["sample", "walker", "--seconds", "6", "-o", p(&walk)]);
    let out = dir.join("out.bvh");
    let r = json(&succeeds(&[
        "transfer",
        p(&dance),
        p(&walk),
        "--music",
        p(&song),
        "-o",
        p(&out),
        "--json",
    ]));
    assert_eq!(r["kind"], "motion");
    assert_eq!(r["music_check"]["decided_by"], "music");
    let fps = r["fps"].as_f64().unwrap();
    for m in r["matches"].as_array().unwrap() {
        let beat = m[1].as_f64().unwrap() / fps;
        assert!(
            times.iter().any(|t| (t - beat).abs() <= 0.5 / fps + 1e-9),
            "matched beat at {beat} s is not a music beat"
        );
    }
    // Without --music the report says null.
    let plain = json(&succeeds(&[
        "transfer",
        p(&dance),
        p(&walk),
        "-o",
        p(&out),
        "--json",
    ]));
    assert!(plain["music_check"].is_null());
}

#[test]
fn music_for_a_source_that_is_not_a_dance_fails_by_name() {
    let dir = scratch("bad");
    let (song, _) = beats_file(&dir, "song.txt", 0.0, 0.5, 8);
    let err = fails(&["beats", p(&song), "--music", p(&song)]);
    assert!(err.contains("--music") && err.contains("song.txt"), "{err}");
    let err = fails(&["beats", "--bpm", "120", "--music", p(&song)]);
    assert!(err.contains("--music"), "{err}");
    // Music whose beats all fall after the dance.
    let dance = dancer(&dir, "120", "6");
    let (late, _) = beats_file(&dir, "late.txt", 10.0, 0.5, 8);
    let err = fails(&["beats", p(&dance), "--music", p(&late)]);
    assert!(
        err.contains("late.txt") && err.contains("inside the dance"),
        "{err}"
    );
    let err = fails(&[
        "beats",
        p(&dance),
        "--music",
        p(&song),
        "--music-offset",
        "inf",
    ]);
    assert!(err.contains("music-offset"), "{err}");
}

/// With its music, the level offered instead is the music's: the other levels of the
/// song's tempo (90 BPM), not of the dance's (120), and the range of each takes it.
#[test]
fn the_other_levels_offered_are_the_musics() {
    let dir = scratch("levels");
    let dance = dancer(&dir, "120", "12");
    let song = dir.join("song90.wav");
    succeeds(&[
        "sample",
        "song",
        "--bpm",
        "90",
        "--seconds",
        "16",
        "-o",
        p(&song),
    ]);
    let r = beats_json(&[p(&dance), "--music", p(&song)]);
    let music = r["tempo_bpm"].as_f64().unwrap();
    assert!((music - 90.0).abs() < 2.0, "{music}");
    let alts = r["level_evidence"]["alternatives"].as_array().unwrap();
    assert!(!alts.is_empty(), "{r:?}");
    for a in alts {
        let bpm = a["bpm"].as_f64().unwrap();
        let ratio = bpm / music;
        let relation = a["relation"].as_str().unwrap();
        let want = match relation {
            "double" => 2.0,
            "half" => 0.5,
            "triple" => 3.0,
            "third" => 1.0 / 3.0,
            "3/2" => 1.5,
            "2/3" => 2.0 / 3.0,
            "4/3" => 4.0 / 3.0,
            "3/4" => 0.75,
            other => panic!("relation {other}"),
        };
        assert!(
            (ratio / want - 1.0).abs() < 0.05,
            "{relation}: {bpm} against {music}"
        );
    }
    let half = alts.iter().find(|a| a["relation"] == "half").expect("half");
    let range = floats(&half["tempo_range"]);
    let arg = format!("{:.1}:{:.1}", range[0], range[1]);
    let taken = beats_json(&[p(&dance), "--music", p(&song), "--tempo-range", &arg]);
    let bpm = taken["tempo_bpm"].as_f64().unwrap();
    assert!((bpm / 45.0 - 1.0).abs() < 0.04, "{bpm}");
}
