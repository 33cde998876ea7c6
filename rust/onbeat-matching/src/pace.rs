//! Matching at a natural pace (issue 12).
//!
//! The paper's cost `(u - v)^2` keeps every feature point near its own time, which on a
//! source whose beats do not fall where the target's steps do makes some segments play
//! two or more times faster than the target was recorded: a walk that fast-forwards. Here
//! the cost is the *playback speed* each choice implies instead. Consecutive matched pairs
//! `(v_{j-1}, u_a)`, `(v_j, u_b)` make the target's `v_j - v_{j-1}` frames play in
//! `u_b - u_a` output frames, at speed `s = (v_j - v_{j-1}) / (u_b - u_a)`. The cost is
//!
//! - `speed_weight * ln(s)^2` per segment, doubled when `s > 1` (a rushed step looks like
//!   a film sped up; a slower one like a relaxed step), so that a step skips a beat rather
//!   than rushing onto the next one;
//! - `change_weight * (ln s_k - ln s_{k-1})^2` between neighbouring segments (a steady
//!   pace, not alternately fast and slow);
//! - `bound_weight * r^4 / (1 - r^2)` per segment, `r = ln s / ln bound` on its side
//!   (`max_speed` above 1, `min_speed` below), capped at 100 x the weight just inside the
//!   bound: near 0 in the middle of the range (0.05 at 1.2x, 8 at 0.684x), it grows
//!   without a jump to far more than a skipped point costs at the bound. Without it the
//!   cost went from small to infinite at the bound, so a frame's rounding could tip the
//!   whole chain: on 40 CMU dance -> walk pairs the matching of a target at 120 fps and
//!   at 60 fps agreed throughout on 27 (71.5 % of the matches shared), with it on 30
//!   (81 %; `examples/resample_stability.rs` in the onbeat crate). CMU 131_01 onto 60_10
//!   had a point matched at 0.684x at 60 fps that sat at 0.632x (outside) at 120;
//! - `((u_0 - v_0) / L)^2` for the first pair, `L` the target's mean feature spacing (how
//!   many steps the start is shifted: without it the cost would not care where the target
//!   starts);
//! - the lead-in as a segment of its own: when the first beat comes later than the first
//!   point (`u_0 > v_0`) the time map plays the target's first `v_0` frames over `u_0`
//!   output frames, at speed `s_0 = v_0 / u_0 < 1` (else at its own speed, `s_0 = 1`).
//!   `s_0` pays the speed cost and is the previous speed of the first segment's change
//!   term. Without it a target that starts standing (CMU 131_01: its first point 17
//!   frames in) was matched with a lead-in at 0.21x followed by a step at 1.27x, and the
//!   output's feature curve, nearly flat over the slow lead-in, showed the first point
//!   2-3 frames before its beat. It is a cost, not a bound: a lead-in slower than
//!   `min_speed` must stay possible when no beat comes early enough;
//! - with [`PaceParams::lead_skips`], leading feature points may be left to the lead-in:
//!   the first matched point is then the one whose time suits the first beat, and the
//!   target plays into it at its own pace. Without it a song whose first beat comes after
//!   an intro slowed the target's first steps over the whole intro (a BPM grid starting at
//!   8 s onto the walk 02_01: 0.07x for 7.5 s, 40 % of a 20 s output). Only points the
//!   output shows in the intro, more than one beat interval before the first beat, may be
//!   left out (at no cost: there is no beat for them); a point shown later is a key
//!   moment the first beats should take, and one not shown at all would cut the target's
//!   start. (Letting those go at `skip_weight` each, as interior points do, made the two
//!   sampling rates of one target enter it a beat apart after a first beat 0.1 s in:
//!   `resample_stability`'s pairs agreeing throughout fell from 30 to 26-27 of 40.) The
//!   lead-in then also pays for nearness to `min_speed` like any segment. Only for a
//!   target that goes on past the output's end (looped, or long enough): a short one
//!   would spend its key moments in the intro and hold its last pose through the music;
//! - with an output end `E` (the output must cover the source), trailing feature points
//!   may be left unmatched (they fall after the music), each one that would still show
//!   before `E` at the target's own speed costing `drop_weight`;
//! - an interior feature point may be left unmatched too, at `skip_weight` each and at
//!   most `max_skip` in a row: the time map then passes it at the pace of its segment.
//!   Points are not all equally firm: CMU 131_01 has one 12 frames after its neighbour
//!   among steps of 18-25, which no beat interval of a 90 BPM source can take inside the
//!   speed bounds. Without the skip the matching had to stop there and leave the rest of
//!   the walk unmatched (8 of 46 points matched, a 0.16x lead-in to push the matched
//!   stretch as late as possible). Its weight equals a dropped point's: a step that shows
//!   off its beat, whether inside or after the matched stretch.
//!
//! Speeds outside `[min_speed, max_speed]` are not allowed. When no assignment keeps every
//! segment inside, the bounds are widened by a factor of 1.25 at a time until one does,
//! and the result says so ([`Paced::widened`]).
//!
//! The table: state `(j, b, a)` = point `j` on beat `b` with point `j - 1` on beat `a`,
//! the previous speed being part of the state because the change term needs it. Only the
//! beats `a` that keep the speed inside the bounds are visited (found by binary search),
//! so the work is `O(N M k^2)` for `k` admissible predecessors per cell, a handful in
//! practice.

