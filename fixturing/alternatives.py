"""Alternatives to a fixture: the other synthesis modes on the same assembly, with their quality.

``fixture --compare-modes`` (and :func:`mode_alternatives`) synthesises a
fixture in each other mode (gravity, robust, immobilise; loads when the run
has process loads) from the run's analysis and candidate regions, computes
its quality figures as for the fixture itself, and hands the rows to the
HTML report's quality table (:mod:`fixturing.report.quality_html`), which
puts them beside the fixture.  The analysis is not repeated: only the
synthesis and its verification run again for each mode.
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

#: The modes compared, in this order.
COMPARED_MODES = ("gravity", "robust", "immobilise", "loads")


def mode_alternatives(run, modes: Sequence[str] | None = None) -> list[tuple[str, dict, int, float]]:
    """Fixtures of the other modes with their quality, as ``write_html(alternatives=...)`` wants.

    Parameters
    ----------
    run : fixturing.api.Run
        A fixture run.
    modes : sequence of str, optional
        Default: every mode of :data:`COMPARED_MODES` except the run's own
        (``loads`` only when the run has process loads).

    Returns
    -------
    list of (name, quality dict, fixel count, total force N)
        A mode without a verified fixture has an empty quality dict and its
        row says so in the name.
    """
    from .api import _fixture_quality
    from .core.regions import build_candidates
    from .core.synthesis import synthesize

    opts = run.fixture_options
    if opts is None:
        return []
    res = run.analysis
    own = opts.synthesis.mode
    loads = tuple(opts.synthesis.loads or ())
    if modes is None:
        modes = [m for m in COMPARED_MODES if m != own and (m != "loads" or loads)]
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(res.assembly, between, res.tolerances.gap, opts.regions, tol=res.tolerances)
    out = []
    for mode in modes:
        settings = dataclasses.replace(opts.synthesis, mode=mode)
        syn = synthesize(res.assembly, between, cand, res.tolerances, settings, backend=opts.backend)
        if not syn.ok:
            out.append((f"{mode} mode: no verified fixture", {}, len(syn.fixels), float(syn.total_force)))
            continue
        q = _fixture_quality(res, between, syn, opts.backend, loads)
        qd = {} if q is None else q.as_dict(res.assembly)
        out.append((f"{mode} mode", qd, len(syn.fixels), float(syn.total_force)))
    return out
