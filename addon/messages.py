"""What the add-on says to animators: the native core's messages (written for the
command line, in analysis frames) turned into the panel's words, short enough for the
status bar, with the full text kept for the Info editor."""

import re

#: Command-line options -> the panel's labels.
_OPTIONS = {
    "--extend-beats": '"Extend Beats"',
    "--tempo-range": '"Tempo Range"',
    "--interpolation": '"Time Map"',
    "--window": '"Window"',
    "--weights": '"Weights"',
    "--preset": '"Motion Type"',
    "--method": '"Method"',
    "--fps": '"Analysis Rate"',
    "--seed": '"Seed"',
    "--beat-every": '"Every Nth Beat"',
    "--nudge": '"Nudge"',
    "--bpm": '"BPM"',
}

_FRAMES = re.compile(r"(\d+) frames")


def _panel_words(text):
    for option, label in _OPTIONS.items():
        text = text.replace(f"({option})", f"(tick {label})").replace(option, label)
    return text


def explain(detail, analysis_fps=None, scene_fps=None):
    """(short, detail) for a failure message ``detail``: the short one for the status
    bar (first sentence, the panel's words, analysis frames given as seconds and scene
    frames), the detail for the Info editor."""
    text = _panel_words(detail)
    if analysis_fps and scene_fps:

        def frames(m):
            n = int(m.group(1))
            return f"{n * scene_fps / analysis_fps:.0f} frames ({n / analysis_fps:.1f} s)"

        text = _FRAMES.sub(frames, text)
    short = text.split("; ")[0].split(". ")[0].rstrip(".")
    if len(short) > 110:
        short = short[:107].rstrip() + "..."
    return short, text


def success(report):
    """One line for the status bar after a run."""
    keys = report["keys"]
    what = (
        f"{keys['keys']} keys retimed ({keys['added']} added)"
        if keys["mode"] == "retime"
        else "baked"
    )
    tempo = report.get("tempo_bpm")
    tempo = f"{tempo:.0f} BPM, " if tempo else ""
    return (
        f"onbeat: '{report['action']}': {tempo}{len(report['matches'])} of "
        f"{len(report['feature_points'])} key moments on beats, {what}"
    )
