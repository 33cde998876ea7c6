//! The GPDM re-timing method (`--method gpdm`), beside the warp: re-timing in the latent space of a GPDM of the target
//! (ALGORITHM.md section 4, "gpdm", and section 5).
//!
//! 1. The target is brought to the analysis rate R and encoded as channel vectors by
//!    onbeat-retime's [`ChannelEncoding`] (joint rotations as continuous rotation vectors,
//!    root height, root velocity in its heading frame, heading rate). Rotation columns are
//!    in radians; the other columns are rescaled so that their spread matches the mean
//!    spread of the rotation columns (a root speed in units/s would otherwise dominate the
//!    kernel), and scaled back after prediction.
//! 2. A GPDM is learned on that matrix ([`GpdmParams`], default stopping rule).
//! 3. The time map through the matched pairs gives, for every output frame at R, the
//!    target frame it shows. Between two consecutive keys (the matched pairs, plus the
//!    first and last output frames) the segment is re-timed in latent space: endpoints
//!    fixed at the learned latent points, interior points drawn by the seeded HMC sampler
//!    around anchors equally spaced in time along the learned path (the paper's rule).
//!    Measured on 60_10 -> 02_01 (`examples/gpdm_joins.rs`): beat offsets [0, 0, -1, 1],
//!    joint acceleration at the four joins 3.0, 2.0, 4.8, 5.6 against 3.4, 2.3, 7.7, 6.6
//!    for the warp; anchoring at a monotone cubic time map's frames instead gave slightly
//!    larger join accelerations, so it is only an option (`GpdmRetimeParams::follow_map`). Consecutive segments share their key frame,
//!    so the joined latent path has no jump.
//! 4. Poses by mean prediction, the predictive variance per frame as reliability, the
//!    rate channels scaled by the local playback speed, decoded back to a motion (root
//!    motion integrated from the velocity channels: the output's root covers the target's
//!    ground, 56.22 vs 56.23 units on 60_10 -> 02_01), resampled to the output rate when
//!    it differs from R. Output poses stay near the target's: mean distance to the
//!    nearest target pose 0.087 (warp 0.067; 0.22 before the speed scaling).

use nalgebra::DMatrix;
use onbeat_gpdm::{Gpdm, GpdmError, GpdmParams, SegmentSampler};
use onbeat_motion::{Motion, MotionError};
use thiserror::Error;

use crate::{ChannelEncoding, Column, Interpolation, RetimeError, TimeMap};

/// What can go wrong in the GPDM re-timing (the caller names the input).
#[derive(Debug, Error)]
pub enum GpdmRetimeError {
    /// Resampling the target failed.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// Encoding, time map or decoding failed.
    #[error("re-timing: {0}")]
    Retime(#[from] RetimeError),
    /// Learning or sampling the GPDM failed.
    #[error("GPDM: {0}")]
    Model(#[from] GpdmError),
    /// The matches do not describe a re-timing.
    #[error("GPDM re-timing: no matched feature points")]
    NoMatches,
}

/// What `transfer --method gpdm` adds to the report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GpdmSummary {
    /// Objective at the learned parameters.
    pub objective: f64,
    /// Objective at the PCA start.
    pub objective_initial: f64,
    /// L-BFGS iterations.
    pub iterations: usize,
    /// Training wall-clock seconds.
    pub training_seconds: f64,
    /// Training frames (after subsampling) and pose dimension.
    pub training_frames: usize,
    pub pose_dim: usize,
}

/// What the GPDM learns from a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channels {
    /// The channel vectors of [`ChannelEncoding`] (what `--method gpdm` re-times), with
    /// the non-rotation columns rescaled as in [`retime_gpdm`].
    Angles,
    /// Global joint positions minus the root's, non-root joints, x y z per joint: the
    /// paper's representation (and that of the shared CSV oracle), for analysis.
    Positions,
}

/// The training matrix (one frame a row) of `motion`. With `bone_ends` (ASF/AMC data,
/// whose joints sit at their bone's start) a joint's position is its bone's end, as in
/// CMU's data (frames 14:149, 0-based, of 02_01.amc give the oracle matrix).
pub fn training_matrix(
    motion: &Motion,
    channels: Channels,
    bone_ends: bool,
) -> Result<DMatrix<f64>, GpdmRetimeError> {
    match channels {
        Channels::Angles => {
            let encoding = ChannelEncoding::fit(motion, motion.up.unit())?;
            let mut y = encoding.encode(motion)?;
            let scales = column_scales(encoding.columns(), &y);
            for (k, s) in scales.iter().enumerate() {
                y.column_mut(k).unscale_mut(*s);
            }
            Ok(y)
        }
        Channels::Positions => {
            // ASF/AMC joints sit at their bone's start; CMU's (and the paper's) joint
            // positions are the bone ends: the first child's start, or the end site.
            let skeleton = &motion.skeleton;
            let count = skeleton.len();
            let first_child: Vec<Option<usize>> = (0..count)
                .map(|j| (0..count).find(|&c| skeleton.joints[c].parent == Some(j)))
                .collect();
            let p = motion.positions();
            let (ends, end_data) = motion.end_site_positions();
            let joints: Vec<usize> = (0..count).filter(|&j| j != p.root).collect();
            Ok(DMatrix::from_fn(p.frames(), 3 * joints.len(), |i, c| {
                let j = joints[c / 3];
                let frame = p.frame(i);
                let point = if !bone_ends {
                    frame[j]
                } else if let Some(child) = first_child[j] {
                    frame[child]
                } else if let Some(k) = ends.iter().position(|&e| e == j) {
                    end_data[i * ends.len() + k]
                } else {
                    frame[j]
                };
                point[c % 3] - frame[p.root][c % 3]
            }))
        }
    }
}

