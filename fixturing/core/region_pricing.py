"""Column generation over candidate regions: the robust load cases' LP on a working set.

The robust fixel LP of a large frictionless model (the split tie-break
form, :func:`fixturing.core.fixel_lp._split_form`) has every candidate
region in every load case, yet each case loads few of them.  Each case is
solved instead on a working set of regions, grown until the LP's duals
prove that no region left out can lower its cost:

* Region ``k``'s columns (force ``c``, the split moment variables
  ``ds = p - m``, ``dt = p' - m'``) and its half-plane rows
  ``h . (ds, dt) <= b c`` form the cone ``{c (1, v / L): v in polygon}``
  (the polygon is convex and bounded, so ``c = 0`` forces ``ds = dt = 0``),
  with tie-break costs ``>= 0`` on ``p, m, p', m'``.  With ``y`` the duals
  of the equality rows, a unit force at ``v`` has reduced cost at least
  ``cost_k - y . a(v)``, ``a(v) = a_c + (v_s / L) a_ds + (v_t / L) a_dt``,
  which is affine in ``v``: its least value over the polygon is at a
  vertex (:func:`region_prices`).
* When every vertex of every region left out prices at ``>= 0``, the
  region's sub-LP ``min (reduced costs) . x`` over its cone is 0, so by LP
  duality its half-plane rows have duals ``>= 0`` that make all five of
  its reduced costs ``>= 0``.  Those duals, with ``y`` and the working
  LP's own, are dual feasible for the LP over every region: the working
  LP's optimum is then the full LP's (within ``-tol.reduced_cost``, HiGHS'
  own dual feasibility tolerance).
* The working LP has, besides its regions, every other column of the full
  LP (contacts, curved-face samples, kept fixels) and a pair of
  artificial columns ``+-e_i`` per equality row, of cost
  :data:`ARTIFICIAL_COST`, so that it is feasible from the first round on.
  The argument above applies to the LP with the artificials; when they
  carry no force at its optimum, that point is feasible for the full LP
  and so optimal for it.  Otherwise (or after :data:`MAX_ROUNDS` rounds)
  every region is added and the artificials are fixed at 0: the LP is then
  the full one, solved warm, and decides as without pricing (a case that
  cannot be held is infeasible there).

Each round adds, for every part, the :data:`PER_PART` regions of lowest
price among those below ``-tol.reduced_cost``.  On the 300-box toppling
tower the thirteen cases then ran on 2514 of the 5840 regions, each at the
full LP's optimum to 1e-8; on the 1000-box tower the robust synthesis took
17.9 instead of 27.5 CPU s (one process).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import lp
from .tolerance import Tolerances
from .warmlp import SharedMatrixLP

#: Cost of a unit of an artificial column (a region's force costs about 1).
ARTIFICIAL_COST = 100.0

#: Regions added per part and round (those of lowest price).
PER_PART = 3

#: Rounds of one load case before every region is added.
MAX_ROUNDS = 30


@dataclass
class RegionLayout:
    """Where the regions sit in the split-form LP's columns and inequality rows.

    Attributes
    ----------
    base : int
        Column of region 0's force; ``ds`` and ``dt`` (positive parts)
        follow at ``base + nr`` and ``base + 2 nr``.
    nr : int
        Number of regions.
    n_cols : int
        First column of the negative parts of ``ds`` (then ``dt``).
    row_start : (nr + 1,) int array
        Region ``k``'s half-plane rows are ``row_start[k]:row_start[k+1]``.
    polygons : list of (n_k, 2) arrays
        Each region's vertices ``(s, t)`` (mm, unscaled).
    parts : (nr,) int array
        Each region's part.
    L : float
        Length scale of the moment rows.
    """

    base: int
    nr: int
    n_cols: int
    row_start: np.ndarray
    polygons: list
    parts: np.ndarray
    L: float

    def vertices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every region's vertices over ``L``, each vertex's region, each region's first vertex."""
        if getattr(self, "_vertices", None) is None:
            counts = np.array([len(p) for p in self.polygons], dtype=int)
            self._vertices = (np.vstack(self.polygons) / self.L, np.repeat(np.arange(self.nr), counts),
                              np.r_[0, np.cumsum(counts)[:-1]])
        return self._vertices

    def columns(self, ks: np.ndarray) -> np.ndarray:
        """The five split-form columns of each region in ``ks`` (region by region)."""
        ks = np.asarray(ks, dtype=int)
        b, nr, n = self.base, self.nr, self.n_cols
        return np.column_stack((b + ks, b + nr + ks, b + 2 * nr + ks, n + ks, n + nr + ks)).ravel()

    def rows(self, ks: np.ndarray) -> np.ndarray:
        """The half-plane rows of the regions ``ks``."""
        ks = np.asarray(ks, dtype=int)
        lo, hi = self.row_start[ks], self.row_start[ks + 1]
        if not len(ks):
            return np.zeros(0, dtype=int)
        return np.concatenate([np.arange(a, b) for a, b in zip(lo, hi)])


