//! Reference steps of a real walk or jog, independent of the features: the maxima of the
//! horizontal distance between the two feet (double support, legs widest apart).

use nalgebra::Vector3;
use onbeat_motion::JointPositions;

/// Index of the left or right foot (ankle) joint, for the rigs in shared/data/cmu.
pub fn foot(p: &JointPositions, left: bool) -> Option<usize> {
    let names: &[&str] = if left {
        &["lfoot", "LeftAnkle", "LeftFoot", "CC_Base_L_Foot"]
    } else {
        &["rfoot", "RightAnkle", "RightFoot", "CC_Base_R_Foot"]
    };
    names
        .iter()
        .find_map(|n| p.names.iter().position(|m| m == n))
}

fn rise(y: &[f64], i: usize) -> f64 {
    let v = y[i];
    let side = |it: &mut dyn Iterator<Item = &f64>| {
        let mut r = v;
        for &x in it {
            if x > v {
                break;
            }
            r = r.min(x);
        }
        v - r
    };
    let l = side(&mut y[..i].iter().rev());
    let r = side(&mut y[i + 1..].iter());
    l.min(r)
}

/// Maxima of the feet's horizontal separation, at least 0.2 s apart, falling by at least
/// 30 % of the separation's range on both sides. A step at either end of the clip cannot
/// be seen so; the sequence is extended by its median period where the clip has room.
pub fn reference_steps(p: &JointPositions) -> Vec<usize> {
    let (Some(l), Some(r)) = (foot(p, true), foot(p, false)) else {
        panic!("no feet among {:?}", p.names);
    };
    let up = p.up.index();
    let d: Vec<f64> = (0..p.frames())
        .map(|i| {
            let mut v: Vector3<f64> = p.frame(i)[l] - p.frame(i)[r];
            v[up] = 0.0;
            v.norm()
        })
        .collect();
    let hi = d.iter().cloned().fold(f64::MIN, f64::max);
    let lo = d.iter().cloned().fold(f64::MAX, f64::min);
    let mut maxima: Vec<usize> = (1..d.len() - 1)
        .filter(|&i| d[i] > d[i - 1] && d[i] >= d[i + 1] && rise(&d, i) >= 0.3 * (hi - lo))
        .collect();
    maxima.sort_by(|&a, &b| d[b].total_cmp(&d[a]));
    let sep = (0.2 * p.fps) as usize;
    let mut kept: Vec<usize> = Vec::new();
    for i in maxima {
        if kept.iter().all(|&k| k.abs_diff(i) >= sep) {
            kept.push(i);
        }
    }
    kept.sort_unstable();
    if kept.len() >= 2 {
        let mut gaps: Vec<usize> = kept.windows(2).map(|w| w[1] - w[0]).collect();
        gaps.sort_unstable();
        let period = gaps[gaps.len() / 2];
        if kept[0] >= period {
            kept.insert(0, kept[0] - period);
        }
        let last = kept[kept.len() - 1];
        if last + period < p.frames() {
            kept.push(last + period);
        }
    }
    kept
}
