//! The residual form of the GPDM re-timing ([`crate::GpdmPoses::Residual`], the default):
//! the warp's pose plus the change the sampled latent path makes to the model's mean
//! prediction (the module doc of [`crate::gpdm`] says why).
//!
//! 1. The time map gives the clip frame every output frame (at R) shows; each segment
//!    between two keys is drawn by the seeded HMC sampler with its anchors at those
//!    frames (so the segment's timing *is* the warp's) and its endpoints fixed at the
//!    learned latent points of the key frames.
//! 2. Offsets `x - a` from the anchors, with their component along the learned path
//!    (the tangent `a_{k+1} - a_{k-1}`) removed, times a squared Hann window over the
//!    segment (`sin^4(pi k / (n - 1))`): zero, with zero slope and zero curvature, at
//!    both keys. A join of two segments is then the warp's join: pose and velocity
//!    continuous, no acceleration added there. (The plain Hann window `sin^2` has zero
//!    slope but not zero curvature at a key: measured with `pace_sweep -- gpdm`, its
//!    output's acceleration p99 was up to 1.89 x the target's, 1.56 with `sin^4`, the
//!    warp's 1.35, with the same beat hits and pose error.)
//! 3. At every output frame (any output rate): anchor `a` on the learned path at the
//!    target time shown, offset interpolated from the R grid (Catmull-Rom), `x = a + o`;
//!    poses `mu(x)` and `mu(a)` decoded, and their difference composed onto the warp:
//!    `q = q_mu(x) q_mu(a)^-1 q_warp` per joint (for the root its tilt, the heading stays
//!    the warp's), root height and animated translations by their difference. The
//!    variance is the predictive variance at `x`.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use onbeat_gpdm::{Gpdm, GpdmError, SegmentSampler, ValidSegmentSampler};
use onbeat_motion::{Motion, Pose};

use crate::gpdm::{sampling_progress, Learned, Segments, ValidGpdmRetimeParams};
use crate::ValidMotion;
use crate::{warp_motion, Column, GpdmRetimeError, GpdmRetimed, Heading, ValidWarpParams};

/// [`crate::retime_gpdm`] with [`crate::GpdmPoses::Residual`].
pub(crate) fn retime(
    target: ValidMotion<'_>,
    matches: &[(usize, usize)],
    params: &ValidGpdmRetimeParams,
    learned: Learned,
) -> Result<GpdmRetimed, GpdmRetimeError> {
    let Learned {
        encoding,
        start,
        scales,
        gpdm,
        ..
    } = learned;
    let (r, output_fps) = (params.fps, params.output_fps);
    let up = target.up.unit();
    // The warp's own map and output (`onbeat::retime` builds the same).
    let segments = Segments::new(matches, params, target.duration(), &gpdm)?;
    // The rate and duration are checked with `params`; `up` is a motion's unit axis.
    let warp_params = ValidWarpParams {
        fps: output_fps,
        up,
        duration: params.duration,
    };
    let warp = warp_motion(target, &segments.map, &warp_params)?;
    let offsets = latent_offsets(&gpdm, &params.sampler, &segments.shown, &segments.keys)?;

    let count = warp.frames();
    let target_times = segments.map.sample(output_fps, count);
    let q = gpdm.latent_dim();
    let mut anchors = DMatrix::zeros(count, q);
    let mut points = DMatrix::zeros(count, q);
    for (k, &t) in target_times.iter().enumerate() {
        let a = SegmentSampler::path_point(&gpdm, segments.clip(t));
        let o = catmull_rom_row(&offsets, k as f64 * r / output_fps);
        for c in 0..q {
            anchors[(k, c)] = a[c];
            points[(k, c)] = a[c] + o[c];
        }
    }
    let (mut with, variance) = gpdm.predict_many(&points)?;
    let (mut at, _) = gpdm.predict_many(&anchors)?;
    for m in [&mut with, &mut at] {
        for (k, s) in scales.iter().enumerate() {
            m.column_mut(k).scale_mut(*s);
        }
        // The root's horizontal motion stays the warp's: no velocity to integrate.
        for (k, column) in encoding.columns().iter().enumerate() {
            if matches!(column, Column::RootVelocity { .. } | Column::HeadingRate) {
                m.column_mut(k).fill(0.0);
            }
        }
    }
    let with = encoding.decode(&with, output_fps, &start)?;
    let at = encoding.decode(&at, output_fps, &start)?;
    let motion = add_change(&warp, &with, &at, &Heading::new(up)?);
    Ok(GpdmRetimed {
        motion,
        time_map: segments.map,
        target_times,
        variance,
        gpdm,
        column_scales: scales,
    })
}

