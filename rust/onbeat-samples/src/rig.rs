//! Building one pose from joint angles: the shared plumbing of the samples.

use nalgebra::{UnitQuaternion, Vector3};
use onbeat_motion::{Pose, Skeleton};

/// Rotation about the X axis (pitch: for a limb pointing down, a negative angle swings it
/// forward towards +Z).
pub(crate) fn rx(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
}

/// Rotation about the Y (up) axis.
pub(crate) fn ry(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)
}

/// Rotation about the Z axis (for a limb pointing down, positive moves it towards +X).
pub(crate) fn rz(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

/// A rest pose of `skeleton` (every joint at its offset, no rotation) to fill in.
pub(crate) fn rest_pose(skeleton: &Skeleton) -> Pose {
    Pose {
        translations: skeleton.joints.iter().map(|j| j.offset).collect(),
        rotations: vec![UnitQuaternion::identity(); skeleton.len()],
    }
}
