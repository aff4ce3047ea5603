"""Self-contained HTML reports of an analysis and of a fixture.

One file holds everything: the CSS is inline, pictures are embedded as
base64 PNG data URIs, and nothing is loaded from elsewhere (no scripts, no
fonts, no links), so the report can be mailed or archived as it is.  The
numbers are those of :mod:`fixturing.report.jsonout`.
"""

from __future__ import annotations

import base64
import html
import math
import tempfile
from datetime import datetime
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from .. import __version__
from ..core.words import describe_face, describe_motion
from ..core.pipeline import AnalysisResult
from ..core.stability import NEUTRAL, STABLE, UNSTABLE
from ..core.wording import fall_phrase, free_groups, group_phrases, join_phrases, name_list

_CSS = """
body { font-family: "DejaVu Sans", "Segoe UI", Helvetica, Arial, sans-serif; color: #222;
       margin: 0 auto; max-width: 1100px; padding: 1.2em 1.5em 3em; line-height: 1.4; }
h1 { font-size: 1.6em; margin: 0 0 .2em; }
h2 { font-size: 1.2em; margin: 1.8em 0 .5em; border-bottom: 1px solid #ccc; padding-bottom: .2em; }
p.sub { color: #666; margin: 0 0 1em; }
.verdicts { display: flex; gap: 1em; align-items: stretch; flex-wrap: wrap; margin: 1em 0; }
.verdict { flex: 1 1 300px; border-radius: 8px; padding: .8em 1.1em; border: 2px solid; }
.verdict .when { font-size: .85em; text-transform: uppercase; letter-spacing: .08em; color: #555; }
.verdict .word { font-size: 2.4em; font-weight: bold; letter-spacing: .03em; }
.verdict p { margin: .3em 0 0; }
.stable { border-color: #2e7d32; background: #edf7ee; } .stable .word { color: #2e7d32; }
.neutral { border-color: #b26a00; background: #fff6e5; } .neutral .word { color: #b26a00; }
.unstable { border-color: #c62828; background: #fdecea; } .unstable .word { color: #c62828; }
.none { border-color: #777; background: #f4f4f4; } .none .word { color: #555; }
.figures { display: flex; flex-direction: column; gap: 1em; }
figure { margin: 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #555; font-size: .9em; }
table { border-collapse: collapse; font-size: .88em; margin: .3em 0 .8em; }
th, td { border: 1px solid #d4d4d4; padding: .25em .55em; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tfoot td { font-weight: bold; background: #fafafa; }
.pass { color: #2e7d32; font-weight: bold; } .fail { color: #c62828; font-weight: bold; }
.note { color: #666; font-size: .9em; }
ul.warn li { color: #8a4b00; }
details > summary { cursor: pointer; color: #444; margin: .3em 0; }
.kv th { width: 16em; }
"""

_STAGE_WORDS = {
    "read_and_face_data": "reading the model and its faces",
    "broad_phase": "contacts: broad phase",
    "narrow_phase": "contacts: narrow phase",
    "exact_checks": "exact overlap and curved-face checks",
    "lp": "stability LPs",
    "candidates": "candidate regions",
    "synthesis": "fixel synthesis and verification",
}

_VERDICT_WORDS = {STABLE: "STABLE", NEUTRAL: "NEUTRAL", UNSTABLE: "UNSTABLE"}


# ---------------------------------------------------------------------------
# Formatting


def _e(value: Any) -> str:
    """Escaped text of ``value`` for HTML content and attributes."""
    return html.escape(str(value), quote=True)


def format_force(value: float | None) -> str:
    """Force in N as shown in the reports (5 significant digits).

    Values below 1e-9 N in magnitude (solver round-off) are shown as ``0``;
    None and non-finite values as a dash.
    """
    if value is None or not math.isfinite(value):
        return "\u2013"
    if abs(value) < 1e-9:
        return "0"
    return f"{value:.5g}"


