//! The settings of music beat tracking, in the crate-wide `Params -> check() ->
//! ValidParams` convention ([`onbeat_params::ParamGuard`]): [`MusicParams`] is a builder
//! that anyone may fill in; only
//! [`MusicParams::check`] makes a [`ValidMusicParams`], and only that runs an analysis,
//! so a bad value is reported once, with its name, before any work is done.

use onbeat_params::ParamGuard;
use onbeat_rhythm::{TempoRange, TempoSettings};

use crate::error::MusicError;

/// Default tempo search range, BPM (librosa searches up to 320). This is a default
/// search range, not a validity limit: a user's range obeys the one rule of
/// [`TempoRange::check`] (10-1000 BPM), the same as for motion.
pub const DEFAULT_TEMPO_RANGE: (f64, f64) = (40.0, 240.0);
/// Centre of the log-normal tempo prior, BPM (librosa's `start_bpm`).
pub const DEFAULT_PRIOR_CENTER_BPM: f64 = 120.0;
/// Spread of the tempo prior, octaves (librosa's `std_bpm=1`).
pub const DEFAULT_PRIOR_SIGMA_OCT: f64 = 1.0;
/// Interval penalty of the beat DP (librosa's and Ellis 2007's `tightness`).
pub const DEFAULT_TIGHTNESS: f64 = 100.0;
/// Shortest music analysed, seconds: two tempogram windows' worth of beats is not
/// needed, but fewer than ~4 beats at 40 BPM cannot define a tempo.
pub const DEFAULT_MIN_SECONDS: f64 = 3.0;

/// Checked parameters: the only way to run an analysis (see [`ValidMusicParams::analyze`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ValidMusicParams {
    tempo: TempoSettings,
    follow_tempo: bool,
    trim: bool,
    min_seconds: f64,
}

/// Parameters of music beat tracking (unchecked; see [`MusicParams::check`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MusicParams(ValidMusicParams);

impl Default for MusicParams {
    fn default() -> Self {
        Self(ValidMusicParams {
            tempo: TempoSettings {
                range: None,
                prior_center_bpm: DEFAULT_PRIOR_CENTER_BPM,
                prior_sigma_oct: DEFAULT_PRIOR_SIGMA_OCT,
                tightness: DEFAULT_TIGHTNESS,
            },
            follow_tempo: true,
            trim: true,
            min_seconds: DEFAULT_MIN_SECONDS,
        })
    }
}

impl MusicParams {
    /// The defaults (librosa's where it has one).
    pub fn new() -> Self {
        Self::default()
    }

    /// Search the tempo only in `min..max` BPM; the prior is centred at their geometric
    /// mean. The same [`TempoRange`] and the same rule as onbeat-rhythm's for motion.
    pub fn tempo_range(mut self, min_bpm: f64, max_bpm: f64) -> Self {
        self.0.tempo.range = Some(TempoRange::new(min_bpm, max_bpm));
        self
    }

    /// The log-normal tempo prior: centre (BPM) and spread (octaves).
    pub fn tempo_prior(mut self, center_bpm: f64, sigma_oct: f64) -> Self {
        self.0.tempo.prior_center_bpm = center_bpm;
        self.0.tempo.prior_sigma_oct = sigma_oct;
        self
    }

    /// Interval penalty of the DP: larger keeps beats closer to the local tempo.
    pub fn tightness(mut self, tightness: f64) -> Self {
        self.0.tempo.tightness = tightness;
        self
    }

    /// Follow tempo changes (default) or track against one global tempo (librosa's way).
    pub fn follow_tempo(mut self, follow: bool) -> Self {
        self.0.follow_tempo = follow;
        self
    }

    /// Drop weak beats at the start and end (librosa's `trim`, default on).
    pub fn trim(mut self, trim: bool) -> Self {
        self.0.trim = trim;
        self
    }

    /// Shortest clip analysed, seconds.
    pub fn min_seconds(mut self, seconds: f64) -> Self {
        self.0.min_seconds = seconds;
        self
    }

    /// Check every parameter and return the validated set.
    pub fn check(self) -> Result<ValidMusicParams, MusicError> {
        ParamGuard::check(self)
    }

    /// Check without consuming (linfa's `check_ref`).
    pub fn check_ref(&self) -> Result<&ValidMusicParams, MusicError> {
        ParamGuard::check_ref(self)
    }
}

impl ParamGuard for MusicParams {
    type Checked = ValidMusicParams;
    type Error = MusicError;

    fn check_ref(&self) -> Result<&ValidMusicParams, MusicError> {
        let p = &self.0;
        let bad = |name: &'static str, reason: String| Err(MusicError::BadParam { name, reason });
        if let Err((name, reason)) = p.tempo.check() {
            return bad(name, reason);
        }
        if !(p.min_seconds.is_finite() && p.min_seconds >= 1.0) {
            return bad(
                "min_seconds",
                format!("{} s; it must be finite and at least 1 s", p.min_seconds),
            );
        }
        Ok(p)
    }

    fn check(self) -> Result<ValidMusicParams, MusicError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidMusicParams {
    /// Tempo search range, BPM.
    pub fn tempo_range(&self) -> (f64, f64) {
        self.tempo.search_range(DEFAULT_TEMPO_RANGE)
    }

    /// Prior centre (BPM) and spread (octaves); the centre is the range's geometric
    /// middle when the user gave a range.
    pub fn prior(&self) -> (f64, f64) {
        (self.tempo.prior_center(), self.tempo.prior_sigma_oct)
    }

    /// DP interval penalty.
    pub fn tightness(&self) -> f64 {
        self.tempo.tightness
    }

    /// Whether the local tempo is followed.
    pub fn follow_tempo(&self) -> bool {
        self.follow_tempo
    }

    /// Whether weak edge beats are trimmed.
    pub fn trim(&self) -> bool {
        self.trim
    }

    /// Shortest clip analysed, seconds.
    pub fn min_seconds(&self) -> f64 {
        self.min_seconds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_values_are_named() {
        let e = MusicParams::new()
            .tempo_range(200.0, 100.0)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("tempo_range"), "{e}");
        let e = MusicParams::new().tightness(f64::NAN).check().unwrap_err();
        assert!(e.to_string().contains("tightness"), "{e}");
        let e = MusicParams::new()
            .tempo_prior(0.0, 1.0)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("tempo_prior"), "{e}");
        let e = MusicParams::new().min_seconds(0.1).check().unwrap_err();
        assert!(e.to_string().contains("min_seconds"), "{e}");
        assert!(MusicParams::new().check().is_ok());
    }

    #[test]
    fn the_tempo_rule_is_the_motion_one() {
        for (lo, hi) in [(5.0, 9.0), (90.0, 2000.0), (150.0, 90.0), (90.0, 150.0)] {
            let music = MusicParams::new().tempo_range(lo, hi).check().map(|_| ());
            let motion = onbeat_rhythm::RhythmParams::new()
                .tempo_range(lo, hi)
                .check()
                .map(|_| ());
            assert_eq!(music.is_ok(), motion.is_ok(), "{lo}-{hi}");
            if let (Err(a), Err(b)) = (music, motion) {
                let reason = TempoRange::new(lo, hi).check().unwrap_err().to_string();
                assert!(a.to_string().contains(&reason), "{a}");
                assert!(b.to_string().contains(&reason), "{b}");
            }
        }
    }
}
