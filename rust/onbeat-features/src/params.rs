//! Feature parameters (weights and key-moment filters) and the extraction itself.

use onbeat_motion::{JointPositions, ValidPositions};
use onbeat_params::ParamGuard;
use serde::Serialize;

use crate::minima::{filter_minima, local_minima, smooth};
use crate::raw::{normalise, raw_features};
use crate::{FeatureError, Preset};

/// Default Gaussian smoothing of the feature curve, seconds: none. Measured on the CMU
/// walks and jogs (see the crate documentation), smoothing by 1-3 frames removes no
/// more spurious minima than the prominence filter does, moves points by a frame, loses
/// the key moments near the clip's ends, and makes `curve` differ from the paper's `y`.
pub const DEFAULT_SMOOTHING: f64 = 0.0;
/// Default minimum time between two feature points, seconds: 0.2 s. Real walks show a
/// second, shallow minimum 3-4 frames after each step's main one (35_01: 10 raw minima
/// for 6 steps); no real step, run stride or dance beat (up to 300 BPM) is that short.
pub const DEFAULT_MIN_SEPARATION: f64 = 0.2;
/// Default minimum prominence of a feature point, as a fraction of the curve's range:
/// 0.1. Mocap jitter during still stretches makes many tiny minima (131_01, which starts
/// and ends standing: 28 raw minima, 10 with this filter); a step's valley rises by
/// 30-90 % of the range.
pub const DEFAULT_MIN_PROMINENCE: f64 = 0.1;
/// The curve's "range" for the prominence filter runs from its minimum to this quantile,
/// not to its maximum: a few frames of a spike (a fast stretch of a re-timed motion, a
/// mocap glitch) would otherwise raise the bar for every valley of the clip. Measured on
/// 31 CMU dance -> walk/run transfers (`cargo run --release -p onbeat --example
/// hits_sweep`): feature points of the output more than 1 frame off their beats, 16 of
/// 190 with the maximum, 5 with the 95th percentile; on the source clips themselves the
/// points found are the same for the walk preset (53 of 62 reference steps, 12 extra) and
/// 2 more extra on 10 walks for the run preset (`weights_sweep`).
pub const RANGE_QUANTILE: f64 = 0.95;

/// How to turn joint positions into feature points, checked: the weights `a1, a2, a3` of
/// weight effort, motion span and motion density, and the filters that keep only the real
/// key moments among the local minima of the combined curve. Made by
/// [`FeatureParams::check`]; the only type that runs [`ValidFeatureParams::extract`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValidFeatureParams {
    weights: [f64; 3],
    smoothing: f64,
    min_separation: f64,
    min_prominence: f64,
}

/// Feature parameters (unchecked; see [`FeatureParams::check`]): setters that cannot fail,
/// in the crate-wide convention ([`onbeat_params::ParamGuard`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureParams(ValidFeatureParams);

/// The features of a clip and its feature points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Features {
    /// Frame rate of the analysed positions.
    pub fps: f64,
    /// Number of frames.
    pub frames: usize,
    /// Weight effort per frame, normalised to [0, 1].
    pub effort: Vec<f64>,
    /// Motion span per frame, normalised to [0, 1].
    pub span: Vec<f64>,
    /// Motion density per frame, normalised to [0, 1].
    pub density: Vec<f64>,
    /// `y(i) = a1 we'(i) + a2 ms'(i) + a3 md'(i)`, smoothed when the parameters ask for
    /// it: the curve whose minima are `points`.
    pub curve: Vec<f64>,
    /// The feature points: local minima of `curve` that pass the filters (0-based frames,
    /// increasing).
    pub points: Vec<usize>,
    /// The weights used.
    pub weights: [f64; 3],
}

/// Each weight finite and in [0, 1], their sum 1 within 1e-6: the one weights check (the
/// facade and the binding hand custom weights here).
fn check_weights(a: [f64; 3]) -> Result<(), FeatureError> {
    let sum: f64 = a.iter().sum();
    let each_ok = a.iter().all(|w| w.is_finite() && (0.0..=1.0).contains(w));
    if each_ok && (sum - 1.0).abs() <= 1e-6 {
        Ok(())
    } else {
        Err(FeatureError::Weights { weights: a, sum })
    }
}

fn check_param(
    name: &'static str,
    value: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), FeatureError> {
    if value.is_finite() && (0.0..=hi).contains(&value) {
        Ok(())
    } else {
        Err(FeatureError::Param {
            name,
            value,
            expected,
        })
    }
}

impl FeatureParams {
    /// The weights of a preset, with the default filters.
    ///
    /// - walk `[0.3, 0.1, 0.6]` and run `[0.1, 0.1, 0.8]`: the walk has the larger a1, the
    ///   jog more a3, as ALGORITHM.md says, but both lead with density. Measured with
    ///   `--example weights_sweep` on 10 CMU walks (62 reference steps): `[0.3, 0.1, 0.6]`
    ///   puts a point within 3 frames of 53 steps with 12 points off-step, where an
    ///   effort-led `[0.6, 0.1, 0.3]` hits 48 with 18 off-step (every a1 >= 0.4 is
    ///   that bad; a1 <= 0.3 gives 53-55 hits). On 7 jogs (26 steps) every weight triple
    ///   with a2 <= 0.1 hits 23 with none off-step; a1 <= 0.1 is closest (0.5 frames mean).
    /// - dance `[0.6, 0.2, 0.2]`: a1 above 0.5, as the paper finds for dance "almost
    ///   always" (not measured here: we have no dance clips with annotated key moments).
    ///
    /// Span gets little weight: it peaks where the limbs are widest apart, i.e. *at* the
    /// steps, so it works against the two other features there (a2 = 0.2 adds off-step
    /// points on the jogs).
    pub fn preset(p: Preset) -> Self {
        let weights = match p {
            Preset::Walk => [0.3, 0.1, 0.6],
            Preset::Run => [0.1, 0.1, 0.8],
            Preset::Dance => [0.6, 0.2, 0.2],
        };
        FeatureParams(ValidFeatureParams {
            weights,
            smoothing: DEFAULT_SMOOTHING,
            min_separation: DEFAULT_MIN_SEPARATION,
            min_prominence: DEFAULT_MIN_PROMINENCE,
        })
    }