def _num(value: float | None, fmt: str = ".4g") -> str:
    if value is None:
        return "\u2013"
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return "\u2013"
    return format(v, fmt)


def _vec(v: Sequence[float], fmt: str = ".3f") -> str:
    return "(" + ", ".join(format(0.0 if abs(float(x)) < 5e-13 else float(x), fmt) for x in v) + ")"


def _setting(value: Any) -> str:
    if value is None:
        return "default"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return ", ".join(str(v) for v in value) if value else "none"
    if isinstance(value, float):
        return _num(value, ".6g")
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_setting(v)}" for k, v in value.items()) or "none"
    return str(value)


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]], *, table_id: str = "",
           numeric: Sequence[int] = (), foot: Sequence[Any] | None = None) -> str:
    """An HTML table; cells are escaped, columns in ``numeric`` right-aligned."""
    num = set(numeric)
    out = [f'<table id="{_e(table_id)}">' if table_id else "<table>", "<thead><tr>"]
    out += [f"<th>{_e(h)}</th>" for h in header]
    out.append("</tr></thead><tbody>")
    for row in rows:
        out.append("<tr>" + "".join(
            f'<td class="num">{_e(c)}</td>' if k in num else f"<td>{_e(c)}</td>"
            for k, c in enumerate(row)) + "</tr>")
    out.append("</tbody>")
    if foot is not None:
        out.append("<tfoot><tr>" + "".join(
            f'<td class="num">{_e(c)}</td>' if k in num else f"<td>{_e(c)}</td>"
            for k, c in enumerate(foot)) + "</tr></tfoot>")
    out.append("</table>")
    return "".join(out)


def _kv_table(items: Iterable[tuple[str, Any]], table_id: str = "") -> str:
    rows = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in items)
    ident = f' id="{_e(table_id)}"' if table_id else ""
    return f'<table class="kv"{ident}><tbody>{rows}</tbody></table>'


#: Per-part tables with more rows than this are collapsed (``<details>``).
COLLAPSE_ROWS = 20


def _collapsed(what: str, n_rows: int, table: str, always: bool = False) -> str:
    """``table`` inside a closed ``<details>`` when it is long (or ``always``)."""
    if not always and n_rows <= COLLAPSE_ROWS:
        return table
    return f"<details><summary>{_e(what)} ({n_rows} rows)</summary>{table}</details>"


def _groups_table(assembly, groups, table_id: str, fall: bool = False) -> str:
    """One row per group of parts sharing a motion: count, motion, a few names."""
    rows = []
    for g in groups:
        motion = g.phrases[0] if fall else ("also " if g.also else "") + "can " + join_phrases(g.phrases)
        rows.append((len(g.parts), motion, name_list(assembly, g.parts, 4)))
    return _table(("parts", "motion", "which"), rows, table_id=table_id, numeric=(0,))


def _verdict_box(when: str, verdict: str | None, word: str, text: str) -> str:
    cls = verdict if verdict in _VERDICT_WORDS else "none"
    return (f'<div class="verdict {cls}"><div class="when">{_e(when)}</div>'
            f'<div class="word">{_e(word)}</div><p>{_e(text)}</p></div>')


def _pass(ok: bool) -> str:
    return '<span class="pass">pass</span>' if ok else '<span class="fail">fail</span>'


# ---------------------------------------------------------------------------
# Pictures


def _img(png: Path, caption: str, show_caption: bool = True) -> str:
    """A figure with the PNG file embedded as a data URI."""
    data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
    cap = f"<figcaption>{_e(caption)}</figcaption>" if show_caption else ""
    return f'<figure><img src="data:image/png;base64,{data}" alt="{_e(caption)}">{cap}</figure>'


