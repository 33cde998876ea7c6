//! How much the matching depends on the rate the target was sampled at: the same retiming
//! with the target at its own rate and at half of it (what the add-on reads of a 120 fps
//! clip imported into a 60 fps scene), on CMU dances onto CMU walks and runs.
//!
//! The analysis runs at 30 fps either way, so the two inputs differ only by the rounding
//! of where things fall (an extremum, a loop point). A matching that changes its chain
//! for that is fragile: the add-on and the CLI would give different retimings of the same
//! clip. Per pair: the matched pairs at each rate, how many of the native rate's pairs the
//! half rate has too (same beat, feature point within 2 analysis frames), and whether the
//! two matchings agree throughout (same count, every pair shared). `tests/test_cli_parity.py`
//! gives the CLI the samples the add-on reads, so that it compares the two front ends on
//! the same data; this measures what is left between the rates.
//!
//! `cargo run --release -p onbeat --example resample_stability`; `VERBOSE=1` also prints,
//! per pair, the feature points found at each rate (how many agree within 2 frames) and
//! the loop points: where the two parted, in the features and the continuation or only in
//! the matching.

use onbeat::{transfer_motions, Motion, Transfer, TransferOptions};
use onbeat_testdata::cmu::{SWEEP_DANCES, SWEEP_WALKS_120};

/// How many of `a`'s pairs `b` has (same beat, feature point within 2 frames: the copies
/// of a loop drift by the rounding of its length).
fn shared(a: &[(usize, usize)], b: &[(usize, usize)]) -> usize {
    a.iter()
        .filter(|&&(v, u)| b.iter().any(|&(w, x)| x == u && v.abs_diff(w) <= 2))
        .count()
}

/// Where two retimings parted: their feature points (how many agree) and loop points.
fn parted(a: &Transfer, b: &Transfer) -> String {
    let points = |t: &Transfer| -> Vec<(usize, usize)> {
        t.features.points.iter().map(|&v| (v, 0)).collect()
    };
    let looped = |t: &Transfer| {
        (
            t.continuation.loop_start.unwrap_or(0.0),
            t.continuation.loop_end.unwrap_or(0.0),
        )
    };
    let (pa, pb) = (points(a), points(b));
    format!(
        "  points {} / {} shared {}; loop {:.3?} / {:.3?}",
        pa.len(),
        pb.len(),
        shared(&pa, &pb),
        looped(a),
        looped(b)
    )
}

fn main() -> Result<(), String> {
    let verbose = std::env::var_os("VERBOSE").is_some();
    let e = |e: onbeat::Error| e.to_string();
    let options = TransferOptions::builder().check().map_err(e)?;
    let (mut pairs, mut agree, mut kept, mut total) = (0, 0, 0, 0);
    for source in SWEEP_DANCES {
        let s = onbeat_testdata::cmu::motion(source)?;
        for target in SWEEP_WALKS_120 {
            let t = onbeat_testdata::cmu::motion(target)?;
            let half: Motion = t.resample(t.fps / 2.0).map_err(|e| e.to_string())?;
            let pair = format!("{source} -> {target}");
            let (a, b) = match (
                transfer_motions(&s, &t, &options),
                transfer_motions(&s, &half, &options),
            ) {
                (Ok(a), Ok(b)) => {
                    if verbose {
                        println!("{}", parted(&a, &b));
                    }
                    (a.matches, b.matches)
                }
                (a, b) => {
                    println!("{pair:34} failed: {:?} / {:?}", a.err(), b.err());
                    continue;
                }
            };
            let same = shared(&a, &b);
            let whole = a.len() == b.len() && same == a.len();
            pairs += 1;
            agree += usize::from(whole);
            kept += same;
            total += a.len();
            println!(
                "{pair:34} {:>3} Hz {:>2} pairs, {:>3} Hz {:>2} pairs, shared {:>2}{}",
                t.fps,
                a.len(),
                half.fps,
                b.len(),
                same,
                if whole { "" } else { "  DIFFERENT" }
            );
        }
    }
    println!(
        "TOTAL {pairs} pairs: the two rates agree throughout on {agree} ({:.0} %); {kept} of \
         {total} native-rate matches ({:.1} %) found at half the rate",
        100.0 * agree as f64 / pairs.max(1) as f64,
        100.0 * kept as f64 / total.max(1) as f64
    );
    Ok(())
}
