//! Does the rhythm of a dance depend on things that are not the dance? (issue 11,
//! session 16; README.md, "Session 16".)
//!
//! 1. Each real dance is analysed as given and after a change that leaves its rhythm as
//!    it is: its units (metres instead of centimetres), its heading (turned 40 degrees
//!    about the up axis), its handedness (mirrored), its start (the first 1.5 s cut
//!    off), its end (the last quarter cut off) and its analysis rate (24 and 60 fps
//!    instead of 30). For each change the table gives the tempo found over the tempo
//!    found as given (`!` past 4 %), the share of the beats (in the span both cover,
//!    less a second at either end) within 67 ms of a beat found as given, and after the
//!    slash the share within 67 ms of the midpoint between two of them (half a beat
//!    off). A method that holds on dances it has never seen has to hold here first.
//! 2. The ballroom dances in windows of 30 s (`INVARIANCE_WINDOW_S`) every quarter
//!    window: the reference period P and the tempo of the tracked beats of each window
//!    against the music's (`!` past 4 %): a larger sample of the level decision than the
//!    twelve whole clips, and how much it depends on the span analysed.
//!
//! `cargo run --release -p onbeat-rhythm --example invariance` (about 15 s)

use onbeat_motion::JointPositions;
use onbeat_rhythm::RhythmParams;
use onbeat_testdata::variants::{cut, mirrored, scaled, turned, windows};
use onbeat_testdata::{cmu, dances, ANALYSIS_FPS};

/// The clip's beats in seconds and its tempo (BPM, from the tracked beats).
fn beats(pos: &JointPositions) -> Result<(f64, Vec<f64>), String> {
    let r = RhythmParams::new()
        .extract(pos)
        .map_err(|e| e.to_string())?;
    let s = r.beats.iter().map(|&b| b as f64 / r.fps).collect();
    Ok((60.0 * r.fps / r.afpr, s))
}

/// Share of `beats` inside `[lo, hi]` with a beat of `reference` within `tol` seconds.
fn agreeing(beats: &[f64], reference: &[f64], lo: f64, hi: f64, tol: f64) -> f64 {
    let inside: Vec<f64> = beats
        .iter()
        .copied()
        .filter(|&b| b >= lo && b <= hi)
        .collect();
    if inside.is_empty() {
        return 0.0;
    }
    let hits = inside
        .iter()
        .filter(|&&b| reference.iter().any(|&r| (r - b).abs() <= tol))
        .count();
    hits as f64 / inside.len() as f64
}

/// One change of a clip: its positions, and the time of its frame 0 in the original.
type Variant = (JointPositions, f64);

fn variants(
    name: &str,
    at: &dyn Fn(f64) -> Result<JointPositions, String>,
) -> Result<Vec<(&'static str, Variant)>, String> {
    let pos = at(ANALYSIS_FPS)?;
    let n = pos.frames();
    let skip = (1.5 * pos.fps).round() as usize;
    if n < skip + (4.0 * pos.fps) as usize {
        return Err(format!("{name}: too short to cut"));
    }
    Ok(vec![
        ("metres", (scaled(&pos, 0.01), 0.0)),
        ("turned", (turned(&pos, 40.0), 0.0)),
        ("mirror", (mirrored(&pos), 0.0)),
        ("-1.5 s", (cut(&pos, skip, n), skip as f64 / pos.fps)),
        ("3/4", (cut(&pos, 0, 3 * n / 4), 0.0)),
        ("24 fps", (at(24.0)?, 0.0)),
        ("60 fps", (at(60.0)?, 0.0)),
    ])
}

