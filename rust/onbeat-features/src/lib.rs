//! Feature points of a target motion (ALGORITHM.md section 2).
//!
//! Three features per frame of the root-relative joint positions: weight effort (the
//! angle every joint sweeps about the root), motion span (distance from the joint's mean
//! position) and motion density (distance travelled per unit of span). Each is
//! normalised to [0, 1] over the clip and combined with user weights into a curve whose
//! local minima, the calm key moments of the motion, are the feature points that the
//! re-timing puts on the source's beats.
//!
//! # Choices
//!
//! - Features are computed on `positions.relative_to_root()`; joints at the origin (the
//!   root, and joints that coincide with it) are skipped in the effort sum.
//! - Effort and density are defined on frame intervals; each frame gets the mean of its
//!   two adjacent intervals (one at the clip's ends), which keeps a still instant on its
//!   nearest frame instead of half a frame early.
//! - A frame is a feature point when it is an interior local minimum of the curve (a flat
//!   run counts once, at its middle; the first and last frames never), with a
//!   prominence of at least 10 % of the curve's range and at least 0.2 s from a lower
//!   kept point. No smoothing by default. All three filters are settable.
//!
//! # Why those filters: measurements
//!
//! `cargo run --release -p onbeat-features --example measure_real` compares the points
//! with reference steps (maxima of the feet's horizontal separation, at 30 fps, extended
//! by one period at a clip end where a step is cut off), with the clip's preset weights:
//!
//! | clip (preset) | ref. steps | raw minima | default filters | steps hit (<= 3 f) | mean \|point - step\| |
//! |---|---|---|---|---|---|
//! | 02_01 walk | 5 (one at frame 2) | 5 | 4 | 4/5 | 2.0 frames |
//! | 35_18 jog (run) | 4 | 4 | 4 | 4/4 | 0.2 frames |
//! | 02_03 jog (run) | 4 (one at frame 0) | 3 | 3 | 3/4 | 0.7 frames |
//! | 131_01 start-walk-stop | ~9 | 27 | 9 | 6/9 | 4.4 frames |
//! | 35_01 walk | 6 | 9 | 5 | 5/6 | 1.0 frames |
//! | 02_02 walk | 5 | 5 | 5 | 5/5 | 0.4 frames |
//!
//! - Steady walks and jogs (02_01, 35_18, 02_03, 02_02) have about one raw minimum per
//!   step already; the filters change nothing there but a cut-off minimum at a clip end.
//! - 35_01 shows a second, shallow minimum 3-4 frames after each step (9 raw minima for
//!   6 steps): the 0.2 s separation removes it.
//! - 131_01 starts and ends standing: mocap jitter makes 27 raw minima; the prominence
//!   filter leaves 9 (one per step of the walk, one in the still start).
//! - Gaussian smoothing of 1-3 frames did no better than the prominence filter
//!   (131_01: 8-16 points), moved points by a frame and lost key moments near the clip's
//!   ends (35_01: 4 of 6 steps; 02_02: 4 of 5; 35_18: 3 of 4), so it is off by default.
//! - On 02_01 the points sit consistently 2 frames before the feet's widest separation:
//!   the calmest instant of the limbs comes just before the heel strike.
//! - Harder walks are weaker: 03_01 (uneven terrain) 7 points for 4 steps, 3 hit;
//!   05_01 (a dancer's walk) 9 points for 8 steps, 6 hit.
//! - The preset weights: see [`FeatureParams::preset`] and `--example weights_sweep`.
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
    FeatureParams, Features, ValidFeatureParams, DEFAULT_MIN_PROMINENCE, DEFAULT_MIN_SEPARATION,
    DEFAULT_SMOOTHING,
};
pub use preset::Preset;
