//! The Python-visible functions: argument parsing and conversion on the Python side,
//! the work itself in [`crate::engine`] with the GIL released.

use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike2, PyArrayLike3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, MotionArrays};
use onbeat::{Features, Rhythm};

use crate::engine::{self, Options};
use crate::error::{guarded, onbeat_err};
use crate::progress::{cancelled_or, within, PyProgress};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rhythm, m)?)?;
    m.add_function(wrap_pyfunction!(features, m)?)?;
    m.add_function(wrap_pyfunction!(match_points, m)?)?;
    m.add_function(wrap_pyfunction!(transfer, m)?)?;
    m.add_function(wrap_pyfunction!(sample, m)?)?;
    Ok(())
}

fn default_names(n: usize) -> Vec<String> {
    (0..n).map(|j| format!("joint{j}")).collect()
}

fn rhythm_dict<'py>(py: Python<'py>, r: Rhythm) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("fps", r.fps)?;
    d.set_item("frames", r.frames)?;
    d.set_item("curve", r.curve.into_pyarray(py))?;
    d.set_item("candidates", r.candidates)?;
    d.set_item("beats", r.beats)?;
    d.set_item("period", r.period)?;
    d.set_item("afpr", r.afpr)?;
    d.set_item("tempo_bpm", r.tempo_bpm)?;
    Ok(d)
}

fn features_dict<'py>(py: Python<'py>, f: Features) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("fps", f.fps)?;
    d.set_item("frames", f.frames)?;
    d.set_item("curve", f.curve.into_pyarray(py))?;
    d.set_item("effort", f.effort.into_pyarray(py))?;
    d.set_item("span", f.span.into_pyarray(py))?;
    d.set_item("density", f.density.into_pyarray(py))?;
    d.set_item("points", f.points)?;
    d.set_item("weights", f.weights.to_vec())?;
    Ok(d)
}

/// Beats of a rhythmic motion (ST-PCA + reference period), from global joint positions
/// `positions` (frames, joints, 3) sampled at `input_fps`. Returns a dict with `fps`,
/// `frames`, `curve`, `candidates`, `beats` (analysis frames), `period`, `afpr`,
/// `tempo_bpm`.
#[pyfunction]
#[pyo3(signature = (positions, *, input_fps, fps = 30.0, window = None, tempo_range = None, up = "z", root = 0, names = None))]
#[allow(clippy::too_many_arguments)]
fn rhythm<'py>(
    py: Python<'py>,
    positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    input_fps: f64,
    fps: f64,
    window: Option<usize>,
    tempo_range: Option<(f64, f64)>,
    up: &str,
    root: usize,
    names: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let view = positions.as_array();
    let names = names.unwrap_or_else(|| default_names(view.dim().1));
    let up = arrays::parse_axis(up, "rhythm").map_err(onbeat_err)?;
    let pos = arrays::positions_from_array(view, names, input_fps, up, root, "rhythm")
        .map_err(onbeat_err)?;
    let opts = Options {
        window,
        fps: Some(fps),
        tempo_range,
        ..Options::default()
    };
    let out = py
        .detach(|| guarded("rhythm", || engine::rhythm(&pos, &opts)))
        .map_err(onbeat_err)?;
    rhythm_dict(py, out)
}

/// Feature points of a motion (weighted weight effort, motion span, motion density), from
/// global joint positions (frames, joints, 3) at `input_fps`. `preset` is walk, run or
/// dance, or `weights` three numbers summing to 1. Returns `fps`, `frames`, `curve`,
/// `effort`, `span`, `density`, `points` (analysis frames), `weights`.
#[pyfunction]
#[pyo3(signature = (positions, *, input_fps, fps = 30.0, preset = "walk", weights = None, up = "z", root = 0, names = None))]
#[allow(clippy::too_many_arguments)]
fn features<'py>(
    py: Python<'py>,
    positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    input_fps: f64,
    fps: f64,
    preset: &str,
    weights: Option<Vec<f64>>,
    up: &str,
    root: usize,
    names: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let view = positions.as_array();
    let names = names.unwrap_or_else(|| default_names(view.dim().1));
    let up = arrays::parse_axis(up, "features").map_err(onbeat_err)?;
    let pos = arrays::positions_from_array(view, names, input_fps, up, root, "features")
        .map_err(onbeat_err)?;
    let opts = Options {
        preset: Some(preset.into()),
        weights,
        fps: Some(fps),
        ..Options::default()
    };
    let out = py
        .detach(|| guarded("features", || engine::features(&pos, &opts)))
        .map_err(onbeat_err)?;
    features_dict(py, out)
}

