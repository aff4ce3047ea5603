"""Fixel synthesis: find fixels with the LP or MIP, verify them, choose.

The formulation is in :mod:`fixturing.core.fixel_lp`, the independent
check in :mod:`fixturing.core.verification` and the data classes in
:mod:`fixturing.core.fixels` (all re-exported here).  :func:`synthesize`

1. solves the fixel LP for every load case (:func:`fixel_lp.lp_sequence`);
2. with ``fewest``, also solves the fewest-fixel MIP, and then takes one
   explicit step, :func:`_fewest_else_lp`: the MIP's answer when it is a
   verified fixture, else the LP's verified fixture (with a note saying
   why), else the failed answer;
3. computes the gravity-case forces of the final fixels and verifies them
   before anything is shown.
"""

from __future__ import annotations

import time
from dataclasses import replace

from . import budget, fixel_lp, lp
from .errors import InputError
from .fixel_lp import FixelProblem, load_cases
from .fixels import FORMS, MODES, Fixel, SynthesisResult, SynthesisSettings, Verification
from .model import Assembly, Contact
from .progress import notify
from .prune import drop_unloaded_fixels, name_locator_jobs
from .regions import CandidateSet
from .tolerance import Tolerances
from .verification import verify


def synthesize(
    assembly: Assembly,
    contacts: list[Contact],
    candidates: CandidateSet,
    tol: Tolerances,
    settings: SynthesisSettings | None = None,
    *,
    backend: str | None = None,
    progress=None,
) -> SynthesisResult:
    """Find fixels that hold the assembly, and verify them.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        Contacts between parts (not fixels).
    candidates : CandidateSet
        From :func:`fixturing.core.regions.build_candidates`.
    tol : Tolerances
        Resolved tolerances.
    settings : SynthesisSettings
    backend : str, optional
        LP backend.
    progress : callable, optional
        ``progress(stage, detail)`` before each fixel LP or MIP and the
        verification (:mod:`fixturing.core.progress`).

    Returns
    -------
    SynthesisResult

    Raises
    ------
    InputError
        When nothing is movable or no face is open for fixels.
    """
    settings = settings or SynthesisSettings()
    t_start = time.perf_counter()
    if not assembly.movable:
        raise InputError("nothing is movable: there is nothing to fixture")
    if candidates.lazy is not None and (settings.fewest or settings.mode != "gravity"
                                        or tuple(settings.elements) != ("point",)):
        candidates.build_all()  # regions are priced only in the gravity LP
    if not candidates.regions and not candidates.samples and not candidates.pending:
        reasons = sorted(set(candidates.excluded.values())) or ["no faces"]
        raise InputError("no face is open for fixels (" + "; ".join(reasons) + ")")
    problem = fixel_lp.fixel_problem(assembly, contacts, candidates, tol, settings, backend)
    problem.progress = progress
    if tuple(settings.elements) != ("point",):
        from .elements import synthesize_elements

        return synthesize_elements(problem, settings, t_start)
    if settings.fewest and problem.cases:
        return _fewest_else_lp(problem, settings, t_start)
    seq = fixel_lp.lp_sequence(problem, settings, shared=settings.shared_cases)
    if seq.failed:
        return _no_fixture(problem, settings, seq, t_start)
    result = _finish(problem, settings, seq.fixels, seq.solves, t_start, case_x=seq.case_forces)
    if not result.ok and settings.mode == "gravity" and problem.assembly.frictionless:
        result = _block_zero_work(problem, settings, result, t_start)
    return result


