//! Procedural sample motions (from onbeat-samples), so the demo and the tests can make
//! their own inputs.

use onbeat_motion::Motion;
use onbeat_samples::{dancer, walker, DancerParams, ValidWalkerParams, WalkerParams};

use crate::error::{Error, Result};

/// Which sample to make.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// A procedural walker (no rhythm of its own: a target).
    Walker,
    /// A dancer bouncing at `bpm`, slightly drifting (a source).
    Dancer { bpm: f64 },
}

/// Makes the sample; `seconds` and `fps` default to the sample's own defaults, `seed`
/// drives its (small) noise.
pub fn make_sample(
    sample: Sample,
    seconds: Option<f64>,
    fps: Option<f64>,
    seed: u64,
) -> Result<Motion> {
    match sample {
        Sample::Walker => {
            let mut b = WalkerParams::new().seed(seed);
            if let Some(f) = fps {
                b = b.fps(f);
            }
            if let Some(s) = seconds {
                let f = fps.unwrap_or(ValidWalkerParams::default().fps());
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::option("seconds", format!("{s}: must be > 0")));
                }
                b = b.frames((s * f).round() as usize + 1);
            }
            Ok(walker(&b.check()?))
        }
        Sample::Dancer { bpm } => {
            let mut b = DancerParams::new().bpm(bpm).seed(seed);
            if let Some(f) = fps {
                b = b.fps(f);
            }
            if let Some(s) = seconds {
                b = b.seconds(s);
            }
            Ok(dancer(&b.check()?))
        }
    }
}

/// Sample rate of [`make_song`]'s WAV.
pub const SONG_RATE: u32 = 22050;
/// Time of the first beat of [`make_song`]'s song, seconds.
pub const SONG_FIRST_BEAT: f64 = 0.5;

/// Writes `seconds` of a 4/4 song at a steady `bpm` (drums, bass, chords; first beat at
/// [`SONG_FIRST_BEAT`]) as 16-bit WAV at `path`, and returns it with its true beats.
pub fn make_song(
    bpm: f64,
    seconds: f64,
    seed: u64,
    path: &std::path::Path,
) -> Result<onbeat_samples::song::Song> {
    let song = onbeat_samples::song::song(bpm, seconds, SONG_FIRST_BEAT, SONG_RATE, seed)?;
    onbeat_samples::song::write_wav(
        path,
        &song.samples,
        song.rate,
        1,
        onbeat_samples::song::WavFormat::Pcm16,
    )
    .map_err(|e| Error::Output {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(song)
}
