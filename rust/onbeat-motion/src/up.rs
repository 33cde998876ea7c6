//! Detecting a motion's up axis from its data.
//!
//! BVH says nothing about it: most files are Y-up, but exports from Z-up tools (iClone,
//! 3ds Max, Blender) exist, such as the CMU 002_01.bvh re-export. A human stands: the head
//! is far above the feet. So, where joints named like a head and feet exist, up is the
//! axis along which head-minus-feet is largest over a few frames; otherwise up is the
//! axis of largest extent of the skeleton, used only when it clearly dominates (a T-pose
//! is as wide as it is tall), and Y is the default.

use nalgebra::Vector3;

use crate::{Axis, Motion};

fn has_any(name: &str, words: &[&str]) -> bool {
    let lower = name.to_ascii_lowercase();
    words.iter().any(|w| lower.contains(w))
}

/// The up axis that the data suggests, Y when nothing is clear.
pub fn detect_up(motion: &Motion) -> Axis {
    let frames = motion.frames();
    if frames == 0 || motion.skeleton.is_empty() {
        return Axis::Y;
    }
    let names = motion.skeleton.names();
    let heads: Vec<usize> = (0..names.len())
        .filter(|&j| has_any(names[j], &["head"]) && !has_any(names[j], &["end", "nub"]))
        .collect();
    let feet: Vec<usize> = (0..names.len())
        .filter(|&j| has_any(names[j], &["foot", "ankle", "toe"]))
        .collect();

    // A few frames spread over the clip: FK on them only.
    let picks: Vec<usize> = (0..8).map(|k| k * (frames - 1) / 7).collect();
    let sub = Motion {
        name: String::new(),
        skeleton: motion.skeleton.clone(),
        fps: motion.fps,
        up: motion.up,
        poses: picks.iter().map(|&i| motion.poses[i].clone()).collect(),
    };
    let pos = sub.positions();
    let joints = pos.joints();

    if !heads.is_empty() && !feet.is_empty() {
        let mut sum = Vector3::zeros();
        for f in 0..pos.frames() {
            let frame = pos.frame(f);
            let head: Vector3<f64> =
                heads.iter().map(|&j| frame[j]).sum::<Vector3<f64>>() / heads.len() as f64;
            let foot: Vector3<f64> =
                feet.iter().map(|&j| frame[j]).sum::<Vector3<f64>>() / feet.len() as f64;
            sum += head - foot;
        }
        let k = sum.iamax();
        if sum[k].abs() > 0.0 {
            return [Axis::X, Axis::Y, Axis::Z][k];
        }
    }

    let mut extent = Vector3::zeros();
    for f in 0..pos.frames() {
        let frame = &pos.data[f * joints..(f + 1) * joints];
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in frame {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        extent += hi - lo;
    }
    if extent[2] > 1.5 * extent[1].max(extent[0]) {
        Axis::Z
    } else if extent[0] > 1.5 * extent[1].max(extent[2]) {
        Axis::X
    } else {
        Axis::Y
    }
}
