//! Limited-memory BFGS with simple bounds and a strong-Wolfe line search.
//!
//! Why our own: the problem needs bounds on the log kernel parameters (`[1e-6, 1e6]`) but
//! not on X, a recoverable failure mode (a trial step can make a kernel matrix
//! numerically indefinite: treated as an infinite value, so the line search backs off),
//! and an allocation-free inner loop; a small implementation does all three.
//!
//! Measured against argmin 0.11's `LBFGS` + `MoreThuenteLineSearch` (same memory 10,
//! c1 = 1e-4, c2 = 0.9, same PCA start; `cargo run --release -p onbeat-gpdm --features compare-libraries --example
//! vs_libraries -- lbfgs`, shared 2-core machine at load ~11, so seconds are noisy and the
//! evaluation counts are the figure):
//! - with a non-positive-definite trial point reported as +inf (as this optimiser takes
//!   it), argmin stops at the first line search ("NaN or Inf encountered"): objective
//!   8608.470 (the start) at N = 136 and 23862.5 at N = 500, and in the trainer's loop
//!   never gets below -14507 in 1000 iterations;
//! - only when the objective lies about such points (a finite 1e10 with a zero gradient)
//!   does argmin work, and then it is level with ours: W fixed, 255 iterations at
//!   N = 136: ours -34699.8 with 269 evaluations, argmin -34692.2 with 271; 100 iterations
//!   at N = 500: ours -159819.1 / 108, argmin -160277.9 / 109; the trainer's loop to the
//!   reference code's -39284.895: ours at iteration 255 after 300 evaluations, argmin
//!   within 250 iterations (seen at a cycle's end) after 270 (the first run of the
//!   example counted argmin's own calls only; the objective's count, W steps included,
//!   is what the example prints now).
//! - The kernel-parameter bounds never became active in these runs (argmin has none).
//!
//! So argmin is not better on the work and needs a fake objective value to survive it:
//! this one stays. (Its extra cost is these ~460 lines; no dependency.)
//!
//! Bounds are handled by projection with an active set: a variable at a bound whose
//! gradient points outwards is frozen for the step, the search direction is the L-BFGS
//! direction on the free variables, and the step length is capped where the first free
//! variable reaches its bound. The line search (Nocedal & Wright, algorithms 3.5/3.6 with
//! safeguarded cubic interpolation) enforces the strong Wolfe conditions, which keeps
//! `s.y > 0` and so the inverse-Hessian approximation positive definite.

use std::collections::VecDeque;

/// Options of the optimiser.
#[derive(Clone, Debug)]
pub struct LbfgsOptions {
    /// Number of correction pairs kept.
    pub memory: usize,
    /// Sufficient-decrease constant c1.
    pub c1: f64,
    /// Curvature constant c2 (0.9 is standard for quasi-Newton).
    pub c2: f64,
    /// Function evaluations allowed in one line search.
    pub max_line_search: usize,
    /// Stop when the projected gradient's largest component is below this.
    pub gradient_tolerance: f64,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            memory: 10,
            c1: 1e-4,
            c2: 0.9,
            max_line_search: 25,
            gradient_tolerance: 1e-6,
        }
    }
}

/// Why a run of iterations ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The projected gradient vanished (to tolerance).
    Gradient,
    /// The relative decrease over a cycle fell below the tolerance.
    Objective,
    /// The iteration budget was used up.
    MaxIterations,
    /// No step satisfying the Wolfe conditions was found (at the limit of precision).
    LineSearch,
    /// The trainer's overfitting guard: consecutive latent points were becoming
    /// uncorrelated under the pose kernel; the previous cycle's parameters were kept.
    Correlation,
}

/// L-BFGS state that persists across calls (so the W updates of the trainer can keep
/// the curvature memory of X and the kernel parameters).
pub struct Lbfgs {
    options: LbfgsOptions,
    s: VecDeque<Vec<f64>>,
    y: VecDeque<Vec<f64>>,
    rho: VecDeque<f64>,
    alpha: Vec<f64>,
}

/// Result of one call of [`Lbfgs::run`].
#[derive(Clone, Copy, Debug)]
pub struct RunResult {
    /// Objective at the returned point.
    pub value: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Why it stopped.
    pub reason: StopReason,
}

/// A point of a line search: step, value, gradient.
struct Trial {
    step: f64,
    value: f64,
    slope: f64,
}

