//! Length, pace and quality on the development pairs (issue 12), for the warp and the
//! GPDM: the CMU salsas 60_10 and 61_10 onto the walks/runs 02_01, 131_01 and 35_18, and
//! the procedural pair (a 120 BPM dancer onto the walker). Per pair:
//!
//! - `len`: output seconds / source seconds (1.00: the output covers the source);
//! - `hits`: matched feature points found again on the output within 1 analysis frame of
//!   their beats;
//! - `speed`: playback speed (target seconds per output second) p5 / p50 / p95 / max over
//!   the output frames that play the target (not those waiting on its first pose for a
//!   late first beat, nor those holding its last), and the share inside [min, max];
//! - `acc`: p99 of the joint acceleration (sum over joints of the root-relative second
//!   difference, at the analysis rate) of the output over the target's own p99;
//! - `pose`: p95 over output frames of the RMS joint distance to the nearest target pose
//!   (root at the origin, heading removed), in % of body height;
//! - `slide`: foot sliding of the output over the target's: the mean horizontal speed of
//!   the foot and toe joints while on the ground (within 3 % of body height of the
//!   joint's lowest point), in body heights per second;
//! - `seam`: at each loop join, the largest pose jump and velocity jump over the target's
//!   largest (x local speed, x speed squared), as the report gives them;
//! - the continuation (loop points, or hold) and whether the speed bounds were widened.
//!
//! `cargo run --release -p onbeat --example pace_sweep [-- warp|gpdm|all [pace|distance]
//! [source|target]]`; `PACE_SWEEP_ONLY=TEXT` measures only the pairs whose name contains
//! it, `PACE_SWEEP_VERBOSE=1` lists every match's offset, `PACE_SWEEP_WIDE=1` measures
//! 46 pairs instead (5 CMU dances onto 9 walks and runs, and the procedural pair: the
//! development pairs are among them), `PACE_SWEEP_CONTINUE=dynamics`
//! continues a short target by its GPDM's dynamics instead of the loop (the note then
//! gives the continuation's energy, its mean joint speed over the target's, and when it
//! goes still).

use nalgebra::Vector3;
use onbeat::sample::{make_sample, Sample};
use onbeat::{
    analysis_positions, beat_hits, transfer_motions, ContinueWith, JointPositions, Length,
    MatchCost, Method, Motion, Transfer, TransferOptions,
};
use onbeat_retime::Heading;
use onbeat_testdata::{accelerations, body_height};

const SOURCES: [&str; 2] = ["60_10_scaled.bvh", "61_10_scaled.bvh"];
const TARGETS: [&str; 4] = ["02_01.amc", "131_01.bvh", "35_18.amc", "002_01.bvh"];
const FPS: f64 = 30.0;

fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// Positions with the root at the origin and its heading removed: the pose alone.
fn pose_positions(m: &Motion) -> JointPositions {
    let heading = Heading::new(m.up.unit()).expect("a unit up axis");
    let mut m = m.clone();
    for p in &mut m.poses {
        let (_, tilt) = heading.split(&p.rotations[0]);
        p.rotations[0] = tilt;
        let h = heading.height(&p.translations[0]);
        p.translations[0] = m.up.unit() * h;
    }
    m.positions().relative_to_root()
}

/// Foot sliding of `m`: the mean horizontal speed (body heights per second, at the
/// analysis rate) of its foot and toe joints over the frames where they and the frame
/// before are on the ground, i.e. within 3 % of `height` of the joint's lowest point in
/// the clip (flat ground). NaN when no joint is named foot or toe or none touches down.
fn foot_slide(m: &Motion, height: f64) -> Result<f64, String> {
    let p = m.resample(FPS).map_err(|e| e.to_string())?.positions();
    let up = p.up.index();
    let feet = p.names.iter().enumerate().filter(|(_, n)| {
        let n = n.to_lowercase();
        n.contains("foot") || n.contains("toe")
    });
    let (mut distance, mut steps) = (0.0, 0usize);
    for (j, _) in feet {
        let h: Vec<f64> = (0..p.frames()).map(|i| p.frame(i)[j][up]).collect();
        let ground = h.iter().copied().fold(f64::INFINITY, f64::min) + 0.03 * height;
        for i in 1..p.frames() {
            if h[i] < ground && h[i - 1] < ground {
                let mut d = p.frame(i)[j] - p.frame(i - 1)[j];
                d[up] = 0.0;
                distance += d.norm();
                steps += 1;
            }
        }
    }
    Ok(if steps == 0 {
        f64::NAN
    } else {
        distance / steps as f64 * FPS / height
    })
}

