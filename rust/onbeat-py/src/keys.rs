//! `retime_keys`: one F-curve's keyframes moved through the time map (onbeat-retime's
//! `keys`), so that the add-on writes editable keys instead of a key on every frame.

use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use onbeat_retime::{retime_keys as retime, FrameMap, Key, KeyInterpolation};

use crate::error::onbeat_err;

/// Blender's `Keyframe.interpolation` enum values (foreach_get gives these integers).
fn interpolation_of(code: i64) -> KeyInterpolation {
    match code {
        0 => KeyInterpolation::Constant,
        1 => KeyInterpolation::Linear,
        2 => KeyInterpolation::Bezier,
        _ => KeyInterpolation::Other,
    }
}

/// Re-times one F-curve's keys: `co`, `left`, `right` (n, 2: frame, value; the key points
/// and their Bezier handles, sorted by frame) and `interpolation` (n Blender enum codes),
/// through the time map `time_map` (target seconds after `target_start` per output frame
/// from `output_start`, scene frames at `fps`), within `tolerance` output frames. Returns
/// a dict: `co`, `left`, `right` (m, 2), `origin` (m: the input key each output key is or
/// was split after), `added` (m bools), `added_count`. `curve` names the F-curve in errors.
#[pyfunction]
#[pyo3(signature = (co, left, right, interpolation, *, time_map, fps, target_start, output_start, tolerance = 0.1, curve = ""))]
#[allow(clippy::too_many_arguments)]
fn retime_keys<'py>(
    py: Python<'py>,
    co: PyArrayLike2<'py, f64, AllowTypeChange>,
    left: PyArrayLike2<'py, f64, AllowTypeChange>,
    right: PyArrayLike2<'py, f64, AllowTypeChange>,
    interpolation: Vec<i64>,
    time_map: PyArrayLike1<'py, f64, AllowTypeChange>,
    fps: f64,
    target_start: f64,
    output_start: f64,
    tolerance: f64,
    curve: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (co, left, right) = (co.as_array(), left.as_array(), right.as_array());
    let n = co.nrows();
    for (what, a) in [("co", &co), ("left", &left), ("right", &right)] {
        if a.ncols() != 2 || a.nrows() != n {
            return Err(onbeat_err(format!(
                "retime_keys: {curve}: {what} must be ({n}, 2), got {:?}",
                a.shape()
            )));
        }
    }
    if interpolation.len() != n {
        return Err(onbeat_err(format!(
            "retime_keys: {curve}: {} interpolation codes for {n} keys",
            interpolation.len()
        )));
    }
    let keys: Vec<Key> = (0..n)
        .map(|i| Key {
            co: [co[(i, 0)], co[(i, 1)]],
            left: [left[(i, 0)], left[(i, 1)]],
            right: [right[(i, 0)], right[(i, 1)]],
            interpolation: interpolation_of(interpolation[i]),
            added: false,
            origin: i,
        })
        .collect();
    let seconds = time_map.as_array().to_vec();
    let curve_name = curve.to_string();
    let out = py
        .detach(|| {
            let map = FrameMap::from_seconds(output_start, target_start, fps, &seconds)?;
            retime(&keys, &map, tolerance, &curve_name)
        })
        .map_err(|e| onbeat_err(format!("retime_keys: {e}")))?;
    let m = out.keys.len();
    let flat = |f: &dyn Fn(&Key) -> [f64; 2]| -> Vec<f64> { out.keys.iter().flat_map(f).collect() };
    let as2 = |v: Vec<f64>| numpy::ndarray::Array2::from_shape_vec((m, 2), v);
    let d = PyDict::new(py);
    let err = |e: numpy::ndarray::ShapeError| onbeat_err(e.to_string());
    d.set_item("co", as2(flat(&|k| k.co)).map_err(err)?.into_pyarray(py))?;
    d.set_item(
        "left",
        as2(flat(&|k| k.left)).map_err(err)?.into_pyarray(py),
    )?;
    d.set_item(
        "right",
        as2(flat(&|k| k.right)).map_err(err)?.into_pyarray(py),
    )?;
    d.set_item(
        "origin",
        out.keys.iter().map(|k| k.origin).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "added",
        out.keys.iter().map(|k| k.added).collect::<Vec<_>>(),
    )?;
    d.set_item("added_count", out.added)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(retime_keys, m)?)?;
    Ok(())
}
