//! Continuing a short target past its end (issue 12): a cyclic motion (walk, run, jog, a
//! dance loop) is looped, a non-cyclic one holds its last pose.
//!
//! The loop point: frames `a < b` of the target where the pose *and* its velocity match
//! best (joint positions with the root's horizontal position and heading removed, so a
//! walk that has moved and turned still matches itself). The continuation plays `0..=b`,
//! then `a+1..=b` again and again: frame `b` stands in for frame `a`, so each join steps
//! from `b` to `a + 1` as the clip steps from `a` to `a + 1`. Root motion is carried on in
//! the heading frame: each copy is turned by the heading change `yaw_b - yaw_a` of one
//! cycle and starts where the previous one ended, so a walk keeps walking (and a circle
//! keeps circling) instead of jumping back. What is left of the mismatch between `b` and
//! `a` (joint rotations, the root's tilt and height), and of the mismatch between their
//! velocities (those and the heading and horizontal root motion), is blended out over the
//! first [`CycleParams::blend_seconds`] `W` of each copy with cubic Hermite weights
//! ([`join_blend`]): the copy leaves the join with the previous copy's pose and velocity,
//! and is the clip itself after `W` frames. The cost is a pose up to about `0.15 W` frames
//! of the velocity mismatch off the clip's inside the blend (`pace_sweep warp` over its
//! 9 pairs: the largest velocity jump at a join 1.06 -> 1.00x the clip's largest, the
//! median nearest-pose p95 0.56 -> 0.74 % of body height).
//!
//! Whether a motion is cyclic: the best loop's mismatch (pose distance plus velocity
//! distance, RMS over joints) in units of the clip's median change over 1/30 s. The
//! threshold was set on the development set (`examples/pace_sweep.rs` prints each
//! target's figure). A loop must also keep at least half of the clip
//! ([`CycleParams::min_kept_share`]): a clip that repeats only in a short stretch near its
//! start is not cyclic.

use nalgebra::{UnitQuaternion, Vector3};

use onbeat_motion::{JointPositions, Motion};

use crate::heading::{wrap_angle, Heading};
use crate::valid_motion::ValidMotion;
use crate::{Result, RetimeError};
use onbeat_motion::resample::slerp;

/// The rate whose frame step is the unit of the loop mismatch.
const REFERENCE_FPS: f64 = 30.0;

/// A loop's mean frame step must be at least this share of the clip's median one.
const MIN_MOTION: f64 = 0.75;

/// Parameters of [`find_cycle`] and [`continue_motion`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleParams {
    /// Shortest loop, seconds.
    pub min_cycle_seconds: f64,
    /// A loop is accepted when its mismatch is at most this many median frame steps.
    pub max_mismatch: f64,
    /// Cost, in median frame steps, of each second after the loop's end that the
    /// continuation leaves out (it prefers loops that end late, keeping the whole clip).
    pub lost_second_cost: f64,
    /// Length of the blend over each join, seconds.
    pub blend_seconds: f64,
    /// Smallest share of the clip a loop keeps (the frames up to its end): a loop that
    /// leaves out most of the clip is a fragment of it, not its cycle. CMU 05_02, a
    /// modern dance of 9.35 s with no cycle, had a 0.52 s loop ending at 1.48 s, and an
    /// output that played its first 1.5 s and then that fragment 116 times over a
    /// minute, at 0.47-2.49x (41 % of the frames inside the pace's 0.67-1.5x); it now
    /// holds its last pose, as a clip that does not repeat does. Every other CMU clip's
    /// loop keeps 58-100 % of it and is unchanged.
    pub min_kept_share: f64,
}

impl Default for CycleParams {
    fn default() -> Self {
        Self {
            min_cycle_seconds: 0.5,
            max_mismatch: 3.0,
            lost_second_cost: 0.5,
            blend_seconds: 0.25,
            min_kept_share: 0.5,
        }
    }
}

/// A loop of a target: frame `end` plays again as frame `start` (target frames).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    pub start: usize,
    pub end: usize,
    /// Pose plus velocity mismatch between the two frames, in median steps of 1/30 s.
    pub mismatch: f64,
}

