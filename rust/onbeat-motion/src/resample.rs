//! Sampling a motion between frames, resampling it to another rate, and cutting it.
//!
//! Translations are interpolated linearly and rotations by slerp (on the shorter arc),
//! per joint in local space, so bone lengths stay exact at every sampled time.

use std::ops::Range;

use nalgebra::UnitQuaternion;

use crate::{Motion, MotionError, Pose};

/// Spherical linear interpolation on the shorter arc: nalgebra's `try_slerp`, with a
/// normalised lerp where the two rotations are within 1e-9 of each other (there nalgebra
/// refuses, its division by sin(angle) being ill-conditioned, and nlerp is exact to
/// rounding). The one slerp of the workspace: resampling, the warp's pose sampling and
/// the cycle blends all call it.
///
/// Why not the nlerp-above-dot-0.9995 shortcut this crate had: at that threshold nlerp
/// deviates from slerp by up to ~1e-6 rad, and consecutive frames of a 120 fps capture are
/// nearly all that close, so resampled clips were not on the slerp path they claimed.
pub fn slerp(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>, t: f64) -> UnitQuaternion<f64> {
    a.try_slerp(b, t, 1e-9).unwrap_or_else(|| {
        let qa = a.quaternion();
        let mut qb = *b.quaternion();
        if qa.dot(&qb) < 0.0 {
            qb = -qb;
        }
        UnitQuaternion::new_normalize(qa * (1.0 - t) + qb * t)
    })
}

impl Motion {
    /// The pose at fractional frame `t_frames` (0 = first frame), clamped to the clip:
    /// translations by lerp, rotations by [`slerp`], per joint in local space. A
    /// non-finite time gives the first frame. An empty motion gives an empty pose. The
    /// one pose sampler of the workspace (resampling and the warp both use it).
    pub fn sample_at(&self, t_frames: f64) -> Pose {
        let n = self.frames();
        if n == 0 {
            return Pose {
                translations: Vec::new(),
                rotations: Vec::new(),
            };
        }
        let t = if t_frames.is_finite() {
            t_frames.clamp(0.0, (n - 1) as f64)
        } else {
            0.0
        };
        let i0 = (t.floor() as usize).min(n - 1);
        let a = t - i0 as f64;
        if i0 + 1 >= n || a == 0.0 {
            return self.poses[i0].clone();
        }
        let (p0, p1) = (&self.poses[i0], &self.poses[i0 + 1]);
        Pose {
            translations: p0
                .translations
                .iter()
                .zip(&p1.translations)
                .map(|(x, y)| x + (y - x) * a)
                .collect(),
            rotations: p0
                .rotations
                .iter()
                .zip(&p1.rotations)
                .map(|(x, y)| slerp(x, y, a))
                .collect(),
        }
    }

    /// The motion at `fps` frames per second: frames at exactly `i / fps` seconds for
    /// every such time within the clip. At the motion's own rate an exact copy is
    /// returned (no interpolation round-off).
    pub fn resample(&self, fps: f64) -> Result<Motion, MotionError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(MotionError::invalid(
                &self.name,
                format!("cannot resample to {fps} fps: the rate must be finite and positive"),
            ));
        }
        if self.frames() == 0 {
            return Err(MotionError::NoFrames {
                file: self.name.clone(),
            });
        }
        if fps == self.fps {
            return Ok(self.clone());
        }
        let ratio = self.fps / fps; // source frames per output frame
        let last = (self.frames() - 1) as f64;
        // Output frame count: every i with i * ratio <= last (with round-off slack).
        let count = crate::positions::resampled_frames(self.frames(), self.fps, fps)
            .map_err(|e| MotionError::invalid(&self.name, e.to_string()))?;
        let poses = (0..count)
            .map(|i| self.sample_at((i as f64 * ratio).min(last)))
            .collect();
        Ok(self.with_poses(fps, poses))
    }

    /// The frames in `range` (frame indices), as a motion of its own.
    pub fn slice(&self, range: Range<usize>) -> Result<Motion, MotionError> {
        if range.start >= range.end || range.end > self.frames() {
            return Err(MotionError::invalid(
                &self.name,
                format!(
                    "cannot slice frames {}..{} of a motion with {} frames",
                    range.start,
                    range.end,
                    self.frames()
                ),
            ));
        }
        Ok(self.with_poses(self.fps, self.poses[range].to_vec()))
    }
}
