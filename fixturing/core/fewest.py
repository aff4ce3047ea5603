"""Fewest fixels for one load case: heuristic start, tight bounds, cuts, MIP.

The fewest-fixel problem picks a subset of the candidate units (regions,
and samples on curved faces) whose fixels hold the load case.  With one
big-M on every unit's force, the LP relaxation is weak (``z = c / M``), and
at a thousand regions HiGHS stops at its time limit with a gap near 1.
This module makes the problem easier in four ways:

1. **Start.**  The plain fixel LP's support (the verified LP fixture) is
   improved by iteratively re-weighted L1 rounding (costs ``1 / (c + delta)``,
   Candes, Wakin & Boyd 2008) and then by a greedy pass that drops units one
   at a time while the LP over the remaining units stays feasible.  The best
   support is handed to HiGHS as its first incumbent, so the MIP never
   answers with more fixels than the LP.
2. **Per-unit bounds.**  A unit's force is bounded by a multiple of the
   load its part carries (its own weight and that of the parts resting on
   it, transitively), instead of one bound for all; never below 1.5 times
   the force any heuristic solution puts there.
3. **Cuts.**  A part that cannot stand even when all its neighbours are
   held rigidly needs a fixel of its own: ``sum z >= 1`` over its units.
   These rows are valid for every fixture and lift the MIP's lower bound
   to the number of such parts.  More generally every motion that falls
   (or rocks without work) with no contact between parts resisting it
   must be blocked by some fixel: :mod:`fixturing.core.motion_cuts` turns
   such motions into cover rows, with knapsack coefficients from virtual
   work (:func:`motion_cut_pool`, :func:`knapsack_coefficients`).  The
   smallest groups that fall with every other part held
   (:func:`smallest_falling_groups`) give rows that are often disjoint, and
   the set cover of all plain rows (:func:`cover_bound`) is a lower bound
   of its own: on a toppling tower of 50 boxes (963 regions) it proved 13
   fixels in the benchmark run, where the relaxation proved about one.
4. **Deadline.**  The MIP gets what is left of the time limit; when none is
   left, the heuristic's answer stands.

The bounds restrict the search to fixtures whose fixel forces stay within
them (the gap is relative to that problem); the answer is verified
independently like every other answer (:mod:`fixturing.core.verification`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from . import budget, lp

#: A unit's force bound: this many times the scaled load its part carries.
LOAD_FACTOR = 20.0
#: ... and never below this many times its force in a heuristic solution.
START_FACTOR = 1.5
#: Re-weighted L1 rounds (each one warm-started LP).
REWEIGHT_ROUNDS = 4
#: ``delta`` of the re-weighting, relative to the largest unit force.
REWEIGHT_DELTA = 1e-2
#: Cost of a unit's force in the MIP objective (binaries cost 1).
FORCE_COST = 1e-3
#: Up-component of a contact normal above which one part rests on the other.
RESTS_COS = 0.5
#: Above this many parts the carried loads are not computed (one bound for all).
MAX_PARTS_FOR_LOADS = 4000
#: Rounds of the LP relaxation that look for violated motion cuts (0: none).
CUT_ROUNDS = 30
#: Each relaxation round closes the units of least z up to these sums of z.
RELAX_SHARES = (0.95, 0.5, 0.2)
#: Cut rounds stop after this many rounds that raise the bound by less than STALL.
STALL_ROUNDS = 2
STALL = 1e-3
#: Weight of a unit's relaxed ``z`` (plus one) in a round's local falls.
RELAX_WEIGHT = 100.0
#: A cut found in a round is kept when the relaxed solution misses it by this much.
VIOLATION = 1e-6
#: Falling motions' cuts get the knapsack coefficients (else all ones).  Off:
#: on the toppling towers they did not raise the bound over the plain cover
#: rows, and HiGHS took four to five times longer to close a 119-region MIP.
KNAPSACK = False
#: Smallest coefficient of a knapsack cut.
MIN_CUT_COEF = 1e-3
#: Share of the MIP's time the cut rounds may use.
CUT_SHARE = 0.4
#: Random non-level functionals tried per relaxation round.
RELAX_DIRECTIONS = 4
#: Largest group tried by :func:`motion_cut_pool`'s smallest local falls:
#: a part with at most this many of the parts resting on it (0: none tried).
GROUP_PARTS = 16
#: Seconds the set-cover MIP of :func:`cover_bound` may take.
COVER_SECONDS = 2.0


@dataclass
class FewestModel:
    """The fixel LP of one load case in the unit form the MIP works on.

    Attributes
    ----------
    c, A_eq, b_eq, A_ub, b_ub, lo, hi
        The plain fixel LP (cost 1 on forces, the tie-break on its extra
        variables).
    force_cols : list of ndarray
        Columns of each unit's force (one for a region, the cone edges of
        a sample).
    unit_part : ndarray
        Part index of each unit.
    n_contact : int
        Columns of the contacts between parts (the first ones).
    unit_cols : list of ndarray
        Every column of each unit (force, plane moments, tie-break).
    """

    c: np.ndarray
    A_eq: sp.csc_matrix
    b_eq: np.ndarray
    A_ub: sp.csr_matrix
    b_ub: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    force_cols: list
    unit_part: np.ndarray
    n_contact: int
    unit_cols: list = field(default_factory=list)
    unit_of_col: np.ndarray = field(default=None)
    #: Columns of every corner of every unit's region (a sample: its own
    #: column), in the scaled rows of ``A_eq``; None with friction.
    vertex_cols: sp.csc_matrix | None = None
    #: The unit of each column of :attr:`vertex_cols`.
    vertex_unit: np.ndarray | None = None

    def __post_init__(self):
        self.unit_of_col = np.full(len(self.c), -1, dtype=np.int64)
        for k, cols in enumerate(self.force_cols):
            self.unit_of_col[cols] = k
        if not self.unit_cols:
            self.unit_cols = list(self.force_cols)

    @property
    def n_units(self) -> int:
        return len(self.force_cols)

    def unit_forces(self, x: np.ndarray) -> np.ndarray:
        """Each unit's total force in a solution ``x``."""
        mine = self.unit_of_col >= 0
        return np.bincount(self.unit_of_col[mine], weights=np.maximum(x[mine], 0.0),
                           minlength=self.n_units)

    def support(self, x: np.ndarray, threshold: float) -> np.ndarray:
        """Units whose force exceeds ``threshold`` times the largest one."""
        f = self.unit_forces(x)
        return np.flatnonzero(f > threshold * max(float(f.max(initial=0.0)), 1e-300))

    def restricted(self, units: np.ndarray, time_limit: float | None, backend) -> lp.LPResult:
        """The LP with only ``units`` open for fixels, solved on their columns only.

        A closed unit's columns (force, plane moments, tie-break) go, with
        the inequality rows that touch them (its half-planes and tie-break
        rows, which involve no other unit).  The result's ``x`` is expanded
        to the full column layout (zeros for the closed units).
        """
        closed_unit = np.ones(self.n_units, bool)
        closed_unit[np.asarray(units, int)] = False
        drop = np.zeros(len(self.c), bool)
        for k in np.flatnonzero(closed_unit):
            drop[self.unit_cols[k]] = True
        keep = np.flatnonzero(~drop)
        touched = np.asarray(abs(self.A_ub[:, np.flatnonzero(drop)]).sum(1)).ravel() > 0
        rows = np.flatnonzero(~touched)
        res = lp.solve(self.c[keep], A_eq=self.A_eq[:, keep], b_eq=self.b_eq,
                       A_ub=self.A_ub[rows][:, keep], b_ub=self.b_ub[rows], lb=self.lo[keep],
                       ub=self.hi[keep], time_limit=time_limit, backend=backend)
        if res.x is not None:
            x = np.zeros(len(self.c))
            x[keep] = res.x
            res.x = x
        return res


