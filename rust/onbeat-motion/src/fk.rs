//! Forward kinematics: global joint positions from the local transforms of a [`Motion`].
//!
//! A joint's global transform is its parent's times `Translation(t) * Rotation(r)` with
//! its local translation `t` and rotation `r` (the BVH convention, which the ASF reader
//! also produces). Joints are stored parent first, so one pass over the joints per frame
//! suffices; the only allocations are the output and one scratch buffer of global
//! rotations reused for every frame.

use nalgebra::{UnitQuaternion, Vector3};

use crate::{JointPositions, Motion, Pose, Skeleton};

impl Motion {
    /// Global positions of every joint at every frame.
    pub fn positions(&self) -> JointPositions {
        let joints = self.skeleton.len();
        let mut data = Vec::with_capacity(joints * self.frames());
        let mut rotations = vec![UnitQuaternion::identity(); joints];
        let mut out = vec![Vector3::zeros(); joints];
        for pose in &self.poses {
            pose_positions(&self.skeleton, pose, &mut rotations, &mut out);
            data.extend_from_slice(&out);
        }
        JointPositions {
            fps: self.fps,
            up: self.up,
            root: 0,
            names: self
                .skeleton
                .joints
                .iter()
                .map(|j| j.name.clone())
                .collect(),
            data,
        }
    }

    /// Global positions of the end sites, frame-major: for every frame, one position per
    /// joint that has an end site, in joint order. Returns the joint indices as well.
    /// Useful where the tips (toes, fingertips, head top) matter, as they are no joint.
    pub fn end_site_positions(&self) -> (Vec<usize>, Vec<Vector3<f64>>) {
        let joints = self.skeleton.len();
        let ends: Vec<usize> = (0..joints)
            .filter(|&j| self.skeleton.joints[j].end_site.is_some())
            .collect();
        let mut data = Vec::with_capacity(ends.len() * self.frames());
        let mut rotations = vec![UnitQuaternion::identity(); joints];
        let mut out = vec![Vector3::zeros(); joints];
        for pose in &self.poses {
            pose_positions(&self.skeleton, pose, &mut rotations, &mut out);
            for &j in &ends {
                let site = self.skeleton.joints[j].end_site.unwrap_or_default();
                data.push(out[j] + rotations[j] * site);
            }
        }
        (ends, data)
    }
}

/// Global positions (into `out`) and rotations (into `rotations`) of one pose. Both
/// slices must have one entry per joint.
pub fn pose_positions(
    skeleton: &Skeleton,
    pose: &Pose,
    rotations: &mut [UnitQuaternion<f64>],
    out: &mut [Vector3<f64>],
) {
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let t = pose.translations[j];
        let r = pose.rotations[j];
        match joint.parent {
            Some(p) if p < j => {
                out[j] = out[p] + rotations[p] * t;
                rotations[j] = rotations[p] * r;
            }
            _ => {
                out[j] = t;
                rotations[j] = r;
            }
        }
    }
}
