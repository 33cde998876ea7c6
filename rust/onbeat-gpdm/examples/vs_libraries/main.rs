//! Our L-BFGS (`lbfgs.rs`) and the Cholesky/SPD inverse against the libraries that could
//! replace them, on the same work (issue 8). Run with `--release`:
//!
//! `cargo run --release -p onbeat-gpdm --example vs_libraries [-- linalg|lbfgs] [-- N...]`
//!
//! 1. Cholesky + SPD inverse at N = 136, 500, 1000 (default) on the GPDM's pose kernel
//!    matrices (RBF on the PCA latent points of the walk, as at the start of training;
//!    and the same with noise precision 1e4, the ill-conditioned matrices of late
//!    training): the blocked code `linalg.rs` had before (`blocked.rs`, on
//!    matrixmultiply, caller-owned storage), `linalg.rs` now (faer's in-place
//!    factorisation and inverse on caller-owned storage, what the objective runs),
//!    faer's allocating `llt(..).inverse()` (sequential), nalgebra's
//!    `Cholesky::new(..).inverse()`. Best and median wall time of repeated runs, and the accuracy
//!    `max |A A^-1 - I|`.
//! 2. L-BFGS on the GPDM objective (the walk at N = 136 and its 500-frame extension,
//!    PCA start, default kernels, memory 10, c1 = 1e-4, c2 = 0.9): ours (bounded, strong
//!    Wolfe) and argmin 0.11's `LBFGS` with `MoreThuenteLineSearch`, unbounded (argmin's
//!    L-BFGS has no bounds; the kernel-parameter bounds [1e-6, 1e6] of ours are reported
//!    as active or not at the end). (a) plain L-BFGS with the scales W fixed, the same
//!    iteration budget; (b) the trainer's loop (25-iteration cycles, closed-form W step
//!    between them, curvature memory kept across cycles: argmin's solver is moved from
//!    one `Executor` to the next) to the reference code's value -39284.895 (N = 136).
//!    Evaluations are counted at the objective (argmin asks for the cost and the gradient
//!    separately; a one-point cache makes a cost+gradient pair at the same point one
//!    evaluation, so the counts compare the work done).

mod blocked;

use argmin::core::{CostFunction, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use faer::linalg::solvers::DenseSolveCore;
use nalgebra::DMatrix;
use onbeat_gpdm::init::{centre, pca_latent};
use onbeat_gpdm::kernels::{PARAM_MAX, PARAM_MIN};
use onbeat_gpdm::lbfgs::{Lbfgs, LbfgsOptions};
use onbeat_gpdm::linalg;
use onbeat_gpdm::objective::{pack, Objective};
use onbeat_gpdm::{read_matrix_csv, DynamicsKernel, PoseKernel};
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

const REFERENCE_100: f64 = -39284.895;

/// The walk, or a longer set made from it as `bench.rs` does (the cycle repeated with a
/// small deterministic perturbation).
fn training_set(base: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    if n == base.nrows() {
        return base.clone();
    }
    let (m, d) = (base.nrows(), base.ncols());
    DMatrix::from_fn(n, d, |i, j| {
        let cycle = i / m;
        let wobble = 0.02 * ((i as f64) * 0.37 + j as f64).sin() * (cycle as f64).min(1.0);
        base[(i % m, j)] * (1.0 + 0.01 * cycle as f64) + wobble
    })
}

fn pose_kernel_matrix(x: &DMatrix<f64>, k: &PoseKernel) -> DMatrix<f64> {
    let n = x.nrows();
    DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            k.self_variance()
        } else {
            let sq: f64 = (0..x.ncols())
                .map(|c| (x[(i, c)] - x[(j, c)]).powi(2))
                .sum();
            k.rbf(sq)
        }
    })
}

fn inverse_error(a: &DMatrix<f64>, inv: &DMatrix<f64>) -> f64 {
    (a * inv - DMatrix::identity(a.nrows(), a.ncols())).amax()
}

/// Best and median of `reps` timings of `f` (seconds).
fn time(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[0], t[reps / 2])
}

