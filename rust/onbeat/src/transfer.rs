//! The whole transfer on in-memory data: rhythm of the source, features of the target,
//! matching, time map, re-timing.

use std::time::Instant;

use onbeat_features::Features;
use onbeat_matching::{extend_beats, match_points, match_points_paced, PaceParams};
use onbeat_motion::{Motion, ValidPositions};
use onbeat_retime::{
    retime_gpdm, warp_motion, Continuation, Continued, GpdmRetimeParams, GpdmSummary, TimeMap,
    ValidMotion, WarpParams,
};
use onbeat_rhythm::Rhythm;
use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::continuation::{continue_target, output_seconds, ContinuationReport};
use crate::error::{Error, Result};
use crate::gpdm_hits::{frames_changed, keep_warp_hits, keep_warp_seams};
use crate::music_check::MusicCheck;
use crate::options::{Length, MatchCost, Method, TransferOptions};
use crate::source::{analyse_source, Source, SourceKind, ValidBeatEdit};
use crate::speed::{held_frames, playback_speed, summarise, waiting_frames, SpeedSummary};
use crate::stages::{analyse_features, analysis_positions, name_or};

/// Seconds spent per stage, in the order they ran (`load_source`, `rhythm`, ...).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Timings(pub Vec<(String, f64)>);

impl Timings {
    /// Runs `f` and records its wall time under `stage`.
    pub fn time<T>(&mut self, stage: &str, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.0
            .push((stage.to_string(), start.elapsed().as_secs_f64()));
        out
    }

    /// Seconds of `stage`, if it ran.
    pub fn get(&self, stage: &str) -> Option<f64> {
        self.0.iter().find(|(s, _)| s == stage).map(|(_, t)| *t)
    }

    /// Sum over every stage.
    pub fn total(&self) -> f64 {
        self.0.iter().map(|(_, t)| t).sum()
    }

    /// These stages, then `later`'s (a caller's loading before the pipeline's stages).
    pub fn then(mut self, later: Timings) -> Timings {
        self.0.extend(later.0);
        self
    }
}

impl Serialize for Timings {
    /// `{stage: seconds, ..., total}`, stages in the order they ran.
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len() + 1))?;
        for (stage, seconds) in &self.0 {
            map.serialize_entry(stage, seconds)?;
        }
        map.serialize_entry("total", &self.total())?;
        map.end()
    }
}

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
            if !refinable {
                let retimed = retime_as(
                    valid,
                    &matched.matches,
                    options,
                    options.method(),
                    out_seconds,
                    tname,
                )?;
                return Ok((matched.matches.clone(), retimed));
            }
            // The refinement's trial re-timings are warps: the GPDM's output is the warp's
            // pose plus a change that fades to zero, with zero velocity, at every key
            // (onbeat-retime's `gpdm_residual`), so its key moments are where the warp
            // shows them, and the model is learned once, on the refined pairs (a second
            // GPDM run would double the time of the slowest stage).
            let warped = retime_as(
                valid,
                &matched.matches,
                options,
                Method::Warp,
                out_seconds,
                tname,
            )?;
            let refined = refine_matches(
                valid,
                &matched.matches,
                &warped,
                options,
                out_seconds,
                tname,
            )?;
            match (options.method(), refined) {
                (Method::Warp, Some(refined)) => Ok::<_, Error>(refined),
                (Method::Warp, None) => Ok((matched.matches.clone(), warped)),
                (Method::Gpdm, refined) => {
                    let (pairs, warp) =
                        refined.unwrap_or_else(|| (matched.matches.clone(), warped));
                    let retimed =
                        retime_as(valid, &pairs, options, Method::Gpdm, out_seconds, tname)?;
                    let model_only = retimed.motion.clone();
                    let retimed = keep_warp_hits(retimed, &warp, &pairs, options)?;
                    let mut retimed =
                        keep_warp_seams(retimed, &warp, &pairs, &join_seconds, target, options);
                    // The report says how much of the output is the warp's.
                    let swapped = frames_changed(&model_only, &retimed.motion);
                    if let Some(summary) = retimed.gpdm.as_mut() {
                        summary.warp_frames = swapped;
                    }
                    Ok((pairs, retimed))
                }
            }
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

