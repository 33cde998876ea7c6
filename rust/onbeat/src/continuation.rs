//! How long the output is (`--length`), and continuing a short target to that length
//! (issue 12): onbeat-retime's [`continue_motion`] loops a cyclic target at a pose- and
//! velocity-matched loop point (root motion carried on) and holds the last pose of a
//! non-cyclic one; with [`ContinueWith::Dynamics`] its [`continue_dynamics`] runs the
//! target's GPDM's mean dynamics on from its last frame instead. The report says which,
//! where the joins are shown in the output and how large the seams are against the
//! target's own largest frame-to-frame change (and, for the dynamics, how much the
//! continuation still moves).

use onbeat_motion::{JointPositions, Motion};
use onbeat_retime::cycle::rms;
use onbeat_retime::{
    continue_dynamics, continue_motion, Continuation, Continued, CycleParams, DynamicsParams,
    ValidMotion,
};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::options::{ContinueWith, Length, TransferOptions};

/// Seconds of target the continuation adds beyond what the output needs at the fastest
/// allowed speed: the first matched pair may sit a step or two later in the target than
/// in the output, and the tail after the last pair must not run out.
const MARGIN_SECONDS: f64 = 2.0;

/// The output's duration in seconds for `length`: `None` plays until the target ends (the
/// paper's output). `source_seconds` is the source's own length (a motion's frames, a
/// song's or a beat list's duration; for a grid, which has no end, the target's length).
pub fn output_seconds(length: Length, source_seconds: f64) -> Option<f64> {
    match length {
        Length::Source => Some(source_seconds),
        Length::Target => None,
        Length::Seconds(s) => Some(s),
    }
}

/// `target` continued so that an output of `seconds` (at most `options.max_speed()`
/// target seconds per output second) never runs out of it, as
/// [`TransferOptions::continue_with`] says; unchanged for `None` or a target long enough
/// already.
pub fn continue_target(
    target: ValidMotion<'_>,
    seconds: Option<f64>,
    options: &TransferOptions,
    name: &str,
) -> Result<Continued> {
    let frames = match seconds {
        // Saturating: an absurd rate is refused by name below, not wrapped around to 0.
        Some(s) => (((s * options.max_speed() + MARGIN_SECONDS) * target.fps).ceil() as usize)
            .saturating_add(1),
        None => 0,
    };
    match options.continue_with() {
        ContinueWith::Loop => {
            continue_motion(target, frames, &CycleParams::default()).map_err(|source| {
                Error::Retime {
                    input: name.to_string(),
                    source,
                }
            })
        }
        ContinueWith::Dynamics => {
            continue_dynamics(target, frames, &DynamicsParams::new(options.fps())).map_err(
                |source| Error::Gpdm {
                    input: name.to_string(),
                    source,
                },
            )
        }
    }
}

/// The seam at one loop join as the output shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Seam {
    /// Output seconds of the first frame that shows the new copy.
    pub at: f64,
    /// Largest frame-to-frame step (RMS over joints, global positions, per second) of the
    /// two output steps around the join, over the target's largest step times the local
    /// playback speed (1 = as large as the target's own largest change).
    pub pose_jump: f64,
    /// Largest change of velocity (RMS over joints, per second squared) at the two output
    /// frames around the join, over the target's largest times the speed squared.
    pub velocity_jump: f64,
}

/// What the report says about the continuation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuationReport {
    /// "none" (the output never shows more than the target, or `--length target`),
    /// "loop" (a cyclic target looped), "hold" (not cyclic: its last pose is held) or
    /// "dynamics" (the GPDM's mean dynamics run on; one join, at the target's end).
    pub kind: &'static str,
    /// The loop, target seconds: `loop_end` plays again as `loop_start` (loop only).
    pub loop_start: Option<f64>,
    pub loop_end: Option<f64>,
    /// The loop point's pose plus velocity mismatch in median frame steps (for a hold,
    /// the best loop's, when the target was long enough to have one).
    pub mismatch: Option<f64>,
    /// Output seconds where each loop join is shown.
    pub joins: Vec<f64>,
    /// The seam of each join.
    pub seams: Vec<Seam>,
    /// Output seconds from which the last pose is held (hold only).
    pub held_from: Option<f64>,
    /// Dynamics only: the continuation's mean joint speed over the target's (near 0:
    /// the model's dynamics have settled into a still pose).
    pub energy: Option<f64>,
    /// Dynamics only: target seconds after its end from which the continuation stays
    /// still (`None`: it keeps moving, or not a dynamics continuation).
    pub still_after: Option<f64>,
}

impl ContinuationReport {
    /// No continuation.
    pub fn none() -> Self {
        ContinuationReport {
            kind: "none",
            loop_start: None,
            loop_end: None,
            mismatch: None,
            joins: Vec::new(),
            seams: Vec::new(),
            held_from: None,
            energy: None,
            still_after: None,
        }
    }
}

