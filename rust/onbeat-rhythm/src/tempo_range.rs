//! The user's tempo range: one type and one rule for motion (this crate) and music
//! (onbeat-music), so that both accept the same ranges.

use std::fmt;

/// Slowest and fastest tempo a user may ask for, BPM. Wider than any music or dance: a
/// slow waltz is ~90 BPM at the beat level, drum and bass ~175; the limits only stop
/// nonsense (a 1 BPM range would search periods of a minute, 5000 BPM periods shorter
/// than a frame at 30 fps), which is why they are the same for motion and music.
pub const SUPPORTED_BPM: (f64, f64) = (10.0, 1000.0);

/// A tempo range in BPM: the beat period is searched only in it and the tempo prior is
/// centred at its geometric middle. Plain data; [`TempoRange::check`] is the one check,
/// run by the `check` of the parameters that hold it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TempoRange {
    pub min_bpm: f64,
    pub max_bpm: f64,
}

/// Why a tempo range was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TempoRangeError {
    pub range: TempoRange,
    problem: &'static str,
}

impl fmt::Display for TempoRangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let TempoRange { min_bpm, max_bpm } = self.range;
        write!(f, "{min_bpm}-{max_bpm} BPM; {}", self.problem)
    }
}

impl std::error::Error for TempoRangeError {}

/// What the tempo searches of motion (this crate) and music (onbeat-music) are both
/// given: the user's range, the log-normal tempo prior and the beat DP's tightness. One
/// check and one rule for where the prior is centred, so that both crates accept the same
/// settings and use them the same way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TempoSettings {
    /// The user's tempo range, if any.
    pub range: Option<TempoRange>,
    /// Centre of the tempo prior, BPM (used when there is no range).
    pub prior_center_bpm: f64,
    /// Spread of the tempo prior, octaves.
    pub prior_sigma_oct: f64,
    /// Interval penalty of the beat DP.
    pub tightness: f64,
}

impl TempoSettings {
    /// The range by [`TempoRange::check`], the prior's centre and spread positive and
    /// finite, the tightness finite and >= 0. The error is the parameter's name
    /// (`tempo_range`, `tempo_prior` or `tightness`) and why it was refused.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if let Some(range) = self.range {
            range.check().map_err(|e| ("tempo_range", e.to_string()))?;
        }
        if !(self.prior_center_bpm.is_finite() && self.prior_center_bpm > 0.0) {
            return Err((
                "tempo_prior",
                format!(
                    "centre {} BPM; it must be positive and finite",
                    self.prior_center_bpm
                ),
            ));
        }
        if !(self.prior_sigma_oct.is_finite() && self.prior_sigma_oct > 0.0) {
            return Err((
                "tempo_prior",
                format!(
                    "spread {} octaves; it must be positive and finite",
                    self.prior_sigma_oct
                ),
            ));
        }
        if !(self.tightness.is_finite() && self.tightness >= 0.0) {
            return Err((
                "tightness",
                format!("{}; it must be finite and >= 0", self.tightness),
            ));
        }
        Ok(())
    }

    /// The range searched, `(min, max)` BPM: the user's, else `default`.
    pub fn search_range(&self, default: (f64, f64)) -> (f64, f64) {
        self.range.map_or(default, |r| (r.min_bpm, r.max_bpm))
    }

    /// The prior's centre, BPM: the user's range's geometric middle, else the prior's own.
    pub fn prior_center(&self) -> f64 {
        self.range.map_or(self.prior_center_bpm, |r| r.center_bpm())
    }
}

impl TempoRange {
    /// `min_bpm..max_bpm`.
    pub fn new(min_bpm: f64, max_bpm: f64) -> Self {
        TempoRange { min_bpm, max_bpm }
    }

    /// Both ends positive and finite, the minimum below the maximum, both within
    /// [`SUPPORTED_BPM`].
    pub fn check(&self) -> Result<(), TempoRangeError> {
        let (lo, hi) = (self.min_bpm, self.max_bpm);
        let problem = if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
            "both ends must be positive and finite"
        } else if lo >= hi {
            "the minimum must be below the maximum"
        } else if lo < SUPPORTED_BPM.0 || hi > SUPPORTED_BPM.1 {
            "supported tempi are 10-1000 BPM"
        } else {
            return Ok(());
        };
        Err(TempoRangeError {
            range: *self,
            problem,
        })
    }

    /// The geometric middle, where a user's range centres the tempo prior.
    pub fn center_bpm(&self) -> f64 {
        (self.min_bpm * self.max_bpm).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_rule_for_every_range() {
        assert!(TempoRange::new(90.0, 150.0).check().is_ok());
        assert!(TempoRange::new(10.0, 1000.0).check().is_ok());
        for (lo, hi, says) in [
            (150.0, 90.0, "below the maximum"),
            (0.0, 90.0, "positive and finite"),
            (f64::NAN, 90.0, "positive and finite"),
            (90.0, f64::INFINITY, "positive and finite"),
            (5.0, 90.0, "10-1000"),
            (90.0, 2000.0, "10-1000"),
        ] {
            let e = TempoRange::new(lo, hi).check().unwrap_err().to_string();
            assert!(e.contains(says), "{lo}-{hi}: {e}");
        }
        assert!((TempoRange::new(60.0, 240.0).center_bpm() - 120.0).abs() < 1e-12);
    }
}
