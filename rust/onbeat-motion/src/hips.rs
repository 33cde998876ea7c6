//! Which joint carries the body's weight. The analyses take the root for the hips: the
//! rhythm removes the root's horizontal travel, reads the root's height as a beat signal
//! and measures the steps against its height above the feet (onbeat-rhythm); the
//! features are computed relative to it (onbeat-features).
//!
//! On most rigs the root joint is the hips (BVH, CMU's ASF, Mixamo). Game rigs (Unreal's
//! mannequin and many others) put the root on the floor to carry the root motion, or
//! leave it at the origin. Taken for the hips, such a root made the hips' height flat
//! and the leg length nil, so the steps gave no evidence, and a root at the origin left
//! the body's travel in the signals: on the ballroom waltzes the tempo went to the 2/3
//! level (59 BPM against 87), and the features of a target would count its travel as
//! effort. Such a root is recognised by its mean height, less than [`HIPS_MIN_HEIGHT`]
//! of the body's height above the lowest other joint and not more than [`FLOOR_DEPTH`]
//! of it below (where the feet are), and left out of the analysis; the hips, found
//! without names (the lowest joint of the body's central column above the legs),
//! become the root.

use std::borrow::Cow;

use nalgebra::Vector3;

use crate::JointPositions;

/// The root is the hips when its mean height above the lowest joint is at least this
/// fraction of the body's height (the highest joint's mean height above the lowest):
/// a pelvis stands at about half of it, a floor root at about zero.
const HIPS_MIN_HEIGHT: f64 = 0.3;
/// A floor root stands at the feet's level: at most this fraction of the body's height
/// below the lowest other joint (an ankle stands about 0.05 of it above the floor; the
/// ballroom dances' lowest markers 0.17 above their capture's y = 0). A root further
/// below has no feet beside it (a rig without legs: a chain, a tail, a prop; the
/// add-on's rotation-modes rig has its root 0.47 below) and stays the root.
const FLOOR_DEPTH: f64 = 0.25;
/// A joint belongs to the central column (pelvis, spine, neck, head) when its mean
/// horizontal distance to the body's centre is within this fraction of the body's
/// height of the nearest such distance (the thighs' heads are off it by about 0.05, the
/// shoulders by 0.1).
const COLUMN_WIDTH: f64 = 0.04;

impl JointPositions {
    /// The positions without a root that stands on the floor, the hips (see
    /// [`JointPositions::hips`]) as their root; `None` when the root is the hips already
    /// (a rig of a single joint included).
    pub fn without_floor_root(&self) -> Option<JointPositions> {
        without_floor_root(self)
    }

    /// The positions the analyses read: these, or without their floor root with the hips
    /// as the root ([`JointPositions::without_floor_root`]).
    pub fn rooted_at_hips(&self) -> Cow<'_, JointPositions> {
        self.without_floor_root()
            .map_or(Cow::Borrowed(self), Cow::Owned)
    }

    /// The joint that carries the body's weight: the root, unless the root stands on the
    /// floor (see the module documentation); then the lowest joint of the central
    /// column at least 0.3 of the body's height above the lowest joint.
    pub fn hips(&self) -> usize {
        hips(self)
    }

    /// Mean height of joint `j` over the clip (along the up axis).
    pub fn mean_height(&self, j: usize) -> f64 {
        mean_height(self, j)
    }
}

fn without_floor_root(pos: &JointPositions) -> Option<JointPositions> {
    let h = hips(pos);
    if h == pos.root {
        return None;
    }
    let keep: Vec<usize> = (0..pos.joints()).filter(|&j| j != pos.root).collect();
    let data = (0..pos.frames())
        .flat_map(|i| {
            let frame = pos.frame(i);
            keep.iter().map(move |&j| frame[j])
        })
        .collect();
    Some(JointPositions {
        fps: pos.fps,
        up: pos.up,
        root: keep.iter().position(|&j| j == h)?,
        names: keep.iter().map(|&j| pos.names[j].clone()).collect(),
        data,
    })
}

fn mean_height(pos: &JointPositions, j: usize) -> f64 {
    let up = pos.up.index();
    let n = pos.frames().max(1) as f64;
    (0..pos.frames()).map(|i| pos.frame(i)[j][up]).sum::<f64>() / n
}

