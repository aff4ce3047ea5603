"""Dropping fixels that friction makes redundant.

The LP sequence of robust (and loads) mode adds fixels one load case at a
time; a fixel added for an early case can become unnecessary once later
fixels and the friction cones hold that case too.  With friction such a
fixel typically carries no load under gravity: it is a locator whose job
others already do.  :func:`drop_unloaded_fixels` removes, one at a time,
every fixel without load in the gravity case whose removal leaves every
load case held (one LP per case, on the cones of the parts and fixels).
Frictionless runs are left as they are (their results stay unchanged).
:func:`name_locator_jobs` then names, for each fixel left without load
under gravity, the load cases that need it.
"""

from __future__ import annotations

import numpy as np

from .warmlp import SharedMatrixLP
from .wrench import fixture_wrench


def cases_held(problem, fixels: list) -> bool:
    """True if every load case of ``problem`` has compressive equilibrium with ``fixels``.

    Parameters
    ----------
    problem : FixelProblem
    fixels : list of Fixel

    Returns
    -------
    bool
    """
    return not _cases_not_held(problem, fixels, first_only=True)


def _cases_not_held(problem, fixels: list, first_only: bool = False) -> list[str]:
    """Names of the load cases without compressive equilibrium (one LP per case, warm-started)."""
    if not problem.cases:
        return []
    wm = fixture_wrench(problem.assembly, problem.contacts, fixels)
    shared = SharedMatrixLP(np.ones(wm.n_columns), A_eq=wm.W, backend=problem.backend)
    out = []
    for name, g in problem.cases:
        res = shared.solve(-g)
        if not (res.ok and np.linalg.norm(wm.W @ res.x + g)
                <= problem.tol.lp_feasibility * max(np.linalg.norm(g), 1e-12)):
            out.append(name)
            if first_only:
                break
    return out


def drop_unloaded_fixels(problem, fixels: list, mode: str) -> list:
    """The fixels without those that carry no gravity load and that no load case needs.

    Parameters
    ----------
    problem : FixelProblem
    fixels : list of Fixel
        With their gravity-case forces set.
    mode : str
        Synthesis mode; only modes with several load cases (robust, loads)
        and assemblies with friction are pruned.

    Returns
    -------
    list of Fixel
        ``fixels`` itself when nothing was dropped.
    """
    if problem.assembly.frictionless or mode not in ("robust", "loads") or len(problem.cases) < 2:
        return fixels
    kept = list(range(len(fixels)))
    # The last added first: later fixels tend to take over earlier ones' jobs.
    for k in reversed(range(len(fixels))):
        if fixels[k].force > 0.0:
            continue
        trial = [j for j in kept if j != k]
        if cases_held(problem, [fixels[j] for j in trial]):
            kept = trial
    return [fixels[j] for j in kept] if len(kept) < len(fixels) else fixels


def cases_not_held_without(problem, fixels: list, k: int) -> list[str]:
    """Names of the load cases of ``problem`` that ``fixels`` without fixel ``k`` do not hold.

    Parameters
    ----------
    problem : FixelProblem
    fixels : list of Fixel
    k : int
        Index of the fixel left out.

    Returns
    -------
    list of str
    """
    return _cases_not_held(problem, fixels[:k] + fixels[k + 1:])


def name_locator_jobs(problem, fixels: list, mode: str) -> None:
    """Set ``needed_for`` on every fixel that carries no load under gravity (friction runs).

    After :func:`drop_unloaded_fixels` such a fixel is kept only because a
    load case needs it; this names those cases, so that a locator's job is
    stated (a disturbance moment, a slide, a user load).  Frictionless runs
    and gravity mode are left as they are.

    Parameters
    ----------
    problem : FixelProblem
    fixels : list of Fixel
        The final fixture, with gravity-case forces.
    mode : str
    """
    if problem.assembly.frictionless or mode not in ("robust", "loads") or len(problem.cases) < 2:
        return
    for k, f in enumerate(fixels):
        if f.force <= 0.0:
            f.needed_for = tuple(cases_not_held_without(problem, fixels, k))


def case_words(name: str) -> str:
    """A robust-mode load case name in words: ``MY-`` -> ``disturbance moment about -Y``.

    Other names (gravity, the user's loads) are returned as they are.
    """
    if len(name) == 3 and name[0] in "FM" and name[1] in "XYZ" and name[2] in "+-":
        what = "force along" if name[0] == "F" else "moment about"
        return f"disturbance {what} {name[2]}{name[1]}"
    return name
