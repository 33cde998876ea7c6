//! The in-memory motion model shared by every reader and writer.
//!
//! Every format is converted to one representation: a tree of joints with rest offsets,
//! and per frame a local translation and a local rotation for every joint. A joint's
//! global transform is its parent's global transform times
//! `Translation(translation) * Rotation(rotation)`, as in BVH. ASF/AMC bones are converted
//! on reading (the bone's axis frame is folded into the local rotation), so FK, resampling
//! and BVH writing need no format-specific code.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A coordinate axis; used for the up axis of a motion (BVH is usually Y-up, Blender Z-up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    #[serde(alias = "X")]
    X,
    #[serde(alias = "Y")]
    Y,
    #[serde(alias = "Z")]
    Z,
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Axis {
    type Err = crate::MotionError;
    /// `x`, `y` or `z`, in either case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            _ => Err(crate::MotionError::UnknownAxis(s.to_string())),
        }
    }
}

impl Axis {
    /// Every axis name: what [`Axis::name`] gives and `FromStr` and serde accept.
    pub const NAMES: [&'static str; 3] = ["x", "y", "z"];

    /// The lower-case name (`x`, `y`, `z`).
    pub fn name(self) -> &'static str {
        Self::NAMES[self.index()]
    }

    /// Index of the axis in a 3-vector (X = 0, Y = 1, Z = 2).
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Unit vector along the axis.
    pub fn unit(self) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        v[self.index()] = 1.0;
        v
    }
}

/// One animated channel of a joint, as a BVH `CHANNELS` line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ChannelKind {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

/// A joint of the skeleton. Joints are stored so that a parent always comes before its
/// children (index 0 is the root).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    /// Rest offset from the parent joint, in the parent's frame.
    pub offset: Vector3<f64>,
    /// The channels in file order; a BVH writer writes them back in this order
    /// (rotation order included).
    pub channels: Vec<ChannelKind>,
    /// Offset of the end site, for leaf joints that have one.
    pub end_site: Option<Vector3<f64>>,
}

/// The joint hierarchy of a motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skeleton {
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Number of joints.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// True when the skeleton has no joints.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// Index of the joint with the given name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The joints' names, in joint order.
    pub fn names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }
}

/// The local transforms of every joint at one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Local translation per joint: the rest offset, or the position channels where the
    /// joint has them (the root's global position for the root).
    pub translations: Vec<Vector3<f64>>,
    /// Local rotation per joint.
    pub rotations: Vec<UnitQuaternion<f64>>,
}

/// A skeleton animated over frames sampled at a constant rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// A name for messages (usually the file name).
    pub name: String,
    pub skeleton: Skeleton,
    /// Frames per second.
    pub fps: f64,
    /// The world up axis of the data.
    pub up: Axis,
    pub poses: Vec<Pose>,
}

impl Motion {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.poses.len()
    }

    /// Duration in seconds between the first and the last frame.
    pub fn duration(&self) -> f64 {
        if self.poses.len() < 2 {
            0.0
        } else {
            (self.poses.len() - 1) as f64 / self.fps
        }
    }

    /// A motion of the same name, skeleton and up axis with other `poses` at `fps`: what
    /// every resampling, slicing and re-timing returns.
    pub fn with_poses(&self, fps: f64, poses: Vec<Pose>) -> Motion {
        Motion {
            name: self.name.clone(),
            skeleton: self.skeleton.clone(),
            fps,
            up: self.up,
            poses,
        }
    }
}
