"""Checks of user-given numbers and names at the boundary (CLI, API, GUI).

Each check returns the cleaned value or raises :class:`InputError` with a
one-line message naming the option and the value.  NaN and infinities are
never accepted, so that no non-finite number reaches the solvers or the
JSON.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import InputError

#: Largest gravity magnitude accepted (m/s^2, about 1000 g): verdicts do not
#: depend on the magnitude, and far larger values overflow the forces.
MAX_GRAVITY = 1.0e4


def number(name: str, value: Any, *, unit: str = "", minimum: float | None = None,
           positive: bool = False, maximum: float | None = None) -> float:
    """A finite float within bounds.

    Parameters
    ----------
    name : str
        Option name for the message (``tolerance``, ``time_limit`` ...).
    value : Any
    unit : str
        Unit for the message.
    minimum : float, optional
        Inclusive lower bound.
    positive : bool
        Require ``value > 0``.
    maximum : float, optional
        Inclusive upper bound.

    Returns
    -------
    float
    """
    where = f" ({unit})" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{name} must be a number{where}, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"{name} must be a finite number{where}, got {x}")
    if positive and not x > 0:
        raise InputError(f"{name} must be positive{where}, got {x:g}")
    if minimum is not None and x < minimum:
        raise InputError(f"{name} must be at least {minimum:g}{where}, got {x:g}")
    if maximum is not None and x > maximum:
        raise InputError(f"{name} must be at most {maximum:g}{where}, got {x:g}")
    return x


def optional_number(name: str, value: Any, **kw) -> float | None:
    """:func:`number`, with None passed through (meaning "the default")."""
    return None if value is None else number(name, value, **kw)


def gravity(value: Any) -> tuple[float, float, float] | None:
    """Three finite components in m/s^2, not zero, magnitude at most :data:`MAX_GRAVITY`."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise InputError(f"gravity must be three numbers X Y Z in m/s^2, got {value!r}")
    g = tuple(number("gravity", v, unit="m/s^2") for v in value)
    norm = math.hypot(*g)
    if norm == 0.0:
        raise InputError("gravity must not be zero")
    if norm > MAX_GRAVITY:
        raise InputError(f"gravity {norm:.3g} m/s^2 is unreasonable (at most {MAX_GRAVITY:g} m/s^2; "
                         f"verdicts do not depend on its magnitude)")
    return g


def names(name: str, value: Any) -> list[str]:
    """A list of names: one string is one name (never its letters)."""
    if value is None:
        return []
    if isinstance(value, str):
        return [value] if value else []
    if isinstance(value, (bytes, dict)) or not hasattr(value, "__iter__"):
        raise InputError(f"{name} must be a name or a list of names, got {value!r}")
    out = []
    for v in value:
        if not isinstance(v, str):
            raise InputError(f"{name} must hold names (strings), got {v!r}")
        out.append(v)
    return out


def backend(value: Any) -> str | None:
    """``highspy`` or ``scipy`` (None: the default); highspy must be installed if asked for.

    ``FIXTURING_LP_BACKEND`` is checked the same way when no backend is given.
    """
    import os

    from . import lp

    if value is not None and not isinstance(value, str):
        raise InputError(f"backend must be 'highspy' or 'scipy', got {value!r}")
    given = value or os.environ.get("FIXTURING_LP_BACKEND") or None
    where = "backend" if value else "FIXTURING_LP_BACKEND"
    if given is None:
        return None
    if given not in ("highspy", "scipy"):
        raise InputError(f"{where} must be 'highspy' or 'scipy', got {given!r}")
    if given == "highspy" and lp.highspy is None:
        raise InputError("the highspy LP backend is not installed (pip install highspy, "
                         "or use --solver scipy)")
    return value


__all__ = ["number", "optional_number", "gravity", "names", "backend", "MAX_GRAVITY"]


def smallest_dimension(part) -> float:
    """A part's smallest extent in mm: along the axes and its planar face normals.

    Parameters
    ----------
    part : fixturing.core.model.Part

    Returns
    -------
    float
    """
    box = np.asarray(part.bbox, dtype=float)
    dims = [float(d) for d in box[3:] - box[:3]]
    pts = part.vertices
    if len(pts) and part.planar_faces:
        normals = np.array([f.normal for f in part.planar_faces[:256]])
        normals = np.unique(np.round(normals, 6), axis=0)[:64]
        proj = pts @ normals.T
        dims.extend((proj.max(axis=0) - proj.min(axis=0)).tolist())
    return max(min(dims), 0.0)


def gap_limit(parts, fraction: float = 0.05) -> tuple[float, object]:
    """The largest gap tolerance the parts allow, and the part that sets it.

    Parameters
    ----------
    parts : list of fixturing.core.model.Part
    fraction : float
        Largest gap as a fraction of the smallest part dimension
        (``Tolerances.max_gap_fraction``).

    Returns
    -------
    limit : float
        ``fraction`` times the smallest dimension of any part (mm); infinite
        without parts.
    part : fixturing.core.model.Part or None
        The part with that smallest dimension.
    """
    if not parts:
        return float("inf"), None
    dims = [smallest_dimension(p) for p in parts]
    k = int(np.argmin(dims))
    return fraction * dims[k], parts[k]


def gap_against_parts(parts, gap: float, explicit: bool, fraction: float = 0.05,
                      limit: tuple[float, object] | None = None) -> None:
    """Refuse a gap tolerance that is not small against the smallest part.

    Parameters
    ----------
    parts : list of fixturing.core.model.Part
    gap : float
        The resolved gap tolerance (mm).
    explicit : bool
        True when the user gave it; False for the size-relative default.
    fraction : float
        Largest gap as a fraction of the smallest part dimension
        (``Tolerances.max_gap_fraction``).
    limit : tuple, optional
        :func:`gap_limit` of the parts, when already computed.

    Raises
    ------
    InputError
        Naming the part, its smallest dimension and the tolerance.
    """
    if not parts:
        return
    largest, part = limit if limit is not None else gap_limit(parts, fraction)
    if gap <= largest:
        return
    dim = largest / fraction
    name = getattr(part, "display", None) or part.label or part.name
    if explicit:
        raise InputError(f"gap tolerance {gap:.3g} mm is too large for {name} (smallest dimension "
                         f"{dim:.3g} mm): give a tolerance of at most {largest:.3g} mm")
    raise InputError(f"the default gap tolerance {gap:.3g} mm (from the model size) is too large for "
                     f"{name} (smallest dimension {dim:.3g} mm): give a tolerance of at most {largest:.3g} mm")
