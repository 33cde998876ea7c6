//! The Python-visible functions: argument parsing and conversion on the Python side,
//! the work itself in [`crate::engine`] with the GIL released.

use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike1, PyArrayLike2, PyArrayLike3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::arrays::{self, MotionArrays};
use onbeat::{
    parse_named, Axis, Features, Interpolation, Length, MatchCost, Method, Preset, Rhythm,
};
use onbeat_motion::ValidPositions;

use crate::engine::{self, Options, SourceArg};
use crate::error::{guarded, onbeat_err, BindError};
use crate::progress::{cancelled_or, within, PyProgress};

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(names, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(rhythm, m)?)?;
    m.add_function(wrap_pyfunction!(features, m)?)?;
    m.add_function(wrap_pyfunction!(match_points, m)?)?;
    m.add_function(wrap_pyfunction!(transfer, m)?)?;
    m.add_function(wrap_pyfunction!(music_beats, m)?)?;
    m.add_function(wrap_pyfunction!(sample, m)?)?;
    Ok(())
}

/// The names every user-facing choice accepts, each list owned by its Rust enum (the
/// default first where there is one): `method`, `interpolation`, `preset`, `axis`. The
/// add-on builds its enum items from these. `music_extensions` lists the sound files this
/// build decodes (lower case, no dot): the add-on converts any other sound first.
#[pyfunction]
fn names(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("method", Method::NAMES.to_vec())?;
    d.set_item("interpolation", Interpolation::NAMES.to_vec())?;
    d.set_item("preset", Preset::NAMES.to_vec())?;
    d.set_item("axis", Axis::NAMES.to_vec())?;
    d.set_item("source_kind", onbeat::SourceKind::NAMES.to_vec())?;
    d.set_item("length", Length::NAMES.to_vec())?;
    d.set_item("match_cost", MatchCost::NAMES.to_vec())?;
    d.set_item("continue_with", onbeat::ContinueWith::NAMES.to_vec())?;
    d.set_item("music_extensions", onbeat_music::music_extensions())?;
    Ok(d)
}

/// The default of every option (the CLI's, written once in the core): `method`,
/// `interpolation`, `preset`, `preset_weights` (weights of each preset), `fps`,
/// `window_seconds`, `window` (frames at the default `fps`), `tempo_range`, `length`,
/// `match_cost`, `min_speed`, `max_speed`, `extend_beats`, `seed`. The add-on's settings
/// start from these.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let value = serde_json::to_value(onbeat::defaults())
        .map_err(|e| onbeat_err(format!("defaults: {e}")))?;
    to_python(py, &value)
}

/// `length` as Python gives it: "source", "target", or a number of seconds (also as a
/// string); anything else is an error naming the option.
fn length_arg(length: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Length>> {
    let Some(v) = length else {
        return Ok(None);
    };
    if let Ok(s) = v.extract::<String>() {
        return Ok(Some(
            parse_named::<Length>("length", &s).map_err(BindError::from)?,
        ));
    }
    match v.extract::<f64>() {
        Ok(seconds) => Ok(Some(Length::Seconds(seconds))),
        Err(_) => Err(onbeat_err(format!(
            "length: expected \"source\", \"target\" or a number of seconds, got {}",
            v.get_type().name()?
        ))),
    }
}

/// A JSON value (a serialised report) as plain Python values: dicts, lists, numbers,
/// strings, None.
fn to_python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, item) in map {
                d.set_item(k, to_python(py, item)?)?;
            }
            d.into_any()
        }
    })
}

fn parse_up(name: &str, what: &'static str) -> PyResult<Axis> {
    Ok(parse_named::<Axis>(what, name).map_err(BindError::from)?)
}

