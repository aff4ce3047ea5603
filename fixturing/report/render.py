"""Pictures of an assembly, its fixels and its fall-down motion.

The pictures are drawn with matplotlib's object API (:class:`Figure` with an
Agg canvas).  :mod:`matplotlib.pyplot` is never imported, so the process's
global backend (FreeCAD's Qt backend, say) is neither needed nor changed,
and rendering works without a display.

matplotlib is an optional dependency of the workbench: it is imported inside
:func:`render_assembly`, which raises :class:`ImportError` when it is
missing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from ..core.colors import LOCATOR_GREY, is_zero_force
from ..core.colors import STOPS as FORCE_STOPS
from ..core.colors import force_colors as pin_force_colors
from ..core.colors import force_range as pin_force_range
from ..core.model import Assembly, Contact, CurvedFace, Part

#: Above this many parts only bounding boxes are drawn.
MAX_DETAILED_PARTS = 300

#: Colours of movable parts, cycled by movable index (grey is for fixed parts).
PART_COLORS = (
    "#1f77b4", "#2ca02c", "#17becf", "#9467bd", "#8c564b",
    "#bcbd22", "#e377c2", "#d62728", "#ff7f0e",
)
FIXED_COLOR = "#a6a6a6"
EDGE_COLOR = "#303030"
MOTION_COLOR = "#d62728"



def part_color(assembly: Assembly, index: int) -> str:
    """Colour of part ``index``: grey when fixed, else by movable index.

    Parameters
    ----------
    assembly : Assembly
    index : int

    Returns
    -------
    str
        A ``#rrggbb`` colour.
    """
    if assembly.parts[index].fixed:
        return FIXED_COLOR
    k = assembly.movable.index(index)
    return PART_COLORS[k % len(PART_COLORS)]


#: Colour map of friction utilisation |f_t| / (mu f_n) at contact points:
#: green (no tangential load) through yellow to red (about to slip).
UTILISATION_CMAP = "RdYlGn_r"


def utilisation_colors(util: Sequence[float]) -> np.ndarray:
    """RGBA colours (n, 4) of contact points with the given utilisation (clipped to [0, 1])."""
    from matplotlib import colormaps

    u = np.nan_to_num(np.asarray(util, dtype=float), nan=0.0, posinf=1.0)
    return colormaps[UTILISATION_CMAP](np.clip(u, 0.0, 1.0))


def force_range(forces: Sequence[float]) -> tuple[float, float]:
    """Colour-bar limits (N) for the given fixel forces: ``(0, max)``."""
    top = max((float(f) for f in forces), default=0.0)
    return 0.0, top if top > 0 else 1.0


def fixel_colors(forces: Sequence[float]) -> np.ndarray:
    """RGBA colours (n, 4) of fixels with the given forces (N).

    The GUI's pin colours (:mod:`fixturing.core.colors`): the scale from the
    smallest to the largest loaded fixel, grey for locators that carry no
    load under gravity.  The colour bar of :func:`render_assembly` uses the
    same scale.
    """
    rgb = np.array(pin_force_colors(list(forces)), dtype=float).reshape(-1, 3)
    return np.column_stack([rgb, np.ones(len(rgb))])


def _force_cmap():
    from matplotlib.colors import LinearSegmentedColormap

    return LinearSegmentedColormap.from_list("fixel_force", [(t, c) for t, c in FORCE_STOPS])


# ---------------------------------------------------------------------------
# Geometry helpers


def _clip_polygon(poly: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Clip a planar 3-D polygon (k, 3) to the box ``lo <= x <= hi``.

    Sutherland-Hodgman against the six planes of the box; the result may be
    empty (shape ``(0, 3)``).
    """
    pts = poly
    for axis in range(3):
        for bound, sign in ((lo[axis], 1.0), (hi[axis], -1.0)):
            if len(pts) == 0:
                return pts
            d = sign * (pts[:, axis] - bound)  # >= 0 inside
            out = []
            n = len(pts)
            for i in range(n):
                p, q = pts[i], pts[(i + 1) % n]
                dp, dq = d[i], d[(i + 1) % n]
                if dp >= 0:
                    out.append(p)
                if (dp >= 0) != (dq >= 0):
                    t = dp / (dp - dq)
                    out.append(p + t * (q - p))
            pts = np.array(out).reshape(-1, 3)
    return pts


