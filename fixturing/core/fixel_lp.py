"""The fixel LP and MIP (Wolter & Trinkle, sec. 4 and its 3-D discussion).

One two-parameter fixel per convex candidate region: force ``c >= 0`` at
``r = o + e1 s + e2 t``.  With ``ds = s c`` and ``dt = t c`` the region's
half-planes ``a . (s, t) <= b`` become ``a . (ds, dt) <= b c`` and the moment
``(r - x) x n c`` becomes ``(o - x) x n c + (e1 x n) ds + (e2 x n) dt``:
the whole problem is one LP.  Existing contacts keep their forces as
variables.  The total fixel force is minimised; a small L1 pull of each
fixel towards its region's centre breaks the degeneracy that would put every
fixel on a corner.  Lengths in the LP are divided by the length scale and
forces by the force scale (see :mod:`fixturing.core.wrench`).

Load cases (:func:`load_cases`): ``gravity`` (the seed's method), ``robust``
(disturbance wrenches added to gravity; :func:`lp_sequence` solves them one
after the other, fixels of one case kept for the next, at a small cost), ``immobilise``
(every direction of force and moment: form closure).  Fewest fixels is a
mixed-integer program: over the regions for one load case
(:func:`fewest_single`), over fixed candidate points with binaries shared
by all cases otherwise (:func:`fewest_joint`).

Whether the answer is a fixture is decided elsewhere, independently
(:mod:`fixturing.core.verification`); :mod:`fixturing.core.synthesis`
puts the two together.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from . import budget, lp
from .fixels import Fixel, SynthesisSettings
from .friction import cone_edges
from .model import Assembly, Contact
from .progress import notify
from .warmlp import SharedMatrixLP
from .regions import CandidateSet
from .tolerance import Tolerances
from .wrench import WrenchModel, build_wrench, fixel_column_owner, fixture_wrench, point_columns, scales

@dataclass
class FixelProblem:
    """What every solve of one synthesis shares.

    Attributes
    ----------
    assembly : Assembly
    contacts : list of Contact
        Contacts between parts (not fixels).
    candidates : CandidateSet
    tol : Tolerances
    cases : list of (str, ndarray)
        Load cases: name and scaled external wrench (gravity first when
        the mode has it).
    gravity : ndarray
        The scaled gravity wrench.
    force_scale : float
        Force unit of the LPs (N).
    backend : str or None
    progress : callable or None
        ``progress(stage, detail)`` before each solve
        (:mod:`fixturing.core.progress`).
    contact_wrench : WrenchModel or None
        The frictionless wrench matrix of the contacts alone (final fixels'
        columns are added to it for their forces and the verification).
    """

    assembly: Assembly
    contacts: list[Contact]
    candidates: CandidateSet
    tol: Tolerances
    cases: list
    gravity: np.ndarray
    force_scale: float
    backend: str | None = None
    progress: object = None
    contact_wrench: WrenchModel | None = None
    #: The column generation's report when the gravity LP priced faces
    #: (:mod:`fixturing.core.face_pricing`), else None.
    pricing: object = None


def fixel_problem(assembly: Assembly, contacts: list[Contact], candidates: CandidateSet,
                  tol: Tolerances, settings: SynthesisSettings, backend: str | None = None) -> FixelProblem:
    """The load cases and scales of one synthesis.

    Parameters
    ----------
    assembly, contacts, candidates, tol
        As for :func:`fixturing.core.synthesis.synthesize`.
    settings : SynthesisSettings
        Its mode and disturbance decide the load cases.
    backend : str, optional

    Returns
    -------
    FixelProblem
    """
    L, F = scales(assembly)
    wm0 = build_wrench(assembly, contacts)
    cases = load_cases(assembly, wm0.g, wm0.row_of_part, settings, L, F, wm0.spin_axes,
                       wm0.row_scale, tol=tol)
    return FixelProblem(assembly=assembly, contacts=contacts, candidates=candidates, tol=tol,
                        cases=cases, gravity=wm0.g, force_scale=F, backend=backend,
                        contact_wrench=wm0)


@dataclass
class LPSequence:
    """The fixel LP solved load case by load case.

    Attributes
    ----------
    fixels : list of Fixel
        Fixels of every case solved (forces of the case that added them).
    solves : list of dict
    big_m : float
        Three times the largest fixel force (scaled) seen: a bound for the
        fewest-fixel MIP.
    failed_case : str or None
        The load case no fixel set could hold (the sequence stopped there).
    failed_wrench : ndarray or None
        Its scaled wrench.
    failed_result : lp.LPResult or None
        The LP's outcome for it.
    last_x : ndarray or None
        The last LP's solution (the fewest-fixel heuristic starts from it).
    case_forces : list of ndarray or None
        Frictionless, several cases on one LP: per case, its scaled forces
        on the columns of the contacts and of the fixels so far, in
        :func:`fixturing.core.verification.with_fixels`' order (None when
        they cannot be mapped).  Verification checks them on its own matrix
        before it uses them (:func:`_case_forces`).
    """

    fixels: list[Fixel] = field(default_factory=list)
    solves: list[dict] = field(default_factory=list)
    big_m: float = 0.0
    failed_case: str | None = None
    failed_wrench: np.ndarray | None = None
    failed_result: lp.LPResult | None = None
    last_x: np.ndarray | None = None
    case_forces: list = field(default_factory=list)

    @property
    def failed(self) -> bool:
        """True when a load case could not be held."""
        return self.failed_case is not None


@dataclass
class FewestAnswer:
    """The fewest-fixel MIP's answer.

    Attributes
    ----------
    fixels : list of Fixel or None
        None when the MIP found no solution (``result`` says why).
    mip_gap : float
        Relative gap of ``fixels`` to the best lower bound known.
    solves : list of dict
    result : lp.LPResult
    alternative : list of Fixel or None
        The heuristic's fixels when the MIP found fewer (shown if the MIP's
        answer fails verification).
    alternative_gap : float
        The gap of ``alternative``.
    """

    fixels: list[Fixel] | None
    mip_gap: float
    solves: list[dict]
    result: lp.LPResult
    alternative: list[Fixel] | None = None
    alternative_gap: float = float("nan")


def lp_sequence(problem: FixelProblem, settings: SynthesisSettings, shared: bool = True) -> LPSequence:
    """Solve the fixel LP for every load case in turn, keeping the fixels found.

    With several load cases and ``shared`` (parametric form), all cases
    share one LP whose right-hand side changes (warm-started, see
    :class:`fixturing.core.warmlp.SharedMatrixLP`): a region or sample that
    carries a fixel costs :data:`REUSE_COST` in the later cases, so that
    fixels are shared.  Otherwise each case's LP has the fixels found so far
    as fixed points (costing :data:`KEPT_COST`): the form the joint
    fewest-fixel MIP chooses from.  With several cases (parametric form) and
    ``settings.warm_start`` that is one warm-started LP to which each case's
    new fixels are added as columns (:class:`_KeptCases`); else each case's
    LP is rebuilt.

    Parameters
    ----------
    problem : FixelProblem
    settings : SynthesisSettings
        ``form``, ``tie_break`` and ``warm_start`` are used (``fewest`` is not).
    shared : bool
        Allow the shared LP.

    Returns
    -------
    LPSequence
    """
    seq = LPSequence()
    vertex = settings.form == "vertex"
    lazy = problem.candidates.lazy is not None
    if lazy and (vertex or settings.fewest or len(problem.cases) != 1 or not problem.assembly.frictionless
                 or settings.tie_break < 0):  # the pricing bound needs tie-break costs >= 0
        problem.candidates.build_all()  # only the one-case frictionless LP prices faces
        lazy = False
    one = None
    if shared and not vertex and len(problem.cases) > 1:
        one = _SharedCases(problem, settings)
    elif not vertex and len(problem.cases) > 1 and settings.warm_start:
        one = _KeptCases(problem, settings)
    for k_case, (name, g) in enumerate(problem.cases, 1):
        notify(problem.progress, "synthesis",
               f"load case {k_case} of {len(problem.cases)}" if len(problem.cases) > 1 else name)
        if one is not None:
            prob, base, nr, sbase, ns = one.prob, one.base, one.nr, one.sbase, one.ns
            res = one.solve(-g)
        elif vertex:
            prob = _Problem(problem.assembly, problem.contacts, problem.candidates, seq.fixels,
                            settings.grid_spacing)
            res, owner = _solve_case_vertex(prob, g, problem.backend)
        elif lazy:
            from .face_pricing import solve_by_pricing

            priced = solve_by_pricing(problem, settings, g)
            if priced is not None:
                prob, (res, base, nr, sbase, ns), _ = priced
            else:
                problem.candidates.build_all()
                prob = _Problem(problem.assembly, problem.contacts, problem.candidates, seq.fixels,
                                settings.grid_spacing)
                res, base, nr, sbase, ns = _solve_case(prob, g, settings, False, problem.backend)
                res.size["pricing"] = f"every face built: {problem.pricing.reason}"
        else:
            prob = _Problem(problem.assembly, problem.contacts, problem.candidates, seq.fixels,
                            settings.grid_spacing)
            res, base, nr, sbase, ns = _solve_case(prob, g, settings, False, problem.backend,
                                                   ramp=len(problem.cases) > 1)
            if res.limited and not settings.fewest and _frictionless_fixels_suffice(prob, problem):
                plain_prob, plain = _frictionless_case(problem, settings, seq.fixels, g,
                                                       ramp=len(problem.cases) > 1)
                plain[0].size["method"] = "frictionless fixel LP (the cone LP stopped at its limit)"
                if plain[0].ok:
                    seq.solves.append(_stat(name, res))
                    name = f"{name}-frictionless"
                    prob, (res, base, nr, sbase, ns) = plain_prob, plain
                else:
                    # A restriction of the friction model: its having no
                    # answer proves nothing (friction may be needed), so the
                    # failure stays the cone LP's stop at its limit.
                    seq.solves.append(_stat(f"{name}-frictionless", plain[0]))
        seq.solves.append(_stat(name, res))
        if not res.ok:
            seq.failed_case, seq.failed_wrench, seq.failed_result = name, g, res
            return seq
        seq.last_x = res.x
        if vertex:
            new = _extract_vertex(prob, res.x, owner, problem.tol.fixel_force)
        else:
            smp = res.x[sbase:sbase + ns * prob.edges].reshape(ns, prob.edges).sum(1) if ns else res.x[:0]
            seq.big_m = max(seq.big_m, 3.0 * float(np.max(res.x[base:base + nr], initial=0.0)),
                            3.0 * float(np.max(smp, initial=0.0)))
            new = _extract(prob, res.x, base, nr, sbase, ns, problem.tol.fixel_force, problem.tol)
        if not problem.assembly.frictionless:
            # Friction can hold a load case with no fixel at all: drop the
            # LP's round-off forces.
            floor = problem.tol.friction_round_off * float(np.abs(g).max(initial=0.0)) * prob.F
            new = [f for f in new if f.force > floor]
        added = _merge_new(new, seq.fixels, problem.tol)
        if one is not None and problem.assembly.frictionless:
            seq.case_forces.append(_case_forces(one, res.x, new, added, seq.fixels))
        seq.fixels.extend(added)
        if one is not None and k_case < len(problem.cases):
            one.after(res.x, added, problem.tol.fixel_force)
    return seq


#: Force cost, in later load cases, of a region or sample that already carries
#: a fixel (1 for the others): fixels are shared between load cases.
REUSE_COST = 0.1

#: Force cost, in later load cases, of a fixel kept from an earlier one (1 for
#: a new fixel, 0 for a contact between parts).  It must not be 0: fixels
#: pressing parts against each other (and against other fixels) form loops
#: of forces in equilibrium by themselves, which free columns could carry
#: at any size.  A simplex vertex then holds forces of 1e12 times the
#: weights, balanced only to HiGHS' tolerance on its own copy of the matrix
#: (it drops entries below 1e-9): the case looks held, and the final fixels
#: fail verification.  A cost bounds every such loop.
KEPT_COST = REUSE_COST

#: Relative spread of the region force costs over the region order: a
#: symmetric part leaves ties between equally good regions (a square box
#: resists a spin with either pair of its sides), and the ramp decides them
#: the same way whatever path the solver takes.
TIE_RAMP = 1e-4


class _SplitCases:
    """The shared LP of several load cases, in the split tie-break form on large models.

    From :data:`SPLIT_SIMPLEX_MIN_REGIONS` regions on (frictionless,
    highspy) the cases' one LP is passed to HiGHS in the form of
    :func:`_split_form`, as a one-case LP is (:func:`_split_simplex_pays`):
    the same optimum of each case with four rows fewer per region.  The
    force columns keep their indices; columns added later (kept fixels)
    come after the split's own.  :meth:`solve` maps each answer back to the
    variables of :func:`_case_problem`.
    """

    lp: SharedMatrixLP

    def _shared_lp(self, c, A_eq, A_ub, b_ub, lo, hi, backend, warm: bool, tol: Tolerances | None = None) -> None:
        self.split = _split_simplex_pays(self.prob, self.nr, backend)
        self.n_var = len(c)
        if self.split:
            c, A_eq, A_ub, b_ub, self.d = _split_form(c, A_eq, A_ub, b_ub, self.base, self.nr)
            lo, hi = np.zeros(len(c)), np.full(len(c), np.inf)
        self.n_split = len(c)
        if self.split and tol is not None and REGION_PRICING:
            # Each case on a working set of regions, priced by its duals
            # (the same optimum; core/region_pricing.py).
            from .region_pricing import RegionLayout, RegionWorkingLP

            counts = [len(reg.halfplanes) for reg in self.prob.regions]
            layout = RegionLayout(self.base, self.nr, self.n_var - 2 * self.nr, np.r_[0, np.cumsum(counts)],
                                  [reg.polygon for reg in self.prob.regions],
                                  np.array([reg.part for reg in self.prob.regions]), self.prob.L)
            self.lp = RegionWorkingLP(c, A_eq, A_ub, b_ub, layout, tol, backend)
            return
        # The split (large) LP's warm re-solves without HiGHS' cost
        # perturbation: the tie ramp already spreads the force costs
        # (warmlp.WARM_COST_PERTURBATION); smaller LPs keep their pivot path.
        self.lp = SharedMatrixLP(c, A_eq=A_eq, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
                                 backend=backend, warm=warm, perturb=not self.split)

    def solve(self, b_eq: np.ndarray) -> lp.LPResult:
        """One load case: the shared LP for the right-hand side ``b_eq``, in the unsplit variables."""
        res = self.lp.solve(b_eq)
        if self.split:
            if res.x is not None:
                res.x = np.r_[_split_back(res.x[:self.n_split], self.n_var, self.d, self.nr),
                              res.x[self.n_split:]]
            res.size["method"] = "simplex, split tie-break"
        return res


class _SharedCases(_SplitCases):
    """The one fixel LP of every load case (only its right-hand side changes)."""

    def __init__(self, problem: FixelProblem, settings: SynthesisSettings):
        self.prob = _Problem(problem.assembly, problem.contacts, problem.candidates, [],
                             settings.grid_spacing)
        c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = _case_problem(
            self.prob, problem.gravity, settings, False)
        self.base, self.nr, self.sbase, self.ns = base, nr, sbase, ns
        ke = self.prob.edges
        self.force_cols = np.r_[np.arange(base, base + nr),
                                np.arange(sbase, sbase + ns * ke)].astype(np.int32)
        self.ramp = 1.0 + TIE_RAMP * np.arange(len(self.force_cols)) / max(len(self.force_cols), 1)
        c[self.force_cols] = self.ramp
        self._shared_lp(c, A_eq, A_ub, b_ub, lo, hi, problem.backend, settings.warm_start)

    def after(self, x: np.ndarray, added: list[Fixel], threshold: float) -> None:
        """Lower the cost of the regions and samples that carry a fixel in ``x``.

        ``threshold`` is the relative force below which no fixel is taken
        (``Tolerances.fixel_force``); ``added`` is not used.
        """
        force = x[self.force_cols]
        used = force > threshold * max(float(force.max(initial=0.0)), 1e-300)
        self.lp.set_costs(self.force_cols[used], REUSE_COST * self.ramp[used])


class _KeptCases(_SplitCases):
    """Seed 000's sequence (fixels of one case kept for the next) on one warm-started LP.

    The LP of the first case (no fixel kept) is passed to HiGHS once.  The
    fixels a case adds become columns of the model, fixed points costing
    :data:`KEPT_COST` like the kept fixels of a rebuilt case LP
    (:func:`_case_problem`), and the next case changes only the right-hand
    side: the same LPs as rebuilding each case, with the columns in another
    order, solved from the previous basis.
    """

    def __init__(self, problem: FixelProblem, settings: SynthesisSettings):
        self.problem = problem
        self.prob = _Problem(problem.assembly, problem.contacts, problem.candidates, [],
                             settings.grid_spacing)
        c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = _case_problem(
            self.prob, problem.gravity, settings, False, ramp=True)
        self.base, self.nr, self.sbase, self.ns = base, nr, sbase, ns
        self.n_force = nr + ns * self.prob.edges
        self.n_kept = 0
        self._no_contacts: WrenchModel | None = None
        self._local: dict | None = None  # candidate region index -> its column offset
        self._shared_lp(c, A_eq, A_ub, b_ub, lo, hi, problem.backend, True, problem.tol)

    def after(self, x: np.ndarray, added: list[Fixel], threshold: float) -> None:
        """Add the columns of the fixels ``added`` (``x`` and ``threshold`` are not used)."""
        if not added:
            return
        asm = self.problem.assembly
        if asm.frictionless:
            # All new columns in one vectorised pass (entry for entry
            # fixture_wrench's), on the contact-free matrix built once.
            from .verification import with_fixels

            if self._no_contacts is None:
                self._no_contacts = build_wrench(asm, [])
            wm = with_fixels(asm, self._no_contacts, [], added)
        else:
            wm = fixture_wrench(asm, [], added)
        k = wm.n_columns
        first = len(self.lp.c)
        self.lp.add_columns(wm.W, KEPT_COST * _cost_ramp(self.n_kept, k, self.n_force))
        self.n_kept += k
        if self.split and asm.frictionless and k == len(added):
            self._kept_into_basis(added, first)

    def _kept_into_basis(self, added: list[Fixel], first: int) -> None:
        """Start the next case with each new kept fixel basic in place of its region's force.

        A fixel's column is its region's force column plus the moments of
        ``(ds, dt)`` at its point (on the equality rows), at a tenth of the
        cost: from the previous basis HiGHS would first pivot each one in
        (a dual phase 1 of about one pivot per fixel).  Exchanging them in
        the basis before the solve (:meth:`SharedMatrixLP.swap_into_basis`)
        saves those pivots; the LP and its optimal value are the same.
        Split form only (large models; the smaller ones keep their pivot
        path and answers): on the 1000-box toppling tower, robust, 81 092
        instead of 97 516 simplex iterations, every case's optimum the same
        to 1.3e-10.
        """
        if self._local is None:
            self._local = {rid: j for j, rid in enumerate(self.prob.region_ids)}
        pairs = [(self.base + self._local[f.region], first + j) for j, f in enumerate(added)
                 if f.region in self._local]
        if pairs:
            leaving, entering = np.array(pairs, dtype=int).T
            self.lp.swap_into_basis(leaving, entering)


def fewest_single(problem: FixelProblem, settings: SynthesisSettings, big_m: float,
                  x_lp: np.ndarray | None = None) -> FewestAnswer:
    """Fewest fixels over the candidate regions for the one load case.

    The plain LP's support, improved by re-weighted rounding and greedy
    dropping, starts a MIP with per-region force bounds and a cut for every
    part that needs a fixel of its own (:mod:`fixturing.core.fewest`).  The
    MIP gets ``settings.time_limit`` or what is left of the run's deadline
    (:func:`fixturing.core.budget.run_deadline`), whichever is shorter, less
    a reserve for the verification.

    Parameters
    ----------
    problem : FixelProblem
        With exactly one load case.
    settings : SynthesisSettings
        ``time_limit`` and ``tie_break`` are used.
    big_m : float
        A bound on any fixel force (scaled), e.g. from the plain LP; no
        region's bound exceeds it (or ``20 * |g|_1`` if larger).
    x_lp : ndarray, optional
        The plain LP's solution in the parametric form
        (:attr:`LPSequence.last_x`); solved here when not given.

    Returns
    -------
    FewestAnswer
    """
    import time

    from . import budget, fewest

    notify(problem.progress, "synthesis", "fewest fixels")
    t0 = time.perf_counter()
    (name, g), = problem.cases
    prob = _Problem(problem.assembly, problem.contacts, problem.candidates, [], settings.grid_spacing)
    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = _case_problem(prob, g, settings, False)
    if x_lp is not None and len(x_lp) == len(c):
        start = lp.LPResult(status=lp.OPTIMAL, solver="given", x=np.asarray(x_lp, float),
                            objective=float(c @ x_lp))
        solves = []
    else:
        start = lp.solve(c, A_eq=A_eq, b_eq=-g, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
                         backend=problem.backend)
        solves = [_stat(f"{name} (fewest: LP start)", start)]
    if not start.ok:
        return FewestAnswer(fixels=None, mip_gap=float("nan"), solves=solves, result=start)
    model = fewest.unit_model(prob, c, A_eq, A_ub, b_ub, lo, hi, g, base, nr, sbase, ns)
    left = budget.remaining()
    own_end = t0 + settings.time_limit
    end = own_end if left is None else min(own_end, time.perf_counter() + left)
    # What extracting the fixels and their force LP will need (the caller
    # keeps its own reserve for the verification).
    reserve = min(max(0.2, 1.0 * start.seconds), settings.time_limit / 4.0)
    t_h = time.perf_counter()
    # The heuristic gets at most half of what is left; the MIP the rest.
    h_end = time.perf_counter() + 0.5 * max(end - reserve - time.perf_counter(), 0.0)
    heur = fewest.heuristic(model, start.x, problem.tol.fixel_force, problem.backend, h_end,
                            check=lambda x: _no_mechanism(problem, prob, x, base, nr, sbase, ns))
    needy = fewest.needy_parts(model, prob.wm.row_of_part, problem.backend, end - reserve)
    loads = fewest.carried_loads(problem.assembly, problem.contacts, g, prob.wm.row_of_part)
    one_m = max(20.0 * max(float(np.abs(g).sum()), 1.0), big_m)
    bounds = fewest.unit_bounds(model, loads, heur, one_m)
    solves.append({"lp": f"{name} (fewest: rounding and greedy)", "status": lp.OPTIMAL,
                   "solver": lp.resolve_backend(problem.backend), "seconds": time.perf_counter() - t_h,
                   "iterations": 0, "mip_gap": 0.0, "variables": len(c), "rows": A_eq.shape[0] + A_ub.shape[0],
                   "nonzeros": int(A_eq.nnz + A_ub.nnz), "integers": 0,
                   "steps": " -> ".join(f"{k} {n}" for k, n in heur.history)})
    n_cols = sbase + ns * prob.edges
    tie_cols = np.arange(n_cols, n_cols + 2 * nr)
    limit = end - reserve - time.perf_counter()

    def fixels_of(x):
        return _merge_new(_extract(prob, x, base, nr, sbase, ns, problem.tol.fixel_force, problem.tol), [],
                          problem.tol)

    h_fixels = fixels_of(heur.x)
    h_obj = heur.objective
    cut_sets, cut_stats = fewest.part_cut_sets(model, needy), {}
    if limit > budget.MIN_SOLVE_SECONDS and model.vertex_cols is not None:
        # Cover cuts from motions verification rejects: at most a share of the MIP's time.
        from .motion_cuts import MotionSeparator

        t_c = time.perf_counter()
        gv = np.asarray(problem.assembly.gravity, float)
        sep = MotionSeparator(model, prob.wm, gv, problem.tol, problem.backend)
        cut_sets, cut_stats = fewest.motion_cut_pool(model, sep, heur, bounds, cut_sets, tie_cols,
                                                     t_c + fewest.CUT_SHARE * limit, problem.backend,
                                                     closure=fewest.resting_closure(
                                                         problem.assembly, problem.contacts,
                                                         prob.wm.row_of_part))
        cut_stats["cut_seconds"] = time.perf_counter() - t_c
        limit = end - reserve - time.perf_counter()
    if limit > budget.MIN_SOLVE_SECONDS:
        out = fewest.solve_fewest(model, heur, bounds, needy, tie_cols, limit, problem.backend,
                                  cut_sets=cut_sets, lower=cut_stats.get("relaxation_bound"))
        solves.append({**_stat(name, out.result), **out.stats, **cut_stats})
        lower, res = out.lower, out.result
        mip_fixels = None if out.x is None else fixels_of(out.x)
        mip_gap = out.gap(fewest.mip_objective(model, out.x, out.units)) if out.x is not None else 0.0
    else:
        # No time left for the MIP: the heuristic's answer, the cuts' bound.
        lower, res, mip_fixels, mip_gap = float(len(needy)), start, None, 0.0
    h_gap = float(min(1.0, max(0.0, (h_obj - lower) / h_obj))) if h_obj > 0 else 0.0
    if mip_fixels is None:
        return FewestAnswer(fixels=h_fixels, mip_gap=h_gap, solves=solves, result=res)
    return FewestAnswer(fixels=mip_fixels, mip_gap=mip_gap, solves=solves, result=res,
                        alternative=h_fixels, alternative_gap=h_gap)


def _no_mechanism(problem: FixelProblem, prob: _Problem, x: np.ndarray, base, nr, sbase, ns) -> bool:
    """True when the fixels of ``x`` leave no non-level zero-work motion (as verification asks)."""
    from .stability import nonlevel_zero_work

    fixels = _merge_new(_extract(prob, x, base, nr, sbase, ns, problem.tol.fixel_force, problem.tol), [],
                        problem.tol)
    wm = fixture_wrench(problem.assembly, problem.contacts, fixels)
    g = np.asarray(problem.assembly.gravity, float)
    down = g / (np.linalg.norm(g) or 1.0)
    return not nonlevel_zero_work(wm, down, problem.backend, tol=problem.tol)


def fewest_joint(problem: FixelProblem, settings: SynthesisSettings, lp_fixels: list[Fixel],
                 big_m: float) -> FewestAnswer:
    """Fewest fixels holding every load case at once.

    Over fixed candidate points with binaries shared by all cases: the LP
    sequence's fixels are among the points, so the count can only go down.

    Parameters
    ----------
    problem : FixelProblem
    settings : SynthesisSettings
    lp_fixels : list of Fixel
        The LP sequence's fixels (copied, never changed).
    big_m : float
        A bound on any fixel force (scaled).

    Returns
    -------
    FewestAnswer
    """
    notify(problem.progress, "synthesis", "fewest fixels, all load cases")
    points = _joint_points(problem.candidates, [replace(f) for f in lp_fixels], problem.tol)
    chosen, gap, stat, res = _joint_mip(problem.assembly, problem.contacts, points, problem.cases,
                                        settings, problem.backend, big_m, n_start=len(lp_fixels))
    return FewestAnswer(fixels=chosen, mip_gap=gap, solves=[stat], result=res)


def gravity_forces(problem: FixelProblem, fixels: list[Fixel], solves: list,
                   out: dict | None = None) -> list[Fixel]:
    """Set each fixel's force (N) in the gravity case with the final fixel set.

    Parameters
    ----------
    problem : FixelProblem
    fixels : list of Fixel
        Changed in place.
    solves : list of dict
        The LP's statistics are appended.
    out : dict, optional
        Frictionless: gets ``"wrench"``, the matrix
        ``verification.with_fixels(...)`` of the contacts and these fixels
        with their ``verification.fixel_key``, and ``"x"``, the LP's scaled forces on its columns (contacts, then
        fixels), when it solved.

    Returns
    -------
    list of Fixel
        ``fixels``.
    """
    return _gravity_forces(problem.assembly, problem.contacts, fixels, problem.gravity,
                           problem.backend, solves, problem.contact_wrench, out)


def unheld_parts(problem: FixelProblem, g: np.ndarray, settings: SynthesisSettings,
                 kept: list[Fixel]) -> list[int]:
    """Parts that cannot be held in load case ``g`` even when every other part is held rigidly.

    Parameters
    ----------
    problem : FixelProblem
    g : ndarray
        The scaled wrench of the load case.
    settings : SynthesisSettings
        Its mode is used.
    kept : list of Fixel
        Fixels found so far.

    Returns
    -------
    list of int
    """
    return _unheld_parts(problem.assembly, problem.contacts, problem.candidates, g, settings,
                         problem.backend, kept)


# --------------------------------------------------------------------------- formulation


def load_cases(assembly: Assembly, wm_g: np.ndarray, row_of: dict, settings: SynthesisSettings,
               L: float, F: float, spin_axes: dict | None = None,
               row_scale: np.ndarray | None = None, tol: Tolerances | None = None):
    """Scaled external wrenches ``g`` the fixture must hold, one per case.

    The first case is gravity.  Robust mode adds, for every part at once,
    a force of ``disturbance * weight`` along +-X, +-Y, +-Z and a moment of
    ``disturbance * weight * size / 2`` about +-X, +-Y, +-Z.  Immobilise
    mode asks for each of the twelve unit wrenches alone (form closure).
    ``loads`` mode asks for gravity plus each of the user's loads in turn;
    a ``margin`` adds gravity with the weights moved across it
    (:func:`fixturing.core.loads.margin_cases`).
    """
    cases = [("gravity", wm_g)] if settings.mode != "immobilise" else []
    if settings.margin > 0 or settings.mode == "loads":
        from .loads import load_wrench, margin_cases

        cases += margin_cases(assembly, wm_g, row_of, L, F, row_scale, settings.margin)
        if settings.mode == "loads":
            for k, load in enumerate(settings.loads, 1):
                w = load_wrench(assembly, row_of, L, F, row_scale, load, len(wm_g))
                cases.append((load.name or f"load {k}", wm_g + w))
            return cases
    if settings.mode == "gravity":
        return cases
    gnorm = float(np.linalg.norm(assembly.gravity)) or 1.0
    for k in range(6):
        for sign in (1.0, -1.0):
            d = np.zeros_like(wm_g)
            for p, r0 in row_of.items():
                part = assembly.parts[p]
                w = part.mass * gnorm / F
                if settings.mode == "robust":
                    mag = settings.disturbance * w * (1.0 if k < 3 else 0.5 * part.size / L)
                else:
                    mag = 1.0
                d[r0 + k] = sign * mag
            for p, axes in (spin_axes or {}).items():
                # A body of revolution (or a ball) needs no, and gets no, hold
                # about its symmetry axes.
                r0 = row_of[p] + 3
                for axis in axes:
                    d[r0:r0 + 3] -= (d[r0:r0 + 3] @ axis) * axis
            if not np.any(np.abs(d) > (tol or Tolerances()).load_zero):
                continue
            name = ("F" if k < 3 else "M") + "XYZ"[k % 3] + ("+" if sign > 0 else "-")
            base = wm_g if settings.mode == "robust" else np.zeros_like(wm_g)
            cases.append((name, base + d * (row_scale if row_scale is not None else 1.0)))
    return cases


class _Problem:
    """The fixel LP's columns for one load case."""

    def __init__(self, assembly, contacts, cand: CandidateSet, kept: list[Fixel],
                 grid_spacing: float = 0.0):
        self.assembly = assembly
        self.wm = fixture_wrench(assembly, contacts, kept)
        #: Columns of the kept fixels among the first ``wm.n_columns`` (they
        #: cost :data:`KEPT_COST`, the contacts nothing).
        self.kept_cols = np.flatnonzero(fixel_column_owner(self.wm, len(contacts)) >= 0)
        self.L, self.F = self.wm.length_scale, self.wm.force_scale
        self.cand = cand
        #: Fixel friction: every candidate is a fixed point with its own cone
        #: (``edges`` columns per sample); without, the regions' two-parameter fixels.
        self.mu = assembly.friction.fixel_mu
        self.edges = assembly.friction.edges if self.mu > 0 else 1
        if self.mu > 0:
            self.region_ids, self.regions = [], []
            self.samples = [g for g in grid_points(cand, grid_spacing) if g.part in self.wm.row_of_part]
        else:
            self.region_ids = [k for k, r in enumerate(cand.regions) if r.part in self.wm.row_of_part]
            self.regions = [cand.regions[k] for k in self.region_ids]
            self.samples = [s for s in cand.samples if s.part in self.wm.row_of_part]

    def sample_columns(self, smp) -> np.ndarray:
        """The (6, edges) unscaled columns of a candidate point (its cone's edges)."""
        com = self.assembly.parts[smp.part].com
        if self.mu <= 0:
            return point_columns(smp.point[None], smp.normal, com, self.L)
        E = cone_edges(smp.normal, self.mu, self.edges, self.assembly.friction.inscribed,
                       first=self.assembly.gravity)
        torque = np.cross(smp.point - com, E) / self.L
        return np.vstack((E.T, torque.T))

    def blocks(self):
        """Equality matrix columns: [existing+kept | region c | ds | dt | samples]."""
        nr = len(self.regions)
        n_rows = len(self.wm.g)
        rows, cols, vals = [], [], []

        def put(r0, col, vec):
            nz = np.nonzero(vec)[0]
            rows.extend(r0 + nz); cols.extend([col] * len(nz)); vals.extend(vec[nz])

        base = self.wm.n_columns
        if nr:
            # All regions at once (the same arithmetic as point_columns, row by row).
            r0 = np.array([self.wm.row_of_part[reg.part] for reg in self.regions])
            com = np.array([self.assembly.parts[reg.part].com for reg in self.regions], dtype=float)
            n = np.array([reg.normal for reg in self.regions], dtype=float)
            origin = np.array([reg.origin for reg in self.regions], dtype=float)
            e1 = np.array([reg.e1 for reg in self.regions], dtype=float)
            e2 = np.array([reg.e2 for reg in self.regions], dtype=float)
            k = np.arange(nr)
            for off, col, block in ((0, base + k, np.hstack([n, np.cross(origin - com, n) / self.L])),
                                    (3, base + nr + k, np.cross(e1, n)),
                                    (3, base + 2 * nr + k, np.cross(e2, n))):
                i, j = np.nonzero(block)
                rows.extend(r0[i] + off + j); cols.extend(col[i]); vals.extend(block[i, j])
        sbase = base + 3 * nr
        ke = self.edges
        for k, smp in enumerate(self.samples):
            r0 = self.wm.row_of_part[smp.part]
            block = self.sample_columns(smp)
            for e in range(ke):
                put(r0, sbase + k * ke + e, block[:, e])
        n_cols = sbase + len(self.samples) * ke
        if self.wm.row_scale is not None:
            vals = np.asarray(vals, dtype=float) * self.wm.row_scale[np.asarray(rows, dtype=int)]
        A_new = sp.csc_matrix((vals, (rows, cols)), shape=(n_rows, n_cols))
        W_old = sp.hstack([self.wm.W, sp.csc_matrix((n_rows, n_cols - base))], format="csc")
        return (W_old + A_new).tocsc(), base, nr, sbase, n_cols

    def region_rows(self, base, nr):
        """Half-plane rows a.(ds, dt) - b c <= 0 (lengths scaled by L)."""
        if not nr:
            return np.zeros(0, int), np.zeros(0, int), np.zeros(0), 0
        H = np.vstack([reg.halfplanes for reg in self.regions])
        k = np.repeat(np.arange(nr), [len(reg.halfplanes) for reg in self.regions])
        r = np.arange(len(H))
        rows = np.concatenate([r, r, r])
        cols = np.concatenate([base + nr + k, base + 2 * nr + k, base + k])
        vals = np.concatenate([H[:, 0], H[:, 1], -H[:, 2] / self.L])
        return rows, cols, vals, len(H)


