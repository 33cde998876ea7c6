//! The GPDM stage on its own: learn a model of a pose matrix, predict poses from latent
//! points. The model travels as its JSON text (the CLI's `onbeat gpdm` format), so a
//! caller can store it (in a .blend text block, a file) and predict later.

use nalgebra::DMatrix;
use numpy::ndarray::{Array1, Array2, ArrayView2};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use onbeat::onbeat_gpdm::{Gpdm, GpdmError, GpdmParams};

use crate::error::{guarded, onbeat_err, BindError};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(gpdm_fit, m)?)?;
    m.add_function(wrap_pyfunction!(gpdm_predict, m)?)?;
    Ok(())
}

fn matrix(a: ArrayView2<f64>, what: &str) -> Result<DMatrix<f64>, String> {
    let (rows, cols) = a.dim();
    if rows == 0 || cols == 0 {
        return Err(format!("{what}: the matrix is empty ({rows} x {cols})"));
    }
    if let Some(((r, c), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(format!(
            "{what}: value {v} at row {r}, column {c} is not finite"
        ));
    }
    Ok(DMatrix::from_fn(rows, cols, |r, c| a[[r, c]]))
}

fn to_array(m: &DMatrix<f64>) -> Array2<f64> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(r, c)| m[(r, c)])
}

/// Learns a GPDM (MAP, Wang et al. 2008) of `y` (N frames x D pose dimensions). Returns a
/// dict: `latent` (N x d), `mean` (D), `objective`, `objective_initial`, `iterations`,
/// `seconds`, `frame_stride` (clip frames per training frame) and `model` (JSON text
/// for [`gpdm_predict`]).
/// A `None` argument keeps [`GpdmParams`]' default (written there only).
#[pyfunction]
#[pyo3(signature = (y, *, latent_dim = None, balanced = None, max_iterations = None, tolerance = None, max_training_frames = None))]
fn gpdm_fit<'py>(
    py: Python<'py>,
    y: PyArrayLike2<'py, f64, AllowTypeChange>,
    latent_dim: Option<usize>,
    balanced: Option<bool>,
    max_iterations: Option<usize>,
    tolerance: Option<f64>,
    max_training_frames: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let y = matrix(y.as_array(), "gpdm_fit").map_err(onbeat_err)?;
    let (gpdm, json) = py.detach(|| {
        guarded("gpdm_fit", || {
            let mut p = GpdmParams::new();
            if let Some(d) = latent_dim {
                p = p.latent_dim(d);
            }
            if let Some(on) = balanced {
                p = p.balanced(on);
            }
            if let Some(n) = max_iterations {
                p = p.max_iterations(n);
            }
            if let Some(t) = tolerance {
                p = p.tolerance(t);
            }
            if let Some(n) = max_training_frames {
                p = p.max_training_frames(n);
            }
            let fail = |source: GpdmError| BindError::Gpdm {
                what: "gpdm_fit",
                source,
            };
            let g = p.fit(&y).map_err(fail)?;
            let json = g.to_json().map_err(fail)?;
            Ok::<_, BindError>((g, json))
        })
    })?;
    let m = gpdm.model();
    let d = PyDict::new(py);
    d.set_item("latent", to_array(gpdm.latent()).into_pyarray(py))?;
    d.set_item(
        "mean",
        Array1::from(gpdm.mean().as_slice().to_vec()).into_pyarray(py),
    )?;
    d.set_item("objective", m.objective)?;
    d.set_item("objective_initial", m.objective_initial)?;
    d.set_item("iterations", m.iterations)?;
    d.set_item("seconds", m.seconds)?;
    d.set_item("frame_stride", gpdm.frame_stride())?;
    d.set_item("model", json)?;
    Ok(d)
}

/// Mean poses (M x D, data mean added) and predictive variances (M) of a GPDM (`model`:
/// the JSON text from [`gpdm_fit`]) at latent points `x` (M x d).
#[pyfunction]
fn gpdm_predict<'py>(
    py: Python<'py>,
    model: String,
    x: PyArrayLike2<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyDict>> {
    let x = matrix(x.as_array(), "gpdm_predict").map_err(onbeat_err)?;
    let (poses, var) = py.detach(|| {
        guarded("gpdm_predict", || {
            let fail = |what, source| BindError::Gpdm { what, source };
            let g = Gpdm::from_json(&model).map_err(|e| fail("gpdm_predict: model", e))?;
            if x.ncols() != g.latent_dim() {
                return Err(BindError::Input(format!(
                    "gpdm_predict: latent points have {} columns, the model's latent space has {}",
                    x.ncols(),
                    g.latent_dim()
                )));
            }
            g.predict_many(&x).map_err(|e| fail("gpdm_predict", e))
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("poses", to_array(&poses).into_pyarray(py))?;
    d.set_item("variance", Array1::from(var).into_pyarray(py))?;
    Ok(d)
}
