//! A monotone time map from output time to target time through matched pairs.
//!
//! Each matched pair says "the target's feature point at target time `s_k` must be shown
//! at output time `t_k`" (the beat it was matched to). Between pairs the map is one of:
//!
//! - steady (the default, [`crate::steady`]): the playback speed is constant on a short
//!   plateau around each pair and changes smoothly between pairs, never dipping below the
//!   plateaus;
//! - piecewise linear: constant speed per segment, a speed jump at each pair;
//! - monotone cubic Hermite with Fritsch–Carlson tangents: smooth speed, never running
//!   backwards, exact at the pairs; but the speed changes *at* the pairs;
//! - monotone quintic Hermite with zero acceleration at the pairs: smooth speed that is
//!   steady right at each pair (to first order). Tangents: the mean of the neighbouring
//!   secants, capped at twice the smaller one, which keeps the quintic strictly
//!   increasing (its speed stays above `30 u^2 (1-u)^2 - 2 (|H1'| + |H4'|)` times the
//!   secant, positive inside).
//!
//! Why the speed at the pairs matters: weight effort and motion density are speeds, so
//! the output's feature curve is the target's times the playback speed; a speed that
//! changes at a pair tilts the valley the feature point sits in and a shallow valley's
//! lowest frame slides off the beat, while a speed that dips between pairs makes new
//! valleys there. Measured (31 source/target pairs of CMU clips: 4 dances onto 8 walks
//! and runs, feature points found again on the output, `cargo run --release -p onbeat
//! --example hits_sweep -- MAP`): matched points more than 1 analysis frame off their
//! beats, steady 5 of 190 (4 pairs), linear 11 (8 pairs), quintic 23 (14), cubic 27 (15).
//!
//! Before the first pair and after the last the target plays at its own speed (slope 1;
//! the steady map reaches it from the pair's plateau speed over 0.3 s), before the first
//! pair slower if the target has too little motion before its first feature point to
//! fill the output's lead-in: the output starts on the target's first frame rather than
//! holding it, down to [`TimeMap::with_slowest_lead_in`] (the pace's `min_speed` in the
//! pipeline), below which it waits on that frame and then plays into the first pair at
//! that speed. After the last pair it plays until the target ends. Mapped times are
//! clamped to the target's range `[0, duration]`.

use serde::{Deserialize, Serialize};

use crate::slopes::{per_point, secants};
use crate::{steady, Result, RetimeError};

/// How the map runs between matched pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Straight segments: constant playback speed between two pairs.
    Linear,
    /// Monotone cubic (Fritsch–Carlson): the playback speed changes smoothly.
    #[serde(rename = "cubic", alias = "monotone_cubic")]
    MonotoneCubic,
    /// Monotone quintic, zero acceleration at the pairs: smooth speed, steady at each
    /// matched feature point.
    #[serde(rename = "quintic", alias = "monotone_quintic")]
    MonotoneQuintic,
    /// Steady speed over a short plateau around each pair, the speed changes (smoothly)
    /// between them (the default: the most robust at keeping feature points on their
    /// beats, see the module doc).
    #[default]
    Steady,
}

impl Interpolation {
    /// Every interpolation, in [`Interpolation::NAMES`]'s order.
    pub const ALL: [Interpolation; 4] = [
        Interpolation::Steady,
        Interpolation::Linear,
        Interpolation::MonotoneCubic,
        Interpolation::MonotoneQuintic,
    ];
    /// Every name (the default first): what [`Interpolation::name`] gives and `FromStr`
    /// and serde accept; the CLI's `--interpolation`, the binding's and the add-on's.
    pub const NAMES: [&'static str; 4] = ["steady", "linear", "cubic", "quintic"];

    /// The name of the time map on the command line, in reports and in Python.
    pub fn name(self) -> &'static str {
        let k = Self::ALL.iter().position(|&i| i == self).unwrap_or(0);
        Self::NAMES[k]
    }
}

