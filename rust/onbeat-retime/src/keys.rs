//! Re-timing an animator's keyframes instead of baking a key on every frame.
//!
//! A hand-keyed F-curve `c` (target frames -> value) re-timed by the time map `m` (output
//! frame -> target frame) is `c(m(t))`. Its keys move to `g(x) = m^-1(x)`, and each Bezier
//! handle's time offset is divided by the local playback speed `m'` at its key (the value
//! offset stays), so the curve keeps its shape to first order around every key. Between
//! two keys the map may bend more than a cubic can follow; such a segment is split (exact
//! de Casteljau subdivision of the original curve, so the original shape is unchanged)
//! until the re-timed curve is within `tolerance` output frames of `c(m(t))` in time
//! everywhere: a value error of at most `tolerance x |slope|`. Only those splits add keys.
//!
//! Segments are evaluated as Blender evaluates F-curves: interpolation is the segment's
//! first key's, and Bezier handles longer than their segment are shrunk
//! (`BKE_fcurve_correct_bezpart`). Constant segments are never split (the step moves
//! with its key); eased modes (sine, bounce...) only have their keys moved.

use crate::error::RetimeError;
use crate::Result;

/// Interpolation of the segment that starts at a key (Blender's `Keyframe.interpolation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyInterpolation {
    Constant,
    Linear,
    Bezier,
    /// Any easing mode (sine, back, bounce...): the key moves, the segment is not split.
    Other,
}

/// One keyframe: its point, its two Bezier handles (frame, value each), the
/// interpolation of the segment after it, and whether re-timing added it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    pub co: [f64; 2],
    pub left: [f64; 2],
    pub right: [f64; 2],
    pub interpolation: KeyInterpolation,
    pub added: bool,
    /// Index of the input key this is, or that starts the segment it was split from
    /// (set by [`retime_keys`]; the caller copies that key's handle types and easing).
    pub origin: usize,
}

/// The time map as frames: `target[i]` is the target frame shown at output frame
/// `output_start + i`, linear between (the add-on's frames are the samples the warp
/// uses). Non-decreasing, at least two samples.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMap {
    output_start: f64,
    target: Vec<f64>,
}

impl FrameMap {
    pub fn new(output_start: f64, target: Vec<f64>) -> Result<Self> {
        if !output_start.is_finite() {
            return Err(RetimeError::FrameMap(format!(
                "output start {output_start} is not finite"
            )));
        }
        if target.len() < 2 {
            return Err(RetimeError::FrameMap(format!(
                "needs at least 2 output frames, got {}",
                target.len()
            )));
        }
        for (i, &t) in target.iter().enumerate() {
            if !t.is_finite() {
                return Err(RetimeError::NonFiniteTime { frame: i, time: t });
            }
            if i > 0 && t < target[i - 1] {
                return Err(RetimeError::FrameMap(format!(
                    "target frame decreases at output frame {i}: {} then {t}",
                    target[i - 1]
                )));
            }
        }
        if target[target.len() - 1] <= target[0] {
            return Err(RetimeError::FrameMap(
                "the map shows one target frame only".into(),
            ));
        }
        Ok(FrameMap {
            output_start,
            target,
        })
    }

    /// From the binding's `time_map` (target seconds after the target's first frame, per
    /// output frame) at `fps` scene frames per second.
    pub fn from_seconds(
        output_start: f64,
        target_start: f64,
        fps: f64,
        seconds: &[f64],
    ) -> Result<Self> {
        if !(fps.is_finite() && fps > 0.0 && target_start.is_finite()) {
            return Err(RetimeError::FrameMap(format!(
                "fps {fps} and target start {target_start} must be finite (fps > 0)"
            )));
        }
        Self::new(
            output_start,
            seconds.iter().map(|s| target_start + s * fps).collect(),
        )
    }

    /// First and last target frame shown.
    pub fn target_range(&self) -> (f64, f64) {
        (self.target[0], self.target[self.target.len() - 1])
    }