/// Prints one clip's row; returns per change (tempo kept within 4 %, beats agreeing).
fn row(
    name: &str,
    at: &dyn Fn(f64) -> Result<JointPositions, String>,
) -> Result<Vec<(bool, f64)>, String> {
    let base = at(ANALYSIS_FPS)?;
    let (bpm, reference) = beats(&base)?;
    let span = base.frames() as f64 / base.fps;
    let mut line = format!("{name:13} {bpm:>6.1}");
    let mut out = Vec::new();
    for (_, (pos, offset)) in variants(name, at)? {
        let (b, s) = beats(&pos)?;
        let shifted: Vec<f64> = s.iter().map(|t| t + offset).collect();
        let end = offset + pos.frames() as f64 / pos.fps;
        // The first and last second of either span are left out: a tracker's ends are free.
        let share = agreeing(
            &shifted,
            &reference,
            offset + 1.0,
            end.min(span) - 1.0,
            0.067,
        );
        let ratio = b / bpm;
        let kept = (ratio - 1.0).abs() <= 0.04;
        // Beats half a beat off: near the midpoint of two reference beats.
        let mids: Vec<f64> = reference.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let half = agreeing(&shifted, &mids, offset + 1.0, end.min(span) - 1.0, 0.067);
        line += &format!(
            "  {ratio:>4.2}{} {:>3.0}%/{:>2.0}",
            if kept { ' ' } else { '!' },
            100.0 * share,
            100.0 * half
        );
        out.push((kept, share));
    }
    println!("{line}");
    Ok(out)
}

fn main() -> Result<(), String> {
    let names = [
        "metres", "turned", "mirror", "-1.5 s", "3/4", "24 fps", "60 fps",
    ];
    print!("{:13} {:>6}", "clip", "BPM");
    for n in names {
        print!("  {n:>10}");
    }
    println!(
        "\n(each change: tempo over the tempo as given, ! past 4 %; beats within 67 ms / \
         half a beat off)"
    );
    let mut all: Vec<Vec<(bool, f64)>> = Vec::new();
    // Every dance at each rate, read once (`load_all` reads all twelve).
    let all_dances = dances::load_all(ANALYSIS_FPS)?;
    let other_rates = [
        (24.0, dances::load_all(24.0)?),
        (60.0, dances::load_all(60.0)?),
    ];
    for (i, d) in all_dances.iter().enumerate() {
        let at = |fps: f64| -> Result<JointPositions, String> {
            if fps == ANALYSIS_FPS {
                return Ok(d.positions.clone());
            }
            other_rates
                .iter()
                .find(|(rate, _)| *rate == fps)
                .map(|(_, at_rate)| at_rate[i].positions.clone())
                .ok_or(format!("{}: not read at {fps} fps", d.name))
        };
        all.push(row(&d.name, &at)?);
    }
    for &(name, file) in cmu::DANCES {
        let at = |fps: f64| cmu::positions(file, fps);
        match row(name, &at) {
            Ok(r) => all.push(r),
            Err(e) => println!("{name:13} skipped: {e}"),
        }
    }
    print!("{:13} {:>6}", "all", "");
    for (i, _) in names.iter().enumerate() {
        let kept = all.iter().filter(|r| r[i].0).count();
        let share = all.iter().map(|r| r[i].1).sum::<f64>() / all.len() as f64;
        print!("  {kept:>2}/{:<2} {:>3.0}%", all.len(), 100.0 * share);
    }
    println!();
    level_in_windows(&all_dances)
}

/// The ballroom dances in windows of `INVARIANCE_WINDOW_S` seconds (30 when unset) every
/// quarter window: the beat level (within 4 % of
/// the music's, W_5 at its ~84 BPM beat) of each window, from the tracked beats' tempo
/// as `dances_eval` judges it, with the reference period P beside it.
fn level_in_windows(all_dances: &[dances::Dance]) -> Result<(), String> {
    let window_s: f64 = std::env::var("INVARIANCE_WINDOW_S")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30.0);
    let (mut right, mut total) = (0, 0);
    for d in all_dances {
        let beat = d.beat_bpm();
        let mut line = format!("{:13} {beat:>6.1} ", d.name);
        for (_, window) in windows(&d.positions, window_s) {
            let r = RhythmParams::new()
                .extract(&window)
                .map_err(|e| e.to_string())?;
            let bpm = 60.0 * r.fps / r.afpr;
            let ok = (bpm / beat - 1.0).abs() <= 0.04;
            line += &format!(
                "  P {:>5.1} {bpm:>5.1}{}",
                r.tempo_bpm,
                if ok { ' ' } else { '!' }
            );
            right += usize::from(ok);
            total += 1;
        }
        println!("{line}");
    }
    println!("ballroom windows of {window_s} s: level right on {right} of {total}");
    Ok(())
}