    /// User weights `[a1, a2, a3]` (effort, span, density), with the default filters.
    /// [`FeatureParams::check`] requires each finite and in [0, 1], summing to 1 within
    /// 1e-6.
    pub fn weights(a: [f64; 3]) -> Self {
        let mut p = Self::preset(Preset::Walk);
        p.0.weights = a;
        p
    }

    /// The weights `[a1, a2, a3]` as given (not yet checked).
    pub fn weights_of(&self) -> [f64; 3] {
        self.0.weights
    }

    /// Gaussian smoothing of the curve before its minima are taken, as a standard
    /// deviation in seconds (0 = none; at most 1 s).
    pub fn with_smoothing(mut self, seconds: f64) -> Self {
        self.0.smoothing = seconds;
        self
    }

    /// Minimum time between two feature points, seconds (0 = none; at most 5 s): of two
    /// closer minima only the lower is kept.
    pub fn with_min_separation(mut self, seconds: f64) -> Self {
        self.0.min_separation = seconds;
        self
    }

    /// Minimum prominence of a feature point as a fraction of the curve's range, from its
    /// minimum to its [`RANGE_QUANTILE`] quantile (0 = none; at most 1).
    pub fn with_min_prominence(mut self, fraction: f64) -> Self {
        self.0.min_prominence = fraction;
        self
    }

    /// Checks every parameter (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidFeatureParams, FeatureError> {
        ParamGuard::check(self)
    }

    /// Checks every parameter and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidFeatureParams, FeatureError> {
        ParamGuard::check_ref(self)
    }

    /// Checks the parameters and the positions, then [`ValidFeatureParams::extract`]: for
    /// callers that hold neither checked.
    pub fn extract(&self, positions: &JointPositions) -> Result<Features, FeatureError> {
        let params = self.check_ref()?;
        params.extract(&positions.clone().check()?)
    }
}

impl ParamGuard for FeatureParams {
    type Checked = ValidFeatureParams;
    type Error = FeatureError;

    fn check_ref(&self) -> Result<&ValidFeatureParams, FeatureError> {
        let p = &self.0;
        check_weights(p.weights)?;
        check_param("smoothing", p.smoothing, 1.0, "in [0, 1] seconds")?;
        check_param("min_separation", p.min_separation, 5.0, "in [0, 5] seconds")?;
        check_param("min_prominence", p.min_prominence, 1.0, "in [0, 1]")?;
        Ok(p)
    }

    fn check(self) -> Result<ValidFeatureParams, FeatureError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidFeatureParams {
    /// The weights `[a1, a2, a3]`.
    pub fn weights(&self) -> [f64; 3] {
        self.weights
    }

    /// The smoothing, seconds.
    pub fn smoothing(&self) -> f64 {
        self.smoothing
    }

    /// The minimum separation, seconds.
    pub fn min_separation(&self) -> f64 {
        self.min_separation
    }

    /// The minimum prominence, fraction of the curve's range.
    pub fn min_prominence(&self) -> f64 {
        self.min_prominence
    }

    /// Extract the features and feature points of `positions` (global positions at the
    /// analysis rate; the root is removed here with
    /// [`JointPositions::relative_to_root`], after a root on the floor is replaced by the
    /// hips, [`JointPositions::rooted_at_hips`]).
    pub fn extract(&self, positions: &ValidPositions) -> Result<Features, FeatureError> {
        const NEEDED: usize = 3;
        let frames = positions.frames();
        if frames < NEEDED {
            return Err(FeatureError::TooFewFrames {
                frames,
                needed: NEEDED,
            });
        }

        // A root on the floor (game rigs) is left out: relative to it a static root's
        // travel would count as effort everywhere (onbeat-motion, `rooted_at_hips`).
        let rooted = positions.rooted_at_hips();
        let relative = rooted.relative_to_root();
        let raw = raw_features(&relative.data, rooted.joints(), frames);
        let effort = normalise(&raw.effort);
        let span = normalise(&raw.span);
        let density = normalise(&raw.density);
        let [a1, a2, a3] = self.weights;
        let combined: Vec<f64> = (0..frames)
            .map(|i| a1 * effort[i] + a2 * span[i] + a3 * density[i])
            .collect();
        let curve = smooth(&combined, self.smoothing * positions.fps);

        let lo = curve.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = quantile(&curve, RANGE_QUANTILE);
        let separation = (self.min_separation * positions.fps).round() as usize;
        let minima = local_minima(&curve);
        let points = filter_minima(&curve, &minima, self.min_prominence * (hi - lo), separation);
        if points.is_empty() {
            return Err(FeatureError::NoMinima { frames });
        }
        Ok(Features {
            fps: positions.fps,
            frames,
            effort,
            span,
            density,
            curve,
            points,
            weights: self.weights,
        })
    }
}

/// The `q` quantile of `values` (nearest rank; `values` finite and not empty).
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    *sorted.select_nth_unstable_by(k, f64::total_cmp).1
}
