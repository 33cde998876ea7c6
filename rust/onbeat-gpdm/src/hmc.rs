//! Re-timing in latent space: a seeded hybrid (Hamiltonian) Monte Carlo sampler of the
//! latent points of a segment whose length changes.
//!
//! A segment of the target runs from clip frame `from` to `to` (may be fractional) and must become `frames` output frames. Its endpoints are fixed at the
//! learned latent points of `from` and `to` (so consecutive segments join without a
//! jump), and the `frames - 2` interior points start *equally spaced in time along the
//! learned latent path* (linear interpolation between the latent points of neighbouring
//! training frames): the anchors `a_k`. HMC then samples the interior points `u_k` from
//!
//! ```text
//! E(u) = sum_k |u_k - a_k|^2 / (2 tau^2)                     stay on the learned path
//!      + rho * sum_k 1/2 ln sigma^2(u_k)                       where the model is reliable
//!      + sum_k |(u_{k+1} - 2u_k + u_{k-1}) - (a_{k+1} - 2a_k + a_{k-1})|^2 / (2 tau_a^2)
//!      + w_d/2 sum_k |u_k - u_{k-1} - r_k (mu_X(u_{k-1}) - u_{k-1})|^2 / tau^2
//! ```
//!
//! with `sigma^2` the pose predictive variance, `tau` and `tau_a` fractions of the mean
//! anchor step. The second term is the GP-LVM's latent likelihood of a new point (up to
//! its data term): it pulls points away from regions the model cannot reconstruct; the
//! third keeps the sampled path as smooth as the anchor path (no acceleration spikes);
//! the fourth is the learned dynamics: each output step should be the model's one-frame
//! step `mu_X(u) - u` scaled by the segment's rate `r_k` (training frames per output
//! frame), so a slowed segment takes proportionally shorter steps along the learned flow.
//! Measured on 60_10 -> 02_01 (`rust/onbeat/examples/gpdm_joins.rs`): `w_d` 0, 0.1, 1,
//! 10 give the same beat offsets; join accelerations (3.5, 1.9, 4.8, 5.5), (3.4, 1.9, 5.0,
//! 5.6), (3.0, 2.0, 4.8, 5.7), (3.0, 1.7, 5.9, 6.7); `w_d = 1` is the default.
//! The returned path is the mean of the post-burn-in samples: a single draw carries
//! frame-to-frame jitter that would show as shaking, the mean is the MCMC estimate of
//! the posterior mean path. Sampling runs in whitened coordinates `v = (u - a)/tau`, with
//! leapfrog integration of the exact energy gradient and a Metropolis correction; the
//! generator is ChaCha8 seeded from `(seed, stream)`, so the same inputs and seed give the
//! same output.
//!
//! The reliability term is by default its second-order model around each anchor
//! (gradient and the positive semi-definite part of the Hessian of `ln sigma^2`, computed
//! once per anchor; `SegmentSampler::local_reliability`): the exact term costs `N^2` per
//! point and evaluation and made sampling the bulk of a long target's re-timing.

use crate::error::GpdmError;
use crate::linalg::gemm;
use crate::model::Gpdm;
use crate::reliability::{local_log_variance, LocalLogVariance};
use nalgebra::DMatrix;
use onbeat_params::ParamGuard;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Checked HMC sampler settings ([`SegmentSampler::check`]): the type that samples, so
/// that a clip's segments (one `sample_times` call each) never re-check them.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidSegmentSampler {
    seed: u64,
    samples: usize,
    burn_in: usize,
    leapfrog_steps: usize,
    step_size: f64,
    anchor_scale: f64,
    smooth_scale: f64,
    reliability_weight: f64,
    dynamics_weight: f64,
    local_reliability: bool,
}

/// HMC sampler settings (unchecked; setters that cannot fail, [`SegmentSampler::check`]
/// makes the [`ValidSegmentSampler`] that samples; the crate-wide convention of
/// [`onbeat_params::ParamGuard`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentSampler(ValidSegmentSampler);

impl Default for SegmentSampler {
    fn default() -> Self {
        SegmentSampler(ValidSegmentSampler {
            seed: 0,
            samples: 60,
            burn_in: 20,
            leapfrog_steps: 12,
            step_size: 0.12,
            anchor_scale: 0.5,
            smooth_scale: 0.2,
            reliability_weight: 1.0,
            dynamics_weight: 1.0,
            local_reliability: true,
        })
    }
}

