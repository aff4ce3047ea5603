"""Candidate regions for fixels: open, reachable, allowed, convex pieces.

For every movable part and planar face: the face polygon minus the patches
in contact with other parts, minus the "shadow" of every part that stands in
the way of a fixture element approaching along the outward normal for the
clearance length, shrunk by the fixel tip radius (fixels of non-zero size,
Wentink et al.) and decomposed into convex pieces.  Curved faces give
sampled candidate points with their normals (Wolter & Trinkle, sec. 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import LineString, MultiPoint, MultiPolygon, Point, Polygon
from shapely.geometry import box as shp_box
from shapely.ops import unary_union
from shapely.validation import make_valid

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
    """

    forbid: list[str] = field(default_factory=list)
    approach: list[str] = field(default_factory=list)
    tip_radius: float = 0.0
    clearance: float = 0.0
    margin: float = 0.02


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


def _rings3d(part: Part) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All outer rings of a part's planar faces, stacked (cached on the part).

    Returns the points (m, 3), the start offset of each face's ring (f + 1)
    and the face normals (f, 3).
    """
    cache = getattr(part, "_ring_cache", None)
    if cache is None:
        rings = [f.vertices3d() for f in part.planar_faces]
        starts = np.cumsum([0] + [len(r) for r in rings])
        pts = np.vstack(rings) if rings else np.zeros((0, 3))
        normals = np.array([f.normal for f in part.planar_faces]).reshape(-1, 3)
        cache = (pts, starts, normals)
        object.__setattr__(part, "_ring_cache", cache)
    return cache


def _shadow(face: PlanarFace, part_idx: int, assembly: Assembly, clearance: float, gap: float,
            tol: Tolerances, prism_box, bboxes: np.ndarray):
    """Union of the projections of other parts lying in the approach slab.

    A solid's shadow is covered by the shadows of its faces that are not
    parallel to the approach direction, so only those are projected.
    """
    n = face.normal
    base = float(n @ face.origin)
    shapes = []
    near = list(_near_parts(bboxes, prism_box, part_idx)) + [part_idx]  # overhangs of its own
    for j in near:
        other = assembly.parts[j]
        pts, starts, normals = _rings3d(other)
        if len(pts):
            d = pts @ n - base
            tilt = np.abs(normals @ n)
            for k in range(len(starts) - 1):
                if tilt[k] < tol.unit_zero or (j == part_idx and other.planar_faces[k] is face):
                    continue  # edge-on (no area in the shadow), or the face itself
                dk = d[starts[k]:starts[k + 1]]
                if dk.max() < gap or dk.min() > clearance:
                    continue  # entirely outside the approach slab
                P = pts[starts[k]:starts[k + 1]]
                if dk.min() < gap or dk.max() > clearance:
                    P = _clip_polygon_slab(P, n, base, gap, clearance)
                if len(P) >= 3:
                    poly = Polygon(face.to_plane(P))
                    if poly.area > 0:
                        shapes.append(poly)
        for cf in other.curved_faces:
            dc = cf.points @ n - base
            inside = (dc > gap) & (dc <= clearance)
            if np.count_nonzero(inside) >= 1:
                st = face.to_plane(cf.points[inside])
                shapes.append(MultiPoint(st).convex_hull.buffer(max(cf.radius * 0.3, gap)))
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
        slabs: list[list[Polygon]] = []
        for x0, x1 in zip(xs[:-1], xs[1:]):
            if x1 - x0 <= axis_tol:
                continue
            piece = p.intersection(shp_box(x0, miny, x1, maxy))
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
    first point), decided by one shoelace sum instead of shapely's Python loop.
    """
    full = np.asarray(piece.exterior.coords)
    x, y = full[:, 0], full[:, 1]
    if float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])) < 0:
        full = full[::-1]
        piece = Polygon(full, [ring.coords for ring in piece.interiors])
    return piece, full[:-1]