/// Feature points matched to beats.
#[derive(Debug, Clone, PartialEq)]
pub struct Matched {
    /// The beats matched against (the source's, extended when allowed and needed).
    pub beats: Vec<usize>,
    /// Pairs `(target feature frame, beat frame)`, analysis frames.
    pub matches: Vec<(usize, usize)>,
    /// The speed bounds the paced matching used and whether it had to widen them
    /// (`None` for the distance cost).
    pub speed_bounds: Option<(f64, f64, bool)>,
}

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

/// The beats to match against (extended when allowed and needed) and the matches
/// `(feature point, beat)` with the options' cost, every feature point matched (the
/// output ends with the target, as in the paper).
pub fn match_to_beats(
    rhythm: &Rhythm,
    features: &Features,
    options: &TransferOptions,
    source_name: &str,
    target_name: &str,
) -> Result<Matched> {
    match_until(
        rhythm,
        features,
        options,
        MatchEnd::default(),
        options.extend_beats(),
        (source_name, target_name),
    )
}

/// Where the output ends and what that allows the matching at its start.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MatchEnd {
    /// The output's last frame (analysis frames), `None` when the output ends with the
    /// target (the paper's).
    pub end: Option<usize>,
    /// Whether the first feature points may be left to the lead-in (the paced cost's
    /// `lead_skips`): for a target that goes on past the output's end, so that a late
    /// first beat is met by the step the target reaches at its own pace instead of
    /// slowing its first step over the intro.
    pub lead_skips: bool,
}

/// The matching of [`transfer`]: with an output end (`end`, analysis frames) only the
/// beats up to it are matched against and the feature points after what the output can
/// show may stay unmatched (the paced cost leaves out trailing points; the paper's
/// distance cost takes the points up to `end`, each of which needs a beat); without one
/// every point is matched. `extend` lengthens the beats by the source's period: to one
/// per point without an end, up to the end with one. With `lead_skips` the paced cost
/// may leave the first points to the lead-in.
pub fn match_until(
    rhythm: &Rhythm,
    features: &Features,
    options: &TransferOptions,
    MatchEnd { end, lead_skips }: MatchEnd,
    extend: bool,
    (source_name, target_name): (&str, &str),
) -> Result<Matched> {
    let wrap = |source| Error::Matching {
        source_name: source_name.to_string(),
        target: target_name.to_string(),
        source,
    };
    let all = &features.points;
    let points: Vec<usize> = match (options.match_cost(), end) {
        (MatchCost::Distance, Some(e)) => {
            let kept: Vec<usize> = all.iter().copied().filter(|&v| v <= e).collect();
            if kept.is_empty() {
                all.iter().copied().take(1).collect()
            } else {
                kept
            }
        }
        (MatchCost::Pace, _) => thinned(all, rhythm.period),
        (MatchCost::Distance, None) => all.clone(),
    };
    let beats = match end {
        None => beats_to_match(&rhythm.beats, rhythm.period, points.len(), extend),
        Some(e) => {
            let mut beats = rhythm.beats.clone();
            if extend && rhythm.period >= 1.0 {
                let last = beats.last().copied().unwrap_or(0);
                let more = ((e as f64 - last as f64) / rhythm.period).floor().max(0.0) as usize;
                // The distance cost needs a beat per point: extended past the end if need
                // be (the pairs after it are not shown).
                let needed = (beats.len() + more).max(match options.match_cost() {
                    MatchCost::Distance => points.len(),
                    MatchCost::Pace => 0,
                });
                beats = extend_beats(&beats, rhythm.period, needed);
            }
            match options.match_cost() {
                MatchCost::Pace => beats.retain(|&b| b <= e),
                MatchCost::Distance => {}
            }
            beats
        }
    };
    match options.match_cost() {
        MatchCost::Distance => {
            let mut matches = match_points(&beats, &points).map_err(wrap)?;
            if let Some(e) = end {
                let first = matches[0];
                matches.retain(|&(_, u)| u <= e);
                if matches.is_empty() {
                    matches.push(first);
                }
            }
            Ok(Matched {
                beats,
                matches,
                speed_bounds: None,
            })
        }
        MatchCost::Pace => {
            let params = PaceParams {
                min_speed: options.min_speed(),
                max_speed: options.max_speed(),
                output_end: end,
                lead_skips,
                ..PaceParams::default()
            }
            .check()
            .map_err(wrap)?;
            let paced = match_points_paced(&beats, &points, &params).map_err(wrap)?;
            Ok(Matched {
                beats,
                matches: paced.pairs,
                speed_bounds: Some((paced.min_speed, paced.max_speed, paced.widened)),
            })
        }
    }
}

