//! Beat-tracking metrics as mir_eval 0.8 defines them (`mir_eval.beat`): the F-measure
//! with a +-70 ms window and the continuity scores CMLt / AMLt (phase and period
//! thresholds 0.175). No `trim_beats` is applied: callers that want mir_eval's
//! `evaluate()` (which drops beats before 5 s) must drop them first.

/// F-measure of `estimated` against `reference` beats (seconds, sorted): the maximum
/// one-to-one matching within `window` seconds, `2PR / (P + R)`.
pub fn f_measure(reference: &[f64], estimated: &[f64], window: f64) -> f64 {
    if reference.is_empty() || estimated.is_empty() {
        return 0.0;
    }
    let matched = match_events(reference, estimated, window) as f64;
    let p = matched / estimated.len() as f64;
    let r = matched / reference.len() as f64;
    if p + r == 0.0 {
        0.0
    } else {
        2.0 * p * r / (p + r)
    }
}

/// Size of the maximum matching of two sorted event lists within `window`. For events on
/// a line with one window width, greedy matching in time order is maximal (an interval
/// graph), which is what mir_eval's bipartite matching finds.
pub fn match_events(reference: &[f64], estimated: &[f64], window: f64) -> usize {
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < reference.len() && j < estimated.len() {
        let d = estimated[j] - reference[i];
        if d.abs() <= window {
            n += 1;
            i += 1;
            j += 1;
        } else if d < 0.0 {
            j += 1;
        } else {
            i += 1;
        }
    }
    n
}

/// Continuity scores (CMLc, CMLt, AMLc, AMLt), mir_eval's `continuity` with thresholds
/// 0.175.
pub fn continuity(reference: &[f64], estimated: &[f64]) -> (f64, f64, f64, f64) {
    const PHASE: f64 = 0.175;
    const PERIOD: f64 = 0.175;
    if reference.len() < 2 || estimated.len() < 2 {
        return (0.0, 0.0, 0.0, 0.0);
    }
    let mut cont = Vec::new();
    let mut total = Vec::new();
    for refs in variations(reference) {
        let n_ann = refs.len().max(estimated.len());
        let mut used = vec![false; refs.len()];
        let mut success = vec![false; n_ann];
        for m in 0..estimated.len() {
            let (nearest, min_diff) = refs
                .iter()
                .enumerate()
                .map(|(k, r)| (k, (estimated[m] - r).abs()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            if used[nearest] {
                continue;
            }
            let (ref_int, est_int) = if m == 0 || nearest == 0 {
                let ri = if nearest + 1 < refs.len() {
                    refs[nearest + 1] - refs[nearest]
                } else {
                    refs[nearest] - refs[nearest - 1]
                };
                let ei = if m + 1 < estimated.len() {
                    estimated[m + 1] - estimated[m]
                } else {
                    estimated[m] - estimated[m - 1]
                };
                (ri, ei)
            } else {
                (
                    refs[nearest] - refs[nearest - 1],
                    estimated[m] - estimated[m - 1],
                )
            };
            let (phase, period) = if ref_int == 0.0 {
                (
                    if min_diff == 0.0 { 1.0 } else { f64::INFINITY },
                    if est_int == 0.0 { 0.0 } else { f64::INFINITY },
                )
            } else {
                ((min_diff / ref_int).abs(), (1.0 - est_int / ref_int).abs())
            };
            if phase < PHASE && period < PERIOD {
                used[nearest] = true;
                success[m] = true;
            }
        }
        let mut longest = 0;
        let mut run = 0;
        for s in &success {
            run = if *s { run + 1 } else { 0 };
            longest = longest.max(run);
        }
        cont.push(longest as f64 / n_ann as f64);
        total.push(success.iter().filter(|s| **s).count() as f64 / n_ann as f64);
    }
    let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    (cont[0], total[0], max(&cont), max(&total))
}

/// mir_eval's metrical variations: original, off-beat, double, half (odd), half (even).
fn variations(r: &[f64]) -> Vec<Vec<f64>> {
    let mut double = Vec::with_capacity(2 * r.len());
    for i in 0..r.len() {
        double.push(r[i]);
        if i + 1 < r.len() {
            double.push(0.5 * (r[i] + r[i + 1]));
        }
    }
    vec![
        r.to_vec(),
        double.iter().skip(1).step_by(2).cloned().collect(),
        double.clone(),
        r.iter().step_by(2).cloned().collect(),
        r.iter().skip(1).step_by(2).cloned().collect(),
    ]
}

/// The scores of one clip, for reports.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Scores {
    pub f: f64,
    pub cmlt: f64,
    pub amlt: f64,
    /// Mean signed error (estimated - reference) of the matched beats, seconds.
    pub mean_offset: f64,
}

/// F (70 ms), CMLt, AMLt and the mean signed offset of matched beats.
pub fn score(reference: &[f64], estimated: &[f64]) -> Scores {
    let (_, cmlt, _, amlt) = continuity(reference, estimated);
    let mut offs = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < reference.len() && j < estimated.len() {
        let d = estimated[j] - reference[i];
        if d.abs() <= 0.07 {
            offs.push(d);
            i += 1;
            j += 1;
        } else if d < 0.0 {
            j += 1;
        } else {
            i += 1;
        }
    }
    Scores {
        f: f_measure(reference, estimated, 0.07),
        cmlt,
        amlt,
        mean_offset: if offs.is_empty() {
            f64::NAN
        } else {
            offs.iter().sum::<f64>() / offs.len() as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, p: f64, o: f64) -> Vec<f64> {
        (0..n).map(|k| o + k as f64 * p).collect()
    }

    #[test]
    fn perfect_half_and_offbeat_tracks() {
        let r = grid(40, 0.5, 1.0);
        assert_eq!(f_measure(&r, &r, 0.07), 1.0);
        assert_eq!(continuity(&r, &r), (1.0, 1.0, 1.0, 1.0));
        // Half tempo: F = 2 * 1 * 0.5 / 1.5; CML 0, AML 1.
        let half: Vec<f64> = r.iter().step_by(2).cloned().collect();
        assert!((f_measure(&r, &half, 0.07) - 2.0 / 3.0).abs() < 1e-12);
        let (_, cmlt, _, amlt) = continuity(&r, &half);
        assert_eq!(cmlt, 0.0);
        assert!(amlt > 0.99, "{amlt}");
        // Off-beat: F 0, AMLt high.
        let off = grid(39, 0.5, 1.25);
        assert_eq!(f_measure(&r, &off, 0.07), 0.0);
        assert!(continuity(&r, &off).3 > 0.9);
    }

    #[test]
    fn window_is_inclusive_and_matching_one_to_one() {
        let r = vec![1.0, 2.0];
        assert_eq!(match_events(&r, &[1.05, 1.06, 2.07], 0.07), 2);
        assert_eq!(match_events(&r, &[1.1], 0.07), 0);
    }
}
