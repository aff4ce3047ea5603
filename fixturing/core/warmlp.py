"""One LP solved for many right-hand sides, warm-started.

Robust fixel synthesis and its verification solve the same constraint
matrix for thirteen load cases that differ only in the equality right-hand
side (the external wrench).  With ``highspy`` the model is passed to HiGHS
once; each further case changes the row bounds (and, if asked, some costs)
and re-runs from the previous basis, which stays dual feasible, so the dual
simplex needs a few pivots instead of a solve from scratch.  Without
highspy (SciPy's wrappers), or with ``warm=False``, every case is a fresh
:func:`fixturing.core.lp.solve` of the same problem: the reference the warm
path is tested against.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from . import budget, lp


#: HiGHS' dual edge-weight strategy of the warm re-solves (1 = Devex; the
#: first solve keeps HiGHS' default choice).
WARM_EDGE_WEIGHTS = 1


#: HiGHS' dual cost perturbation (multiplier of its default) in the warm
#: re-solves of a :class:`SharedMatrixLP` made with ``perturb=False``.  The
#: dual simplex perturbs the costs against dual degeneracy, and after the
#: perturbed optimum it removes them and cleans up by primal simplex; from a
#: warm basis that is dual infeasible (new columns cheaper than the basis
#: prices them) it also runs a dual phase 1 on the perturbed costs.  The
#: robust fixel LP's force costs already differ column by column (the tie
#: ramp), so the perturbation only costs pivots there: replaying the
#: recorded LPs of the 1000-box toppling tower's robust fixture, the twelve
#: warm re-solves took 124 070 dual simplex iterations and 20.0 CPU s with
#: it, 90 596 and 12.3 s without (the same optimal value in every case).
WARM_COST_PERTURBATION = 0.0


class SharedMatrixLP:
    """Minimise ``c @ x`` s.t. ``A_eq x = b``, ``A_ub x <= b_ub``, bounds; ``b`` varies.

    Parameters
    ----------
    c : (n,) array
    A_eq : sparse (m, n) matrix
    A_ub, b_ub : sparse matrix and array, optional
    lb, ub : (n,) arrays, optional
        Default ``0`` and ``+inf``.
    backend : str, optional
        As for :func:`fixturing.core.lp.solve`.
    warm : bool
        Keep one HiGHS model and warm-start it (highspy only).
    time_limit : float, optional
        Seconds per solve.
    perturb : bool
        Let HiGHS perturb the costs in the warm re-solves (its default).
        ``False`` for an LP whose force costs are already spread so that
        no two force columns cost the same
        (:data:`fixturing.core.fixel_lp.TIE_RAMP`): see
        :data:`WARM_COST_PERTURBATION`.
    """

    def __init__(self, c, *, A_eq, A_ub=None, b_ub=None, lb=None, ub=None, backend=None,
                 warm: bool = True, time_limit: float | None = None, perturb: bool = True):
        self.c = np.asarray(c, dtype=float).copy()
        self.A_eq = sp.csr_matrix(A_eq)
        self.A_ub = None if A_ub is None else sp.csr_matrix(A_ub)
        self.b_ub = None if b_ub is None else np.asarray(b_ub, dtype=float)
        n = len(self.c)
        self.lb = np.zeros(n) if lb is None else np.asarray(lb, dtype=float)
        self.ub = np.full(n, np.inf) if ub is None else np.asarray(ub, dtype=float)
        self.backend = backend
        self.time_limit = time_limit
        self.warm = bool(warm) and lp.resolve_backend(backend) == "highspy" and lp.highspy is not None
        self._h = None
        self._b = np.zeros(self.A_eq.shape[0])
        self.solves = 0
        self.perturb = bool(perturb)

    @property
    def n_eq(self) -> int:
        return self.A_eq.shape[0]

    def set_costs(self, cols: np.ndarray, values: np.ndarray) -> None:
        """Change the objective coefficients of ``cols`` (kept for later solves)."""
        cols = np.asarray(cols, dtype=np.int32)
        values = np.asarray(values, dtype=float)
        if not len(cols):
            return
        self.c[cols] = values
        if self._h is not None:
            self._h.changeColsCost(len(cols), cols, values)

    def add_columns(self, A_cols, cost: np.ndarray) -> None:
        """Append columns ``x_new >= 0`` with equality-row entries ``A_cols`` and costs ``cost``.

        They have no entries in the inequality rows.  A warm model keeps its
        basis: the new columns enter it non-basic at zero.
        """
        A_cols = sp.csc_matrix(A_cols)
        cost = np.asarray(cost, dtype=float)
        k = A_cols.shape[1]
        if not k:
            return
        self.c = np.concatenate([self.c, cost])
        self.lb = np.concatenate([self.lb, np.zeros(k)])
        self.ub = np.concatenate([self.ub, np.full(k, np.inf)])
        self.A_eq = sp.hstack([self.A_eq, A_cols], format="csr")
        if self.A_ub is not None:
            self.A_ub = sp.hstack([self.A_ub, sp.csr_matrix((self.A_ub.shape[0], k))], format="csr")
        if self._h is not None:
            inf = lp.highspy.kHighsInf
            self._h.addCols(k, cost, np.zeros(k), np.full(k, inf), int(A_cols.nnz),
                            A_cols.indptr[:-1].astype(np.int32), A_cols.indices.astype(np.int32),
                            A_cols.data.astype(float))

    def add_rows(self, A_rows, b_ub: np.ndarray) -> None:
        """Append inequality rows ``A_rows x <= b_ub`` on the existing columns.

        A warm model keeps its basis: each new row's slack enters it basic
        (the basis stays dual feasible, so the next solve starts from it).

        Parameters
        ----------
        A_rows : sparse (k, n) matrix
            ``n`` the current number of columns.
        b_ub : (k,) array
        """
        A_rows = sp.csr_matrix(A_rows)
        b_ub = np.asarray(b_ub, dtype=float)
        k = A_rows.shape[0]
        if not k:
            return
        self.A_ub = A_rows if self.A_ub is None else sp.vstack([self.A_ub, A_rows], format="csr")
        self.b_ub = b_ub.copy() if self.b_ub is None else np.concatenate([self.b_ub, b_ub])
        if self._h is not None:
            self._h.addRows(k, np.full(k, -lp.highspy.kHighsInf), b_ub, int(A_rows.nnz),
                            A_rows.indptr[:-1].astype(np.int32), A_rows.indices.astype(np.int32),
                            A_rows.data.astype(float))

    def set_upper_bounds(self, cols: np.ndarray, values: np.ndarray) -> None:
        """Change the upper bounds of ``cols`` (kept for later solves)."""
        cols = np.asarray(cols, dtype=np.int32)
        values = np.asarray(values, dtype=float)
        if not len(cols):
            return
        self.ub[cols] = values
        if self._h is not None:
            inf = lp.highspy.kHighsInf
            self._h.changeColsBounds(len(cols), cols, self.lb[cols],
                                     np.where(np.isfinite(values), values, inf))

    def swap_into_basis(self, leaving: np.ndarray, entering: np.ndarray) -> int:
        """Make each ``entering[i]`` basic in place of ``leaving[i]`` where that one is basic.

        A warm model only (else nothing is done): the next solve starts from
        the basis with those exchanges, the leaving columns non-basic at
        their lower bound.  Returns the number of exchanges made.

        Parameters
        ----------
        leaving, entering : (k,) int arrays
            Column indices, pairwise.

        Returns
        -------
        int
        """
        if self._h is None or not len(leaving):
            return 0
        hs = lp.highspy
        basis = self._h.getBasis()
        if not basis.valid:
            return 0
        status = list(basis.col_status)
        swapped = 0
        for out, into in zip(np.asarray(leaving, dtype=int), np.asarray(entering, dtype=int)):
            if status[out] == hs.HighsBasisStatus.kBasic and status[into] != hs.HighsBasisStatus.kBasic:
                status[out], status[into] = hs.HighsBasisStatus.kLower, hs.HighsBasisStatus.kBasic
                swapped += 1
        if swapped:
            basis.col_status = status
            if self._h.setBasis(basis) != hs.HighsStatus.kOk:
                return 0
        return swapped

    def solve(self, b_eq: np.ndarray) -> lp.LPResult:
        """Solve for the equality right-hand side ``b_eq``."""
        b_eq = np.asarray(b_eq, dtype=float)
        self._b = b_eq
        self.solves += 1
        if not self.warm:
            return lp.solve(self.c, A_eq=self.A_eq, b_eq=b_eq, A_ub=self.A_ub, b_ub=self.b_ub,
                            lb=self.lb, ub=self.ub, time_limit=self.time_limit,
                            backend=self.backend)
        t0 = time.perf_counter()
        if self._h is None:
            self._h = self._build(b_eq)
        else:
            if self.n_eq:
                idx = np.arange(self.n_eq, dtype=np.int32)
                self._h.changeRowsBounds(self.n_eq, idx, b_eq, b_eq)
            # Warm re-solves price by Devex: the dual steepest-edge weights
            # that HiGHS would set up again for every row cost more than they
            # save after a right-hand side change (100-box toppling tower,
            # robust: the twelve later cases took about the same number of
            # pivots in half the CPU time).
            self._h.setOptionValue("simplex_dual_edge_weight_strategy", WARM_EDGE_WEIGHTS)
            if not self.perturb:
                self._h.setOptionValue("dual_simplex_cost_perturbation_multiplier", WARM_COST_PERTURBATION)
        limit = lp._effective_time_limit(self.time_limit)
        # The same limit a fresh solve would get (and never past the run's deadline).
        nnz = int(self.A_eq.nnz + (0 if self.A_ub is None else self.A_ub.nnz))
        limit = budget.solve_seconds(len(self.c), nnz, requested=limit)
        # HiGHS compares its time limit with the model's run clock, which
        # keeps counting over all runs of one Highs object: the limit of
        # this solve starts from the time already run.
        self._h.setOptionValue("time_limit", float(limit) + float(self._h.getRunTime()))
        res = self._run()
        res.seconds = time.perf_counter() - t0
        n_ub = 0 if self.A_ub is None else self.A_ub.shape[0]
        res.size = {"variables": len(self.c), "rows": self.n_eq + n_ub,
                    "nonzeros": int(self.A_eq.nnz + (0 if self.A_ub is None else self.A_ub.nnz)),
                    "integers": 0, "warm_start": self.solves > 1}
        return res

    def _build(self, b_eq):
        hs = lp.highspy
        inf = hs.kHighsInf
        blocks = [self.A_eq] + ([self.A_ub] if self.A_ub is not None and self.A_ub.shape[0] else [])
        A = sp.vstack(blocks, format="csc")
        lo = [b_eq]
        hi = [b_eq]
        if len(blocks) > 1:
            lo.append(np.full(self.A_ub.shape[0], -np.inf))
            hi.append(self.b_ub)
        row_lo, row_hi = np.concatenate(lo), np.concatenate(hi)
        h = lp._new_highs()
        model = hs.HighsLp()
        model.num_col_ = len(self.c)
        model.num_row_ = A.shape[0]
        model.col_cost_ = self.c
        model.col_lower_ = np.where(np.isfinite(self.lb), self.lb, -inf)
        model.col_upper_ = np.where(np.isfinite(self.ub), self.ub, inf)
        model.row_lower_ = np.where(np.isfinite(row_lo), row_lo, -inf)
        model.row_upper_ = np.where(np.isfinite(row_hi), row_hi, inf)
        model.a_matrix_.format_ = hs.MatrixFormat.kColwise
        model.a_matrix_.start_ = A.indptr.astype(np.int32)
        model.a_matrix_.index_ = A.indices.astype(np.int32)
        model.a_matrix_.value_ = A.data.astype(float)
        h.passModel(model)
        return h

    def _run(self) -> lp.LPResult:
        h = self._h
        h.run()
        model_status = h.getModelStatus()
        status = lp._highs_table().get(model_status, lp.ERROR)
        info = h.getInfo()
        res = lp.LPResult(status=status, solver="highspy", detail=h.modelStatusToString(model_status))
        res.iterations = int(info.simplex_iteration_count)
        if status in lp.SOLUTION_READABLE and int(info.primal_solution_status) == lp._PRIMAL_FEASIBLE:
            solution = h.getSolution()
            x = np.asarray(solution.col_value, dtype=float)
            if len(x) == len(self.c):
                res.x = x
                res.objective = float(info.objective_function_value)
                if solution.dual_valid:
                    res.row_duals = np.asarray(solution.row_dual, dtype=float)
        if status == lp.OPTIMAL and res.x is None:
            res.status = lp.ERROR
        if res.status == lp.ERROR:
            # A warm start that went wrong must not decide: solve afresh
            # (lp.solve retries a failed simplex by the interior-point method).
            self._h = None
            return lp.solve(self.c, A_eq=self.A_eq, b_eq=self._b, A_ub=self.A_ub, b_ub=self.b_ub,
                            lb=self.lb, ub=self.ub, time_limit=self.time_limit, backend=self.backend)
        return res


__all__ = ["SharedMatrixLP", "WARM_COST_PERTURBATION", "WARM_EDGE_WEIGHTS"]
