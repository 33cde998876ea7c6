//! The motion signals whose periodicities vote for the beat period (and whose dips feed
//! the beat-strength envelope): the ST-PCA curve, the joints' overall speed, the hips'
//! height, the feet's speed and the hands' speed.
//!
//! One signal alone is not reliable on real dance: the ST-PCA curve may follow a sway that
//! spans two beats, the arms may move at half time, and the hips may bounce on every beat
//! or every other one. Each signal below is a different view of "something happens now";
//! their periodicities are combined in [`crate::tempo`].

use onbeat_motion::JointPositions;

/// One named per-frame signal.
#[derive(Debug, Clone)]
pub struct Signal {
    /// Short name for diagnostics ("pc1", "speed", ...).
    pub name: &'static str,
    /// One value per frame.
    pub values: Vec<f64>,
    /// Weight of this signal's vote in the tempogram.
    pub weight: f64,
}

/// Joints whose name marks them as a foot (or toe, ankle).
fn is_foot(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    n.contains("foot") || n.contains("toe") || n.contains("ankle")
}

/// Joints whose name marks them as a hand (or wrist).
fn is_hand(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    (n.contains("hand") || n.contains("wrist")) && !n.contains("finger") && !n.contains("thumb")
}

/// Per-frame speed of a set of joints (sum of norms of the forward difference; the last
/// frame repeats the one before). Unit: length per frame.
fn speed_of(pos: &JointPositions, joints: &[usize]) -> Vec<f64> {
    let n = pos.frames();
    let mut out = vec![0.0; n];
    for (i, o) in out.iter_mut().enumerate().take(n.saturating_sub(1)) {
        let (a, b) = (pos.frame(i), pos.frame(i + 1));
        *o = joints.iter().map(|&j| (b[j] - a[j]).norm()).sum();
    }
    if n >= 2 {
        out[n - 1] = out[n - 2];
    }
    out
}

/// Indices of the non-root joints whose name `pick` accepts.
fn select(pos: &JointPositions, pick: fn(&str) -> bool) -> Vec<usize> {
    pos.names
        .iter()
        .enumerate()
        .filter(|(j, n)| *j != pos.root && pick(n))
        .map(|(j, _)| j)
        .collect()
}

/// The two non-root joints with the lowest mean height: the feet of any standing rig.
fn lowest_joints(pos: &JointPositions) -> Vec<usize> {
    let mut mean: Vec<(usize, f64)> = (0..pos.joints())
        .filter(|&j| j != pos.root)
        .map(|j| (j, pos.mean_height(j)))
        .collect();
    mean.sort_by(|a, b| a.1.total_cmp(&b.1));
    mean.iter().take(2).map(|m| m.0).collect()
}

/// Build the signals of a clip. `pos` must already have the root's horizontal motion
/// removed; `curve` is its ST-PCA curve.
pub fn motion_signals(pos: &JointPositions, curve: &[f64]) -> Vec<Signal> {
    let all: Vec<usize> = (0..pos.joints()).collect();
    let mut feet = select(pos, is_foot);
    if feet.is_empty() {
        feet = lowest_joints(pos);
    }
    let hands = select(pos, is_hand);
    let up = pos.up.index();
    let root_h: Vec<f64> = (0..pos.frames())
        .map(|i| pos.frame(i)[pos.root][up])
        .collect();
    let mut out = vec![
        Signal {
            name: "pc1",
            values: curve.to_vec(),
            weight: 1.0,
        },
        Signal {
            name: "speed",
            values: speed_of(pos, &all),
            weight: 1.0,
        },
        Signal {
            name: "root_h",
            values: root_h,
            weight: 1.0,
        },
    ];
    if !feet.is_empty() {
        out.push(Signal {
            name: "feet",
            values: speed_of(pos, &feet),
            weight: 1.0,
        });
    }
    if !hands.is_empty() {
        out.push(Signal {
            name: "hands",
            values: speed_of(pos, &hands),
            weight: 1.0,
        });
    }
    out
}