    /// The target frame shown at output frame `t` (clamped to the map's ends).
    pub fn target_at(&self, t: f64) -> f64 {
        let u = (t - self.output_start).clamp(0.0, (self.target.len() - 1) as f64);
        let i = (u.floor() as usize).min(self.target.len() - 2);
        let f = u - i as f64;
        self.target[i] + f * (self.target[i + 1] - self.target[i])
    }

    /// The output frame that shows target frame `x` (the first one where the map holds;
    /// clamped to the map's ends): the inverse map `g`.
    pub fn output_at(&self, x: f64) -> f64 {
        let n = self.target.len();
        if x <= self.target[0] {
            return self.output_start;
        }
        if x >= self.target[n - 1] {
            let mut i = n - 1;
            while i > 0 && self.target[i - 1] >= x {
                i -= 1;
            }
            return self.output_start + i as f64;
        }
        let i = self.target.partition_point(|&t| t < x); // target[i-1] < x <= target[i]
        let (a, b) = (self.target[i - 1], self.target[i]);
        self.output_start + (i - 1) as f64 + (x - a) / (b - a)
    }

    /// Playback speed (target frames per output frame) just before and just after output
    /// frame `t`, over one output frame (the map's resolution); at an end, the side that
    /// exists. Never below 1e-3, so a handle never grows without bound where the map holds.
    fn speeds(&self, t: f64) -> (f64, f64) {
        let (lo, hi) = (
            self.output_start,
            self.output_start + (self.target.len() - 1) as f64,
        );
        let before = (t - 1.0).max(lo);
        let after = (t + 1.0).min(hi);
        let left = if t - before > 1e-9 {
            (self.target_at(t) - self.target_at(before)) / (t - before)
        } else {
            f64::NAN
        };
        let right = if after - t > 1e-9 {
            (self.target_at(after) - self.target_at(t)) / (after - t)
        } else {
            f64::NAN
        };
        let left = if left.is_nan() { right } else { left };
        let right = if right.is_nan() { left } else { right };
        (left.max(1e-3), right.max(1e-3))
    }
}

/// The result of [`retime_keys`]: the keys on the output timeline (same order), of which
/// `added` were added by splits.
#[derive(Debug, Clone, PartialEq)]
pub struct RetimedKeys {
    pub keys: Vec<Key>,
    pub added: usize,
}

fn lerp2(a: [f64; 2], b: [f64; 2], u: f64) -> [f64; 2] {
    [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u]
}

/// A Bezier segment's control points as Blender evaluates them: handles shrunk together
/// when their time offsets add up to more than the segment's length.
fn controls(a: &Key, b: &Key) -> [[f64; 2]; 4] {
    let (p0, p3) = (a.co, b.co);
    let mut h1 = [a.right[0] - p0[0], a.right[1] - p0[1]];
    let mut h2 = [b.left[0] - p3[0], b.left[1] - p3[1]];
    let len = p3[0] - p0[0];
    let (l1, l2) = (h1[0].abs(), h2[0].abs());
    if l1 + l2 > len && l1 + l2 > 0.0 {
        let f = len / (l1 + l2);
        h1 = [h1[0] * f, h1[1] * f];
        h2 = [h2[0] * f, h2[1] * f];
    }
    [
        p0,
        [p0[0] + h1[0], p0[1] + h1[1]],
        [p3[0] + h2[0], p3[1] + h2[1]],
        p3,
    ]
}

fn bezier(c: &[[f64; 2]; 4], u: f64) -> [f64; 2] {
    let a = lerp2(c[0], c[1], u);
    let b = lerp2(c[1], c[2], u);
    let d = lerp2(c[2], c[3], u);
    lerp2(lerp2(a, b, u), lerp2(b, d, u), u)
}

