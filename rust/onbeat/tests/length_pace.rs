//! Issue 12 end to end: the output covers the whole source at a natural pace. A short
//! cyclic target is looped to the end of the source, a non-cyclic one holds its last pose
//! (and the report says which), the playback speed stays inside its bounds, the feature
//! points land on their beats, and `Length::Target` keeps the paper's output.

use onbeat::sample::{make_sample, Sample};
use onbeat::{
    analysis_positions, beat_hits, transfer, transfer_from, BpmGrid, ContinueWith, Length,
    MatchCost, Method, Motion, Source, Transfer, TransferOptions, TransferReport,
};

const FPS: f64 = 30.0;

fn run(source: &Motion, target: &Motion, options: &TransferOptions) -> Transfer {
    transfer(
        &source.positions().check().unwrap(),
        &target.positions().check().unwrap(),
        target,
        options,
    )
    .unwrap()
}

/// `target` re-timed onto `grid` with `options`.
fn on_grid(grid: BpmGrid, target: &Motion, options: &TransferOptions) -> Transfer {
    transfer_from(
        Source::Grid(grid),
        "grid",
        &Default::default(),
        &target.positions().check().unwrap(),
        target,
        options,
    )
    .unwrap()
}

/// The default options with an output of `seconds`.
fn lasting(seconds: f64) -> TransferOptions {
    TransferOptions::builder()
        .length(Length::Seconds(seconds))
        .check()
        .unwrap()
}

/// Share of matched points found again on the output within 1 analysis frame.
fn hits_within_one(t: &Transfer, options: &TransferOptions) -> (usize, usize) {
    let out = analysis_positions(&t.motion, FPS).unwrap();
    let hits = beat_hits(&out, &t.matches, options).unwrap();
    let within = hits.offsets.iter().filter(|d| d.abs() <= 1).count();
    eprintln!("offsets {:?}", hits.offsets);
    (within, hits.offsets.len())
}

/// The walker with its root sinking steadily (a crouch that never comes back up): no
/// loop point matches its pose.
fn sinking_walker(seconds: f64) -> Motion {
    let mut m = make_sample(Sample::Walker, Some(seconds), None, 2).unwrap();
    let up = m.up.unit();
    let fps = m.fps;
    for (i, p) in m.poses.iter_mut().enumerate() {
        p.translations[0] -= up * (0.12 * i as f64 / fps);
    }
    m
}

#[test]
fn a_short_walker_covers_a_longer_dance_at_a_natural_pace() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(20.0), None, 5).unwrap();
    let walker = make_sample(Sample::Walker, Some(4.0), None, 5).unwrap();
    let options = TransferOptions::default();
    let t = run(&dancer, &walker, &options);
    // The whole dance: as many output frames as the dance has (both at 30 fps).
    assert_eq!(t.output_frames(), dancer.frames());
    assert!((t.output_seconds() - t.source_seconds).abs() < 1e-9);
    assert_eq!(t.continuation.kind, "loop");
    assert!(!t.continuation.joins.is_empty());
    let (lo, hi) = (
        t.continuation.loop_start.unwrap(),
        t.continuation.loop_end.unwrap(),
    );
    assert!(0.0 <= lo && lo < hi && hi <= walker.duration() + 1e-9);
    // Seams no larger than the walker's own largest frame-to-frame change.
    for s in &t.continuation.seams {
        assert!(s.pose_jump <= 1.0, "{s:?}");
        assert!(s.velocity_jump <= 1.05, "{s:?}");
    }
    // The pace: per output frame, inside the bounds on at least 95 % of the frames.
    assert_eq!(t.playback_speed.len(), t.output_frames());
    assert!(t.speed.inside >= 0.95, "{:?}", t.speed);
    assert!(!t.speed.widened);
    // Over the frames that play (any wait on the first pose left out).
    let playing = &t.playback_speed[t.speed.waiting_frames..];
    let own_inside = playing
        .iter()
        .filter(|&&s| (0.67 - 1e-9..=1.5 + 1e-9).contains(&s))
        .count();
    assert!((own_inside as f64 / playing.len() as f64 - t.speed.inside).abs() < 1e-9);
    // Matched all the way: the last matched beat is in the last two seconds.
    let last = t.matches.last().unwrap().1 as f64 / FPS;
    assert!(last > t.output_seconds() - 2.0, "last match at {last} s");
    let (within, of) = hits_within_one(&t, &options);
    assert!(within * 100 >= 95 * of, "{within} of {of} within 1 frame");
    // No beat, and so no marker, after the end of the output.
    assert!(t.beat_times.iter().all(|&b| b <= t.output_seconds() + 1e-9));
    assert!(t.beats.iter().all(|&b| b < t.output_frames()));
    // Target times are the walker's own: the loop's copies map back into the loop.
    assert!(t
        .target_times
        .iter()
        .all(|&s| (0.0..=walker.duration() + 1e-9).contains(&s)));
    let report = TransferReport::of(&t).to_json();
    assert_eq!(report["continuation"]["kind"], "loop");
    assert_eq!(report["length"], "source");
    assert_eq!(report["match_cost"], "pace");
}