/// How the GPDM method re-times: the rates and time map of the pipeline, the model's
/// learning parameters and the seeded segment sampler.
#[derive(Debug, Clone)]
pub struct GpdmRetimeParams {
    /// The analysis rate R (the matches are in its frames).
    pub fps: f64,
    /// The output rate.
    pub output_fps: f64,
    /// The time map between matched pairs.
    pub interpolation: Interpolation,
    /// How the GPDM is learned.
    pub model: GpdmParams,
    /// How each segment is drawn (seeded).
    pub sampler: SegmentSampler,
    /// Anchors at the time map's target frames (else equally spaced between the keys).
    pub follow_map: bool,
}

impl GpdmRetimeParams {
    /// Default model and sampler seeded by `seed`, anchors equally spaced.
    pub fn new(fps: f64, output_fps: f64, interpolation: Interpolation, seed: u64) -> Self {
        GpdmRetimeParams {
            fps,
            output_fps,
            interpolation,
            model: GpdmParams::new(),
            sampler: SegmentSampler::new().seed(seed),
            follow_map: false,
        }
    }
}

/// The re-timed target and the GPDM that produced it.
#[derive(Debug, Clone)]
pub struct GpdmRetimed {
    /// The re-timed target (at the output rate).
    pub motion: Motion,
    /// Output seconds -> target seconds.
    pub time_map: TimeMap,
    /// Target time (seconds) shown at every output frame.
    pub target_times: Vec<f64>,
    /// Per-output-frame predictive variance (the reliability of each pose).
    pub variance: Vec<f64>,
    /// The learned model (its `model()` has the objective, iterations and seconds).
    pub gpdm: Gpdm,
    /// Per-column scale applied before learning (channel value = model value * scale).
    pub column_scales: Vec<f64>,
}

impl GpdmRetimed {
    /// Objective at the learned parameters.
    pub fn objective(&self) -> f64 {
        self.gpdm.model().objective
    }
    /// Training wall-clock seconds.
    pub fn training_seconds(&self) -> f64 {
        self.gpdm.model().seconds
    }
    /// What the report says of the model.
    pub fn summary(&self) -> GpdmSummary {
        let m = self.gpdm.model();
        GpdmSummary {
            objective: m.objective,
            objective_initial: m.objective_initial,
            iterations: m.iterations,
            training_seconds: m.seconds,
            training_frames: self.gpdm.latent().nrows(),
            pose_dim: self.gpdm.pose_dim(),
        }
    }
}

/// Column scales: 1 for rotations, mean rotation spread / own spread for the others.
fn column_scales(columns: &[Column], y: &DMatrix<f64>) -> Vec<f64> {
    let std = |k: usize| {
        let c = y.column(k);
        let m = c.mean();
        (c.iter().map(|v| (v - m).powi(2)).sum::<f64>() / c.len().max(1) as f64).sqrt()
    };
    let rot: Vec<f64> = columns
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c, Column::Rotation { .. }))
        .map(|(k, _)| std(k))
        .collect();
    let reference = if rot.is_empty() {
        1.0
    } else {
        rot.iter().sum::<f64>() / rot.len() as f64
    };
    columns
        .iter()
        .enumerate()
        .map(|(k, c)| match c {
            Column::Rotation { .. } => 1.0,
            _ => {
                let s = std(k);
                if s > 1e-12 && reference > 0.0 {
                    s / reference
                } else {
                    1.0
                }
            }
        })
        .collect()
}

