"""Dropping fixels that friction makes redundant.

The LP sequence of robust (and loads) mode adds fixels one load case at a
time; a fixel added for an early case can become unnecessary once later
fixels and the friction cones hold that case too.  With friction such a
fixel typically carries no load under gravity: it is a locator whose job
others already do.  :func:`drop_unloaded_fixels` removes, one at a time,
every fixel without load in the gravity case whose removal leaves every
load case held (one LP per case, on the cones of the parts and fixels).
Frictionless runs are left as they are (their results stay unchanged).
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
    wm = fixture_wrench(problem.assembly, problem.contacts, fixels)
    if not problem.cases:
        return True
    shared = SharedMatrixLP(np.ones(wm.n_columns), A_eq=wm.W, backend=problem.backend)
    for _name, g in problem.cases:
        res = shared.solve(-g)
        if not (res.ok and np.linalg.norm(wm.W @ res.x + g)
                <= problem.tol.lp_feasibility * max(np.linalg.norm(g), 1e-12)):
            return False
    return True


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