def unit_model(prob, c, A_eq, A_ub, b_ub, lo, hi, g, base, nr, sbase, ns) -> FewestModel:
    """The :class:`FewestModel` of a fixel LP from :func:`fixturing.core.fixel_lp._case_problem`."""
    ke = prob.edges
    n_cols = sbase + ns * ke
    force_cols = [np.array([base + k]) for k in range(nr)]
    force_cols += [sbase + k * ke + np.arange(ke) for k in range(ns)]
    # Regions: c, ds, dt and the two tie-break variables (see _case_problem).
    unit_cols = [np.array([base + k, base + nr + k, base + 2 * nr + k, n_cols + 2 * k, n_cols + 2 * k + 1])
                 for k in range(nr)]
    unit_cols += [sbase + k * ke + np.arange(ke) for k in range(ns)]
    parts = [reg.part for reg in prob.regions] + [smp.part for smp in prob.samples]
    A = sp.csc_matrix(A_eq)
    V, owner = (None, None) if prob.mu > 0 else _vertex_columns(prob, A, base, nr, sbase, ns)
    return FewestModel(c=np.asarray(c, float), A_eq=A, b_eq=-np.asarray(g, float),
                       A_ub=sp.csr_matrix(A_ub), b_ub=np.asarray(b_ub, float), lo=lo, hi=hi,
                       force_cols=force_cols, unit_part=np.array(parts, dtype=np.int64),
                       n_contact=prob.wm.n_columns, unit_cols=unit_cols, vertex_cols=V, vertex_unit=owner)