/// How the target was continued.
#[derive(Debug, Clone, PartialEq)]
pub enum Continuation {
    /// Long enough already: unchanged.
    None,
    /// Looped over `cycle`.
    Loop(Cycle),
    /// Not cyclic (best loop mismatch given): the last pose is held.
    Hold { best_mismatch: Option<f64> },
    /// Continued by the target's GPDM's mean dynamics ([`crate::continue_dynamics`]).
    Dynamics(crate::gpdm_continue::DynamicsSummary),
}

/// A continued target.
#[derive(Debug, Clone, PartialEq)]
pub struct Continued {
    /// The target followed by its continuation, at the target's rate.
    pub motion: Motion,
    pub continuation: Continuation,
    /// Frames (of `motion`) where a copy of the loop begins: `motion` steps from frame
    /// `k - 1` (a stand-in for the loop's start) to `k`, the loop's second frame. For
    /// [`Continuation::Dynamics`] the one join: the first frame past the target.
    pub joins: Vec<usize>,
    /// Frames of the original target (the continuation starts after them).
    pub original_frames: usize,
}

/// Heading-free pose positions (root height kept) of every frame.
fn pose_positions(motion: &Motion, heading: &Heading) -> JointPositions {
    let mut m = motion.clone();
    for p in &mut m.poses {
        let (_, tilt) = heading.split(&p.rotations[0]);
        p.rotations[0] = tilt;
        let h = heading.height(&p.translations[0]);
        p.translations[0] = heading.up() * h;
    }
    m.positions()
}

/// Root mean square distance between two poses' joint positions (the loop search's pose
/// mismatch; also the facade's seam measure).
pub fn rms(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_squared())
        .sum::<f64>()
        / a.len().max(1) as f64)
        .sqrt()
}

/// The best loop of `motion` by the rule of the module doc, and whether it is accepted
/// (`Ok(Err(best mismatch))` when the motion is not cyclic; `None` inside when it is too
/// short to hold a loop at all).
pub fn find_cycle(
    checked: ValidMotion<'_>,
    params: &CycleParams,
) -> Result<std::result::Result<Cycle, Option<f64>>> {
    let motion = checked.motion();
    let heading = Heading::new(motion.up.unit())?;
    let p = pose_positions(motion, &heading);
    let n = p.frames();
    let min_len = ((params.min_cycle_seconds * motion.fps).round() as usize).max(2);
    if n < min_len + 3 {
        return Ok(Err(None));
    }
    let joints = p.joints();
    // Velocities (central differences) per frame 1..n-1, per frame unit.
    let vel: Vec<Vector3<f64>> = (0..n)
        .flat_map(|i| {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let s = (hi - lo).max(1) as f64;
            let (a, b) = (p.frame(lo), p.frame(hi));
            (0..joints).map(move |j| (b[j] - a[j]) / s)
        })
        .collect();
    let v = |i: usize| &vel[i * joints..(i + 1) * joints];
    // Distances and velocities in units of 1/30 s, so that the threshold means the same
    // at 30 and at 120 fps (at 120 fps a frame step is a quarter of the size).
    let per = motion.fps / REFERENCE_FPS;
    let raw: Vec<f64> = (0..n - 1)
        .map(|i| rms(p.frame(i), p.frame(i + 1)))
        .collect();
    // moved[i]: the path length from frame 0 to frame i.
    let mut moved = vec![0.0; n];
    for i in 1..n {
        moved[i] = moved[i - 1] + raw[i - 1];
    }
    let mut steps = raw.clone();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    let step = (median * per).max(1e-12);
    let mut best: Option<(f64, Cycle)> = None;
    // b keeps a frame after it for its velocity; a keeps one before.
    for b in (1 + min_len..n - 1).rev() {
        if ((b + 1) as f64) < params.min_kept_share * n as f64 {
            break;
        }
        let lost = params.lost_second_cost * (n - 2 - b) as f64 / motion.fps;
        if best.is_some_and(|(score, _)| lost >= score) {
            break;
        }
        for a in 1..=b - min_len {
            // A loop must move like the clip does: a clip that ends standing still has
            // near-perfect loops in its stillness, which would continue a walk by
            // standing.
            if moved[b] - moved[a] < MIN_MOTION * median * (b - a) as f64 {
                continue;
            }
            let d = (rms(p.frame(a), p.frame(b)) + per * rms(v(a), v(b))) / step;
            let score = d + lost;
            if best.is_none_or(|(s, _)| score < s) {
                best = Some((
                    score,
                    Cycle {
                        start: a,
                        end: b,
                        mismatch: d,
                    },
                ));
            }
        }
    }
    Ok(match best {
        Some((_, c)) if c.mismatch <= params.max_mismatch => Ok(c),
        Some((_, c)) => Err(Some(c.mismatch)),
        None => Err(None),
    })
}

