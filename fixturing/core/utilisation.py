"""Friction utilisation of every contact and fixel of a result, for the model view.

The utilisation of a contact point is ``|f_t| / (mu f_n)`` (1: about to
slip), from one equilibrium of the force LP with friction
(:mod:`fixturing.core.frictional`).  A contact's value is the largest of its
points'.  For a fixture the forces are those of the assembly held by its
fixels (the verification's analysis, solved once more here); for an
analysis they are the analysis' own.  Without friction there is nothing to
show and :func:`result_utilisation` returns None, so frictionless results
are unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .model import Assembly, Contact
from .stability import StabilityResult, analyze
from .tolerance import Tolerances


@dataclass
class ContactUse:
    """How close one contact is to slipping.

    Attributes
    ----------
    index : int
        Index in the contact list analysed (fixels come after the contacts
        between parts).
    a, b : int
        Parts in contact (``b = -1`` for a fixel).
    point : (3,) array
        Centre of the contact's points (mm).
    normal : (3,) array
        Contact normal (into part ``a``).
    mu : float
        Coefficient of friction.
    normal_N, tangential_N : float
        Sum over the contact's points of the normal and tangential force
        magnitudes (N).
    utilisation : float
        Largest ``|f_t| / (mu f_n)`` of its points (0 unloaded; ``inf`` for
        a tangential force on a frictionless contact).
    """

    index: int
    a: int
    b: int
    point: np.ndarray
    normal: np.ndarray
    mu: float
    normal_N: float
    tangential_N: float
    utilisation: float


@dataclass
class Utilisation:
    """Friction use of a result's contacts.

    Attributes
    ----------
    contacts : list of ContactUse
        Contacts between parts (and with fixed parts).
    fixels : list of ContactUse
        One for each fixel, in the fixture's order (empty for an analysis).
    """

    contacts: list[ContactUse] = field(default_factory=list)
    fixels: list[ContactUse] = field(default_factory=list)

    @property
    def largest(self) -> float:
        """The largest utilisation of any contact or fixel (0 when none)."""
        vals = [u.utilisation for u in self.contacts + self.fixels if np.isfinite(u.utilisation)]
        return max(vals, default=0.0)


def contact_uses(contacts: list[Contact], st: StabilityResult) -> list[ContactUse] | None:
    """Per contact friction use from a stability result with friction.

    Parameters
    ----------
    contacts : list of Contact
        The contacts ``st`` was computed for, in its order.
    st : StabilityResult

    Returns
    -------
    list of ContactUse or None
        None when the result has no friction or no equilibrium forces.
    """
    fr = st.friction
    if fr is None or fr.point_force is None or fr.utilisation is None:
        return None
    pc = np.asarray(st.wrench.point_contact, dtype=int)
    out = []
    for k, c in enumerate(contacts):
        rows = np.flatnonzero(pc == k)
        f = np.asarray(fr.point_force, dtype=float)[rows].reshape(-1, 3)
        n = np.asarray(c.normal, dtype=float)
        fn = f @ n
        ft = np.linalg.norm(f - np.outer(fn, n), axis=1)
        util = np.asarray(fr.utilisation, dtype=float)[rows]
        out.append(ContactUse(
            index=k, a=int(c.a), b=int(c.b), point=np.asarray(c.points, dtype=float).mean(axis=0),
            normal=n, mu=float(fr.coefficients[k]), normal_N=float(np.abs(fn).sum()),
            tangential_N=float(ft.sum()), utilisation=float(util.max()) if len(util) else 0.0))
    return out


def result_utilisation(assembly: Assembly, contacts: list[Contact], fixels: list | None,
                       tol: Tolerances, st: StabilityResult | None = None,
                       backend: str | None = None) -> Utilisation | None:
    """Friction use of an analysis (``fixels`` None) or of a fixture.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        The analysis' contacts between parts.
    fixels : list of Fixel or None
        The fixture's fixels; None or empty uses ``st`` as it is.
    tol : Tolerances
    st : StabilityResult, optional
        The analysis' stability result (used without fixels).
    backend : str, optional

    Returns
    -------
    Utilisation or None
        None without friction (every coefficient 0) or without equilibrium.
    """
    if assembly.frictionless:
        return None
    between = [c for c in contacts if c.b >= 0]
    if fixels:
        extra = [f.contact() for f in fixels]
        st = analyze(assembly, between + extra, tol, backend=backend, min_mu=False)
        uses = contact_uses(between + extra, st)
        if uses is None:
            return None
        return Utilisation(contacts=uses[:len(between)], fixels=uses[len(between):])
    if st is None:
        return None
    uses = contact_uses(list(contacts), st)
    if uses is None:
        return None
    return Utilisation(contacts=[u for u in uses if u.b >= 0])
