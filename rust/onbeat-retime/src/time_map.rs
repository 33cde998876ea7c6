//! A monotone time map from output time to target time through matched pairs.
//!
//! Each matched pair says "the target's feature point at target time `s_k` must be shown
//! at output time `t_k`" (the beat it was matched to). Between pairs the map is one of:
//!
//! - piecewise linear: constant speed per segment, a speed jump at each pair;
//! - monotone cubic Hermite with Fritsch–Carlson tangents: smooth speed, never running
//!   backwards, exact at the pairs; but the speed changes *at* the pairs, and the
//!   speed-dependent features (weight effort, density) of the output are the target's
//!   times that speed, so a shallow feature minimum can move off its beat;
//! - monotone quintic Hermite with zero acceleration at the pairs: smooth speed that is
//!   steady right at each pair, so a feature minimum stays on its beat to first order.
//!   Tangents: the mean of the neighbouring secants, capped at twice the smaller one,
//!   which keeps the quintic strictly increasing (its speed stays above
//!   `30 u^2 (1-u)^2 - 2 (|H1'| + |H4'|)` times the secant, positive inside).
//!
//! Measured (24 source/target pairs of CMU clips: 4 dances onto 6 walks and runs,
//! feature points found again on the output, |offset| to the matched beat in analysis
//! frames): a miss of more than 1 frame in 6 pairs with linear, 11 with cubic, 11 with
//! quintic. The smooth maps are exact more often (many offsets 0) but they change the
//! speed inside a segment, which creates new feature minima there that can displace the
//! one on the beat. Linear is therefore the default; its speed jumps fall on the
//! feature points, the calmest moments of the motion, where they show least.
//!
//! Outside the first and the last pair the map has slope 1 (the target plays at its own
//! speed: nothing before the first or after the last feature point needs re-timing) and
//! is clamped to the target's range `[0, duration]`: before the target's start the output
//! holds the first pose, after its end the last pose.

use serde::{Deserialize, Serialize};

use crate::{Result, RetimeError};

/// How the map runs between matched pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Straight segments: constant playback speed between two pairs (the default: the
    /// most robust at keeping feature points on their beats, see the module doc).
    #[default]
    Linear,
    /// Monotone cubic (Fritsch–Carlson): the playback speed changes smoothly.
    MonotoneCubic,
    /// Monotone quintic, zero acceleration at the pairs: smooth speed, steady at each
    /// matched feature point.
    MonotoneQuintic,
}

/// A monotone (non-decreasing) map from output time to target time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeMap {
    /// Output times of the pairs, strictly increasing.
    output: Vec<f64>,
    /// Target times of the pairs, strictly increasing.
    target: Vec<f64>,
    /// d target / d output at each pair (cubic only; slopes of the secants otherwise).
    tangents: Vec<f64>,
    interpolation: Interpolation,
    /// The target's duration: mapped times are clamped to `[0, target_duration]`.
    target_duration: f64,
}

impl TimeMap {
    /// Builds the map through `pairs` of `(target time, output time)`; both coordinates must
    /// be finite and strictly increasing (the matching is order preserving and one to one).
    /// `target_duration` bounds the mapped times.
    pub fn new(
        pairs: &[(f64, f64)],
        interpolation: Interpolation,
        target_duration: f64,
    ) -> Result<Self> {
        if pairs.is_empty() {
            return Err(RetimeError::NoPairs);
        }
        if !target_duration.is_finite() || target_duration < 0.0 {
            return Err(RetimeError::BadDuration(target_duration));
        }
        for (index, &(target, output)) in pairs.iter().enumerate() {
            if !target.is_finite() || !output.is_finite() {
                return Err(RetimeError::NonFinitePair {
                    index,
                    target,
                    output,
                });
            }
            if index > 0 {
                let (prev_target, prev_output) = pairs[index - 1];
                if target <= prev_target || output <= prev_output {
                    return Err(RetimeError::NotIncreasing {
                        index,
                        target,
                        output,
                        prev_target,
                        prev_output,
                    });
                }
            }
        }
        let target: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let output: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let tangents = match interpolation {
            Interpolation::Linear => Vec::new(),
            Interpolation::MonotoneCubic => fritsch_carlson(&output, &target),
            Interpolation::MonotoneQuintic => quintic_tangents(&output, &target),
        };
        Ok(Self {
            output,
            target,
            tangents,
            interpolation,
            target_duration,
        })
    }

    /// The interpolation between pairs.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The pairs as `(target time, output time)`.
    pub fn pairs(&self) -> Vec<(f64, f64)> {
        self.target
            .iter()
            .copied()
            .zip(self.output.iter().copied())
            .collect()
    }

    /// The target's duration the map is clamped to.
    pub fn target_duration(&self) -> f64 {
        self.target_duration
    }

