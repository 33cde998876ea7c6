//! The command line from outside: the built binary on generated files, good and bad.
//! Every bad input must give a non-zero exit status and a message naming the file (and
//! where possible the line or frame) and the problem, never a panic.

use std::path::{Path, PathBuf};

mod common;

use common::{fails, json, p, read_json, succeeds};

fn scratch(test: &str) -> PathBuf {
    common::scratch("onbeat-cli", test)
}

fn dancer(dir: &Path, seconds: &str) -> PathBuf {
    let path = dir.join(format!("dancer{seconds}.bvh"));
    succeeds(&[
        "sample",
        "dancer",
        "--bpm",
        "120",
        "--seconds",
        seconds,
        "-o",
        p(&path),
    ]);
    path
}

fn walker(dir: &Path, seconds: &str) -> PathBuf {
    let path = dir.join(format!("walker{seconds}.bvh"));
    succeeds(&["sample", "walker", "--seconds", seconds, "-o", p(&path)]);
    path
}

/// `onbeat transfer SOURCE TARGET -o OUT --report REPORT EXTRA...`, which must succeed;
/// the report it wrote.
fn transfer_report(
    source: &Path,
    target: &Path,
    out: &Path,
    report: &Path,
    extra: &[&str],
) -> serde_json::Value {
    let mut args = vec![
        "transfer",
        p(source),
        p(target),
        "-o",
        p(out),
        "--report",
        p(report),
    ];
    args.extend_from_slice(extra);
    succeeds(&args);
    read_json(report)
}

#[test]
fn good_inputs_give_the_contract_fields() {
    let dir = scratch("good");
    let d = dancer(&dir, "20");
    let w = walker(&dir, "10");
    let beats = json(&succeeds(&["beats", p(&d), "--json"]));
    for key in ["fps", "frames", "candidates", "beats", "period", "afpr"] {
        assert!(beats.get(key).is_some(), "beats --json lacks {key}");
    }
    assert_eq!(beats["fps"], 30.0);
    let features = json(&succeeds(&[
        "features",
        p(&w),
        "--preset",
        "walk",
        "--json",
    ]));
    for key in ["fps", "frames", "points", "curve"] {
        assert!(features.get(key).is_some(), "features --json lacks {key}");
    }
    let out = dir.join("out.bvh");
    let report = dir.join("report.json");
    let r = transfer_report(&d, &w, &out, &report, &["--method", "warp", "--seed", "1"]);
    for key in [
        "beats",
        "feature_points",
        "matches",
        "output_frames",
        "output_fps",
        "seconds",
    ] {
        assert!(r.get(key).is_some(), "report lacks {key}");
    }
    for stage in ["rhythm", "features", "matching", "retime"] {
        assert!(r["seconds"][stage].as_f64().unwrap() >= 0.0);
    }
    // The output is a readable BVH with the announced number of frames.
    let again = json(&succeeds(&["features", p(&out), "--json"]));
    assert_eq!(again["frames"], r["output_frames"]);
}

