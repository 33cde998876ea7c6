//! Audio as the analysis sees it: one mono channel of f32 samples at a known rate.

use crate::error::MusicError;

/// Mono audio (channels mixed down by their mean) with its sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Audio {
    /// Mono samples, nominally in [-1, 1].
    pub samples: Vec<f32>,
    /// Samples per second.
    pub rate: u32,
    /// Channels of the source before the mixdown.
    pub channels: usize,
    /// Where the audio came from (a file path or "samples"), used in error messages.
    pub source_name: String,
}

impl Audio {
    /// Wrap mono samples, rejecting a zero rate and NaN/inf samples (with the index of
    /// the first bad one).
    pub fn from_mono(samples: Vec<f32>, rate: u32) -> Result<Self, MusicError> {
        let audio = Self {
            samples,
            rate,
            channels: 1,
            source_name: "samples".into(),
        };
        audio.check()?;
        Ok(audio)
    }

    /// Duration in seconds.
    pub fn seconds(&self) -> f64 {
        self.samples.len() as f64 / self.rate as f64
    }

    /// Validate the rate and the samples' finiteness.
    pub(crate) fn check(&self) -> Result<(), MusicError> {
        let bad = |reason: String| MusicError::BadAudio {
            source_name: self.source_name.clone(),
            reason,
        };
        if !(1000..=768_000).contains(&self.rate) {
            return Err(bad(format!(
                "sample rate {} Hz; supported rates are 1000-768000 Hz",
                self.rate
            )));
        }
        if let Some(i) = self.samples.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "sample {i} ({:.3} s) is {}",
                i as f64 / self.rate as f64,
                self.samples[i]
            )));
        }
        Ok(())
    }

    /// Peak absolute sample value.
    pub(crate) fn peak(&self) -> f32 {
        self.samples.iter().fold(0.0f32, |m, v| m.max(v.abs()))
    }
}