fn hips(pos: &JointPositions) -> usize {
    let heights: Vec<f64> = (0..pos.joints()).map(|j| mean_height(pos, j)).collect();
    let others = || (0..pos.joints()).filter(|&j| j != pos.root);
    let floor = others().map(|j| heights[j]).fold(f64::INFINITY, f64::min);
    let top = others()
        .map(|j| heights[j])
        .fold(f64::NEG_INFINITY, f64::max);
    let height = top - floor;
    let flat = height.is_nan() || height <= 0.0;
    let above = heights[pos.root] - floor;
    if flat || above >= HIPS_MIN_HEIGHT * height || above < -FLOOR_DEPTH * height {
        return pos.root;
    }
    // Horizontal distance to the body's centre (the mean of the other joints), frame by
    // frame: a floor root may stay put while the body travels.
    let up = pos.up.index();
    let n = pos.frames().max(1) as f64;
    let count = others().count() as f64;
    let centres: Vec<_> = (0..pos.frames())
        .map(|i| others().map(|j| pos.frame(i)[j]).sum::<Vector3<f64>>() / count)
        .collect();
    let off_centre = |j: usize| {
        (0..pos.frames())
            .map(|i| {
                let mut d = pos.frame(i)[j] - centres[i];
                d[up] = 0.0;
                d.norm()
            })
            .sum::<f64>()
            / n
    };
    let upper: Vec<(usize, f64)> = others()
        .filter(|&j| heights[j] - floor >= HIPS_MIN_HEIGHT * height)
        .map(|j| (j, off_centre(j)))
        .collect();
    let nearest = upper.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    upper
        .iter()
        .filter(|x| x.1 <= nearest + COLUMN_WIDTH * height)
        .min_by(|a, b| heights[a.0].total_cmp(&heights[b.0]))
        .map_or(pos.root, |x| x.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Axis;
    use nalgebra::Vector3;

    /// A standing figure, Y up, metres: pelvis 0.95, spine 1.2, head 1.6, thighs' heads
    /// 0.9 at +-0.09, knees 0.5, feet 0.05 at +-0.1, hands 0.8 at +-0.25; the pelvis
    /// bounces 5 cm and the body travels along X. With `floor_root` a root on the floor
    /// (at the origin, not following the body) comes first, else the pelvis is the root.
    fn figure(floor_root: bool) -> JointPositions {
        let column = [
            ("pelvis", 0.0, 0.95),
            ("spine", 0.0, 1.2),
            ("head", 0.0, 1.6),
            ("thigh_l", 0.09, 0.9),
            ("thigh_r", -0.09, 0.9),
            ("knee_l", 0.1, 0.5),
            ("knee_r", -0.1, 0.5),
            ("foot_l", 0.1, 0.05),
            ("foot_r", -0.1, 0.05),
            ("hand_l", 0.25, 0.8),
            ("hand_r", -0.25, 0.8),
        ];
        let mut names: Vec<String> = column.iter().map(|c| c.0.to_string()).collect();
        if floor_root {
            names.insert(0, "root".into());
        }
        let mut data = Vec::new();
        for i in 0..120 {
            let t = i as f64 / 30.0;
            let (x, bounce) = (0.5 * t, 0.05 * (std::f64::consts::TAU * t).cos());
            if floor_root {
                data.push(Vector3::zeros());
            }
            for &(name, side, h) in &column {
                let dy = if name.starts_with("foot") {
                    0.0
                } else {
                    bounce
                };
                data.push(Vector3::new(x, h + dy, side));
            }
        }
        JointPositions {
            fps: 30.0,
            up: Axis::Y,
            root: 0,
            names,
            data,
        }
    }

    #[test]
    fn a_pelvis_root_is_the_hips() {
        assert_eq!(hips(&figure(false)), 0);
    }

    /// A chain of bones rising from its root (no legs, no floor: the add-on's rotation
    /// modes test rig) keeps its root, the lowest joint though it is.
    #[test]
    fn a_legless_chain_keeps_its_root() {
        let heights = [1.0, 1.4, 1.9, 2.25];
        let data = (0..60)
            .flat_map(|i| {
                let sway = 0.1 * (i as f64 / 10.0).sin();
                heights.map(|h| Vector3::new(sway * (h - 1.0), h, 0.0))
            })
            .collect();
        let pos = JointPositions {
            fps: 30.0,
            up: Axis::Y,
            root: 0,
            names: ["root", "a", "b", "c"].map(String::from).to_vec(),
            data,
        };
        assert_eq!(hips(&pos), 0);
        assert!(without_floor_root(&pos).is_none());
    }

    #[test]
    fn under_a_floor_root_the_pelvis_is_the_hips() {
        let pos = figure(true);
        assert_eq!(pos.names[hips(&pos)], "pelvis");
        let kept = without_floor_root(&pos).expect("the floor root is left out");
        assert_eq!(kept.names, figure(false).names);
        assert_eq!(kept.data, figure(false).data);
        assert_eq!(kept.root, 0);
        assert!(without_floor_root(&figure(false)).is_none());
        assert_eq!(pos.rooted_at_hips().names, figure(false).names);
        let plain = figure(false);
        assert!(matches!(plain.rooted_at_hips(), Cow::Borrowed(p) if std::ptr::eq(p, &plain)));
    }
}
