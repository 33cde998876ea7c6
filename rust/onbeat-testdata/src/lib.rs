//! Test support of the onbeat workspace: one place for where the development data is and
//! how each clip is read, so that the tests, examples and the fuzz seeds do not each
//! spell out `../shared/data/cmu` and the clips' rates.
//!
//! - [`data_root`]: `../shared/data` beside the repository (the data is never copied into
//!   it), or `$ONBEAT_DATA`; [`data_dir`] panics with a message naming both when missing.
//! - [`cmu`]: the CMU clips with their true frame rates and ASF skeletons
//!   (`cmu/SOURCES.md`: several BVH headers state a rate CMU's index contradicts).
//! - [`dances`]: the ballroom dances with their music's beats (`dances/README.md`);
//! - [`gpdm_walk_csv`]: the GPDM oracle's walk matrix;
//! - [`measures`]: a closed-form two-joint fixture and the join measures (acceleration,
//!   segment playback speed) of the re-timing tests and examples;
//! - [`with_floor_root`]: a clip given a game rig's root on the floor, and
//!   [`dances::with_rig_names`]: a ballroom dance with its arm and leg markers named as a rig's;
//! - [`variants`]: a clip scaled, turned, mirrored or cut, for the invariance checks;
//! - [`cpu_seconds`]: the process's CPU time, which the benches print beside wall time.

pub mod cmu;
pub mod dances;
pub mod measures;
pub mod variants;

pub use measures::{acceleration, accelerations, body_height, segment_speed, two_joint_line};

use std::path::PathBuf;

use nalgebra::Vector3;
use onbeat_motion::JointPositions;

/// The environment variable that overrides where the development data is.
pub const DATA_ENV: &str = "ONBEAT_DATA";

/// The analysis rate of the rhythm and matching stages (ALGORITHM.md: everything is
/// analysed at 30 fps).
pub const ANALYSIS_FPS: f64 = 30.0;

/// The development data directory: `$ONBEAT_DATA` if set, else `../shared/data` from the
/// repository root (this crate sits at `rust/onbeat-testdata`). It may not exist.
pub fn data_root() -> PathBuf {
    match std::env::var_os(DATA_ENV) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")),
    }
}

/// `data_root()/sub` when it exists.
pub fn try_data_dir(sub: &str) -> Option<PathBuf> {
    let dir = data_root().join(sub);
    dir.exists().then_some(dir)
}

/// `data_root()/sub`; panics with a message saying where the data was looked for and
/// how to point to it when it is missing (a test without its data must not pass).
pub fn data_dir(sub: &str) -> PathBuf {
    try_data_dir(sub).unwrap_or_else(|| {
        panic!(
            "the development data `{sub}` is missing: looked in {} (the data sits in \
             ../shared/data beside the repository; set {DATA_ENV} to another location)",
            data_root().join(sub).display()
        )
    })
}

/// The GPDM oracle's walk matrix (CMU 02_01 frames 15-150, 136 x 90, Y positions):
/// `gpdm/walk_02_01_pos_y.csv`.
pub fn gpdm_walk_csv() -> PathBuf {
    data_dir("gpdm").join("walk_02_01_pos_y.csv")
}

/// The positions with a root joint added first, on the floor, as game rigs have it
/// (Unreal's mannequin): under the old root, carrying its travel (`follow`), or left at
/// the origin. The analyses must leave such a root out (onbeat-motion,
/// `JointPositions::rooted_at_hips`).
pub fn with_floor_root(pos: &JointPositions, follow: bool) -> JointPositions {
    let up = pos.up.index();
    let mut data = Vec::with_capacity(pos.data.len() + pos.frames());
    for i in 0..pos.frames() {
        let frame = pos.frame(i);
        let mut root = if follow {
            frame[pos.root]
        } else {
            Vector3::zeros()
        };
        root[up] = 0.0;
        data.push(root);
        data.extend_from_slice(frame);
    }
    let mut names = vec!["root".to_string()];
    names.extend(pos.names.iter().cloned());
    JointPositions {
        fps: pos.fps,
        up: pos.up,
        root: 0,
        names,
        data,
    }
}

/// Beat frames at `fps` as seconds.
pub fn seconds(beats: &[usize], fps: f64) -> Vec<f64> {
    beats.iter().map(|&b| b as f64 / fps).collect()
}

/// Fraction of `a`'s beats with one of `b`'s within `tol` frames.
pub fn agreement(a: &[usize], b: &[usize], tol: usize) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let hits = a
        .iter()
        .filter(|&&x| b.iter().any(|&y| x.abs_diff(y) <= tol))
        .count();
    hits as f64 / a.len() as f64
}

/// CPU seconds (user + system) used by this process so far, all its threads (those that
/// ended too), from `getrusage` (microseconds). The benches report it beside wall time
/// because the machine is shared: wall time under load says little about the code, and a
/// stage on several threads spends more CPU than wall time.
pub fn cpu_seconds() -> f64 {
    // SAFETY: `getrusage` fills the struct it is given and touches nothing else.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        if libc::getrusage(libc::RUSAGE_SELF, &mut usage) != 0 {
            return 0.0;
        }
        usage
    };
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    secs(usage.ru_utime) + secs(usage.ru_stime)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_directory_is_named_in_the_panic() {
        let e = std::panic::catch_unwind(|| data_dir("no-such-dir-here")).unwrap_err();
        let text = e.downcast_ref::<String>().unwrap();
        assert!(
            text.contains("no-such-dir-here") && text.contains(DATA_ENV),
            "{text}"
        );
    }
}
