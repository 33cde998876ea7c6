//! Prints how long the matching takes for growing inputs (O(M N) time).
//!
//! Run: `cargo run --release -p onbeat-matching --example matching_timing`

use std::time::Instant;

use onbeat_matching::match_points;

fn main() {
    println!("{:>8} {:>8} {:>12}", "beats M", "points N", "time (ms)");
    for (m, n) in [(100, 80), (1_000, 800), (4_000, 3_000), (10_000, 8_000)] {
        // Beats every 15 frames, points every 18.5 frames: a realistic mismatch of tempo.
        let beats: Vec<usize> = (0..m).map(|k| 15 * k).collect();
        let points: Vec<usize> = (0..n).map(|k| (18.5 * k as f64) as usize).collect();
        let reps = if m <= 1_000 { 20 } else { 1 };
        let start = Instant::now();
        let mut pairs = 0;
        for _ in 0..reps {
            match match_points(&beats, &points) {
                Ok(p) => pairs = p.len(),
                Err(e) => {
                    eprintln!("{e}");
                    return;
                }
            }
        }
        let ms = start.elapsed().as_secs_f64() * 1e3 / reps as f64;
        println!("{m:>8} {n:>8} {ms:>12.3}  ({pairs} pairs)");
    }
}