/// `ContinueWith::Dynamics` (issue 12): the short walker continued by its GPDM's mean
/// dynamics covers the whole dance, the same output for the same seed, with one join at
/// the walker's end that jumps no more than the loop's joins may (the walker's own
/// largest change).
#[test]
fn a_dynamics_continuation_is_seeded_covers_the_output_and_joins_smoothly() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(10.0), None, 5).unwrap();
    let walker = make_sample(Sample::Walker, Some(4.0), None, 5).unwrap();
    let options = TransferOptions::builder()
        .method(Method::Gpdm)
        .continue_with(ContinueWith::Dynamics)
        .seed(3)
        .check()
        .unwrap();
    let t = run(&dancer, &walker, &options);
    let again = run(&dancer, &walker, &options);
    assert_eq!(t.motion.poses, again.motion.poses);
    assert_eq!(t.output_frames(), dancer.frames());
    let c = &t.continuation;
    assert_eq!(c.kind, "dynamics");
    assert_eq!(c.joins.len(), 1, "{c:?}");
    assert_eq!(c.seams.len(), 1, "{c:?}");
    let s = &c.seams[0];
    assert!(s.pose_jump <= 1.0, "{s:?}");
    assert!(s.velocity_jump <= 1.05, "{s:?}");
    assert!(c.energy.is_some_and(|e| e.is_finite() && e >= 0.0), "{c:?}");
    // The continuation is no frame of the walker: its target time is the walker's end.
    assert!(t
        .target_times
        .iter()
        .all(|&s| (0.0..=walker.duration() + 1e-9).contains(&s)));
    let report = TransferReport::of(&t).to_json();
    assert_eq!(report["continuation"]["kind"], "dynamics");
}

#[test]
fn a_grid_gives_as_many_seconds_as_asked() {
    let walker = make_sample(Sample::Walker, Some(5.0), None, 1).unwrap();
    let grid = BpmGrid::new(100.0, 0.3).unwrap();
    let options = lasting(16.0);
    let t = on_grid(grid, &walker, &options);
    assert_eq!(t.output_frames(), 16 * 30 + 1);
    assert_eq!(t.continuation.kind, "loop");
    assert!(t.speed.inside >= 0.95, "{:?}", t.speed);
    let (within, of) = hits_within_one(&t, &options);
    assert!(within * 100 >= 95 * of, "{within} of {of} within 1 frame");
    // Without a length a grid lasts as long as the target.
    let t = on_grid(grid, &walker, &TransferOptions::default());
    assert!((t.output_seconds() - walker.duration()).abs() < 1.0 / 30.0 + 1e-9);
}

/// A song whose first beat comes after an intro: a looped walker plays the intro at its
/// own pace and the step it reaches then takes the first beat. Before the lead-in could
/// leave the first steps to the intro, the first step waited for the first beat and the
/// walker crept through the intro at 0.07x (`onbeat transfer --bpm 110 --offset 8` onto
/// CMU 02_01).
#[test]
fn an_intro_before_the_first_beat_plays_at_the_targets_own_pace() {
    let walker = make_sample(Sample::Walker, Some(5.0), None, 3).unwrap();
    let intro = 8.0;
    let options = lasting(20.0);
    let t = on_grid(BpmGrid::new(110.0, intro).unwrap(), &walker, &options);
    assert_eq!(t.continuation.kind, "loop");
    // Every output frame plays inside the speed bounds, the intro's included.
    let intro_frames = (intro * FPS) as usize;
    let slowest = t.playback_speed[..intro_frames]
        .iter()
        .fold(f64::INFINITY, |m, &s| m.min(s));
    assert!(
        slowest >= 0.67,
        "the intro plays at {slowest}x at its slowest"
    );
    assert!(t.speed.inside >= 0.99, "{:?}", t.speed);
    // The walker enters at a later step: the first matched point is near the first
    // beat's time in the (looped) walker, not its first step.
    let (v0, u0) = t.matches[0];
    assert!(
        u0 as f64 >= intro * FPS - 1.0,
        "first match on beat frame {u0}"
    );
    assert!(v0 > t.features.points[0], "first matched point {v0}");
    assert!(
        (v0 as f64 - u0 as f64).abs() <= 0.5 * FPS,
        "{:?}",
        t.matches[0]
    );
    let (within, of) = hits_within_one(&t, &options);
    assert!(within * 100 >= 95 * of, "{within} of {of} within 1 frame");
}

