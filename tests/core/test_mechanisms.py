"""Gravity mode stops the zero-work motions that gravity-only fixels leave.

A box on a frictionless ramp tilted by 5 degrees: the gravity LP's one
fixel on the downhill face holds the weight, but the box can still turn
about that fixel, about an axis normal to the ramp (5 degrees off vertical):
zero work to first order, not level, so verification refused the fixture.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core.mechanisms import blocking_case
from fixturing.core.model import Assembly
from fixturing.core.pipeline import FixtureOptions, run_fixture
from fixturing.core.polyhedron import box_part, rotation
from fixturing.core.regions import RegionSettings
from fixturing.core.stability import STABLE, analyze, nonlevel_zero_work
from fixturing.core.synthesis import SynthesisSettings
from fixturing.core.wrench import fixture_wrench


def ramp(angle=5.0):
    R = rotation((0, 1, 0), angle)
    return Assembly([box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R,
                              pivot=(0, 0, 0), fixed=True),
                     box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))])


def _gravity_fixture(asm):
    out = run_fixture(asm, FixtureOptions(synthesis=SynthesisSettings(mode="gravity"),
                                          regions=RegionSettings(forbid=["Ramp"])))
    return out, [c for c in out.analysis.contacts if c.b >= 0]


def test_gravity_fixture_on_a_ramp_verifies_and_the_forces_balance_the_weight():
    asm = ramp()
    out, between = _gravity_fixture(asm)
    syn = out.synthesis
    assert syn.ok and syn.verification.ok, syn.message
    assert "zero-work motion" in syn.message
    assert all(f.part == 1 for f in syn.fixels) and len(syn.fixels) >= 2
    tol = out.analysis.tolerances
    down = asm.gravity / np.linalg.norm(asm.gravity)
    wm = fixture_wrench(asm, between, syn.fixels)
    assert not nonlevel_zero_work(wm, down, tol=tol)
    # An independent stability run with the fixels: no free motion but the level slide along Y.
    contacts = between + [f.contact() for f in syn.fixels]
    st = analyze(asm, contacts, tol, min_mu=False)
    assert st.verdict in (STABLE, "neutral")
    total = np.zeros(3)
    for col, ci in enumerate(st.wrench.point_contact):
        total += st.forces[col] * contacts[ci].normal  # every contact pushes on the box (a = 1)
    weight = asm.parts[1].mass * 9.80665
    assert total == pytest.approx([0.0, 0.0, weight], abs=1e-6 * weight)
    # The downhill fixels carry the slope's share of the weight: m g sin(5 deg).
    along = sum(f.force for f in syn.fixels)
    assert along == pytest.approx(weight * np.sin(np.radians(5.0)), rel=1e-4)


def test_the_blocking_load_does_positive_work_along_the_motion_it_stops():
    asm = ramp()
    out, between = _gravity_fixture(asm)
    syn = out.synthesis
    tol = out.analysis.tolerances
    g = fixture_wrench(asm, between, []).g
    heavy = max(syn.fixels, key=lambda f: f.force)  # the gravity LP's own fixel
    case = blocking_case(asm, between, [heavy], g, 0.1, tol)
    assert case is not None
    d = case - g
    # the box's rows: the load is a moment about a horizontal axis, no force along the level slide
    assert abs(d[1]) < 1e-12 and np.abs(d[3:5]).max() > 0
    assert blocking_case(asm, between, syn.fixels, g, 0.1, tol) is None
