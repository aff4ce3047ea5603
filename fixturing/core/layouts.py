"""Enumeration of fixture layout candidates (Hirai, Hisa & Iwata; seed 001).

A *layout* is a set of contact pairs (workpiece element, fixture element).
Each pair ``i`` has a range ``D_i`` of configurations; its *possible
reaction force set* ``P_i`` is the union over ``D_i`` of its friction
cones, approximated as in the paper by subdividing ``D_i`` (ten pieces)
and taking the convex sum of the cones at each piece's ends.  Here the
union of the pieces is replaced by their convex sum too: one polyhedral
cone per pair, spanned by every sampled cone edge.  That is exact when the
union is convex (the paper finds so for its edge ``e3``) and otherwise a
superset, which keeps the test a necessary condition.

The necessary condition for force closure of a layout is ``sum_i P_i =
R^d`` (``d`` = 3 for planar, 6 for spatial parts): rank ``d`` and a strictly
positive zero combination (:func:`fixturing.core.closure.positive_span_margin`).
A breadth-first search over the subset tree (a node's children add one
pair of higher index) reuses each node's span vectors for its children
(the convex sum of the parent's set and the new pair's) and does not
expand a node that satisfies the condition.  With ``prune_supersets`` it
also skips any node containing a layout already found, so that exactly the
minimal layouts are reported.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .closure import MARGIN_TOL, RANK_TOL, positive_span_margin


@dataclass
class ContactPair:
    """One (workpiece element, fixture element) pair.

    Attributes
    ----------
    name : str
        E.g. ``(e3, P)``.
    samples : list of (d, k) arrays
        For each sampled configuration, the span vectors of its reaction
        cone (columns).
    """

    name: str
    samples: list[np.ndarray]

    @property
    def span(self) -> np.ndarray:
        """Span vectors of the possible reaction force set (convex sum of the samples)."""
        return np.hstack(self.samples)


@dataclass
class LayoutSearch:
    """Outcome of the breadth-first search.

    Attributes
    ----------
    layouts : list of tuple of int
        Layouts that satisfy the necessary condition, in the order found.
    checked : int
        Nodes whose condition was tested (the empty root not counted).
    tree_size : int
        ``2 ** n`` nodes of the full tree (root included).
    seconds : float
    """

    layouts: list[tuple[int, ...]]
    checked: int
    tree_size: int
    seconds: float
    skipped_supersets: int = 0


def spans_space(G: np.ndarray, backend: str | None = None) -> bool:
    """True if the columns of ``G`` positively span ``R^(rows)``."""
    d = G.shape[0]
    if G.shape[1] <= d:
        return False
    s = np.linalg.svd(G, compute_uv=False)
    if int(np.sum(s > RANK_TOL * max(float(s.max()), 1.0))) < d:
        return False
    return positive_span_margin(G, backend) > MARGIN_TOL


def search_layouts(pairs: list[ContactPair], *, max_elements: int | None = None,
                   prune_supersets: bool = True, backend: str | None = None) -> LayoutSearch:
    """Breadth-first search for layouts whose possible reaction set is all of R^d.

    Parameters
    ----------
    pairs : list of ContactPair
    max_elements : int, optional
        Largest layout size explored.
    prune_supersets : bool
        Also skip nodes that contain a layout found earlier (in another
        branch); ``False`` prunes only the descendants of a found node, as
        the paper states.

    Returns
    -------
    LayoutSearch
    """
    t0 = time.perf_counter()
    n = len(pairs)
    spans = [p.span for p in pairs]
    d = spans[0].shape[0] if spans else 0
    found: list[tuple[int, ...]] = []
    found_sets: list[frozenset] = []
    checked = skipped = 0
    queue: deque = deque([((), np.zeros((d, 0)))])
    while queue:
        node, G = queue.popleft()
        start = node[-1] + 1 if node else 0
        for j in range(start, n):
            child = node + (j,)
            if prune_supersets and found_sets:
                cs = frozenset(child)
                if any(f <= cs for f in found_sets):
                    skipped += 1
                    continue
            Gc = np.hstack([G, spans[j]])  # the parent's set plus the new pair's
            checked += 1
            if spans_space(Gc, backend):
                found.append(child)
                found_sets.append(frozenset(child))
            elif max_elements is None or len(child) < max_elements:
                queue.append((child, Gc))
    return LayoutSearch(found, checked, 2 ** n, time.perf_counter() - t0, skipped)


def brute_force_layouts(pairs: list[ContactPair], max_elements: int | None = None,
                        backend: str | None = None) -> list[tuple[int, ...]]:
    """Every minimal layout satisfying the condition, by testing all subsets (for tests)."""
    import itertools

    n = len(pairs)
    spans = [p.span for p in pairs]
    ok: list[frozenset] = []
    top = n if max_elements is None else min(n, max_elements)
    for k in range(1, top + 1):
        for combo in itertools.combinations(range(n), k):
            cs = frozenset(combo)
            if any(f <= cs for f in ok):
                continue
            if spans_space(np.hstack([spans[i] for i in combo]), backend):
                ok.append(cs)
    return [tuple(sorted(s)) for s in ok]


# --------------------------------------------------------------------- planar elements


def planar_wrench(point, direction) -> np.ndarray:
    """Planar wrench ``(fx, fy, x fy - y fx)`` of a force along ``direction`` at ``point``."""
    x, y = point
    fx, fy = direction
    return np.array([fx, fy, x * fy - y * fx], dtype=float)


def planar_point_cone(point, normal, mu: float) -> np.ndarray:
    """Span vectors ``d_n +- mu d_t`` of a point contact (seed 001's ``F_i(q)``)."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    t = np.array([-n[1], n[0]])
    dn, dt = planar_wrench(point, n), planar_wrench(point, t)
    if mu <= 0:
        return dn[:, None]
    return np.column_stack([dn + mu * dt, dn - mu * dt])


def subdivided_pair(name: str, configs, cone, pieces: int = 10) -> ContactPair:
    """A pair whose range is sampled at the ends of ``pieces`` equal pieces.

    Parameters
    ----------
    configs : callable
        ``q in [0, 1] -> (point, normal)``.
    cone : callable
        ``(point, normal) -> (d, k)`` span vectors.
    """
    qs = np.linspace(0.0, 1.0, pieces + 1)
    return ContactPair(name, [cone(*configs(q)) for q in qs])


@dataclass
class PlanarWorkpiece:
    """Seed 001's planar example as far as its text defines it."""

    pairs: list[ContactPair]
    assumptions: list[str] = field(default_factory=list)


def seed001_workpiece(mu: float = 0.2, pieces: int = 10) -> PlanarWorkpiece:
    """The numerical example of Hirai, Hisa & Iwata, with the figure rebuilt.

    The text gives: x along ``e1``, y along ``e6``, ``v1`` at the origin,
    ``e3 = [9 - q, 5]`` for ``q`` in ``[0, 3]`` with outward normal
    ``(0, 1)``, edges ``e1..e6``, a circular curve ``c`` and a parabolic
    curve ``p`` held by point fixtures, convex vertices ``v1, v2, v3, v5``
    held by line fixtures, a concave vertex ``v4`` held by a point fixture
    (13 pairs), ten pieces per range, and the wrench ``[n ; x x n]``.
    Everything else is assumed (see ``assumptions``).
    """
    assumptions = [
        "boundary (counter-clockwise): v1 (0,0) -e1- v2 (12,0) -e2- (12,2) -c- (9,5) -e3- "
        "v3 (6,5) -e4- v4 (6,3) -e5- (3,3) -p- v5 (0,6) -e6- v1",
        "c: quarter circle about (9,2), radius 3, tangent to e2 and e3 (no vertex there)",
        "p: y = 3 + (3 - x)^2 / 3 from x = 3 to 0, tangent to e5",
        f"coefficient of friction mu = {mu} at every contact (the paper gives none)",
        "wrench columns use the outward normal as in the paper's d3 (negating all columns "
        "does not change which sets span the plane's wrench space)",
        "a line fixture on a convex vertex: the line's normal ranges over the vertex's "
        "normal cone (between the two edges' normals); a point fixture in the concave "
        "vertex v4 touches both adjacent edges",
        "each pair's union of piece cones is replaced by their convex sum (one cone per pair)",
    ]

    def seg(a, b, n):
        a, b = np.asarray(a, float), np.asarray(b, float)
        return lambda q: (a + q * (b - a), np.asarray(n, float))

    def arc(q):
        th = q * np.pi / 2  # from (12,2) to (9,5)
        return (np.array([9 + 3 * np.cos(th), 2 + 3 * np.sin(th)]),
                np.array([np.cos(th), np.sin(th)]))

    def para(q):
        x = 3.0 * (1 - q)
        y = 3 + (3 - x) ** 2 / 3
        slope = -2 * (3 - x) / 3
        n = np.array([-slope, 1.0])
        return np.array([x, y]), n / np.linalg.norm(n)

    point = lambda p, n: planar_point_cone(p, n, mu)  # noqa: E731

    def vertex_line(p, n_a, n_b):
        a0 = np.arctan2(n_a[1], n_a[0])
        a1 = np.arctan2(n_b[1], n_b[0])
        if a1 < a0:
            a1 += 2 * np.pi
        return lambda q: (np.asarray(p, float),
                          np.array([np.cos(a0 + q * (a1 - a0)), np.sin(a0 + q * (a1 - a0))]))

    pairs = [
        subdivided_pair("(e1, P)", seg((0, 0), (12, 0), (0, -1)), point, pieces),
        subdivided_pair("(e2, P)", seg((12, 0), (12, 2), (1, 0)), point, pieces),
        subdivided_pair("(e3, P)", seg((9, 5), (6, 5), (0, 1)), point, pieces),
        subdivided_pair("(e4, P)", seg((6, 5), (6, 3), (-1, 0)), point, pieces),
        subdivided_pair("(e5, P)", seg((6, 3), (3, 3), (0, 1)), point, pieces),
        subdivided_pair("(e6, P)", seg((0, 6), (0, 0), (-1, 0)), point, pieces),
        subdivided_pair("(c, P)", arc, point, pieces),
        subdivided_pair("(p, P)", para, point, pieces),
        subdivided_pair("(v1, L)", vertex_line((0, 0), (-1, 0), (0, -1)), point, pieces),
        subdivided_pair("(v2, L)", vertex_line((12, 0), (0, -1), (1, 0)), point, pieces),
        subdivided_pair("(v3, L)", vertex_line((6, 5), (0, 1), (-1, 0)), point, pieces),
        subdivided_pair("(v5, L)", vertex_line((0, 6), para(1.0)[1], (-1, 0)), point, pieces),
        ContactPair("(v4, P)", [np.hstack([point((6, 3), (-1, 0)), point((6, 3), (0, 1))])]),
    ]
    return PlanarWorkpiece(pairs, assumptions)


# --------------------------------------------------------------------- spatial parts


@dataclass
class SpatialPair:
    """A contact pair of a 3-D part: a point fixel on a convex region, or a plane on it.

    Attributes
    ----------
    name : str
        ``Face3 (point)`` or ``Face3 (plane)``.
    element : str
        ``point`` or ``plane``.
    points : (k, 3) array
        The region's corners (a point fixel may go anywhere in their hull; a
        plane element touches all of them).
    normal : (3,) array
        Force direction into the part.
    """

    name: str
    element: str
    points: np.ndarray
    normal: np.ndarray


def spatial_pairs(regions, elements=("point",)) -> list[SpatialPair]:
    """Contact pairs of the candidate regions of one part."""
    out = []
    for reg in regions:
        corners = np.array([reg.point(s, t) for s, t in reg.polygon])
        for el in elements:
            if el in ("point", "plane"):
                out.append(SpatialPair(f"{reg.face} ({el})", el, corners, np.asarray(reg.normal, float)))
    return out


def _pair_columns(pts: np.ndarray, normal: np.ndarray, mu: float, com, L: float, edges: int) -> np.ndarray:
    from .closure import PointContact, contact_wrenches

    pcs = [PointContact(p, normal, mu) for p in pts]
    return contact_wrenches(pcs, com, L, edges=edges).G


def spatial_contact_pairs(pairs: list[SpatialPair], com, L: float, mu: float = 0.0,
                          edges: int = 8) -> list[ContactPair]:
    """Possible reaction sets of the pairs: cones at the region corners.

    A point fixel's wrench is linear in its position, so the union of its
    cones over a convex region is spanned by the cones at the corners
    (exact without friction).
    """
    return [ContactPair(p.name, [_pair_columns(p.points, p.normal, mu, com, L, edges)]) for p in pairs]


@dataclass
class RankedLayout:
    """A layout checked for real closure, with its best placement found."""

    pairs: tuple[int, ...]
    names: list[str]
    closed: bool
    epsilon: float
    points: list[np.ndarray]


def realise(layout: tuple[int, ...], pairs: list[SpatialPair], base: np.ndarray, com, L: float,
            mu: float = 0.0, edges: int = 8, sweeps: int = 2, restarts: int = 12) -> RankedLayout:
    """Pick one position per point pair (corners and centre) maximising epsilon L1.

    ``base``: wrench columns of the part's existing contacts with fixed
    parts.  Coordinate ascent from the centres and from ``restarts`` random
    corner choices: each point pair in turn tries its candidates with the
    others fixed; plane pairs touch all their corners.  A layout whose best
    placement has epsilon 0 is reported as not in closure (the search is a
    heuristic: a placement it misses may exist).
    """
    from .closure import ContactWrenches
    from .quality import epsilon_l1

    def cols(i, choice):
        p = pairs[i]
        pts = p.points if p.element == "plane" else p.points.mean(0)[None] if choice is None \
            else choice[None]
        return _pair_columns(pts, p.normal, mu, com, L, edges)

    cands = {i: [pairs[i].points.mean(0)] + list(pairs[i].points)
             for i in layout if pairs[i].element == "point"}
    choice = {i: cands[i][0] for i in cands}

    def score(ch) -> float:
        G = np.hstack([base] + [cols(i, ch.get(i)) for i in layout])
        cw = ContactWrenches(G, np.arange(G.shape[1]), np.asarray(com, float), L, G.shape[1])
        return epsilon_l1(cw, limit=False).value  # a number to compare, whatever the size

    rng = np.random.default_rng(0)
    starts = [choice] + [{i: cands[i][int(rng.integers(len(cands[i])))] for i in cands}
                         for _ in range(restarts if cands else 0)]
    best, best_choice = -1.0, choice
    for start in starts:
        ch, val = start, score(start)
        for _ in range(sweeps):
            improved = False
            for i in cands:
                for c in cands[i]:
                    trial = dict(ch)
                    trial[i] = c
                    v = score(trial)
                    if v > val + 1e-12:
                        val, ch, improved = v, trial, True
            if not improved:
                break
        if val > best:
            best, best_choice = val, ch
    choice = best_choice
    pts = [pairs[i].points if pairs[i].element == "plane" else choice[i][None] for i in layout]
    return RankedLayout(layout, [pairs[i].name for i in layout], bool(best > 0), float(best), pts)
