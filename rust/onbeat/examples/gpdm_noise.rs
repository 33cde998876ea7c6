//! Robustness to mocap jitter (issue 12): does the GPDM re-timing smooth a noisy target
//! where the warp, which slerps the noisy frames, reproduces the noise?
//!
//! Targets: the CMU walks/runs 02_01, 131_01, 35_18, 002_01 (source: the salsa 60_10)
//! and the procedural walker (source: the procedural dancer at 120 BPM). Each target is
//! perturbed by a seeded random rotation per frame and per joint (root included), the
//! rotation vector's components `N(0, sigma^2)`, independent from frame to frame, at
//! sigma 0 (the baseline), 1 and 3 degrees; every method sees the same noisy clip.
//!
//! Methods: `warp` and `gpdm` are the pipeline's (`transfer_motions`, seed 1); `mean` is
//! the paper's plain GPDM mean prediction (`GpdmPoses::Mean`, `retime_gpdm` on the
//! noisy target's own matches, without the pipeline's continuation or refinement), for
//! comparison, since the pipeline's `gpdm` is the warp's pose plus a model change.
//! `input` is the noisy target itself. Per row, against the CLEAN target:
//!
//! - `acc p50 / p99`: median and p99 of the root-relative joint acceleration (heading
//!   removed, 30 fps) over the clean target's own median and p99: jitter kept is > 1;
//! - `pose`: p95 over frames of the RMS joint distance to the nearest clean target pose
//!   (at its own rate), in % of body height;
//! - `hits`: matched feature points found again within 1 analysis frame of their beats.
//!
//! `cargo run --release -p onbeat --example gpdm_noise [-- target]`: with `target`, the
//! pipeline's output is as long as the target (no loop or hold), as `mean`'s is.

use nalgebra::{UnitQuaternion, Vector3};
use onbeat::gpdm::{retime_gpdm, GpdmPoses, GpdmRetimeParams};
use onbeat::sample::{make_sample, Sample};
use onbeat::{analyse_features, analyse_rhythm, analysis_positions, beat_hits, match_to_beats};
use onbeat::{
    transfer_motions, JointPositions, Length, Method, Motion, TransferOptions, ValidMotion,
};
use onbeat_retime::Heading;
use onbeat_testdata::{accelerations, body_height};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const TARGETS: [&str; 4] = ["02_01.amc", "131_01.bvh", "35_18.amc", "002_01.bvh"];
const SIGMAS_DEG: [f64; 3] = [0.0, 1.0, 3.0];
const METHODS: [&str; 4] = ["input", "warp", "gpdm", "mean"];
const FPS: f64 = 30.0;

fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// `m` with every joint rotation of every frame turned by an independent random rotation
/// (rotation vector components `N(0, sigma^2)` radians), seeded.
fn jitter(m: &Motion, sigma: f64, seed: u64) -> Motion {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = m.clone();
    for p in &mut out.poses {
        for r in &mut p.rotations {
            let mut g = || -> f64 { StandardNormal.sample(&mut rng) };
            *r *= UnitQuaternion::from_scaled_axis(Vector3::new(g(), g(), g()) * sigma);
        }
    }
    out
}

/// Positions with the root at the origin and its heading removed: the pose alone.
fn pose_positions(m: &Motion) -> Result<JointPositions, String> {
    let heading = Heading::new(m.up.unit()).map_err(|e| e.to_string())?;
    let mut m = m.clone();
    for p in &mut m.poses {
        let (_, tilt) = heading.split(&p.rotations[0]);
        p.rotations[0] = tilt;
        p.translations[0] = m.up.unit() * heading.height(&p.translations[0]);
    }
    Ok(m.positions().relative_to_root())
}

fn at_rate(m: &Motion) -> Result<JointPositions, String> {
    pose_positions(&m.resample(FPS).map_err(|e| e.to_string())?)
}

