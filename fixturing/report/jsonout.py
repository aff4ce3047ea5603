"""Machine-readable results (the JSON schema documented in the README)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .. import __version__
from ..core.pipeline import AnalysisResult
from ..core.words import describe_face, describe_motion

#: 2: friction (settings, per contact mu / tangential_N / utilisation,
#: min_mu_to_hold, held_by_friction, the failure motion's contact states).
SCHEMA_VERSION = 2


def _r(x, nd: int = 6):
    """Round floats (and nested lists of them) for stable, readable JSON."""
    if isinstance(x, np.ndarray):
        x = x.tolist()
    if isinstance(x, (list, tuple)):
        return [_r(v, nd) for v in x]
    if isinstance(x, float):
        if not math.isfinite(x):
            return None
        return round(x, nd)
    return x


def analysis_dict(res: AnalysisResult) -> dict:
    """The analysis as a JSON-ready dictionary.

    Parameters
    ----------
    res : AnalysisResult

    Returns
    -------
    dict
        See the README, section "JSON results".
    """
    asm = res.assembly
    parts = asm.parts
    st = res.stability
    forces = res.contact_forces()
    fr = st.friction
    util = fr.contact_utilisation(st.wrench) if fr is not None else None
    tang = _tangential(res) if fr is not None and fr.tangential is not None else None
    contacts = []
    for ci, (c, f) in enumerate(zip(res.contacts, forces)):
        if fr is None:
            mu, t_n, u = (asm.friction.fixel_mu if c.b < 0 else 0.0), None, None
        else:
            mu = float(fr.coefficients[ci])
            t_n = _r(tang[ci]) if tang is not None else None
            u = _r(float(util[ci])) if tang is not None else None
        if fr is None and st.forces is not None:
            t_n, u = _r(np.zeros(len(c.points))), 0.0
        contacts.append({
            "part_a": parts[c.a].name,
            "part_b": parts[c.b].name if c.b >= 0 else None,
            "kind": c.kind,
            "faces": [c.face_a, c.face_b],
            "normal": _r(c.normal),
            "points_mm": _r(c.points),
            "force_N": _r(f) if st.forces is not None else None,
            "mu": _r(mu),
            "tangential_N": t_n,
            "utilisation": u,
        })
    motion = None
    if st.motion:
        motion = {parts[m.part].name: {"v": _r(m.v), "w": _r(m.w),
                                       "text": describe_motion(res.assembly, m.part, m.v, m.w, res.contacts)}
                  for m in st.motion}
    free = None
    if st.free or st.coupled_free:
        free = {}
        for fm in st.free:
            free.setdefault(parts[fm.part].name, []).append(
                {"kind": fm.kind, "direction": _r(fm.direction), "text": fm.text})
        for p in st.coupled_free:
            free.setdefault(parts[p].name, []).append(
                {"kind": "coupled", "direction": None, "text": "moves with other parts"})
    weight = float(sum(p.mass for p in parts if not p.fixed) * np.linalg.norm(asm.gravity))
    return {
        "schema": "fixturing.analysis",
        "version": SCHEMA_VERSION,
        "fixturing_version": __version__,
        "source": res.source,
        "verdict": st.verdict,
        "summary": res.summary(),
        "tolerance": _r(res.tolerances.as_dict()),
        "friction": _friction_settings(asm),
        "min_mu_to_hold": _r(fr.min_mu_to_hold, 9) if fr is not None else None,
        "min_mu_undecided": bool(fr.min_mu_undecided) if fr is not None else False,
        **({"min_mu_fails_at_any": bool(fr.fails_at_any_mu)} if fr is not None else {}),
        "held_by_friction": ({parts[p].name: n for p, n in fr.held_by_friction.items()}
                             if fr is not None else {}),
        "failure": _failure(res) if fr is not None and st.motion else None,
        "gravity": _r(asm.gravity),
        "parts": [
            {"name": p.name, "label": p.label, "object": p.object_name, "fixed": p.fixed,
             "mass_kg": _r(p.mass if not p.fixed else p.mass, 9), "com_mm": _r(p.com),
             "volume_mm3": _r(p.volume, 3)}
            for p in parts
        ],
        "contacts": contacts,
        "motion": motion,
        "free_directions": free,
        "equilibrium": {
            "residual": _r(st.residual, 12),
            "total_weight_N": _r(weight, 9),
            "total_contact_force_N": _r(float(st.forces.sum()), 9) if st.forces is not None else None,
        },
        "solver": [_r(s) for s in st.solves],
        "timing_s": _r(res.timings),
        "warnings": list(res.warnings),
    }


def finite(x):
    """``x`` with every non-finite float (NaN, inf) replaced by None, recursively."""
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [finite(v) for v in x]
    if isinstance(x, np.ndarray):
        return finite(x.tolist())
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def dumps(data: dict) -> str:
    """Strict JSON text of ``data`` (never a bare ``NaN`` or ``Infinity``)."""
    return json.dumps(finite(data), indent=2, sort_keys=False, allow_nan=False) + "\n"


def _friction_settings(asm) -> dict:
    out = asm.friction.as_dict()
    out["frictionless"] = bool(asm.frictionless)
    out["parts_with_friction"] = {p.name: p.friction for p in asm.parts if p.friction is not None}
    return out


def _tangential(res: AnalysisResult) -> list[np.ndarray]:
    """Per contact, the tangential force magnitude (N) at each point."""
    fr = res.stability.friction
    out = [np.zeros(len(c.points)) for c in res.contacts]
    cursor: dict[int, int] = {}
    for i, ci in enumerate(res.stability.wrench.point_contact):
        k = cursor.get(ci, 0)
        out[ci][k] = fr.tangential[i]
        cursor[ci] = k + 1
    return out


def _failure(res: AnalysisResult) -> dict:
    """The failure motion's contacts: which slide, which open (lift off), which rock."""
    parts = res.assembly.parts
    rows = []
    for s in res.stability.friction.states:
        rows.append({"contact": s.contact, "part": parts[s.part].name,
                     "other": parts[s.other].name if s.other >= 0 else None,
                     "state": s.state, "direction": _r(s.direction),
                     "points_open": s.points_open, "points": s.points, "text": s.text})
    return {
        "contacts": rows,
        "sliding": [r["contact"] for r in rows if r["state"] == "slides"],
        "opening": [r["contact"] for r in rows if r["state"] in ("opens", "rocks")],
    }


