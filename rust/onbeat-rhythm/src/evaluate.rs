//! How well beats found (in a motion or in music) match reference beats: the beat
//! tracking evaluation of mir_eval 0.8 (`mir_eval.beat`): the F-measure (±70 ms by
//! default), at the beat level and allowing the other metrical levels of the reference
//! (double, and half on either phase), the continuity scores CMLt / AMLt (phase and period
//! thresholds 0.175), and the offsets of matched beats. No `trim_beats` is applied:
//! callers that want mir_eval's `evaluate()` (which drops beats before 5 s) must drop
//! them first. Every function takes the estimated beats first, the reference second.
//!
//! Why here and not in a test: `onbeat beats DANCE --music SONG` reports the motion's
//! beats beside the music's with these very figures, and the measurement examples and
//! the regression tests on the dances and on music (onbeat-music sits above this crate)
//! must compute them the same way: one implementation.

/// Greedy one-to-one matching of sorted `est` to sorted `reference` within `tol`
/// (same unit as the times): pairs `(est index, ref index)`. With a tolerance below half
/// the beat interval, as at the beat level, greedy in time order equals the maximum
/// bipartite matching mir_eval computes.
pub fn match_beats(est: &[f64], reference: &[f64], tol: f64) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < est.len() && j < reference.len() {
        let d = est[i] - reference[j];
        if d.abs() <= tol {
            pairs.push((i, j));
            i += 1;
            j += 1;
        } else if d < 0.0 {
            i += 1;
        } else {
            j += 1;
        }
    }
    pairs
}

/// F-measure of `est` against `reference` (seconds) at tolerance `tol` seconds: the
/// harmonic mean of precision and recall of one-to-one matches; 0 when either is empty.
pub fn f_measure(est: &[f64], reference: &[f64], tol: f64) -> f64 {
    if est.is_empty() || reference.is_empty() {
        return 0.0;
    }
    let m = match_beats(est, reference, tol).len() as f64;
    if m == 0.0 {
        return 0.0;
    }
    let p = m / est.len() as f64;
    let r = m / reference.len() as f64;
    2.0 * p * r / (p + r)
}

/// The reference at twice its rate: a beat half-way between each pair.
pub fn doubled(reference: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * reference.len());
    for w in reference.windows(2) {
        out.push(w[0]);
        out.push(0.5 * (w[0] + w[1]));
    }
    if let Some(&last) = reference.last() {
        out.push(last);
    }
    out
}

/// The best F-measure over the reference's metrical levels: itself, doubled, and halved
/// on the odd and on the even beats (the "any metrical level" of beat evaluation, with
/// the levels a tempo octave apart). Returns `(F, level)`, level 1 = the reference's,
/// 2 = est at double its rate, 0.5 = at half.
pub fn f_measure_any_level(est: &[f64], reference: &[f64], tol: f64) -> (f64, f64) {
    let even: Vec<f64> = reference.iter().copied().step_by(2).collect();
    let odd: Vec<f64> = reference.iter().copied().skip(1).step_by(2).collect();
    let variants = [
        (f_measure(est, reference, tol), 1.0),
        (f_measure(est, &doubled(reference), tol), 2.0),
        (f_measure(est, &even, tol), 0.5),
        (f_measure(est, &odd, tol), 0.5),
    ];
    variants
        .into_iter()
        .fold((0.0, 1.0), |best, v| if v.0 > best.0 { v } else { best })
}

/// Signed offsets `est - ref` of the matched beats (seconds), in time order.
pub fn offsets(est: &[f64], reference: &[f64], tol: f64) -> Vec<f64> {
    match_beats(est, reference, tol)
        .into_iter()
        .map(|(i, j)| est[i] - reference[j])
        .collect()
}