/// Per frame of `out`, the RMS joint distance to the nearest frame of `target`.
fn nearest_pose(out: &JointPositions, target: &JointPositions) -> Vec<f64> {
    (0..out.frames())
        .map(|i| {
            let f = out.frame(i);
            (0..target.frames())
                .map(|j| {
                    let s: f64 = f
                        .iter()
                        .zip(target.frame(j))
                        .map(|(x, y)| (x - y).norm_squared())
                        .sum();
                    (s / f.len() as f64).sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// The clean target's reference figures.
struct Clean {
    native: JointPositions,
    height: f64,
    acc_p50: f64,
    acc_p99: f64,
}

/// acc p50 ratio, acc p99 ratio, pose p95 %, hits within 1 frame, matched points.
type Row = (f64, f64, f64, usize, usize);

/// A method's output: the motion, its hits and where its continuation starts (output
/// seconds of the first loop join or held frame), if it has one.
type Output = (Motion, (usize, usize), Option<f64>);

/// The row, and the pose p95 (%) of the frames before and from the continuation.
fn measure(out: &Output, clean: &Clean) -> Result<(Row, Option<(f64, f64)>), String> {
    let op = at_rate(&out.0)?;
    let acc = accelerations(&op);
    let pose = nearest_pose(&op, &clean.native);
    let pct = |v: &[f64]| 100.0 * quantile(v, 0.95) / clean.height;
    let split = out
        .2
        .map(|at| ((at * FPS).round() as usize).clamp(1, pose.len() - 1));
    Ok((
        (
            quantile(&acc, 0.5) / clean.acc_p50,
            quantile(&acc, 0.99) / clean.acc_p99,
            pct(&pose),
            out.1 .0,
            out.1 .1,
        ),
        split.map(|k| (pct(&pose[..k]), pct(&pose[k..]))),
    ))
}

fn hits_of(
    out: &Motion,
    m: &[(usize, usize)],
    o: &TransferOptions,
) -> Result<(usize, usize), String> {
    let e = |e: onbeat::Error| e.to_string();
    let h = beat_hits(&analysis_positions(out, FPS).map_err(e)?, m, o).map_err(e)?;
    Ok((
        h.offsets.iter().filter(|d| d.abs() <= 1).count(),
        h.offsets.len(),
    ))
}

/// One method on the noisy target `t`.
fn run(method: &str, s: &Motion, t: &Motion, o: &TransferOptions) -> Result<Output, String> {
    let e = |e: onbeat::Error| e.to_string();
    match method {
        "input" => Ok((t.clone(), (0, 0), None)),
        "warp" | "gpdm" => {
            let m = if method == "warp" {
                Method::Warp
            } else {
                Method::Gpdm
            };
            let o = TransferOptions::builder()
                .method(m)
                .length(o.length())
                .seed(o.seed())
                .check()
                .map_err(e)?;
            let r = transfer_motions(s, t, &o).map_err(e)?;
            let h = hits_of(&r.motion, &r.matches, &o)?;
            let c = &r.continuation;
            let from = c.seams.first().map(|s| s.at).or(c.held_from.map(|_| {
                // Held from a target time: the output frame where the hold starts.
                (r.playback_speed.len() - r.speed.held_frames) as f64 / r.output_fps()
            }));
            Ok((r.motion, h, from))
        }
        _ => {
            let sp = analysis_positions(s, FPS).map_err(e)?;
            let tp = analysis_positions(t, FPS).map_err(e)?;
            let rhythm = analyse_rhythm(&sp, o, "source").map_err(e)?;
            let features = analyse_features(&tp, o, "target").map_err(e)?;
            let matched = match_to_beats(&rhythm, &features, o, "source", "target").map_err(e)?;
            let params = GpdmRetimeParams::new(FPS, o.output_fps(), o.interpolation(), o.seed())
                .poses(GpdmPoses::Mean)
                .check()
                .map_err(|e| e.to_string())?;
            let valid = ValidMotion::check(t).map_err(|e| e.to_string())?;
            let out = retime_gpdm(valid, &matched.matches, &params).map_err(|e| e.to_string())?;
            let h = hits_of(&out.motion, &matched.matches, o)?;
            Ok((out.motion, h, None))
        }
    }
}

fn main() -> Result<(), String> {
    let e = |e: onbeat::Error| e.to_string();
    let length = if std::env::args().any(|a| a == "target") {
        Length::Target
    } else {
        Length::Source
    };
    let options = TransferOptions::builder()
        .length(length)
        .seed(1)
        .check()
        .map_err(e)?;
    println!("length {length}");
    assert_eq!(
        options.fps(),
        FPS,
        "the analysis rate this example measures at"
    );
    let salsa = onbeat_testdata::cmu::motion("60_10_scaled.bvh")?;
    let mut pairs = Vec::new();
    for t in TARGETS {
        pairs.push((
            format!("60_10 -> {t}"),
            salsa.clone(),
            onbeat_testdata::cmu::motion(t)?,
        ));
    }
    pairs.push((
        "dancer120 -> walker".to_string(),
        make_sample(Sample::Dancer { bpm: 120.0 }, None, None, 0).map_err(e)?,
        make_sample(Sample::Walker, None, None, 0).map_err(e)?,
    ));
    let mut rows: Vec<(usize, usize, Row)> = Vec::new();
    for (k, (name, source, target)) in pairs.iter().enumerate() {
        let tp = at_rate(target)?;
        let acc = accelerations(&tp);
        let clean = Clean {
            native: pose_positions(target)?,
            height: body_height(&tp),
            acc_p50: quantile(&acc, 0.5),
            acc_p99: quantile(&acc, 0.99),
        };
        for (l, sigma) in SIGMAS_DEG.iter().enumerate() {
            let noisy = jitter(target, sigma.to_radians(), 12 + k as u64);
            for (m, method) in METHODS.iter().enumerate() {
                let start = std::time::Instant::now();
                match run(method, source, &noisy, &options).and_then(|o| measure(&o, &clean)) {
                    Ok((r, split)) => {
                        let split = split.map_or(String::new(), |(a, b)| {
                            format!(" (before the continuation {a:.2} %, from it {b:.2} %)")
                        });
                        println!(
                            "{name:24} sigma {sigma:.0} deg {method:5} acc p50 {:.2} p99 {:.2} \
                             pose p95 {:.2} %{split} hits {}/{} ({:.1} s)",
                            r.0,
                            r.1,
                            r.2,
                            r.3,
                            r.4,
                            start.elapsed().as_secs_f64()
                        );
                        rows.push((l, m, r));
                    }
                    Err(err) => println!("{name:24} sigma {sigma:.0} deg {method:5} failed: {err}"),
                }
            }
        }
    }
    for (l, sigma) in SIGMAS_DEG.iter().enumerate() {
        for (m, method) in METHODS.iter().enumerate() {
            let r: Vec<&Row> = rows
                .iter()
                .filter(|x| x.0 == l && x.1 == m)
                .map(|x| &x.2)
                .collect();
            if r.is_empty() {
                continue;
            }
            let col = |f: fn(&Row) -> f64| r.iter().map(|x| f(x)).collect::<Vec<f64>>();
            let (p50, p99, pose) = (col(|x| x.0), col(|x| x.1), col(|x| x.2));
            let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
            println!(
                "TOTAL sigma {sigma:.0} deg {method:5}: {} pairs; acc p50 ratio median {:.2}; \
                 acc p99 ratio median {:.2} max {:.2}; pose p95 median {:.2} max {:.2} %; \
                 hits {}/{}",
                r.len(),
                quantile(&p50, 0.5),
                quantile(&p99, 0.5),
                max(&p99),
                quantile(&pose, 0.5),
                max(&pose),
                r.iter().map(|x| x.3).sum::<usize>(),
                r.iter().map(|x| x.4).sum::<usize>()
            );
        }
    }
    Ok(())
}
