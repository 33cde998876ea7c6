//! A dance checked against its music. When a dance comes with the music it was danced
//! to, the music decides the beat level and phase (a beat tracker on the sound knows the
//! beat far better than a motion can show it), and the beats the motion alone gives are
//! reported beside the music's: how far each lands from the nearest music beat, at which
//! metrical level the motion moves, and the F-measure of beat tracking. That is a check of
//! the dance (or of the motion analysis) against its music, not a step of the transfer.
//!
//! The figures are onbeat-rhythm's `evaluate` (mir_eval's), so they are the ones the
//! measurement examples print.

use onbeat_rhythm::evaluate;
use serde::Serialize;

use std::path::Path;

use crate::error::{Error, Result};
use crate::options::TransferOptions;
use crate::source::SourceBeats;

/// The tolerance of a hit, seconds: mir_eval's beat F-measure window.
pub const CHECK_TOLERANCE: f64 = 0.07;

/// How close a tempo ratio must be to a metrical relation to count as that level (4 %,
/// the usual tempo-accuracy window of beat tracking).
pub const LEVEL_TOLERANCE: f64 = 0.04;

/// The metrical relations a dance's beat can have to its music's, with their names:
/// the motion's tempo over the music's.
const LEVELS: [(f64, &str); 7] = [
    (1.0, "beat"),
    (2.0, "double"),
    (0.5, "half"),
    (3.0, "triple"),
    (1.0 / 3.0, "third"),
    (4.0, "quadruple"),
    (0.25, "quarter"),
];

/// The music that goes with a dance: its beats on the dance's clock.
#[derive(Debug, Clone, PartialEq)]
pub struct DanceMusic {
    /// The music's name in the report (its file name).
    pub name: String,
    /// Seconds on the dance's clock at which the music's time 0 plays (positive: the
    /// music starts after the dance's first frame).
    pub offset: f64,
    /// The music's beats, shifted by `offset` onto the dance's clock; beats before the
    /// dance's first frame are dropped.
    pub beats: SourceBeats,
}

impl DanceMusic {
    /// `beats` (tracked or given, on the music's own clock) put on the dance's clock:
    /// music time `t` plays at dance time `t + offset`. `offset` must be finite and
    /// within an hour.
    pub fn new(name: &str, beats: SourceBeats, offset: f64) -> Result<Self> {
        if !(offset.is_finite() && offset.abs() <= 3600.0) {
            return Err(Error::Option {
                name: "music-offset",
                reason: format!("{offset} s: must be finite and within an hour"),
            });
        }
        let shift = |times: &[f64]| -> Vec<f64> {
            times
                .iter()
                .map(|t| t + offset)
                .filter(|t| *t >= 0.0)
                .collect()
        };
        let mut beats = beats;
        beats.beat_times = shift(&beats.beat_times);
        beats.downbeat_times = shift(&beats.downbeat_times);
        beats.duration = (beats.duration + offset).max(0.0);
        if let Some(onset) = beats.onset.as_mut() {
            onset.offset += offset;
        }
        Ok(DanceMusic {
            name: name.to_string(),
            offset,
            beats,
        })
    }

    /// The music of a sound file (its beats tracked; `options`' tempo range bounds them)
    /// or of a beats file, named by its file name, on the dance's clock.
    pub fn from_file(path: &Path, offset: f64, options: &TransferOptions) -> Result<Self> {
        let name = onbeat_motion::input::file_name(path);
        Self::new(&name, SourceBeats::from_file(path, options)?, offset)
    }
}