def _default_pictures(before: AnalysisResult, syn) -> tuple[list[str], str]:
    """Render the standard pictures; returns figure HTML and a note."""
    try:
        from .render import render_assembly
    except ImportError:  # pragma: no cover - render has no hard imports
        return [], "Pictures need matplotlib, which is not installed."
    asm = before.assembly
    name = Path(before.source).name if before.source else "assembly"
    jobs: list[tuple[str, dict]] = []
    between = [c for c in before.contacts if c.b >= 0]
    if syn is not None and syn.fixels:
        cap = f"{name}: {len(syn.fixels)} fixels ({syn.mode} mode), colour = force in the gravity case"
        jobs.append((cap, {"fixels": syn.fixels, "contacts": between,
                           **({"elements": syn.elements} if getattr(syn, "elements", None) else {})}))
    elif syn is not None and getattr(syn, "elements", None):
        cap = f"{name}: {len(syn.elements)} line and plane elements ({syn.mode} mode)"
        jobs.append((cap, {"elements": syn.elements, "contacts": between}))
    if before.verdict == UNSTABLE and before.stability.motion:
        jobs.append((f"{name} without fixture: fall-down motion",
                     {"motion": before.stability.motion, "contacts": between}))
    if not jobs:
        jobs.append((f"{name}: parts and contact points", {"contacts": between}))
    util = _point_utilisation(before, between)
    if util is not None:
        for cap, kw in jobs:
            if kw.get("contacts") is between and "motion" not in kw and "fixels" not in kw:
                kw["utilisation"] = util
    figures = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for k, (cap, kw) in enumerate(jobs):
                png = render_assembly(asm, path=Path(tmp) / f"view{k}.png", title=cap, **kw)
                figures.append(_img(png, cap, show_caption=False))  # the title is in the picture
    except ImportError:
        return [], "Pictures need matplotlib, which is not installed."
    return figures, ""


def _pictures_html(before: AnalysisResult, syn, pictures: list[Path] | None,
                   extra: list[Path] | None = None) -> str:
    if pictures is None:
        figures, note = _default_pictures(before, syn)
    else:
        figures, note = [_img(p, Path(p).stem) for p in pictures], ""
    figures += [_img(p, Path(p).stem.replace("_", " ")) for p in (extra or [])]
    body = '<div class="figures">' + "".join(figures) + "</div>" if figures else ""
    if note:
        body += f'<p class="note">{_e(note)}</p>'
    return "<h2>Pictures</h2>" + body if body else ""


# ---------------------------------------------------------------------------
# Sections


def _parts_section(res: AnalysisResult) -> str:
    rows = [(p.name, p.label, "yes" if p.fixed else "no", _num(p.mass, ".6g"), _vec(p.com),
             _num(p.volume, ".6g"))
            for p in res.assembly.parts]
    return "<h2>Parts</h2>" + _collapsed("every part", len(rows), _table(
        ("name", "label", "fixed", "mass kg", "COM mm", "volume mm\u00b3"),
        rows, table_id="parts", numeric=(3, 4, 5)))


def _contacts_section(res: AnalysisResult) -> str:
    parts = res.assembly.parts
    have = res.stability.forces is not None
    forces = res.contact_forces()
    rows = []
    for k, (c, f) in enumerate(zip(res.contacts, forces), start=1):
        b = parts[c.b].label if c.b >= 0 else "fixture"
        faces = " / ".join(x for x in (c.face_a, c.face_b) if x) or "\u2013"
        rows.append((k, parts[c.a].label, b, c.kind, faces, len(c.points),
                     format_force(float(f.sum())) if have else "\u2013"))
    if not rows:
        return "<h2>Contacts</h2><p>No contacts were found.</p>"
    note = ("Forces are the equilibrium contact forces of the analysis (one solution of the "
            "force LP; frictionless contacts carry only compression)." if have else
            "No contact forces: without a fixture the assembly has no equilibrium.")
    total = float(res.stability.forces.sum()) if have else None
    foot = ("", "total", "", "", "", sum(len(c.points) for c in res.contacts), format_force(total))
    return ("<h2>Contacts</h2>" + f'<p class="note">{_e(note)}</p>'
            + _collapsed("every contact", len(rows), _table(
                ("#", "part a", "part b", "kind", "faces", "points", "total force N"), rows,
                table_id="contacts", numeric=(0, 5, 6), foot=foot)))


