//! The whole transfer on in-memory data: the stages in order (rhythm of the source,
//! continuation, features of the target, matching, re-timing) and what they give.

use onbeat_features::Features;
use onbeat_motion::{Motion, ValidPositions};
use onbeat_retime::{Continuation, GpdmSummary, TimeMap, ValidMotion};
use onbeat_rhythm::Rhythm;

use crate::continuation::{continue_target, original_time, output_seconds, ContinuationReport};
use crate::error::{Error, Result};
use crate::gpdm_hits::{frames_changed, keep_warp_hits, keep_warp_seams};
use crate::matching::{match_until, MatchEnd};
use crate::music_check::MusicCheck;
use crate::options::{Length, MatchCost, Method, TransferOptions};
use crate::refine::{positions_are_the_motions, refine_matches};
use crate::retiming::{retime_as, Retimed};
use crate::source::{analyse_source, Source, SourceKind, ValidBeatEdit};
use crate::speed::{held_frames, playback_speed, summarise, waiting_frames, SpeedSummary};
use crate::stages::{analyse_features, analysis_positions, name_or};
use crate::timings::Timings;

/// The result of [`transfer`].
#[derive(Debug, Clone)]
pub struct Transfer {
    /// The source's name in messages and the report (a file name, or "source").
    pub source_name: String,
    /// The target's name (its motion's name, or "target").
    pub target_name: String,
    /// The re-timing method used.
    pub method: Method,
    /// The re-timed target, on the target's skeleton, on the source's timeline (output
    /// time t is source time t) at [`Transfer::output_fps`].
    pub motion: Motion,
    /// The source's rhythm (beats in analysis frames): ST-PCA's for a motion, the
    /// given or tracked beats (after `every`/`nudge`) for the other kinds.
    pub rhythm: Rhythm,
    /// What the source was: a motion, music or beat times.
    pub kind: SourceKind,
    /// The source's beats in seconds (sub-frame for music and lists, `frame / R` for a
    /// motion), after `every`/`nudge`, before any extension, inside the output (an output
    /// shorter than the source, `--length target` or SECONDS, shows fewer of them).
    pub beat_times: Vec<f64>,
    /// Bar starts, seconds, when the source knows them (music with a meter, numbered
    /// beats files), inside the output.
    pub downbeat_times: Vec<f64>,
    /// A dance given with its music: the motion's own beats against the music's, whose
    /// beats were used.
    pub music_check: Option<MusicCheck>,
    /// The target's features (points in analysis frames) on the target as continued
    /// (its first frames are the target's; a looped target's copies follow).
    pub features: Features,
    /// The beats matched against, inside the output: the source's, extended by its
    /// period when `extend_beats` was needed.
    pub beats: Vec<usize>,
    /// Pairs `(target feature frame, source beat frame)`, analysis frames (target frames
    /// of the continued target). With the paced matching (warp or GPDM) a target frame
    /// may be a frame or two off its feature point: where the output shows that key
    /// moment (`refine_matches`).
    pub matches: Vec<(usize, usize)>,
    /// Output seconds -> seconds of the continued target.
    pub time_map: TimeMap,
    /// Target time (seconds of the original clip) shown at every output frame: a loop's
    /// copies map back into the loop, a held end stays at the target's last second.
    pub target_times: Vec<f64>,
    /// Seconds of the continued target shown at every output frame (non-decreasing; the
    /// same as `target_times` while the output shows the target itself).
    pub continued_times: Vec<f64>,
    /// How long the output was asked to be.
    pub length: Length,
    /// The source's own length, seconds (a grid's: the target's).
    pub source_seconds: f64,
    /// The target's own length, seconds.
    pub target_seconds: f64,
    /// How the target was continued to the output's length.
    pub continuation: ContinuationReport,
    /// The matching's cost.
    pub match_cost: MatchCost,
    /// Playback speed (target seconds per output second) at every output frame.
    pub playback_speed: Vec<f64>,
    /// Its range, and the bounds the matching used.
    pub speed: SpeedSummary,
    /// Per-frame predictive variance (GPDM only).
    pub variance: Option<Vec<f64>>,
    /// The learned model's summary (GPDM only).
    pub gpdm: Option<GpdmSummary>,
    /// The analysis rate R.
    pub fps: f64,
    /// Seconds per stage.
    pub timings: Timings,
}

impl Transfer {
    /// Number of output frames.
    pub fn output_frames(&self) -> usize {
        self.motion.frames()
    }
    /// Output frames per second.
    pub fn output_fps(&self) -> f64 {
        self.motion.fps
    }
    /// Output seconds (first to last frame).
    pub fn output_seconds(&self) -> f64 {
        self.output_frames().saturating_sub(1) as f64 / self.output_fps()
    }
}

