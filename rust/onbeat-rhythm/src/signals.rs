//! The motion signals whose periodicities vote for the beat period (and whose dips feed
//! the beat-strength envelope): the ST-PCA curve, the joints' overall speed, the hips'
//! height, the feet's speed and the hands' speed.
//!
//! One signal alone is not reliable on real dance: the ST-PCA curve may follow a sway that
//! spans two beats, the arms may move at half time, and the hips may bounce on every beat
//! or every other one. Each signal below is a different view of "something happens now";
//! their periodicities are combined in [`crate::tempo`].
//!
//! **The arms vote through the curve and the hands, not through the speed.** The arms are
//! the fastest-moving part of the body, so on a rig whose joint names show its arms they
//! dominate the joints' overall speed as well as the hands' own signal and much of the
//! ST-PCA curve: three of the five votes followed them, and street dance's arm hits on
//! the half beats put a bounce on the beat at double tempo (the procedural dancer with
//! `hits` 1: 70-110 BPM at double tempo, 7 of 12 levels right). On such a rig the speed
//! that votes is the body's without the arms (`speed_body`; hits 1: 10 of 12). The
//! whole-body speed's dips still mark the beats, and the ST-PCA curve stays the whole
//! body's: the curve without the arms put two of the five ballroom waltzes, their arm
//! markers named as a rig's, at their 4/3 level (README, "Session 14"). A rig without
//! joint names (marker data) has no known arms and keeps the whole-body speed.

use onbeat_motion::JointPositions;

