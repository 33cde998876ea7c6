//! Speed and scale figures for the GPDM trainer (run with `--release`):
//!
//! `cargo run --release -p onbeat-gpdm --example bench [-- N...]`
//!
//! For each N (default 136, 500, 1000, 2000): time per objective+gradient evaluation and its
//! flop count, iterations and seconds to reach the reference code's 100-outer-iteration
//! objective on the paper's walk (-39284.895, N = 136 only), and the final objective
//! under the default stopping rule. Longer training sets are built from the walk cycle
//! by repeating it with a small deterministic perturbation (a longer walk).

use nalgebra::DMatrix;
use onbeat_gpdm::init::{centre, pca_latent};
use onbeat_gpdm::objective::{pack, Objective};
use onbeat_gpdm::{read_matrix_csv, DynamicsKernel, GpdmParams, PoseKernel};
use std::time::Instant;

const REFERENCE_100: f64 = -39284.895;

fn training_set(base: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    let (m, d) = (base.nrows(), base.ncols());
    DMatrix::from_fn(n, d, |i, j| {
        let cycle = i / m;
        let wobble = 0.02 * ((i as f64) * 0.37 + j as f64).sin() * (cycle as f64).min(1.0);
        base[(i % m, j)] * (1.0 + 0.01 * cycle as f64) + wobble
    })
}

fn flops(n: usize, d: usize) -> f64 {
    let (n, d, m) = (n as f64, d as f64, (n - 1) as f64);
    // Cholesky n^3/3, doubled by the full-GEMM trailing update; L^-1 n^3/3; the lower
    // triangle of L^-T L^-1 ~2 n^3/3; K^-1 (YW) 2 n^2 D; the lower triangle of A A^T
    // ~n^2 D; the dynamics block the same with N - 1 and d.
    let cubic = |n: f64| (2.0 / 3.0 + 1.0 / 3.0 + 2.0 / 3.0) * n.powi(3);
    cubic(n) + 3.0 * n * n * d + cubic(m) + 3.0 * m * m * 3.0
}

use onbeat_testdata::cpu_seconds;

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![136, 500, 1000, 2000]
    } else {
        sizes
    };
    let walk = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("shared walk matrix");
    for &n in &sizes {
        let y = if n == walk.nrows() {
            walk.clone()
        } else {
            training_set(&walk, n)
        };
        let (yc, _) = centre(&y);
        let x = pca_latent(&yc, 3).expect("pca");
        let z = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
        let mut obj = Objective::new(yc.clone(), 3, 1.0).expect("objective");
        let mut g = vec![0.0; z.len()];
        let reps = (2e9 / flops(n, y.ncols())).clamp(3.0, 2000.0) as usize;
        obj.evaluate(&z, Some(&mut g)).expect("eval");
        let (t, c) = (Instant::now(), cpu_seconds());
        for _ in 0..reps {
            obj.evaluate(&z, Some(&mut g)).expect("eval");
        }
        let per = t.elapsed().as_secs_f64() / reps as f64;
        let per_cpu = (cpu_seconds() - c) / reps as f64;
        let fl = flops(n, y.ncols());
        println!(
            "N={n} D={}: {:.3} ms wall ({:.3} ms cpu) per objective+gradient, {:.1} Mflop, {:.2} Gflop/s (cpu), {reps} reps",
            y.ncols(),
            per * 1e3,
            per_cpu * 1e3,
            fl / 1e6,
            fl / per_cpu.max(1e-12) / 1e9
        );
        {
            obj.set_parallel(true);
            let (t, c) = (Instant::now(), cpu_seconds());
            for _ in 0..reps {
                obj.evaluate(&z, Some(&mut g)).expect("eval");
            }
            println!(
                "  two threads: {:.3} ms wall ({:.3} ms cpu) per objective+gradient",
                t.elapsed().as_secs_f64() * 1e3 / reps as f64,
                (cpu_seconds() - c) * 1e3 / reps as f64
            );
            obj.set_parallel(false);
        }
        if n > 1000 {
            let sub = GpdmParams::new().fit(&y).expect("fit");
            let s = sub.model();
            println!(
                "  dense training beyond 1000 frames is not run; subsampled to {} frames (stride {}): objective {:.3} after {} iterations, {:.3} s",
                s.latent.len(),
                s.frame_stride,
                s.objective,
                s.iterations,
                s.seconds
            );
            continue;
        }
        // Full budget run to read the time to the reference objective off the trace.
        let budget = if n <= 200 { 1000 } else { 300 };
        let c0 = cpu_seconds();
        let model = GpdmParams::new()
            .max_iterations(budget)
            .tolerance(0.0)
            .fit(&y)
            .expect("fit");
        let m = model.model();
        let cpu = cpu_seconds() - c0;
        {
            // Evaluation cost at the trained point (kernels far from the start).
            let mut z_end = model.latent().as_slice().to_vec();
            z_end.extend_from_slice(&m.kernel_pose.to_log());
            z_end.extend_from_slice(&m.kernel_dynamics.to_log());
            let reps_end = reps.min(200);
            let c1 = cpu_seconds();
            let t1 = Instant::now();
            for _ in 0..reps_end {
                obj.evaluate(&z_end, Some(&mut g)).expect("eval");
            }
            println!(
                "  at the trained point: {:.3} ms wall ({:.3} ms cpu) per objective+gradient; {} evaluations in {} iterations",
                t1.elapsed().as_secs_f64() * 1e3 / reps_end as f64,
                (cpu_seconds() - c1) * 1e3 / reps_end as f64,
                m.evaluations,
                m.iterations
            );
        }
        if n != walk.nrows() {
            // The reference value belongs to the 136-frame walk only.
        } else if let Some(hit) = m.trace.iter().find(|t| t[2] <= REFERENCE_100) {
            // CPU time to the hit, pro rata of the run's CPU time per wall second.
            println!(
                "  reached {REFERENCE_100} at iteration {} after {:.3} s wall (~{:.3} s cpu)",
                hit[0],
                hit[1],
                hit[1] * cpu / m.seconds.max(1e-12)
            );
        } else {
            println!("  did not reach {REFERENCE_100} in {budget} iterations");
        }
        println!(
            "  budget {budget}: objective {:.3} after {} iterations, {:.3} s wall, {:.3} s cpu",
            m.objective, m.iterations, m.seconds, cpu
        );
        let c0 = cpu_seconds();
        let stop = GpdmParams::new().fit(&y).expect("fit");
        let cpu = cpu_seconds() - c0;
        let s = stop.model();
        println!(
            "  default stopping rule: objective {:.3} after {} iterations, {:.3} s wall, {:.3} s cpu ({:?})",
            s.objective, s.iterations, s.seconds, cpu, s.stop_reason
        );
    }
}
