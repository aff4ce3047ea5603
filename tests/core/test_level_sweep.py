"""The level certificate found by the statics sweep instead of two LPs.

:func:`fixturing.core.stability.nonlevel_zero_work` with the parts' heights
first asks the sweep for points ``W c + lam g + S m = -s a + e`` (``c >= 0``,
both signs ``s``); they are the LP certificate's points with ``l`` fixed,
so when the sweep finds them the motion LP's answer is known ("all level")
without any LP.  These tests check the sweep's points against mechanics
computed here, that its answer is the LPs' on verified fixtures (a wall with
a loose brick, a toppling tower, a lying cylinder that needs the spin
columns), and that it must refuse where the answer is not "level" (a box
that can turn about a tilted axis), where its order cannot balance the
loads and where its residual is too large: then the LPs decide, as before.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import stability, sweep
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.stability import (_level_certificate, _nonlevel_functional, _spin_columns,
                                      _sweep_level_certificate, nonlevel_motion, nonlevel_zero_work)
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.verification import verify, with_fixels

from test_level_certificate import _box_on_a_ramp_between_two_points, _lying_cylinder

DOWN = np.array([0.0, 0.0, -1.0])
L, D, H = 50.0, 25.0, 20.0


def _wall_with_a_loose_brick():
    """A 3-row running-bond wall of 50 x 25 x 20 mm bricks on a floor and one brick across
    its top that reaches 0.3 of the wall's depth past its +y face beyond its centre: it topples."""
    parts = [box_part("Floor", (400, 200, 10), (-100, -100, -10), fixed=True)]
    for r in range(3):
        sizes = [L] * 4 if r % 2 == 0 else [L / 2] + [L] * 3 + [L / 2]
        x = 0.0
        for k, s in enumerate(sizes):
            parts.append(box_part(f"B{r}_{k}", (s, D, H), (x, 0.0, r * H)))
            x += s
    parts.append(box_part("Loose", (D, L, H), (L - 0.5 * D, 0.3 * D, 3 * H)))
    return parts


def _toppling_tower():
    return ([box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
            + [box_part(f"T{i}", (20, 20, 10), (-10 + 12.0 * i, -10, 10 * i)) for i in range(6)])


def _fixture(parts, mode: str = "gravity"):
    """A fixture of a scene with every face's regions: (assembly, tol, contacts, cand, result)."""
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode))
    return asm, tol, contacts, cand, syn


def _heights(asm, wm):
    coms = np.array([p.com for p in asm.parts], dtype=float)
    return sweep.part_heights(wm, coms, asm.gravity)


def _loads(wm, factor):
    """The sweep certificate's two loads ``lam g +- a`` and its system ``[W, S, -S]``."""
    a, t = _nonlevel_functional(wm, DOWN)
    ratio = np.max(np.linalg.norm(a.reshape(-1, 6), axis=1) / np.linalg.norm(wm.g.reshape(-1, 6), axis=1))
    lam = factor * ratio
    return [lam * wm.g + s * a for s in (1.0, -1.0)], a, t


@pytest.fixture(scope="module")
def wall_fixture():
    asm, tol, contacts, cand, syn = _fixture(_wall_with_a_loose_brick())
    assert syn.ok, syn.message
    assert syn.verification.verdict == stability.NEUTRAL  # the bricks still slide along the wall
    return asm, tol, contacts, cand, syn


@pytest.fixture(scope="module")
def tower_fixture():
    asm, tol, contacts, cand, syn = _fixture(_toppling_tower())
    assert syn.ok, syn.message
    assert syn.verification.verdict == stability.NEUTRAL
    return asm, tol, contacts, cand, syn


@pytest.mark.parametrize("name", ["wall_fixture", "tower_fixture"])
def test_sweep_points_balance_the_certificate_loads_and_agree_with_the_lps(name, request):
    asm, tol, contacts, cand, syn = request.getfixturevalue(name)
    wm = with_fixels(asm, None, contacts, syn.fixels)
    heights = _heights(asm, wm)
    solves: list = []
    assert _sweep_level_certificate(wm, DOWN, heights, solves, tol)
    assert [s["lp"] for s in solves] == ["level-certificate-sweep"]
    # The points themselves, checked here: compressive, and balancing lam g +- a on W
    # (no spin axes in these scenes) far inside the motion LP's threshold.
    loads, a, t = _loads(wm, stability.LEVEL_SWEEP_FACTORS[0])
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    for c, load in zip(sweep.sweep_loads(wm, loads, heights, -DOWN, tol), loads):
        assert c is not None and np.all(c >= 0)
        assert np.abs(wm.W @ c + load).sum() <= limit
        # Every part carries its scaled weight lam g_p plus the functional: the floor and
        # the fixels take the total vertical load.
        assert np.linalg.norm(wm.W @ c + load) <= 1e-9 * np.linalg.norm(load)
    # The same answer from both LPs of the certificate and from the motion LP itself.
    assert _level_certificate(wm, DOWN, None, [], tol)
    assert nonlevel_motion(wm, DOWN, tol=tol) is None
    solves = []
    assert not nonlevel_zero_work(wm, DOWN, solves=solves, tol=tol, heights=heights)
    assert [s["lp"] for s in solves] == ["level-certificate-sweep"]  # no LP ran


