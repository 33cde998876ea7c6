//! How well beats found in a motion match reference beats (the music's): the
//! F-measure of beat tracking evaluation (mir_eval's `beat.f_measure`, ±70 ms by
//! default), at the beat level and allowing the other metrical levels of the
//! reference (double, and half on either phase), and the offsets of matched beats.
//!
//! Why here and not in a test: `onbeat beats DANCE --music SONG` reports the motion's
//! beats beside the music's with these very figures, and the measurement examples and
//! the regression test on the dances must compute them the same way.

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
}