/// Splits segment a-b at curve parameter `u` (de Casteljau for Bezier, a point on the
/// line for linear): `a` and `b` get their inner handles, the returned key sits between.
fn split(a: &mut Key, b: &mut Key, u: f64) -> Key {
    match a.interpolation {
        KeyInterpolation::Bezier => {
            let c = controls(a, b);
            let p01 = lerp2(c[0], c[1], u);
            let p12 = lerp2(c[1], c[2], u);
            let p23 = lerp2(c[2], c[3], u);
            let l = lerp2(p01, p12, u);
            let r = lerp2(p12, p23, u);
            let m = lerp2(l, r, u);
            a.right = p01;
            b.left = p23;
            Key {
                co: m,
                left: l,
                right: r,
                interpolation: KeyInterpolation::Bezier,
                added: true,
                origin: a.origin,
            }
        }
        _ => {
            let m = lerp2(a.co, b.co, u);
            let third = (b.co[0] - a.co[0]) / 3.0 * u.min(1.0 - u);
            Key {
                co: m,
                left: [m[0] - third, m[1]],
                right: [m[0] + third, m[1]],
                interpolation: a.interpolation,
                added: true,
                origin: a.origin,
            }
        }
    }
}

/// Moves one key to the output timeline: its point through `g`, its handles' time offsets
/// divided by the speed on their side.
fn map_key(k: &Key, map: &FrameMap) -> Key {
    let t = map.output_at(k.co[0]);
    let (sl, sr) = map.speeds(t);
    Key {
        co: [t, k.co[1]],
        left: [t - (k.co[0] - k.left[0]) / sl, k.left[1]],
        right: [t + (k.right[0] - k.co[0]) / sr, k.right[1]],
        ..*k
    }
}

/// Samples per segment for the timing error (the map's curvature between two keys is
/// smooth at this scale: the steady map changes speed over 0.3 s).
const SAMPLES: usize = 24;
/// Splits of one original segment at most (2^-12 of a segment is below any frame).
const MAX_DEPTH: usize = 12;

/// The largest timing error (output frames) of the re-timed segment a-b against
/// `c(m(t))`, and the curve parameter where it is.
fn timing_error(a: &Key, b: &Key, map: &FrameMap) -> (f64, f64) {
    let (ma, mb) = (map_key(a, map), map_key(b, map));
    let mut worst = (0.0, 0.5);
    match a.interpolation {
        KeyInterpolation::Bezier => {
            let c = controls(a, b);
            let out = [ma.co, ma.right, mb.left, mb.co];
            let (l1, l2) = (out[1][0] - out[0][0], out[3][0] - out[2][0]);
            if l1 + l2 > out[3][0] - out[0][0] + 1e-9 {
                // Blender would shrink these handles (changing the values too): split.
                return (f64::INFINITY, 0.5);
            }
            for s in 1..SAMPLES {
                let u = s as f64 / SAMPLES as f64;
                let truth = map.output_at(bezier(&c, u)[0]);
                let err = (bezier(&out, u)[0] - truth).abs();
                if err > worst.0 {
                    worst = (err, u);
                }
            }
        }
        KeyInterpolation::Linear => {
            for s in 1..SAMPLES {
                let u = s as f64 / SAMPLES as f64;
                let truth = map.output_at(a.co[0] + (b.co[0] - a.co[0]) * u);
                let err = (ma.co[0] + (mb.co[0] - ma.co[0]) * u - truth).abs();
                if err > worst.0 {
                    worst = (err, u);
                }
            }
        }
        KeyInterpolation::Constant | KeyInterpolation::Other => {}
    }
    worst
}

