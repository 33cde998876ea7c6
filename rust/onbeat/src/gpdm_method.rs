//! `--method gpdm`: re-timing in the latent space of a GPDM of the target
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
//!    larger join accelerations, so it is only an option (`retime_gpdm_with`). Consecutive segments share their key frame,
//!    so the joined latent path has no jump.
//! 4. Poses by mean prediction, the predictive variance per frame as reliability, the
//!    rate channels scaled by the local playback speed, decoded back to a motion (root
//!    motion integrated from the velocity channels: the output's root covers the target's
//!    ground, 56.22 vs 56.23 units on 60_10 -> 02_01), resampled to the output rate when
//!    it differs from R. Output poses stay near the target's: mean distance to the
//!    nearest target pose 0.087 (warp 0.067; 0.22 before the speed scaling).

use std::path::Path;

use nalgebra::DMatrix;
pub use onbeat_gpdm;
use onbeat_gpdm::{read_matrix_csv, Gpdm, GpdmError, GpdmParams, SegmentSampler};
use onbeat_motion::{Axis, Motion, MotionError};
use onbeat_retime::{ChannelEncoding, Column, RetimeError, TimeMap};
use thiserror::Error;

use crate::options::TransferOptions;
use crate::transfer::Retimed;

/// What can go wrong in the GPDM re-timing.
#[derive(Debug, Error)]
pub enum GpdmMethodError {
    /// Resampling the target failed.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// Encoding, time map or decoding failed on `input`.
    #[error("{input}: re-timing: {source}")]
    Retime {
        input: String,
        #[source]
        source: RetimeError,
    },
    /// Learning or sampling the GPDM failed on `input`.
    #[error("{input}: GPDM: {source}")]
    Gpdm {
        input: String,
        #[source]
        source: GpdmError,
    },
    /// The matches do not describe a re-timing.
    #[error("{input}: GPDM re-timing: {reason}")]
    Matches { input: String, reason: String },
    /// Loading a motion file failed.
    #[error(transparent)]
    Pipeline(#[from] crate::Error),
    /// The requested frame range is not inside the clip.
    #[error("{input}: frames {from}:{to} are not inside its {frames} frames")]
    Frames {
        input: String,
        from: usize,
        to: usize,
        frames: usize,
    },
}

impl From<GpdmMethodError> for crate::Error {
    /// Until the pipeline's error enum has a GPDM variant, GPDM failures travel as an
    /// `Output` error whose message is the full GPDM message (it names the input).
    fn from(e: GpdmMethodError) -> Self {
        match e {
            GpdmMethodError::Pipeline(inner) => inner,
            GpdmMethodError::Motion(m) => crate::Error::Motion(m),
            other => crate::Error::Output {
                path: "gpdm".to_string(),
                reason: other.to_string(),
            },
        }
    }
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

/// The hook for [`crate::transfer::retime`]'s `Method::Gpdm` arm: the same signature as
/// the warp path, default GPDM parameters, sampler seeded by `options.seed()`.
pub fn retime_method_gpdm(
    target: &Motion,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    target_name: &str,
) -> crate::Result<(Retimed, GpdmSummary)> {
    let out = retime_gpdm(target, matches, options, &GpdmParams::new(), target_name)?;
    let m = out.gpdm.model();
    let summary = GpdmSummary {
        objective: m.objective,
        objective_initial: m.objective_initial,
        iterations: m.iterations,
        training_seconds: m.seconds,
        training_frames: out.gpdm.latent().nrows(),
        pose_dim: out.gpdm.pose_dim(),
    };
    Ok((out.retimed, summary))
}

/// What the GPDM learns from a motion file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channels {
    /// The channel vectors of [`ChannelEncoding`] (what `--method gpdm` re-times), with
    /// the non-rotation columns rescaled as in [`retime_gpdm`].
    Angles,
    /// Global joint positions minus the root's, non-root joints, x y z per joint: the
    /// paper's representation (and that of the shared CSV oracle), for analysis. For AMC
    /// files the joint of a bone is its end, as in CMU's data (frames 14:149, 0-based, of
    /// 02_01.amc give the oracle matrix).
    Positions,
}

/// Where a GPDM training matrix comes from.
#[derive(Debug, Clone, Default)]
pub struct TrainingInput<'a> {
    /// Inclusive frame range of the file (before any resampling).
    pub frames: Option<(usize, usize)>,
    /// The file's real rate, overriding its header.
    pub input_fps: Option<f64>,
    /// Rate to resample to (default: the file's own).
    pub fps: Option<f64>,
    /// ASF skeleton of an AMC file.
    pub asf: Option<&'a Path>,
    /// World up axis override.
    pub up: Option<Axis>,
}