def _planar_polygons(part: Part, facing: np.ndarray | None = None) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Filled pieces and boundary loops of a part's planar faces.

    Faces without holes are filled as their outer polygon; faces with holes
    are triangulated in their plane and the triangles inside the face kept.
    With ``facing``, only faces whose outside looks towards that point are
    returned (used for cut fixed parts, whose far sides would float).
    """
    fills: list[np.ndarray] = []
    loops: list[np.ndarray] = []
    for face in part.planar_faces:
        if facing is not None and (facing - face.origin) @ face.normal <= 0:
            continue
        loops.append(face.to_global(face.outer))
        loops.extend(face.to_global(h) for h in face.holes if len(h) >= 3)
        if not face.holes:
            fills.append(face.to_global(face.outer))
            continue
        fills.extend(_holed_triangles(face))
    return fills, loops


def _holed_triangles(face) -> list[np.ndarray]:
    from matplotlib.path import Path as MplPath
    from matplotlib.tri import Triangulation

    rings = [face.outer, *[h for h in face.holes if len(h) >= 3]]
    st = np.vstack(rings)
    try:
        tri = Triangulation(st[:, 0], st[:, 1])
    except (RuntimeError, ValueError):
        return [face.to_global(face.outer)]
    centres = st[tri.triangles].mean(axis=1)
    inside = MplPath(face.outer).contains_points(centres)
    for h in rings[1:]:
        inside &= ~MplPath(h).contains_points(centres)
    return [face.to_global(st[t]) for t in tri.triangles[inside]]


def _curved_triangles(face: CurvedFace) -> list[np.ndarray]:
    """Triangles through a curved face's samples (empty when not possible).

    Cylinders, cones and spheres are unrolled to (arc length, height)
    coordinates, triangulated there, and the triangles that bridge gaps
    between samples (much longer than the typical triangle) dropped.
    """
    from matplotlib.tri import Triangulation

    P = face.points
    if len(P) < 4:
        return []
    if face.kind in ("cylinder", "cone") and face.axis_dir is not None:
        ax = face.axis_dir
        rel = P - face.axis_point
        v = rel @ ax
        radial = rel - np.outer(v, ax)
        e1 = radial[int(np.argmax(np.linalg.norm(radial, axis=1)))]
        e1 = e1 / max(np.linalg.norm(e1), 1e-300)
        e2 = np.cross(ax, e1)
        ang = np.arctan2(radial @ e2, radial @ e1)
        r = float(np.median(np.linalg.norm(radial, axis=1))) or 1.0
    elif face.kind == "sphere" and face.center is not None:
        rel = P - face.center
        r = float(np.median(np.linalg.norm(rel, axis=1))) or 1.0
        ang = np.arctan2(rel[:, 1], rel[:, 0])
        v = r * np.arcsin(np.clip(rel[:, 2] / r, -1.0, 1.0))
    else:
        return []
    # Put the seam in the widest angular gap; close full turns.
    order = np.sort(ang)
    gaps = np.diff(np.r_[order, order[0] + 2 * np.pi])
    k = int(np.argmax(gaps))
    ang = np.mod(ang - order[(k + 1) % len(order)], 2 * np.pi)
    idx = np.arange(len(P))
    positive = gaps[gaps > 1e-9]
    step = float(np.median(positive)) if len(positive) else 0.0
    if step > 0 and gaps[k] < 2.5 * step:
        wrap = ang < 0.5 * step
        ang = np.r_[ang, ang[wrap] + 2 * np.pi]
        v = np.r_[v, v[wrap]]
        idx = np.r_[idx, idx[wrap]]
    u = ang * r
    try:
        tri = Triangulation(u, v)
    except (RuntimeError, ValueError):
        return []
    corners = np.column_stack((u, v))[tri.triangles]
    longest = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).max(axis=1)
    keep = longest <= 2.0 * float(np.median(longest))
    return [P[idx[t]] for t in tri.triangles[keep]]


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    c = np.array([[lo[0], lo[1], lo[2]], [hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]],
                  [lo[0], hi[1], lo[2]], [lo[0], lo[1], hi[2]], [hi[0], lo[1], hi[2]],
                  [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]])
    pairs = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
             (0, 4), (1, 5), (2, 6), (3, 7)]
    return [c[[i, j]] for i, j in pairs]


def _focus_box(assembly: Assembly, fixel_points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Box around the movable parts and fixels, grown by a third of its size.

    Fixed parts (tables, base plates) are cut to this box so that they do
    not shrink the interesting parts to a few pixels.
    """
    movable = [assembly.parts[i].bbox for i in assembly.movable]
    boxes = np.array(movable or [p.bbox for p in assembly.parts])
    lo, hi = boxes[:, :3].min(0), boxes[:, 3:].max(0)
    if len(fixel_points):
        lo = np.minimum(lo, fixel_points.min(0))
        hi = np.maximum(hi, fixel_points.max(0))
    grow = max(0.35 * float(np.linalg.norm(hi - lo)), 1e-6)
    return lo - grow, hi + grow


