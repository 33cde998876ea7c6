//! A rig's pose-bone channels to and from onbeat's model (see
//! [`onbeat_motion::rest_frame`]): the add-on reads each bone's basis matrix and rest
//! relation from Blender and hands them here, so it carries no rotation maths itself.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use numpy::ndarray::{Array3, ArrayView2, ArrayView3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray3, PyArrayLike2, PyArrayLike3, PyArrayLike4};
use onbeat_motion::{Basis, RestFrames};
use pyo3::prelude::*;

use crate::arrays::check_finite3;
use crate::error::{guarded, onbeat_err, BindError};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(model_channels, m)?)?;
    m.add_function(wrap_pyfunction!(basis_channels, m)?)?;
    Ok(())
}

type Channels<'py> = (Bound<'py, PyArray3<f64>>, Bound<'py, PyArray3<f64>>);

fn rest_frames(
    rest: ArrayView2<f64>,
    offsets: ArrayView2<f64>,
    what: &str,
) -> Result<RestFrames, String> {
    if rest.ncols() != 4 || offsets.ncols() != 3 {
        return Err(format!(
            "{what}: rest_rotations must be (joints, 4) and offsets (joints, 3), got {:?} and {:?}",
            rest.dim(),
            offsets.dim()
        ));
    }
    let q: Vec<Quaternion<f64>> = rest
        .rows()
        .into_iter()
        .map(|r| Quaternion::new(r[0], r[1], r[2], r[3]))
        .collect();
    let o: Vec<Vector3<f64>> = offsets
        .rows()
        .into_iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect();
    RestFrames::new(&q, &o).map_err(|e| format!("{what}: {e}"))
}

fn to_arrays(
    frames: usize,
    joints: usize,
    q: &[UnitQuaternion<f64>],
    t: &[Vector3<f64>],
) -> (Array3<f64>, Array3<f64>) {
    let rot = Array3::from_shape_fn((frames, joints, 4), |(f, j, k)| {
        let q = q[f * joints + j];
        [q.w, q.i, q.j, q.k][k]
    });
    let tra = Array3::from_shape_fn((frames, joints, 3), |(f, j, k)| t[f * joints + j][k]);
    (rot, tra)
}

/// onbeat model channels of a rig: `basis` (frames, bones, 4, 4) the pose bones' basis
/// matrices (Blender's `matrix_basis`, row-major), `bone_index` (joints) the bone of
/// each joint (-1: a joint with no bone, e.g. a virtual root, whose basis is the
/// identity), `rest_rotations` (joints, 4: w, x, y, z) and `offsets` (joints, 3) each
/// joint's rest relation to its parent. Returns `(rotations (frames, joints, 4),
/// translations (frames, joints, 3))`, rotations continuous over frames. Scale in a
/// basis is not part of the model and is divided out of its rotation.
#[pyfunction]
#[pyo3(signature = (basis, *, bone_index, rest_rotations, offsets))]
fn model_channels<'py>(
    py: Python<'py>,
    basis: PyArrayLike4<'py, f64, AllowTypeChange>,
    bone_index: Vec<i64>,
    rest_rotations: PyArrayLike2<'py, f64, AllowTypeChange>,
    offsets: PyArrayLike2<'py, f64, AllowTypeChange>,
) -> PyResult<Channels<'py>> {
    let what = "model_channels";
    let view = basis.as_array();
    let (frames, bones, rows, cols) = view.dim();
    if (rows, cols) != (4, 4) {
        return Err(onbeat_err(format!(
            "{what}: basis must be (frames, bones, 4, 4), got {:?}",
            view.dim()
        )));
    }
    let joints = bone_index.len();
    let rest =
        rest_frames(rest_rotations.as_array(), offsets.as_array(), what).map_err(onbeat_err)?;
    if rest.joints() != joints {
        return Err(onbeat_err(format!(
            "{what}: {joints} joints in bone_index but {} rest rotations",
            rest.joints()
        )));
    }
    if let Some(&b) = bone_index.iter().find(|&&b| b < -1 || b >= bones as i64) {
        return Err(onbeat_err(format!(
            "{what}: bone index {b} is not one of the {bones} bones (or -1)"
        )));
    }
    if let Some(((f, b, _, _), v)) = view.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(onbeat_err(format!(
            "{what}: basis value {v} at frame {f}, bone {b} is not finite"
        )));
    }
    let mut bases = Vec::with_capacity(frames * joints);
    for f in 0..frames {
        for &b in &bone_index {
            bases.push(if b < 0 {
                Basis {
                    matrix: Matrix3::identity(),
                    location: Vector3::zeros(),
                }
            } else {
                let b = b as usize;
                Basis {
                    matrix: Matrix3::from_fn(|r, c| view[[f, b, r, c]]),
                    location: Vector3::new(
                        view[[f, b, 0, 3]],
                        view[[f, b, 1, 3]],
                        view[[f, b, 2, 3]],
                    ),
                }
            });
        }
    }
    let (q, t) = py.detach(|| guarded(what, || Ok::<_, BindError>(rest.to_model(&bases))))?;
    let (rot, tra) = to_arrays(frames, joints, &q, &t);
    Ok((rot.into_pyarray(py), tra.into_pyarray(py)))
}

