"""Gravity margins: tilt of gravity, load factor, support polygon (analytic cases)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixturing.core.margins import gravity_margins, load_factor, support_margin, tilt_margin
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part
from fixturing.core.tolerance import Tolerances



def floor_part(size=400.0):
    """A fixed slab whose top face is the plane z = 0, centred on the origin."""
    return box_part("Floor", (size, size, 10.0), (-size / 2, -size / 2, -10.0), fixed=True)


def _box_on_floor(size=(100.0, 100.0, 100.0), x0=-50.0):
    box = box_part("Box", size, (x0, -size[1] / 2, 0.0), mass=2.0)
    res = run_analysis(Assembly([floor_part(), box]))
    return res.assembly, res.contacts


def test_frictionless_box_on_a_floor_takes_no_tilt():
    asm, cts = _box_on_floor()
    assert tilt_margin(asm, cts).degrees == pytest.approx(0.0, abs=1e-6)


def test_friction_limits_the_tilt_by_slipping_on_the_inscribed_cone():
    # Slip: the inscribed 8-edge cone's narrowest half-angle is
    # atan(mu cos(pi/8)); tipping a cube needs atan(50/50) = 45 degrees.
    asm, cts = _box_on_floor()
    mu = 0.3
    tm = tilt_margin(asm, cts, mu)
    assert tm.degrees == pytest.approx(math.degrees(math.atan(mu * math.cos(math.pi / 8))), abs=1e-4)
    assert tm.tipping_load == pytest.approx(mu * math.cos(math.pi / 8), rel=1e-4)
    assert abs(tm.towards[2]) < 1e-9  # a sideways direction


def test_high_friction_tall_box_tips_at_its_geometric_angle():
    # 100 x 100 x 300 box, COM 150 mm up, 50 mm from each edge: atan(50/150).
    asm, cts = _box_on_floor((100.0, 100.0, 300.0))
    tm = tilt_margin(asm, cts, 2.0)
    assert tm.degrees == pytest.approx(math.degrees(math.atan(50 / 150)), abs=1e-4)
    # It tips over an edge: towards +-X or +-Y.
    assert max(abs(tm.towards[0]), abs(tm.towards[1])) == pytest.approx(1.0, abs=1e-6)


def test_support_margin_is_the_distance_of_the_com_to_the_support_edge():
    asm, cts = _box_on_floor()
    assert support_margin(asm, cts, 1) == pytest.approx(50.0, abs=1e-6)
    # Hanging 30 mm over the floor's edge (floor spans -200..200 in x).
    asm, cts = _box_on_floor(x0=130.0)
    # The box spans x 130..230, COM at x = 180, the support ends at x = 200.
    assert support_margin(asm, cts, 1) == pytest.approx(20.0, abs=1e-6)
    asm, cts = _box_on_floor(x0=170.0)  # COM at 220: outside by 20
    assert support_margin(asm, cts, 1) == pytest.approx(-20.0, abs=1e-6)
    # COM over the floor's edge (x = 200), up to round-off: on the edge, not "outside".
    asm, cts = _box_on_floor(x0=150.0 + 1e-9)
    assert support_margin(asm, cts, 1) == 0.0
    # The round-off band is the tolerance object's: without it the 1e-9 mm shows
    # (far above the 3e-14 mm spacing of floats at 200 mm, so on every platform).
    raw = support_margin(asm, cts, 1, Tolerances(support_edge=0.0))
    assert raw != 0.0 and abs(raw) < 1e-8
    asm, cts = _box_on_floor(x0=150.05)  # 0.05 mm outside, inside a 1e-2 band of the 50 mm spread
    assert support_margin(asm, cts, 1) == pytest.approx(-0.05, abs=1e-9)
    assert support_margin(asm, cts, 1, Tolerances(support_edge=1e-2)) == 0.0


def test_load_factor_of_a_supported_box_is_unbounded_above():
    asm, cts = _box_on_floor()
    lo, hi = load_factor(asm, cts, 1)
    assert lo == pytest.approx(0.0, abs=1e-9) and hi == math.inf
    gm = gravity_margins(asm, cts, 0.5)
    d = gm.as_dict(asm)
    assert d["parts"]["Box"]["load_factor_max_unbounded"] is True
    assert d["parts"]["Box"]["support_margin_mm"] == pytest.approx(50.0)
    assert d["tilt_deg"] == pytest.approx(math.degrees(math.atan(0.5 * math.cos(math.pi / 8))), abs=1e-4)


def test_fixture_quality_of_a_box_held_by_seven_fixels_and_joint_closure():
    # The seven contacts of the closure tests, scaled to a 100 mm cube on a floor
    # (the floor's four corner points stand in for the bottom contact).
    from fixturing.core.fixture_quality import fixture_quality
    from fixturing.core.model import Contact

    asm, cts = _box_on_floor()
    c = np.array([0.0, 0.0, 50.0])
    spec = [((-50, -25, 25), (1, 0, 0)), ((-25, -50, 25), (0, 1, 0)), ((50, 0, 50), (-1, 0, 0)),
            ((0, 50, 50), (0, -1, 0)), ((-25, 0, 100), (0, 0, -1)), ((0, -25, 100), (0, 0, -1))]
    fx = [Contact(1, -1, np.array([p], float), np.array(n, float), "fixel") for p, n in spec]
    q = fixture_quality(asm, cts + fx)
    pq = q.parts[0]
    assert pq.closure.closed and q.assembly_closed is True
    assert pq.eps_l1.value > 0 and pq.length == pytest.approx(asm.parts[1].size / 2)
    assert q.margins.tilt.degrees == pytest.approx(90.0)
    # Without the top fixels the box can lift: neither closure holds.
    q2 = fixture_quality(asm, cts + fx[:4])
    assert not q2.parts[0].closure.closed and q2.assembly_closed is False
    assert "slide along +Z" in q2.parts[0].closure.free
    # More than 12 contact points: the L-infinity epsilon is not computed, and the
    # summary says why instead of printing "nan".
    extra = [Contact(1, -1, np.array([p], float) + 1.0, np.array(n, float), "fixel") for p, n in spec[:4]]
    q3 = fixture_quality(asm, cts + fx + extra)
    assert not np.isfinite(q3.parts[0].eps_linf.value)
    (line,) = [ln for ln in q3.summary_lines(asm) if ln.startswith("Box")]
    assert "Linf not computed for more than 12 contact points" in line and "nan" not in line
    d = q2.as_dict(asm)
    assert d["parts"]["Box"]["closure"] is False and d["assembly_closure"] is False
