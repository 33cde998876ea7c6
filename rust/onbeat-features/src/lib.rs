//! Feature points of a target motion (ALGORITHM.md section 2).
//!
//! Three features per frame of the root-relative joint positions: weight effort (the
//! angle every joint sweeps about the root), motion span (distance from the joint's mean
//! position) and motion density (distance travelled per unit of span). Each is
//! normalised to [0, 1] over the clip and combined with user weights into a curve whose
//! local minima, the calm key moments of the motion, are the feature points that the
//! re-timing puts on the source's beats.
//!
//! ```no_run
//! # fn f(positions: &onbeat_motion::JointPositions) -> Result<(), onbeat_features::FeatureError> {
//! use onbeat_features::{FeatureParams, Preset};
//! let features = FeatureParams::preset(Preset::Walk).extract(positions)?;
//! println!("{} feature points: {:?}", features.points.len(), features.points);
//! # Ok(()) }
//! ```

mod error;
mod minima;
mod params;
mod preset;
mod raw;

pub use error::FeatureError;
pub use params::{
    FeatureParams, Features, DEFAULT_MIN_PROMINENCE, DEFAULT_MIN_SEPARATION, DEFAULT_SMOOTHING,
};
pub use preset::Preset;
