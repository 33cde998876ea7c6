//! Where the beats come from: a rhythmic motion (ST-PCA, the paper's way), a piece of
//! music (onbeat-music), a list of beat times (a beats file, Blender's markers) or an
//! exact BPM grid. Whatever the source, the pipeline gets one [`Rhythm`] at the analysis
//! rate (beats in analysis frames), so matching and re-timing never know the difference:
//! [`analyse_source`] is the pipeline's rhythm stage for every kind of source.
//!
//! The beats can be thinned (`every`: every Nth beat, the half-tempo switch) and shifted
//! (`nudge`, seconds) for every source ([`BeatEdit`]); that is done on beat times, so a
//! music source keeps its sub-frame precision up to the final rounding to frames.

use std::path::Path;

use onbeat_motion::ValidPositions;
use onbeat_music::{BpmGrid, MusicBeats, MusicParams};
use onbeat_rhythm::level::LevelAlternative;
use onbeat_rhythm::{LevelEvidence, Rhythm, TempoCandidate};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::music_check::{DanceMusic, MusicCheck};
use crate::options::TransferOptions;
use crate::stages::analyse_rhythm;

/// The kind of a rhythm source, as the report's `kind` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SourceKind {
    /// A rhythmic motion (a dance): beats by ST-PCA.
    Motion,
    /// A sound file: beats by onbeat-music's tracker.
    Music,
    /// Beat times given as they are: a beats file, markers, a list, a BPM grid.
    Beats,
}

impl SourceKind {
    /// Every name, as the report and the binding give them.
    pub const NAMES: [&'static str; 3] = ["motion", "music", "beats"];

    pub fn name(self) -> &'static str {
        match self {
            SourceKind::Motion => Self::NAMES[0],
            SourceKind::Music => Self::NAMES[1],
            SourceKind::Beats => Self::NAMES[2],
        }
    }
}

/// The onset envelope of a music source: `values[i]` is at `offset + i / fps` seconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Onset {
    pub values: Vec<f64>,
    pub fps: f64,
    pub offset: f64,
}

/// Beats known as times (from music or given): what a non-motion source is.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceBeats {
    /// [`SourceKind::Music`] or [`SourceKind::Beats`].
    pub kind: SourceKind,
    /// Beat times, seconds, increasing, finite, >= 0.
    pub beat_times: Vec<f64>,
    /// Length of the source, seconds (the song's; for a list, its last beat plus one
    /// median interval unless given).
    pub duration: f64,
    /// The tracker's global tempo (music only), BPM.
    pub tempo_bpm: Option<f64>,
    /// The tracker's tempo candidates (BPM, score), best first (music only).
    pub tempo_candidates: Vec<(f64, f64)>,
    /// The other metrical levels of the tracker's tempo, best first (music only): the
    /// report's `level_evidence.alternatives`, as for a motion.
    pub level_alternatives: Vec<LevelAlternative>,
    /// The tracker's best-scoring level (BPM) when the half beat chose a regrouping of it
    /// as the beat (music only; see onbeat-music's `regroup`).
    pub regrouped_from_bpm: Option<f64>,
    /// The onset envelope (music only).
    pub onset: Option<Onset>,
    /// Bar starts, seconds (a subset of the beats; empty when not known).
    pub downbeat_times: Vec<f64>,
}

impl SourceBeats {
    /// The beats the music tracker found.
    pub fn from_music(m: MusicBeats) -> Self {
        SourceBeats {
            kind: SourceKind::Music,
            beat_times: m.beat_times,
            duration: m.duration,
            tempo_bpm: Some(m.tempo_bpm),
            tempo_candidates: m.tempo_candidates,
            level_alternatives: m.level_alternatives,
            regrouped_from_bpm: m.regrouped_from_bpm,
            onset: Some(Onset {
                values: m.onset,
                fps: m.fps,
                offset: m.onset_offset,
            }),
            downbeat_times: m.downbeat_times,
        }
    }

