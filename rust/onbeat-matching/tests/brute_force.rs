//! The dynamic program against exhaustive search on small seeded random cases.

use onbeat_matching::{
    extend_beats, match_cost, match_points, match_points_paced, paced_cost, MatchError, PaceParams,
    Sequence,
};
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

/// Least paced cost over every strictly increasing choice of beats for every
/// subsequence of the points that starts with the first (`paced_cost` prices the skips
/// and the trailing points left out, and refuses what the parameters do not allow).
fn brute_force_paced(beats: &[usize], points: &[usize], p: &PaceParams) -> f64 {
    fn go(
        beats: &[usize],
        points: &[usize],
        p: &PaceParams,
        (next_point, next_beat): (usize, usize),
        chosen: &mut Vec<(usize, usize)>,
        best: &mut f64,
    ) {
        if !chosen.is_empty() {
            *best = best.min(paced_cost(chosen, points, beats, p));
        }
        let candidates = if chosen.is_empty() {
            0..if p.lead_skips { points.len() } else { 1 }
        } else {
            next_point..points.len()
        };
        for j in candidates {
            for i in next_beat..beats.len() {
                chosen.push((points[j], beats[i]));
                go(beats, points, p, (j + 1, i + 1), chosen, best);
                chosen.pop();
            }
        }
    }
    let mut best = f64::INFINITY;
    go(beats, points, p, (0, 0), &mut Vec::new(), &mut best);
    best
}

#[test]
fn paced_dp_equals_brute_force_on_random_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut widened, mut partial, mut skipped, mut led) = (0, 0, 0, 0);
    for case in 0..1500 {
        let m = rng.random_range(1..=8);
        let n = rng.random_range(1..=6);
        let beats = sorted_distinct(&mut rng, m, 60);
        let points = sorted_distinct(&mut rng, n, 60);
        let output_end = rng.random_bool(0.5).then(|| rng.random_range(0..80));
        let params = PaceParams {
            min_speed: rng.random_range(0.3..1.0),
            max_speed: rng.random_range(1.0..3.0),
            change_weight: rng.random_range(0.0..2.0),
            bound_weight: rng.random_range(0.0..2.0),
            skip_weight: rng.random_range(0.0..12.0),
            max_skip: rng.random_range(0..=2),
            output_end,
            lead_skips: rng.random_bool(0.5),
            ..PaceParams::default()
        };
        let Ok(paced) = match_points_paced(&beats, &points, &params.check().unwrap()) else {
            assert!(output_end.is_none() && m < n, "case {case}");
            continue;
        };
        // The result is a valid assignment of a subsequence of the points that starts
        // with the first, at most max_skip skipped in a row, the last one matched
        // without an output end.
        let index: Vec<usize> = paced
            .pairs
            .iter()
            .map(|&(v, u)| {
                assert!(beats.contains(&u), "case {case}");
                points.binary_search(&v).expect("a feature point")
            })
            .collect();
        if params.lead_skips {
            led += usize::from(index[0] > 0);
        } else {
            assert_eq!(index[0], 0, "case {case}");
        }
        assert!(index
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= params.max_skip + 1));
        assert!(paced.pairs.windows(2).all(|w| w[1].1 > w[0].1));
        if output_end.is_none() {
            assert_eq!(index[index.len() - 1], n - 1, "case {case}");
        } else if index[index.len() - 1] < n - 1 {
            partial += 1;
        }
        if index.windows(2).any(|w| w[1] - w[0] > 1) {
            skipped += 1;
        }
        // Optimal at the bounds it used, and those are the asked ones unless nothing fit.
        let used = PaceParams {
            min_speed: paced.min_speed,
            max_speed: paced.max_speed,
            ..params
        };
        let best = brute_force_paced(&beats, &points, &used);
        let got = paced_cost(&paced.pairs, &points, &beats, &used);
        assert!(
            (got - best).abs() <= 1e-9 * best.abs().max(1.0) && (paced.cost - got).abs() < 1e-9,
            "case {case}: beats {beats:?} points {points:?} {params:?}: got {:?} cost {got}, best {best}",
            paced.pairs
        );
        if paced.widened {
            widened += 1;
            assert!(brute_force_paced(&beats, &points, &params).is_infinite());
            let narrower = PaceParams {
                min_speed: paced.min_speed * 1.25,
                max_speed: paced.max_speed / 1.25,
                ..params
            };
            assert!(brute_force_paced(&beats, &points, &narrower).is_infinite());
        }
    }
    assert!(
        widened > 10 && partial > 10 && skipped > 10 && led > 10,
        "{widened} widened, {partial} partial, {skipped} with a skip, {led} led in"
    );
}
