"""The level certificate: "every zero-work motion is level" shown by two force-like LPs.

:func:`fixturing.core.stability.nonlevel_zero_work` first looks for points
``W c + l g + S m = -+a`` (``c >= 0``) whose residual bounds the non-level
motion LP's optimum; only when it finds none does that LP run.  These tests
compare the certificate with the motion LP on scenes whose free motions are
known by hand: level ones (sliding and spinning on a floor, a lying cylinder
whose only non-level freedom is its own axis), a non-level one (a box on a
5 degree ramp between two point fixels, which can turn about the ramp's
normal) and a verified fixture of a toppling tower.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import stability
from fixturing.core.contacts import find_contacts
from fixturing.core.fixels import Fixel
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part, rotation
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.stability import _level_certificate, nonlevel_motion, nonlevel_zero_work
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.verification import with_fixels

DOWN = np.array([0.0, 0.0, -1.0])


def _floor():
    return box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)


def _wrench(parts, fixels=()):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return asm, tol, with_fixels(asm, None, contacts, list(fixels))


def _fixel(part, point, normal):
    return Fixel(part=part, face="Face", point=np.asarray(point, float), normal=np.asarray(normal, float),
                 force=0.0, region=-1)


def _box_pressed_on_a_floor():
    """Two fixels press a box down onto the floor: it can slide along X, Y and spin about Z."""
    fixels = [_fixel(1, (2, 5, 10), (0, 0, -1)), _fixel(1, (8, 5, 10), (0, 0, -1))]
    return _wrench([_floor(), box_part("Box", (10, 10, 10), (0, 0, 0))], fixels)


def _lying_cylinder():
    """A cylinder on the floor: it slides and spins about Z (level); rolling about its own
    axis (Y, horizontal) is excluded by the spin rows, not by any contact."""
    return _wrench([_floor(), cylinder_part("Lying", 5, 20, (0, 0, 5), (0, 1, 0))])


def _box_on_a_ramp_between_two_points():
    """A 10 mm box on a frictionless 5 degree ramp, held by one point fixel at the centre of
    each of its two faces across the slope: it can turn about the ramp's normal through
    its centre (zero work: the centre of mass stays put), 5 degrees off the vertical."""
    R = rotation((0, 1, 0), 5.0)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    fixels = [_fixel(1, R @ (0, 5, 5), R @ (1, 0, 0)), _fixel(1, R @ (10, 5, 5), R @ (-1, 0, 0))]
    return _wrench([ramp, box], fixels)


@pytest.mark.parametrize("scene", [_box_pressed_on_a_floor, _lying_cylinder])
def test_certificate_shows_level_freedoms_as_the_motion_lp_does(scene):
    asm, tol, wm = scene()
    assert nonlevel_motion(wm, DOWN, tol=tol) is None  # the motion LP: every free motion is level
    solves: list = []
    assert _level_certificate(wm, DOWN, None, solves, tol)
    assert [s["lp"] for s in solves] == ["level-certificate"] * 2
    solves = []
    assert not nonlevel_zero_work(wm, DOWN, solves=solves, tol=tol)
    assert "non-level" not in [s["lp"] for s in solves]  # the certificate decided


def test_a_turn_about_a_tilted_axis_is_not_certified_and_the_motion_lp_finds_it():
    asm, tol, wm = _box_on_a_ramp_between_two_points()
    assert not _level_certificate(wm, DOWN, None, [], tol)
    solves: list = []
    assert nonlevel_zero_work(wm, DOWN, solves=solves, tol=tol)
    assert "non-level" in [s["lp"] for s in solves]
    q = nonlevel_motion(wm, DOWN, tol=tol)
    r0 = wm.row_of_part[1]
    w = q[r0 + 3:r0 + 6]
    normal = rotation((0, 1, 0), 5.0) @ np.array([0.0, 0.0, 1.0])
    # A turn about the ramp's normal: the angular velocity is along it, not vertical.
    assert abs(w @ normal) == pytest.approx(np.linalg.norm(w), rel=1e-6)
    assert np.linalg.norm(np.cross(w, DOWN)) > 0.05 * np.linalg.norm(w)


def test_certificate_of_a_verified_tower_fixture_matches_the_motion_lp():
    """A toppling 6-box tower's gravity fixture leaves level sliding free: the certificate
    shows it, the motion LP agrees, and the verification says so."""
    parts = [_floor()] + [box_part(f"B{i}", (20, 20, 10), (-10 + 12.0 * i, -10, 10 * i)) for i in range(6)]
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    assert syn.verification.verdict == stability.NEUTRAL
    assert "level motions remain free" in syn.message
    wm = with_fixels(asm, None, contacts, syn.fixels)
    assert _level_certificate(wm, DOWN, None, [], tol)
    assert nonlevel_motion(wm, DOWN, tol=tol) is None
