//! The steady time map: each matched pair sits on a plateau of constant playback speed,
//! and the speed changes only between pairs.
//!
//! Why: weight effort and motion density are speeds, so the output's feature curve is the
//! target's times the playback speed. A speed that changes *at* a pair tilts the valley
//! the feature point sits in, and a shallow valley's lowest frame slides toward the slower
//! side (by 2 to 4 analysis frames on CMU 131_01 with the linear, cubic and quintic maps).
//! On a plateau the valley is only scaled, so its lowest frame stays on the beat.
//!
//! Measured in [`crate::time_map`]'s module doc (feature points off their beats on 31
//! CMU transfers: steady 5 of 190, linear 11). The plateau is 0.05 s (about 1.5 analysis
//! frames at 30 fps): of 0.033, 0.05 and 0.1 s the two shorter ones missed equally and
//! 0.1 s more (longer plateaus leave less room for the speed change, whose peaks then
//! raise the curve's range). A plateau at the geometric or arithmetic mean of the
//! neighbouring speeds, which lets the middle dip, missed 25-37 points of 190.
//!
//! One segment between two pairs, output length `h`, target length `L`: speed `p0` for
//! [`PLATEAU`] seconds after its start, `p1` for as long before its end, and in between
//! `p0 + (p1 - p0) S(x) + c B(x)` with `S` the smoothstep, `B` a flat-topped bump and
//! `c` set so the segment covers exactly `L`. The plateau speed at a pair is the smaller of its two
//! neighbouring segments' mean speeds, which makes `c >= 0`: the speed in between never
//! dips below the plateaus (a dip would make a new feature minimum there), and the map is
//! strictly increasing.

use crate::slopes::per_point;

/// Half-width of the plateau around each pair, seconds (capped at a quarter of the
/// segment).
pub(crate) const PLATEAU: f64 = 0.05;

/// One segment of the map.
pub(crate) struct Segment {
    /// Output length, seconds (> 0).
    pub h: f64,
    /// Target length, seconds (> 0).
    pub length: f64,
    /// Plateau speed at the start and at the end.
    pub p0: f64,
    pub p1: f64,
}

impl Segment {
    fn plateau(&self) -> f64 {
        PLATEAU.min(0.25 * self.h)
    }

    /// Amplitude of the bump that makes the segment cover its target length.
    fn bump(&self) -> f64 {
        let w = self.plateau();
        let middle = self.h - 2.0 * w;
        ((self.length - w * (self.p0 + self.p1)) / middle - 0.5 * (self.p0 + self.p1)) / BUMP_AREA
    }

    /// Target distance covered `u` seconds after the segment's start (`0 <= u <= h`).
    pub fn distance(&self, u: f64) -> f64 {
        let w = self.plateau();
        let (p0, p1) = (self.p0, self.p1);
        if u <= w {
            return p0 * u;
        }
        if u >= self.h - w {
            return self.length - p1 * (self.h - u);
        }
        let m = self.h - 2.0 * w;
        let x = (u - w) / m;
        let x3 = x * x * x;
        let ramp = p0 * x + (p1 - p0) * (x3 - 0.5 * x3 * x);
        let bump = self.bump() * bump_integral(x);
        p0 * w + m * (ramp + bump)
    }
}

/// Seconds over which the speed goes back to the target's own after the last pair's
/// plateau (and, read backwards, before the first pair's): the motion before the first
/// and after the last feature point needs no re-timing, so it plays at its own speed,
/// reached smoothly.
pub(crate) const RETURN: f64 = 0.3;

/// The run after the last pair, or before the first read backwards: speed `p` on the
/// pair's plateau, a smoothstep to 1 over [`RETURN`] seconds, then 1.
pub(crate) struct Edge {
    /// The pair's plateau speed (> 0).
    pub p: f64,
}

impl Edge {
    /// Target distance covered `u >= 0` seconds away from the pair.
    pub fn distance(&self, u: f64) -> f64 {
        let (w, r, p) = (PLATEAU, RETURN, self.p);
        if u <= w {
            return p * u;
        }
        if u <= w + r {
            let x = (u - w) / r;
            let x3 = x * x * x;
            return p * w + r * (p * x + (1.0 - p) * (x3 - 0.5 * x3 * x));
        }
        p * w + 0.5 * r * (p + 1.0) + (u - w - r)
    }

    /// The time `u >= 0` away from the pair at which the target distance `d >= 0` is
    /// covered (the distance is strictly increasing: bisection to rounding).
    pub fn time_for(&self, d: f64) -> f64 {
        if self.p == 1.0 {
            return d; // the distance is the time itself
        }
        let (mut lo, mut hi) = (0.0, d / self.p.min(1.0) + PLATEAU + RETURN);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.distance(mid) < d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

/// Fraction of the middle part over which the bump rises (and, at the other end, falls):
/// a flat-topped bump reaches a lower peak speed than `sin^2` for the same area. Measured
/// on the sweep of the module doc: median peak playback speed 2.27 with `sin^2`, 2.08
/// with this shape, the same feature points off their beats.
const RISE: f64 = 0.3;

/// Area of the bump shape over the middle part (`x` in `[0, 1]`, height 1).
const BUMP_AREA: f64 = 1.0 - RISE;

/// Integral from 0 to `x` of the bump shape: a smoothstep up over `[0, RISE]`, 1, a
/// smoothstep down over `[1 - RISE, 1]` (continuous speed and acceleration at the
/// plateaus' edges).
fn bump_integral(x: f64) -> f64 {
    let rise = |x: f64| {
        let z = x / RISE;
        RISE * (z * z * z - 0.5 * z * z * z * z)
    };
    if x <= RISE {
        rise(x)
    } else if x <= 1.0 - RISE {
        0.5 * RISE + (x - RISE)
    } else {
        BUMP_AREA - rise(1.0 - x)
    }
}

/// Plateau speed at each pair: the smaller of the neighbouring segments' mean speeds (the
/// one segment's at the first and the last pair).
pub(crate) fn plateau_speeds(output: &[f64], target: &[f64]) -> Vec<f64> {
    per_point(output, target, f64::min)
}
