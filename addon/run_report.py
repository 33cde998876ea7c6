"""The report of one retiming run, built from the job and the core's result."""

import numpy as np


def run_report(job, out, frames):
    """The report of a finished run: what was read, what the core found and what was
    written (JSON-ready; the Last Run panel, the batch and the tests read it)."""
    s = job.s
    return {
        "source": {
            "kind": "motion",
            "object": s.source_object.name,
            "action": job.source_action.name,
            "frames": [job.source_frames[0], job.source_frames[-1]],
            "music": job.beats.info if job.beats is not None else None,
        }
        if job.dance
        else {**job.beats.info, "origin_frame": job.origin},
        "kind": out.get("kind"),
        "beat_times": list(out.get("beat_times", [])),
        # A dance with its music: the dance's own beats against the music's.
        "music_check": out.get("music_check"),
        "target": {
            "object": s.target_object.name,
            "action": job.target_action.name,
            "frames": [job.target_frames[0], job.target_frames[-1]],
        },
        "action": job.action.name,
        "result": s.result,
        "keys": job.keys,
        "markers": job.markers,
        "scene_fps": job.fps,
        "fps": out["fps"],
        "method": s.method,
        "interpolation": s.interpolation,
        "tempo_bpm": out.get("tempo_bpm"),
        # Which evidence chose the beat level, and the other levels' scores.
        "level_evidence": out.get("level_evidence"),
        "beats": list(out["beats"]),
        "beat_frames": [job.scene_frame(b) for b in out["beats"]],
        "period": out["period"],
        "afpr": out["afpr"],
        "feature_points": list(out["feature_points"]),
        "matches": [list(m) for m in out["matches"]],
        "output_frames": int(out["output_frames"]),
        "output_fps": out["output_fps"],
        "output_range": [int(frames[0]), int(frames[-1])],
        "timings": {
            **{f"{k}_s": v for k, v in job.timings.items()},
            "rust_stages": out.get("seconds", {}),
        },
        "rhythm_curve": np.asarray(out["rhythm_curve"]).tolist(),
        "candidates": list(out.get("candidates", [])),
        "feature_curve": np.asarray(out["feature_curve"]).tolist(),
        "variance": None if out.get("variance") is None else np.asarray(out["variance"]).tolist(),
        "target_times": np.asarray(out["target_times"]).tolist(),
        # How long the result is, how the target reached that length, at what pace.
        "length": out.get("length"),
        "output_seconds": out.get("output_seconds"),
        "source_seconds": out.get("source_seconds"),
        "target_seconds": out.get("target_seconds"),
        "continuation": out.get("continuation"),
        "match_cost": out.get("match_cost"),
        "speed": out.get("speed"),
        "playback_speed": np.asarray(out.get("playback_speed", [])).tolist(),
    }
