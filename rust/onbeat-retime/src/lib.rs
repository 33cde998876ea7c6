//! Re-timing a motion through matched feature points and beats.
//!
//! - [`time_map`]: a monotone map from output time to target time through the matched
//!   pairs (steady around each pair by default; linear, monotone cubic or quintic).
//! - [`warp`]: resample a target [`onbeat_motion::Motion`] at the mapped times (rotations
//!   by slerp, translations by lerp, the root's horizontal motion as a velocity in its
//!   heading frame so that feet do not slide).
//! - [`channels`]: encode a motion as an N x D matrix of continuous channels (for the GPDM)
//!   and decode such a matrix back to a motion.
//! - [`gpdm`]: the other re-timing method: a GPDM of the target, each segment between
//!   matched pairs re-sampled in its latent space.
//! - [`keys`]: move an animator's keyframes through the time map (handles scaled by the
//!   local speed, keys added only where the map bends too much between two keys).
//! - [`cycle`]: continue a short target past its end (loop a cyclic one at a pose- and
//!   velocity-matched loop point, root motion carried on; hold a non-cyclic one).
//! - [`gpdm_continue`]: continue a short target by its GPDM's mean dynamics instead.
//! - [`valid_motion`]: a target checked once ([`ValidMotion`]) for all of the above.
//! - [`heading`]: the root's heading (yaw about the up vector), shared by warp and channels.

pub mod channels;
pub mod cycle;
pub mod error;
pub mod gpdm;
pub mod gpdm_continue;
pub(crate) mod gpdm_mean;
pub(crate) mod gpdm_residual;
pub mod heading;
pub mod keys;
pub(crate) mod slopes;
pub(crate) mod steady;
pub mod time_map;
pub mod valid_motion;
pub mod warp;

pub use channels::{ChannelEncoding, Column, RootStart};
pub use cycle::{continue_motion, find_cycle, Continuation, Continued, Cycle, CycleParams};
pub use error::RetimeError;
pub use gpdm::{
    retime_gpdm, training_matrix, Channels, GpdmPoses, GpdmRetimeError, GpdmRetimeParams,
    GpdmRetimed, GpdmSummary, ValidGpdmRetimeParams,
};
pub use gpdm_continue::{continue_dynamics, DynamicsParams, DynamicsSummary};
pub use heading::Heading;
pub use keys::{retime_keys, FrameMap, Key, KeyInterpolation, RetimedKeys};
pub use onbeat_gpdm;
pub use onbeat_motion::resample::slerp;
pub use time_map::{Interpolation, TimeMap};
pub use valid_motion::ValidMotion;
pub use warp::{
    output_frames, warp_at, warp_motion, warp_root_translation, ValidWarpParams, WarpParams,
};

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, RetimeError>;