def _point_utilisation(res: AnalysisResult, shown: list) -> list[float] | None:
    """Friction utilisation of every point of the contacts ``shown`` (None without friction)."""
    fr = res.stability.friction
    if fr is None or fr.utilisation is None:
        return None
    per_contact: dict[int, list[float]] = {}
    for i, ci in enumerate(res.stability.wrench.point_contact):
        per_contact.setdefault(int(ci), []).append(float(fr.utilisation[i]))
    index = {id(c): k for k, c in enumerate(res.contacts)}
    out: list[float] = []
    for c in shown:
        out.extend(per_contact.get(index.get(id(c), -1), [0.0] * len(c.points)))
    return out


def _friction_section(res: AnalysisResult) -> str:
    """Contacts closest to slipping, and the failure motion's contact states."""
    st = res.stability
    fr = st.friction
    if fr is None:
        return ""
    parts = res.assembly.parts
    out = "<h2>Friction</h2>"
    mm = fr.min_mu_to_hold
    words = ("stands without friction" if mm == 0 else
             "not found (see the warnings)" if mm is None and fr.min_mu_undecided else
             "none: it falls without slipping where friction acts (at any coefficient)" if mm is None and fr.fails_at_any_mu else
             "no coefficient up to 10 holds it" if mm is None else f"{mm:.6g}")
    out += _kv_table([("smallest coefficient that holds", words)] + [
        (f"{parts[p].label} held by friction", f"at {n} contact{'s' if n != 1 else ''}")
        for p, n in fr.held_by_friction.items()], "friction")
    if fr.utilisation is not None:
        util = fr.contact_utilisation(st.wrench)
        vecs = res.contact_force_vectors()
        order = [k for k in np.argsort(-np.nan_to_num(util, posinf=1e9)) if fr.coefficients[k] > 0][:10]
        rows = []
        for k in order:
            c = res.contacts[k]
            f = vecs[k]
            fn = f @ c.normal
            ft = np.linalg.norm(f - np.outer(fn, c.normal), axis=1)
            b = parts[c.b].label if c.b >= 0 else "fixel"
            rows.append((k + 1, parts[c.a].label, b, _num(float(fr.coefficients[k]), ".3g"),
                         format_force(float(fn.sum())), format_force(float(ft.sum())),
                         _num(float(util[k]), ".3f")))
        if rows:
            out += ("<h3>Contacts closest to slipping</h3>"
                    '<p class="note">Utilisation is |f_t| / (mu f_n) at the most loaded point of the '
                    "contact: 1 means about to slip (one equilibrium of the force LP; forces are "
                    "statically indeterminate).</p>"
                    + _table(("#", "part a", "part b", "mu", "normal N", "tangential N", "utilisation"),
                             rows, table_id="slipping", numeric=(0, 3, 4, 5, 6)))
    if fr.states:
        rows = [(parts[s.part].label, "fixel" if s.other < 0 else parts[s.other].label, s.state, s.text)
                for s in fr.states]
        out += ("<h3>How it fails</h3>"
                '<p class="note">The contacts of the failure motion (the dual certificate of the '
                "force LP): sliding contacts, contacts that lift off, and contacts that tip.</p>"
                + _table(("part", "on", "state", "description"), rows, table_id="failure"))
    return out


