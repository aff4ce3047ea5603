"""The quality table of the HTML report: the fixture beside its alternatives."""

from __future__ import annotations

from html import escape
from typing import Any


def _f(x: Any, fmt: str = ".4g") -> str:
    if x is None:
        return "\u2013"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return format(float(x), fmt)


def quality_rows(name: str, q: dict, fixels: int | None = None, total_force: float | None = None) -> list[str]:
    """One row per layout: its worst part's figures and the assembly's tilt."""
    parts = list(q.get("parts", {}).values())
    eps1 = [p["epsilon_l1"]["value"] for p in parts if p["epsilon_l1"]["value"] is not None]
    epsi = [p["epsilon_linf"]["value"] for p in parts if p["epsilon_linf"]["value"] is not None]
    sup = [p.get("support_margin_mm") for p in parts if p.get("support_margin_mm") is not None]
    closed = [p["label"] for p in parts if p["closure"]]
    return [name, "" if fixels is None else str(fixels), _f(total_force),
            ", ".join(closed) or "none", _f(min(eps1) if eps1 else None), _f(min(epsi) if epsi else None),
            _f(min(sup) if sup else None), _f(q.get("tilt_deg"), ".3g"),
            _f(q.get("assembly_closure"))]


HEADER = ("layout", "fixels", "total force N", "parts in closure", "min epsilon L1",
          "min epsilon Linf", "min support margin mm", "tilt deg", "all held together")


def quality_section(rows: list[list[str]], note: str = "") -> str:
    """``<h2>Quality</h2>`` and the comparison table (empty string without rows)."""
    if not rows:
        return ""
    head = "".join(f"<th>{escape(h)}</th>" for h in HEADER)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    extra = f'<p class="note">{escape(note)}</p>' if note else ""
    return (f'<h2>Quality</h2>{extra}<table id="quality"><thead><tr>{head}</tr></thead>'
            f"<tbody>{body}</tbody></table>")


LAYOUT_HEADER = ("rank", "contact pairs", "closure when placed", "epsilon L1", "fixel points mm")


def layouts_page(data: dict) -> str:
    """A standalone HTML page of a ``layouts`` run (:func:`fixturing.layouts_run.layouts_dict`).

    The ranked layouts side by side: their contact pairs, whether the placed
    layout is in closure, its epsilon and where its points are; above the
    table, the search's counts.
    """
    rows = []
    for k, lay in enumerate(data.get("layouts", []), 1):
        pts = "; ".join("(" + ", ".join(f"{c:.4g}" for c in p) + ")"
                        for pair in lay.get("points_mm", []) for p in pair)
        rows.append([str(k), ", ".join(lay.get("pairs", [])), _f(bool(lay.get("closure"))),
                     _f(lay.get("epsilon_l1")), pts])
    head = "".join(f"<th>{escape(h)}</th>" for h in LAYOUT_HEADER)
    body = "".join("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    part = escape(str(data.get("part", "")))
    counts = (f"{len(data.get('contact_pairs', []))} contact pairs, {data.get('candidates', 0)} "
              f"candidate layouts, {data.get('nodes_checked', 0)} of {data.get('tree_nodes', 0)} nodes "
              f"checked ({_f(data.get('search_seconds'), '.3g')} s); epsilon with moments divided by "
              f"{_f(data.get('characteristic_length_mm'))} mm")
    return ("<!DOCTYPE html><html><head><meta charset=\"utf-8\">"
            f"<title>Fixture layouts of {part}</title>"
            "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
            "td,th{border:1px solid #bbb;padding:3px 8px;text-align:left}"
            ".note{color:#555}</style></head><body>"
            f"<h1>Fixture layouts of {part}</h1><p class=\"note\">{escape(counts)}</p>"
            f'<table id="layouts"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'
            "</body></html>")