#[test]
fn missing_and_unknown_files_are_named() {
    let dir = scratch("missing");
    let none = dir.join("nope.bvh");
    let err = fails(&["beats", p(&none), "--json"]);
    assert!(err.contains("nope.bvh"), "{err}");
    let txt = dir.join("motion.txt");
    std::fs::write(&txt, "hello").unwrap();
    let err = fails(&["features", p(&txt)]);
    assert!(
        err.contains("motion.txt") && err.contains("format"),
        "{err}"
    );
    let amc = dir.join("07_01.amc");
    std::fs::write(&amc, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\n").unwrap();
    let err = fails(&["features", p(&amc)]);
    assert!(err.contains("07_01.amc") && err.contains("asf"), "{err}");
}

#[test]
fn malformed_bvh_names_file_and_line() {
    let dir = scratch("malformed");
    let d = dancer(&dir, "4");
    let text = std::fs::read_to_string(&d).unwrap();
    let lines: Vec<&str> = text.lines().collect();

    // Truncated: the header announces more frames than there are.
    let cut = dir.join("truncated.bvh");
    std::fs::write(&cut, lines[..lines.len() - 20].join("\n")).unwrap();
    let err = fails(&["beats", p(&cut)]);
    assert!(
        err.contains("truncated.bvh") && err.contains("line"),
        "{err}"
    );

    // A NaN in the motion.
    let nan = dir.join("nan.bvh");
    let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let last = l.len() - 5;
    let mut values: Vec<&str> = l[last].split_whitespace().collect();
    values[3] = "nan";
    l[last] = values.join(" ");
    std::fs::write(&nan, l.join("\n")).unwrap();
    let err = fails(&["beats", p(&nan)]);
    assert!(err.contains("nan.bvh") && err.contains("line"), "{err}");

    // Zero frames.
    let zero = dir.join("zero.bvh");
    let motion = lines.iter().position(|s| s.trim() == "MOTION").unwrap();
    let mut z: Vec<String> = lines[..=motion].iter().map(|s| s.to_string()).collect();
    z.push("Frames: 0".into());
    z.push("Frame Time: 0.0333333".into());
    std::fs::write(&zero, z.join("\n")).unwrap();
    let err = fails(&["features", p(&zero)]);
    assert!(err.contains("zero.bvh") && err.contains("frames"), "{err}");

    // Unknown rotation channel.
    let order = dir.join("order.bvh");
    let bad = text.replacen("Zrotation", "Qrotation", 1);
    std::fs::write(&order, bad).unwrap();
    let err = fails(&["beats", p(&order)]);
    assert!(err.contains("order.bvh") && err.contains("line"), "{err}");
}

#[test]
fn motion_the_analysis_cannot_use_is_explained() {
    let dir = scratch("analysis");
    // Shorter than one analysis window (2 s).
    let short = dancer(&dir, "1");
    let err = fails(&["beats", p(&short)]);
    assert!(
        err.contains("dancer1.bvh") && err.contains("window"),
        "{err}"
    );

    // A motion that never moves: no extrema.
    let d = dancer(&dir, "4");
    let text = std::fs::read_to_string(&d).unwrap();
    let motion = text.find("Frame Time:").unwrap();
    let header_end = motion + text[motion..].find('\n').unwrap() + 1;
    let first = text[header_end..].lines().next().unwrap().to_string();
    let frames = 120;
    let mut still = text[..header_end].replace(
        &text[text.find("Frames:").unwrap()..motion],
        &format!("Frames: {frames}\n"),
    );
    for _ in 0..frames {
        still.push_str(&first);
        still.push('\n');
    }
    let still_path = dir.join("still.bvh");
    std::fs::write(&still_path, still).unwrap();
    let err = fails(&["beats", p(&still_path)]);
    assert!(err.contains("still.bvh"), "{err}");
}

#[test]
fn bad_options_are_named() {
    let dir = scratch("options");
    let d = dancer(&dir, "6");
    let w = walker(&dir, "4");
    let out = dir.join("o.bvh");
    let err = fails(&[
        "transfer",
        p(&d),
        p(&w),
        "-o",
        p(&out),
        "--weights",
        "0.5,0.5,0.5",
    ]);
    assert!(err.contains("weights"), "{err}");
    let err = fails(&[
        "transfer",
        p(&d),
        p(&w),
        "-o",
        p(&out),
        "--method",
        "spline",
    ]);
    assert!(err.contains("method") && err.contains("warp"), "{err}");
    let err = fails(&["beats", p(&d), "--fps", "nan"]);
    assert!(err.contains("fps"), "{err}");
    let err = fails(&["beats", p(&d), "--tempo-range", "150:90"]);
    assert!(err.contains("tempo-range"), "{err}");
    let err = fails(&["beats", p(&d), "--input-fps=-3"]);
    assert!(err.contains("frame rate -3"), "{err}");
    let err = fails(&["features", p(&w), "--preset", "tango"]);
    assert!(err.contains("tango"), "{err}");
    let err = fails(&[
        "transfer",
        p(&d),
        p(&w),
        "-o",
        p(&dir.join("no/such/dir/o.bvh")),
    ]);
    assert!(err.contains("o.bvh"), "{err}");
}

#[test]
fn too_few_beats_fails_unless_extended() {
    let dir = scratch("extend");
    let d = dancer(&dir, "3");
    let w = walker(&dir, "12");
    let out = dir.join("o.bvh");
    // The paper's output (until the target ends): every feature point needs a beat.
    let mut args = vec![
        "transfer",
        p(&d),
        p(&w),
        "-o",
        p(&out),
        "--length",
        "target",
    ];
    let err = fails(&args);
    assert!(
        err.contains("beats") && err.contains("--extend-beats"),
        "{err}"
    );
    let report = dir.join("r.json");
    args.extend(["--extend-beats", "--report", p(&report)]);
    succeeds(&args);
    let r: serde_json::Value = read_json(&report);
    let beats = r["beats"].as_array().unwrap().len();
    let points = r["feature_points"].as_array().unwrap().len();
    assert!(beats >= points && r["matches"].as_array().unwrap().len() == points);
    // The default: as long as the source, the points after its end left unmatched.
    let r = transfer_report(&d, &w, &out, &report, &[]);
    assert_eq!(r["continuation"]["kind"], "none");
    // As many frames as the source (a 3 s sample: 90 frames at 30 fps).
    assert_eq!(r["output_frames"].as_u64(), Some(90), "3 s at 30 fps");
    // The new options' errors name them.
    for (opt, bad) in [
        ("--length", "long"),
        ("--match-cost", "area"),
        ("--min-speed", "1.2"),
        ("--max-speed", "0.5"),
    ] {
        let err = fails(&["transfer", p(&d), p(&w), "-o", p(&out), opt, bad]);
        assert!(err.contains(&opt[2..]), "{opt} {bad}: {err}");
    }
}

/// A 4 s walker onto a 12 s dance: looped to the end of the dance at a natural pace.
#[test]
fn a_short_cyclic_target_is_continued_to_the_end_of_the_source() {
    let dir = scratch("continue");
    let d = dancer(&dir, "12");
    let w = walker(&dir, "4");
    let (out, report) = (dir.join("o.bvh"), dir.join("r.json"));
    let r = transfer_report(&d, &w, &out, &report, &[]);
    // As many frames as the source (the 12 s dancer: 360 frames at 30 fps).
    assert_eq!(r["output_frames"].as_u64(), Some(360));
    assert_eq!(r["continuation"]["kind"], "loop");
    assert_eq!(r["playback_speed"].as_array().unwrap().len(), 360);
    assert!(
        r["speed"]["inside"].as_f64().unwrap() >= 0.95,
        "{}",
        r["speed"]
    );
    let r = transfer_report(&d, &w, &out, &report, &["--length", "7.5"]);
    assert_eq!(r["output_frames"].as_u64(), Some(226));
    // Continued by the target's GPDM dynamics instead: the whole source, one join at the
    // target's end, its seam, energy and stillness reported; a bad name is refused.
    let r = transfer_report(&d, &w, &out, &report, &["--continue-with", "dynamics"]);
    assert_eq!(r["output_frames"].as_u64(), Some(360));
    let c = &r["continuation"];
    assert_eq!(c["kind"], "dynamics", "{c}");
    assert_eq!(c["joins"].as_array().map(Vec::len), Some(1), "{c}");
    assert!(c["energy"].as_f64().is_some_and(|e| e > 0.0), "{c}");
    let err = fails(&[
        "transfer",
        p(&d),
        p(&w),
        "-o",
        p(&out),
        "--continue-with",
        "mirror",
    ]);
    assert!(
        err.contains("continue-with") && err.contains("dynamics"),
        "{err}"
    );
}

/// A CMU clip of the development data ($ONBEAT_DATA or ../shared/data), as the argument
/// string the spawned binary is given.
fn cmu(file: &str) -> String {
    onbeat_testdata::cmu::path(file)
        .to_str()
        .expect("the data path is UTF-8")
        .to_owned()
}

/// The check from outside: transfer 60_10 (60 fps data, header 120) onto the 02_01
/// walk, then `features` on the written output with the same weights: every matched beat
/// has an output feature point within 1 frame.
#[test]
fn salsa_onto_walk_from_the_command_line() {
    let dir = scratch("salsa");
    let (src, tgt) = (cmu("60_10_scaled.bvh"), cmu("02_01.amc"));
    let out = dir.join("salsa-walk.bvh");
    let report = dir.join("report.json");
    succeeds(&[
        "transfer",
        &src,
        &tgt,
        "--source-fps",
        "60",
        "--preset",
        "walk",
        "-o",
        p(&out),
        "--report",
        p(&report),
    ]);
    let r: serde_json::Value = read_json(&report);
    assert_eq!(r["output_fps"], 30.0);
    let again = json(&succeeds(&[
        "features",
        p(&out),
        "--preset",
        "walk",
        "--json",
    ]));
    let points: Vec<i64> = again["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    let matches = r["matches"].as_array().unwrap();
    assert!(matches.len() >= 3);
    for m in matches {
        let beat = m[1].as_i64().unwrap();
        let nearest = points.iter().map(|p| (p - beat).abs()).min().unwrap();
        assert!(
            nearest <= 1,
            "beat {beat}: nearest output feature point {nearest} frames away ({points:?})"
        );
    }
}

#[test]
fn gpdm_method_reports_its_model_and_variance() {
    let dir = scratch("gpdm");
    let d = dancer(&dir, "8");
    let w = walker(&dir, "4");
    let out = dir.join("g.bvh");
    let report = dir.join("g.json");
    let r = transfer_report(&d, &w, &out, &report, &["--method", "gpdm", "--seed", "7"]);
    assert_eq!(r["method"], "gpdm");
    let variance = r["variance"].as_array().expect("per-frame variance");
    assert_eq!(variance.len() as u64, r["output_frames"].as_u64().unwrap());
    assert!(variance.iter().all(|v| v.as_f64().unwrap() >= 0.0));
    assert!(r["gpdm"]["iterations"].as_u64().unwrap() > 0);
    let again = json(&succeeds(&["features", p(&out), "--json"]));
    assert_eq!(again["frames"], r["output_frames"]);
}

/// The beat level is the extractor's least certain decision, so `beats` says which
/// evidence chose it and how the other metrical levels scored, and its hint is a working
/// command line: the range it names takes the runner-up level.
#[test]
fn the_level_report_names_its_evidence_and_a_working_override() {
    let dir = scratch("level");
    let d = dancer(&dir, "20");
    let j = json(&succeeds(&["beats", p(&d), "--json"]));
    let e = &j["level_evidence"];
    assert_eq!(e["decided_by"], "periodicity", "{e}");
    let alts = e["alternatives"].as_array().expect("alternatives");
    let scores: Vec<f64> = alts
        .iter()
        .map(|a| a["relative_score"].as_f64().unwrap())
        .collect();
    assert!(scores.iter().all(|s| (0.0..=1.0).contains(s)), "{scores:?}");
    assert!(scores.windows(2).all(|w| w[0] >= w[1]), "{scores:?}");
    let double = alts
        .iter()
        .find(|a| a["relation"] == "double")
        .expect("the double tempo is inside the search range");
    assert!(
        (double["bpm"].as_f64().unwrap() / 240.0 - 1.0).abs() < 0.05,
        "{double}"
    );

    let text = String::from_utf8_lossy(&succeeds(&["beats", p(&d)]).stdout).into_owned();
    assert!(
        text.contains("level: periodicity: the motion repeats most at 120 BPM"),
        "{text}"
    );
    let hint = text
        .lines()
        .find(|l| l.starts_with("to take the "))
        .unwrap_or_else(|| panic!("no hint in {text}"));
    let range = hint.rsplit(' ').next().unwrap();
    let (lo, hi) = range.split_once(':').unwrap();
    let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
    let best = alts[0]["bpm"].as_f64().unwrap();
    assert!(lo < best && best < hi, "{hint} for {best}");
    // The hint is the report's own `tempo_range` for that level (the add-on's button
    // takes the same one).
    let given = &alts[0]["tempo_range"];
    let given = (given[0].as_f64().unwrap(), given[1].as_f64().unwrap());
    assert!(
        (given.0 - lo).abs() <= 0.5 && (given.1 - hi).abs() <= 0.5,
        "{hint} against {given:?}"
    );
    let taken = json(&succeeds(&[
        "beats",
        p(&d),
        "--tempo-range",
        range,
        "--json",
    ]));
    let bpm = taken["tempo_bpm"].as_f64().unwrap();
    assert!((lo..=hi).contains(&bpm), "{hint}: {bpm} BPM");
    assert!(
        taken["level_evidence"]["decided_by"]
            .as_str()
            .unwrap()
            .starts_with("tempo range, "),
        "{}",
        taken["level_evidence"]
    );

    let w = walker(&dir, "10");
    let r = transfer_report(&d, &w, &dir.join("o.bvh"), &dir.join("r.json"), &[]);
    assert_eq!(r["level_evidence"], *e);
}