impl Lbfgs {
    /// New optimiser with empty memory.
    pub fn new(options: LbfgsOptions) -> Self {
        let m = options.memory.max(1);
        Lbfgs {
            options,
            s: VecDeque::with_capacity(m),
            y: VecDeque::with_capacity(m),
            rho: VecDeque::with_capacity(m),
            alpha: vec![0.0; m],
        }
    }

    /// Forget the curvature pairs.
    pub fn reset(&mut self) {
        self.s.clear();
        self.y.clear();
        self.rho.clear();
    }

    /// Minimise `f` from `z` (updated in place) within `[lower, upper]` for at most
    /// `max_iterations` iterations. `f(z, grad)` returns the value and writes the gradient;
    /// an `Err` at a trial point is treated as `+inf` (the line search backs off), at the
    /// start it is returned. `on_iteration(value)` is called after every accepted step.
    #[allow(clippy::too_many_arguments)]
    pub fn run<E>(
        &mut self,
        f: &mut impl FnMut(&[f64], &mut [f64]) -> Result<f64, E>,
        z: &mut [f64],
        lower: &[f64],
        upper: &[f64],
        max_iterations: usize,
        on_iteration: &mut impl FnMut(f64),
    ) -> Result<RunResult, E> {
        let n = z.len();
        for i in 0..n {
            z[i] = z[i].clamp(lower[i], upper[i]);
        }
        let mut g = vec![0.0; n];
        let mut value = f(z, &mut g)?;
        let mut d = vec![0.0; n];
        let mut z_new = vec![0.0; n];
        let mut g_new = vec![0.0; n];
        let mut z_best = vec![0.0; n];
        let mut g_best = vec![0.0; n];
        let mut free = vec![true; n];
        let mut iterations = 0;
        let mut reason = StopReason::MaxIterations;
        while iterations < max_iterations {
            // Active set and projected gradient.
            let mut pg_max: f64 = 0.0;
            for i in 0..n {
                let at_lo = z[i] <= lower[i] && g[i] > 0.0;
                let at_hi = z[i] >= upper[i] && g[i] < 0.0;
                free[i] = !(at_lo || at_hi);
                if free[i] {
                    pg_max = pg_max.max(g[i].abs());
                }
            }
            if pg_max <= self.options.gradient_tolerance {
                reason = StopReason::Gradient;
                break;
            }
            self.direction(&g, &free, &mut d);
            let mut slope: f64 = d.iter().zip(&g).map(|(a, b)| a * b).sum();
            if slope >= 0.0 || !slope.is_finite() {
                self.reset();
                self.direction(&g, &free, &mut d);
                slope = d.iter().zip(&g).map(|(a, b)| a * b).sum();
            }
            // Largest step before a free variable leaves the box.
            let mut max_step = f64::INFINITY;
            for i in 0..n {
                if d[i] > 0.0 && upper[i].is_finite() {
                    max_step = max_step.min((upper[i] - z[i]) / d[i]);
                } else if d[i] < 0.0 && lower[i].is_finite() {
                    max_step = max_step.min((lower[i] - z[i]) / d[i]);
                }
            }
            let first = if self.s.is_empty() {
                let dn: f64 = d.iter().map(|v| v * v).sum::<f64>().sqrt();
                (1.0 / dn).min(1.0)
            } else {
                1.0
            };
            let accepted = self.line_search(
                f,
                z,
                &d,
                value,
                slope,
                first.min(max_step),
                max_step,
                lower,
                upper,
                (&mut z_new, &mut g_new),
                (&mut z_best, &mut g_best),
            );
            let Some(new_value) = accepted else {
                reason = StopReason::LineSearch;
                break;
            };
            // Curvature pair.
            let mut sy = 0.0;
            let mut yy = 0.0;
            let (mut s_vec, mut y_vec) = if self.s.len() == self.options.memory.max(1) {
                self.rho.pop_front();
                (
                    self.s.pop_front().unwrap_or_default(),
                    self.y.pop_front().unwrap_or_default(),
                )
            } else {
                (Vec::with_capacity(n), Vec::with_capacity(n))
            };
            s_vec.clear();
            y_vec.clear();
            for i in 0..n {
                let si = z_best[i] - z[i];
                let yi = g_best[i] - g[i];
                s_vec.push(si);
                y_vec.push(yi);
                sy += si * yi;
                yy += yi * yi;
            }
            if sy > 1e-12 * yy && sy > 0.0 {
                self.s.push_back(s_vec);
                self.y.push_back(y_vec);
                self.rho.push_back(1.0 / sy);
            }
            z.copy_from_slice(&z_best);
            g.copy_from_slice(&g_best);
            value = new_value;
            iterations += 1;
            on_iteration(value);
        }
        Ok(RunResult {
            value,
            iterations,
            reason,
        })
    }

