"""Real documents made by other people, as a new user would run them.

The files are in ``tests/data/real`` (sources and licences in its README):
Assembly4 examples and a ball-bearing STEP from Zolko-123/FreeCAD_Examples,
CC0 1.0; a FreeCAD 1.0 Assembly workbench crank-slider from
AnesBenmerzoug/FreeCAD-Assembly2MuJoCo, LGPL 2.1; NIST's CTC-01 test part
(STEP AP203), a US government work.  Each test uses the smallest document
that shows the behaviour.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

from clikit import cli as run_cli  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "tests" / "data" / "real"
HYPNOTIC = REAL / "asm4_hypnotic" / "asm_Hypnotic.fcstd"
BIELLE = REAL / "asm4_bielle" / "asm_Bielle.fcstd"
BEARING = REAL / "bearing" / "bearing_20x37x9.stp"
CRANK = REAL / "fc1_crank_slider" / "crank_and_slider_assembly.FCStd"
CTC01 = REAL / "nist_ctc_01" / "nist_ctc_01_asme1_ap203.stp"
FREECAD_1 = int(FreeCAD.Version()[0]) >= 1
TIMEOUT = 900


def cli(*args):
    return run_cli(*args, timeout=TIMEOUT)


def assert_one_line_error(proc, code, *words):
    assert proc.returncode == code, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, proc.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_assembly4_parts_carry_their_link_labels_and_body_is_ambiguous(tmp_path):
    # Every part of this Assembly4 model is a PartDesign "Body" shown through a link.
    proc = cli("analyze", HYPNOTIC, "--fixed", "Body")
    assert_one_line_error(proc, 2, "--fixed Body matches 3 parts", "Support", "Wheel", "Triangle")
    out = tmp_path / "r.json"
    proc = cli("analyze", HYPNOTIC, "--fixed", "Support", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    labels = {p["label"]: p for p in data["parts"]}
    assert set(labels) == {"Support", "Wheel", "Triangle"}
    assert labels["Support"]["fixed"] and not labels["Wheel"]["fixed"]
    assert "Body" not in proc.stdout  # the verdict names the parts as the tree shows them
    # the full path stays available
    assert any(p["name"].endswith("Wheel.Body") for p in data["parts"])


def test_everything_fixed_by_a_wildcard_then_movable_overrides():
    proc = cli("analyze", HYPNOTIC, "--fixed", "*")
    assert_one_line_error(proc, 2, "every part is fixed", "Wheel", "named with --fixed")
    proc = cli("analyze", HYPNOTIC, "--fixed", "*", "--movable", "Wheel")
    assert proc.returncode == 0, proc.stderr
    assert "Wheel" in proc.stdout


def test_screws_in_tapped_holes_are_bonded_by_the_fastener_rule(tmp_path):
    out = tmp_path / "r.json"
    proc = cli("analyze", BIELLE, "--fixed", "Cuve", "--json", out)
    assert proc.returncode == 0, proc.stderr
    fast = [ln for ln in proc.stdout.splitlines() if "bonded as fastener" in ln]
    assert len(fast) == 1 and fast[0].count("Screw") == 2, proc.stdout
    data = json.loads(out.read_text())
    assert sum(1 for c in data["contacts"] if c["kind"] == "bond") == 12  # two bonds of six


def test_without_the_rule_the_overlap_is_refused_with_the_way_on():
    proc = cli("analyze", BIELLE, "--fixed", "Cuve", "--no-auto-bond")
    assert_one_line_error(proc, 2, "overlap by", "mm^3 accepted", "--bond", "--exclude", "Bielle")


def test_excluding_the_screws_by_wildcard_leaves_three_parts(tmp_path):
    out = tmp_path / "r.json"
    proc = cli("analyze", BIELLE, "--fixed", "Cuve", "--no-auto-bond", "--exclude", "M6x20*",
               "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert len(data["parts"]) == 3
    assert "left out (--exclude): M6x20*" in proc.stdout


def test_a_stalled_clean_motion_qp_falls_back_to_the_lp(tmp_path):
    """The bearing's clean fall-down QP (180 variables) ran past 15 minutes on highspy."""
    from fixturing import api
    from fixturing.core import budget, lp

    if not lp.has_qp():
        pytest.skip("needs highspy's QP")
    with budget.use_limits(qp=0.05):
        run = api.analyze_path(BEARING, fixed=["Solid15"])
    res = run.analysis
    clean = [s for s in res.stability.solves if s["lp"] == "velocity-clean"]
    assert clean and clean[0]["status"] in (lp.TIME_LIMIT, lp.OPTIMAL)
    if clean[0]["status"] == lp.TIME_LIMIT:
        assert any("clean fall-down motion" in w for w in res.warnings)
    assert res.verdict == "unstable"
    # the LP's motion still lowers the weight: the falling parts' centres move down in sum
    g = res.assembly.gravity
    work = sum(res.assembly.parts[m.part].mass * float(m.v @ g) for m in res.stability.motion)
    assert res.stability.motion and work > 0


def _weight_rate(data) -> float:
    """d/dt of the height of the moving parts' mass, sum m * vz at each centre of mass."""
    rate = 0.0
    parts = {p["label"]: p for p in data["parts"]}
    for label, m in data["motion"].items():
        com = np.asarray(parts[label]["com_mm"])
        v = np.asarray(m["v"]) + np.cross(np.asarray(m["w"]), com)
        rate += parts[label]["mass_kg"] * v[2]
    return rate