def _solve_case(prob: _Problem, g: np.ndarray, settings: SynthesisSettings, fewest: bool, backend,
                big_m: float = 0.0, ramp: bool = False):
    """Build and solve the fixel LP (or MIP) for one external wrench."""
    c, A_eq, A_ub, b_ub, lo, hi, integrality, base, nr, sbase, ns = _case_problem(
        prob, g, settings, fewest, big_m, ramp)
    interior = not fewest and _cone_lp_is_large(prob, backend)
    if interior:
        res = _solve_split(c, A_eq, g, A_ub, b_ub, base, nr, backend)
        if res.ok or res.limited or res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
            return res, base, nr, sbase, ns
    elif not fewest and _split_simplex_pays(prob, nr, backend):
        res = _solve_split(c, A_eq, g, A_ub, b_ub, base, nr, backend, interior=False)
        if res.ok or res.limited or res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
            return res, base, nr, sbase, ns
    res = lp.solve(
        c, A_eq=A_eq, b_eq=-g, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi,
        integrality=integrality, time_limit=settings.time_limit if fewest else None,
        backend=backend,
    )
    return res, base, nr, sbase, ns


def _solve_split(c, A_eq, g, A_ub, b_ub, base: int, nr: int, backend,
                 interior: bool = True) -> lp.LPResult:
    """The fixel LP of one case with the tie-break split, by interior point and crossover.

    The tie-break variables ``u >= |ds|``, ``w >= |dt|`` of
    :func:`_case_problem` (four rows and two columns per region) are
    replaced by ``ds = p - m``, ``dt = p' - m'`` with ``p, m, p', m' >= 0``
    costing the tie-break each: the same optimal value and the same optimal
    forces and points (at an optimum ``p m = 0`` when the tie-break is
    positive).  Without those rows the interior-point method's normal
    equations are about half the size: on a 100-box toppling tower with
    friction the solve took 19 s instead of 31 s, the same objective and
    regions.  The answer is mapped back to the variables of
    :func:`_case_problem` (``u = |ds|``, ``w = |dt|``); the solve record
    says ``method: "interior point, crossover, split tie-break"``.  With
    ``interior=False`` the split LP is solved by HiGHS' default (dual)
    simplex instead, and the record says ``"simplex, split tie-break"``
    (see :func:`_split_simplex_pays`).
    """
    n_var = len(c)
    c2, Ae2, Au2, bu2, d = _split_form(c, A_eq, A_ub, b_ub, base, nr)
    # The limit derived from the unsplit LP's size (the split one has fewer
    # non-zeros, so its own derived limit would be shorter than the simplex
    # path's); --time-limit and the run's deadline still apply.
    own = None if budget.current().solve else budget.derived_seconds(
        n_var, int(sp.csr_matrix(A_eq).nnz + sp.csr_matrix(A_ub).nnz))
    res = lp.solve(c2, A_eq=Ae2, b_eq=-g, A_ub=Au2, b_ub=bu2,
                   backend=backend, interior=interior, crossover=interior, time_limit=own)
    if res.x is not None:
        res.x = _split_back(res.x, n_var, d, nr)
    n_h = Au2.shape[0]
    res.size.update({"variables": n_var, "rows": int(A_eq.shape[0] + A_ub.shape[0]),
                     "split_variables": len(c2), "split_rows": int(A_eq.shape[0] + n_h),
                     "method": ("interior point, crossover, split tie-break" if interior
                                else "simplex, split tie-break")})
    return res


