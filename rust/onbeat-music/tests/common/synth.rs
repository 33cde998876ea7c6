//! Music with exactly known beats: the project's one synthesizer lives in
//! onbeat-samples (the demo and the transfer tests use it too).

pub use onbeat_samples::song::{beats_from_tempo, render, Style};
