"""Line and plane fixture elements (Hirai, Hisa & Iwata; seed 001).

Besides point fixels a fixture may use

* a **line element**: the edge of a locator bar pressed against a planar
  face (a chord of a candidate region), or a **V-block** against a
  cylindrical face (two contact lines along the cylinder, 45 degrees either
  side of the block's bisector);
* a **plane element**: a support plate against a planar face (it touches
  the whole candidate region), or **three coplanar pins** (the largest
  triangle of the region's corners).

Each contact pair (workpiece face, fixture element) has a range ``D_i`` of
configurations, computed from the B-rep data of the face: the chord's offset
across the region for a bar (one range per direction of the region's
edges), the bisector angle over the open arc of the cylinder for a V-block,
and a single configuration for a plate or pin triangle.  The range is cut
into ``pieces`` (seed 001: ten) equal pieces; the cone at a configuration is
spanned by the cones (friction cones at the element's coefficient) at the
extreme points of its contact set (a wrench is linear in the point, so
interior points add nothing), and the pair's *possible reaction set* is the
convex sum of the cones at the piece ends (:func:`reaction_set`), as the
seed simplifies the union of its ten piece cones into one.

Synthesis (:func:`synthesize_elements`) first solves the LP over those
convex sums (the seed's necessary condition: when it fails, no fixture of
these elements exists), then a mixed-integer program that picks, for every
pair it uses, exactly one of the configurations at the piece ends, so that
every element is a real bar, block or plate; at most one element (or point
fixel) per candidate region.  Load cases are solved in sequence (seed 000):
the elements of one case are kept, free to use, for the next.  The fixture
is verified independently with every element as fixed point contacts
(:mod:`fixturing.core.verification`), and each element's points are checked
to lie on their face, inside their region and outside every other part.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from . import budget, fixel_lp, lp
from .errors import InputError
from .fixels import Fixel, SynthesisResult, SynthesisSettings, Verification
from .friction import cone_edges
from .model import Assembly, Contact, CurvedFace
from .progress import notify
from .regions import CandidateSet, Region
from .tolerance import Tolerances
from .element_check import verify_elements

#: Element kinds of ``fixture --elements``.
ELEMENT_KINDS = ("point", "line", "plane")

#: Half the opening angle of a V-block (a 90-degree V).
V_HALF_ANGLE = np.pi / 4

#: Cost of one element in the force-minimising MIP (relative to a force of
#: the force unit): among fixtures of equal force the one with fewer elements.
ELEMENT_COST = 1e-3


def check_kinds(kinds) -> tuple[str, ...]:
    """The element kinds, validated and in the order of :data:`ELEMENT_KINDS`.

    Raises
    ------
    InputError
        An unknown kind, or none.
    """
    kinds = tuple(str(k).strip().lower() for k in kinds)
    bad = [k for k in kinds if k not in ELEMENT_KINDS]
    if bad or not kinds:
        raise InputError(f"--elements: unknown element kind {', '.join(bad) or '(none)'}: "
                         f"use one or more of {', '.join(ELEMENT_KINDS)}")
    return tuple(k for k in ELEMENT_KINDS if k in kinds)


@dataclass
class Configuration:
    """One configuration of a contact pair: the element's contact points.

    Attributes
    ----------
    points : (m, 3) array
        Extreme points of the contact set (segment ends, polygon corners), mm.
    normals : (m, 3) array
        Unit force directions into the part.
    q : float
        Position in the pair's range, 0 to 1.
    """

    points: np.ndarray
    normals: np.ndarray
    q: float


@dataclass
class ElementPair:
    """A contact pair of a face and a fixture element, with its configurations.

    Attributes
    ----------
    part : int
    face : str
    kind : str
        ``line`` or ``plane``.
    form : str
        ``bar`` (locator bar edge on a planar face), ``v-block`` (on a
        cylinder), ``plate`` (support plate) or ``pins`` (three coplanar pins).
    region : int
        Index of the candidate region (-1 for a cylinder).
    configs : list of Configuration
        The configurations at the ends of the pieces of ``D_i``.
    detail : str
        The range in words (``offset across, along (1, 0, 0)``).
    """

    part: int
    face: str
    kind: str
    form: str
    region: int
    configs: list[Configuration]
    detail: str = ""

    @property
    def name(self) -> str:
        """E.g. ``Face3 (bar)``."""
        return f"{self.face} ({self.form})"


@dataclass
class FixtureElement:
    """A chosen line or plane element.

    Attributes
    ----------
    part, face, kind, form, region
        As for :class:`ElementPair`.
    points : (m, 3) array
        Contact points (mm).
    normals : (m, 3) array
        Force directions into the part.
    force : float
        Total normal force (N) in the gravity load case.
    point_forces : (m,) array
        Normal force at each point (N) in the gravity case.
    q : float
        Its configuration in the pair's range (0 to 1).
    axis : (3,) array or None
        V-block: the cylinder's axis direction.
    """

    part: int
    face: str
    kind: str
    form: str
    region: int
    points: np.ndarray
    normals: np.ndarray
    force: float = 0.0
    point_forces: np.ndarray = field(default_factory=lambda: np.zeros(0))
    q: float = 0.0
    axis: np.ndarray | None = None

    @property
    def centre(self) -> np.ndarray:
        """Mean of the contact points."""
        return self.points.mean(0)

    @property
    def normal(self) -> np.ndarray:
        """Mean force direction (unit)."""
        n = self.normals.sum(0)
        return n / max(float(np.linalg.norm(n)), 1e-300)

    def contacts(self) -> list[Contact]:
        """The element as point contacts with the fixture (``b = -1``), one per normal."""
        out: list[Contact] = []
        groups: list[tuple[np.ndarray, list[int]]] = []
        for k, n in enumerate(self.normals):
            for gn, idx in groups:
                if float(gn @ n) > 1.0 - 1e-12:
                    idx.append(k)
                    break
            else:
                groups.append((n, [k]))
        for n, idx in groups:
            out.append(Contact(self.part, -1, self.points[idx], n, "fixel", self.face, self.form))
        return out


# --------------------------------------------------------------------------- pairs


def element_pairs(assembly: Assembly, candidates: CandidateSet, kinds=("line", "plane"),
                  pieces: int = 10, tol: Tolerances | None = None,
                  plane_form: str = "plate") -> list[ElementPair]:
    """The contact pairs of line and plane elements on the candidate faces.

    Parameters
    ----------
    assembly : Assembly
    candidates : CandidateSet
        Open, reachable, allowed regions (forbidden faces are not among
        them) and curved-face samples (V-blocks go where samples are open).
    kinds : sequence of str
        ``line`` and/or ``plane``.
    pieces : int
        Pieces of each configuration range (seed 001: ten).
    tol : Tolerances, optional
    plane_form : str
        ``plate`` (a support plate on the whole region) or ``pins`` (three
        coplanar pins on the region's largest corner triangle).

    Returns
    -------
    list of ElementPair
    """
    tol = tol or Tolerances()
    if pieces < 1:
        raise InputError(f"a configuration range needs at least one piece, got {pieces}")
    out: list[ElementPair] = []
    for k, reg in enumerate(candidates.regions):
        ring = clean_ring(reg, tol.gap)
        size = assembly.parts[reg.part].size
        if len(ring) < 3 or _width(ring) < tol.element_width * size:
            continue  # a sliver: no plate or bar there
        if "plane" in kinds:
            out.append(_plane_pair(reg, k, plane_form, ring))
        if "line" in kinds:
            out.extend(_bar_pairs(reg, k, pieces, tol.gap, ring))
    if "line" in kinds:
        by_face: dict[tuple[int, str], list] = {}
        for s in candidates.samples:
            by_face.setdefault((s.part, s.face), []).append(s)
        for (p, face), smps in by_face.items():
            cf = assembly.parts[p].face_by_name(face)
            if isinstance(cf, CurvedFace) and cf.kind == "cylinder" and cf.axis_dir is not None:
                pair = _vblock_pair(p, cf, smps, pieces, assembly.gravity)
                if pair is not None:
                    out.append(pair)
    return out


def clean_ring(reg: Region, gap: float) -> np.ndarray:
    """The region as the convex polygon of its half-planes, without repeated corners.

    The half-planes are what a fixel must satisfy (and what verification
    checks); a region's own ring may carry near-duplicate corners whose
    tiny edges give the half-planes a slightly different polygon.
    """
    ring = np.asarray(reg.polygon, float)
    lo, hi = ring.min(0), ring.max(0)
    pad = float((hi - lo).max()) + 1.0
    poly = [np.array([lo[0] - pad, lo[1] - pad]), np.array([hi[0] + pad, lo[1] - pad]),
            np.array([hi[0] + pad, hi[1] + pad]), np.array([lo[0] - pad, hi[1] + pad])]
    for a0, a1, b in reg.halfplanes:
        a = np.array([a0, a1])
        out = []
        for i, p in enumerate(poly):
            q = poly[(i + 1) % len(poly)]
            dp, dq = a @ p - b, a @ q - b
            if dp <= 0:
                out.append(p)
            if (dp < 0 < dq) or (dq < 0 < dp):
                out.append(p + (q - p) * (dp / (dp - dq)))
        poly = out
        if len(poly) < 3:
            return np.zeros((0, 2))
    keep: list[np.ndarray] = []
    for p in poly:
        if not keep or np.linalg.norm(p - keep[-1]) > gap:
            keep.append(p)
    if len(keep) > 1 and np.linalg.norm(keep[0] - keep[-1]) <= gap:
        keep.pop()
    return np.array(keep).reshape(-1, 2)


def _width(ring: np.ndarray) -> float:
    """Smallest width of a convex polygon (over its edge directions)."""
    best = np.inf
    for i in range(len(ring)):
        e = ring[(i + 1) % len(ring)] - ring[i]
        ln = float(np.linalg.norm(e))
        if ln <= 0:
            continue
        n = np.array([-e[1], e[0]]) / ln
        d = (ring - ring[i]) @ n
        best = min(best, float(np.abs(d).max()))
    return best if np.isfinite(best) else 0.0


def _plane_pair(reg: Region, k: int, form: str, ring: np.ndarray) -> ElementPair:
    if form == "pins":
        ring = _largest_triangle(ring)
    elif form != "plate":
        raise InputError(f"unknown plane element form {form!r}: use plate or pins")
    pts = reg.origin + ring @ np.vstack((reg.e1, reg.e2))
    return ElementPair(reg.part, reg.face, "plane", form, k,
                       [Configuration(pts, np.tile(reg.normal, (len(pts), 1)), 0.0)],
                       "the whole region" if form == "plate" else "three pins")


def _largest_triangle(ring: np.ndarray) -> np.ndarray:
    best, tri = -1.0, ring[:3]
    n = len(ring)
    for i in range(n):
        for j in range(i + 1, n):
            for m in range(j + 1, n):
                u, v = ring[j] - ring[i], ring[m] - ring[i]
                a = abs(float(u[0] * v[1] - u[1] * v[0]))  # twice the triangle's area
                if a > best:
                    best, tri = a, ring[[i, j, m]]
    return tri


def _directions(ring: np.ndarray, limit: int = 2) -> list[np.ndarray]:
    """Distinct edge directions of a convex polygon, longest first (at most ``limit``)."""
    edges = np.roll(ring, -1, axis=0) - ring
    lengths = np.linalg.norm(edges, axis=1)
    out: list[np.ndarray] = []
    for k in np.argsort(-lengths):
        if lengths[k] <= 0:
            continue
        u = edges[k] / lengths[k]
        if all(abs(float(u @ v)) < 0.999 for v in out):
            out.append(u)
        if len(out) >= limit:
            break
    return out


def _chords(ring: np.ndarray, u: np.ndarray, w: np.ndarray, offsets: np.ndarray):
    """Ends (m, 2) and (m, 2) of the chords ``w . p = q`` of a convex polygon, for all ``q``.

    An offset the polygon does not reach gives NaN ends.
    """
    nxt = np.roll(ring, -1, axis=0)
    da = (ring @ w)[None, :] - offsets[:, None]  # (m, k): edge starts
    db = (nxt @ w)[None, :] - offsets[:, None]  # edge ends
    eps = 1e-12
    on = np.abs(da) <= eps
    cross = ((da < -eps) & (db > eps)) | ((db < -eps) & (da > eps))
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(cross, da / (da - db), 0.0)
    pts = ring[None, :, :] + t[:, :, None] * (nxt - ring)[None, :, :]
    hit = on | cross
    s = np.where(hit, pts @ u, np.nan)
    has = hit.sum(1) >= 2
    m = np.arange(len(offsets))
    i0 = np.nanargmin(np.where(has[:, None], s, 0.0), axis=1)
    i1 = np.nanargmax(np.where(has[:, None], s, 0.0), axis=1)
    a, b = pts[m, i0], pts[m, i1]
    a[~has], b[~has] = np.nan, np.nan
    return a, b


def _bar_pairs(reg: Region, k: int, pieces: int, gap: float, ring: np.ndarray) -> list[ElementPair]:
    """Locator bar edges on a region: chords along each of its two main directions."""
    out = []
    for u in _directions(ring):
        w = np.array([-u[1], u[0]])
        lo, hi = float((ring @ w).min()), float((ring @ w).max())
        configs = []
        qs = np.linspace(0.0, 1.0, pieces + 1)
        A, B = _chords(ring, u, w, lo + qs * (hi - lo))
        frame = np.vstack((reg.e1, reg.e2))
        A3, B3 = reg.origin + A @ frame, reg.origin + B @ frame
        normals = np.tile(reg.normal, (2, 1))
        for q, a, b, a2, b2 in zip(qs, A3, B3, A, B):
            if not np.all(np.isfinite(a2)) or np.linalg.norm(b2 - a2) <= max(gap, 1e-9):
                continue  # a chord shrunk to a point is a point contact, not a line
            configs.append(Configuration(np.array([a, b]), normals.copy(), float(q)))
        if configs:
            d3 = u[0] * reg.e1 + u[1] * reg.e2
            out.append(ElementPair(reg.part, reg.face, "line", "bar", k, configs,
                                   "bar along (" + ", ".join(f"{x:.3g}" for x in d3) + "), offset across"))
    return out


def _vblock_pair(p: int, cf: CurvedFace, samples, pieces: int, gravity=None) -> ElementPair | None:
    """A V-block on a cylinder: its bisector over the open arc of the face."""
    a = cf.axis_dir
    e1 = np.cross(a, [1.0, 0.0, 0.0])
    if np.linalg.norm(e1) < 0.5:
        e1 = np.cross(a, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    # Outward radial directions of the open samples (their normals point into the part).
    ang = np.sort(np.unique(np.round([np.arctan2(-s.normal @ e2, -s.normal @ e1) for s in samples], 9)))
    all_ang = np.sort(np.arctan2(cf.normals @ e2, cf.normals @ e1))
    step = float(np.max(np.diff(np.r_[all_ang, all_ang[0] + 2 * np.pi]), initial=0.0))
    full_step = 2 * np.pi / max(len(np.unique(np.round(all_ang, 6))), 1)
    step = min(step, 2 * full_step) if step > 0 else full_step
    if len(ang) < 2:
        return None
    gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
    open_all = bool(np.all(gaps <= 1.5 * step))
    if open_all:
        # A free circle: the first configuration straight below the axis (a
        # block from below carries the weight), the others evenly round.
        down = np.asarray(gravity, float) if gravity is not None else -e2
        start = float(np.arctan2(down @ e2, down @ e1)) if np.linalg.norm(np.cross(down, a)) > 1e-9 else 0.0
        span = 2 * np.pi
        thetas = start + span * np.arange(pieces + 1) / (pieces + 1)  # no repeated end on a full circle
    else:
        # The longest run of open angles: from the sample after the largest gap.
        j = int(np.argmax(gaps))
        run = np.r_[ang[j + 1:], ang[:j + 1] + 2 * np.pi]
        cut = np.flatnonzero(np.diff(run) > 1.5 * step)
        run = run[:cut[0] + 1] if len(cut) else run
        start, span = float(run[0]) + V_HALF_ANGLE, float(run[-1] - run[0]) - 2 * V_HALF_ANGLE
        if span < 0:
            return None
        thetas = start + span * np.linspace(0.0, 1.0, pieces + 1)
    t0, t1 = (cf.axial_range if cf.axial_range is not None else
              np.array([float(((cf.points - cf.axis_point) @ a).min()),
                        float(((cf.points - cf.axis_point) @ a).max())]))
    configs = []
    for k, th in enumerate(thetas):
        pts, nrm = [], []
        for phi in (th - V_HALF_ANGLE, th + V_HALF_ANGLE):
            r = np.cos(phi) * e1 + np.sin(phi) * e2
            for t in (t0, t1):
                pts.append(cf.axis_point + t * a + cf.radius * r)
                nrm.append(-r)
        configs.append(Configuration(np.array(pts), np.array(nrm), k / pieces if not open_all
                                     else k / (pieces + 1)))
    return ElementPair(p, cf.name, "line", "v-block", -1, configs, "V-block bisector around the axis")


# --------------------------------------------------------------------------- reaction sets


def configuration_columns(assembly: Assembly, part: int, config: Configuration, L: float,
                          mu: float, edges: int = 8, inscribed: bool = True) -> np.ndarray:
    """Span vectors (6, m k) of the cone of one configuration.

    Force rows, then moments about the part's centre of mass divided by
    ``L``.  Each column has normal component 1 (a coefficient is a normal force).
    """
    com = assembly.parts[part].com
    P = np.asarray(config.points, float) - com
    N = np.asarray(config.normals, float)
    if mu <= 0:
        N = N / np.linalg.norm(N, axis=1)[:, None]
        return np.vstack((N.T, (np.cross(P, N) / L).T))
    # Each point's cone edges (one cone per distinct normal), point by point.
    cache: dict[tuple, np.ndarray] = {}
    E = []
    for n in N:
        key = tuple(np.round(n, 12))
        if key not in cache:
            cache[key] = cone_edges(n, mu, edges, inscribed, first=assembly.gravity)
        E.append(cache[key])
    E = np.vstack(E)
    Pk = np.repeat(P, E.shape[0] // len(P), axis=0)
    return np.vstack((E.T, (np.cross(Pk, E) / L).T))


def reaction_set(assembly: Assembly, pair: ElementPair, L: float, mu: float = 0.0,
                 edges: int = 8, inscribed: bool = True) -> np.ndarray:
    """Span vectors of the pair's possible reaction set: the convex sum over its piece ends.

    Parameters
    ----------
    assembly : Assembly
    pair : ElementPair
    L : float
        Length dividing the moments.
    mu : float
        Coefficient of friction of the element.
    edges : int
    inscribed : bool

    Returns
    -------
    (6, n) array
    """
    return np.hstack([configuration_columns(assembly, pair.part, c, L, mu, edges, inscribed)
                      for c in pair.configs])


# --------------------------------------------------------------------------- synthesis


@dataclass
class _Case:
    """The MIP of one load case: point-fixel LP columns plus element configurations."""

    prob: object
    base: int
    nr: int
    sbase: int
    ns: int
    cfg_cols: list  # per (pair, config): column indices
    cfg_of: list  # (pair index, config index)
    x: np.ndarray | None = None


def synthesize_elements(problem: fixel_lp.FixelProblem, settings: SynthesisSettings,
                        t_start: float | None = None) -> SynthesisResult:
    """A verified fixture of line, plane (and, if asked, point) elements.

    Parameters
    ----------
    problem : FixelProblem
        From :func:`fixturing.core.fixel_lp.fixel_problem`.
    settings : SynthesisSettings
        ``elements`` (kinds), ``element_pieces``, ``plane_form``, ``fewest``
        (fewest elements), ``time_limit``, ``tie_break``.

    Returns
    -------
    SynthesisResult
        With ``elements``; ``fixels`` holds the point fixels.
    """
    t_start = time.perf_counter() if t_start is None else t_start
    kinds = check_kinds(settings.elements)
    asm, tol = problem.assembly, problem.tol
    pairs = element_pairs(asm, problem.candidates, kinds, settings.element_pieces, tol,
                          settings.plane_form)
    use_points = "point" in kinds
    cand = problem.candidates if use_points else CandidateSet()
    solves: list[dict] = []
    kept_f: list[Fixel] = []
    kept_e: list[FixtureElement] = []
    columns = _Columns(asm, pairs)
    for k_case, (name, g) in enumerate(problem.cases, 1):
        left = budget.remaining()
        if left is not None and left <= 0:
            # The run's deadline (--fewest --time-limit) has passed: stop here, saying so.
            return _failed(problem, settings, solves, kept_f, kept_e, name,
                           lp.LPResult(status=lp.TIME_LIMIT, detail="the run's time limit was reached "
                                       f"before load case {k_case} of {len(problem.cases)}"),
                           t_start, "")
        notify(problem.progress, "synthesis", f"elements, load case {k_case} of {len(problem.cases)}")
        extra = [c for e in kept_e for c in e.contacts()]
        busy = {e.region for e in kept_e if e.region >= 0} | {f.region for f in kept_f if f.region >= 0}
        busy_faces = {(e.part, e.face) for e in kept_e if e.region < 0}
        free_pairs = [i for i, pr in enumerate(pairs) if pr.region not in busy
                      and (pr.region >= 0 or (pr.part, pr.face) not in busy_faces)]
        relax = _solve(problem, cand, pairs, free_pairs, problem.contacts + extra, kept_f, g,
                       settings, busy, integer=False, columns=columns)
        solves.append(fixel_lp._stat(f"{name} (reaction sets)", relax[0]))
        if not relax[0].ok:
            return _failed(problem, settings, solves, kept_f, kept_e, name, relax[0], t_start,
                           "the possible reaction sets of the elements cannot hold it")
        res, case = relax
        nothing_new = not any(_extract(problem, case, res.x, pairs))
        if not nothing_new and (settings.fewest or not _realisable(case, res.x, pairs, tol.fixel_force)):
            relax_case = case
            res, case = _solve(problem, cand, pairs, free_pairs, problem.contacts + extra, kept_f, g,
                               settings, busy, integer=True, columns=columns)
            solves.append(fixel_lp._stat(name, res))
            if not res.ok and res.status not in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
                # The MIP stopped without an answer (time limit): round the
                # reaction-set LP's answer instead, its strongest configuration
                # of each region or cylinder, and solve the LP over those.
                only, also_busy = _strongest(relax_case, relax[0].x, pairs)
                res, case = _solve(problem, cand, pairs, list(only), problem.contacts + extra, kept_f,
                                   g, settings, busy | also_busy, integer=False, columns=columns,
                                   only=only)
                solves.append(fixel_lp._stat(f"{name} (rounded)", res))
                if res.ok and not _realisable(case, res.x, pairs, tol.fixel_force):
                    res = replace(res, status="error", x=None, detail="rounding left a pair split")
        if not res.ok:
            return _failed(problem, settings, solves, kept_f, kept_e, name, res, t_start,
                           "no choice of one configuration per element holds it")
        new_f, new_e = _extract(problem, case, res.x, pairs)
        if not asm.frictionless:
            floor = tol.friction_round_off * float(np.abs(g).max(initial=0.0)) * problem.force_scale
            new_f = [f for f in new_f if f.force > floor]
            new_e = [e for e in new_e if e.force > floor]
        kept_f.extend(fixel_lp._merge_new(new_f, kept_f, tol))
        kept_e.extend(new_e)
    return finish(problem, settings, kept_f, kept_e, solves, t_start)


class _Columns:
    """Scaled configuration columns of every pair, computed once per synthesis."""

    def __init__(self, assembly: Assembly, pairs: list[ElementPair]):
        self.assembly, self.pairs = assembly, pairs
        self.cache: dict[int, list[np.ndarray]] = {}

    def __call__(self, i: int, prob) -> list[np.ndarray]:
        if i not in self.cache:
            asm, pr = self.assembly, self.pairs[i]
            fr = asm.friction
            r0 = prob.wm.row_of_part[pr.part]
            # All configurations of the pair at once, then split.
            allc = Configuration(np.vstack([c.points for c in pr.configs]),
                                 np.vstack([c.normals for c in pr.configs]), 0.0)
            B = configuration_columns(asm, pr.part, allc, prob.L, fr.fixel_mu, fr.edges, fr.inscribed)
            if prob.wm.row_scale is not None:
                B = B * prob.wm.row_scale[r0:r0 + 6, None]
            per = B.shape[1] // len(allc.points)
            cuts = np.cumsum([len(c.points) * per for c in pr.configs])[:-1]
            self.cache[i] = np.split(B, cuts, axis=1)
        return self.cache[i]


def _strongest(case: _Case, x: np.ndarray, pairs) -> tuple[dict, set]:
    """Per region or cylinder, the configuration (or point fixel) the LP loads most.

    Returns the pairs with their one configuration kept, and the regions
    whose point fixel gives way to an element.
    """
    best: dict = {}
    for (i, j), cc in zip(case.cfg_of, case.cfg_cols):
        pr = pairs[i]
        key = ("r", pr.region) if pr.region >= 0 else ("f", pr.part, pr.face)
        f = float(x[cc].sum())
        if f > best.get(key, (0.0, None))[0]:
            best[key] = (f, (i, j))
    pts = {("r", rid): float(x[case.base + k]) for k, rid in enumerate(case.prob.region_ids)}
    only: dict[int, set[int]] = {}
    busy: set[int] = set()
    for key, (f, (i, j)) in best.items():
        if pts.get(key, 0.0) >= f:
            continue  # the point fixel carries more here
        only.setdefault(i, set()).add(j)
        if key[0] == "r":
            busy.add(key[1])
    return only, busy


def _solve(problem, cand, pairs, free_pairs, contacts, kept_f, g, settings, busy, integer: bool,
           columns: _Columns, only: dict | None = None):
    """The reaction-set LP (``integer=False``) or the one-configuration MIP of one load case.

    ``only``: pair index -> the configurations allowed (default all).
    """
    asm = problem.assembly
    prob = fixel_lp._Problem(asm, contacts, cand, kept_f, settings.grid_spacing)
    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = fixel_lp._case_problem(
        prob, g, replace(settings, fewest=False), False)
    for k, rid in enumerate(prob.region_ids):
        if rid in busy:
            hi[base + k] = 0.0
    n0 = A_eq.shape[1]
    n_rows = A_eq.shape[0]
    rows, cols, vals, cfg_cols, cfg_of, cost = [], [], [], [], [], []
    col = n0
    for i in free_pairs:
        pr = pairs[i]
        if pr.part not in prob.wm.row_of_part:
            continue
        r0 = prob.wm.row_of_part[pr.part]
        for j, B in enumerate(columns(i, prob)):
            if only is not None and j not in only.get(i, ()):
                continue
            rr, cc = np.nonzero(B)
            rows.append(rr + r0); cols.append(cc + col); vals.append(B[rr, cc])
            cfg_cols.append(np.arange(col, col + B.shape[1]))
            cfg_of.append((i, j))
            # Ties go to elements with more contact points (a plate before a
            # bar: it leaves no rolling free).
            m = len(pr.configs[j].points)
            cost.append(np.full(B.shape[1], 1.0 + settings.tie_break * (2.0 / m - 1.0)))
            col += B.shape[1]
    n_e = col - n0
    if n_e:
        E = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols) - n0)),
                          shape=(n_rows, n_e))
        A_eq = sp.hstack([A_eq, E], format="csc")
    fewest = settings.fewest
    cost = np.concatenate(cost) if cost else np.zeros(0)
    c = np.r_[c * (1e-3 if fewest else 1.0), cost * (1e-3 if fewest else 1.0)]
    lo = np.r_[lo, np.zeros(n_e)]
    hi = np.r_[hi, np.full(n_e, np.inf)]
    A_ub = sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], n_e))], format="csr")
    integrality = None
    if integer:
        # Binaries: one per configuration (z) and one per point-fixel region (y).
        n_cfg, n_y = len(cfg_cols), nr
        n_var = len(c) + n_cfg + n_y
        M = max(20.0 * max(float(np.abs(g).sum()), 1.0), 1.0)
        rows, cols, vals = [], [], []
        r = 0
        for k, cc in enumerate(cfg_cols):  # forces of a configuration <= M z
            rows += [np.full(len(cc), r), [r]]; cols += [cc, [len(c) + k]]
            vals += [np.ones(len(cc)), [-M]]
            r += 1
        for k in range(nr):  # a point fixel's force <= M y
            rows += [[r, r]]; cols += [[base + k, len(c) + n_cfg + k]]; vals += [[1.0, -M]]
            r += 1
        # One configuration per pair, one element (or point fixel) per region.
        groups: dict = {}
        for k, (i, _) in enumerate(cfg_of):
            pr = pairs[i]
            key = ("r", pr.region) if pr.region >= 0 else ("f", pr.part, pr.face)
            groups.setdefault(key, []).append(len(c) + k)
        for k, rid in enumerate(prob.region_ids):
            groups.setdefault(("r", rid), []).append(len(c) + n_cfg + k)
        for members in groups.values():
            if len(members) > 1:
                rows += [np.full(len(members), r)]; cols += [np.array(members)]
                vals += [np.ones(len(members))]
                r += 1
        extra = sp.csr_matrix((np.concatenate(vals) if vals else np.zeros(0),
                               (np.concatenate(rows).astype(int) if rows else np.zeros(0, int),
                                np.concatenate(cols).astype(int) if cols else np.zeros(0, int))),
                              shape=(r, n_var))
        b_cap = np.zeros(r)
        b_cap[len(cfg_cols) + nr:] = 1.0
        A_ub = sp.vstack([sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], n_cfg + n_y))]), extra],
                         format="csr")
        b_ub = np.r_[b_ub, b_cap]
        A_eq = sp.hstack([A_eq, sp.csc_matrix((n_rows, n_cfg + n_y))], format="csc")
        c = np.r_[c, np.full(n_cfg + n_y, 1.0 if fewest else ELEMENT_COST)]
        lo = np.r_[lo, np.zeros(n_cfg + n_y)]
        hi = np.r_[hi, np.ones(n_cfg + n_y)]
        integrality = np.r_[np.zeros(n_var - n_cfg - n_y, dtype=int), np.ones(n_cfg + n_y, dtype=int)]
    res = lp.solve(c, A_eq=A_eq, b_eq=-g, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
                   integrality=integrality, time_limit=settings.time_limit if integer else None,
                   backend=problem.backend)
    return res, _Case(prob, base, nr, sbase, ns, cfg_cols, cfg_of, res.x if res.ok else None)


def _realisable(case: _Case, x: np.ndarray, pairs, threshold: float) -> bool:
    """True when the LP's answer already uses one configuration per region or cylinder."""
    forces = [float(x[cc].sum()) for cc in case.cfg_cols]
    pts = [float(x[case.base + k]) for k in range(case.nr)]
    fmax = max(forces + pts + [1e-300])
    used: dict = {}
    for (i, _), f in zip(case.cfg_of, forces):
        if f > threshold * fmax:
            pr = pairs[i]
            key = ("r", pr.region) if pr.region >= 0 else ("f", pr.part, pr.face)
            used[key] = used.get(key, 0) + 1
    for k, rid in enumerate(case.prob.region_ids):
        if pts[k] > threshold * fmax:
            used[("r", rid)] = used.get(("r", rid), 0) + 1
    return all(v <= 1 for v in used.values())


def _extract(problem, case: _Case, x: np.ndarray, pairs) -> tuple[list[Fixel], list[FixtureElement]]:
    tol = problem.tol
    fixels = fixel_lp._extract(case.prob, x, case.base, case.nr, case.sbase, case.ns, tol.fixel_force, tol)
    forces = [float(x[cc].sum()) for cc in case.cfg_cols]
    fmax = max(forces + [f.force / case.prob.F for f in fixels] + [1e-300])
    out = []
    for (i, j), cc, fsum in zip(case.cfg_of, case.cfg_cols, forces):
        if fsum <= tol.fixel_force * fmax:
            continue
        pr, cfg = pairs[i], pairs[i].configs[j]
        k = len(cc) // len(cfg.points)
        per = x[cc].reshape(len(cfg.points), k).sum(1) * case.prob.F
        cf = problem.assembly.parts[pr.part].face_by_name(pr.face)
        axis = cf.axis_dir.copy() if isinstance(cf, CurvedFace) and cf.axis_dir is not None else None
        out.append(FixtureElement(pr.part, pr.face, pr.kind, pr.form, pr.region, cfg.points.copy(),
                                  cfg.normals.copy(), fsum * case.prob.F, per, cfg.q, axis))
    return fixels, out


def gravity_forces(problem: fixel_lp.FixelProblem, fixels: list[Fixel],
                   elements: list[FixtureElement], solves: list) -> None:
    """Set the gravity-case forces (N) of the final fixels and elements (least total force)."""
    from .wrench import fixture_wrench

    if not fixels and not elements:
        return
    extra = [(k, c) for k, e in enumerate(elements) for c in e.contacts()]
    n_c = len(problem.contacts)
    wm = fixture_wrench(problem.assembly, problem.contacts + [c for _, c in extra], fixels)
    pc = wm.point_contact if wm.column_point is None else wm.point_contact[wm.column_point]
    pt = np.arange(len(wm.point_contact)) if wm.column_point is None else wm.column_point
    mine = pc >= n_c
    res = lp.solve(mine.astype(float), A_eq=wm.W, b_eq=-wm.g, backend=problem.backend)
    solves.append(fixel_lp._stat("gravity-forces", res))
    if not res.ok:
        return
    xf = np.maximum(res.x, 0.0) * wm.force_scale
    # The first point of each contact, to find a column's point within its contact.
    first = np.full(len(problem.contacts) + len(extra) + len(fixels), -1)
    for p in range(len(wm.point_contact) - 1, -1, -1):
        first[wm.point_contact[p]] = p
    for e in elements:
        e.point_forces = np.zeros(len(e.points))
    for col in np.flatnonzero(mine):
        ci = pc[col] - n_c
        if ci < len(extra):
            k, cont = extra[ci]
            e = elements[k]
            p = cont.points[pt[col] - first[pc[col]]]
            m = int(np.argmin(np.linalg.norm(e.points - p, axis=1)
                              + 10.0 * (1.0 - e.normals @ cont.normal)))
            e.point_forces[m] += xf[col]
    per_fixel = np.zeros(len(fixels))
    for col in np.flatnonzero(mine):
        ci = pc[col] - n_c - len(extra)
        if ci >= 0:
            per_fixel[ci] += xf[col]
    for f, v in zip(fixels, per_fixel):
        f.force = float(v)
    for e in elements:
        e.force = float(e.point_forces.sum())


def finish(problem: fixel_lp.FixelProblem, settings: SynthesisSettings, fixels: list[Fixel],
           elements: list[FixtureElement], solves: list[dict], t_start: float) -> SynthesisResult:
    """Gravity forces, verification and the result of an element fixture."""
    gravity_forces(problem, fixels, elements, solves)
    notify(problem.progress, "verification", f"{len(fixels)} fixels, {len(elements)} elements")
    ver = verify_elements(problem.assembly, problem.contacts, fixels, elements, problem.candidates,
                          problem.tol, problem.cases, problem.backend)
    total = float(sum(f.force for f in fixels) + sum(e.force for e in elements))
    counts = _count_words(fixels, elements)
    if ver.ok and not fixels and not elements:
        msg = "no fixels needed: the assembly holds every load case as it is"
    elif ver.ok:
        msg = f"fixture verified ({counts})" + (
            " (" + "; ".join(ver.messages) + ")" if ver.messages else "")
    else:
        msg = f"fixture ({counts}) failed verification: " + "; ".join(ver.messages)
    return SynthesisResult(
        ok=ver.ok, mode=settings.mode, fewest=settings.fewest, fixels=fixels if ver.ok else [],
        total_force=total, verification=ver, unheld_parts=[], solves=solves, message=msg,
        seconds=time.perf_counter() - t_start, n_regions=len(problem.candidates.regions),
        n_samples=len(problem.candidates.samples), rejected=[] if ver.ok else fixels,
        elements=elements if ver.ok else [], rejected_elements=[] if ver.ok else elements,
    )


def _count_words(fixels, elements) -> str:
    words = []
    if fixels:
        words.append(f"{len(fixels)} point fixel" + ("s" if len(fixels) != 1 else ""))
    for kind in ("line", "plane"):
        n = sum(1 for e in elements if e.kind == kind)
        if n:
            words.append(f"{n} {kind} element" + ("s" if n != 1 else ""))
    return ", ".join(words) or "no elements"


def _failed(problem, settings, solves, kept_f, kept_e, case_name, res, t_start, why) -> SynthesisResult:
    if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
        msg = (f"no fixture of {', '.join(check_kinds(settings.elements))} elements exists on the "
               f"allowed faces for load case {case_name}: {why}")
    else:
        msg = f"the element LP ended with status {res.status} ({res.detail}) in load case {case_name}"
    return SynthesisResult(
        ok=False, mode=settings.mode, fewest=settings.fewest, fixels=[], total_force=0.0,
        verification=None, unheld_parts=list(problem.assembly.movable), solves=solves, message=msg,
        seconds=time.perf_counter() - t_start, n_regions=len(problem.candidates.regions),
        n_samples=len(problem.candidates.samples), rejected=kept_f, rejected_elements=kept_e,
    )


def element_dict(assembly: Assembly, e: FixtureElement) -> dict:
    """JSON-ready description of one element (lengths mm, forces N)."""
    part = assembly.parts[e.part]
    out = {"part": part.name, "label": part.label, "face": e.face, "kind": e.kind, "form": e.form,
           "region": e.region, "q": float(e.q), "points_mm": np.round(e.points, 6).tolist(),
           "normals": np.round(e.normals, 9).tolist(),
           "point_forces_N": np.round(e.point_forces, 9).tolist(), "force_N": round(float(e.force), 9),
           "centre_mm": np.round(e.centre, 6).tolist(), "normal": np.round(e.normal, 9).tolist()}
    if e.axis is not None:
        out["axis"] = np.round(e.axis, 9).tolist()
    return out


__all__ = [
    "Configuration",
    "ELEMENT_KINDS",
    "ElementPair",
    "FixtureElement",
    "check_kinds",
    "configuration_columns",
    "element_dict",
    "element_pairs",
    "finish",
    "gravity_forces",
    "reaction_set",
    "synthesize_elements",
]
