//! The root's heading: its yaw about the world up vector.
//!
//! Warp and channel encoding both express the root's horizontal motion in the root's
//! heading frame, so that a motion can be slowed, sped up or re-synthesised without the
//! character sliding: the same step moves the root by the same amount *relative to where
//! it faces*. The up vector is a parameter (BVH data is usually Y-up, Blender Z-up).

use nalgebra::{Unit, UnitQuaternion, Vector2, Vector3};

use crate::{Result, RetimeError};

/// The up vector and a right-handed basis `(e1, e2)` of the horizontal plane
/// (`e2 = up x e1`, so a positive yaw turns `e1` towards `e2`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading {
    up: Unit<Vector3<f64>>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

impl Heading {
    /// A heading frame for the given up vector (any length; it is normalised).
    pub fn new(up: Vector3<f64>) -> Result<Self> {
        let norm = up.norm();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(RetimeError::BadUp(up.x, up.y, up.z));
        }
        let up = Unit::new_normalize(up);
        // Start e1 from the world axis least aligned with up, so the basis is well
        // conditioned and, for an axis-aligned up, e1 is itself a world axis.
        let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
        let least = axes
            .iter()
            .copied()
            .min_by(|a, b| a.dot(&up).abs().total_cmp(&b.dot(&up).abs()))
            .unwrap_or_else(Vector3::x);
        let e1 = (least - up.into_inner() * least.dot(&up)).normalize();
        let e2 = up.cross(&e1);
        Ok(Self { up, e1, e2 })
    }

    /// The unit up vector.
    pub fn up(&self) -> Vector3<f64> {
        self.up.into_inner()
    }

    /// Yaw of `q` about the up vector, in `(-pi, pi]`: the angle of the twist part of the
    /// swing-twist decomposition `q = twist(up) * tilt`. A rotation by 180 degrees about a
    /// horizontal axis has no defined twist; its yaw is 0.
    pub fn yaw(&self, q: &UnitQuaternion<f64>) -> f64 {
        let q = q.quaternion();
        let along = q.imag().dot(&self.up);
        if along.abs() < 1e-15 && q.w.abs() < 1e-15 {
            return 0.0;
        }
        wrap_angle(2.0 * along.atan2(q.w))
    }

    /// The rotation by `yaw` radians about the up vector.
    pub fn rotation(&self, yaw: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&self.up, yaw)
    }

    /// `q` split into its yaw and the remaining tilt: `q = rotation(yaw) * tilt`.
    pub fn split(&self, q: &UnitQuaternion<f64>) -> (f64, UnitQuaternion<f64>) {
        let yaw = self.yaw(q);
        (yaw, self.rotation(-yaw) * q)
    }

    /// Height of a point: its component along up.
    pub fn height(&self, v: &Vector3<f64>) -> f64 {
        v.dot(&self.up)
    }

    /// Coordinates of a vector's horizontal part in the `(e1, e2)` basis.
    pub fn horizontal(&self, v: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(v.dot(&self.e1), v.dot(&self.e2))
    }

    /// The 3-D vector with horizontal coordinates `h` and height `height`.
    pub fn compose(&self, h: &Vector2<f64>, height: f64) -> Vector3<f64> {
        self.e1 * h.x + self.e2 * h.y + self.up() * height
    }

    /// A horizontal world displacement expressed in the frame of a root facing `yaw`.
    pub fn to_local(&self, yaw: f64, world: &Vector2<f64>) -> Vector2<f64> {
        rotate2(world, -yaw)
    }

    /// A horizontal displacement in the frame of a root facing `yaw`, back in the world.
    pub fn to_world(&self, yaw: f64, local: &Vector2<f64>) -> Vector2<f64> {
        rotate2(local, yaw)
    }
}

/// Rotate a 2-D vector by `angle` radians (counter-clockwise from e1 towards e2).
fn rotate2(v: &Vector2<f64>, angle: f64) -> Vector2<f64> {
    let (s, c) = angle.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// An angle wrapped to `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    let mut a = a % (2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    } else if a > PI {
        a -= 2.0 * PI;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_recovers_the_twist_and_split_recomposes() {
        for up in [Vector3::y(), Vector3::z(), Vector3::new(0.2, 1.0, -0.3)] {
            let h = Heading::new(up).unwrap();
            let tilt = UnitQuaternion::from_axis_angle(&Unit::new_normalize(h.e1), 0.3);
            for yaw in [-3.0, -1.0, 0.0, 0.5, 2.9] {
                let q = h.rotation(yaw) * tilt;
                let (y, t) = h.split(&q);
                assert!((y - yaw).abs() < 1e-12, "{y} vs {yaw}");
                assert!((h.rotation(y) * t).angle_to(&q) < 1e-12);
                assert!(h.yaw(&t).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn local_and_world_are_inverse_and_rotate_e1_to_e2() {
        let h = Heading::new(Vector3::z()).unwrap();
        let v = Vector2::new(1.0, 0.0);
        let w = h.to_world(std::f64::consts::FRAC_PI_2, &v);
        assert!((w - Vector2::new(0.0, 1.0)).norm() < 1e-12);
        assert!((h.to_local(0.7, &h.to_world(0.7, &v)) - v).norm() < 1e-12);
        // The 2-D rotation agrees with the 3-D rotation about up.
        let p = h.compose(&v, 0.0);
        let q = h.rotation(0.7) * p;
        assert!((h.horizontal(&q) - h.to_world(0.7, &v)).norm() < 1e-12);
    }

    #[test]
    fn bad_up_is_rejected() {
        assert!(Heading::new(Vector3::zeros()).is_err());
        assert!(Heading::new(Vector3::new(f64::NAN, 1.0, 0.0)).is_err());
    }
}