def _split_form(c, A_eq, A_ub, b_ub, base: int, nr: int):
    """The split tie-break form of :func:`_case_problem`'s LP (see :func:`_solve_split`).

    Returns ``c2, A_eq2, A_ub2, b_ub2, d``: its costs and rows, and ``d``
    the columns of ``ds, dt`` (whose negative parts are the last ``2 nr``
    columns).
    """
    n_var = len(c)
    n_cols = n_var - 2 * nr
    n_h = A_ub.shape[0] - 4 * nr
    d = np.arange(base + nr, base + 3 * nr)
    Ae = A_eq.tocsc()[:, :n_cols]
    Au = A_ub.tocsr()[:n_h].tocsc()[:, :n_cols]
    tie = c[n_cols:n_cols + 2 * nr]  # u_k, w_k interleaved
    c2 = np.r_[c[:n_cols], np.zeros(2 * nr)]
    c2[d[:nr]] = c2[n_cols + np.arange(nr)] = tie[0::2]
    c2[d[nr:]] = c2[n_cols + nr + np.arange(nr)] = tie[1::2]
    return (c2, sp.hstack([Ae, -Ae[:, d]], format="csc"), sp.hstack([Au, -Au[:, d]], format="csc"),
            b_ub[:n_h], d)


def _split_back(x2: np.ndarray, n_var: int, d: np.ndarray, nr: int) -> np.ndarray:
    """A split-form point mapped to :func:`_case_problem`'s variables (``u = |ds|``, ``w = |dt|``)."""
    n_cols = n_var - 2 * nr
    x = np.zeros(n_var)
    x[:n_cols] = x2[:n_cols]
    x[d] -= x2[n_cols:n_cols + 2 * nr]
    x[n_cols:] = np.abs(np.column_stack((x[d[:nr]], x[d[nr:]]))).ravel()
    return x