/// The same intro before a target that is not cyclic: it keeps its first step for the
/// first beat, and waits on its first pose rather than creeping through the intro (it
/// played its first 0.3 s over 8 s before, at 0.04x).
#[test]
fn a_target_that_is_not_cyclic_waits_on_its_first_pose_through_an_intro() {
    let target = sinking_walker(4.0);
    let intro = 8.0;
    let options = lasting(16.0);
    let t = on_grid(BpmGrid::new(110.0, intro).unwrap(), &target, &options);
    assert_eq!(t.continuation.kind, "hold", "{:?}", t.continuation);
    assert_eq!(t.matches[0], (t.features.points[0], t.beats[0]));
    // It waits most of the intro, then plays no slower than the slowest speed.
    let waiting = t.speed.waiting_frames;
    assert!(waiting as f64 > 0.8 * intro * FPS, "waits {waiting} frames");
    assert!(t.motion.poses[..waiting]
        .iter()
        .all(|p| p == &t.motion.poses[0]));
    // (The frame where it starts moving shows part of a frame's motion.)
    assert!(t.speed.p5 >= 0.67 - 1e-6, "{:?}", t.speed);
    assert!(t.speed.inside >= 0.95, "{:?}", t.speed);
    assert_eq!(
        TransferReport::of(&t).to_json()["speed"]["waiting_frames"],
        waiting
    );
    let (within, of) = hits_within_one(&t, &options);
    assert!(within * 100 >= 95 * of, "{within} of {of} within 1 frame");
}

#[test]
fn a_target_that_is_not_cyclic_holds_its_last_pose_and_says_so() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(12.0), None, 4).unwrap();
    let target = sinking_walker(4.0);
    let options = TransferOptions::default();
    let t = run(&dancer, &target, &options);
    assert_eq!(t.output_frames(), dancer.frames());
    assert_eq!(t.continuation.kind, "hold", "{:?}", t.continuation);
    let from = t.continuation.held_from.unwrap();
    assert!(
        from > 2.0 && from < t.output_seconds(),
        "held from {from} s"
    );
    // After `held_from` the pose does not change, and the frames are counted as held.
    let k = (from * 30.0).round() as usize;
    let last = t.motion.poses.last().unwrap();
    assert_eq!(&t.motion.poses[k + 1], last);
    assert!(t.speed.held_frames + k + 1 >= t.output_frames());
    assert!(t.speed.held_frames > 0);
    // The report carries it.
    let report = TransferReport::of(&t).to_json();
    assert_eq!(report["continuation"]["kind"], "hold");
}

#[test]
fn length_target_keeps_the_papers_output() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(20.0), None, 5).unwrap();
    let walker = make_sample(Sample::Walker, Some(4.0), None, 5).unwrap();
    let options = TransferOptions::builder()
        .length(Length::Target)
        .match_cost(MatchCost::Distance)
        .check()
        .unwrap();
    let t = run(&dancer, &walker, &options);
    assert_eq!(t.continuation.kind, "none");
    // The output ends when the target does, every feature point matched by the paper's
    // DP.
    let end = t.continued_times.last().copied().unwrap();
    assert!((end - walker.duration()).abs() < 1e-9, "{end}");
    assert!(t.output_seconds() < t.source_seconds);
    let paper = onbeat_matching::match_points(&t.rhythm.beats, &t.features.points).unwrap();
    assert_eq!(t.matches, paper);
    assert_eq!(t.speed.bounds, None);
    assert!(t.beat_times.iter().all(|&b| b <= t.output_seconds() + 1e-9));
}

/// Lengths known only in the pipeline (the source's, the target's) at an absurd rate are
/// refused by name, as a length in seconds is by the options' check: the Python fuzz
/// found a 2.9 s output at 10^9 fps and a 5-frame target stated at 10^9 fps continued
/// over the song each aborting the process on a many-gigabyte allocation.
#[test]
fn an_output_or_continuation_past_the_frame_bound_is_an_error() {
    let dancer = make_sample(Sample::Dancer { bpm: 110.0 }, Some(8.0), None, 5).unwrap();
    let walker = make_sample(Sample::Walker, Some(3.0), None, 5).unwrap();
    let fast_output = TransferOptions::builder()
        .length(Length::Target)
        .output_fps(1e9)
        .check()
        .unwrap();
    let err = transfer(
        &dancer.positions().check().unwrap(),
        &walker.positions().check().unwrap(),
        &walker,
        &fast_output,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("the output would have") && err.contains("1000000000 fps"),
        "{err}"
    );
    let mut fast_target = walker.clone();
    fast_target.fps = 1e9;
    let err = transfer(
        &dancer.positions().check().unwrap(),
        &fast_target.positions().check().unwrap(),
        &fast_target,
        &TransferOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("frames allowed"), "{err}");
}
