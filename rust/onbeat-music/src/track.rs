//! The pipeline: audio -> onset envelope -> tempo (global and local) -> DP beats ->
//! sub-frame times, latency compensated -> downbeats.

use std::path::Path;

use serde::Serialize;

use crate::audio::Audio;
use crate::decode::read_audio;
use crate::downbeat;
use crate::error::MusicError;
use crate::onset::OnsetEnvelope;
use crate::params::ValidMusicParams;
use crate::tempo;

/// Peak level below which a clip counts as silent, dBFS (16-bit dither is about -96).
const SILENCE_DB: f64 = -90.0;
/// Smallest onset, in the envelope's unit (mean rise of the log-power over the mel
/// bands, dB). The unit does not depend on the level of the recording. A steady tone
/// stays below 0.02 dB (float noise); in the development set the envelope's 99th
/// percentile is at least 3.3 dB (noise-110, the densest) and its beats peak at 4-30 dB.
pub const MIN_ONSET_DB: f64 = 0.5;
/// Fewest onsets (envelope peaks of at least [`MIN_ONSET_DB`]) that can carry a tempo.
pub const MIN_ONSETS: usize = 4;

/// Onsets per beat the broadband envelope needs to place the beats.
pub const MIN_BROADBAND_SHARE: f64 = 0.5;

/// Beats found in a piece of music.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MusicBeats {
    /// Beat times in seconds from the start of the audio (increasing).
    pub beat_times: Vec<f64>,
    /// The same beats as onset-envelope frames (rounded).
    pub beat_frames: Vec<usize>,
    /// Global tempo, BPM.
    pub tempo_bpm: f64,
    /// Tempo candidates of the global tempogram (BPM, score), best first.
    pub tempo_candidates: Vec<(f64, f64)>,
    /// The other metrical levels of the global tempo inside the tempo range, best first,
    /// with the tempo range that takes each (see [`crate::tempo::Tempo::alternatives`]).
    pub level_alternatives: Vec<onbeat_rhythm::level::LevelAlternative>,
    /// The tempogram's best level (BPM) when the half beat chose a level 3/2 or 4/3 away
    /// from it as the beat instead (see [`crate::tempo::Tempo::regrouped_from`]).
    pub regrouped_from_bpm: Option<f64>,
    /// Local tempo curve: times (s) and BPM.
    pub local_tempo_times: Vec<f64>,
    pub local_tempo_bpm: Vec<f64>,
    /// Beats per bar where the meter was found (3 or 4), else `None`.
    pub meter: Option<usize>,
    /// Bar starts (seconds), a subset of `beat_times`; empty without a meter.
    pub downbeat_times: Vec<f64>,
    /// The onset envelope the beats were placed on (the `curve` of the CLI, so that its
    /// peaks are where the beats are: the broadband envelope, or the mean where the
    /// broadband one has too few onsets) and its rate; `onset[i]` is at time
    /// `onset_offset + i / fps`.
    pub onset: Vec<f64>,
    pub fps: f64,
    pub onset_offset: f64,
    /// Duration of the audio, seconds, its sample rate and channels.
    pub duration: f64,
    pub sample_rate: u32,
    pub channels: usize,
}

impl ValidMusicParams {
    /// Decode `path` and find its beats.
    pub fn analyze_file(&self, path: &Path) -> Result<MusicBeats, MusicError> {
        let audio = read_audio(path)?;
        self.analyze(&audio)
    }