def _vertex_columns(prob, A: sp.csc_matrix, base: int, nr: int, sbase: int, ns: int):
    """The fixel column at every corner of every region, and each sample's column.

    A fixel at ``(s, t)`` in region ``k`` has the column
    ``A[:, c_k] + (s / L) A[:, ds_k] + (t / L) A[:, dt_k]`` (the moment arm
    is affine in the point), so over the region's convex polygon any linear
    function of the column takes its extremes at the corners.
    """
    blocks, owner = [], []
    if nr:
        polys = [np.asarray(reg.polygon, float) for reg in prob.regions]
        k = np.repeat(np.arange(nr), [len(p) for p in polys])
        st = np.vstack(polys) / prob.L
        V = (A[:, base + k] + A[:, base + nr + k] @ sp.diags(st[:, 0])
             + A[:, base + 2 * nr + k] @ sp.diags(st[:, 1]))
        blocks.append(V)
        owner.append(k)
    if ns:
        blocks.append(A[:, sbase + np.arange(ns)])
        owner.append(nr + np.arange(ns))
    if not blocks:
        return sp.csc_matrix((A.shape[0], 0)), np.zeros(0, np.int64)
    return sp.hstack(blocks, format="csc"), np.concatenate(owner).astype(np.int64)


def needy_parts(model: FewestModel, row_of_part: dict, backend, deadline: float | None = None) -> list[int]:
    """Parts that cannot be held by their contacts alone, every neighbour held rigidly.

    Each such part needs a fixel of its own in every fixture.  Past
    ``deadline`` (a ``time.perf_counter()`` value) the parts found so far
    are returned: each one's cut is valid on its own.
    """
    A = model.A_eq.tocsr()
    W = A[:, :model.n_contact].tocsc()
    out = []
    for p, r0 in row_of_part.items():
        if deadline is not None and time.perf_counter() >= deadline:
            break
        rows = np.arange(r0, r0 + 6)
        sub = W[rows]
        cols = np.flatnonzero(np.diff(sub.tocsc().indptr) > 0)
        b = model.b_eq[rows]
        if not len(cols):
            if np.any(np.abs(b) > 0):
                out.append(p)
            continue
        res = lp.solve(np.zeros(len(cols)), A_eq=sub[:, cols], b_eq=b,
                       lb=model.lo[cols], ub=model.hi[cols], backend=backend)
        if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
            out.append(p)
    return out


def smallest_falling_groups(separator, closure: dict, deadline: float | None = None):
    """For each part, the smallest of its lower groups that falls alone: their cuts.

    A part's *lower groups* are the prefixes of its closure
    (:func:`resting_closure`) ordered from the bottom up (by decreasing
    closure size: a part under another carries a superset), of at most
    :data:`GROUP_PARTS` parts and fewer than the whole closure (which
    :func:`motion_cut_pool` tries itself).  The first prefix with a local
    fall (:meth:`~fixturing.core.motion_cuts.MotionSeparator.local_fall`,
    every other part held still) gives a cover row.

    Validity is that of every local fall (:mod:`fixturing.core.motion_cuts`):
    the group's motion is admissible for the contacts with the held parts,
    so a fixture with no fixel in ``B(q)`` leaves it free to fall.  The
    group need not be connected and need not be the smallest one; being
    small only makes rows of different parts disjoint more often, and
    ``k`` pairwise disjoint rows prove ``k`` fixels (:func:`cover_bound`).

    Parameters
    ----------
    separator : motion_cuts.MotionSeparator
    closure : dict
        Part -> set of parts (itself and those resting on it).
    deadline : float, optional
        ``time.perf_counter()`` value after which no more LPs start.

    Yields
    ------
    list of motion_cuts.MotionCut
    """
    start = 1
    for part in sorted(closure, key=lambda p: (-len(closure[p]), p)):
        order = sorted(closure[part], key=lambda q: (-len(closure.get(q, ())), q))
        if order[0] != part:
            order.remove(part)
            order.insert(0, part)
        top = min(len(order) - 1, GROUP_PARTS)
        size = max(1, min(start, top))
        while size <= top:
            if deadline is not None and time.perf_counter() >= deadline:
                return
            found = [c for c in separator.local_fall(order[:size]) if len(c.units)]
            if found:
                yield found
                break
            size += 1
        # The next part (one level up, in a stack) falls from about the same size.
        start = max(1, size - 1)


