"""One interface to HiGHS for linear and mixed-integer programs.

HiGHS is used through ``highspy`` when it is installed and through SciPy's
HiGHS wrappers (``linprog`` / ``milp``) otherwise: FreeCAD's Addon Manager
cannot install ``highspy``.  Both report through one status table, and a
solution is only read when the status allows it.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

try:  # pragma: no cover - which branch runs depends on the machine
    import highspy
except ImportError:  # pragma: no cover
    highspy = None

OPTIMAL = "optimal"
INFEASIBLE = "infeasible"
UNBOUNDED = "unbounded"
TIME_LIMIT = "time_limit"
ERROR = "error"

#: Outcomes whose primal solution may be read.
SOLUTION_READABLE = {OPTIMAL, TIME_LIMIT}


def _highs_table() -> dict:
    if highspy is None:
        return {}
    st = highspy.HighsModelStatus
    table = {
        st.kOptimal: OPTIMAL,
        st.kInfeasible: INFEASIBLE,
        st.kUnbounded: UNBOUNDED,
        st.kUnboundedOrInfeasible: INFEASIBLE,
        st.kTimeLimit: TIME_LIMIT,
        st.kIterationLimit: TIME_LIMIT,
    }
    return table


#: SciPy ``linprog``/``milp`` status codes to outcomes.
SCIPY_TABLE = {0: OPTIMAL, 1: TIME_LIMIT, 2: INFEASIBLE, 3: UNBOUNDED, 4: ERROR}


@dataclass
class LPResult:
    """Outcome of one solve.

    Attributes
    ----------
    status : str
        One of ``optimal``, ``infeasible``, ``unbounded``, ``time_limit``,
        ``error``.
    x : ndarray or None
        Primal solution, only when ``status`` allows reading it.
    objective : float
        Objective value (NaN when not readable).
    row_duals : ndarray or None
        Duals of the rows (equalities first, then inequalities), LPs only.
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
    """

    status: str
    x: np.ndarray | None = None
    objective: float = float("nan")
    row_duals: np.ndarray | None = None
    mip_gap: float = 0.0
    iterations: int = 0
    seconds: float = 0.0
    solver: str = ""
    detail: str = ""
    size: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True if a primal solution can be read."""
        return self.status in SOLUTION_READABLE and self.x is not None


def resolve_backend(backend: str | None = None) -> str:
    """The backend a solve uses: the argument, ``FIXTURING_LP_BACKEND``, else highspy if installed."""
    use = backend or os.environ.get("FIXTURING_LP_BACKEND") or ("highspy" if highspy is not None else "scipy")
    if use not in ("highspy", "scipy"):
        raise ValueError(f"unknown LP backend {use!r} (use highspy or scipy)")
    return use