    /// Decodes the sound file `path` and tracks its beats; `options`' tempo range (if
    /// any) bounds the tempo as it does for motion.
    pub fn from_music_file(path: &Path, options: &TransferOptions) -> Result<Self> {
        let mut params = MusicParams::new();
        if let Some(r) = options.rhythm().tempo_range() {
            params = params.tempo_range(r.min_bpm, r.max_bpm);
        }
        Ok(Self::from_music(params.check()?.analyze_file(path)?))
    }

    /// The beats of a sound file (tracked, as [`Self::from_music_file`]) or of a beats
    /// file (as given), by the file's extension.
    pub fn from_file(path: &Path, options: &TransferOptions) -> Result<Self> {
        if onbeat_music::is_music_path(path) {
            Self::from_music_file(path, options)
        } else {
            Self::from_beats_file(path)
        }
    }

    /// Reads a beats file (one time in seconds per line; see onbeat-music's beats_file).
    pub fn from_beats_file(path: &Path) -> Result<Self> {
        let file = onbeat_music::read_beats_file(path)?;
        let mut beats = Self::from_times(file.beat_times, None, &path.display().to_string())?;
        beats.downbeat_times = file.downbeat_times;
        Ok(beats)
    }

    /// Beat times given as they are (markers, a list), checked: at least 2, finite, not
    /// negative, strictly increasing; `duration` (default: the last beat plus one median
    /// interval) at least the last beat. `name` names them in errors.
    pub fn from_times(beat_times: Vec<f64>, duration: Option<f64>, name: &str) -> Result<Self> {
        let bad = |reason: String| Error::Beats {
            input: name.to_string(),
            reason,
        };
        if beat_times.len() < 2 {
            return Err(bad(format!(
                "{} beat(s); at least 2 are needed",
                beat_times.len()
            )));
        }
        for (i, &t) in beat_times.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                return Err(bad(format!("beat {i} at {t} s: must be finite and >= 0")));
            }
            if i > 0 && t <= beat_times[i - 1] {
                return Err(bad(format!(
                    "beat {i} at {t} s is not after beat {} at {} s",
                    i - 1,
                    beat_times[i - 1]
                )));
            }
        }
        let last = beat_times[beat_times.len() - 1];
        let duration = match duration {
            Some(d) if d.is_finite() && d >= last => d,
            Some(d) => {
                return Err(bad(format!(
                    "length {d} s: must be finite and at least the last beat ({last} s)"
                )))
            }
            None => last + median_interval(&beat_times),
        };
        Ok(SourceBeats {
            kind: SourceKind::Beats,
            beat_times,
            duration,
            tempo_bpm: None,
            tempo_candidates: Vec::new(),
            level_alternatives: Vec::new(),
            regrouped_from_bpm: None,
            onset: None,
            downbeat_times: Vec::new(),
        })
    }

    /// An exact grid over `[0, duration]` seconds.
    pub fn from_grid(grid: &BpmGrid, duration: f64) -> Result<Self> {
        let times = grid.beat_times(duration)?;
        let name = format!("{} BPM grid", grid.bpm);
        let mut beats = Self::from_times(times, Some(duration), &name)?;
        beats.tempo_bpm = Some(grid.bpm);
        Ok(beats)
    }
}

/// A rhythm source handed to [`crate::transfer_from`].
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// Global joint positions of a rhythmic motion (any rate).
    Motion(&'a ValidPositions),
    /// A dance with the music it was danced to: the music's beats (inside the dance)
    /// decide level and phase; the motion's own beats are checked against them
    /// ([`SourceRhythm::music_check`]).
    Dance(&'a ValidPositions, &'a DanceMusic),
    /// Beats known as times.
    Beats(&'a SourceBeats),
    /// An exact grid: it has no end of its own, so it spans the target's length plus
    /// four of the (thinned) beats, and the matching extends it by its period when the
    /// target has more key moments than that (exact for a grid).
    Grid(BpmGrid),
}

/// Thinning and shifting of a source's beats (unchecked; see [`BeatEdit::check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeatEdit {
    every: usize,
    nudge: f64,
}