fn rms(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm_squared())
        .sum::<f64>()
        / a.len() as f64)
        .sqrt()
}

/// Per output frame, the RMS distance to the nearest target pose.
fn nearest_pose(out: &JointPositions, target: &JointPositions) -> Vec<f64> {
    (0..out.frames())
        .map(|i| {
            let f = out.frame(i);
            (0..target.frames())
                .map(|j| rms(f, target.frame(j)))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// One measured transfer.
struct Row {
    len: f64,
    hits: (usize, usize),
    speeds: Vec<f64>,
    inside: f64,
    acc_ratio: f64,
    pose_p95: f64,
    /// Foot sliding of the output over the target's ([`foot_slide`]).
    slide: f64,
    seams: Vec<(f64, f64)>,
    /// Output frames showing the warp's pose in a GPDM output (0 for the warp).
    warp_frames: usize,
    seconds: f64,
    note: String,
}

fn measure(source: &Motion, target: &Motion, options: &TransferOptions) -> Result<Row, String> {
    let e = |e: onbeat::Error| e.to_string();
    let start = std::time::Instant::now();
    let t: Transfer = transfer_motions(source, target, options).map_err(e)?;
    let seconds = start.elapsed().as_secs_f64();
    let op = analysis_positions(&t.motion, FPS).map_err(e)?;
    let hits = beat_hits(&op, &t.matches, options).map_err(e)?;
    let within = hits.offsets.iter().filter(|d| d.abs() <= 1).count();
    if std::env::var_os("PACE_SWEEP_VERBOSE").is_some() {
        let of = t.output_fps() / FPS;
        for (&(v, u), d) in t.matches.iter().zip(&hits.offsets) {
            let k = ((u as f64 * of).round() as usize).min(t.playback_speed.len() - 1);
            let around = |dk: isize| {
                let i = (k as isize + dk).clamp(0, t.playback_speed.len() as isize - 1);
                t.playback_speed[i as usize]
            };
            println!(
                "  point {v} beat {u} offset {d} target {:.2} s speed {:.2} | {:.2} | {:.2}",
                t.target_times[k],
                around(-(of * 3.0) as isize),
                around(0),
                around((of * 3.0) as isize)
            );
        }
        println!("  found {:?}", hits.points);
    }
    // The frames that play the target: no wait on the first pose, no hold of the last.
    let playing = t.playback_speed.len() - t.speed.held_frames;
    let speeds = t.playback_speed[t.speed.waiting_frames.min(playing)..playing].to_vec();
    let tpose = pose_positions(&target.resample(FPS).map_err(|e| e.to_string())?);
    let opose = pose_positions(&t.motion.resample(FPS).map_err(|e| e.to_string())?);
    let height = body_height(&tpose);
    let (ta, oa) = (accelerations(&tpose), accelerations(&opose));
    let acc_ratio = quantile(&oa, 0.99) / quantile(&ta, 0.99);
    // Against every frame of the target at its own rate: the warp shows it between its
    // frames, and a 30 fps grid would count that as error.
    let native = pose_positions(target);
    let pose_p95 = 100.0 * quantile(&nearest_pose(&opose, &native), 0.95) / height;
    let slide = foot_slide(&t.motion, height)? / foot_slide(target, height)?;
    let len = t.output_seconds() / t.source_seconds;
    let seams = t
        .continuation
        .seams
        .iter()
        .map(|s| (s.pose_jump, s.velocity_jump))
        .collect();
    let c = &t.continuation;
    let mut note = match c.kind {
        "loop" => format!(
            "loop {:.2}-{:.2} s (mismatch {:.2}), {} joins",
            c.loop_start.unwrap_or(0.0),
            c.loop_end.unwrap_or(0.0),
            c.mismatch.unwrap_or(0.0),
            c.joins.len()
        ),
        "hold" => format!("HOLD from {:.2} s", c.held_from.unwrap_or(0.0)),
        "dynamics" => format!(
            "dynamics, energy {:.2} x the target's, still after {}",
            c.energy.unwrap_or(f64::NAN),
            c.still_after
                .map_or("never".to_string(), |s| format!("{s:.2} s"))
        ),
        _ => String::new(),
    };
    if t.speed.waiting_frames > 0 {
        let wait = t.speed.waiting_frames as f64 / t.output_fps();
        note.push_str(&format!(", waits {wait:.2} s on the first pose"));
    }
    if t.speed.widened {
        if let Some([lo, hi]) = t.speed.bounds {
            note.push_str(&format!(" bounds widened to {lo:.2}..{hi:.2}"));
        }
    }
    Ok(Row {
        len,
        hits: (within, hits.offsets.len()),
        speeds,
        inside: t.speed.inside,
        acc_ratio,
        pose_p95,
        slide,
        seams,
        warp_frames: t.gpdm.as_ref().map_or(0, |g| g.warp_frames),
        seconds,
        note,
    })
}

#[derive(Default)]
struct Totals {
    pairs: usize,
    hits: (usize, usize),
    frames: usize,
    in_range: f64,
    lens: Vec<f64>,
    speeds: Vec<f64>,
    accs: Vec<f64>,
    poses: Vec<f64>,
    slides: Vec<f64>,
    seams: Vec<(f64, f64)>,
    warp_frames: usize,
}

impl Totals {
    fn add(&mut self, r: &Row) {
        self.pairs += 1;
        self.hits.0 += r.hits.0;
        self.hits.1 += r.hits.1;
        self.frames += r.speeds.len();
        self.in_range += r.inside * r.speeds.len() as f64;
        self.lens.push(r.len);
        self.speeds.extend(&r.speeds);
        self.accs.push(r.acc_ratio);
        self.poses.push(r.pose_p95);
        if r.slide.is_finite() {
            self.slides.push(r.slide);
        }
        self.seams.extend(&r.seams);
        self.warp_frames += r.warp_frames;
    }

    fn print(&self, label: &str) {
        let seam = if self.seams.is_empty() {
            "no loop joins".to_string()
        } else {
            format!(
                "{} joins, pose jump max {:.2}, velocity jump max {:.2} (x the target's largest)",
                self.seams.len(),
                self.seams.iter().map(|s| s.0).fold(0.0, f64::max),
                self.seams.iter().map(|s| s.1).fold(0.0, f64::max)
            )
        };
        println!(
            "TOTAL {label}: {} pairs; len min {:.2}; hits {}/{} = {:.1} %; speed p5 {:.2} p50 \
             {:.2} p95 {:.2} max {:.2}, {:.1} % of frames inside the bounds; acc p99 ratio \
             median {:.2} max {:.2}; pose p95 median {:.2} max {:.2} % of body height; foot \
             sliding over the target's median {:.2} max {:.2}; seams: {seam}; frames showing \
             the warp's pose in a GPDM output {} = {:.1} %",
            self.pairs,
            self.lens.iter().copied().fold(f64::INFINITY, f64::min),
            self.hits.0,
            self.hits.1,
            100.0 * self.hits.0 as f64 / self.hits.1.max(1) as f64,
            quantile(&self.speeds, 0.05),
            quantile(&self.speeds, 0.5),
            quantile(&self.speeds, 0.95),
            self.speeds.iter().copied().fold(0.0, f64::max),
            100.0 * self.in_range / self.frames.max(1) as f64,
            quantile(&self.accs, 0.5),
            self.accs.iter().copied().fold(0.0, f64::max),
            quantile(&self.poses, 0.5),
            self.poses.iter().copied().fold(0.0, f64::max),
            quantile(&self.slides, 0.5),
            self.slides.iter().copied().fold(0.0, f64::max),
            self.warp_frames,
            100.0 * self.warp_frames as f64 / self.frames.max(1) as f64,
        );
    }
}

fn print_row(method: Method, pair: &str, r: &Row) {
    let seam = if r.seams.is_empty() {
        String::new()
    } else {
        format!(
            " seam pose {:.3} vel {:.3}",
            r.seams.iter().map(|s| s.0).fold(0.0, f64::max),
            r.seams.iter().map(|s| s.1).fold(0.0, f64::max)
        )
    };
    println!(
        "{:4} {pair:34} len {:.2} hits {:>2}/{:<2} speed {:.2}/{:.2}/{:.2}/{:.2} in {:.0} % \
         acc {:.2} pose {:.2} % slide {:.2}{seam} warp frames {} {:.1} s {}",
        method.name(),
        r.len,
        r.hits.0,
        r.hits.1,
        quantile(&r.speeds, 0.05),
        quantile(&r.speeds, 0.5),
        quantile(&r.speeds, 0.95),
        r.speeds.iter().copied().fold(0.0, f64::max),
        100.0 * r.inside,
        r.acc_ratio,
        r.pose_p95,
        r.slide,
        r.warp_frames,
        r.seconds,
        r.note
    );
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let has = |s: &str| args.iter().any(|a| a == s);
    let methods: Vec<Method> = if has("warp") {
        vec![Method::Warp]
    } else if has("gpdm") {
        vec![Method::Gpdm]
    } else {
        vec![Method::Warp, Method::Gpdm]
    };
    let cost = if has("distance") {
        MatchCost::Distance
    } else {
        MatchCost::Pace
    };
    let length = if has("target") {
        Length::Target
    } else {
        Length::Source
    };
    let continue_with: ContinueWith = match std::env::var("PACE_SWEEP_CONTINUE") {
        Ok(v) => v.parse().map_err(|e: onbeat::Error| e.to_string())?,
        Err(_) => ContinueWith::default(),
    };
    println!("match cost {cost}, length {length}, continue with {continue_with}");
    let e = |e: onbeat::Error| e.to_string();
    let dancer = make_sample(Sample::Dancer { bpm: 120.0 }, None, None, 0).map_err(e)?;
    let walker = make_sample(Sample::Walker, None, None, 0).map_err(e)?;
    let options = |method| {
        TransferOptions::builder()
            .method(method)
            .match_cost(cost)
            .length(length)
            .continue_with(continue_with)
            .seed(1)
            .check()
            .map_err(e)
    };
    let only = std::env::var("PACE_SWEEP_ONLY").unwrap_or_default();
    let wanted = |pair: &str| pair.contains(only.as_str());
    let wide = std::env::var_os("PACE_SWEEP_WIDE").is_some();
    // PACE_SWEEP_WIDE: dances and walks/runs beyond the development pairs, to see that
    // the figures hold outside them.
    let wide_targets: Vec<&str> = onbeat_testdata::cmu::SWEEP_WALKS_120
        .into_iter()
        .chain(["002_01.bvh"])
        .collect();
    let (sources, targets): (&[&str], &[&str]) = if wide {
        (&onbeat_testdata::cmu::SWEEP_DANCES, &wide_targets)
    } else {
        (&SOURCES, &TARGETS)
    };
    for method in methods {
        let mut totals = Totals::default();
        for &source in sources {
            let s = onbeat_testdata::cmu::motion(source)?;
            for &target in targets {
                let t = onbeat_testdata::cmu::motion(target)?;
                let pair = format!("{source} -> {target}");
                if !wanted(&pair) {
                    continue;
                }
                match measure(&s, &t, &options(method)?) {
                    Ok(r) => {
                        print_row(method, &pair, &r);
                        totals.add(&r);
                    }
                    Err(e) => println!("{} {pair:34} failed: {e}", method.name()),
                }
            }
        }
        let pair = "dancer120 -> walker (procedural)";
        if !wanted(pair) {
            totals.print(method.name());
            continue;
        }
        match measure(&dancer, &walker, &options(method)?) {
            Ok(r) => {
                print_row(method, pair, &r);
                totals.add(&r);
            }
            Err(e) => println!("{} {pair:34} failed: {e}", method.name()),
        }
        totals.print(method.name());
    }
    Ok(())
}