def _frictionless_fixels_suffice(prob: _Problem, problem: FixelProblem) -> bool:
    """True when the frictionless fixel LP's answer is a fixture of this friction model.

    With frictionless fixels and the parts' cones (large models only, where
    the cone LP is solved by interior point), every equilibrium of the
    frictionless model is one of the friction model: each cone contains its
    normal.  So when the cone LP stops at its limit the frictionless LP's
    fixels hold the assembly too (not with the fewest force friction
    allows); verification checks them with the cones.
    """
    return (_cone_lp_is_large(prob, problem.backend) and problem.assembly.friction.fixel_mu == 0.0)


def _frictionless_case(problem: FixelProblem, settings: SynthesisSettings, kept: list[Fixel],
                       g: np.ndarray, *, ramp: bool = False):
    """The fixel LP of one case with every contact frictionless: the problem and its answer.

    ``ramp`` as for the cone LP it stands in for (several load cases).
    """
    parts = [replace(q, friction=None) for q in problem.assembly.parts]
    plain = Assembly(parts, problem.assembly.gravity, replace(problem.assembly.friction, mu=0.0))
    prob = _Problem(plain, problem.contacts, problem.candidates, kept, settings.grid_spacing)
    return prob, _solve_case(prob, g, settings, False, problem.backend, ramp=ramp)


