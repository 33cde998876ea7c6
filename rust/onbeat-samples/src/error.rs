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