def _halfplanes(ring: np.ndarray) -> np.ndarray:
    """``(a_s, a_t, b)`` rows for a counter-clockwise convex ring."""
    rows = []
    k = len(ring)
    for i in range(k):
        p, q = ring[i], ring[(i + 1) % k]
        e = q - p
        n = np.array([e[1], -e[0]])  # outward for counter-clockwise
        ln = np.linalg.norm(n)
        if ln < 1e-12:
            continue
        n = n / ln
        rows.append([n[0], n[1], float(n @ p)])
    return np.array(rows)


def build_candidates(
    assembly: Assembly,
    contacts: list[Contact],
    gap: float,
    settings: RegionSettings,
    tol: Tolerances | None = None,
) -> CandidateSet:
    """Candidate regions and sample points for fixels.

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
    for i in assembly.movable:
        part = assembly.parts[i]
        if i in forbid_parts:
            cs.excluded[part.name] = "part forbidden"
            continue
        for face in part.planar_faces:
            key = f"{part.name}.{face.name}"
            if (i, face.name) in forbid_faces:
                cs.excluded[key] = "face forbidden"
                continue
            if not _approach_ok(face.normal, settings.approach):
                cs.excluded[key] = "approach direction not allowed"
                continue
            face_poly = _face_polygon(face)
            open_poly = face_poly
            patches = _contact_patches(face, i, by_part.get(i, []), gap, tol)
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
                cs.excluded[key] = "no open, reachable area left" + (
                    f" after shrinking by the tip radius {settings.tip_radius:g} mm"
                    if settings.tip_radius > 0 else "")
                continue
            for piece in convex_pieces(open_poly, tol.convexity):
                piece, ring = _ccw(piece)
                if len(ring) < 3 or piece.area <= gap * gap:
                    continue
                c2 = np.asarray(piece.centroid.coords)[0]
                origin = face.to_global(c2[None])[0]
                ring = ring - c2
                cs.regions.append(Region(
                    part=i, face=face.name, origin=origin, normal=-face.normal,
                    e1=face.e1, e2=face.e2, polygon=ring, halfplanes=_halfplanes(ring),
                    area=float(piece.area),
                ))
        for cf in part.curved_faces:
            key = f"{part.name}.{cf.name}"
            if (i, cf.name) in forbid_faces:
                cs.excluded[key] = "face forbidden"
                continue
            cs.samples.extend(_curved_samples(assembly, i, cf, by_part.get(i, []), gap, clearance,
                                              settings, bboxes))
    return cs


def _typical_size(assembly: Assembly) -> float:
    sizes = [p.size for p in assembly.parts if not p.fixed]
    return float(np.median(sizes)) if sizes else 1.0


def _curved_samples(assembly, i, cf: CurvedFace, contacts, gap, clearance, settings,
                    bboxes) -> list[SamplePoint]:
    out = []
    contact_pts = [c.points for c in contacts if i in (c.a, c.b)]
    cpts = np.vstack(contact_pts) if contact_pts else np.zeros((0, 3))
    for p, n in zip(cf.points, cf.normals):
        if not _approach_ok(n, settings.approach):
            continue
        if len(cpts) and np.min(np.linalg.norm(cpts - p, axis=1)) <= max(settings.tip_radius, 2 * gap):
            continue
        if _ray_blocked(assembly, i, p, n, clearance, gap, bboxes):
            continue
        out.append(SamplePoint(i, cf.name, p.copy(), -n))
    return out


def _ray_blocked(assembly: Assembly, i: int, p: np.ndarray, n: np.ndarray, clearance: float,
                 gap: float, bboxes: np.ndarray) -> bool:
    """True if the segment from p along n for the clearance meets another part's faces."""
    q0, q1 = p + n * gap * 2, p + n * clearance
    for j in _near_parts(bboxes, np.r_[np.minimum(q0, q1), np.maximum(q0, q1)], i):
        other = assembly.parts[j]
        for f in other.planar_faces:
            d0, d1 = (q0 - f.origin) @ f.normal, (q1 - f.origin) @ f.normal
            if (d0 > 0) == (d1 > 0):
                continue
            x = q0 + (q1 - q0) * (d0 / (d0 - d1))
            if _face_polygon(f).distance(Point(f.to_plane(x[None])[0])) <= gap:
                return True
    return False