/// The motion's own beats against its music's (the report's `music_check`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MusicCheck {
    /// The music's name.
    pub music: String,
    /// Seconds on the dance's clock at which the music's time 0 plays.
    pub offset: f64,
    /// What chose the beats used: always "music" (level and phase are the music's).
    pub decided_by: &'static str,
    /// The hit window, seconds.
    pub tolerance: f64,
    /// The music's beats inside the dance, seconds on the dance's clock.
    pub music_beat_times: Vec<f64>,
    /// The beats the motion alone gives (ST-PCA), seconds.
    pub motion_beat_times: Vec<f64>,
    /// Per motion beat, its signed distance to the nearest music beat, seconds
    /// (positive: the motion's beat comes after the music's).
    pub offsets: Vec<f64>,
    /// The motion's tempo and the music's, BPM: the mean rate of their beats (first to
    /// last beat; the median of intervals would be quantised by the tracker's and the
    /// motion's frames), and the ratio motion / music.
    pub motion_tempo_bpm: f64,
    pub music_tempo_bpm: f64,
    pub tempo_ratio: f64,
    /// The metrical relation within [`LEVEL_TOLERANCE`] of the ratio ("beat", "double",
    /// "half", "triple", "third", "quadruple", "quarter"), or "none".
    pub level: &'static str,
    /// Motion beats within `tolerance` of a music beat (one-to-one matching).
    pub matched: usize,
    /// Beat-tracking F-measure of the motion's beats against the music's, at the music's
    /// beat level, and at the best of its metrical levels (double, half on either phase).
    pub f_measure: f64,
    pub f_measure_any_level: f64,
    /// Median of the matched beats' signed offsets, seconds (None without a match): a
    /// steady lead or lag of the dance on its music.
    pub median_offset: Option<f64>,
}

impl MusicCheck {
    /// The check of `motion_beats` against `music_beats` (seconds, increasing, at
    /// least two each).
    pub fn of(music: &DanceMusic, music_beats: &[f64], motion_beats: &[f64]) -> Self {
        let music_tempo_bpm = mean_rate_bpm(music_beats);
        let motion_tempo_bpm = mean_rate_bpm(motion_beats);
        let tempo_ratio = motion_tempo_bpm / music_tempo_bpm;
        let level = metrical_level(tempo_ratio);
        let offsets = motion_beats
            .iter()
            .map(|&t| nearest_offset(t, music_beats))
            .collect();
        let mut matched_offsets = evaluate::offsets(motion_beats, music_beats, CHECK_TOLERANCE);
        let matched = matched_offsets.len();
        matched_offsets.sort_by(f64::total_cmp);
        let median_offset = median(&matched_offsets);
        MusicCheck {
            music: music.name.clone(),
            offset: music.offset,
            decided_by: "music",
            tolerance: CHECK_TOLERANCE,
            music_beat_times: music_beats.to_vec(),
            motion_beat_times: motion_beats.to_vec(),
            offsets,
            motion_tempo_bpm,
            music_tempo_bpm,
            tempo_ratio,
            level,
            matched,
            f_measure: evaluate::f_measure(motion_beats, music_beats, CHECK_TOLERANCE),
            f_measure_any_level: evaluate::f_measure_any_level(
                motion_beats,
                music_beats,
                CHECK_TOLERANCE,
            )
            .0,
            median_offset,
        }
    }

    /// Lines for a terminal: the level, the F-measure, the offsets.
    pub fn summary(&self) -> String {
        let median = self
            .median_offset
            .map_or("-".to_string(), |m| format!("{:+.0} ms", 1000.0 * m));
        format!(
            "music {}: {} beats at {:.1} BPM; the motion's {} beats at {:.1} BPM = {:.3}x \
             (level: {})\n{} of the motion's beats within {:.0} ms of a music beat, \
             F {:.3} (any level {:.3}), median offset {median}",
            self.music,
            self.music_beat_times.len(),
            self.music_tempo_bpm,
            self.motion_beat_times.len(),
            self.motion_tempo_bpm,
            self.tempo_ratio,
            self.level,
            self.matched,
            1000.0 * self.tolerance,
            self.f_measure,
            self.f_measure_any_level,
        )
    }
}

/// The name of the metrical relation nearest `ratio` in log terms, if within
/// [`LEVEL_TOLERANCE`]; "none" otherwise.
pub fn metrical_level(ratio: f64) -> &'static str {
    if !(ratio.is_finite() && ratio > 0.0) {
        return "none";
    }
    LEVELS
        .iter()
        .map(|&(r, name)| ((ratio / r).ln().abs(), name))
        .filter(|(d, _)| *d <= (1.0 + LEVEL_TOLERANCE).ln())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or("none", |(_, name)| name)
}

