"""Workbench preferences, stored in FreeCAD's parameter tree.

The GUI's preferences page writes them; headless runs read them through
``FreeCAD.ParamGet`` (no Qt), so a batch job uses the user's defaults.
"""

from __future__ import annotations

PARAM_PATH = "User parameter:BaseApp/Preferences/Mod/Fixturing"

#: Defaults when FreeCAD has no stored value.  ``tolerance`` 0 means
#: "relative to the model size"; ``clearance`` 0 means "half a part size".
DEFAULTS = {
    "tolerance": 0.0,
    "density": 7850.0,
    "mode": "robust",
    "clearance": 0.0,
    "tip_radius": 0.0,
    "disturbance": 0.1,
    "time_limit": 30.0,
    "friction": 0.0,
    "fixel_friction": 0.0,
    "cone_edges": 8.0,
}

_KINDS = {"mode": "String"}


def _group():
    from fixturing.interrupts import deferred

    try:
        with deferred():  # FreeCAD's start-up runs Python that must not see Ctrl-C
            import FreeCAD
    except ImportError:
        return None
    return FreeCAD.ParamGet(PARAM_PATH)


def load() -> dict:
    """Current preferences (stored values over :data:`DEFAULTS`)."""
    out = dict(DEFAULTS)
    grp = _group()
    if grp is None:
        return out
    for key, default in DEFAULTS.items():
        if _KINDS.get(key) == "String":
            value = grp.GetString(key, str(default))
            out[key] = value or default
        else:
            out[key] = float(grp.GetFloat(key, float(default)))
    return out


def save(values: dict) -> None:
    """Store preferences (unknown keys are ignored)."""
    grp = _group()
    if grp is None:
        return
    for key, value in values.items():
        if key not in DEFAULTS:
            continue
        if _KINDS.get(key) == "String":
            grp.SetString(key, str(value))
        else:
            grp.SetFloat(key, float(value))
