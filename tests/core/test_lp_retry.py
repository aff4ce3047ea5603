"""An LP on which HiGHS' dual simplex stops without a status is decided by its interior-point method.

The data is the force LP (600 rows, 1159 columns) of the verification of an
immobilise fixture for a 100-box toppling tower: parts 16 to 99 have nothing
that holds up their weight, so the LP is infeasible.  HiGHS' dual simplex
stops on it with "ratio test failed due to excessive dual values" and model
status "Not Set"; before the retry it came back as ``error`` and the run
stopped with a solver error instead of a verdict.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from fixturing.core import lp

DATA = Path(__file__).resolve().parents[1] / "data" / "lp_simplex_stall.npz"


def _problem():
    d = np.load(DATA)
    A = sp.coo_matrix((d["vals"], (d["rows"], d["cols"])), shape=tuple(d["shape"])).tocsr()
    return d["c"], A, d["b_eq"]


def test_simplex_stall_is_decided_by_interior_point():
    # SciPy 1.10's HiGHS fails on this LP by both methods (it retries too,
    # and reports the error); highspy's interior-point method decides it.
    pytest.importorskip("highspy")
    c, A, b = _problem()
    res = lp.solve(c, A_eq=A, b_eq=b, backend="highspy")
    assert res.status == lp.INFEASIBLE, res.detail
    assert "interior point" in res.detail


def test_feasible_lp_needs_no_retry():
    res = lp.solve(np.array([1.0, 1.0]), A_eq=np.array([[1.0, 2.0]]), b_eq=np.array([2.0]))
    assert res.status == lp.OPTIMAL and "interior" not in res.detail
    assert res.objective == pytest.approx(1.0)