impl std::fmt::Display for Interpolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Interpolation {
    type Err = RetimeError;
    /// One of [`Interpolation::NAMES`], in any case.
    fn from_str(s: &str) -> Result<Self> {
        let lower = s.trim().to_ascii_lowercase();
        Self::NAMES
            .iter()
            .position(|n| *n == lower)
            .map(|k| Self::ALL[k])
            .ok_or_else(|| RetimeError::UnknownInterpolation(s.to_string()))
    }
}

/// `speed` if it can be a slowest lead-in speed ([`TimeMap::with_slowest_lead_in`]): in
/// `[0, 1]` target seconds per output second (NaN is not).
pub(crate) fn check_slowest_lead_in(speed: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&speed) {
        Ok(speed)
    } else {
        Err(RetimeError::BadSpeed(speed))
    }
}

/// A monotone (non-decreasing) map from output time to target time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeMap {
    /// Output times of the pairs, strictly increasing.
    output: Vec<f64>,
    /// Target times of the pairs, strictly increasing.
    target: Vec<f64>,
    /// d target / d output at each pair (cubic and quintic tangents, steady plateau
    /// speeds; empty for linear).
    tangents: Vec<f64>,
    interpolation: Interpolation,
    /// The target's duration: mapped times are clamped to `[0, target_duration]`.
    target_duration: f64,
    /// The slowest the lead-in plays ([`TimeMap::with_slowest_lead_in`]; 0: as slow as
    /// it must to start on the target's first frame).
    #[serde(default)]
    slowest_lead_in: f64,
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
            Interpolation::Steady => steady::plateau_speeds(&output, &target),
        };
        Ok(Self {
            output,
            target,
            tangents,
            interpolation,
            target_duration,
            slowest_lead_in: 0.0,
        })
    }

    /// The map with a lead-in that never plays slower than `speed` (target seconds per
    /// output second, in `[0, 1]`; the pace's `min_speed`): when the target has too little
    /// motion before its first pair to fill the output's lead-in even at that speed, the
    /// output holds the target's first frame until it can play into the first pair at
    /// `speed`. Without it the whole lead-in slows: a song's 8 s intro before the first
    /// beat played a walk's first 0.57 s at 0.07x. A short wait on the first pose reads
    /// as a dancer waiting for the music; slow motion over the intro does not.
    pub fn with_slowest_lead_in(mut self, speed: f64) -> Result<Self> {
        self.slowest_lead_in = check_slowest_lead_in(speed)?;
        Ok(self)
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
    /// target plays on (at its own speed, reached smoothly for the steady map) until it
    /// ends. Never before the last pair.
    pub fn output_end(&self) -> f64 {
        let n = self.output.len() - 1;
        let rest = (self.target_duration - self.target[n]).max(0.0);
        self.output[n] + self.edge(n).time_for(rest)
    }

    /// The run away from pair `k` (the first or the last): from the steady map's plateau
    /// speed back to the target's own, or the target's own speed throughout (`p = 1`) for
    /// the other maps.
    fn edge(&self, k: usize) -> steady::Edge {
        let p = match self.interpolation {
            Interpolation::Steady => self.tangents[k],
            _ => 1.0,
        };
        steady::Edge { p }
    }

    /// The target time shown at output time `t` (non-decreasing in `t`, exact at the
    /// pairs, clamped to `[0, target_duration]`). A NaN `t` gives NaN.
    pub fn target_time(&self, t: f64) -> f64 {
        if t.is_nan() {
            return f64::NAN;
        }
        let n = self.output.len();
        let raw = if t <= self.output[0] {
            self.lead_in(t)
        } else if t >= self.output[n - 1] {
            self.target[n - 1] + self.edge(n - 1).distance(t - self.output[n - 1])
        } else {
            // Segment k with output[k] <= t < output[k + 1].
            let k = self.output.partition_point(|&o| o <= t) - 1;
            self.inside(k, t)
        };
        raw.clamp(0.0, self.target_duration)
    }

    /// The map before the first pair (`t <= output[0]`): the target at its own speed (the
    /// steady map: from its first plateau's speed, smoothly) when it has enough motion
    /// before its first feature point to fill the output's lead-in; else at the constant
    /// speed that starts the output on the target's first frame, rather than holding that
    /// frame (a held pose has no speed, which would flatten the curve the first feature
    /// point sits in), but no slower than [`TimeMap::with_slowest_lead_in`]: below it the
    /// first frame is held (the clamp at 0 of [`TimeMap::target_time`]) until the target
    /// can play into its first pair at that speed.
    fn lead_in(&self, t: f64) -> f64 {
        let (t0, s0) = (self.output[0], self.target[0]);
        let edge = self.edge(0);
        if edge.distance(t0.max(0.0)) <= s0 {
            s0 - edge.distance(t0 - t)
        } else {
            s0 + (t - t0) * edge.p.min(s0 / t0).max(self.slowest_lead_in)
        }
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
            Interpolation::Steady => {
                let segment = steady::Segment {
                    h,
                    length: s1 - s0,
                    p0: self.tangents[k],
                    p1: self.tangents[k + 1],
                };
                (s0 + segment.distance(t - t0)).clamp(s0, s1)
            }
        }
    }
}

