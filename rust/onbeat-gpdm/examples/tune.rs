//! Iterations to reach the reference objective for several optimiser settings
//! (development aid): `cargo run --release -p onbeat-gpdm --example tune`.
use onbeat_gpdm::{read_matrix_csv, GpdmParams};

fn main() {
    let y = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("walk");
    for (cycle, memory) in [
        (5, 10),
        (10, 10),
        (25, 10),
        (50, 10),
        (10, 5),
        (10, 20),
        (25, 30),
    ] {
        let m = GpdmParams::new()
            .cycle_iterations(cycle)
            .memory(memory)
            .max_iterations(800)
            .tolerance(0.0)
            .fit(&y)
            .expect("fit");
        let hit = m.model().trace.iter().find(|t| t[2] <= -39284.895);
        println!(
            "cycle {cycle:>3} memory {memory:>3}: reached at {:?}; after 800: {:.1}, {} evaluations",
            hit.map(|t| (t[0], t[1])),
            m.model().objective,
            m.model().evaluations
        );
    }
}
