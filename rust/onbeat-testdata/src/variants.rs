//! A clip changed in what its rhythm must not depend on (its units, heading, handedness)
//! or cut to a span: the invariance checks of the rhythm extractor
//! (`onbeat-rhythm/examples/invariance.rs`, `tests/dances.rs`).

use nalgebra::Vector3;
use onbeat_motion::{Axis, JointPositions};

/// The two horizontal coordinates of a world whose up axis is `up`, as vector indices,
/// in the order that makes a positive turn counter-clockwise seen from above.
fn horizontal(up: Axis) -> (usize, usize) {
    match up {
        Axis::X => (1, 2),
        Axis::Y => (2, 0),
        Axis::Z => (0, 1),
    }
}

/// The clip with `f` applied to every position.
pub fn mapped(pos: &JointPositions, f: impl Fn(Vector3<f64>) -> Vector3<f64>) -> JointPositions {
    let mut out = pos.clone();
    out.data = pos.data.iter().map(|v| f(*v)).collect();
    out
}

/// The clip with every position times `factor` (0.01: centimetres read as metres).
pub fn scaled(pos: &JointPositions, factor: f64) -> JointPositions {
    mapped(pos, |v| factor * v)
}

/// The clip turned by `degrees` about its up axis.
pub fn turned(pos: &JointPositions, degrees: f64) -> JointPositions {
    let (a, b) = horizontal(pos.up);
    let (s, c) = degrees.to_radians().sin_cos();
    mapped(pos, |v| {
        let mut w = v;
        w[a] = c * v[a] - s * v[b];
        w[b] = s * v[a] + c * v[b];
        w
    })
}

/// The clip mirrored in a vertical plane (one horizontal coordinate negated).
pub fn mirrored(pos: &JointPositions) -> JointPositions {
    let (a, _) = horizontal(pos.up);
    mapped(pos, |v| {
        let mut w = v;
        w[a] = -v[a];
        w
    })
}

/// Frames `from..to` of the clip (panics outside it).
pub fn cut(pos: &JointPositions, from: usize, to: usize) -> JointPositions {
    let j = pos.joints();
    let mut out = pos.clone();
    out.data = pos.data[from * j..to * j].to_vec();
    out
}

/// The clip in windows of `seconds` every quarter window, each with its first frame:
/// the spans a level decision is judged on beside the whole clip.
pub fn windows(pos: &JointPositions, seconds: f64) -> Vec<(usize, JointPositions)> {
    let len = (seconds * pos.fps) as usize;
    let hop = ((0.25 * seconds * pos.fps) as usize).max(1);
    (0..)
        .map(|k| k * hop)
        .take_while(|from| len > 0 && from + len <= pos.frames())
        .map(|from| (from, cut(pos, from, from + len)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_mirrors_and_cuts_keep_heights_and_frames() {
        let pos = JointPositions {
            fps: 30.0,
            up: Axis::Y,
            root: 0,
            names: vec!["a".into()],
            data: (0..4).map(|i| Vector3::new(1.0, i as f64, 0.0)).collect(),
        };
        let t = turned(&pos, 90.0);
        assert!(
            (t.data[2] - Vector3::new(0.0, 2.0, -1.0)).norm() < 1e-12,
            "{:?}",
            t.data[2]
        );
        assert_eq!(mirrored(&pos).data[1], Vector3::new(1.0, 1.0, 0.0));
        assert_eq!(mirrored(&turned(&pos, 90.0)).data[1][2], 1.0);
        assert_eq!(scaled(&pos, 0.5).data[3], Vector3::new(0.5, 1.5, 0.0));
        assert_eq!(cut(&pos, 1, 3).data, pos.data[1..3].to_vec());
        let w = windows(&pos, 2.0 / 30.0);
        assert_eq!(w.iter().map(|x| x.0).collect::<Vec<_>>(), [0, 1, 2]);
        assert_eq!(w[2].1.data, pos.data[2..4].to_vec());
    }
}