#: Fewest candidate regions for which a frictionless one-case fixel LP is
#: solved in the split form by the simplex (:func:`_split_simplex_pays`).
#: Smaller LPs (the tests, the demo, towers of up to about 100 boxes) keep
#: the form with the ``|ds| <= u`` rows and their answers bit for bit.
SPLIT_SIMPLEX_MIN_REGIONS = 2500

#: Solve the robust cases' split-form LP (kept fixels, from
#: :data:`SPLIT_SIMPLEX_MIN_REGIONS` regions) on a working set of regions
#: priced by each case's duals (:mod:`fixturing.core.region_pricing`).
REGION_PRICING = True


def _split_simplex_pays(prob: _Problem, nr: int, backend) -> bool:
    """True when a frictionless fixel LP is large enough to be solved in the split form.

    The split form (:func:`_solve_split`) has the same optimal value, forces
    and points, and four rows fewer per region.  Without the ``|ds| <= u``
    rows HiGHS' dual simplex needs far fewer iterations: on the 300-box
    toppling tower (5840 regions) 2 705 instead of 19 301, 1.2 instead of
    16.0 CPU s, the same objective to 1e-10 relative.  The simplex path
    (vertex) may end at another optimal vertex than the unsplit LP on a
    degenerate problem, so it is used only from
    :data:`SPLIT_SIMPLEX_MIN_REGIONS` regions on.
    """
    return (not prob.wm.frictional and nr >= SPLIT_SIMPLEX_MIN_REGIONS
            and lp.resolve_backend(backend) == "highspy")


