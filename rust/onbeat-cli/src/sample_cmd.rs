//! `onbeat sample`: the procedural walker or dancer as BVH, or a song with exactly known
//! beats as WAV and its beats file.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use onbeat::sample::{make_sample, Sample};
use onbeat::{save_bvh, Error};

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum SampleKind {
    Walker,
    Dancer,
    /// 4/4 drums, bass and chords at --bpm (WAV, 22.05 kHz), first beat at 0.5 s.
    Song,
}

#[derive(Args)]
pub(crate) struct SampleArgs {
    /// Which sample.
    #[arg(value_enum)]
    kind: SampleKind,
    /// Output BVH (WAV for the song).
    #[arg(short, long, value_name = "OUT.bvh")]
    output: PathBuf,
    /// The song's true beat times as a beats file (one time in seconds per line).
    #[arg(long, value_name = "BEATS.txt")]
    beats_file: Option<PathBuf>,
    /// Tempo of the dancer or the song in beats per minute.
    #[arg(long, default_value_t = 120.0)]
    bpm: f64,
    /// Length in seconds (default: the sample's own).
    #[arg(long)]
    seconds: Option<f64>,
    /// Frame rate (default: the sample's own, 30).
    #[arg(long)]
    fps: Option<f64>,
    /// Seed of the sample's noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub(crate) fn sample(a: SampleArgs) -> Result<(), Error> {
    let kind = match a.kind {
        SampleKind::Walker => Sample::Walker,
        SampleKind::Dancer => Sample::Dancer { bpm: a.bpm },
        SampleKind::Song => return song(&a),
    };
    let motion = make_sample(kind, a.seconds, a.fps, a.seed)?;
    save_bvh(&motion, &a.output)?;
    eprintln!(
        "onbeat: wrote {} ({} frames at {} fps)",
        a.output.display(),
        motion.frames(),
        motion.fps
    );
    Ok(())
}

/// The sample song: WAV, and its true beats as a beats file when asked.
fn song(a: &SampleArgs) -> Result<(), Error> {
    let seconds = a.seconds.unwrap_or(20.0);
    let song = onbeat::sample::make_song(a.bpm, seconds, a.seed, &a.output)?;
    if let Some(path) = &a.beats_file {
        write_beats(path, &song.beat_times)?;
    }
    eprintln!(
        "onbeat: wrote {} ({seconds} s at {} Hz, {} beats at {} BPM)",
        a.output.display(),
        song.rate,
        song.beat_times.len(),
        a.bpm
    );
    Ok(())
}

fn write_beats(path: &Path, times: &[f64]) -> Result<(), Error> {
    let text: String = times.iter().map(|t| format!("{t:.6}\n")).collect();
    std::fs::write(path, format!("# beat times, seconds\n{text}")).map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}