/// Re-times `target` onto the beats of `source`.
///
/// `source` and `target_positions` are checked global joint positions at any rate
/// ([`crate::check_positions`]; brought to the analysis rate R); `target` is the target's motion (its channels, at its own rate) that
/// is re-timed. `target_positions` must cover the same time span as `target` (the FK of
/// it, or Blender's bone heads). Names in errors: "source" and the target motion's name.
pub fn transfer(
    source: &ValidPositions,
    target_positions: &ValidPositions,
    target: &Motion,
    options: &TransferOptions,
) -> Result<Transfer> {
    run(
        Source::Motion(source),
        "source",
        &ValidBeatEdit::default(),
        target_positions,
        target,
        options,
        Timings::default(),
        PositionsOf::Caller,
    )
}

/// [`transfer`] from any [`Source`]: a motion's joint positions, beats known as times
/// (music, a beats file, markers) or a BPM grid, their beats thinned and shifted by
/// `edit`. The source's beats stand in for the rhythm stage; everything after it is the
/// same pipeline. `source_name` names the source in errors and the report.
pub fn transfer_from(
    source: Source<'_>,
    source_name: &str,
    edit: &ValidBeatEdit,
    target_positions: &ValidPositions,
    target: &Motion,
    options: &TransferOptions,
) -> Result<Transfer> {
    run(
        source,
        name_or(source_name, "source"),
        edit,
        target_positions,
        target,
        options,
        Timings::default(),
        PositionsOf::Caller,
    )
}

/// [`transfer`] from two motions (loaded files, samples): their joint positions at the
/// analysis rate come from the motions resampled by slerp, then forward kinematics
/// (timed as `positions`). Names in errors: the motions' names (a loader sets the file
/// name).
pub fn transfer_motions(
    source: &Motion,
    target: &Motion,
    options: &TransferOptions,
) -> Result<Transfer> {
    let mut timings = Timings::default();
    let (source_positions, target_positions) = timings.time("positions", || {
        Ok::<_, Error>((
            analysis_positions(source, options.fps())?,
            analysis_positions(target, options.fps())?,
        ))
    })?;
    run(
        Source::Motion(&source_positions),
        name_or(&source.name, "source"),
        &ValidBeatEdit::default(),
        &target_positions,
        target,
        options,
        timings,
        PositionsOf::TheMotion,
    )
}

/// [`transfer_from`] with the target's joint positions at the analysis rate computed
/// here from `target` (timed as `positions`): for a caller that loaded the target from a
/// file (the CLI), whose positions are the motion's own, so the pipeline need not check
/// that they are (a second forward kinematics of the whole target).
pub fn transfer_from_motion(
    source: Source<'_>,
    source_name: &str,
    edit: &ValidBeatEdit,
    target: &Motion,
    options: &TransferOptions,
) -> Result<Transfer> {
    let mut timings = Timings::default();
    let target_positions =
        timings.time("positions", || analysis_positions(target, options.fps()))?;
    run(
        source,
        name_or(source_name, "source"),
        edit,
        &target_positions,
        target,
        options,
        timings,
        PositionsOf::TheMotion,
    )
}

/// Where the target's analysis positions came from: it decides whether the matches may
/// be refined on the output ([`refine_matches`] re-finds the feature points on the
/// output motion's own joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PositionsOf {
    /// Computed here from the target motion: its own joints.
    TheMotion,
    /// Given by the caller: perhaps other joints than the motion's (Blender's deform
    /// bones of a rig whose keyed bones are controls), checked before refining.
    Caller,
}