def _cone_lp_is_large(prob: _Problem, backend) -> bool:
    """True when the fixel LP has more friction-cone columns than the simplex handles well.

    On friction cones the LP is highly degenerate: on a 300-box toppling
    tower HiGHS' dual simplex did not finish in 150 s where its
    interior-point method (with crossover, so the answer is still a vertex
    and loads few regions) took 80-110 s, and the frictionless LP 34 s.
    Small models (at most ``QP_MAX_POINTS`` cone columns, the demo and the
    tests) keep the simplex and their answers.
    """
    from .stability import QP_MAX_POINTS

    return (prob.wm.frictional and prob.wm.n_columns > QP_MAX_POINTS
            and lp.resolve_backend(backend) == "highspy")


def _case_problem(prob: _Problem, g: np.ndarray, settings: SynthesisSettings, fewest: bool,
                  big_m: float = 0.0, ramp: bool = False):
    """The fixel LP (or MIP) of one external wrench ``g``: all but its right-hand side ``-g``.

    ``g`` enters only the big-M of the fewest-fixel form.  ``ramp`` spreads
    the force costs by :data:`TIE_RAMP` (:func:`_cost_ramp`).
    """
    A_eq, base, nr, sbase, n_cols = prob.blocks()
    ns = len(prob.samples)
    ke = prob.edges
    n_fix = nr + ns
    # Tie-break variables u >= |ds|, w >= |dt| (two per region).
    n_u = 2 * nr
    n_z = n_fix if fewest else 0
    n_var = n_cols + n_u + n_z
    rr, cc, vv, n_h = prob.region_rows(base, nr)
    rows, cols, vals = [rr], [cc], [vv]
    r = n_h
    # |ds| <= u and |dt| <= w: four rows per region, +-d - u <= 0.
    k = np.arange(nr)
    for j, off in enumerate((nr, 2 * nr)):
        u = n_cols + 2 * k + j
        for sgn in (1.0, -1.0):
            idx = r + np.arange(nr)
            rows += [idx, idx]; cols += [base + off + k, u]
            vals += [np.full(nr, sgn), np.full(nr, -1.0)]
            r += nr
    M = 0.0
    if fewest:
        M = max(20.0 * max(float(np.abs(g).sum()), 1.0), big_m)
        idx = r + np.arange(n_fix)
        # region force c_k (or a sample's total normal force) <= M z_k
        fix_rows = np.r_[r + np.arange(nr), np.repeat(r + nr + np.arange(ns), ke)]
        fix_cols = np.r_[np.arange(base, base + nr), np.arange(sbase, sbase + ns * ke)]
        rows += [fix_rows, idx]; cols += [fix_cols, n_cols + n_u + np.arange(n_fix)]
        vals += [np.ones(len(fix_cols)), np.full(n_fix, -M)]
        r += n_fix
    A_ub = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(r, n_var))
    A_eq = sp.hstack([A_eq, sp.csc_matrix((A_eq.shape[0], n_u + n_z))], format="csc")
    c = np.zeros(n_var)
    lo = np.zeros(n_var)
    hi = np.full(n_var, np.inf)
    lo[base + nr:base + 3 * nr] = -np.inf  # ds, dt are free (bounded by half-planes)
    if fewest:
        c[n_cols + n_u:] = 1.0
        hi[n_cols + n_u:] = 1.0
        c[base:base + nr] = 1e-3
        c[sbase:sbase + ns * ke] = 1e-3
    else:
        c[base:base + nr] = 1.0
        c[sbase:sbase + ns * ke] = 1.0
    c[prob.kept_cols] = KEPT_COST
    if ramp and not fewest:
        force = np.r_[np.arange(base, base + nr), np.arange(sbase, sbase + ns * ke)]
        c[force] *= _cost_ramp(0, len(force), len(force))
        c[prob.kept_cols] *= _cost_ramp(0, len(prob.kept_cols), len(force))
    c[n_cols:n_cols + n_u] = settings.tie_break
    integrality = None
    if fewest:
        integrality = np.zeros(n_var, dtype=int)
        integrality[n_cols + n_u:] = 1
    return c, A_eq, A_ub, np.zeros(r), lo, hi, integrality, base, nr, sbase, ns


def _cost_ramp(first: int, count: int, n_force: int) -> np.ndarray:
    """Cost factors ``1 + TIE_RAMP * j / n_force`` for the columns ``j = first .. first + count - 1``.

    The candidate force columns get ``j`` in their order, the kept fixels'
    columns in the order they were kept: a case's LP ranks equally good
    columns the same way whether it is rebuilt or warm-started.
    """
    return 1.0 + TIE_RAMP * np.arange(first, first + count) / max(n_force, 1)


def _solve_case_vertex(prob: _Problem, g: np.ndarray, backend):
    """The vertex form: forces on every corner of every region (no tie-break)."""
    n_rows = len(prob.wm.g)
    cols = [prob.wm.W]
    owner = []
    for k, reg in enumerate(prob.regions):
        r0 = prob.wm.row_of_part[reg.part]
        pts = np.array([reg.point(*st) for st in reg.polygon])
        block = point_columns(pts, reg.normal, prob.assembly.parts[reg.part].com, prob.L)
        full = sp.lil_matrix((n_rows, len(pts)))
        full[r0:r0 + 6, :] = block * prob.wm.row_scale[r0:r0 + 6, None]
        cols.append(full.tocsc())
        owner.extend([k] * len(pts))
    for j, smp in enumerate(prob.samples):
        r0 = prob.wm.row_of_part[smp.part]
        block = prob.sample_columns(smp)
        full = sp.lil_matrix((n_rows, block.shape[1]))
        full[r0:r0 + 6, :] = block * prob.wm.row_scale[r0:r0 + 6, None]
        cols.append(full.tocsc())
        owner.extend([-1 - j] * block.shape[1])
    A = sp.hstack(cols, format="csc")
    c = np.r_[np.zeros(prob.wm.n_columns), np.ones(len(owner))]
    c[prob.kept_cols] = KEPT_COST
    res = lp.solve(c, A_eq=A, b_eq=-g, backend=backend)
    return res, np.array(owner, dtype=int)


def _extract_vertex(prob: _Problem, x: np.ndarray, owner: np.ndarray, threshold: float) -> list[Fixel]:
    lam = x[prob.wm.n_columns:]
    out = []
    cmax = max(float(lam.max(initial=0.0)), 1e-300)
    for k, reg in enumerate(prob.regions):
        w = lam[owner == k]
        ck = float(w.sum())
        if ck <= threshold * cmax:
            continue
        st = (w @ reg.polygon) / ck
        out.append(Fixel(reg.part, reg.face, reg.point(*st), reg.normal.copy(), ck * prob.F,
                         prob.region_ids[k], st))
    for j, smp in enumerate(prob.samples):
        ck = float(lam[owner == -1 - j].sum())
        if ck > threshold * cmax:
            out.append(Fixel(smp.part, smp.face, smp.point.copy(), smp.normal.copy(), ck * prob.F,
                             getattr(smp, "region", -1), getattr(smp, "st", np.full(2, np.nan)).copy()))
    return out


def _extract(prob: _Problem, x: np.ndarray, base, nr, sbase, ns, threshold: float,
             tol: Tolerances | None = None) -> list[Fixel]:
    """The fixels of a parametric LP (or MIP) solution ``x``.

    A region's fixel is at ``(ds, dt) / c``.  The solver meets the
    half-plane rows ``a . (ds, dt) <= b c`` only to its feasibility
    tolerance, which the division by a small force ``c`` magnifies: on a
    disc's 100 mm face a fixel of 6e-5 of the largest force came out
    0.05 mm outside its region, 500 times verification's slack.  A point
    outside by more than half of that slack (``tol.region_slack``) is moved
    to the nearest point of the region's polygon; its moment about any
    point changes by ``c`` times that distance, which is of the order of
    the solver's own tolerance on those rows.  Points within it are kept
    as they are.
    """
    out = []
    ke = prob.edges
    slack = 0.5 * (tol or Tolerances()).region_slack
    smp_force = x[sbase:sbase + ns * ke].reshape(ns, ke).sum(1) if ns else np.zeros(0)
    cmax = max(float(np.max(x[base:base + nr], initial=0)), float(np.max(smp_force, initial=0)), 1e-300)
    # Only the regions that carry a fixel are visited (the others: ck <= threshold * cmax).
    loaded = np.flatnonzero(~(x[base:base + nr] <= threshold * cmax))
    c_all = x[base + loaded]
    s_all = x[base + nr + loaded] / c_all * prob.L
    t_all = x[base + 2 * nr + loaded] / c_all * prob.L
    inside = _in_regions(prob, loaded, s_all, t_all, slack)
    for k, ck, s, t, ok in zip(loaded, c_all, s_all, t_all, inside):
        reg = prob.regions[k]
        if not ok:
            s, t = _nearest_in_polygon(reg.polygon, s, t)
        ci = prob.region_ids[k]
        out.append(Fixel(reg.part, reg.face, reg.point(s, t), reg.normal.copy(), ck * prob.F, ci, np.array([s, t])))
    for k, smp in enumerate(prob.samples):
        ck = smp_force[k]
        if ck <= threshold * cmax:
            continue
        out.append(Fixel(smp.part, smp.face, smp.point.copy(), smp.normal.copy(), ck * prob.F,
                         getattr(smp, "region", -1), getattr(smp, "st", np.full(2, np.nan)).copy()))
    return out


