//! Best-of time per objective+gradient evaluation on the paper's walk, at the PCA start
//! and after 250 training iterations (development aid, robust to a loaded machine):
//! `cargo run --release -p onbeat-gpdm --example evalmin`.
use onbeat_gpdm::init::{centre, pca_latent};
use onbeat_gpdm::objective::{pack, Objective};
use onbeat_gpdm::{read_matrix_csv, DynamicsKernel, GpdmParams, PoseKernel};
use std::time::Instant;

fn best_ms(obj: &mut Objective, z: &[f64]) -> f64 {
    let mut g = vec![0.0; z.len()];
    let mut best = f64::INFINITY;
    for _ in 0..40 {
        let t = Instant::now();
        for _ in 0..25 {
            obj.evaluate(z, Some(&mut g)).expect("eval");
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e3 / 25.0);
    }
    best
}

fn main() {
    let y = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("walk");
    let (yc, _) = centre(&y);
    let x = pca_latent(&yc, 3).expect("pca");
    let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    let mut obj = Objective::new(yc.clone(), 3, 1.0).expect("objective");
    let start = best_ms(&mut obj, &z);
    let m = GpdmParams::new()
        .max_iterations(250)
        .tolerance(0.0)
        .fit(&y)
        .expect("fit");
    let mut z_end = m.latent().as_slice().to_vec();
    z_end.extend_from_slice(&m.model().kernel_pose.to_log());
    z_end.extend_from_slice(&m.model().kernel_dynamics.to_log());
    let end = best_ms(&mut obj, &z_end);
    let mut par = Objective::new(yc, 3, 1.0).expect("objective");
    par.set_parallel(true);
    let two = best_ms(&mut par, &z_end);
    println!("best ms per objective+gradient: start {start:.3}, trained {end:.3}, two threads (trained) {two:.3}");
}
