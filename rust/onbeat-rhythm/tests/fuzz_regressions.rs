//! Inputs the fuzzers found (tests/fuzz_binding.py, rust/onbeat-fuzz), kept as tests
//! with the error they must give.

use nalgebra::Vector3;
use onbeat_motion::{Axis, JointPositions};
use onbeat_rhythm::{RhythmError, RhythmParams};

/// `rhythm(np.zeros((64, 1, 3)), input_fps=120, fps=1e-300)`: at an analysis rate of
/// 1e-300 fps the default 2 s window rounded to 0 frames and the ST-PCA panicked on an
/// empty matrix ("internal error" through the binding's guard).
#[test]
fn absurdly_low_analysis_rate_is_too_short_not_a_panic() {
    for (frames, fps) in [(1, 1e-300), (3, 5e-324), (2, 0.5)] {
        let pos = JointPositions {
            fps,
            up: Axis::Y,
            root: 0,
            names: vec!["hips".into()],
            data: (0..frames)
                .map(|f| Vector3::new(0.0, f as f64, 0.0))
                .collect(),
        };
        let err = RhythmParams::new().extract(&pos).unwrap_err();
        assert!(
            matches!(err, RhythmError::TooShort { window: 4, .. }),
            "{frames} frames at {fps} fps: {err}"
        );
        assert!(
            err.to_string().contains("shorter than one analysis window"),
            "{err}"
        );
    }
}
