"""Quality of a fixture: closure, epsilon, margins, expected force, per part.

Each movable part is taken with its contacts to fixed parts and the
fixels (what the fixture itself gives it); the gravity margins are for the
whole assembly with every contact.  The characteristic length of a part is
half its size (the largest distance from its centre of mass to its
material), reported with each epsilon.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import budget
from .closure import MARGIN_TOL, RANK_TOL, ClosureResult, closure, contact_wrenches, positive_span_margin
from .margins import GravityMargins, frictional_contacts, gravity_margins, part_point_contacts
from .wrench import build_wrench
from .model import Assembly, Contact
from .tolerance import Tolerances
from .quality import Epsilon, ExpectedForce, epsilon_l1, epsilon_linf, expected_force

#: Largest number of movable parts for which a fixture run reports its quality.
QUALITY_MAX_PARTS = 40

#: Cone edges used for the L-infinity epsilon with friction (the Minkowski
#: sum grows as (edges + 1) ** contacts; L1 and closure use the full count).
LINF_EDGES = 4


@dataclass
class PartQuality:
    """Quality figures of one part in its fixture."""

    part: int
    closure: ClosureResult
    eps_l1: Epsilon
    eps_linf: Epsilon
    length: float
    n_contacts: int
    expected: ExpectedForce | None = None


@dataclass
class FixtureQuality:
    """Per-part quality plus the assembly's gravity margins."""

    parts: list[PartQuality]
    margins: GravityMargins
    friction: float
    edges: int
    loads: list[str] = field(default_factory=list)
    assembly_closed: bool | None = None

    def as_dict(self, assembly: Assembly) -> dict:
        """For JSON reports."""
        md = self.margins.as_dict(assembly)
        out = {"friction_mu": self.friction, "cone_edges": self.edges,
               "tilt_deg": md["tilt_deg"], "tilt_towards": md["tilt_towards"],
               "tipping_load_fraction": md["tipping_load_fraction"],
               "assembly_closure": self.assembly_closed, "parts": {}}
        for pq in self.parts:
            p = assembly.parts[pq.part]
            c = pq.closure
            entry = {
                "label": p.label,
                "closure": c.closed, "closure_kind": c.kind, "rank": c.rank,
                "sentence": c.sentence(p.label or p.name),
                "free_motions": c.free, "unresisted": c.unresisted,
                "epsilon_l1": pq.eps_l1.as_dict(), "epsilon_linf": pq.eps_linf.as_dict(),
                "characteristic_length_mm": pq.length, "contact_points": pq.n_contacts,
                **md["parts"].get(p.name, {}),
            }
            if pq.expected is not None:
                entry["expected_force_N"] = _num(pq.expected.value)
                entry["expected_force_per_load_N"] = dict(zip(pq.expected.names,
                                                              map(_num, pq.expected.per_load)))
            out["parts"][p.name] = entry
        return out

    def summary_lines(self, assembly: Assembly) -> list[str]:
        """Short human-readable lines."""
        lines = []
        for pq in self.parts:
            p = assembly.parts[pq.part]
            sm = self.margins.support_mm.get(pq.part)
            txt = (f"{pq.closure.sentence(p.label or p.name)}; epsilon L1 {_eps(pq.eps_l1)}, "
                   f"Linf {_eps(pq.eps_linf)} (L = {pq.length:.4g} mm)")
            if sm is not None and sm == 0:
                txt += "; centre of mass on the edge of the support polygon"
            elif sm is not None:
                txt += f"; centre of mass {sm:.4g} mm inside the support polygon" if sm > 0 else \
                    f"; centre of mass {-sm:.4g} mm OUTSIDE the support polygon"
            if pq.expected is not None:
                txt += f"; expected force {pq.expected.value:.4g} N"
            lines.append(txt)
        t = self.margins.tilt
        if self.assembly_closed is not None:
            lines.append("the assembly as a whole is " + ("" if self.assembly_closed else "not ")
                         + "held against every load (all parts together)")
        lines.append(f"gravity may tilt {t.degrees:.3g} degrees before a part leaves"
                     + ("" if t.degrees < 90 else " (or more)"))
        return lines


def _num(x):
    return None if x is None or not math.isfinite(x) else float(x)