def has_qp(backend: str | None = None) -> bool:
    """True if the backend solves quadratic programs (HiGHS through highspy)."""
    return resolve_backend(backend) == "highspy" and highspy is not None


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
    backend: str | None = None,
    hessian_diag: np.ndarray | None = None,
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
        Seconds.
    backend : {"highspy", "scipy"}, optional
        Force a backend; default is the environment variable
        ``FIXTURING_LP_BACKEND``, else highspy when available.
    hessian_diag : (n,) array, optional
        Diagonal of a convex quadratic term (HiGHS QP).  Only highspy solves
        it; with the SciPy backend the term is dropped and the LP is solved.

    Returns
    -------
    LPResult
    """
    c = np.asarray(c, dtype=float)
    n = len(c)
    lb = np.zeros(n) if lb is None else np.asarray(lb, dtype=float)
    ub = np.full(n, np.inf) if ub is None else np.asarray(ub, dtype=float)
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
    t0 = time.perf_counter()
    if use == "highspy":
        if highspy is None:
            raise ImportError("highspy is not installed")
        res = _solve_highspy(c, A, row_lo, row_hi, lb, ub, integrality, time_limit, hessian_diag)
    else:
        res = _solve_scipy(c, A, row_lo, row_hi, lb, ub, integrality, time_limit)
    res.seconds = time.perf_counter() - t0
    res.size = {"variables": n, "rows": int(A.shape[0]), "nonzeros": int(A.nnz),
                "integers": int(np.sum(integrality)) if integrality is not None else 0}
    return res


def _solve_highspy(c, A, row_lo, row_hi, lb, ub, integrality, time_limit, hessian_diag=None) -> LPResult:
    h = _new_highs()
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_ = len(c)
    lp.num_row_ = A.shape[0]
    lp.col_cost_ = c
    lp.col_lower_ = np.where(np.isfinite(lb), lb, -inf)
    lp.col_upper_ = np.where(np.isfinite(ub), ub, inf)
    lp.row_lower_ = np.where(np.isfinite(row_lo), row_lo, -inf)
    lp.row_upper_ = np.where(np.isfinite(row_hi), row_hi, inf)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr.astype(np.int32)
    lp.a_matrix_.index_ = A.indices.astype(np.int32)
    lp.a_matrix_.value_ = A.data.astype(float)
    is_mip = integrality is not None and np.any(integrality)
    if is_mip:
        lp.integrality_ = [
            highspy.HighsVarType.kInteger if k else highspy.HighsVarType.kContinuous
            for k in integrality
        ]
    if time_limit:
        h.setOptionValue("time_limit", float(time_limit))
    h.passModel(lp)
    if hessian_diag is not None and not is_mip:
        hd = np.asarray(hessian_diag, dtype=float)
        nz = np.nonzero(hd)[0].astype(np.int32)
        start = np.searchsorted(nz, np.arange(len(c) + 1)).astype(np.int32)
        h.passHessian(len(c), len(nz), highspy.HessianFormat.kTriangular, start, nz, hd[nz])
    h.run()
    model_status = h.getModelStatus()
    status = _highs_table().get(model_status, ERROR)
    info = h.getInfo()
    res = LPResult(status=status, solver="highspy", detail=h.modelStatusToString(model_status))
    res.iterations = int(info.mip_node_count if is_mip else info.simplex_iteration_count)
    if status in SOLUTION_READABLE:
        sol = h.getSolution()
        x = np.asarray(sol.col_value, dtype=float)
        if len(x) == len(c) and (not is_mip or info.primal_solution_status >= 1):
            res.x = x
            res.objective = float(info.objective_function_value)
            if not is_mip and sol.dual_valid:
                res.row_duals = np.asarray(sol.row_dual, dtype=float)
        res.mip_gap = float(info.mip_gap) if is_mip else 0.0
        if res.x is None:
            res.status = ERROR if status == OPTIMAL else status
    return res


def _solve_scipy(c, A, row_lo, row_hi, lb, ub, integrality, time_limit) -> LPResult:
    # ``milp`` (SciPy >= 1.9) runs HiGHS on LPs too and takes two-sided rows.
    from scipy.optimize import Bounds, LinearConstraint, milp

    is_mip = integrality is not None and bool(np.any(integrality))
    options = {"disp": False}
    if time_limit:
        options["time_limit"] = float(time_limit)
    cons = [LinearConstraint(A, row_lo, row_hi)] if A.shape[0] else []
    out = milp(
        c, constraints=cons, bounds=Bounds(lb, ub),
        integrality=np.asarray(integrality) if is_mip else None, options=options,
    )
    status = SCIPY_TABLE.get(int(out.status), ERROR)
    res = LPResult(status=status, solver="scipy", detail=str(out.message))
    if status in SOLUTION_READABLE and out.x is not None:
        res.x = np.asarray(out.x, dtype=float)
        res.objective = float(out.fun)
        res.mip_gap = float(getattr(out, "mip_gap", 0.0) or 0.0) if is_mip else 0.0
    elif status in SOLUTION_READABLE:
        res.status = ERROR
    return res
