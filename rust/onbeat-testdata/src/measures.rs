//! Small fixtures and measures of motion that several tests and examples use: written
//! once here, so that a test's figure means the same wherever it is quoted.

use nalgebra::Vector3;
use onbeat_motion::{Axis, JointPositions};

/// Two joints `names` at `fps` for `frames` frames (unchecked): the root moving along x
/// at 1 unit/s, the second joint one unit above it (y up) and moving away along z at
/// 2 units/s. Every frame is known in closed form: frame `i` at `t = i / fps` is
/// `[(t, 0, 0), (t, 1, 2t)]`.
pub fn two_joint_line(fps: f64, frames: usize, names: [&str; 2]) -> JointPositions {
    JointPositions {
        fps,
        up: Axis::Y,
        root: 0,
        names: names.iter().map(|n| n.to_string()).collect(),
        data: (0..frames)
            .flat_map(|i| {
                let t = i as f64 / fps;
                [Vector3::new(t, 0.0, 0.0), Vector3::new(t, 1.0, 2.0 * t)]
            })
            .collect(),
    }
}

/// Sum over joints of the length of the second difference of `p` at frame `i` (the
/// caller passes root-relative positions to measure the body's own motion): what a
/// jump at a join of re-timed segments shows as. `i` must have a frame on each side.
pub fn acceleration(p: &JointPositions, i: usize) -> f64 {
    let (a, b, c) = (p.frame(i - 1), p.frame(i), p.frame(i + 1));
    a.iter()
        .zip(b)
        .zip(c)
        .map(|((x, y), z)| (x - 2.0 * y + z).norm())
        .sum()
}

/// [`acceleration`] at every frame of `p` that has a frame on each side.
pub fn accelerations(p: &JointPositions) -> Vec<f64> {
    (1..p.frames().saturating_sub(1))
        .map(|i| acceleration(p, i))
        .collect()
}

/// Largest extent of the joints along up over the clip (the body height the examples
/// scale pose errors by).
pub fn body_height(p: &JointPositions) -> f64 {
    let up = p.up.index();
    (0..p.frames())
        .map(|i| {
            let f = p.frame(i);
            let hi = f.iter().map(|v| v[up]).fold(f64::NEG_INFINITY, f64::max);
            let lo = f.iter().map(|v| v[up]).fold(f64::INFINITY, f64::min);
            hi - lo
        })
        .fold(0.0, f64::max)
}

/// Playback speed (target frames per output frame) of the segment that ends at matched
/// pair `k` of `matches` (`(target frame, output frame)`, both increasing); 1 before the
/// first pair and after the last.
pub fn segment_speed(matches: &[(usize, usize)], k: usize) -> f64 {
    if k == 0 || k >= matches.len() {
        1.0
    } else {
        (matches[k].0 - matches[k - 1].0) as f64 / (matches[k].1 - matches[k - 1].1) as f64
    }
}
