//! The human skeleton both samples are animated on.

use nalgebra::Vector3;
use onbeat_motion::{ChannelKind, Joint, Skeleton};

/// Joint indices of [`human_skeleton`] (parents come before children).
pub mod joint {
    pub const HIPS: usize = 0;
    pub const SPINE: usize = 1;
    pub const CHEST: usize = 2;
    pub const NECK: usize = 3;
    pub const HEAD: usize = 4;
    pub const LEFT_SHOULDER: usize = 5;
    pub const LEFT_ARM: usize = 6;
    pub const LEFT_FORE_ARM: usize = 7;
    pub const LEFT_HAND: usize = 8;
    pub const RIGHT_SHOULDER: usize = 9;
    pub const RIGHT_ARM: usize = 10;
    pub const RIGHT_FORE_ARM: usize = 11;
    pub const RIGHT_HAND: usize = 12;
    pub const LEFT_UP_LEG: usize = 13;
    pub const LEFT_LEG: usize = 14;
    pub const LEFT_FOOT: usize = 15;
    pub const LEFT_TOE: usize = 16;
    pub const RIGHT_UP_LEG: usize = 17;
    pub const RIGHT_LEG: usize = 18;
    pub const RIGHT_FOOT: usize = 19;
    pub const RIGHT_TOE: usize = 20;
    /// Number of joints.
    pub const COUNT: usize = 21;
}

/// Thigh length (hip to knee), metres.
pub(crate) const THIGH: f64 = 0.42;
/// Shin length (knee to ankle), metres.
pub(crate) const SHIN: f64 = 0.41;
/// Hip height of the rest pose: hip joint 0.06 below the root, leg, ankle 0.06 above the
/// ground, so that a flat foot's toe touches y = 0.
pub(crate) const HIP_HEIGHT: f64 = 0.06 + THIGH + SHIN + 0.06;

/// A 21-joint human skeleton in metres, Y-up, facing +Z (so the character's left is +X),
/// arms hanging down in the rest pose. Channels as BVH writers expect: the root has
/// `Xposition Yposition Zposition Zrotation Xrotation Yrotation`, every other joint
/// `Zrotation Xrotation Yrotation`.
pub fn human_skeleton() -> Skeleton {
    let root_channels = vec![
        ChannelKind::Xposition,
        ChannelKind::Yposition,
        ChannelKind::Zposition,
        ChannelKind::Zrotation,
        ChannelKind::Xrotation,
        ChannelKind::Yrotation,
    ];
    let rot = vec![
        ChannelKind::Zrotation,
        ChannelKind::Xrotation,
        ChannelKind::Yrotation,
    ];
    let v = Vector3::new;
    // (name, parent, offset, end site)
    type Row = (
        &'static str,
        Option<usize>,
        Vector3<f64>,
        Option<Vector3<f64>>,
    );
    #[rustfmt::skip]
    let table: [Row; joint::COUNT] = [
        ("Hips", None, v(0.0, 0.0, 0.0), None),
        ("Spine", Some(joint::HIPS), v(0.0, 0.10, 0.0), None),
        ("Chest", Some(joint::SPINE), v(0.0, 0.15, 0.0), None),
        ("Neck", Some(joint::CHEST), v(0.0, 0.22, 0.0), None),
        ("Head", Some(joint::NECK), v(0.0, 0.10, 0.0), Some(v(0.0, 0.16, 0.0))),
        ("LeftShoulder", Some(joint::CHEST), v(0.03, 0.18, 0.0), None),
        ("LeftArm", Some(joint::LEFT_SHOULDER), v(0.14, 0.0, 0.0), None),
        ("LeftForeArm", Some(joint::LEFT_ARM), v(0.0, -0.28, 0.0), None),
        ("LeftHand", Some(joint::LEFT_FORE_ARM), v(0.0, -0.25, 0.0), Some(v(0.0, -0.08, 0.0))),
        ("RightShoulder", Some(joint::CHEST), v(-0.03, 0.18, 0.0), None),
        ("RightArm", Some(joint::RIGHT_SHOULDER), v(-0.14, 0.0, 0.0), None),
        ("RightForeArm", Some(joint::RIGHT_ARM), v(0.0, -0.28, 0.0), None),
        ("RightHand", Some(joint::RIGHT_FORE_ARM), v(0.0, -0.25, 0.0), Some(v(0.0, -0.08, 0.0))),
        ("LeftUpLeg", Some(joint::HIPS), v(0.09, -0.06, 0.0), None),
        ("LeftLeg", Some(joint::LEFT_UP_LEG), v(0.0, -THIGH, 0.0), None),
        ("LeftFoot", Some(joint::LEFT_LEG), v(0.0, -SHIN, 0.0), None),
        ("LeftToe", Some(joint::LEFT_FOOT), v(0.0, -0.06, 0.12), Some(v(0.0, 0.0, 0.06))),
        ("RightUpLeg", Some(joint::HIPS), v(-0.09, -0.06, 0.0), None),
        ("RightLeg", Some(joint::RIGHT_UP_LEG), v(0.0, -THIGH, 0.0), None),
        ("RightFoot", Some(joint::RIGHT_LEG), v(0.0, -SHIN, 0.0), None),
        ("RightToe", Some(joint::RIGHT_FOOT), v(0.0, -0.06, 0.12), Some(v(0.0, 0.0, 0.06))),
    ];
    let joints = table
        .into_iter()
        .map(|(name, parent, offset, end_site)| Joint {
            name: name.to_string(),
            parent,
            offset,
            channels: if parent.is_none() {
                root_channels.clone()
            } else {
                rot.clone()
            },
            end_site,
        })
        .collect();
    Skeleton { joints }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_come_first_and_names_are_unique() {
        let s = human_skeleton();
        assert_eq!(s.len(), joint::COUNT);
        for (i, j) in s.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                assert!(p < i, "{} before its parent", j.name);
            }
            assert_eq!(s.find(&j.name), Some(i));
        }
        assert_eq!(s.find("LeftToe"), Some(joint::LEFT_TOE));
        assert_eq!(s.find("RightHand"), Some(joint::RIGHT_HAND));
    }
}
