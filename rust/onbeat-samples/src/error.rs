//! Errors of the sample-parameter builders.

/// A sample parameter outside its valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    /// `name` = `value` is not allowed; `expected` says what is.
    #[error("sample parameter {name} = {value} is invalid: expected {expected}")]
    Invalid {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// Check `lo <= value <= hi` and finiteness, naming the parameter on failure.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), SampleError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(SampleError::Invalid {
            name,
            value,
            expected,
        })
    }
}

/// The checks every timed sample shares: fps in (0, 1000], a length in [0, 1e6] s of at
/// least 2 frames, a tempo in [20, 400] BPM.
pub(crate) fn check_clip(fps: f64, seconds: f64, bpm: f64) -> Result<(), SampleError> {
    check_range("fps", fps, f64::MIN_POSITIVE, 1000.0, "in (0, 1000]")?;
    check_range("seconds", seconds, 0.0, 1e6, "in [0, 1e6]")?;
    check_range(
        "seconds * fps",
        (seconds * fps).round(),
        2.0,
        f64::MAX,
        "at least 2 frames",
    )?;
    check_range("bpm", bpm, 20.0, 400.0, "in [20, 400]")
}