/// Checked joint positions from an entry point's array (frames, joints, 3): `names`
/// default to `joint0`, `joint1`, ...; `what` names the input in errors.
fn positions_arg(
    view: numpy::ndarray::ArrayView3<'_, f64>,
    names: Option<Vec<String>>,
    fps: f64,
    up: Axis,
    root: usize,
    what: &str,
) -> PyResult<ValidPositions> {
    let names = names.unwrap_or_else(|| (0..view.dim().1).map(|j| format!("joint{j}")).collect());
    arrays::positions_from_array(view, names, fps, up, root, what).map_err(onbeat_err)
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
    let level = serde_json::to_value(&r.level_evidence).unwrap_or_default();
    d.set_item("level_evidence", to_python(py, &level)?)?;
    d.set_item("decided_by", r.level_evidence.decided_by)?;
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
/// `tempo_bpm`, `decided_by` (the evidence that chose the beat level), `level_evidence`
/// (`decided_by`, `step_bpm`, `periodicity_bpm`, `with_steps_bpm` and `alternatives`: the
/// other metrical levels with their `relation`, `bpm`, `relative_score` and
/// `tempo_range`, the `tempo_range` argument that takes that level) and
/// `music_check`.
/// With `music` (the path of the sound or beats file the dance was danced to, its time
/// 0 at `music_offset` seconds of the dance), the beats are the music's inside the dance
/// and `music_check` (else None) reports the motion's own beats against them: `offsets`,
/// `tempo_ratio`, `level`, `f_measure`, `median_offset`, ... (the CLI's `--music`).
#[pyfunction]
#[pyo3(signature = (positions, *, input_fps, fps = None, window = None, tempo_range = None, up = "z", root = 0, names = None, music = None, music_offset = 0.0))]
#[allow(clippy::too_many_arguments)]
fn rhythm<'py>(
    py: Python<'py>,
    positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    input_fps: f64,
    fps: Option<f64>,
    window: Option<usize>,
    tempo_range: Option<(f64, f64)>,
    up: &str,
    root: usize,
    names: Option<Vec<String>>,
    music: Option<std::path::PathBuf>,
    music_offset: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let up = parse_up(up, "up")?;
    let pos = positions_arg(positions.as_array(), names, input_fps, up, root, "rhythm")?;
    let opts = Options {
        window,
        fps,
        tempo_range,
        ..Options::default()
    };
    let Some(music) = music else {
        let out = py.detach(|| guarded("rhythm", || engine::rhythm(&pos, &opts)))?;
        let d = rhythm_dict(py, out)?;
        d.set_item("music_check", py.None())?;
        return Ok(d);
    };
    let out = py.detach(|| {
        guarded("rhythm", || {
            engine::dance_rhythm(&pos, &music, music_offset, &opts)
        })
    })?;
    let check = serde_json::to_value(&out.music_check).unwrap_or_default();
    let d = rhythm_dict(py, out.rhythm)?;
    d.set_item("music_check", to_python(py, &check)?)?;
    Ok(d)
}

/// Feature points of a motion (weighted weight effort, motion span, motion density), from
/// global joint positions (frames, joints, 3) at `input_fps`. `preset` is walk, run or
/// dance, or `weights` three numbers summing to 1. Returns `fps`, `frames`, `curve`,
/// `effort`, `span`, `density`, `points` (analysis frames), `weights`.
#[pyfunction]
#[pyo3(signature = (positions, *, input_fps, fps = None, preset = None, weights = None, up = "z", root = 0, names = None))]
#[allow(clippy::too_many_arguments)]
fn features<'py>(
    py: Python<'py>,
    positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    input_fps: f64,
    fps: Option<f64>,
    preset: Option<String>,
    weights: Option<Vec<f64>>,
    up: &str,
    root: usize,
    names: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let up = parse_up(up, "up")?;
    let pos = positions_arg(positions.as_array(), names, input_fps, up, root, "features")?;
    let opts = Options {
        preset,
        weights,
        fps,
        ..Options::default()
    };
    let out = py.detach(|| guarded("features", || engine::features(&pos, &opts)))?;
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
    Ok(py.detach(|| {
        guarded("match_points", || {
            engine::match_points(&beats, &points, extend_beats, period)
        })
    })?)
}

