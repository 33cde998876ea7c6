//! `load_motion`: a motion file (BVH, CMU ASF/AMC) read by onbeat-motion's loader, as the
//! arrays `transfer` takes. For scripts and tests that want the binding to see exactly
//! what the CLI reads (the add-on reads Blender's own data instead).

use std::path::PathBuf;

use numpy::ndarray::{Array2, Array3};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use onbeat::{load, parse_named, Axis, LoadOptions};

use crate::arrays;
use crate::error::{guarded, BindError};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(load_motion, m)?)?;
    Ok(())
}

/// Reads a `.bvh` or `.amc` file. `input_fps` overrides the file's rate, `asf` gives an
/// AMC's skeleton (else the subject's .asf beside it), `up` ("x", "y", "z") overrides the
/// detected up axis. Returns a dict: `name`, `fps`, `up`, `joint_names`, `parents` (-1
/// for the root), `offsets` (J, 3), `rotations` (frames, J, 4: w, x, y, z),
/// `translations` (frames, J, 3), `positions` (frames, J, 3: global joint positions by
/// forward kinematics) and `root`.
#[pyfunction]
#[pyo3(signature = (path, *, input_fps = None, asf = None, up = None))]
fn load_motion<'py>(
    py: Python<'py>,
    path: PathBuf,
    input_fps: Option<f64>,
    asf: Option<PathBuf>,
    up: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let up = up
        .map(|u| parse_named::<Axis>("up", &u))
        .transpose()
        .map_err(BindError::from)?;
    let options = LoadOptions { input_fps, asf, up };
    let (motion, positions) = py.detach(|| {
        guarded("load_motion", || {
            let motion = load(&path, &options)?;
            let positions = motion.positions();
            Ok::<_, BindError>((motion, positions))
        })
    })?;
    let joints = motion.skeleton.len();
    let (rot, tra) = arrays::motion_to_arrays(&motion);
    let offsets = Array2::from_shape_fn((joints, 3), |(j, k)| motion.skeleton.joints[j].offset[k]);
    let pos = Array3::from_shape_fn((positions.frames(), joints, 3), |(f, j, k)| {
        positions.frame(f)[j][k]
    });
    let d = PyDict::new(py);
    d.set_item("name", &motion.name)?;
    d.set_item("fps", motion.fps)?;
    d.set_item("up", motion.up.name())?;
    d.set_item("joint_names", motion.skeleton.names())?;
    let parents: Vec<i64> = motion
        .skeleton
        .joints
        .iter()
        .map(|j| j.parent.map_or(-1, |p| p as i64))
        .collect();
    d.set_item("parents", parents)?;
    d.set_item("offsets", offsets.into_pyarray(py))?;
    d.set_item("rotations", rot.into_pyarray(py))?;
    d.set_item("translations", tra.into_pyarray(py))?;
    d.set_item("positions", pos.into_pyarray(py))?;
    d.set_item("root", positions.root)?;
    Ok(d)
}
