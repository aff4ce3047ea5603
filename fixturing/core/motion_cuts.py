"""Cover cuts of the fewest-fixel MIP from motions that verification rejects.

The fewest-fixel MIP (:mod:`fixturing.core.fewest`) asks only for
equilibrium, and its relaxation ``z_k >= force_k / U_k`` is weak: a few
fixels squeezing a stack hold it in equilibrium although verification
rejects the fixture (the stack can still rock without work).  This module
finds motions that every verified fixture must block and turns each into a
row ``sum_{k in B(q)} z_k >= 1``.

Validity
--------
Let ``q`` be a motion of the movable parts (scaled twists, ``|q|_inf <= 1``)
that no contact between parts resists (``W_c^T q >= 0``), that respects
the symmetric parts' spin rows, and that is either

* **falling**: ``g^T q > m_fall``; or
* **rocking**: ``g^T q = 0`` and not level, by more than the thresholds of
  verification's own tests (see below).

A fixel at point ``p`` of unit ``k`` blocks ``q`` only when its column
``w_k(p)`` has ``w_k(p)^T q < 0``.  ``w_k(p)`` is affine in ``p`` and the
region is a convex polygon, so if ``w_k(v)^T q >= 0`` at every corner ``v``
no point of the region blocks ``q``.  ``B(q)`` is the set of units with
some corner below ``+EPS_BLOCK``, a superset of the units that can block.

Take any fixture F that passes :func:`fixturing.core.verification.verify`
and suppose none of its fixels lies in a unit of ``B(q)``.  Then ``q`` is
an admissible motion of the assembly with F's fixels:

* falling: any accepted equilibrium has ``lambda >= 0`` and residual
  ``|W lambda + g|_2 <= rho |g|_2`` (``rho = tol.lp_feasibility``,
  verification's check), so
  ``0 <= q^T W lambda <= -g^T q + sqrt(n) rho |g|_2``, i.e.
  ``g^T q <= sqrt(n) rho |g|_2``.  :data:`FALL_MARGIN` times that bound is
  the ``m_fall`` asked for, so no accepted equilibrium exists: F is
  rejected (unstable).
* rocking: ``q`` lies in the zero-work cone of the stability analysis.
  :func:`fixturing.core.stability.zero_work_parts` maximises ``t_zw^T q``
  (seed 12345) over that cone; ``|t_zw^T q| > 2 * max(zero_work,
  moving_part) * |t_zw|_1`` (checked here) makes the verdict neutral.  Then
  :func:`fixturing.core.stability.nonlevel_zero_work` maximises
  ``+-t_nl^T P q`` (seed 2024) over the same cone and finds at least
  ``|t_nl^T P q| > 2 * zero_work * |t_nl|_1`` (checked here): F is
  rejected ("parts can still move without work").

So every verified fixture has a fixel in ``B(q)``, and ``sum_{B(q)} z >= 1``
holds for it (``z_k = 1`` for every unit holding a fixel).  The argument
holds up to the LP solvers' feasibility tolerance (``~1e-7`` on the rows
``W_c^T q >= 0``), which both the cut's LP and verification's share.  Only
frictionless models get these cuts (with friction, verification's test is
another one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import lp
from .geometry import plane_axes
from .stability import _spin_rows
from .tolerance import Tolerances
from .wrench import WrenchModel

#: A unit is in ``B(q)`` when one of its corners has ``w^T q`` below this.
EPS_BLOCK = -1e-9
#: Falling cuts need ``g^T q`` this many times the residual bound above.
FALL_MARGIN = 2.0
#: Rocking cuts need the random functionals this many times verification's thresholds.
ROCK_MARGIN = 2.0
#: A local falling motion keeps at least this share of its largest fall.
LOCAL_FRACTION = 0.5
#: Seeds of the random functionals of zero_work_parts and nonlevel_zero_work.
SEED_ZERO_WORK = 12345
SEED_NONLEVEL = 2024


@dataclass
class MotionCut:
    """One cover row ``sum_{k in units} z_k >= 1``.

    Attributes
    ----------
    units : ndarray
        Sorted indices of the units that can block the motion.
    kind : str
        ``"falls"`` or ``"rocks"``.
    q : ndarray
        The motion (scaled twists).
    """

    units: np.ndarray
    kind: str
    q: np.ndarray


class MotionSeparator:
    """Motions left free by a set of open units, and their cover cuts.

    Parameters
    ----------
    model : fewest.FewestModel
        With :attr:`vertex_cols` (frictionless).
    wm : WrenchModel
        The contacts between parts (the model's first columns), gravity,
        spin axes.
    down : ndarray
        Gravity's direction.
    tol : Tolerances
    backend : str or None
    """

    def __init__(self, model, wm: WrenchModel, down: np.ndarray, tol: Tolerances, backend=None):
        self.model = model
        self.backend = backend
        self.g = np.asarray(wm.g, float)
        self.row_of_part = dict(wm.row_of_part)
        nq = len(self.g)
        self.nq = nq
        self.VT = model.vertex_cols.T.tocsr()
        self.vertex_unit = model.vertex_unit
        WcT = model.A_eq[:, :model.n_contact].T.tocsr()
        spin = _spin_rows(wm, nq, False)[0]
        self.base = sp.vstack([-WcT, spin], format="csr")
        # The non-level functionals of nonlevel_zero_work, in its row order.
        down = np.asarray(down, float) / max(float(np.linalg.norm(down)), 1e-300)
        h1, h2 = plane_axes(down)
        rows, cols, vals = [], [], []
        r = 0
        for _, r0 in wm.row_of_part.items():
            for vec, off in ((down, 0), (h1, 3), (h2, 3)):
                rows += [r] * 3; cols += list(r0 + off + np.arange(3)); vals += list(vec)
                r += 1
        self.P = sp.csr_matrix((vals, (rows, cols)), shape=(r, nq))
        self.t_nl = np.random.default_rng(SEED_NONLEVEL).normal(size=r)
        self.t_zw = np.random.default_rng(SEED_ZERO_WORK).normal(size=nq)
        self.thr_nl = ROCK_MARGIN * tol.zero_work * float(np.abs(self.t_nl).sum())
        self.thr_zw = ROCK_MARGIN * max(tol.zero_work, tol.moving_part) * float(np.abs(self.t_zw).sum())
        self.m_fall = FALL_MARGIN * np.sqrt(nq) * tol.lp_feasibility * float(np.linalg.norm(self.g))

    def blocking_amounts(self, q: np.ndarray) -> np.ndarray:
        """Per unit, ``max(0, max_v -w_k(v)^T q)``: how far its worst corner opposes ``q``."""
        low = np.full(self.model.n_units, np.inf)
        np.minimum.at(low, self.vertex_unit, self.VT @ q)
        return np.maximum(-low, 0.0)

    def blocking_units(self, q: np.ndarray) -> np.ndarray:
        """Units with a corner (or sample) whose column has ``w^T q < EPS_BLOCK``."""
        vals = self.VT @ q
        low = np.full(self.model.n_units, np.inf)
        np.minimum.at(low, self.vertex_unit, vals)
        return np.flatnonzero(low < EPS_BLOCK)

    def _rows(self, open_units: np.ndarray) -> sp.csr_matrix:
        is_open = np.zeros(self.model.n_units, bool)
        is_open[np.asarray(open_units, int)] = True
        return sp.vstack([self.base, -self.VT[np.flatnonzero(is_open[self.vertex_unit])]], format="csr")

    def local_fall(self, moving: list, weights: np.ndarray | None = None) -> list[MotionCut]:
        """A falling motion of the parts ``moving`` only that few units block.

        First the largest fall ``g^T q`` of those parts (all others held
        still); then, keeping at least :data:`LOCAL_FRACTION` of it, the
        motion that minimises ``sum_k weights_k s_k``, ``s_k`` how far unit
        ``k`` blocks it (``s_k >= -w_k(v)^T q`` at every corner).  A part
        stack that topples about one edge of its support thus gives a cut
        of the units that can push it back, not of every unit above.
        """
        nq, m = self.nq, self.model.n_units
        cols = [np.arange(r0, r0 + 6) for p in moving if (r0 := self.row_of_part.get(p)) is not None]
        if not cols:
            return []
        # The held parts' twists are zero: the LPs keep only the moving
        # parts' columns and the rows that touch them (the same LPs, smaller).
        cols = np.unique(np.concatenate(cols))
        nc = len(cols)
        base = self.base[:, cols]
        base = base[np.flatnonzero(np.diff(base.indptr) > 0)]
        g = self.g[cols]
        one = np.ones(nc)
        first = lp.solve(-g, A_ub=base, b_ub=np.zeros(base.shape[0]), lb=-one, ub=one, backend=self.backend)
        if not (first.ok and first.x is not None) or float(g @ first.x) <= self.m_fall / LOCAL_FRACTION:
            return []
        gamma = LOCAL_FRACTION * float(g @ first.x)
        # Only the units of moving parts can block (the others' columns see q = 0).
        mine = np.isin(self.model.unit_part, np.asarray(list(moving), np.int64))
        units = np.flatnonzero(mine)
        rows = np.flatnonzero(mine[self.vertex_unit])
        local = np.full(m, -1)
        local[units] = np.arange(len(units))
        nv, mu = len(rows), len(units)
        S = sp.csr_matrix((-np.ones(nv), (np.arange(nv), local[self.vertex_unit[rows]])), shape=(nv, mu))
        A = sp.vstack([sp.hstack([base, sp.csr_matrix((base.shape[0], mu))]),
                       sp.hstack([-self.VT[rows][:, cols], S]),
                       sp.hstack([sp.csr_matrix(-g[None, :]), sp.csr_matrix((1, mu))])], format="csr")
        b = np.r_[np.zeros(A.shape[0] - 1), -gamma]
        w = np.ones(mu) if weights is None else np.asarray(weights, float)[units]
        res = lp.solve(np.r_[np.zeros(nc), w], A_ub=A, b_ub=b, lb=np.r_[-one, np.zeros(mu)],
                       ub=np.r_[one, np.full(mu, np.inf)], backend=self.backend)
        q_loc = res.x[:nc] if res.ok and res.x is not None else first.x
        if float(g @ q_loc) <= self.m_fall:
            q_loc = first.x
        q = np.zeros(nq)
        q[cols] = q_loc
        return [MotionCut(self.blocking_units(q), "falls", q)]

    def cuts(self, open_units: np.ndarray, directions: int = 0, rng=None) -> list[MotionCut]:
        """Cuts from motions that no point of any open unit blocks.

        Parameters
        ----------
        open_units : ndarray
            Units whose every point may hold a fixel (their corners' rows
            are added, so ``B(q)`` of a cut misses them).
        directions : int
            Extra random non-level functionals tried (besides
            verification's ``+-t_nl``).
        rng : numpy Generator, optional

        Returns
        -------
        list of MotionCut
            A falling motion's cut when one exists; otherwise the rocking
            motions' cuts (distinct unit sets).
        """
        A = self._rows(open_units)
        b = np.zeros(A.shape[0])
        lo, hi = -np.ones(self.nq), np.ones(self.nq)
        res = lp.solve(-self.g, A_ub=A, b_ub=b, lb=lo, ub=hi, backend=self.backend)
        out: list[MotionCut] = []
        if res.ok and res.x is not None and float(self.g @ res.x) > self.m_fall:
            return [MotionCut(self.blocking_units(res.x), "falls", res.x)]
        # Zero work: g^T q = 0 (both signs, as verification's cone).
        Az = sp.vstack([A, sp.csr_matrix(-self.g[None, :]), sp.csr_matrix(self.g[None, :])], format="csr")
        bz = np.zeros(Az.shape[0])
        funcs = [self.t_nl, -self.t_nl]
        rng = rng or np.random.default_rng(0)
        funcs += [rng.normal(size=len(self.t_nl)) for _ in range(directions)]
        seen = set()
        for t in funcs:
            res = lp.solve(-(self.P.T @ t), A_ub=Az, b_ub=bz, lb=lo, ub=hi, backend=self.backend)
            if not (res.ok and res.x is not None):
                continue
            q = res.x
            top = float(np.abs(q).max(initial=0.0))
            if top <= 0:
                continue
            q = q / top
            if abs(float(self.t_nl @ (self.P @ q))) <= self.thr_nl or abs(float(self.t_zw @ q)) <= self.thr_zw:
                continue
            units = self.blocking_units(q)
            key = units.tobytes()
            if key not in seen:
                seen.add(key)
                out.append(MotionCut(units, "rocks", q))
        return out


__all__ = ["MotionCut", "MotionSeparator"]
