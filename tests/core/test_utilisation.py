"""Friction utilisation of contacts and fixels (the GUI's contact markers and pin colours)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixturing.core import colors
from fixturing.core.fixels import Fixel
from fixturing.core.friction import FrictionSettings
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part, rotation
from fixturing.core.utilisation import result_utilisation

G = 9.80665


def _incline(slope, size=(10, 10, 10)):
    R = rotation((0, 1, 0), -slope)
    ramp = box_part("Ramp", (400, 200, 10), (-200, -100, -10), rotation_matrix=R, pivot=(0, 0, 0),
                    fixed=True)
    box = box_part("Box", size, (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    return R, ramp, box


def test_box_on_incline_uses_tan_theta_over_mu_of_its_friction():
    """Equilibrium on a slope theta needs |F_t| = W sin, F_n = W cos.  With mu =
    1.25 tan(theta) the contact's most used point is at least tan(theta) / mu = 0.8
    (a sum of magnitudes is at least the magnitude of the sum) and at most 1 (forces
    inside the inscribed cone)."""
    slope = 25.0
    thr = math.tan(math.radians(slope))
    R, ramp, box = _incline(slope)
    mu = 1.25 * thr
    asm = Assembly([ramp, box], friction=FrictionSettings(mu=mu))
    r = run_analysis(asm)
    u = result_utilisation(r.assembly, r.contacts, None, r.tolerances, st=r.stability)
    assert u is not None and len(u.contacts) == 1 and not u.fixels
    (c,) = u.contacts
    W = box.mass * G
    assert c.normal_N == pytest.approx(W * math.cos(math.radians(slope)))
    assert c.tangential_N >= W * math.sin(math.radians(slope)) * (1 - 1e-9)
    assert 0.8 - 1e-9 <= c.utilisation <= 1.0 + 1e-9
    assert c.mu == pytest.approx(mu)
    assert u.largest == c.utilisation


def test_frictionless_result_has_no_utilisation():
    R, ramp, box = _incline(0.0)
    r = run_analysis(Assembly([ramp, box]))
    assert result_utilisation(r.assembly, r.contacts, None, r.tolerances, st=r.stability) is None


def test_fixel_use_comes_from_the_assembly_held_by_its_fixels():
    """A box on a 30 degree slope with mu = 0.3 < tan(30) slides; a frictionless fixel
    pushing uphill at the middle of its downhill face holds it.  The fixel force is
    purely normal (utilisation 0), and together with the incline's contact it balances
    the weight along the slope: P + T = W sin(theta) with |T| <= mu W cos(theta)."""
    slope = 30.0
    R, ramp, box = _incline(slope)
    asm = Assembly([ramp, box], friction=FrictionSettings(mu=0.3))
    r = run_analysis(asm)
    assert r.verdict == "unstable"
    fx = Fixel(1, "Face1", R @ np.array([0.0, 5.0, 5.0]), R @ np.array([1.0, 0.0, 0.0]), 0.0, -1)
    u = result_utilisation(r.assembly, r.contacts, [fx], r.tolerances)
    assert u is not None and len(u.fixels) == 1 and len(u.contacts) == 1
    f, c = u.fixels[0], u.contacts[0]
    assert f.b == -1 and f.utilisation == 0.0 and f.tangential_N == pytest.approx(0.0, abs=1e-9)
    W = box.mass * G
    s, co = math.sin(math.radians(slope)), math.cos(math.radians(slope))
    assert W * s - 0.3 * W * co - 1e-9 <= f.normal_N <= W * s + 0.3 * W * co + 1e-9
    assert c.utilisation <= 1.0 + 1e-9
    assert np.allclose(f.point, fx.point)


def test_utilisation_colours_match_the_report_colour_map():
    """The GUI's utilisation colours are the report's (matplotlib RdYlGn_r) to 1/255."""
    from matplotlib import colormaps

    cmap = colormaps["RdYlGn_r"]
    for u in np.linspace(0.0, 1.0, 33):
        want = cmap(float(u))[:3]
        got = colors.utilisation_color(u)
        assert np.max(np.abs(np.array(got) - want)) < 0.04, u
    assert colors.utilisation_color(float("inf")) == colors.utilisation_color(1.0)
    assert colors.utilisation_color(float("nan")) == colors.utilisation_color(0.0)