def _block_zero_work(problem: FixelProblem, settings: SynthesisSettings, failed: SynthesisResult,
                     t_start: float) -> SynthesisResult:
    """Gravity mode: a load case along each zero-work motion the fixels leave, then again.

    See :mod:`fixturing.core.mechanisms`.  The first verified fixture is
    returned (a note says how many motions were blocked); else ``failed``
    with the extra solves.
    """
    from .mechanisms import MAX_BLOCKED, blocking_case

    cases, solves, fixels = list(problem.cases), list(failed.solves), failed.rejected
    for k in range(1, MAX_BLOCKED + 1):
        left = budget.remaining()
        if left is not None and left <= 0:
            break
        g = blocking_case(problem.assembly, problem.contacts, fixels, problem.gravity,
                          settings.disturbance, problem.tol, problem.backend)
        if g is None:
            break
        cases.append((f"zero-work motion {k}", g))
        seq = fixel_lp.lp_sequence(replace(problem, cases=cases), settings, shared=settings.shared_cases)
        solves += seq.solves
        if seq.failed:
            break
        tried = _finish(problem, settings, seq.fixels, solves, t_start)
        if tried.ok:
            motions = "a zero-work motion" if k == 1 else f"{k} zero-work motions"
            return replace(tried, message=f"{tried.message} (with locators against {motions} that the "
                                          "gravity fixels left free)")
        fixels = tried.rejected
    return replace(failed, solves=solves, seconds=time.perf_counter() - t_start)


def _fewest_else_lp(problem: FixelProblem, settings: SynthesisSettings, t_start: float) -> SynthesisResult:
    """Fewest fixels when that is a verified fixture, else the LP's fixture.

    One load case: the plain LP's verified fixture comes first (its forces
    bound the MIP's big-M), then the MIP over the regions.  Several load
    cases: the LP sequence's fixels (parametric form), then the joint MIP
    over fixed candidate points; the LP's fixture is verified only when it
    is needed.  Then the one choice: the MIP's answer if it is a verified
    fixture; else the LP's fixture if that is verified, with a note saying
    why; else the MIP's failed answer.
    """
    joint = len(problem.cases) > 1
    lp_settings = replace(settings, fewest=False, form="parametric" if joint else settings.form)
    seq = fixel_lp.lp_sequence(problem, lp_settings, shared=settings.shared_cases and not joint)
    if seq.failed:
        return _no_fixture(problem, settings, seq, t_start)
    if joint:
        # What its verification will need, kept from the run's deadline.
        reserve = 1.0 + 2.0 * sum(float(s.get("seconds") or 0.0) for s in seq.solves)
        if _out_of_time(reserve):
            done = _finish(problem, lp_settings, seq.fixels, list(seq.solves), t_start)
            return _as_fewest(done, _NO_TIME_NOTE, done.solves, done.rejected, t_start)
        left = budget.remaining()
        with budget.run_deadline(None if left is None else max(left - reserve, budget.MIN_SOLVE_SECONDS)):
            answer = fixel_lp.fewest_joint(problem, settings, seq.fixels, seq.big_m)
        lp_count: int | None = len(seq.fixels)
        mip_solves = seq.solves + answer.solves
        plain = None
    else:
        t_plain = time.perf_counter()
        plain = _finish(problem, lp_settings, seq.fixels, list(seq.solves), t_start)
        reserve = 0.5 + 1.5 * (time.perf_counter() - t_plain)
        if _out_of_time(reserve) and plain.ok:
            return _as_fewest(plain, _NO_TIME_NOTE, plain.solves, plain.rejected, t_start)
        forces = [f.force for f in plain.fixels + plain.rejected]
        left = budget.remaining()
        with budget.run_deadline(None if left is None else max(left - reserve, budget.MIN_SOLVE_SECONDS)):
            answer = fixel_lp.fewest_single(problem, settings,
                                            3.0 * max(forces, default=0.0) / problem.force_scale,
                                            x_lp=seq.last_x if lp_settings.form == "parametric" else None)
        lp_count = len(plain.fixels) if plain.ok else None
        mip_solves = list(answer.solves)

    def lp_fixture() -> tuple[SynthesisResult, list[dict]]:
        """The LP's fixture and the solves to report with it.

        In gravity mode without friction, when the LP's fixels leave a
        zero-work motion, with locators against it, as without ``fewest``.
        """
        if plain is not None:
            done, before = plain, mip_solves
        else:
            done, before = _finish(problem, lp_settings, seq.fixels, seq.solves + answer.solves, t_start), []
        if not done.ok and settings.mode == "gravity" and problem.assembly.frictionless:
            done = _block_zero_work(problem, lp_settings, done, t_start)
        return done, before + done.solves

    if answer.fixels is None:
        fallback, solves = lp_fixture()
        note = (f" (fewest: no solution in {settings.time_limit:g} s (MIP status "
                f"{answer.result.status}); showing the LP fixture with {len(fallback.fixels)} fixels)")
        return _as_fewest(fallback, note, solves, fallback.rejected, t_start)
    result = _finish(problem, settings, answer.fixels, mip_solves, t_start,
                     lp_fixel_count=lp_count, mip_gap=answer.mip_gap)
    if result.ok and any(s.get("answer") == "start" for s in answer.solves):
        # The joint MIP found no smaller set than the LP's own fixels.
        return replace(result, message=result.message + (
            f" (fewest: the mixed-integer program found no set of fewer than the LP's {lp_count} "
            f"fixels in its time; gap {answer.mip_gap:.2f})"))
    if result.ok:
        return result
    if answer.alternative is not None:
        # The MIP's answer (which knows only equilibrium) failed: the
        # heuristic's, which was checked for mechanisms on the way.
        alt = _finish(problem, settings, answer.alternative, mip_solves, t_start,
                      lp_fixel_count=lp_count, mip_gap=answer.alternative_gap)
        if alt.ok:
            note = (f" (fewest: the mixed-integer answer with {len(result.rejected)} fixels failed "
                    "verification; showing the rounding heuristic's)")
            return replace(alt, message=alt.message + note, rejected=result.rejected)
    fallback, solves = lp_fixture()
    if not fallback.ok:
        # Neither holds: say so for both (no fixel is shown for a failed fixture).
        lp_note = (f" (fewest: the LP fixture with {len(fallback.rejected)} fixels failed verification "
                   "too: " + "; ".join(fallback.verification.messages) + ")")
        return replace(result, message=result.message + lp_note)
    note = (" (fewest: the mixed-integer answer with "
            f"{len(result.rejected)} fixels failed verification: "
            + "; ".join(result.verification.messages) + ")")
    return _as_fewest(fallback, note, solves, result.rejected, t_start)