/// The inverse of `model_channels`: each joint's basis rotation (frames, joints, 4: w, x,
/// y, z; continuous over frames) and location (frames, joints, 3) from onbeat model
/// channels `rotations` (frames, joints, 4) and `translations` (frames, joints, 3).
#[pyfunction]
#[pyo3(signature = (rotations, translations, *, rest_rotations, offsets))]
fn basis_channels<'py>(
    py: Python<'py>,
    rotations: PyArrayLike3<'py, f64, AllowTypeChange>,
    translations: PyArrayLike3<'py, f64, AllowTypeChange>,
    rest_rotations: PyArrayLike2<'py, f64, AllowTypeChange>,
    offsets: PyArrayLike2<'py, f64, AllowTypeChange>,
) -> PyResult<Channels<'py>> {
    let what = "basis_channels";
    let (r, t): (ArrayView3<f64>, ArrayView3<f64>) =
        (rotations.as_array(), translations.as_array());
    let rest =
        rest_frames(rest_rotations.as_array(), offsets.as_array(), what).map_err(onbeat_err)?;
    let (frames, joints) = (r.dim().0, r.dim().1);
    if r.dim() != (frames, rest.joints(), 4) || t.dim() != (frames, rest.joints(), 3) {
        return Err(onbeat_err(format!(
            "{what}: rotations must be (frames, {j}, 4) and translations (frames, {j}, 3), got {:?} and {:?}",
            r.dim(),
            t.dim(),
            j = rest.joints()
        )));
    }
    check_finite3(&r, &[], "basis_channels: rotations").map_err(onbeat_err)?;
    check_finite3(&t, &[], "basis_channels: translations").map_err(onbeat_err)?;
    let mut q = Vec::with_capacity(frames * joints);
    let mut v = Vec::with_capacity(frames * joints);
    for f in 0..frames {
        for j in 0..joints {
            let quat = Quaternion::new(r[[f, j, 0]], r[[f, j, 1]], r[[f, j, 2]], r[[f, j, 3]]);
            if quat.norm() <= 1e-12 {
                return Err(onbeat_err(format!(
                    "{what}: rotation at frame {f}, joint {j} is zero, not a rotation"
                )));
            }
            q.push(UnitQuaternion::from_quaternion(quat));
            v.push(Vector3::new(t[[f, j, 0]], t[[f, j, 1]], t[[f, j, 2]]));
        }
    }
    let (qb, loc) = py.detach(|| guarded(what, || Ok::<_, BindError>(rest.to_basis(&q, &v))))?;
    let (rot, tra) = to_arrays(frames, joints, &qb, &loc);
    Ok((rot.into_pyarray(py), tra.into_pyarray(py)))
}
