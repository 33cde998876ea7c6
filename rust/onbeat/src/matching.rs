//! The pipeline's matching stage (ALGORITHM.md section 3): which feature points and which
//! beats go to onbeat-matching's DP, with the output's end and the options' cost.

use onbeat_features::Features;
use onbeat_matching::{extend_beats, match_points, match_points_paced, PaceParams};
use onbeat_rhythm::Rhythm;

use crate::error::{Error, Result};
use crate::options::{MatchCost, TransferOptions};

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

/// The matching of [`transfer()`](crate::transfer()): with an output end (`end`, analysis frames) only the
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
