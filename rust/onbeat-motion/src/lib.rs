//! Motion data for onbeat: a skeleton, its per-frame local joint transforms, and the
//! global joint positions that every analysis stage works on.
//!
//! Readers (BVH, ASF/AMC) turn files into a [`Motion`]; forward kinematics turns a
//! [`Motion`] into [`JointPositions`]; writers turn a [`Motion`] back into a file.
//!
//! Entry points: [`load()`] (any format, by extension, with [`LoadOptions`]),
//! [`Motion::positions`] (FK), [`Motion::resample`], [`Motion::sample_at`],
//! [`Motion::slice`], [`Motion::validate`], [`save_bvh`] / [`write_bvh`].

pub mod amc;
pub mod asf;
pub mod bvh;
pub mod bvh_write;
pub mod error;
pub mod euler;
pub mod fk;
mod hips;
pub mod input;
mod lex;
pub mod load;
pub mod model;
pub mod positions;
pub mod resample;
pub mod rest_frame;
pub mod scale;
pub mod up;
pub mod validate;

pub use amc::{find_asf, load_amc, parse_amc};
pub use asf::{parse_asf, Asf, AsfBone};
pub use bvh::{load_bvh, parse_bvh};
pub use bvh_write::{save_bvh, write_bvh};
pub use error::MotionError;
pub use input::LoadOptions;
pub use load::load;
pub use model::{Axis, ChannelKind, Joint, Motion, Pose, Skeleton};
pub use positions::{resampled_frames, JointPositions, PositionsError, ValidPositions, MAX_FRAMES};
pub use rest_frame::{Basis, RestFrames};
pub use up::detect_up;
