"""The statics sweep that replaces the force LP on large models.

Large models (from ``sweep.SWEEP_MIN_COLUMNS`` contact columns on) get their
contact forces part by part, from the top down; the tests lower that
threshold so that small scenes take the same path.  The forces must be a
compressive equilibrium checked against mechanics computed here, and the
verdict and the free motions must be those of the LP path; where the sweep
cannot balance a part the LP must still decide.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import sweep
from fixturing.core.polyhedron import box_part

BOX = (40.0, 30.0, 20.0)
BRICK = (50.0, 25.0, 20.0)


def tower(n, topple=False, seed=3):
    """A floor and ``n`` boxes stacked, each shifted a little (or 30 % of its width: toppling)."""
    rng = np.random.default_rng(seed)
    w, d, h = BOX
    parts = [box_part("Floor", (1000, 1000, 10), (-500, -500, -10), fixed=True)]
    x = 0.0
    for k in range(n):
        x = x + 0.3 * w if topple and k else (rng.random() - 0.5) * 0.1 * w
        parts.append(box_part(f"Box{k}", BOX, (x, (rng.random() - 0.5) * 0.1 * d, k * h)))
    return parts


def wall(per_row, rows):
    """A running-bond wall on a floor: odd rows start and end with a half brick."""
    L, D, H = BRICK
    parts = [box_part("Floor", (2000, 1000, 10), (-500, -500, -10), fixed=True)]
    for r in range(rows):
        sizes = [L] * per_row if r % 2 == 0 else [L / 2] + [L] * (per_row - 1) + [L / 2]
        x = 0.0
        for k, s in enumerate(sizes):
            parts.append(box_part(f"B{r}_{k}", (s, D, H), (x, 0.0, r * H)))
            x += s
    return parts


def both_paths(phys, monkeypatch, parts):
    """(LP result, sweep result) of the same scene."""
    lp_run = phys.analyse(parts)
    monkeypatch.setattr(sweep, "SWEEP_MIN_COLUMNS", 0)
    sweep_run = phys.analyse(parts)
    monkeypatch.undo()
    return lp_run, sweep_run


def names(result):
    return [s["lp"] for s in result.stability.solves]


def free_words(result):
    asm = result.assembly
    return sorted((asm.parts[f.part].name, f.kind, f.text) for f in result.stability.free)


def floor_load(result):
    """Total vertical force (N) that the floor exerts, from the reported contact forces."""
    floor = result.assembly.index("Floor")
    total = 0.0
    for ct, f in zip(result.contacts, result.contact_forces()):
        if floor in (ct.a, ct.b):
            total += f.sum() * abs(ct.normal[2])
    return total


@pytest.mark.parametrize("scene", ["tower", "wall"])
def test_sweep_balances_every_part_like_the_lp(phys, monkeypatch, scene):
    parts = tower(12) if scene == "tower" else wall(5, 4)
    lp_run, sw_run = both_paths(phys, monkeypatch, parts)
    assert "force-sweep" not in names(lp_run)  # below the threshold: the LP, as always
    assert names(sw_run)[0] == "force-sweep" and "force" not in names(sw_run)
    assert sw_run.stability.solves[0]["status"] == "balanced"
    # Forces and moments of every part balance its weight (computed here, all compressive).
    phys.check_equilibrium(sw_run, rtol=1e-9)
    weight = sum(p.mass for p in sw_run.assembly.parts if not p.fixed) * phys.G
    assert floor_load(sw_run) == pytest.approx(weight, rel=1e-9)
    assert sw_run.verdict == lp_run.verdict == "neutral"
    assert free_words(sw_run) == free_words(lp_run)
    assert sw_run.stability.coupled_free == lp_run.stability.coupled_free


def test_wall_bricks_rest_on_the_bricks_below_only(phys, monkeypatch):
    """The sweep tries the supports first: the end faces between bricks of a row carry nothing."""
    _, run = both_paths(phys, monkeypatch, wall(4, 3))
    assert run.stability.solves[0]["widened"] == 0
    for ct, f in zip(run.contacts, run.contact_forces()):
        if abs(ct.normal[2]) < 0.5:
            assert np.all(f == 0.0)


def test_toppling_tower_falls_back_to_the_lp(phys, monkeypatch):
    lp_run, sw_run = both_paths(phys, monkeypatch, tower(5, topple=True))
    assert sw_run.stability.solves[0]["lp"] == "force-sweep"
    assert sw_run.stability.solves[0]["status"] == "gave up"
    assert "force" in names(sw_run)  # the LP decided
    assert sw_run.verdict == lp_run.verdict == "unstable"
    phys.check_fall_motion(sw_run)
    moving = lambda r: sorted(r.assembly.parts[m.part].name for m in r.stability.motion)  # noqa: E731
    assert moving(sw_run) == moving(lp_run)


def test_block_on_a_ramp_against_a_wall_needs_the_wall(phys, monkeypatch):
    """A block on a frictionless 30-degree ramp, stopped by a vertical wall.

    Its supports (the ramp) alone cannot hold it; with the wall they can:
    ``N_ramp cos 30 = m g`` and ``N_wall = N_ramp sin 30 = m g tan 30``.
    """
    t = np.tan(np.radians(30.0))
    ramp = phys.prism_xz("Ramp", [(0, 0), (100, 0), (100, 100 * t)], 0.0, 40.0, fixed=True)
    stop = box_part("Stop", (20, 40, 60), (-20, 0, 0), fixed=True)
    block = phys.prism_xz("Block", [(0, 0), (40, 40 * t), (40, 40 * t + 20), (0, 20)], 0.0, 40.0)
    lp_run, sw_run = both_paths(phys, monkeypatch, [ramp, stop, block])
    rec = sw_run.stability.solves[0]
    assert rec["lp"] == "force-sweep" and rec["status"] == "balanced" and rec["widened"] == 1
    phys.check_equilibrium(sw_run, rtol=1e-9)
    m_g = block.mass * phys.G
    stop_i = sw_run.assembly.index("Stop")
    wall_force = sum(f.sum() for ct, f in zip(sw_run.contacts, sw_run.contact_forces())
                     if stop_i in (ct.a, ct.b))
    assert wall_force == pytest.approx(m_g * t, rel=1e-9)
    assert sw_run.verdict == lp_run.verdict
    assert free_words(sw_run) == free_words(lp_run)


def test_sweep_gives_up_on_a_part_it_cannot_balance(phys):
    """Unit level: a box hanging in the air has no column to balance it."""
    from fixturing.core.tolerance import Tolerances
    from fixturing.core.wrench import build_wrench
    from fixturing.core.model import Assembly

    parts = tower(3)
    run = phys.analyse(parts)
    contacts = [c for c in run.contacts if {run.assembly.parts[c.a].name, run.assembly.parts[c.b].name}
                != {"Box0", "Floor"}]  # the lowest box loses its floor
    asm = Assembly(list(parts))
    wm = build_wrench(asm, contacts)
    coms = np.array([p.com for p in asm.parts])
    res = sweep.sweep_forces(wm, sweep.part_heights(wm, coms, asm.gravity), np.array([0, 0, 1.0]),
                             Tolerances())
    assert res.forces is None
    assert asm.parts[res.failed_part].name == "Box0"
    assert res.parts == 2  # the two boxes above were balanced before it gave up


def test_box_on_the_foot_of_an_l_bracket_is_visited_first(phys, monkeypatch):
    """A box resting on the foot of an L-shaped bracket whose centre of mass is higher.

    Sorted by height the bracket would come first, balanced by the floor
    alone, and the box would then find its only support already settled at
    zero force.  In support order the box goes first: the foot carries the
    box's weight and the floor the weight of both.
    """
    bracket = phys.prism_xz("Bracket", [(0, 0), (50, 0), (50, 10), (10, 10), (10, 100), (0, 100)],
                            0.0, 30.0)
    box = box_part("Box", (30.0, 20.0, 10.0), (15.0, 5.0, 10.0))
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    parts = [floor, bracket, box]
    assert bracket.com[2] > box.com[2]  # height order alone would take the bracket first
    lp_run, sw_run = both_paths(phys, monkeypatch, parts)
    rec = sw_run.stability.solves[0]
    assert rec["lp"] == "force-sweep" and rec["status"] == "balanced" and rec["widened"] == 0
    phys.check_equilibrium(sw_run, rtol=1e-9)
    asm = sw_run.assembly
    on_foot = sum(f.sum() for ct, f in zip(sw_run.contacts, sw_run.contact_forces())
                  if {asm.parts[ct.a].name, asm.parts[ct.b].name} == {"Bracket", "Box"})
    assert on_foot == pytest.approx(box.mass * phys.G, rel=1e-9)
    assert floor_load(sw_run) == pytest.approx((box.mass + bracket.mass) * phys.G, rel=1e-9)
    assert sw_run.verdict == lp_run.verdict
    assert free_words(sw_run) == free_words(lp_run)


def _blocks(entries, nb):
    """``(start, cols, vals)`` of :func:`sweep._part_blocks` from ``(block, column, lifts)`` triples."""
    entries = sorted(entries)
    start = np.searchsorted([e[0] for e in entries], np.arange(nb + 1))
    cols = np.array([e[1] for e in entries])
    vals = np.array([[0.0, 0.0, 1.0 if e[2] else -1.0, 0.0, 0.0, 0.0] for e in entries])
    return start, cols, vals


def test_support_order_puts_a_part_before_its_supports_and_breaks_cycles():
    from fixturing.core.tolerance import Tolerances

    up, tol = np.array([0.0, 0.0, 1.0]), Tolerances()
    # Part 0 (lowest) rests on part 1 (highest), which rests on part 2; part 3 on the floor only.
    start, cols, vals = _blocks([(0, 0, True), (1, 0, False), (1, 1, True), (2, 1, False),
                                 (3, 2, True)], 4)
    heights = np.array([1.0, 5.0, 3.0, 4.0])
    assert list(sweep.support_order(start, cols, vals, heights, up, tol)) == [3, 0, 1, 2]
    # Without supports between them the parts go by height, highest first (ties by row order).
    start, cols, vals = _blocks([(k, k, True) for k in range(4)], 4)
    heights = np.array([2.0, 7.0, 2.0, 9.0])
    assert list(sweep.support_order(start, cols, vals, heights, up, tol)) == [3, 1, 0, 2]
    # A cycle 0 -> 1 -> 2 -> 0 is broken at its highest part (1); the rest follows the supports.
    start, cols, vals = _blocks([(0, 0, True), (1, 0, False), (1, 1, True), (2, 1, False),
                                 (2, 2, True), (0, 2, False)], 3)
    heights = np.array([1.0, 3.0, 2.0])
    assert list(sweep.support_order(start, cols, vals, heights, up, tol)) == [1, 2, 0]
    # Parts 0 and 1 both rest on part 2, which is the highest: it waits for both of them.
    start, cols, vals = _blocks([(0, 0, True), (2, 0, False), (1, 1, True), (2, 1, False),
                                 (2, 2, True)], 3)
    heights = np.array([1.0, 0.5, 5.0])
    assert list(sweep.support_order(start, cols, vals, heights, up, tol)) == [0, 1, 2]
