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

/// Why joint positions cannot be analysed. Every variant names the problem: the counts,
/// the rate, or the frame, joint and value of the first non-finite position.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PositionsError {
    /// No joints, no frames, an incomplete last frame or a root that is not a joint.
    #[error("malformed joint positions: {0}")]
    Malformed(String),
    /// The frame rate is not a positive finite number.
    #[error("invalid frame rate {fps}: it must be positive and finite")]
    BadFps { fps: f64 },
    /// Resampling would make more frames than [`MAX_FRAMES`] (a rate far above any
    /// animation's, or a clip hours long): refused before any memory is taken.
    #[error(
        "{frames} frames at {from} fps brought to {to} fps would be {out} frames, more than the {max} allowed: use a lower rate",
        max = MAX_FRAMES
    )]
    TooManyFrames {
        frames: usize,
        from: f64,
        to: f64,
        out: f64,
    },
    /// A position is NaN or infinite.
    #[error("non-finite position {value:?} at frame {frame}, joint {joint} (`{name}`)")]
    NonFinite {
        frame: usize,
        joint: usize,
        name: String,
        value: [f64; 3],
    },
}

/// The most frames a resampling may make: 2 million (4.6 hours at 120 fps, far beyond any
/// clip), so that a wrong rate (the fuzzer's `fps=1e9`) is an error naming it, not an
/// allocation that aborts the process.
pub const MAX_FRAMES: usize = 2_000_000;

/// Frames spanned by `frames` frames at `from` fps when brought to `to` fps (every output
/// frame at or before the last input frame), or the error when beyond [`MAX_FRAMES`]. The
/// one rule of [`ValidPositions::at_rate`] and [`crate::Motion::resample`].
pub fn resampled_frames(frames: usize, from: f64, to: f64) -> Result<usize, PositionsError> {
    let last = frames.saturating_sub(1) as f64;
    let out = ((last / from * to) * (1.0 + 1e-12) + 1e-9).floor() + 1.0;
    if out.is_finite() && out <= MAX_FRAMES as f64 {
        Ok(out as usize)
    } else {
        Err(PositionsError::TooManyFrames {
            frames,
            from,
            to,
            out,
        })
    }
}

impl JointPositions {
    /// Checks everything the analysis stages rely on (at least one joint and one frame,
    /// whole frames, a root among the joints, a positive finite rate, finite values) and
    /// returns the positions as [`ValidPositions`], which the stages take. This is the one
    /// place joint positions are checked: from a file (after FK), from Blender (the
    /// binding) or built by code.
    pub fn check(self) -> Result<ValidPositions, PositionsError> {
        self.check_ref()?;
        Ok(ValidPositions(self))
    }

    /// The checks of [`JointPositions::check`], without taking the positions.
    pub fn check_ref(&self) -> Result<(), PositionsError> {
        let bad = |m: String| Err(PositionsError::Malformed(m));
        let joints = self.joints();
        if joints == 0 {
            return bad("no joints".into());
        }
        if !self.data.len().is_multiple_of(joints) {
            return bad(format!(
                "{} positions is not a whole number of frames of {joints} joints",
                self.data.len()
            ));
        }
        if self.data.is_empty() {
            return bad("no frames".into());
        }
        if self.root >= joints {
            return bad(format!(
                "root index {} is not one of the {joints} joints",
                self.root
            ));
        }
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return Err(PositionsError::BadFps { fps: self.fps });
        }
        if let Some(k) = self
            .data
            .iter()
            .position(|v| !v.iter().all(|x| x.is_finite()))
        {
            let v = self.data[k];
            return Err(PositionsError::NonFinite {
                frame: k / joints,
                joint: k % joints,
                name: self.names[k % joints].clone(),
                value: [v.x, v.y, v.z],
            });
        }
        Ok(())
    }
}

/// Joint positions that passed [`JointPositions::check`]: a type that proves it, so that
/// no stage checks them again. Read them through `Deref` (`positions.fps`,
/// `positions.frame(i)`); they cannot be changed in place, only taken back with
/// [`ValidPositions::into_inner`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidPositions(JointPositions);

impl std::ops::Deref for ValidPositions {
    type Target = JointPositions;
    fn deref(&self) -> &JointPositions {
        &self.0
    }
}

impl ValidPositions {
    /// The positions, no longer marked as checked.
    pub fn into_inner(self) -> JointPositions {
        self.0
    }

    /// The positions at `fps` (positive and finite: a checked rate), linearly interpolated
    /// between frames, on the same timeline (frame 0 at time 0, the last output frame at or
    /// before the last input frame); unchanged when already at that rate (within 1e-9).
    /// Positions of a rigid skeleton between two close frames: a [`crate::Motion`] is
    /// better resampled by slerp before FK ([`crate::Motion::resample`]). Interpolating
    /// finite values gives finite values, so the result needs no new check. Refused when
    /// it would make more than [`MAX_FRAMES`] frames.
    pub fn at_rate(&self, fps: f64) -> Result<ValidPositions, PositionsError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(PositionsError::BadFps { fps });
        }
        let p = &self.0;
        if (p.fps - fps).abs() <= 1e-9 * fps {
            return Ok(self.clone());
        }
        let joints = p.joints();
        let n = p.frames();
        let out_frames = resampled_frames(n, p.fps, fps)?;
        let mut data = Vec::with_capacity(out_frames * joints);
        for k in 0..out_frames {
            let f = (k as f64 / fps * p.fps).min((n - 1) as f64);
            let i = (f.floor() as usize).min(n - 1);
            let j = (i + 1).min(n - 1);
            let u = f - i as f64;
            let (a, b) = (p.frame(i), p.frame(j));
            data.extend(a.iter().zip(b).map(|(x, y)| x + (y - x) * u));
        }
        Ok(ValidPositions(JointPositions {
            fps,
            up: p.up,
            root: p.root,
            names: p.names.clone(),
            data,
        }))
    }

    /// [`JointPositions::without_root_horizontal`], still checked (a translation of finite
    /// values).
    pub fn without_root_horizontal(&self) -> ValidPositions {
        ValidPositions(self.0.without_root_horizontal())
    }
}
