"""Rotational symmetry of a part (shafts, discs, balls).

Turning a body of revolution about its own axis moves no material: with
frictionless contacts no fixture can, or needs to, stop that spin.  The
stability test and the fixel synthesis therefore leave it out.
"""

from __future__ import annotations

import numpy as np

from .model import Part


def _ring_is_circle(points: np.ndarray, centre: np.ndarray, axis: np.ndarray, rel: float) -> bool:
    d = points - centre
    radial = d - np.outer(d @ axis, axis)
    r = np.linalg.norm(radial, axis=1)
    return bool(len(r) >= 6 and r.max() - r.min() <= rel * max(r.max(), 1e-12))


def symmetry_axes(part: Part, rel: float = 1e-3) -> np.ndarray | None:
    """Orthonormal axes through the centre of mass that the part is symmetric about.

    A ball (only spherical faces centred on the centre of mass) gives all
    three axes, a body of revolution its one axis (see
    :func:`symmetry_axis`), anything else None.

    Returns
    -------
    (k, 3) array or None
    """
    if part.curved_faces and not part.planar_faces and all(
        cf.kind == "sphere" and cf.center is not None
        and np.linalg.norm(cf.center - part.com) <= rel * max(part.size, 1e-12)
        for cf in part.curved_faces
    ):
        return np.eye(3)
    axis = symmetry_axis(part, rel)
    return None if axis is None else axis[None, :]


def symmetry_axis(part: Part, rel: float = 1e-3) -> np.ndarray | None:
    """Unit axis through the centre of mass about which the part is symmetric.

    A part is a body of revolution here when all its curved faces are
    cylinders or cones on one common axis through the centre of mass (or
    spheres centred on it), and every planar face is perpendicular to that
    axis with circular boundaries centred on it.

    Parameters
    ----------
    part : Part
    rel : float
        Relative tolerance on radii and directions.

    Returns
    -------
    (3,) array or None
    """
    if not part.curved_faces:
        return None
    axis = None
    for cf in part.curved_faces:
        if cf.kind in ("cylinder", "cone") and cf.axis_dir is not None:
            if axis is None:
                axis = cf.axis_dir
            if abs(abs(float(cf.axis_dir @ axis)) - 1.0) > rel:
                return None
            d = part.com - cf.axis_point
            if np.linalg.norm(d - (d @ axis) * axis) > rel * max(part.size, 1e-12):
                return None
        elif cf.kind != "sphere" or cf.center is None:
            return None
    if axis is None:
        return None  # spheres only: no single axis (not treated)
    for cf in part.curved_faces:
        if cf.kind == "sphere":
            d = cf.center - part.com
            if np.linalg.norm(d - (d @ axis) * axis) > rel * max(part.size, 1e-12):
                return None
    for f in part.planar_faces:
        if abs(abs(float(f.normal @ axis)) - 1.0) > rel:
            return None
        for ring in [f.outer, *f.holes]:
            if not _ring_is_circle(f.to_global(ring), part.com, axis, 5e-3):
                return None
    return axis / np.linalg.norm(axis)