fn linalg(walk: &DMatrix<f64>, sizes: &[usize]) {
    println!("## Cholesky + SPD inverse (ms best / median; max |A A^-1 - I|)");
    println!(
        "| N | kernel | blocked | linalg.rs (faer) | nalgebra | faer llt | error blocked | linalg.rs | nalgebra | faer llt |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &n in sizes {
        let (yc, _) = centre(&training_set(walk, n));
        let x = pca_latent(&yc, 3).expect("pca");
        for (label, beta) in [("start", std::f64::consts::E), ("beta 1e4", 1e4)] {
            let k = PoseKernel {
                noise_precision: beta,
                ..PoseKernel::default()
            };
            let a = pose_kernel_matrix(&x, &k);
            let reps = (4e9 / (n as f64).powi(3)).clamp(5.0, 400.0) as usize;
            // Storage allocated once, as the objective does.
            let mut l = a.clone();
            let mut scratch = blocked::CholeskyScratch::new(n);
            let mut linv = DMatrix::zeros(n, n);
            let mut ours = DMatrix::zeros(n, n);
            let t_ours = time(reps, || {
                l.copy_from(&a);
                blocked::cholesky_in_place(&mut l, n, &mut scratch).expect("spd");
                blocked::spd_inverse_from_cholesky(&l, n, &scratch, &mut linv, &mut ours);
            });
            let mut scratch = linalg::CholeskyScratch::new(n);
            let mut now = DMatrix::zeros(n, n);
            let t_now = time(reps, || {
                l.copy_from(&a);
                linalg::cholesky_in_place(&mut l, n, &mut scratch).expect("spd");
                linalg::spd_inverse_from_cholesky(&l, n, &mut scratch, &mut now);
            });
            let mut na = DMatrix::zeros(n, n);
            let t_na = time(reps, || {
                na = a.clone().cholesky().expect("spd").inverse();
            });
            let fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
            let mut fi = faer::Mat::<f64>::zeros(n, n);
            let t_fa = time(reps, || {
                fi = fa.llt(faer::Side::Lower).expect("spd").inverse();
            });
            let fi_n = DMatrix::from_fn(n, n, |i, j| fi[(i, j)]);
            println!(
                "| {n} | {label} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} / {:.3} | {:.3} / {:.3} | {:.1e} | {:.1e} | {:.1e} | {:.1e} |",
                t_ours.0 * 1e3,
                t_ours.1 * 1e3,
                t_now.0 * 1e3,
                t_now.1 * 1e3,
                t_na.0 * 1e3,
                t_na.1 * 1e3,
                t_fa.0 * 1e3,
                t_fa.1 * 1e3,
                inverse_error(&a, &ours),
                inverse_error(&a, &now),
                inverse_error(&a, &na),
                inverse_error(&a, &fi_n),
            );
        }
    }
}

/// The objective behind argmin's traits: one evaluation computes value and gradient; a
/// cache of the last point serves the second of the two calls argmin makes.
/// The last point evaluated, its value and gradient.
type Cached = (Vec<f64>, f64, Vec<f64>);

/// (Shared handles: argmin's result does not hand the problem back after a run.)
#[derive(Clone)]
struct Problem {
    objective: Rc<RefCell<Objective>>,
    cache: Rc<RefCell<Option<Cached>>>,
    evaluations: Rc<RefCell<usize>>,
    /// Value given for a point where a kernel matrix is not positive definite: infinite
    /// (with a NaN gradient), or a large finite value with a zero gradient (a variant
    /// that lets More-Thuente interpolate back instead of stopping).
    penalty: Option<f64>,
}

impl Problem {
    fn eval(&self, z: &[f64]) -> (f64, Vec<f64>) {
        if let Some((p, v, g)) = self.cache.borrow().as_ref() {
            if p.as_slice() == z {
                return (*v, g.clone());
            }
        }
        *self.evaluations.borrow_mut() += 1;
        let mut g = vec![0.0; z.len()];
        // A kernel matrix that is not positive definite: an infinite value (as ours
        // treats it), with a NaN gradient.
        let v = match self.objective.borrow_mut().evaluate(z, Some(&mut g)) {
            Ok(v) if v.is_finite() => v,
            _ => match self.penalty {
                Some(p) => {
                    g.fill(0.0);
                    p
                }
                None => {
                    g.fill(f64::NAN);
                    f64::INFINITY
                }
            },
        };
        *self.cache.borrow_mut() = Some((z.to_vec(), v, g.clone()));
        (v, g)
    }
}

impl CostFunction for Problem {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.eval(p).0)
    }
}

impl Gradient for Problem {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, argmin::core::Error> {
        Ok(self.eval(p).1)
    }
}

type ArgminLbfgs = LBFGS<MoreThuenteLineSearch<Vec<f64>, Vec<f64>, f64>, Vec<f64>, Vec<f64>, f64>;

fn argmin_solver() -> ArgminLbfgs {
    let search = MoreThuenteLineSearch::new()
        .with_c(1e-4, 0.9)
        .expect("line search constants");
    LBFGS::new(search, 10)
        .with_tolerance_grad(1e-6)
        .expect("tolerance")
        .with_tolerance_cost(0.0)
        .expect("tolerance")
}

struct Setup {
    y: DMatrix<f64>,
    z0: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    params_from: usize,
}

