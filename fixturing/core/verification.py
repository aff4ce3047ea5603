"""Independent verification of a fixture before it is shown.

The fixels are added to the assembly as fixed point contacts and checked
with the stability analysis (:mod:`fixturing.core.stability`), one
equilibrium LP per load case, and geometry (on the face, in the region,
outside the other parts).  Nothing here comes from the fixel LP/MIP that
found them (:mod:`fixturing.core.fixel_lp`): a mistake in that formulation
cannot hide itself.  Forces offered for the gravity case (the synthesis'
gravity-forces LP, on the same matrix) and for the other load cases (the
synthesis' case LPs, mapped onto the fixels) are only accepted after the
same check as this module's own LP answer: compressive, and balancing
that case on the matrix built here.  The held cases' forces are only the
start of a certificate that is checked on its own
(:func:`fixturing.core.stability.zero_work_parts`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from .fixels import Fixel, Verification
from .geometry import point_in_polyhedron
from .model import Assembly, Contact
from .regions import CandidateSet, Region
from .sweep import part_heights
from .stability import NEUTRAL, STABLE, StabilityResult, analyze, nonlevel_zero_work
from .tolerance import Tolerances
from .warmlp import SharedMatrixLP
from .wrench import WrenchModel, build_wrench
from .wording import free_sentence


def verify(
    assembly: Assembly,
    contacts: list[Contact],
    fixels: list[Fixel],
    candidates: CandidateSet,
    tol: Tolerances,
    cases: list | None = None,
    backend: str | None = None,
    contact_wrench: WrenchModel | None = None,
    gravity_x: np.ndarray | None = None,
    case_x: list | None = None,
    fixel_wrench: tuple[WrenchModel, np.ndarray] | None = None,
) -> Verification:
    """Check a fixture: stability with the fixels, geometry of every fixel.

    * With the fixels as fixed point contacts, the stability analysis must
      say stable, or neutral only in level sliding directions.
    * Every load case must have compressive equilibrium (robust modes).
    * Every fixel lies on its face's plane, inside its region, outside
      every other part, and the equilibrium residual is small.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        Contacts between parts (not fixels).
    fixels : list of Fixel
    candidates : CandidateSet
        The regions the fixels were chosen from.
    tol : Tolerances
    cases : list of (str, ndarray), optional
        Load cases (scaled wrenches) the fixture must hold.
    backend : str, optional
        LP backend.
    contact_wrench : WrenchModel, optional
        Frictionless: ``build_wrench(assembly, contacts)``, when the caller
        has it; the fixels' columns are added to it here.
    gravity_x : ndarray, optional
        Frictionless: scaled forces on the columns of the matrix built here
        (contacts, then fixels) that the caller found for gravity (the
        synthesis' own gravity-forces LP).  When they are compressive and
        balance gravity on that matrix to ``tol.lp_feasibility`` they are
        the gravity case's equilibrium (its LP is not solved again); else
        it is solved as without them.
    case_x : list of (ndarray or None), optional
        Frictionless: per load case (in the order of ``cases``), scaled
        forces on the first columns of that matrix that the caller found
        for it (the synthesis' own case LPs; the columns after them carry
        none).  A case other than gravity itself whose forces pass the
        same check as ``gravity_x`` is held without its LP; else its LP is
        solved as without them.
    fixel_wrench : (WrenchModel, ndarray), optional
        Frictionless: ``with_fixels(assembly, contact_wrench, contacts, F)``
        and :func:`fixel_key` of the fixels ``F`` it was built for, when the
        caller has them (the synthesis' gravity-forces LP does).  The
        matrix depends only on the contacts and the fixels' parts, points
        and normals, so it is used when its key is that of ``fixels`` and
        its columns are the contacts' and one per fixel; else the matrix is
        built here.

    Returns
    -------
    Verification
    """
    msgs: list[str] = []
    extra = [f.contact() for f in fixels]
    held = 0
    total = 0
    checked = False
    case_msgs: list[str] = []
    st_kw: dict = {}
    if assembly.frictionless:
        # The load cases first, on the matrix the stability check then uses:
        # the gravity case's forces (or gravity's, solved on the same
        # warm-started model) are its equilibrium, checked there.
        n_pts = sum(len(c.points) for c in contacts)
        wm = None
        if fixel_wrench is not None and np.array_equal(fixel_wrench[1], fixel_key(fixels)):
            wm = fixel_wrench[0]
        if wm is None or wm.frictional or wm.n_columns != n_pts + len(fixels):
            wm = with_fixels(assembly, contact_wrench, contacts, fixels)
        held, total, x_grav, case_sum = _cases_held(wm, cases or [], tol, backend, case_msgs,
                                                    given=gravity_x, given_cases=case_x)
        checked = True
        st_kw = {"wrench": wm, "forces": x_grav, "case_forces": case_sum}
    st: StabilityResult = analyze(assembly, contacts + extra, tol, backend=backend, min_mu=False, **st_kw)
    free = st.free_text(assembly)
    verdict = st.verdict
    ok_verdict = verdict == STABLE
    if verdict == NEUTRAL:
        coms = np.array([p.com for p in assembly.parts], dtype=float).reshape(-1, 3)
        level = not nonlevel_zero_work(st.wrench, _down(assembly), backend, tol=tol,
                                       heights=part_heights(st.wrench, coms, assembly.gravity))
        ok_verdict = level
        words = free_sentence(assembly, st.free, st.coupled_free)
        if level:
            msgs.append("held against gravity; level motions remain free (frictionless): " + words)
        else:
            msgs.append("parts can still move without work: " + words)
    elif verdict != STABLE:
        msgs.append("the assembly is still unstable with the fixels")
    residual = st.residual if st.forces is not None else float("inf")
    if st.forces is not None and residual > tol.lp_feasibility:
        msgs.append(f"equilibrium residual {residual:.2e} is too large")
    if cases and not checked:
        # The stability check's wrench matrix (with friction: every cone of
        # the parts and fixels).  Its equilibrium holds the case that is
        # gravity itself on that matrix: no second LP for it.
        rest = cases
        if st.forces is not None and residual <= tol.lp_feasibility:
            rest = [case for case in cases if not np.array_equal(case[1], st.wrench.g)]
        held = len(cases) - len(rest)
        if rest:
            held += _cases_held(st.wrench, rest, tol, backend, case_msgs, gravity=False)[0]
        total = len(cases)
    msgs.extend(case_msgs)
    on_face = True
    in_region = True
    outside = True
    # The parts whose bounding box (shrunk by the gap) holds a fixel, found
    # from boxes sorted along x; curved parts are left to the approach check.
    boxes = np.array([p.bbox for p in assembly.parts], dtype=float).reshape(-1, 6)
    points = np.array([f.point for f in fixels], dtype=float).reshape(-1, 3)
    around = _points_in_boxes(points, boxes, tol.gap)
    for k, f in enumerate(fixels):
        part = assembly.parts[f.part]
        for j in around[k]:
            other = assembly.parts[j]
            if j == f.part or other.curved_faces or not other.planar_faces:
                continue
            if point_in_polyhedron(f.point, other.planar_faces, tol.gap):
                outside = False
                msgs.append(f"fixel on {part.display}.{f.face} lies inside {other.display}")
        face = part.face_by_name(f.face)
        if face is None:
            on_face = False
            msgs.append(f"fixel on {part.display}.{f.face}: no such face")
            continue
        if hasattr(face, "outer"):
            d = abs((f.point - face.origin) @ face.normal)
            if d > tol.gap:
                on_face = False
                msgs.append(f"fixel on {part.display}.{f.face} is {d:.3g} mm off its face")
            if f.region >= 0:
                reg: Region = candidates.regions[f.region]
                if not reg.contains(f.st[0], f.st[1], tol.region_slack * max(part.size, 1.0)):
                    in_region = False
                    msgs.append(f"fixel on {part.display}.{f.face} lies outside its region")
        else:
            dmin = float(np.min(np.linalg.norm(face.points - f.point, axis=1)))
            if dmin > tol.gap:
                on_face = False
                msgs.append(f"fixel on {part.display}.{f.face} is not on a face sample")
    ok = ok_verdict and on_face and in_region and outside and held == total and not (
        st.forces is not None and residual > tol.lp_feasibility)
    return Verification(ok=ok, verdict=verdict, free_text=free, residual=residual, cases_held=held,
                        cases_total=total, on_face=on_face, in_region=in_region, messages=msgs,
                        outside_parts=outside)


def fixel_key(fixels: list[Fixel]) -> np.ndarray:
    """What :func:`with_fixels` reads of each fixel: its part, point and normal, one row each.

    Parameters
    ----------
    fixels : list of Fixel

    Returns
    -------
    (k, 7) ndarray
    """
    return np.array([[f.part, *f.point, *f.normal] for f in fixels], dtype=float).reshape(-1, 7)


def with_fixels(assembly: Assembly, contact_wrench: WrenchModel | None, contacts: list[Contact],
                fixels: list[Fixel]) -> WrenchModel:
    """The frictionless wrench matrix of ``contacts`` plus ``fixels`` as point contacts.

    Equal, entry for entry, to ``build_wrench(assembly, contacts + [f.contact() for f in fixels])``:
    the contacts' columns are ``contact_wrench``'s (built here when it is
    None or was not built for ``contacts``), and each fixel's column
    ``[n ; (r - x) x n / L]`` on its part's rows, times the row scales, is
    computed for all fixels at once.

    Parameters
    ----------
    assembly : Assembly
        Frictionless.
    contact_wrench : WrenchModel or None
    contacts : list of Contact
    fixels : list of Fixel

    Returns
    -------
    WrenchModel
    """
    n_pts = sum(len(c.points) for c in contacts)
    base = contact_wrench
    if base is None or base.frictional or base.n_columns != n_pts or len(base.point_contact) != n_pts:
        base = build_wrench(assembly, contacts)
    if not fixels:
        return base
    parts = [f.part for f in fixels]
    if any(p not in base.row_of_part for p in parts):
        return build_wrench(assembly, contacts + [f.contact() for f in fixels])
    pts = np.array([f.point for f in fixels], dtype=float).reshape(-1, 3)
    nrm = np.array([f.normal for f in fixels], dtype=float).reshape(-1, 3)
    com = np.array([assembly.parts[p].com for p in parts], dtype=float).reshape(-1, 3)
    block = np.hstack([nrm, np.cross(pts - com, nrm) / base.length_scale])  # (k, 6)
    r0 = np.array([base.row_of_part[p] for p in parts])
    rr = (r0[:, None] + np.arange(6)[None, :]).ravel()
    cc = np.repeat(np.arange(len(fixels)), 6)
    vals = block.ravel() * base.row_scale[rr]
    W_f = sp.csc_matrix((vals, (rr, cc)), shape=(base.W.shape[0], len(fixels)))
    W_f.eliminate_zeros()
    return replace(base, W=sp.hstack([base.W, W_f], format="csc"),
                   point_contact=np.r_[base.point_contact, len(contacts) + np.arange(len(fixels))])


def _cases_held(wm: WrenchModel, cases: list, tol: Tolerances, backend, msgs: list[str],
                gravity: bool = True, given: np.ndarray | None = None,
                given_cases: list | None = None) -> tuple:
    """Load cases with a compressive equilibrium on ``wm``: (held, total, gravity's forces, sums).

    One LP (least total force) for every case, only its right-hand side
    changes (warm-started); a case is held when its forces balance it to
    ``tol.lp_feasibility``.  ``given`` forces (clipped at zero) that
    balance gravity to that residual hold the gravity case without its LP;
    so do ``given_cases[i]`` (padded with zeros to every column) for case
    ``i`` when it is not gravity itself (whose forces are the reported
    equilibrium: ``given`` or the LP's, as without them).
    With ``gravity``, the forces of the case that is gravity itself, or of
    an extra solve for gravity, are returned (None when gravity is not
    held).  A message names every case not held.  ``sums`` is the sum of
    the held cases' forces (clipped at zero) and of their loads, or None
    when no case is held: the start of the stability check's certificate
    that no zero-work motion exists
    (:func:`fixturing.core.stability.zero_work_parts`).
    """
    held = 0
    x_grav = None
    f_sum = np.zeros(wm.n_columns)
    g_sum = np.zeros(len(wm.g))
    shared = SharedMatrixLP(np.ones(wm.n_columns), A_eq=wm.W, backend=backend)

    def within(x, g) -> bool:
        return bool(np.linalg.norm(wm.W @ x + g) <= tol.lp_feasibility * max(np.linalg.norm(g), 1e-12))

    def accepted(x, g):
        """``x`` clipped at zero when it is a compressive equilibrium of ``g``, else None."""
        x = np.asarray(x, dtype=float)
        scale = max(float(np.abs(x).max(initial=0.0)), 1.0)
        if np.all(np.isfinite(x)) and not np.any(x < -tol.lp_feasibility * scale):
            c = np.maximum(x, 0.0)
            if within(c, g):
                return c
        return None

    def balanced(g, i=-1):
        if given is not None and len(given) == wm.n_columns and np.array_equal(g, wm.g):
            c = accepted(given, g)
            if c is not None:
                return True, c
        x_i = given_cases[i] if given_cases is not None and 0 <= i < len(given_cases) else None
        # Not for gravity itself: its forces are the reported equilibrium (``given`` or the LP's).
        if x_i is not None and len(x_i) <= wm.n_columns and not np.array_equal(g, wm.g):
            c = accepted(np.r_[x_i, np.zeros(wm.n_columns - len(x_i))], g)
            if c is not None:
                return True, c
        res = shared.solve(-g)
        ok = res.ok and within(res.x, g)
        return ok, res.x

    for i, (name, g) in enumerate(cases):
        ok, x = balanced(g, i)
        if ok:
            held += 1
            f_sum += np.maximum(x, 0.0)
            g_sum += g
            if gravity and x_grav is None and np.array_equal(g, wm.g):
                x_grav = x
        else:
            msgs.append(f"load case {name} is not held")
    if gravity and x_grav is None and wm.n_columns and len(wm.g):
        ok, x = balanced(wm.g)
        x_grav = x if ok else None
    return held, len(cases), x_grav, ((f_sum, g_sum) if held else None)


#: Largest number of (point, box) pairs compared in one vector pass of
#: :func:`_points_in_boxes` (about ten arrays of that length are alive).
_PAIR_CHUNK = 1_000_000


def _points_in_boxes(points: np.ndarray, boxes: np.ndarray, margin: float) -> list[np.ndarray]:
    """Per point, the indices (ascending) of the boxes that hold it when shrunk by ``margin``.

    The points are sorted along the axis on which the fewest (point, box)
    pairs share a range (a column of parts shares its x and y ranges, a row
    its z range); each box is compared only with the points of its slab on
    that axis (found by bisection), in NumPy, a bounded number of pairs at
    a time so that memory stays linear.
    """
    if not len(boxes):
        return [np.zeros(0, dtype=int) for _ in points]
    lo, hi = boxes[:, :3] + margin, boxes[:, 3:] - margin
    best = None
    for axis in range(3):
        order = np.argsort(points[:, axis], kind="stable")
        xs = points[order, axis]
        first = np.searchsorted(xs, lo[:, axis], side="left")
        count = np.maximum(np.searchsorted(xs, hi[:, axis], side="right") - first, 0)
        total = int(count.sum())
        if best is None or total < best[0]:
            best = (total, order, first, count)
    _, order, first, count = best
    ends = np.cumsum(count)
    pts, bxs = [], []
    b0 = 0
    while b0 < len(boxes):
        # Boxes b0 .. b1 - 1: at most _PAIR_CHUNK pairs (at least one box).
        done = ends[b0 - 1] if b0 else 0
        b1 = max(int(np.searchsorted(ends, done + _PAIR_CHUNK, side="right")), b0 + 1)
        cnt = count[b0:b1]
        box = np.repeat(np.arange(b0, b1), cnt)
        # Offsets 0 .. count - 1 within each box's slab.
        offset = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        pt = order[np.repeat(first[b0:b1], cnt) + offset]
        inside = np.all((points[pt] >= lo[box]) & (points[pt] <= hi[box]), axis=1)
        pts.append(pt[inside])
        bxs.append(box[inside])
        b0 = b1
    pt, box = np.concatenate(pts), np.concatenate(bxs)
    by = np.lexsort((box, pt))
    pt, box = pt[by], box[by]
    cuts = np.searchsorted(pt, np.arange(len(points) + 1))
    return [box[cuts[k]:cuts[k + 1]] for k in range(len(points))]


def _down(assembly: Assembly) -> np.ndarray:
    g = assembly.gravity
    n = float(np.linalg.norm(g))
    return g / n if n else np.array([0.0, 0.0, -1.0])


__all__ = ["verify"]