/// Re-times a target motion onto the beats of a source.
///
/// The source is exactly one of: `source_positions` (a rhythmic motion as global joint
/// positions at `source_fps`; pass None for the other kinds), `source_music` (a sound
/// file's path), `source_beats_file` (a beats file's path), `source_beats` (beat times in
/// seconds, e.g. markers; `source_duration` is its length, default the last beat plus
/// one interval) or `source_bpm` (an exact grid, first beat at `source_offset` s). Its
/// beats are thinned by `beat_every` (every Nth) and shifted by `nudge` (seconds). A
/// dance source may come with `dance_music` (the path of the sound or beats file it was
/// danced to, its time 0 at `dance_music_offset` seconds of the dance): the music's beats
/// are then used and the report's `music_check` has the dance's own beats against them.
///
/// The target is given as global joint positions (frames, joints, 3) for the
/// analysis, and the target as local channels for the synthesis: `target_rotations`
/// (frames, J, 4: w, x, y, z) and `target_translations` (frames, J, 3) of the skeleton
/// `joint_names`/`parents` (-1 for joint 0; parents first)/`offsets` (J, 3), whose up
/// axis is `motion_up`. `source_names`/`target_names` name the joints of the positions
/// (the analysis recognises feet and hands by name). The output shares the source's
/// timeline at `output_fps` (default: `fps`) and lasts `length`: "source" (the whole
/// source, a short target continued; the default), "target" (until the target ends) or a
/// number of seconds. `match_cost` "pace" (the default) keeps the playback speed within
/// `min_speed`..`max_speed` (0.67..1.5) by skipping beats rather than rushing; "distance"
/// is the paper's `(u - v)^2`. `continue_with` "loop" (the default) loops a cyclic target
/// past its end and holds a non-cyclic one's last pose; "dynamics" runs the target's
/// GPDM's mean dynamics on from its last frame (no repeated clip, but it drifts off the
/// target's poses; the report's `continuation` says how). `method`, `interpolation` and `preset` take
/// the names of `names()`; every option left `None` takes onbeat's default (the CLI's).
/// Returns the CLI's transfer report as a dict, key for key (`beats` are the beats matched
/// against, extended with `extend_beats`; `target_times`, `seconds`, `weights`, `gpdm`,
/// ...), plus the output channels `rotations` and `translations` (numpy arrays).
/// `progress` (a `Progress`) reports how far the call is and can cancel it (the call then
/// raises `Cancelled`): run the call on a worker thread and poll it.
#[pyfunction]
#[pyo3(signature = (
    source_positions, target_positions, target_rotations, target_translations, *,
    target_fps, joint_names, parents, offsets, source_fps = None,
    source_music = None, source_beats_file = None, source_beats = None,
    dance_music = None, dance_music_offset = 0.0,
    source_duration = None, source_bpm = None, source_offset = 0.0,
    beat_every = None, nudge = None,
    source_root = 0, target_root = 0, source_names = None, target_names = None,
    up = "z", motion_up = "z",
    method = None, interpolation = None, preset = None, weights = None, window = None,
    fps = None,
    output_fps = None, tempo_range = None, extend_beats = None, seed = None,
    length = None, match_cost = None, min_speed = None, max_speed = None,
    continue_with = None, progress = None
))]
#[allow(clippy::too_many_arguments)]
fn transfer<'py>(
    py: Python<'py>,
    source_positions: Option<PyArrayLike3<'py, f64, AllowTypeChange>>,
    target_positions: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_rotations: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_translations: PyArrayLike3<'py, f64, AllowTypeChange>,
    target_fps: f64,
    joint_names: Vec<String>,
    parents: Vec<i64>,
    offsets: PyArrayLike2<'py, f64, AllowTypeChange>,
    source_fps: Option<f64>,
    source_music: Option<std::path::PathBuf>,
    source_beats_file: Option<std::path::PathBuf>,
    source_beats: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    dance_music: Option<std::path::PathBuf>,
    dance_music_offset: f64,
    source_duration: Option<f64>,
    source_bpm: Option<f64>,
    source_offset: f64,
    beat_every: Option<usize>,
    nudge: Option<f64>,
    source_root: usize,
    target_root: usize,
    source_names: Option<Vec<String>>,
    target_names: Option<Vec<String>>,
    up: &str,
    motion_up: &str,
    method: Option<String>,
    interpolation: Option<String>,
    preset: Option<String>,
    weights: Option<Vec<f64>>,
    window: Option<usize>,
    fps: Option<f64>,
    output_fps: Option<f64>,
    tempo_range: Option<(f64, f64)>,
    extend_beats: Option<bool>,
    seed: Option<u64>,
    length: Option<Bound<'py, PyAny>>,
    match_cost: Option<String>,
    min_speed: Option<f64>,
    max_speed: Option<f64>,
    continue_with: Option<String>,
    progress: Option<Bound<'py, PyProgress>>,
) -> PyResult<Bound<'py, PyDict>> {
    let length = length_arg(length.as_ref())?;
    let up = parse_up(up, "up")?;
    let motion_up = parse_up(motion_up, "motion_up")?;
    let source = source_arg(
        source_positions,
        source_fps,
        source_names,
        up,
        source_root,
        source_music,
        source_beats_file,
        source_beats,
        source_duration,
        source_bpm,
        source_offset,
        dance_music.map(|path| (path, dance_music_offset)),
    )?;
    let target_pos = positions_arg(
        target_positions.as_array(),
        target_names,
        target_fps,
        up,
        target_root,
        "target",
    )?;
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
        method,
        interpolation,
        preset,
        weights,
        window,
        fps,
        output_fps,
        tempo_range,
        extend_beats,
        seed,
        length,
        match_cost,
        min_speed,
        max_speed,
        continue_with,
    };
    let progress = progress.map(|p| p.get().0.clone());
    let (report, out) = py
        .detach(|| {
            within(progress.as_ref(), || {
                guarded("transfer", || {
                    engine::transfer_from(&source, beat_every, nudge, &target_pos, &motion, &opts)
                })
            })
        })
        .map_err(|e| cancelled_or(progress.as_ref(), e.into()))?;
    let d = to_python(py, &report.to_json())?.cast_into::<PyDict>()?;
    let (rot, tra) = arrays::motion_to_arrays(&out);
    d.set_item("rotations", rot.into_pyarray(py))?;
    d.set_item("translations", tra.into_pyarray(py))?;
    Ok(d)
}