@pytest.mark.parametrize("name", ["wall_fixture", "tower_fixture"])
def test_verification_with_the_sweep_is_the_verification_with_the_lps(name, request, monkeypatch):
    asm, tol, contacts, cand, syn = request.getfixturevalue(name)
    calls = []
    real = stability._level_certificate
    monkeypatch.setattr(stability, "_level_certificate", lambda *a, **k: calls.append(1) or real(*a, **k))
    swept = verify(asm, contacts, syn.fixels, cand, tol)
    assert calls == []  # the sweep certified: the certificate's LPs did not run
    monkeypatch.setattr(stability, "LEVEL_SWEEP_FACTORS", ())  # the sweep certifies nothing
    with_lps = verify(asm, contacts, syn.fixels, cand, tol)
    assert calls == [1]
    assert swept.ok and swept == with_lps
    assert "level motions remain free" in swept.messages[0]


def test_a_lying_cylinder_needs_the_spin_columns(monkeypatch):
    """Its own axis is horizontal: a torque about it is balanced by no contact, only by the
    spin column (turning about it moves nothing)."""
    asm, tol, wm = _lying_cylinder()
    heights = _heights(asm, wm)
    assert wm.spin_axes
    assert _sweep_level_certificate(wm, DOWN, heights, None, tol)
    monkeypatch.setattr(stability, "_spin_columns", lambda wm: [])
    assert not _sweep_level_certificate(wm, DOWN, heights, None, tol)
    assert nonlevel_motion(wm, DOWN, tol=tol) is None


def test_a_turn_about_a_tilted_axis_is_refused_and_the_motion_lp_finds_it():
    asm, tol, wm = _box_on_a_ramp_between_two_points()
    heights = _heights(asm, wm)
    assert not _sweep_level_certificate(wm, DOWN, heights, None, tol)
    solves: list = []
    assert nonlevel_zero_work(wm, DOWN, solves=solves, tol=tol, heights=heights)
    names = [s["lp"] for s in solves]
    assert names[0] == "level-certificate-sweep" and names[-1] == "non-level"
    assert solves[0]["status"] == "not certified"
    assert nonlevel_motion(wm, DOWN, tol=tol) is not None


def test_an_order_the_sweep_cannot_balance_is_refused_and_the_lps_decide(tower_fixture, monkeypatch):
    """Visited from the bottom up, a box's load from above is unknown when its support is
    solved: the sweep gives up and the LP certificate says "level", as without the sweep."""
    asm, tol, contacts, cand, syn = tower_fixture
    wm = with_fixels(asm, None, contacts, syn.fixels)
    upside_down = -_heights(asm, wm)
    # The supports decide the order (the heights only break ties): wrong heights still balance.
    assert _sweep_level_certificate(wm, DOWN, upside_down, None, tol)
    monkeypatch.setattr(sweep, "support_order",
                        lambda start, cols, vals, heights, up, tol: np.argsort(-heights, kind="stable"))
    assert not _sweep_level_certificate(wm, DOWN, upside_down, None, tol)
    solves: list = []
    assert not nonlevel_zero_work(wm, DOWN, solves=solves, tol=tol, heights=upside_down)
    assert [s["lp"] for s in solves] == ["level-certificate-sweep", "level-certificate", "level-certificate"]


def test_a_residual_above_the_limit_is_refused(wall_fixture, monkeypatch):
    """With gravity's multiple huge, the rounding of lam g alone exceeds the certificate's
    limit: the balanced points are not accepted."""
    asm, tol, contacts, cand, syn = wall_fixture
    wm = with_fixels(asm, None, contacts, syn.fixels)
    heights = _heights(asm, wm)
    loads, a, t = _loads(wm, 1e10)
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    forces = sweep.sweep_loads(wm, loads, heights, -DOWN, tol)
    assert all(c is not None for c in forces)  # balanced part by part ...
    assert any(np.abs(wm.W @ c + load).sum() > limit for c, load in zip(forces, loads))  # ... but not to the limit
    monkeypatch.setattr(stability, "LEVEL_SWEEP_FACTORS", (1e10,))
    assert not _sweep_level_certificate(wm, DOWN, heights, None, tol)
    assert not nonlevel_zero_work(wm, DOWN, tol=tol, heights=heights)  # the LPs still say "level"


