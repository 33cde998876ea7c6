//! Writing BVH then reading it back gives the same motion (FK positions within 1e-6).

mod common;

use onbeat_motion::{parse_bvh, write_bvh, LoadOptions, Motion};

fn round_trip(m: &Motion) -> Motion {
    let mut buf = Vec::new();
    write_bvh(m, &mut buf).unwrap();
    let opts = LoadOptions {
        up: Some(m.up),
        ..Default::default()
    };
    parse_bvh(&buf, "roundtrip.bvh", &opts).unwrap_or_else(|e| panic!("{}: {e}", m.name))
}

/// Largest relative change of consecutive BVH rotation values (degrees), to see that
/// written curves stay continuous.
fn max_angle_jump(text: &str) -> f64 {
    let mut prev: Option<Vec<f64>> = None;
    let mut worst: f64 = 0.0;
    let motion = &text[text.find("Frame Time").unwrap()..];
    for line in motion.lines().skip(1) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        if let Some(p) = &prev {
            for (a, b) in p.iter().zip(&v) {
                worst = worst.max((a - b).abs());
            }
        }
        prev = Some(v);
    }
    worst
}

#[test]
fn bvh_round_trip_keeps_positions_channels_and_rate() {
    for name in ["60_10_scaled.bvh", "131_01.bvh", "002_01.bvh"] {
        let m = common::load_clip(name);
        let back = round_trip(&m);
        assert_eq!(back.frames(), m.frames());
        assert_eq!(back.fps, m.fps);
        for (a, b) in m.skeleton.joints.iter().zip(&back.skeleton.joints) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.channels, b.channels);
            assert_eq!(a.parent, b.parent);
        }
        let d = common::max_position_diff(&m, &back);
        assert!(d < 1e-6, "{name}: {d}");
    }
}

#[test]
fn asf_amc_round_trip_through_bvh() {
    for name in ["02_01.amc", "05_02.amc", "lambada.amc"] {
        let m = common::load_clip(name);
        let mut buf = Vec::new();
        write_bvh(&m, &mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(
            text.contains("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation")
        );
        // No 360 degree flips: on 120 fps mocap no value jumps by more than 90 degrees
        // (root positions of these clips move far less than that per frame).
        let jump = max_angle_jump(&text);
        assert!(jump < 90.0, "{name}: a value jumps by {jump}");
        let back = round_trip(&m);
        let d = common::max_position_diff(&m, &back);
        assert!(d < 1e-6, "{name}: {d}");
        // End sites survive (tips of leaf bones).
        let (_, e1) = m.end_site_positions();
        let (_, e2) = back.end_site_positions();
        let de = e1
            .iter()
            .zip(&e2)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(de < 1e-6, "{name}: end sites {de}");
    }
}

#[test]
fn save_bvh_writes_a_loadable_file() {
    let m = common::load_clip("35_18.amc");
    let dir = std::env::temp_dir().join(format!("onbeat-motion-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("35_18.bvh");
    onbeat_motion::save_bvh(&m, &path).unwrap();
    let back = onbeat_motion::load(&path, &LoadOptions::default()).unwrap();
    assert_eq!(back.up, onbeat_motion::Axis::Y);
    assert!(common::max_position_diff(&m, &back) < 1e-6);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Blender's BVH importer reads by line position, not by grammar: after `ROOT`/`JOINT`
/// it skips one line (`{`) and reads OFFSET, then reads CHANNELS from the next line;
/// after `End Site` it skips `{` and reads OFFSET; `}` must stand alone; `Frames:` has
/// two words and `Frame Time:` three; every joint with rotation channels needs all three.
#[test]
fn written_layout_is_what_blenders_line_based_importer_expects() {
    for name in ["02_01.amc", "131_01.bvh"] {
        let m = common::load_clip(name);
        let mut buf = Vec::new();
        write_bvh(&m, &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<Vec<&str>> = text
            .lines()
            .map(|l| l.split_whitespace().collect())
            .collect();
        assert_eq!(lines[0], ["HIERARCHY"]);
        let motion = lines.iter().position(|l| l == &["MOTION"]).unwrap();
        let mut depth = 0i64;
        for (i, l) in lines[..motion].iter().enumerate() {
            match l[0] {
                "ROOT" | "JOINT" => {
                    assert_eq!(lines[i + 1], ["{"], "{name} line {}", i + 2);
                    assert_eq!(lines[i + 2][0], "OFFSET");
                    assert_eq!(lines[i + 2].len(), 4);
                    assert_eq!(lines[i + 3][0], "CHANNELS");
                    let n: usize = lines[i + 3][1].parse().unwrap();
                    assert_eq!(lines[i + 3].len(), n + 2);
                    let rot = lines[i + 3][2..]
                        .iter()
                        .filter(|c| c.ends_with("rotation"))
                        .count();
                    assert!(rot == 0 || rot == 3, "{name}: {l:?}");
                }
                "End" => {
                    assert_eq!(l, &["End", "Site"]);
                    assert_eq!(lines[i + 1], ["{"]);
                    assert_eq!(lines[i + 2][0], "OFFSET");
                }
                "{" => depth += 1,
                "}" => {
                    assert_eq!(l.len(), 1);
                    depth -= 1;
                }
                _ => {}
            }
        }
        assert_eq!(depth, 0);
        assert_eq!(lines[motion + 1].len(), 2);
        assert_eq!(lines[motion + 1][0], "Frames:");
        assert_eq!(lines[motion + 2][..2], ["Frame", "Time:"]);
        assert_eq!(lines[motion + 2].len(), 3);
        assert_eq!(lines.len() - motion - 3, m.frames());
    }
}
