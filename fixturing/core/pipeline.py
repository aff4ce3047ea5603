"""The pipeline: from an :class:`Assembly` to a verdict, and to a fixture.

* :func:`run_analysis`: contacts, exact checks, both stability LPs;
* :func:`run_fixture`: the analysis, then (when a fixture is asked for)
  the candidate regions and the synthesis, verified.

The CAD adapter supplies an optional :class:`GeometryOracle` for what face
data alone cannot answer (exact overlap volumes, distances between curved
faces); pure polyhedral studies run without one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .contacts import find_contacts
from .advice import no_fixture_advice
from .budget import exact_deadline
from .errors import InputError, InterpenetrationError
from .friction import friction_warnings
from .interference import InterferenceReport, Overlap, accepted_volume, bond_contacts, fastener_in_hole, refusal_message
from .model import Assembly, Contact
from .face_pricing import pricing_applies
from .regions import CandidateSet, RegionSettings, build_candidates
from .regions import _typical_size as typical_size
from .stability import NEUTRAL, STABLE, UNSTABLE, StabilityResult, analyze, solve_warnings
from .synthesis import SynthesisResult, SynthesisSettings, synthesize
from .progress import notify
from .tolerance import Tolerances
from .wording import SUMMARY_BUDGET, all_fixed_message, fall_sentence, free_sentence, name_list
from .validate import gap_against_parts, gap_limit


class GeometryOracle(Protocol):
    """Exact geometric queries answered by a CAD kernel."""

    def overlap(self, i: int, j: int) -> float:
        """Volume (mm^3) shared by parts i and j."""

    def fallback_contacts(self, i: int, j: int, tol: Tolerances) -> list[Contact]:
        """Distance-based contacts between parts i and j (curved faces)."""


@dataclass
class AnalysisResult:
    """Everything one stability analysis found.

    Attributes
    ----------
    assembly : Assembly
    tolerances : Tolerances
        The resolved tolerances that produced the result.
    contacts : list of Contact
    stability : StabilityResult
    timings : dict
        Seconds per stage.
    source : str
        The input's path or document name.
    warnings : list of str
    """

    assembly: Assembly
    tolerances: Tolerances
    contacts: list[Contact]
    stability: StabilityResult
    timings: dict = field(default_factory=dict)
    source: str = ""
    warnings: list[str] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        """``stable``, ``neutral`` or ``unstable``."""
        return self.stability.verdict

    def contact_forces(self) -> list[np.ndarray]:
        """Per contact, the force (N) at each of its points (zeros if none)."""
        out = [np.zeros(len(c.points)) for c in self.contacts]
        st = self.stability
        if st.forces is None:
            return out
        cursor = {}
        for col, ci in enumerate(st.wrench.point_contact):
            k = cursor.get(ci, 0)
            out[ci][k] = st.forces[col]
            cursor[ci] = k + 1
        return out

    def contact_force_vectors(self) -> list[np.ndarray]:
        """Per contact, the force vector (N, into part ``a``) at each point, shape (k, 3)."""
        fr = self.stability.friction
        if fr is None or fr.point_force is None:
            return [np.outer(f, c.normal) for f, c in zip(self.contact_forces(), self.contacts)]
        out = [np.zeros((len(c.points), 3)) for c in self.contacts]
        cursor: dict[int, int] = {}
        for i, ci in enumerate(self.stability.wrench.point_contact):
            k = cursor.get(ci, 0)
            out[ci][k] = fr.point_force[i]
            cursor[ci] = k + 1
        return out

    def friction_text(self) -> str:
        """Friction's part of the summary ("" without friction)."""
        fr = self.stability.friction
        if fr is None:
            return ""
        parts = self.assembly.parts
        bits = []
        if self.verdict == UNSTABLE:
            texts = [s.text for s in fr.states if s.state in ("slides", "opens", "rocks")]
            bits.extend(texts[:2])
            if len(texts) > 2:
                bits.append(f"{len(texts) - 2} more contacts slide or open")
        held = fr.held_by_friction
        if len(held) > 3:
            bits.append(f"{len(held)} parts held by friction")
        else:
            for p, n in held.items():
                bits.append(f"{parts[p].label or parts[p].name} held by friction at {n} "
                            f"contact{'s' if n != 1 else ''}")
        if fr.min_mu_to_hold is not None and fr.min_mu_to_hold > 0:
            bits.append(f"holds with a coefficient of friction of at least {fr.min_mu_to_hold:.4g}")
        elif fr.min_mu_to_hold is None and self.verdict == UNSTABLE and not fr.min_mu_undecided:
            how = ("it tips, lifts off or slides where a part has Friction = 0"
                   if any(q.friction == 0.0 for q in parts) else "it tips or lifts off")
            bits.append(f"no coefficient of friction holds it ({how})")
        return "; ".join(bits)

    def summary(self) -> str:
        """One sentence for people, at most about 300 characters for any assembly.

        Parts sharing a free motion or a fall motion are counted together
        (:mod:`fixturing.core.wording`); the JSON keeps the per-part detail.
        With friction, a short note on friction follows in brackets.
        """
        text = self._summary()
        extra = self.friction_text()
        return f"{text} ({extra})" if extra else text

    def _summary(self) -> str:
        if self.verdict == UNSTABLE:
            return "unstable: " + fall_sentence(self.assembly, self.stability.motion,
                                                SUMMARY_BUDGET - 10)
        if self.verdict == NEUTRAL:
            head = "neutral: no motion lowers the weight, but "
            return head + free_sentence(self.assembly, self.stability.free,
                                        self.stability.coupled_free, SUMMARY_BUDGET - len(head))
        spin = sorted({f.part for f in self.stability.free})
        if spin:
            who = (f"{len(spin)} parts ({name_list(self.assembly, spin)})" if len(spin) > 3
                   else name_list(self.assembly, spin))
            axis = "its own axis" if len(spin) == 1 else "their own axes"
            return (f"stable: every motion raises the potential energy ({who} can still turn "
                    f"about {axis}, which moves no material)")
        return "stable: every motion raises the potential energy"


