//! The settings of rhythm extraction, in the crate-wide convention
//! ([`onbeat_params::ParamGuard`]): [`RhythmParams`] has setters that cannot fail and
//! defaults that are the paper's choices (and ours where the paper is silent);
//! [`RhythmParams::check`] makes the [`ValidRhythmParams`] that run the extraction.

use onbeat_params::ParamGuard;

use crate::error::RhythmError;
use crate::tempo::{DEFAULT_PRIOR_CENTER_BPM, DEFAULT_PRIOR_SIGMA_OCT};
use crate::tempo_range::{TempoRange, TempoSettings};

/// Window length in seconds when none is given: W = 60 frames at the paper's 30 fps.
pub const DEFAULT_WINDOW_SECONDS: f64 = 2.0;
/// Tempo search range when the user gives none, in BPM: wide enough for any dance.
pub const DEFAULT_MIN_BPM: f64 = 40.0;
/// Upper end of the default tempo search range, in BPM.
pub const DEFAULT_MAX_BPM: f64 = 320.0;
/// Interval penalty weight of the beat DP (Ellis 2007 uses 100 on a unit-variance
/// strength envelope: a 20 % longer interval costs as much as a strong beat gains).
pub const DEFAULT_TIGHTNESS: f64 = 100.0;

/// Checked parameters of rhythm extraction: the only type that runs
/// [`ValidRhythmParams::extract`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidRhythmParams {
    pub(crate) window: Option<usize>,
    pub(crate) tempo: TempoSettings,
}

/// Parameters of rhythm extraction (unchecked; see [`RhythmParams::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RhythmParams(ValidRhythmParams);

impl Default for RhythmParams {
    fn default() -> Self {
        Self(ValidRhythmParams {
            window: None,
            tempo: TempoSettings {
                range: None,
                prior_center_bpm: DEFAULT_PRIOR_CENTER_BPM,
                prior_sigma_oct: DEFAULT_PRIOR_SIGMA_OCT,
                tightness: DEFAULT_TIGHTNESS,
            },
        })
    }
}

impl RhythmParams {
    /// The defaults: W = 2 s of frames, tempo searched in 40-320 BPM with the prior of
    /// [`crate::tempo`].
    pub fn new() -> Self {
        Self::default()
    }

    /// ST-PCA window length W in frames (default: 2 s at the clip's rate, 60 at 30 fps).
    pub fn window(mut self, frames: usize) -> Self {
        self.0.window = Some(frames);
        self
    }

    /// The user's tempo range in BPM: the beat period is searched only in it, and the
    /// tempo prior is centred at its geometric middle ([`TempoRange`]).
    pub fn tempo_range(mut self, min_bpm: f64, max_bpm: f64) -> Self {
        self.0.tempo.range = Some(TempoRange::new(min_bpm, max_bpm));
        self
    }

    /// Interval penalty weight of the beat DP (default [`DEFAULT_TIGHTNESS`]); larger
    /// keeps beats closer to the reference period, smaller follows the candidates.
    pub fn tightness(mut self, tightness: f64) -> Self {
        self.0.tempo.tightness = tightness;
        self
    }

    /// The log-normal tempo prior: centre in BPM and spread in octaves.
    pub fn tempo_prior(mut self, center_bpm: f64, sigma_octaves: f64) -> Self {
        self.0.tempo.prior_center_bpm = center_bpm;
        self.0.tempo.prior_sigma_oct = sigma_octaves;
        self
    }

    /// Checks the parameters (the one check, see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidRhythmParams, RhythmError> {
        ParamGuard::check(self)
    }

    /// Checks the parameters and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidRhythmParams, RhythmError> {
        ParamGuard::check_ref(self)
    }
}

impl ParamGuard for RhythmParams {
    type Checked = ValidRhythmParams;
    type Error = RhythmError;

    fn check_ref(&self) -> Result<&ValidRhythmParams, RhythmError> {
        let p = &self.0;
        let bad = |name: &'static str, reason: String| Err(RhythmError::BadParam { name, reason });
        if let Some(w) = p.window {
            if w < 4 {
                return bad("window", format!("{w} frames; at least 4 are needed"));
            }
        }
        p.tempo
            .check()
            .map_err(|(name, reason)| RhythmError::BadParam { name, reason })?;
        Ok(p)
    }

    fn check(self) -> Result<ValidRhythmParams, RhythmError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidRhythmParams {
    /// The window length for a clip at `fps`: the default's seconds at that rate, but
    /// never below the 4 frames an explicit window needs (at an absurdly low rate, e.g.
    /// 1e-300 fps, the default rounded to 0 frames and the ST-PCA panicked on an empty
    /// window: found by the binding fuzzer, tests/fuzz_regressions.rs).
    pub(crate) fn window_for(&self, fps: f64) -> usize {
        self.window
            .unwrap_or_else(|| ((DEFAULT_WINDOW_SECONDS * fps).round() as usize).max(4))
    }

    /// The tempo search range and prior centre in BPM.
    pub(crate) fn search_range(&self) -> (f64, f64, f64) {
        let (min, max) = self.tempo.search_range((DEFAULT_MIN_BPM, DEFAULT_MAX_BPM));
        (min, max, self.tempo.prior_center())
    }

    /// The user's tempo range, if one was given.
    pub fn tempo_range(&self) -> Option<TempoRange> {
        self.tempo.range
    }

    /// The explicit window length, if one was given.
    pub fn window(&self) -> Option<usize> {
        self.window
    }
}