def cover_bound(cut_sets: list, n_units: int, time_limit: float | None = None, backend=None) -> float:
    """A lower bound on the fixels of every verified fixture, from the cover rows alone.

    Every plain row ``sum_{k in S} z_k >= 1`` (knapsack rows are left out)
    holds for every verified fixture, so the fewest units that meet every
    row (a set cover, solved as a small MIP with only these rows) is a
    lower bound on the MIP's count: the MIP has the same rows and more.
    HiGHS' own dual bound is used when the time limit stops it, and the
    number of pairwise disjoint rows found greedily (each needs a unit of
    its own) when that is larger.  Neither needs the equilibrium rows,
    which at a thousand regions take longer to relax than the budget.

    Parameters
    ----------
    cut_sets : list
        Cover rows (unit arrays; ``(units, coefs)`` entries are skipped).
    n_units : int
    time_limit : float, optional
        Seconds for the set-cover MIP (default :data:`COVER_SECONDS`).
    backend : str or None

    Returns
    -------
    float
        0 when there are no rows.
    """
    rows = [np.unique(np.asarray(u, np.int64)) for u in cut_sets if not isinstance(u, tuple)]
    rows = [u for u in rows if len(u)]
    if not rows:
        return 0.0
    used = np.zeros(n_units, bool)
    disjoint = 0
    for u in sorted(rows, key=len):
        if not used[u].any():
            used[u] = True
            disjoint += 1
    A = sp.csr_matrix((-np.ones(sum(len(u) for u in rows)),
                       (np.repeat(np.arange(len(rows)), [len(u) for u in rows]), np.concatenate(rows))),
                      shape=(len(rows), n_units))
    res = lp.solve(np.ones(n_units), A_ub=A, b_ub=-np.ones(len(rows)), lb=np.zeros(n_units),
                   ub=np.ones(n_units), integrality=np.ones(n_units, int),
                   time_limit=COVER_SECONDS if time_limit is None else time_limit, backend=backend)
    best = float(disjoint)
    if res.x is not None and np.isfinite(res.objective):
        gap = res.mip_gap if np.isfinite(res.mip_gap) else 1.0
        best = max(best, float(res.objective) * (1.0 - min(max(gap, 0.0), 1.0)))
    return best


def resting_closure(assembly, contacts, row_of_part: dict) -> dict | None:
    """Each movable part with every part resting on it, transitively.

    ``q`` rests on ``p`` when a contact's normal into ``q`` points up
    (against gravity) by more than :data:`RESTS_COS`.  None above
    :data:`MAX_PARTS_FOR_LOADS` parts.
    """
    gn = np.asarray(assembly.gravity, float)
    up = -gn / (np.linalg.norm(gn) or 1.0)
    movable = list(row_of_part)
    if len(movable) > MAX_PARTS_FOR_LOADS:
        return None
    above: dict[int, set] = {p: set() for p in movable}
    for ct in contacts:
        a, b = ct.a, ct.b
        if a not in above or b not in above:
            continue
        d = float(ct.normal @ up)
        if d > RESTS_COS:        # normal into a points up: a rests on b
            above[b].add(a)
        elif d < -RESTS_COS:
            above[a].add(b)
    height = {p: float(np.asarray(assembly.parts[p].com) @ up) for p in movable}
    closure: dict[int, set] = {}
    for p in sorted(movable, key=lambda q: -height[q]):
        s = {p}
        for q in above[p]:
            s |= closure.get(q, {q})
        closure[p] = s
    return closure


def carried_loads(assembly, contacts, g: np.ndarray, row_of_part: dict) -> dict:
    """Scaled load each movable part carries: its own and that of the parts resting on it.

    The closure is :func:`resting_closure`'s, so the bottom of a tower
    carries the whole tower.
    """
    own = {p: float(np.abs(g[r0:r0 + 6]).sum()) for p, r0 in row_of_part.items()}
    closure = resting_closure(assembly, contacts, row_of_part)
    if closure is None:
        total = sum(own.values())
        return {p: total for p in row_of_part}
    return {p: sum(own[q] for q in closure[p]) for p in row_of_part}


@dataclass
class Heuristic:
    """The best support found before the MIP."""

    units: np.ndarray
    x: np.ndarray
    objective: float
    history: list = field(default_factory=list)
    peak_force: np.ndarray | None = None


def mip_objective(model: FewestModel, x: np.ndarray, units: np.ndarray) -> float:
    """The MIP's objective of a solution: count plus the small force cost."""
    return float(len(units) + FORCE_COST * model.unit_forces(x).sum())


