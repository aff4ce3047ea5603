"""Short verdicts for large assemblies: parts grouped by shared motions.

A running-bond wall on a frictionless floor: every brick can slide along
the wall's thickness (Y), and only the bricks at the ends of a row (no
neighbour on one side) can also move away along X.  The counts follow from
the layout built here, not from the code under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core.errors import InputError
from fixturing.core.jsonout import analysis_dict
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part
from fixturing.core.wording import PartGroup, group_phrases, name_list

L, T, H = 200.0, 50.0, 100.0  # brick length (x), thickness (y), height (z)
PER_ROW = 50                  # full bricks per even row


def running_bond(n: int):
    """``n`` bricks; odd rows start and end with half bricks.  Returns (parts, end bricks)."""
    span = PER_ROW * L
    parts = [box_part("Floor", (span + 400, 4 * T, 10), (-200, -1.5 * T, -10), fixed=True)]
    ends: set[str] = set()
    row = 0
    while len(parts) - 1 < n:
        edges = [0.0] + ([L / 2] if row % 2 else []) + \
            [x for x in np.arange(L / 2 if row % 2 else L, span, L)] + [span]
        edges = sorted(set(float(e) for e in edges))
        names = []
        for j, (x0, x1) in enumerate(zip(edges[:-1], edges[1:])):
            if len(parts) - 1 == n:
                break
            name = f"b{row}_{j}"
            parts.append(box_part(name, (x1 - x0, T, H), (x0, 0, row * H)))
            names.append(name)
        ends.update({names[0], names[-1]})
        row += 1
    return parts, ends


@pytest.fixture(scope="module")
def wall():
    parts, ends = running_bond(1000)
    res = run_analysis(Assembly(parts))
    return res, ends


def test_wall_of_1000_summary_is_short_and_counts(wall):
    res, ends = wall
    assert res.verdict == "neutral"
    text = res.summary()
    assert len(text) <= 300, text
    assert "1000 parts can slide along Y" in text
    assert f"{len(ends)} parts can also move away along \u00b1X" in text
    # The names shown for the end group are end bricks.
    shown = text.split("move away along \u00b1X (", 1)[1].split(",")[:2]
    assert {s.strip() for s in shown} <= ends
    assert f"and {len(ends) - 2} more" in text


def test_wall_json_keeps_every_part(wall):
    res, ends = wall
    d = analysis_dict(res)
    free = d["free_directions"]
    assert len(free) == 1000
    moving_away = {name for name, items in free.items()
                   if any(i["kind"] == "move-away" for i in items)}
    assert moving_away == ends
    assert len(d["summary"]) <= 300


def test_group_phrases_merges_opposite_signs_and_says_also():
    per = {0: ["slide along Y", "move away along +X"], 1: ["slide along Y"],
           2: ["slide along Y", "move away along -X"], 3: ["spin about Z"]}
    groups = group_phrases(per)
    assert groups[0] == PartGroup([0, 1, 2], ["slide along Y"], False)
    assert groups[1] == PartGroup([0, 2], ["move away along \u00b1X"], True)
    assert groups[2] == PartGroup([3], ["spin about Z"], False)
    # Only one sign present: the sign stays.
    assert group_phrases({0: ["move away along +X"]})[0].phrases == ["move away along +X"]


def test_many_falling_parts_are_counted():
    """Boxes hanging in the air (no contacts) all fall straight down."""
    floor = box_part("Floor", (500, 100, 10), (0, 0, -10), fixed=True)
    boxes = [box_part(f"Hang{k}", (10, 10, 10), (40 * k, 0, 50)) for k in range(8)]
    res = run_analysis(Assembly([floor] + boxes))
    assert res.verdict == "unstable"
    text = res.summary()
    assert text.startswith("unstable: 8 parts would fall: 8 moving along -Z (Hang0, Hang1, ... and 6 more)")


def test_name_list_shapes():
    asm = Assembly([box_part(f"P{k}", (1, 1, 1), (2 * k, 0, 0)) for k in range(5)])
    assert name_list(asm, [0]) == "P0"
    assert name_list(asm, [0, 1, 2]) == "P0, P1 and P2"
    assert name_list(asm, [0, 1, 2, 3, 4]) == "P0, P1, ... and 3 more"


def test_all_fixed_message_groups_parts_by_what_fixes_them():
    parts = [box_part(f"P{k}", (10, 10, 10), (0, 0, 10 * k), fixed=True) for k in range(20)]
    for k, p in enumerate(parts):
        p.fixed_by = "Fixed property" if k < 17 else ("grounded joint GJ" if k < 19 else "--fixed")
    with pytest.raises(InputError) as err:
        run_analysis(Assembly(parts))
    text = str(err.value)
    assert text.startswith("every part is fixed")
    # 12 names at most, every group named
    assert "P0, P1, P2, P3, P4, P5, P6, P7, P8, P9 and 7 more (by Fixed property)" in text
    assert "P17 and 1 more (by grounded joint GJ)" in text
    assert "P19 (named with --fixed)" in text
    assert text.endswith("--movable NAME lets a part move")
    assert "\n" not in text