/// Re-times the keys of one F-curve (sorted by frame) through `map`, within `tolerance`
/// output frames (see the module doc). Keys outside the target frames the map shows are
/// dropped, with a key added (by a split) at each end of the shown range that falls
/// inside the keys. `curve` names the F-curve in errors.
pub fn retime_keys(
    keys: &[Key],
    map: &FrameMap,
    tolerance: f64,
    curve: &str,
) -> Result<RetimedKeys> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(RetimeError::FrameMap(format!(
            "tolerance must be a positive number of frames, got {tolerance}"
        )));
    }
    let bad = |index: usize, problem: String| RetimeError::Keys {
        curve: curve.to_string(),
        index,
        problem,
    };
    for (i, k) in keys.iter().enumerate() {
        if k.co
            .iter()
            .chain(&k.left)
            .chain(&k.right)
            .any(|v| !v.is_finite())
        {
            return Err(bad(i, "a coordinate is not finite".into()));
        }
        if i > 0 && k.co[0] <= keys[i - 1].co[0] {
            return Err(bad(
                i,
                format!(
                    "frame {} does not come after the previous key's {}",
                    k.co[0],
                    keys[i - 1].co[0]
                ),
            ));
        }
    }
    let mut work: Vec<Key> = keys
        .iter()
        .enumerate()
        .map(|(origin, k)| Key {
            added: false,
            origin,
            ..*k
        })
        .collect();
    let (lo, hi) = map.target_range();
    // An end of the map within this of a key is that key (Blender merges keys closer
    // than 0.01 frames, and the map's end lands on the last key up to rounding).
    let near = 1e-3;
    for edge in [lo, hi] {
        if let Some(i) = work
            .windows(2)
            .position(|w| w[0].co[0] + near < edge && edge + near < w[1].co[0])
        {
            let u = parameter_at(&work[i], &work[i + 1], edge);
            let (a, rest) = work.split_at_mut(i + 1);
            let k = split(&mut a[i], &mut rest[0], u);
            let k = Key {
                co: [edge, k.co[1]],
                ..k
            };
            work.insert(i + 1, k);
        }
    }
    work.retain(|k| k.co[0] >= lo - near && k.co[0] <= hi + near);

    let mut added = work.iter().filter(|k| k.added).count();
    let mut out: Vec<Key> = Vec::with_capacity(work.len());
    if let Some((&first, rest)) = work.split_first() {
        let mut cur = first;
        for &next in rest {
            cur = refine(cur, next, map, tolerance, 0, &mut out, &mut added);
        }
        out.push(cur);
    }
    let keys = out.iter().map(|k| map_key(k, map)).collect();
    Ok(RetimedKeys { keys, added })
}

/// Pushes `a` and the keys split off between `a` and `b` onto `out` (in order) until every
/// piece is within `tolerance`; returns `b` with the left handle its last piece gave it.
fn refine(
    mut a: Key,
    mut b: Key,
    map: &FrameMap,
    tolerance: f64,
    depth: usize,
    out: &mut Vec<Key>,
    added: &mut usize,
) -> Key {
    let (err, u) = timing_error(&a, &b, map);
    if err <= tolerance || depth >= MAX_DEPTH {
        out.push(a);
        return b;
    }
    let m = split(&mut a, &mut b, u.clamp(0.05, 0.95));
    *added += 1;
    let m = refine(a, m, map, tolerance, depth + 1, out, added);
    refine(m, b, map, tolerance, depth + 1, out, added)
}

