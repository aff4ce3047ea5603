"""Sparse wrench matrix and gravity wrench, scaled for the solvers.

Per movable part i (mass m_i, centre of mass x_i) there are six rows: force
``(fx, fy, fz)`` and moment about x_i divided by the length scale ``L``.  A
contact point r with unit normal n pointing into part a contributes the
column ``[n ; (r - x_a) x n / L]`` to a's rows and the negative of
``[n ; (r - x_b) x n / L]`` to b's rows when b is movable.  Forces are
scaled by ``F``, a typical part weight, so that the unknowns are of order one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .model import Assembly, Contact
from .symmetry import symmetry_axes


@dataclass
class WrenchModel:
    """The equilibrium system ``W c = -g`` in scaled units.

    Attributes
    ----------
    W : scipy.sparse.csc_matrix, shape (6 * n_movable, n_points)
    g : (6 * n_movable,) array
        Scaled gravity wrench.
    row_of_part : dict
        Part index -> first row of its six rows.
    movable : list of int
        Movable part indices in row order.
    point_contact : (n_points,) int array
        Contact index of each column.
    length_scale : float
        ``L`` in mm.
    force_scale : float
        ``F`` in N.
    spin_axes : dict
        Part index -> (k, 3) orthonormal axes of rotational symmetry through
        its centre of mass (one for a body of revolution, three for a ball);
        turning about them moves nothing and is left out of the motion
        analysis.
    row_scale : (6 * n_movable,) array
        Factors applied to the rows of ``W`` and ``g`` (see
        :func:`part_row_scales`); multiply a solved motion by them to get
        physical velocities in the units of ``length_scale``.
    column_point : (n_columns,) int array or None
        With friction (:func:`build_friction_wrench`): the contact point of
        each column (a point has one column per cone edge, one when its
        coefficient is 0).  ``None`` for the frictionless matrix, whose
        columns are the points.
    point_normal : (n_points, 3) array or None
        With friction: the contact normal at each point (into part ``a``).
    point_mu : (n_points,) array or None
        With friction: the coefficient of friction at each point.
    edge_force : (n_columns, 3) array or None
        With friction: the force (into part ``a``, normal component 1) of a
        unit coefficient on each column.
    W_normal, W_tangent : scipy.sparse.csc_matrix or None
        With friction: the normal and the per-unit-``mu`` tangential parts
        of the columns, ``W = W_normal + W_tangent diag(column_mu)``.
    column_mu : (n_columns,) array or None
        With friction: the tangential length of each edge (``mu`` for an
        inscribed cone, ``mu / cos(pi / k)`` for a circumscribed one).
    """

    W: sp.csc_matrix
    g: np.ndarray
    row_of_part: dict
    movable: list
    point_contact: np.ndarray
    length_scale: float
    force_scale: float
    spin_axes: dict = field(default_factory=dict)
    row_scale: np.ndarray | None = None
    column_point: np.ndarray | None = None
    point_normal: np.ndarray | None = None
    point_mu: np.ndarray | None = None
    edge_force: np.ndarray | None = None
    W_normal: sp.csc_matrix | None = None
    W_tangent: sp.csc_matrix | None = None
    column_mu: np.ndarray | None = None

    @property
    def n_points(self) -> int:
        """Number of point contacts."""
        return len(self.point_contact)

    @property
    def n_columns(self) -> int:
        """Number of columns of ``W`` (the points, or the cone edges with friction)."""
        return self.W.shape[1]

    @property
    def frictional(self) -> bool:
        """True for a matrix built with friction cones."""
        return self.column_point is not None


def scales(assembly: Assembly) -> tuple[float, float]:
    """Length scale (median part size, mm) and force scale (median weight, N)."""
    sizes = [p.size for p in assembly.parts if p.size > 0] or [1.0]
    gnorm = float(np.linalg.norm(assembly.gravity)) or 1.0
    weights = [p.mass * gnorm for p in assembly.parts if not p.fixed] or [1.0]
    return float(np.median(sizes)), float(np.median(weights))


def point_columns(
    points: np.ndarray, normal: np.ndarray, com: np.ndarray, L: float
) -> np.ndarray:
    """Scaled wrench columns of forces along ``normal`` at ``points``.

    Parameters
    ----------
    points : (k, 3) array
    normal : (3,) array
        Unit force direction (into the part).
    com : (3,) array
        Centre of mass of the part.
    L : float
        Length scale.

    Returns
    -------
    (6, k) array
    """
    pts = np.atleast_2d(points)
    torque = np.cross(pts - com, normal) / L
    return np.vstack((np.repeat(normal[:, None], len(pts), axis=1), torque.T))


def build_wrench(assembly: Assembly, contacts: list[Contact]) -> WrenchModel:
    """Assemble the scaled wrench matrix and gravity wrench.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        ``b == -1`` marks a contact with the fixture (a fixel).

    Returns
    -------
    WrenchModel
    """
    L, F = scales(assembly)
    movable = assembly.movable
    row_of = {p: 6 * k for k, p in enumerate(movable)}
    rows, cols, vals, point_contact, col = _contact_entries(assembly, contacts, row_of, L)
    n_rows = 6 * len(movable)
    row_scale = part_row_scales(assembly, row_of, L, F)
    if len(rows):
        W = sp.csc_matrix((vals * row_scale[rows], (rows, cols)), shape=(n_rows, col))
    else:
        W = sp.csc_matrix((n_rows, col))
    W.eliminate_zeros()
    g = np.zeros(n_rows)
    for p, r0 in row_of.items():
        g[r0:r0 + 3] = assembly.parts[p].mass * assembly.gravity / F
    g *= row_scale
    return WrenchModel(
        W=W, g=g, row_of_part=row_of, movable=list(movable),
        point_contact=point_contact,
        length_scale=L, force_scale=F,
        spin_axes={p: ax for p in movable
                   if (ax := symmetry_axes(assembly.parts[p])) is not None},
        row_scale=row_scale,
    )


def _contact_entries(assembly: Assembly, contacts: list[Contact], row_of: dict, L: float):
    """Unscaled entries of the frictionless wrench matrix, all contact points at once.

    Returns ``(rows, cols, vals, point_contact, n_columns)``: for every point
    (one column each, in contact order) its part ``a``'s column
    ``+[n ; (r - x_a) x n / L]`` and its part ``b``'s ``-[n ; (r - x_b) x n / L]``
    on those parts' rows (fixed parts and fixels, ``b == -1``, have none):
    the numbers of :func:`point_columns`, contact by contact.
    """
    counts = np.array([len(ct.points) for ct in contacts], dtype=int)
    n_pts = int(counts.sum())
    point_contact = np.repeat(np.arange(len(contacts)), counts)
    empty = np.zeros(0, dtype=int)
    if not n_pts:
        return empty, empty, np.zeros(0), point_contact, 0
    pts = np.concatenate([np.asarray(ct.points, dtype=float).reshape(-1, 3) for ct in contacts])
    nrm = np.repeat(np.array([ct.normal for ct in contacts], dtype=float).reshape(-1, 3), counts, axis=0)
    r0_of = np.full(len(assembly.parts) + 1, -1, dtype=int)  # last entry: part -1
    for p, r0 in row_of.items():
        r0_of[p] = r0
    coms = np.vstack([np.array([p.com for p in assembly.parts], dtype=float).reshape(-1, 3), np.zeros((1, 3))])
    col = np.arange(n_pts)
    rows, cols, vals = [], [], []
    for side, sign in (("a", 1.0), ("b", -1.0)):
        part = np.repeat(np.array([getattr(ct, side) for ct in contacts], dtype=int), counts)
        r0 = r0_of[part]
        on = r0 >= 0
        if not on.any():
            continue
        torque = np.cross(pts[on] - coms[part[on]], nrm[on]) / L
        block = sign * np.hstack([nrm[on], torque])  # (k, 6): point_columns' (6, k), transposed
        rows.append((r0[on][:, None] + np.arange(6)[None, :]).ravel())
        cols.append(np.repeat(col[on], 6))
        vals.append(block.ravel())
    if not rows:
        return empty, empty, np.zeros(0), point_contact, n_pts
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), point_contact, n_pts


def _rows_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of two (n, 3) arrays."""
    return np.column_stack((a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))


