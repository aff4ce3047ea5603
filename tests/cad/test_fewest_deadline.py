"""``fixture --fewest``: the time limit is the whole run's deadline (through FreeCAD)."""

from __future__ import annotations

from pathlib import Path

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

import fixturing.api as fx  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "resources" / "examples" / "table_and_boxes.FCStd"


def test_fewest_run_gives_no_solve_more_than_the_run_has_left():
    limit = 20.0
    run = fx.fixture_path(str(EXAMPLE), mode="gravity", fewest=True, time_limit=limit)
    syn = run.synthesis
    assert syn is not None and syn.ok, syn.message if syn else "no synthesis"
    assert syn.verification.ok and syn.fixels
    assert len(syn.fixels) <= syn.lp_fixel_count
    limits = [s["time_limit"] for s in syn.solves if "time_limit" in s]
    assert limits and max(limits) <= limit
    # Reading and analysis came first: the MIP got what was left, not the
    # whole limit (or, on a slow machine, nothing: the message says so).
    mip = [s for s in syn.solves if s.get("integers")]
    assert all(s["time_limit"] < limit for s in mip)
    assert mip or "left no time" in syn.message
    # Without --fewest every solve has the time limit to itself.
    plain = fx.fixture_path(str(EXAMPLE), mode="gravity", time_limit=limit)
    assert all(s["time_limit"] == limit for s in plain.synthesis.solves if "time_limit" in s)
