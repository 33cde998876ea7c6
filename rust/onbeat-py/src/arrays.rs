//! numpy arrays <-> onbeat's motion model.
//!
//! Blender hands us plain float arrays (it reads them in bulk with `foreach_get`), so the
//! binding's whole interface is arrays of a fixed layout, checked here once: shapes,
//! finiteness (naming the frame and joint of the first bad value) and the joint tree.
//! Everything downstream can then trust its input.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use numpy::ndarray::{Array3, ArrayView2, ArrayView3};
use onbeat_motion::{
    Axis, ChannelKind, Joint, JointPositions, Motion, Pose, Skeleton, ValidPositions,
};

/// An input problem, reported to Python as `OnbeatError` with this message.
pub type InputError = String;

/// Checks that a rate is a positive finite number.
pub fn check_fps(fps: f64, what: &str) -> Result<f64, InputError> {
    if fps.is_finite() && fps > 0.0 {
        Ok(fps)
    } else {
        Err(format!(
            "{what}: frame rate must be a positive number, got {fps}"
        ))
    }
}

/// " ('name')" for joint `j`, or nothing when `names` does not name it.
fn joint_label(names: &[String], j: usize) -> String {
    names
        .get(j)
        .map(|n| format!(" ('{n}')"))
        .unwrap_or_default()
}

/// The first non-finite value of a (frames, joints, k) array, named by frame and joint
/// (and the joint's name, when `names` has it).
pub fn check_finite3(a: &ArrayView3<f64>, names: &[String], what: &str) -> Result<(), InputError> {
    for ((f, j, _), v) in a.indexed_iter() {
        if !v.is_finite() {
            return Err(format!(
                "{what}: value {v} at frame {f}, joint {j}{} is not finite",
                joint_label(names, j)
            ));
        }
    }
    Ok(())
}

/// Global joint positions from a (frames, joints, 3) array, checked once here by
/// onbeat-motion's [`JointPositions::check`] (counts, rate, root, finite values, naming
/// the frame and joint): the facade takes the [`ValidPositions`] and checks nothing again.
pub fn positions_from_array(
    a: ArrayView3<f64>,
    names: Vec<String>,
    fps: f64,
    up: Axis,
    root: usize,
    what: &str,
) -> Result<ValidPositions, InputError> {
    let (_, joints, k) = a.dim();
    if k != 3 {
        return Err(format!(
            "{what}: positions must have shape (frames, joints, 3), got last axis {k}"
        ));
    }
    if names.len() != joints {
        return Err(format!(
            "{what}: {} joint names for {joints} joints",
            names.len()
        ));
    }
    let data = a
        .outer_iter()
        .flat_map(|frame| {
            frame
                .outer_iter()
                .map(|p| Vector3::new(p[0], p[1], p[2]))
                .collect::<Vec<_>>()
        })
        .collect();
    JointPositions {
        fps,
        up,
        root,
        names,
        data,
    }
    .check()
    .map_err(|e| format!("{what}: {e}"))
}

/// The joint tree and the per-frame channels of a motion, as arrays.
pub struct MotionArrays<'a> {
    pub names: Vec<String>,
    /// Parent index per joint, -1 for the root; a parent comes before its children.
    pub parents: Vec<i64>,
    /// (joints, 3) rest offsets in the parent's frame.
    pub offsets: ArrayView2<'a, f64>,
    /// (frames, joints, 4) local rotations as unit quaternions w, x, y, z.
    pub rotations: ArrayView3<'a, f64>,
    /// (frames, joints, 3) local translations.
    pub translations: ArrayView3<'a, f64>,
    pub fps: f64,
    pub up: Axis,
}

