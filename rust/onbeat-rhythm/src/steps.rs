//! Steps: the moments a foot leaves the floor, the body's own count of the beat.
//!
//! Periodicity alone cannot tell the metrical levels apart: a waltz repeats every bar of
//! three beats, its feet alternate every two, and the autocorrelation of either says
//! nothing about which multiple is the beat (see [`crate::tempo`]). What a dancer does on
//! the beat is to step, on every beat (waltz) or on most beats with a hold of one beat
//! (rumba's slow, salsa's pause): the typical step interval is one to two beats, which
//! bounds the beat level, and the periodicities then pick the exact period inside the bound.
//!
//! A step is detected without names or a skeleton: the feet are the lowest joint and the
//! lowest joint that moves against it (two points of one foot keep their distance; two
//! feet do not), a step starts when a foot's speed rises above a fraction of its fast
//! moves' speed, and only a move covering a tenth of the leg's length counts (the jitter
//! of a planted foot, or a foot that only turns, is no step).
//!
//! The step interval is measured per foot: half the median interval between one foot's
//! consecutive steps (the feet alternate). The interval between consecutive steps of
//! both feet merged was used before; it is shortened by the moves where both feet shift
//! at once (weight changes, closing steps), which put the waltzes' steps at 1.0-1.2 per
//! beat and the rumba R_4's at 0.6 (README.md, "Rhythm of a dance").

use onbeat_motion::JointPositions;

/// A foot moves when its speed is above this fraction of its 95th-percentile speed: the
/// middle of the 0.25-0.5 span tried on the development dances, over which the ballroom
/// level count stays at 6/12 (README.md, "Tried in session 8"); the factor of 2 or 3
/// between metrical levels is far above what the fraction moves the step interval.
const MOVING_FRACTION: f64 = 0.35;
/// A move is a step when the foot travels at least this fraction of the leg length.
const MIN_STEP_FRACTION: f64 = 0.1;
/// Two points belong to different feet when their distance varies by more than this
/// fraction of its mean (a rigid foot's points: marker noise only, a few per cent).
const SEPARATE_FEET_CV: f64 = 0.1;
/// A second foot's mean height is at most this fraction of the root's (the hips') height
/// above the lowest joint: ankles, heels and toes are (at most ~0.1 of it on a standing
/// rig, more for a foot that kicks), knees (~0.5) and hanging hands (~0.8) are not.
const FOOT_BAND: f64 = 0.25;
/// Fewer steps than this (both feet), or fewer than half as many intervals between one
/// foot's own steps, give no evidence.
const MIN_STEPS: usize = 8;

/// The steps of a clip.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Steps {
    /// Frames where a foot starts a step, both feet merged, increasing.
    pub onsets: Vec<usize>,
    /// The step interval, frames: half the median interval between one foot's
    /// consecutive onsets (both feet's intervals pooled); `None` without enough steps.
    pub period: Option<f64>,
}

/// Steps of `pos` (global positions, root horizontal motion included: a planted foot
/// must stand still while the body travels).
pub(crate) fn steps(pos: &JointPositions) -> Steps {
    let none = Steps {
        onsets: Vec::new(),
        period: None,
    };
    let n = pos.frames();
    if n < 4 || pos.joints() < 3 {
        return none;
    }
    let Some((a, b)) = feet(pos) else {
        return none;
    };
    let leg = pos.mean_height(pos.root) - 0.5 * (pos.mean_height(a) + pos.mean_height(b));
    if leg.is_nan() || leg <= 0.0 {
        return none;
    }
    let per_foot: Vec<Vec<usize>> = [a, b]
        .iter()
        .map(|&f| foot_onsets(pos, f, MIN_STEP_FRACTION * leg))
        .collect();
    let mut onsets: Vec<usize> = per_foot.iter().flatten().copied().collect();
    onsets.sort_unstable();
    // A foot's own cycle: two steps when the feet alternate.
    let mut cycles: Vec<f64> = per_foot
        .iter()
        .flat_map(|o| o.windows(2).map(|w| (w[1] - w[0]) as f64))
        .collect();
    if onsets.len() < MIN_STEPS || cycles.len() < MIN_STEPS / 2 {
        return Steps {
            onsets,
            period: None,
        };
    }
    cycles.sort_by(|x, y| x.total_cmp(y));
    let period = Some(0.5 * cycles[cycles.len() / 2]);
    Steps { onsets, period }
}

