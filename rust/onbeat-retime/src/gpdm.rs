//! The GPDM re-timing method (`--method gpdm`), beside the warp: re-timing in the latent space of a GPDM of the target
//! (ALGORITHM.md section 4, "gpdm", and section 5).
//!
//! 1. The target is brought to the analysis rate R and encoded as channel vectors by
//!    onbeat-retime's [`ChannelEncoding`] (joint rotations as continuous rotation vectors,
//!    root height, root velocity in its heading frame, heading rate). Rotation columns are
//!    in radians; the other columns are rescaled so that their spread matches the mean
//!    spread of the rotation columns (a root speed in units/s would otherwise dominate the
//!    kernel), and scaled back after prediction.
//! 2. A GPDM is learned on that matrix ([`onbeat_gpdm::GpdmParams`], default stopping rule), on at most
//!    [`GpdmRetimeParams::training_frames`] frames: a longer (e.g. continued, looped)
//!    target is subsampled to every k-th frame, so that training (`O(N^3)` per
//!    evaluation) and sampling (`O(N^2)` per latent point) stay bounded whatever its
//!    length.
//! 3. The time map through the matched pairs gives, for every output frame at R, the
//!    target frame it shows. Between two consecutive keys (the matched pairs, plus the
//!    first and last output frames) the latent segment is drawn by the seeded HMC sampler
//!    ([`onbeat_gpdm::SegmentSampler`]) with both endpoints fixed at the learned latent
//!    points of the key frames.
//! 4. Poses: [`GpdmPoses::Residual`] (the default, [`crate::gpdm_residual`]) or the
//!    paper's plain mean prediction [`GpdmPoses::Mean`] ([`crate::gpdm_mean`]); the
//!    predictive variance at each output frame's latent point is the reliability.
//!
//! Why the residual form. The plain mean prediction `mu(x)` is what the paper describes,
//! but measured on the development pairs (`cargo run --release -p onbeat --example
//! gpdm_quality`) it misses the warp's beat hits, leaves the target's poses (between two
//! learned latent points the GP mean is not the pose between their frames: nearest-pose
//! error p95 up to several % of body height) and jumps at the joins, where neighbouring
//! segments meet with different latent velocities. The residual form keeps the paper's
//! latent re-sampling and mean prediction but uses them for what the model adds to the
//! target's own pose: output = the warp's pose at the frame the time map shows, plus the
//! change `mu(x) - mu(a)` the sampled latent point `x` makes to the mean prediction at its
//! anchor `a` (the learned path at that frame). Anchors follow the time map, the part of
//! `x - a` along the learned path is removed (moving along the path is moving in time,
//! which is the time map's job), and the change fades in and out of each segment with a
//! squared Hann window: zero, with zero velocity and curvature, at every key, so a join
//! is continuous in pose and velocity and the feature points stay near where the warp
//! puts them (the facade, `onbeat`'s `gpdm_hits`, keeps the warp's segments where they do
//! not). Root motion is the warp's (integrated over the exact fractional target interval
//! of each output frame).

use nalgebra::DMatrix;
use onbeat_gpdm::{Gpdm, GpdmError, ValidGpdmParams, ValidSegmentSampler};
use onbeat_motion::{Motion, MotionError};
use onbeat_params::ParamGuard;
use thiserror::Error;

use crate::{ChannelEncoding, Column, Interpolation, RetimeError, RootStart, TimeMap, ValidMotion};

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
    /// Output frames that show the warp's pose instead of the model's: the segments
    /// where the model's change would move a key moment off its beat or make a loop join
    /// jump (set by the transfer; 0 from the re-timing alone).
    pub warp_frames: usize,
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
            let motion = ValidMotion::check(motion)?;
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

