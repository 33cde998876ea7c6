//! The ballroom dances of `dances/` with their music's beats (`dances/README.md`): 23
//! marker points, 25 fps, beats from librosa on each clip's song (a tracker's output,
//! compare at half/double too).

use onbeat_motion::{load, JointPositions, LoadOptions};

/// One dance with its music's beats.
pub struct Dance {
    pub name: String,
    /// E.g. "cha-cha 4/4".
    pub kind: String,
    pub music_bpm: f64,
    /// The music's beats, seconds from motion frame 0.
    pub beats_s: Vec<f64>,
    /// The motion at `fps` (the loader's argument), as joint positions.
    pub positions: JointPositions,
}

impl Dance {
    /// The tempo of the music's beat: librosa's, but half of it for DANCE_W_5, whose
    /// librosa beats are at the double of its ~84 BPM waltz beat (`dances/README.md`).
    pub fn beat_bpm(&self) -> f64 {
        if self.name == "DANCE_W_5" {
            0.5 * self.music_bpm
        } else {
            self.music_bpm
        }
    }
}

/// Every clip of `dances/beats.json`, sorted by name, resampled to `fps`.
pub fn load_all(fps: f64) -> Result<Vec<Dance>, String> {
    let dir = crate::try_data_dir("dances").ok_or_else(|| {
        format!(
            "the dances are missing: looked in {}",
            crate::data_root().join("dances").display()
        )
    })?;
    let index = dir.join("beats.json");
    let text = std::fs::read_to_string(&index).map_err(|e| format!("{}: {e}", index.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("beats.json: {e}"))?;
    let obj = json.as_object().ok_or("beats.json: not an object")?;
    let mut out = Vec::new();
    for (name, v) in obj {
        let beats_s: Vec<f64> = v["beat_times_s"]
            .as_array()
            .ok_or(format!("beats.json: {name} has no beat_times_s"))?
            .iter()
            .filter_map(|b| b.as_f64())
            .collect();
        let path = dir.join(format!("{name}.bvh"));
        let options = LoadOptions {
            input_fps: v["fps"].as_f64(),
            ..LoadOptions::default()
        };
        let motion = load(&path, &options).map_err(|e| format!("{}: {e}", path.display()))?;
        let motion = motion
            .resample(fps)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        out.push(Dance {
            name: name.clone(),
            kind: v["dance"].as_str().unwrap_or("").to_string(),
            music_bpm: v["bpm"].as_f64().unwrap_or(f64::NAN),
            beats_s,
            positions: motion.positions(),
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// The dataset's markers of the arms (`P03`-`P06`, `P12`-`P15`, `P21`, `P22`: shoulders,
/// elbows, wrists and hands) and of the legs (`P08`-`P11`, `P17`-`P20`: knees, ankles,
/// feet and toes), told apart by their mean heights and their spread around the root,
/// with the names a rig would give them. The head, the chest and the hip markers keep
/// their labels.
const RIG_NAMES: [(&str, &str); 18] = [
    ("P03", "LeftShoulder"),
    ("P04", "LeftElbow"),
    ("P05", "LeftWrist"),
    ("P06", "LeftHand"),
    ("P22", "LeftHandEnd"),
    ("P12", "RightShoulder"),
    ("P13", "RightElbow"),
    ("P14", "RightWrist"),
    ("P15", "RightHand"),
    ("P21", "RightHandEnd"),
    ("P08", "LeftKnee"),
    ("P09", "LeftAnkle"),
    ("P10", "LeftFoot"),
    ("P11", "LeftToe"),
    ("P17", "RightKnee"),
    ("P18", "RightAnkle"),
    ("P19", "RightFoot"),
    ("P20", "RightToe"),
];

/// `pos` (a dance of [`load_all`]) with its arm and leg markers named as a rig's joints:
/// what the analyses see of the same dance on a named rig, where the arms, hands and
/// feet are known by name (onbeat-rhythm's signals treat them apart).
pub fn with_rig_names(pos: &JointPositions) -> JointPositions {
    let mut named = pos.clone();
    for name in named.names.iter_mut() {
        if let Some((_, rig)) = RIG_NAMES.iter().find(|(marker, _)| marker == name) {
            *name = rig.to_string();
        }
    }
    named
}