/// Re-times `target` through `matches` (analysis frames `(feature point, beat)`) in the
/// latent space of a GPDM learned with `params.model`, sampling with `params.sampler`.
pub fn retime_gpdm(
    target: &Motion,
    matches: &[(usize, usize)],
    params: &GpdmRetimeParams,
) -> Result<GpdmRetimed, GpdmRetimeError> {
    let r = params.fps;
    if matches.is_empty() {
        return Err(GpdmRetimeError::NoMatches);
    }
    // Both parameter sets checked once, before any work: every segment below samples
    // with the checked sampler and never re-checks it.
    let model = params.model.check_ref()?;
    let (sampler, follow_map) = (params.sampler.check_ref()?, params.follow_map);
    let at_r = target.resample(r)?;
    let up = target.up.unit();
    let encoding = ChannelEncoding::fit(&at_r, up)?;
    let start = encoding.start_of(&at_r)?;
    let mut y = encoding.encode(&at_r)?;
    let scales = column_scales(encoding.columns(), &y);
    for (k, s) in scales.iter().enumerate() {
        y.column_mut(k).unscale_mut(*s);
    }
    let gpdm = onbeat_progress::span("GPDM training", 0.0, 0.85, || model.fit(&y))?;

    // Time map and the target frame (at R) shown at every output frame (at R).
    let pairs: Vec<(f64, f64)> = matches
        .iter()
        .map(|&(v, u)| (v as f64 / r, u as f64 / r))
        .collect();
    let map = TimeMap::new(&pairs, params.interpolation, at_r.duration())?;
    let frames = (map.output_end() * r + 1e-9).floor() as usize + 1;
    let last = gpdm.last_clip_frame();
    let shown: Vec<f64> = map
        .sample(r, frames)
        .iter()
        .map(|t| (t * r).clamp(0.0, last))
        .collect();
    // Keys: first output frame, the matched beats, last output frame.
    let mut keys: Vec<(f64, usize)> = vec![(shown[0], 0)];
    for &(v, u) in matches {
        if u > keys[keys.len() - 1].1 && u < frames {
            keys.push(((v as f64).min(last), u));
        }
    }
    if frames - 1 > keys[keys.len() - 1].1 {
        keys.push((shown[frames - 1], frames - 1));
    }
    let q = gpdm.latent_dim();
    let mut latent = DMatrix::zeros(frames, q);
    for (s, w) in keys.windows(2).enumerate() {
        if onbeat_progress::cancelled() {
            return Err(GpdmError::Cancelled.into());
        }
        onbeat_progress::report(
            "GPDM sampling",
            0.85 + 0.15 * s as f64 / (keys.len() - 1) as f64,
        );
        let ((t0, f0), (t1, f1)) = (w[0], w[1]);
        let n = f1 - f0 + 1;
        if t1 > t0 {
            // Anchors at the time map's target frames: equally spaced for a linear map,
            // and with a speed continuous across joins for the monotone cubic one.
            let mut times: Vec<f64> = if follow_map {
                shown[f0..=f1].to_vec()
            } else {
                (0..n)
                    .map(|k| t0 + (t1 - t0) * k as f64 / (n - 1) as f64)
                    .collect()
            };
            times[0] = t0;
            times[n - 1] = t1;
            let seg = sampler.sample_times(&gpdm, &times, s as u64)?;
            for k in 0..n {
                latent.row_mut(f0 + k).copy_from(&seg.latent.row(k));
            }
        } else {
            // The time map holds the target still here (clamped at an end): hold the pose.
            let p = SegmentSampler::path_point(&gpdm, t0);
            for k in 0..n {
                for c in 0..q {
                    latent[(f0 + k, c)] = p[c];
                }
            }
        }
    }
    if keys.len() == 1 {
        let p = SegmentSampler::path_point(&gpdm, keys[0].0);
        for c in 0..q {
            latent[(0, c)] = p[c];
        }
    }
    let (mut poses, variance) = gpdm.predict_many(&latent)?;
    for (k, s) in scales.iter().enumerate() {
        poses.column_mut(k).scale_mut(*s);
    }
    // The rate channels (root velocity, heading rate) are per second of the *target*:
    // an output frame that advances the target by s frames must move and turn s times
    // as far, so that a slower step covers the same ground and turns by the same angle
    // (without this, 60_10 -> 02_01 drifted in heading: nearest-pose error 0.22 against
    // 0.07 for the warp).
    let speed: Vec<f64> = (0..frames)
        .map(|k| {
            let k = k.min(frames.saturating_sub(2));
            if frames < 2 {
                1.0
            } else {
                shown[k + 1] - shown[k]
            }
        })
        .collect();
    for (c, column) in encoding.columns().iter().enumerate() {
        if matches!(column, Column::RootVelocity { .. } | Column::HeadingRate) {
            for (k, s) in speed.iter().enumerate() {
                poses[(k, c)] *= s;
            }
        }
    }
    let mut motion = encoding.decode(&poses, r, &start)?;
    motion.name = target.name.clone();
    let output_fps = params.output_fps;
    let (motion, variance) = if (output_fps - r).abs() > 1e-9 * r {
        let out = motion.resample(output_fps)?;
        let var = (0..out.frames())
            .map(|i| {
                let f = (i as f64 * r / output_fps).min((frames - 1) as f64);
                let a = f.floor() as usize;
                let b = (a + 1).min(frames - 1);
                let u = f - a as f64;
                variance[a] * (1.0 - u) + variance[b] * u
            })
            .collect();
        (out, var)
    } else {
        (motion, variance)
    };
    let target_times = map.sample(output_fps, motion.frames());
    Ok(GpdmRetimed {
        motion,
        time_map: map,
        target_times,
        variance,
        gpdm,
        column_scales: scales,
    })
}
