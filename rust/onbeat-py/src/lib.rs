//! Python binding of onbeat: the module `onbeat_native`, loaded by the Blender add-on.
//!
//! One function per stage (`rhythm`, `features`, `match_points`, `gpdm_fit` and
//! `gpdm_predict`, `transfer`, plus `sample` to make the demo's inputs, `load_motion` to
//! read a file as the CLI does, `names` for the accepted names of every choice, and
//! `model_channels`/`basis_channels` to convert a rig's pose-bone channels), keyword
//! arguments named as the CLI names its
//! options (`fps` is the analysis rate R, `input_fps` a clip's own rate, `window`,
//! `preset`, `weights`, `tempo_range`, `extend_beats`, `method`, `seed`), numpy arrays in
//! (float64 arrays are read in place) and out (moved into numpy, not copied), results as
//! dicts of plain values and arrays (`transfer`'s is the CLI's report, key for key). Bad
//! input raises `OnbeatError` (a `ValueError`) with the CLI's message, every Rust error
//! mapped once ([`error::BindError`]); the heavy stages release the GIL.

mod arrays;
mod engine;
mod error;
mod gpdm;
mod keys;
mod motion_file;
mod progress;
mod rig;
mod stages;

use pyo3::prelude::*;

pub use error::OnbeatError;

#[pymodule]
fn onbeat_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OnbeatError", m.py().get_type::<OnbeatError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    stages::register(m)?;
    gpdm::register(m)?;
    rig::register(m)?;
    motion_file::register(m)?;
    keys::register(m)?;
    progress::register(m)?;
    Ok(())
}