# ---------------------------------------------------------------------------
# The picture


def _polyline_segments(lines: list[np.ndarray],
                       colors: list[tuple]) -> tuple[np.ndarray, list[tuple]]:
    """Split polylines of any lengths into one ``(n, 2, 3)`` array of segments.

    Parameters
    ----------
    lines : list of ndarray
        Polylines, each ``(k, 3)`` with ``k >= 2``.
    colors : list of tuple
        One RGBA colour per polyline.

    Returns
    -------
    segments : ndarray
        ``(n, 2, 3)``: every consecutive pair of points of every polyline.
    segment_colors : list of tuple
        The colour of each segment's polyline.

    Notes
    -----
    matplotlib 3.10's ``Line3DCollection`` handling turns the segments into
    one array, which fails for polylines of unequal length; segments of two
    points each draw the same lines on every matplotlib version.
    """
    segs = [np.stack((ln[:-1], ln[1:]), axis=1) for ln in lines if len(ln) >= 2]
    seg_colors = [c for ln, c in zip(lines, colors) if len(ln) >= 2 for _ in range(len(ln) - 1)]
    if not segs:
        return np.zeros((0, 2, 3)), []
    return np.concatenate(segs), seg_colors


def _add_3d(ax, collection) -> None:
    """Add a 3-D collection without letting it change the axis limits.

    The limits are set from everything drawn afterwards; matplotlib 3.10
    autoscales in ``add_collection3d`` by default (``autolim``), older
    versions have no such argument and never autoscale there.
    """
    import inspect

    if "autolim" in inspect.signature(ax.add_collection3d).parameters:
        ax.add_collection3d(collection, autolim=False)
    else:
        ax.add_collection3d(collection)


