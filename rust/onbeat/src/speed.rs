//! The playback speed of a re-timed output (issue 12): target seconds shown per output
//! second, per output frame, and its range, so that a user sees at once whether the
//! target was played near its own pace or fast-forwarded.

use serde::Serialize;

/// The playback speed's range over the output and how it compares with the bounds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedSummary {
    /// Quantiles and extremes over the frames that play the target (held frames left
    /// out).
    pub min: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub max: f64,
    /// Share of those frames with a speed inside `[min_speed, max_speed]`.
    pub inside: f64,
    /// The bounds asked for (`--min-speed`, `--max-speed`).
    pub min_speed: f64,
    pub max_speed: f64,
    /// The bounds the paced matching used (`null` for the distance cost): wider than
    /// asked when no assignment fitted inside them.
    pub bounds: Option<[f64; 2]>,
    /// Whether the paced matching had to widen the bounds.
    pub widened: bool,
    /// Output frames that hold a pose after the re-timed motion ended (a non-cyclic
    /// target's last pose, held to the end of the music): speed 0, left out above.
    pub held_frames: usize,
    /// Output frames at the start that hold the target's first pose, waiting for the
    /// first beat (an intro longer than the target can fill at the slowest speed):
    /// speed 0, left out above.
    pub waiting_frames: usize,
}

/// Playback speed at each output frame: the backward difference of `times` (the
/// re-timed motion's seconds at each output frame, non-decreasing) times `fps` (how far
/// the target advanced to reach this frame), the first frame repeating the second. One
/// value per frame.
pub fn playback_speed(times: &[f64], fps: f64) -> Vec<f64> {
    let n = times.len();
    (0..n)
        .map(|k| {
            if n < 2 {
                1.0
            } else {
                let k = k.max(1);
                (times[k] - times[k - 1]) * fps
            }
        })
        .collect()
}

/// Frames after the first one showing `end` (the re-timed motion's last second): the
/// output holds there.
pub fn held_frames(times: &[f64], end: f64) -> usize {
    match times.iter().position(|&t| t >= end - 1e-9) {
        Some(k) => times.len() - 1 - k,
        None => 0,
    }
}

/// Frames at the start that show the first frame's second again (the output waits on the
/// target's first pose): with the first frame, which repeats the second's speed, the
/// leading frames of speed 0; none when the target advances from the first frame on.
pub fn waiting_frames(times: &[f64]) -> usize {
    let Some(&first) = times.first() else {
        return 0;
    };
    let same = times.iter().take_while(|&&t| t <= first).count();
    if same >= 2 {
        same
    } else {
        0
    }
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// The summary of `speed` (per output frame) whose first `waiting` frames wait on the
/// first pose and whose last `held` frames hold the last.
pub fn summarise(
    speed: &[f64],
    (waiting, held): (usize, usize),
    (min_speed, max_speed): (f64, f64),
    bounds: Option<(f64, f64, bool)>,
) -> SpeedSummary {
    let end = speed.len().saturating_sub(held);
    let playing = &speed[waiting.min(end)..end];
    let mut sorted = playing.to_vec();
    sorted.sort_by(f64::total_cmp);
    let inside = playing
        .iter()
        .filter(|&&s| (min_speed - 1e-9..=max_speed + 1e-9).contains(&s))
        .count();
    SpeedSummary {
        min: sorted.first().copied().unwrap_or(f64::NAN),
        p5: quantile(&sorted, 0.05),
        p50: quantile(&sorted, 0.5),
        p95: quantile(&sorted, 0.95),
        max: sorted.last().copied().unwrap_or(f64::NAN),
        inside: if playing.is_empty() {
            1.0
        } else {
            inside as f64 / playing.len() as f64
        },
        min_speed,
        max_speed,
        bounds: bounds.map(|(lo, hi, _)| [lo, hi]),
        widened: bounds.is_some_and(|(_, _, w)| w),
        held_frames: held,
        waiting_frames: waiting,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_per_frame_and_held_frames_are_left_out_of_the_range() {
        // 30 fps: 10 frames at speed 1, 5 at speed 2, then held at 1.0 s of target.
        let mut t: Vec<f64> = (0..=10).map(|k| k as f64 / 30.0).collect();
        t.extend((1..=5).map(|k| (10.0 + 2.0 * k as f64) / 30.0));
        t.extend([20.0 / 30.0; 4]);
        let s = playback_speed(&t, 30.0);
        assert_eq!(s.len(), t.len());
        assert!((s[0] - 1.0).abs() < 1e-9 && (s[11] - 2.0).abs() < 1e-9);
        assert!((s[15] - 2.0).abs() < 1e-9 && s[16] == 0.0);
        let held = held_frames(&t, 20.0 / 30.0);
        assert_eq!(held, 4);
        assert_eq!(waiting_frames(&t), 0);
        let sum = summarise(&s, (0, held), (0.67, 1.5), Some((0.67, 1.5, false)));
        assert!(
            (sum.max - 2.0).abs() < 1e-9 && (sum.min - 1.0).abs() < 1e-9,
            "{sum:?}"
        );
        assert_eq!(sum.held_frames, 4);
        // Frames 0-10 at speed 1, 11-15 at 2: 11 of the 16 playing frames inside.
        assert!((sum.inside - 11.0 / 16.0).abs() < 1e-12, "{sum:?}");
        assert!(!sum.widened && sum.bounds == Some([0.67, 1.5]));
    }

    #[test]
    fn frames_waiting_on_the_first_pose_are_left_out_of_the_range() {
        // 30 fps: 6 frames on the first pose, then 10 at 0.7x.
        let mut t = vec![0.0; 6];
        t.extend((1..=10).map(|k| 0.7 * k as f64 / 30.0));
        let s = playback_speed(&t, 30.0);
        assert_eq!(waiting_frames(&t), 6);
        assert!(s[..6].iter().all(|&v| v == 0.0) && (s[6] - 0.7).abs() < 1e-9);
        let sum = summarise(&s, (6, 0), (0.67, 1.5), None);
        assert_eq!((sum.waiting_frames, sum.inside), (6, 1.0));
        assert!((sum.min - 0.7).abs() < 1e-9, "{sum:?}");
        // A target that advances from its first frame does not wait.
        assert_eq!(waiting_frames(&[0.0, 0.01, 0.02]), 0);
        assert_eq!(waiting_frames(&[0.3, 0.3]), 2);
        assert_eq!(waiting_frames(&[]), 0);
    }
}
