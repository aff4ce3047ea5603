"""Gravity mode: block the zero-work motions that gravity-only fixels leave.

The gravity-mode fixel LP asks for one thing: an equilibrium with gravity.
A part that hangs from a pin and rests on one point (the slider rod of a
crank-slider whose joints are not modelled) can then still swing about the
pin without lifting its centre of mass, to first order: a zero-work motion.
Where the pin's axis is exactly vertical that swing is level and accepted;
tilted by a degree it is not, and verification rightly rejects the fixture
(the swing may raise or lower the weight at second order).

For each such motion ``q`` that verification would find (the same test,
:func:`fixturing.core.stability.nonlevel_motion`) a load case is added:
gravity plus a load ``d`` that does positive work along ``q``: the
non-level part of ``q`` (vertical velocities, rotations about horizontal
axes) in the LP's scaled rows, ``disturbance`` times the largest weight, so
that level slides and spins stay free as verification allows.
The contacts that let ``q`` happen cannot resist ``d`` (``W^T q >= 0``
means ``q^T W c >= 0`` for every compressive ``c``), so the fixel LP must
place a fixel that stops ``q``.  Verification stays independent: it checks
the final fixels with gravity alone, as before.
"""

from __future__ import annotations

import numpy as np

from .geometry import plane_axes
from .model import Assembly, Contact
from .stability import nonlevel_motion
from .tolerance import Tolerances
from .wrench import fixture_wrench

#: Most zero-work motions blocked, one load case each, before the failed
#: verification is reported as it is.
MAX_BLOCKED = 3


def blocking_case(assembly: Assembly, contacts: list[Contact], fixels: list, gravity: np.ndarray,
                  disturbance: float, tol: Tolerances, backend: str | None = None
                  ) -> np.ndarray | None:
    """The scaled load case that makes the fixel LP stop a zero-work motion.

    Parameters
    ----------
    assembly : Assembly
        Frictionless.
    contacts : list of Contact
        Contacts between parts (not fixels).
    fixels : list of Fixel
        The fixture that leaves the motion.
    gravity : ndarray
        The scaled gravity wrench of the fixel LP (its load case ``gravity``).
    disturbance : float
        Size of the added load as a fraction of the largest scaled weight.
    tol : Tolerances
    backend : str, optional

    Returns
    -------
    ndarray or None
        ``gravity + d`` with ``d`` along the motion, or None when the fixels
        leave no non-level zero-work motion.
    """
    wm = fixture_wrench(assembly, contacts, fixels)
    g = np.asarray(assembly.gravity, float)
    down = g / (np.linalg.norm(g) or 1.0)
    q = nonlevel_motion(wm, down, backend, tol=tol)
    if q is None or len(q) != len(gravity):
        return None
    # Only the motion's non-level part is loaded (vertical velocities,
    # rotations about horizontal axes): level slides and spins stay free, as
    # verification allows, and need no locator.
    h1, h2 = plane_axes(down)
    d = np.zeros(len(q))
    for r0 in wm.row_of_part.values():
        v, w = q[r0:r0 + 3], q[r0 + 3:r0 + 6]
        d[r0:r0 + 3] = (v @ down) * down
        d[r0 + 3:r0 + 6] = (w @ h1) * h1 + (w @ h2) * h2
    size = float(np.abs(d).max())
    if size <= 0.0:
        return None
    scale = float(np.abs(gravity).max()) or 1.0
    return np.asarray(gravity, float) + disturbance * scale * (d / size)


__all__ = ["MAX_BLOCKED", "blocking_case"]