/// Checked parameters of the GPDM method ([`GpdmRetimeParams::check`]): the type that
/// re-times, holding the checked model and sampler, so that no segment re-checks them.
#[derive(Debug, Clone)]
pub struct ValidGpdmRetimeParams {
    /// The analysis rate R (the matches are in its frames).
    pub(crate) fps: f64,
    /// The output rate.
    pub(crate) output_fps: f64,
    /// The time map between matched pairs.
    pub(crate) interpolation: Interpolation,
    /// How the GPDM is learned.
    pub(crate) model: ValidGpdmParams,
    /// How each segment is drawn (seeded).
    pub(crate) sampler: ValidSegmentSampler,
    /// [`GpdmPoses::Mean`] only: anchors at the time map's target frames (else equally
    /// spaced between the keys). The residual form always follows the map (its base pose
    /// is the warp's).
    pub(crate) follow_map: bool,
    /// How latent points become poses.
    pub(crate) poses: GpdmPoses,
    /// Most frames the GPDM is trained on (a longer target is subsampled; >= 3).
    pub(crate) training_frames: usize,
    /// Output duration in seconds; `None` plays until the time map reaches the target's
    /// end (as [`crate::WarpParams::duration`]).
    pub(crate) duration: Option<f64>,
    /// The time map's slowest lead-in ([`TimeMap::with_slowest_lead_in`]).
    pub(crate) slowest_lead_in: f64,
}

/// How the GPDM method re-times: the rates and time map of the pipeline, the model's
/// learning parameters and the seeded segment sampler (unchecked; setters that cannot
/// fail, the convention of [`onbeat_params::ParamGuard`]). The model and the sampler
/// come checked, by their own crate's check.
#[derive(Debug, Clone)]
pub struct GpdmRetimeParams(ValidGpdmRetimeParams);

/// How the GPDM method turns sampled latent points into poses (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GpdmPoses {
    /// The warp's pose plus the model's change `mu(x) - mu(anchor)`, faded to zero at the
    /// keys (the default).
    #[default]
    Residual,
    /// The paper's plain mean prediction `mu(x)`, decoded, root motion from the predicted
    /// velocity channels (for comparison).
    Mean,
}

/// The share of the re-timing's progress bar given to training; the rest is the segment
/// sampling, reported segment by segment. Training is bounded by [`TRAINING_FRAMES`] while
/// sampling grows with the output: 60_10 onto 131_01 at 60 fps (a 19.9 s output) trained
/// in 0.29 s and sampled in 16 s, so with the old 85 % share the bar stood still for 98 %
/// of the time.
pub(crate) const TRAINING_SHARE: f64 = 0.1;

/// The progress of the re-timing after segment `s` of `segments` is sampled.
pub(crate) fn sampling_progress(s: usize, segments: usize) -> f64 {
    TRAINING_SHARE + (1.0 - TRAINING_SHARE) * s as f64 / segments.max(1) as f64
}

/// Default [`GpdmRetimeParams::training_frames`]: measured on the development pairs
/// (`examples/gpdm_quality.rs`), see the crate README.
pub const TRAINING_FRAMES: usize = 200;

impl GpdmRetimeParams {
    /// Default model and sampler seeded by `seed`, residual poses, at most
    /// [`TRAINING_FRAMES`] training frames, the whole map's duration.
    pub fn new(fps: f64, output_fps: f64, interpolation: Interpolation, seed: u64) -> Self {
        GpdmRetimeParams(ValidGpdmRetimeParams {
            fps,
            output_fps,
            interpolation,
            model: ValidGpdmParams::default(),
            sampler: ValidSegmentSampler::seeded(seed),
            follow_map: false,
            poses: GpdmPoses::default(),
            training_frames: TRAINING_FRAMES,
            duration: None,
            slowest_lead_in: 0.0,
        })
    }

    /// How the GPDM is learned (default: [`onbeat_gpdm::GpdmParams::new`]).
    pub fn model(mut self, model: ValidGpdmParams) -> Self {
        self.0.model = model;
        self
    }

    /// How each segment is drawn (default: the default sampler with the seed of `new`).
    pub fn sampler(mut self, sampler: ValidSegmentSampler) -> Self {
        self.0.sampler = sampler;
        self
    }