def heuristic(model: FewestModel, x_lp: np.ndarray, threshold: float, backend,
              deadline: float | None, check=None) -> Heuristic:
    """Re-weighted L1 rounding from the LP's solution, then greedy dropping.

    Parameters
    ----------
    model : FewestModel
    x_lp : ndarray
        The plain LP's solution (the LP fixture).
    threshold : float
        ``Tolerances.fixel_force``.
    backend : str or None
    deadline : float or None
        ``time.perf_counter()`` value after which no more LPs start.
    check : callable, optional
        ``check(x) -> bool``: whether the fixels of a solution leave no
        motion that verification would reject (equilibrium alone does not
        exclude a mechanism of parts that rock without work).  A support
        is kept only when it passes.

    Returns
    -------
    Heuristic
    """
    from .warmlp import SharedMatrixLP

    def left():
        """Seconds for the next LP (None: no deadline)."""
        if deadline is None:
            return None
        return max(deadline - time.perf_counter(), budget.MIN_SOLVE_SECONDS)

    def expired() -> bool:
        return deadline is not None and time.perf_counter() >= deadline

    peak = model.unit_forces(x_lp)
    best_units = model.support(x_lp, threshold)
    best_x = x_lp
    history = [("lp", len(best_units))]
    fcols = np.concatenate(model.force_cols) if model.n_units else np.zeros(0, int)
    shared = SharedMatrixLP(model.c, A_eq=model.A_eq, A_ub=model.A_ub, b_ub=model.b_ub,
                            lb=model.lo, ub=model.hi, backend=backend)
    x = x_lp
    for _ in range(REWEIGHT_ROUNDS):
        if expired():
            break
        f = model.unit_forces(x)
        delta = REWEIGHT_DELTA * max(float(f.max(initial=0.0)), 1e-12)
        w = 1.0 / (f + delta)
        w = w / w.min()
        shared.set_costs(fcols, w[model.unit_of_col[fcols]])
        shared.time_limit = left()
        res = shared.solve(model.b_eq)
        if res.x is None:
            break
        x = res.x
        peak = np.maximum(peak, model.unit_forces(x))
        units = model.support(x, threshold)
        history.append(("reweighted", len(units)))
        if len(units) < len(best_units) and (check is None or check(x)):
            best_units, best_x = units, x
    # Greedy: drop units while the rest still holds (and passes ``check``):
    # first those the last re-weighted solution left without force, weakest
    # first; blocks of units at a time, halved on a failure, doubled on a
    # success, so that runs of droppable units cost few LPs.
    f_best = model.unit_forces(best_x)[best_units]
    f_last = model.unit_forces(x)[best_units]
    order = np.lexsort((f_best, f_last > threshold * max(float(f_last.max(initial=0.0)), 1e-300)))
    units = list(best_units[order])
    res = model.restricted(np.array(units, int), left(), backend)
    if res.x is not None:
        best_x = res.x
    k, block = 0, max(1, len(units) // 4)
    while k < len(units):
        if expired():
            break
        b = min(block, len(units) - k)
        trial = np.array(units[:k] + units[k + b:], int)
        res = model.restricted(trial, left(), backend)
        if res.ok and res.x is not None and (check is None or check(res.x)):
            units = list(trial)
            best_x = res.x
            peak = np.maximum(peak, model.unit_forces(res.x))
            block = 2 * b
        elif b > 1:
            block = b // 2
        else:
            k += 1
    best_units = np.array(sorted(units), int)
    history.append(("greedy", len(best_units)))
    return Heuristic(units=best_units, x=best_x, objective=mip_objective(model, best_x, best_units),
                     history=history, peak_force=peak)


def unit_bounds(model: FewestModel, loads: dict, heur: Heuristic, big_m: float) -> np.ndarray:
    """Per-unit force bounds (scaled): the part's carried load times :data:`LOAD_FACTOR`.

    Never above the one big-M of the old form, never below
    :data:`START_FACTOR` times the largest force a heuristic solution put
    on the unit (so the start stays feasible).
    """
    u = np.array([LOAD_FACTOR * loads.get(int(p), 0.0) for p in model.unit_part])
    if big_m > 0:
        u = np.minimum(u, big_m)
    floor = START_FACTOR * (heur.peak_force if heur.peak_force is not None else 0.0)
    return np.maximum(np.maximum(u, floor), 1e-9)


@dataclass
class MIPOutcome:
    """What :func:`solve_fewest` found.

    Attributes
    ----------
    x : ndarray or None
        The MIP's solution (LP columns only) when it is better than the
        start, else None.
    units : ndarray
        Its units.
    lower : float
        A lower bound on the MIP objective (HiGHS' dual bound, or the
        number of cuts when HiGHS gave none).
    result : lp.LPResult
    stats : dict
    """

    x: np.ndarray | None
    units: np.ndarray
    lower: float
    result: lp.LPResult
    stats: dict = field(default_factory=dict)

    def gap(self, objective: float) -> float:
        """Relative gap of an answer with MIP objective ``objective``."""
        if not objective > 0:
            return 0.0
        return float(min(1.0, max(0.0, (objective - self.lower) / objective)))


def _mip_matrices(model: FewestModel, bounds: np.ndarray, cut_sets: list, tie_break_cols: np.ndarray) -> dict:
    """The MIP's arrays: LP columns then one binary per unit; link rows and cover rows."""
    n = len(model.c)
    m = model.n_units
    # Rows: force of unit k - U_k z_k <= 0.
    rows, cols, vals = [], [], []
    for k, fc in enumerate(model.force_cols):
        rows.append(np.full(len(fc), k)); cols.append(fc); vals.append(np.ones(len(fc)))
    rows.append(np.arange(m)); cols.append(n + np.arange(m)); vals.append(-bounds)
    link = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(m, n + m))
    # Cover cuts: -sum z over a cut's units <= -1.
    n_cut = len(cut_sets)
    pairs = [_cut_pair(u) for u in cut_sets]
    cut_rows = [np.full(len(u), i) for i, (u, _) in enumerate(pairs)]
    cut_cols = [n + u for u, _ in pairs]
    cut_vals = [-a for _, a in pairs]
    cuts = sp.csr_matrix((np.concatenate(cut_vals) if cut_vals else np.zeros(0),
                          (np.concatenate(cut_rows) if cut_rows else np.zeros(0, int),
                           np.concatenate(cut_cols) if cut_cols else np.zeros(0, int))),
                         shape=(n_cut, n + m))
    A_ub = sp.vstack([sp.hstack([model.A_ub, sp.csr_matrix((model.A_ub.shape[0], m))]), link, cuts],
                     format="csr")
    b_ub = np.r_[model.b_ub, np.zeros(m), -np.ones(n_cut)]
    A_eq = sp.hstack([model.A_eq, sp.csc_matrix((model.A_eq.shape[0], m))], format="csc")
    c = np.zeros(n + m)
    c[tie_break_cols] = model.c[tie_break_cols]
    fcols = np.concatenate(model.force_cols) if m else np.zeros(0, int)
    c[fcols] = FORCE_COST
    c[n:] = 1.0
    lo = np.r_[model.lo, np.zeros(m)]
    hi = np.r_[model.hi, np.ones(m)]
    return {"c": c, "A_eq": A_eq, "b_eq": model.b_eq, "A_ub": A_ub, "b_ub": b_ub, "lb": lo, "ub": hi}


