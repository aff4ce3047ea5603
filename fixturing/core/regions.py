"""Candidate regions for fixels: open, reachable, allowed, convex pieces.

For every movable part and planar face: the face polygon minus the patches
in contact with other parts, minus the "shadow" of every part that stands in
the way of a fixture element approaching along the outward normal for the
clearance length, shrunk by the fixel tip radius (fixels of non-zero size,
Wentink et al.) and decomposed into convex pieces.  Curved faces give
sampled candidate points with their normals (Wolter & Trinkle, sec. 4).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.ops import unary_union
from shapely.validation import make_valid

from . import budget
from .errors import InputError
from .geometry import hull_2d
from .names import find_parts
from .model import Assembly, Contact, CurvedFace, Part, PlanarFace
from .tolerance import Tolerances

#: Approach words and the outward normal they select (within 60 degrees).
APPROACH_WORDS = {
    "+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "-Y": (0, -1, 0),
    "+Z": (0, 0, 1), "-Z": (0, 0, -1), "above": (0, 0, 1), "below": (0, 0, -1),
}


#: Curved-face sample points a model offers the fixel LP without thinning
#: (counting those on allowed faces that face an allowed approach, before the
#: ray tests); beyond, each face keeps a bounded number of its samples, spread
#: over it (:func:`sample_cap`, :func:`sample_order`), and never fewer than
#: ``MIN_FACE_SAMPLES``, so a model of many curved faces may keep more.
MAX_CURVED_SAMPLES = 6000

#: A thinned curved face keeps at least this many samples: its extremes
#: along the three axes and of its normal (up to 12 points) come first.
MIN_FACE_SAMPLES = 12


@dataclass
class Region:
    """A convex planar piece of an open face where one fixel may go.

    Attributes
    ----------
    part : int
    face : str
        ``FaceN`` of the part.
    origin : (3,) array
        Point of the plane where ``s = t = 0`` (the piece's centroid).
    normal : (3,) array
        Unit normal pointing *into* the part (the fixel force direction).
    e1, e2 : (3,) arrays
        In-plane axes.
    polygon : (k, 2) array
        Convex polygon in ``(s, t)`` (counter-clockwise about e1 x e2).
    halfplanes : (k, 3) array
        Rows ``(a_s, a_t, b)`` with ``a . (s, t) <= b`` inside.
    area : float
    """

    part: int
    face: str
    origin: np.ndarray
    normal: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    polygon: np.ndarray
    halfplanes: np.ndarray
    area: float

    def point(self, s: float, t: float) -> np.ndarray:
        """Global point of plane coordinates ``(s, t)``."""
        return self.origin + s * self.e1 + t * self.e2

    def contains(self, s: float, t: float, tol: float) -> bool:
        """True if ``(s, t)`` satisfies every half-plane within ``tol``."""
        h = self.halfplanes
        return bool(np.all(h[:, 0] * s + h[:, 1] * t <= h[:, 2] + tol))


@dataclass
class SamplePoint:
    """A fixed candidate point on a curved face."""

    part: int
    face: str
    point: np.ndarray
    normal: np.ndarray  # into the part


@dataclass
class CandidateSet:
    """All candidates and why faces were excluded."""

    regions: list[Region] = field(default_factory=list)
    samples: list[SamplePoint] = field(default_factory=list)
    excluded: dict[str, str] = field(default_factory=dict)
    #: Empty, or why some faces were not visited (the run's time limit).
    cut_short: str = ""
    #: Empty, or how the curved faces' samples were thinned (a large model).
    thinned: str = ""
    #: ``build_candidates(lazy=True)``: the open planar faces whose regions
    #: are built on demand (:meth:`build_faces`); None when all are built.
    lazy: "LazyFaces | None" = None

    @property
    def pending(self) -> list[tuple[int, "PlanarFace"]]:
        """``(part, face)`` of the planar faces whose regions are not built yet."""
        return [] if self.lazy is None else [(i, f) for i, f in self.lazy.pending.values()]

    def build_faces(self, keys) -> int:
        """Build the regions of the pending faces ``keys`` (``(part, face name)``).

        The new regions are appended (the indices of the regions already
        built stay valid), in face order.

        Parameters
        ----------
        keys : iterable of (int, str)
            Part index and face name of each face to build (faces not
            pending are ignored).

        Returns
        -------
        int
            The number of faces built.
        """
        if self.lazy is None:
            return 0
        lz = self.lazy
        t0, c0 = time.perf_counter(), time.process_time()
        wanted = set(keys)
        todo = [k for k in sorted(lz.pending) if (lz.pending[k][0], lz.pending[k][1].name) in wanted]
        for k in todo:
            i, face = lz.pending.pop(k)
            regs, _, excl = _face_regions(lz.assembly, i, face, lz.by_part.get(i, []), lz.gap,
                                          lz.clearance, lz.settings, lz.tol, lz.bboxes)
            self.regions.extend(regs)
            self.excluded.update(excl)
            lz.built += 1
        lz.seconds += time.perf_counter() - t0
        lz.cpu += time.process_time() - c0
        return len(todo)

    def build_all(self) -> None:
        """Build every pending face's regions (the set is then complete, as if not lazy)."""
        if self.lazy is not None:
            self.build_faces([(i, f.name) for i, f in self.lazy.pending.values()])
            self.lazy = None


@dataclass
class LazyFaces:
    """What :meth:`CandidateSet.build_faces` needs to build a face's regions later.

    Attributes
    ----------
    pending : dict
        Position of the face among the stage's faces to ``(part, face)``.
    faces : int
        Open planar faces the lazy set had in all (built or not).
    built : int
        Of those, faces whose regions were built.
    seconds, cpu : float
        Wall and process CPU seconds spent building them.
    """

    assembly: Assembly
    by_part: dict
    gap: float
    clearance: float
    settings: "RegionSettings"
    tol: Tolerances
    bboxes: np.ndarray
    pending: dict = field(default_factory=dict)
    faces: int = 0
    built: int = 0
    seconds: float = 0.0
    cpu: float = 0.0


@dataclass
class RegionSettings:
    """User controls of candidate generation.

    Parameters
    ----------
    forbid : list of str
        ``Part`` (whole part) or ``Part.FaceN`` entries; names or labels.
    approach : list of str
        Allowed approach sides (``below``, ``above``, ``sides``, ``+X`` ...);
        empty allows all.
    tip_radius : float
        Fixel tip radius in mm (regions are shrunk by it).
    clearance : float
        Free length (mm) required along the outward normal; 0 picks
        a size-relative default.
    margin : float
        Extra shrink (fraction of the face size) that keeps fixels off
        region boundaries.
    max_samples : int
        Curved-face sample points that may become fixel candidates in all;
        a model with more keeps at most a per-face number of each face's
        samples (:func:`sample_cap`).  0 keeps every sample.
    """

    forbid: list[str] = field(default_factory=list)
    approach: list[str] = field(default_factory=list)
    tip_radius: float = 0.0
    clearance: float = 0.0
    margin: float = 0.02
    max_samples: int = MAX_CURVED_SAMPLES


def parse_forbidden(assembly: Assembly, forbid: list[str]) -> tuple[set[int], set[tuple[int, str]]]:
    """Resolve ``Part`` / ``Part.FaceN`` entries to indices.

    Raises
    ------
    InputError
        Unknown part or face name.
    """
    parts: set[int] = set()
    faces: set[tuple[int, str]] = set()
    for entry in forbid:
        entry = entry.strip()
        name, dot, sub = entry.rpartition(".")
        if dot and sub.startswith("Face") and sub[4:].isdigit():
            i = find_parts(assembly, name, option=f"--forbid {entry}: part")[0]
            if assembly.parts[i].face_by_name(sub) is None:
                n = len(assembly.parts[i].planar_faces) + len(assembly.parts[i].curved_faces)
                raise InputError(f"--forbid {entry}: {assembly.parts[i].display} has no {sub} (it has Face1..Face{n})")
            faces.add((i, sub))
        else:
            parts.update(find_parts(assembly, entry, option="--forbid"))
    return parts, faces


def _approach_ok(normal: np.ndarray, approach: list[str]) -> bool:
    if not approach:
        return True
    for word in approach:
        w = word.strip()
        if w == "sides":
            if abs(normal[2]) <= np.cos(np.radians(30)):
                return True
            continue
        key = w.upper() if w[0] in "+-" else w.lower()
        if key not in APPROACH_WORDS:
            raise InputError(f"unknown approach direction {word!r} (use {', '.join(APPROACH_WORDS)}, sides)")
        if normal @ np.array(APPROACH_WORDS[key], dtype=float) >= np.cos(np.radians(60)):
            return True
    return False


def _face_polygon(face: PlanarFace):
    poly = Polygon(face.outer, face.holes)
    return poly if poly.is_valid else make_valid(poly)


def _contact_patches(face: PlanarFace, part_idx: int, contacts: list[Contact], gap: float,
                     tol: Tolerances):
    """Union (in face coordinates) of contact patches on ``face``."""
    shapes = []
    for c in contacts:
        if c.a == part_idx:
            n_in = c.normal
        elif c.b == part_idx:
            n_in = -c.normal
        else:
            continue
        if n_in @ face.normal > -tol.same_normal_cos:
            continue  # not a patch on this face (force not along its normal)
        d = np.abs((c.points - face.origin) @ face.normal)
        on_face = c.points[d <= tol.patch_depth_factor * gap + tol.unit_zero]  # a patch may span parallel steps
        if not len(on_face):
            continue
        st = face.to_plane(on_face)
        if len(st) >= 3:
            hull = st[hull_2d(st)]
            shapes.append(Polygon(hull).buffer(gap) if len(hull) >= 3 else Point(st[0]).buffer(gap))
        elif len(st) == 2:
            shapes.append(LineString(st).buffer(gap))
        else:
            shapes.append(Point(st[0]).buffer(gap))
    return unary_union(shapes) if shapes else None


def _clip_polygon_slab(P: np.ndarray, normal, base: float, lo: float, hi: float) -> np.ndarray:
    """Clip a 3-D polygon to ``lo <= n.x - base <= hi`` (Sutherland-Hodgman)."""
    for sign, limit in ((1.0, lo), (-1.0, -hi)):
        if len(P) == 0:
            break
        d = sign * (P @ normal - base) - limit
        out = []
        for k in range(len(P)):
            a, b = P[k], P[(k + 1) % len(P)]
            da, db = d[k], d[(k + 1) % len(P)]
            if da >= 0:
                out.append(a)
            if (da >= 0) != (db >= 0):
                out.append(a + (b - a) * (da / (da - db)))
        P = np.array(out).reshape(-1, 3)
    return P


def _near_parts(bboxes: np.ndarray, box: np.ndarray, skip: int) -> np.ndarray:
    """Indices of parts whose bounding boxes meet ``box`` (one vector test)."""
    hit = np.all((bboxes[:, :3] <= box[3:]) & (bboxes[:, 3:] >= box[:3]), axis=1)
    hit[skip] = False
    return np.nonzero(hit)[0]


@dataclass
class _FaceIndex:
    """A part's face data as arrays, for vectorised rejection tests (cached on the part).

    Attributes
    ----------
    pts : (m, 3) array
        The outer rings of the planar faces, stacked.
    starts : (f + 1,) int array
        Start of each planar face's ring in ``pts``.
    normals, origins : (f, 3) arrays
        Outward normals and plane origins of the planar faces.
    centres, halves : (f, 3) arrays
        Centre and half-size of each planar face's outer-ring bounding box.
    group_centres, group_halves : (g, 3) arrays
        The same for each run of :data:`_GROUP` faces in face order (their
        union box): one test rejects a whole run.
    position : dict
        ``id(face)`` to its position in ``part.planar_faces``.
    st_lo, st_hi : (f, 2) arrays
        Bounding box of each planar face's outer ring in its own plane.
    curved : list of CurvedFace
        The part's curved faces that have sample points.
    curved_centres, curved_halves : (c, 3) arrays
        Centre and half-size of their sample points' bounding boxes.
    """

    pts: np.ndarray
    starts: np.ndarray
    normals: np.ndarray
    origins: np.ndarray
    centres: np.ndarray
    halves: np.ndarray
    group_centres: np.ndarray
    group_halves: np.ndarray
    position: dict
    st_lo: np.ndarray
    st_hi: np.ndarray
    curved: list
    curved_centres: np.ndarray
    curved_halves: np.ndarray
    polygons: dict = field(default_factory=dict)

    def polygon(self, part: Part, k: int):
        """The shapely polygon of planar face ``k`` (outer ring and holes), built once."""
        poly = self.polygons.get(k)
        if poly is None:
            poly = self.polygons[k] = _face_polygon(part.planar_faces[k])
        return poly


#: Faces per run of the two-level rejection test (face numbers follow the
#: surface, so a run of them is small in space).
_GROUP = 32


def _face_index(part: Part) -> _FaceIndex:
    """The :class:`_FaceIndex` of a part (built once, cached on the part)."""
    cache = getattr(part, "_face_index", None)
    if cache is None:
        faces = part.planar_faces
        rings = [f.vertices3d() for f in faces]
        starts = np.cumsum([0] + [len(r) for r in rings])
        pts = np.vstack(rings) if rings else np.zeros((0, 3))
        normals = np.array([f.normal for f in faces]).reshape(-1, 3)
        origins = np.array([f.origin for f in faces]).reshape(-1, 3)
        lo = np.array([r.min(0) for r in rings]).reshape(-1, 3)
        hi = np.array([r.max(0) for r in rings]).reshape(-1, 3)
        st_lo = np.array([f.outer.min(0) for f in faces]).reshape(-1, 2)
        st_hi = np.array([f.outer.max(0) for f in faces]).reshape(-1, 2)
        curved = [cf for cf in part.curved_faces if len(cf.points)]
        c_lo = np.array([cf.points.min(0) for cf in curved]).reshape(-1, 3)
        c_hi = np.array([cf.points.max(0) for cf in curved]).reshape(-1, 3)
        g_lo = np.array([lo[k:k + _GROUP].min(0) for k in range(0, len(lo), _GROUP)]).reshape(-1, 3)
        g_hi = np.array([hi[k:k + _GROUP].max(0) for k in range(0, len(hi), _GROUP)]).reshape(-1, 3)
        cache = _FaceIndex(pts, starts, normals, origins, (lo + hi) / 2, (hi - lo) / 2,
                           (g_lo + g_hi) / 2, (g_hi - g_lo) / 2,
                           {id(f): k for k, f in enumerate(faces)}, st_lo, st_hi, curved,
                           (c_lo + c_hi) / 2, (c_hi - c_lo) / 2)
        object.__setattr__(part, "_face_index", cache)
    return cache


def _in_slab(centres: np.ndarray, halves: np.ndarray, n: np.ndarray, base: float, gap: float,
             clearance: float) -> np.ndarray:
    """Indices of the boxes that may reach ``gap <= n . x - base <= clearance``.

    A box rejected here has no point in the slab (the slack covers rounding).
    """
    dc, reach = centres @ n - base, halves @ np.abs(n)
    slack = _SLACK * (1.0 + np.abs(dc) + reach)
    return np.nonzero((dc + reach >= gap - slack) & (dc - reach <= clearance + slack))[0]


def _ring_extent(pts: np.ndarray, starts: np.ndarray, faces: np.ndarray, n: np.ndarray,
                 base: float) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest ``n . x - base`` over the rings of ``faces`` (a gather, no loop)."""
    lengths = starts[faces + 1] - starts[faces]
    offsets = np.cumsum(lengths) - lengths
    idx = np.arange(int(lengths.sum())) + np.repeat(starts[faces] - offsets, lengths)
    v = pts[idx] @ n - base
    return np.minimum.reduceat(v, offsets), np.maximum.reduceat(v, offsets)


def _shadow(face: PlanarFace, part_idx: int, assembly: Assembly, clearance: float, gap: float,
            tol: Tolerances, prism_box, bboxes: np.ndarray):
    """Union of the projections of other parts lying in the approach slab.

    A solid's shadow is covered by the shadows of its faces that are not
    parallel to the approach direction, so only those are projected.  Only
    faces whose bounding box meets the approach prism's can shade the face
    (a point of the slab above the face lies in the prism), so the others
    are rejected by one vector test before any projection.
    """
    n = face.normal
    base = float(n @ face.origin)
    shapes = []
    near = list(_near_parts(bboxes, prism_box, part_idx)) + [part_idx]  # overhangs of its own
    for j in near:
        other = assembly.parts[j]
        fx = _face_index(other)
        if 0 < len(fx.normals) <= _GROUP:
            # Few faces: one pass over them is cheaper than the vector tests.
            d = fx.pts @ n - base
            tilt = np.abs(fx.normals @ n)
            me = fx.position.get(id(face), -1) if j == part_idx else -1
            ks, lows, highs = [], [], []
            for k in range(len(fx.normals)):
                if tilt[k] < tol.unit_zero or k == me:
                    continue  # edge-on (no area in the shadow), or the face itself
                dk = d[fx.starts[k]:fx.starts[k + 1]]
                ks.append(k)
                lows.append(dk.min())
                highs.append(dk.max())
            ks, dmin, dmax = np.array(ks, dtype=int), np.array(lows), np.array(highs)
        elif len(fx.normals):
            # Bounding-box range along n: a group of faces, then a face, outside the slab
            # there is outside it exactly.
            ks = _in_slab(fx.group_centres, fx.group_halves, n, base, gap, clearance)
            ks = (ks[:, None] * _GROUP + np.arange(_GROUP)).ravel()
            ks = ks[ks < len(fx.normals)]
            ks = ks[_in_slab(fx.centres[ks], fx.halves[ks], n, base, gap, clearance)]
            ks = ks[np.abs(fx.normals[ks] @ n) >= tol.unit_zero]  # edge-on: no area
            if j == part_idx:
                ks = ks[ks != fx.position.get(id(face), -1)]  # not the face itself
            dmin, dmax = _ring_extent(fx.pts, fx.starts, ks, n, base) if len(ks) else ((), ())
        else:
            ks = ()
        if len(ks):
            keep = (dmax >= gap) & (dmin <= clearance)  # else entirely outside the approach slab
            for k, lo, hi in zip(ks[keep], dmin[keep], dmax[keep]):
                P = fx.pts[fx.starts[k]:fx.starts[k + 1]]
                if lo < gap or hi > clearance:
                    P = _clip_polygon_slab(P, n, base, gap, clearance)
                if len(P) >= 3:
                    poly = Polygon(face.to_plane(P))
                    if poly.area > 0:
                        shapes.append(poly)
        if fx.curved:
            for c in _in_slab(fx.curved_centres, fx.curved_halves, n, base, gap, clearance):
                cf = fx.curved[c]
                d = cf.points @ n - base
                inside = (d > gap) & (d <= clearance)
                if np.count_nonzero(inside) >= 1:
                    st = face.to_plane(cf.points[inside])
                    hull = shapely.convex_hull(shapely.multipoints(st))
                    shapes.append(hull.buffer(max(cf.radius * 0.3, gap)))
    if not shapes:
        return None
    try:
        return unary_union(shapes)
    except Exception:  # noqa: BLE001 - GEOS rejects an invalid ring: repair and retry
        return unary_union([make_valid(g) for g in shapes])


def convex_pieces(poly, axis_tol: float = Tolerances.convexity) -> list[Polygon]:
    """Split a polygon (with holes) into convex pieces.

    Vertical slabs through every vertex give trapezoids, which are convex;
    neighbouring pieces are then merged while their union stays convex.

    Parameters
    ----------
    poly : shapely Polygon or MultiPolygon
    axis_tol : float
        ``Tolerances.convexity``: slabs narrower than this are dropped, and
        a polygon is convex when its hull's area exceeds its own by at most
        this fraction.

    Returns
    -------
    list of Polygon
    """
    polys = list(poly.geoms) if isinstance(poly, MultiPolygon) else [poly]
    out: list[Polygon] = []
    for p in polys:
        if p.is_empty or p.area <= 0:
            continue
        if abs(p.convex_hull.area - p.area) <= axis_tol * max(p.area, 1e-30) and not p.interiors:
            out.append(p)
            continue
        xs = [x for ring in [p.exterior, *p.interiors] for x, _ in ring.coords]
        xs = np.unique(np.round(xs, 12))
        miny, maxy = p.bounds[1] - 1, p.bounds[3] + 1
        wide = np.diff(xs) > axis_tol
        # Every slab's box and its intersection with the polygon by one GEOS call each
        # (the same geometries as one ``box`` and one ``intersection`` per slab).
        boxes = shapely.box(xs[:-1][wide], miny, xs[1:][wide], maxy)
        slabs: list[list[Polygon]] = []
        for piece in shapely.intersection(p, boxes):
            parts = [g for g in getattr(piece, "geoms", [piece]) if g.geom_type == "Polygon" and g.area > 0]
            slabs.append(parts)
        out.extend(_merge_convex(slabs, axis_tol))
    return out


def _merge_convex(slabs: list[list[Polygon]], convexity: float) -> list[Polygon]:
    """Greedy left-to-right merge of slab pieces whose union stays convex."""
    done: list[Polygon] = []
    open_: list[Polygon] = []
    for pieces in slabs:
        new_open: list[Polygon] = []
        used = [False] * len(open_)
        for piece in pieces:
            merged = False
            for k, cur in enumerate(open_):
                if used[k] or not cur.intersects(piece):
                    continue
                u = cur.union(piece)
                if u.geom_type == "Polygon" and abs(u.convex_hull.area - u.area) <= convexity * u.area:
                    new_open.append(u.simplify(0))
                    used[k] = True
                    merged = True
                    break
            if not merged:
                new_open.append(piece)
        done.extend(c for k, c in enumerate(open_) if not used[k])
        open_ = new_open
    return done + open_


def _ccw(piece: Polygon) -> tuple[Polygon, np.ndarray]:
    """A convex piece oriented counter-clockwise, and its ring without the closing point.

    The same polygon as ``orient(piece, 1.0)`` (a reversed ring keeps its
    first point), decided by one shoelace sum instead of shapely's Python
    loop.  A reversed piece without holes is built by one ``shapely.polygons``
    call (the same GEOS polygon as the ``Polygon`` constructor builds).
    """
    full = np.asarray(piece.exterior.coords)
    x, y = full[:, 0], full[:, 1]
    if float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])) < 0:
        full = full[::-1]
        holes = piece.interiors
        piece = (Polygon(full, [ring.coords for ring in holes]) if len(holes)
                 else shapely.polygons(full))
    return piece, full[:-1]


def _halfplanes(ring: np.ndarray) -> np.ndarray:
    """``(a_s, a_t, b)`` rows for a counter-clockwise convex ring.

    All edges at once; the norms and products are batched 2-vector matrix
    products, which round exactly as one ``np.linalg.norm`` and one ``@``
    per edge do (the same rows bit for bit).
    """
    ring = np.asarray(ring, dtype=float)
    e = np.roll(ring, -1, axis=0) - ring
    n = np.column_stack((e[:, 1], -e[:, 0]))  # outward for counter-clockwise
    ln = np.sqrt((n[:, None, :] @ n[:, :, None])[:, 0, 0])
    keep = ~(ln < 1e-12)
    n, p = n[keep] / ln[keep, None], ring[keep]
    b = (n[:, None, :] @ p[:, :, None])[:, 0, 0]
    return np.column_stack((n, b)) if len(n) else np.array([])


def build_candidates(
    assembly: Assembly,
    contacts: list[Contact],
    gap: float,
    settings: RegionSettings,
    tol: Tolerances | None = None,
    lazy: bool = False,
) -> CandidateSet:
    """Candidate regions and sample points for fixels.

    Under a run deadline (:func:`fixturing.core.budget.run_deadline`) the
    stage takes at most :data:`fixturing.core.budget.CANDIDATE_SHARE` of the
    time left: the faces are then visited spread over the parts and over
    each part's surface (so that a partial set still surrounds them), and
    when time runs out the faces not visited are left out and
    ``CandidateSet.cut_short`` says so.  The regions found are those a full
    run finds on the same faces, in the same order.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        Contacts between parts (their patches are not open).
    gap : float
        Contact gap tolerance (mm).
    settings : RegionSettings
    tol : Tolerances, optional
        Thresholds of the region geometry (defaults when not given; the gap
        is ``gap``).
    lazy : bool
        Leave the regions of the open planar faces (not forbidden, with an
        allowed approach) unbuilt: ``CandidateSet.lazy`` holds them, and
        :meth:`CandidateSet.build_faces` builds them on demand (the regions
        of a face are those a full run finds).  Ignored under a deadline.

    Returns
    -------
    CandidateSet
    """
    tol = tol or Tolerances()
    forbid_parts, forbid_faces = parse_forbidden(assembly, settings.forbid)
    clearance = settings.clearance if settings.clearance > 0 else 0.5 * _typical_size(assembly)
    cs = CandidateSet()
    bboxes = np.array([p.bbox for p in assembly.parts]).reshape(-1, 6)
    by_part: dict[int, list[Contact]] = {}
    for c in contacts:
        by_part.setdefault(c.a, []).append(c)
        if c.b >= 0 and c.b != c.a:
            by_part.setdefault(c.b, []).append(c)
    # One work item per face, in the order of the result: (part, planar?, face).
    items: list[tuple[int, bool, PlanarFace | CurvedFace]] = []
    for i in assembly.movable:
        part = assembly.parts[i]
        if i in forbid_parts:
            items.append((i, True, None))
            continue
        items.extend((i, True, f) for f in part.planar_faces)
        items.extend((i, False, f) for f in part.curved_faces)
    # Samples that may become fixel points: on faces not forbidden, with an
    # allowed approach (the ray and contact tests come later, face by face).
    counts = [len(f.points) if not settings.approach
              else sum(_approach_ok(n, settings.approach) for n in f.normals)
              for i, planar, f in items if not planar and (i, f.name) not in forbid_faces]
    cap = sample_cap(counts, settings.max_samples)
    if cap is not None:
        where = " facing an allowed approach" if settings.approach else ""
        cs.thinned = (f"candidate regions: the curved faces have {sum(counts)} sample points{where}, "
                      f"more than {settings.max_samples}; at most {cap} of each face's (its extremes, "
                      "then spread over it) were offered as fixel points")
    end = budget.stage_end(budget.CANDIDATE_SHARE)
    if lazy and end is None:
        cs.lazy = LazyFaces(assembly, by_part, gap, clearance, settings, tol, bboxes)
    done: list[tuple[list, list, dict] | None] = [None] * len(items)
    visited = 0
    for k in (range(len(items)) if end is None else _spread_order(items)):
        if end is not None and time.perf_counter() > end:
            break
        i, planar, face = items[k]
        part = assembly.parts[i]
        if (cs.lazy is not None and planar and face is not None and (i, face.name) not in forbid_faces
                and _approach_ok(face.normal, settings.approach)):
            cs.lazy.pending[k] = (i, face)
            done[k] = ([], [], {})
        elif face is None:
            done[k] = ([], [], {part.name: "part forbidden"})
        elif (i, face.name) in forbid_faces:
            done[k] = ([], [], {f"{part.name}.{face.name}": "face forbidden"})
        elif planar:
            done[k] = _face_regions(assembly, i, face, by_part.get(i, []), gap, clearance,
                                    settings, tol, bboxes)
        else:
            done[k] = ([], _curved_samples(assembly, i, face, by_part.get(i, []), gap, clearance,
                                           settings, bboxes, cap), {})
        visited += 1
    for item in done:
        if item is not None:
            cs.regions.extend(item[0])
            cs.samples.extend(item[1])
            cs.excluded.update(item[2])
    if cs.lazy is not None:
        cs.lazy.faces = len(cs.lazy.pending)
    if visited < len(items):
        cs.cut_short = (f"candidate regions: the time limit stopped the stage after {visited} of "
                        f"{len(items)} faces; fixels were sought on those faces only")
    return cs


def _spread_order(items: list) -> list[int]:
    """Item indices taking the parts in turn, each part's faces in bit-reversed order.

    Any prefix then covers every part, and each part's faces evenly (face
    numbers follow the surface, so a plain prefix would cover one side).
    """
    by_part: dict[int, list[int]] = {}
    for k, item in enumerate(items):
        by_part.setdefault(item[0], []).append(k)
    queues = []
    for ks in by_part.values():
        bits = max(1, (len(ks) - 1).bit_length())
        rev = sorted(range(len(ks)), key=lambda r: int(format(r, f"0{bits}b")[::-1], 2))
        queues.append([ks[r] for r in rev])
    order = []
    for r in range(max((len(q) for q in queues), default=0)):
        order.extend(q[r] for q in queues if r < len(q))
    return order


def _face_regions(assembly: Assembly, i: int, face: PlanarFace, contacts: list[Contact], gap: float,
                  clearance: float, settings: RegionSettings, tol: Tolerances,
                  bboxes: np.ndarray) -> tuple[list[Region], list, dict[str, str]]:
    """The regions of one planar face, or why it has none."""
    key = f"{assembly.parts[i].name}.{face.name}"
    if not _approach_ok(face.normal, settings.approach):
        return [], [], {key: "approach direction not allowed"}
    face_poly = _face_polygon(face)
    open_poly = face_poly
    patches = _contact_patches(face, i, contacts, gap, tol)
    if patches is not None:
        open_poly = open_poly.difference(patches)
    ring3 = face.vertices3d()
    prism = np.r_[ring3.min(0), ring3.max(0)]
    far = ring3 + face.normal * clearance
    prism = np.r_[np.minimum(prism[:3], far.min(0)), np.maximum(prism[3:], far.max(0))]
    shadow = _shadow(face, i, assembly, clearance, gap, tol, prism, bboxes)
    if shadow is not None:
        open_poly = open_poly.difference(shadow)
    size = float(np.sqrt(max(face_poly.area, 0.0)))
    shrink = settings.tip_radius + settings.margin * size
    if shrink > 0:
        open_poly = open_poly.buffer(-shrink, join_style=2)
    if open_poly.is_empty or open_poly.area <= (gap * gap):
        return [], [], {key: "no open, reachable area left" + (
            f" after shrinking by the tip radius {settings.tip_radius:g} mm"
            if settings.tip_radius > 0 else "")}
    pieces, rings = [], []
    for piece in convex_pieces(open_poly, tol.convexity):
        piece, ring = _ccw(piece)
        if len(ring) >= 3:
            pieces.append(piece)
            rings.append(ring)
    if not pieces:
        return [], [], {}
    # Areas and centroids of all pieces by one GEOS call each (the same values).
    areas = shapely.area(pieces)
    centroids = shapely.centroid(pieces)
    cents = np.column_stack((shapely.get_x(centroids), shapely.get_y(centroids)))
    origins = face.to_global(cents)
    out = []
    for ring, area, c2, origin in zip(rings, areas, cents, origins):
        if area <= gap * gap:
            continue
        ring = ring - c2
        out.append(Region(
            part=i, face=face.name, origin=origin.copy(), normal=-face.normal,
            e1=face.e1, e2=face.e2, polygon=ring, halfplanes=_halfplanes(ring),
            area=float(area),
        ))
    return out, [], {}


def _typical_size(assembly: Assembly) -> float:
    sizes = [p.size for p in assembly.parts if not p.fixed]
    return float(np.median(sizes)) if sizes else 1.0


def _curved_samples(assembly, i, cf: CurvedFace, contacts, gap, clearance, settings,
                    bboxes, cap: int | None = None) -> list[SamplePoint]:
    """The open, reachable samples of one curved face (at most ``cap``, in face order).

    With a cap the samples are tested in :func:`sample_order` (extremes
    first, then spread) until ``cap`` of them pass.
    """
    contact_pts = [c.points for c in contacts if i in (c.a, c.b)]
    cpts = np.vstack(contact_pts) if contact_pts else np.zeros((0, 3))
    thin = cap is not None and len(cf.points) > cap
    order = sample_order(cf.points, cf.normals) if thin else range(len(cf.points))
    keep = []
    for k in order:
        p, n = cf.points[k], cf.normals[k]
        if not _approach_ok(n, settings.approach):
            continue
        if len(cpts) and np.min(np.linalg.norm(cpts - p, axis=1)) <= max(settings.tip_radius, 2 * gap):
            continue
        if _ray_blocked(assembly, i, p, n, clearance, gap, bboxes):
            continue
        keep.append(k)
        if thin and len(keep) >= cap:
            break
    return [SamplePoint(i, cf.name, cf.points[k].copy(), -cf.normals[k]) for k in sorted(keep)]


def sample_cap(counts: list[int], budget_total: int) -> int | None:
    """Samples each curved face may keep so that all keep about ``budget_total``.

    Parameters
    ----------
    counts : list of int
        Sample points of each curved face that may carry fixels.
    budget_total : int
        The model's bound (:data:`MAX_CURVED_SAMPLES`); 0 or less: no bound.

    Returns
    -------
    int or None
        None when the faces have at most ``budget_total`` samples in all
        (every sample is kept: small models are unchanged).  Else the
        largest cap ``c`` (at least :data:`MIN_FACE_SAMPLES`) with
        ``sum(min(n, c)) <= budget_total``: faces with fewer samples keep
        them all, the larger ones are thinned to ``c``.
    """
    n = np.asarray(counts, dtype=np.int64)
    if budget_total <= 0 or int(n.sum()) <= budget_total:
        return None
    lo, hi = 0, int(n.max())  # sum(min(n, lo)) <= budget_total < sum(min(n, hi))
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if int(np.minimum(n, mid).sum()) <= budget_total:
            lo = mid
        else:
            hi = mid
    return max(lo, MIN_FACE_SAMPLES)


def sample_order(points: np.ndarray, normals: np.ndarray):
    """Indices of a curved face's samples: its extremes first, then farthest first.

    The extremes are the samples of least and greatest x, y and z, then of
    least and greatest normal component along each axis (the corners of
    the face and the directions it can be pushed in, what a fixel LP's
    vertex picks).  Then each next index is the sample farthest from those
    taken, in position (relative to the face's size) and normal together.

    Parameters
    ----------
    points, normals : (k, 3) arrays

    Yields
    ------
    int
    """
    n = len(points)
    if n == 0:
        return
    size = max(float(np.linalg.norm(np.ptp(points, axis=0))), 1e-12)
    X = np.hstack([points / size, normals])
    taken = np.zeros(n, dtype=bool)
    dist = np.full(n, np.inf)
    seeds = np.r_[np.argmin(points, axis=0), np.argmax(points, axis=0),
                  np.argmin(normals, axis=0), np.argmax(normals, axis=0)]
    for k in seeds:
        if not taken[k]:
            taken[k] = True
            dist = np.minimum(dist, np.linalg.norm(X - X[k], axis=1))
            yield int(k)
    while not taken.all():
        k = int(np.argmax(np.where(taken, -1.0, dist)))
        taken[k] = True
        dist = np.minimum(dist, np.linalg.norm(X - X[k], axis=1))
        yield k


def _ray_blocked(assembly: Assembly, i: int, p: np.ndarray, n: np.ndarray, clearance: float,
                 gap: float, bboxes: np.ndarray) -> bool:
    """True if the segment from p along n for the clearance meets another part's faces.

    The planes the segment clearly does not cross, and the faces whose
    in-plane bounding box the crossing point clearly misses, are rejected
    by vector tests; the faces left get the exact test.
    """
    q0, q1 = p + n * gap * 2, p + n * clearance
    for j in _near_parts(bboxes, np.r_[np.minimum(q0, q1), np.maximum(q0, q1)], i):
        other = assembly.parts[j]
        fx = _face_index(other)
        if not len(fx.normals):
            continue
        d0 = np.einsum("ij,ij->i", q0 - fx.origins, fx.normals)
        d1 = np.einsum("ij,ij->i", q1 - fx.origins, fx.normals)
        slack = _SLACK * (1.0 + np.abs(d0) + np.abs(d1))
        maybe = ~(((d0 > slack) & (d1 > slack)) | ((d0 < -slack) & (d1 < -slack)))
        for k in np.nonzero(maybe)[0]:
            f = other.planar_faces[k]
            d0k, d1k = (q0 - f.origin) @ f.normal, (q1 - f.origin) @ f.normal
            if (d0k > 0) == (d1k > 0):
                continue
            x = q0 + (q1 - q0) * (d0k / (d0k - d1k))
            st = f.to_plane(x[None])[0]
            reach = gap + _SLACK * (1.0 + float(np.max(np.abs(st))))
            if np.any(st < fx.st_lo[k] - reach) or np.any(st > fx.st_hi[k] + reach):
                continue  # farther than the gap from the face's bounding box
            if fx.polygon(other, k).distance(Point(st)) <= gap:
                return True
    return False


#: Relative slack of the vector rejection tests (far above rounding, far
#: below any gap): what they cannot reject gets the exact test.
_SLACK = 1e-9