impl Default for BeatEdit {
    fn default() -> Self {
        BeatEdit {
            every: 1,
            nudge: 0.0,
        }
    }
}

impl BeatEdit {
    /// Every beat, not shifted.
    pub fn new() -> Self {
        Self::default()
    }
    /// Use every `k`th beat, starting with the first (2 halves the tempo).
    pub fn every(mut self, k: usize) -> Self {
        self.every = k;
        self
    }
    /// Shift every beat by `seconds` (beats pushed outside the source are dropped).
    pub fn nudge(mut self, seconds: f64) -> Self {
        self.nudge = seconds;
        self
    }
    /// Checks the values: `every` >= 1, `nudge` finite and within an hour.
    pub fn check(&self) -> Result<ValidBeatEdit> {
        if self.every == 0 {
            return Err(Error::Option {
                name: "beat-every",
                reason: "0: use every Nth beat with N >= 1".into(),
            });
        }
        if !(self.nudge.is_finite() && self.nudge.abs() <= 3600.0) {
            return Err(Error::Option {
                name: "nudge",
                reason: format!("{} s: must be finite and within an hour", self.nudge),
            });
        }
        Ok(ValidBeatEdit(*self))
    }
}

/// Checked [`BeatEdit`]: the only kind the pipeline takes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValidBeatEdit(BeatEdit);

impl ValidBeatEdit {
    pub fn every(&self) -> usize {
        self.0.every
    }
    pub fn nudge(&self) -> f64 {
        self.0.nudge
    }
    fn is_identity(&self) -> bool {
        self.0.every == 1 && self.0.nudge == 0.0
    }
    /// `times` thinned, shifted and clipped to `[0, duration]`.
    pub fn apply(&self, times: &[f64], duration: f64) -> Vec<f64> {
        times
            .iter()
            .step_by(self.0.every)
            .map(|t| t + self.0.nudge)
            .filter(|t| *t >= 0.0 && *t <= duration)
            .collect()
    }
}

/// A source's rhythm at the analysis rate, with its kind and beat times.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceRhythm {
    pub rhythm: Rhythm,
    pub kind: SourceKind,
    /// The beats, seconds (after the edit): sub-frame for music and lists, `frame / R`
    /// for motion.
    pub beat_times: Vec<f64>,
    /// Bar starts, seconds (after the edit), when the source knows them.
    pub downbeat_times: Vec<f64>,
    /// The source's length, seconds: a motion's first to last frame, a song's or a beat
    /// list's duration, a grid's span.
    pub duration: f64,
    /// A dance with its music: the motion's own beats against the music's.
    pub music_check: Option<MusicCheck>,
}

/// The rhythm stage for every source: ST-PCA for a motion, the given times for beats,
/// the grid over `target_seconds` plus four beats for a grid; then `edit`. `name`
/// names the source in errors.
pub fn analyse_source(
    source: Source<'_>,
    edit: &ValidBeatEdit,
    options: &TransferOptions,
    name: &str,
    target_seconds: f64,
) -> Result<SourceRhythm> {
    match source {
        Source::Motion(positions) => {
            let rhythm = analyse_rhythm(positions, options, name)?;
            let times: Vec<f64> = rhythm
                .beats
                .iter()
                .map(|&b| b as f64 / rhythm.fps)
                .collect();
            let duration = (rhythm.frames - 1) as f64 / rhythm.fps;
            if edit.is_identity() {
                return Ok(SourceRhythm {
                    rhythm,
                    kind: SourceKind::Motion,
                    beat_times: times,
                    downbeat_times: Vec::new(),
                    duration,
                    music_check: None,
                });
            }
            let edited = edit.apply(&times, duration);
            check_count(&edited, name, edit)?;
            let mut out = rhythm.clone();
            out.beats = to_frames(&edited, out.fps, out.frames);
            set_tempo(&mut out, &edited, None);
            Ok(SourceRhythm {
                rhythm: out,
                kind: SourceKind::Motion,
                beat_times: edited,
                downbeat_times: Vec::new(),
                duration,
                music_check: None,
            })
        }
        Source::Dance(positions, music) => dance_with_music(positions, music, edit, options, name),
        Source::Beats(beats) => from_beats(beats, edit, options, name),
        Source::Grid(grid) => {
            let span = target_seconds.max(0.0) + 4.0 * edit.every() as f64 * grid.period();
            from_beats(&SourceBeats::from_grid(&grid, span)?, edit, options, name)
        }
    }
}