fn setup(walk: &DMatrix<f64>, n: usize) -> Setup {
    let (yc, _) = centre(&training_set(walk, n));
    let x = pca_latent(&yc, 3).expect("pca");
    let z0 = pack(&x, &PoseKernel::default(), &DynamicsKernel::default());
    let params_from = n * 3;
    let mut lower = vec![f64::NEG_INFINITY; z0.len()];
    let mut upper = vec![f64::INFINITY; z0.len()];
    for i in params_from..z0.len() {
        lower[i] = PARAM_MIN.ln();
        upper[i] = PARAM_MAX.ln();
    }
    Setup {
        y: yc,
        z0,
        lower,
        upper,
        params_from,
    }
}

fn objective(s: &Setup) -> Objective {
    Objective::new(s.y.clone(), 3, 1.0).expect("objective")
}

/// How many kernel parameters lie outside (or on) our bounds.
fn outside_bounds(s: &Setup, z: &[f64]) -> usize {
    (s.params_from..z.len())
        .filter(|&i| z[i] <= s.lower[i] || z[i] >= s.upper[i])
        .count()
}

struct Outcome {
    value: f64,
    iterations: u64,
    evaluations: usize,
    seconds: f64,
    outside: usize,
    note: String,
}

fn print_row(case: &str, who: &str, o: &Outcome) {
    println!(
        "| {case} | {who} | {:.3} | {} | {} | {:.3} | {} | {} |",
        o.value, o.iterations, o.evaluations, o.seconds, o.outside, o.note
    );
}

/// (a) plain L-BFGS, W fixed, `budget` iterations.
fn plain(s: &Setup, budget: usize, penalty: Option<f64>) -> (Outcome, Outcome) {
    let mut obj = objective(s);
    let mut z = s.z0.clone();
    let mut opt = Lbfgs::new(LbfgsOptions::default());
    let t = Instant::now();
    let mut f = |zz: &[f64], g: &mut [f64]| obj.evaluate(zz, Some(g));
    let r = opt
        .run(&mut f, &mut z, &s.lower, &s.upper, budget, &mut |_| {})
        .expect("ours");
    let ours = Outcome {
        value: r.value,
        iterations: r.iterations as u64,
        evaluations: obj.evaluations(),
        seconds: t.elapsed().as_secs_f64(),
        outside: outside_bounds(s, &z),
        note: format!("{:?}", r.reason),
    };
    let problem = Problem {
        objective: Rc::new(RefCell::new(objective(s))),
        cache: Rc::new(RefCell::new(None)),
        evaluations: Rc::new(RefCell::new(0)),
        penalty,
    };
    let t = Instant::now();
    let result = Executor::new(problem.clone(), argmin_solver())
        .configure(|st| st.param(s.z0.clone()).max_iters(budget as u64))
        .run();
    let seconds = t.elapsed().as_secs_f64();
    let theirs = match result {
        Ok(res) => {
            let best = res.state.get_best_param().cloned().unwrap_or_default();
            let evals = *problem.evaluations.borrow();
            Outcome {
                value: res.state.get_best_cost(),
                iterations: res.state.get_iter(),
                evaluations: evals,
                seconds,
                outside: outside_bounds(s, &best),
                note: format!("{:?}", res.state.get_termination_status()),
            }
        }
        Err(e) => Outcome {
            value: f64::NAN,
            iterations: 0,
            evaluations: 0,
            seconds,
            outside: 0,
            note: format!("error: {e}"),
        },
    };
    (ours, theirs)
}