@dataclass(frozen=True)
class AnalysisOptions:
    """Options of :func:`run_analysis`.

    Attributes
    ----------
    tolerances : Tolerances, optional
        Unresolved settings; size-relative defaults are filled in.
    require_fixed : bool
        Refuse an assembly where nothing is fixed.
    backend : str, optional
        LP backend (``highspy`` or ``scipy``).
    source : str
        Name of the input for reports.
    bonds : tuple of (int, int)
        Pairs of parts that move as one rigid body (``--bond``).
    auto_bond : bool
        Bond fasteners in coaxial holes (:mod:`fixturing.core.interference`).
    """

    tolerances: Tolerances | None = None
    require_fixed: bool = True
    backend: str | None = None
    source: str = ""
    bonds: tuple = ()
    auto_bond: bool = True


@dataclass(frozen=True)
class FixtureOptions:
    """Options of :func:`run_fixture`.

    Attributes
    ----------
    synthesis : SynthesisSettings
        Mode, fewest fixels, disturbance, time limit.
    regions : RegionSettings
        Forbidden faces, approach sides, tip radius, clearance.
    tolerances : Tolerances, optional
    backend : str, optional
    source : str
    bonds : tuple of (int, int)
        Pairs of parts that move as one rigid body (``--bond``).
    auto_bond : bool
        Bond fasteners in coaxial holes.
    """

    synthesis: SynthesisSettings = field(default_factory=SynthesisSettings)
    regions: RegionSettings = field(default_factory=RegionSettings)
    tolerances: Tolerances | None = None
    backend: str | None = None
    source: str = ""
    bonds: tuple = ()
    auto_bond: bool = True


@dataclass
class FixtureResult:
    """What :func:`run_fixture` found.

    Attributes
    ----------
    analysis : AnalysisResult
        The assembly without a fixture.
    synthesis : SynthesisResult or None
        None when no fixture was asked for: gravity mode, an assembly that
        already stands, and no margin (with or without ``fewest``).
    candidates : CandidateSet or None
        The regions offered to the synthesis.
    advice : list of str
        When no fixture was found: what decided it and what to try
        (:mod:`fixturing.core.advice`).
    """

    analysis: AnalysisResult
    synthesis: SynthesisResult | None = None
    candidates: CandidateSet | None = None
    advice: list = field(default_factory=list)