def fixture_quality(
    assembly: Assembly,
    contacts: list[Contact],
    *,
    parts: list[int] | None = None,
    mu=0.0,
    edges: int = 8,
    loads: dict | None = None,
    detail: bool = True,
    backend: str | None = None,
    tol: Tolerances | None = None,
) -> FixtureQuality:
    """Closure, epsilons, margins (and expected force) of a fixture.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        Contacts between parts and fixels (``b == -1``).
    parts : list of int, optional
        Parts to report (default every movable part).
    mu : float or sequence of float
        Friction per contact.
    edges : int
        Friction cone edges.
    loads : dict, optional
        Part index -> list of ``(name, force (3,), moment (3,), at (3,) or None)``
        expected loads in N and N mm; each is resisted on top of the part's
        own weight (expected-force metric, see :mod:`fixturing.core.quality`).
    detail : bool
        ``False`` (fixture runs) leaves out the words for parts not in
        closure and the load factors: about 30 small LPs fewer.
    backend : str, optional
        LP backend.
    tol : Tolerances, optional
        The run's tolerances (``support_edge`` decides a centre of mass on
        its support polygon's edge).

    Returns
    -------
    FixtureQuality or None
        None when the run's deadline (:func:`fixturing.core.budget.run_deadline`)
        passes before the figures are complete.
    """
    parts = list(assembly.movable) if parts is None else parts
    out = []
    mus = [float(mu)] * len(contacts) if np.isscalar(mu) else list(mu)
    for p in parts:
        if _out_of_time():
            return None
        part = assembly.parts[p]
        pcs = part_point_contacts(assembly, contacts, p, mus)
        L = max(part.size / 2.0, 1e-9)
        cw = contact_wrenches(pcs, part.com, L, edges=edges)
        cl = closure(cw, frictionless=all(c.mu == 0 for c in pcs), describe=detail, backend=backend)
        e1 = epsilon_l1(cw)
        cw_inf = cw if all(c.mu == 0 for c in pcs) else contact_wrenches(
            pcs, part.com, L, edges=min(edges, LINF_EDGES))
        einf = epsilon_linf(cw_inf)
        ef = None
        if loads and loads.get(p):
            weight = cw.wrench(part.mass * assembly.gravity)
            named = [(name, cw.wrench(f, m, at) + weight) for name, f, m, at in loads[p]]
            ef = expected_force(cw, named, backend)
        out.append(PartQuality(p, cl, e1, einf, L, len(pcs), ef))
    if _out_of_time():
        return None
    margins = gravity_margins(assembly, contacts, mus, edges=edges, load_factors=detail,
                              backend=backend, tol=tol)
    return FixtureQuality(out, margins, float(max(mus, default=0.0)), edges,
                          sorted({n for v in (loads or {}).values() for n, *_ in v}),
                          assembly_closure(assembly, contacts, mus, edges=edges, backend=backend))


def _out_of_time() -> bool:
    """True once the run's deadline has passed."""
    left = budget.remaining()
    return left is not None and left <= 0


#: Largest number of movable parts for which the joint closure is tested.
JOINT_CLOSURE_MAX_PARTS = 40


def assembly_closure(assembly: Assembly, contacts: list[Contact], mu=0.0, *, edges: int = 8,
                     backend: str | None = None) -> bool | None:
    """Whether all movable parts together are held against every load.

    The wrench columns of every contact (fixels included) must positively
    span ``R^(6 n)``: rank ``6 n`` and a strictly positive zero combination,
    the same LP as for one part.  ``None`` above
    :data:`JOINT_CLOSURE_MAX_PARTS` movable parts.
    """
    n = len(assembly.movable)
    if n == 0 or n > JOINT_CLOSURE_MAX_PARTS:
        return None
    wm = build_wrench(assembly, frictional_contacts(contacts, mu, edges))
    G = wm.W.toarray()
    if G.shape[1] < 6 * n + 1:
        return False
    s = np.linalg.svd(G, compute_uv=False)
    if int(np.sum(s > RANK_TOL * max(float(s.max()), 1.0))) < 6 * n:
        return False
    return positive_span_margin(G, backend) > MARGIN_TOL


def _eps(e) -> str:
    """An epsilon value in words: the number, or why there is none (its note)."""
    if math.isfinite(e.value):
        return f"{e.value:.4g}"
    note = e.note or "no value"
    return note if note.startswith("not computed") else f"not computed ({note})"
