"""Stability with Coulomb friction (Hirai, Hisa & Iwata's polyhedral cones).

Every contact point with a coefficient ``mu > 0`` gets a polyhedral friction
cone of ``k`` edges (:func:`fixturing.core.wrench.build_friction_wrench`);
each edge is one column of the wrench matrix with a non-negative
coefficient, so the tests stay the linear programs of
:mod:`fixturing.core.stability`:

* **force LP**: compressive forces inside the cones that balance gravity
  (``W c = -g``, ``c >= 0``).  Feasible means the assembly *can* stand: the
  static test of rigid-block equilibrium used in masonry analysis.
* **dual (Farkas) motion**: when the force LP is infeasible, a motion ``q``
  with ``W^T q >= 0`` and ``g^T q < 0``.  With cone columns ``W^T q >= 0``
  says that every contact point either stays, opens, or slides *while
  opening* at least ``mu`` times as fast as it slides (the associated flow
  rule).  It is the certificate that no equilibrium exists, and the
  contacts that slide and open in it say how the assembly fails.
* **zero-work motions** over the same cone: a free sliding or spinning
  direction that friction resists disappears from it, so a box resting on a
  table with friction reads "stable".

What this certifies: that equilibrium forces within the cones exist (weak
stability in Pang & Trinkle's terms).  Coulomb friction is non-associated
(real sliding does not open the contact), so an assembly that passes may
still admit a motion consistent with the contact laws (strong stability is
not proven); an assembly that fails has no static equilibrium at all and
cannot stand with these coefficients.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from . import lp
from .errors import SolverError
from .friction import contact_coefficients
from .geometry import plane_axes
from .model import Assembly, Contact
from .tolerance import Tolerances
from .wrench import WrenchModel, build_friction_wrench, build_wrench

#: Largest common coefficient tried by :func:`min_mu_to_hold`; an assembly
#: that does not hold at this value fails by tipping (or lifting), not by
#: sliding.
MU_SEARCH_MAX = 10.0

#: Cone columns above which an unstable model is first searched for a
#: fall-down motion in which no contact slides (:func:`no_slip_motion`):
#: one LP on three rows per point instead of ``k``, and when it finds one
#: the bisection of :func:`min_mu_to_hold` is not needed (such a motion is
#: admissible for every coefficient).  The value of ``QP_MAX_POINTS``.
NO_SLIP_MIN_COLUMNS = 2000

_AXES = "XYZ"


@dataclass
class ContactState:
    """What one contact does in the failure motion.

    Attributes
    ----------
    contact : int
        Index in the analysis' contact list.
    part : int
        The part the sentence is about (the contact's moving side).
    other : int
        The other part (-1 for a fixel).
    state : str
        ``slides``, ``opens`` (every point lifts off), ``rocks`` (some
        points lift off, the others stay) or ``holds``.
    direction : (3,) array
        Sliding: the direction of the part's tangential velocity relative to
        the other part; opening: the contact normal (away from the other).
    points_open, points : int
        How many of the contact's points open, of how many.
    text : str
    """

    contact: int
    part: int
    other: int
    state: str
    direction: np.ndarray
    points_open: int
    points: int
    text: str


@dataclass
class FrictionOutcome:
    """What friction contributes to a stability result.

    Attributes
    ----------
    coefficients : (n_contacts,) array
        Coefficient of friction of every contact.
    point_force : (n_points, 3) array or None
        Contact force (N) at every point (into part ``a``), when equilibrium
        exists.
    tangential : (n_points,) array or None
        ``|f_t|`` (N) at every point.
    utilisation : (n_points,) array or None
        ``|f_t| / (mu f_n)`` at every point (0 for an unloaded or purely
        normal point, ``inf`` for a tangential force at a frictionless one).
    min_mu_to_hold : float or None
        The smallest coefficient that, at every contact, still holds the
        assembly (to ``Tolerances.mu_accuracy``); 0 when it holds without friction;
        ``None`` when no coefficient up to :data:`MU_SEARCH_MAX` does (it
        tips, lifts off or slides on a part with ``Friction = 0``) or when it was not computed.
    fails_at_any_mu : bool
        A fall-down motion in which no contact slides was found
        (:func:`no_slip_motion`): no coefficient, however large, holds the
        assembly, and ``min_mu_to_hold`` is None without a search.
    min_mu_undecided : bool
        A solve of the search for it did not decide (a warning says so):
        ``min_mu_to_hold`` is then None and unknown, not "none holds".
    held_by_friction : dict
        Part index -> number of its loaded contacts with friction, for parts
        that stand only because of friction.
    states : list of ContactState
        Failure motion: the contacts that slide, open or rock.
    """

    coefficients: np.ndarray
    point_force: np.ndarray | None = None
    tangential: np.ndarray | None = None
    utilisation: np.ndarray | None = None
    min_mu_to_hold: float | None = None
    min_mu_undecided: bool = False
    fails_at_any_mu: bool = False
    held_by_friction: dict = field(default_factory=dict)
    states: list[ContactState] = field(default_factory=list)

    def contact_utilisation(self, wm: WrenchModel) -> np.ndarray:
        """Largest utilisation of each contact's points (NaN without forces)."""
        out = np.full(len(self.coefficients), np.nan)
        if self.utilisation is None:
            return out
        out[:] = 0.0
        np.maximum.at(out, wm.point_contact, self.utilisation)
        return out


def point_forces(wm: WrenchModel, c: np.ndarray) -> np.ndarray:
    """Force vectors (N) at the contact points from the column coefficients.

    Parameters
    ----------
    wm : WrenchModel
        A matrix from :func:`build_friction_wrench`.
    c : (n_columns,) array
        Scaled column coefficients of the force LP.

    Returns
    -------
    (n_points, 3) array
    """
    out = np.zeros((wm.n_points, 3))
    for k in range(3):
        out[:, k] = np.bincount(wm.column_point, weights=c * wm.edge_force[:, k], minlength=wm.n_points)
    return out * wm.force_scale


def _decompose_points(wm: WrenchModel, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal force, tangential magnitude and utilisation at every point."""
    fn = np.einsum("ij,ij->i", f, wm.point_normal)
    ft = np.linalg.norm(f - fn[:, None] * wm.point_normal, axis=1)
    scale = np.maximum(np.abs(fn), np.linalg.norm(f, axis=1))
    util = np.zeros(len(fn))
    slip = ft > 1e-9 * np.maximum(scale, 1e-300)
    mu = wm.point_mu
    ok = slip & (mu > 0) & (fn > 0)
    util[ok] = ft[ok] / (mu[ok] * fn[ok])
    util[slip & ~ok] = math.inf
    ft = np.where(slip, ft, 0.0)
    return fn, ft, util


def analyze_with_friction(
    assembly: Assembly,
    contacts: list[Contact],
    tol: Tolerances,
    *,
    backend: str | None = None,
    min_mu: bool = True,
):
    """Stability with friction cones at every contact (see the module text).

    Parameters
    ----------
    assembly : Assembly
        ``assembly.friction`` and the parts' ``friction`` give the
        coefficients.
    contacts : list of Contact
    tol : Tolerances
    backend : str, optional
    min_mu : bool
        Also find the smallest common coefficient that holds.

    Returns
    -------
    StabilityResult
        ``forces`` holds the normal force (N) at every point; the
        ``friction`` attribute the rest.
    """
    from .stability import (NEUTRAL, OWN_AXIS, QP_MAX_POINTS, STABLE, UNSTABLE, StabilityResult,
                            describe_free_motions, equilibrium_forces, fall_down_motion)

    wm = build_friction_wrench(assembly, contacts)
    plain = build_wrench(assembly, contacts)
    coef = contact_coefficients(assembly.parts, contacts, assembly.friction)
    outcome = FrictionOutcome(coefficients=coef)
    solves: list[dict] = []
    c = c0 = None
    holds_without = None  # does the frictionless force LP hold (None: not tried)?
    if wm.n_columns > QP_MAX_POINTS:
        # Large models: the frictionless forces first.  Spread evenly over
        # each point's cone edges they are an equilibrium inside every cone
        # (one that uses no friction), found on the k-times smaller matrix.
        c0 = interior_forces(plain, tol, solves, backend)
        if c0 is None:
            c0, _ = equilibrium_forces(plain, tol, solves, backend)
        holds_without = c0 is not None
        if holds_without:
            c = spread_forces(wm, even_forces(contacts, c0))
            residual = float(np.linalg.norm(wm.W @ c + wm.g) / max(np.linalg.norm(wm.g), 1e-300))
            if residual > tol.force_residual_factor * tol.lp_feasibility:
                c = None
    motion = None
    no_slip = wm.n_columns > NO_SLIP_MIN_COLUMNS
    if c is None and no_slip and min_mu:
        # Large cone models without a frictionless equilibrium, in an
        # analysis that reports the smallest coefficient: a fall-down motion
        # without slip first.  It proves the assembly fails at any
        # coefficient (a toppling stack), so neither the cone's force LP nor
        # its velocity LPs nor the search for the smallest coefficient are
        # needed; when there is none they run as before.  Checks that
        # expect the assembly to stand (verification: min_mu False) solve
        # the cone's force LP first.
        motion = no_slip_motion(assembly, contacts, wm, tol, solves, backend)
        no_slip = False
        outcome.fails_at_any_mu = bool(motion)
    if c is None and not motion:
        c, residual = equilibrium_forces(wm, tol, solves, backend,
                                         interior=wm.n_columns > QP_MAX_POINTS)
    fixels_plain = assembly.friction.fixel_mu == 0.0
    if c is None:
        if not motion and no_slip:
            motion = no_slip_motion(assembly, contacts, wm, tol, solves, backend)
            outcome.fails_at_any_mu = bool(motion)
        if not motion:
            motion, _ = fall_down_motion(wm, tol, solves, backend)
        if not motion:
            raise SolverError("force LP is infeasible but no fall-down motion was found")
        outcome.states = contact_states(assembly, contacts, motion, tol.slip_speed)
        if min_mu and outcome.fails_at_any_mu:
            outcome.min_mu_to_hold = None
        elif min_mu:
            outcome.min_mu_to_hold = _min_mu_or_none(
                outcome, assembly, contacts, tol, solves, backend,
                fails_without=holds_without is False and fixels_plain)
        return StabilityResult(verdict=UNSTABLE, forces=None, residual=float("nan"), motion=motion,
                               free=[], coupled_free=[], wrench=wm, solves=solves, friction=outcome)
    f = point_forces(wm, c)
    fn, ft, util = _decompose_points(wm, f)
    outcome.point_force, outcome.tangential, outcome.utilisation = f, ft, util
    free = describe_free_motions(assembly, wm, tol)
    real = [m for m in free if m.kind != OWN_AXIS]
    coupled: list[int] = []
    if not real:
        # Two equilibria (the LP's, and the one spread over each contact's
        # points) prove more parts still than either alone.
        both = c if c0 is None else 0.5 * (c + spread_forces(wm, c0))
        if c0 is None:
            # The force LP's optimum loads few cone edges; a centred
            # equilibrium loads every edge that some equilibrium loads.
            centred = centred_forces(wm, c, tol, solves, backend)
            if centred is not None:
                both = 0.5 * (both + centred)
        coupled = zero_work_with_forces(assembly, contacts, wm, both, tol, solves, backend)
    verdict = NEUTRAL if (real or coupled) else STABLE
    outcome.held_by_friction = held_by_friction(assembly, contacts, wm, fn, util, tol, plain=plain)
    if min_mu and holds_without:
        # The cones at m = 0 (fixels keep theirs) contain the frictionless forces.
        outcome.min_mu_to_hold = 0.0
    elif min_mu:
        frozen = frozen_coefficients(assembly, contacts)
        varies = np.isnan(frozen)
        upper = float(coef[varies].max()) if varies.any() else None
        fails = holds_without is False and fixels_plain
        if upper is not None and np.allclose(frozen[~varies], coef[~varies]):
            outcome.min_mu_to_hold = _min_mu_or_none(outcome, assembly, contacts, tol, solves, backend,
                                                    known_upper=upper, fails_without=fails)
        else:
            outcome.min_mu_to_hold = _min_mu_or_none(outcome, assembly, contacts, tol, solves, backend,
                                                    fails_without=fails)
    normal = np.bincount(wm.column_point, weights=c, minlength=wm.n_points) * wm.force_scale
    return StabilityResult(verdict=verdict, forces=normal, residual=residual, motion=[], free=free,
                           coupled_free=coupled, wrench=wm, solves=solves, friction=outcome)


def no_slip_motion(assembly: Assembly, contacts: list[Contact], wm: WrenchModel, tol: Tolerances,
                   solves: list, backend=None):
    """A clean fall-down motion in which no contact slides, or ``[]``, or None.

    A motion ``q`` whose normal velocities are ``>= 0`` at every point and
    whose tangential velocities are 0 at every point that has friction (or
    whose coefficient :func:`min_mu_to_hold` varies) gives ``W^T q >= 0``
    for the cone of *any* coefficient: each cone edge is the normal plus a
    tangent, and the tangent does no work.  When it also lowers the weight
    (``g^T q > 0`` in the solver's sign), it is a valid fall-down motion of
    ``wm`` and proves that no coefficient holds the assembly (the
    "unlimited friction" LP, whose forces are a normal ``>= 0`` and a free
    tangent at each point, has no equilibrium).

    The velocity LP has a row per point plus two equalities per point with
    friction, instead of a row per cone edge; the motion is cleaned by
    least L1 like :func:`fixturing.core.stability.fall_down_motion`'s, on
    the same rows.  Both solves use HiGHS' interior-point method (any
    optimum will do; the first pass again with crossover when it ends
    imprecise); the solve records are ``no-slip`` and ``no-slip-clean``.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
    wm : WrenchModel
        The friction wrench model (:func:`build_friction_wrench`).
    tol : Tolerances
    solves : list
        Solver statistics are appended here.
    backend : str, optional

    Returns
    -------
    list of PartMotion, or None
        The motion (non-empty); ``[]`` when every motion without slip keeps
        the weight up (the assembly may still slide: the caller solves the
        cone's own velocity LP); None when the solve did not decide.
    """
    from dataclasses import replace

    from .stability import _spin_rows, _split_motion, _stat

    nq = len(wm.g)
    if nq == 0:
        return []
    # Four cone edges at 0, 90, 180 and 270 degrees: W_tangent's first two
    # columns of a point are its tangent axes t1, t2 (the same axes as wm's).
    four = replace(assembly, friction=replace(assembly.friction, edges=4, inscribed=True))
    tm = build_friction_wrench(four, contacts, np.ones(len(contacts)), uniform=True)
    n_pts = len(wm.point_mu)
    if tm.W_normal.shape[1] != 4 * n_pts:
        return None
    varies = np.isnan(frozen_coefficients(assembly, contacts))[wm.point_contact]
    slip = np.flatnonzero((wm.point_mu > 0) | varies)
    Wn = tm.W_normal[:, 0::4]
    Wt = sp.hstack([tm.W_tangent[:, 4 * slip], tm.W_tangent[:, 4 * slip + 1]], format="csc")
    WnT, WtT = Wn.T.tocsr(), Wt.T.tocsr()
    A_ub = sp.hstack([-WnT, WnT], format="csr")
    A_eq = sp.hstack([WtT, -WtT], format="csr")
    if wm.spin_axes:
        A_ub = sp.vstack([A_ub, _spin_rows(wm, 2 * nq, True)[0]], format="csr")
    b_ub, b_eq = np.zeros(A_ub.shape[0]), np.zeros(A_eq.shape[0])
    lo, hi = np.zeros(2 * nq), np.ones(2 * nq)
    gg = np.concatenate([-wm.g, wm.g])
    res = lp.solve(gg, A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
                   backend=backend, interior=True)
    solves.append(_stat("no-slip", res))
    if not (res.ok and res.status == lp.OPTIMAL) and not res.limited:
        # The interior-point method without crossover can end imprecise
        # ("unknown": the 1000-box toppling tower, after 4-21 s); with
        # crossover it ends optimal (54 s there, loaded machine), where the
        # dual simplex had not ended at its 171 s limit.
        res = lp.solve(gg, A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
                       backend=backend, interior=True, crossover=True)
        res.size["method"] = "interior point, crossover"
        solves.append(_stat("no-slip", res))
    if not (res.ok and res.status == lp.OPTIMAL):
        return None
    best = float(res.objective)
    if best >= -tol.motion * float(np.abs(wm.g).max()):
        return []
    A2 = sp.vstack([A_ub, sp.csr_matrix(gg[None, :])], format="csr")
    b2 = np.concatenate([b_ub, [tol.motion_keep_lp * best]])
    res2 = lp.solve(np.ones(2 * nq), A_eq=A_eq, b_eq=b_eq, A_ub=A2, b_ub=b2, lb=lo, ub=hi,
                    backend=backend, interior=True)
    solves.append({**_stat("no-slip-clean", res2), "quadratic": False})
    # Only an optimal cleaning replaces the first pass's motion (which is
    # admissible and lowers the weight as well, just not the least L1).
    x = res2.x if (res2.ok and res2.status == lp.OPTIMAL) else res.x
    q = x[:nq] - x[nq:]
    if not _admissible_fall(wm, q, tol):
        return None
    physical = q * wm.row_scale if wm.row_scale is not None else q
    return _split_motion(wm, physical, tol)


def _admissible_fall(wm: WrenchModel, q: np.ndarray, tol: Tolerances) -> bool:
    """True when ``q`` (scaled units) is a fall-down motion of the cone model itself.

    The no-slip LP's rows are built from a four-edge matrix of the same
    points; this checks its (interior-point) answer against ``wm``'s own
    cone columns, ``W^T q >= 0`` to the solver's tolerance, and that the
    weight is lowered, before the motion may decide the verdict.
    """
    if not np.all(np.isfinite(q)) or not float(wm.g @ q) > 0.0:
        return False
    work = wm.W.T @ q
    slack = tol.force_residual_factor * tol.lp_feasibility * max(float(np.abs(q).max(initial=0.0)), 1.0)
    return not work.size or float(work.min()) >= -slack * (1.0 + float(np.max(wm.point_mu, initial=0.0)))


def interior_forces(wm: WrenchModel, tol: Tolerances, solves: list, backend=None) -> np.ndarray | None:
    """Frictionless forces in the relative interior of the force LP's optimal face, or None.

    HiGHS' interior-point method without crossover loads every point that
    some optimum loads (a simplex vertex loads few), which lets
    :func:`locked_parts` prove far more parts still.  None when highspy is
    missing, when the LP is not solved to optimality this way or its
    residual is too large (the caller then solves it as usual).
    """
    from .stability import QP_MAX_POINTS

    if wm.n_columns <= QP_MAX_POINTS or not len(wm.g) or lp.resolve_backend(backend) != "highspy":
        return None
    return _interior_equilibrium(wm, np.ones(wm.n_columns), None, "force-interior", tol, solves,
                                 backend)


def _interior_equilibrium(wm: WrenchModel, cost: np.ndarray, ub: np.ndarray | None, name: str,
                          tol: Tolerances, solves: list, backend) -> np.ndarray | None:
    """``W x = -g``, ``0 <= x <= ub`` by HiGHS' interior-point method; None unless optimal and balanced."""
    res = lp.solve(cost, A_eq=wm.W, b_eq=-wm.g, ub=ub, backend=backend, interior=True)
    solves.append({"lp": name, "status": res.status, "solver": res.solver,
                   "seconds": res.seconds, "iterations": res.iterations, **res.size})
    if res.status != lp.OPTIMAL or res.x is None:
        return None
    x = np.maximum(res.x, 0.0)
    resid = float(np.linalg.norm(wm.W @ x + wm.g) / max(np.linalg.norm(wm.g), 1e-300))
    return x if resid <= tol.lp_feasibility else None


#: Upper bound of the centred equilibrium's coefficients, in multiples of
#: the largest coefficient of the force LP's answer (it keeps the feasible
#: set bounded when self-stresses exist, so that a centre exists).
CENTRED_BOUND = 10.0


def centred_forces(wm: WrenchModel, c: np.ndarray, tol: Tolerances, solves: list,
                   backend=None) -> np.ndarray | None:
    """An equilibrium inside the cones that loads every edge some equilibrium loads, or None.

    HiGHS' interior-point method without crossover on the feasibility
    problem ``W x = -g``, ``0 <= x <= CENTRED_BOUND max(c)`` (zero cost)
    ends near the centre of that polytope, so every cone edge that any
    equilibrium (within the bound) loads carries load.  The minimum-force
    LP's answer, even from the interior-point method, lies on its optimal
    face and leaves most edges unloaded: on a 100-box toppling tower with
    its fixels it let :func:`locked_parts` prove no box still, the centred
    one all 100.  Large models with highspy only; None otherwise, or when
    the solve does not end optimal with a small residual.
    """
    from .stability import QP_MAX_POINTS

    top = float(np.max(c, initial=0.0))
    if wm.n_columns <= QP_MAX_POINTS or top <= 0 or lp.resolve_backend(backend) != "highspy":
        return None
    n = wm.n_columns
    return _interior_equilibrium(wm, np.zeros(n), np.full(n, CENTRED_BOUND * top), "force-centred",
                                 tol, solves, backend)


def even_forces(contacts: list[Contact], c: np.ndarray) -> np.ndarray:
    """Frictionless forces with each contact's load spread over all its points where possible.

    An LP vertex often loads only two or three of a contact's points.  Per
    contact the least-norm normal forces that transmit the same wrench
    (total normal force and its moments about the patch) replace them
    when none is negative, which leaves every part's balance as it was.

    Parameters
    ----------
    contacts : list of Contact
    c : (n_points,) array
        Forces (any scale) on the points of the frictionless matrix, in
        contact order.

    Returns
    -------
    (n_points,) array
    """
    out = np.array(c, dtype=float)
    start = np.cumsum([0] + [len(ct.points) for ct in contacts])
    by_size: dict[int, list[int]] = {}
    for ci, ct in enumerate(contacts):
        if len(ct.points) >= 2:
            by_size.setdefault(len(ct.points), []).append(ci)
    for k, group in by_size.items():
        A = np.empty((len(group), 3, k))
        for j, ci in enumerate(group):
            ct = contacts[ci]
            t1, t2 = plane_axes(ct.normal)
            r = ct.points - ct.points.mean(axis=0)
            size = max(float(np.linalg.norm(r, axis=1).max()), 1e-300)
            A[j, 0] = 1.0
            A[j, 1] = r @ t1 / size
            A[j, 2] = r @ t2 / size
        idx = start[np.array(group)][:, None] + np.arange(k)[None, :]
        f0 = out[idx]
        b = np.einsum("gij,gj->gi", A, f0)
        f = np.einsum("gij,gj->gi", np.linalg.pinv(A, rcond=1e-10), b)
        resid = np.linalg.norm(np.einsum("gij,gj->gi", A, f) - b, axis=1)
        total = np.abs(f0).sum(axis=1)
        ok = (f.min(axis=1) >= 0.0) & (resid <= 1e-12 * np.maximum(total, 1e-300))
        out[idx[ok]] = f[ok]
    return out


def spread_forces(wm: WrenchModel, c_plain: np.ndarray) -> np.ndarray:
    """Cone-edge coefficients that carry each point's frictionless force along its normal.

    The ``k`` edges of a point's cone are symmetric about its normal, so
    equal shares of the normal force ``c_plain[i]`` on them add up to that
    force with no tangential part: ``W c = W_plain c_plain``.

    Parameters
    ----------
    wm : WrenchModel
        A matrix from :func:`build_friction_wrench`.
    c_plain : (n_points,) array
        Scaled forces of the frictionless matrix (same points, same order).

    Returns
    -------
    (n_columns,) array
    """
    counts = np.bincount(wm.column_point, minlength=wm.n_points)
    return c_plain[wm.column_point] / counts[wm.column_point]


def locked_parts(contacts: list[Contact], wm: WrenchModel, c: np.ndarray, tol: Tolerances) -> set[int]:
    """Movable parts that no zero-work motion can move, proven from an equilibrium.

    For equilibrium forces ``c`` (``W c = -g``, ``c >= 0``) and a motion
    ``q`` with ``W^T q >= 0``, ``g^T q = -sum_i c_i (W^T q)_i``; so a
    zero-work motion (``g^T q = 0``) keeps every loaded cone edge exactly
    still (``(W^T q)_i = 0``).  Where the loaded edges of one contact span
    all six wrench directions, its two parts cannot move relative to each
    other; a part linked by such contacts to a fixed part or a fixel cannot
    move at all.

    Parameters
    ----------
    contacts : list of Contact
    wm : WrenchModel
        A matrix from :func:`build_friction_wrench`.
    c : (n_columns,) array
        Scaled equilibrium coefficients on ``wm``'s columns.
    tol : Tolerances
        ``support_force`` (which edges are loaded) and ``lock_rank``.

    Returns
    -------
    set of int
    """
    top = float(c.max(initial=0.0))
    if top <= 0 or not contacts:
        return set()
    cols = np.flatnonzero(c > tol.support_force * top)
    xyz = np.vstack([ct.points for ct in contacts])
    point = wm.column_point[cols]
    ci = wm.point_contact[point]
    centre = np.array([ct.points.mean(axis=0) for ct in contacts])
    size = np.array([float(np.linalg.norm(ct.points - ct.points.mean(axis=0), axis=1).max())
                     for ct in contacts])
    size = np.where(size > 0, size, 1.0)
    d = wm.edge_force[cols]
    r = (xyz[point] - centre[ci]) / size[ci][:, None]
    w = np.hstack((d, np.cross(r, d)))
    order = np.argsort(ci, kind="stable")
    ci, w = ci[order], w[order]
    starts = np.flatnonzero(np.r_[True, ci[1:] != ci[:-1]])
    gram = np.add.reduceat(w[:, :, None] * w[:, None, :], starts, axis=0)
    ev = np.linalg.eigvalsh(gram)
    locked = ci[starts][(ev[:, -1] > 0) & (ev[:, 0] > tol.lock_rank ** 2 * ev[:, -1])]
    parent = {p: p for p in wm.row_of_part}
    grounded: set[int] = set()

    def root(p: int) -> int:
        while parent[p] != p:
            parent[p] = parent[parent[p]]
            p = parent[p]
        return p

    for k in locked:
        a, b = contacts[k].a, contacts[k].b
        a_free, b_free = a in parent, b in parent
        if a_free and b_free:
            ra, rb = root(a), root(b)
            if ra != rb:
                parent[ra] = rb
                if ra in grounded:
                    grounded.add(rb)
        elif a_free or b_free:
            grounded.add(root(a if a_free else b))
    return {p for p in parent if root(p) in grounded}


def zero_work_with_forces(assembly: Assembly, contacts: list[Contact], wm: WrenchModel, c: np.ndarray,
                          tol: Tolerances, solves: list, backend=None) -> list[int]:
    """Parts that move in a zero-work motion, with the parts :func:`locked_parts` proves still left out.

    The same answer as :func:`fixturing.core.stability.zero_work_parts` on
    the whole matrix: the zero-work motions keep the locked parts still, so
    the LPs run only over the other parts' velocities, and not at all when
    every part is locked.
    """
    from .stability import zero_work_parts

    locked = locked_parts(contacts, wm, c, tol)
    rest = [p for p in wm.movable if p not in locked]
    if not rest:
        return []
    if not locked:
        return zero_work_parts(wm, tol, solves, backend)
    rows = np.concatenate([np.arange(wm.row_of_part[p], wm.row_of_part[p] + 6) for p in rest])
    W = wm.W.tocsr()[rows]
    cols = np.unique(W.indices)
    sub = WrenchModel(
        W=W[:, cols].tocsc(), g=wm.g[rows], row_of_part={p: 6 * k for k, p in enumerate(rest)},
        movable=rest, point_contact=wm.point_contact[wm.column_point[cols]],
        length_scale=wm.length_scale, force_scale=wm.force_scale,
        spin_axes={p: ax for p, ax in wm.spin_axes.items() if p in set(rest)},
        row_scale=None if wm.row_scale is None else wm.row_scale[rows])
    return zero_work_parts(sub, tol, solves, backend)


def held_by_friction(assembly: Assembly, contacts: list[Contact], wm: WrenchModel,
                     fn: np.ndarray, util: np.ndarray, tol: Tolerances, *,
                     plain: WrenchModel | None = None) -> dict[int, int]:
    """Parts that stand only because of friction, with their loaded frictional contacts.

    A part counts when, with every coefficient set to 0, it could slide or
    spin freely on its own, or when its equilibrium forces lean on friction
    (a utilisation above ``tol.friction_leans``).  ``plain``: the
    frictionless matrix of the same contacts, when already built.
    """
    from .stability import OWN_AXIS, describe_free_motions

    plain = build_wrench(assembly, contacts) if plain is None else plain
    free0 = {m.part for m in describe_free_motions(assembly, plain, tol) if m.kind != OWN_AXIS}
    loaded = fn > 1e-9 * max(float(np.abs(fn).max(initial=0.0)), 1e-300)
    leaning: set[int] = set()
    per_part: dict[int, set[int]] = {}
    for i, ci in enumerate(wm.point_contact):
        if wm.point_mu[i] <= 0 or not loaded[i]:
            continue
        ct = contacts[ci]
        for p in (ct.a, ct.b):
            if p >= 0 and not assembly.parts[p].fixed:
                per_part.setdefault(p, set()).add(int(ci))
                if util[i] > tol.friction_leans:
                    leaning.add(p)
    return {p: len(per_part[p]) for p in sorted((free0 | leaning) & set(per_part))}


def _feasible(W: sp.csc_matrix, g: np.ndarray, tol: Tolerances, solves: list, backend) -> bool:
    from .stability import QP_MAX_POINTS

    res = None
    if W.shape[1] > QP_MAX_POINTS:
        # Large cone matrices: the interior-point method first (as for the
        # force LP), the simplex when it does not decide.
        res = lp.solve(np.ones(W.shape[1]), A_eq=W, b_eq=-g, backend=backend, interior=True)
        solves.append({"lp": "min-mu-ipm", "status": res.status, "solver": res.solver,
                       "seconds": res.seconds, "iterations": res.iterations, **res.size})
        if not (res.ok or res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED):
            res = None
    if res is None:
        res = lp.solve(np.ones(W.shape[1]), A_eq=W, b_eq=-g, backend=backend)
        solves.append({"lp": "min-mu", "status": res.status, "solver": res.solver,
                       "seconds": res.seconds, "iterations": res.iterations, **res.size})
    if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:  # costs >= 0 on forces >= 0
        return False
    if not res.ok:
        raise SolverError(f"friction LP ended with status {res.status} ({res.detail})")
    x = np.maximum(res.x, 0.0)
    resid = float(np.linalg.norm(W @ x + g) / max(np.linalg.norm(g), 1e-300))
    return resid <= tol.force_residual_factor * tol.lp_feasibility


def frozen_coefficients(assembly: Assembly, contacts: list[Contact]) -> np.ndarray:
    """Per contact, the coefficient :func:`min_mu_to_hold` keeps, or NaN where it varies.

    Fixel contacts keep the fixel coefficient and contacts with a part
    marked ``Friction = 0`` stay frictionless; every other contact between
    parts takes the common coefficient being searched.
    """
    out = np.full(len(contacts), np.nan)
    for i, c in enumerate(contacts):
        if c.b < 0:
            out[i] = assembly.friction.fixel_mu
        elif assembly.parts[c.a].friction == 0.0 or assembly.parts[c.b].friction == 0.0:
            out[i] = 0.0
    return out


def _min_mu_or_none(outcome: "FrictionOutcome", assembly: Assembly, contacts: list[Contact],
                    tol: Tolerances, solves: list, backend, **kw) -> float | None:
    """:func:`min_mu_to_hold`, or None (marked undecided) when a solve does not decide.

    The smallest coefficient is a figure for the report; the verdict never
    waits on it.  :func:`fixturing.core.stability.solve_warnings` words the
    solve record as a warning.
    """
    try:
        return min_mu_to_hold(assembly, contacts, tol, solves, backend, **kw)
    except SolverError as exc:
        solves.append({"lp": "min-mu-undecided", "status": "error", "detail": str(exc), "seconds": 0.0})
        outcome.min_mu_undecided = True
        return None


def min_mu_to_hold(
    assembly: Assembly,
    contacts: list[Contact],
    tol: Tolerances,
    solves: list | None = None,
    backend: str | None = None,
    *,
    known_upper: float | None = None,
    accuracy: float | None = None,
    fails_without: bool = False,
) -> float | None:
    """Smallest coefficient of friction between the parts that holds the assembly.

    The common coefficient ``m`` is used at every contact between parts
    except those with a part marked ``Friction = 0`` (they stay
    frictionless); fixels keep the fixel coefficient.  The force LP is
    feasible for ``m`` exactly when ``-g`` lies in the cone of the columns
    of ``W_normal + W_tangent diag(mu(m))``; the cones grow with ``m``, so
    feasibility is monotone and a bisection on ``m`` finds the threshold.
    It starts with ``m = 0`` (the answer is 0 when that holds).

    Parameters
    ----------
    assembly : Assembly
        Its cone settings (edges, inscribed) are used.
    contacts : list of Contact
    tol : Tolerances
    solves : list, optional
        Solver statistics are appended here.
    backend : str, optional
    known_upper : float, optional
        A coefficient known to hold (skips the search for an upper bound).
    accuracy : float, optional
        Absolute accuracy of the answer (default ``tol.mu_accuracy``).
    fails_without : bool
        The frictionless force LP is known to be infeasible and the fixels
        are frictionless, so ``m = 0`` does not hold (skips that LP).

    Returns
    -------
    float or None
        ``None`` when no coefficient up to :data:`MU_SEARCH_MAX` holds.
    """
    solves = [] if solves is None else solves
    accuracy = tol.mu_accuracy if accuracy is None else accuracy
    frozen = frozen_coefficients(assembly, contacts)
    wm = build_friction_wrench(assembly, contacts, np.nan_to_num(frozen, nan=1.0), uniform=True)
    if not len(wm.g):
        return 0.0
    if wm.n_columns == 0:
        return None
    widen = 1.0 if assembly.friction.inscribed else 1.0 / math.cos(math.pi / assembly.friction.edges)
    col_frozen = frozen[wm.point_contact[wm.column_point]]
    varies = np.isnan(col_frozen)
    base = np.where(varies, 0.0, col_frozen) * widen

    def holds(m: float) -> bool:
        W = (wm.W_normal + wm.W_tangent @ sp.diags(base + varies * (m * widen))).tocsc()
        return _feasible(W, wm.g, tol, solves, backend)

    if not fails_without and holds(0.0):
        return 0.0
    lo = 0.0
    if known_upper is not None and known_upper > 0:
        hi = float(known_upper)
    else:
        hi = 0.25
        if not holds(hi):
            # A part that tips whatever the friction (a toppling stack) fails
            # at every coefficient: one LP at the largest settles that.
            lo = hi
            if not holds(MU_SEARCH_MAX):
                return None
            hi = 0.5
            while not holds(hi):
                lo = hi
                hi = min(2.0 * hi, MU_SEARCH_MAX)
    while hi - lo > accuracy:
        mid = 0.5 * (lo + hi)
        if holds(mid):
            hi = mid
        else:
            lo = mid
    return hi


def _word(d: np.ndarray) -> str:
    d = np.where(np.abs(d) < 5e-3, 0.0, d)
    k = int(np.argmax(np.abs(d)))
    if abs(d[k]) > 0.999:
        return ("+" if d[k] > 0 else "-") + _AXES[k]
    return "(" + ", ".join(f"{x:.2f}" for x in d) + ")"


def contact_states(assembly: Assembly, contacts: list[Contact], motion,
                   moving: float = 1e-4) -> list[ContactState]:
    """The contacts that slide, open or rock in a failure motion, in words.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
    motion : list of PartMotion
        Velocities of the moving parts (others stand still).
    moving : float
        Relative speed above which a point slides or opens
        (``Tolerances.slip_speed``).

    Returns
    -------
    list of ContactState
        Contacts where nothing moves are left out.
    """
    vel = {m.part: m for m in motion}
    parts = assembly.parts

    def velocity(p: int, r: np.ndarray) -> np.ndarray:
        m = vel.get(p)
        if m is None:
            return np.zeros_like(r)
        return m.v[None, :] + np.cross(m.w, r - parts[p].com)

    rel = []
    for ct in contacts:
        va = velocity(ct.a, ct.points)
        vb = velocity(ct.b, ct.points) if ct.b >= 0 else np.zeros_like(va)
        rel.append(va - vb)
    top = max((float(np.abs(r).max()) for r in rel if len(r)), default=0.0)
    if top <= 0:
        return []
    down = assembly.gravity / max(np.linalg.norm(assembly.gravity), 1e-300)
    out = []
    for ci, (ct, r) in enumerate(zip(contacts, rel)):
        vn = r @ ct.normal
        vt = r - vn[:, None] * ct.normal[None, :]
        spd = np.linalg.norm(vt, axis=1)
        opens = vn > moving * top
        # The side that moves is the sentence's subject.
        a, b = ct.a, ct.b
        sign = 1.0
        if a not in vel and b in vel:
            a, b, sign = b, a, -1.0
        if a not in vel:
            continue
        who = parts[a].label or parts[a].name
        other = "a fixel" if b < 0 else (parts[b].label or parts[b].name)
        if spd.max() > moving * top:
            d = sign * vt[int(np.argmax(spd))]
            d = d / np.linalg.norm(d)
            down_word = " down" if d @ down > 1e-6 else (" up" if d @ down < -1e-6 else "")
            state, direction = "slides", d
            text = f"{who} slides{down_word} on {other} along {_word(d)}"
        elif opens.all():
            state, direction = "opens", sign * ct.normal
            text = f"{who} lifts off {other}"
        elif opens.any():
            state, direction = "rocks", sign * ct.normal
            text = f"{who} tips on {other} (lifts off at {int(opens.sum())} of {len(opens)} points)"
        else:
            continue
        out.append(ContactState(ci, a, b, state, direction, int(opens.sum()), len(opens), text))
    return out