/// (b) the trainer's loop: 25-iteration cycles, W step between them, up to `budget`
/// iterations or until `target` is reached; returns the outcome at the target.
fn trainer(s: &Setup, budget: usize, target: f64, penalty: Option<f64>) -> (Outcome, Outcome) {
    // Ours.
    let mut obj = objective(s);
    let mut z = s.z0.clone();
    let mut opt = Lbfgs::new(LbfgsOptions::default());
    let t = Instant::now();
    let mut iterations = 0usize;
    let mut hit: Option<(usize, usize, f64)> = None;
    let mut value = f64::INFINITY;
    while iterations < budget && hit.is_none() {
        let cycle = 25.min(budget - iterations);
        let mut seen = Vec::new();
        let mut f = |zz: &[f64], g: &mut [f64]| obj.evaluate(zz, Some(g));
        let r = opt
            .run(&mut f, &mut z, &s.lower, &s.upper, cycle, &mut |v| {
                seen.push(v)
            })
            .expect("ours");
        if let Some(k) = seen.iter().position(|&v| v <= target) {
            hit = Some((
                iterations + k + 1,
                obj.evaluations(),
                t.elapsed().as_secs_f64(),
            ));
        }
        iterations += r.iterations;
        value = obj.update_scales(&z).expect("W step");
        if r.iterations == 0 {
            break;
        }
    }
    let ours = match hit {
        Some((it, ev, sec)) => Outcome {
            value: target,
            iterations: it as u64,
            evaluations: ev,
            seconds: sec,
            outside: outside_bounds(s, &z),
            note: "reached".into(),
        },
        None => Outcome {
            value,
            iterations: iterations as u64,
            evaluations: obj.evaluations(),
            seconds: t.elapsed().as_secs_f64(),
            outside: outside_bounds(s, &z),
            note: "not reached".into(),
        },
    };
    // argmin: the solver (and with it the curvature pairs) moves from cycle to cycle.
    let problem = Problem {
        objective: Rc::new(RefCell::new(objective(s))),
        cache: Rc::new(RefCell::new(None)),
        evaluations: Rc::new(RefCell::new(0)),
        penalty,
    };
    let mut solver = argmin_solver();
    let mut z = s.z0.clone();
    let t = Instant::now();
    let mut iterations = 0u64;
    let mut hit = None;
    let mut value = f64::INFINITY;
    let mut note = String::new();
    while (iterations as usize) < budget && hit.is_none() {
        let cycle = 25.min(budget as u64 - iterations);
        let result = Executor::new(problem.clone(), solver)
            .configure(|st| st.param(z.clone()).max_iters(cycle))
            .run();
        let res = match result {
            Ok(res) => res,
            Err(e) => {
                note = format!("error: {e}");
                return (
                    ours,
                    Outcome {
                        value,
                        iterations,
                        evaluations: 0,
                        seconds: t.elapsed().as_secs_f64(),
                        outside: 0,
                        note,
                    },
                );
            }
        };
        let done = res.state.get_iter();
        let best = res.state.get_best_cost();
        z = res.state.get_best_param().cloned().unwrap_or(z);
        solver = res.solver;
        if best <= target {
            // Within this cycle: the exact iteration is not observed; report the cycle's
            // end (an upper bound, at most 24 iterations late).
            // The objective's own count, as for ours (it includes the W steps' work).
            hit = Some((
                iterations + done,
                problem.objective.borrow().evaluations(),
                t.elapsed().as_secs_f64(),
            ));
        }
        iterations += done;
        value = problem
            .objective
            .borrow_mut()
            .update_scales(&z)
            .expect("W step");
        *problem.cache.borrow_mut() = None;
        if done == 0 {
            note = format!("{:?}", res.state.get_termination_status());
            break;
        }
    }
    let theirs = match hit {
        Some((it, ev, sec)) => Outcome {
            value: target,
            iterations: it,
            evaluations: ev,
            seconds: sec,
            outside: outside_bounds(s, &z),
            note: "reached (at the end of the cycle)".into(),
        },
        None => Outcome {
            value,
            iterations,
            evaluations: problem.objective.borrow().evaluations(),
            seconds: t.elapsed().as_secs_f64(),
            outside: outside_bounds(s, &z),
            note: if note.is_empty() {
                "not reached".into()
            } else {
                note
            },
        },
    };
    (ours, theirs)
}

fn lbfgs(walk: &DMatrix<f64>) {
    println!("## L-BFGS on the GPDM objective");
    println!("| case | optimiser | objective | iterations | evaluations | seconds | kernel params out of bounds | stop |");
    println!("|---|---|---|---|---|---|---|---|");
    for (n, budget) in [(136, 255), (500, 100)] {
        let s = setup(walk, n);
        for penalty in [None, Some(1e10)] {
            let (ours, theirs) = plain(&s, budget, penalty);
            let case = format!("N={n}, W fixed, {budget} it");
            if penalty.is_none() {
                print_row(&case, "ours", &ours);
            }
            print_row(&case, argmin_label(penalty), &theirs);
        }
    }
    let s = setup(walk, 136);
    for penalty in [None, Some(1e10)] {
        let (ours, theirs) = trainer(&s, 1000, REFERENCE_100, penalty);
        let case = format!("N=136, trainer loop to {REFERENCE_100}");
        if penalty.is_none() {
            print_row(&case, "ours", &ours);
        }
        print_row(&case, argmin_label(penalty), &theirs);
    }
}

fn argmin_label(penalty: Option<f64>) -> &'static str {
    if penalty.is_some() {
        "argmin (non-PD: 1e10, zero gradient)"
    } else {
        "argmin (non-PD: inf)"
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sizes: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() {
        vec![136, 500, 1000]
    } else {
        sizes
    };
    let only = |what: &str| {
        !args.iter().any(|a| a == "linalg" || a == "lbfgs") || args.iter().any(|a| a == what)
    };
    let walk = read_matrix_csv(onbeat_testdata::gpdm_walk_csv()).expect("shared walk matrix");
    if only("linalg") {
        linalg(&walk, &sizes);
    }
    if only("lbfgs") {
        lbfgs(&walk);
    }
}