    /// Find the beats of decoded audio.
    pub fn analyze(&self, audio: &Audio) -> Result<MusicBeats, MusicError> {
        let peak = audio.checked_peak()? as f64;
        let name = audio.source_name.clone();
        let seconds = audio.seconds();
        if seconds < self.min_seconds() {
            return Err(MusicError::TooShort {
                source_name: name,
                seconds,
                min_seconds: self.min_seconds(),
            });
        }
        let peak_db = 20.0 * peak.max(1e-300).log10();
        if peak_db < SILENCE_DB {
            return Err(MusicError::Silent {
                source_name: name,
                peak_db: peak_db.max(-400.0),
            });
        }
        let env = OnsetEnvelope::of(audio);
        if env.values.iter().all(|v| *v <= 1e-9) {
            return Err(MusicError::Silent {
                source_name: name,
                peak_db,
            });
        }
        let onsets = count_onsets(&env.values);
        if onsets < MIN_ONSETS {
            return Err(MusicError::NoRhythm {
                source_name: name,
                onsets,
                min_onsets: MIN_ONSETS,
            });
        }
        // The tempogram's level is the beat level. An earlier rule halved it when every
        // other beat was much weaker (the "and"s of eighth notes): on real recordings
        // that alternation is the bar's (kick and snare, a strong 1 and 3), and it
        // halved 5 of the 5 songs it fired on whose beats librosa and essentia agree on
        // (`scripts/music-measure-real`), so the level is left to the tempogram.
        let tempo = tempo::estimate(&env.tempo, env.fps, self);
        let placing = placing_envelope(&env, tempo.bpm);
        let periods = tempo.periods(placing.len(), env.fps);
        let (local, frames) = self.beats_at(placing, &periods);
        let frames = crate::syncopation::on_the_low_band(frames, &env.low, &periods);
        if frames.len() < 2 {
            return Err(MusicError::TooFewBeats {
                source_name: name,
                beats: frames.len(),
            });
        }
        let beat_times: Vec<f64> = frames
            .iter()
            .map(|&f| env.time(f as f64 + refine(&local, f)))
            .collect();
        let (meter, downbeat_times) = downbeat::find(&env.values, &frames, &beat_times);
        let onset = placing.to_vec();
        Ok(MusicBeats {
            beat_times,
            beat_frames: frames,
            tempo_bpm: tempo.bpm,
            tempo_candidates: tempo.candidates,
            level_alternatives: tempo.alternatives,
            regrouped_from_bpm: tempo.regrouped_from,
            local_tempo_times: tempo.column_times.iter().map(|t| t + env.offset).collect(),
            local_tempo_bpm: tempo.local_bpm,
            meter,
            downbeat_times,
            fps: env.fps,
            onset_offset: env.offset,
            onset,
            duration: seconds,
            sample_rate: audio.rate,
            channels: audio.channels,
        })
    }
}

impl ValidMusicParams {
    /// The DP's local score on `placing` (the envelope that places the beats:
    /// [`placing_envelope`]) and the (trimmed) beat frames under the local `periods`
    /// (frames, per envelope frame).
    fn beats_at(&self, placing: &[f64], periods: &[f64]) -> (Vec<f64>, Vec<usize>) {
        let local = local_score(placing, periods);
        let mut frames = onbeat_rhythm::beats::track_local(&local, periods, self.tightness());
        if self.trim() {
            frames = trim(&local, frames);
        }
        (local, frames)
    }
}

/// The envelope the beats are placed on: the broadband one, unless its onsets are too
/// few to carry a beat at `bpm` (music whose notes each rise in a few bands only, a solo
/// melody: fewer than [`MIN_BROADBAND_SHARE`] of the beats the clip has at that tempo,
/// or than [`MIN_ONSETS`]), where the mean envelope places them. On the 79 real
/// recordings it has 0.9-6.6 onsets per beat at their tempo, on the synthesized set
/// 0.9-2.5.
fn placing_envelope(env: &OnsetEnvelope, bpm: f64) -> &[f64] {
    let beats = env.broadband.len() as f64 / env.fps * bpm / 60.0;
    let onsets = count_onsets(&env.broadband);
    if onsets >= MIN_ONSETS && onsets as f64 >= MIN_BROADBAND_SHARE * beats {
        &env.broadband
    } else {
        &env.values
    }
}

/// Peaks of the envelope of at least [`MIN_ONSET_DB`].
fn count_onsets(env: &[f64]) -> usize {
    (1..env.len().saturating_sub(1))
        .filter(|&t| env[t] >= MIN_ONSET_DB && env[t] > env[t - 1] && env[t] >= env[t + 1])
        .count()
}