def overlapping_pairs(assembly: Assembly, pairs: np.ndarray, depth: float) -> list[tuple[int, int]]:
    """Pairs whose bounding boxes interpenetrate by more than ``depth`` on every axis."""
    out = []
    for i, j in pairs:
        a, b = assembly.parts[i].bbox, assembly.parts[j].bbox
        ov = np.minimum(a[3:], b[3:]) - np.maximum(a[:3], b[:3])
        if np.all(ov > depth):
            out.append((int(i), int(j)))
    return out


def check_overlaps(assembly: Assembly, pairs: list[tuple[int, int]], oracle: GeometryOracle,
                   tol: Tolerances, bonded: set, auto_bond: bool, deadline) -> InterferenceReport:
    """Exact overlap volumes of the pairs whose boxes interpenetrate, classified.

    Pairs left when the budget ``deadline`` runs out are listed as unchecked.
    """
    report = InterferenceReport()
    region = getattr(oracle, "overlap_region", None)
    for i, j in pairs:
        key = tuple(sorted((i, j)))
        if key in bonded:
            continue
        if deadline.expired():
            report.unchecked.append((i, j))
            continue
        if region is not None:
            vol, box = region(i, j)
        else:
            vol, box = oracle.overlap(i, j), None
        if vol <= 0:
            continue
        pa, pb = assembly.parts[i], assembly.parts[j]
        o = Overlap(i, j, float(vol), accepted_volume(pa, pb, tol.penetration),
                    None if box is None else np.asarray(box, float))
        if vol <= o.accepted:
            o.reason = "small"
        elif auto_bond and (fastener_in_hole(pa, pb, o.box) or fastener_in_hole(pb, pa, o.box)):
            o.reason = "fastener"
        else:
            o.reason = "refused"
        report.overlaps.append(o)
    return report


def interference_warnings(assembly: Assembly, report: InterferenceReport) -> list[str]:
    """Warnings for small overlaps (per pair, with volume) and automatically bonded fasteners."""
    out = []
    parts = assembly.parts
    for o in report.of("small"):
        out.append(f"{parts[o.a].display} and {parts[o.b].display} overlap by {o.volume:.3g} mm^3 "
                   f"(below the {o.accepted:.3g} mm^3 refused): check the model's placements")
    fast = report.of("fastener")
    if fast:
        pairs = "; ".join(f"{parts[o.a].label} + {parts[o.b].label} ({o.volume:.3g} mm^3)" for o in fast)
        out.append(f"bonded as fastener in a coaxial hole (one rigid body): {pairs}")
    return out