/// The stages, in order, each timed: the one pipeline behind [`transfer`],
/// [`transfer_from`], [`transfer_motions`] and [`transfer_from_motion`].
#[allow(clippy::too_many_arguments)]
fn run(
    source: Source<'_>,
    sname: &str,
    edit: &ValidBeatEdit,
    target_positions: &ValidPositions,
    target: &Motion,
    options: &TransferOptions,
    mut timings: Timings,
    positions_of: PositionsOf,
) -> Result<Transfer> {
    let tname = name_or(&target.name, "target");
    check_same_span(target_positions, target, tname)?;
    // The target motion checked once, for every re-timing stage that follows.
    let checked = ValidMotion::check(target).map_err(|source| Error::Retime {
        input: tname.to_string(),
        source,
    })?;
    // Shares of the run for the progress bar: the GPDM's training dominates its runs.
    let retime_from = if options.method() == Method::Gpdm {
        0.2
    } else {
        0.6
    };
    let stage = |name: &str, at: f64| -> Result<()> {
        if onbeat_progress::cancelled() {
            return Err(Error::Cancelled);
        }
        onbeat_progress::report(name, at);
        Ok(())
    };
    stage("rhythm", 0.0)?;
    let target_seconds = target.duration();
    // A grid has no end of its own: it spans the output (the target's length unless
    // `--length SECONDS` says otherwise), plus four beats.
    let grid_span = match options.length() {
        Length::Seconds(s) => s,
        _ => target_seconds,
    };
    let source_rhythm = onbeat_progress::span("rhythm", 0.0, retime_from * 0.5, || {
        timings.time("rhythm", || {
            analyse_source(source, edit, options, sname, grid_span)
        })
    })?;
    let rhythm = source_rhythm.rhythm;
    let source_seconds = match source {
        Source::Grid(_) => target_seconds,
        _ => source_rhythm.duration,
    };
    let out_seconds = output_seconds(options.length(), source_seconds);
    stage("continue", retime_from * 0.5)?;
    let continued = timings.time("continue", || {
        continue_target(checked, out_seconds, options, tname)
    })?;
    // A loop's copies have feature points of their own, found on its forward kinematics
    // (the given positions cover the target alone); a held end has none (a still pose is
    // one flat run of the feature curve, whose middle would count as a point).
    // The dynamics' continuation is a new motion too, treated as a loop's copies are.
    let looped = matches!(
        continued.continuation,
        Continuation::Loop(_) | Continuation::Dynamics(_)
    );
    stage("features", retime_from * 0.6)?;
    let features = onbeat_progress::span("features", retime_from * 0.6, retime_from, || {
        timings.time("features", || {
            if looped {
                let positions = analysis_positions(&continued.motion, options.fps())?;
                analyse_features(&positions, options, tname)
            } else {
                analyse_features(target_positions, options, tname)
            }
        })
    })?;
    stage("matching", retime_from)?;
    // A grid extended by its period is exact, so it always gives every key moment a beat.
    let extend = options.extend_beats() || matches!(source, Source::Grid(_));
    let end_frame = out_seconds.map(|s| (s * options.fps() + 1e-9).floor() as usize);
    // A target that goes on past the output's end (looped, or long enough) may enter the
    // output at a later step when the first beat comes late; a short one that holds its
    // last pose keeps its first step for the first beat.
    let lead_skips =
        end_frame.is_some() && !matches!(continued.continuation, Continuation::Hold { .. });
    let matched = timings.time("matching", || {
        match_until(
            &rhythm,
            &features,
            options,
            MatchEnd {
                end: end_frame,
                lead_skips,
            },
            extend,
            (sname, tname),
        )
    })?;
    stage("retime", retime_from)?;
    let motion = if looped { &continued.motion } else { target };
    // Output frames where the loop's copies join, for the GPDM's seams.
    let join_seconds: Vec<f64> = continued
        .joins
        .iter()
        .map(|&k| k as f64 / continued.motion.fps)
        .collect();
    let (matches, retimed) = onbeat_progress::span("retime", retime_from, 1.0, || {
        timings.time("retime", || {
            // A loop is a new, longer motion: checked as a whole once, here.
            let valid = if looped {
                ValidMotion::check(motion).map_err(|source| Error::Retime {
                    input: tname.to_string(),
                    source,
                })?
            } else {
                checked
            };
            // Refinement re-finds the feature points on the output's own skeleton, so only
            // with the paced matching and where the features were found on that skeleton:
            // a loop's (found on the loop's motion), or positions that are the motion's own
            // (the CLI's; a plain armature's in Blender). The paper's matching (the distance
            // cost) and a rig whose deform bones are not the keyed bones (Rigify's
            // controls) keep their pairs.
            let refinable = options.match_cost() == MatchCost::Pace
                && (looped
                    || positions_of == PositionsOf::TheMotion
                    || positions_are_the_motions(target_positions, target, options.fps()));
            retime_stage(
                valid,
                &matched.matches,
                Refinement {
                    refinable,
                    join_seconds: &join_seconds,
                },
                target,
                options,
                out_seconds,
                tname,
            )
        })
    })?;
    if onbeat_progress::cancelled() {
        return Err(Error::Cancelled);
    }
    let out_fps = retimed.motion.fps;
    let continued_times = retimed.target_times;
    let playback = playback_speed(&continued_times, out_fps);
    let held = held_frames(&continued_times, motion.duration());
    let speed = summarise(
        &playback,
        (waiting_frames(&continued_times), held),
        (options.min_speed(), options.max_speed()),
        matched.speed_bounds,
    );
    let continuation = timings.time("report", || {
        crate::continuation::report(
            &continued,
            target,
            &retimed.motion,
            &continued_times,
            &playback,
        )
    });
    let target_times = continued_times
        .iter()
        .map(|&t| original_time(&continued, t))
        .collect();
    // What lies beyond the output is not shown: no beat (nor marker) after its end.
    let shown = retimed.motion.frames().saturating_sub(1) as f64 / out_fps + 0.5 / out_fps;
    let last_frame = (shown * options.fps()).floor() as usize;
    let inside =
        |times: Vec<f64>| -> Vec<f64> { times.into_iter().filter(|&t| t <= shown).collect() };
    onbeat_progress::report("done", 1.0);
    Ok(Transfer {
        source_name: sname.to_string(),
        target_name: tname.to_string(),
        method: options.method(),
        motion: retimed.motion,
        rhythm,
        kind: source_rhythm.kind,
        beat_times: inside(source_rhythm.beat_times),
        downbeat_times: inside(source_rhythm.downbeat_times),
        music_check: source_rhythm.music_check,
        features,
        beats: matched
            .beats
            .into_iter()
            .filter(|&b| b <= last_frame)
            .collect(),
        matches,
        time_map: retimed.time_map,
        target_times,
        continued_times,
        length: options.length(),
        source_seconds,
        target_seconds,
        continuation,
        match_cost: options.match_cost(),
        playback_speed: playback,
        speed,
        variance: retimed.variance,
        gpdm: retimed.gpdm,
        fps: options.fps(),
        timings,
    })
}

