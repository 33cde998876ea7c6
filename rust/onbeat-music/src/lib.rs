//! Beats from music: the rhythm source for animators who have the song, not a dance.
//!
//! ```text
//! file --symphonia--> mono audio --(decimate)--> log-power mel spectrogram
//!      -> positive first difference, mean over bands = onset envelope (librosa style)
//!      -> autocorrelation tempogram + log-normal prior -> global tempo
//!      -> Viterbi over local tempogram columns         -> local tempo curve
//!      -> onbeat-rhythm's DP (`beats::track_local`) with the local period
//!      -> trimmed, sub-frame, latency-compensated beat times (+ downbeats if the meter shows)
//! ```
//!
//! Also: beats files ([`read_beats_file`]) and exact BPM grids ([`BpmGrid`]), and the
//! mir_eval metrics the tests and the measurement script report
//! (`onbeat_rhythm::evaluate`, shared with the motion side).
//!
//! Entry point: `MusicParams::new().check()?.analyze_file(path)`.

pub mod audio;
pub mod beats_file;
mod decimate;
pub mod decode;
mod downbeat;
pub mod error;
pub mod grid;
mod mel;
pub mod onset;
mod opus;
pub mod params;
pub mod regroup;
mod split;
#[doc(hidden)]
pub mod stages;
mod syncopation;
pub mod tempo;
mod track;

pub use audio::Audio;
pub use beats_file::{is_beats_path, parse_beats, read_beats_file, BeatsFile};
pub use decode::{decode_audio_bytes, is_music_path, music_extensions, read_audio};
pub use error::MusicError;
pub use grid::BpmGrid;
pub use onset::OnsetEnvelope;
pub use params::{MusicParams, ValidMusicParams};
pub use track::MusicBeats;
