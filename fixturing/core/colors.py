"""Colours of the result objects: the force colour scale and fixed colours (GUI and reports).

Pure Python (no FreeCAD, no Qt), so the mapping can be tested anywhere and
the legend in the task panel draws exactly the colours the pins get.
"""

from __future__ import annotations

from typing import Iterable, Sequence

#: Colour scale from the smallest to the largest fixel force: blue, cyan,
#: green, yellow, red (position in [0, 1], RGB in [0, 1]).
STOPS: tuple[tuple[float, tuple[float, float, float]], ...] = (
    (0.00, (0.10, 0.25, 0.95)),
    (0.25, (0.00, 0.75, 0.95)),
    (0.50, (0.15, 0.80, 0.20)),
    (0.75, (1.00, 0.80, 0.00)),
    (1.00, (0.90, 0.10, 0.05)),
)

#: Pins that carry no force in the gravity case (pure locators).
LOCATOR_GREY = (0.36, 0.38, 0.42)
#: Fall-down motion arrows.
ARROW_RED = (0.85, 0.05, 0.05)
#: Process load arrows.
LOAD_BROWN = (0.56, 0.35, 0.01)


def is_zero_force(force: float, largest: float) -> bool:
    """True for a force that counts as zero next to the largest force."""
    return abs(force) <= max(1e-9, 1e-6 * abs(largest))


def scale_color(t: float) -> tuple[float, float, float]:
    """Colour at position ``t`` of the scale (clamped to [0, 1])."""
    t = min(1.0, max(0.0, float(t)))
    for (t0, c0), (t1, c1) in zip(STOPS, STOPS[1:]):
        if t <= t1:
            u = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            return tuple(a + (b - a) * u for a, b in zip(c0, c1))  # type: ignore[return-value]
    return STOPS[-1][1]


def force_range(forces: Iterable[float]) -> tuple[float, float] | None:
    """(smallest, largest) non-zero force, or None when every force is zero."""
    values = [abs(float(f)) for f in forces]
    if not values:
        return None
    largest = max(values)
    loaded = [f for f in values if not is_zero_force(f, largest)]
    if not loaded:
        return None
    return min(loaded), max(loaded)


def force_colors(forces: Sequence[float]) -> list[tuple[float, float, float]]:
    """Colour of every fixel: grey for zero force, else its place on the scale."""
    rng = force_range(forces)
    out = []
    for f in forces:
        f = abs(float(f))
        if rng is None or is_zero_force(f, rng[1]):
            out.append(LOCATOR_GREY)
            continue
        lo, hi = rng
        t = 1.0 if hi <= lo else (f - lo) / (hi - lo)
        out.append(scale_color(t))
    return out


def to_hex(color: Sequence[float]) -> str:
    """``#rrggbb`` of an RGB triple in [0, 1]."""
    return "#" + "".join(f"{int(round(255 * min(1.0, max(0.0, c)))):02x}" for c in color[:3])


#: Colour scale of friction utilisation ``|f_t| / (mu f_n)`` from 0 (no
#: tangential load) to 1 (about to slip): matplotlib's ``RdYlGn_r``, which
#: the HTML report's contact picture uses, sampled at nine stops.
UTILISATION_STOPS: tuple[tuple[float, tuple[float, float, float]], ...] = (
    (0.000, (0.000, 0.408, 0.216)),
    (0.125, (0.178, 0.633, 0.333)),
    (0.250, (0.528, 0.797, 0.402)),
    (0.375, (0.804, 0.917, 0.515)),
    (0.500, (1.000, 0.998, 0.745)),
    (0.625, (0.995, 0.825, 0.500)),
    (0.750, (0.973, 0.547, 0.318)),
    (0.875, (0.868, 0.240, 0.177)),
    (1.000, (0.647, 0.000, 0.149)),
)


def _interpolate(stops, t: float) -> tuple[float, float, float]:
    t = min(1.0, max(0.0, float(t)))
    for (t0, c0), (t1, c1) in zip(stops, stops[1:]):
        if t <= t1:
            u = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
            return tuple(a + (b - a) * u for a, b in zip(c0, c1))  # type: ignore[return-value]
    return stops[-1][1]


def utilisation_color(u: float) -> tuple[float, float, float]:
    """Colour of a friction utilisation (clamped to [0, 1]; NaN counts as 0, inf as 1)."""
    u = float(u)
    if u != u:  # NaN: no force known
        u = 0.0
    return _interpolate(UTILISATION_STOPS, u)