/// The report of `c` as the output shows it: `target_times` are the continued target's
/// seconds at each output frame, `speed` the playback speed per output frame, `output`
/// the re-timed motion and `target` the original one.
pub fn report(
    c: &Continued,
    target: &Motion,
    output: &Motion,
    target_times: &[f64],
    speed: &[f64],
) -> ContinuationReport {
    let fps = c.motion.fps;
    let out_fps = output.fps;
    let end = (c.original_frames.saturating_sub(1)) as f64 / fps;
    // The first output frame showing target time `t` or later.
    let shown_at = |t: f64| target_times.iter().position(|&s| s >= t - 1e-9);
    // A loop shows times past the target's end; a hold (the original target re-timed,
    // its time map clamped at the end) reaches the end before the output's last frame.
    let beyond = match c.continuation {
        Continuation::Hold { .. } => shown_at(end).filter(|&k| k + 1 < target_times.len()),
        _ => shown_at(end + 0.5 / fps),
    };
    match (&c.continuation, beyond) {
        (Continuation::None, _) | (_, None) => ContinuationReport::none(),
        (Continuation::Hold { best_mismatch }, Some(k)) => ContinuationReport {
            kind: "hold",
            mismatch: *best_mismatch,
            held_from: Some(k as f64 / out_fps),
            ..ContinuationReport::none()
        },
        (Continuation::Loop(cycle), Some(_)) => {
            let frames: Vec<usize> = c
                .joins
                .iter()
                .filter_map(|&j| shown_at(j as f64 / fps))
                .filter(|&k| k > 0)
                .collect();
            let seams = seams(&frames, target, output, speed);
            ContinuationReport {
                kind: "loop",
                loop_start: Some(cycle.start as f64 / fps),
                loop_end: Some(cycle.end as f64 / fps),
                mismatch: Some(cycle.mismatch),
                joins: frames.iter().map(|&k| k as f64 / out_fps).collect(),
                seams,
                ..ContinuationReport::none()
            }
        }
        (Continuation::Dynamics(d), Some(_)) => {
            let frames: Vec<usize> = shown_at(c.original_frames as f64 / fps)
                .filter(|&k| k > 0)
                .into_iter()
                .collect();
            ContinuationReport {
                kind: "dynamics",
                joins: frames.iter().map(|&k| k as f64 / out_fps).collect(),
                seams: seams(&frames, target, output, speed),
                energy: Some(d.energy),
                still_after: d.still_after,
                ..ContinuationReport::none()
            }
        }
    }
}

/// Step from frame `i` to `i + 1`, per second.
fn step(p: &JointPositions, i: usize) -> f64 {
    rms(p.frame(i), p.frame(i + 1)) * p.fps
}

/// Change of velocity at frame `i` (second difference), per second squared.
fn velocity_change(p: &JointPositions, i: usize) -> f64 {
    let (a, b, c) = (p.frame(i - 1), p.frame(i), p.frame(i + 1));
    let sq: f64 = a
        .iter()
        .zip(b)
        .zip(c)
        .map(|((x, y), z)| (x - 2.0 * y + z).norm_squared())
        .sum();
    (sq / a.len().max(1) as f64).sqrt() * p.fps * p.fps
}

/// The seams at output frames `joins` (the first frame of each copy). The target is
/// measured at the output's rate (a 120 fps clip's second differences are mostly noise at
/// that rate), on global positions (a jump of the root counts too).
pub(crate) fn seams(joins: &[usize], target: &Motion, output: &Motion, speed: &[f64]) -> Vec<Seam> {
    let out = output.positions();
    let n = out.frames();
    let own = match target.resample(output.fps) {
        Ok(m) => m.positions(),
        Err(_) => return Vec::new(),
    };
    if own.frames() < 3 || n < 3 {
        return Vec::new();
    }
    let largest_step = (0..own.frames() - 1)
        .map(|i| step(&own, i))
        .fold(0.0, f64::max)
        .max(1e-12);
    let largest_change = (1..own.frames() - 1)
        .map(|i| velocity_change(&own, i))
        .fold(0.0, f64::max)
        .max(1e-12);
    joins
        .iter()
        .filter(|&&k| k >= 2 && k + 1 < n)
        .map(|&k| {
            let s = speed[k - 1].max(speed[k]).max(1e-3);
            let pose = step(&out, k - 1).max(step(&out, k));
            let vel = velocity_change(&out, k - 1).max(velocity_change(&out, k));
            Seam {
                at: k as f64 / output.fps,
                pose_jump: pose / (largest_step * s),
                velocity_jump: vel / (largest_change * s * s),
            }
        })
        .collect()
}

/// The target's own time (seconds) that time `t` of the continued target shows: itself
/// inside the target, the loop frame it copies after the loop's end, the last second once
/// held or continued by the dynamics.
pub fn original_time(c: &Continued, t: f64) -> f64 {
    let fps = c.motion.fps;
    let end = c.original_frames.saturating_sub(1) as f64 / fps;
    match &c.continuation {
        Continuation::None => t,
        // The dynamics' frames past the end are no frame of the target: its end.
        Continuation::Hold { .. } | Continuation::Dynamics(_) => t.min(end),
        Continuation::Loop(cycle) => {
            let (a, b) = (cycle.start as f64, cycle.end as f64);
            let f = t * fps;
            if f <= b {
                return t;
            }
            // Copy k (from 1) shows frames a + 1 ..= b as continued frames
            // b + 1 + (k - 1) L ..= b + k L, L = b - a.
            let len = b - a;
            let k = ((f - b) / len).ceil().max(1.0);
            (a + (f - b) - (k - 1.0) * len) / fps
        }
    }
}