def _motion_section(res: AnalysisResult) -> str:
    st = res.stability
    asm = res.assembly
    parts = asm.parts
    out = ""
    if st.motion:
        per = {m.part: [fall_phrase(m.v, m.w, parts[m.part].size)] for m in st.motion}
        rows = [(parts[m.part].label, describe_motion(res.assembly, m.part, m.v, m.w, res.contacts),
                 _vec(m.v, ".3f"), _vec(m.w, ".4g")) for m in st.motion]
        out += ("<h2>Fall-down motion</h2>"
                '<p class="note">A motion that lowers the weight without pushing into any contact '
                "(velocities normalised; angular velocity in rad per unit time and mm). Parts "
                "are grouped by the main direction of their motion.</p>"
                + _groups_table(asm, group_phrases(per), "motion-groups", fall=True)
                + _collapsed("every moving part", len(rows), _table(
                    ("part", "how it falls", "COM velocity v", "angular velocity w"), rows, table_id="motion"),
                    always=len(rows) > 3))
    free = [(parts[f.part].label, f.kind, f.text) for f in st.free]
    free += [(parts[p].label, "coupled", "moves with other parts") for p in st.coupled_free]
    if free:
        out += ("<h2>Zero-work motions</h2>"
                + _groups_table(asm, free_groups(asm, st.free, st.coupled_free), "free-groups")
                + _collapsed("every free motion of every part", len(free),
                             _table(("part", "kind", "description"), free, table_id="free"),
                             always=len(free) > 3))
    return out


def _tolerance_items(res: AnalysisResult) -> list[tuple[str, str]]:
    units = {"gap": "mm", "penetration": "mm", "area": "mm\u00b2", "angle_deg": "degrees"}
    items = []
    for k, v in res.tolerances.as_dict().items():
        unit = units.get(k, "")
        items.append((f"tolerance: {k}", (_num(v, ".6g") + (" " + unit if unit else ""))))
    items.append(("gravity m/s\u00b2", _vec(res.assembly.gravity, ".5g")))
    fr = res.assembly.friction
    if res.assembly.frictionless:
        items.append(("friction", "none (frictionless contacts)"))
    else:
        items.append(("friction: mu (default)", _num(fr.mu, ".6g")))
        items.append(("friction: fixel mu", _num(fr.fixel_mu, ".6g")))
        items.append(("friction: cone", f"{fr.edges} edges, {'inscribed' if fr.inscribed else 'circumscribed'}"))
        own = [f"{p.label}: {p.friction:g}" for p in res.assembly.parts if p.friction is not None]
        if own:
            items.append(("friction: parts' own", ", ".join(own)))
    return items


def _solver_section(res: AnalysisResult, syn) -> str:
    rows = []
    stages = [("analysis", res.stability.solves)]
    if syn is not None:
        stages.append(("synthesis", syn.solves))
    for stage, solves in stages:
        for s in solves:
            rows.append((stage, s.get("lp", ""), s.get("status", ""), s.get("solver", ""),
                         s.get("variables", ""), s.get("rows", ""), s.get("nonzeros", ""),
                         s.get("integers", ""), _num(s.get("seconds"), ".4f"),
                         s.get("iterations", ""), _num(s.get("mip_gap"), ".3g") if "mip_gap" in s else "\u2013"))
    if not rows:
        return ""
    return "<h2>Solver statistics</h2>" + _table(
        ("stage", "LP", "status", "solver", "variables", "rows", "nonzeros", "integers",
         "seconds", "iterations", "MIP gap"), rows, table_id="solver", numeric=(4, 5, 6, 7, 8, 9, 10))


def _timing_section(res: AnalysisResult, syn) -> str:
    timings = dict(res.timings)
    if syn is not None and "synthesis" not in timings:
        timings["synthesis"] = syn.seconds
    if not timings:
        return ""
    rows = [(_STAGE_WORDS.get(k, k.replace("_", " ")), _num(v, ".4f")) for k, v in timings.items()]
    total = sum(float(v) for v in timings.values() if isinstance(v, (int, float)))
    return "<h2>Timings</h2>" + _table(("stage", "seconds"), rows, table_id="timings", numeric=(1,),
                                       foot=("total", _num(total, ".4f")))


