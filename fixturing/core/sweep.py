"""A statics sweep: contact forces part by part, from the top of the assembly down.

The force LP (``W c = -g``, ``c >= 0``) of a large stack costs far more than
linear time in the simplex.  For the common case, parts resting on parts
below, a compressive equilibrium can be built one part at a time instead:

1. visit the movable parts in support order: a part before every part it
   rests on (a column between them that pushes it up), and among the parts
   free to go next the highest along gravity first; a cycle of supports is
   broken at its highest part (:func:`support_order`);
2. the columns between the part and parts already visited have their forces
   fixed (they were solved when the other part was visited); they load the
   part like its weight does;
3. the part's other columns (to parts not yet visited, to fixed parts and to
   fixels) get non-negative forces from a six-row non-negative least-squares
   problem so that the part's six rows balance: first only the columns that
   push the part up (its supports), then, if those cannot balance it, all of
   them;
4. if every part balances, the whole vector satisfies ``W c + g = 0`` (checked
   at the end, as the LP's answer is) with ``c >= 0``.

Any compressive equilibrium certifies the verdict exactly as the LP's
forces do (Wolter and Trinkle's force formulation: by Farkas' lemma no
energy-lowering motion exists iff such forces exist); the sweep's forces
are another equilibrium than the LP's ``min sum c`` vertex.  When a part cannot be balanced (an arch, a lean, a
part that pushes on one not yet visited in a way it cannot pass on) the
sweep gives up and the caller solves the LP: the sweep never decides that
an assembly falls.  The cost is one tiny problem per part, linear in the
number of parts and contact points.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

from .tolerance import Tolerances
from .wrench import WrenchModel

#: The force LP gives way to the sweep from this many contact columns on (a
#: 1000-box tower has 4 000, a 1000-brick wall about 11 600); smaller models
#: keep the LP's (or least-squares QP's) forces bit for bit.
SWEEP_MIN_COLUMNS = 20_000


@dataclass
class SweepResult:
    """Outcome of :func:`sweep_forces`.

    Attributes
    ----------
    forces : (n_columns,) array or None
        Scaled compressive forces balancing gravity, or None when the sweep
        gave up (then the LP decides).
    residual : float
        Relative residual ``|W c + g| / |g|`` (nan when it gave up).
    parts : int
        Parts balanced before it finished or gave up.
    widened : int
        Parts that needed more than their supports (step 3's second try).
    failed_part : int or None
        The movable part (assembly index) it could not balance.
    """

    forces: np.ndarray | None
    residual: float
    parts: int
    widened: int
    failed_part: int | None = None


def part_heights(wm: WrenchModel, coms: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """Height against gravity of each movable part's centre of mass, in row order.

    Parameters
    ----------
    wm : WrenchModel
    coms : (n_parts, 3) array
        Centres of mass of all parts of the assembly.
    gravity : (3,) array

    Returns
    -------
    (n_movable,) array
    """
    g = np.asarray(gravity, dtype=float)
    up = -g / (np.linalg.norm(g) or 1.0)
    return np.asarray(coms, dtype=float)[np.asarray(wm.movable, dtype=int)].reshape(-1, 3) @ up


def _part_blocks(wm: WrenchModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every movable part (row block): its columns and their six entries on its rows.

    Returns ``(start, cols, vals)``: block ``k``'s columns are
    ``cols[start[k]:start[k + 1]]`` with the entries ``vals[...]`` (rows of 6).
    """
    W = wm.W.tocsc()
    W.sum_duplicates()
    nb = len(wm.movable)
    counts = np.diff(W.indptr)
    col = np.repeat(np.arange(W.shape[1]), counts)
    block = W.indices // 6
    key = block.astype(np.int64) * W.shape[1] + col
    uniq, inv = np.unique(key, return_inverse=True)  # sorted by block, then column
    vals = np.zeros((len(uniq), 6))
    vals[inv, W.indices % 6] = W.data
    ublock = uniq // W.shape[1]
    start = np.searchsorted(ublock, np.arange(nb + 1))
    return start, (uniq % W.shape[1]).astype(int), vals


def _lifts(vals: np.ndarray, up: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Whether each entry's force (its first three values) pushes its part up."""
    v3 = vals[:, :3]
    fn = np.sqrt(np.add.reduce(v3 * v3, axis=1))  # np.linalg.norm(v3, axis=1), without its overhead
    return (v3 @ up) > tol.unit_zero * np.maximum(fn, 1e-300)


def support_order(start: np.ndarray, cols: np.ndarray, vals: np.ndarray, heights: np.ndarray,
                  up: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Order in which the sweep visits the movable parts.

    A part that a column pushes up rests on the other part of that column,
    so it comes first: its forces on that column are then known when the
    supporting part is balanced.  Among the parts whose every load is known
    the highest centre of mass goes first, which is the plain height order
    whenever every part rests only on lower ones (towers, walls: the same
    order, and forces, as sorting by height).  A part resting on a part with
    a higher centre of mass (a box on the foot of an L-shaped bracket) is
    visited before it all the same.  Supports that form a cycle have no such
    order; the highest part not yet visited is then taken, and the sweep
    may give up there (the LP decides).

    Parameters
    ----------
    start, cols, vals : arrays
        The blocks of :func:`_part_blocks`: block ``k``'s columns are
        ``cols[start[k]:start[k + 1]]`` with their six entries ``vals``.
    heights : (n_movable,) array
        Height of each movable part (:func:`part_heights`).
    up : (3,) array
        Unit vector against gravity.
    tol : Tolerances
        ``unit_zero`` decides whether a column pushes a part up.

    Returns
    -------
    (n_movable,) int array
        Row blocks in visiting order.
    """
    nb = len(start) - 1
    heights = np.asarray(heights, dtype=float)
    block = np.repeat(np.arange(nb), np.diff(start))
    lift = _lifts(vals, np.asarray(up, dtype=float), tol)
    # Columns on two movable parts: the entry that lifts its part points to the other.
    by_col = np.argsort(cols, kind="stable")
    c_sorted = cols[by_col]
    pair = np.flatnonzero(c_sorted[1:] == c_sorted[:-1])
    e1, e2 = by_col[pair], by_col[pair + 1]
    src = np.r_[block[e1][lift[e1]], block[e2][lift[e2]]]
    dst = np.r_[block[e2][lift[e1]], block[e1][lift[e2]]]
    indeg = np.bincount(dst, minlength=nb)
    order_e = np.argsort(src, kind="stable")
    succ_start = np.searchsorted(src[order_e], np.arange(nb + 1))
    succ = dst[order_e]
    by_height = np.argsort(-heights, kind="stable")
    rank = np.empty(nb, dtype=int)
    rank[by_height] = np.arange(nb)
    heap = [int(rank[k]) for k in np.flatnonzero(indeg == 0)]
    heapq.heapify(heap)
    visited = np.zeros(nb, dtype=bool)
    order = np.empty(nb, dtype=int)
    next_highest = 0
    for n_done in range(nb):
        while heap and visited[by_height[heap[0]]]:
            heapq.heappop(heap)
        if heap:
            k = int(by_height[heapq.heappop(heap)])
        else:  # a cycle of supports: break it at its highest part
            while visited[by_height[next_highest]]:
                next_highest += 1
            k = int(by_height[next_highest])
        visited[k] = True
        order[n_done] = k
        for m in succ[succ_start[k]:succ_start[k + 1]]:
            indeg[m] -= 1
            if indeg[m] == 0 and not visited[m]:
                heapq.heappush(heap, int(rank[m]))
    return order


def _nnls(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray | None, float]:
    """``min |A x - b|, x >= 0``; ``(None, inf)`` when SciPy's solver stops at its iteration limit."""
    try:
        return nnls(A, b)
    except RuntimeError:  # "too many iterations": treat the part as not balanced
        return None, float("inf")


def sweep_forces(wm: WrenchModel, heights: np.ndarray, up: np.ndarray, tol: Tolerances) -> SweepResult:
    """Compressive forces by the statics sweep (see the module text).

    Parameters
    ----------
    wm : WrenchModel
        Frictionless (one column per contact point).
    heights : (n_movable,) array
        Height of each movable part in row order (:func:`part_heights`);
        with the supports it gives the visiting order (:func:`support_order`).
    up : (3,) array
        Unit vector against gravity.
    tol : Tolerances
        A part counts as balanced when its residual is at most its share
        ``lp_feasibility * |g| / sqrt(n_movable)`` of the residual the
        verification accepts; the whole vector is then checked against the
        force LP's own acceptance (``force_residual_factor * lp_feasibility``).

    Returns
    -------
    SweepResult
    """
    n = wm.n_columns
    nb = len(wm.movable)
    g = wm.g
    gnorm = max(float(np.linalg.norm(g)), 1e-300)
    c, done, widened, failed = _sweep(wm, [g], heights, up, tol)[0]
    if c is None:
        return SweepResult(None, float("nan"), done, widened, failed)
    resid = float(np.linalg.norm(wm.W @ c + g) / gnorm)
    if resid > tol.force_residual_factor * tol.lp_feasibility:
        return SweepResult(None, resid, nb, widened, None)
    return SweepResult(c, resid, nb, widened, None)


def sweep_loads(wm: WrenchModel, loads: list[np.ndarray], heights: np.ndarray, up: np.ndarray,
                tol: Tolerances) -> list[np.ndarray | None]:
    """Compressive ``c`` with ``W c = -load`` for each load, by the same sweep (one pass over the parts).

    Each load is swept exactly as :func:`sweep_forces` sweeps gravity (its
    own per-part share ``lp_feasibility * |load| / sqrt(n_movable)``), but
    without the final residual check: the caller checks the residual it
    needs.  The matrix ``wm.W`` may have extra columns (any column on the
    rows of one or two movable parts).

    Parameters
    ----------
    wm : WrenchModel
    loads : list of (6 * n_movable,) arrays
        Scaled wrenches in the row order of ``wm`` (gravity's place).
    heights : (n_movable,) array
    up : (3,) array
    tol : Tolerances

    Returns
    -------
    list of (n_columns,) array or None
        Per load the forces (clipped at zero), or None where the sweep gave up.
    """
    return [c for c, *_ in _sweep(wm, loads, heights, up, tol)]


def _sweep(wm: WrenchModel, loads: list[np.ndarray], heights: np.ndarray, up: np.ndarray,
           tol: Tolerances) -> list[tuple]:
    """The sweep of every load in one pass: per load ``(c or None, parts done, widened, failed part)``."""
    n = wm.n_columns
    nb = len(wm.movable)
    start, cols, vals = _part_blocks(wm)
    up = np.asarray(up, dtype=float)
    order = support_order(start, cols, vals, heights, up, tol)
    m = len(loads)
    cs = [np.full(n, np.nan) for _ in range(m)]
    part_tol = [tol.lp_feasibility * max(float(np.linalg.norm(L)), 1e-300) / np.sqrt(max(nb, 1))
                for L in loads]
    widened = [0] * m
    out: list = [None] * m
    live = list(range(m))
    for done, k in enumerate(order):
        s, e = start[k], start[k + 1]
        J = cols[s:e]
        V = vals[s:e]
        # The loads still live have set the same columns (every free column of
        # every part visited), so the known ones and the part's free block are
        # the same for all of them.
        known = ~np.isnan(cs[live[0]][J])
        has_known = bool(known.any())
        Vk_T = V[known].T if has_known else None
        free = ~known
        F = V[free]
        if len(F):
            lift = _lifts(F, up, tol)
            part_lift = bool(lift.any() and not lift.all())
            F_lift_T = F[lift].T if part_lift else None
            F_T = F.T
            J_free = J[free]
        for i in list(live):
            c = cs[i]
            rhs = -loads[i][6 * k:6 * k + 6]
            if has_known:
                rhs = rhs - Vk_T @ c[J][known]
            if not len(F):
                if np.linalg.norm(rhs) > part_tol[i]:
                    out[i] = (None, int(done), widened[i], int(wm.movable[k]))
                    live.remove(i)
                continue
            x = None
            if part_lift:
                xs, r = _nnls(F_lift_T, rhs)
                if xs is not None and r <= part_tol[i]:
                    x = np.zeros(len(F))
                    x[lift] = xs
            if x is None:
                x, r = _nnls(F_T, rhs)
                if x is None or r > part_tol[i]:
                    out[i] = (None, int(done), widened[i], int(wm.movable[k]))
                    live.remove(i)
                    continue
                widened[i] += int(part_lift)
            c[J_free] = x
        if not live:
            return out
    for i in live:
        c = np.nan_to_num(cs[i], nan=0.0)  # columns on no movable part's rows (none in practice)
        out[i] = (np.maximum(c, 0.0), nb, widened[i], None)
    return out
