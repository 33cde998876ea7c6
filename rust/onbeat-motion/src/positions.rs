//! Global joint positions over frames: the input of every analysis stage
//! (rhythm, features). Produced by forward kinematics from a [`crate::Motion`], or built
//! directly from positions read elsewhere (Blender's world-space bone heads).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::Axis;

/// Global 3-D positions of `joints` joints over `frames()` frames, frame-major.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointPositions {
    /// Frames per second.
    pub fps: f64,
    /// The world up axis.
    pub up: Axis,
    /// Index of the root joint (whose horizontal motion analysis removes).
    pub root: usize,
    /// Joint names, one per joint.
    pub names: Vec<String>,
    /// `frames * joints` positions: frame `i`, joint `j` at `i * joints + j`.
    pub data: Vec<Vector3<f64>>,
}

impl JointPositions {
    /// Number of joints per frame.
    pub fn joints(&self) -> usize {
        self.names.len()
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        if self.names.is_empty() {
            0
        } else {
            self.data.len() / self.names.len()
        }
    }

    /// The joint positions of frame `i`.
    pub fn frame(&self, i: usize) -> &[Vector3<f64>] {
        let j = self.joints();
        &self.data[i * j..(i + 1) * j]
    }

    /// The positions with the root's horizontal translation removed at every frame and its
    /// height kept: the vertical bounce of the hips is a strong beat cue in dance.
    pub fn without_root_horizontal(&self) -> JointPositions {
        let up = self.up.index();
        let joints = self.joints();
        let mut out = self.clone();
        for frame in out.data.chunks_mut(joints.max(1)) {
            let mut shift = frame[self.root];
            shift[up] = 0.0;
            for p in frame.iter_mut() {
                *p -= shift;
            }
        }
        out
    }

    /// The positions relative to the root at every frame (the root itself at the origin).
    pub fn relative_to_root(&self) -> JointPositions {
        let joints = self.joints();
        let mut out = self.clone();
        for frame in out.data.chunks_mut(joints.max(1)) {
            let root = frame[self.root];
            for p in frame.iter_mut() {
                *p -= root;
            }
        }
        out
    }
}
