//! The dynamic program that assigns feature points to beats.

use crate::error::{MatchError, Sequence};

/// Squared distance between two frames, exact in integers (`u128` cannot overflow for
/// any `usize` frames, nor their sum over any realistic number of points).
fn sq(a: usize, b: usize) -> u128 {
    let d = a.abs_diff(b) as u128;
    d * d
}

/// Total squared distance `sum (v - u)^2` of `(feature point, beat)` pairs.
pub fn match_cost(pairs: &[(usize, usize)]) -> u128 {
    pairs.iter().map(|&(v, u)| sq(v, u)).sum()
}

pub(crate) fn check(seq: &[usize], which: Sequence) -> Result<(), MatchError> {
    if seq.is_empty() {
        return Err(MatchError::Empty(which));
    }
    for (index, w) in seq.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(MatchError::NotIncreasing {
                which,
                index: index + 1,
                prev: w[0],
                value: w[1],
            });
        }
    }
    Ok(())
}

/// Match every feature point to a distinct beat, preserving order, with the least total
/// squared distance.
///
/// `beats` (M frames) and `points` (N frames) must be strictly increasing and non-empty,
/// with `M >= N`. Returns one `(feature point frame, beat frame)` pair per feature point,
/// in order; the beats of consecutive pairs are strictly increasing.
///
/// Cost: only the feasible band `N - (M - i) <= j <= i` of the table is visited, so
/// `O(M (M - N + 1))` time, at most `O(M N)`; memory `O(N)` for the costs (one row of the
/// table is kept) and `M (M - N + 1)` bytes of back-pointers.
/// Ties are broken towards the earlier beat, so the result is deterministic.
pub fn match_points(beats: &[usize], points: &[usize]) -> Result<Vec<(usize, usize)>, MatchError> {
    check(beats, Sequence::Beats)?;
    check(points, Sequence::FeaturePoints)?;
    let (m, n) = (beats.len(), points.len());
    if m < n {
        return Err(MatchError::TooFewBeats {
            beats: m,
            points: n,
        });
    }

    const INF: u128 = u128::MAX;
    // cost[j] = D[i][j]: least cost of matching the first j points to the first i beats.
    let mut cost = vec![INF; n + 1];
    cost[0] = 0;
    // Point j can only be matched among beats i with j <= i and enough beats left for
    // the remaining n - j points: j >= n - (m - i). So row i of the table has at most
    // w = m - n + 1 feasible cells, j in lo(i)..=hi(i).
    let w = m - n + 1;
    let lo = |i: usize| (n + i).saturating_sub(m).max(1);
    // take[(i - 1) * w + (j - lo(i))]: whether D[i][j] matched point j to beat i.
    let mut take = vec![false; m * w];
    for i in 1..=m {
        let u = beats[i - 1];
        let (lo, hi) = (lo(i), i.min(n));
        // Descending j, so cost[j - 1] still holds row i - 1.
        for j in (lo..=hi).rev() {
            let prev = cost[j - 1];
            if prev == INF {
                continue;
            }
            let with = prev + sq(u, points[j - 1]);
            // Strictly less: on a tie keep the earlier beat already in cost[j].
            if with < cost[j] {
                cost[j] = with;
                take[(i - 1) * w + (j - lo)] = true;
            }
        }
    }

    let mut pairs = Vec::with_capacity(n);
    let (mut i, mut j) = (m, n);
    while j > 0 {
        // The band guarantees a path: lo(i) <= j <= i all the way down.
        debug_assert!(lo(i) <= j && j <= i);
        if take[(i - 1) * w + (j - lo(i))] {
            pairs.push((points[j - 1], beats[i - 1]));
            j -= 1;
        }
        i -= 1;
    }
    pairs.reverse();
    Ok(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_lengths_match_in_order() {
        let pairs = match_points(&[10, 20, 30], &[12, 25, 40]).unwrap();
        assert_eq!(pairs, vec![(12, 10), (25, 20), (40, 30)]);
    }

    #[test]
    fn picks_the_nearest_beats() {
        let pairs = match_points(&[0, 10, 20, 30, 40, 50], &[19, 41]).unwrap();
        assert_eq!(pairs, vec![(19, 20), (41, 40)]);
    }
}