/// `motion` continued to at least `frames` frames: looped when cyclic, its last pose held
/// otherwise; unchanged when it is long enough already. More than onbeat-motion's
/// `MAX_FRAMES` is an error, as for every resampling: a clip stated at 10^9 fps continued
/// over a song would be an allocation that aborts the process (Python fuzz, `transfer`
/// seed 1 call 95385: 5 frames at 10^9 fps continued over 16 s, 1.2 TB).
pub fn continue_motion(
    checked: ValidMotion<'_>,
    frames: usize,
    params: &CycleParams,
) -> Result<Continued> {
    let motion = checked.motion();
    let n = motion.frames();
    if frames > n && frames > onbeat_motion::MAX_FRAMES {
        return Err(RetimeError::TooManyFrames {
            name: motion.name.clone(),
            frames,
            fps: motion.fps,
            max: onbeat_motion::MAX_FRAMES,
        });
    }
    if frames <= n {
        return Ok(Continued {
            motion: motion.clone(),
            continuation: Continuation::None,
            joins: Vec::new(),
            original_frames: n,
        });
    }
    let cycle = match find_cycle(checked, params)? {
        Ok(c) => c,
        Err(best_mismatch) => {
            let mut out = motion.clone();
            let last = motion.poses[n - 1].clone();
            out.poses.resize(frames, last);
            return Ok(Continued {
                motion: out,
                continuation: Continuation::Hold { best_mismatch },
                joins: Vec::new(),
                original_frames: n,
            });
        }
    };
    let heading = Heading::new(motion.up.unit())?;
    let (a, b) = (cycle.start, cycle.end);
    let pose_a = &motion.poses[a];
    let pose_b = &motion.poses[b];
    let (yaw_a, tilt_a) = heading.split(&pose_a.rotations[0]);
    let (yaw_b, tilt_b) = heading.split(&pose_b.rotations[0]);
    let turn = yaw_b - yaw_a;
    let h_a = heading.horizontal(&pose_a.translations[0]);
    let height_offset =
        heading.height(&pose_b.translations[0]) - heading.height(&pose_a.translations[0]);
    let tilt_offset = tilt_b * tilt_a.inverse();
    let joints = motion.skeleton.len();
    let rot_offset: Vec<UnitQuaternion<f64>> = (0..joints)
        .map(|j| pose_b.rotations[j] * pose_a.rotations[j].inverse())
        .collect();
    let trans_offset: Vec<Vector3<f64>> = (0..joints)
        .map(|j| pose_b.translations[j] - pose_a.translations[j])
        .collect();
    let window =
        ((params.blend_seconds * motion.fps).round() as usize).clamp(1, ((b - a) / 2).max(1));
    // The velocities' mismatch, per frame: frame b's velocity against frame a's, each the
    // same difference, central over +-1/30 s where the clip has the frames (else one-sided,
    // on the same side of both). One-frame differences at 120 fps are mostly mocap
    // jitter, which the blend then spreads over the window (examples/gpdm_noise.rs, 1 deg
    // of jitter: pose p95 7.8 % of body height; central: 2.1 %, a linear ramp without
    // the velocity term 1.7 %). A forward difference at a against a backward one at b
    // would count the clip's own acceleration at the loop point as a mismatch (on the
    // procedural walker, a perfect cycle, it raised the join's velocity change from 1.00
    // to 1.27x).
    let d = ((motion.fps / REFERENCE_FPS).round() as usize).clamp(1, b - a);
    let (a0, a1, b0, b1, span) = if a >= d && b + d < n {
        (a - d, a + d, b - d, b + d, 2 * d)
    } else if a >= d {
        (a - d, a, b - d, b, d)
    } else if b + d < n {
        (a, a + d, b, b + d, d)
    } else {
        (a, a + d, b - d, b, d)
    };
    let per = 1.0 / span as f64;
    let [pa0, pa1, pb0, pb1] = [a0, a1, b0, b1].map(|f| &motion.poses[f]);
    let rot_vel: Vec<Vector3<f64>> = (0..joints)
        .map(|j| {
            let at_b = (pb1.rotations[j] * pb0.rotations[j].inverse()).scaled_axis();
            let at_a = (pa1.rotations[j] * pa0.rotations[j].inverse()).scaled_axis();
            (at_b - at_a) * per
        })
        .collect();
    let trans_vel: Vec<Vector3<f64>> = (0..joints)
        .map(|j| {
            let at_b = pb1.translations[j] - pb0.translations[j];
            let at_a = pa1.translations[j] - pa0.translations[j];
            (at_b - at_a) * per
        })
        .collect();
    let [(ya0, ta0), (ya1, ta1), (yb0, tb0), (yb1, tb1)] =
        [pa0, pa1, pb0, pb1].map(|p| heading.split(&p.rotations[0]));
    let tilt_vel =
        ((tb1 * tb0.inverse()).scaled_axis() - (ta1 * ta0.inverse()).scaled_axis()) * per;
    let yaw_vel = (wrap_angle(yb1 - yb0) - wrap_angle(ya1 - ya0)) * per;
    let height = |p: &onbeat_motion::Pose| heading.height(&p.translations[0]);
    let height_vel = ((height(pb1) - height(pb0)) - (height(pa1) - height(pa0))) * per;
    // Horizontal velocity in copy coordinates (before the copy's turn): frame b's, turned
    // back by one cycle's heading change, against frame a's.
    let horizontal = |p: &onbeat_motion::Pose| heading.horizontal(&p.translations[0]);
    let horizontal_vel = (heading.to_local(turn, &(horizontal(pb1) - horizontal(pb0)))
        - (horizontal(pa1) - horizontal(pa0)))
        * per;

    let mut out = motion.clone();
    out.poses.truncate(b + 1);
    let mut joins = Vec::new();
    let mut copy = 0usize;
    while out.poses.len() < frames {
        copy += 1;
        joins.push(out.poses.len());
        // The copy starts where the previous one ended (its stand-in for frame a).
        let end = out.poses[out.poses.len() - 1].translations[0];
        let base = heading.horizontal(&end);
        let turned = turn * copy as f64;
        for f in a + 1..=b {
            let src = &motion.poses[f];
            let (w, v) = join_blend(f - a, window);
            let mut pose = src.clone();
            for j in 1..joints {
                let moved = UnitQuaternion::from_scaled_axis(rot_vel[j] * v);
                pose.rotations[j] = moved
                    * slerp(&UnitQuaternion::identity(), &rot_offset[j], w)
                    * src.rotations[j];
                pose.translations[j] = src.translations[j] + trans_offset[j] * w + trans_vel[j] * v;
            }
            let (yaw, tilt) = heading.split(&src.rotations[0]);
            let tilt = UnitQuaternion::from_scaled_axis(tilt_vel * v)
                * slerp(&UnitQuaternion::identity(), &tilt_offset, w)
                * tilt;
            pose.rotations[0] = heading.rotation(yaw + turned + yaw_vel * v) * tilt;
            let h = heading.horizontal(&src.translations[0]) - h_a + horizontal_vel * v;
            let h = base + heading.to_world(turned, &h);
            let height = heading.height(&src.translations[0]) + height_offset * w + height_vel * v;
            pose.translations[0] = heading.compose(&h, height);
            out.poses.push(pose);
            if out.poses.len() >= frames {
                break;
            }
        }
    }
    Ok(Continued {
        motion: out,
        continuation: Continuation::Loop(cycle),
        joins,
        original_frames: n,
    })
}

