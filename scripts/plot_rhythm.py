#!/usr/bin/env python3
"""Draws a run's report (from onbeat_batch.py --report) as a PNG: the source's rhythm
curve (for music: its onset envelope at the analysis rate) with its candidates and beats,
the target's feature curve with its feature points, and a line from every feature point
to the beat it was matched to.

Usage: python scripts/plot_rhythm.py REPORT.json OUT.png
"""

import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    report = json.loads(open(sys.argv[1]).read())
    fps = report["fps"]
    rc = np.asarray(report["rhythm_curve"])
    fc = np.asarray(report["feature_curve"])
    beats = np.asarray(report["beats"], dtype=int)
    cands = np.asarray(report.get("candidates", []), dtype=int)
    points = np.asarray(report["feature_points"], dtype=int)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(12, 6), sharex=False)
    t = np.arange(len(rc)) / fps
    kind = report.get("kind") or "motion"
    label = {"motion": "rhythm curve (ST-PCA)", "music": "onset envelope"}.get(kind, "beats")
    top.plot(t, rc, color="0.3", lw=1, label=label)
    if len(cands) and kind == "motion":
        top.plot(
            cands / fps, rc[np.clip(cands, 0, len(rc) - 1)], ".", color="0.6", label="candidates"
        )
    top.plot(beats / fps, rc[np.clip(beats, 0, len(rc) - 1)], "o", color="tab:red", label="beats")
    for b in beats / fps:
        top.axvline(b, color="tab:red", alpha=0.15, lw=1)
    src = report["source"]
    name = src.get("action") or src.get("strip") or src.get("path") or f"{src.get('bpm')} BPM"
    top.set_title(
        f"source ({kind}) '{name}': {len(beats)} beats, "
        f"AFPR {report['afpr']:.1f} frames ({60 * fps / report['afpr']:.1f} BPM at {fps:g} fps)"
    )
    top.set_xlabel("source time (s)")
    top.legend(loc="upper right", fontsize=8)
    tf = np.arange(len(fc)) / fps
    bottom.plot(tf, fc, color="0.3", lw=1, label="feature curve (weighted)")
    bottom.plot(
        points / fps,
        fc[np.clip(points, 0, len(fc) - 1)],
        "v",
        color="tab:blue",
        label="feature points",
    )
    bottom.set_title(
        f"target '{report['target']['action']}': {len(points)} feature points, "
        f"{len(report['matches'])} matched"
    )
    bottom.set_xlabel("target time (s)")
    bottom.legend(loc="upper right", fontsize=8)
    # One time scale for both, so a match's slant shows how far its point moves.
    lo = min(top.get_xlim()[0], bottom.get_xlim()[0])
    hi = max(top.get_xlim()[1], bottom.get_xlim()[1])
    top.set_xlim(lo, hi)
    bottom.set_xlim(lo, hi)
    fig.tight_layout()
    # Matches: from the feature point (bottom) to its beat (top), across the two axes.
    trans = fig.transFigure.inverted()
    for point, beat in report["matches"]:
        p = trans.transform(bottom.transData.transform((point / fps, fc[min(point, len(fc) - 1)])))
        b = trans.transform(top.transData.transform((beat / fps, rc[min(beat, len(rc) - 1)])))
        fig.add_artist(
            matplotlib.lines.Line2D(
                [p[0], b[0]], [p[1], b[1]], color="tab:green", alpha=0.35, lw=0.8
            )
        )
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