#: The note of a fewest-fixel run whose deadline left no time for the MIP.
_NO_TIME_NOTE = " (fewest: the time limit left no time for the mixed-integer program; showing the LP fixture)"


def _out_of_time(reserve: float) -> bool:
    """True when the run's deadline leaves less than ``reserve`` seconds."""
    left = budget.remaining()
    return left is not None and left <= reserve


def _as_fewest(lp_result: SynthesisResult, note: str, solves: list[dict], rejected: list[Fixel],
               t_start: float) -> SynthesisResult:
    """The LP's fixture shown for a fewest-fixel request, saying why."""
    return replace(lp_result, fewest=True, message=lp_result.message + note,
                   lp_fixel_count=len(lp_result.fixels), solves=solves, rejected=rejected,
                   seconds=time.perf_counter() - t_start)


def _finish(problem: FixelProblem, settings: SynthesisSettings, fixels: list[Fixel],
            solves: list[dict], t_start: float, *, lp_fixel_count: int | None = None,
            mip_gap: float = 0.0, case_x: list | None = None) -> SynthesisResult:
    """Gravity-case forces of the final fixels, verification, the result.

    These run outside the run's deadline (each solve keeps its own limit):
    an answer is shown only verified, and a verification cut short by a
    deadline that the MIP or a loaded machine used up would turn a found
    fixture into a solver error.  ``case_x``: the LP sequence's forces of
    each load case (``fixel_lp.LPSequence.case_forces``), which
    verification checks and then reuses.
    """
    with budget.without_deadline():
        return _finish_in_time(problem, settings, fixels, solves, t_start,
                               lp_fixel_count=lp_fixel_count, mip_gap=mip_gap, case_x=case_x)


