"""Friction in the JSON and HTML reports."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fixturing.core.friction import FrictionSettings
from fixturing.report.jsonout import SCHEMA_VERSION, analysis_dict
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part, rotation
from fixturing.report.html import write_analysis_html

G = 9.80665


def _slope(mu):
    R = rotation((0, 1, 0), -30.0)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    return run_analysis(Assembly([ramp, box], friction=FrictionSettings(mu=mu)))


def test_json_reports_friction_per_contact_and_the_threshold():
    thr = math.tan(math.radians(30))
    r = _slope(1.25 * thr)
    data = json.loads(json.dumps(analysis_dict(r), allow_nan=False))
    assert data["version"] == SCHEMA_VERSION == 2
    assert data["friction"] == {"mu": pytest.approx(1.25 * thr), "fixel_mu": 0.0, "cone_edges": 8,
                                "cone": "inscribed", "frictionless": False, "parts_with_friction": {}}
    assert data["min_mu_to_hold"] == pytest.approx(thr, abs=1e-6)
    (c,) = data["contacts"]
    weight = r.assembly.parts[1].mass * G
    n = np.asarray(c["normal"])
    # The normal forces carry W cos(theta); the tangential ones at least W sin(theta).
    assert sum(c["force_N"]) == pytest.approx(weight * math.cos(math.radians(30)), rel=1e-5)
    assert sum(c["tangential_N"]) >= weight * math.sin(math.radians(30)) * (1 - 1e-5)
    assert c["mu"] == pytest.approx(1.25 * thr)
    assert 1 / 1.25 - 1e-6 <= c["utilisation"] <= 1.0
    assert data["held_by_friction"] == {"Box": 1} and data["failure"] is None
    assert n @ np.array([0, 0, 1.0]) > 0


def test_json_failure_names_the_sliding_contact():
    r = _slope(0.3)
    data = json.loads(json.dumps(analysis_dict(r), allow_nan=False))
    assert data["verdict"] == "unstable"
    assert data["failure"]["sliding"] == [0] and data["failure"]["opening"] == []
    row = data["failure"]["contacts"][0]
    assert row["part"] == "Box" and row["other"] == "Ramp" and row["state"] == "slides"
    assert row["direction"] == pytest.approx([-math.cos(math.radians(30)), 0.0, -0.5], abs=1e-6)
    assert data["contacts"][0]["tangential_N"] is None


def test_frictionless_json_keeps_its_fields():
    r = _slope(0.0)
    data = analysis_dict(r)
    assert data["friction"]["frictionless"] is True
    assert data["min_mu_to_hold"] is None and data["failure"] is None
    assert data["contacts"][0]["mu"] == 0.0


def test_html_shows_the_contacts_closest_to_slipping_and_the_settings(tmp_path):
    r = _slope(0.8)
    page = write_analysis_html(tmp_path / "r.html", r, pictures=[]).read_text()
    assert "Contacts closest to slipping" in page and 'id="slipping"' in page
    assert "friction: mu (default)" in page and "8 edges, inscribed" in page
    assert "Box held by friction" in page
    failing = write_analysis_html(tmp_path / "f.html", _slope(0.3), pictures=[]).read_text()
    assert "How it fails" in failing and "Box slides down on Ramp" in failing


def _slope_fixture(fixel_mu, mu=0.0):
    from fixturing.core.regions import RegionSettings, build_candidates
    from fixturing.core.synthesis import SynthesisSettings, synthesize
    from fixturing.report.jsonout import fixture_dict

    R = rotation((0, 1, 0), -30.0)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    asm = Assembly([ramp, box], friction=FrictionSettings(mu=mu, fixel_mu=fixel_mu))
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    syn = synthesize(asm, between, cand, res.tolerances, SynthesisSettings(mode="gravity", grid_spacing=2.5))
    assert syn.ok, syn.message
    return box, json.loads(json.dumps(fixture_dict(res, syn), allow_nan=False))


def test_fixture_json_gives_each_fixels_tangential_force_and_utilisation():
    """Box on a frictionless 30 deg slope, fixels with mu = 0.5.  The ramp pushes
    only along its normal, so the fixels carry the weight's share along the slope,
    W sin(30 deg): the fixels' force magnitudes add up to at least that.  Each
    fixel's force lies in its cone: utilisation = tangential / (mu normal) <= 1."""
    box, data = _slope_fixture(0.5)
    weight = box.mass * G
    fixels = data["fixels"]
    assert fixels
    for f in fixels:
        assert f["mu"] == 0.5 and f["tangential_N"] >= 0.0
        assert f["tangential_N"] <= 0.5 * f["force_N"] * (1 + 1e-6) + 1e-9 * weight
        if f["force_N"] > 0:
            assert f["utilisation"] == pytest.approx(f["tangential_N"] / (0.5 * f["force_N"]), rel=1e-6, abs=1e-9)
    assert any(f["tangential_N"] > 1e-6 * weight for f in fixels)  # the fixels' friction is used
    total = sum(math.hypot(f["force_N"], f["tangential_N"]) for f in fixels)
    assert total >= weight * 0.5 * (1 - 1e-6)


def test_frictionless_fixels_report_no_tangential_force():
    """Part friction 0.8 tan(30 deg) and frictionless fixels: each fixel pushes along
    its normal only (tangential 0, utilisation 0); the ramp's friction carries part
    of the slope's share."""
    box, data = _slope_fixture(0.0, mu=0.8 * math.tan(math.radians(30)))
    assert data["fixels"]
    for f in data["fixels"]:
        assert f["mu"] == 0.0 and f["tangential_N"] == 0.0 and f["utilisation"] == 0.0
