"""The core's choices and defaults (``onbeat_native.names()`` and ``defaults()``), read
once: the settings' enum items and default values come from the Rust core, which owns
them, so the add-on, the CLI and the batch script cannot drift apart.

Without the wheel (a broken install) the add-on still registers with :data:`FALLBACK`,
and says the wheel is missing as soon as a run starts.
"""

#: Used only when ``onbeat_native`` cannot be imported: the add-on must still register
#: so that it can tell the user what is wrong.
FALLBACK = {
    "method": "warp",
    "interpolation": "steady",
    "preset": "walk",
    "preset_weights": {"dance": [0.6, 0.2, 0.2]},
    "fps": 30.0,
    "window_seconds": 2.0,
    "window": 60,
    "length": "source",
    "match_cost": "pace",
    "continue_with": "loop",
    "min_speed": 0.67,
    "max_speed": 1.5,
    "extend_beats": False,
    "seed": 0,
}


def _load():
    try:
        import onbeat_native
    except ImportError:  # pragma: no cover - depends on the installation
        return {}, dict(FALLBACK)
    return onbeat_native.names(), onbeat_native.defaults()


NAMES, DEFAULTS = _load()


def custom_weights():
    """Where Custom weights start: the dance preset's (the paper's finding for dance,
    effort above one half), the most common reason to set weights by hand."""
    return DEFAULTS["preset_weights"].get("dance") or FALLBACK["preset_weights"]["dance"]