fn check_count(times: &[f64], name: &str, edit: &ValidBeatEdit) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::Beats {
            input: name.to_string(),
            reason: format!(
                "{} beat(s) left after using every {} beat(s) shifted by {} s; at least 2 \
                 are needed",
                times.len(),
                edit.every(),
                edit.nudge()
            ),
        });
    }
    Ok(())
}

fn from_beats(
    beats: &SourceBeats,
    edit: &ValidBeatEdit,
    options: &TransferOptions,
    name: &str,
) -> Result<SourceRhythm> {
    let fps = options.fps();
    let frames = (beats.duration * fps + 1e-9).floor() as usize + 1;
    let times = edit.apply(&beats.beat_times, beats.duration);
    check_count(&times, name, edit)?;
    let beat_frames = to_frames(&times, fps, frames);
    if beat_frames.len() < 2 {
        return Err(Error::Beats {
            input: name.to_string(),
            reason: format!(
                "the {} beats fall on {} frame(s) at {fps} fps: raise the analysis rate",
                times.len(),
                beat_frames.len()
            ),
        });
    }
    let curve = match &beats.onset {
        Some(onset) => resample_onset(onset, fps, frames),
        None => pulses(&beat_frames, frames),
    };
    let decided_by = match (beats.kind, beats.regrouped_from_bpm) {
        (SourceKind::Music, None) => "music: onset tempogram".to_string(),
        (SourceKind::Music, Some(from)) => format!(
            "music: onset tempogram and half beat (a near tie with {from:.0} BPM, which groups \
             the same pulses differently)"
        ),
        _ => "given beats".to_string(),
    };
    let tempo_candidates = beats
        .tempo_candidates
        .iter()
        .map(|&(bpm, score)| TempoCandidate {
            bpm,
            period: 60.0 * fps / bpm,
            salience: score,
            steps: 1.0,
            prior: 1.0,
            score,
        })
        .collect();
    let mut rhythm = Rhythm {
        fps,
        frames,
        curve,
        candidates: beat_frames.clone(),
        beats: beat_frames,
        period: 0.0,
        afpr: 0.0,
        tempo_bpm: 0.0,
        window: 0,
        tempo_candidates,
        tempo_votes: Vec::new(),
        level_evidence: LevelEvidence::given(&decided_by, 0.0),
        steps: Vec::new(),
    };
    // The tracker's global tempo describes the unedited beats.
    let tempo = beats.tempo_bpm.filter(|_| edit.every() == 1);
    set_tempo(&mut rhythm, &times, tempo);
    rhythm.level_evidence = LevelEvidence::given(&decided_by, rhythm.tempo_bpm);
    // The tracker's other levels relate to its tempo: beats thinned by the user's
    // `beat_every` are at none of them.
    if edit.every() == 1 {
        rhythm.level_evidence.alternatives = beats.level_alternatives.clone();
    }
    let downbeat_times = edit_downbeats(&beats.downbeat_times, &beats.beat_times, edit, beats);
    Ok(SourceRhythm {
        rhythm,
        kind: beats.kind,
        beat_times: times,
        downbeat_times,
        duration: beats.duration,
        music_check: None,
    })
}