def _in_regions(prob: _Problem, ks: np.ndarray, s: np.ndarray, t: np.ndarray, slack: float) -> np.ndarray:
    """``Region.contains(s[j], t[j], slack * max(size, 1))`` for each region ``ks[j]``, in one pass.

    The same arithmetic, element for element, as the per-region test.
    """
    if not len(ks):
        return np.zeros(0, dtype=bool)
    regs = [prob.regions[k] for k in ks]
    counts = np.array([len(r.halfplanes) for r in regs])
    if np.any(counts == 0):
        return np.array([r.contains(a, b, slack * max(prob.assembly.parts[r.part].size, 1.0))
                         for r, a, b in zip(regs, s, t)], dtype=bool)
    H = np.vstack([r.halfplanes for r in regs])
    tol = np.array([slack * max(prob.assembly.parts[r.part].size, 1.0) for r in regs])
    j = np.repeat(np.arange(len(ks)), counts)
    ok = H[:, 0] * s[j] + H[:, 1] * t[j] <= H[:, 2] + tol[j]
    return np.logical_and.reduceat(ok, np.r_[0, np.cumsum(counts)[:-1]])


def _nearest_in_polygon(polygon: np.ndarray, s: float, t: float) -> tuple[float, float]:
    """The point of a convex polygon's boundary nearest to an outside point ``(s, t)``."""
    a = np.asarray(polygon, float)
    d = np.roll(a, -1, axis=0) - a
    p = np.array([s, t], float)
    length2 = np.einsum("ij,ij->i", d, d)
    u = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    foot = a + u[:, None] * d
    best = int(np.argmin(np.einsum("ij,ij->i", foot - p, foot - p)))
    return float(foot[best, 0]), float(foot[best, 1])


def _stat(name, res) -> dict:
    return {"lp": name, "status": res.status, "solver": res.solver, "seconds": res.seconds,
            "iterations": res.iterations, "mip_gap": res.mip_gap, **res.size}


# --------------------------------------------------------------------------- fixel friction


@dataclass
class GridPoint:
    """A fixed candidate point of a region (fixel friction), with its cone.

    Attributes
    ----------
    part, face, point, normal
        As for :class:`fixturing.core.regions.SamplePoint`.
    region : int
        Index of its region in the candidate set (-1 for a curved-face sample).
    st : (2,) array
        Plane coordinates in the region.
    """

    part: int
    face: str
    point: np.ndarray
    normal: np.ndarray
    region: int = -1
    st: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))


def grid_points(cand: CandidateSet, spacing: float = 0.0) -> list[GridPoint]:
    """Candidate points of every region: corners, edge midpoints, centre and an inner grid.

    With fixel friction a fixel's force has a varying direction; at a
    varying point that is bilinear, so every fixel is one of these fixed
    points, each with its own friction cone, and the LP picks among them.

    Parameters
    ----------
    cand : CandidateSet
    spacing : float
        Grid spacing in mm; 0 gives a quarter of each region's longest extent.

    Returns
    -------
    list of GridPoint
        Region points first, then the curved-face samples.
    """
    out: list[GridPoint] = []
    for k, reg in enumerate(cand.regions):
        ring = reg.polygon
        mids = 0.5 * (ring + np.roll(ring, -1, axis=0))
        lo, hi = ring.min(0), ring.max(0)
        h = spacing if spacing > 0 else max(float((hi - lo).max()) / 4.0, 1e-9)
        ss = np.arange(lo[0] + h / 2, hi[0], h)
        tt = np.arange(lo[1] + h / 2, hi[1], h)
        inner = np.array([(a, b) for a in ss for b in tt]).reshape(-1, 2)
        tol = 1e-9 * max(float((hi - lo).max()), 1.0)
        inner = np.array([p for p in inner if reg.contains(p[0], p[1], -tol)]).reshape(-1, 2)
        pts = np.vstack([ring, mids, np.zeros((1, 2)), inner])
        _, first = np.unique(np.round(pts / max(tol, 1e-12)), axis=0, return_index=True)
        for st in pts[np.sort(first)]:
            out.append(GridPoint(reg.part, reg.face, reg.point(*st), reg.normal.copy(), k, st.copy()))
    for smp in cand.samples:
        out.append(GridPoint(smp.part, smp.face, smp.point.copy(), smp.normal.copy()))
    return out


# --------------------------------------------------------------------------- fewest fixels


def _joint_points(candidates: CandidateSet, kept: list[Fixel], tol: Tolerances) -> list[Fixel]:
    """Fixed candidate points: the LP's fixels, and each region's centre, corners and edge midpoints."""
    pts = list(kept)
    for k, reg in enumerate(candidates.regions):
        ring = reg.polygon
        mids = 0.5 * (ring + np.roll(ring, -1, axis=0))
        for st in np.vstack([np.zeros((1, 2)), ring, mids]):
            pts.append(Fixel(reg.part, reg.face, reg.point(*st), reg.normal.copy(), 0.0, k, st.copy()))
    for smp in candidates.samples:
        pts.append(Fixel(smp.part, smp.face, smp.point.copy(), smp.normal.copy(), 0.0, -1))
    return _merge_new(pts, [], tol)


def _fewer(z: np.ndarray, objective: float, n_start: int, start_objective: float) -> bool:
    """Whether the MIP's binaries ``z`` pick fewer fixels than the start's ``n_start``.

    Counts decide; at equal counts the smaller objective (less total force)
    does.  Comparing objectives alone would let a set with one more fixel
    win by carrying 1e4 N less in all.
    """
    count = int(np.count_nonzero(z > 0.5))
    return count < n_start or (count == n_start and objective < start_objective - 1e-9)


def _joint_mip(assembly, contacts, points: list[Fixel], cases, settings: SynthesisSettings, backend,
               big_m: float = 0.0, n_start: int = 0):
    """Fewest fixels holding every load case; binaries shared by all cases.

    The first ``n_start`` points (the LP sequence's fixels) start the MIP
    (:func:`_joint_start`), and when they give a start (every case held on
    them alone, each point's force under ``M``), the answer is never a
    larger set than theirs: at its time limit HiGHS' best may have more fixels than the LP
    (26 against 16 on a 200-sided disc in 20 s), and then the start is
    the answer, with the gap of its own count.
    """
    wm = fixture_wrench(assembly, contacts, points)
    n_p = len(points)
    per = wm.n_columns
    owner = fixel_column_owner(wm, len(contacts))
    fcols = np.flatnonzero(owner >= 0)
    n_case = len(cases)
    n_row = wm.W.shape[0]
    A_eq = sp.block_diag([wm.W] * n_case, format="csc")
    A_eq = sp.hstack([A_eq, sp.csc_matrix((n_row * n_case, n_p))], format="csc")
    b_eq = -np.concatenate([g for _, g in cases])
    M = max(20.0 * max(max(float(np.abs(g).sum()) for _, g in cases), 1.0), big_m)
    # One row per (case, point): its columns' total normal force <= M z_point.
    k_idx, j_idx = np.meshgrid(np.arange(n_case), np.arange(n_p), indexing="ij")
    k_idx, j_idx = k_idx.ravel(), j_idx.ravel()
    r = np.arange(len(k_idx))
    kc, cc = np.meshgrid(np.arange(n_case), fcols, indexing="ij")
    kc, cc = kc.ravel(), cc.ravel()
    n_var = n_case * per + n_p
    A_ub = sp.csr_matrix(
        (np.r_[np.ones(len(cc)), np.full(len(r), -M)],
         (np.r_[kc * n_p + owner[cc], r], np.r_[kc * per + cc, n_case * per + j_idx])),
        shape=(len(r), n_var),
    )
    c = np.zeros(n_var)
    for k in range(n_case):
        c[k * per + fcols] = 1e-4
    c[n_case * per:] = 1.0
    ub = np.full(n_var, np.inf)
    ub[n_case * per:] = 1.0
    integrality = np.zeros(n_var, dtype=int)
    integrality[n_case * per:] = 1
    start = _joint_start(wm, owner, fcols, cases, n_start, n_p, M, backend) if n_start else None
    res = lp.solve(c, A_eq=A_eq, b_eq=b_eq, A_ub=A_ub, b_ub=np.zeros(len(r)), ub=ub,
                   integrality=integrality, time_limit=settings.time_limit, backend=backend,
                   start=start)
    stat = _stat("fewest-joint", res)
    stat["start_fixels"] = n_start if start is not None else None
    if start is not None and not (res.ok and res.x is not None
                                  and _fewer(res.x[n_case * per:], c @ res.x, n_start, c @ start)):
        # HiGHS found nothing better than the start (or nothing at all).
        obj = float(c @ start)
        lower = 0.0
        if res.x is not None and np.isfinite(res.objective) and np.isfinite(res.mip_gap):
            lower = res.objective * (1.0 - min(max(res.mip_gap, 0.0), 1.0))
        gap = float(min(1.0, max(0.0, (obj - lower) / obj))) if obj > 0 else 0.0
        stat["answer"] = "start"
        return points[:n_start], gap, stat, res
    if not res.ok:
        return None, float("nan"), stat, res
    z = res.x[n_case * per:]
    return [points[j] for j in range(n_p) if z[j] > 0.5], res.mip_gap, stat, res


