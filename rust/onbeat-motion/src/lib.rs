//! Motion data for onbeat: a skeleton, its per-frame local joint transforms, and the
//! global joint positions that every analysis stage works on.
//!
//! Readers (BVH, ASF/AMC) turn files into a [`Motion`]; forward kinematics turns a
//! [`Motion`] into [`JointPositions`]; writers turn a [`Motion`] back into a file.

pub mod model;
pub mod positions;

pub use model::{Axis, ChannelKind, Joint, Motion, Pose, Skeleton};
pub use positions::JointPositions;
