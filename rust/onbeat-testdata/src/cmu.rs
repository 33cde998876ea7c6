//! The CMU clips of `cmu/`, each with the rate CMU's index gives it and its skeleton.
//!
//! Why a table: the BVH headers of `60_10_scaled.bvh`/`61_10_scaled.bvh` say 120 fps
//! where CMU's trials are 60 fps (`SOURCES.md`), and the AMC files need their subject's
//! ASF. Loading through [`motion`] applies both, so no test reads a clip at a wrong rate.

use std::path::PathBuf;

use onbeat_motion::{load, JointPositions, LoadOptions, Motion};

/// One clip: file, ASF skeleton (AMC only), true frame rate, CMU's description.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clip {
    pub file: &'static str,
    pub asf: Option<&'static str>,
    pub fps: f64,
    pub what: &'static str,
}

const fn amc(file: &'static str, asf: &'static str, what: &'static str) -> Clip {
    Clip {
        file,
        asf: Some(asf),
        fps: 120.0,
        what,
    }
}

const fn bvh(file: &'static str, fps: f64, what: &'static str) -> Clip {
    Clip {
        file,
        asf: None,
        fps,
        what,
    }
}

/// Every motion clip of `cmu/` (SOURCES.md).
pub const CLIPS: &[Clip] = &[
    amc("02_01.amc", "02.asf", "walk"),
    amc("02_02.amc", "02.asf", "walk"),
    amc("02_03.amc", "02.asf", "run/jog"),
    amc("03_01.amc", "03.asf", "walk on uneven terrain"),
    amc("05_01.amc", "05.asf", "dance"),
    amc("05_02.amc", "05.asf", "dance"),
    amc("05_03.amc", "05.asf", "dance"),
    amc("05_04.amc", "05.asf", "dance"),
    amc("05_05.amc", "05.asf", "dance"),
    amc("05_11.amc", "05.asf", "dance"),
    amc("05_16.amc", "05.asf", "dance"),
    amc("35_01.amc", "35.asf", "walk"),
    amc("35_02.amc", "35.asf", "walk"),
    amc("35_03.amc", "35.asf", "walk"),
    amc("35_04.amc", "35.asf", "walk"),
    amc("35_05.amc", "35.asf", "walk"),
    amc("35_17.amc", "35.asf", "run/jog"),
    amc("35_18.amc", "35.asf", "run/jog"),
    amc("35_20.amc", "35.asf", "run/jog"),
    amc("35_21.amc", "35.asf", "run/jog"),
    amc("35_22.amc", "35.asf", "run/jog"),
    amc("35_23.amc", "35.asf", "run/jog"),
    amc("lambada.amc", "lambada.asf", "lambada dance"),
    amc("charleston1.amc", "charleston.asf", "Charleston dance"),
    amc("charleston2.amc", "charleston.asf", "Charleston dance"),
    bvh("60_10_scaled.bvh", 60.0, "salsa dance"),
    bvh("61_10_scaled.bvh", 60.0, "salsa dance"),
    bvh("131_01.bvh", 120.0, "(BVH-max)"),
    bvh("131_02.bvh", 120.0, "(BVH-max)"),
    bvh("002_01.bvh", 60.0, "walk (BVH-cc)"),
    bvh("002_03.bvh", 60.0, "(BVH-cc)"),
];

/// The dance clips the rhythm measurements use: (label, file).
pub const DANCES: &[(&str, &str)] = &[
    ("salsa 60_10", "60_10_scaled.bvh"),
    ("salsa 61_10", "61_10_scaled.bvh"),
    ("charleston1", "charleston1.amc"),
    ("charleston2", "charleston2.amc"),
    ("lambada", "lambada.amc"),
    ("modern 05_02", "05_02.amc"),
    ("modern 05_03", "05_03.amc"),
    ("modern 05_04", "05_04.amc"),
    ("modern 05_05", "05_05.amc"),
    ("modern 05_11", "05_11.amc"),
    ("modern 05_16", "05_16.amc"),
];

/// The dances the wider retiming sweeps put walks and runs on (`pace_sweep` with
/// `PACE_SWEEP_WIDE=1`, `resample_stability`): salsa, charleston, lambada, modern.
pub const SWEEP_DANCES: [&str; 5] = [
    "60_10_scaled.bvh",
    "61_10_scaled.bvh",
    "charleston1.amc",
    "lambada.amc",
    "05_11.amc",
];

/// The walks and runs at 120 fps those sweeps retime (two subjects' AMC, one BVH set).
pub const SWEEP_WALKS_120: [&str; 8] = [
    "02_01.amc",
    "02_02.amc",
    "02_03.amc",
    "131_01.bvh",
    "131_02.bvh",
    "35_01.amc",
    "35_18.amc",
    "35_22.amc",
];

/// The CMU directory; panics with a clear message when it is missing.
pub fn dir() -> PathBuf {
    crate::data_dir("cmu")
}

/// The path of `file` in the CMU directory.
pub fn path(file: &str) -> PathBuf {
    dir().join(file)
}

/// The table entry of `file`; panics when the file is not in [`CLIPS`].
pub fn clip(file: &str) -> &'static Clip {
    CLIPS
        .iter()
        .find(|c| c.file == file)
        .unwrap_or_else(|| panic!("{file} is not a CMU clip of the development set"))
}

/// The loader options of a clip: its true rate and its skeleton.
pub fn options(file: &str) -> LoadOptions {
    let c = clip(file);
    LoadOptions {
        input_fps: Some(c.fps),
        asf: c.asf.map(path),
        ..LoadOptions::default()
    }
}

/// `file` loaded at its true rate with its skeleton.
pub fn motion(file: &str) -> Result<Motion, String> {
    load(&path(file), &options(file)).map_err(|e| format!("{file}: {e}"))
}

/// `file` resampled to `fps`, as joint positions (FK).
pub fn positions(file: &str, fps: f64) -> Result<JointPositions, String> {
    let m = motion(file)?;
    let m = m.resample(fps).map_err(|e| format!("{file}: {e}"))?;
    Ok(m.positions())
}
