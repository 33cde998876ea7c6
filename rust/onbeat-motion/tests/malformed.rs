//! Bad input gives the right error, naming file, line, frame and joint; odd but valid
//! input (line endings, spacing) reads the same as clean input.

mod common;

use onbeat_motion::{parse_amc, parse_asf, parse_bvh, LoadOptions, MotionError};

const BVH: &str = "60_10_scaled.bvh";

fn bvh(data: &[u8]) -> Result<onbeat_motion::Motion, MotionError> {
    parse_bvh(data, "test.bvh", &LoadOptions::default())
}

/// Line number (1-based) of the first line starting with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + 1
}

fn real_bvh() -> String {
    String::from_utf8(common::read(BVH)).unwrap()
}

#[test]
fn crlf_lf_and_mixed_endings_read_the_same() {
    let lf = real_bvh().replace("\r\n", "\n");
    let crlf = lf.replace('\n', "\r\n");
    // Mixed: CRLF in the hierarchy, LF in the motion (as the 131_* files), plus tabs.
    let cut = lf.find("MOTION").unwrap();
    let mixed = format!(
        "{}{}",
        lf[..cut].replace('\n', "\r\n").replace(' ', "\t "),
        &lf[cut..]
    );
    let a = bvh(lf.as_bytes()).unwrap();
    for other in [crlf, mixed] {
        let b = bvh(other.as_bytes()).unwrap();
        assert_eq!(a.poses, b.poses);
        assert_eq!(a.skeleton, b.skeleton);
    }
    // The real mixed-ending file and CRLF AMC files are covered by real_clips.rs.
}

#[test]
fn wrong_value_count_names_line_and_frame() {
    let text = real_bvh();
    let first = line_of(&text, "Frame Time") + 1;
    let lines: Vec<&str> = text.lines().collect();
    let mut broken: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    let row = &mut broken[first - 1];
    let cut = row.trim_end().rfind(' ').unwrap();
    row.truncate(cut); // drop the last value of frame 0
    let err = bvh(broken.join("\n").as_bytes()).unwrap_err();
    assert!(
        matches!(err, MotionError::ValueCount { line, frame: 0, expected: 132, got: 131, .. } if line == first),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        format!("test.bvh line {first}: frame 0: expected 132 values, got 131")
    );
}

#[test]
fn truncated_motion_is_reported() {
    let text = real_bvh();
    let cut = text.len() * 2 / 3;
    let cut = text[..cut].rfind('\n').unwrap();
    let err = bvh(&text.as_bytes()[..cut]).unwrap_err();
    assert!(
        matches!(err, MotionError::Truncated { expected: 1197, got, .. } if got < 1197 && got > 0),
        "{err}"
    );
    // Cut inside a line: that frame has too few values.
    let inside = text[..cut].trim_end().rfind(' ').unwrap();
    let err = bvh(&text.as_bytes()[..inside]).unwrap_err();
    assert!(matches!(err, MotionError::ValueCount { .. }), "{err}");
}

#[test]
fn nan_and_inf_are_rejected_with_joint_and_channel() {
    let text = real_bvh();
    let first = line_of(&text, "Frame Time") + 1;
    for bad in ["nan", "inf", "-inf", "1.2.3", "x"] {
        let mut lines: Vec<String> = text.lines().map(|s| s.to_string()).collect();
        let row = &lines[first];
        let vals: Vec<&str> = row.split_whitespace().collect();
        let mut vals: Vec<String> = vals.iter().map(|s| s.to_string()).collect();
        vals[1] = bad.to_string(); // frame 1, hip Yposition
        lines[first] = vals.join(" ");
        let err = bvh(lines.join("\n").as_bytes()).unwrap_err();
        match &err {
            MotionError::BadNumber {
                line,
                context,
                token,
                ..
            } => {
                assert_eq!(*line, first + 1);
                assert_eq!(token, bad);
                assert!(
                    context.contains("frame 1") && context.contains("hip Yposition"),
                    "{err}"
                );
            }
            other => panic!("{other}"),
        }
    }
}

#[test]
fn zero_frames_and_bad_headers_are_rejected() {
    let text = real_bvh();
    let cut = text.find("Frames:").unwrap();
    let zero = format!("{}Frames: 0\nFrame Time: 0.01\n", &text[..cut]);
    assert!(matches!(
        bvh(zero.as_bytes()).unwrap_err(),
        MotionError::NoFrames { .. }
    ));
    let no_time = format!("{}Frames: 2\nFrame Time: 0\n", &text[..cut]);
    assert!(matches!(
        bvh(no_time.as_bytes()).unwrap_err(),
        MotionError::Syntax { .. }
    ));
    let no_motion = &text[..text.find("MOTION").unwrap()];
    let err = bvh(no_motion.as_bytes()).unwrap_err();
    assert!(err.to_string().contains("MOTION"), "{err}");
}

