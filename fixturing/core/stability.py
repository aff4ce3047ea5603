"""First-order stability of frictionless assemblies (Wolter & Trinkle, sec. 3).

* Force formulation: find ``c >= 0`` with ``W c = -g``.  Feasible means no
  motion lowers the potential energy (Farkas' lemma); its solution is a set
  of compressive contact forces in equilibrium.
* Velocity formulation: minimise ``-g^T q`` subject to ``W^T q >= 0`` and
  ``|q| <= 1``.  A negative optimum is a fall-down motion.  A second solve
  with an L1 term keeps parts that need not move still.
* Zero-work motions (``W^T q >= 0``, ``g^T q = 0``, ``q != 0``) make the
  verdict *neutral*; they are described per part in words.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import lp, sweep
from .errors import SolverError
from .model import Assembly, Contact
from .tolerance import Tolerances
from .geometry import plane_axes
from .sweep import part_heights
from .warmlp import SharedMatrixLP
from .wrench import WrenchModel, build_wrench

STABLE = "stable"
NEUTRAL = "neutral"
UNSTABLE = "unstable"

_AXES = "XYZ"

#: Largest number of contact points whose forces are found by least squares.
QP_MAX_POINTS = 2000

#: Kind of a free motion that moves no material (a body of revolution
#: turning about its own axis); reported, but it does not make a verdict
#: neutral.
OWN_AXIS = "own-axis"


@dataclass
class PartMotion:
    """Motion of one part: COM velocity and angular velocity (normalised)."""

    part: int
    v: np.ndarray
    w: np.ndarray


@dataclass
class FreeMotion:
    """A zero-work motion of one part (others held), in words and numbers."""

    part: int
    kind: str  # "slide", "spin" or "move-away"
    direction: np.ndarray
    text: str


@dataclass
class StabilityResult:
    """Verdict of the stability test and the evidence behind it.

    Attributes
    ----------
    verdict : str
        ``stable``, ``neutral`` or ``unstable``.
    forces : (n_points,) array or None
        Contact force (N) at each point column, when equilibrium exists.
    residual : float
        ``|W c + g| / |g|`` of the forces (NaN without forces).
    motion : list of PartMotion
        Fall-down motion (unstable), parts that do not move are left out.
    free : list of FreeMotion
        Zero-work motions (neutral).
    coupled_free : list of int
        Parts moving in a zero-work motion found globally but not part by
        part (a coupled mechanism).
    wrench : WrenchModel
    solves : list of dict
        Solver statistics of every LP.
    friction : FrictionOutcome or None
        With friction (see :mod:`fixturing.core.frictional`): coefficients,
        force vectors, utilisation, the smallest coefficient that holds and
        the failure motion's sliding and opening contacts.  ``None`` for a
        frictionless analysis, whose ``forces`` are then per point column.
    """

    verdict: str
    forces: np.ndarray | None
    residual: float
    motion: list[PartMotion]
    free: list[FreeMotion]
    coupled_free: list[int]
    wrench: WrenchModel
    solves: list[dict] = field(default_factory=list)
    friction: object | None = None

    def free_text(self, assembly: Assembly) -> dict[str, str]:
        """Per part label, the sentence describing how it can move freely."""
        out: dict[int, list[str]] = {}
        for f in self.free:
            out.setdefault(f.part, []).append(f.text)
        return {assembly.parts[p].label or assembly.parts[p].name: _join(v) for p, v in out.items()}


def _join(texts: list[str]) -> str:
    groups: dict[str, list[str]] = {}
    for t in texts:
        verb, _, rest = t.partition(" ")
        groups.setdefault(verb, []).append(rest)
    phrases = []
    for verb, rests in groups.items():
        phrases.append(f"{verb} " + _and(rests))
    return "can " + _and(phrases)


def _and(items: list[str]) -> str:
    # "along X" + "along Y" -> "along X and Y"
    if all(i.split(" ", 1)[0] == items[0].split(" ", 1)[0] for i in items) and " " in items[0]:
        head = items[0].split(" ", 1)[0]
        tails = [i.split(" ", 1)[1] for i in items]
        return head + " " + (" and ".join(tails) if len(tails) <= 2 else ", ".join(tails[:-1]) + " and " + tails[-1])
    return " and ".join(items) if len(items) <= 2 else ", ".join(items[:-1]) + " and " + items[-1]


def _stat(name: str, res: lp.LPResult) -> dict:
    return {"lp": name, "status": res.status, "solver": res.solver, "seconds": res.seconds,
            "iterations": res.iterations, **res.size}


def solve_warnings(solves: list[dict]) -> list[str]:
    """Warnings for cosmetic QPs that stopped early and were replaced by their LP.

    Parameters
    ----------
    solves : list of dict
        The solve records of :func:`analyze` (``StabilityResult.solves``).

    Returns
    -------
    list of str
    """
    out = []
    names = [s.get("lp") for s in solves]
    for s in solves:
        if s.get("lp") == "force" and "force-lp" in names:
            out.append(f"the least-squares contact forces (a QP of {s.get('variables', 0)} variables) "
                       f"ended with status {s.get('status')} after {s.get('seconds', 0):.3g} s "
                       f"(limit {s.get('time_limit', 0):.3g} s); the forces shown are the LP's: "
                       "a valid equilibrium, not the smallest one")
        l1_clean = any(t.get("lp") == "velocity-clean-l1" and t.get("status") == lp.OPTIMAL
                       for t in solves)
        if s.get("lp") == "velocity-clean" and s.get("status") != lp.OPTIMAL and l1_clean:
            out.append(f"the least-squares fall-down motion (a QP of {s.get('variables', 0)} variables) "
                       f"ended with status {s.get('status')} after {s.get('seconds', 0):.3g} s; the "
                       "motion shown is cleaned by least L1 instead (an LP): it lowers the weight "
                       "with little needless motion")
        elif s.get("lp") == "velocity-clean" and s.get("status") != lp.OPTIMAL:
            out.append(f"the clean fall-down motion (a {'QP' if s.get('quadratic') else 'LP'} of "
                       f"{s.get('variables', 0)} variables) ended with status {s.get('status')} after "
                       f"{s.get('seconds', 0):.3g} s (limit {s.get('time_limit', 0):.3g} s); the motion "
                       "shown is the first LP's: it lowers the weight but may include needless motion")
        if s.get("lp") == "min-mu-undecided":
            out.append("the smallest coefficient of friction that would hold was not found "
                       f"({s.get('detail')}); the verdict does not depend on it")
    return out


def analyze(
    assembly: Assembly,
    contacts: list[Contact],
    tol: Tolerances,
    *,
    backend: str | None = None,
    min_mu: bool = True,
    wrench: WrenchModel | None = None,
    forces: np.ndarray | None = None,
    case_forces: tuple[np.ndarray, np.ndarray] | None = None,
) -> StabilityResult:
    """Run both formulations and classify the assembly.

    Parameters
    ----------
    assembly : Assembly
        With friction (``assembly.frictionless`` false) the contacts get
        friction cones (:func:`fixturing.core.frictional.analyze_with_friction`);
        without, the frictionless test runs exactly as it always has.
    contacts : list of Contact
    tol : Tolerances
    backend : str, optional
        LP backend (``highspy`` or ``scipy``).
    min_mu : bool
        With friction: also find the smallest coefficient that holds.
    wrench : WrenchModel, optional
        Frictionless: ``build_wrench(assembly, contacts)`` when the caller
        has it already.
    forces : ndarray, optional
        Frictionless: scaled forces on the columns of that matrix that the
        caller found for gravity.  When they are compressive and balance
        gravity to the residual :func:`equilibrium_forces` accepts, they
        are the equilibrium (the force LP is not solved); else it is.
    case_forces : (ndarray, ndarray), optional
        Frictionless: the sum of compressive forces on the columns of that
        matrix and the sum of the loads (scaled wrenches) they balance
        (verification's load cases).  They are only a starting point for
        the certificate that no zero-work motion exists
        (:func:`zero_work_parts`), which is checked on its own.

    Returns
    -------
    StabilityResult
    """
    if not assembly.frictionless:
        from .frictional import analyze_with_friction

        return analyze_with_friction(assembly, contacts, tol, backend=backend, min_mu=min_mu)
    wm = wrench if wrench is not None else build_wrench(assembly, contacts)
    solves: list[dict] = []
    given = _given_forces(wm, forces, tol)
    if given is None:
        coms = np.array([p.com for p in assembly.parts], dtype=float).reshape(-1, 3)
        given = equilibrium_forces(wm, tol, solves, backend,
                                   heights=part_heights(wm, coms, assembly.gravity),
                                   up=-assembly.gravity / (np.linalg.norm(assembly.gravity) or 1.0))
    forces, residual = given
    if forces is None:
        motion, _ = fall_down_motion(wm, tol, solves, backend)
        if not motion:
            raise SolverError("force LP is infeasible but no fall-down motion was found")
        return StabilityResult(verdict=UNSTABLE, forces=None, residual=float("nan"), motion=motion,
                               free=[], coupled_free=[], wrench=wm, solves=solves)
    # No energy-lowering motion exists (Farkas); look for zero-work motions.
    free = describe_free_motions(assembly, wm, tol)
    real = [f for f in free if f.kind != OWN_AXIS]
    coupled: list[int] = []
    if not real:
        # Only a motion of several parts together can still cost no work.
        coupled = zero_work_parts(wm, tol, solves, backend, case_forces=case_forces)
    verdict = NEUTRAL if (real or coupled) else STABLE
    return StabilityResult(verdict=verdict, forces=forces * wm.force_scale, residual=residual,
                           motion=[], free=free, coupled_free=coupled, wrench=wm, solves=solves)


def _given_forces(wm: WrenchModel, forces: np.ndarray | None, tol: Tolerances):
    """``(forces, residual)`` when ``forces`` are a compressive equilibrium of ``wm``, else None."""
    if forces is None or len(forces) != wm.n_columns or not len(wm.g):
        return None
    x = np.asarray(forces, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(x < -tol.lp_feasibility * max(float(np.abs(x).max(initial=0.0)), 1.0)):
        return None
    c = np.maximum(x, 0.0)
    resid = float(np.linalg.norm(wm.W @ c + wm.g) / max(np.linalg.norm(wm.g), 1e-300))
    if resid > tol.force_residual_factor * tol.lp_feasibility:
        return None
    return c, resid


def equilibrium_forces(wm: WrenchModel, tol: Tolerances, solves: list, backend=None,
                       *, interior: bool = False, heights: np.ndarray | None = None,
                       up: np.ndarray | None = None):
    """Force formulation; returns scaled forces and the relative residual.

    Returns ``(None, nan)`` when no compressive equilibrium exists.
    ``interior`` solves the LP (large models) by HiGHS' interior-point
    method first: on the friction-cone matrices of large stacks it decides
    several times faster than the simplex, infeasible ones above all.  The
    simplex runs when it does not decide.  With ``heights`` and ``up``
    (frictionless, from :data:`fixturing.core.sweep.SWEEP_MIN_COLUMNS`
    columns on) the statics sweep (:func:`fixturing.core.sweep.sweep_forces`)
    tries first, in linear time: its forces are a compressive equilibrium
    checked to the residual accepted here; when it gives up, the LP decides.
    """
    n = wm.n_columns
    if not len(wm.g):
        return np.zeros(n), 0.0
    if n == 0:
        return None, float("nan")
    if heights is not None and up is not None and not wm.frictional and n >= sweep.SWEEP_MIN_COLUMNS:
        t0 = time.perf_counter()
        sw = sweep.sweep_forces(wm, heights, up, tol)
        # "iterations": the parts balanced (all of them when it succeeded).
        solves.append({"lp": "force-sweep", "status": "balanced" if sw.forces is not None else "gave up",
                       "solver": "statics sweep (NNLS per part)", "seconds": time.perf_counter() - t0,
                       "iterations": sw.parts, "variables": n, "rows": wm.W.shape[0],
                       "nonzeros": int(wm.W.nnz), "widened": sw.widened,
                       "residual": sw.residual if np.isfinite(sw.residual) else None})
        if sw.forces is not None:
            return sw.forces, sw.residual
    # Least-squares forces: of the statically indeterminate distributions the
    # one with the smallest norm (even on a symmetric support), not a vertex
    # of the force polytope.  The QP costs about twice the LP, so large
    # models (and SciPy's fallback, which has no QP) solve the LP min sum(c):
    # any compressive equilibrium certifies the verdict.
    qp = lp.has_qp(backend) and n <= QP_MAX_POINTS
    res = None
    if interior and not qp:
        res = lp.solve(np.ones(n), A_eq=wm.W, b_eq=-wm.g, backend=backend, interior=True)
        solves.append(_stat("force-ipm", res))
        if not (res.ok or res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED):
            res = None
    if res is None:
        res = lp.solve(np.zeros(n) if qp else np.ones(n), A_eq=wm.W, b_eq=-wm.g, backend=backend,
                       hessian_diag=np.ones(n) if qp else None)
        solves.append(_stat("force", res))
    if qp and res.status != lp.OPTIMAL and res.status not in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
        # HiGHS' QP solver gave up or stopped at a limit: the LP answers the
        # same question (the verdict never waits on the least-squares nicety).
        res = lp.solve(np.ones(n), A_eq=wm.W, b_eq=-wm.g, backend=backend)
        solves.append(_stat("force-lp", res))
    if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:  # costs >= 0 on forces >= 0
        return None, float("nan")
    if res.limited and not res.ok:
        raise SolverError(f"the force LP stopped at its limit of {res.size.get('time_limit', 0):.3g} s "
                          f"({n} contact points) before it could decide; give more with --time-limit")
    if not res.ok:
        raise SolverError(f"force LP ended with status {res.status} ({res.detail})")
    c = np.maximum(res.x, 0.0)
    resid = float(np.linalg.norm(wm.W @ c + wm.g) / max(np.linalg.norm(wm.g), 1e-300))
    if resid > tol.force_residual_factor * tol.lp_feasibility:
        return None, resid
    return c, resid


def _motion_lp(wm: WrenchModel, objective_g: float, l1: float, extra_rows=None):
    """Velocity LP over q = p - m with p, m in [0, 1]."""
    nq = len(wm.g)
    WT = wm.W.T.tocsr()
    A = sp.hstack([-WT, WT], format="csr")  # -(W^T q) <= 0
    b = np.zeros(A.shape[0])
    if extra_rows is not None:
        A = sp.vstack([A, extra_rows[0]], format="csr")
        b = np.concatenate([b, extra_rows[1]])
    c = np.concatenate([-objective_g * wm.g, objective_g * wm.g]) + l1
    return c, A, b, np.zeros(2 * nq), np.ones(2 * nq)


def _spin_rows(wm: WrenchModel, n_cols: int, split: bool) -> tuple[sp.csr_matrix, np.ndarray]:
    """Rows ``+-(axis . w_p) <= 0`` that forbid spinning symmetric parts."""
    rows, cols, vals = [], [], []
    r = 0
    nq = len(wm.g)
    for p, axes in wm.spin_axes.items():
        r0 = wm.row_of_part[p] + 3
        for axis in axes:
            for sign in (1.0, -1.0):
                for k in range(3):
                    rows.append(r); cols.append(r0 + k); vals.append(sign * axis[k])
                    if split:
                        rows.append(r); cols.append(nq + r0 + k); vals.append(-sign * axis[k])
                r += 1
    return sp.csr_matrix((vals, (rows, cols)), shape=(r, n_cols)), np.zeros(r)


def fall_down_motion(wm: WrenchModel, tol: Tolerances, solves: list, backend=None):
    """Velocity formulation: a clean energy-lowering motion, or ``[]``.

    Returns
    -------
    motion : list of PartMotion
    energy_rate : float
        ``-g^T q`` (scaled; negative when unstable).
    """
    nq = len(wm.g)
    if nq == 0:
        return [], 0.0
    c, A, b, lo, hi = _motion_lp(wm, 1.0, 0.0, _spin_rows(wm, 2 * nq, True) if wm.spin_axes else None)
    res = None
    if wm.frictional and wm.n_columns > QP_MAX_POINTS:
        # A row per cone edge: HiGHS' interior-point method finds the energy
        # rate about five times faster than the simplex on large stacks (the
        # motion is cleaned below either way).
        res = lp.solve(c, A_ub=A, b_ub=b, lb=lo, ub=hi, backend=backend, interior=True)
        solves.append(_stat("velocity-ipm", res))
        if not res.ok:
            res = None
    if res is None:
        res = lp.solve(c, A_ub=A, b_ub=b, lb=lo, ub=hi, backend=backend)
        solves.append(_stat("velocity", res))
    if res.limited and not res.ok:
        raise SolverError(f"the velocity LP stopped at its limit of {res.size.get('time_limit', 0):.3g} s "
                          "before it found the fall-down motion; give more with --time-limit")
    if not res.ok:
        raise SolverError(f"velocity LP ended with status {res.status} ({res.detail})")
    best = float(res.objective)
    gscale = float(np.abs(wm.g).max())
    if best >= -tol.motion * gscale:
        return [], best
    # Second pass: the smallest motion (L1) that keeps most of the energy rate.
    # Least squares where HiGHS' QP is at hand: the steepest feasible descent,
    # independent of the world axes (a small energy rate keeps the box
    # bounds inactive); else least L1 (the LP).
    # With friction the QP's rows are the cone edges (k per point): from
    # QP_MAX_POINTS columns on it rarely ends before its limit, so the
    # least-L1 LP cleans the motion instead.
    qp = (lp.has_qp(backend) and nq <= 6 * QP_MAX_POINTS
          and not (wm.frictional and wm.n_columns > QP_MAX_POINTS))
    row = sp.csr_matrix(np.concatenate([-wm.g, wm.g])[None, :])
    extra_b = np.array([(tol.motion_keep_qp if qp else tol.motion_keep_lp) * best])
    if wm.spin_axes:
        srows, sb = _spin_rows(wm, 2 * nq, True)
        row = sp.vstack([row, srows], format="csr")
        extra_b = np.concatenate([extra_b, sb])
    c2, A2, b2, lo, hi = _motion_lp(wm, 0.0, 0.0 if qp else 1.0, (row, extra_b))
    res2 = None
    if wm.frictional and wm.n_columns > QP_MAX_POINTS and lp.resolve_backend(backend) == "highspy":
        # The least-L1 LP on the cone edges' rows is as degenerate as the
        # first pass: HiGHS' interior-point method (any optimum is a least-L1
        # motion; 13-16 s against 23 s by the simplex on a 300-box toppling
        # tower, the same moving parts and rate); the simplex when it does
        # not end optimal.
        res2 = lp.solve(c2, A_ub=A2, b_ub=b2, lb=lo, ub=hi, backend=backend, interior=True)
        if res2.ok and res2.status == lp.OPTIMAL:
            res2.size["method"] = "interior point"
        else:
            solves.append({**_stat("velocity-clean-ipm", res2), "quadratic": False})
            res2 = None
    if res2 is None:
        res2 = lp.solve(c2, A_ub=A2, b_ub=b2, lb=lo, ub=hi, backend=backend,
                        hessian_diag=np.ones(2 * nq) if qp else None)
    solves.append({**_stat("velocity-clean", res2), "quadratic": qp})
    # A clean motion that stopped early (time limit) may be any point of the
    # feasible set: only an optimal one replaces the first pass's motion.
    x = res2.x if (res2.ok and res2.status == lp.OPTIMAL) else res.x
    if qp and res2.status == lp.ERROR:
        # HiGHS' active-set QP can fail at once on a degenerate motion cone
        # (hundreds of contact points on the rings of a pin in its hole):
        # clean the motion by least L1 instead, as without the QP.
        extra_b[0] = tol.motion_keep_lp * best
        c3, A3, b3, lo, hi = _motion_lp(wm, 0.0, 1.0, (row, extra_b))
        res3 = lp.solve(c3, A_ub=A3, b_ub=b3, lb=lo, ub=hi, backend=backend)
        solves.append({**_stat("velocity-clean-l1", res3), "quadratic": False})
        if res3.ok and res3.status == lp.OPTIMAL:
            x = res3.x
    q = x[:nq] - x[nq:]
    rate = float(-wm.g @ q)
    physical = q * wm.row_scale if wm.row_scale is not None else q
    return _split_motion(wm, physical, tol), rate


def _split_motion(wm: WrenchModel, q: np.ndarray, tol: Tolerances) -> list[PartMotion]:
    scale = max(float(np.abs(q).max()), 1e-300)
    out = []
    for p, r0 in wm.row_of_part.items():
        v = q[r0:r0 + 3] / scale
        w = q[r0 + 3:r0 + 6] / scale / wm.length_scale
        if np.abs(q[r0:r0 + 6]).max() / scale > tol.moving_part:
            out.append(PartMotion(p, v, w))
    return out


def _zero_work_cone(wm: WrenchModel) -> tuple[sp.csr_matrix, np.ndarray]:
    """Rows ``A q <= 0`` of the zero-work cone: ``W^T q >= 0``, ``g^T q = 0``, no spin of symmetric parts."""
    nq = len(wm.g)
    A = sp.vstack([-wm.W.T.tocsr(), sp.csr_matrix(-wm.g[None, :]), sp.csr_matrix(wm.g[None, :]),
                   _spin_rows(wm, nq, False)[0]], format="csr")
    return A, np.zeros(A.shape[0])


def zero_work_parts(wm: WrenchModel, tol: Tolerances, solves: list, backend=None, *,
                    case_forces: tuple[np.ndarray, np.ndarray] | None = None) -> list[int]:
    """Parts that move in some zero-work motion of the whole assembly.

    Maximises ``t^T q`` and ``-t^T q`` for a random direction ``t`` over
    ``W^T q >= 0, g^T q = 0, |q| <= 1``: any non-zero cone of such motions
    gives a positive value for one sign almost surely.

    With ``case_forces`` (frictionless: the summed compressive forces of
    several load cases and their summed loads) the answer "none" is first
    sought by a certificate built from them
    (:func:`_zero_work_certificate`): it bounds both LPs' optima below
    their threshold, so when it certifies the LPs are not solved and the
    answer is the same empty list.  Otherwise the two LPs decide as
    without it.
    """
    nq = len(wm.g)
    if nq == 0:
        return []
    rng = np.random.default_rng(12345)
    t = rng.normal(size=nq)
    if (case_forces is not None and not wm.frictional
            and _zero_work_certificate(wm, t, case_forces[0], case_forces[1], solves, tol)):
        return []
    A, b = _zero_work_cone(wm)
    moving: set[int] = set()
    for sign in (1.0, -1.0):
        res = lp.solve(-sign * t, A_ub=A, b_ub=b, lb=-np.ones(nq), ub=np.ones(nq), backend=backend)
        solves.append(_stat("zero-work", res))
        if not res.ok:
            continue
        if -res.objective > tol.zero_work * np.abs(t).sum():
            q = res.x
            for p, r0 in wm.row_of_part.items():
                if np.abs(q[r0:r0 + 6]).max() > tol.moving_part:
                    moving.add(p)
    return sorted(moving)


#: Refinement steps of the least-norm solves in :func:`zero_work_points`.
_REFINE_STEPS = 2


def _zero_work_certificate(wm: WrenchModel, t: np.ndarray, forces: np.ndarray, loads: np.ndarray,
                           solves: list | None, tol: Tolerances) -> bool:
    """True when a dual certificate shows that :func:`zero_work_parts`' LPs find no motion.

    Those LPs maximise ``s t^T q`` (both signs ``s``) over the zero-work
    cone ``W^T q >= 0``, ``g^T q = 0``, the spin rows ``S^T q = 0``, and
    ``|q| <= 1``, and report a motion only when the optimum exceeds
    ``tol.zero_work * |t|_1``.  If ``W c + l g + S m = -s t + e`` with
    ``c >= 0`` (``l``, ``m`` any numbers), then for every such ``q``
    ``s t^T q = -c^T W^T q - l g^T q - m^T S^T q + e^T q <= |e|_1``
    (the first term is at most 0, the next two are 0, and ``|q|_inf <=
    1``).  So when both signs have such a point with ``|e|_1`` at most
    ``tol.certificate_share`` times that threshold, neither LP's optimum
    reaches it and both would report nothing.  How ``c`` is found does not
    matter; ``e`` is recomputed here from the final ``c``.

    The points are built from ``forces`` ``C >= 0``, balancing ``loads``
    (the load cases' sums; robust mode's twelve disturbances cancel in
    pairs, so ``loads`` is about ``k g``).  On the columns ``J`` where
    ``C`` is clearly positive (``tol.certificate_support``) and the spin
    columns, least-norm solutions of ``[W_J, S] (u, m) = -t`` and
    ``[W_J, S] (v, n) = -(W_J C_J + k g)`` (``k = loads . g / |g|^2``) are
    found from one sparse factorisation of ``[W_J, S] [W_J, S]^T``, with
    iterative refinement.  ``C' = C_J + v`` balances ``k g`` (with the spin
    columns' ``n``) and must stay positive; then ``c = s u + mu C'`` on
    ``J`` with the smallest ``mu >= 0`` that keeps it non-negative gives
    ``W_J c + mu k g + S (s m + mu n) = -s t + e``
    (:func:`zero_work_points`).  False means only "not certified" (the
    LPs then decide): columns that do not span the rows, or a residual
    above the limit.
    """
    nq = len(wm.g)
    if nq == 0 or wm.n_columns == 0 or len(forces) != wm.n_columns or len(loads) != nq:
        return False
    t0 = time.perf_counter()
    points = zero_work_points(wm, t, forces, loads, tol)
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    ok = points is not None and all(
        np.abs(wm.W @ c + l * wm.g + S @ m + sign * t).sum() <= limit
        for sign, (c, l, m, S) in zip((1.0, -1.0), points))
    if solves is not None:
        solves.append({"lp": "zero-work-certificate", "status": "certified" if ok else "not certified",
                       "solver": "least squares (sparse LU)", "seconds": time.perf_counter() - t0,
                       "iterations": 1, "variables": wm.n_columns, "rows": nq, "nonzeros": int(wm.W.nnz)})
    return ok


def zero_work_points(wm: WrenchModel, t: np.ndarray, forces: np.ndarray, loads: np.ndarray,
                     tol: Tolerances) -> list[tuple] | None:
    """The candidate points of :func:`_zero_work_certificate`, one per sign of ``t`` (+, then -).

    Parameters
    ----------
    wm : WrenchModel
        Frictionless.
    t : (n_rows,) array
        The functional the zero-work LPs maximise (both signs).
    forces : (n_columns,) array
        Compressive forces (clipped at zero here) balancing ``loads``.
    loads : (n_rows,) array
        The loads they balance, about a multiple of gravity.
    tol : Tolerances
        ``certificate_support`` picks the columns used.

    Returns
    -------
    list of (c, l, m, S) or None
        ``c >= 0`` on every column of ``wm``, gravity's multiple ``l``, the
        spin columns ``S`` (a sparse matrix, possibly without columns) and
        their free multipliers ``m``, aimed at ``W c + l g + S m = -s t``;
        the caller checks the residual.  None when the columns do not span
        the rows (the sparse factorisation is singular), the results are
        not finite, or the base forces do not stay positive.
    """
    nq = len(wm.g)
    C = np.maximum(np.asarray(forces, dtype=float), 0.0)
    gg = float(wm.g @ wm.g)
    top = float(C.max(initial=0.0))
    if nq == 0 or gg <= 0 or not top > 0 or not np.all(np.isfinite(C)):
        return None
    J = np.flatnonzero(C > tol.certificate_support * top)
    WJ = wm.W.tocsc()[:, J]
    spin = _spin_columns(wm)
    S = sp.csc_matrix(np.array(spin).T) if spin else sp.csc_matrix((nq, 0))
    A = sp.hstack([WJ, S], format="csc") if spin else WJ
    k = float(np.asarray(loads, dtype=float) @ wm.g) / gg
    try:
        lu = spla.splu((A @ A.T).tocsc())
    except (RuntimeError, ValueError):  # singular: the columns do not span every row
        return None

    def least_norm(rhs: np.ndarray) -> np.ndarray:
        y = A.T @ lu.solve(rhs)
        for _ in range(_REFINE_STEPS):
            y = y + A.T @ lu.solve(rhs - A @ y)
        return y

    u = least_norm(-t)
    CJ = C[J]
    v = least_norm(-(WJ @ CJ + k * wm.g))
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
        return None
    nj = len(J)
    base = CJ + v[:nj]
    if not np.all(base > 0):
        return None
    out = []
    for sign in (1.0, -1.0):
        su = sign * u[:nj]
        neg = su < 0
        mu = float(np.max(-su[neg] / base[neg])) if neg.any() else 0.0
        c = np.zeros(wm.n_columns)
        c[J] = np.maximum(su + mu * base, 0.0)
        out.append((c, mu * k, sign * u[nj:] + mu * v[nj:], S))
    return out


def nonlevel_zero_work(wm: WrenchModel, down: np.ndarray, backend=None, solves: list | None = None,
                       tol: Tolerances | None = None, heights: np.ndarray | None = None) -> bool:
    """True if some zero-work motion is not level.

    Level motions keep every centre of mass at its height and turn parts
    only about the vertical (sliding and spinning on a frictionless floor).
    Over the zero-work cone ``W^T q >= 0, g^T q = 0, |q| <= 1`` this
    maximises a random combination (both signs) of the non-level parts of
    ``q``: each part's vertical velocity and its rotation about the two
    horizontal axes.  The test does not depend on the world axes.

    The answer "all level" is first sought by its certificate
    (:func:`_level_certificate`, two force-like LPs on ``W``, a few times
    cheaper on large stacks); only when that does not certify does the
    motion LP above decide.  The certificate bounds that LP's optimum, so
    the answer is the same.  With ``heights`` (frictionless; each movable
    part's height in row order, :func:`fixturing.core.sweep.part_heights`)
    the same certificate is first sought by the statics sweep
    (:func:`_sweep_level_certificate`, linear in the parts), and the LPs
    run only when it does not certify.
    """
    tol = tol or Tolerances()
    if heights is not None and not wm.frictional and _sweep_level_certificate(wm, down, heights, solves, tol):
        return False
    if _level_certificate(wm, down, backend, solves, tol):
        return False
    return nonlevel_motion(wm, down, backend, solves, tol) is not None


def _nonlevel_functional(wm: WrenchModel, down: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(P^T t, t)``: the random non-level functional of :func:`nonlevel_motion` on ``q``.

    ``P`` has three rows per movable part: ``down`` on its force rows,
    ``h1`` and ``h2`` (the horizontal axes) on its moment rows; ``t`` is
    random.  ``P^T t`` is formed entry by entry in the order of a sparse
    product (each sum starts from 0.0 and adds the rows in turn), so its
    bits are those of ``P.T @ t`` without building ``P``.
    """
    nq = len(wm.g)
    down = down / max(np.linalg.norm(down), 1e-300)
    h1, h2 = plane_axes(down)
    r0 = np.fromiter(wm.row_of_part.values(), dtype=np.int64, count=len(wm.row_of_part))
    rng = np.random.default_rng(2024)
    t = rng.normal(size=3 * len(r0))
    T = t.reshape(-1, 3)
    a = np.zeros(nq)
    idx = r0[:, None] + np.arange(3)[None, :]
    d, e1, e2 = (np.asarray(v, dtype=float)[None, :] for v in (down, h1, h2))
    a[idx] = 0.0 + T[:, 0:1] * d
    a[idx + 3] = (0.0 + T[:, 1:2] * e1) + T[:, 2:3] * e2
    return a, t


def _level_certificate(wm: WrenchModel, down: np.ndarray, backend, solves: list | None,
                       tol: Tolerances) -> bool:
    """True when a dual certificate shows that :func:`nonlevel_motion` finds no motion.

    That LP maximises ``s a^T q`` (``a = P^T t``, both signs ``s``) over
    ``W^T q >= 0``, ``g^T q = 0``, the spin rows ``e^T q = 0`` and
    ``|q| <= 1``.  If ``W c + l g + S m = -s a + e`` with ``c >= 0`` (``l``,
    ``m`` free; ``S`` the spin rows' columns), then on that set
    ``s a^T q = -c^T W^T q + e^T q <= |e|_1``.  So when both signs have
    such a point with ``|e|_1`` well below the LP's threshold
    (``tol.zero_work * |t|_1``), its optimum is below it too: it would
    answer None.  The points come from one warm-started feasibility LP
    (zero costs: fewer pivots than least total force on the walls and
    towers measured) for both right-hand sides; ``e`` is recomputed here
    from the clipped point.  False means only "not certified".
    """
    nq = len(wm.g)
    if nq == 0 or wm.n_columns == 0:
        return False
    a, t = _nonlevel_functional(wm, down)
    E = sp.csc_matrix(np.array([wm.g] + _spin_columns(wm)).T)
    A = sp.hstack([wm.W, E, -E], format="csc")
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    model = SharedMatrixLP(np.zeros(A.shape[1]), A_eq=A, backend=backend)
    for sign in (1.0, -1.0):
        res = model.solve(-sign * a)
        if solves is not None:
            solves.append(_stat("level-certificate", res))
        if not res.ok or res.x is None:
            return False
        x = np.maximum(np.asarray(res.x, dtype=float), 0.0)
        if not np.abs(A @ x + sign * a).sum() <= limit:
            return False
    return True


def _spin_columns(wm: WrenchModel) -> list[np.ndarray]:
    """The columns ``S`` of the spin rows: each symmetric part's axis on its rotation rows."""
    nq = len(wm.g)
    out = []
    for p, axes in wm.spin_axes.items():
        r0 = wm.row_of_part[p] + 3
        for axis in axes:
            col = np.zeros(nq)
            col[r0:r0 + 3] = axis
            out.append(col)
    return out


#: Gravity's multiple in the sweep's level certificate, in units of the
#: largest ratio ``|a_p| / |g_p|`` over the parts: the first factor whose
#: loads the sweep balances for both signs is used.
LEVEL_SWEEP_FACTORS = (10.0, 1000.0)


def _sweep_level_certificate(wm: WrenchModel, down: np.ndarray, heights: np.ndarray,
                             solves: list | None, tol: Tolerances) -> bool:
    """The certificate of :func:`_level_certificate`, its points found by the statics sweep.

    The certificate is ``W c + l g + S m = -s a + e`` with ``c >= 0`` and
    ``|e|_1`` below the same limit, for both signs ``s``; how ``c`` is found
    does not matter, so the LPs can be skipped whenever another method
    finds it.  Here ``l`` is fixed at ``lam = f max_p |a_p| / |g_p|`` (the
    non-level functional outweighed ``f`` times by gravity on every part:
    each part's load is its weight slightly moved and scaled) and
    :func:`fixturing.core.sweep.sweep_loads` balances the two loads
    ``lam g + s a`` part by part in the sweep's support order on ``[W, S, -S]`` (the
    spin columns as free pairs).  If the LP's certificate exists with some
    ``l*``, one exists for every ``lam >= l*`` too (add ``(lam - l*)``
    times a compressive equilibrium of gravity, which every neutral verdict
    has), so a large enough factor loses nothing but what the sweep's
    choices part by part cannot balance.  ``e`` is recomputed
    here from the clipped forces and must be within the limit for both
    signs; False means only "not certified" (the LPs then decide).
    """
    nq = len(wm.g)
    if nq == 0 or wm.n_columns == 0 or len(heights) != len(wm.movable):
        return False
    t0 = time.perf_counter()
    a, t = _nonlevel_functional(wm, down)
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    spin = _spin_columns(wm)
    A = wm.W
    if spin:
        S = sp.csc_matrix(np.array(spin).T)
        A = sp.hstack([wm.W, S, -S], format="csc")
    gp = np.linalg.norm(wm.g.reshape(-1, 6), axis=1)
    ap = np.linalg.norm(a.reshape(-1, 6), axis=1)
    if not np.all(gp > 0):
        return False
    ratio = float(np.max(ap / gp))
    sys_wm = replace(wm, W=A)
    up = -down / max(float(np.linalg.norm(down)), 1e-300)
    ok = False
    for factor in LEVEL_SWEEP_FACTORS:
        lam = factor * ratio
        loads = [lam * wm.g + sign * a for sign in (1.0, -1.0)]
        forces = sweep.sweep_loads(sys_wm, loads, heights, up, tol)
        ok = all(c is not None and np.abs(A @ c + load).sum() <= limit for c, load in zip(forces, loads))
        if ok:
            break
    if solves is not None:
        solves.append({"lp": "level-certificate-sweep", "status": "certified" if ok else "not certified",
                       "solver": "statics sweep (NNLS per part)", "seconds": time.perf_counter() - t0,
                       "iterations": len(wm.movable), "variables": A.shape[1], "rows": nq,
                       "nonzeros": int(A.nnz)})
    return ok


def nonlevel_motion(wm: WrenchModel, down: np.ndarray, backend=None, solves: list | None = None,
                    tol: Tolerances | None = None) -> np.ndarray | None:
    """A zero-work motion that is not level, or None (see :func:`nonlevel_zero_work`).

    Returns
    -------
    ndarray or None
        The motion ``q`` in the rows of ``wm`` (``|q| <= 1``).
    """
    tol = tol or Tolerances()
    nq = len(wm.g)
    if nq == 0:
        return None
    cost, t = _nonlevel_functional(wm, down)
    A, b = _zero_work_cone(wm)
    # One model for both signs: the second starts from the first's optimum
    # (a vertex of the same cone, so primal feasible).
    model = SharedMatrixLP(-cost, A_eq=sp.csr_matrix((0, nq)), A_ub=A, b_ub=b, lb=-np.ones(nq),
                           ub=np.ones(nq), backend=backend)
    for sign in (1.0, -1.0):
        if sign < 0:
            model.set_costs(np.arange(nq), cost)
        res = model.solve(np.zeros(0))
        if solves is not None:
            solves.append(_stat("non-level", res))
        if res.ok and -res.objective > tol.zero_work * np.abs(t).sum():
            return np.asarray(res.x, float)
    return None


def _axis_word(vec: np.ndarray, tol: Tolerances) -> str:
    k = int(np.argmax(np.abs(vec)))
    if abs(vec[k]) > tol.axis_word_cos:
        return _AXES[k]
    return "(" + ", ".join(f"{x:.2f}" for x in vec) + ")"


def describe_free_motions(assembly: Assembly, wm: WrenchModel, tol: Tolerances) -> list[FreeMotion]:
    """Zero-work motions of each part with all other parts held still.

    Bilateral freedoms (the null space of the part's contact constraints and
    of gravity) become "slide along", "spin about" or "roll about" phrases;
    one-sided ones (moving away from a wall) "move away along".
    """
    out: list[FreeMotion] = []
    blocks, normal_blocks = _part_blocks(wm)
    rows_of: dict = {}
    for p, r0 in wm.row_of_part.items():
        M = blocks[p]  # (points, 6): constraints on q_p
        g = wm.g[r0:r0 + 6]
        rows = np.vstack([M, g[None, :]]) if len(M) else g[None, :]
        if p in wm.spin_axes:
            axes = wm.spin_axes[p]
            rows = np.vstack([rows, np.hstack([np.zeros((len(axes), 3)), axes])])
        rows_of[p] = rows
    svds = _batched_svd(rows_of)
    bases = {}
    for p, (s, vt) in svds.items():
        bases[p] = vt[int(np.count_nonzero(s > tol.rank * max(s.max(), 1.0))):]
    words = _words_for_bases(bases, wm, tol)
    away = _move_away(blocks, normal_blocks, bases, wm, tol)
    for p, r0 in wm.row_of_part.items():
        g = wm.g[r0:r0 + 6]
        out.extend(words.get(p, []))
        if p in wm.spin_axes and len(wm.spin_axes[p]) == 3:
            out.append(FreeMotion(p, OWN_AXIS, np.zeros(3), "turn about its centre (a ball)"))
        elif p in wm.spin_axes:
            axis = _snap(wm.spin_axes[p][0], tol)
            down = g[:3] / max(np.linalg.norm(g[:3]), 1e-300)
            verb = "spin" if abs(axis @ down) > 1 - tol.same_axis else "roll"
            out.append(FreeMotion(p, OWN_AXIS, axis, f"{verb} about {_axis_word(axis, tol)} (its own axis)"))
        out.extend(away.get(p, []))
    return out


def _move_away(blocks: dict, normal_blocks: dict | None, bases: dict, wm: WrenchModel,
               tol: Tolerances) -> dict:
    """Per part, the "move away along" phrases of its one-sided freedoms (others held).

    The candidates are the six axis directions and the part's own contact
    normals (moving straight off a wall, in any frame), without repeats
    (rounded to 1e-6).  A candidate is a freedom when it does no work
    against gravity, opens or keeps every contact point of the part and
    opens at least one, and is not mostly a two-sided slide (its
    projection on the part's bilateral freedoms).  All parts' candidates
    and point products are evaluated in one pass; the phrases, greedily
    without near-repeats, per part.
    """
    parts = list(wm.row_of_part)
    if not parts:
        return {}
    z = tol.unit_zero
    n_pts = np.array([len(blocks[p]) for p in parts], dtype=np.int64)
    M_all = np.concatenate([blocks[p] for p in parts]) if n_pts.sum() else np.zeros((0, 6))
    Mn_all = M_all if normal_blocks is None else (
        np.concatenate([normal_blocks[p] for p in parts]) if n_pts.sum() else np.zeros((0, 6)))
    nrm = Mn_all[:, :3] / np.maximum(np.linalg.norm(Mn_all[:, :3], axis=1, keepdims=True), 1e-300)
    # Candidate rows part by part: +X, +Y, +Z, -X, -Y, -Z, then the part's normals.
    n_cand = 6 + n_pts
    c_start = np.concatenate([[0], np.cumsum(n_cand)[:-1]])
    p_start = np.concatenate([[0], np.cumsum(n_pts)[:-1]])
    owner = np.repeat(np.arange(len(parts)), n_cand)
    local = np.arange(len(owner)) - c_start[owner]
    axes6 = np.vstack([np.eye(3), -np.eye(3)])
    cands = np.empty((len(owner), 3))
    is_axis = local < 6
    cands[is_axis] = axes6[local[is_axis]]
    cands[~is_axis] = nrm[p_start[owner[~is_axis]] + local[~is_axis] - 6]
    # First occurrence of each rounded row within its part (0.0 and -0.0 alike).
    key = np.round(cands, 6) + 0.0
    order = np.lexsort((key[:, 2], key[:, 1], key[:, 0], owner))
    ks, os_ = key[order], owner[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = (os_[1:] != os_[:-1]) | np.any(ks[1:] != ks[:-1], axis=1)
    keep = np.sort(order[first])
    cands, owner = cands[keep], owner[keep]
    # Gravity's work, and every contact point's opening speed, per candidate.
    G = np.array([wm.g[wm.row_of_part[p]:wm.row_of_part[p] + 3] for p in parts])
    ok = np.abs(np.einsum("ij,ij->i", G[owner], cands)) <= z
    ok &= n_pts[owner] > 0
    cnt = n_pts[owner]
    pair_c = np.repeat(np.arange(len(owner)), cnt)
    pair_start = np.concatenate([[0], np.cumsum(cnt)[:-1]])
    pair_p = p_start[owner][pair_c] + np.arange(len(pair_c)) - pair_start[pair_c]
    sep = np.einsum("ij,ij->i", M_all[pair_p, :3], cands[pair_c])
    # Per candidate: does any of its points close (open)?  Counts by bincount.
    closes = np.bincount(pair_c, weights=sep < -z, minlength=len(owner)) > 0
    opens = np.bincount(pair_c, weights=sep > z, minlength=len(owner)) > 0
    ok &= ~closes & opens
    # Not a two-sided slide: |B c| small, B the translational part of the basis.
    H = np.zeros((len(parts), 3, 3))
    has_basis = np.zeros(len(parts), dtype=bool)
    for k, p in enumerate(parts):
        b = bases[p]
        if len(b):
            H[k] = b[:, :3].T @ b[:, :3]
            has_basis[k] = True
    proj = np.sqrt(np.maximum(np.einsum("ij,ijk,ik->i", cands, H[owner], cands), 0.0))
    ok &= ~has_basis[owner] | (proj <= tol.axis_word_cos)
    out: dict = {}
    for j in np.flatnonzero(ok):
        p = parts[owner[j]]
        found = out.setdefault(p, [])
        d = cands[j]
        if any(float(d @ f.direction) > 1 - tol.same_axis for f in found):
            continue
        k = int(np.argmax(np.abs(d)))
        word = (("+" if d[k] > 0 else "-") + _AXES[k]) if abs(d[k]) > tol.axis_word_cos \
            else _axis_word(d, tol)
        found.append(FreeMotion(p, "move-away", d.copy(), f"move away along {word}"))
    return out


def _part_blocks(wm: WrenchModel) -> tuple[dict, dict | None]:
    """Per part: the dense ``(points, 6)`` block of ``W`` on its six rows, over the points acting on it.

    The points are in column order (as ``np.unique`` of the part's row
    indices gives them) and the values are read directly, all parts in one
    pass.  With friction the second dict holds the same blocks of
    ``W_normal`` (over ``W``'s points); else it is None.
    """
    W = wm.W.tocsr()
    n_cols = W.shape[1]
    row = np.repeat(np.arange(W.shape[0]), np.diff(W.indptr))
    part_k, comp = row // 6, row % 6
    key = part_k.astype(np.int64) * max(n_cols, 1) + W.indices
    order = np.argsort(key, kind="stable")
    key_sorted = key[order]
    pairs, pair_of = np.unique(key_sorted, return_inverse=True)
    dense = np.zeros((len(pairs), 6))
    if W.has_canonical_format:
        # No two entries share a row and column, so none share a (pair, row) cell:
        # set them (``+ 0.0`` as adding to the zeros would: -0.0 becomes 0.0).
        dense[pair_of, comp[order]] = W.data[order] + 0.0
    else:
        np.add.at(dense, (pair_of, comp[order]), W.data[order])
    starts = np.searchsorted(pairs // max(n_cols, 1), np.arange(len(wm.movable) + 1))
    by_k = {r0 // 6: p for p, r0 in wm.row_of_part.items()}
    blocks = {by_k[k]: dense[starts[k]:starts[k + 1]] for k in range(len(wm.movable))}
    if wm.W_normal is None:
        return blocks, None
    Wn = wm.W_normal.tocsr()
    row_n = np.repeat(np.arange(Wn.shape[0]), np.diff(Wn.indptr))
    key_n = (row_n // 6).astype(np.int64) * max(n_cols, 1) + Wn.indices
    pos = np.searchsorted(pairs, key_n)
    hit = pos < len(pairs)
    hit[hit] = pairs[pos[hit]] == key_n[hit]
    dense_n = np.zeros((len(pairs), 6))
    np.add.at(dense_n, (pos[hit], (row_n % 6)[hit]), Wn.data[hit])
    normal = {by_k[k]: dense_n[starts[k]:starts[k + 1]] for k in range(len(wm.movable))}
    return blocks, normal


def _batched_svd(mats: dict, full_matrices: bool = True) -> dict:
    """``(s, vt)`` of ``np.linalg.svd(m, full_matrices=...)`` for every matrix, same-shaped ones stacked.

    NumPy's SVD runs LAPACK on each matrix of a stack as on a single
    matrix, so the numbers are the same as one call per matrix.
    """
    groups: dict = {}
    for key, m in mats.items():
        groups.setdefault(m.shape, []).append(key)
    out = {}
    for keys in groups.values():
        _, s, vt = np.linalg.svd(np.stack([mats[k] for k in keys]), full_matrices=full_matrices)
        for j, k in enumerate(keys):
            out[k] = (s[j], vt[j])
    return out


def _words_for_bases(bases: dict, wm: WrenchModel, tol: Tolerances) -> dict:
    """Per part, the slide/spin/roll phrases of its bilateral freedoms (``bases``: part -> null-space basis).

    Pure translations are the combinations of the basis with no rotational
    part; the rotations are what remains.  The SVDs of all parts are
    stacked (:func:`_batched_svd`); the rest is per part.
    """
    bases = {p: b for p, b in bases.items() if len(b)}
    trans = _batched_svd({p: b[:, 3:].T for p, b in bases.items()})
    pure = {}
    for p, b in bases.items():
        s, vt = trans[p]
        pure[p] = vt[int(np.count_nonzero(s > tol.rank)):] @ b
    spans = _batched_svd({p: q[:, :3] for p, q in pure.items() if len(q)}, full_matrices=False)
    tdirs = {p: (_clean_axes(pure[p][:, :3], tol, spans[p]) if p in spans else []) for p in bases}
    rot = _batched_svd({p: b[:, 3:] for p, b in bases.items() if len(b) > len(tdirs[p])},
                       full_matrices=False)
    out: dict = {}
    for p, basis in bases.items():
        words = out.setdefault(p, [])
        for d in tdirs[p]:
            words.append(FreeMotion(p, "slide", d, f"slide along {_axis_word(d, tol)}"))
        n_rot = len(basis) - len(tdirs[p])
        if n_rot > 0:
            vt3 = rot[p][1]
            down = wm.g[wm.row_of_part[p]:wm.row_of_part[p] + 3]
            down = down / max(np.linalg.norm(down), 1e-300)
            for k in range(min(n_rot, 3)):
                axis = _snap(vt3[k], tol)
                verb = "spin" if abs(axis @ down) > 1 - tol.same_axis else "roll"
                words.append(FreeMotion(p, verb, axis, f"{verb} about {_axis_word(axis, tol)}"))
    return out


def _snap(v: np.ndarray, tol: Tolerances) -> np.ndarray:
    v = np.where(np.abs(v) < tol.unit_zero, 0.0, v)
    n = np.linalg.norm(v)
    v = v / n if n else v
    k = int(np.argmax(np.abs(v)))
    return v * (1.0 if v[k] > 0 else -1.0)


def _clean_axes(dirs: np.ndarray, tol: Tolerances, svd: tuple | None = None) -> list[np.ndarray]:
    """An orthonormal basis of span(dirs), aligned with X, Y, Z where possible.

    ``svd``: ``(s, vt)`` of ``np.linalg.svd(dirs, full_matrices=False)`` when the caller has it.
    """
    s, vt = svd if svd is not None else np.linalg.svd(dirs, full_matrices=False)[1:]
    span = vt[s > tol.rank]
    out: list[np.ndarray] = []
    for k in range(3):
        e = np.zeros(3); e[k] = 1.0
        if len(span) and np.linalg.norm(span @ e) > 1 - tol.unit_zero:
            out.append(e)
    if len(out) == len(span):
        return out
    # Complete with the span's own directions orthogonal to the chosen axes.
    for v in span:
        for o in out:
            v = v - (v @ o) * o
        if np.linalg.norm(v) > tol.moving_part:
            out.append(_snap(v, tol))
        if len(out) == len(span):
            break
    return out
