//! What every reader needs and no reader owns: the options of loading (what a file cannot
//! say about itself) and reading a file with its name in the error. A leaf module: the
//! readers ([`crate::bvh`], [`crate::amc`]) and the dispatcher ([`crate::load`]) import it,
//! it imports none of them.

use std::path::{Path, PathBuf};

use crate::{Axis, MotionError};

/// What the files cannot say (or say wrongly) about themselves.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// The real frame rate, overriding the file's (BVH `Frame Time` is often wrong in
    /// converted CMU data; AMC has none and defaults to 120 fps, CMU's native rate).
    pub input_fps: Option<f64>,
    /// The ASF skeleton of an AMC file; found beside the AMC when not given.
    pub asf: Option<PathBuf>,
    /// The world up axis, overriding detection (BVH) or the Y-up default (AMC).
    pub up: Option<Axis>,
}

impl LoadOptions {
    /// Checks the options themselves (a rate must be finite and positive).
    pub(crate) fn checked_fps(&self, name: &str) -> Result<Option<f64>, MotionError> {
        match self.input_fps {
            Some(fps) if !(fps.is_finite() && fps > 0.0) => Err(MotionError::invalid(
                name,
                format!("input frame rate {fps} must be finite and positive"),
            )),
            other => Ok(other),
        }
    }
}

/// Reads a whole file, naming it in the error.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, MotionError> {
    std::fs::read(path).map_err(|e| MotionError::io(path, e))
}

/// The file name of a path, for messages and motion names.
pub fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