def _warnings(res: AnalysisResult) -> str:
    if not res.warnings:
        return ""
    return "<h2>Warnings</h2><ul class=\"warn\">" + "".join(f"<li>{_e(w)}</li>" for w in res.warnings) + "</ul>"


def _fixels_section(res: AnalysisResult, syn) -> str:
    parts = res.assembly.parts
    if not syn.fixels:
        return "<h2>Fixels</h2><p>No fixels.</p>"
    rows = [(k, parts[f.part].label, f.face, describe_face(res.assembly, parts[f.part], f.face),
             _vec(f.point), _vec(f.normal, ".4f"), format_force(f.force))
            for k, f in enumerate(syn.fixels, start=1)]
    foot = ("", "total", "", "", "", "", format_force(syn.total_force))
    return ("<h2>Fixels</h2>"
            '<p class="note">Fixture contact points; the normal is the direction of the force on the '
            "part, the force is the one needed in the gravity load case (other load cases may load "
            "the other fixels).</p>"
            + _table(("#", "part", "face", "where", "point mm", "normal", "force N"), rows,
                     table_id="fixels", numeric=(0, 4, 5, 6), foot=foot))


def _elements_section(res: AnalysisResult, syn) -> str:
    parts = res.assembly.parts
    rows = [(f"E{k}", parts[e.part].label, e.face, f"{e.kind} ({e.form})", len(e.points),
             _vec(e.centre), _vec(e.normal, ".4f"), format_force(e.force))
            for k, e in enumerate(syn.elements, start=1)]
    return ("<h2>Line and plane elements</h2>"
            '<p class="note">Locator bars and V-blocks (line elements), support plates and three '
            "coplanar pins (plane elements); the centre and mean normal of each element's contact "
            "points, and its total force in the gravity load case.</p>"
            + _table(("#", "part", "face", "element", "points", "centre mm", "normal", "force N"),
                     rows, table_id="elements", numeric=(4, 5, 6, 7)))


def _verification_section(syn) -> str:
    ver = syn.verification
    if ver is None:
        return ""
    still_free = any(m.startswith("parts can still move") for m in ver.messages)
    verdict_ok = ver.verdict == STABLE or (ver.verdict == NEUTRAL and not still_free)
    verdict_text = ver.verdict if ver.verdict != NEUTRAL else "neutral (level sliding only)" if verdict_ok else "neutral"
    resid_ok = math.isfinite(ver.residual) and ver.residual <= 1e-6
    what = " and element" if getattr(syn, "elements", None) else ""
    checks = [
        ("stability with the fixels", verdict_text, verdict_ok),
        ("equilibrium residual", _num(ver.residual, ".3g"), resid_ok),
        ("load cases held", f"{ver.cases_held} of {ver.cases_total}", ver.cases_held == ver.cases_total),
        (f"every fixel{what} on its face", "yes" if ver.on_face else "no", ver.on_face),
        (f"every fixel{what} inside its region", "yes" if ver.in_region else "no", ver.in_region),
        ("overall", "verified" if ver.ok else "not verified", ver.ok),
    ]
    rows = "".join(f"<tr><td>{_e(a)}</td><td>{_e(b)}</td><td>{_pass(c)}</td></tr>" for a, b, c in checks)
    out = ('<h2>Verification</h2><table id="verification"><thead><tr><th>check</th><th>result</th>'
           f"<th>pass/fail</th></tr></thead><tbody>{rows}</tbody></table>")
    if ver.free_text:
        same: dict[str, list[str]] = {}
        for label, text in ver.free_text.items():
            same.setdefault(text, []).append(label)
        words = [(", ".join(labels) if len(labels) <= 3 else
                  f"{len(labels)} parts ({', '.join(labels[:2])}, ... and {len(labels) - 2} more)")
                 + f" {text}" for text, labels in sorted(same.items(), key=lambda kv: -len(kv[1]))]
        out += "<p>Remaining free motions: " + _e("; ".join(words[:8])) + (
            f"; and {len(words) - 8} more groups" if len(words) > 8 else "") + "</p>"
    if ver.messages:
        out += '<ul class="warn">' + "".join(f"<li>{_e(m)}</li>" for m in ver.messages) + "</ul>"
    return out