    /// [`GpdmPoses::Mean`] only: anchors at the time map's target frames (else, the
    /// default, equally spaced between the keys). The residual form always follows the
    /// map (its base pose is the warp's).
    pub fn follow_map(mut self, on: bool) -> Self {
        self.0.follow_map = on;
        self
    }

    /// How latent points become poses (default [`GpdmPoses::Residual`]).
    pub fn poses(mut self, poses: GpdmPoses) -> Self {
        self.0.poses = poses;
        self
    }

    /// Most frames the GPDM is trained on (default [`TRAINING_FRAMES`]; >= 3): a longer
    /// target is subsampled.
    pub fn training_frames(mut self, frames: usize) -> Self {
        self.0.training_frames = frames;
        self
    }

    /// Output duration in seconds; `None` (the default) plays until the time map
    /// reaches the target's end (as [`crate::WarpParams::duration`]).
    pub fn duration(mut self, seconds: Option<f64>) -> Self {
        self.0.duration = seconds;
        self
    }

    /// The slowest the time map's lead-in plays, holding the target's first frame before
    /// (default 0: as slow as it must; see [`TimeMap::with_slowest_lead_in`]).
    pub fn slowest_lead_in(mut self, speed: f64) -> Self {
        self.0.slowest_lead_in = speed;
        self
    }

    /// Checks the parameters (see [`ParamGuard`]).
    pub fn check(self) -> Result<ValidGpdmRetimeParams, GpdmRetimeError> {
        ParamGuard::check(self)
    }

    /// Checks the parameters and returns a reference to the checked values.
    pub fn check_ref(&self) -> Result<&ValidGpdmRetimeParams, GpdmRetimeError> {
        ParamGuard::check_ref(self)
    }
}

impl ParamGuard for GpdmRetimeParams {
    type Checked = ValidGpdmRetimeParams;
    type Error = GpdmRetimeError;

    fn check_ref(&self) -> Result<&ValidGpdmRetimeParams, GpdmRetimeError> {
        let p = &self.0;
        for (name, rate) in [("fps", p.fps), ("output_fps", p.output_fps)] {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(GpdmError::InvalidParameter {
                    name,
                    problem: format!("{rate} frames per second: must be finite and > 0"),
                }
                .into());
            }
        }
        if p.training_frames < 3 {
            return Err(GpdmError::InvalidParameter {
                name: "training_frames",
                problem: format!("{} is below 3", p.training_frames),
            }
            .into());
        }
        if let Some(d) = p.duration {
            if !(d.is_finite() && d >= 0.0) {
                return Err(RetimeError::BadOutputDuration(d).into());
            }
        }
        crate::time_map::check_slowest_lead_in(p.slowest_lead_in)?;
        Ok(p)
    }

    fn check(self) -> Result<ValidGpdmRetimeParams, GpdmRetimeError> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl ValidGpdmRetimeParams {
    /// How poses are made from latent points.
    pub fn poses(&self) -> GpdmPoses {
        self.poses
    }

    /// The output duration (`None`: until the time map reaches the target's end).
    pub fn duration(&self) -> Option<f64> {
        self.duration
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
            warp_frames: 0,
        }
    }
}