/// Continuity scores `(CMLc, CMLt, AMLc, AMLt)` of `est` against `reference`, mir_eval's
/// `continuity` with thresholds 0.175.
pub fn continuity(est: &[f64], reference: &[f64]) -> (f64, f64, f64, f64) {
    const PHASE: f64 = 0.175;
    const PERIOD: f64 = 0.175;
    if reference.len() < 2 || est.len() < 2 {
        return (0.0, 0.0, 0.0, 0.0);
    }
    let mut cont = Vec::new();
    let mut total = Vec::new();
    for refs in variations(reference) {
        let n_ann = refs.len().max(est.len());
        let mut used = vec![false; refs.len()];
        let mut success = vec![false; n_ann];
        for m in 0..est.len() {
            let (nearest, min_diff) = refs
                .iter()
                .enumerate()
                .map(|(k, r)| (k, (est[m] - r).abs()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            if used[nearest] {
                continue;
            }
            let (ref_int, est_int) = if m == 0 || nearest == 0 {
                let ri = if nearest + 1 < refs.len() {
                    refs[nearest + 1] - refs[nearest]
                } else {
                    // mir_eval indexes `nearest - 1` with numpy, which wraps to the last
                    // beat: 0 for a one-beat variation (the half levels of a 2- or 3-beat
                    // reference), handled below as a zero interval.
                    refs[nearest] - refs[(nearest + refs.len() - 1) % refs.len()]
                };
                let ei = if m + 1 < est.len() {
                    est[m + 1] - est[m]
                } else {
                    est[m] - est[m - 1]
                };
                (ri, ei)
            } else {
                (refs[nearest] - refs[nearest - 1], est[m] - est[m - 1])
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
    let double = doubled(r);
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

/// F (70 ms), CMLt, AMLt and the mean signed offset of the matched beats (NaN when none
/// matched) of `est` against `reference`.
pub fn score(est: &[f64], reference: &[f64]) -> Scores {
    let (_, cmlt, _, amlt) = continuity(est, reference);
    let offs = offsets(est, reference, 0.07);
    Scores {
        f: f_measure(est, reference, 0.07),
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

    #[test]
    fn perfect_shifted_and_half_rate() {
        let r: Vec<f64> = (0..20).map(|k| 0.5 * k as f64).collect();
        assert_eq!(f_measure(&r, &r, 0.07), 1.0);
        let late: Vec<f64> = r.iter().map(|t| t + 0.1).collect();
        assert_eq!(f_measure(&late, &r, 0.07), 0.0);
        let half: Vec<f64> = r.iter().copied().skip(1).step_by(2).collect();
        let f = f_measure(&half, &r, 0.07);
        assert!((f - 2.0 * 0.5 / 1.5).abs() < 1e-12, "{f}");
        assert_eq!(f_measure_any_level(&half, &r, 0.07), (1.0, 0.5));
        let dbl = doubled(&r);
        assert_eq!(f_measure_any_level(&dbl, &r, 0.07), (1.0, 2.0));
        assert!(offsets(&r, &r, 0.07).iter().all(|o| *o == 0.0));
    }

    fn grid(n: usize, p: f64, o: f64) -> Vec<f64> {
        (0..n).map(|k| o + k as f64 * p).collect()
    }

    #[test]
    fn continuity_of_perfect_half_and_offbeat_tracks() {
        let r = grid(40, 0.5, 1.0);
        assert_eq!(continuity(&r, &r), (1.0, 1.0, 1.0, 1.0));
        // Half tempo: F = 2 * 1 * 0.5 / 1.5; CML 0, AML 1.
        let half: Vec<f64> = r.iter().step_by(2).cloned().collect();
        assert!((f_measure(&half, &r, 0.07) - 2.0 / 3.0).abs() < 1e-12);
        let (_, cmlt, _, amlt) = continuity(&half, &r);
        assert_eq!(cmlt, 0.0);
        assert!(amlt > 0.99, "{amlt}");
        // Off-beat: F 0, AMLt high.
        let off = grid(39, 0.5, 1.25);
        assert_eq!(f_measure(&off, &r, 0.07), 0.0);
        assert!(continuity(&off, &r).3 > 0.9);
        let s = score(&off, &r);
        assert_eq!(s.f, 0.0);
        assert!(s.mean_offset.is_nan());
    }

    #[test]
    fn window_is_inclusive_and_matching_one_to_one() {
        let r = vec![1.0, 2.0];
        assert_eq!(match_beats(&[1.05, 1.06, 2.07], &r, 0.07).len(), 2);
        assert!(match_beats(&[1.1], &r, 0.07).is_empty());
    }

    #[test]
    fn two_and_three_beat_references_do_not_panic() {
        // Their half-tempo variations have one beat; indexing its "previous" beat panicked.
        for r in [vec![1.0, 1.5], vec![1.0, 1.5, 2.0]] {
            let (cmlc, cmlt, _, amlt) = continuity(&r, &r);
            assert_eq!((cmlc, cmlt, amlt), (1.0, 1.0, 1.0));
            let s = score(&[1.2, 1.7, 2.2], &r);
            assert!(s.amlt <= 1.0 && s.cmlt <= s.amlt, "{s:?}");
        }
    }

    #[test]
    fn score_offsets_are_estimated_minus_reference() {
        let r = grid(20, 0.5, 1.0);
        let late: Vec<f64> = r.iter().map(|t| t + 0.03).collect();
        let s = score(&late, &r);
        assert_eq!(s.f, 1.0);
        assert!((s.mean_offset - 0.03).abs() < 1e-12, "{}", s.mean_offset);
    }
}