/// What the re-timing stage may do beyond re-timing through the matches.
#[derive(Debug, Clone, Copy)]
struct Refinement<'a> {
    /// Whether the matches may be moved to where the output shows their key moments
    /// ([`refine_matches`]).
    refinable: bool,
    /// Output seconds where a loop's copies join, for the GPDM's seams.
    join_seconds: &'a [f64],
}

/// The re-timing stage: through the matches, refined where allowed; for the GPDM, the
/// model's output with the warp's frames kept where the model misses a beat or a seam.
/// Returns the pairs used and the output.
fn retime_stage(
    valid: ValidMotion<'_>,
    matches: &[(usize, usize)],
    refinement: Refinement<'_>,
    target: &Motion,
    options: &TransferOptions,
    out_seconds: Option<f64>,
    tname: &str,
) -> Result<(Vec<(usize, usize)>, Retimed)> {
    if !refinement.refinable {
        let retimed = retime_as(
            valid,
            matches,
            options,
            options.method(),
            out_seconds,
            tname,
        )?;
        return Ok((matches.to_vec(), retimed));
    }
    // The refinement's trial re-timings are warps: the GPDM's output is the warp's pose
    // plus a change that fades to zero, with zero velocity, at every key (onbeat-retime's
    // `gpdm_residual`), so its key moments are where the warp shows them, and the model
    // is learned once, on the refined pairs (a second GPDM run would double the time of
    // the slowest stage).
    let warped = retime_as(valid, matches, options, Method::Warp, out_seconds, tname)?;
    let refined = refine_matches(valid, matches, &warped, options, out_seconds, tname)?;
    match (options.method(), refined) {
        (Method::Warp, Some(refined)) => Ok(refined),
        (Method::Warp, None) => Ok((matches.to_vec(), warped)),
        (Method::Gpdm, refined) => {
            let (pairs, warp) = refined.unwrap_or_else(|| (matches.to_vec(), warped));
            let retimed = retime_as(valid, &pairs, options, Method::Gpdm, out_seconds, tname)?;
            let model_only = retimed.motion.clone();
            let retimed = keep_warp_hits(retimed, &warp, &pairs, options)?;
            let mut retimed = keep_warp_seams(
                retimed,
                &warp,
                &pairs,
                refinement.join_seconds,
                target,
                options,
            );
            // The report says how much of the output is the warp's.
            let swapped = frames_changed(&model_only, &retimed.motion);
            if let Some(summary) = retimed.gpdm.as_mut() {
                summary.warp_frames = swapped;
            }
            Ok((pairs, retimed))
        }
    }
}

/// The feature points are found on `positions` and applied to `motion`: both must cover
/// the same time span (to within a frame of either), or the matches would point at the
/// wrong moments.
fn check_same_span(positions: &ValidPositions, motion: &Motion, name: &str) -> Result<()> {
    if motion.frames() == 0 || !(motion.fps.is_finite() && motion.fps > 0.0) {
        return Err(Error::Positions {
            input: name.to_string(),
            reason: format!(
                "the target motion has {} frames at {} fps",
                motion.frames(),
                motion.fps
            ),
        });
    }
    let a = (positions.frames() - 1) as f64 / positions.fps;
    let b = motion.duration();
    let tolerance = 1.0 / positions.fps.min(motion.fps) + 1e-9;
    if (a - b).abs() > tolerance {
        return Err(Error::Positions {
            input: name.to_string(),
            reason: format!(
                "the positions span {a:.3} s ({} frames at {} fps) but the motion {b:.3} s \
                 ({} frames at {} fps): they must be the same clip",
                positions.frames(),
                positions.fps,
                motion.frames(),
                motion.fps
            ),
        });
    }
    Ok(())
}
