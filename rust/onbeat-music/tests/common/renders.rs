//! Realistic test music: MIDI written here, rendered by Debian's `fluidsynth` with the
//! General MIDI soundfont `timgm6mb-soundfont`. Four pieces (pop, swing, a waltz without
//! drums, a ballad with rubato) and two with tempo changes (accelerando, ritardando);
//! each comes with its exact beat times from its tempo map.
//!
//! When fluidsynth or the soundfont is missing, [`render`] returns `None` and the caller
//! prints why and skips (scripts/install-music-tools installs both with apt-get).

use std::path::{Path, PathBuf};
use std::process::Command;

use super::midi::{Song, TPB};

pub const SOUNDFONTS: &[&str] = &[
    "/usr/share/sounds/sf2/TimGM6mb.sf2",
    "/usr/share/sounds/sf2/FluidR3_GM.sf2",
];

/// A MIDI piece with its truth.
pub struct Piece {
    pub name: &'static str,
    pub song: Song,
    pub beats: Vec<f64>,
    pub meter: usize,
    pub bpm: f64,
}

const DRUMS: u8 = 9;

/// Tempo per beat `k` of `n` beats, written as one tempo event per beat.
fn tempo_map(song: &mut Song, n: u32, bpm: impl Fn(u32) -> f64) {
    for k in 0..n {
        song.tempo(k * TPB, bpm(k));
    }
}

const E8: u32 = TPB / 2;

pub fn pop() -> Piece {
    let n = 56; // 14 bars at 110 BPM: 30.5 s
    let mut s = Song::new();
    tempo_map(&mut s, n, |_| 110.0);
    s.program(0, 0);
    s.program(1, 33);
    let roots = [57u8, 53, 48, 55]; // A F C G
    for k in 0..n {
        let t = k * TPB;
        let pos = k % 4;
        let root = roots[((k / 4) % 4) as usize];
        if pos == 0 || pos == 2 {
            s.note(DRUMS, t, E8, 36, 110);
        }
        if pos % 2 == 1 {
            s.note(DRUMS, t, E8, 38, 100);
        }
        s.note(DRUMS, t, E8 / 2, 42, 70);
        s.note(DRUMS, t + E8, E8 / 2, 42, 55);
        s.note(1, t, TPB - 40, root - 24, 95);
        if pos % 2 == 0 {
            for d in [0u8, 4, 7] {
                s.note(0, t, 2 * TPB - 40, root + d, 70);
            }
        }
    }
    piece("pop", s, n, 4, 110.0)
}

pub fn swing() -> Piece {
    let n = 48; // 12 bars at 96 BPM: 30 s
    let mut s = Song::new();
    tempo_map(&mut s, n, |_| 96.0);
    s.program(0, 0);
    s.program(1, 32);
    let walk = [45u8, 48, 50, 52, 53, 52, 50, 48];
    for k in 0..n {
        let t = k * TPB;
        let pos = k % 4;
        s.note(DRUMS, t, E8, 51, 90); // ride on the beat
        s.note(DRUMS, t + 2 * TPB / 3, TPB / 6, 51, 60); // swung eighth
        if pos % 2 == 1 {
            s.note(DRUMS, t, E8, 44, 80); // pedal hi-hat on 2 and 4
            for d in [0u8, 3, 7, 10] {
                s.note(0, t, TPB / 3, 60 + d, 65); // comping on 2 and 4
            }
        }
        if pos == 0 {
            s.note(DRUMS, t, E8, 36, 60);
        }
        s.note(1, t, TPB - 60, walk[(k % 8) as usize] - 12, 100);
    }
    piece("swing", s, n, 4, 96.0)
}

pub fn waltz() -> Piece {
    let n = 42; // 14 bars at 84 BPM: 30 s
    let mut s = Song::new();
    tempo_map(&mut s, n, |_| 84.0);
    s.program(0, 0);
    s.program(1, 48);
    let roots = [50u8, 55, 57, 50]; // D G A D
    for k in 0..n {
        let t = k * TPB;
        let pos = k % 3;
        let root = roots[((k / 3) % 4) as usize];
        if pos == 0 {
            s.note(0, t, TPB - 40, root - 12, 100);
            s.note(1, t, 3 * TPB - 40, root + 12, 70);
        } else {
            for d in [4u8, 7, 12] {
                s.note(0, t, TPB / 2, root + d, 72);
            }
        }
    }
    piece("waltz", s, n, 3, 84.0)
}

