//! The pipeline's re-timing stage (ALGORITHM.md section 4): the time map through the
//! matched pairs, then the warp or the GPDM method, to the output's length.

use onbeat_motion::Motion;
use onbeat_retime::{
    retime_gpdm, warp_motion, GpdmRetimeParams, GpdmSummary, TimeMap, ValidMotion, WarpParams,
};

use crate::error::{Error, Result};
use crate::options::{Method, TransferOptions};

/// The re-timed target and how it was re-timed.
#[derive(Debug, Clone)]
pub struct Retimed {
    pub motion: Motion,
    pub time_map: TimeMap,
    /// Target time (seconds) shown at every output frame.
    pub target_times: Vec<f64>,
    /// Per-frame predictive variance, for methods that have one (GPDM).
    pub variance: Option<Vec<f64>>,
    /// The learned model's summary (GPDM only).
    pub gpdm: Option<GpdmSummary>,
}

/// The time map through `matches` (analysis frames) and the re-timed target, with the
/// target time of each output frame and, for methods that have one, a per-frame variance
/// and the learned model's summary. The output ends with the target (the paper's).
pub fn retime(
    target: &Motion,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    target_name: &str,
) -> Result<Retimed> {
    retime_to(target, matches, options, None, target_name)
}

/// [`retime`] to an output of `duration` seconds (`None`: until the map reaches the
/// target's end). After the last matched pair the target plays on at its own speed; when
/// it ends before the output does, its last pose is held.
pub fn retime_to(
    target: &Motion,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    duration: Option<f64>,
    target_name: &str,
) -> Result<Retimed> {
    let target = ValidMotion::check(target).map_err(|source| Error::Retime {
        input: target_name.to_string(),
        source,
    })?;
    retime_checked(target, matches, options, duration, target_name)
}

/// [`retime_to`] of a target checked by the caller.
pub(crate) fn retime_checked(
    target: ValidMotion<'_>,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    duration: Option<f64>,
    target_name: &str,
) -> Result<Retimed> {
    retime_as(
        target,
        matches,
        options,
        options.method(),
        duration,
        target_name,
    )
}

/// [`retime_checked`] by `method` instead of the options' (the refinement's trial
/// re-timings are warps whatever the method).
pub(crate) fn retime_as(
    target: ValidMotion<'_>,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    method: Method,
    duration: Option<f64>,
    target_name: &str,
) -> Result<Retimed> {
    let r = options.fps();
    let wrap = |source| Error::Retime {
        input: target_name.to_string(),
        source,
    };
    let pairs: Vec<(f64, f64)> = matches
        .iter()
        .map(|&(v, u)| (v as f64 / r, u as f64 / r))
        .collect();
    // The lead-in waits on the first pose rather than creeping through an intro.
    let map = TimeMap::new(&pairs, options.interpolation(), target.duration())
        .and_then(|m| m.with_slowest_lead_in(options.min_speed()))
        .map_err(wrap)?;
    if let Some(d) = duration {
        let frames = d * options.output_fps().max(r);
        if frames.is_nan() || frames > onbeat_motion::MAX_FRAMES as f64 {
            return Err(Error::option(
                "length",
                format!(
                    "{d} s at {} fps would be more than {} frames",
                    options.output_fps().max(r),
                    onbeat_motion::MAX_FRAMES
                ),
            ));
        }
    }
    match method {
        Method::Warp => {
            let params = WarpParams::new(options.output_fps(), target.up.unit())
                .duration(duration)
                .check()
                .map_err(wrap)?;
            let motion = warp_motion(target, &map, &params).map_err(wrap)?;
            let target_times = map.sample(params.fps(), motion.frames());
            Ok(Retimed {
                motion,
                time_map: map,
                target_times,
                variance: None,
                gpdm: None,
            })
        }
        Method::Gpdm => {
            let gpdm_error = |source| Error::Gpdm {
                input: target_name.to_string(),
                source,
            };
            let params = GpdmRetimeParams::new(
                r,
                options.output_fps(),
                options.interpolation(),
                options.seed(),
            )
            .slowest_lead_in(options.min_speed())
            .check()
            .map_err(gpdm_error)?;
            // The model learns what the output shows (and half a second more): a looped
            // target's copies beyond it would only slow its training down.
            let keep = duration.map(|d| {
                let shown = map.target_time(d) + 0.5;
                (shown * target.fps).ceil() as usize + 1
            });
            let out = match keep {
                Some(keep) if keep < target.frames() && keep >= 2 => {
                    target.with_first_frames(keep, |m| retime_gpdm(m, matches, &params))
                }
                _ => retime_gpdm(target, matches, &params),
            }
            .map_err(gpdm_error)?;
            let gpdm = Some(out.summary());
            let (mut motion, mut variance) = (out.motion, out.variance);
            let mut target_times = out.target_times;
            if let Some(d) = duration {
                // As long as asked: cut, or the last pose held (the model's map clamps at
                // its clip's end).
                let frames = onbeat_retime::output_frames(d, motion.fps).map_err(|source| {
                    Error::Retime {
                        input: target_name.to_string(),
                        source,
                    }
                })?;
                if frames <= motion.frames() {
                    motion.poses.truncate(frames);
                    variance.truncate(frames);
                } else {
                    let last = motion.poses[motion.frames() - 1].clone();
                    let v = variance.last().copied().unwrap_or(0.0);
                    motion.poses.resize(frames, last);
                    variance.resize(frames, v);
                }
                target_times = out.time_map.sample(motion.fps, frames);
            }
            Ok(Retimed {
                motion,
                time_map: out.time_map,
                target_times,
                variance: Some(variance),
                gpdm,
            })
        }
    }
}