def run_analysis(
    assembly: Assembly,
    tol: Tolerances | None = None,
    *,
    oracle: GeometryOracle | None = None,
    extra_contacts: list[Contact] | None = None,
    require_fixed: bool = True,
    backend: str | None = None,
    source: str = "",
    options: AnalysisOptions | None = None,
    progress=None,
    bonds: list[tuple[int, int]] | None = None,
    auto_bond: bool = True,
) -> AnalysisResult:
    """Find contacts and classify the assembly.

    Parameters
    ----------
    assembly : Assembly
    tol : Tolerances, optional
        Unresolved settings; size-relative defaults are filled in here.
    oracle : GeometryOracle, optional
    extra_contacts : list of Contact, optional
        Contacts added as given (fixels: ``b == -1``).
    require_fixed : bool
        Raise when nothing is fixed and no extra contact holds the parts.
    backend : str, optional
        LP backend.
    source : str
        Name of the input for reports.
    options : AnalysisOptions, optional
        ``tol``, ``require_fixed``, ``backend`` and ``source`` in one
        object; when given, it replaces those arguments.
    progress : callable, optional
        ``progress(stage, detail)`` at the start of each stage
        (:mod:`fixturing.core.progress`).
    bonds : list of (int, int), optional
        Pairs of parts that move as one rigid body (``--bond``): their
        overlap is accepted and bilateral contacts join them.
    auto_bond : bool
        Apply the fastener rule (:mod:`fixturing.core.interference`).

    Returns
    -------
    AnalysisResult

    Raises
    ------
    InputError
        No movable part, nothing fixed, interpenetrating parts.
    """
    if options is not None:
        tol, require_fixed = options.tolerances, options.require_fixed
        backend, source = options.backend, options.source
        bonds, auto_bond = list(options.bonds), options.auto_bond
    timings: dict[str, float] = {}
    if not assembly.parts:
        raise InputError("the assembly has no solids")
    if not assembly.movable:
        raise InputError(all_fixed_message(assembly.parts))
    if require_fixed and not any(p.fixed for p in assembly.parts) and not extra_contacts:
        raise InputError(
            "nothing is fixed: mark the table or base plate as fixed "
            "(a Fixed property, a grounded joint, or --fixed NAME)"
        )
    explicit_gap = tol is not None and tol.gap > 0
    tol = tol or Tolerances()
    limit = gap_limit(assembly.parts, tol.max_gap_fraction)
    tol = tol.resolved(assembly.size, largest_gap=limit[0])  # a long model of thin parts
    gap_against_parts(assembly.parts, tol.gap, explicit_gap, tol.max_gap_fraction, limit)
    cr = find_contacts(assembly, tol, progress)
    timings["broad_phase"] = cr.seconds_broad
    timings["narrow_phase"] = cr.seconds_narrow
    contacts = list(cr.contacts)
    warnings: list[str] = []
    bonded = {tuple(sorted(p)) for p in (bonds or ())}
    report = InterferenceReport()
    if oracle is not None:
        t0 = time.perf_counter()
        notify(progress, "exact_checks")
        candidates = overlapping_pairs(assembly, cr.pairs, tol.penetration)
        deadline = exact_deadline(len(candidates) + len(cr.fallback_pairs))
        report = check_overlaps(assembly, candidates, oracle, tol, bonded, auto_bond, deadline)
        refused = report.of("refused")
        if refused:
            raise InterpenetrationError(refusal_message(assembly, refused, tol.gap))
        skipped_curved = []
        joined = bonded | {tuple(sorted((o.a, o.b))) for o in report.of("fastener")}
        for i, j in cr.fallback_pairs:
            if tuple(sorted((i, j))) in joined:
                continue  # one rigid body: no contact between them
            if deadline.expired():
                skipped_curved.append((i, j))
                continue
            contacts.extend(oracle.fallback_contacts(i, j, tol))
        timings["exact_checks"] = time.perf_counter() - t0
        warnings.extend(interference_warnings(assembly, report))
        if report.unchecked or skipped_curved:
            names = ", ".join(f"{assembly.parts[i].label}/{assembly.parts[j].label}"
                              for i, j in (report.unchecked + skipped_curved)[:6])
            warnings.append(
                f"the exact checks stopped at their budget of {deadline.seconds:.0f} s: "
                f"{len(report.unchecked)} pair(s) not checked for overlap and "
                f"{len(skipped_curved)} pair(s) of curved faces not checked for contact ({names}); "
                "the verdict may miss them (--time-limit gives more time)")
    elif cr.fallback_pairs:
        names = ", ".join(f"{assembly.parts[i].label}/{assembly.parts[j].label}" for i, j in cr.fallback_pairs)
        warnings.append(f"curved faces near each other were not checked exactly: {names}")
    boxes = {tuple(sorted((o.a, o.b))): o.box for o in report.overlaps}
    for i, j in sorted(bonded | {tuple(sorted((o.a, o.b))) for o in report.of("fastener")}):
        contacts = [c for c in contacts if {c.a, c.b} != {i, j}]
        contacts.extend(bond_contacts(assembly, i, j, boxes.get((i, j))))
    if extra_contacts:
        contacts.extend(extra_contacts)
    warnings.extend(friction_warnings(assembly.parts, assembly.friction))
    t0 = time.perf_counter()
    notify(progress, "lp", f"{len(contacts)} contacts")
    stab = analyze(assembly, contacts, tol, backend=backend)
    timings["lp"] = time.perf_counter() - t0
    warnings.extend(solve_warnings(stab.solves))
    return AnalysisResult(assembly=assembly, tolerances=tol, contacts=contacts, stability=stab,
                          timings=timings, source=source, warnings=warnings)


def fixture_needed(analysis: AnalysisResult, settings: SynthesisSettings) -> bool:
    """True unless gravity mode was asked for, the assembly stands, and no margin.

    ``fewest`` does not change the answer: the fewest fixels that hold an
    assembly that already stands under gravity are none, so ``--fewest``
    reports "no fixture needed" exactly when the run without it does.

    Parameters
    ----------
    analysis : AnalysisResult
    settings : SynthesisSettings

    Returns
    -------
    bool
    """
    return settings.mode != "gravity" or analysis.verdict == UNSTABLE or settings.margin > 0