/// One named per-frame signal.
#[derive(Debug, Clone)]
pub struct Signal {
    /// Short name for diagnostics ("pc1", "speed", ...).
    pub name: &'static str,
    /// One value per frame.
    pub values: Vec<f64>,
    /// Weight of this signal's vote in the tempogram (0: no vote).
    pub weight: f64,
    /// Whether the signal's dips mark beats in the beat-strength envelope.
    pub dips: bool,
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

/// Joints whose name marks them as part of an arm, from the collarbone to the fingers:
/// the names of CMU's ASF (`lclavicle`, `lhumerus`, `lradius`, `lwrist`), BVH and Mixamo
/// (`LeftShoulder`, `LeftArm`, `LeftForeArm`, `LeftHand`), SMPL (`left_collar`,
/// `left_elbow`), Unreal (`clavicle_l`, `upperarm_l`), Rigify (`upper_arm`, `forearm`)
/// and 3ds Max's Biped (`Bip01 L UpperArm`, `Bip01 L Clavicle`).
fn is_arm(name: &str) -> bool {
    const PARTS: [&str; 14] = [
        "arm", "shoulder", "clavicle", "collar", "elbow", "hand", "wrist", "finger", "thumb",
        "humerus", "radius", "ulna", "pinky", "index",
    ];
    let n = name.to_ascii_lowercase();
    PARTS.iter().any(|part| n.contains(part))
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
    let arms = select(pos, is_arm);
    let body: Vec<usize> = all.iter().copied().filter(|j| !arms.contains(j)).collect();
    let up = pos.up.index();
    let root_h: Vec<f64> = (0..pos.frames())
        .map(|i| pos.frame(i)[pos.root][up])
        .collect();
    let signal = |name, values, weight, dips| Signal {
        name,
        values,
        weight,
        dips,
    };
    let speed = speed_of(pos, &all);
    let mut out = vec![signal("pc1", curve.to_vec(), 1.0, false)];
    // The root and one more joint at least: a body the arms can be told apart from.
    if arms.is_empty() || body.len() < 2 {
        out.push(signal("speed", speed, 1.0, true));
    } else {
        out.push(signal("speed", speed, 0.0, true));
        out.push(signal("speed_body", speed_of(pos, &body), 1.0, false));
    }
    out.push(signal("root_h", root_h, 1.0, true));
    if !feet.is_empty() {
        out.push(signal("feet", speed_of(pos, &feet), 1.0, false));
    }
    if !hands.is_empty() {
        out.push(signal("hands", speed_of(pos, &hands), 1.0, false));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use onbeat_motion::Axis;

    #[test]
    fn arm_joints_are_told_by_their_names() {
        let arms = [
            "lclavicle",
            "rhumerus",
            "lradius",
            "rwrist",
            "lfingers",
            "rthumb",
            "LeftShoulder",
            "LeftArm",
            "RightForeArm",
            "mixamorig:LeftHandIndex1",
            "left_collar",
            "right_elbow",
            "upperarm_l",
            "lowerarm_r",
            "index_01_l",
            "pinky_03_r",
            "forearm.L",
            "Bip01 L UpperArm",
            "Bip01 R Forearm",
            "Bip01 L Clavicle",
        ];
        let body = [
            "Hips",
            "Spine1",
            "Chest",
            "Neck",
            "Head",
            "LeftUpLeg",
            "RightLeg",
            "LeftFoot",
            "LeftToeBase",
            "lfemur",
            "rtibia",
            "lowerback",
            "thorax",
            "upperneck",
            "pelvis",
            "thigh_l",
            "calf_r",
            "ball_l",
            "shin.L",
            "P07",
        ];
        for name in arms {
            assert!(is_arm(name), "{name} is an arm joint");
        }
        for name in body {
            assert!(!is_arm(name), "{name} is no arm joint");
        }
    }

    /// Hips, chest, an arm and a hand, two feet: only the arm and the hand move (a pump
    /// every 10 frames). `named` gives the joints a rig's names, else marker labels.
    fn arms_only(named: bool) -> JointPositions {
        let names = [
            "Hips",
            "Chest",
            "LeftArm",
            "LeftHand",
            "LeftFoot",
            "RightFoot",
        ];
        let mut data = Vec::new();
        for i in 0..300 {
            let pump = 0.2 * (std::f64::consts::TAU * i as f64 / 10.0).sin();
            data.extend([
                Vector3::new(0.0, 1.0, 0.0),
                Vector3::new(0.0, 1.4, 0.0),
                Vector3::new(0.2, 1.4, pump),
                Vector3::new(0.2, 1.0, 2.0 * pump),
                Vector3::new(0.1, 0.05, 0.0),
                Vector3::new(-0.1, 0.05, 0.0),
            ]);
        }
        JointPositions {
            fps: 30.0,
            up: Axis::Y,
            root: 0,
            names: (0..names.len())
                .map(|j| {
                    if named {
                        names[j].to_string()
                    } else {
                        format!("P{j:02}")
                    }
                })
                .collect(),
            data,
        }
    }

    /// On a rig whose names show its arms, the speed that votes is the body's without
    /// them (here still), the whole-body speed only marks beats, and the hands vote;
    /// without names the whole-body speed votes.
    #[test]
    fn the_arms_do_not_vote_through_the_speed() {
        let pos = arms_only(true);
        let curve: Vec<f64> = (0..pos.frames()).map(|i| (i as f64 * 0.3).sin()).collect();
        let named = motion_signals(&pos, &curve);
        let get = |signals: &[Signal], name: &str| -> (f64, f64, bool) {
            let s = signals.iter().find(|s| s.name == name).expect(name);
            let peak = s.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (peak, s.weight, s.dips)
        };
        let names: Vec<&str> = named.iter().map(|s| s.name).collect();
        assert_eq!(
            names,
            ["pc1", "speed", "speed_body", "root_h", "feet", "hands"]
        );
        assert_eq!(named[0].values, curve);
        assert!(get(&named, "speed_body").0 < 1e-12, "the body is still");
        let (speed, weight, dips) = get(&named, "speed");
        assert!(
            speed > 0.1 && weight == 0.0 && dips,
            "{speed} {weight} {dips}"
        );
        assert!(get(&named, "hands").0 > 0.1 && get(&named, "hands").1 == 1.0);

        let markers = motion_signals(&arms_only(false), &curve);
        let names: Vec<&str> = markers.iter().map(|s| s.name).collect();
        assert_eq!(names, ["pc1", "speed", "root_h", "feet"]);
        assert_eq!(markers[0].values, curve);
        assert_eq!((markers[1].weight, markers[1].dips), (1.0, true));
    }
}
