//! Shared helpers of the integration tests: where the CMU clips are, and small checks.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use onbeat_motion::{load, LoadOptions, Motion};

/// The shared CMU data directory (outside the repository; never copied into it).
pub fn data_dir() -> PathBuf {
    onbeat_testdata::cmu::dir()
}

/// The shared GPDM oracle directory.
pub fn gpdm_dir() -> PathBuf {
    onbeat_testdata::data_dir("gpdm")
}

/// Every file of the data directory with the given extension, sorted.
pub fn clips(ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(data_dir())
        .expect("the shared CMU data directory must exist")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)))
        .collect();
    out.sort();
    out
}

pub fn load_clip(name: &str) -> Motion {
    load_path(&data_dir().join(name))
}

pub fn load_path(path: &Path) -> Motion {
    load(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

pub fn read(name: &str) -> Vec<u8> {
    std::fs::read(data_dir().join(name)).expect("clip readable")
}

/// Largest distance between the FK positions of two motions with the same skeleton.
pub fn max_position_diff(a: &Motion, b: &Motion) -> f64 {
    let (pa, pb) = (a.positions(), b.positions());
    assert_eq!(pa.data.len(), pb.data.len());
    pa.data
        .iter()
        .zip(&pb.data)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}