/// Every `k`th feature point, `k` the beat period over the points' median spacing
/// (rounded; 1 when the points are not denser than the beats): the paced matching skips
/// beats freely but an interior point only at a cost and at most two in a row, so a
/// target stepping twice per beat would otherwise pay for every other point or play at
/// half speed (below the bounds).
fn thinned(points: &[usize], period: f64) -> Vec<usize> {
    let mut gaps: Vec<usize> = points.windows(2).map(|w| w[1] - w[0]).collect();
    if gaps.is_empty() || !(period.is_finite() && period > 0.0) {
        return points.to_vec();
    }
    gaps.sort_unstable();
    let spacing = gaps[gaps.len() / 2].max(1) as f64;
    let k = (period / spacing).round().max(1.0) as usize;
    points.iter().copied().step_by(k).collect()
}

/// The beats to match `points` feature points against: `beats`, extended by `period` when
/// `extend` is on and there are fewer beats than points (the one place of that rule:
/// the pipeline and the binding's `match_points` use it).
pub fn beats_to_match(beats: &[usize], period: f64, points: usize, extend: bool) -> Vec<usize> {
    if extend && beats.len() < points {
        extend_beats(beats, period, points)
    } else {
        beats.to_vec()
    }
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
fn retime_checked(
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
fn retime_as(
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

/// Moved matches and the output re-timed through them.
type Refined = (Vec<(usize, usize)>, Retimed);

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
fn refine_matches(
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
fn positions_are_the_motions(positions: &ValidPositions, motion: &Motion, fps: f64) -> bool {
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

/// How close the re-timed feature points land on their beats.
#[derive(Debug, Clone, PartialEq)]
pub struct BeatHits {
    /// The feature points found again on the output (analysis frames).
    pub points: Vec<usize>,
    /// Per match: output feature point nearest to the matched beat minus that beat.
    pub offsets: Vec<i64>,
    /// Mean |offset| in frames.
    pub mean: f64,
    /// Max |offset| in frames.
    pub max: i64,
}

/// Finds the feature points again on `output` (same weights, same analysis rate) and
/// measures, for every matched beat, the offset of the nearest one.
pub fn beat_hits(
    output: &ValidPositions,
    matches: &[(usize, usize)],
    options: &TransferOptions,
) -> Result<BeatHits> {
    let features = analyse_features(output, options, "output")?;
    let points = features.points;
    let offsets: Vec<i64> = matches
        .iter()
        .map(|&(_, u)| {
            points
                .iter()
                .map(|&p| p as i64 - u as i64)
                .min_by_key(|d| d.abs())
                .unwrap_or(i64::MAX)
        })
        .collect();
    let mean = if offsets.is_empty() {
        0.0
    } else {
        offsets.iter().map(|d| d.abs() as f64).sum::<f64>() / offsets.len() as f64
    };
    let max = offsets.iter().map(|d| d.abs()).max().unwrap_or(0);
    Ok(BeatHits {
        points,
        offsets,
        mean,
        max,
    })
}
