//! The ASF/AMC reader and FK against an independent oracle: FK positions of CMU 02_01,
//! frames 15..150, computed by the reference GPDM toolchain (`gpdm/` of $ONBEAT_DATA or
//! ../shared/data).

mod common;

use nalgebra::Vector3;

fn oracle() -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = common::gpdm_dir();
    let cols = std::fs::read_to_string(dir.join("walk_02_01_pos_y_columns.txt")).unwrap();
    let cols: Vec<String> = cols
        .lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect();
    let csv = std::fs::read_to_string(dir.join("walk_02_01_pos_y.csv")).unwrap();
    let rows = csv
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    (cols, rows)
}

/// Oracle-style matrix from our positions: rows = frames 15..=150 (1-based AMC numbers),
/// columns = `points[j]` relative to the root, centred.
fn ours(points: &dyn Fn(usize, usize) -> Vector3<f64>, joints: &[usize]) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = (14..150)
        .map(|f| {
            joints
                .iter()
                .flat_map(|&j| {
                    let p = points(f, j);
                    [p.x, p.y, p.z]
                })
                .collect()
        })
        .collect();
    let n = rows.len() as f64;
    for c in 0..rows[0].len() {
        let mean = rows.iter().map(|r| r[c]).sum::<f64>() / n;
        rows.iter_mut().for_each(|r| r[c] -= mean);
    }
    rows
}

fn max_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn fk_of_02_01_reproduces_the_oracle_at_bone_ends() {
    let (cols, want) = oracle();
    assert_eq!(want.len(), 136);
    assert_eq!(want[0].len(), 90);
    let motion = common::load_clip("02_01.amc");
    let sk = &motion.skeleton;
    let joints: Vec<usize> = cols
        .chunks(3)
        .map(|c| sk.find(c[0].trim_end_matches(".x")).unwrap())
        .collect();
    let pos = motion.positions();
    let nj = pos.joints();
    let start = |f: usize, j: usize| pos.data[f * nj + j] - pos.data[f * nj];
    // The end of bone j: FK position of its end point (start + W_b * bone vector).
    let asf = onbeat_motion::parse_asf(&common::read("02.asf"), "02.asf").unwrap();
    let mut rot = vec![nalgebra::UnitQuaternion::identity(); nj];
    let mut p = vec![Vector3::zeros(); nj];
    let ends: Vec<Vec<Vector3<f64>>> = (0..motion.frames())
        .map(|f| {
            onbeat_motion::fk::pose_positions(sk, &motion.poses[f], &mut rot, &mut p);
            (0..nj)
                .map(|j| {
                    if j == 0 {
                        return Vector3::zeros();
                    }
                    let bone = &asf.bones[asf.find(&sk.joints[j].name).unwrap()];
                    p[j] + rot[j] * bone.vector() - p[0]
                })
                .collect()
        })
        .collect();
    let end = |f: usize, j: usize| ends[f][j];
    let d_start = max_diff(&ours(&start, &joints), &want);
    let d_end = max_diff(&ours(&end, &joints), &want);
    eprintln!("max |diff|: bone starts {d_start:.3e}, bone ends {d_end:.3e}");
    assert!(d_end < 1e-4, "bone ends differ by {d_end}");
    assert!(d_start > 1e-2, "starts should not match as well: {d_start}");
}