def write_json(data: dict, path: str | Path) -> Path:
    """Write ``data`` as indented, strict JSON, creating parent folders.

    Write it through :func:`fixturing.api.write_outputs` to have it
    replaced atomically.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = dumps(data)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
    return path


def _fixel_friction(before: AnalysisResult, f) -> dict:
    """A fixel's friction fields: coefficient, tangential force and utilisation (with friction only)."""
    if before.assembly.frictionless:
        return {}
    return {"mu": before.assembly.friction.fixel_mu, "tangential_N": _r(getattr(f, "tangential", None), 9),
            "utilisation": _r(getattr(f, "utilisation", None), 9),
            "needed_for": list(f.needed_for) if getattr(f, "needed_for", None) is not None else None}


def fixture_dict(before: AnalysisResult, syn, settings: dict | None = None) -> dict:
    """The analysis plus the fixture as a JSON-ready dictionary.

    Parameters
    ----------
    before : AnalysisResult
        The analysis of the assembly without fixels.
    syn : SynthesisResult or None
        None when the assembly needed no fixture.
    settings : dict, optional
        Synthesis and region settings, reported as given.
    """
    data = analysis_dict(before)
    data["schema"] = "fixturing.fixture"
    data["verdict_before"] = data["verdict"]
    parts = before.assembly.parts
    if syn is None:
        data.update({"mode": (settings or {}).get("mode"), "fixture_needed": False, "fixels": [],
                     "verification": None, "synthesis": None, "settings": settings or {}})
        return data
    ver = syn.verification
    data.update({
        "mode": syn.mode,
        "fewest": syn.fewest,
        "fixture_needed": True,
        "fixture_found": bool(syn.ok),
        "message": syn.message,
        "fixels": [
            {"part": parts[f.part].name, "label": parts[f.part].label, "face": f.face,
             "face_text": describe_face(before.assembly, parts[f.part], f.face),
             "point_mm": _r(f.point), "normal": _r(f.normal), "force_N": _r(f.force, 9),
             "region": f.region, "st_mm": _r(f.st), **_fixel_friction(before, f)}
            for f in syn.fixels
        ],
        "rejected_fixels": [
            {"part": parts[f.part].name, "face": f.face, "point_mm": _r(f.point),
             "normal": _r(f.normal), "force_N": _r(f.force, 9)}
            for f in syn.rejected
        ],
        "total_fixel_force_N": _r(syn.total_force, 9),
        "unheld_parts": [parts[p].name for p in syn.unheld_parts],
        "verification": None if ver is None else {
            "ok": ver.ok, "verdict_after": ver.verdict, "free_directions": ver.free_text,
            "residual": _r(ver.residual, 12), "load_cases_held": ver.cases_held,
            "load_cases": ver.cases_total, "fixels_on_faces": ver.on_face,
            "fixels_in_regions": ver.in_region, "fixels_outside_other_parts": ver.outside_parts,
            "messages": ver.messages,
        },
        "synthesis": {
            "regions": syn.n_regions, "samples": syn.n_samples, "lp_fixel_count": syn.lp_fixel_count,
            "mip_gap": _r(syn.mip_gap), "seconds": _r(syn.seconds), "solves": [_r(s) for s in syn.solves],
        },
        "settings": settings or {},
    })
    if getattr(syn, "elements", None) or getattr(syn, "rejected_elements", None) \
            or (settings or {}).get("elements"):
        from ..core.elements import element_dict

        data["elements"] = [element_dict(before.assembly, e) for e in syn.elements]
        data["rejected_elements"] = [element_dict(before.assembly, e) for e in syn.rejected_elements]
    data["verdict_after"] = ver.verdict if ver is not None else None
    return data


__all__ = ["SCHEMA_VERSION", "analysis_dict", "fixture_dict", "write_json"]
