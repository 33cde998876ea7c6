//! Checking that a motion is self-consistent, for motions built by code rather than read
//! from a file (readers already guarantee all of this).

use crate::{Motion, MotionError};

impl Motion {
    /// Checks: a positive finite rate, at least one frame and one joint, parents listed
    /// before their children, one translation and rotation per joint in every frame, and
    /// only finite values (offsets, end sites, translations, unit rotations).
    pub fn validate(&self) -> Result<(), MotionError> {
        let bad = |m: String| Err(MotionError::invalid(&self.name, m));
        if !(self.fps.is_finite() && self.fps > 0.0) {
            return bad(format!(
                "frame rate {} must be finite and positive",
                self.fps
            ));
        }
        if self.skeleton.is_empty() {
            return bad("the skeleton has no joints".to_string());
        }
        if self.poses.is_empty() {
            return bad("the motion has no frames".to_string());
        }
        for (j, joint) in self.skeleton.joints.iter().enumerate() {
            match joint.parent {
                None if j != 0 => {
                    return bad(format!(
                        "joint {} ({j}) has no parent but is not the root",
                        joint.name
                    ))
                }
                Some(p) if p >= j => {
                    return bad(format!(
                        "joint {} ({j}) has parent {p}, which does not come before it",
                        joint.name
                    ))
                }
                _ => {}
            }
            let finite = joint.offset.iter().all(|v| v.is_finite())
                && joint
                    .end_site
                    .is_none_or(|e| e.iter().all(|v| v.is_finite()));
            if !finite {
                return bad(format!(
                    "joint {}: non-finite offset or end site",
                    joint.name
                ));
            }
        }
        let joints = self.skeleton.len();
        for (f, pose) in self.poses.iter().enumerate() {
            if pose.translations.len() != joints || pose.rotations.len() != joints {
                return bad(format!(
                    "frame {f}: {} translations and {} rotations for {joints} joints",
                    pose.translations.len(),
                    pose.rotations.len()
                ));
            }
            for j in 0..joints {
                let t = &pose.translations[j];
                let q = pose.rotations[j].quaternion();
                if !t.iter().all(|v| v.is_finite()) {
                    return bad(format!(
                        "frame {f}, joint {}: non-finite translation",
                        self.skeleton.joints[j].name
                    ));
                }
                if !q.coords.iter().all(|v| v.is_finite()) || (q.norm() - 1.0).abs() > 1e-6 {
                    return bad(format!(
                        "frame {f}, joint {}: rotation is not a finite unit quaternion",
                        self.skeleton.joints[j].name
                    ));
                }
            }
        }
        Ok(())
    }
}