def _finish_in_time(problem: FixelProblem, settings: SynthesisSettings, fixels: list[Fixel],
                    solves: list[dict], t_start: float, *, lp_fixel_count: int | None,
                    mip_gap: float, case_x: list | None = None) -> SynthesisResult:
    """:func:`_finish`'s work, with the per-solve limits in force."""
    grav: dict = {}  # the gravity forces' LP solution: verification checks and reuses it
    fixels = fixel_lp.gravity_forces(problem, fixels, solves, grav)
    # With friction: unloaded fixels that no load case needs are dropped
    # (the full set stays when the smaller one fails verification).
    full = fixels
    pruned = drop_unloaded_fixels(problem, fixels, settings.mode)
    if pruned is not full:
        grav = {}
        fixels = fixel_lp.gravity_forces(problem, pruned, solves, grav)
    notify(problem.progress, "verification", f"{len(fixels)} fixels")
    ver = verify(problem.assembly, problem.contacts, fixels, problem.candidates, problem.tol,
                 problem.cases, problem.backend, problem.contact_wrench, gravity_x=grav.get("x"),
                 case_x=case_x if fixels is full else None, fixel_wrench=grav.get("wrench"))
    if not ver.ok and fixels is not full:
        grav = {}
        fixels = fixel_lp.gravity_forces(problem, full, solves, grav)
        ver = verify(problem.assembly, problem.contacts, fixels, problem.candidates, problem.tol,
                     problem.cases, problem.backend, problem.contact_wrench, gravity_x=grav.get("x"),
                     fixel_wrench=grav.get("wrench"))
    if ver.ok:
        name_locator_jobs(problem, fixels, settings.mode)
    total = float(sum(f.force for f in fixels))
    if ver.ok and not fixels:
        msg = "no fixels needed: the assembly holds every load case as it is"
    elif ver.ok:
        msg = "fixture verified" + (" (" + "; ".join(ver.messages) + ")" if ver.messages else "")
        if problem.pricing is not None and problem.pricing.converged and problem.candidates.lazy is not None:
            msg += f" ({problem.pricing.note()})"
    else:
        msg = "fixture failed verification: " + "; ".join(ver.messages)
    return SynthesisResult(
        ok=ver.ok, mode=settings.mode, fewest=settings.fewest,
        fixels=fixels if ver.ok else [], total_force=total, verification=ver,
        unheld_parts=[], solves=solves, lp_fixel_count=lp_fixel_count, mip_gap=mip_gap,
        message=msg, seconds=time.perf_counter() - t_start,
        n_regions=len(problem.candidates.regions), n_samples=len(problem.candidates.samples),
        rejected=[] if ver.ok else fixels,
    )


def _no_fixture(problem: FixelProblem, settings: SynthesisSettings, seq: fixel_lp.LPSequence,
                t_start: float) -> SynthesisResult:
    """The result when a load case cannot be held by any fixel set."""
    res = seq.failed_result
    # "Cannot be held even when every other part is held" answers an
    # infeasible LP; an LP stopped at its limit (or by an error) showed no
    # such thing, and the search (one LP per movable part) would take as
    # long again on a large model.
    unheld = (fixel_lp.unheld_parts(problem, seq.failed_wrench, settings, seq.fixels)
              if res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED else [])
    names = ", ".join(problem.assembly.parts[p].display for p in unheld) or "some parts"
    name = seq.failed_case
    msg = (f"no fixture exists on the allowed faces for load case {name}: "
           f"{names} cannot be held (forbidden faces, approach sides and the approach "
           f"clearance decide which faces may carry fixels)")
    # The fixel LP's costs are >= 0 on non-negative forces: "unbounded or
    # infeasible" can only mean infeasible here.
    if res.status not in lp.NO_FEASIBLE_POINT_IF_BOUNDED:
        msg = f"the fixel LP ended with status {res.status} ({res.detail}) in load case {name}"
    return SynthesisResult(
        ok=False, mode=settings.mode, fewest=settings.fewest, fixels=[], total_force=0.0,
        verification=None, unheld_parts=unheld, solves=seq.solves, message=msg,
        seconds=time.perf_counter() - t_start, n_regions=len(problem.candidates.regions),
        n_samples=len(problem.candidates.samples), rejected=seq.fixels,
    )


__all__ = [
    "FORMS",
    "MODES",
    "Fixel",
    "SynthesisResult",
    "SynthesisSettings",
    "Verification",
    "load_cases",
    "synthesize",
    "verify",
]
