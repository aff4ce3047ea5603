"""What to try when no fixture exists: the values that decided it, and other values.

"No fixture" alone leaves the user guessing.  What decides it is which
faces may carry fixels: the approach clearance (automatic unless given),
forbidden faces and parts, approach sides and the tip radius.  The advice
names the clearance used, the faces left out on the parts that could not
be held (by reason), the forbidden ones among them, and a smaller
clearance that would open more faces, found by building the candidates
again with it (geometry only, no LP).
"""

from __future__ import annotations

from dataclasses import replace

from . import budget
from .model import Assembly, Contact
from .regions import RegionSettings, build_candidates

#: Smaller clearances tried, as fractions of the one used.
CLEARANCE_STEPS = (0.5, 0.25, 0.1)


def _faces_by_reason(assembly: Assembly, excluded: dict[str, str], parts: list[int]) -> list[str]:
    out = []
    for i in parts:
        p = assembly.parts[i]
        if excluded.get(p.name) == "part forbidden":
            out.append(f"{p.label}: the whole part is forbidden")
            continue
        reasons: dict[str, list[str]] = {}
        for key, why in excluded.items():
            name, _, face = key.rpartition(".")
            if name == p.name and face.startswith("Face"):
                reasons.setdefault(why, []).append(face)
        if reasons:
            bits = []
            for why, faces in reasons.items():
                shown = ", ".join(faces[:6]) + (f" and {len(faces) - 6} more" if len(faces) > 6 else "")
                bits.append(f"{len(faces)} {why} ({shown})")
            out.append(f"{p.label}: faces left out: " + "; ".join(bits))
    return out


def no_fixture_advice(assembly: Assembly, contacts: list[Contact], gap: float,
                      settings: RegionSettings, clearance_used: float, unheld: list[int],
                      excluded: dict[str, str]) -> list[str]:
    """Lines of advice for a fixture that does not exist.

    Parameters
    ----------
    assembly : Assembly
    contacts : list of Contact
        The contacts between parts (as given to the candidate builder).
    gap : float
        Gap tolerance (mm).
    settings : RegionSettings
        The settings that were used.
    clearance_used : float
        The approach clearance in force (mm), automatic or given.
    unheld : list of int
        Parts that could not be held (all movable parts when unknown).
    excluded : dict
        ``CandidateSet.excluded`` of the run.

    Returns
    -------
    list of str
    """
    parts = list(unheld) or list(assembly.movable)
    auto = not (settings.clearance > 0)
    out = [f"the approach clearance was {clearance_used:.3g} mm"
           + (" (automatic: half a typical part size)" if auto else " (--clearance)")]
    out.extend(_faces_by_reason(assembly, excluded, parts))
    forbidden = [k for k, why in excluded.items() if why in ("face forbidden", "part forbidden")
                 and any(k == assembly.parts[i].name or k.startswith(assembly.parts[i].name + ".")
                         for i in parts)]
    if forbidden:
        out.append("forbidden faces on these parts: " + ", ".join(forbidden[:8])
                   + ("..." if len(forbidden) > 8 else "") + " (allowing them may give a fixture)")
    base = _open_faces(assembly, contacts, gap, settings, parts, clearance_used)
    for f in CLEARANCE_STEPS:
        c = clearance_used * f
        more = None if base is None else _open_faces(assembly, contacts, gap, settings, parts, c)
        if more is None:
            out.append("the time limit left no time to try smaller clearances")
            break
        if more - base > 0:
            out.append(f"with --clearance {c:.3g} mm, {more - base} more face(s) of these parts "
                       "are open to a fixel: try it")
            break
    else:
        out.append("a smaller --clearance opens no further face of these parts")
    if settings.tip_radius > 0 and any("tip radius" in why for why in excluded.values()):
        out.append(f"some faces are too small for the tip radius {settings.tip_radius:g} mm: try a smaller --tip-radius")
    if settings.approach:
        out.append("only the approach sides " + " ".join(settings.approach) + " were allowed")
    return out


def _open_faces(assembly, contacts, gap, settings, parts, clearance) -> int | None:
    """Faces of ``parts`` open to a fixel with this clearance (None: the time limit cut it short)."""
    left = budget.remaining()
    if left is not None and left <= 0:
        return None
    cand = build_candidates(assembly, contacts, gap, replace(settings, clearance=max(clearance, 1e-6)))
    if cand.cut_short:
        return None
    faces = {(r.part, r.face) for r in cand.regions if r.part in parts}
    faces |= {(s.part, s.face) for s in cand.samples if s.part in parts}
    return len(faces)
