//! Time the parts of one objective evaluation (development aid):
//! `cargo run --release -p onbeat-gpdm --example parts [-- N]`.
use nalgebra::DMatrix;
use onbeat_gpdm::linalg::{
    cholesky_in_place, gemm, gemm_nt, spd_inverse_from_cholesky, CholeskyScratch,
};
use onbeat_testdata::cpu_seconds;
use std::time::Instant;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(136);
    let d = 90;
    let x = DMatrix::from_fn(n, 3, |i, c| ((i * (c + 3)) as f64 * 0.1).sin());
    let mut k = DMatrix::from_fn(n, n, |i, j| {
        let s: f64 = (0..3).map(|c| (x[(i, c)] - x[(j, c)]).powi(2)).sum();
        (-0.5 * s).exp() + if i == j { 0.3 } else { 0.0 }
    });
    let k0 = k.clone();
    let y = DMatrix::from_fn(n, d, |i, j| ((i + 2 * j) as f64).cos());
    let mut inv = DMatrix::zeros(n, n);
    let mut a = DMatrix::zeros(n, d);
    let mut g = DMatrix::zeros(n, n);
    let reps = 300;
    let mut scratch = CholeskyScratch::new(n);
    let time = |label: &str, f: &mut dyn FnMut()| {
        let (t, c) = (Instant::now(), cpu_seconds());
        for _ in 0..reps {
            f();
        }
        println!(
            "{label:>12}: {:.3} ms wall, {:.3} ms cpu",
            t.elapsed().as_secs_f64() * 1e3 / reps as f64,
            (cpu_seconds() - c) * 1e3 / reps as f64
        );
    };
    time("cholesky", &mut || {
        k.copy_from(&k0);
        cholesky_in_place(&mut k, n, &mut scratch).unwrap();
    });
    time("inverse", &mut || {
        spd_inverse_from_cholesky(&k, n, &mut scratch, &mut inv)
    });
    time("Kinv*Y", &mut || gemm(1.0, &inv, &y, 0.0, &mut a));
    time("A*A^T", &mut || gemm_nt(-0.5, &a, &a, 1.0, &mut g));
    let mut e = DMatrix::zeros(n, n);
    time("exp", &mut || {
        for (o, s) in e.iter_mut().zip(k0.iter()) {
            *o = (-0.5 * s).exp();
        }
    });
    let big_a = DMatrix::from_fn(n, n, |i, j| (i + j) as f64);
    time("gemm n^3", &mut || gemm(1.0, &big_a, &inv, 0.0, &mut g));
}