/// The two feet: the lowest non-root joint, and the lowest other joint near the floor
/// whose distance to it varies (a second foot, not a second point of the same foot).
/// "Near the floor" is a mean height within [`FOOT_BAND`] of the root's (the hips')
/// height above the lowest joint: with both feet planted apart (their distance fixed)
/// the next joint whose distance varies is a hand or a knee, whose moves are no steps.
fn feet(pos: &JointPositions) -> Option<(usize, usize)> {
    let n = pos.frames();
    let mut by_height: Vec<(usize, f64)> = (0..pos.joints())
        .filter(|&j| j != pos.root)
        .map(|j| (j, pos.mean_height(j)))
        .collect();
    by_height.sort_by(|x, y| x.1.total_cmp(&y.1));
    let &(a, floor) = by_height.first()?;
    let reach = floor + FOOT_BAND * (pos.mean_height(pos.root) - floor);
    by_height[1..]
        .iter()
        .take_while(|&&(_, h)| h <= reach)
        .map(|&(j, _)| j)
        .find(|&j| {
            let d: Vec<f64> = (0..n)
                .map(|i| (pos.frame(i)[j] - pos.frame(i)[a]).norm())
                .collect();
            let mean = d.iter().sum::<f64>() / n as f64;
            let var = d.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
            mean > 0.0 && var.sqrt() > SEPARATE_FEET_CV * mean
        })
        .map(|b| (a, b))
}

/// Frames where foot `j` starts a move that covers at least `min_travel`.
fn foot_onsets(pos: &JointPositions, j: usize, min_travel: f64) -> Vec<usize> {
    let n = pos.frames();
    let raw: Vec<f64> = (0..n - 1)
        .map(|i| (pos.frame(i + 1)[j] - pos.frame(i)[j]).norm())
        .collect();
    // Three-frame mean: one noisy frame neither starts nor breaks a move.
    let speed: Vec<f64> = (0..raw.len())
        .map(|i| {
            let lo = i.saturating_sub(1);
            let hi = (i + 2).min(raw.len());
            raw[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect();
    let mut sorted = speed.clone();
    sorted.sort_by(|x, y| x.total_cmp(y));
    let fast = sorted[(0.95 * (sorted.len() - 1) as f64) as usize];
    if fast.is_nan() || fast <= 0.0 {
        return Vec::new();
    }
    let threshold = MOVING_FRACTION * fast;
    let mut out = Vec::new();
    let mut i = 0;
    while i < speed.len() {
        if speed[i] > threshold {
            let start = i;
            let mut travel = 0.0;
            while i < speed.len() && speed[i] > threshold {
                travel += raw[i];
                i += 1;
            }
            if travel >= min_travel {
                out.push(start);
            }
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use onbeat_motion::Axis;

    /// Hips and two feet; each foot steps forward 0.6 m every `2 * beat` frames, the
    /// feet alternating, so a step starts every `beat` frames; `planted` keeps them still.
    fn walker(beat: usize, frames: usize, planted: bool) -> JointPositions {
        let mut data = Vec::new();
        for i in 0..frames {
            let x = i as f64 * 0.6 / (2 * beat) as f64; // the body travels
            let foot = |offset: usize| {
                if planted {
                    return 0.0;
                }
                // Position: steps of 0.6 m, each taking half a beat, every 2 beats.
                let t = (i + offset) as f64 / (2 * beat) as f64;
                let (k, f) = (t.floor(), t.fract());
                0.6 * (k + (4.0 * f).min(1.0))
            };
            data.push(Vector3::new(x, 1.0, 0.0));
            data.push(Vector3::new(foot(0), 0.05, -0.15));
            data.push(Vector3::new(foot(beat), 0.05, 0.15));
        }
        JointPositions {
            fps: 30.0,
            up: Axis::Y,
            root: 0,
            names: vec!["a".into(), "b".into(), "c".into()],
            data,
        }
    }

    #[test]
    fn alternating_steps_give_the_beat() {
        let s = steps(&walker(15, 600, false));
        let p = s.period.expect("steps found");
        assert!((p - 15.0).abs() <= 1.0, "step period {p}");
        assert!(s.onsets.len() >= 35, "{} onsets", s.onsets.len());
    }

    #[test]
    fn planted_feet_give_no_step_evidence() {
        let s = steps(&walker(15, 600, true));
        assert!(s.onsets.is_empty() && s.period.is_none(), "{s:?}");
    }

    /// With both feet planted, a hand swinging at hip height every 15 frames is no
    /// foot: before the floor band, it was taken as the second foot (the lowest joint
    /// whose distance to the first varies) and its swings counted as steps.
    #[test]
    fn a_moving_hand_is_no_foot() {
        let mut pos = walker(15, 600, true);
        let mut data = Vec::new();
        for (i, frame) in pos.data.chunks(3).enumerate() {
            data.extend_from_slice(frame);
            let swing = 0.3 * (std::f64::consts::TAU * i as f64 / 15.0).sin();
            data.push(frame[0] + Vector3::new(swing, -0.2, 0.25));
        }
        pos.data = data;
        pos.names.push("d".into());
        let s = steps(&pos);
        assert!(s.onsets.is_empty() && s.period.is_none(), "{s:?}");
    }
}