def test_sweep_loads_of_gravity_are_the_sweep_forces(wall_fixture):
    asm, tol, contacts, cand, syn = wall_fixture
    wm = with_fixels(asm, None, contacts, syn.fixels)
    heights = _heights(asm, wm)
    alone = sweep.sweep_forces(wm, heights, -DOWN, tol)
    assert alone.forces is not None
    both = sweep.sweep_loads(wm, [wm.g, 2.0 * wm.g], heights, -DOWN, tol)
    assert np.array_equal(both[0], alone.forces)
    assert np.abs(wm.W @ both[1] + 2.0 * wm.g).max() <= 1e-9 * np.abs(wm.g).max()
    assert _spin_columns(wm) == []


def _box_on_the_edge_of_a_ledge(side):
    """A box whose centre of mass lies exactly above the edge of the fixed ledge it rests on
    (the ledge on its -x side or its +x side): tipping over that edge (one way only) does no
    work to first order and is not level."""
    ledge = box_part("Ledge", (110, 200, 10), (-100 if side < 0 else 10, -100, -10), fixed=True)
    box = box_part("Box", (20, 20, 10), (0, 0, 0))
    asm = Assembly([ledge, box])
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return asm, tol, contacts, with_fixels(asm, None, contacts, [])


@pytest.mark.parametrize("side", [-1, 1])
def test_a_one_sided_tip_is_refused_by_both_certificates_and_verification_fails(side):
    """Only one sign of the non-level functional can be balanced here (the box may tip off the
    edge, not back onto the ledge): each certificate needs both signs, so neither may say
    "level", the motion LP finds the tip and verification refuses the box as it stands."""
    asm, tol, contacts, wm = _box_on_the_edge_of_a_ledge(side)
    heights = _heights(asm, wm)
    loads, a, t = _loads(wm, 10.0)
    ok = [c is not None and np.linalg.norm(wm.W @ c + load) <= 1e-9 * np.linalg.norm(load)
          for c, load in zip(sweep.sweep_loads(wm, loads, heights, np.array([0, 0, 1.0]), tol), loads)]
    assert ok.count(True) <= 1  # never both signs
    assert not _sweep_level_certificate(wm, DOWN, heights, None, tol)
    assert not _level_certificate(wm, DOWN, None, [], tol)
    assert nonlevel_motion(wm, DOWN, tol=tol) is not None
    assert nonlevel_zero_work(wm, DOWN, tol=tol, heights=heights)
    result = verify(asm, contacts, [], None, tol)
    assert not result.ok
    assert "parts can still move without work" in " ".join(result.messages)


def test_the_limit_bounds_the_residual_in_the_l1_norm(wall_fixture, monkeypatch):
    """The certificate bounds ``s a^T q`` by ``|e|_1`` (``|q|_inf <= 1``): a limit between the
    residual's largest entry and its L1 norm must refuse it, one just above the norm accept it."""
    from dataclasses import replace as dc_replace

    asm, tol, contacts, cand, syn = wall_fixture
    wm = with_fixels(asm, None, contacts, syn.fixels)
    heights = _heights(asm, wm)
    factor = stability.LEVEL_SWEEP_FACTORS[0]
    loads, a, t = _loads(wm, factor)
    forces = sweep.sweep_loads(wm, loads, heights, -DOWN, tol)
    res = [np.abs(wm.W @ c + load) for c, load in zip(forces, loads)]
    l1 = max(float(r.sum()) for r in res)
    top = max(float(r.max()) for r in res)
    assert 0.0 < top < 0.5 * l1  # the residual is spread over many rows
    unit = tol.zero_work * np.abs(t).sum()  # the limit per unit of certificate_share

    def with_limit(limit):
        return dc_replace(tol, certificate_share=limit / unit)

    monkeypatch.setattr(stability, "LEVEL_SWEEP_FACTORS", (factor,))
    assert not _sweep_level_certificate(wm, DOWN, heights, None, with_limit(0.5 * (top + l1)))
    assert _sweep_level_certificate(wm, DOWN, heights, None, with_limit(1.5 * l1))
