"""How far a held assembly is from letting go (issue "margins").

* **Tilt margin**: the largest angle by which the direction of gravity may
  turn, any way, before some part leaves.  The gravity directions the
  contacts hold form a convex cone; cut by the plane one unit along the
  nominal direction it is a convex polygon, found exactly by support LPs
  (``W c = -g(d)``, ``c >= 0``), and the margin is the angle to its nearest
  edge.  ``tan`` of it is the smallest sideways load, as a fraction of the
  weight, that tips the assembly.
* **Load factor** of a part: the range ``[lo, hi]`` of factors on that
  part's weight alone (others unchanged) that the contacts still hold, one
  LP each way.  A single part on rigid supports holds any factor; the range
  matters where parts lean on each other.
* **Support margin** of a part: signed distance (mm) from its centre of
  mass, projected along gravity, to the edge of the convex hull of the
  points that carry it from below (positive inside).  Reported with every
  fixture; ``--margin`` asks synthesis for a minimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import lp
from .closure import PointContact
from .friction import cone_edges
from .geometry import plane_axes
from .model import Assembly, Contact
from .tolerance import Tolerances
from .wrench import build_wrench

#: Largest tilt reported: beyond 89.9 degrees the margin is given as 90.
MAX_TILT_DEG = 90.0

#: Load factors above this count as unbounded.
LOAD_FACTOR_CAP = 1e6

#: A supporting point carries the part from below: its force direction is
#: within this angle of straight up.
SUPPORT_ANGLE_DEG = 60.0


def frictional_contacts(contacts: list[Contact], mu, edges: int = 8) -> list[Contact]:
    """Contacts with friction as one contact per cone edge (``mu`` 0: unchanged).

    Parameters
    ----------
    contacts : list of Contact
    mu : float or sequence of float
        One coefficient for all contacts or one per contact.
    edges : int
    """
    mus = [float(mu)] * len(contacts) if np.isscalar(mu) else [float(m) for m in mu]
    if not any(m > 0 for m in mus):
        return list(contacts)
    out = []
    for c, m in zip(contacts, mus):
        for d in cone_edges(c.normal, m, edges):
            out.append(Contact(c.a, c.b, c.points, d, c.kind, c.face_a, c.face_b))
    return out


def _gravity_basis(assembly: Assembly, contacts: list[Contact]):
    """``W`` and the scaled gravity wrench of unit gravity along X, Y and Z (same magnitude)."""
    gn = float(np.linalg.norm(assembly.gravity))
    wm = build_wrench(assembly, contacts)
    basis = []
    for k in range(3):
        e = np.zeros(3)
        e[k] = gn
        basis.append(build_wrench(Assembly(assembly.parts, e), []).g)
    return wm, np.column_stack(basis)


@dataclass
class TiltMargin:
    """Largest tilt of gravity the assembly takes.

    Attributes
    ----------
    degrees : float
        0 when it does not hold at all; 90 when no tilt up to 90 degrees
        lets go.
    towards : (3,) array or None
        Unit direction (perpendicular to gravity) of the weakest tilt.
    lps : int
        Number of LPs solved.
    """

    degrees: float
    towards: np.ndarray | None
    lps: int

    @property
    def tipping_load(self) -> float:
        """Smallest sideways load (fraction of the weight) that lets go."""
        return math.inf if self.degrees >= MAX_TILT_DEG else math.tan(math.radians(self.degrees))


def tilt_margin(assembly: Assembly, contacts: list[Contact], mu=0.0, *, edges: int = 8,
                backend: str | None = None) -> TiltMargin:
    """The largest tilt of the gravity direction under which every part still holds.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        Every contact, fixels included (``b == -1``).
    mu : float or sequence of float
        Friction per contact (0: frictionless).
    edges : int
        Friction cone edges.

    Returns
    -------
    TiltMargin
    """
    cts = frictional_contacts(contacts, mu, edges)
    wm, B = _gravity_basis(assembly, cts)
    d0 = assembly.gravity / np.linalg.norm(assembly.gravity)
    e1, e2 = plane_axes(d0)
    W = wm.W
    n = W.shape[1]
    T = 1e3  # |t| bound: tilts up to atan(1000) = 89.94 degrees
    lps = 0

    def support(phi: np.ndarray) -> np.ndarray | None:
        nonlocal lps
        # variables c (n), t1, t2 ; max phi . t ; W c + B(e1 t1 + e2 t2) = -B d0
        import scipy.sparse as sp

        A = sp.hstack([W, sp.csc_matrix((B @ e1)[:, None]), sp.csc_matrix((B @ e2)[:, None])]).tocsc()
        c = np.concatenate([np.zeros(n), -phi])
        lb = np.concatenate([np.zeros(n), [-T, -T]])
        ub = np.concatenate([np.full(n, np.inf), [T, T]])
        res = lp.solve(c, A_eq=A, b_eq=-B @ d0, lb=lb, ub=ub, backend=backend)
        lps += 1
        return res.x[n:] if res.ok else None

    first = support(np.array([1.0, 0.0]))
    if first is None:
        return TiltMargin(0.0, None, lps)
    # Exact polygon: refine between neighbouring support points until every
    # segment is an edge.
    dirs = [np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    pts = [first] + [support(d) for d in dirs[1:]]
    ring = list(zip(dirs, pts))
    k = 0
    while k < len(ring) and len(ring) < 400:
        (da, pa), (db, pb) = ring[k], ring[(k + 1) % len(ring)]
        seg = pb - pa
        if np.linalg.norm(seg) < 1e-9:
            k += 1
            continue
        nrm = np.array([seg[1], -seg[0]]) / np.linalg.norm(seg)
        if nrm @ (da + db) < 0:
            nrm = -nrm
        p = support(nrm)
        if p is not None and nrm @ p > nrm @ pa + 1e-7 * max(1.0, abs(nrm @ pa)):
            ring.insert(k + 1, (nrm, p))
        else:
            k += 1
    verts = np.array([p for _, p in ring])
    rel = verts - verts.mean(0)
    if np.linalg.matrix_rank(rel, tol=1e-7 * max(1.0, float(np.abs(verts).max()))) < 2:
        # Only the nominal direction (or a line of directions) is held: any
        # tilt across it lets go.
        return TiltMargin(0.0, None, lps)
    best, towards = math.inf, None
    for a, b in zip(verts, np.roll(verts, -1, axis=0)):
        seg = b - a
        L = float(np.linalg.norm(seg))
        if L < 1e-9:
            continue
        nrm = np.array([seg[1], -seg[0]]) / L
        off = float(nrm @ a)
        if off < 0:
            nrm, off = -nrm, -off
        if np.max(np.abs(a)) >= T * (1 - 1e-9) and np.max(np.abs(b)) >= T * (1 - 1e-9):
            continue  # the artificial bound
        if off < best:
            best, towards = off, nrm[0] * e1 + nrm[1] * e2
    if not math.isfinite(best):
        return TiltMargin(MAX_TILT_DEG, None, lps)
    deg = min(MAX_TILT_DEG, math.degrees(math.atan(best)))
    return TiltMargin(deg, towards, lps)


def load_factor(assembly: Assembly, contacts: list[Contact], part: int, mu=0.0, *,
                edges: int = 8, backend: str | None = None) -> tuple[float, float]:
    """Range of factors on one part's weight the contacts hold (others unchanged).

    Returns
    -------
    (lo, hi) : tuple of float
        ``hi`` is ``inf`` when any extra weight is held; ``(nan, nan)`` when
        the nominal weight is not held either.
    """
    cts = frictional_contacts(contacts, mu, edges)
    wm = build_wrench(assembly, cts)
    r0 = wm.row_of_part[part]
    gp = np.zeros_like(wm.g)
    gp[r0:r0 + 6] = wm.g[r0:r0 + 6]
    rest = wm.g - gp
    import scipy.sparse as sp

    A = sp.hstack([wm.W, sp.csc_matrix(gp[:, None])]).tocsc()
    n = wm.W.shape[1]
    lb = np.zeros(n + 1)
    ub = np.full(n + 1, np.inf)
    ub[-1] = LOAD_FACTOR_CAP  # a bounded LP: "unbounded" is read from the cap
    out = []
    for sign in (1.0, -1.0):
        c = np.zeros(n + 1)
        c[-1] = sign
        res = lp.solve(c, A_eq=A, b_eq=-rest, lb=lb, ub=ub, backend=backend)
        if not res.ok:
            return (math.nan, math.nan)
        a = float(res.x[-1])
        out.append(math.inf if a >= LOAD_FACTOR_CAP * (1 - 1e-9) else a)
    return out[0], out[1]


def support_margin(assembly: Assembly, contacts: list[Contact], part: int,
                   tol: Tolerances | None = None) -> float | None:
    """Signed distance (mm) of the centre of mass to the edge of the support polygon.

    The support polygon is the convex hull, projected along gravity, of the
    contact points on ``part`` (from fixed parts and fixels) whose force
    points within :data:`SUPPORT_ANGLE_DEG` of straight up.  Positive when
    the projected centre of mass is inside, 0 when it is on the edge (to
    round-off of the coordinates: ``Tolerances.support_edge``); ``None``
    when nothing carries the part from below.
    """
    from shapely.geometry import MultiPoint, Point

    pc = supporting_points(assembly, contacts, part)
    if not len(pc):
        return None
    up = -assembly.gravity / np.linalg.norm(assembly.gravity)
    e1, e2 = plane_axes(up)
    com = assembly.parts[part].com
    xy = np.column_stack([(pc - com) @ e1, (pc - com) @ e2])
    hull = MultiPoint([tuple(p) for p in xy]).convex_hull
    origin = Point(0.0, 0.0)
    if hull.geom_type == "Polygon":
        d = hull.exterior.distance(origin)
        d = d if hull.contains(origin) else -d
    else:
        d = -hull.distance(origin)
    # A distance at round-off of the points' coordinates is on the edge
    # (a ball on one point support: 1e-14 mm is neither inside nor outside).
    scale = max(float(np.abs(pc - com).max()), 1.0)
    return 0.0 if abs(d) <= (tol or Tolerances()).support_edge * scale else float(d)


def supporting_points(assembly: Assembly, contacts: list[Contact], part: int) -> np.ndarray:
    """Contact points carrying ``part`` from below (fixed parts and fixels only)."""
    up = -assembly.gravity / np.linalg.norm(assembly.gravity)
    cos = math.cos(math.radians(SUPPORT_ANGLE_DEG))
    pts = []
    for pc in part_point_contacts(assembly, contacts, part):
        if pc.normal @ up >= cos - 1e-12:
            pts.append(pc.point)
    return np.array(pts).reshape(-1, 3)


def part_point_contacts(assembly: Assembly, contacts: list[Contact], part: int, mu=0.0,
                        *, fixed_only: bool = True) -> list[PointContact]:
    """The point contacts acting on one part, with the force direction into it.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
    part : int
    mu : float or sequence of float
        Friction per contact.
    fixed_only : bool
        Keep only contacts with fixed parts and fixels (the part alone in
        its fixture); ``False`` keeps contacts with movable parts too.
    """
    mus = [float(mu)] * len(contacts) if np.isscalar(mu) else [float(m) for m in mu]
    out = []
    for c, m in zip(contacts, mus):
        if c.a == part:
            other, sign = c.b, 1.0
        elif c.b == part:
            other, sign = c.a, -1.0
        else:
            continue
        if fixed_only and other >= 0 and not assembly.parts[other].fixed:
            continue
        name = "fixel" if other < 0 else assembly.parts[other].label
        face = c.face_a if c.a == part else c.face_b
        for p in c.points:
            out.append(PointContact(p, sign * c.normal, m, f"{name} on {face}" if face else name))
    return out


@dataclass
class GravityMargins:
    """All gravity margins of a held assembly (for reports).

    Attributes
    ----------
    tilt : TiltMargin
    load_factor : dict
        Part index -> ``(lo, hi)``.
    support_mm : dict
        Part index -> support margin in mm (None: not carried from below).
    """

    tilt: TiltMargin
    load_factor: dict = field(default_factory=dict)
    support_mm: dict = field(default_factory=dict)

    def as_dict(self, assembly: Assembly) -> dict:
        """For JSON reports (infinities as null with a word)."""
        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)
        return {
            "tilt_deg": num(self.tilt.degrees),
            "tilt_towards": None if self.tilt.towards is None else [float(v) for v in self.tilt.towards],
            "tipping_load_fraction": num(self.tilt.tipping_load),
            "parts": {assembly.parts[p].name: {
                "load_factor_min": num(lo), "load_factor_max": num(hi),
                "load_factor_max_unbounded": None if math.isnan(hi) else bool(hi == math.inf),
                "support_margin_mm": num(self.support_mm.get(p)),
            } for p, (lo, hi) in self.load_factor.items()},
        }


def gravity_margins(assembly: Assembly, contacts: list[Contact], mu=0.0, *, edges: int = 8,
                    load_factors: bool = True, backend: str | None = None,
                    tol: Tolerances | None = None) -> GravityMargins:
    """Tilt margin, load factors (unless ``load_factors`` is False) and support margins."""
    tilt = tilt_margin(assembly, contacts, mu, edges=edges, backend=backend)
    lf = {p: (load_factor(assembly, contacts, p, mu, edges=edges, backend=backend)
              if load_factors else (math.nan, math.nan))
          for p in assembly.movable}
    sm = {p: support_margin(assembly, contacts, p, tol) for p in assembly.movable}
    return GravityMargins(tilt, lf, sm)
