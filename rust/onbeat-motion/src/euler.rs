//! Euler angles in any order: composing a rotation from per-axis angles (as BVH channels
//! and ASF dofs define it) and recovering the angles of a given order from a rotation,
//! continuous from frame to frame (for writing BVH).

use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};
use std::f64::consts::PI;

/// The rotation by `angle` radians about coordinate axis `axis` (0 = X, 1 = Y, 2 = Z).
#[inline]
pub fn axis_rotation(axis: usize, angle: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * angle).sin_cos();
    let mut v = [0.0; 3];
    v[axis] = s;
    UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c, v[0], v[1], v[2]))
}

/// `R_{a1}(t1) * R_{a2}(t2) * ...`: the product in the given order, which is how BVH
/// defines a joint's rotation from its channels.
pub fn compose(axes: &[usize], angles: &[f64]) -> UnitQuaternion<f64> {
    let mut q = UnitQuaternion::identity();
    for (&a, &t) in axes.iter().zip(angles) {
        q *= axis_rotation(a, t);
    }
    q
}

/// Signed rotation angle of `q` about coordinate axis `axis`, for a `q` that is such a
/// rotation (used where the other angles are already known).
fn angle_about(q: &UnitQuaternion<f64>, axis: usize) -> f64 {
    let c = q.coords; // (i, j, k, w)
    2.0 * c[axis].atan2(c[3])
}

/// Wraps `angle` by multiples of 2 pi to the value nearest `reference`.
fn unwrap_near(angle: f64, reference: f64) -> f64 {
    angle + (2.0 * PI) * ((reference - angle) / (2.0 * PI)).round()
}

/// The two Tait-Bryan solutions of `R = R_i(t1) R_j(t2) R_k(t3)` for distinct axes.
/// Near gimbal lock (|cos t2| ~ 0) `t3` is taken from `hint` and `t1` solved exactly.
fn tait_bryan(
    m: &Matrix3<f64>,
    q: &UnitQuaternion<f64>,
    axes: [usize; 3],
    hint: f64,
) -> [[f64; 3]; 2] {
    let [i, j, k] = axes;
    // +1 for the cyclic orders XYZ, YZX, ZXY; -1 for the others.
    let sign = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    // atan2 against the row's other two entries (= |cos t2|) keeps t2 exact near +-90
    // degrees, where asin would lose half the digits.
    let c2 = m[(i, i)].hypot(m[(i, j)]);
    let t2 = (sign * m[(i, k)]).atan2(c2);
    if c2 < 1e-9 {
        let t3 = hint;
        let rest = q * axis_rotation(k, -t3) * axis_rotation(j, -t2);
        let t1 = angle_about(&rest, i);
        return [[t1, t2, t3], [t1, t2, t3]];
    }
    let t1 = (-sign * m[(j, k)]).atan2(m[(k, k)]);
    let t3 = (-sign * m[(i, j)]).atan2(m[(i, i)]);
    [[t1, t2, t3], [t1 + PI, PI - t2, t3 + PI]]
}

/// Recovers angles (radians) about `axes` (distinct, at most three) such that
/// `compose(axes, angles)` is `q` (exactly for three axes; for fewer, the best the axes
/// can represent, exact when `q` was made from them). Among the equivalent solutions the
/// one nearest `previous` (the last frame's angles) is returned, so that angle curves stay
/// continuous: no 360 degree jumps and no flips between the two Euler branches.
pub fn decompose(q: &UnitQuaternion<f64>, axes: &[usize], previous: Option<&[f64]>) -> Vec<f64> {
    let prev = |n: usize| previous.map_or(0.0, |p| p[n]);
    match axes.len() {
        0 => Vec::new(),
        1 => {
            // Project on the axis: the twist part of a swing-twist split.
            let c = q.coords;
            let t = 2.0 * c[axes[0]].atan2(c[3]);
            vec![unwrap_near(t, prev(0))]
        }
        2 => {
            let third = 3 - axes[0] - axes[1];
            let full = decompose(q, &[axes[0], axes[1], third], None);
            let mut out = vec![full[0], full[1]];
            if let Some(p) = previous {
                out[0] = unwrap_near(out[0], p[0]);
                out[1] = unwrap_near(out[1], p[1]);
            }
            out
        }
        _ => {
            let m = q.to_rotation_matrix().into_inner();
            let sols = tait_bryan(&m, q, [axes[0], axes[1], axes[2]], prev(2));
            let mut best: Option<(f64, [f64; 3])> = None;
            for sol in sols {
                let mut s = sol;
                let mut cost = 0.0;
                for (n, a) in s.iter_mut().enumerate() {
                    if previous.is_some() {
                        *a = unwrap_near(*a, prev(n));
                    } else {
                        *a = unwrap_near(*a, 0.0);
                    }
                    cost += (*a - prev(n)).powi(2);
                }
                if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                    best = Some((cost, s));
                }
            }
            best.map_or_else(Vec::new, |(_, s)| s.to_vec())
        }
    }
}

/// Unit vector of coordinate axis `axis`.
pub fn unit_axis(axis: usize) -> Unit<Vector3<f64>> {
    let mut v = Vector3::zeros();
    v[axis] = 1.0;
    Unit::new_unchecked(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];

    #[test]
    fn axis_rotation_matches_nalgebra() {
        for a in 0..3 {
            let want = UnitQuaternion::from_axis_angle(&unit_axis(a), 0.7);
            assert!(axis_rotation(a, 0.7).angle_to(&want) < 1e-12);
        }
    }

    #[test]
    fn decompose_inverts_compose_in_every_order() {
        let angle_sets = [
            [0.3, -0.4, 1.2],
            [2.9, 1.4, -2.8],
            [-1.0, -1.5, 0.2],
            [0.5, std::f64::consts::FRAC_PI_2, 0.25],
        ];
        for axes in ORDERS {
            for angles in angle_sets {
                let q = compose(&axes, &angles);
                let got = decompose(&q, &axes, None);
                let back = compose(&axes, &got);
                assert!(back.angle_to(&q) < 1e-9, "{axes:?} {angles:?} -> {got:?}");
            }
        }
    }

    #[test]
    fn decompose_stays_continuous() {
        // A joint spinning past 180 degrees about its first axis while tilting past 90
        // about the second: the recovered curves must not jump.
        for axes in ORDERS {
            let mut prev: Option<Vec<f64>> = None;
            for step in 0..400 {
                let t = step as f64 * 0.02;
                let angles = [t, 0.8 * (0.7 * t).sin() + 0.9, -0.5 * t];
                let q = compose(&axes, &angles);
                let got = decompose(&q, &axes, prev.as_deref());
                assert!(compose(&axes, &got).angle_to(&q) < 1e-9);
                if let Some(p) = &prev {
                    for n in 0..3 {
                        assert!(
                            (got[n] - p[n]).abs() < 0.2,
                            "{axes:?} step {step}: {p:?} -> {got:?}"
                        );
                    }
                }
                prev = Some(got);
            }
        }
    }

    #[test]
    fn fewer_axes_recover_their_angles() {
        let q = compose(&[2, 0], &[0.4, -1.1]);
        let got = decompose(&q, &[2, 0], None);
        assert!((got[0] - 0.4).abs() < 1e-12 && (got[1] + 1.1).abs() < 1e-12);
        let q = compose(&[1], &[2.5]);
        assert!((decompose(&q, &[1], None)[0] - 2.5).abs() < 1e-12);
    }
}