#[test]
fn unknown_channels_and_braces_are_rejected_with_line() {
    let text = real_bvh();
    let l = line_of(&text, "CHANNELS 3");
    let bad = text.replacen(
        "CHANNELS 3 Zrotation Xrotation Yrotation",
        "CHANNELS 3 Zrotation Xrotation Wrotation",
        1,
    );
    let err = bvh(bad.as_bytes()).unwrap_err();
    assert!(
        matches!(&err, MotionError::UnknownChannel { line, joint, name, .. } if *line == l && joint == "abdomen" && name == "Wrotation"),
        "{err}"
    );
    // A missing '}' (drop the last closing brace before MOTION).
    let m = text.find("MOTION").unwrap();
    let close = text[..m].rfind('}').unwrap();
    let bad = format!("{}{}", &text[..close], &text[close + 1..]);
    let err = bvh(bad.as_bytes()).unwrap_err();
    assert!(
        matches!(&err, MotionError::UnbalancedBraces { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("joint hip"), "{err}");
    // One '}' too many.
    let bad = format!("{}}}\n{}", &text[..m], &text[m..]);
    assert!(matches!(
        bvh(bad.as_bytes()).unwrap_err(),
        MotionError::UnbalancedBraces { .. }
    ));
}

#[test]
fn minimal_bvh_semantics() {
    // Position channels on a non-root joint; a rotation order that is neither ZXY nor ZYX.
    let text = "HIERARCHY\nROOT a\n{\n OFFSET 1 2 3\n CHANNELS 3 Yrotation Xposition Zrotation\n JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 2 Zposition Xrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n90 10 0 5 90\n";
    let m = bvh(text.as_bytes()).unwrap();
    assert_eq!(m.fps, 2.0);
    // Root translation: offset with X replaced by the channel value.
    assert_eq!(
        m.poses[0].translations[0],
        nalgebra::Vector3::new(10.0, 2.0, 3.0)
    );
    // Joint b: offset with Z replaced.
    assert_eq!(
        m.poses[0].translations[1],
        nalgebra::Vector3::new(0.0, 1.0, 5.0)
    );
    let pos = m.positions();
    // Root rotation Ry(90): b's local (0,1,5) -> (5,1,0) added to (10,2,3).
    let b = pos.frame(0)[1];
    assert!(
        (b - nalgebra::Vector3::new(15.0, 3.0, 3.0)).norm() < 1e-12,
        "{b}"
    );
    let (_, ends) = m.end_site_positions();
    // b rotates by Ry(90) Rx(90): end site (0,1,0) -> Rx: (0,0,1) -> Ry: (1,0,0).
    assert!(
        (ends[0] - nalgebra::Vector3::new(16.0, 3.0, 3.0)).norm() < 1e-12,
        "{}",
        ends[0]
    );
}

#[test]
fn asf_and_amc_errors_name_the_place() {
    let asf_text = String::from_utf8(common::read("02.asf")).unwrap();
    let bad = asf_text.replacen("axis 0 0 20  XYZ", "axis 0 0 20  XYQ", 1);
    let err = parse_asf(bad.as_bytes(), "02.asf").unwrap_err();
    assert!(
        matches!(&err, MotionError::UnknownRotationOrder { order, .. } if order == "XYQ"),
        "{err}"
    );
    assert!(err.to_string().contains("lfemur"), "{err}");
    let bad = asf_text.replacen("dof rx ry rz", "dof rx rq rz", 1);
    assert!(matches!(
        parse_asf(bad.as_bytes(), "02.asf").unwrap_err(),
        MotionError::UnknownRotationOrder { .. }
    ));
    let bad = asf_text.replacen("lfemur ltibia", "lfemur ltibiaa", 1);
    assert!(parse_asf(bad.as_bytes(), "02.asf")
        .unwrap_err()
        .to_string()
        .contains("ltibiaa"));

    let asf = parse_asf(asf_text.as_bytes(), "02.asf").unwrap();
    let amc = String::from_utf8(common::read("02_01.amc")).unwrap();
    let opts = LoadOptions::default();
    let l = line_of(&amc, "rradius");
    let bad = amc.replacen("rradius 46.2257", "rradius nan", 1);
    let err = parse_amc(bad.as_bytes(), "02_01.amc", &asf, &opts).unwrap_err();
    assert!(
        matches!(&err, MotionError::BadNumber { line, context, .. } if *line == l && context.contains("rradius") && context.contains("frame 1")),
        "{err}"
    );
    let bad = amc.replacen("rradius 46.2257", "rradius 46.2257 3", 1);
    let err = parse_amc(bad.as_bytes(), "02_01.amc", &asf, &opts).unwrap_err();
    assert!(
        err.to_string().contains(&format!(
            "line {l}: AMC frame 1: bone rradius: expected 1 values, got 2"
        )),
        "{err}"
    );
    // Drop a frame number: frames must be consecutive.
    let bad = amc.replacen("\r\n2\r\n", "\r\n3\r\n", 1);
    assert!(parse_amc(bad.as_bytes(), "02_01.amc", &asf, &opts)
        .unwrap_err()
        .to_string()
        .contains("follows frame 1"));
    // A frame missing a bone record.
    let cut = amc.find("\r\n2\r\n").unwrap();
    let bad = amc[..cut].replacen("ltoes -10.2227", "", 1);
    assert!(parse_amc(bad.as_bytes(), "02_01.amc", &asf, &opts)
        .unwrap_err()
        .to_string()
        .contains("ltoes"));
    // No frames at all.
    let head = &amc[..amc.find("\r\n1\r\n").unwrap()];
    assert!(matches!(
        parse_amc(head.as_bytes(), "02_01.amc", &asf, &opts).unwrap_err(),
        MotionError::NoFrames { .. }
    ));
}

#[test]
fn unknown_extension_is_an_error() {
    let err =
        onbeat_motion::load(std::path::Path::new("walk.fbx"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(err, MotionError::UnknownFormat { .. }));
    assert!(err.to_string().contains("walk.fbx"));
    let err = onbeat_motion::load(
        std::path::Path::new("/nonexistent/walk.bvh"),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, MotionError::Io { .. }), "{err}");
}