/// The curve parameter of segment a-b at target frame `x` (bisection: Blender keeps the
/// segment's time monotone).
fn parameter_at(a: &Key, b: &Key, x: f64) -> f64 {
    if a.interpolation != KeyInterpolation::Bezier {
        return (x - a.co[0]) / (b.co[0] - a.co[0]);
    }
    let c = controls(a, b);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if bezier(&c, mid)[0] < x {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(x: f64, y: f64, hl: f64, hr: f64, slope: f64) -> Key {
        Key {
            co: [x, y],
            left: [x - hl, y - hl * slope],
            right: [x + hr, y + hr * slope],
            interpolation: KeyInterpolation::Bezier,
            added: false,
            origin: 0,
        }
    }

    /// An F-curve's value at frame `x` as Blender computes it (constant outside the keys).
    fn evaluate(keys: &[Key], x: f64) -> f64 {
        if x <= keys[0].co[0] {
            return keys[0].co[1];
        }
        let last = keys[keys.len() - 1];
        if x >= last.co[0] {
            return last.co[1];
        }
        let i = keys.partition_point(|k| k.co[0] <= x) - 1;
        let (a, b) = (&keys[i], &keys[i + 1]);
        match a.interpolation {
            KeyInterpolation::Constant => a.co[1],
            KeyInterpolation::Linear | KeyInterpolation::Other => {
                a.co[1] + (b.co[1] - a.co[1]) * (x - a.co[0]) / (b.co[0] - a.co[0])
            }
            KeyInterpolation::Bezier => bezier(&controls(a, b), parameter_at(a, b, x))[1],
        }
    }

    /// A hand-keyed curve: 6 keys 12 frames apart, auto-like handles (a third of the
    /// segment, slope of the neighbours).
    fn hand_keyed() -> Vec<Key> {
        let ys = [0.0, 1.0, -0.5, 0.8, 0.2, 1.2];
        (0..6)
            .map(|i| {
                let x = 1.0 + 12.0 * i as f64;
                let prev = ys[i.max(1) - 1];
                let next = ys[(i + 1).min(5)];
                key(x, ys[i], 4.0, 4.0, (next - prev) / 24.0)
            })
            .collect()
    }

    /// A smooth, strictly increasing map that speeds up and slows down (0.5x to 1.5x),
    /// 90 output frames from output frame 10 over target frames 1..~62.
    fn bending_map() -> FrameMap {
        let target: Vec<f64> = (0..=90)
            .map(|i| {
                let t = i as f64;
                1.0 + 0.75 * t - 4.0 * (t / 90.0 * std::f64::consts::TAU).sin()
            })
            .collect();
        FrameMap::new(10.0, target).unwrap()
    }

    #[test]
    fn a_uniform_map_moves_keys_and_scales_handles_without_adding_any() {
        // Target frame = 1 + 2 (t - 10): double speed from output frame 10.
        let map = FrameMap::new(10.0, (0..=60).map(|i| 1.0 + 2.0 * i as f64).collect()).unwrap();
        let keys = hand_keyed();
        let r = retime_keys(&keys, &map, 0.05, "c").unwrap();
        assert_eq!(r.added, 0);
        assert_eq!(r.keys.len(), keys.len());
        for (k, o) in keys.iter().zip(&r.keys) {
            assert!(
                (o.co[0] - (10.0 + (k.co[0] - 1.0) / 2.0)).abs() < 1e-9,
                "{o:?}"
            );
            assert_eq!(o.co[1], k.co[1]);
            assert!(
                (o.co[0] - o.left[0] - 2.0).abs() < 1e-9,
                "handle 4 frames -> 2"
            );
            assert!((o.right[0] - o.co[0] - 2.0).abs() < 1e-9);
            assert_eq!((o.left[1], o.right[1]), (k.left[1], k.right[1]));
        }
    }

    #[test]
    fn a_bending_map_adds_few_keys_and_keeps_the_curve_within_the_tolerance() {
        let map = bending_map();
        let keys = hand_keyed();
        let tol = 0.1;
        let r = retime_keys(&keys, &map, tol, "c").unwrap();
        let originals: Vec<&Key> = r.keys.iter().filter(|k| !k.added).collect();
        assert_eq!(originals.len(), keys.len(), "every original key is kept");
        assert_eq!(r.keys.len(), keys.len() + r.added);
        assert!(r.added <= 3 * keys.len(), "{} keys added", r.added);
        for (k, o) in keys.iter().zip(&originals) {
            assert!(
                (map.target_at(o.co[0]) - k.co[0]).abs() < 1e-9,
                "at the mapped time"
            );
        }
        // Value error against c(m(t)) bounded by the time tolerance times the slope.
        let slope = 0.2; // max |dc/dx| of hand_keyed(), generously
        let mut worst: f64 = 0.0;
        for s in 0..=900 {
            let t = 10.0 + s as f64 * 0.1;
            let want = evaluate(&keys, map.target_at(t));
            worst = worst.max((evaluate(&r.keys, t) - want).abs());
        }
        assert!(
            worst <= tol * slope * 1.5 + 1e-6,
            "worst value error {worst}"
        );
        // Without the splits the same curve is off by much more: the test can fail.
        let moved: Vec<Key> = keys.iter().map(|k| map_key(k, &map)).collect();
        let mut plain: f64 = 0.0;
        for s in 0..=900 {
            let t = 10.0 + s as f64 * 0.1;
            plain = plain.max((evaluate(&moved, t) - evaluate(&keys, map.target_at(t))).abs());
        }
        eprintln!(
            "bending map: {} keys + {} added, worst value error {worst:.5} (moved only {plain:.5})",
            keys.len(),
            r.added
        );
        assert!(plain > 2.0 * worst, "moved only: {plain}, refined: {worst}");
    }

    #[test]
    fn linear_segments_split_on_the_line_and_constant_ones_never() {
        let map = bending_map();
        let mut keys = hand_keyed();
        for k in &mut keys[..3] {
            k.interpolation = KeyInterpolation::Linear;
        }
        for k in &mut keys[3..] {
            k.interpolation = KeyInterpolation::Constant;
        }
        let r = retime_keys(&keys, &map, 0.1, "c").unwrap();
        let added: Vec<&Key> = r.keys.iter().filter(|k| k.added).collect();
        assert!(!added.is_empty());
        for k in added {
            assert_eq!(
                k.interpolation,
                KeyInterpolation::Linear,
                "only linear ones split"
            );
            let x = map.target_at(k.co[0]);
            assert!(
                (evaluate(&keys, x) - k.co[1]).abs() < 1e-9,
                "on the original line"
            );
        }
        assert!(r.keys[r.keys.len() - 3..].iter().all(|k| !k.added));
    }

    #[test]
    fn keys_outside_the_shown_target_frames_give_way_to_a_key_at_each_end() {
        // The map shows target frames 13..49 only.
        let map = FrameMap::new(1.0, (0..=36).map(|i| 13.0 + i as f64).collect()).unwrap();
        let keys = hand_keyed(); // 1, 13, 25, 37, 49, 61
        let r = retime_keys(&keys, &map, 0.1, "c").unwrap();
        let frames: Vec<f64> = r.keys.iter().map(|k| k.co[0]).collect();
        assert_eq!(frames, vec![1.0, 13.0, 25.0, 37.0]);
        assert_eq!(r.added, 0, "the ends fall on keys here");
        let map = FrameMap::new(1.0, (0..=30).map(|i| 16.0 + i as f64).collect()).unwrap();
        let r = retime_keys(&keys, &map, 0.1, "c").unwrap();
        assert_eq!(r.keys.first().unwrap().co[0], 1.0);
        assert!(r.keys.first().unwrap().added && r.keys.last().unwrap().added);
        let want = evaluate(&keys, 16.0);
        assert!(
            (r.keys[0].co[1] - want).abs() < 1e-9,
            "the split keeps the value"
        );
    }

    #[test]
    fn bad_keys_and_maps_are_named() {
        let map = bending_map();
        let mut keys = hand_keyed();
        keys[2].co[0] = keys[1].co[0];
        let e = retime_keys(&keys, &map, 0.1, "pose.bones[\"hip\"].location[0]").unwrap_err();
        assert!(
            e.to_string().contains("hip") && e.to_string().contains("key 2"),
            "{e}"
        );
        let mut keys = hand_keyed();
        keys[3].right[1] = f64::NAN;
        assert!(retime_keys(&keys, &map, 0.1, "c")
            .unwrap_err()
            .to_string()
            .contains("key 3"));
        assert!(retime_keys(&hand_keyed(), &map, 0.0, "c").is_err());
        assert!(FrameMap::new(0.0, vec![1.0, 3.0, 2.0])
            .unwrap_err()
            .to_string()
            .contains("frame 2"));
        assert!(FrameMap::new(0.0, vec![1.0]).is_err());
        assert!(FrameMap::new(0.0, vec![1.0, f64::INFINITY]).is_err());
        assert!(FrameMap::from_seconds(0.0, 1.0, 0.0, &[0.0, 1.0]).is_err());
    }

    #[test]
    fn the_inverse_map_undoes_the_map() {
        let map = bending_map();
        for s in 0..=900 {
            let t = 10.0 + s as f64 * 0.1;
            assert!((map.output_at(map.target_at(t)) - t).abs() < 1e-9, "at {t}");
        }
        assert_eq!(map.output_at(-100.0), 10.0);
        assert_eq!(map.output_at(1e6), 100.0);
    }
}