use crate::dp::check;
use crate::error::{MatchError, Sequence};

/// Parameters of [`match_points_paced`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaceParams {
    /// Slowest allowed playback speed (target frames per output frame).
    pub min_speed: f64,
    /// Fastest allowed playback speed.
    pub max_speed: f64,
    /// Weight of `ln(s)^2` per segment.
    pub speed_weight: f64,
    /// Weight of the squared change of `ln s` between neighbouring segments.
    pub change_weight: f64,
    /// Weight of the cost of a speed near a bound (module doc).
    pub bound_weight: f64,
    /// Cost of each trailing feature point left unmatched that would show before the
    /// output end.
    pub drop_weight: f64,
    /// Cost of each interior feature point left unmatched.
    pub skip_weight: f64,
    /// Most interior points left unmatched in a row (0: every point up to the last
    /// matched one is matched, as before skipping existed).
    pub max_skip: usize,
    /// The output's last frame (on the beats' axis): when set, trailing points may go
    /// unmatched; when `None` the last point is matched.
    pub output_end: Option<usize>,
    /// Whether leading points may go unmatched, left to the lead-in (module doc); when
    /// `false` the first point is matched.
    pub lead_skips: bool,
}

impl Default for PaceParams {
    /// Speeds in `[0.67, 1.5]`, unit weights, a dropped or skipped point costs 10, at
    /// most 2 skipped in a row, the first and the last point matched.
    fn default() -> Self {
        Self {
            min_speed: 0.67,
            max_speed: 1.5,
            speed_weight: 1.0,
            change_weight: 1.0,
            bound_weight: 1.0,
            drop_weight: 10.0,
            skip_weight: 10.0,
            max_skip: 2,
            output_end: None,
            lead_skips: false,
        }
    }
}

impl PaceParams {
    /// Checks the bounds and weights (finite, `0 < min_speed <= 1 <= max_speed`, weights
    /// `>= 0`) and returns the [`ValidPaceParams`] that [`match_points_paced`] takes.
    ///
    /// The workspace's convention (onbeat-params' `ParamGuard`) but without `check_ref`:
    /// the fields are public (plain data that the tests build with struct update syntax),
    /// so the checked form is a copy, not a view.
    pub fn check(self) -> Result<ValidPaceParams, MatchError> {
        let ok = self.min_speed.is_finite()
            && self.max_speed.is_finite()
            && self.min_speed > 0.0
            && self.min_speed <= 1.0
            && self.max_speed >= 1.0;
        if !ok {
            return Err(MatchError::BadSpeedRange {
                min: self.min_speed,
                max: self.max_speed,
            });
        }
        for (name, w) in [
            ("speed", self.speed_weight),
            ("change", self.change_weight),
            ("bound", self.bound_weight),
            ("drop", self.drop_weight),
            ("skip", self.skip_weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(MatchError::BadWeight { name, value: w });
            }
        }
        Ok(ValidPaceParams(self))
    }
}

/// [`PaceParams`] that passed [`PaceParams::check`] (read through `Deref`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidPaceParams(PaceParams);

impl std::ops::Deref for ValidPaceParams {
    type Target = PaceParams;
    fn deref(&self) -> &PaceParams {
        &self.0
    }
}