/// Order-preserving one-to-one matching of feature `points` to `beats` (least squared
/// distance, by dynamic programming). With `extend_beats`, too few beats are first
/// extended by `period`. Returns a list of (point, beat) pairs.
#[pyfunction]
#[pyo3(signature = (beats, points, *, extend_beats = false, period = None))]
fn match_points(
    py: Python<'_>,
    beats: Vec<usize>,
    points: Vec<usize>,
    extend_beats: bool,
    period: Option<f64>,
) -> PyResult<Vec<(usize, usize)>> {
    py.detach(|| {
        guarded("match_points", || {
            engine::match_points(&beats, &points, extend_beats, period)
        })
    })
    .map_err(onbeat_err)
}

/// Re-times a target motion onto the beats of a source.
///
/// Source and target are given as global joint positions (frames, joints, 3) for the
/// analysis, and the target as local channels for the synthesis: `target_rotations`
/// (frames, J, 4: w, x, y, z) and `target_translations` (frames, J, 3) of the skeleton
/// `joint_names`/`parents` (-1 for joint 0; parents first)/`offsets` (J, 3), whose up
/// axis is `motion_up`. `source_names`/`target_names` name the joints of the positions
/// (the analysis recognises feet and hands by name). The output shares the source's timeline at `output_fps`
/// (default: `fps`). `interpolation` is the warp's time map (steady, linear, cubic or
/// quintic, as the CLI's `--interpolation`). Returns a dict: `rotations`, `translations` (output channels),
/// `output_frames`, `output_fps`, `fps`, `beats`, `candidates`, `period`, `afpr`,
/// `tempo_bpm`, `rhythm_curve`, `feature_points`, `feature_curve`, `weights`, `matches`
/// (pairs [feature point, beat]), `time_map` (target seconds per output frame),
/// `variance` (per output frame, GPDM only, else None), `timings` (seconds per stage).
/// `progress` (a `Progress`) reports how far the call is and can cancel it (the call then
/// raises `Cancelled`): run the call on a worker thread and poll it.
#[pyfunction]
#[pyo3(signature = (
    source_positions, target_positions, target_rotations, target_translations, *,
    source_fps, target_fps, joint_names, parents, offsets,
    source_root = 0, target_root = 0, source_names = None, target_names = None,
    up = "z", motion_up = "z",
    method = "warp", interpolation = "steady", preset = "walk", weights = None, window = None,
    fps = 30.0,
    output_fps = None, tempo_range = None, extend_beats = false, seed = 0, progress = None
))]
#[allow(clippy::too_many_arguments)]
fn transfer<'py>(
    py: Python<'py>,
    source_positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_rotations: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_translations: PyArrayLike3<'py, f64, AllowTypeChange>,
    source_fps: f64,
    target_fps: f64,
    joint_names: Vec<String>,
    parents: Vec<i64>,
    offsets: PyArrayLike2<'py, f64, AllowTypeChange>,
    source_root: usize,
    target_root: usize,
    source_names: Option<Vec<String>>,
    target_names: Option<Vec<String>>,
    up: &str,
    motion_up: &str,
    method: &str,
    interpolation: &str,
    preset: &str,
    weights: Option<Vec<f64>>,
    window: Option<usize>,
    fps: f64,
    output_fps: Option<f64>,
    tempo_range: Option<(f64, f64)>,
    extend_beats: bool,
    seed: u64,
    progress: Option<Bound<'py, PyProgress>>,
) -> PyResult<Bound<'py, PyDict>> {
    let up = arrays::parse_axis(up, "transfer").map_err(onbeat_err)?;
    let motion_up = arrays::parse_axis(motion_up, "target motion").map_err(onbeat_err)?;
    let sview = source_positions.as_array();
    let tview = target_positions.as_array();
    let source_names = source_names.unwrap_or_else(|| default_names(sview.dim().1));
    let target_names = target_names.unwrap_or_else(|| default_names(tview.dim().1));
    let source =
        arrays::positions_from_array(sview, source_names, source_fps, up, source_root, "source")
            .map_err(onbeat_err)?;
    let target_pos =
        arrays::positions_from_array(tview, target_names, target_fps, up, target_root, "target")
            .map_err(onbeat_err)?;
    let motion = arrays::motion_from_arrays(
        MotionArrays {
            names: joint_names,
            parents,
            offsets: offsets.as_array(),
            rotations: target_rotations.as_array(),
            translations: target_translations.as_array(),
            fps: target_fps,
            up: motion_up,
        },
        "target",
    )
    .map_err(onbeat_err)?;
    if motion.frames() != target_pos.frames() {
        return Err(onbeat_err(format!(
            "target: {} frames of positions but {} frames of channels",
            target_pos.frames(),
            motion.frames()
        )));
    }
    let opts = Options {
        method: Some(method.into()),
        interpolation: Some(interpolation.into()),
        preset: Some(preset.into()),
        weights,
        window,
        fps: Some(fps),
        output_fps,
        tempo_range,
        extend_beats: Some(extend_beats),
        seed: Some(seed),
    };
    let progress = progress.map(|p| p.get().0.clone());
    let out = py
        .detach(|| {
            within(progress.as_ref(), || {
                guarded("transfer", || {
                    engine::transfer(&source, &target_pos, &motion, &opts)
                })
            })
        })
        .map_err(|e| cancelled_or(progress.as_ref(), onbeat_err(e)))?;
    let (rot, tra) = arrays::motion_to_arrays(&out.motion);
    let d = PyDict::new(py);
    d.set_item("rotations", rot.into_pyarray(py))?;
    d.set_item("translations", tra.into_pyarray(py))?;
    d.set_item("output_frames", out.motion.frames())?;
    d.set_item("output_fps", out.motion.fps)?;
    d.set_item("fps", out.rhythm.fps)?;
    d.set_item("beats", out.rhythm.beats.clone())?;
    d.set_item("candidates", out.rhythm.candidates.clone())?;
    d.set_item("period", out.rhythm.period)?;
    d.set_item("afpr", out.rhythm.afpr)?;
    d.set_item("tempo_bpm", out.rhythm.tempo_bpm)?;
    d.set_item("rhythm_curve", out.rhythm.curve.into_pyarray(py))?;
    d.set_item("feature_points", out.features.points.clone())?;
    d.set_item("feature_curve", out.features.curve.into_pyarray(py))?;
    d.set_item("weights", out.features.weights.to_vec())?;
    d.set_item("matches", out.matches)?;
    d.set_item("time_map", out.time_map.into_pyarray(py))?;
    d.set_item("variance", out.variance.map(|v| v.into_pyarray(py)))?;
    let timings = PyDict::new(py);
    for (stage, seconds) in out.timings {
        timings.set_item(stage, seconds)?;
    }
    d.set_item("timings", timings)?;
    Ok(d)
}

/// Writes a built-in sample motion as BVH: `kind` is "dancer" (bouncing at `bpm`) or
/// "walker". Returns the path written.
#[pyfunction]
#[pyo3(signature = (kind, path, *, bpm = 120.0, seconds = None, seed = 0))]
fn sample(
    py: Python<'_>,
    kind: &str,
    path: std::path::PathBuf,
    bpm: f64,
    seconds: Option<f64>,
    seed: u64,
) -> PyResult<std::path::PathBuf> {
    let kind = kind.to_string();
    py.detach(|| {
        guarded("sample", || {
            engine::sample(&kind, &path, bpm, seconds, seed).map(|_| path.clone())
        })
    })
    .map_err(onbeat_err)
}
