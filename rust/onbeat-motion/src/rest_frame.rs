//! Channels given relative to each joint's rest frame, to and from onbeat's model.
//!
//! onbeat composes a joint's global transform as `parent_global * T(t) * R(q)`. Rigs in
//! DCC tools (Blender's pose bones) animate a *basis* on top of a fixed rest relation to
//! the parent: `parent_pose * rest_rel * T(location) * R(rotation)`, where `rest_rel` is a
//! translation `offset` and a rotation `rest`. So a joint's model channels are
//! `t = offset + rest * location` and `q = rest * rotation`, exactly, and back:
//! `location = rest^-1 * (t - offset)`, `rotation = rest^-1 * q`. This is only a change of
//! representation (the motion is the same), which is why it belongs with the motion model
//! and not in the add-on.

use nalgebra::{Matrix3, Quaternion, Rotation3, Unit, UnitQuaternion, Vector3};

/// Every joint's rest relation to its parent: rotation and offset.
#[derive(Debug, Clone, PartialEq)]
pub struct RestFrames {
    rest: Vec<UnitQuaternion<f64>>,
    offsets: Vec<Vector3<f64>>,
}

/// One frame of one joint's basis: a rotation (possibly with scale in its columns) and a
/// location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    pub matrix: Matrix3<f64>,
    pub location: Vector3<f64>,
}

impl RestFrames {
    /// Rest rotations (normalised here) and offsets, one per joint. Errors name the joint
    /// whose rest rotation is not a usable quaternion (zero or not finite) or whose offset
    /// is not finite, or a count mismatch.
    pub fn new(rest: &[Quaternion<f64>], offsets: &[Vector3<f64>]) -> Result<Self, String> {
        if rest.len() != offsets.len() {
            return Err(format!(
                "{} rest rotations for {} offsets: one of each per joint",
                rest.len(),
                offsets.len()
            ));
        }
        let mut frames = Vec::with_capacity(rest.len());
        for (j, (q, o)) in rest.iter().zip(offsets).enumerate() {
            let norm = q.norm();
            if !(norm.is_finite() && norm > 1e-12) {
                return Err(format!(
                    "joint {j}: rest rotation {:?} is not a rotation (norm {norm})",
                    q.coords.as_slice()
                ));
            }
            if !o.iter().all(|v| v.is_finite()) {
                return Err(format!(
                    "joint {j}: offset {:?} is not finite",
                    o.as_slice()
                ));
            }
            frames.push(UnitQuaternion::from_quaternion(*q));
        }
        Ok(Self {
            rest: frames,
            offsets: offsets.to_vec(),
        })
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.rest.len()
    }

    /// Model channels `(q, t)` of every joint of every frame from bases laid out frame
    /// after frame (`bases.len()` a multiple of the joint count). Rotations are kept
    /// continuous over frames (see [`make_continuous`]).
    pub fn to_model(&self, bases: &[Basis]) -> (Vec<UnitQuaternion<f64>>, Vec<Vector3<f64>>) {
        let j = self.joints().max(1);
        let mut rotations = Vec::with_capacity(bases.len());
        let mut translations = Vec::with_capacity(bases.len());
        for (k, b) in bases.iter().enumerate() {
            let (rest, offset) = (self.rest[k % j], self.offsets[k % j]);
            rotations.push(rest * rotation_of(&b.matrix));
            translations.push(offset + rest * b.location);
        }
        make_continuous(&mut rotations, j);
        (rotations, translations)
    }

    /// The inverse of [`Self::to_model`]: each joint's basis rotation and location from
    /// model channels laid out frame after frame. Rotations are kept continuous.
    pub fn to_basis(
        &self,
        rotations: &[UnitQuaternion<f64>],
        translations: &[Vector3<f64>],
    ) -> (Vec<UnitQuaternion<f64>>, Vec<Vector3<f64>>) {
        let j = self.joints().max(1);
        let mut q = Vec::with_capacity(rotations.len());
        let mut loc = Vec::with_capacity(rotations.len());
        for (k, (r, t)) in rotations.iter().zip(translations).enumerate() {
            let inv = self.rest[k % j].inverse();
            q.push(inv * r);
            loc.push(inv * (t - self.offsets[k % j]));
        }
        make_continuous(&mut q, j);
        (q, loc)
    }
}

