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

/// `rhythm(pos[71 frames], input_fps=1e9, fps=1e9, window=14)`: at 10^9 fps the tempo
/// range's periods are some 5 * 10^8 frames, and the beat DP's table of interval
/// logarithms (sized by the longest period) was an 8.7 GB allocation that aborted the
/// process (replay `rhythm 869526`). The table now stops at the envelope's length: the
/// same beats, a bounded allocation.
#[test]
fn a_period_far_longer_than_the_clip_allocates_no_more_than_the_clip() {
    let envelope: Vec<f64> = (0..71).map(|t| ((t as f64) * 0.9).sin().abs()).collect();
    let beats = onbeat_rhythm::beats::track(&envelope, 5e8, 100.0);
    assert!(beats.iter().all(|&b| b < envelope.len()), "{beats:?}");
    let pos = JointPositions {
        fps: 1e9,
        up: Axis::Y,
        root: 0,
        names: vec!["hips".into()],
        data: (0..71)
            .map(|f| Vector3::new(0.0, (f as f64 * 0.7).sin(), 0.0))
            .collect(),
    };
    // Whatever the analysis concludes on 71 ns of motion, it concludes it.
    let _ = RhythmParams::new().window(14).extract(&pos);
}
