//! Continuing a beat sequence past its end, for sources shorter than the target.

/// Extend `beats` at its end by `period` frames per beat until it has `needed` beats.
///
/// The new beats are `last + round(k * period)` for `k = 1, 2, ...` (computed from the last
/// beat rather than added one by one, so rounding does not accumulate into drift). With no
/// beats at all the sequence starts at frame 0. A sequence that already has `needed` beats
/// is returned unchanged. A period that is not finite or below one frame would produce
/// repeated frames, so it is raised to one frame: the result is always strictly
/// increasing when the input is.
pub fn extend_beats(beats: &[usize], period: f64, needed: usize) -> Vec<usize> {
    let mut out = beats.to_vec();
    if out.len() >= needed {
        return out;
    }
    let period = if period.is_finite() && period >= 1.0 {
        period
    } else {
        1.0
    };
    let (start, mut k) = match out.last() {
        Some(&last) => (last, 1usize),
        None => {
            out.push(0);
            (0, 1)
        }
    };
    while out.len() < needed {
        let next = start.saturating_add((k as f64 * period).round() as usize);
        out.push(next);
        k += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extends_by_period_without_drift() {
        let out = extend_beats(&[3, 18], 15.4, 7);
        assert_eq!(out.len(), 7);
        assert_eq!(&out[..2], &[3, 18]);
        // The k-th new beat is round(k * period) after the last given one.
        for (k, &b) in out[2..].iter().enumerate() {
            let expect = 18 + ((k + 1) as f64 * 15.4).round() as usize;
            assert_eq!(b, expect);
        }
    }

    #[test]
    fn long_enough_is_unchanged_and_bad_period_stays_increasing() {
        assert_eq!(extend_beats(&[1, 2, 3], 10.0, 2), vec![1, 2, 3]);
        let out = extend_beats(&[5], f64::NAN, 4);
        assert_eq!(out, vec![5, 6, 7, 8]);
        let out = extend_beats(&[], 10.0, 3);
        assert_eq!(out, vec![0, 10, 20]);
    }
}