/// One sampled segment.
#[derive(Clone, Debug)]
pub struct SegmentSample {
    /// Latent points, `frames x d`, endpoints included.
    pub latent: DMatrix<f64>,
    /// Fraction of HMC proposals accepted.
    pub acceptance: f64,
}

impl SegmentSampler {
    /// Defaults: seed 0, 60 samples after 20 burn-in, 12 leapfrog steps of 0.12.
    pub fn new() -> Self {
        Self::default()
    }
    /// Seed of the generator.
    pub fn seed(mut self, seed: u64) -> Self {
        self.0.seed = seed;
        self
    }
    /// Samples averaged (>= 1).
    pub fn samples(mut self, n: usize) -> Self {
        self.0.samples = n;
        self
    }
    /// Samples discarded first.
    pub fn burn_in(mut self, n: usize) -> Self {
        self.0.burn_in = n;
        self
    }
    /// Leapfrog steps per proposal (>= 1).
    pub fn leapfrog_steps(mut self, n: usize) -> Self {
        self.0.leapfrog_steps = n;
        self
    }
    /// Leapfrog step size in whitened units (> 0).
    pub fn step_size(mut self, eps: f64) -> Self {
        self.0.step_size = eps;
        self
    }
    /// `tau` as a fraction of the mean anchor step (> 0).
    pub fn anchor_scale(mut self, s: f64) -> Self {
        self.0.anchor_scale = s;
        self
    }
    /// `tau_a` as a fraction of the mean anchor step (> 0).
    pub fn smooth_scale(mut self, s: f64) -> Self {
        self.0.smooth_scale = s;
        self
    }
    /// Weight `rho` of the reliability term (>= 0).
    pub fn reliability_weight(mut self, w: f64) -> Self {
        self.0.reliability_weight = w;
        self
    }

    /// Weight of the time-scaled dynamics term (>= 0; 0 = off, see the module doc).
    pub fn dynamics_weight(mut self, w: f64) -> Self {
        self.0.dynamics_weight = w;
        self
    }

    /// The reliability term by its local quadratic model around each anchor (true, the
    /// default: `O(q^2)` per point and evaluation instead of `O(N^2)`; the crate's
    /// `reliability` module says why) or exactly (false).
    pub fn local_reliability(mut self, on: bool) -> Self {
        self.0.local_reliability = on;
        self
    }

    /// Checks the settings (see [`onbeat_params::ParamGuard`]).
    pub fn check(self) -> Result<ValidSegmentSampler, GpdmError> {
        ParamGuard::check(self)
    }

    /// Checks the settings and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidSegmentSampler, GpdmError> {
        ParamGuard::check_ref(self)
    }

    /// Latent point of (fractional) clip frame `t` on the learned path
    /// ([`ValidSegmentSampler::path_point`]).
    pub fn path_point(gpdm: &Gpdm, t: f64) -> Vec<f64> {
        ValidSegmentSampler::path_point(gpdm, t)
    }
}

impl ParamGuard for SegmentSampler {
    type Checked = ValidSegmentSampler;
    type Error = GpdmError;