/// Builds a [`Motion`] from arrays, checking the tree, the shapes and every value.
pub fn motion_from_arrays(m: MotionArrays, what: &str) -> Result<Motion, InputError> {
    let joints = m.names.len();
    if joints == 0 {
        return Err(format!("{what}: the skeleton has no joints"));
    }
    if m.parents.len() != joints {
        return Err(format!(
            "{what}: {} parents for {joints} joints",
            m.parents.len()
        ));
    }
    if m.offsets.dim() != (joints, 3) {
        return Err(format!(
            "{what}: offsets must have shape ({joints}, 3), got {:?}",
            m.offsets.dim()
        ));
    }
    let (frames, rj, rk) = m.rotations.dim();
    if rj != joints || rk != 4 {
        return Err(format!(
            "{what}: rotations must have shape (frames, {joints}, 4) (w, x, y, z), got ({frames}, {rj}, {rk})"
        ));
    }
    if m.translations.dim() != (frames, joints, 3) {
        return Err(format!(
            "{what}: translations must have shape ({frames}, {joints}, 3), got {:?}",
            m.translations.dim()
        ));
    }
    if frames == 0 {
        return Err(format!("{what}: the motion has no frames"));
    }
    let fps = check_fps(m.fps, what)?;
    check_finite3(&m.rotations, &m.names, &format!("{what} rotations"))?;
    check_finite3(&m.translations, &m.names, &format!("{what} translations"))?;
    let mut skeleton = Vec::with_capacity(joints);
    for (j, name) in m.names.iter().enumerate() {
        let parent = match m.parents[j] {
            -1 if j == 0 => None,
            -1 => {
                return Err(format!(
                "{what}: joint {j} ('{name}') is a second root; only joint 0 may have no parent"
            ))
            }
            p if p >= 0 && (p as usize) < j => Some(p as usize),
            p => {
                return Err(format!(
                "{what}: joint {j} ('{name}') has parent {p}; a parent must come before its child"
            ))
            }
        };
        if j == 0 && parent.is_some() {
            return Err(format!(
                "{what}: joint 0 ('{name}') must be the root (parent -1)"
            ));
        }
        let o = m.offsets.row(j);
        if !o.iter().all(|v| v.is_finite()) {
            return Err(format!(
                "{what}: rest offset of joint {j} ('{name}') is not finite"
            ));
        }
        let channels = if parent.is_none() {
            use ChannelKind::*;
            vec![
                Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
            ]
        } else {
            use ChannelKind::*;
            vec![Zrotation, Xrotation, Yrotation]
        };
        skeleton.push(Joint {
            name: name.clone(),
            parent,
            offset: Vector3::new(o[0], o[1], o[2]),
            channels,
            end_site: None,
        });
    }
    let mut poses = Vec::with_capacity(frames);
    for f in 0..frames {
        let mut translations = Vec::with_capacity(joints);
        let mut rotations = Vec::with_capacity(joints);
        for j in 0..joints {
            let t = m.translations.slice(numpy::ndarray::s![f, j, ..]);
            translations.push(Vector3::new(t[0], t[1], t[2]));
            let q = m.rotations.slice(numpy::ndarray::s![f, j, ..]);
            let q = Quaternion::new(q[0], q[1], q[2], q[3]);
            let norm = q.norm();
            if norm <= 1e-9 {
                return Err(format!(
                    "{what}: rotation of joint {j} ('{}') at frame {f} is a zero quaternion",
                    m.names[j]
                ));
            }
            // A quaternion that is unit to rounding is kept bit for bit: normalising it
            // again moves its last bits, and GPDM training amplifies such differences
            // (1e-16 in the target's rotations gave another local optimum and variances
            // differing by 3e-6 from the CLI's on the same file). Anything else, e.g.
            // Blender's f32 keys, is normalised.
            rotations.push(if (norm - 1.0).abs() <= 4.0 * f64::EPSILON {
                UnitQuaternion::new_unchecked(q)
            } else {
                UnitQuaternion::from_quaternion(q)
            });
        }
        poses.push(Pose {
            translations,
            rotations,
        });
    }
    Ok(Motion {
        name: what.to_string(),
        skeleton: Skeleton { joints: skeleton },
        fps,
        up: m.up,
        poses,
    })
}

/// A motion's channels as arrays: (frames, joints, 4) rotations w, x, y, z and
/// (frames, joints, 3) translations.
pub fn motion_to_arrays(m: &Motion) -> (Array3<f64>, Array3<f64>) {
    let joints = m.skeleton.len();
    let frames = m.frames();
    let mut rot = Array3::zeros((frames, joints, 4));
    let mut tra = Array3::zeros((frames, joints, 3));
    for (f, pose) in m.poses.iter().enumerate() {
        for j in 0..joints {
            let q = pose.rotations[j].quaternion();
            rot[[f, j, 0]] = q.w;
            rot[[f, j, 1]] = q.i;
            rot[[f, j, 2]] = q.j;
            rot[[f, j, 3]] = q.k;
            let t = pose.translations[j];
            for k in 0..3 {
                tra[[f, j, k]] = t[k];
            }
        }
    }
    (rot, tra)
}