def test_freecad1_assembly_grounded_base_and_its_joints_named(tmp_path):
    """A FreeCAD 1.0 Assembly: Base grounded by its joint, the linkage falls (no
    joint is modelled).  FreeCAD 0.20 drops the assembly object on open: said so."""
    out = tmp_path / "r.json"
    proc = cli("analyze", CRANK, "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    parts = {p["label"]: p for p in data["parts"]}
    assert set(parts) == {"Base", "Crank", "ConnectingRod", "SliderRod"}
    assert [k for k, p in parts.items() if p["fixed"]] == ["Base"]
    assert data["verdict"] == "unstable"
    assert set(data["motion"]) == {"Crank", "ConnectingRod", "SliderRod"}
    assert _weight_rate(data) < 0  # the motion shown lowers the weight
    warnings = "\n".join(data["warnings"])
    # HiGHS' QP fails at once on this motion cone (hundreds of points on the
    # pins' rings): the motion is then cleaned by the least-L1 LP, and said so.
    status = {s["lp"]: s["status"] for s in data["solver"]}
    if status.get("velocity-clean") == "error":
        assert status.get("velocity-clean-l1") == "optimal"
        assert "cleaned by least L1 instead" in warnings
        assert "may include needless motion" not in warnings
    if FREECAD_1:
        assert "Slider joint Slider (SliderRod and Base) is not modelled" in warnings
        assert "Revolute joint Revolute (Crank and Base) is not modelled" in warnings
    else:
        assert "written by FreeCAD 1.0" in warnings
        assert "Assembly::AssemblyObject" in warnings


def test_freecad1_assembly_everything_fixed_says_by_what():
    proc = cli("analyze", CRANK, "--fixed", "Crank", "ConnectingRod", "SliderRod")
    assert_one_line_error(proc, 2, "every part is fixed", "Base (by grounded joint GroundedJoint)",
                          "SliderRod, ConnectingRod, Crank (named with --fixed)", "--movable")


def test_nist_ctc01_plate_is_one_part_that_falls(tmp_path):
    """NIST CTC-01: one solid, named by its STEP product; its mass is density x volume."""
    out = tmp_path / "r.json"
    proc = cli("analyze", CTC01, "--json", out)
    assert_one_line_error(proc, 2, "nothing is fixed")
    proc = cli("fixture", CTC01, "--mode", "gravity", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    (part,) = data["parts"]
    # the STEP product's name, not the importer's label of its unnamed solid ("SOLID")
    assert part["label"] == "nist_ctc_01_asme1_rd"
    assert data["fixels"] and {f["label"] for f in data["fixels"]} == {"nist_ctc_01_asme1_rd"}
    assert "fixel 1: nist_ctc_01_asme1_rd.Face" in proc.stdout
    assert "SOLID" not in proc.stdout
    assert part["mass_kg"] == pytest.approx(7850e-9 * part["volume_mm3"], rel=1e-6)
    assert 100 < part["mass_kg"] < 130  # the 115 kg plate the issue names
    assert data["verdict_before"] == "unstable" and data["fixture_found"]
    assert data["verdict_after"] in ("stable", "neutral")  # gravity mode: it no longer falls
    # the fixel forces (along their normals) balance the weight
    total = sum(f["force_N"] * np.asarray(f["normal"]) for f in data["fixels"])
    weight = part["mass_kg"] * 9.80665
    assert total[2] == pytest.approx(weight, rel=1e-3)
    assert np.hypot(total[0], total[1]) < 1e-3 * weight


def test_freecad1_crank_slider_gravity_fixture_verifies():
    """Gravity mode on the crank-slider used to exit 3: "SliderRod can move without work".

    The saved linkage is tilted by 1.2 degrees and its joints are not
    modelled: SliderRod rests on Base at one point and hangs from the
    connecting rod's pin, so the gravity-only fixels (on ConnectingRod and
    Crank) left it a swing about the pin's tilted axis that costs no work to
    first order.  Synthesis now adds a load case along that motion; the
    fixture verifies, and an independent stability run with the fixels agrees.
    """
    from fixturing import api
    from fixturing.core.stability import analyze

    run = api.fixture_path(CRANK, mode="gravity")
    syn = run.synthesis
    assert syn is not None and syn.ok and syn.verification.ok, syn.message
    assert "zero-work motion" in syn.message
    res = run.analysis
    asm = res.assembly
    slider = asm.index("SliderRod")
    assert any(f.part == slider for f in syn.fixels)  # the swing is stopped on the rod itself
    between = [c for c in res.contacts if c.b >= 0]
    contacts = between + [f.contact() for f in syn.fixels]
    st = analyze(asm, contacts, res.tolerances, min_mu=False)
    assert st.verdict == "stable"
    # The forces from the fixed Base and from the fixels carry the three moving
    # parts' weight (contacts among the moving parts cancel in the sum).
    fixed = {k for k, p in enumerate(asm.parts) if p.fixed}
    total = np.zeros(3)
    for col, ci in enumerate(st.wrench.point_contact):  # one column per contact point
        c = contacts[ci]
        if c.b in fixed or c.b < 0:  # from Base or a fixel, on the moving part a
            total += st.forces[col] * c.normal
        elif c.a in fixed:
            total -= st.forces[col] * c.normal
    weight = sum(asm.parts[p].mass for p in asm.movable) * 9.80665
    assert total[2] == pytest.approx(weight, rel=1e-4)
    assert np.hypot(total[0], total[1]) < 1e-4 * weight