    /// `d = -H g` on the free variables (two-loop recursion), zero on the active ones.
    fn direction(&mut self, g: &[f64], free: &[bool], d: &mut [f64]) {
        for i in 0..g.len() {
            d[i] = if free[i] { -g[i] } else { 0.0 };
        }
        let k = self.s.len();
        for j in (0..k).rev() {
            let a = self.rho[j] * dot_free(&self.s[j], d, free);
            self.alpha[j] = a;
            for i in 0..d.len() {
                if free[i] {
                    d[i] -= a * self.y[j][i];
                }
            }
        }
        if k > 0 {
            let yy = dot_free(&self.y[k - 1], &self.y[k - 1], free);
            if yy > 0.0 {
                let scale = 1.0 / (self.rho[k - 1] * yy);
                for v in d.iter_mut() {
                    *v *= scale;
                }
            }
        }
        for j in 0..k {
            let b = self.rho[j] * dot_free(&self.y[j], d, free);
            let a = self.alpha[j];
            for i in 0..d.len() {
                if free[i] {
                    d[i] += (a - b) * self.s[j][i];
                }
            }
        }
    }

    /// Strong-Wolfe line search along `d`; on success the accepted point and gradient are
    /// in `best` and its value is returned.
    #[allow(clippy::too_many_arguments)]
    fn line_search<E>(
        &self,
        f: &mut impl FnMut(&[f64], &mut [f64]) -> Result<f64, E>,
        z: &[f64],
        d: &[f64],
        value0: f64,
        slope0: f64,
        first: f64,
        max_step: f64,
        lower: &[f64],
        upper: &[f64],
        trial: (&mut Vec<f64>, &mut Vec<f64>),
        best: (&mut Vec<f64>, &mut Vec<f64>),
    ) -> Option<f64> {
        let (zt, gt) = trial;
        let (zb, gb) = best;
        let c1 = self.options.c1;
        let c2 = self.options.c2;
        let mut evals = 0usize;
        let mut eval = |step: f64, zt: &mut Vec<f64>, gt: &mut Vec<f64>| -> Trial {
            for i in 0..z.len() {
                zt[i] = (z[i] + step * d[i]).clamp(lower[i], upper[i]);
            }
            let value = match f(zt, gt) {
                Ok(v) if v.is_finite() => v,
                _ => f64::INFINITY,
            };
            let slope = if value.is_finite() {
                gt.iter().zip(d).map(|(a, b)| a * b).sum()
            } else {
                f64::NAN
            };
            Trial { step, value, slope }
        };
        let keep = |zt: &Vec<f64>, gt: &Vec<f64>, zb: &mut Vec<f64>, gb: &mut Vec<f64>| {
            zb.copy_from_slice(zt);
            gb.copy_from_slice(gt);
        };
        if first.is_nan() || first <= 0.0 {
            return None;
        }
        let mut prev = Trial {
            step: 0.0,
            value: value0,
            slope: slope0,
        };
        let mut step = first;
        let mut have_lo_point = false;
        // Bracketing phase.
        let (mut lo, mut hi) = loop {
            if evals >= self.options.max_line_search {
                return None;
            }
            evals += 1;
            let t = eval(step, zt, gt);
            if !t.value.is_finite() {
                // Outside the region where the kernels are positive definite: back off.
                step = prev.step + 0.25 * (step - prev.step);
                if step - prev.step < 1e-16 * step.max(1.0) {
                    return None;
                }
                continue;
            }
            if t.value > value0 + c1 * t.step * slope0 || (evals > 1 && t.value >= prev.value) {
                break (prev, t);
            }
            if t.slope.abs() <= -c2 * slope0 {
                keep(zt, gt, zb, gb);
                return Some(t.value);
            }
            keep(zt, gt, zb, gb);
            have_lo_point = true;
            if t.slope >= 0.0 {
                break (t, prev);
            }
            if t.step >= max_step {
                // The bound stops the step; sufficient decrease holds.
                return Some(t.value);
            }
            prev = t;
            step = (step * 4.0).min(max_step);
        };
        // Zoom phase: lo satisfies sufficient decrease and has the lowest value so far.
        let mut lo_saved = have_lo_point && lo.step > 0.0;
        loop {
            if evals >= self.options.max_line_search {
                break;
            }
            evals += 1;
            let a = interpolate(&lo, &hi);
            let t = eval(a, zt, gt);
            if !t.value.is_finite() || t.value > value0 + c1 * a * slope0 || t.value >= lo.value {
                hi = t;
                if !hi.value.is_finite() {
                    hi.slope = f64::NAN;
                }
            } else {
                if t.slope.abs() <= -c2 * slope0 {
                    keep(zt, gt, zb, gb);
                    return Some(t.value);
                }
                if t.slope * (hi.step - lo.step) >= 0.0 {
                    hi = Trial {
                        step: lo.step,
                        value: lo.value,
                        slope: lo.slope,
                    };
                }
                keep(zt, gt, zb, gb);
                lo_saved = true;
                lo = t;
            }
            if (hi.step - lo.step).abs() <= 1e-14 * lo.step.abs().max(1e-300) {
                break;
            }
        }
        // Out of evaluations: accept the best point with sufficient decrease, if any.
        if lo_saved && lo.step > 0.0 && lo.value < value0 {
            return Some(lo.value);
        }
        None
    }
}