    /// The output time at which the map reaches the target's end: after the last pair the
    /// target plays on at its own speed until it ends. Never before the last pair.
    pub fn output_end(&self) -> f64 {
        let n = self.output.len() - 1;
        self.output[n] + (self.target_duration - self.target[n]).max(0.0)
    }

    /// The target time shown at output time `t` (non-decreasing in `t`, exact at the
    /// pairs, clamped to `[0, target_duration]`). A NaN `t` gives NaN.
    pub fn target_time(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        let n = self.output.len();
        let raw = if t <= self.output[0] {
            self.target[0] + (t - self.output[0])
        } else if t >= self.output[n - 1] {
            self.target[n - 1] + (t - self.output[n - 1])
        } else {
            // Segment k with output[k] <= t < output[k + 1].
            let k = self.output.partition_point(|&o| o <= t) - 1;
            self.inside(k, t)
        };
        raw.clamp(0.0, self.target_duration)
    }

    /// Target times for output frames `0..frames` at `fps` frames per second.
    pub fn sample(&self, fps: f64, frames: usize) -> Vec<f64> {
        (0..frames)
            .map(|i| self.target_time(i as f64 / fps))
            .collect()
    }

    fn inside(&self, k: usize, t: f64) -> f64 {
        let (t0, t1) = (self.output[k], self.output[k + 1]);
        let (s0, s1) = (self.target[k], self.target[k + 1]);
        let h = t1 - t0;
        let u = (t - t0) / h;
        match self.interpolation {
            Interpolation::Linear => s0 + u * (s1 - s0),
            Interpolation::MonotoneCubic => {
                let (m0, m1) = (self.tangents[k], self.tangents[k + 1]);
                let u2 = u * u;
                let u3 = u2 * u;
                let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
                let h10 = u3 - 2.0 * u2 + u;
                let h01 = -2.0 * u3 + 3.0 * u2;
                let h11 = u3 - u2;
                // Clamp to the segment: the Hermite form is monotone but rounding may
                // step a hair outside it.
                (h00 * s0 + h10 * h * m0 + h01 * s1 + h11 * h * m1).clamp(s0, s1)
            }
            Interpolation::MonotoneQuintic => {
                let (m0, m1) = (self.tangents[k], self.tangents[k + 1]);
                let u3 = u * u * u;
                let u4 = u3 * u;
                let u5 = u4 * u;
                // Quintic Hermite basis with both end accelerations zero.
                let p1 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
                let v0 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
                let v1 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5;
                (s0 + (s1 - s0) * p1 + h * (m0 * v0 + m1 * v1)).clamp(s0, s1)
            }
        }
    }
}

/// Tangents of the monotone quintic: mean of the neighbouring secants (one-sided at the
/// ends), capped at twice the smaller neighbouring secant, the bound under which the
/// zero-acceleration quintic stays strictly increasing.
fn quintic_tangents(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let d: Vec<f64> = (0..n - 1)
        .map(|k| (y[k + 1] - y[k]) / (x[k + 1] - x[k]))
        .collect();
    (0..n)
        .map(|k| {
            let (left, right) = (d[k.saturating_sub(1)], d[k.min(n - 2)]);
            (0.5 * (left + right)).min(2.0 * left.min(right))
        })
        .collect()
}