def _joint_start(wm, owner: np.ndarray, fcols: np.ndarray, cases, n_start: int, n_p: int, M: float,
                 backend) -> np.ndarray | None:
    """A start of the joint MIP: the first ``n_start`` points open, each case's forces on them.

    One small LP per load case over the contacts' columns and those
    points' columns (least force).  None when a case is not held by them
    or a point's force exceeds the big-M ``M``.
    """
    per = wm.n_columns
    n_case = len(cases)
    cols = np.flatnonzero(owner < n_start)
    point_cols = np.flatnonzero((owner >= 0) & (owner < n_start))
    cost = np.zeros(per)
    cost[point_cols] = 1.0
    x = np.zeros(n_case * per + n_p)
    W = wm.W[:, cols]
    for k, (_, g) in enumerate(cases):
        res = lp.solve(cost[cols], A_eq=W, b_eq=-g, backend=backend)
        if not res.ok or res.x is None:
            return None
        f = np.zeros(per)
        f[cols] = np.maximum(res.x, 0.0)
        if np.bincount(owner[point_cols], weights=f[point_cols], minlength=n_start).max(initial=0.0) > M:
            return None
        x[k * per:(k + 1) * per] = f
    x[n_case * per:n_case * per + n_start] = 1.0
    return x


def _merge_new(new: list[Fixel], kept: list[Fixel], tol: Tolerances) -> list[Fixel]:
    """The fixels of ``new`` that do not repeat one of ``kept`` (or an earlier one of ``new``).

    Two fixels are the same when their points lie within the gap
    (``norm(p - q) <= gap``) and their normals agree (``n . m >
    same_normal_cos``); ``new`` is taken in order, each fixel compared with
    ``kept`` and with the new fixels taken before it.  A k-d tree with a
    radius a little larger than the gap finds the candidate pairs, and each
    is decided by exactly those two tests: the same answer as comparing
    every pair, in time about linear in the fixels (the robust sequence of a
    1000-box tower keeps 8 800 fixels).
    """
    if not new:
        return []
    from scipy.spatial import cKDTree

    gap = float(tol.gap)
    # Candidate pairs: a relative margin over the tree's own distance arithmetic.
    radius = max(gap, 1e-12) * (1.0 + 1e-6)

    def same(f: Fixel, g: Fixel) -> bool:
        return bool(np.linalg.norm(f.point - g.point) <= gap and f.normal @ g.normal > tol.same_normal_cos)

    pts = np.array([f.point for f in new], dtype=float).reshape(-1, 3)
    repeats = np.zeros(len(new), dtype=bool)
    if kept:
        tree = cKDTree(np.array([g.point for g in kept], dtype=float).reshape(-1, 3))
        for i, near in enumerate(tree.query_ball_point(pts, radius)):
            repeats[i] = any(same(new[i], kept[j]) for j in near)
    earlier: dict[int, list[int]] = {}
    if len(new) > 1:
        for a, b in cKDTree(pts).query_pairs(radius):
            earlier.setdefault(max(a, b), []).append(min(a, b))
    taken = np.zeros(len(new), dtype=bool)
    out = []
    for i, f in enumerate(new):
        if repeats[i] or any(taken[j] and same(f, new[j]) for j in earlier.get(i, ())):
            continue
        taken[i] = True
        out.append(f)
    return out


def _case_forces(one: _SplitCases, x: np.ndarray, new: list[Fixel], added: list[Fixel],
                 kept: list[Fixel]) -> np.ndarray | None:
    """One case's scaled forces on the columns contacts, ``kept``, ``added`` (frictionless).

    The contacts' and (on :class:`_KeptCases`) the kept fixels' forces are
    the LP's own; each new fixel takes its region's or sample's force, and
    a new fixel that repeats one already there (:func:`_merge_new`) gives
    its force to the nearest of them.  Only a starting point: verification
    accepts it for the case after the same check as its own LP's answer
    (compressive, and balancing the case on the matrix it builds).
    """
    n_kept = len(kept)
    base = one.base
    kept_x = np.zeros(n_kept)
    if isinstance(one, _KeptCases):
        if one.n_kept != n_kept or len(x) < one.n_var + n_kept:
            return None
        kept_x = x[one.n_var:one.n_var + n_kept]
    out = np.r_[x[:base], kept_x, np.zeros(len(added))]
    pos = {id(f): n_kept + i for i, f in enumerate(added)}
    F = one.prob.F
    for f in added:
        out[base + pos[id(f)]] += f.force / F
    merged = [f for f in new if id(f) not in pos]
    if merged:
        from scipy.spatial import cKDTree

        tree = cKDTree(np.array([f.point for f in kept + added], dtype=float).reshape(-1, 3))
        _, near = tree.query(np.array([f.point for f in merged], dtype=float).reshape(-1, 3))
        np.add.at(out, base + np.asarray(near, dtype=int), [f.force / F for f in merged])
    return out


def _gravity_forces(assembly, contacts, fixels, g, backend, solves, contact_wrench=None,
                    out: dict | None = None) -> list[Fixel]:
    """Fixel forces (N) in the gravity case with the final fixel set."""
    if not fixels:
        return fixels
    if assembly.frictionless:
        from .verification import fixel_key, with_fixels

        wm = with_fixels(assembly, contact_wrench, contacts, fixels)
        if out is not None:
            out["wrench"] = (wm, fixel_key(fixels))
    else:
        wm = fixture_wrench(assembly, contacts, fixels)
    owner = fixel_column_owner(wm, len(contacts))
    cost = (owner >= 0).astype(float)
    res = lp.solve(cost, A_eq=wm.W, b_eq=-wm.g, backend=backend)
    solves.append(_stat("gravity-forces", res))
    if res.ok and out is not None and not wm.frictional and res.x is not None:
        out["x"] = np.asarray(res.x, dtype=float)
    if res.ok:
        mine = owner >= 0
        per = np.bincount(owner[mine], weights=np.maximum(res.x[mine], 0.0), minlength=len(fixels))
        for f, c in zip(fixels, per):
            f.force = float(c * wm.force_scale) if c > 0 else 0.0
        if wm.frictional:
            _fixel_friction_forces(wm, owner, np.maximum(res.x, 0.0), fixels, assembly.friction.fixel_mu)
    return fixels


def _fixel_friction_forces(wm, owner, x, fixels, mu) -> None:
    """Tangential force (N) and utilisation ``|f_t| / (mu f_n)`` of each fixel from its cone columns."""
    mine = owner >= 0
    vec = np.zeros((len(fixels), 3))
    for k in range(3):
        vec[:, k] = np.bincount(owner[mine], weights=x[mine] * wm.edge_force[mine, k], minlength=len(fixels))
    vec *= wm.force_scale
    for f, v in zip(fixels, vec):
        fn = float(v @ f.normal)
        ft = float(np.linalg.norm(v - fn * f.normal))
        f.tangential = ft if ft > 1e-9 * max(abs(fn), 1e-300) else 0.0
        f.utilisation = f.tangential / (mu * fn) if (mu > 0 and fn > 0) else 0.0


def _unheld_parts(assembly, contacts, candidates, g, settings, backend, kept) -> list[int]:
    """Parts that cannot be held even when every other part is held rigidly."""
    out = []
    row_of = build_wrench(assembly, contacts).row_of_part
    for p in assembly.movable:
        sub_parts = [replace(q, fixed=q.fixed or (i != p)) for i, q in enumerate(assembly.parts)]
        sub = Assembly(sub_parts, assembly.gravity, assembly.friction)
        prob = _Problem(sub, contacts, candidates, [k for k in kept if k.part == p],
                        settings.grid_spacing)
        r0 = row_of[p]
        res, *_ = _solve_case(prob, g[r0:r0 + 6], SynthesisSettings(settings.mode), False, backend)
        if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED:  # costs >= 0
            out.append(p)
    return out


__all__ = [
    "FewestAnswer",
    "FixelProblem",
    "GridPoint",
    "LPSequence",
    "fewest_joint",
    "fewest_single",
    "fixel_problem",
    "gravity_forces",
    "grid_points",
    "lp_sequence",
    "load_cases",
    "unheld_parts",
]