/// The rotation of a 3x3 matrix whose columns may carry a scale (a scaled bone): each
/// column is divided by its length first. A zero column (a bone scaled to nothing) has
/// no rotation to recover and gives the identity.
pub fn rotation_of(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let mut r = *m;
    for mut c in r.column_iter_mut() {
        let n = c.norm();
        if !(n.is_finite() && n > 1e-12) {
            return UnitQuaternion::identity();
        }
        c /= n;
    }
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r))
}

/// Flips the sign of quaternions (laid out frame after frame, `joints` per frame) so that
/// each lies on the same hemisphere as the same joint's on the frame before: `q` and `-q`
/// are one rotation, but F-curves interpolated between them swing the long way round.
pub fn make_continuous(q: &mut [UnitQuaternion<f64>], joints: usize) {
    if joints == 0 {
        return;
    }
    for k in joints..q.len() {
        if q[k].coords.dot(&q[k - joints].coords) < 0.0 {
            q[k] = Unit::new_unchecked(-q[k].into_inner());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rest() -> RestFrames {
        let a = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
        let b = UnitQuaternion::from_euler_angles(-0.7, 0.2, 0.4);
        RestFrames::new(
            &[a.into_inner(), b.into_inner() * 3.0],
            &[Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.5, -0.2, 0.1)],
        )
        .unwrap()
    }

    #[test]
    fn model_and_basis_round_trip_and_compose_with_the_rest() {
        let frames = rest();
        let bases: Vec<Basis> = (0..10)
            .map(|i| {
                let r = UnitQuaternion::from_euler_angles(0.1 * i as f64, 0.5, -0.2 * i as f64);
                Basis {
                    // A scale of 2 on the bone must not change the rotation.
                    matrix: r.to_rotation_matrix().into_inner() * 2.0,
                    location: Vector3::new(i as f64, 0.0, -1.0),
                }
            })
            .collect();
        let (q, t) = frames.to_model(&bases);
        for (k, b) in bases.iter().enumerate() {
            let j = k % 2;
            let want = frames.rest[j] * rotation_of(&b.matrix);
            assert!(q[k].angle_to(&want) < 1e-12);
            let want_t = frames.offsets[j] + frames.rest[j] * b.location;
            assert!((t[k] - want_t).norm() < 1e-12);
        }
        let (qb, loc) = frames.to_basis(&q, &t);
        for (k, b) in bases.iter().enumerate() {
            assert!(qb[k].angle_to(&rotation_of(&b.matrix)) < 1e-12);
            assert!((loc[k] - b.location).norm() < 1e-12);
        }
    }

    #[test]
    fn scaled_and_degenerate_matrices() {
        let r = UnitQuaternion::from_euler_angles(1.0, 0.2, -0.3);
        let m = r.to_rotation_matrix().into_inner()
            * Matrix3::from_diagonal(&Vector3::new(1.0, 3.0, 0.5));
        assert!(rotation_of(&m).angle_to(&r) < 1e-12);
        assert_eq!(rotation_of(&Matrix3::zeros()), UnitQuaternion::identity());
    }

    #[test]
    fn continuity_flips_only_the_far_hemisphere() {
        let a = UnitQuaternion::from_euler_angles(0.0, 0.0, 3.0);
        let b = UnitQuaternion::from_euler_angles(0.0, 0.0, -3.0); // near a, maybe -q
        let mut q = vec![a, Unit::new_unchecked(-b.into_inner()), b];
        make_continuous(&mut q, 1);
        assert!(q[0].coords.dot(&q[1].coords) > 0.0);
        assert!(q[1].coords.dot(&q[2].coords) > 0.0);
        assert!(q[2].angle_to(&b) < 1e-12);
    }

    #[test]
    fn bad_rest_frames_are_named() {
        let e = RestFrames::new(&[Quaternion::new(0.0, 0.0, 0.0, 0.0)], &[Vector3::zeros()])
            .unwrap_err();
        assert!(e.contains("joint 0") && e.contains("not a rotation"), "{e}");
        let e = RestFrames::new(
            &[Quaternion::identity()],
            &[Vector3::new(f64::NAN, 0.0, 0.0)],
        )
        .unwrap_err();
        assert!(e.contains("joint 0: offset"), "{e}");
        assert!(RestFrames::new(&[Quaternion::identity()], &[]).is_err());
    }
}
