"""Fixture synthesis with friction between the parts and at the fixels.

Thresholds are derived in each docstring; the fixtures are checked
independently: every fixel on its face (and, with fixel friction, on a
candidate grid point), the gravity equilibrium of the final fixture with
forces inside their cones, and the verification of every load case.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fixturing.core.contacts import find_contacts
from fixturing.core.friction import FrictionSettings
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, rotation
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.stability import analyze
from fixturing.core.fixel_lp import grid_points
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

G = 9.80665


def _run(parts, friction: FrictionSettings, mode="gravity", fewest=False, **kw):
    asm = Assembly(list(parts), friction=friction)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, fewest=fewest, **kw))
    return asm, tol, contacts, cand, syn


def _slope(slope):
    R = rotation((0, 1, 0), -slope)
    ramp = box_part("Ramp", (400, 200, 10), (-200, -100, -10), rotation_matrix=R, pivot=(0, 0, 0),
                    fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    return R, ramp, box


def _check(asm, tol, contacts, syn):
    assert syn.ok, syn.message
    for f in syn.fixels:
        face = asm.parts[f.part].face_by_name(f.face)
        assert abs((f.point - face.origin) @ face.normal) <= tol.gap
    st = analyze(asm, contacts + [f.contact() for f in syn.fixels], tol)
    assert st.verdict == "stable"
    fr = st.friction
    assert fr is not None and np.all(fr.utilisation <= 1 + 1e-9)
    return st


def test_part_friction_lowers_the_fixel_force_to_the_missing_friction():
    """Box on a 30 deg slope with mu = 0.8 tan(theta): the cheapest frictionless fixel
    pushes uphill on the downhill face with W (sin(theta) - mu cos(theta)); pushing on
    the top instead buys only mu of friction per newton.  Without friction it is W sin."""
    slope = 30.0
    th = math.radians(slope)
    mu = 0.8 * math.tan(th)
    R, ramp, box = _slope(slope)
    W = box.mass * G
    asm, tol, contacts, cand, syn = _run([ramp, box], FrictionSettings(mu=mu))
    _check(asm, tol, contacts, syn)
    assert syn.total_force == pytest.approx(W * (math.sin(th) - mu * math.cos(th)), rel=1e-6)
    (f,) = syn.fixels
    assert f.normal @ (R @ np.array([1.0, 0, 0])) == pytest.approx(1.0)  # uphill, on the downhill face
    plain = _run([ramp, box], FrictionSettings())[-1]
    assert plain.total_force == pytest.approx(W * math.sin(th), rel=1e-6)


@pytest.mark.parametrize("factor", [0.8, 1.25])
def test_robust_mode_needs_no_fixel_once_friction_resists_the_disturbances(factor):
    """A 10 mm cube on a table, disturbance d = 0.1 of its weight.  A force d W along X
    or Y slides it unless mu >= d; the moment d W size / 2 about Z (size = 2 |corner -
    centre| = 10 sqrt(3)) turns it unless the four corner forces W / 4 resist it at the
    radius r = 5 sqrt(2): mu W r >= d W size / 2, mu >= d sqrt(3) / sqrt(2) = 0.1225.
    Tipping moments are carried by the normal forces.  Above the threshold no fixel is
    needed; below it the fixture must hold the turning."""
    d = 0.1
    thr = d * math.sqrt(1.5)
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (-5, -5, 0))
    asm, tol, contacts, cand, syn = _run([floor, box], FrictionSettings(mu=factor * thr), mode="robust",
                                         disturbance=d)
    assert syn.ok, syn.message
    if factor > 1:
        assert syn.fixels == [] and "no fixels needed" in syn.message
    else:
        assert syn.fixels
        assert syn.verification.cases_held == syn.verification.cases_total == 13
    plain = _run([floor, box], FrictionSettings(), mode="robust", disturbance=d)[-1]
    assert plain.ok and plain.fixels  # without friction the cube always needs a fixture


def test_fixel_friction_picks_grid_points_with_their_own_cones():
    """A box on a frictionless 30 deg slope, fixels with mu = 0.5: one fixel on the top
    face pushing down cannot hold it (no friction at the slope), but friction at a fixel
    lets a fixel on a side face carry load along the slope.  Every fixel is one of the
    region's candidate points; the fixture holds gravity with forces inside the cones."""
    R, ramp, box = _slope(30.0)
    fr = FrictionSettings(fixel_mu=0.5)
    asm, tol, contacts, cand, syn = _run([ramp, box], fr, grid_spacing=2.5)
    st = _check(asm, tol, contacts, syn)
    grid = grid_points(cand, 2.5)
    for f in syn.fixels:
        assert min(np.linalg.norm(g.point - f.point) for g in grid) < 1e-9
        assert f.region >= 0 and cand.regions[f.region].contains(*f.st, 1e-9)
    # Friction at the fixels is used: some fixel force has a tangential part.
    fixel_points = st.wrench.point_contact >= len(contacts)
    assert np.any(st.friction.tangential[fixel_points] > 1e-6 * box.mass * G)
    # The frictionless fixture at the same slope needs at least as much force.
    plain = _run([ramp, box], FrictionSettings())[-1]
    assert syn.total_force <= plain.total_force * (1 + 1e-9)