/// A dance's rhythm with its music: the motion analysed as any dance (its beats kept for
/// the check), then the music's beats inside the dance, edited, as the beats; the
/// rhythm curve and candidates stay the motion's (what the report plots).
fn dance_with_music(
    positions: &ValidPositions,
    music: &DanceMusic,
    edit: &ValidBeatEdit,
    options: &TransferOptions,
    name: &str,
) -> Result<SourceRhythm> {
    let motion = analyse_source(
        Source::Motion(positions),
        &ValidBeatEdit::default(),
        options,
        name,
        0.0,
    )?;
    let duration = motion.duration;
    let mut inside = music.beats.clone();
    inside.beat_times.retain(|&t| t <= duration);
    inside.downbeat_times.retain(|&t| t <= duration);
    inside.duration = duration;
    if inside.beat_times.len() < 2 {
        return Err(Error::Beats {
            input: music.name.clone(),
            reason: format!(
                "{} beat(s) of the music fall inside the dance {name} (0 to {duration:.2} s, \
                 the music's time 0 at {} s of the dance); at least 2 are needed",
                inside.beat_times.len(),
                music.offset
            ),
        });
    }
    let check = MusicCheck::of(music, &inside.beat_times, &motion.beat_times);
    // The music's beats at the analysis rate, on as many frames as the dance (its
    // duration is the dance's).
    let by_music = from_beats(&inside, edit, options, &music.name)?;
    let mut rhythm = motion.rhythm;
    rhythm.beats = by_music.rhythm.beats;
    rhythm.period = by_music.rhythm.period;
    rhythm.afpr = by_music.rhythm.afpr;
    rhythm.tempo_bpm = by_music.rhythm.tempo_bpm;
    rhythm.tempo_candidates = by_music.rhythm.tempo_candidates;
    rhythm.level_evidence.decided_by = format!("music ({})", music.name);
    // The music decides the level, so its other levels are the alternatives (a Tempo
    // Range around one bounds the music's tracker); the motion's own levels relate to
    // its tempo, which the music check reports against the music's.
    rhythm.level_evidence.alternatives = by_music.rhythm.level_evidence.alternatives;
    Ok(SourceRhythm {
        rhythm,
        kind: SourceKind::Motion,
        beat_times: by_music.beat_times,
        downbeat_times: by_music.downbeat_times,
        duration,
        music_check: Some(check),
    })
}

/// Downbeats that are kept beats, shifted like them.
fn edit_downbeats(
    downs: &[f64],
    beats: &[f64],
    edit: &ValidBeatEdit,
    source: &SourceBeats,
) -> Vec<f64> {
    let kept: Vec<f64> = beats.iter().step_by(edit.every()).copied().collect();
    downs
        .iter()
        .filter(|d| kept.iter().any(|k| (*k - **d).abs() < 1e-9))
        .map(|d| d + edit.nudge())
        .filter(|t| *t >= 0.0 && *t <= source.duration)
        .collect()
}