/// The training matrix (one frame a row) of a motion file or a `.csv` matrix (taken as
/// the pose vectors as they are; the trainer centres them).
pub fn training_matrix(
    path: &Path,
    channels: Channels,
    input: &TrainingInput,
) -> Result<DMatrix<f64>, GpdmMethodError> {
    let name = crate::files::display_name(path);
    let range = |n: usize| -> Result<(usize, usize), GpdmMethodError> {
        match input.frames {
            None => Ok((0, n.saturating_sub(1))),
            Some((a, b)) if a <= b && b < n => Ok((a, b)),
            Some((a, b)) => Err(GpdmMethodError::Frames {
                input: name.clone(),
                from: a,
                to: b,
                frames: n,
            }),
        }
    };
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        let y = read_matrix_csv(path).map_err(|source| GpdmMethodError::Gpdm {
            input: name.clone(),
            source,
        })?;
        let (a, b) = range(y.nrows())?;
        return Ok(y.rows(a, b - a + 1).clone_owned());
    }
    let mut motion = crate::files::load_motion(path, input.input_fps, input.asf, input.up)?;
    let (a, b) = range(motion.frames())?;
    motion.poses = motion.poses[a..=b].to_vec();
    if let Some(fps) = input.fps {
        motion = motion.resample(fps)?;
    }
    match channels {
        Channels::Angles => {
            let encoding = ChannelEncoding::fit(&motion, motion.up.unit()).map_err(|source| {
                GpdmMethodError::Retime {
                    input: name.clone(),
                    source,
                }
            })?;
            let mut y = encoding
                .encode(&motion)
                .map_err(|source| GpdmMethodError::Retime {
                    input: name.clone(),
                    source,
                })?;
            let scales = column_scales(encoding.columns(), &y);
            for (k, s) in scales.iter().enumerate() {
                y.column_mut(k).unscale_mut(*s);
            }
            Ok(y)
        }
        Channels::Positions => {
            // ASF/AMC joints sit at their bone's start; CMU's (and the paper's) joint
            // positions are the bone ends: the first child's start, or the end site.
            let bone_ends = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("amc"));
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

/// The re-timed target and the GPDM that produced it.
#[derive(Debug, Clone)]
pub struct GpdmRetimed {
    /// Motion, time map, target times and per-frame variance (at the output rate).
    pub retimed: Retimed,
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
/// latent space of a GPDM learned with `params`, sampling with the default sampler
/// seeded by `options.seed()`.
pub fn retime_gpdm(
    target: &Motion,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    params: &GpdmParams,
    target_name: &str,
) -> Result<GpdmRetimed, GpdmMethodError> {
    let sampler = SegmentSampler::new().seed(options.seed());
    retime_gpdm_with(
        target,
        matches,
        options,
        params,
        &sampler,
        false,
        target_name,
    )
}

/// [`retime_gpdm`] with an explicit sampler; `follow_map` places the anchors at the time
/// map's target frames (else equally spaced between the keys).
pub fn retime_gpdm_with(
    target: &Motion,
    matches: &[(usize, usize)],
    options: &TransferOptions,
    params: &GpdmParams,
    sampler: &SegmentSampler,
    follow_map: bool,
    target_name: &str,
) -> Result<GpdmRetimed, GpdmMethodError> {
    let r = options.fps();
    let retime_err = |source| GpdmMethodError::Retime {
        input: target_name.to_string(),
        source,
    };
    let gpdm_err = |source| GpdmMethodError::Gpdm {
        input: target_name.to_string(),
        source,
    };
    if matches.is_empty() {
        return Err(GpdmMethodError::Matches {
            input: target_name.to_string(),
            reason: "no matched feature points".into(),
        });
    }
    let at_r = target.resample(r)?;
    let up = target.up.unit();
    let encoding = ChannelEncoding::fit(&at_r, up).map_err(retime_err)?;
    let start = encoding.start_of(&at_r).map_err(retime_err)?;
    let mut y = encoding.encode(&at_r).map_err(retime_err)?;
    let scales = column_scales(encoding.columns(), &y);
    for (k, s) in scales.iter().enumerate() {
        y.column_mut(k).unscale_mut(*s);
    }
    let gpdm =
        onbeat_progress::span("GPDM training", 0.0, 0.85, || params.fit(&y)).map_err(gpdm_err)?;

    // Time map and the target frame (at R) shown at every output frame (at R).
    let pairs: Vec<(f64, f64)> = matches
        .iter()
        .map(|&(v, u)| (v as f64 / r, u as f64 / r))
        .collect();
    let map = TimeMap::new(&pairs, options.interpolation(), at_r.duration()).map_err(retime_err)?;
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
            return Err(gpdm_err(GpdmError::Cancelled));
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
            let seg = sampler
                .sample_times(&gpdm, &times, s as u64)
                .map_err(gpdm_err)?;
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
    let (mut poses, variance) = gpdm.predict_many(&latent).map_err(gpdm_err)?;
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
    let mut motion = encoding.decode(&poses, r, &start).map_err(retime_err)?;
    motion.name = target.name.clone();
    let output_fps = options.output_fps();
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
        retimed: Retimed {
            motion,
            time_map: map,
            target_times,
            variance: Some(variance),
        },
        gpdm,
        column_scales: scales,
    })
}
