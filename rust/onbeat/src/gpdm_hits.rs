//! The GPDM's key moments kept on their beats and its loop seams no worse than the
//! warp's: where the model's change moves a feature point that the warp puts on its beat,
//! or makes a loop join jump, the segments around it show the warp's pose (issue 12).
//!
//! Why it is seamless: the GPDM's output is the warp's pose plus a change that fades to
//! zero, with zero velocity and curvature, at every segment key (onbeat-retime's
//! `gpdm_residual`), and every matched beat is a key. Swapping whole segments, key to
//! key, for the warp's therefore joins in pose and velocity. Why it is needed: the
//! feature curve weighs velocities over a window and is normalised over the output, so
//! a change that vanishes at the key can still move a shallow valley's lowest frame off
//! it (on the salsa 60_10 onto the looped walk 02_01, three points showed 3 frames early).

use onbeat_motion::Motion;

use crate::beat_hits::beat_hits;
use crate::continuation::seams;
use crate::error::Result;
use crate::options::TransferOptions;
use crate::retiming::Retimed;
use crate::speed::playback_speed;
use crate::stages::analysis_positions;

/// `gpdm` (re-timed through `pairs`) with the segments around each pair that it shows
/// more than 1 analysis frame off its beat while `warp` (the same pairs, warped) shows it
/// within 1, replaced by the warp's frames; kept only when that puts more pairs within 1
/// frame. The hits are a check, never a failure: an output whose points cannot be found again is
/// returned as it is.
pub(crate) fn keep_warp_hits(
    mut gpdm: Retimed,
    warp: &Retimed,
    pairs: &[(usize, usize)],
    options: &TransferOptions,
) -> Result<Retimed> {
    let r = options.fps();
    let hits = |m: &Motion| -> Option<Vec<i64>> {
        let p = analysis_positions(m, r).ok()?;
        beat_hits(&p, pairs, options).ok().map(|h| h.offsets)
    };
    let (Some(of_gpdm), Some(of_warp)) = (hits(&gpdm.motion), hits(&warp.motion)) else {
        return Ok(gpdm);
    };
    let within = |o: &[i64]| o.iter().filter(|d| d.abs() <= 1).count();
    let frames = gpdm.motion.frames().min(warp.motion.frames());
    let out_fps = gpdm.motion.fps;
    // Output frame of analysis frame `u` (a key of the GPDM's segments).
    let frame = |u: usize| ((u as f64 / r * out_fps).round() as usize).min(frames);
    let mut replaced = 0;
    let mut motion = gpdm.motion.clone();
    for (i, (g, w)) in of_gpdm.iter().zip(&of_warp).enumerate() {
        if g.abs() <= 1 || w.abs() > 1 {
            continue;
        }
        let from = i.checked_sub(1).map_or(0, |p| frame(pairs[p].1));
        let to = pairs
            .get(i + 1)
            .map_or(frames, |n| frame(n.1) + 1)
            .min(frames);
        motion.poses[from..to].clone_from_slice(&warp.motion.poses[from..to]);
        replaced += 1;
    }
    if replaced == 0 {
        return Ok(gpdm);
    }
    if let Some(after) = hits(&motion) {
        if within(&after) > within(&of_gpdm) {
            gpdm.motion = motion;
        }
    }
    Ok(gpdm)
}

/// `gpdm` with the segment around each loop join (at continued-target seconds
/// `join_seconds`) replaced by the warp's when the GPDM's seam there changes velocity by
/// more than the target's largest change (x the local speed squared, the report's
/// `velocity_jump` over 1) and more than the warp's seam does.
///
/// Why: the model learns the continued target, whose learned latent path need not be
/// smooth across a join (the same poses twice, at different latent points), so the
/// sampled change can jump there; making every join a key instead (the change faded to
/// zero at it) halves the segments of a short loop and, on the salsa onto 35_18 (a join
/// per beat), raised the output's acceleration p99 from 1.56 to 2.25 x the target's.
pub(crate) fn keep_warp_seams(
    mut gpdm: Retimed,
    warp: &Retimed,
    pairs: &[(usize, usize)],
    join_seconds: &[f64],
    target: &Motion,
    options: &TransferOptions,
) -> Retimed {
    let r = options.fps();
    let frames = gpdm.motion.frames().min(warp.motion.frames());
    if join_seconds.is_empty() || frames < 4 || gpdm.target_times.len() < frames {
        return gpdm;
    }
    let out_fps = gpdm.motion.fps;
    let times = &gpdm.target_times;
    // The report's join frames: the first output frame showing each join, with the two
    // frames around it inside the output.
    let joins: Vec<usize> = join_seconds
        .iter()
        .filter_map(|&t| times.iter().position(|&s| s >= t - 1e-9))
        .filter(|&k| k >= 2 && k + 1 < frames)
        .collect();
    let speed = playback_speed(times, out_fps);
    let ours = seams(&joins, target, &gpdm.motion, &speed);
    let theirs = seams(&joins, target, &warp.motion, &speed);
    // Output frames of the keys (every matched beat is one).
    let keys: Vec<usize> = pairs
        .iter()
        .map(|&(_, u)| (u as f64 / r * out_fps).round() as usize)
        .collect();
    for ((&k, a), b) in joins.iter().zip(&ours).zip(&theirs) {
        if a.velocity_jump <= 1.0 || a.velocity_jump <= b.velocity_jump {
            continue;
        }
        // The segment holding the frames k - 2 ..= k + 1 the seam is measured on (a key
        // between them splits it: both segments are replaced).
        let from = keys
            .iter()
            .rev()
            .find(|&&f| f <= k - 2)
            .copied()
            .unwrap_or(0);
        let to = keys
            .iter()
            .find(|&&f| f > k)
            .map_or(frames, |&f| (f + 1).min(frames));
        gpdm.motion.poses[from..to].clone_from_slice(&warp.motion.poses[from..to]);
    }
    gpdm
}

/// The number of frames at which `now` shows another pose than `before` (the model's
/// own output): how much of a GPDM output is the warp's.
pub(crate) fn frames_changed(before: &Motion, now: &Motion) -> usize {
    before
        .poses
        .iter()
        .zip(&now.poses)
        .filter(|(a, b)| a != b)
        .count()
}