    fn check_ref(&self) -> Result<&ValidSegmentSampler, GpdmError> {
        let p = &self.0;
        let bad =
            |name: &'static str, problem: String| GpdmError::InvalidParameter { name, problem };
        if p.samples == 0 || p.leapfrog_steps == 0 {
            return Err(bad("samples/leapfrog_steps", "must be at least 1".into()));
        }
        for (name, v) in [
            ("step_size", p.step_size),
            ("anchor_scale", p.anchor_scale),
            ("smooth_scale", p.smooth_scale),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, format!("{v} is not positive and finite")));
            }
        }
        if !(p.dynamics_weight.is_finite() && p.dynamics_weight >= 0.0) {
            return Err(bad(
                "dynamics_weight",
                format!("{} is not finite and >= 0", p.dynamics_weight),
            ));
        }
        if !(p.reliability_weight.is_finite() && p.reliability_weight >= 0.0) {
            return Err(bad(
                "reliability_weight",
                format!("{} is not finite and >= 0", p.reliability_weight),
            ));
        }
        Ok(p)
    }

    fn check(self) -> Result<ValidSegmentSampler, GpdmError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidSegmentSampler {
    /// The defaults of [`SegmentSampler::new`] (which pass its check) with `seed`.
    pub fn seeded(seed: u64) -> ValidSegmentSampler {
        SegmentSampler::new().seed(seed).0
    }

    /// Latent point of (fractional) clip frame `t` on the learned path (clip frames are
    /// training frames times the model's frame stride).
    pub fn path_point(gpdm: &Gpdm, t: f64) -> Vec<f64> {
        let x = gpdm.latent();
        let n = x.nrows();
        let t = (t / gpdm.frame_stride() as f64).clamp(0.0, (n - 1) as f64);
        let i = (t.floor() as usize).min(n - 2);
        let f = t - i as f64;
        (0..x.ncols())
            .map(|c| (1.0 - f) * x[(i, c)] + f * x[(i + 1, c)])
            .collect()
    }

    /// Sample the `frames` latent points of the segment from clip frame `from` to `to`
    /// (`stream` separates the random streams of different segments of one clip).
    pub fn sample(
        &self,
        gpdm: &Gpdm,
        from: f64,
        to: f64,
        frames: usize,
        stream: u64,
    ) -> Result<SegmentSample, GpdmError> {
        let last = gpdm.last_clip_frame();
        for (name, t) in [("from", from), ("to", to)] {
            if !(t.is_finite() && (0.0..=last).contains(&t)) {
                return Err(GpdmError::InvalidParameter {
                    name: "segment",
                    problem: format!("{name} = {t} is outside the trained clip frames 0..={last}"),
                });
            }
        }
        if frames < 2 {
            return Err(GpdmError::InvalidParameter {
                name: "frames",
                problem: format!("a segment needs at least its 2 endpoints, got {frames}"),
            });
        }
        let times: Vec<f64> = (0..frames)
            .map(|k| from + (to - from) * k as f64 / (frames - 1) as f64)
            .collect();
        self.sample_times(gpdm, &times, stream)
    }

    /// Like [`ValidSegmentSampler::sample`] with the anchors at the given clip frames (one per
    /// output frame, non-decreasing; the first and last are the fixed endpoints). This lets
    /// a caller space the anchors by a smooth time map instead of equally, so that the
    /// speed along the path is continuous across segment joins.
    pub fn sample_times(
        &self,
        gpdm: &Gpdm,
        times: &[f64],
        stream: u64,
    ) -> Result<SegmentSample, GpdmError> {
        let frames = times.len();
        if frames < 2 {
            return Err(GpdmError::InvalidParameter {
                name: "frames",
                problem: format!("a segment needs at least its 2 endpoints, got {frames}"),
            });
        }
        let last = gpdm.last_clip_frame();
        for (k, t) in times.iter().enumerate() {
            if !(t.is_finite() && (0.0..=last).contains(t)) {
                return Err(GpdmError::InvalidParameter {
                    name: "segment",
                    problem: format!(
                        "time {k} = {t} is outside the trained clip frames 0..={last}"
                    ),
                });
            }
        }
        let q = gpdm.latent_dim();
        let mut anchors = DMatrix::zeros(frames, q);
        for (k, t) in times.iter().enumerate() {
            let p = Self::path_point(gpdm, *t);
            for c in 0..q {
                anchors[(k, c)] = p[c];
            }
        }
        let rates: Vec<f64> = times
            .windows(2)
            .map(|w| (w[1] - w[0]) / gpdm.frame_stride() as f64)
            .collect();
        self.sample_anchors(gpdm, anchors, &rates, stream)
    }

    /// Like [`SegmentSampler::sample_times`] with the anchors given (`frames x d`, the
    /// first and last rows the fixed endpoints) and the training frames the clip advances
    /// per output step (`frames - 1` rates). This serves anchors that are not on the
    /// learned path in clip order: a looped continuation maps its frames back into the
    /// loop.
    pub fn sample_anchors(
        &self,
        gpdm: &Gpdm,
        anchors: DMatrix<f64>,
        rates: &[f64],
        stream: u64,
    ) -> Result<SegmentSample, GpdmError> {
        let (frames, q) = anchors.shape();
        if frames < 2 || q != gpdm.latent_dim() || rates.len() + 1 != frames {
            return Err(GpdmError::InvalidParameter {
                name: "anchors",
                problem: format!(
                    "{frames} x {q} anchors with {} rates: need at least 2 rows of the \
                     latent dimension {} and one rate fewer than rows",
                    rates.len(),
                    gpdm.latent_dim()
                ),
            });
        }
        if let Some(k) = anchors.iter().position(|x| !x.is_finite()) {
            return Err(GpdmError::InvalidParameter {
                name: "anchors",
                problem: format!("anchor entry {k} is not finite"),
            });
        }
        let interior = frames - 2;
        if interior == 0 {
            return Ok(SegmentSample {
                latent: anchors,
                acceptance: 1.0,
            });
        }
        let mean_step = (0..frames - 1)
            .map(|k| (anchors.row(k + 1) - anchors.row(k)).norm())
            .sum::<f64>()
            / (frames - 1) as f64;
        let h = mean_step.max(1e-6);
        let local = (self.local_reliability && self.reliability_weight > 0.0).then(|| {
            (1..frames - 1)
                .map(|k| {
                    let a: Vec<f64> = anchors.row(k).iter().copied().collect();
                    local_log_variance(gpdm, &a)
                })
                .collect()
        });
        let energy = Energy {
            local,
            gpdm,
            anchors: &anchors,
            tau: self.anchor_scale * h,
            smooth: (self.anchor_scale / self.smooth_scale).powi(2),
            rho: self.reliability_weight,
            dyn_weight: self.dynamics_weight,
            rates: rates.to_vec(),
        };
        let dim = interior * q;
        let mut rng =
            ChaCha8Rng::seed_from_u64(self.seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let mut v = vec![0.0; dim];
        let mut grad = vec![0.0; dim];
        let mut e = energy.eval(&v, &mut grad);
        let mut sum = vec![0.0; dim];
        let mut accepted = 0usize;
        let total = self.burn_in + self.samples;
        let (mut v1, mut g1, mut p) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
        for it in 0..total {
            // A segment's chain can take seconds: a cancel stops it between samples.
            if onbeat_progress::cancelled() {
                return Err(GpdmError::Cancelled);
            }
            for pi in p.iter_mut() {
                *pi = standard_normal(&mut rng);
            }
            let k0: f64 = p.iter().map(|x| 0.5 * x * x).sum();
            v1.copy_from_slice(&v);
            g1.copy_from_slice(&grad);
            let eps = self.step_size;
            let mut e1 = e;
            for _ in 0..self.leapfrog_steps {
                for i in 0..dim {
                    p[i] -= 0.5 * eps * g1[i];
                    v1[i] += eps * p[i];
                }
                e1 = energy.eval(&v1, &mut g1);
                for i in 0..dim {
                    p[i] -= 0.5 * eps * g1[i];
                }
                if !e1.is_finite() {
                    break;
                }
            }
            let k1: f64 = p.iter().map(|x| 0.5 * x * x).sum();
            let log_accept = (e + k0) - (e1 + k1);
            let u: f64 = rng.random::<f64>();
            if e1.is_finite() && (log_accept >= 0.0 || u.ln() < log_accept) {
                v.copy_from_slice(&v1);
                grad.copy_from_slice(&g1);
                e = e1;
                accepted += 1;
            }
            if it >= self.burn_in {
                for i in 0..dim {
                    sum[i] += v[i];
                }
            }
        }
        let mut latent = anchors.clone();
        for k in 0..interior {
            for c in 0..q {
                latent[(k + 1, c)] += energy.tau * sum[k * q + c] / self.samples as f64;
            }
        }
        Ok(SegmentSample {
            latent,
            acceptance: accepted as f64 / total as f64,
        })
    }

    /// Sample a whole re-timed clip: `keys` are `(clip frame, output frame)` pairs with
    /// both increasing strictly; the result has the latent points of output frames
    /// `keys[0].1 ..= keys.last().1` (segments share their key frames).
    pub fn sample_path(
        &self,
        gpdm: &Gpdm,
        keys: &[(f64, usize)],
    ) -> Result<DMatrix<f64>, GpdmError> {
        if keys.len() < 2 {
            return Err(GpdmError::InvalidParameter {
                name: "keys",
                problem: format!("need at least 2 key frames, got {}", keys.len()),
            });
        }
        for (j, w) in keys.windows(2).enumerate() {
            if !(w[1].0 > w[0].0 && w[1].1 > w[0].1) {
                return Err(GpdmError::InvalidParameter {
                    name: "keys",
                    problem: format!(
                        "key {} ({}, {}) does not follow key {j} ({}, {}) in both times",
                        j + 1,
                        w[1].0,
                        w[1].1,
                        w[0].0,
                        w[0].1
                    ),
                });
            }
        }
        let q = gpdm.latent_dim();
        let total = keys[keys.len() - 1].1 - keys[0].1 + 1;
        let mut out = DMatrix::zeros(total, q);
        for (s, w) in keys.windows(2).enumerate() {
            let frames = w[1].1 - w[0].1 + 1;
            let seg = self.sample(gpdm, w[0].0, w[1].0, frames, s as u64)?;
            let offset = w[0].1 - keys[0].1;
            for k in 0..frames {
                for c in 0..q {
                    out[(offset + k, c)] = seg.latent[(k, c)];
                }
            }
        }
        Ok(out)
    }
}

fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller (rand_distr is not needed for one distribution).
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The sampler's energy in whitened coordinates.
struct Energy<'a> {
    /// Per interior point, the local model of `ln sigma^2` at its anchor (None: exact).
    local: Option<Vec<LocalLogVariance>>,
    gpdm: &'a Gpdm,
    anchors: &'a DMatrix<f64>,
    tau: f64,
    /// (tau / tau_a)^2.
    smooth: f64,
    rho: f64,
    /// Weight of the dynamics term.
    dyn_weight: f64,
    /// Training frames advanced per output step, one per consecutive pair of frames.
    rates: Vec<f64>,
}

