//! Measure the stopping rule: held-out interpolation error against training length.
//!
//! `cargo run --release -p onbeat-gpdm --example stopping`
//!
//! Re-timing draws new latent points *between* the learned ones, so the synthesis is as
//! good as the model's prediction of poses it has not seen between two neighbouring
//! latent points. We train on the even frames of a clip and predict each odd frame from
//! the midpoint of its neighbours' latent points; the error (RMS over coordinates, data
//! units) is printed for several iteration budgets and tolerances, plain and balanced.
use nalgebra::DMatrix;
use onbeat_gpdm::{read_matrix_csv, GpdmParams};

fn held_out_error(all: &DMatrix<f64>, params: &GpdmParams) -> (f64, f64, usize, f64, f64) {
    let n = all.nrows().div_ceil(2);
    let train = DMatrix::from_fn(n, all.ncols(), |i, j| all[(2 * i, j)]);
    let model = params.fit(&train).expect("fit");
    let x = model.latent();
    let mut err = 0.0;
    let mut count = 0;
    for i in 0..n - 1 {
        if 2 * i + 1 >= all.nrows() {
            break;
        }
        let mid: Vec<f64> = (0..x.ncols())
            .map(|c| 0.5 * (x[(i, c)] + x[(i + 1, c)]))
            .collect();
        let (pose, _) = model.predict(&mid).expect("predict");
        err += (pose - all.row(2 * i + 1).transpose()).norm_squared() / all.ncols() as f64;
        count += 1;
    }
    let m = model.model();
    (
        (err / count as f64).sqrt(),
        m.objective,
        m.iterations,
        m.seconds,
        model.neighbour_correlation(),
    )
}

fn main() {
    let walk = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("walk");
    let rms = (walk.iter().map(|v| v * v).sum::<f64>() / walk.len() as f64).sqrt();
    // Baseline: linear interpolation of the two neighbouring poses.
    let mut lin = 0.0;
    let mut count = 0;
    for i in (1..walk.nrows() - 1).step_by(2) {
        let p = (walk.row(i - 1) + walk.row(i + 1)) * 0.5;
        lin += (p - walk.row(i)).norm_squared() / walk.ncols() as f64;
        count += 1;
    }
    println!(
        "walk 02_01: data rms {rms:.4}, linear pose interpolation error {:.4}",
        (lin / count as f64).sqrt()
    );
    for balanced in [false, true] {
        for iters in [0, 25, 50, 100, 200, 400, 1000] {
            let p = GpdmParams::new()
                .balanced(balanced)
                .max_iterations(iters)
                .tolerance(0.0);
            let (e, obj, it, s, c) = held_out_error(&walk, &p);
            println!("balanced {balanced:5} budget {iters:>5}: error {e:.4}  objective {obj:>11.2}  iterations {it:>4}  {s:.2} s  neighbour correlation {c:.4}");
        }
        for tol in [1e-2, 3e-3, 1e-3, 3e-4, 1e-4] {
            let p = GpdmParams::new()
                .balanced(balanced)
                .max_iterations(3000)
                .tolerance(tol);
            let (e, obj, it, s, c) = held_out_error(&walk, &p);
            println!("balanced {balanced:5} tolerance {tol:>7}: error {e:.4}  objective {obj:>11.2}  iterations {it:>4}  {s:.2} s  neighbour correlation {c:.4}");
        }
    }
}