/// Fritsch–Carlson tangents for strictly increasing data: the mean of the neighbouring
/// secants inside, the one-sided secant at the ends, then each segment's pair of tangents
/// scaled into the circle of radius 3 (in units of the secant) where the cubic is
/// guaranteed monotone.
fn fritsch_carlson(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let secants: Vec<f64> = (0..n - 1)
        .map(|k| (y[k + 1] - y[k]) / (x[k + 1] - x[k]))
        .collect();
    let mut m = vec![0.0; n];
    m[0] = secants[0];
    m[n - 1] = secants[n - 2];
    for k in 1..n - 1 {
        m[k] = 0.5 * (secants[k - 1] + secants[k]);
    }
    for k in 0..n - 1 {
        let d = secants[k];
        let a = m[k] / d;
        let b = m[k + 1] / d;
        let r2 = a * a + b * b;
        if r2 > 9.0 {
            let tau = 3.0 / r2.sqrt();
            m[k] = tau * a * d;
            m[k + 1] = tau * b * d;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn irregular_pairs() -> Vec<(f64, f64)> {
        // Very uneven speeds: 0.1x, 10x, 1x, 3x.
        vec![(1.0, 0.5), (1.1, 1.5), (3.1, 1.7), (4.0, 2.6), (7.0, 3.6)]
    }

    #[test]
    fn exact_at_pairs_and_monotone_for_both_interpolations() {
        for interp in ALL {
            let map = TimeMap::new(&irregular_pairs(), interp, 8.0).unwrap();
            for &(s, t) in &irregular_pairs() {
                assert!((map.target_time(t) - s).abs() < 1e-12, "{interp:?} at {t}");
            }
            let mut prev = f64::NEG_INFINITY;
            for i in 0..=10_000 {
                let t = -1.0 + i as f64 * 7.0 / 10_000.0;
                let s = map.target_time(t);
                assert!(s >= prev, "{interp:?}: map decreases at {t}: {s} < {prev}");
                assert!((0.0..=8.0).contains(&s));
                prev = s;
            }
        }
    }

    const ALL: [Interpolation; 3] = [
        Interpolation::Linear,
        Interpolation::MonotoneCubic,
        Interpolation::MonotoneQuintic,
    ];

    #[test]
    fn strictly_increasing_inside_segments() {
        for interp in ALL {
            let map = TimeMap::new(&irregular_pairs(), interp, 8.0).unwrap();
            for w in irregular_pairs().windows(2) {
                let (a, b) = (w[0].1, w[1].1);
                let mut prev = map.target_time(a);
                for i in 1..=1000 {
                    let s = map.target_time(a + (b - a) * i as f64 / 1000.0);
                    assert!(s > prev, "{interp:?}: flat spot in ({a}, {b})");
                    prev = s;
                }
            }
        }
    }

    #[test]
    fn quintic_speed_is_continuous_and_steady_at_the_pairs() {
        let pairs = irregular_pairs();
        let quintic = TimeMap::new(&pairs, Interpolation::MonotoneQuintic, 8.0).unwrap();
        let cubic = TimeMap::new(&pairs, Interpolation::MonotoneCubic, 8.0).unwrap();
        let e = 1e-4;
        let speed = |m: &TimeMap, t: f64| (m.target_time(t + e) - m.target_time(t)) / e;
        let accel = |m: &TimeMap, t: f64| {
            (m.target_time(t + e) - 2.0 * m.target_time(t) + m.target_time(t - e)) / (e * e)
        };
        for &(_, t) in &pairs[1..pairs.len() - 1] {
            let (before, after) = (speed(&quintic, t - e), speed(&quintic, t));
            assert!(
                (before - after).abs() < 1e-2 * before.max(after),
                "speed jumps at {t}: {before} vs {after}"
            );
            // Zero acceleration at the pair, where the cubic's is of order one.
            let (q, c) = (accel(&quintic, t), accel(&cubic, t));
            assert!(
                q.abs() < 1e-2 * c.abs().max(1.0),
                "acceleration {q} at {t} (cubic {c})"
            );
        }
    }

    #[test]
    fn slope_one_outside_then_clamped() {
        let map = TimeMap::new(&[(2.0, 3.0), (4.0, 5.0)], Interpolation::Linear, 6.0).unwrap();
        assert!((map.target_time(2.5) - 1.5).abs() < 1e-12);
        assert_eq!(map.target_time(0.0), 0.0); // 2 - 3 = -1, clamped
        assert!((map.target_time(6.0) - 5.0).abs() < 1e-12);
        assert_eq!(map.target_time(100.0), 6.0);
        assert!((map.output_end() - 7.0).abs() < 1e-12);
    }

    #[test]
    fn nan_and_infinite_times_do_not_panic() {
        let map = TimeMap::new(&irregular_pairs(), Interpolation::MonotoneCubic, 8.0).unwrap();
        assert!(map.target_time(f64::NAN).is_nan());
        assert_eq!(map.target_time(f64::INFINITY), 8.0);
        assert_eq!(map.target_time(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn single_pair_is_a_shift() {
        let map = TimeMap::new(&[(1.0, 2.0)], Interpolation::MonotoneCubic, 5.0).unwrap();
        assert!((map.target_time(3.0) - 2.0).abs() < 1e-12);
        assert!((map.output_end() - 6.0).abs() < 1e-12);
    }

    #[test]
    fn invalid_pairs_are_rejected() {
        assert_eq!(
            TimeMap::new(&[], Interpolation::Linear, 1.0),
            Err(RetimeError::NoPairs)
        );
        assert!(matches!(
            TimeMap::new(&[(1.0, 1.0), (1.0, 2.0)], Interpolation::Linear, 3.0),
            Err(RetimeError::NotIncreasing { index: 1, .. })
        ));
        assert!(matches!(
            TimeMap::new(&[(1.0, 1.0), (2.0, 0.5)], Interpolation::Linear, 3.0),
            Err(RetimeError::NotIncreasing { index: 1, .. })
        ));
        assert!(matches!(
            TimeMap::new(&[(f64::NAN, 1.0)], Interpolation::Linear, 3.0),
            Err(RetimeError::NonFinitePair { index: 0, .. })
        ));
        assert!(TimeMap::new(&[(1.0, 1.0)], Interpolation::Linear, f64::INFINITY).is_err());
    }
}