def build_friction_wrench(
    assembly: Assembly,
    contacts: list[Contact],
    mu: np.ndarray | None = None,
    *,
    uniform: bool = False,
) -> WrenchModel:
    """The wrench matrix with a polyhedral friction cone at every contact point.

    Each point with coefficient ``mu > 0`` gets ``k`` columns, one per cone
    edge ``n + mu_k (cos a_j t1 + sin a_j t2)`` (see
    :func:`fixturing.core.friction.cone_edges`); a point with ``mu == 0``
    keeps its single normal column.  ``t1`` points down the slope of the
    contact plane (gravity projected into it), so that the cone's edges
    are placed the same way whatever the frame of the model.

    Parameters
    ----------
    assembly : Assembly
        ``assembly.friction`` gives the default coefficients and the cone.
    contacts : list of Contact
    mu : (n_contacts,) array, optional
        Coefficient per contact; by default from the parts and settings
        (:func:`fixturing.core.friction.contact_coefficients`).
    uniform : bool
        Give every point ``k`` columns whatever its coefficient, so that
        ``W_normal + m * W_tangent`` is the matrix for a common coefficient
        ``m`` (inscribed cone) at every contact (used for the smallest
        coefficient that holds).

    Returns
    -------
    WrenchModel
    """
    from .friction import contact_coefficients, tangent_axes

    settings = assembly.friction
    k = settings.edges
    if mu is None:
        mu = contact_coefficients(assembly.parts, contacts, settings)
    mu = np.asarray(mu, dtype=float)
    widen = 1.0 if settings.inscribed else 1.0 / np.cos(np.pi / k)
    L, F = scales(assembly)
    movable = assembly.movable
    row_of = {p: 6 * j for j, p in enumerate(movable)}
    angles = 2.0 * np.pi * np.arange(k) / k
    col_point, dirs_u, pts, nrm, pmu, pcontact = [], [], [], [], [], []
    side_a, side_b = [], []
    n_pts = 0
    for ci, ct in enumerate(contacts):
        npc = len(ct.points)
        kk = k if (uniform or mu[ci] > 0) else 1
        if kk == 1:
            U = np.zeros((1, 3))
        else:
            t1, t2 = tangent_axes(ct.normal, assembly.gravity)
            U = np.cos(angles)[:, None] * t1[None, :] + np.sin(angles)[:, None] * t2[None, :]
        col_point.append(np.repeat(np.arange(n_pts, n_pts + npc), kk))
        dirs_u.append(np.tile(U, (npc, 1)))
        pts.append(ct.points)
        nrm.append(np.repeat(ct.normal[None, :], npc, axis=0))
        pmu.append(np.full(npc, mu[ci]))
        pcontact.append(np.full(npc, ci))
        side_a.append(np.full(npc * kk, ct.a))
        side_b.append(np.full(npc * kk, ct.b))
        n_pts += npc
    n_rows = 6 * len(movable)
    row_scale = part_row_scales(assembly, row_of, L, F)
    if not contacts:
        empty = sp.csc_matrix((n_rows, 0))
        cp = np.zeros(0, dtype=int)
        point_xyz = np.zeros((0, 3))
        point_normal = np.zeros((0, 3))
        point_mu = np.zeros(0)
        point_contact = np.zeros(0, dtype=int)
        U = np.zeros((0, 3))
        col_mu = np.zeros(0)
        Wn = Wt = W = empty
    else:
        cp = np.concatenate(col_point)
        U = np.vstack(dirs_u)
        point_xyz = np.vstack(pts)
        point_normal = np.vstack(nrm)
        point_mu = np.concatenate(pmu)
        point_contact = np.concatenate(pcontact)
        X = point_xyz[cp]
        N = point_normal[cp]
        col_mu = (point_mu[cp] if not uniform else np.ones(len(cp))) * widen
        ncol = len(cp)
        coms = np.array([p.com for p in assembly.parts]).reshape(-1, 3)
        row_index = np.full(len(assembly.parts) + 1, -1)  # last entry: the fixture (b = -1)
        for p, r0 in row_of.items():
            row_index[p] = r0
        mats = []
        for D in (N, U):
            rows, cols, vals = [], [], []
            for side, sign in ((np.concatenate(side_a), 1.0), (np.concatenate(side_b), -1.0)):
                r0 = row_index[side]
                keep = np.flatnonzero(r0 >= 0)
                if not len(keep):
                    continue
                d = D[keep]
                torque = _rows_cross(X[keep] - coms[side[keep]], d) / L
                block = sign * np.hstack((d, torque))  # (m, 6)
                rr = r0[keep][:, None] + np.arange(6)[None, :]
                rows.append(rr.ravel()); cols.append(np.repeat(keep, 6)); vals.append(block.ravel())
            if rows:
                rr = np.concatenate(rows)
                M = sp.csc_matrix((np.concatenate(vals) * row_scale[rr], (rr, np.concatenate(cols))),
                                  shape=(n_rows, ncol))
            else:
                M = sp.csc_matrix((n_rows, ncol))
            mats.append(M)
        Wn, Wt = mats
        W = (Wn + Wt @ sp.diags(col_mu)).tocsc()
        W.eliminate_zeros()
    g = np.zeros(n_rows)
    for p, r0 in row_of.items():
        g[r0:r0 + 3] = assembly.parts[p].mass * assembly.gravity / F
    g *= row_scale
    return WrenchModel(
        W=W, g=g, row_of_part=row_of, movable=list(movable),
        point_contact=point_contact,
        length_scale=L, force_scale=F,
        spin_axes={p: ax for p in movable
                   if (ax := symmetry_axes(assembly.parts[p])) is not None},
        row_scale=row_scale,
        column_point=cp, point_normal=point_normal, point_mu=point_mu,
        edge_force=point_normal[cp] + col_mu[:, None] * U if len(cp) else np.zeros((0, 3)),
        W_normal=Wn.tocsc(), W_tangent=Wt.tocsc(), column_mu=col_mu,
    )