/// The two blend weights of copy frame `a + k` over a join blended across `window`
/// frames: `w`, the share of the pose offset (1 at the join, 0 from `window` on), and
/// `v`, the frames of velocity offset (0 at the join, 1 on the frame after it, so the
/// first step after the join is the previous copy's; back to 0 from `window` on).
/// Both are cubic Hermite bases in `t = k / window` with zero slope where they end:
/// `w = 1 - 3 t^2 + 2 t^3` and `v = k (1 - t)^2` (scaled to be exactly 1 at `k = 1`, the
/// continuous basis' unit slope), so the copy leaves the join with the previous copy's
/// pose *and* velocity and meets the clip itself without a kink. A linear ramp left a
/// velocity step of the pose offset over the window at the join (CMU 02_01 looped onto
/// the salsas: velocity change 1.06x the clip's largest, 1.00x with these). Quintic and
/// quartic bases (no curvature at the join either) were tried: their first step after
/// the join is not exactly the previous copy's, and on a 30 fps loop of 8 blend frames
/// they left a larger velocity change on the frame after the join than these.
fn join_blend(k: usize, window: usize) -> (f64, f64) {
    if k >= window {
        return (0.0, 0.0);
    }
    let t = k as f64 / window as f64;
    let w = 1.0 - t * t * (3.0 - 2.0 * t);
    let first = 1.0 - 1.0 / window as f64;
    let v = k as f64 * (1.0 - t) * (1.0 - t) / (first * first);
    (w, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use onbeat_motion::{Axis, Joint, Pose, Skeleton};

    /// A two-joint figure: the root walks along x at 1 unit/s while turning slowly, the
    /// child swings with period `period` seconds (cyclic) or rises without returning.
    fn figure(frames: usize, fps: f64, period: Option<f64>) -> Motion {
        let skeleton = Skeleton {
            joints: vec![
                Joint {
                    name: "root".into(),
                    parent: None,
                    offset: Vector3::zeros(),
                    channels: vec![],
                    end_site: None,
                },
                Joint {
                    name: "leg".into(),
                    parent: Some(0),
                    offset: Vector3::new(0.0, -1.0, 0.0),
                    channels: vec![],
                    end_site: Some(Vector3::new(0.0, -1.0, 0.0)),
                },
            ],
        };
        let poses = (0..frames)
            .map(|i| {
                let t = i as f64 / fps;
                let angle = match period {
                    Some(p) => 0.5 * (std::f64::consts::TAU * t / p).sin(),
                    None => 0.3 * t,
                };
                let yaw = 0.2 * t;
                Pose {
                    translations: vec![
                        Vector3::new(t.cos() * 2.0, 1.0 + 0.05 * angle.sin(), t.sin() * 2.0),
                        Vector3::new(0.0, -1.0, 0.0),
                    ],
                    rotations: vec![
                        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), yaw),
                        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle),
                    ],
                }
            })
            .collect();
        Motion {
            name: "figure".into(),
            skeleton,
            fps,
            up: Axis::Y,
            poses,
        }
    }

    #[test]
    fn a_periodic_motion_loops_on_its_period_and_joins_without_a_jump() {
        let m = figure(100, 30.0, Some(1.0));
        let c = find_cycle(ValidMotion::check(&m).unwrap(), &CycleParams::default())
            .unwrap()
            .unwrap();
        assert_eq!((c.end - c.start) % 30, 0, "{c:?}");
        let cont = continue_motion(
            ValidMotion::check(&m).unwrap(),
            400,
            &CycleParams::default(),
        )
        .unwrap();
        assert_eq!(cont.motion.frames(), 400);
        assert!(!cont.joins.is_empty());
        let p = cont.motion.positions();
        let step = |i: usize| rms(p.frame(i), p.frame(i + 1));
        let largest = (0..m.frames() - 1).map(step).fold(0.0, f64::max);
        for &k in &cont.joins {
            assert!(
                step(k - 1) <= 1.05 * largest,
                "jump at join {k}: {}",
                step(k - 1)
            );
        }
        // Root motion carried on: the root keeps its speed across the joins.
        let root = |i: usize| cont.motion.poses[i].translations[0];
        let speed = |i: usize| (root(i + 1) - root(i)).norm();
        for &k in &cont.joins {
            assert!((speed(k - 1) - speed(k - 2)).abs() < 0.01 * speed(k - 2) + 1e-9);
        }
    }

    #[test]
    fn the_blend_starts_with_the_offsets_and_ends_without_them() {
        for window in [2, 8, 30] {
            assert_eq!(join_blend(0, window), (1.0, 0.0));
            let (_, v1) = join_blend(1, window);
            assert!((v1 - 1.0).abs() < 1e-12, "{window}: {v1}");
            assert_eq!(join_blend(window, window), (0.0, 0.0));
            // Zero slope where the blend ends: the last step changes it little.
            let (w, v) = join_blend(window - 1, window);
            assert!(w < 4.0 / (window * window) as f64 + 1e-12, "{window}: {w}");
            assert!(v <= 2.0 / window as f64 + 1e-12, "{window}: {v}");
        }
        assert_eq!(join_blend(1, 1), (0.0, 0.0));
    }

    #[test]
    fn a_loop_whose_ends_move_at_different_speeds_joins_without_a_velocity_step() {
        // A swing that slows down: the loop's end moves more slowly than its start, so
        // the join must take on the end's velocity and ease into the start's.
        let fps = 30.0;
        let mut m = figure(90, fps, Some(1.0));
        for (i, p) in m.poses.iter_mut().enumerate() {
            let t = i as f64 / fps;
            let angle = 0.5 * (std::f64::consts::TAU * (t - 0.03 * t * t)).sin();
            p.rotations[1] = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle);
        }
        let cont = continue_motion(
            ValidMotion::check(&m).unwrap(),
            300,
            &CycleParams::default(),
        )
        .unwrap();
        assert!(matches!(cont.continuation, Continuation::Loop(_)));
        // The swing's angle (the only joint rotation, about z).
        let angle = |m: &Motion, i: usize| m.poses[i].rotations[1].scaled_axis().z;
        let change =
            |m: &Motion, i: usize| (angle(m, i - 1) - 2.0 * angle(m, i) + angle(m, i + 1)).abs();
        let Continuation::Loop(c) = cont.continuation else {
            unreachable!()
        };
        // A plain cut from frame b to a + 1: the velocity step the blend must remove.
        let cut = (angle(&m, c.start + 1) - 2.0 * angle(&m, c.end) + angle(&m, c.end - 1)).abs();
        assert!(cut > 0.0);
        for &k in &cont.joins {
            let at = change(&cont.motion, k - 1).max(change(&cont.motion, k));
            // A linear ramp of the pose offset alone keeps half of the cut here (0.51).
            assert!(at <= cut / 3.0, "join {k}: {at} against a cut's {cut}");
        }
    }

    #[test]
    fn a_continuation_past_the_frame_bound_is_refused_by_name() {
        // The fuzz's case: a clip stated at 10^9 fps continued over seconds.
        let m = figure(5, 1e9, None);
        let frames = onbeat_motion::MAX_FRAMES + 1;
        let err = continue_motion(
            ValidMotion::check(&m).unwrap(),
            frames,
            &CycleParams::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("2000001 frames") && err.contains("1000000000 fps"),
            "{err}"
        );
        // At the bound itself it is made (held: the clip is not cyclic).
        let held = continue_motion(
            ValidMotion::check(&figure(5, 30.0, None)).unwrap(),
            1000,
            &CycleParams::default(),
        )
        .unwrap();
        assert_eq!(held.motion.frames(), 1000);
    }

    #[test]
    fn a_clip_that_repeats_only_near_its_start_is_not_looped() {
        // Swings with a 0.6 s period for its first 1.5 s, then rises without returning
        // for 4.5 s: the only loops are in the first quarter of the clip.
        let fps = 30.0;
        let mut m = figure(180, fps, Some(0.6));
        for (i, pose) in m.poses.iter_mut().enumerate().skip(45) {
            let t = (i - 45) as f64 / fps;
            // The root rises steadily (the leg's rotation moves no joint position).
            pose.translations[0].y = 1.0 + 0.02 * t;
        }
        let checked = ValidMotion::check(&m).unwrap();
        let anywhere = CycleParams {
            min_kept_share: 0.0,
            ..CycleParams::default()
        };
        let fragment = find_cycle(checked, &anywhere).unwrap().unwrap();
        assert!(fragment.end < 45, "{fragment:?}");
        let cont = continue_motion(checked, 600, &CycleParams::default()).unwrap();
        assert!(
            matches!(cont.continuation, Continuation::Hold { .. }),
            "{:?}",
            cont.continuation
        );
        assert_eq!(cont.motion.poses[599], m.poses[179]);
    }

    #[test]
    fn a_non_cyclic_motion_holds_its_last_pose() {
        let m = figure(60, 30.0, None);
        let cont =
            continue_motion(ValidMotion::check(&m).unwrap(), 90, &CycleParams::default()).unwrap();
        assert!(matches!(cont.continuation, Continuation::Hold { .. }));
        assert_eq!(cont.motion.frames(), 90);
        assert_eq!(cont.motion.poses[89], m.poses[59]);
        let same =
            continue_motion(ValidMotion::check(&m).unwrap(), 30, &CycleParams::default()).unwrap();
        assert_eq!(same.continuation, Continuation::None);
        assert_eq!(same.motion, m);
    }
}