/// Beats of a sound file (WAV, FLAC, OGG/Vorbis; any rate, mixed down to mono), tracked
/// by the core: a librosa-style onset envelope, a tempogram with a log-normal prior,
/// the local tempo followed (`follow_tempo`), beats by dynamic programming. The tempo is
/// searched in `tempo_range` (min, max BPM) when given. Returns a dict: `beat_times`
/// (seconds, numpy), `beat_frames` (onset-envelope frames), `tempo_bpm`,
/// `tempo_candidates` [(bpm, score)], `local_tempo_times`/`local_tempo_bpm` (numpy),
/// `meter` (3, 4 or None), `downbeat_times` (numpy), `onset` (numpy: the envelope the
/// beats were placed on) with its `fps` and `onset_offset` (seconds of `onset[0]`),
/// `duration` (s), `sample_rate`, `channels`.
/// An unreadable, unsupported, silent or too short file raises `OnbeatError` naming the
/// file and the reason.
#[pyfunction]
#[pyo3(signature = (path, *, tempo_range = None, follow_tempo = None))]
fn music_beats<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    tempo_range: Option<(f64, f64)>,
    follow_tempo: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = py.detach(|| {
        guarded("music_beats", || {
            engine::music_beats(&path, tempo_range, follow_tempo)
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("beat_times", m.beat_times.into_pyarray(py))?;
    d.set_item("beat_frames", m.beat_frames)?;
    d.set_item("tempo_bpm", m.tempo_bpm)?;
    d.set_item("tempo_candidates", m.tempo_candidates)?;
    d.set_item("local_tempo_times", m.local_tempo_times.into_pyarray(py))?;
    d.set_item("local_tempo_bpm", m.local_tempo_bpm.into_pyarray(py))?;
    d.set_item("meter", m.meter)?;
    d.set_item("downbeat_times", m.downbeat_times.into_pyarray(py))?;
    d.set_item("onset", m.onset.into_pyarray(py))?;
    d.set_item("fps", m.fps)?;
    d.set_item("onset_offset", m.onset_offset)?;
    d.set_item("duration", m.duration)?;
    d.set_item("sample_rate", m.sample_rate)?;
    d.set_item("channels", m.channels)?;
    Ok(d)
}

/// The rhythm source of `transfer`: exactly one of positions, a music file, a beats file,
/// a beats list or a BPM grid.
#[allow(clippy::too_many_arguments)]
fn source_arg(
    positions: Option<PyArrayLike3<'_, f64, AllowTypeChange>>,
    source_fps: Option<f64>,
    names: Option<Vec<String>>,
    up: Axis,
    root: usize,
    music: Option<std::path::PathBuf>,
    beats_file: Option<std::path::PathBuf>,
    beats: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    duration: Option<f64>,
    bpm: Option<f64>,
    offset: f64,
    dance_music: Option<(std::path::PathBuf, f64)>,
) -> PyResult<SourceArg> {
    let given = [
        positions.is_some(),
        music.is_some(),
        beats_file.is_some(),
        beats.is_some(),
        bpm.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(onbeat_err(
            "transfer: give exactly one source: source_positions (with source_fps), \
             source_music, source_beats_file, source_beats or source_bpm",
        ));
    }
    if let Some(positions) = positions {
        let fps = source_fps.ok_or_else(|| {
            onbeat_err("transfer: source_positions need source_fps (their frame rate)")
        })?;
        let pos = positions_arg(positions.as_array(), names, fps, up, root, "source")?;
        return Ok(match dance_music {
            None => SourceArg::Positions(pos),
            Some((music, offset)) => SourceArg::Dance {
                positions: pos,
                music,
                offset,
            },
        });
    }
    if dance_music.is_some() {
        return Err(onbeat_err(
            "transfer: dance_music is the music of a dance source (source_positions); the \
             other sources' beats are used as they are: drop dance_music",
        ));
    }
    if let Some(path) = music {
        return Ok(SourceArg::Music(path));
    }
    if let Some(path) = beats_file {
        return Ok(SourceArg::BeatsFile(path));
    }
    if let Some(times) = beats {
        let times = times.as_array().to_vec();
        return Ok(SourceArg::Beats { times, duration });
    }
    Ok(SourceArg::Grid {
        bpm: bpm.unwrap_or_default(),
        offset,
    })
}

/// Writes a built-in sample: `kind` is "dancer" (a BVH bouncing at `bpm`), "walker" (a
/// BVH) or "song" (a WAV of 4/4 drums, bass and chords at `bpm`, 22.05 kHz, its beats
/// exactly at 0.5 + k * 60 / bpm seconds; `seconds` default 20). Returns the path written.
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
    Ok(py.detach(|| {
        guarded("sample", || {
            engine::sample(&kind, &path, bpm, seconds, seed).map(|_| path.clone())
        })
    })?)
}
