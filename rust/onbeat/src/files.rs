//! File-based helpers used by the command line: load a motion, bring it to the analysis
//! rate, run the stages, write the output.

use std::path::Path;

use onbeat_features::Features;
use onbeat_motion::{load, save_bvh, JointPositions, LoadOptions, Motion};
use onbeat_rhythm::Rhythm;

use crate::error::Result;
use crate::options::TransferOptions;
use crate::stages::{analyse_features, analyse_rhythm};
use crate::transfer::{match_to_beats, retime_reporting, Timings, Transfer};

/// Rates closer than this (relative) are the same rate.
const SAME_RATE: f64 = 1e-9;

/// Reads a `.bvh` or `.amc` file. `input_fps` overrides the file's rate (the salsa BVHs
/// say 120 fps for 60 fps data), `asf` gives an AMC's skeleton (else the subject's .asf
/// beside it), `up` overrides the detected up axis.
pub fn load_motion(
    path: &Path,
    input_fps: Option<f64>,
    asf: Option<&Path>,
    up: Option<onbeat_motion::Axis>,
) -> Result<Motion> {
    let options = LoadOptions {
        input_fps,
        asf: asf.map(Path::to_path_buf),
        up,
    };
    Ok(load(path, &options)?)
}

/// Global joint positions of `motion` at the analysis rate `fps`: the motion is resampled
/// first (rotations by slerp, so bones keep their lengths) unless it is already at `fps`.
pub fn analysis_positions(motion: &Motion, fps: f64) -> Result<JointPositions> {
    if (motion.fps - fps).abs() <= SAME_RATE * fps {
        Ok(motion.positions())
    } else {
        Ok(motion.resample(fps)?.positions())
    }
}

/// The file name of a path, for messages.
pub fn display_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Beats of a source file (options: `source_fps`, `source_asf`, `up`, window, tempo range,
/// analysis rate).
pub fn beats_file(path: &Path, options: &TransferOptions) -> Result<(Rhythm, Timings)> {
    let mut timings = Timings::default();
    let motion = timings.time("load", || {
        load_motion(
            path,
            options.source_fps(),
            options.source_asf().map(|p| p.as_path()),
            options.up(),
        )
    })?;
    let positions = timings.time("positions", || analysis_positions(&motion, options.fps()))?;
    let name = display_name(path);
    let rhythm = timings.time("rhythm", || analyse_rhythm(&positions, options, &name))?;
    Ok((rhythm, timings))
}

/// Features of a target file (options: `target_fps`, `target_asf`, `up`, weights,
/// analysis rate).
pub fn features_file(path: &Path, options: &TransferOptions) -> Result<(Features, Timings)> {
    let mut timings = Timings::default();
    let motion = timings.time("load", || {
        load_motion(
            path,
            options.target_fps(),
            options.target_asf().map(|p| p.as_path()),
            options.up(),
        )
    })?;
    let positions = timings.time("positions", || analysis_positions(&motion, options.fps()))?;
    let name = display_name(path);
    let features = timings.time("features", || analyse_features(&positions, options, &name))?;
    Ok((features, timings))
}

/// The whole transfer from two files; `output` (if given) receives the re-timed target as
/// BVH. Timings cover loading, FK, every stage and writing.
pub fn transfer_files(
    source: &Path,
    target: &Path,
    output: Option<&Path>,
    options: &TransferOptions,
) -> Result<Transfer> {
    let mut timings = Timings::default();
    let (sname, tname) = (display_name(source), display_name(target));
    let source_motion = timings.time("load_source", || {
        load_motion(
            source,
            options.source_fps(),
            options.source_asf().map(|p| p.as_path()),
            options.up(),
        )
    })?;
    let target_motion = timings.time("load_target", || {
        load_motion(
            target,
            options.target_fps(),
            options.target_asf().map(|p| p.as_path()),
            options.up(),
        )
    })?;
    let (source_pos, target_pos) = timings.time("positions", || {
        Ok::<_, crate::Error>((
            analysis_positions(&source_motion, options.fps())?,
            analysis_positions(&target_motion, options.fps())?,
        ))
    })?;
    let rhythm = timings.time("rhythm", || analyse_rhythm(&source_pos, options, &sname))?;
    let features = timings.time("features", || {
        analyse_features(&target_pos, options, &tname)
    })?;
    let matched = timings.time("matching", || {
        match_to_beats(&rhythm, &features, options, &sname, &tname)
    })?;
    let (retimed, gpdm) = timings.time("retime", || {
        retime_reporting(&target_motion, &matched.matches, options, &tname)
    })?;
    if let Some(out) = output {
        timings.time("write", || save_bvh(&retimed.motion, out))?;
    }
    Ok(Transfer::assemble(
        rhythm,
        features,
        matched,
        (retimed, gpdm),
        options.fps(),
        timings,
    ))
}

/// Writes `motion` as BVH.
pub fn save_motion(motion: &Motion, path: &Path) -> Result<()> {
    Ok(save_bvh(motion, path)?)
}