/// Per frame of the R grid (`shown.len()` rows): the sampled latent point's offset from
/// its anchor, across the learned path, faded to zero at the keys (step 2 of the module
/// doc). Segments are sampled with stream = their index, so one seed gives one output.
fn latent_offsets(
    gpdm: &Gpdm,
    sampler: &ValidSegmentSampler,
    shown: &[f64],
    keys: &[(f64, usize)],
) -> Result<DMatrix<f64>, GpdmError> {
    let q = gpdm.latent_dim();
    let mut out = DMatrix::zeros(shown.len(), q);
    for (s, w) in keys.windows(2).enumerate() {
        if onbeat_progress::cancelled() {
            return Err(GpdmError::Cancelled);
        }
        onbeat_progress::report("GPDM sampling", sampling_progress(s, keys.len() - 1));
        let (f0, f1) = (w[0].1, w[1].1);
        let n = f1 - f0 + 1;
        let times = &shown[f0..=f1];
        // No interior point, or the map holds the target still (clamped at an end).
        if n < 3 || times[n - 1] <= times[0] {
            continue;
        }
        let seg = sampler.sample_times(gpdm, times, s as u64)?;
        let anchors: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| SegmentSampler::path_point(gpdm, t))
            .collect();
        for k in 1..n - 1 {
            let mut o: Vec<f64> = (0..q).map(|c| seg.latent[(k, c)] - anchors[k][c]).collect();
            let d: Vec<f64> = (0..q)
                .map(|c| anchors[k + 1][c] - anchors[k - 1][c])
                .collect();
            let dd: f64 = d.iter().map(|x| x * x).sum();
            if dd > 1e-24 {
                let along = o.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>() / dd;
                for c in 0..q {
                    o[c] -= along * d[c];
                }
            }
            let fade = (PI * k as f64 / (n - 1) as f64).sin().powi(4);
            for c in 0..q {
                out[(f0 + k, c)] = fade * o[c];
            }
        }
    }
    Ok(out)
}

/// Row of `m` at fractional row `p` (Catmull-Rom between rows, ends clamped; an integer
/// `p` gives the row itself).
fn catmull_rom_row(m: &DMatrix<f64>, p: f64) -> Vec<f64> {
    let n = m.nrows();
    let last = (n - 1) as f64;
    let p = p.clamp(0.0, last);
    let i = (p.floor() as usize).min(n - 1);
    let u = p - i as f64;
    if u < 1e-9 {
        return m.row(i).iter().copied().collect();
    }
    let at = |k: isize| k.clamp(0, n as isize - 1) as usize;
    let (i0, i1, i2, i3) = (
        at(i as isize - 1),
        i,
        at(i as isize + 1),
        at(i as isize + 2),
    );
    let (u2, u3) = (u * u, u * u * u);
    (0..m.ncols())
        .map(|c| {
            let (p0, p1, p2, p3) = (m[(i0, c)], m[(i1, c)], m[(i2, c)], m[(i3, c)]);
            0.5 * (2.0 * p1
                + (p2 - p0) * u
                + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2
                + (3.0 * p1 - p0 - 3.0 * p2 + p3) * u3)
        })
        .collect()
}

/// `warp` with the change from `at` to `with` (same skeleton and frames) composed onto
/// each pose: rotations `q_with q_at^-1 q_warp` (the root's tilt only: its heading stays
/// the warp's), root height and animated translations by their difference.
fn add_change(warp: &Motion, with: &Motion, at: &Motion, heading: &Heading) -> Motion {
    let poses = warp
        .poses
        .iter()
        .zip(&with.poses)
        .zip(&at.poses)
        .map(|((w, x), a)| {
            let rotations = (0..w.rotations.len())
                .map(|j| {
                    if j == 0 {
                        let (yaw, tilt) = heading.split(&w.rotations[0]);
                        let change = heading.split(&x.rotations[0]).1
                            * heading.split(&a.rotations[0]).1.inverse();
                        heading.rotation(yaw) * change * tilt
                    } else {
                        x.rotations[j] * a.rotations[j].inverse() * w.rotations[j]
                    }
                })
                .collect();
            let translations = (0..w.translations.len())
                .map(|j| {
                    if j == 0 {
                        let lift =
                            heading.height(&x.translations[0]) - heading.height(&a.translations[0]);
                        w.translations[0] + heading.up() * lift
                    } else {
                        w.translations[j] + (x.translations[j] - a.translations[j])
                    }
                })
                .collect();
            Pose {
                translations,
                rotations,
            }
        })
        .collect();
    Motion {
        poses,
        ..warp.clone()
    }
}