def _synthesis_items(res: AnalysisResult, syn) -> list[tuple[str, str]]:
    parts = res.assembly.parts
    items = [("mode", syn.mode), ("fewest fixels", "yes" if syn.fewest else "no"),
             ("result", syn.message or ("fixture found" if syn.ok else "no fixture")),
             ("fixels", str(len(syn.fixels))), ("total fixel force N", format_force(syn.total_force)),
             ("candidate regions", str(syn.n_regions)), ("curved-face samples", str(syn.n_samples))]
    if syn.lp_fixel_count is not None:
        items.append(("fixels without the fewest option", str(syn.lp_fixel_count)))
    if syn.fewest:
        items.append(("MIP gap", _num(syn.mip_gap, ".3g")))
    if syn.unheld_parts:
        items.append(("parts that cannot be held", ", ".join(parts[p].label for p in syn.unheld_parts)))
    items.append(("seconds", _num(syn.seconds, ".4f")))
    return items


def _header(title: str, res: AnalysisResult, now: datetime | None) -> tuple[str, str]:
    """The ``<head>`` content and the heading block of a report."""
    when = (now or datetime.now().astimezone()).strftime("%Y-%m-%d %H:%M")
    source = res.source or "(unnamed assembly)"
    asm = res.assembly
    n_mov = len(asm.movable)
    weight = float(sum(p.mass for p in asm.parts if not p.fixed) * np.linalg.norm(asm.gravity))
    head = (f"<title>{_e(title)}: {_e(Path(source).name if res.source else source)}</title>"
            f'<meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<style>{_CSS}</style>")
    body = (f"<h1>{_e(title)}: {_e(source)}</h1>"
            f'<p class="sub">{_e(when)} \u00b7 Fixturing {_e(__version__)} \u00b7 '
            f"{len(asm.parts)} parts ({n_mov} movable) \u00b7 {len(res.contacts)} contacts \u00b7 "
            f"weight of the movable parts {_e(format_force(weight))} N</p>")
    return head, body


def _page(head: str, body: str) -> str:
    return f'<!DOCTYPE html>\n<html lang="en"><head>{head}</head><body>\n{body}\n</body></html>\n'


def _write(path: str | Path, text: str) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------------------
# Public API


def write_html(
    path: str | Path,
    before: AnalysisResult,
    syn,
    *,
    settings: dict,
    pictures: list[Path] | None = None,
    extra_pictures: list[Path] | None = None,
    now: datetime | None = None,
    quality: dict | None = None,
    alternatives: list[tuple[str, dict, int, float]] | None = None,
) -> Path:
    """Write the fixture report as one self-contained HTML file.

    Parameters
    ----------
    path : str or Path
        Output file; parent folders are created.
    before : AnalysisResult
        The analysis of the assembly without fixels.
    syn : SynthesisResult or None
        The fixture; None when the assembly needed none.
    settings : dict
        The options used (mode, forbidden faces, tip radius, clearance ...),
        shown as given next to the tolerances.
    pictures : list of Path, optional
        PNG files to embed.  By default the assembly is rendered with its
        fixels and, when it is unstable, with its fall-down motion (needs
        matplotlib; without it the report says so and has no pictures).
    extra_pictures : list of Path, optional
        PNG files shown after those (e.g. FreeCAD's 3-D view), captioned
        by their file names.
    now : datetime, optional
        Date shown in the title (default: the current time).
    quality : dict, optional
        The fixture's quality figures (``FixtureQuality.as_dict``).
    alternatives : list of (name, quality dict, fixel count, total force), optional
        Other layouts, shown beside the fixture in the quality table.

    Returns
    -------
    Path
        ``path``.
    """
    head, top = _header("Fixture report", before, now)
    boxes = [_verdict_box("before", before.verdict, _VERDICT_WORDS.get(before.verdict, before.verdict.upper()),
                          before.summary())]
    if syn is None:
        boxes.append(_verdict_box("after", before.verdict, "NO FIXTURE NEEDED",
                                  "The assembly already stands under gravity."))
    elif syn.verification is None:
        boxes.append(_verdict_box("after", UNSTABLE, "NO FIXTURE FOUND", syn.message))
    else:
        ver = syn.verification
        word = _VERDICT_WORDS.get(ver.verdict, ver.verdict.upper())
        text = (f"{len(syn.fixels)} fixels, {format_force(syn.total_force)} N in total; " + syn.message)
        boxes.append(_verdict_box("after", ver.verdict if ver.ok or ver.verdict == UNSTABLE else NEUTRAL,
                                  word, text))
    body = [top, '<div class="verdicts">' + "".join(boxes) + "</div>", _warnings(before),
            _pictures_html(before, syn, pictures, extra_pictures)]
    if syn is not None:
        body.append(_fixels_section(before, syn))
        if getattr(syn, "elements", None):
            body.append(_elements_section(before, syn))
    if quality is not None:
        from .quality_html import quality_rows, quality_section

        rows = [quality_rows("this fixture", quality, len(syn.fixels) if syn else 0,
                             syn.total_force if syn else 0.0)]
        rows += [quality_rows(n, q, k, f) for n, q, k, f in alternatives or []]
        body.append(quality_section(rows, "epsilon: Ferrari-Canny, moments divided by half "
                                          "the part size; tilt: of gravity before a part leaves"))
    body += [_contacts_section(before), _friction_section(before), _motion_section(before),
             _parts_section(before)]
    items = [(str(k), _setting(v)) for k, v in (settings or {}).items()] + _tolerance_items(before)
    body.append("<h2>Settings</h2>" + _kv_table(items, "settings"))
    if syn is not None:
        body.append(_verification_section(syn))
        body.append("<h2>Synthesis</h2>" + _kv_table(_synthesis_items(before, syn), "synthesis"))
    body += [_solver_section(before, syn), _timing_section(before, syn)]
    return _write(path, _page(head, "\n".join(b for b in body if b)))


def write_analysis_html(
    path: str | Path,
    res: AnalysisResult,
    *,
    pictures: list[Path] | None = None,
    extra_pictures: list[Path] | None = None,
    now: datetime | None = None,
) -> Path:
    """Write the stability analysis (no fixture) as one self-contained HTML file.

    Parameters
    ----------
    path : str or Path
        Output file; parent folders are created.
    res : AnalysisResult
    pictures : list of Path, optional
        PNG files to embed; by default the assembly is rendered with its
        contact points, and its fall-down motion when it is unstable.
    now : datetime, optional
        Date shown in the title (default: the current time).

    Returns
    -------
    Path
        ``path``.
    """
    head, top = _header("Stability report", res, now)
    box = _verdict_box("verdict", res.verdict, _VERDICT_WORDS.get(res.verdict, res.verdict.upper()),
                       res.summary())
    body = [top, f'<div class="verdicts">{box}</div>', _warnings(res), _pictures_html(res, None, pictures, extra_pictures),
            _contacts_section(res), _friction_section(res), _motion_section(res), _parts_section(res),
            "<h2>Settings</h2>" + _kv_table(_tolerance_items(res), "settings"),
            _solver_section(res, None), _timing_section(res, None)]
    return _write(path, _page(head, "\n".join(b for b in body if b)))


__all__ = ["write_html", "write_analysis_html", "format_force"]