/// `t` minus the nearest of the sorted `times` (not empty).
fn nearest_offset(t: f64, times: &[f64]) -> f64 {
    let i = times.partition_point(|&x| x < t);
    let after = times.get(i).map(|&x| t - x);
    let before = i.checked_sub(1).map(|j| t - times[j]);
    match (before, after) {
        (Some(b), Some(a)) => {
            if b.abs() <= a.abs() {
                b
            } else {
                a
            }
        }
        (Some(b), None) => b,
        (None, Some(a)) => a,
        (None, None) => f64::NAN,
    }
}

fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

/// Beats per minute from the first to the last of `times` (NaN for fewer than two).
fn mean_rate_bpm(times: &[f64]) -> f64 {
    match (times.first(), times.last()) {
        (Some(a), Some(b)) if times.len() >= 2 && b > a => {
            60.0 * (times.len() - 1) as f64 / (b - a)
        }
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn music(times: Vec<f64>, offset: f64) -> DanceMusic {
        let beats = SourceBeats::from_times(times, None, "song").unwrap();
        DanceMusic::new("song.wav", beats, offset).unwrap()
    }

    fn grid(period: f64, phase: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| phase + i as f64 * period).collect()
    }

    #[test]
    fn levels_are_named_within_four_percent() {
        assert_eq!(metrical_level(1.03), "beat");
        assert_eq!(metrical_level(2.05), "double");
        assert_eq!(metrical_level(0.49), "half");
        assert_eq!(metrical_level(0.335), "third");
        assert_eq!(metrical_level(1.12), "none");
        assert_eq!(metrical_level(0.72), "none");
        assert_eq!(metrical_level(f64::NAN), "none");
    }

    #[test]
    fn a_dance_on_its_music_scores_one_and_a_late_dance_shows_its_lag() {
        let song = grid(0.5, 0.25, 40);
        let m = music(song.clone(), 0.0);
        let on = MusicCheck::of(&m, &song, &song);
        assert_eq!(on.level, "beat");
        assert_eq!(on.matched, 40);
        assert!((on.f_measure - 1.0).abs() < 1e-12);
        assert_eq!(on.median_offset, Some(0.0));

        let late: Vec<f64> = song.iter().map(|t| t + 0.04).collect();
        let c = MusicCheck::of(&m, &song, &late);
        assert!((c.median_offset.unwrap() - 0.04).abs() < 1e-9);
        assert!(c.offsets.iter().all(|o| (o - 0.04).abs() < 1e-9));

        // Off-beat by half a beat: offsets of 250 ms either way, no hit.
        let off: Vec<f64> = song.iter().map(|t| t + 0.25).collect();
        let c = MusicCheck::of(&m, &song, &off);
        assert_eq!(c.matched, 0);
        assert_eq!(c.f_measure, 0.0);
        assert_eq!(c.median_offset, None);
        assert!(c.offsets.iter().all(|o| (o.abs() - 0.25).abs() < 1e-9));
    }

    #[test]
    fn a_dance_at_half_the_music_is_the_half_level_and_scores_at_any_level() {
        let song = grid(0.5, 0.0, 40);
        let half: Vec<f64> = song.iter().copied().step_by(2).collect();
        let c = MusicCheck::of(&music(song.clone(), 0.0), &song, &half);
        assert_eq!(c.level, "half");
        assert!((c.tempo_ratio - 0.5).abs() < 1e-9);
        assert!(c.f_measure < 0.7);
        assert!((c.f_measure_any_level - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_offset_puts_the_music_on_the_dance_clock() {
        let m = music(vec![0.0, 0.5, 1.0, 1.5], 0.8);
        assert_eq!(m.beats.beat_times, vec![0.8, 1.3, 1.8, 2.3]);
        let early = music(vec![0.0, 0.5, 1.0, 1.5], -0.6);
        assert_eq!(early.beats.beat_times.len(), 2);
        assert!((early.beats.beat_times[0] - 0.4).abs() < 1e-12);
        let bad = SourceBeats::from_times(vec![0.0, 1.0], None, "song").unwrap();
        let err = DanceMusic::new("song.wav", bad, f64::NAN).unwrap_err();
        assert!(err.to_string().contains("music-offset"), "{err}");
    }
}