def fixture_wrench(assembly: Assembly, contacts: list[Contact], fixels: list) -> WrenchModel:
    """The wrench matrix of the contacts plus fixels (objects with ``contact()``) as point contacts.

    Frictionless assemblies get exactly the frictionless matrix; with
    friction every contact (fixels: the fixel coefficient) gets its cone.
    """
    extra = [f.contact() for f in fixels]
    if assembly.frictionless:
        return build_wrench(assembly, contacts + extra)
    return build_friction_wrench(assembly, contacts + extra)


def fixel_column_owner(wm: WrenchModel, n_contacts: int) -> np.ndarray:
    """Per column of ``wm``: the index of its fixel (contacts after ``n_contacts``), -1 for the rest."""
    pc = wm.point_contact if wm.column_point is None else wm.point_contact[wm.column_point]
    return np.where(pc >= n_contacts, pc - n_contacts, -1)


def part_row_scales(assembly: Assembly, row_of: dict, L: float, F: float) -> np.ndarray:
    """Per-row factors that bring every part's equations to order one.

    A part's three force rows are divided by its own weight (in units of
    ``F``) and its moment rows also by its own size (in units of ``L``), so
    that a 10 g part next to a 1 t part is not lost in the solver's
    tolerances.  Scaling rows changes neither the force solution nor the
    cone of admissible motions (``q_physical = row_scale * q``).
    """
    scale = np.ones(6 * len(row_of))
    gnorm = float(np.linalg.norm(assembly.gravity)) or 1.0
    for p, r0 in row_of.items():
        part = assembly.parts[p]
        w = max(part.mass * gnorm / F, 1e-300)
        scale[r0:r0 + 3] = 1.0 / w
        scale[r0 + 3:r0 + 6] = 1.0 / (w * max(part.size / L, 1e-300))
    return scale
