//! GPDM re-timing variants on 60_10 -> 02_01: beat hits and acceleration at the joins
//! (`cargo run --release -p onbeat --example gpdm_joins`).
use onbeat::gpdm::{retime_gpdm, GpdmRetimeParams, ValidGpdmRetimeParams};
use onbeat::{analyse_features, analyse_rhythm, analysis_positions, beat_hits, match_to_beats};
use onbeat::{load, JointPositions, LoadOptions, ValidMotion};
use onbeat::{Preset, TransferOptions};
use onbeat_gpdm::{GpdmParams, SegmentSampler};
use onbeat_testdata::acceleration;

/// The GPDM method's parameters for the pipeline's `options`, checked.
fn gpdm_params(
    options: &TransferOptions,
    model: &GpdmParams,
    sampler: &SegmentSampler,
    follow_map: bool,
) -> ValidGpdmRetimeParams {
    GpdmRetimeParams::new(
        options.fps(),
        options.output_fps(),
        options.interpolation(),
        options.seed(),
    )
    .model(model.clone().check().expect("model parameters"))
    .sampler(sampler.clone().check().expect("sampler settings"))
    .follow_map(follow_map)
    // The paper's plain mean prediction: the variants this example compares.
    .poses(onbeat::gpdm::GpdmPoses::Mean)
    .check()
    .expect("GPDM parameters")
}

fn main() {
    let options = TransferOptions::builder()
        .preset(Preset::Walk)
        .seed(3)
        .check()
        .expect("options");
    let fps = options.fps();
    let at_60 = LoadOptions {
        input_fps: Some(60.0),
        ..LoadOptions::default()
    };
    // The CMU clips of $ONBEAT_DATA or ../shared/data.
    let cmu = onbeat_testdata::cmu::path;
    let source = load(&cmu("60_10_scaled.bvh"), &at_60).expect("source");
    let target = load(&cmu("02_01.amc"), &LoadOptions::default()).expect("target");
    let valid_target = ValidMotion::check(&target).expect("target");
    let sp = analysis_positions(&source, fps).expect("sp");
    let tp = analysis_positions(&target, fps).expect("tp");
    let rhythm = analyse_rhythm(&sp, &options, "60_10").expect("rhythm");
    let features = analyse_features(&tp, &options, "02_01").expect("features");
    let matched = match_to_beats(&rhythm, &features, &options, "60_10", "02_01").expect("match");
    let trel = tp.relative_to_root();
    let own = (1..trel.frames() - 1)
        .map(|i| acceleration(&trel, i))
        .fold(0.0, f64::max);
    println!(
        "matches {:?}; target's own max acceleration {own:.3}",
        matched.matches
    );
    let warp = onbeat::retime(&target, &matched.matches, &options, "02_01").expect("warp");
    let wp = analysis_positions(&warp.motion, fps).expect("wp");
    let wrel = wp.relative_to_root();
    let wj: Vec<String> = matched
        .matches
        .iter()
        .filter(|m| m.1 >= 1 && m.1 + 1 < wp.frames())
        .map(|m| format!("{:.2}", acceleration(&wrel, m.1)))
        .collect();
    let wall = (1..wp.frames() - 1)
        .map(|i| acceleration(&wrel, i))
        .fold(0.0, f64::max);
    let argmax = (1..wp.frames() - 1)
        .max_by(|&a, &b| acceleration(&wrel, a).total_cmp(&acceleration(&wrel, b)));
    println!(
        "warp: joins [{}] max anywhere {wall:.2} at {argmax:?}",
        wj.join(", ")
    );
    // Content kept: mean over output frames of the RMS joint distance (root-relative) to
    // the nearest target frame.
    let rel_t = tp.relative_to_root();
    let nearest = |p: &JointPositions| -> f64 {
        let rel = p.relative_to_root();
        let mut total = 0.0;
        for i in 0..rel.frames() {
            let f = rel.frame(i);
            let best = (0..rel_t.frames())
                .map(|j| {
                    let g = rel_t.frame(j);
                    (f.iter()
                        .zip(g)
                        .map(|(a, b)| (a - b).norm_squared())
                        .sum::<f64>()
                        / f.len() as f64)
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            total += best;
        }
        total / rel.frames() as f64
    };
    println!("warp: nearest-pose error {:.4}", nearest(&wp));
    // Reference for the GPDM chain itself: identity timing (keys every 10 frames).
    let identity: Vec<(usize, usize)> = (0..tp.frames()).step_by(10).map(|f| (f, f)).collect();
    let same = retime_gpdm(
        valid_target,
        &identity,
        &gpdm_params(
            &options,
            &GpdmParams::new(),
            &SegmentSampler::new().seed(3),
            false,
        ),
    )
    .expect("identity");
    let sp_same = analysis_positions(&same.motion, fps).expect("same");
    println!(
        "gpdm at the target's own timing: nearest-pose error {:.4}",
        nearest(&sp_same)
    );
    for iterations in [0, 10, 25, 50, 100, 1000] {
        let params = GpdmParams::new().max_iterations(iterations).tolerance(0.0);
        let out = retime_gpdm(
            valid_target,
            &matched.matches,
            &gpdm_params(&options, &params, &SegmentSampler::new().seed(3), false),
        )
        .expect("gpdm");
        let op = analysis_positions(&out.motion, fps).expect("op");
        let hits = beat_hits(&op, &matched.matches, &options).expect("hits");
        println!(
            "budget {iterations:>4} (tolerance 0): offsets {:?} nearest-pose error {:.4} neighbour correlation {:.4} stop {:?}",
            hits.offsets,
            nearest(&op),
            out.gpdm.neighbour_correlation(),
            out.gpdm.model().stop_reason
        );
    }
    for (follow, rho, balanced, dynamics) in [
        (false, 1.0, false, 0.0),
        (false, 1.0, false, 0.1),
        (false, 1.0, false, 1.0),
        (false, 1.0, false, 10.0),
        (false, 0.0, false, 0.0),
        (true, 1.0, false, 0.0),
        (false, 1.0, true, 0.0),
        (false, 1.0, true, 1.0),
    ] {
        let sampler = SegmentSampler::new()
            .seed(3)
            .reliability_weight(rho)
            .dynamics_weight(dynamics);
        let params = GpdmParams::new().balanced(balanced);
        let out = retime_gpdm(
            valid_target,
            &matched.matches,
            &gpdm_params(&options, &params, &sampler, follow),
        )
        .expect("gpdm");
        let op = analysis_positions(&out.motion, fps).expect("op");
        let orel = op.relative_to_root();
        let hits = beat_hits(&op, &matched.matches, &options).expect("hits");
        let joins: Vec<String> = matched
            .matches
            .iter()
            .filter(|m| m.1 >= 1 && m.1 + 1 < op.frames())
            .map(|m| format!("{:.2}", acceleration(&orel, m.1)))
            .collect();
        let all = (1..op.frames() - 1)
            .map(|i| acceleration(&orel, i))
            .fold(0.0, f64::max);
        println!(
            "follow_map {follow:5} rho {rho:3} balanced {balanced:5} dynamics {dynamics:4}: offsets {:?} joins [{}] max anywhere {all:.2} nearest-pose error {:.4}",
            hits.offsets,
            joins.join(", "),
            nearest(&op)
        );
    }
}
