//! The paper's plain form of the GPDM re-timing ([`crate::GpdmPoses::Mean`]): latent
//! segments drawn between the keys, every output pose the decoded mean prediction
//! `mu(x)`. Kept beside the residual form to measure against it
//! (`examples/gpdm_quality.rs`); it was the only form before issue 12.
//!
//! Anchors are equally spaced in time between the keys (the paper's rule) unless
//! [`crate::GpdmRetimeParams::follow_map`]; the rate channels (root velocity, heading
//! rate) are per second of the *target*, so they are scaled by the local playback speed
//! before decoding: a slower step covers the same ground and turns by the same angle.

use nalgebra::DMatrix;
use onbeat_gpdm::{GpdmError, SegmentSampler};

use crate::gpdm::{sampling_progress, Learned, Segments, ValidGpdmRetimeParams};
use crate::ValidMotion;
use crate::{Column, GpdmRetimeError, GpdmRetimed};

/// [`crate::retime_gpdm`] with [`crate::GpdmPoses::Mean`].
pub(crate) fn retime(
    target: ValidMotion<'_>,
    matches: &[(usize, usize)],
    params: &ValidGpdmRetimeParams,
    learned: Learned,
) -> Result<GpdmRetimed, GpdmRetimeError> {
    let Learned {
        at_r,
        encoding,
        start,
        scales,
        gpdm,
    } = learned;
    let sampler = &params.sampler;
    let r = params.fps;
    let Segments {
        map, shown, keys, ..
    } = Segments::new(matches, params, at_r.duration(), &gpdm)?;
    let frames = shown.len();
    let q = gpdm.latent_dim();
    let mut latent = DMatrix::zeros(frames, q);
    for (s, w) in keys.windows(2).enumerate() {
        if onbeat_progress::cancelled() {
            return Err(GpdmError::Cancelled.into());
        }
        onbeat_progress::report("GPDM sampling", sampling_progress(s, keys.len() - 1));
        let ((t0, f0), (t1, f1)) = (w[0], w[1]);
        let n = f1 - f0 + 1;
        if t1 > t0 {
            let mut times: Vec<f64> = if params.follow_map {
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
        let var = resample_values(&variance, r, output_fps, out.frames());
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

/// Per-output-frame values at `output_fps` from values at the frames of rate `r`
/// (linear between neighbours, held past the last).
fn resample_values(values: &[f64], r: f64, output_fps: f64, frames: usize) -> Vec<f64> {
    let n = values.len();
    (0..frames)
        .map(|i| {
            let f = (i as f64 * r / output_fps).min((n - 1) as f64);
            let a = f.floor() as usize;
            let b = (a + 1).min(n - 1);
            let u = f - a as f64;
            values[a] * (1.0 - u) + values[b] * u
        })
        .collect()
}
