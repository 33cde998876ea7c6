//! Procedural motions with a known answer, for tests and the built-in demo.
//!
//! - [`walker`]: a walk cycle whose feature points (the low-effort moments of each step)
//!   are at a known phase, given by [`walker_step_frames`].
//! - [`dancer`]: a bouncing dancer whose hips dip on every beat of a slowly drifting
//!   tempo, the true beats given by [`dancer_beat_frames`].
//! - [`stepper`]: a dancer stepping a figure (waltz, salsa, rumba...) on the beats, its
//!   body moving over the figure only, the beats given by [`stepper_beat_frames`].
//! - [`song`]: music (drums, bass, chords) with exactly known beat times, written as WAV
//!   by [`song::write_wav`]: the beats-from-music tests and the demo's song.
//!
//! Both are full [`onbeat_motion::Motion`]s on a 21-joint human skeleton in metres, Y-up,
//! facing +Z ([`human_skeleton`]), so they go through the same FK, analysis and writers
//! as real mocap. Parameters are checked once ([`WalkerParams::check`],
//! [`DancerParams::check`]), so generating a motion cannot fail. Noise is seeded
//! (ChaCha8): the same parameters give the same motion.

mod dancer;
mod error;
mod noise;
mod rig;
mod skeleton;
pub mod song;
mod stepper;
mod walker;

pub use dancer::{dancer, dancer_beat_frames, DancerParams, ValidDancerParams};
pub use error::SampleError;
pub use skeleton::{human_skeleton, joint};
pub use stepper::{stepper, stepper_beat_frames, StepperParams, ValidStepperParams};
pub use walker::{walker, walker_step_frames, ValidWalkerParams, WalkerParams};
