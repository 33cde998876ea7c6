//! Changing a motion's length unit (CMU ASF units to metres, centimetres to metres).
//!
//! Readers keep the file's own units, so that positions match other tools on the same
//! file (the GPDM oracle is in ASF units); analysis is mostly scale-free, but a user
//! comparing rigs, or exporting to Blender (metres), wants one unit.

use crate::{Motion, MotionError};

impl Motion {
    /// The motion with every length (offsets, end sites, translations) multiplied by
    /// `factor`; rotations are unchanged. E.g. `asf.metres_per_unit()` for CMU AMC data,
    /// 0.01 for a centimetre BVH.
    pub fn scaled(&self, factor: f64) -> Result<Motion, MotionError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(MotionError::invalid(
                &self.name,
                format!("scale factor {factor} must be finite and positive"),
            ));
        }
        let mut out = self.clone();
        for joint in &mut out.skeleton.joints {
            joint.offset *= factor;
            if let Some(e) = joint.end_site.as_mut() {
                *e *= factor;
            }
        }
        for pose in &mut out.poses {
            for t in &mut pose.translations {
                *t *= factor;
            }
        }
        Ok(out)
    }
}