/// librosa's local score: the envelope over its standard deviation, smoothed by a
/// Gaussian of sigma = period / 32 (here the local period), truncated at 5 sigma.
pub(crate) fn local_score(env: &[f64], periods: &[f64]) -> Vec<f64> {
    let n = env.len();
    let mean = env.iter().sum::<f64>() / n as f64;
    let sd = (env.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64)
        .sqrt()
        .max(1e-12);
    (0..n)
        .map(|t| {
            let sigma = (periods[t] / 32.0).max(0.5);
            let half = (5.0 * sigma).ceil() as isize;
            let (mut acc, mut wsum) = (0.0, 0.0);
            for k in -half..=half {
                let w = (-0.5 * (k as f64 / sigma).powi(2)).exp();
                if w < 1e-6 {
                    continue;
                }
                let s = t as isize + k;
                if s >= 0 && (s as usize) < n {
                    acc += w * env[s as usize];
                }
                wsum += w;
            }
            acc / wsum / sd
        })
        .collect()
}

/// librosa's trimming: drop leading and trailing beats whose (Hann-5 smoothed) local
/// score is below half the RMS of the smoothed scores at the beats, so a quiet intro or
/// a fade-out carries no beats bridged through silence.
pub(crate) fn trim(local: &[f64], beats: Vec<usize>) -> Vec<usize> {
    if beats.len() < 3 {
        return beats;
    }
    let at: Vec<f64> = beats.iter().map(|&b| local[b]).collect();
    let w = [0.25, 0.75, 1.0, 0.75, 0.25];
    let smooth: Vec<f64> = (0..at.len())
        .map(|i| {
            (0..5)
                .filter_map(|k| {
                    (i + k)
                        .checked_sub(2)
                        .and_then(|j| at.get(j))
                        .map(|v| v * w[k])
                })
                .sum()
        })
        .collect();
    let rms = (smooth.iter().map(|v| v * v).sum::<f64>() / smooth.len() as f64).sqrt();
    let th = 0.5 * rms;
    let first = smooth.iter().position(|v| *v >= th).unwrap_or(0);
    let last = smooth
        .iter()
        .rposition(|v| *v >= th)
        .unwrap_or(beats.len() - 1);
    beats[first..=last].to_vec()
}

/// Sub-frame offset of the peak of `f` near frame `t` (parabola through t-1, t, t+1).
fn refine(f: &[f64], t: usize) -> f64 {
    if t == 0 || t + 1 >= f.len() {
        return 0.0;
    }
    let (a, b, c) = (f[t - 1], f[t], f[t + 1]);
    let den = a - 2.0 * b + c;
    if b >= a && b >= c && den.abs() > 1e-12 {
        (0.5 * (a - c) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An envelope of 20 s at 86 fps with a pulse of 4 dB on every beat at 120 BPM in
    /// the mean, and `broadband_height` in the broadband envelope.
    fn envelope(broadband_height: f64) -> OnsetEnvelope {
        let fps = 86.0;
        let n = (20.0 * fps) as usize;
        let mut values = vec![0.0; n];
        let mut broadband = vec![0.0; n];
        for k in 0..40 {
            let t = (0.2 + 0.5 * k as f64) * fps;
            values[t.round() as usize] = 4.0;
            broadband[t.round() as usize] = broadband_height;
        }
        OnsetEnvelope {
            tempo: values.clone(),
            low: vec![0.0; n],
            values,
            broadband,
            fps,
            offset: 0.0,
            hop: 256,
            window: 1024,
            rate: 22050.0,
        }
    }

    #[test]
    fn beats_are_placed_on_the_broadband_envelope_where_it_has_onsets() {
        let env = envelope(2.0);
        assert!(std::ptr::eq(
            placing_envelope(&env, 120.0),
            &env.broadband[..]
        ));
    }

    /// A solo melody: each note rises in a few bands, the median over the bands stays
    /// below an onset, and the mean envelope places the beats.
    #[test]
    fn without_broadband_onsets_the_mean_envelope_places_the_beats() {
        let env = envelope(0.1);
        assert!(std::ptr::eq(placing_envelope(&env, 120.0), &env.values[..]));
    }
}