/// The result of [`match_points_paced`].
#[derive(Debug, Clone, PartialEq)]
pub struct Paced {
    /// `(feature point, beat)` pairs, in order; the points left out are trailing ones
    /// (after the music), skipped interior ones and, with [`PaceParams::lead_skips`],
    /// leading ones (left to the lead-in; else the first point is always matched).
    pub pairs: Vec<(usize, usize)>,
    /// The total cost of the assignment.
    pub cost: f64,
    /// The speed bounds actually used (wider than asked when [`Paced::widened`]).
    pub min_speed: f64,
    pub max_speed: f64,
    /// Whether the bounds had to be widened to find an assignment.
    pub widened: bool,
}

/// Cost of one segment's speed.
fn speed_cost(p: &PaceParams, s: f64) -> f64 {
    let l = s.ln();
    let rush = if s > 1.0 { 2.0 } else { 1.0 };
    p.speed_weight * rush * l * l
}

/// Cost of a segment's speed near the bounds (module doc): continuous up to the bound,
/// where it reaches 100 x `bound_weight`.
fn bound_cost(p: &PaceParams, s: f64) -> f64 {
    let l = s.ln();
    let bound = if l > 0.0 {
        p.max_speed.ln()
    } else {
        p.min_speed.ln()
    };
    if l == 0.0 || bound == 0.0 {
        return 0.0;
    }
    let r2 = (l / bound).powi(2).min(1.0);
    p.bound_weight * r2 * r2 / (1.0 - r2).max(0.01)
}

/// Cost of one segment at speed `s` (inside the bounds): its speed and its nearness to
/// a bound.
fn segment_cost(p: &PaceParams, s: f64) -> f64 {
    speed_cost(p, s) + bound_cost(p, s)
}

fn change_cost(p: &PaceParams, a: f64, b: f64) -> f64 {
    let d = b.ln() - a.ln();
    p.change_weight * d * d
}

fn lead_cost(u0: usize, v0: usize, spacing: f64) -> f64 {
    let d = (u0 as f64 - v0 as f64) / spacing;
    d * d
}

/// Playback speed of the lead-in (output frames `0..u0` showing target frames `0..v0`):
/// its own speed when the first beat is not later than the first point, else `v0 / u0`.
/// Below `min_speed` the pipeline's time map waits on the first pose and then plays at
/// `min_speed` instead; the speed still prices that lead-in, the longer the wait the
/// dearer. A point on frame 0 counts as one frame, so the cost of a lead-in that holds
/// stays finite.
fn lead_in_speed(u0: usize, v0: usize) -> f64 {
    if u0 > v0 {
        v0.max(1) as f64 / u0 as f64
    } else {
        1.0
    }
}

/// The first pair's cost: the shift of the start plus the lead-in's speed. With
/// [`PaceParams::lead_skips`] the lead-in is a segment like the others, its nearness to a
/// bound costing too: the first point can take an earlier beat or, after an intro, a
/// later step the first beat, so a lead-in slower than `min_speed` is as unwanted as any
/// other segment (without lead skips it must stay cheap enough when no beat comes early
/// enough for the first point).
fn first_cost(p: &PaceParams, u0: usize, v0: usize, spacing: f64) -> f64 {
    let s = lead_in_speed(u0, v0);
    let speed = if p.lead_skips {
        segment_cost(p, s)
    } else {
        speed_cost(p, s)
    };
    lead_cost(u0, v0, spacing) + speed
}

/// The output frame before which a leading point is in the intro: one beat interval
/// before the first beat (a point shown later is a step the first beat should take).
fn intro_end(beats: &[usize]) -> f64 {
    match beats {
        [] => 0.0,
        [b0] => *b0 as f64,
        [b0, b1, ..] => 2.0 * *b0 as f64 - *b1 as f64,
    }
}