/// Tangents of the monotone quintic: mean of the neighbouring secants (one-sided at the
/// ends), capped at twice the smaller neighbouring secant, the bound under which the
/// zero-acceleration quintic stays strictly increasing.
fn quintic_tangents(x: &[f64], y: &[f64]) -> Vec<f64> {
    per_point(x, y, |left, right| {
        (0.5 * (left + right)).min(2.0 * left.min(right))
    })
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
    let secants = secants(x, y);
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

    const ALL: [Interpolation; 4] = [
        Interpolation::Linear,
        Interpolation::MonotoneCubic,
        Interpolation::MonotoneQuintic,
        Interpolation::Steady,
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
    fn steady_speed_is_constant_around_the_pairs_and_never_dips_between() {
        let pairs = irregular_pairs();
        let map = TimeMap::new(&pairs, Interpolation::Steady, 8.0).unwrap();
        let e = 1e-5;
        let speed = |t: f64| (map.target_time(t + e) - map.target_time(t - e)) / (2.0 * e);
        for k in 1..pairs.len() - 1 {
            let t = pairs[k].1;
            // The plateau: a quarter of the shorter neighbouring segment at most.
            let w = crate::steady::PLATEAU
                .min(0.25 * (t - pairs[k - 1].1))
                .min(0.25 * (pairs[k + 1].1 - t));
            let at = speed(t);
            for i in 1..10 {
                let u = w * i as f64 / 10.0 - e;
                assert!((speed(t - u) - at).abs() < 1e-6 * at, "at {t} - {u}");
                assert!((speed(t + u) - at).abs() < 1e-6 * at, "at {t} + {u}");
            }
        }
        for w in pairs.windows(2) {
            let (a, b) = (w[0].1, w[1].1);
            let floor = speed(a + 1e-4).min(speed(b - 1e-4));
            for i in 1..100 {
                let t = a + (b - a) * i as f64 / 100.0;
                assert!(speed(t) >= floor * (1.0 - 1e-6), "dip at {t}");
            }
        }
    }

    #[test]
    fn the_lead_in_slows_rather_than_holding_the_first_pose() {
        // The first feature point 0.5 s into the target must show 2 s into the output.
        for interp in ALL {
            let map = TimeMap::new(&[(0.5, 2.0), (1.5, 3.0)], interp, 3.0).unwrap();
            assert!(map.target_time(0.0).abs() < 1e-12, "{interp:?}");
            assert!((map.target_time(1.0) - 0.25).abs() < 1e-12, "{interp:?}");
        }
    }

    #[test]
    fn a_lead_in_slower_than_its_floor_holds_the_first_frame_then_plays_at_it() {
        // The first feature point 0.2 s into the target must show 8 s into the output:
        // 0.025x from the start without a floor; with 0.5, frame 0 held until 7.6 s.
        for interp in ALL {
            let map = TimeMap::new(&[(0.2, 8.0), (1.2, 9.0)], interp, 3.0).unwrap();
            assert!((map.target_time(4.0) - 0.1).abs() < 1e-12, "{interp:?}");
            let floored = map.clone().with_slowest_lead_in(0.5).unwrap();
            assert_eq!(floored.target_time(0.0), 0.0);
            assert_eq!(floored.target_time(7.5), 0.0, "{interp:?}");
            assert!((floored.target_time(7.8) - 0.1).abs() < 1e-12, "{interp:?}");
            assert!((floored.target_time(8.0) - 0.2).abs() < 1e-12, "{interp:?}");
            // A lead-in already faster than the floor is unchanged.
            let quick = TimeMap::new(&[(0.5, 2.0), (1.5, 3.0)], interp, 3.0).unwrap();
            let same = quick.clone().with_slowest_lead_in(0.2).unwrap();
            assert_eq!(quick.target_time(1.0), same.target_time(1.0));
        }
        let map = TimeMap::new(&[(0.2, 8.0)], Interpolation::Linear, 3.0).unwrap();
        assert!(map.clone().with_slowest_lead_in(1.5).is_err());
        assert!(map.with_slowest_lead_in(f64::NAN).is_err());
    }

    #[test]
    fn steady_edges_return_smoothly_to_the_targets_own_speed() {
        // Half speed between the pairs: half speed on their plateaus, the target's own
        // speed (1) far from them, continuous in between.
        let map = TimeMap::new(&[(2.0, 2.0), (3.0, 4.0)], Interpolation::Steady, 6.0).unwrap();
        let e = 1e-6;
        let speed = |t: f64| (map.target_time(t + e) - map.target_time(t - e)) / (2.0 * e);
        assert!((speed(4.0 + 0.02) - 0.5).abs() < 1e-6);
        assert!((speed(2.0 - 0.02) - 0.5).abs() < 1e-6);
        assert!((speed(4.5) - 1.0).abs() < 1e-6 && (speed(1.5) - 1.0).abs() < 1e-6);
        let mut prev = speed(0.5);
        for i in 1..=2000 {
            let t = 0.5 + 5.0 * i as f64 / 2000.0;
            if t < map.output_end() {
                assert!((speed(t) - prev).abs() < 0.01, "speed jumps at {t}");
                prev = speed(t);
            }
        }
        // The end: the target's end reached exactly there, not before.
        let end = map.output_end();
        assert!((map.target_time(end) - 6.0).abs() < 1e-9);
        assert!(map.target_time(end - 1e-3) < 6.0);
        assert!(end > 4.0 + 3.0 - 0.3 && end < 4.0 + 3.0 + 0.3, "{end}");
    }

    #[test]
    fn slope_one_outside_then_clamped() {
        let map = TimeMap::new(&[(3.0, 2.0), (5.0, 4.0)], Interpolation::Linear, 6.0).unwrap();
        assert!((map.target_time(1.5) - 2.5).abs() < 1e-12);
        assert!((map.target_time(0.0) - 1.0).abs() < 1e-12);
        assert_eq!(map.target_time(-5.0), 0.0);
        let map = TimeMap::new(&[(2.0, 3.0), (4.0, 5.0)], Interpolation::Linear, 6.0).unwrap();
        // Only 2 s of target for a 3 s lead-in: played at 2/3 speed from the start.
        assert!((map.target_time(2.5) - (2.0 - 0.5 * 2.0 / 3.0)).abs() < 1e-12);
        assert_eq!(map.target_time(0.0), 0.0);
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