#[cfg(test)]
mod tests {
    use super::*;
    use numpy::ndarray::{Array2, Array3};

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|j| format!("j{j}")).collect()
    }

    #[test]
    fn non_finite_position_is_named_by_frame_and_joint() {
        let mut a = Array3::<f64>::zeros((10, 3, 3));
        a[[7, 2, 1]] = f64::INFINITY;
        let err = positions_from_array(a.view(), names(3), 30.0, Axis::Z, 0, "src").unwrap_err();
        assert!(
            err.starts_with("src: ") && err.contains("frame 7, joint 2 (`j2`)"),
            "{err}"
        );
    }

    #[test]
    fn positions_keep_frame_major_order() {
        let a = Array3::from_shape_fn((4, 2, 3), |(f, j, k)| (100 * f + 10 * j + k) as f64);
        let p = positions_from_array(a.view(), names(2), 30.0, Axis::Y, 1, "src").unwrap();
        assert_eq!(p.frames(), 4);
        assert_eq!(p.frame(3)[1], Vector3::new(310.0, 311.0, 312.0));
        assert_eq!((p.root, p.up), (1, Axis::Y));
    }

    fn motion(parents: Vec<i64>, rot: &Array3<f64>) -> Result<Motion, InputError> {
        let j = parents.len();
        let offsets = Array2::<f64>::zeros((j, 3));
        let tra = Array3::<f64>::zeros((rot.dim().0, j, 3));
        motion_from_arrays(
            MotionArrays {
                names: names(j),
                parents,
                offsets: offsets.view(),
                rotations: rot.view(),
                translations: tra.view(),
                fps: 60.0,
                up: Axis::Z,
            },
            "tgt",
        )
    }

    fn identity(frames: usize, joints: usize) -> Array3<f64> {
        Array3::from_shape_fn(
            (frames, joints, 4),
            |(_, _, k)| if k == 0 { 1.0 } else { 0.0 },
        )
    }

    #[test]
    fn tree_is_checked() {
        assert!(motion(vec![-1, 0, 1], &identity(5, 3)).is_ok());
        let err = motion(vec![-1, 2, 0], &identity(5, 3)).unwrap_err();
        assert!(err.contains("parent must come before"), "{err}");
        let err = motion(vec![-1, -1], &identity(5, 2)).unwrap_err();
        assert!(err.contains("second root"), "{err}");
    }

    #[test]
    fn zero_quaternion_is_rejected_and_rotations_round_trip() {
        let mut rot = identity(3, 2);
        rot[[1, 1, 0]] = 0.0;
        let err = motion(vec![-1, 0], &rot).unwrap_err();
        assert!(err.contains("joint 1 ('j1') at frame 1"), "{err}");
        let mut rot = identity(3, 2);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        rot[[2, 1, 0]] = h;
        rot[[2, 1, 3]] = h;
        let m = motion(vec![-1, 0], &rot).unwrap();
        let (back, tra) = motion_to_arrays(&m);
        assert_eq!(tra.dim(), (3, 2, 3));
        assert!((back[[2, 1, 0]] - h).abs() < 1e-12 && (back[[2, 1, 3]] - h).abs() < 1e-12);
    }

    /// The loader's motion through `motion_to_arrays` and back is the same motion, bit
    /// for bit (the binding's transfer must see what the CLI sees); a quaternion off unit
    /// length is still normalised.
    #[test]
    fn unit_rotations_round_trip_exactly_and_others_are_normalised() {
        let frames = 200;
        let mut rot = identity(frames, 2);
        let mut expected = Vec::new();
        for f in 0..frames {
            let t = f as f64;
            let q = UnitQuaternion::from_euler_angles(0.37 * t, -0.11 * t + 0.3, 0.05 * t * t);
            for (k, v) in [q.w, q.i, q.j, q.k].into_iter().enumerate() {
                rot[[f, 1, k]] = v;
            }
            expected.push(q);
        }
        // Normalising again would have moved some of them (what the test guards against).
        let moved = expected
            .iter()
            .filter(|q| UnitQuaternion::from_quaternion(*q.quaternion()) != **q)
            .count();
        assert!(moved > 0);
        let m = motion(vec![-1, 0], &rot).unwrap();
        for (f, q) in expected.iter().enumerate() {
            assert_eq!(
                m.poses[f].rotations[1].quaternion(),
                q.quaternion(),
                "frame {f}"
            );
        }
        rot[[0, 1, 0]] = 2.0;
        let m = motion(vec![-1, 0], &rot).unwrap();
        assert!((m.poses[0].rotations[1].quaternion().norm() - 1.0).abs() < 1e-15);
    }
}
