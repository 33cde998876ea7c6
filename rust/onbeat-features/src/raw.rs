//! The three raw per-frame features of ALGORITHM.md section 2, before normalisation.
//!
//! Weight effort and motion density are defined on a frame *interval* `i..i+1`, so a clip
//! of `F` frames has `F - 1` of them. To give every frame one value without shifting the
//! key moments by half a frame (a forward difference puts a still instant at `t` on the
//! interval starting at `floor(t - 1/2)`), frame `i` gets the mean of its two adjacent
//! intervals `i-1..i` and `i..i+1`; the first and the last frame, which have one interval,
//! get that interval's value. Near a still instant `t` an interval's value grows like the
//! distance of its midpoint from `t`, so the mean of the two intervals around a frame is
//! smallest on the frame nearest `t`; a forward difference would put the minimum on the
//! interval *starting* nearest `t - 1/2`, half a frame early on average.

use nalgebra::Vector3;

/// Raw features, one value per frame.
pub(crate) struct Raw {
    pub effort: Vec<f64>,
    pub span: Vec<f64>,
    pub density: Vec<f64>,
}

/// Centre interval values (`n - 1` of them) on frames (`n`).
fn to_frames(intervals: &[f64]) -> Vec<f64> {
    let n = intervals.len() + 1;
    (0..n)
        .map(
            |i| match (i.checked_sub(1).map(|k| intervals[k]), intervals.get(i)) {
                (Some(a), Some(&b)) => 0.5 * (a + b),
                (Some(a), None) => a,
                (None, Some(&b)) => b,
                (None, None) => 0.0,
            },
        )
        .collect()
}

/// Compute the raw features of root-relative positions, `frames >= 2` frames of `joints`
/// joints each, all finite (checked by the caller).
pub(crate) fn raw_features(data: &[Vector3<f64>], joints: usize, frames: usize) -> Raw {
    let frame = |i: usize| &data[i * joints..(i + 1) * joints];

    // Joints at the origin (the root itself, and any joint that coincides with it) have no
    // direction: skip them. "At the origin" is relative to the clip's size, so the test
    // works in metres and centimetres alike. 1e-5 of it, because positions that went
    // through float32 (Blender's keys and bone matrices) put a joint that coincides with
    // the root a few 1e-7 of the clip's size away, in a random direction whose angle must
    // not count; no real joint comes within 1e-5 of the body's size of the root.
    let scale = data.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let eps = 1e-5 * scale;

    let mut angle = Vec::with_capacity(frames - 1);
    let mut travel = Vec::with_capacity(frames - 1);
    for i in 0..frames - 1 {
        let (a, b) = (frame(i), frame(i + 1));
        let mut sum_angle = 0.0;
        let mut sum_travel = 0.0;
        for (p, q) in a.iter().zip(b) {
            sum_travel += (q - p).norm();
            let (np, nq) = (p.norm(), q.norm());
            if np > eps && nq > eps {
                // Clamp: rounding can push the cosine of parallel vectors past 1.
                let c = (p.dot(q) / (np * nq)).clamp(-1.0, 1.0);
                sum_angle += c.acos();
            }
        }
        angle.push(sum_angle);
        travel.push(sum_travel);
    }

    // Motion span: distance of every joint from its mean position over the clip.
    let mut centre = vec![Vector3::zeros(); joints];
    for i in 0..frames {
        for (c, p) in centre.iter_mut().zip(frame(i)) {
            *c += p;
        }
    }
    for c in centre.iter_mut() {
        *c /= frames as f64;
    }
    let span: Vec<f64> = (0..frames)
        .map(|i| {
            frame(i)
                .iter()
                .zip(&centre)
                .map(|(p, c)| (p - c).norm())
                .sum()
        })
        .collect();

    // Motion density: travel per unit of span. A frame that happens to sit exactly on the
    // mean pose would divide by zero; its span is floored at a tiny fraction of the mean
    // span (a still clip, whose mean span is zero, has density zero).
    let mean_span = span.iter().sum::<f64>() / frames as f64;
    let floor = 1e-6 * mean_span;
    let travel = to_frames(&travel);
    let density = travel
        .iter()
        .zip(&span)
        .map(|(&t, &s)| {
            if mean_span > 0.0 {
                t / s.max(floor)
            } else {
                0.0
            }
        })
        .collect();

    Raw {
        effort: to_frames(&angle),
        span,
        density,
    }
}

/// Min-max normalise to [0, 1]; a constant (or numerically constant) feature becomes 0,
/// so it adds nothing to the curve rather than amplifying rounding noise.
pub(crate) fn normalise(x: &[f64]) -> Vec<f64> {
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let range = hi - lo;
    // Inputs are finite (checked by the caller), so `range` is a number.
    if range <= 1e-12 * hi.abs().max(lo.abs()) || range <= 0.0 {
        return vec![0.0; x.len()];
    }
    x.iter().map(|v| (v - lo) / range).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_are_centred_on_frames() {
        assert_eq!(to_frames(&[2.0, 4.0, 6.0]), vec![2.0, 3.0, 5.0, 6.0]);
        assert_eq!(to_frames(&[1.0]), vec![1.0, 1.0]);
    }

    #[test]
    fn normalise_maps_to_unit_range_and_constant_to_zero() {
        assert_eq!(normalise(&[1.0, 3.0, 2.0]), vec![0.0, 1.0, 0.5]);
        assert_eq!(normalise(&[5.0, 5.0, 5.0]), vec![0.0; 3]);
    }

    #[test]
    fn effort_is_the_angle_swept_and_skips_the_origin() {
        // Two joints: the root at the origin, one rotating by 0.1 rad per frame.
        let r = 0.5;
        let data: Vec<_> = (0..4)
            .flat_map(|i| {
                let a = 0.1 * i as f64;
                [
                    Vector3::zeros(),
                    Vector3::new(r * a.cos(), r * a.sin(), 0.0),
                ]
            })
            .collect();
        let raw = raw_features(&data, 2, 4);
        for e in &raw.effort {
            assert!((e - 0.1).abs() < 1e-12, "{e}");
        }
        // Travel per frame is the chord 2 r sin(0.05); span is the distance to the mean.
        let chord = 2.0 * r * (0.05f64).sin();
        for (d, s) in raw.density.iter().zip(&raw.span) {
            assert!((d * s - chord).abs() < 1e-12);
        }
    }

    #[test]
    fn float32_rounding_of_a_joint_on_the_root_does_not_count() {
        // A joint that coincides with the root, moved by float32-sized rounding noise in a
        // different direction every frame, beside one rotating by 0.1 rad per frame.
        let r = 0.5;
        let data: Vec<_> = (0..6)
            .flat_map(|i| {
                let a = 0.1 * i as f64;
                let noise = 3e-8 * Vector3::new((7.0 * a).cos(), (11.0 * a).sin(), 1.0);
                [
                    Vector3::zeros(),
                    noise,
                    Vector3::new(r * a.cos(), r * a.sin(), 0.0),
                ]
            })
            .collect();
        let raw = raw_features(&data, 3, 6);
        for e in &raw.effort {
            assert!((e - 0.1).abs() < 1e-9, "{e}");
        }
    }
}
