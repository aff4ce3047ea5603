"""Time limits: every solve and every exact check ends in bounded time.

Each HiGHS solve gets a time limit derived from the problem's size unless
the caller (``--time-limit``) sets one.  Quadratic programs only make an
answer nicer (least-squares contact forces, the clean fall-down motion):
they get a shorter limit, and a QP that stops early falls back to the LP
answer with a warning.  The exact CAD checks (Booleans, distances) share
one overall budget per analysis.

The limits in force are held in a :class:`contextvars.ContextVar`, so that a
run sets them once (:func:`use_limits`) and every solve underneath sees
them without threading an argument through each stage.
"""

from __future__ import annotations

import contextlib
import time
from contextvars import ContextVar
from dataclasses import dataclass, replace
from typing import Iterator

#: Seconds every LP/MIP gets at least, and per thousand non-zeros beyond.
BASE_SECONDS = 20.0
SECONDS_PER_KNNZ = 0.5
#: No derived limit exceeds this (a user's ``--time-limit`` may).
MAX_DERIVED_SECONDS = 600.0
#: A QP's derived limit is this fraction of its LP's (it is cosmetic).
QP_FRACTION = 0.25
#: Overall seconds for the exact checks of one analysis, per pair beyond the base.
EXACT_BASE_SECONDS = 90.0
EXACT_SECONDS_PER_PAIR = 1.0
EXACT_MAX_SECONDS = 300.0


@dataclass(frozen=True)
class Limits:
    """Time limits in force.

    Attributes
    ----------
    solve : float or None
        Seconds for every LP/MIP (``--time-limit``); None derives one from
        the problem size.
    qp : float or None
        Seconds for a cosmetic QP; None derives one (a fraction of the
        LP's limit, never more than ``solve``).
    exact : float or None
        Overall seconds for the exact geometric checks of one analysis;
        None derives one from the number of pairs.
    """

    solve: float | None = None
    qp: float | None = None
    exact: float | None = None


_LIMITS: ContextVar[Limits] = ContextVar("fixturing_limits", default=Limits())
#: The whole run's deadline (``time.perf_counter()`` value), or None.
_RUN_END: ContextVar[float | None] = ContextVar("fixturing_run_end", default=None)
#: Seconds a solve still gets once the run's deadline has passed (it then
#: stops at once with a time-limit status).
MIN_SOLVE_SECONDS = 0.01


def current() -> Limits:
    """The limits in force."""
    return _LIMITS.get()


@contextlib.contextmanager
def use_limits(solve: float | None = None, *, qp: float | None = None,
               exact: float | None = None) -> Iterator[Limits]:
    """Set time limits for the solves and checks run inside the block.

    Parameters
    ----------
    solve : float, optional
        Seconds per LP/MIP solve (``--time-limit``); None keeps the derived one.
    qp : float, optional
        Seconds per cosmetic QP.
    exact : float, optional
        Overall seconds of exact checks per analysis.

    Yields
    ------
    Limits
    """
    for name, value in (("time limit", solve), ("QP time limit", qp), ("exact-check budget", exact)):
        if value is not None and not (value > 0):
            raise ValueError(f"{name} must be a positive number of seconds, got {value}")
    new = replace(current(), **{k: v for k, v in (("solve", solve), ("qp", qp), ("exact", exact))
                                if v is not None})
    token = _LIMITS.set(new)
    try:
        yield new
    finally:
        _LIMITS.reset(token)


def derived_seconds(n_vars: int, nnz: int) -> float:
    """The time limit derived from a problem's size (seconds).

    Parameters
    ----------
    n_vars : int
        Columns.
    nnz : int
        Non-zeros of the constraint matrix.

    Returns
    -------
    float
    """
    return min(MAX_DERIVED_SECONDS, BASE_SECONDS + SECONDS_PER_KNNZ * (nnz + n_vars) / 1000.0)


def solve_seconds(n_vars: int, nnz: int, *, quadratic: bool = False,
                  requested: float | None = None) -> float:
    """Time limit for one solve.

    Parameters
    ----------
    n_vars, nnz : int
        Problem size.
    quadratic : bool
        A cosmetic QP (shorter limit).
    requested : float, optional
        A limit the caller asked for (e.g. the MIP's); the smaller of it
        and the limit in force wins for QPs, it wins outright otherwise.

    Returns
    -------
    float
    """
    lim = current()
    base = requested if requested else (lim.solve if lim.solve else derived_seconds(n_vars, nnz))
    left = remaining()
    if left is not None:
        base = min(base, max(left, MIN_SOLVE_SECONDS))
    if not quadratic:
        return float(base)
    qp = lim.qp if lim.qp else QP_FRACTION * derived_seconds(n_vars, nnz)
    return float(min(qp, base))


@contextlib.contextmanager
def run_deadline(seconds: float | None) -> Iterator[None]:
    """Give the whole run inside the block ``seconds`` from now (None: no deadline).

    Every solve's limit is cut to the time left (:func:`solve_seconds`), the
    exact checks' budget too (:func:`exact_deadline`), and stages that loop
    ask :func:`remaining`.  An enclosing deadline that ends sooner stays.

    Parameters
    ----------
    seconds : float or None
    """
    if seconds is None:
        yield
        return
    if not (seconds > 0):
        raise ValueError(f"run time limit must be a positive number of seconds, got {seconds}")
    end = time.perf_counter() + float(seconds)
    outer = _RUN_END.get()
    token = _RUN_END.set(end if outer is None else min(outer, end))
    try:
        yield
    finally:
        _RUN_END.reset(token)


@contextlib.contextmanager
def without_deadline() -> Iterator[None]:
    """Lift the run's deadline inside the block: every solve gets its own limit.

    For the verification of an answer, which must run to its end (an answer
    is shown only verified); its solves keep the per-solve limits in force.
    """
    token = _RUN_END.set(None)
    try:
        yield
    finally:
        _RUN_END.reset(token)


def remaining() -> float | None:
    """Seconds left before the run's deadline (may be <= 0), or None without one."""
    end = _RUN_END.get()
    return None if end is None else end - time.perf_counter()


#: Share of the time left that the candidate regions may take: the fixel
#: LPs, the MIP and the verification need the rest.
CANDIDATE_SHARE = 0.5


def stage_end(share: float) -> float | None:
    """When a stage given ``share`` of the time left should stop.

    Parameters
    ----------
    share : float
        Fraction (0..1] of :func:`remaining`.

    Returns
    -------
    float or None
        A ``time.perf_counter()`` value, or None without a run deadline.
    """
    left = remaining()
    if left is None:
        return None
    return time.perf_counter() + max(left, 0.0) * share


class Deadline:
    """An overall budget for a sequence of checks.

    Parameters
    ----------
    seconds : float
        Budget from now.
    """

    def __init__(self, seconds: float):
        self.seconds = float(seconds)
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        """Seconds since the start."""
        return time.perf_counter() - self.start

    def expired(self) -> bool:
        """True once the budget is spent."""
        return self.elapsed() >= self.seconds


def exact_deadline(n_pairs: int) -> Deadline:
    """The budget of the exact checks of one analysis with ``n_pairs`` pairs to check."""
    lim = current()
    seconds = lim.exact if lim.exact else min(EXACT_MAX_SECONDS,
                                              EXACT_BASE_SECONDS + EXACT_SECONDS_PER_PAIR * n_pairs)
    left = remaining()
    if left is not None:
        seconds = min(seconds, max(left, 0.0))
    return Deadline(seconds)