def render_assembly(
    assembly: Assembly,
    *,
    fixels: Iterable = (),
    contacts: Iterable[Contact] = (),
    motion: Iterable = (),
    utilisation: Sequence[float] | None = None,
    path: str | Path,
    title: str = "",
    view: tuple[float, float] = (25.0, -60.0),
    size_px: tuple[int, int] = (900, 700),
    crop_fixed: bool = True,
    dpi: int = 100,
    elements: Iterable = (),
) -> Path:
    """Draw the assembly as a 3-D view and save it as a PNG file.

    Parameters
    ----------
    assembly : Assembly
    fixels : iterable of Fixel
        Drawn as pins outside their part, from ``point - normal * length``
        to ``point``, coloured by force with a colour bar in N and numbered
        as in the reports (1, 2, ...).
    contacts : iterable of Contact
        Their points are drawn as small black dots (fixel contacts, with
        ``b == -1``, are left out: fixels are drawn as pins).
    motion : iterable of PartMotion
        Fall-down motion: one arrow per moving part at its centre of mass,
        along its velocity.
    utilisation : sequence of float, optional
        Friction utilisation ``|f_t| / (mu f_n)`` of every point of the
        drawn ``contacts`` (in order): the points are then coloured from
        green (0) to red (1, about to slip), with a colour bar.
    path : str or Path
        Output PNG file; parent folders are created.
    title : str
        Title line; a note is added when the drawing is simplified.
    view : (elev, azim)
        Camera elevation and azimuth in degrees.
    size_px : (width, height)
        Image size in pixels.
    crop_fixed : bool
        Cut fixed parts to a box around the movable parts and fixels (a large
        table would otherwise make the parts tiny).
    dpi : int
        Resolution used to convert ``size_px`` into inches; does not change
        the pixel size.
    elements : iterable of FixtureElement
        Line and plane elements (:mod:`fixturing.core.elements`): plates
        and pin triangles as filled polygons, bars and V-block contact
        lines as thick lines, labelled E1, E2, ...

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ImportError
        matplotlib is not installed.

    Notes
    -----
    With more than :data:`MAX_DETAILED_PARTS` parts only bounding boxes are
    drawn, and the title says so.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize, to_rgba
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401 - registers "3d"
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fixels = list(fixels)
    motion = list(motion)
    contacts = [c for c in contacts if c.b >= 0]
    parts = assembly.parts
    detailed = len(parts) <= MAX_DETAILED_PARTS
    elements = list(elements)
    fixel_pts = np.array([f.point for f in fixels]).reshape(-1, 3)
    fixture_pts = np.vstack([fixel_pts] + [np.asarray(e.points) for e in elements])

    notes: list[str] = []
    if not parts:
        lo, hi = np.zeros(3), np.ones(3)
    elif crop_fixed:
        lo, hi = _focus_box(assembly, fixture_pts)
    else:
        boxes = np.array([p.bbox for p in parts])
        lo, hi = boxes[:, :3].min(0), boxes[:, 3:].max(0)
    cut = False

    # Faces (or bounding boxes) of every part, clipped to the focus box.
    fills: list[np.ndarray] = []
    fill_colors: list[tuple] = []
    lines: list[np.ndarray] = []
    line_colors: list[tuple] = []
    dots: list[np.ndarray] = []
    for i, part in enumerate(parts):
        color = part_color(assembly, i)
        face_rgba = to_rgba(color, 0.18 if part.fixed else 0.35)
        edge_rgba = to_rgba(EDGE_COLOR, 0.55 if part.fixed else 0.9)
        clip = part.fixed and crop_fixed
        if clip and (np.any(part.bbox[:3] < lo) or np.any(part.bbox[3:] > hi)):
            cut = cut or bool(np.all(part.bbox[3:] > lo) and np.all(part.bbox[:3] < hi))
        else:
            clip = False
        if not detailed:
            blo, bhi = part.bbox[:3], part.bbox[3:]
            if clip:
                blo, bhi = np.maximum(blo, lo), np.minimum(bhi, hi)
                if np.any(blo > bhi):
                    continue
            for e in _box_edges(blo, bhi):
                lines.append(e)
                line_colors.append(to_rgba(color, 0.9))
            continue
        part_fills, loops = _planar_polygons(part, 0.5 * (lo + hi) if clip else None)
        for cf in part.curved_faces:
            tris = _curved_triangles(cf)
            if tris:
                part_fills.extend(tris)
            else:
                dots.append(cf.points if not clip else cf.points[
                    np.all((cf.points >= lo) & (cf.points <= hi), axis=1)])
        for poly in part_fills:
            if clip:
                poly = _clip_polygon(poly, lo, hi)
                if len(poly) < 3:
                    continue
            fills.append(poly)
            fill_colors.append(face_rgba)
        for loop in loops:
            closed = np.vstack((loop, loop[:1]))
            if clip:
                closed = _clip_polygon(loop, lo, hi)
                if len(closed) < 2:
                    continue
                closed = np.vstack((closed, closed[:1]))
            lines.append(closed)
            line_colors.append(edge_rgba)
    if not detailed:
        notes.append(f"{len(parts)} parts: bounding boxes only")
    if cut:
        notes.append("fixed parts cut to the region of interest")

    # Extent of what is drawn, for the limits and the equal aspect ratio.
    drawn = [np.vstack(fills)] if fills else []
    drawn += [np.vstack(lines)] if lines else []
    drawn += [fixture_pts] if len(fixture_pts) else []
    drawn += [np.array([parts[i].com for i in assembly.movable]).reshape(-1, 3)]
    allp = np.vstack(drawn) if any(len(d) for d in drawn) else np.vstack((lo, hi))
    dlo, dhi = allp.min(0), allp.max(0)
    span = float(np.linalg.norm(dhi - dlo)) or 1.0
    pin_len = 0.09 * span
    if assembly.movable:
        smallest = min(parts[i].size for i in assembly.movable)
        pin_len = min(pin_len, max(0.8 * smallest, 0.04 * span))
    # The pins' outer ends must lie inside the limits too.
    if fixels:
        ends = np.array([f.point - f.normal * pin_len for f in fixels])
        dlo, dhi = np.minimum(dlo, ends.min(0)), np.maximum(dhi, ends.max(0))
    arrow_len = 0.25 * span
    if assembly.movable:
        typical = float(np.median([parts[i].size for i in assembly.movable]))
        arrow_len = min(arrow_len, max(1.2 * typical, 0.05 * span))
    if motion:
        speeds = [float(np.linalg.norm(m.v)) for m in motion]
        vmax = max(speeds) or 1.0
        tips = np.array([parts[m.part].com + arrow_len * m.v / vmax for m in motion])
        dlo, dhi = np.minimum(dlo, tips.min(0)), np.maximum(dhi, tips.max(0))
    pad = 0.03 * (float(np.max(dhi - dlo)) or 1.0)
    dlo, dhi = dlo - pad, dhi + pad
    ranges = np.maximum(dhi - dlo, 0.02 * float(np.max(dhi - dlo)))
    centre = 0.5 * (dlo + dhi)
    dlo, dhi = centre - ranges / 2, centre + ranges / 2

    width, height = size_px
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor="white")
    FigureCanvasAgg(fig)
    has_bar = bool(fixels)
    ax = fig.add_axes([0.0, 0.0, 0.86 if has_bar else 1.0, 0.92], projection="3d")
    ax.computed_zorder = False
    ax.set_proj_type("ortho")
    ax.view_init(elev=view[0], azim=view[1])

    if fills:
        _add_3d(ax, Poly3DCollection(fills, facecolors=fill_colors, edgecolors="none",
                                     linewidths=0, zorder=1))
    if lines:
        segs, seg_colors = _polyline_segments(lines, line_colors)
        _add_3d(ax, Line3DCollection(segs, colors=seg_colors, linewidths=0.8, zorder=2))
    if dots:
        pts = np.vstack(dots)
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1.5, c=EDGE_COLOR, alpha=0.5,
                   depthshade=False, zorder=2, linewidths=0)
    util_colors = None
    if contacts:
        cp = np.vstack([c.points for c in contacts])
        if utilisation is not None and len(utilisation) == len(cp):
            util_colors = utilisation_colors(utilisation)
            ax.scatter(cp[:, 0], cp[:, 1], cp[:, 2], s=22, c=util_colors, edgecolors="black",
                       linewidths=0.4, depthshade=False, zorder=3)
            sm = ScalarMappable(norm=Normalize(0.0, 1.0), cmap=colormaps[UTILISATION_CMAP])
            cax = fig.add_axes([0.80 if fixels else 0.885, 0.18, 0.022, 0.6])
            bar = fig.colorbar(sm, cax=cax)
            bar.set_label("friction utilisation |f_t| / (mu f_n)", fontsize=9)
            bar.ax.tick_params(labelsize=8)
        else:
            ax.scatter(cp[:, 0], cp[:, 1], cp[:, 2], s=6, c="black", depthshade=False, zorder=3,
                       linewidths=0)

    handles: list = []
    if any(p.fixed for p in parts):
        handles.append(Patch(facecolor=to_rgba(FIXED_COLOR, 0.4), edgecolor=EDGE_COLOR, label="fixed"))
    mov = assembly.movable
    for k, i in enumerate(mov[:8]):
        handles.append(Patch(facecolor=to_rgba(part_color(assembly, i), 0.5), edgecolor=EDGE_COLOR,
                             label=_short(parts[i].label or parts[i].name)))
    if len(mov) > 8:
        handles.append(Patch(facecolor="white", edgecolor="white", label=f"... {len(mov) - 8} more"))
    if contacts and util_colors is not None:
        handles.append(Line2D([], [], ls="", marker="o", ms=5, mfc=tuple(util_colors[int(np.argmax(
            np.nan_to_num(np.asarray(utilisation, dtype=float), posinf=1.0)))]), mec="black",
            label="contact point (colour: friction utilisation)"))
    elif contacts:
        handles.append(Line2D([], [], ls="", marker="o", ms=3, color="black", label="contact point"))

    if fixels:
        forces = [f.force for f in fixels]
        colors = fixel_colors(forces)
        segs = [np.array([f.point - f.normal * pin_len, f.point]) for f in fixels]
        _add_3d(ax, Line3DCollection(np.array(segs), colors=colors, linewidths=3.0, zorder=4))
        ax.scatter(fixel_pts[:, 0], fixel_pts[:, 1], fixel_pts[:, 2], s=42, c=colors,
                   edgecolors="black", linewidths=0.6, depthshade=False, zorder=5)
        if len(fixels) <= 40:
            for k, f in enumerate(fixels, start=1):
                q = f.point - f.normal * pin_len * 1.12
                ax.text(q[0], q[1], q[2], str(k), fontsize=7, ha="center", va="center", zorder=6,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})
        cmap = _force_cmap()
        loaded = pin_force_range(forces)
        vlo, vhi = loaded if loaded is not None else force_range(forces)
        sm = ScalarMappable(norm=Normalize(vlo, vhi if vhi > vlo else vlo + 1e-9), cmap=cmap)
        cax = fig.add_axes([0.885, 0.18, 0.022, 0.6])
        bar = fig.colorbar(sm, cax=cax)
        all_zero = max(forces) <= 0
        bar.set_label("fixel force [N]" + (" (all zero under gravity)" if all_zero else ""), fontsize=9)
        bar.ax.tick_params(labelsize=8)
        handles.append(Line2D([], [], color=colors[int(np.argmax(forces))], lw=3, marker="o", ms=5,
                              mec="black", label=f"fixel ({len(fixels)})"))
        n_zero = sum(1 for f in forces if loaded is None or is_zero_force(f, loaded[1]))
        if n_zero:
            handles.append(Line2D([], [], color=LOCATOR_GREY, lw=3, marker="o", ms=5, mec="black",
                                  label=f"locator, 0 N ({n_zero})"))

    if elements:
        _draw_elements(ax, elements, handles)

    if motion:
        base = np.array([parts[m.part].com for m in motion])
        vec = np.array([arrow_len * m.v / vmax for m in motion])
        keep = np.linalg.norm(vec, axis=1) > 1e-9 * span
        if np.any(keep):
            ax.quiver(base[keep, 0], base[keep, 1], base[keep, 2], vec[keep, 0], vec[keep, 1],
                      vec[keep, 2], color=MOTION_COLOR, linewidths=2.2, arrow_length_ratio=0.22,
                      zorder=6)
        ax.scatter(base[:, 0], base[:, 1], base[:, 2], s=14, c=MOTION_COLOR, depthshade=False, zorder=6)
        handles.append(Line2D([], [], color=MOTION_COLOR, lw=2.2, marker=">", ms=6,
                              label="fall-down motion"))

    ax.set_xlim(dlo[0], dhi[0])
    ax.set_ylim(dlo[1], dhi[1])
    ax.set_zlim(dlo[2], dhi[2])
    ax.set_box_aspect(tuple(ranges), zoom=1.05)
    for name, axis in (("X", ax.xaxis), ("Y", ax.yaxis), ("Z", ax.zaxis)):
        axis.set_pane_color((0.96, 0.96, 0.97, 1.0))
        axis._axinfo["grid"]["color"] = (0.85, 0.85, 0.87, 1.0)
        axis._axinfo["grid"]["linewidth"] = 0.5
    ax.set_xlabel("X [mm]", fontsize=8, labelpad=-2)
    ax.set_ylabel("Y [mm]", fontsize=8, labelpad=-2)
    ax.set_zlabel("Z [mm]", fontsize=8, labelpad=-2)
    ax.tick_params(labelsize=7, pad=0)
    if handles:
        ax.legend(handles=handles, loc="upper left", fontsize=8, frameon=True, framealpha=0.85,
                  borderaxespad=0.8)
    heading = title.replace("$", r"\$")
    if notes:
        heading = (heading + "  " if heading else "") + "(" + "; ".join(notes) + ")"
    if heading:
        fig.text(0.5, 0.965, heading, ha="center", va="center", fontsize=11)
    fig.savefig(path, format="png", dpi=dpi, facecolor="white")
    return path


ELEMENT_COLORS = {"plane": "#1f77b4", "line": "#d62728"}


def _draw_elements(ax, elements: list, handles: list) -> None:
    """Plates and pin triangles as polygons, bars and V-block lines as thick lines."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    polys, segs = [], []
    for e in elements:
        if e.kind == "plane":
            polys.append(np.asarray(e.points))
        else:
            pts = np.asarray(e.points)
            segs += [pts[k:k + 2] for k in range(0, len(pts) - 1, 2)]
    if polys:
        _add_3d(ax, Poly3DCollection(polys, facecolors=ELEMENT_COLORS["plane"], alpha=0.55,
                                     edgecolors="black", linewidths=0.6, zorder=4))
        handles.append(Patch(facecolor=ELEMENT_COLORS["plane"], alpha=0.55, edgecolor="black",
                             label=f"plane element ({len(polys)})"))
    if segs:
        _add_3d(ax, Line3DCollection(np.array(segs), colors=ELEMENT_COLORS["line"], linewidths=4.0,
                                     zorder=5))
        n_lines = sum(1 for e in elements if e.kind != "plane")
        handles.append(Line2D([], [], color=ELEMENT_COLORS["line"], lw=4,
                              label=f"line element ({n_lines})"))
    if len(elements) <= 40:
        for k, e in enumerate(elements, start=1):
            q = np.asarray(e.points).mean(0)
            ax.text(q[0], q[1], q[2], f"E{k}", fontsize=7, ha="center", va="center", zorder=6,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})


def _short(text: str, n: int = 28) -> str:
    """Shortened text with ``$`` escaped (matplotlib would read it as maths)."""
    text = text if len(text) <= n else text[: n - 1] + "\u2026"
    return text.replace("$", r"\$")


__all__ = ["render_assembly", "fixel_colors", "force_range", "part_color", "MAX_DETAILED_PARTS"]
