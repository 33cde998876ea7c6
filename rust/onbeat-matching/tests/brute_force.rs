//! The dynamic program against exhaustive search on small seeded random cases.

use onbeat_matching::{extend_beats, match_cost, match_points, MatchError, Sequence};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Least cost over every strictly increasing choice of `points.len()` beats.
fn brute_force(beats: &[usize], points: &[usize]) -> u128 {
    fn go(beats: &[usize], points: &[usize], from: usize, j: usize, acc: u128, best: &mut u128) {
        if j == points.len() {
            *best = (*best).min(acc);
            return;
        }
        for i in from..beats.len() {
            if beats.len() - i < points.len() - j {
                break;
            }
            let d = beats[i].abs_diff(points[j]) as u128;
            go(beats, points, i + 1, j + 1, acc + d * d, best);
        }
    }
    let mut best = u128::MAX;
    go(beats, points, 0, 0, 0, &mut best);
    best
}

fn sorted_distinct(rng: &mut ChaCha8Rng, count: usize, range: usize) -> Vec<usize> {
    let mut v: Vec<usize> = Vec::with_capacity(count);
    while v.len() < count {
        let x = rng.random_range(0..range);
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v.sort_unstable();
    v
}

#[test]
fn dp_equals_brute_force_on_random_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(2011);
    for case in 0..2000 {
        let m = rng.random_range(1..=9);
        let n = rng.random_range(1..=m);
        let beats = sorted_distinct(&mut rng, m, 80);
        let points = sorted_distinct(&mut rng, n, 80);
        let pairs = match_points(&beats, &points).unwrap();

        // One pair per point, each point in order, beats distinct and increasing.
        assert_eq!(pairs.len(), n, "case {case}");
        for (k, &(v, u)) in pairs.iter().enumerate() {
            assert_eq!(v, points[k], "case {case}");
            assert!(beats.contains(&u), "case {case}: {u} is not a beat");
        }
        for w in pairs.windows(2) {
            assert!(
                w[1].1 > w[0].1,
                "case {case}: beats not increasing {pairs:?}"
            );
        }
        assert_eq!(
            match_cost(&pairs),
            brute_force(&beats, &points),
            "case {case}: beats {beats:?} points {points:?} got {pairs:?}"
        );
    }
}

#[test]
fn equal_counts_are_matched_one_to_one_in_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..100 {
        let n = rng.random_range(1..=12);
        let beats = sorted_distinct(&mut rng, n, 300);
        let points = sorted_distinct(&mut rng, n, 300);
        let pairs = match_points(&beats, &points).unwrap();
        let expect: Vec<_> = points.iter().copied().zip(beats.iter().copied()).collect();
        assert_eq!(pairs, expect);
    }
}

#[test]
fn too_few_beats_is_an_error_that_points_to_extend_beats() {
    let err = match_points(&[10, 20], &[5, 15, 25]).unwrap_err();
    assert_eq!(
        err,
        MatchError::TooFewBeats {
            beats: 2,
            points: 3
        }
    );
    let msg = err.to_string();
    assert!(msg.contains("--extend-beats"), "{msg}");
    assert!(msg.contains('2') && msg.contains('3'), "{msg}");

    // The remedy works: extended beats can be matched.
    let beats = extend_beats(&[10, 20], 10.0, 3);
    assert_eq!(beats, vec![10, 20, 30]);
    assert_eq!(match_points(&beats, &[5, 15, 25]).unwrap().len(), 3);
}

#[test]
fn empty_and_unsorted_inputs_are_errors() {
    assert_eq!(
        match_points(&[], &[1]).unwrap_err(),
        MatchError::Empty(Sequence::Beats)
    );
    assert_eq!(
        match_points(&[1], &[]).unwrap_err(),
        MatchError::Empty(Sequence::FeaturePoints)
    );
    let err = match_points(&[1, 5, 3], &[2]).unwrap_err();
    assert_eq!(
        err,
        MatchError::NotIncreasing {
            which: Sequence::Beats,
            index: 2,
            prev: 5,
            value: 3
        }
    );
    assert!(err.to_string().contains("entry 2 (3)"), "{err}");
    // A repeated frame is as ambiguous as a reversed one.
    assert!(matches!(
        match_points(&[1, 2, 3], &[4, 4]).unwrap_err(),
        MatchError::NotIncreasing {
            which: Sequence::FeaturePoints,
            ..
        }
    ));
}

#[test]
fn large_inputs_run_in_the_band() {
    // 3000 beats, 2000 points: a quadratic table, but cheap. The shifted points must map
    // to the beat just before each of them.
    let beats: Vec<usize> = (0..3000).map(|k| k * 10).collect();
    let points: Vec<usize> = (0..2000).map(|k| k * 10 + 3).collect();
    let pairs = match_points(&beats, &points).unwrap();
    for &(v, u) in &pairs {
        assert_eq!(u, v - 3);
    }
}
