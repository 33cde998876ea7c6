//! Loading a motion file of any supported format, chosen by its extension (the readers
//! themselves take their options and file helpers from [`crate::input`]).

use std::path::Path;

use crate::{LoadOptions, Motion, MotionError};

/// Loads a `.bvh` or `.amc` file (case-insensitive extension).
pub fn load(path: &Path, options: &LoadOptions) -> Result<Motion, MotionError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("bvh") => crate::bvh::load_bvh(path, options),
        Some("amc") => crate::amc::load_amc(path, options),
        _ => Err(MotionError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