/// A piano ballad around 72 BPM: the tempo breathes +-8 % over two bars and slows to
/// 58 BPM over the last four bars.
pub fn ballad() -> Piece {
    let n = 40;
    let mut s = Song::new();
    let bpm = |k: u32| {
        let breathe = 72.0 * (1.0 + 0.08 * (2.0 * std::f64::consts::PI * k as f64 / 8.0).sin());
        if k + 16 >= n {
            let u = (k + 16 - n) as f64 / 16.0;
            breathe * (1.0 - u) + 58.0 * u
        } else {
            breathe
        }
    };
    tempo_map(&mut s, n, bpm);
    s.program(0, 0);
    let roots = [48u8, 45, 41, 43]; // C Am F G
    for k in 0..n {
        let t = k * TPB;
        let root = roots[((k / 4) % 4) as usize];
        if k % 4 == 0 {
            s.note(0, t, 4 * TPB - 40, root - 12, 90);
        }
        // Arpeggio in eighths, the beat's note accented.
        let arp = [0u8, 7, 12, 16, 12, 7, 4, 7];
        s.note(0, t, E8, root + arp[((k % 4) * 2) as usize], 85);
        s.note(0, t + E8, E8, root + arp[((k % 4) * 2 + 1) as usize], 55);
    }
    piece("ballad", s, n, 4, 72.0)
}

/// Drums and bass with the tempo changing linearly per beat from `from` to `to` BPM.
pub fn ramp(name: &'static str, from: f64, to: f64) -> Piece {
    let n = 64;
    let mut s = Song::new();
    tempo_map(&mut s, n, |k| {
        from + (to - from) * k as f64 / (n - 1) as f64
    });
    s.program(1, 33);
    for k in 0..n {
        let t = k * TPB;
        let pos = k % 4;
        if pos == 0 || pos == 2 {
            s.note(DRUMS, t, E8, 36, 110);
        } else {
            s.note(DRUMS, t, E8, 38, 100);
        }
        s.note(DRUMS, t + E8, E8 / 2, 42, 60);
        s.note(1, t, TPB - 40, 33 + [0u8, 0, 7, 5][pos as usize], 95);
    }
    piece(name, s, n, 4, 0.5 * (from + to))
}

fn piece(name: &'static str, song: Song, n: u32, meter: usize, bpm: f64) -> Piece {
    let beats = song.beat_times(n);
    Piece {
        name,
        song,
        beats,
        meter,
        bpm,
    }
}

/// The renders used by the tests and the measurement example.
pub fn all() -> Vec<Piece> {
    vec![
        pop(),
        swing(),
        waltz(),
        ballad(),
        ramp("accelerando", 90.0, 130.0),
        ramp("ritardando", 132.0, 96.0),
    ]
}

/// Why renders are impossible here, or `None` when fluidsynth and a soundfont exist.
pub fn unavailable() -> Option<String> {
    if Command::new("fluidsynth")
        .arg("--version")
        .output()
        .is_err()
    {
        return Some("fluidsynth is not installed (scripts/install-music-tools)".into());
    }
    if soundfont().is_none() {
        return Some(format!(
            "no General MIDI soundfont at {SOUNDFONTS:?} (apt-get install timgm6mb-soundfont)"
        ));
    }
    None
}

/// A fresh scratch directory `name` for a test's renders, or `None` (the test then
/// skips, and `SKIPPED what: why` is printed) where renders are impossible here.
pub fn scratch_or_skip(what: &str, name: &str) -> Option<PathBuf> {
    if let Some(why) = unavailable() {
        eprintln!("SKIPPED {what}: {why}");
        return None;
    }
    Some(super::scratch(name))
}

fn soundfont() -> Option<&'static str> {
    SOUNDFONTS.iter().copied().find(|p| Path::new(p).exists())
}

/// Render `piece` to a WAV file in `dir` at `rate` Hz; `None` when impossible.
pub fn render(piece: &Piece, dir: &Path, rate: u32) -> Option<PathBuf> {
    let sf = soundfont()?;
    let mid = dir.join(format!("{}.mid", piece.name));
    let wav = dir.join(format!("{}.wav", piece.name));
    piece.song.write(&mid);
    let out = Command::new("fluidsynth")
        .args(["-ni", "-q", "-g", "0.6", "-r", &rate.to_string(), "-F"])
        .arg(&wav)
        .arg(sf)
        .arg(&mid)
        .output()
        .ok()?;
    if !out.status.success() || !wav.exists() {
        eprintln!(
            "fluidsynth failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    Some(wav)
}