def test_grid_points_cover_corners_midpoints_centre_and_inside():
    R, ramp, box = _slope(0.0)
    asm = Assembly([ramp, box])
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    reg = cand.regions[0]
    pts = [g for g in grid_points(cand, 1.0) if g.region == 0]
    st = np.array([g.st for g in pts])
    for corner in reg.polygon:
        assert np.min(np.linalg.norm(st - corner, axis=1)) < 1e-9
    assert np.min(np.linalg.norm(st, axis=1)) < 1e-12  # the centre
    assert all(reg.contains(*p, 1e-9) for p in st)
    extent = float(np.ptp(reg.polygon, axis=0).max())
    assert len(pts) >= (extent / 1.0 - 1) ** 2  # an inner grid at the spacing


@pytest.mark.parametrize("mode", ["gravity", "robust", "immobilise"])
def test_every_mode_accepts_friction_and_verifies(mode):
    R, ramp, box = _slope(25.0)
    fr = FrictionSettings(mu=0.3, fixel_mu=0.3, edges=6)
    asm, tol, contacts, cand, syn = _run([ramp, box], fr, mode=mode)
    assert syn.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total


def test_fewest_with_friction():
    R, ramp, box = _slope(25.0)
    fr = FrictionSettings(mu=0.3, fixel_mu=0.3)
    asm, tol, contacts, cand, syn = _run([ramp, box], fr, mode="gravity", fewest=True)
    assert syn.ok, syn.message
    assert len(syn.fixels) == 1
    asm, tol, contacts, cand, syn = _run([ramp, box], fr, mode="robust", fewest=True)
    assert syn.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total


def test_robust_fixture_with_friction_keeps_no_redundant_unloaded_fixel():
    """Cube on a table below the torsion threshold (mu = 0.8 * 0.1 sqrt(3/2)): the
    fixture must hold the turning.  Every fixel left without load under gravity is
    needed by some load case (without it one case is not held), and a locator added
    by hand on the top face, unloaded and useless, is dropped."""
    from fixturing.core.fixel_lp import fixel_problem
    from fixturing.core.fixels import Fixel
    from fixturing.core.prune import cases_held, drop_unloaded_fixels

    d = 0.1
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (-5, -5, 0))
    settings = SynthesisSettings(mode="robust", disturbance=d)
    asm, tol, contacts, cand, syn = _run([floor, box], FrictionSettings(mu=0.8 * d * math.sqrt(1.5)),
                                         mode="robust", disturbance=d)
    assert syn.ok and syn.fixels
    problem = fixel_problem(asm, contacts, cand, tol, settings)
    assert cases_held(problem, syn.fixels)
    for k, f in enumerate(syn.fixels):
        if f.force <= 0.0:
            assert not cases_held(problem, syn.fixels[:k] + syn.fixels[k + 1:])
    face = next(f.name for f in asm.parts[1].planar_faces if f.normal[2] > 0.9)
    top = Fixel(1, face, np.array([0.0, 0.0, 10.0]), np.array([0.0, 0.0, -1.0]), 0.0, -1)
    kept = drop_unloaded_fixels(problem, syn.fixels + [top], "robust")
    assert [id(f) for f in kept] == [id(f) for f in syn.fixels]
    # Frictionless runs are never pruned.
    plain = replace(asm, friction=FrictionSettings())
    assert drop_unloaded_fixels(replace(problem, assembly=plain), syn.fixels + [top], "robust")[-1] is top


def test_an_unloaded_locator_of_a_robust_friction_fixture_is_there_for_a_moment_not_a_slide():
    """The cube of the test above with d < mu < d sqrt(3/2) (mu = 0.9 of the torsion
    threshold, 0.110): friction holds every disturbance force along X and Y (mu >= d)
    and every tipping moment (the weight's normal forces), but not the moment about Z.
    Under gravity the cube rests on the table, so every fixel is a locator without load,
    and each one is there for a turn about Z and nothing else: without it a moment
    case about Z is not held, and every other case is held."""
    from fixturing.core.fixel_lp import fixel_problem
    from fixturing.core.prune import case_words, cases_held

    d = 0.1
    mu = 0.9 * d * math.sqrt(1.5)
    assert d < mu
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (-5, -5, 0))
    asm, tol, contacts, cand, syn = _run([floor, box], FrictionSettings(mu=mu), mode="robust",
                                         disturbance=d)
    assert syn.ok and syn.fixels
    problem = fixel_problem(asm, contacts, cand, tol, SynthesisSettings(mode="robust", disturbance=d))
    for k, f in enumerate(syn.fixels):
        assert f.force == 0.0
        assert f.needed_for and set(f.needed_for) <= {"MZ+", "MZ-"}
        rest = syn.fixels[:k] + syn.fixels[k + 1:]
        others = replace(problem, cases=[c for c in problem.cases if c[0] not in f.needed_for])
        assert cases_held(others, rest)
        assert not cases_held(replace(problem, cases=[c for c in problem.cases if c[0] in f.needed_for]),
                              rest)
    assert case_words("MZ-") == "disturbance moment about -Z" and case_words("gravity") == "gravity"
    # Frictionless fixtures name no locator jobs.
    plain = _run([floor, box], FrictionSettings(), mode="robust", disturbance=d)[-1]
    assert plain.ok and all(f.needed_for is None for f in plain.fixels)
