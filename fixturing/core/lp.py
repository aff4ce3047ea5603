"""One interface to HiGHS for linear, quadratic and mixed-integer programs.

HiGHS is used through ``highspy`` when it is installed and through SciPy's
HiGHS wrappers (``milp``, and ``linprog`` for iteration-limited LPs)
otherwise: FreeCAD's Addon Manager cannot install ``highspy``.  Both report
through one status table, as strict as SciPy's:

* the primal solution ``x`` is read only when it is feasible: always at
  ``optimal``, and at a time or iteration limit only when the solver holds
  a feasible point (HiGHS' primal solution status "feasible"; on SciPy's
  wrappers, which do not report it, when the point satisfies the rows,
  bounds and integrality);
* HiGHS' "unbounded or infeasible" (its presolve can tell that one of the
  two holds, not which) is its own status, as in SciPy, not "infeasible";
* a time limit and an iteration (or MIP node) limit each have a readable
  status.

Every solve takes a ``time_limit``; :func:`default_time_limit` sets one for
all solves in a block (the shorter one applies).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Iterator

import numpy as np
import scipy.sparse as sp

from . import budget

try:  # pragma: no cover - which branch runs depends on the machine
    import highspy
except ImportError:  # pragma: no cover
    highspy = None

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
#: HiGHS proved that the problem is infeasible or unbounded, not which.
UNBOUNDED_OR_INFEASIBLE = "unbounded_or_infeasible"
TIME_LIMIT = "time_limit"
#: Simplex / QP iteration limit, or MIP node limit.
ITERATION_LIMIT = "iteration_limit"
ERROR = "error"

#: Outcomes after which a primal solution may be read (when it is feasible).
SOLUTION_READABLE = frozenset({OPTIMAL, TIME_LIMIT, ITERATION_LIMIT})
#: Outcomes that stop a solve early.
LIMITS = frozenset({TIME_LIMIT, ITERATION_LIMIT})
#: Outcomes that mean "no feasible point" for a problem whose objective is
#: bounded below on its bounds (e.g. non-negative costs of non-negative
#: variables): there "unbounded or infeasible" can only be infeasible.
NO_FEASIBLE_POINT_IF_BOUNDED = frozenset({INFEASIBLE, UNBOUNDED_OR_INFEASIBLE})

#: Absolute and relative slack accepted when checking a SciPy point that
#: the solver returned at a limit (HiGHS' default primal feasibility
#: tolerance is 1e-7; this is looser so that a feasible point is not lost).
_FEASIBILITY_SLACK = 1e-6

_DEFAULT_TIME_LIMIT: contextvars.ContextVar[float | None] = contextvars.ContextVar(
    "fixturing_lp_time_limit", default=None)

# HiGHS' primal solution status "feasible" (kSolutionStatusFeasible).
_PRIMAL_FEASIBLE = 2


def _highs_table() -> dict:
    if highspy is None:
        return {}
    st = highspy.HighsModelStatus
    table = {
        st.kOptimal: OPTIMAL,
        st.kInfeasible: INFEASIBLE,
        st.kUnbounded: UNBOUNDED,
        st.kUnboundedOrInfeasible: UNBOUNDED_OR_INFEASIBLE,
        st.kTimeLimit: TIME_LIMIT,
        st.kIterationLimit: ITERATION_LIMIT,
    }
    if hasattr(st, "kSolutionLimit"):  # MIP node, leaf or solution limits
        table[st.kSolutionLimit] = ITERATION_LIMIT
    return table


#: SciPy ``linprog``/``milp`` status codes to outcomes; SciPy's 1 (a limit)
#: and 4 (other) are told apart by their message in :func:`_scipy_status`.
SCIPY_TABLE = {0: OPTIMAL, 1: TIME_LIMIT, 2: INFEASIBLE, 3: UNBOUNDED, 4: ERROR}


def _scipy_status(code: int, message: str) -> str:
    """Outcome of a SciPy HiGHS result from its status code and message."""
    status = SCIPY_TABLE.get(int(code), ERROR)
    text = message.lower()
    if status == TIME_LIMIT and "iteration" in text:
        return ITERATION_LIMIT
    if status == ERROR and "unbounded or infeasible" in text:
        return UNBOUNDED_OR_INFEASIBLE
    if status == ERROR and "solution limit" in text:
        # SciPy 1.15 does not know HiGHS' newer model status 16 (a MIP node
        # or solution limit) and reports it as status 4 with this message;
        # highspy maps the same status to an iteration limit.
        return ITERATION_LIMIT
    return status


@dataclass
class LPResult:
    """Outcome of one solve.

    Attributes
    ----------
    status : str
        One of ``optimal``, ``infeasible``, ``unbounded``,
        ``unbounded_or_infeasible``, ``time_limit``, ``iteration_limit``,
        ``error``.
    x : ndarray or None
        Primal solution, only when it is feasible (see the module notes).
    objective : float
        Objective value at ``x`` (NaN without ``x``).
    mip_gap : float
        Relative MIP gap (0 for LPs, NaN when unknown).
    iterations : int
        Simplex iterations (or MIP nodes) reported by the solver.
    seconds : float
        Wall time of the solve.
    solver : str
        ``highspy`` or ``scipy``.
    detail : str
        The solver's own status text.
    size : dict
        Variables, rows, non-zeros and integer variables of the problem.
    row_duals : ndarray or None
        HiGHS' row duals of an optimal LP (highspy only), equality rows
        first, then the inequality rows: the reduced cost of a column ``a``
        of cost ``c`` is ``c - row_duals @ a``.  None otherwise.
    """

    status: str
    x: np.ndarray | None = None
    objective: float = float("nan")
    mip_gap: float = 0.0
    iterations: int = 0
    seconds: float = 0.0
    solver: str = ""
    detail: str = ""
    size: dict = field(default_factory=dict)
    row_duals: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        """True if a feasible primal solution can be read."""
        return self.status in SOLUTION_READABLE and self.x is not None

    @property
    def limited(self) -> bool:
        """True if a time or iteration limit stopped the solve."""
        return self.status in LIMITS


def resolve_backend(backend: str | None = None) -> str:
    """The backend a solve uses: the argument, ``FIXTURING_LP_BACKEND``, else highspy if installed."""
    use = backend or os.environ.get("FIXTURING_LP_BACKEND") or ("highspy" if highspy is not None else "scipy")
    if use not in ("highspy", "scipy"):
        raise ValueError(f"unknown LP backend {use!r} (use highspy or scipy)")
    return use


def has_qp(backend: str | None = None) -> bool:
    """True if the backend solves quadratic programs (HiGHS through highspy)."""
    return resolve_backend(backend) == "highspy" and highspy is not None


@contextlib.contextmanager
def default_time_limit(seconds: float | None) -> Iterator[None]:
    """Give every solve in the block at most ``seconds`` (None: no limit).

    A solve's own ``time_limit`` still applies when it is shorter.  Blocks
    nest (the inner one decides inside it) and are local to the thread or
    task.

    Parameters
    ----------
    seconds : float or None
        Seconds per solve, > 0.

    Raises
    ------
    ValueError
        If ``seconds`` is not a positive number.
    """
    if seconds is not None:
        _check_limit(seconds, "time limit")
    token = _DEFAULT_TIME_LIMIT.set(None if seconds is None else float(seconds))
    try:
        yield
    finally:
        _DEFAULT_TIME_LIMIT.reset(token)


def _check_limit(value: float, what: str) -> None:
    try:
        ok = math.isfinite(float(value)) and float(value) > 0
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{what} must be a positive number, got {value!r}")


def _effective_time_limit(time_limit: float | None) -> float | None:
    """The shorter of a solve's own limit and the block's default."""
    if time_limit is not None:
        _check_limit(time_limit, "time limit")
    limits = [float(t) for t in (time_limit, _DEFAULT_TIME_LIMIT.get()) if t is not None]
    return min(limits) if limits else None


_BANNER_DONE = False


def _new_highs():
    """Create a silent Highs object (the first one prints a banner)."""
    global _BANNER_DONE
    if _BANNER_DONE:
        h = highspy.Highs()
    else:
        sys.stdout.flush()
        try:
            saved = os.dup(1)
        except OSError:  # no real stdout (e.g. inside a GUI)
            saved = None
        if saved is not None:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
        try:
            h = highspy.Highs()
        finally:
            if saved is not None:
                os.dup2(saved, 1)
                os.close(saved)
                os.close(devnull)
        _BANNER_DONE = True
    h.setOptionValue("output_flag", False)
    return h


def solve(
    c: np.ndarray,
    *,
    A_eq=None,
    b_eq=None,
    A_ub=None,
    b_ub=None,
    lb=None,
    ub=None,
    integrality: np.ndarray | None = None,
    time_limit: float | None = None,
    iteration_limit: int | None = None,
    backend: str | None = None,
    hessian_diag: np.ndarray | None = None,
    start: np.ndarray | None = None,
    interior: bool = False,
    crossover: bool = False,
) -> LPResult:
    """Minimise ``c @ x (+ x @ diag(h) @ x / 2)`` subject to linear constraints and bounds.

    Parameters
    ----------
    c : (n,) array
        Objective coefficients.
    A_eq, b_eq : sparse or dense (m1, n) matrix and (m1,) array, optional
        Equality rows ``A_eq x = b_eq``.
    A_ub, b_ub : sparse or dense (m2, n) matrix and (m2,) array, optional
        Inequality rows ``A_ub x <= b_ub``.
    lb, ub : (n,) arrays, optional
        Variable bounds (default ``0`` and ``+inf``); use ``-inf``/``inf``.
    integrality : (n,) int array, optional
        1 marks an integer variable.
    time_limit : float, optional
        Seconds (> 0) for this solve, LP, QP or MIP, on either backend; the
        shorter of this and :func:`default_time_limit` applies.  Reaching it
        gives status ``time_limit``.
    iteration_limit : int, optional
        Simplex (and QP) iterations of an LP or QP, nodes of a MIP (>= 0).
        Reaching it gives status ``iteration_limit``.
    backend : {"highspy", "scipy"}, optional
        Force a backend; default is the environment variable
        ``FIXTURING_LP_BACKEND``, else highspy when available.
    hessian_diag : (n,) array, optional
        Diagonal of a convex quadratic term (HiGHS QP).  Only highspy solves
        it; with the SciPy backend the term is dropped and the LP is solved.
    start : (n,) array, optional
        A feasible point of a MIP handed to HiGHS as its first incumbent
        (highspy only; SciPy's ``milp`` takes none and ignores it).
    interior : bool
        Solve an LP by HiGHS' interior-point method without crossover: the
        point returned lies in the relative interior of the optimal face
        (as many variables positive as any optimum has), not at a vertex.
        highspy only; SciPy solves the LP as usual.
    crossover : bool
        With ``interior``: run HiGHS' crossover after the interior-point
        method, so that the point returned is a vertex (an optimal basic
        solution, few variables positive).

    Returns
    -------
    LPResult

    Raises
    ------
    ValueError
        For an unknown backend or a limit that is not a positive number.
    """
    c = np.asarray(c, dtype=float)
    n = len(c)
    lb = np.zeros(n) if lb is None else np.asarray(lb, dtype=float)
    ub = np.full(n, np.inf) if ub is None else np.asarray(ub, dtype=float)
    limit = _effective_time_limit(time_limit)
    if iteration_limit is not None and not (int(iteration_limit) >= 0):
        raise ValueError(f"iteration limit must be >= 0, got {iteration_limit!r}")
    blocks, lo, hi = [], [], []
    if A_eq is not None and sp.csr_matrix(A_eq).shape[0]:
        blocks.append(sp.csr_matrix(A_eq))
        be = np.asarray(b_eq, dtype=float)
        lo.append(be); hi.append(be)
    if A_ub is not None and sp.csr_matrix(A_ub).shape[0]:
        blocks.append(sp.csr_matrix(A_ub))
        bu = np.asarray(b_ub, dtype=float)
        lo.append(np.full(len(bu), -np.inf)); hi.append(bu)
    A = sp.vstack(blocks, format="csc") if blocks else sp.csc_matrix((0, n))
    row_lo = np.concatenate(lo) if lo else np.zeros(0)
    row_hi = np.concatenate(hi) if hi else np.zeros(0)
    use = resolve_backend(backend)
    # No solve without a limit: one derived from the problem's size when none
    # is given; a cosmetic QP gets a shorter one (fixturing.core.budget).
    quadratic = hessian_diag is not None and not (integrality is not None and np.any(integrality))
    limit = budget.solve_seconds(n, int(A.nnz), quadratic=quadratic, requested=limit)
    problem = _Problem(c, A, row_lo, row_hi, lb, ub, integrality)
    t0 = time.perf_counter()
    if use == "highspy":
        if highspy is None:
            raise ImportError("highspy is not installed")
        res = _solve_highspy(problem, limit, iteration_limit, hessian_diag, start, interior, crossover)
    else:
        res = _solve_scipy(problem, limit, iteration_limit)
    res.seconds = time.perf_counter() - t0
    res.size = {"variables": n, "rows": int(A.shape[0]), "nonzeros": int(A.nnz),
                "integers": int(np.sum(integrality)) if integrality is not None else 0,
                "time_limit": float(limit)}
    return res


@dataclass
class _Problem:
    """A problem in HiGHS' form: two-sided rows, column bounds."""

    c: np.ndarray
    A: sp.csc_matrix
    row_lo: np.ndarray
    row_hi: np.ndarray
    lb: np.ndarray
    ub: np.ndarray
    integrality: np.ndarray | None

    @property
    def is_mip(self) -> bool:
        return self.integrality is not None and bool(np.any(self.integrality))

    def feasible(self, x: np.ndarray) -> bool:
        """True if ``x`` satisfies the rows, bounds and integrality (with slack)."""
        if x is None or len(x) != len(self.c) or not np.all(np.isfinite(x)):
            return False
        s = _FEASIBILITY_SLACK
        if np.any(x < self.lb - s * np.maximum(1.0, np.abs(self.lb))):
            return False
        if np.any(x > self.ub + s * np.maximum(1.0, np.abs(self.ub))):
            return False
        ax = self.A @ x
        if np.any(ax < self.row_lo - s * np.maximum(1.0, np.abs(self.row_lo))):
            return False
        if np.any(ax > self.row_hi + s * np.maximum(1.0, np.abs(self.row_hi))):
            return False
        if self.is_mip:
            xi = x[np.asarray(self.integrality) != 0]
            if np.any(np.abs(xi - np.round(xi)) > s):
                return False
        return True


def _solve_highspy(p: _Problem, time_limit, iteration_limit, hessian_diag=None,
                   start=None, interior: bool = False, crossover: bool = False) -> LPResult:
    h = _new_highs()
    if interior and hessian_diag is None and not p.is_mip:
        h.setOptionValue("solver", "ipm")
        h.setOptionValue("run_crossover", "on" if crossover else "off")
    inf = highspy.kHighsInf
    A = p.A
    lp = highspy.HighsLp()
    lp.num_col_ = len(p.c)
    lp.num_row_ = A.shape[0]
    lp.col_cost_ = p.c
    lp.col_lower_ = np.where(np.isfinite(p.lb), p.lb, -inf)
    lp.col_upper_ = np.where(np.isfinite(p.ub), p.ub, inf)
    lp.row_lower_ = np.where(np.isfinite(p.row_lo), p.row_lo, -inf)
    lp.row_upper_ = np.where(np.isfinite(p.row_hi), p.row_hi, inf)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr.astype(np.int32)
    lp.a_matrix_.index_ = A.indices.astype(np.int32)
    lp.a_matrix_.value_ = A.data.astype(float)
    is_mip = p.is_mip
    if is_mip:
        lp.integrality_ = [
            highspy.HighsVarType.kInteger if k else highspy.HighsVarType.kContinuous
            for k in p.integrality
        ]
    if time_limit is not None:
        h.setOptionValue("time_limit", float(time_limit))
    if iteration_limit is not None:
        k = int(iteration_limit)
        if is_mip:
            h.setOptionValue("mip_max_nodes", k)
        else:
            h.setOptionValue("simplex_iteration_limit", k)
            h.setOptionValue("ipm_iteration_limit", k)
            if hessian_diag is not None:
                h.setOptionValue("qp_iteration_limit", k)
    h.passModel(lp)
    if hessian_diag is not None and not is_mip:
        hd = np.asarray(hessian_diag, dtype=float)
        nz = np.nonzero(hd)[0].astype(np.int32)
        hstart = np.searchsorted(nz, np.arange(len(p.c) + 1)).astype(np.int32)
        h.passHessian(len(p.c), len(nz), highspy.HessianFormat.kTriangular, hstart, nz, hd[nz])
    if start is not None and is_mip:
        sol = highspy.HighsSolution()
        sol.col_value = np.asarray(start, dtype=float).tolist()
        sol.value_valid = True
        h.setSolution(sol)
    t0 = time.perf_counter()
    h.run()
    model_status = h.getModelStatus()
    status = _highs_table().get(model_status, ERROR)
    detail = h.modelStatusToString(model_status)
    if status == ERROR and not is_mip and hessian_diag is None and not interior:
        # HiGHS' dual simplex can stop on a badly conditioned LP ("ratio test
        # failed due to excessive dual values") with no model status.  Its
        # interior-point method (with crossover) decides such LPs; it is run
        # once, in the time left, and the retry is named in the detail.
        h.clearSolver()
        h.setOptionValue("solver", "ipm")
        h.setOptionValue("run_crossover", "on")
        if time_limit is not None:
            h.setOptionValue("time_limit",
                             max(float(time_limit) - (time.perf_counter() - t0), 0.01))
        h.run()
        model_status = h.getModelStatus()
        status = _highs_table().get(model_status, ERROR)
        detail = (f"simplex stopped with {detail!r}; interior point: "
                  f"{h.modelStatusToString(model_status)}")
    info = h.getInfo()
    res = LPResult(status=status, solver="highspy", detail=detail)
    res.iterations = int(info.mip_node_count if is_mip else info.simplex_iteration_count)
    if status in SOLUTION_READABLE and int(info.primal_solution_status) == _PRIMAL_FEASIBLE:
        solution = h.getSolution()
        x = np.asarray(solution.col_value, dtype=float)
        if len(x) == len(p.c):
            res.x = x
            res.objective = float(info.objective_function_value)
            res.mip_gap = float(info.mip_gap) if is_mip else 0.0
            if status == OPTIMAL and not is_mip and solution.dual_valid:
                res.row_duals = np.asarray(solution.row_dual, dtype=float)
    if status == OPTIMAL and res.x is None:
        res.status = ERROR  # "optimal" without a feasible point to read
    return res


def _solve_scipy(p: _Problem, time_limit, iteration_limit) -> LPResult:
    from scipy.optimize import Bounds, LinearConstraint, milp

    is_mip = p.is_mip
    if iteration_limit is not None and not is_mip:
        return _solve_linprog(p, time_limit, int(iteration_limit))
    # ``milp`` (SciPy >= 1.9) runs HiGHS on LPs too and takes two-sided rows.
    options: dict = {"disp": False}
    if time_limit is not None:
        options["time_limit"] = float(time_limit)
    if iteration_limit is not None:
        options["node_limit"] = int(iteration_limit)
    cons = [LinearConstraint(p.A, p.row_lo, p.row_hi)] if p.A.shape[0] else []
    out = milp(
        p.c, constraints=cons, bounds=Bounds(p.lb, p.ub),
        integrality=np.asarray(p.integrality) if is_mip else None, options=options,
    )
    res = LPResult(status=_scipy_status(out.status, str(out.message)), solver="scipy",
                   detail=str(out.message))
    x = None if out.x is None else np.asarray(out.x, dtype=float)
    _read_scipy_point(res, p, x, out.fun)
    if res.x is not None and is_mip:
        res.mip_gap = float(getattr(out, "mip_gap", 0.0) or 0.0)
    if res.status == ERROR and not is_mip:
        # As with highspy: one retry by the interior-point method.
        again = _solve_linprog(p, time_limit, None, method="highs-ipm")
        again.detail = f"simplex stopped with {res.detail!r}; interior point: {again.detail}"
        return again
    return res


def _solve_linprog(p: _Problem, time_limit, iteration_limit: int | None,
                   method: str = "highs") -> LPResult:
    """An LP through ``linprog``: iteration-limited (``milp`` has no such limit) or by ``method``."""
    from scipy.optimize import linprog

    A = p.A.tocsr()
    eq = np.isfinite(p.row_lo) & np.isfinite(p.row_hi) & (p.row_lo == p.row_hi)
    up = ~eq & np.isfinite(p.row_hi)
    down = ~eq & np.isfinite(p.row_lo)
    A_ub = sp.vstack([A[up], -A[down]], format="csr")
    b_ub = np.concatenate([p.row_hi[up], -p.row_lo[down]])
    options: dict = {"disp": False}
    if iteration_limit is not None:
        options["maxiter"] = iteration_limit
    if time_limit is not None:
        options["time_limit"] = float(time_limit)
    bounds = [(lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None)
              for lo, hi in zip(p.lb, p.ub)]
    out = linprog(p.c, A_ub=A_ub if A_ub.shape[0] else None, b_ub=b_ub if len(b_ub) else None,
                  A_eq=A[eq] if np.any(eq) else None, b_eq=p.row_lo[eq] if np.any(eq) else None,
                  bounds=bounds, method=method, options=options)
    res = LPResult(status=_scipy_status(out.status, str(out.message)), solver="scipy",
                   detail=str(out.message), iterations=int(getattr(out, "nit", 0) or 0))
    x = None if out.x is None else np.asarray(out.x, dtype=float)
    _read_scipy_point(res, p, x, out.fun)
    return res


def _read_scipy_point(res: LPResult, p: _Problem, x, fun) -> None:
    """Read a SciPy point when the status allows it and the point is feasible.

    SciPy's wrappers do not report HiGHS' primal solution status: at a limit
    the point is checked against the rows, bounds and integrality instead.
    """
    if res.status not in SOLUTION_READABLE or x is None:
        if res.status == OPTIMAL:
            res.status = ERROR
        return
    if res.status != OPTIMAL and not p.feasible(x):
        return
    res.x = x
    res.objective = float(fun) if fun is not None else float(p.c @ x)


__all__ = [
    "ERROR",
    "INFEASIBLE",
    "ITERATION_LIMIT",
    "LIMITS",
    "LPResult",
    "NO_FEASIBLE_POINT_IF_BOUNDED",
    "OPTIMAL",
    "SOLUTION_READABLE",
    "TIME_LIMIT",
    "UNBOUNDED",
    "UNBOUNDED_OR_INFEASIBLE",
    "default_time_limit",
    "has_qp",
    "resolve_backend",
    "solve",
]
