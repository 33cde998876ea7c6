//! One correction of the matches after a first re-timing, where the output shows a key
//! moment a few frames off its beat.

use onbeat_motion::{Motion, ValidPositions};
use onbeat_retime::ValidMotion;

use crate::beat_hits::{beat_hits, BeatHits};
use crate::error::Result;
use crate::options::{Method, TransferOptions};
use crate::retiming::{retime_as, Retimed};
use crate::stages::analysis_positions;

/// Moved matches and the output re-timed through them.
pub(crate) type Refined = (Vec<(usize, usize)>, Retimed);

/// The matches moved to where the output shows their key moments, and the output
/// re-timed through them, when that puts more matched points within 1 analysis frame of
/// their beats (`None` otherwise, or when every point is already there).
///
/// Why: the feature points are found on the target at its own speed, but the output's
/// feature curve is the target's with weight effort and motion density scaled by the
/// local playback speed (motion span is not), normalised over the whole output. In a
/// stretch played slower than the output's fastest, span weighs relatively more and a
/// shallow or lopsided valley's lowest frame moves: on CMU 002_01 looped onto the salsa
/// 60_10 at 0.8x one point of every loop copy showed 2 frames before its beat (7 of 30).
/// One correction step: a pair whose output point is found `d` frames off (2 or more,
/// and less than half the gap to the neighbouring beats, so that it is the same valley)
/// takes as its target frame the one the output shows there, which puts that frame on
/// the beat; the local speed changes little with such a shift, so the valley then sits
/// on the beat. Kept only when it does better, so it never makes the hits worse; an
/// output whose feature points cannot be found again (a still or monotonic stretch) keeps
/// its first re-timing: the refinement never makes a transfer fail.
pub(crate) fn refine_matches(
    motion: ValidMotion<'_>,
    matches: &[(usize, usize)],
    retimed: &Retimed,
    options: &TransferOptions,
    duration: Option<f64>,
    target_name: &str,
) -> Result<Option<Refined>> {
    let r = options.fps();
    let within = |h: &BeatHits| h.offsets.iter().filter(|d| d.abs() <= 1).count();
    let hits_of = |m: &Motion, pairs: &[(usize, usize)]| -> Result<BeatHits> {
        beat_hits(&analysis_positions(m, r)?, pairs, options)
    };
    let Ok(before) = hits_of(&retimed.motion, matches) else {
        return Ok(None);
    };
    if within(&before) == matches.len() {
        return Ok(None);
    }
    let times = &retimed.target_times;
    let out_fps = retimed.motion.fps;
    // Continued-target seconds shown at analysis frame `f` of the output.
    let shown = |f: i64| -> f64 {
        let k = ((f.max(0) as f64 / r * out_fps).round() as usize).min(times.len() - 1);
        times[k]
    };
    let mut moved = matches.to_vec();
    for (i, (&(v, u), &d)) in matches.iter().zip(&before.offsets).enumerate() {
        let prev_u = i.checked_sub(1).map(|p| matches[p].1);
        let next_u = matches.get(i + 1).map(|n| n.1);
        let gap = prev_u
            .map(|p| u - p)
            .into_iter()
            .chain(next_u.map(|n| n - u))
            .min()
            .unwrap_or(usize::MAX);
        if d.abs() <= 1 || 2 * d.unsigned_abs() as usize >= gap {
            continue;
        }
        let dv = (shown(u as i64 + d) - shown(u as i64)) * r;
        let w = v as f64 + dv;
        let lo = if i == 0 {
            0.0
        } else {
            moved[i - 1].0 as f64 + 1.0
        };
        let hi = matches
            .get(i + 1)
            .map_or(f64::INFINITY, |n| n.0 as f64 - 1.0);
        if w.is_finite() && (lo..=hi).contains(&w.round()) {
            moved[i].0 = w.round() as usize;
        }
    }
    if moved == matches {
        return Ok(None);
    }
    let Ok(again) = retime_as(motion, &moved, options, Method::Warp, duration, target_name) else {
        return Ok(None);
    };
    let Ok(after) = hits_of(&again.motion, &moved) else {
        return Ok(None);
    };
    Ok((within(&after) > within(&before)).then_some((moved, again)))
}

/// Whether `positions` (the analysis positions the caller gave) are `motion`'s own joint
/// positions at the analysis rate: the same frames and joints, within 1e-6 of the body's
/// extent.
pub(crate) fn positions_are_the_motions(
    positions: &ValidPositions,
    motion: &Motion,
    fps: f64,
) -> bool {
    let Ok(own) = analysis_positions(motion, fps) else {
        return false;
    };
    if own.frames() != positions.frames() || own.joints() != positions.joints() {
        return false;
    }
    let extent = own.data.iter().fold(0.0f64, |m, v| m.max(v.amax()));
    own.data
        .iter()
        .zip(&positions.data)
        .all(|(a, b)| (a - b).amax() <= 1e-6 * extent.max(1e-12))
}