/// Period (median interval), AFPR (mean interval) in frames and the tempo (`tempo`, or
/// from the median interval).
fn set_tempo(r: &mut Rhythm, times: &[f64], tempo: Option<f64>) {
    let median = median_interval(times);
    let mean = (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64;
    r.period = median * r.fps;
    r.afpr = mean * r.fps;
    r.tempo_bpm = tempo.unwrap_or(60.0 / median);
}

fn median_interval(times: &[f64]) -> f64 {
    let mut d: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    let n = d.len();
    if n % 2 == 1 {
        d[n / 2]
    } else {
        0.5 * (d[n / 2 - 1] + d[n / 2])
    }
}

/// Beat times as analysis frames (nearest frame, inside the clip, two beats on one frame
/// kept once).
fn to_frames(times: &[f64], fps: f64, frames: usize) -> Vec<usize> {
    let mut out: Vec<usize> = times
        .iter()
        .map(|t| ((t * fps).round() as usize).min(frames - 1))
        .collect();
    out.dedup();
    out
}

/// The onset envelope at the analysis rate: the maximum over each analysis frame's span
/// (a 30 fps frame covers ~3 envelope frames: a mean would halve the peaks).
fn resample_onset(onset: &Onset, fps: f64, frames: usize) -> Vec<f64> {
    let n = onset.values.len();
    (0..frames)
        .map(|k| {
            let t0 = (k as f64 - 0.5) / fps - onset.offset;
            let t1 = (k as f64 + 0.5) / fps - onset.offset;
            let i0 = (t0 * onset.fps).ceil().max(0.0) as usize;
            let i1 = ((t1 * onset.fps).floor().max(0.0) as usize).min(n.saturating_sub(1));
            if n == 0 || i0 > i1 {
                let i = ((k as f64 / fps - onset.offset) * onset.fps)
                    .round()
                    .clamp(0.0, n.saturating_sub(1) as f64) as usize;
                onset.values.get(i).copied().unwrap_or(0.0)
            } else {
                onset.values[i0..=i1].iter().copied().fold(0.0, f64::max)
            }
        })
        .collect()
}

/// A pulse train: 1 on the beats, 0 elsewhere (the curve of beats given as times).
fn pulses(beats: &[usize], frames: usize) -> Vec<f64> {
    let mut c = vec![0.0; frames];
    for &b in beats {
        c[b] = 1.0;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> TransferOptions {
        TransferOptions::builder().fps(30.0).check().unwrap()
    }

    #[test]
    fn beats_become_frames_and_the_edit_thins_and_shifts_them() {
        let times: Vec<f64> = (0..8).map(|k| 0.5 + 0.5 * k as f64).collect();
        let b = SourceBeats::from_times(times, Some(5.0), "list").unwrap();
        let r =
            analyse_source(Source::Beats(&b), &Default::default(), &opts(), "list", 0.0).unwrap();
        assert_eq!(r.rhythm.beats, vec![15, 30, 45, 60, 75, 90, 105, 120]);
        assert_eq!(r.rhythm.frames, 151);
        assert!((r.rhythm.tempo_bpm - 120.0).abs() < 1e-9);
        assert!((r.rhythm.period - 15.0).abs() < 1e-9);
        assert_eq!(r.kind, SourceKind::Beats);
        let edit = BeatEdit::new().every(2).nudge(-0.1).check().unwrap();
        let r = analyse_source(Source::Beats(&b), &edit, &opts(), "list", 0.0).unwrap();
        assert_eq!(r.rhythm.beats, vec![12, 42, 72, 102]);
        assert!((r.beat_times[0] - 0.4).abs() < 1e-12);
        assert!((r.rhythm.tempo_bpm - 60.0).abs() < 1e-9);
    }

    #[test]
    fn a_grid_spans_the_target_and_bad_input_is_named() {
        let grid = BpmGrid::new(120.0, 0.25).unwrap();
        let r = analyse_source(
            Source::Grid(grid),
            &Default::default(),
            &opts(),
            "grid",
            3.0,
        )
        .unwrap();
        // 3 s + 4 beats = 5 s: beats at 0.25, 0.75, ..., 4.75.
        assert_eq!(r.beat_times.len(), 10);
        assert!((r.beat_times[9] - 4.75).abs() < 1e-12);
        let e = SourceBeats::from_times(vec![1.0, 0.5], None, "m.txt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("m.txt") && e.contains("beat 1"), "{e}");
        assert!(SourceBeats::from_times(vec![1.0], None, "x").is_err());
        assert!(SourceBeats::from_times(vec![0.0, f64::NAN], None, "x").is_err());
        assert!(BeatEdit::new().every(0).check().is_err());
        assert!(BeatEdit::new().nudge(f64::INFINITY).check().is_err());
        let b = SourceBeats::from_times(vec![0.5, 1.0, 1.5], None, "three").unwrap();
        let edit = BeatEdit::new().every(3).check().unwrap();
        let e = analyse_source(Source::Beats(&b), &edit, &opts(), "three", 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("three") && e.contains("1 beat(s) left"), "{e}");
    }

    #[test]
    fn the_onset_envelope_keeps_its_peaks_at_the_analysis_rate() {
        let mut values = vec![0.0; 860];
        values[430] = 2.0; // 5 s at 86 fps
        let onset = Onset {
            values,
            fps: 86.0,
            offset: 0.0,
        };
        let c = resample_onset(&onset, 30.0, 301);
        let peak = c.iter().position(|v| *v == 2.0).unwrap();
        assert_eq!(peak, 150);
        assert_eq!(c.iter().filter(|v| **v > 0.0).count(), 1);
    }
}
