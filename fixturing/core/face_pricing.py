"""Column generation over faces: the gravity fixel LP of a large frictionless model.

Building the candidate regions of every face costs more than the analysis
on a tall tower (shapely work per face), yet the fixel LP loads few of
them.  The LP's duals prove which faces cannot help:

* A region's columns form the cone ``{c (1, s, t): (s, t) in the region}``
  (with its tie-break variables).  With ``y`` the duals of the equality
  rows, the reduced cost of a unit force at ``r`` is at least
  ``1 - y . a(r)`` (the tie-break costs are ``>= 0``), ``a(r)`` the scaled
  wrench of a unit normal force at ``r``, which is affine in ``r``.  Every
  region of a face lies in the face's outer polygon shrunk by the margin
  and tip radius the regions are shrunk by (:func:`shrunk_hull`), so its
  reduced costs are at least the lowest over that polygon's vertices.
* The master LP has the regions of the faces built so far (in the split
  tie-break form), every contact and curved-face sample, and for every
  face not built one column per vertex of its shrunk hull, of cost 1: a
  relaxation of the full LP (a force anywhere in the hull at no more than
  its cost in a region).  Its duals therefore price every face left out at
  ``>= -eps`` (checked, :func:`face_prices`).
* The faces whose vertex columns carry force are built.  When the LP over
  the built regions alone (split form, simplex) reaches the master's
  optimum, a lower bound of the full LP's, it is optimal for the LP over
  every face's regions; it is tried once the vertex columns carry at most
  :data:`TRY_SHARE` of the force.

If the loop does not end within :data:`MAX_ROUNDS` rounds, every face is
built and the LP solved as without pricing.  Only frictionless one-case
gravity LPs of models with at least :data:`PRICING_MIN_FACES` planar faces
on movable parts are solved this way (:func:`pricing_applies`), so smaller
models keep their answers bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from shapely.geometry import Polygon

from . import lp
from .fixels import SynthesisSettings
from .geometry import hull_2d
from .model import Assembly
from .regions import CandidateSet, _ccw
from .tolerance import Tolerances

#: Planar faces of movable parts from which the gravity fixel LP of a
#: frictionless model is solved by pricing faces.
PRICING_MIN_FACES = 2000

#: Rounds of the master LP before every face is built instead.
MAX_ROUNDS = 8

#: The LP over the built regions alone is tried when the faces not built
#: carry at most this share of the master's fixel force (a degenerate
#: master often reaches its optimum with some force there).
TRY_SHARE = 0.1


@dataclass
class PricingReport:
    """What the column generation did (for the solve record and the message).

    Attributes
    ----------
    faces : int
        Open planar faces (not forbidden, allowed approach) of the lazy set.
    built : int
        Of those, faces whose regions were built.
    rounds : int
        Master LP solves.
    converged : bool
        True when the LP over the built regions reached the master's optimum.
    reason : str
        Why the loop gave up (empty when converged).
    duals : ndarray or None
        The last master's equality-row duals.
    prices : dict
        ``(part, face name)`` to the lowest vertex price (``1 - y . a(v)``)
        of each face left unbuilt, at the last master's duals.
    iterations, seconds : int, float
        Simplex iterations and wall seconds of all the loop's LPs.
    master_objective : float
        The last master's optimum (a lower bound of the full LP's).
    empty : int
        Faces whose shrunk hull is empty (they can have no region).
    """

    faces: int = 0
    built: int = 0
    rounds: int = 0
    converged: bool = False
    reason: str = ""
    duals: np.ndarray | None = None
    prices: dict = field(default_factory=dict)
    iterations: int = 0
    seconds: float = 0.0
    master_objective: float = float("nan")
    empty: int = 0

    def note(self) -> str:
        """One phrase for the synthesis message."""
        small = f", {self.empty} of them too small for any region" if self.empty else ""
        return (f"regions on {self.built} of {self.faces} faces; the others priced out by the "
                f"LP's duals{small}")


def pricing_applies(assembly: Assembly, mode: str, fewest: bool, form: str, elements, margin: float,
                    loads, backend, open_faces: int) -> bool:
    """True when a fixture's candidate regions may be built lazily and the fixel LP priced.

    Gravity mode alone (one load case: no margin, no process loads), the
    total-force LP (not fewest), the parametric form, point fixels, no
    friction anywhere (parts and fixels), HiGHS through highspy (row
    duals), and at least :data:`PRICING_MIN_FACES` planar faces of
    movable parts (``open_faces``).

    Parameters
    ----------
    assembly : Assembly
    mode, fewest, form, elements, margin, loads
        The fixture's synthesis settings (``SynthesisSettings`` fields).
    backend : str or None
        LP backend.
    open_faces : int
        Planar faces of the movable parts.

    Returns
    -------
    bool
    """
    return (mode == "gravity" and not fewest and form == "parametric"
            and tuple(elements) == ("point",) and margin == 0 and not loads
            and assembly.frictionless and assembly.friction.fixel_mu == 0
            and open_faces >= PRICING_MIN_FACES
            and lp.resolve_backend(backend) == "highspy" and lp.highspy is not None)


def _face_columns(prob, hulls: list):
    """Per-vertex columns of the faces' shrunk hulls, for the master and for pricing.

    ``hulls`` lists ``(k, part, points (v, 3), normal into the part)``.
    Returns ``rows (m, 6)`` (equality rows of each vertex's part), ``cols
    (m, 6)`` (scaled wrench of a unit normal force at the vertex), ``owner
    (m,)`` (the ``k`` of each vertex, in runs) and ``starts`` (first vertex
    of each run), over the faces whose part has rows.
    """
    wm = prob.wm
    hulls = [h for h in hulls if h[1] in wm.row_of_part]
    if not hulls:
        return np.zeros((0, 6), int), np.zeros((0, 6)), np.zeros(0, int), np.zeros(0, int)
    counts = np.array([len(h[2]) for h in hulls])
    v = np.vstack([h[2] for h in hulls])
    n = np.repeat(np.array([h[3] for h in hulls]), counts, axis=0)
    com = np.repeat(np.array([prob.assembly.parts[h[1]].com for h in hulls]), counts, axis=0)
    r0 = np.repeat(np.array([wm.row_of_part[h[1]] for h in hulls]), counts)
    rows = r0[:, None] + np.arange(6)
    cols = np.hstack([n, np.cross(v - com, n) / prob.L])
    if wm.row_scale is not None:
        cols = cols * wm.row_scale[rows]
    owner = np.repeat(np.array([h[0] for h in hulls]), counts)
    starts = np.r_[0, np.cumsum(counts)[:-1]]
    return rows, cols, owner, starts


def face_prices(y: np.ndarray, data) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``1 - y . a(v)`` over each face's outer-polygon vertices.

    Parameters
    ----------
    y : (m_eq,) array
        Equality-row duals of the master LP.
    data : tuple
        From :func:`_face_columns`.

    Returns
    -------
    faces : (f,) int array
        Indices of the faces priced.
    prices : (f,) array
    """
    rows, cols, owner, starts = data
    if not len(owner):
        return np.zeros(0, int), np.zeros(0)
    price = 1.0 - np.einsum("ij,ij->i", y[rows], cols)
    return owner[starts], np.minimum.reduceat(price, starts)


def _shrink_distance(area: np.ndarray, settings) -> np.ndarray:
    """The regions' shrink distance for faces of these areas, by a hair less."""
    return ((settings.tip_radius + settings.margin * np.sqrt(np.maximum(area, 0.0)))
            * (1.0 - Tolerances.hull_shrink_slack))


def _move_edges_in(rings: np.ndarray, shrink: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex counter-clockwise rings ``(f, k, 2)`` with every edge moved in by ``shrink (f,)``.

    Returns the new rings and, per ring, whether every edge kept its
    direction (else an edge vanished and the result is not the shrunk ring).
    """
    e = np.roll(rings, -1, axis=1) - rings
    length = np.sqrt(e[..., 0] ** 2 + e[..., 1] ** 2)
    t = e / np.where(length > 0, length, 1.0)[..., None]
    nrm = np.stack((t[..., 1], -t[..., 0]), axis=-1)  # outward
    b = np.einsum("fkj,fkj->fk", nrm, rings) - shrink[:, None]
    # Vertex k is where the moved lines of edges k - 1 and k meet.
    n0, b0 = np.roll(nrm, 1, axis=1), np.roll(b, 1, axis=1)
    det = n0[..., 0] * nrm[..., 1] - n0[..., 1] * nrm[..., 0]
    ok = np.all(det > 1e-12, axis=1) & np.all(length > 0, axis=1)
    det = np.where(det > 1e-12, det, 1.0)
    pts = np.stack(((b0 * nrm[..., 1] - b * n0[..., 1]) / det, (n0[..., 0] * b - nrm[..., 0] * b0) / det),
                   axis=-1)
    kept = np.einsum("fkj,fkj->fk", np.roll(pts, -1, axis=1) - pts, t) > 0
    return pts, ok & np.all(kept, axis=1)


def shrunk_hull(face, settings) -> np.ndarray | None:
    """Plane points of a convex polygon that contains every region of a face (None: no region).

    The face's regions are convex pieces of its open area shrunk (mitre
    joins) by ``tip_radius + margin * sqrt(face area)``
    (:func:`fixturing.core.regions._face_regions`); the open area lies in
    the convex hull of the face's outer boundary, so the regions lie in
    that hull shrunk by the same distance: its edges moved inwards
    (computed here by a hair less).  Where an edge would vanish, shapely
    shrinks the hull.  The mitre shrink of the open area removes at least
    what a round one does (GEOS clips a mitre longer than its limit rather
    than bevelling it, so even at a reflex corner as sharp as a slit no
    point within the shrink distance of the hull's edges stays; tested in
    ``tests/core/test_face_pricing_cases.py``).

    Parameters
    ----------
    face : PlanarFace
    settings : RegionSettings

    Returns
    -------
    (k, 2) array or None
        Counter-clockwise vertices in the face's plane coordinates.
    """
    return shrunk_hulls([face], settings)[0]


def shrunk_hulls(faces: list, settings) -> list[np.ndarray | None]:
    """:func:`shrunk_hull` of many faces, the convex faces without holes in one vector pass.

    Parameters
    ----------
    faces : list of PlanarFace
    settings : RegionSettings

    Returns
    -------
    list of (k, 2) array or None
        Per face, as :func:`shrunk_hull`.
    """
    out: list[np.ndarray | None] = [None] * len(faces)
    by_count: dict[int, list[int]] = {}
    for k, f in enumerate(faces):
        by_count.setdefault(len(f.outer) if not f.holes else -1, []).append(k)
    rest = by_count.pop(-1, [])
    for count, ks in by_count.items():
        rings = np.array([faces[k].outer for k in ks], dtype=float)
        e = np.roll(rings, -1, axis=1) - rings
        turn = e[..., 0] * np.roll(e[..., 1], -1, axis=1) - e[..., 1] * np.roll(e[..., 0], -1, axis=1)
        scale = np.max(np.abs(e), axis=(1, 2)) ** 2
        ccw = np.all(turn > 1e-12 * scale[:, None], axis=1)
        cw = np.all(turn < -1e-12 * scale[:, None], axis=1)
        rings[cw] = rings[cw][:, ::-1]
        x, y = rings[..., 0], rings[..., 1]
        area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
        pts, ok = _move_edges_in(rings, _shrink_distance(area, settings))
        for j, k in enumerate(ks):
            if (ccw[j] or cw[j]) and ok[j] and count >= 3:
                out[k] = pts[j]
            else:
                rest.append(k)
    for k in rest:
        out[k] = _shrunk_hull_one(faces[k], settings)
    return out


def _ring_area(ring: np.ndarray) -> float:
    """Area enclosed by a closed ring of plane points (shoelace)."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


def _shrunk_hull_one(face, settings) -> np.ndarray | None:
    """:func:`shrunk_hull` of one face of any shape."""
    ring = face.outer[hull_2d(face.outer)]
    if len(ring) < 3:
        return None
    area = _ring_area(face.outer) - sum(_ring_area(h) for h in face.holes)
    shrink = float(_shrink_distance(np.array([area]), settings)[0])
    if shrink <= 0:
        return ring
    pts, ok = _move_edges_in(ring[None], np.array([shrink]))
    if ok[0]:
        return pts[0]
    poly = Polygon(ring).buffer(-shrink, join_style=2)
    if poly.is_empty or poly.geom_type != "Polygon" or poly.area <= 0:
        return None
    return _ccw(poly)[1]


def _master(prob, g: np.ndarray, settings: SynthesisSettings, backend, data, keep: np.ndarray):
    """Solve the master LP: ``prob``'s built regions, and the relaxed faces as vertex columns.

    The built regions are in the split tie-break form; each vertex ``v``
    of a face not built (``data`` from :func:`_face_columns`, vertices with
    ``keep``) is a column ``a(v)`` of cost 1: a force anywhere in the
    face's shrunk hull, at the cost of 1 per unit, no more than at the
    same point of any region of that face.  Returns ``(res, base, nr,
    n_eq, vertex_force)``: ``res.x`` is the split form's point,
    ``vertex_force`` the vertex columns' values (of the kept vertices).
    """
    from .fixel_lp import _case_problem, _split_form

    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = _case_problem(prob, g, settings, False)
    c2, Ae2, Au2, bu2, d = _split_form(c, A_eq, A_ub, b_ub, base, nr)
    rows, cols = data[0][keep], data[1][keep]
    m = len(rows)
    V = sp.csc_matrix((cols.ravel(), (rows.ravel(), np.repeat(np.arange(m), 6))), shape=(Ae2.shape[0], m))
    n2 = len(c2)
    res = lp.solve(np.r_[c2, np.ones(m)], A_eq=sp.hstack([Ae2, V], format="csc"), b_eq=-g,
                   A_ub=sp.hstack([Au2, sp.csc_matrix((Au2.shape[0], m))], format="csc"), b_ub=bu2,
                   backend=backend)
    vertex_force = res.x[n2:] if res.x is not None else np.zeros(m)
    return res, base, nr, Ae2.shape[0], vertex_force


def _restricted(prob, g: np.ndarray, settings: SynthesisSettings, backend):
    """The fixel LP over ``prob``'s (built) regions, in the split form by the simplex."""
    from .fixel_lp import _case_problem, _solve_split

    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = _case_problem(prob, g, settings, False)
    return _solve_split(c, A_eq, g, A_ub, b_ub, base, nr, backend, interior=False), base, nr, sbase, ns


def solve_by_pricing(problem, settings: SynthesisSettings, g: np.ndarray):
    """The one-case gravity fixel LP by column generation over the lazy faces.

    Each round solves the master (:func:`_master`: the regions built so
    far, and the vertices of the shrunk hull of every face not built as
    columns of cost 1), checks that its duals price every face left out at
    ``>= -Tolerances.reduced_cost``, and builds the faces whose vertex
    columns carry force.  Once those carry at most :data:`TRY_SHARE` of the
    force, the LP over the built regions alone is solved; when it reaches
    the master's optimum it is the answer, optimal for the LP over every
    face's regions.

    Parameters
    ----------
    problem : FixelProblem
        Its candidate set is lazy (``candidates.lazy``); its regions grow
        in place as faces are built.
    settings : SynthesisSettings
    g : ndarray
        The scaled gravity wrench.

    Returns
    -------
    (prob, (res, base, nr, sbase, ns), report) or None
        The fixel LP's problem over the built regions and its optimal
        answer, or None when the loop gave up: the caller then builds every
        face (``report.reason`` says why).
    """
    from .fixel_lp import _Problem

    cand: CandidateSet = problem.candidates
    tol = problem.tol
    report = PricingReport(faces=cand.lazy.faces)
    problem.pricing = report
    pending = cand.pending
    keys = [(i, f.name) for i, f in pending]
    # A face whose shrunk hull is empty has no region: it needs no building.
    hulls = []
    for k, ((i, f), st) in enumerate(zip(pending, shrunk_hulls([f for _, f in pending], cand.lazy.settings))):
        if st is not None:
            hulls.append((k, i, f.to_global(st), -f.normal))
    report.empty = len(pending) - len(hulls)
    data = None
    while True:
        left = {(i, f.name) for i, f in cand.pending}
        prob = _Problem(problem.assembly, problem.contacts, cand, [], settings.grid_spacing)
        if data is None:
            data = _face_columns(prob, hulls)  # the same rows and scales in each round
        keep = np.array([keys[k] in left for k in data[2]], dtype=bool)
        res, base, nr, n_eq, vforce = _master(prob, g, settings, problem.backend, data, keep)
        report.rounds += 1
        report.iterations += res.iterations
        report.seconds += res.seconds
        if not res.ok or res.row_duals is None:
            report.reason = f"the relaxed master LP ended with status {res.status}"
            break
        owner = data[2][keep]
        force = res.x[base:base + nr]
        top = max(float(force.max(initial=0.0)), float(vforce.max(initial=0.0)), 1e-300)
        used = {keys[k] for k in np.unique(owner[vforce > tol.fixel_force * top])}
        y = res.row_duals[:n_eq]
        report.duals = y
        idx, prices = face_prices(y, data)
        report.prices = {keys[k]: float(p) for k, p in zip(idx, prices) if keys[k] in left}
        low = min(report.prices.values(), default=0.0)
        if low < -tol.reduced_cost:
            report.reason = f"a face not built priced {low:.3g} at the master's duals"
            break
        share = float(vforce.sum()) / max(float(force.sum() + vforce.sum()), 1e-300)
        if share <= TRY_SHARE:
            # The LP over the built regions alone: when it reaches the master's
            # optimum (a lower bound of the full LP's), it is optimal.
            final = _restricted(prob, g, settings, problem.backend)
            fres = final[0]
            report.iterations += fres.iterations
            report.seconds += fres.seconds
            report.built = cand.lazy.built
            report.master_objective = float(res.objective)
            if not fres.ok and not used:
                report.reason = f"the LP over the built regions ended with status {fres.status}"
                break
            if fres.ok and fres.objective <= res.objective + tol.reduced_cost * max(1.0, abs(res.objective)):
                report.converged = True
                fres.size["method"] = f"{fres.size.get('method')}, {report.note()}"
                fres.size.update({"pricing_rounds": report.rounds, "faces_built": report.built,
                                  "faces_open": report.faces, "pricing_iterations": report.iterations,
                                  "pricing_seconds": report.seconds, "lowest_face_price": low,
                                  "master_objective": report.master_objective})
                return prob, final, report
        if not used:
            report.reason = (f"the LP over the built regions did not reach the relaxed master's optimum "
                             f"({res.objective:.9g}) with no relaxed region carrying force")
            break
        if report.rounds >= MAX_ROUNDS:
            report.reason = f"relaxed face regions still carried force after {MAX_ROUNDS} rounds"
            break
        cand.build_faces(used)
    report.built = cand.lazy.built
    return None