/// Column scales: 1 for rotations, mean rotation spread / own spread for the others.
pub(crate) fn column_scales(columns: &[Column], y: &DMatrix<f64>) -> Vec<f64> {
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

/// What both pose forms start from: the target at R, its channel encoding, the column
/// scales of the training matrix and the model learned on it.
pub(crate) struct Learned {
    pub at_r: Motion,
    pub encoding: ChannelEncoding,
    pub start: RootStart,
    pub scales: Vec<f64>,
    pub gpdm: Gpdm,
}

/// The time map through the matches and, on the R grid, what every output frame shows
/// and the keys its segments are drawn between: the first step of both pose forms
/// after learning.
pub(crate) struct Segments {
    /// Output seconds -> target seconds.
    pub map: TimeMap,
    /// The analysis rate R.
    pub r: f64,
    /// The model's last clip frame.
    pub last: f64,
    /// The clip frame (at R) every output frame at R shows.
    pub shown: Vec<f64>,
    /// [`segment_keys`] of the matches.
    pub keys: Vec<(f64, usize)>,
}

impl Segments {
    /// The map through `matches` (analysis frames) ending with a target of
    /// `target_seconds`, sampled at R for the output's duration.
    pub fn new(
        matches: &[(usize, usize)],
        params: &ValidGpdmRetimeParams,
        target_seconds: f64,
        gpdm: &Gpdm,
    ) -> Result<Segments, RetimeError> {
        let r = params.fps;
        let pairs: Vec<(f64, f64)> = matches
            .iter()
            .map(|&(v, u)| (v as f64 / r, u as f64 / r))
            .collect();
        let map = TimeMap::new(&pairs, params.interpolation, target_seconds)?
            .with_slowest_lead_in(params.slowest_lead_in)?;
        let duration = params.duration.unwrap_or_else(|| map.output_end());
        let frames = (duration * r + 1e-9).floor() as usize + 1;
        let last = gpdm.last_clip_frame();
        let mut segments = Segments {
            shown: Vec::new(),
            keys: Vec::new(),
            map,
            r,
            last,
        };
        segments.shown = segments
            .map
            .sample(r, frames)
            .into_iter()
            .map(|t| segments.clip(t))
            .collect();
        segments.keys = segment_keys(matches, &segments.shown, last);
        Ok(segments)
    }

    /// The clip frame (at R) of target time `seconds`, inside the model's clip.
    pub fn clip(&self, seconds: f64) -> f64 {
        (seconds * self.r).clamp(0.0, self.last)
    }
}

/// Re-times `target` through `matches` (analysis frames `(feature point, beat)`) in the
/// latent space of a GPDM learned with `params.model`, sampling with `params.sampler`,
/// poses as `params.poses` says (see the module doc).
pub fn retime_gpdm(
    target: ValidMotion<'_>,
    matches: &[(usize, usize)],
    params: &ValidGpdmRetimeParams,
) -> Result<GpdmRetimed, GpdmRetimeError> {
    if matches.is_empty() {
        return Err(GpdmRetimeError::NoMatches);
    }
    // The parameters come checked: the model trains on at most `training_frames`, and
    // every segment below samples with the checked sampler, never re-checking it.
    let model = params.model.capped(params.training_frames);
    let at_r = target.resample(params.fps)?;
    let checked = ValidMotion::made_from_checked(&at_r);
    let encoding = ChannelEncoding::fit(checked, target.up.unit())?;
    let start = encoding.start_of(checked)?;
    let mut y = encoding.encode(checked)?;
    let scales = column_scales(encoding.columns(), &y);
    for (k, s) in scales.iter().enumerate() {
        y.column_mut(k).unscale_mut(*s);
    }
    let gpdm = onbeat_progress::span("GPDM training", 0.0, TRAINING_SHARE, || model.fit(&y))?;
    let learned = Learned {
        at_r,
        encoding,
        start,
        scales,
        gpdm,
    };
    match params.poses {
        GpdmPoses::Residual => crate::gpdm_residual::retime(target, matches, params, learned),
        GpdmPoses::Mean => crate::gpdm_mean::retime(target, matches, params, learned),
    }
}

/// The segment keys `(clip frame at R, output frame at R)`: the first output frame, the
/// matched beats (increasing, inside the output), the last output frame. `shown` is the
/// clip frame every output frame shows.
pub(crate) fn segment_keys(
    matches: &[(usize, usize)],
    shown: &[f64],
    last: f64,
) -> Vec<(f64, usize)> {
    let frames = shown.len();
    let mut keys: Vec<(f64, usize)> = vec![(shown[0], 0)];
    for &(v, u) in matches {
        if u > keys[keys.len() - 1].1 && u < frames {
            keys.push(((v as f64).min(last), u));
        }
    }
    if frames - 1 > keys[keys.len() - 1].1 {
        keys.push((shown[frames - 1], frames - 1));
    }
    keys
}
