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
        self.checked_peak().map(|_| ())
    }

    /// Validates the rate and the samples' finiteness, and returns the peak absolute
    /// sample value: one pass over the samples for both (they are a song's 10 million).
    pub(crate) fn checked_peak(&self) -> Result<f32, MusicError> {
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
        let top = max_abs_bits(&self.samples);
        // The bits of |v| order as the values do, and an infinity or NaN has all its
        // exponent bits set: above every finite value.
        if top >= f32::INFINITY.to_bits() {
            let i = self
                .samples
                .iter()
                .position(|v| !v.is_finite())
                .expect("a non-finite sample is there");
            return Err(bad(format!(
                "sample {i} ({:.3} s) is {}",
                i as f64 / self.rate as f64,
                self.samples[i]
            )));
        }
        Ok(f32::from_bits(top))
    }
}

/// The largest `|v|.to_bits()` of `samples` (0 when empty), in 16 independent lanes of
/// integer maxima: a loop the compiler vectorises, where `f32::max` (NaN rules) and an
/// early-exit search for a non-finite value are one sample at a time.
fn max_abs_bits(samples: &[f32]) -> u32 {
    const ABS: u32 = 0x7fff_ffff;
    let mut lanes = [0u32; 16];
    let chunks = samples.chunks_exact(16);
    let tail = chunks.remainder();
    for c in chunks {
        for (m, v) in lanes.iter_mut().zip(c) {
            *m = (*m).max(v.to_bits() & ABS);
        }
    }
    let tail_max = tail.iter().map(|v| v.to_bits() & ABS).max().unwrap_or(0);
    lanes.into_iter().max().unwrap_or(0).max(tail_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peak_and_the_first_bad_sample_are_found() {
        let mut samples: Vec<f32> = (0..1000).map(|i| ((i as f32) * 0.1).sin() * 0.5).collect();
        samples[777] = -0.9;
        let audio = Audio::from_mono(samples.clone(), 8000).unwrap();
        assert_eq!(audio.checked_peak().unwrap(), 0.9);
        for (bad, name) in [(f32::NAN, "NaN"), (f32::NEG_INFINITY, "-inf")] {
            let mut s = samples.clone();
            s[901] = bad;
            s[990] = f32::INFINITY;
            let e = Audio::from_mono(s, 8000).unwrap_err().to_string();
            assert!(e.contains("sample 901") && e.contains(name), "{e}");
        }
        assert_eq!(max_abs_bits(&[]), 0);
    }
}
