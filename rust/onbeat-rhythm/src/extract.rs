//! The pipeline of [`RhythmParams::extract`] and its result [`Rhythm`].

use onbeat_motion::{JointPositions, ValidPositions};
use serde::Serialize;

use crate::error::RhythmError;
use crate::extrema::local_extrema;
use crate::level::LevelEvidence;
use crate::params::{RhythmParams, ValidRhythmParams};
use crate::signals::motion_signals;
use crate::tempo::{self, TempoCandidate, TempoSearch};
use crate::{beats, steps, stpca};

/// Rhythm points of a motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rhythm {
    /// Frame rate of the analysed positions.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// The joined ST-PCA curve (one value per frame).
    pub curve: Vec<f64>,
    /// Local extrema of the curve (frame numbers, 0-based).
    pub candidates: Vec<usize>,
    /// Final beats (frames, increasing).
    pub beats: Vec<usize>,
    /// Reference beat period P, in frames.
    pub period: f64,
    /// Mean interval between consecutive beats, in frames.
    pub afpr: f64,
    /// `60 * fps / period`.
    pub tempo_bpm: f64,
    /// ST-PCA window length used, in frames.
    pub window: usize,
    /// The tempo candidates considered (best first), to judge the metrical level.
    pub tempo_candidates: Vec<TempoCandidate>,
    /// Per-signal metrical support at the chosen period (signal name, value).
    pub tempo_votes: Vec<(String, f64)>,
    /// Which evidence chose the beat level (periodicity, steps or the prior).
    pub level_evidence: LevelEvidence,
    /// Frames where a foot starts a step (both feet), the step evidence.
    pub steps: Vec<usize>,
}

impl RhythmParams {
    /// Checks the parameters and the positions (global joint positions at the analysis
    /// rate), then [`ValidRhythmParams::extract`]: for callers that hold neither checked.
    pub fn extract(&self, positions: &JointPositions) -> Result<Rhythm, RhythmError> {
        let params = self.check_ref()?;
        params.extract(&positions.clone().check()?)
    }
}

impl ValidRhythmParams {
    /// Extract the rhythm of `positions` (global joint positions at the analysis rate).
    pub fn extract(&self, positions: &ValidPositions) -> Result<Rhythm, RhythmError> {
        let fps = positions.fps;
        let frames = positions.frames();
        let window = self.window_for(fps);
        if frames < window {
            return Err(RhythmError::TooShort {
                frames,
                window,
                seconds: window as f64 / fps,
                fps,
            });
        }
        // A root on the floor (game rigs) is left out and the hips take its place.
        let rooted = positions.rooted_at_hips();
        let positions: &JointPositions = &rooted;
        let pos = positions.without_root_horizontal();
        let dim = 3 * pos.joints();
        let flat: Vec<f64> = pos.data.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
        let curve = stpca::stpca_curve(&flat, dim, window);
        let scale = curve.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let pos_scale = flat.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        let extrema = if scale > 1e-9 * pos_scale {
            local_extrema(&curve, 1e-9 * scale)
        } else {
            Vec::new()
        };
        if extrema.is_empty() {
            return Err(RhythmError::NoExtrema { frames });
        }
        let signals = motion_signals(&pos, &curve);
        let steps = steps::steps(positions);
        let (min_bpm, max_bpm, center) = self.search_range();
        let search = TempoSearch {
            fps,
            min_bpm,
            max_bpm,
            prior_center_bpm: center,
            prior_sigma_oct: self.tempo.prior_sigma_oct,
            step_period: steps.period,
            user_range: self.tempo.range.is_some(),
        };
        let estimate = tempo::estimate(&signals, &search);
        let period = estimate.period;
        // Dips of the joints' overall speed and of the hips' height mark the beats (the
        // signals marked `dips`); the feet's and hands' own dips made the salsa partners'
        // beats agree less (feet, speed, hips: 61 %; speed and hips: 83 % within 2 frames).
        let dip_signals: Vec<&[f64]> = signals
            .iter()
            .filter(|s| s.dips)
            .map(|s| s.values.as_slice())
            .collect();
        let envelope = beats::strength_envelope(frames, &extrema, &dip_signals);
        let beats = beats::track(&envelope, period, self.tempo.tightness);
        if beats.len() < 2 {
            return Err(RhythmError::TooFewBeats {
                beats: beats.len(),
                frames,
                min_bpm,
                max_bpm,
            });
        }
        let afpr = (beats[beats.len() - 1] - beats[0]) as f64 / (beats.len() - 1) as f64;
        Ok(Rhythm {
            fps,
            frames,
            curve,
            candidates: extrema.iter().map(|e| e.frame).collect(),
            beats,
            period,
            afpr,
            tempo_bpm: 60.0 * fps / period,
            window,
            tempo_candidates: estimate.candidates,
            tempo_votes: estimate.votes,
            level_evidence: estimate.level,
            steps: steps.onsets,
        })
    }
}
