//! A motion checked once for re-timing: the warp, the loop search, the channel
//! encoding and the GPDM method take a [`ValidMotion`], so that a target the caller
//! (the facade) checked is not checked again by each stage, nor by each step of one.

use std::ops::Deref;

use onbeat_motion::Motion;

use crate::{Result, RetimeError};

/// A motion with frames, joints, a positive finite rate, one translation and rotation per
/// joint in every frame and only finite values ([`ValidMotion::check`]).
#[derive(Debug, Clone, Copy)]
pub struct ValidMotion<'a>(&'a Motion);

impl<'a> ValidMotion<'a> {
    /// Checks that `m` can be re-timed: frames, joints, rate, pose sizes, finite values.
    pub fn check(m: &'a Motion) -> Result<ValidMotion<'a>> {
        if m.poses.is_empty() {
            return Err(RetimeError::EmptyMotion {
                name: m.name.clone(),
            });
        }
        if m.skeleton.joints.is_empty() {
            return Err(RetimeError::NoJoints {
                name: m.name.clone(),
            });
        }
        if !m.fps.is_finite() || m.fps <= 0.0 {
            return Err(RetimeError::BadFps {
                name: m.name.clone(),
                fps: m.fps,
            });
        }
        let expected = m.skeleton.joints.len();
        for (frame, p) in m.poses.iter().enumerate() {
            for got in [p.translations.len(), p.rotations.len()] {
                if got != expected {
                    return Err(RetimeError::PoseSize {
                        name: m.name.clone(),
                        frame,
                        got,
                        expected,
                    });
                }
            }
            for j in 0..expected {
                let ok = p.translations[j].iter().all(|x| x.is_finite())
                    && p.rotations[j].coords.iter().all(|x| x.is_finite());
                if !ok {
                    return Err(RetimeError::NonFiniteMotion {
                        name: m.name.clone(),
                        frame,
                        joint: m.skeleton.joints[j].name.clone(),
                    });
                }
            }
        }
        Ok(ValidMotion(m))
    }

    /// A motion this crate made from a checked one (resampled, looped, held):
    /// all of those keep every property of the check.
    pub(crate) fn made_from_checked(m: &'a Motion) -> ValidMotion<'a> {
        ValidMotion(m)
    }

    /// Runs `f` on the motion's first `frames` frames (at least one; all of them when
    /// it has fewer), still checked: every frame of a checked motion is, so its first
    /// ones need no check of their own.
    pub fn with_first_frames<R>(&self, frames: usize, f: impl FnOnce(ValidMotion<'_>) -> R) -> R {
        let mut m = self.0.clone();
        m.poses.truncate(frames.max(1));
        f(ValidMotion(&m))
    }

    /// The checked motion.
    pub fn motion(&self) -> &'a Motion {
        self.0
    }
}

impl Deref for ValidMotion<'_> {
    type Target = Motion;

    fn deref(&self) -> &Motion {
        self.0
    }
}