def region_prices(A_eq: sp.csc_matrix, c: np.ndarray, layout: RegionLayout, y: np.ndarray) -> np.ndarray:
    """The lowest reduced cost of a unit force over each region's polygon.

    Parameters
    ----------
    A_eq : sparse matrix
        The split-form equality rows (all columns of every region).
    c : array
        The split-form costs.
    layout : RegionLayout
    y : (m,) array
        Duals of the equality rows (reduced cost ``c - y . a``).

    Returns
    -------
    (nr,) array
        ``min over vertices v of cost_k - y . (a_c + v_s / L a_ds + v_t / L a_dt)``.
    """
    b, nr = layout.base, layout.nr
    yA = A_eq[:, b:b + 3 * nr].T @ y
    yc, ys, yt = yA[:nr], yA[nr:2 * nr], yA[2 * nr:]
    V, k, first = layout.vertices()
    at_vertex = c[b + k] - yc[k] - V[:, 0] * ys[k] - V[:, 1] * yt[k]
    return np.minimum.reduceat(at_vertex, first)


class RegionWorkingLP:
    """The split-form fixel LP of several load cases on a growing working set of regions.

    It stands for a :class:`fixturing.core.warmlp.SharedMatrixLP` over the
    full split form (``solve``, ``add_columns``, ``swap_into_basis`` and
    ``c`` in the full LP's column indices; see the module docstring).

    Parameters
    ----------
    c, A_eq, A_ub, b_ub : the full split-form LP (``x >= 0``)
    layout : RegionLayout
    tol : Tolerances
    backend : str or None
    """

    def __init__(self, c, A_eq, A_ub, b_ub, layout: RegionLayout, tol: Tolerances, backend=None):
        self.c = np.asarray(c, dtype=float).copy()
        self.A_eq = sp.csc_matrix(A_eq)
        self.A_ub = sp.csr_matrix(A_ub)
        self.b_ub = np.asarray(b_ub, dtype=float)
        self.layout = layout
        self.tol = tol
        nr = layout.nr
        m = self.A_eq.shape[0]
        n = len(self.c)
        region = np.zeros(n, dtype=bool)
        region[layout.columns(np.arange(nr))] = True
        fixed = np.flatnonzero(~region)
        #: Model column of each full column (-1: not in the model).
        self.where = np.full(n, -1, dtype=np.int64)
        self.where[fixed] = np.arange(len(fixed))
        self.n_art = 2 * m
        self.art = len(fixed) + np.arange(self.n_art)
        eye = sp.identity(m, format="csc")
        A0 = sp.hstack([self.A_eq[:, fixed], eye, -eye], format="csc")
        c0 = np.r_[self.c[fixed], np.full(self.n_art, ARTIFICIAL_COST)]
        self.lp = SharedMatrixLP(c0, A_eq=A0, backend=backend, warm=True, perturb=False)
        self.cols = list(fixed) + [-1] * self.n_art  # full column of each model column
        self.inside = np.zeros(nr, dtype=bool)
        self.full = False
        self.rounds = 0

    def _add_regions(self, ks: np.ndarray) -> None:
        ks = np.asarray(ks, dtype=int)
        if not len(ks):
            return
        cols = self.layout.columns(ks)
        first = len(self.cols)
        self.lp.add_columns(self.A_eq[:, cols], self.c[cols])
        self.where[cols] = first + np.arange(len(cols))
        self.cols.extend(cols.tolist())
        rows = self.layout.rows(ks)
        R = self.A_ub[rows].tocoo()
        R = sp.csr_matrix((R.data, (R.row, self.where[R.col])), shape=(len(rows), len(self.cols)))
        self.lp.add_rows(R, self.b_ub[rows])
        self.inside[ks] = True

    def _go_full(self) -> None:
        """Every region in, the artificials fixed at 0: the full LP."""
        self._add_regions(np.flatnonzero(~self.inside))
        self.lp.set_upper_bounds(self.art, np.zeros(self.n_art))
        self.full = True

    def add_columns(self, A_cols, cost: np.ndarray) -> None:
        """Columns added to the full LP (kept fixels): into the model too."""
        A_cols = sp.csc_matrix(A_cols)
        cost = np.asarray(cost, dtype=float)
        k = A_cols.shape[1]
        first = len(self.cols)
        self.lp.add_columns(A_cols, cost)
        self.where = np.r_[self.where, first + np.arange(k)]
        self.cols.extend(range(len(self.c), len(self.c) + k))
        self.c = np.r_[self.c, cost]
        self.A_eq = sp.hstack([self.A_eq, A_cols], format="csc")
        self.A_ub = sp.hstack([self.A_ub, sp.csr_matrix((self.A_ub.shape[0], k))], format="csr")

    def swap_into_basis(self, leaving: np.ndarray, entering: np.ndarray) -> int:
        """:meth:`SharedMatrixLP.swap_into_basis` in full column indices (pairs in the model only)."""
        lm, em = self.where[np.asarray(leaving, dtype=int)], self.where[np.asarray(entering, dtype=int)]
        ok = (lm >= 0) & (em >= 0)
        return self.lp.swap_into_basis(lm[ok], em[ok])

    def solve(self, b_eq: np.ndarray) -> lp.LPResult:
        """One load case: price and grow the working set until no region can lower the cost."""
        b_eq = np.asarray(b_eq, dtype=float)
        iterations, seconds, rounds = 0, 0.0, 0
        limit = self.tol.lp_feasibility * self.tol.artificial_share * max(float(np.abs(b_eq).sum()), 1.0)
        while True:
            res = self.lp.solve(b_eq)
            rounds += 1
            iterations += res.iterations or 0
            seconds += res.seconds or 0.0
            if self.full or not res.ok or res.x is None:
                break
            if res.row_duals is None:
                # No duals to price with (a solver fallback): an unpriced working
                # set proves nothing, so the full LP, which needs none, decides.
                self._go_full()
                continue
            y = res.row_duals[:self.A_eq.shape[0]]
            price = region_prices(self.A_eq, self.c, self.layout, y)
            out = np.flatnonzero(~self.inside & (price < -self.tol.reduced_cost))
            if not len(out):
                if float(res.x[self.art].sum()) <= limit:
                    break
                self._go_full()  # artificials carry force: the full LP decides
                continue
            if rounds >= MAX_ROUNDS:
                self._go_full()
                continue
            self._add_regions(_lowest_per_part(out, price[out], self.layout.parts[out], PER_PART))
        self.rounds += rounds
        if res.x is not None:
            x = np.zeros(len(self.c))
            model = np.flatnonzero(np.asarray(self.cols) >= 0)
            x[np.asarray(self.cols)[model]] = res.x[model]
            res.x = x
            res.objective = float(self.c @ x)
        res.row_duals = None
        res.iterations, res.seconds = iterations, seconds
        res.size.update({"pricing_rounds": rounds, "regions_in_lp": int(self.inside.sum()),
                         "regions": self.layout.nr})
        return res


def _lowest_per_part(ks: np.ndarray, price: np.ndarray, parts: np.ndarray, per_part: int) -> np.ndarray:
    """Of the regions ``ks``, the ``per_part`` of lowest price on each part."""
    order = np.lexsort((price, parts))
    ks, parts = ks[order], parts[order]
    first = np.r_[0, np.flatnonzero(np.diff(parts)) + 1]
    rank = np.arange(len(ks)) - np.repeat(first, np.diff(np.r_[first, len(ks)]))
    return np.sort(ks[rank < per_part])


__all__ = ["ARTIFICIAL_COST", "MAX_ROUNDS", "PER_PART", "RegionLayout", "RegionWorkingLP", "region_prices"]