fn dot_free(a: &[f64], b: &[f64], free: &[bool]) -> f64 {
    let mut s = 0.0;
    for i in 0..a.len() {
        if free[i] {
            s += a[i] * b[i];
        }
    }
    s
}

/// Safeguarded cubic interpolation of the minimiser between two trial points.
fn interpolate(lo: &Trial, hi: &Trial) -> f64 {
    let (a, b) = (lo.step, hi.step);
    let (lo_end, hi_end) = (a.min(b), a.max(b));
    let width = hi_end - lo_end;
    let guard = |x: f64| {
        if x.is_finite() {
            x.clamp(lo_end + 0.1 * width, hi_end - 0.1 * width)
        } else {
            0.5 * (a + b)
        }
    };
    if !(hi.value.is_finite() && hi.slope.is_finite()) {
        // Quadratic through lo's value and slope and a bisection fallback.
        return guard(0.5 * (a + b));
    }
    let d1 = lo.slope + hi.slope - 3.0 * (lo.value - hi.value) / (a - b);
    let disc = d1 * d1 - lo.slope * hi.slope;
    if disc < 0.0 {
        return guard(0.5 * (a + b));
    }
    let d2 = (b - a).signum() * disc.sqrt();
    let x = b - (b - a) * (hi.slope + d2 - d1) / (hi.slope - lo.slope + 2.0 * d2);
    guard(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimises_rosenbrock_and_respects_bounds() {
        let mut f = |z: &[f64], g: &mut [f64]| -> Result<f64, ()> {
            let (x, y) = (z[0], z[1]);
            g[0] = -2.0 * (1.0 - x) - 400.0 * x * (y - x * x);
            g[1] = 200.0 * (y - x * x);
            Ok((1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2))
        };
        let mut opt = Lbfgs::new(LbfgsOptions::default());
        let mut z = vec![-1.2, 1.0];
        let inf = f64::INFINITY;
        let r = opt
            .run(&mut f, &mut z, &[-inf, -inf], &[inf, inf], 500, &mut |_| {})
            .unwrap();
        assert!(r.value < 1e-10, "{r:?} {z:?}");
        assert!((z[0] - 1.0).abs() < 1e-4 && (z[1] - 1.0).abs() < 1e-4);
        // With x <= 0.5 the constrained minimum is on the bound.
        let mut opt = Lbfgs::new(LbfgsOptions::default());
        let mut z = vec![-1.2, 1.0];
        opt.run(&mut f, &mut z, &[-inf, -inf], &[0.5, inf], 500, &mut |_| {})
            .unwrap();
        assert!((z[0] - 0.5).abs() < 1e-9, "{z:?}");
        assert!((z[1] - 0.25).abs() < 1e-3, "{z:?}");
    }
}
