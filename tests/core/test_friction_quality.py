"""Fixture quality with friction: the fixture run's settings reach the metrics.

A squat box resting on a floor with no fixel: it is not in closure (nothing
holds it against a lift), so both epsilons are 0, not NaN.  Its tilt margin
is the sliding threshold of the inscribed cone of k = 8 edges: the octagon of
tangential directions has in-radius ``mu cos(pi / 8)``, so gravity may tilt by
``atan(mu cos(pi / 8))`` in the weakest direction before the box slides
(tipping needs ``atan(w / h)``, far more for a 100 x 80 x 20 box).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixturing import api
from fixturing.core.closure import PointContact, contact_wrenches
from fixturing.core.friction import FrictionSettings
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part
from fixturing.core.quality import epsilon_l1, epsilon_linf
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize


def _fixture_run(mu: float):
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (100, 80, 20), (-50, -40, 0))
    asm = Assembly([floor, box], friction=FrictionSettings(mu=mu))
    res = run_analysis(asm, require_fixed=True)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    syn = synthesize(asm, between, cand, res.tolerances, SynthesisSettings(mode="gravity"))
    assert syn.ok and not syn.fixels  # friction or not, the floor carries the weight
    return asm, api._fixture_quality(res, between, syn, None)


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_fixture_run_quality_uses_the_runs_friction(mu):
    asm, q = _fixture_run(mu)
    d = q.as_dict(asm)
    assert d["friction_mu"] == mu and d["cone_edges"] == 8
    assert d["tilt_deg"] == pytest.approx(math.degrees(math.atan(mu * math.cos(math.pi / 8))), abs=1e-6)
    part = d["parts"]["Box"]
    assert part["closure"] is False
    assert part["closure_kind"] == ("force" if mu > 0 else "form")
    assert part["epsilon_l1"]["value"] == 0.0
    assert part["epsilon_linf"]["value"] == 0.0  # was NaN with friction (qhull on a degenerate sum)


def test_linf_epsilon_is_zero_when_the_contacts_do_not_positively_span():
    """Four corner contacts below a cube, mu = 0.5: the wrenches span R^6 (forces in the
    cones at four points) but all push up, so the origin is on the set's boundary."""
    pts = [(x, y, -1.0) for x in (-1.0, 1.0) for y in (-1.0, 1.0)]
    pcs = [PointContact(np.array(p), np.array([0.0, 0.0, 1.0]), 0.5, "floor") for p in pts]
    cw = contact_wrenches(pcs, np.zeros(3), 1.0, edges=8)
    assert np.linalg.matrix_rank(cw.G) == 6
    assert epsilon_l1(cw).value == 0.0
    e = epsilon_linf(cw)
    assert e.value == 0.0 and "not inside" in e.note