def _cut_pair(cut) -> tuple[np.ndarray, np.ndarray]:
    """A cut as (units, coefficients): a bare unit array has coefficients one."""
    if isinstance(cut, tuple):
        return np.asarray(cut[0], np.int64), np.asarray(cut[1], float)
    u = np.asarray(cut, np.int64)
    return u, np.ones(len(u))


def cut_value(cut, z: np.ndarray) -> float:
    """Left-hand side ``sum a_k z_k`` of a cut (``>= 1`` when it holds)."""
    u, a = _cut_pair(cut)
    return float(a @ z[u])


def knapsack_coefficients(separator, q: np.ndarray, units: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Coefficients ``min(1, b_k U_k / g^T q)`` of a falling motion's cut.

    ``b_k = max_v (-w_k(v)^T q)`` is the most a unit force at unit ``k``
    can resist ``q`` (its worst corner).  Virtual work on ``q`` of any
    equilibrium with forces ``f`` gives ``sum_k b_k f_k >= g^T q`` (the
    contacts between parts only take work out, ``W_c^T q >= 0``); with
    ``f_k <= U_k z_k``, ``sum_k b_k U_k z_k >= g^T q``, and for binary ``z``
    each coefficient may be cut to 1 (one unit with ``b_k U_k >= g^T q``
    meets the row alone).  So the row holds for every fixture the MIP
    represents (an equilibrium within the per-unit bounds).  Coefficients
    are never below :data:`MIN_CUT_COEF` (rounding up keeps the row valid).
    """
    gamma = float(separator.g @ q)
    block = separator.blocking_amounts(q)[units]
    return np.clip(block * bounds[units] / gamma, MIN_CUT_COEF, 1.0)


def part_cut_sets(model: FewestModel, parts: list[int]) -> list[np.ndarray]:
    """The cover rows of :func:`needy_parts`: every unit of each part."""
    return [np.flatnonzero(model.unit_part == p) for p in parts]


def _key(cut) -> bytes:
    u, a = _cut_pair(cut)
    return u.tobytes() + np.round(a, 9).tobytes()


def motion_cut_pool(model: FewestModel, separator, heur: Heuristic, bounds: np.ndarray,
                    cut_sets: list, tie_break_cols: np.ndarray, deadline: float | None,
                    backend=None, rounds: int | None = None,
                    closure: dict | None = None) -> tuple[list[np.ndarray], dict]:
    """Cover cuts from motions (:mod:`fixturing.core.motion_cuts`), found three ways.

    0. For every part, the smallest group of it and the parts resting on
       it (from the bottom up) that falls alone
       (:func:`smallest_falling_groups`); these come first and may use all
       the time.
    1. For every part (``closure``: with the parts resting on it), the
       motion of that group alone that falls and that the fewest units
       block (:meth:`~fixturing.core.motion_cuts.MotionSeparator.local_fall`).
    2. Rounds of the MIP's LP relaxation with the cuts so far: the units
       of least ``z`` are closed while their ``z`` sum to less than a share
       (:data:`RELAX_SHARES`) of one, and a motion that no other unit
       blocks gives a cut the relaxed solution violates; then every
       group's local fall again, weighted against the units of large
       ``z``.  Only cuts the relaxed solution violates are kept.

    With :data:`KNAPSACK`, falling motions' rows get
    :func:`knapsack_coefficients`.  The first
    way gets at most half of the time to ``deadline``, so that a
    relaxation (and its bound) is solved.  The rounds stop when the
    bound exceeds the heuristic's count less one, or stalls
    (:data:`STALL_ROUNDS`).

    Parameters
    ----------
    model : FewestModel
    separator : motion_cuts.MotionSeparator
    heur : Heuristic
    bounds : ndarray
        Per-unit force bounds.
    cut_sets : list of ndarray
        Cuts already known (kept first in the result).
    tie_break_cols : ndarray
    deadline : float or None
        ``time.perf_counter()`` value after which no more LPs start.
    backend : str or None
    rounds : int, optional
        Relaxation rounds (default :data:`CUT_ROUNDS`).
    closure : dict, optional
        :func:`resting_closure`.

    Returns
    -------
    (list of ndarray, dict)
        All cut sets (given ones first) and statistics: cuts of each kind,
        the last relaxation's bound, the rounds run.
    """
    rounds = CUT_ROUNDS if rounds is None else rounds
    pool = list(cut_sets)
    keys = {_key(u) for u in pool}
    stats = {"motion_cuts": 0, "falls": 0, "rocks": 0, "relaxation_rounds": 0, "relaxation_bound": None}

    def expired() -> bool:
        return deadline is not None and time.perf_counter() >= deadline

    def add(found, z=None) -> int:
        """Add the new cuts (with ``z``: only those it violates)."""
        new = 0
        for cut in found:
            if not len(cut.units):
                continue  # nothing can block it: left to the MIP (infeasible) and verification
            units = np.asarray(cut.units, np.int64)
            entry = units
            if cut.kind == "falls" and KNAPSACK:
                entry = (units, knapsack_coefficients(separator, cut.q, units, bounds))
            key = _key(entry)
            if key in keys or (z is not None and cut_value(entry, z) >= 1.0 - VIOLATION):
                continue
            keys.add(key)
            pool.append(entry)
            stats["motion_cuts"] += 1
            stats[cut.kind] += 1
            new += 1
        return new

    if rounds <= 0:
        return pool, stats
    rng = np.random.default_rng(7)
    t0 = time.perf_counter()
    half = None if deadline is None else t0 + 0.5 * (deadline - t0)
    # The smallest falling groups first: their rows are often disjoint
    # (a tall stack has one every few levels), which lifts the bound.  They
    # may take all the time: at a thousand regions the relaxation rounds
    # below do not finish one LP within it, and these rows give the bound.
    stats["groups"] = 0
    for group in smallest_falling_groups(separator, closure or {}, deadline):
        stats["groups"] += add(group)
    # Each part with all the parts resting on it, toppling alone (the rest held).
    for group in (closure or {}).values():
        if half is not None and time.perf_counter() >= half:
            break
        add(separator.local_fall(sorted(group)))
    stalls = 0
    for _ in range(rounds):
        if expired():
            break
        arr = _mip_matrices(model, bounds, pool, tie_break_cols)
        left = None if deadline is None else max(deadline - time.perf_counter(), budget.MIN_SOLVE_SECONDS)
        res = lp.solve(arr["c"], A_eq=arr["A_eq"], b_eq=arr["b_eq"], A_ub=arr["A_ub"], b_ub=arr["b_ub"],
                       lb=arr["lb"], ub=arr["ub"], time_limit=left, backend=backend)
        if not res.ok or res.x is None:
            break
        stats["relaxation_rounds"] += 1
        prev = stats["relaxation_bound"]
        stats["relaxation_bound"] = float(res.objective)
        # Stop when the bound meets the heuristic's count, or stalls.
        if res.objective > len(heur.units) - 1 + 1e-6:
            break
        stalls = stalls + 1 if prev is not None and res.objective < prev + STALL else 0
        if stalls >= STALL_ROUNDS:
            break
        z = np.maximum(res.x[len(model.c):], 0.0)
        # Close the units of least z while their sum stays below a share of
        # one: a motion that no open unit blocks gives a cut this solution
        # violates (its units' z sum to less than that share).
        order = np.argsort(z, kind="stable")
        found = 0
        for share in RELAX_SHARES:
            if expired():
                break
            n_closed = int(np.searchsorted(np.cumsum(z[order]), share, side="left"))
            found += add(separator.cuts(np.sort(order[n_closed:]), directions=RELAX_DIRECTIONS, rng=rng), z)
        # Each group's fall again, now avoiding the units the relaxation leans on.
        for group in (closure or {}).values():
            if expired():
                break
            found += add(separator.local_fall(sorted(group), weights=1.0 + RELAX_WEIGHT * z), z)
        if not found:
            break
    return pool, stats


def solve_fewest(model: FewestModel, heur: Heuristic, bounds: np.ndarray, needy: list,
                 tie_break_cols: np.ndarray, time_limit: float, backend,
                 cut_sets: list | None = None, lower: float | None = None) -> MIPOutcome:
    """The MIP with per-unit bounds and cover cuts, started from the heuristic.

    Parameters
    ----------
    model : FewestModel
    heur : Heuristic
    bounds : ndarray
        Per-unit force bounds.
    needy : list of int
        Parts that need a fixel of their own.
    tie_break_cols : ndarray
        Columns of the tie-break variables (their cost is kept).
    time_limit : float
        Seconds for the MIP.
    backend : str or None
    cut_sets : list of ndarray, optional
        Cover rows (unit sets), e.g. from :func:`motion_cut_pool`; when
        given they replace the needy parts' rows (which they include).
    lower : float, optional
        A known lower bound (the LP relaxation with the same cuts), used
        when HiGHS reports a weaker one.

    Returns
    -------
    MIPOutcome
    """
    n = len(model.c)
    m = model.n_units
    sets = part_cut_sets(model, needy) if cut_sets is None else list(cut_sets)
    # The cover rows' own set cover: a bound HiGHS' root often misses at this size.
    t_cover = time.perf_counter()
    cover = cover_bound(sets, m, min(COVER_SECONDS, 0.1 * time_limit), backend)
    cover = float(np.ceil(cover - 1e-6)) if cover > 0 else 0.0
    time_limit = max(time_limit - (time.perf_counter() - t_cover), budget.MIN_SOLVE_SECONDS)
    arr = _mip_matrices(model, bounds, sets, tie_break_cols)
    c = arr["c"]
    integrality = np.r_[np.zeros(n, int), np.ones(m, int)]
    start = np.r_[heur.x, np.zeros(m)]
    start[n + heur.units] = 1.0
    res = lp.solve(c, A_eq=arr["A_eq"], b_eq=arr["b_eq"], A_ub=arr["A_ub"], b_ub=arr["b_ub"],
                   lb=arr["lb"], ub=arr["ub"], integrality=integrality, time_limit=time_limit,
                   backend=backend, start=start)
    h_obj = float(c @ start)
    lower = max(float(len(needy)), float(lower or 0.0), cover)
    if res.x is not None and np.isfinite(res.objective) and np.isfinite(res.mip_gap):
        lower = max(lower, res.objective * (1.0 - min(max(res.mip_gap, 0.0), 1.0)))
    stats = {"cuts": len(sets), "start_fixels": int(len(heur.units)), "start_objective": h_obj,
             "lower_bound": lower, "cover_bound": cover}
    if res.x is not None and float(c @ res.x) < h_obj - 1e-9:
        units = np.flatnonzero(res.x[n:] > 0.5)
        return MIPOutcome(x=res.x[:n], units=units, lower=lower, result=res, stats=stats)
    return MIPOutcome(x=None, units=heur.units, lower=lower, result=res, stats=stats)


__all__ = [
    "FewestModel",
    "Heuristic",
    "MIPOutcome",
    "carried_loads",
    "heuristic",
    "motion_cut_pool",
    "needy_parts",
    "part_cut_sets",
    "solve_fewest",
    "unit_bounds",
    "unit_model",
]