impl Energy<'_> {
    /// Energy at whitened interior offsets `v` (`interior x q`, row-major) and its gradient.
    fn eval(&self, v: &[f64], grad: &mut [f64]) -> f64 {
        let q = self.anchors.ncols();
        let frames = self.anchors.nrows();
        let interior = frames - 2;
        let mut e = 0.0;
        for i in 0..v.len() {
            e += 0.5 * v[i] * v[i];
            grad[i] = v[i];
        }
        // Smoothness: second differences of v with v = 0 at both endpoints.
        let at = |k: usize, c: usize| -> f64 {
            if k == 0 || k == frames - 1 {
                0.0
            } else {
                v[(k - 1) * q + c]
            }
        };
        for k in 1..frames - 1 {
            for c in 0..q {
                let d2 = at(k + 1, c) - 2.0 * at(k, c) + at(k - 1, c);
                e += 0.5 * self.smooth * d2 * d2;
                let s = self.smooth * d2;
                if k >= 2 {
                    grad[(k - 2) * q + c] += s;
                }
                grad[(k - 1) * q + c] -= 2.0 * s;
                if k < interior {
                    grad[k * q + c] += s;
                }
            }
        }
        if let (Some(local), true) = (&self.local, self.rho > 0.0) {
            // rho/2 (ln s(a) + g.d + d^T H d / 2) with d = tau v.
            for (k, m) in local.iter().enumerate() {
                let d: Vec<f64> = (0..q).map(|c| self.tau * v[k * q + c]).collect();
                let mut quad = 0.0;
                for a in 0..q {
                    let hd: f64 = (0..q).map(|b| m.hessian[(a, b)] * d[b]).sum();
                    quad += d[a] * hd;
                    grad[k * q + a] += 0.5 * self.rho * self.tau * (m.gradient[a] + hd);
                }
                let lin: f64 = (0..q).map(|a| m.gradient[a] * d[a]).sum();
                e += 0.5 * self.rho * (m.value + lin + 0.5 * quad);
            }
        } else if self.rho > 0.0 {
            let u = DMatrix::from_fn(interior, q, |k, c| {
                self.anchors[(k + 1, c)] + self.tau * v[k * q + c]
            });
            let kx = self.gpdm.cross_kernel(&u);
            let kinv = self.gpdm.kinv();
            let mut w = DMatrix::zeros(kx.nrows(), kx.ncols());
            gemm(1.0, kinv, &kx, 0.0, &mut w);
            let pose = &self.gpdm.model().kernel_pose;
            let s0 = pose.self_variance();
            let x = self.gpdm.latent();
            for k in 0..interior {
                let kc = kx.column(k);
                let wc = w.column(k);
                let var = (s0 - kc.dot(&wc)).max(1e-300);
                e += self.rho * 0.5 * var.ln();
                // d var/du = 2 gamma sum_i w_i k_i (u - x_i).
                let f = self.rho * 0.5 / var * 2.0 * pose.inverse_width * self.tau;
                for c in 0..q {
                    let mut s = 0.0;
                    for i in 0..x.nrows() {
                        s += wc[i] * kc[i] * (u[(k, c)] - x[(i, c)]);
                    }
                    grad[k * q + c] += f * s;
                }
            }
        }
        if self.dyn_weight > 0.0 {
            e += self.dynamics_term(v, grad);
        }
        e
    }

    /// `w/2 sum_k |u_k - (1 - r_k) u_{k-1} - r_k mu_X(u_{k-1})|^2 / tau^2`: each output step
    /// should be the learned one-frame step `mu_X(u) - u` scaled by the segment's rate.
    fn dynamics_term(&self, v: &[f64], grad: &mut [f64]) -> f64 {
        let q = self.anchors.ncols();
        let frames = self.anchors.nrows();
        let point = |k: usize| -> Vec<f64> {
            (0..q)
                .map(|c| {
                    let off = if k == 0 || k == frames - 1 {
                        0.0
                    } else {
                        self.tau * v[(k - 1) * q + c]
                    };
                    self.anchors[(k, c)] + off
                })
                .collect()
        };
        let scale = self.dyn_weight / (self.tau * self.tau);
        let mut e = 0.0;
        let mut prev = point(0);
        for k in 1..frames {
            let cur = point(k);
            let r = self.rates[k - 1];
            let (mu, jac) = self.gpdm.dynamics_mean(&prev);
            let err: Vec<f64> = (0..q)
                .map(|c| cur[c] - (1.0 - r) * prev[c] - r * mu[c])
                .collect();
            e += 0.5 * scale * err.iter().map(|x| x * x).sum::<f64>();
            // d/du_k = scale err; d/du_{k-1} = -scale ((1 - r) I + r J)^T err; dv = tau du.
            if k < frames - 1 {
                for c in 0..q {
                    grad[(k - 1) * q + c] += self.tau * scale * err[c];
                }
            }
            if k >= 2 {
                for c in 0..q {
                    let mut s = (1.0 - r) * err[c];
                    for a in 0..q {
                        s += r * jac[(a, c)] * err[a];
                    }
                    grad[(k - 2) * q + c] -= self.tau * scale * s;
                }
            }
            prev = cur;
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GpdmParams;

    #[test]
    fn energy_gradient_matches_finite_differences() {
        let y = DMatrix::from_fn(40, 6, |t, j| {
            let phi = std::f64::consts::TAU * t as f64 / 20.0;
            (phi + j as f64).sin() + 0.2 * (2.0 * phi + 0.3 * j as f64).cos()
        });
        // Few iterations: with a large noise precision sigma^2 = k(x,x) - k^T K^-1 k
        // cancels to ~1e-5 and finite differences of ln sigma^2 drown in round-off.
        let gpdm = GpdmParams::new().max_iterations(5).fit(&y).unwrap();
        let frames = 9;
        let times: Vec<f64> = (0..frames).map(|k| 3.0 + 1.7 * k as f64).collect();
        let mut anchors = DMatrix::zeros(frames, 3);
        for (k, t) in times.iter().enumerate() {
            let p = SegmentSampler::path_point(&gpdm, *t);
            for c in 0..3 {
                anchors[(k, c)] = p[c];
            }
        }
        let local: Vec<LocalLogVariance> = (1..frames - 1)
            .map(|k| {
                let a: Vec<f64> = anchors.row(k).iter().copied().collect();
                local_log_variance(&gpdm, &a)
            })
            .collect();
        for (rho, dyn_weight, local) in [
            (0.0, 0.0, None),
            (1.0, 0.0, None),
            (0.0, 0.7, None),
            (1.0, 0.7, None),
            (1.0, 0.7, Some(local)),
        ] {
            let energy = Energy {
                local,
                gpdm: &gpdm,
                anchors: &anchors,
                tau: 0.05,
                smooth: 6.0,
                rho,
                dyn_weight,
                rates: vec![1.7; frames - 1],
            };
            let dim = (frames - 2) * 3;
            let v: Vec<f64> = (0..dim).map(|i| ((i * 7) % 5) as f64 * 0.2 - 0.4).collect();
            let mut g = vec![0.0; dim];
            energy.eval(&v, &mut g);
            let mut scratch = vec![0.0; dim];
            for i in 0..dim {
                let h = 1e-5;
                let mut vp = v.clone();
                vp[i] += h;
                let fp = energy.eval(&vp, &mut scratch);
                vp[i] -= 2.0 * h;
                let fm = energy.eval(&vp, &mut scratch);
                let fd = (fp - fm) / (2.0 * h);
                assert!(
                    (fd - g[i]).abs() <= 1e-4 * g[i].abs().max(1.0),
                    "rho {rho} dynamics {dyn_weight} component {i}: analytic {} vs finite {fd}",
                    g[i]
                );
            }
        }
    }
}