/// Cost of leaving points `..j` unmatched when point `j` is the first matched one, on the
/// beat at output frame `u`: nothing when the output shows each of them before
/// [`intro_end`] (`intro`), in the intro; infinite when it shows one later (a key moment
/// the first beats should take) or not at all (the output would start after it), and
/// without [`PaceParams::lead_skips`]. The lead-in shows target frame `w < v_j` at
/// `u - (v_j - w)` when the target plays into its first pair at its own speed
/// (`u <= v_j`) and at `w u / v_j` when the lead-in slows.
fn lead_skip_cost(p: &PaceParams, points: &[usize], j: usize, u: usize, intro: f64) -> f64 {
    if j == 0 {
        return 0.0;
    }
    let (v, u) = (points[j] as f64, u as f64);
    let shown_at = |w: f64| if u <= v { u - (v - w) } else { w * u / v };
    let in_intro = |&w: &usize| {
        let t = shown_at(w as f64);
        (0.0..intro).contains(&t)
    };
    if p.lead_skips && points[..j].iter().all(in_intro) {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Cost of leaving points `j..` unmatched when point `j - 1` sits on beat `u`: those that
/// would show before the output end at the target's own speed.
fn drop_cost(p: &PaceParams, points: &[usize], j: usize, u: usize) -> f64 {
    match p.output_end {
        None if j < points.len() => f64::INFINITY,
        None => 0.0,
        Some(end) => {
            let v = points[j - 1];
            let shown = points[j..]
                .iter()
                .take_while(|&&w| u + (w - v) <= end)
                .count();
            p.drop_weight * shown as f64
        }
    }
}

/// The total cost [`match_points_paced`] minimises, for a given assignment (a
/// subsequence of `points`, starting with the first unless [`PaceParams::lead_skips`],
/// paired with increasing `beats`, which say where the intro ends). Speeds outside the
/// bounds, more than `max_skip` interior points skipped in a row or a pair whose point is
/// not in `points` cost infinity.
pub fn paced_cost(
    pairs: &[(usize, usize)],
    points: &[usize],
    beats: &[usize],
    p: &PaceParams,
) -> f64 {
    let index: Option<Vec<usize>> = pairs
        .iter()
        .map(|&(v, _)| points.binary_search(&v).ok())
        .collect();
    let Some(index) = index else {
        return f64::INFINITY;
    };
    let Some(&first) = index.first() else {
        return f64::INFINITY;
    };
    let spacing = spacing(points);
    let mut cost = first_cost(p, pairs[0].1, pairs[0].0, spacing)
        + lead_skip_cost(p, points, first, pairs[0].1, intro_end(beats));
    let mut prev = Some(lead_in_speed(pairs[0].1, pairs[0].0));
    for (w, i) in pairs.windows(2).zip(index.windows(2)) {
        let s = (w[1].0 - w[0].0) as f64 / (w[1].1 - w[0].1) as f64;
        let skipped = i[1] - i[0] - 1;
        if !(p.min_speed - 1e-12..=p.max_speed + 1e-12).contains(&s) || skipped > p.max_skip {
            return f64::INFINITY;
        }
        cost += segment_cost(p, s) + p.skip_weight * skipped as f64;
        if let Some(a) = prev {
            cost += change_cost(p, a, s);
        }
        prev = Some(s);
    }
    let last = pairs[pairs.len() - 1];
    cost + drop_cost(p, points, index[index.len() - 1] + 1, last.1)
}

/// Mean spacing of the feature points (1 frame for a single point).
fn spacing(points: &[usize]) -> f64 {
    if points.len() < 2 {
        1.0
    } else {
        ((points[points.len() - 1] - points[0]) as f64 / (points.len() - 1) as f64).max(1.0)
    }
}

/// One cell of the table: point `j` on beat `b`, the previous matched point `i` on beat
/// `a`.
#[derive(Debug, Clone, Copy)]
struct Cell {
    /// Index of the previous matched point (`usize::MAX` for the first point).
    i: usize,
    /// Beat index of the previous matched point (`usize::MAX` for the first point).
    a: usize,
    /// Speed of the segment ending here (the lead-in's for the first point).
    speed: f64,
    cost: f64,
    /// Index of the predecessor in the cell list of point `i` on beat `a`.
    back: usize,
}

/// Matches feature points to beats in order, one beat each, at a natural pace (module
/// doc). `beats` and `points` must be strictly increasing and non-empty. With
/// `params.output_end` unset every point is matched (so `M >= N` is needed); with it set
/// a prefix of the points (at least one) is.
pub fn match_points_paced(
    beats: &[usize],
    points: &[usize],
    params: &ValidPaceParams,
) -> Result<Paced, MatchError> {
    check(beats, Sequence::Beats)?;
    check(points, Sequence::FeaturePoints)?;
    if params.output_end.is_none() && beats.len() < points.len() {
        return Err(MatchError::TooFewBeats {
            beats: beats.len(),
            points: points.len(),
        });
    }
    let mut p: PaceParams = **params;
    let mut widened = false;
    // Widening stops once the bounds admit every speed the beats can give (one frame per
    // beat interval at least, the whole target at most).
    let fastest = (points[points.len() - 1] - points[0]).max(1) as f64;
    loop {
        if let Some((pairs, cost)) = solve(beats, points, &p) {
            return Ok(Paced {
                pairs,
                cost,
                min_speed: p.min_speed,
                max_speed: p.max_speed,
                widened,
            });
        }
        if p.max_speed > fastest && p.min_speed < 1.0 / (beats[beats.len() - 1] as f64 + 1.0) {
            // Only reachable when every point must be matched and there are too few beats,
            // which is checked above; kept as a guard against an endless loop.
            return Err(MatchError::TooFewBeats {
                beats: beats.len(),
                points: points.len(),
            });
        }
        p.min_speed /= 1.25;
        p.max_speed *= 1.25;
        widened = true;
    }
}

/// The DP at fixed bounds; `None` when no assignment stays inside them.
fn solve(beats: &[usize], points: &[usize], p: &PaceParams) -> Option<(Vec<(usize, usize)>, f64)> {
    let (m, n) = (beats.len(), points.len());
    let spacing = spacing(points);
    // The state of point j as the first matched one, on beat b (the leading points left
    // to the lead-in), if allowed.
    let intro = intro_end(beats);
    let entry = |j: usize, b: usize| {
        let cost = first_cost(p, beats[b], points[j], spacing)
            + lead_skip_cost(p, points, j, beats[b], intro);
        cost.is_finite().then(|| Cell {
            i: usize::MAX,
            a: usize::MAX,
            speed: lead_in_speed(beats[b], points[j]),
            cost,
            back: 0,
        })
    };
    // cells[j][b]: the states with point j on beat b.
    let mut cells: Vec<Vec<Vec<Cell>>> = Vec::with_capacity(n);
    cells.push((0..m).map(|b| entry(0, b).into_iter().collect()).collect());
    for j in 1..n {
        let mut row: Vec<Vec<Cell>> = (0..m).map(|b| entry(j, b).into_iter().collect()).collect();
        // The previous matched point: j - 1, or an earlier one with the points between
        // skipped.
        let first = j.saturating_sub(p.max_skip + 1);
        for i in first..j {
            let skipped = (j - i - 1) as f64 * p.skip_weight;
            let dv = (points[j] - points[i]) as f64;
            for (b, slot) in row.iter_mut().enumerate() {
                // Beats a < b with min <= dv / (u_b - u_a) <= max, i.e.
                // u_b - dv / min <= u_a <= u_b - dv / max.
                let ub = beats[b] as f64;
                let lo = ub - dv / p.min_speed - 1e-9;
                let hi = ub - dv / p.max_speed + 1e-9;
                let start = beats[..b].partition_point(|&u| (u as f64) < lo);
                let end = beats[..b].partition_point(|&u| (u as f64) <= hi);
                for a in start..end {
                    let prev = &cells[i][a];
                    let s = dv / (beats[b] - beats[a]) as f64;
                    let own = segment_cost(p, s) + skipped;
                    let best = prev
                        .iter()
                        .enumerate()
                        .map(|(k, c)| (k, c.cost + own + change_cost(p, c.speed, s)))
                        .min_by(|x, y| x.1.total_cmp(&y.1));
                    if let Some((k, cost)) = best {
                        slot.push(Cell {
                            i,
                            a,
                            speed: s,
                            cost,
                            back: k,
                        });
                    }
                }
            }
        }
        cells.push(row);
    }
    // The end: point j (the last one, or any when an output end is set) on beat b, plus
    // the cost of the points after it left out.
    let mut best: Option<(usize, usize, usize, f64)> = None;
    for (j, row) in cells.iter().enumerate() {
        for (b, list) in row.iter().enumerate() {
            let drop = drop_cost(p, points, j + 1, beats[b]);
            if !drop.is_finite() {
                continue;
            }
            for (k, c) in list.iter().enumerate() {
                let total = c.cost + drop;
                if best.is_none_or(|x| total < x.3) {
                    best = Some((j, b, k, total));
                }
            }
        }
    }
    let (mut j, mut b, mut k, cost) = best?;
    let mut pairs = Vec::new();
    loop {
        pairs.push((points[j], beats[b]));
        let c = cells[j][b][k];
        if c.i == usize::MAX {
            break;
        }
        (j, b, k) = (c.i, c.a, c.back);
    }
    pairs.reverse();
    Some((pairs, cost))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_skips_a_beat_rather_than_rushing() {
        // Steps every 20 frames, beats every 12: one step per beat would play at 1.67x;
        // the paced match takes every other beat (0.83x) instead.
        let beats: Vec<usize> = (0..20).map(|k| 12 * k).collect();
        let points: Vec<usize> = (0..6).map(|k| 20 * k).collect();
        let paced =
            match_points_paced(&beats, &points, &PaceParams::default().check().unwrap()).unwrap();
        assert!(!paced.widened);
        for w in paced.pairs.windows(2) {
            let s = (w[1].0 - w[0].0) as f64 / (w[1].1 - w[0].1) as f64;
            assert!((s - 20.0 / 24.0).abs() < 1e-12, "{:?}", paced.pairs);
        }
        let paper = crate::match_points(&beats, &points).unwrap();
        let fastest = paper
            .windows(2)
            .map(|w| (w[1].0 - w[0].0) as f64 / (w[1].1 - w[0].1) as f64)
            .fold(0.0, f64::max);
        assert!(fastest > 1.5, "{paper:?}");
    }

    #[test]
    fn bounds_are_widened_only_when_nothing_fits() {
        // Two points 10 frames apart, beats 40 apart: speed 0.25 at best.
        let paced = match_points_paced(
            &[0, 40, 80],
            &[0, 10],
            &PaceParams::default().check().unwrap(),
        )
        .unwrap();
        assert!(paced.widened && paced.min_speed <= 0.25);
        assert_eq!(paced.pairs, vec![(0, 0), (10, 40)]);
    }

    #[test]
    fn trailing_points_after_the_end_are_dropped() {
        let beats: Vec<usize> = (0..5).map(|k| 10 * k).collect();
        let points: Vec<usize> = (0..10).map(|k| 10 * k).collect();
        let p = PaceParams {
            output_end: Some(45),
            ..PaceParams::default()
        };
        let paced = match_points_paced(&beats, &points, &p.check().unwrap()).unwrap();
        assert_eq!(paced.pairs.len(), 5);
        assert!(paced.pairs.iter().all(|&(v, u)| v == u));
        assert!(
            match_points_paced(&beats, &points, &PaceParams::default().check().unwrap()).is_err(),
            "all points must be matched without an output end"
        );
    }

    #[test]
    fn a_point_no_beat_interval_can_take_is_skipped_not_the_rest_of_the_walk() {
        // Steps every 20 frames with one extra point 8 frames after the fourth step, beats
        // every 20 frames: the 8-frame segment would need 0.4x. Skipped, the walk goes on
        // being matched to the end of the output; without skipping the matching stops
        // at that point and drops every step after it.
        let beats: Vec<usize> = (0..12).map(|k| 20 * k).collect();
        let mut points: Vec<usize> = (0..10).map(|k| 20 * k).collect();
        points.insert(4, 68);
        let p = PaceParams {
            output_end: Some(220),
            ..PaceParams::default()
        };
        let paced = match_points_paced(&beats, &points, &p.check().unwrap()).unwrap();
        assert!(!paced.widened);
        assert_eq!(paced.pairs.len(), 10, "{:?}", paced.pairs);
        assert!(paced.pairs.iter().all(|&(v, u)| v == u && v != 68));
        let strict = PaceParams { max_skip: 0, ..p };
        let stopped = match_points_paced(&beats, &points, &strict.check().unwrap()).unwrap();
        assert_eq!(stopped.pairs.last().unwrap().0, 60, "{:?}", stopped.pairs);
        assert!(
            stopped.cost > paced.cost + 10.0,
            "{} vs {}",
            stopped.cost,
            paced.cost
        );
    }

    #[test]
    fn nearness_to_a_bound_costs_more_and_more_without_a_jump() {
        let p = PaceParams::default();
        assert_eq!(bound_cost(&p, 1.0), 0.0);
        assert!(bound_cost(&p, 1.2) < 0.1, "{}", bound_cost(&p, 1.2));
        for (inside, bound) in [(1.2, p.max_speed), (0.8, p.min_speed)] {
            let n = 100_000;
            let steps: Vec<f64> = (0..=n)
                .map(|k| inside + (bound - inside) * k as f64 / n as f64)
                .map(|s| bound_cost(&p, s))
                .collect();
            assert!(steps.windows(2).all(|w| w[1] >= w[0]));
            // No jump between speeds 3e-6 apart, and far above a skipped point's cost
            // at the bound.
            let jump = steps.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            assert!(jump < 1.0, "{jump}");
            assert!(steps[n] >= 10.0 * p.skip_weight, "{}", steps[n]);
            assert!(steps[n].is_finite());
        }
        let off = PaceParams {
            bound_weight: 0.0,
            ..p
        };
        assert_eq!(bound_cost(&off, 1.49), 0.0);
    }

    #[test]
    fn a_slow_lead_in_costs_its_speed_and_its_change() {
        // One step at the target's own speed after a lead-in that plays the first 2
        // frames over 40 output frames (0.05x): dearer than the shift of the start alone
        // by the lead-in's speed cost and the change from 0.05x to 1x.
        let points = [2, 32];
        let p = PaceParams::default();
        let got = paced_cost(&[(2, 40), (32, 70)], &points, &[40, 70], &p);
        let shift = lead_cost(40, 2, 30.0);
        let l = (0.05f64).ln();
        assert!((got - (shift + 2.0 * l * l)).abs() < 1e-9, "{got}");
        // A first beat no later than the first point: a lead-in at the target's own speed.
        let early = paced_cost(&[(32, 30), (62, 60)], &[32, 62], &[30, 60], &p);
        assert!((early - lead_cost(30, 32, 30.0)).abs() < 1e-12, "{early}");
    }

    #[test]
    fn a_late_first_beat_is_met_at_the_targets_own_pace_when_points_may_lead() {
        // Steps every 20 frames from frame 10; beats every 20 frames from frame 240 (an
        // intro of 8 s at 30 fps) up to the output's end at 600.
        let points: Vec<usize> = (0..40).map(|k| 10 + 20 * k).collect();
        let beats: Vec<usize> = (0..19).map(|k| 240 + 20 * k).collect();
        let base = PaceParams {
            output_end: Some(600),
            ..PaceParams::default()
        };
        let forced = match_points_paced(&beats, &points, &base.check().unwrap()).unwrap();
        assert_eq!(
            forced.pairs[0],
            (10, 240),
            "the first point waits for the first beat"
        );
        let free = PaceParams {
            lead_skips: true,
            ..base
        };
        let led = match_points_paced(&beats, &points, &free.check().unwrap()).unwrap();
        // The first beat takes the step the target reaches at its own pace (frame 230
        // or 250, 10 frames off), and every beat after it a step of its own.
        let (v0, u0) = led.pairs[0];
        assert_eq!(u0, 240);
        assert!(v0.abs_diff(u0) <= 10, "{:?}", led.pairs);
        assert_eq!(led.pairs.len(), beats.len());
        assert!(led.cost < forced.cost);
        // Points may be left out only in the intro, which ends a beat interval before
        // the first beat (frame 220): entering at point 12 (frame 250) on the first beat
        // would show point 11 (frame 230) at 220, unmatched.
        let intro = intro_end(&beats);
        assert_eq!(intro, 220.0);
        assert_eq!(lead_skip_cost(&free, &points, 11, 240, intro), 0.0);
        assert!(lead_skip_cost(&free, &points, 12, 240, intro).is_infinite());
        assert!(lead_skip_cost(&base, &points, 11, 240, intro).is_infinite());
        // Entering at point 2 (frame 50) on a beat at frame 100 would cut the first 30
        // frames: point 0 (frame 10) would never be shown.
        assert!(lead_skip_cost(&free, &points, 2, 20, 80.0).is_infinite());
        assert_eq!(lead_skip_cost(&free, &points, 2, 60, 80.0), 0.0);
        // Without lead skips a first pair that is not the first point is refused.
        assert!(paced_cost(&led.pairs, &points, &beats, &base).is_infinite());
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = PaceParams {
            min_speed: 1.2,
            ..PaceParams::default()
        };
        let e = p.check().unwrap_err().to_string();
        assert!(e.contains("speed"), "{e}");
        let p = PaceParams {
            change_weight: f64::NAN,
            ..PaceParams::default()
        };
        assert!(p.check().is_err());
    }
}