def run_fixture(assembly: Assembly, options: FixtureOptions | None = None, *,
                oracle: GeometryOracle | None = None, progress=None) -> FixtureResult:
    """Analyse, and when a fixture is asked for, synthesise and verify one.

    Parameters
    ----------
    assembly : Assembly
    options : FixtureOptions, optional
    oracle : GeometryOracle, optional
    progress : callable, optional
        ``progress(stage, detail)`` at the start of each stage
        (:mod:`fixturing.core.progress`).

    Returns
    -------
    FixtureResult
        The analysis' timings gain ``candidates`` and ``synthesis``.

    Raises
    ------
    InputError
        As for :func:`run_analysis` (nothing fixed is allowed here: the
        fixture holds the parts).  When no face is open for fixels the
        synthesis is a failed result whose message says why.
    """
    options = options or FixtureOptions()
    res = run_analysis(assembly, options.tolerances, oracle=oracle, require_fixed=False,
                       backend=options.backend, source=options.source, progress=progress,
                       bonds=list(options.bonds), auto_bond=options.auto_bond)
    if not fixture_needed(res, options.synthesis):
        return FixtureResult(analysis=res)
    t0 = time.perf_counter()
    notify(progress, "candidates")
    between = [c for c in res.contacts if c.b >= 0]
    syn_opts = options.synthesis
    # Large frictionless gravity fixtures: regions are built only on the
    # faces the fixel LP's duals cannot price out (fixturing.core.face_pricing).
    lazy = pricing_applies(res.assembly, syn_opts.mode, syn_opts.fewest, syn_opts.form, syn_opts.elements,
                           syn_opts.margin, syn_opts.loads, options.backend,
                           sum(len(res.assembly.parts[i].planar_faces) for i in res.assembly.movable))
    cand = build_candidates(res.assembly, between, res.tolerances.gap, options.regions,
                            tol=res.tolerances, lazy=lazy)
    t_cand = time.perf_counter() - t0
    if cand.cut_short:
        res.warnings.append("time limit: " + cand.cut_short)
    if cand.thinned:
        res.warnings.append(cand.thinned)

    def advice(unheld: list[int]) -> list[str]:
        if cand.lazy is not None:
            cand.build_all()  # the reasons of faces never built (the advice names them)
        clr = options.regions.clearance
        used = clr if clr > 0 else 0.5 * typical_size(res.assembly)
        return no_fixture_advice(res.assembly, between, res.tolerances.gap, options.regions,
                                 used, unheld, cand.excluded)

    if res.assembly.movable and not cand.regions and not cand.samples and not cand.pending:
        # No face is open for fixels: no fixture exists (exit 3), for the reason given.
        reasons = sorted(set(cand.excluded.values())) or ["no faces"]
        if cand.cut_short:
            reasons = [cand.cut_short, *(r for r in reasons if r != "no faces")]
        res.timings["candidates"] = t_cand
        syn = SynthesisResult(
            ok=False, mode=options.synthesis.mode, fewest=options.synthesis.fewest, fixels=[],
            total_force=0.0, verification=None, unheld_parts=list(res.assembly.movable), solves=[],
            message="no fixture: no face is open for fixels (" + "; ".join(reasons) + ")")
        return FixtureResult(analysis=res, synthesis=syn, candidates=cand,
                             advice=advice([]))
    syn = synthesize(res.assembly, between, cand, res.tolerances, options.synthesis,
                     backend=options.backend, progress=progress)
    res.timings["candidates"] = t_cand
    res.timings["synthesis"] = syn.seconds
    return FixtureResult(analysis=res, synthesis=syn, candidates=cand,
                         advice=[] if syn.ok else advice(list(syn.unheld_parts)))


__all__ = [
    "AnalysisOptions",
    "AnalysisResult",
    "FixtureOptions",
    "FixtureResult",
    "GeometryOracle",
    "NEUTRAL",
    "STABLE",
    "UNSTABLE",
    "fixture_needed",
    "run_analysis",
    "run_fixture",
]

