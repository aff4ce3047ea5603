"""The command line ``python -m fixturing`` run as a separate process on saved documents."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

from FreeCAD import Placement, Rotation, Vector  # noqa: E402

from clikit import ROOT, TIMEOUT, add_box, cli, sha256  # noqa: E402,F401
from clikit import save_doc as save  # noqa: E402

G = 9.80665
STEEL = 7850.0


def _pocket(doc):
    """A block in a pocket of four fixed walls on a fixed floor: stable."""
    add_box(doc, "Floor", (100, 100, 10), (-30, -30, -10), True)
    add_box(doc, "WallW", (10, 60, 20), (-10, -10, 0), True)
    add_box(doc, "WallE", (10, 60, 20), (30, -10, 0), True)
    add_box(doc, "WallS", (30, 10, 20), (0, -10, 0), True)
    add_box(doc, "WallN", (30, 10, 20), (0, 40, 0), True)
    add_box(doc, "Block", (30, 40, 15), (0, 0, 0))


def _overhang(doc):
    """A box overhanging the edge of another; the floor is fixed only by name (Label Ground)."""
    add_box(doc, "Floor", (200, 200, 10), (-50, -50, -10)).Label = "Ground"
    add_box(doc, "Base", (40, 40, 30), (0, 0, 0))
    add_box(doc, "Over", (40, 20, 20), (30, 10, 30))


def _overlap(doc):
    add_box(doc, "Floor", (200, 200, 10), (-50, -50, -10), True)
    add_box(doc, "Left", (20, 20, 20), (0, 0, 0))
    add_box(doc, "Right", (20, 20, 20), (18, 0, 0))


@pytest.fixture
def stable_file(tmp_path):
    return save(tmp_path / "pocket.FCStd", _pocket)


@pytest.fixture
def unstable_file(tmp_path):
    return save(tmp_path / "overhang.FCStd", _overhang)


@pytest.fixture
def table_file(tmp_path):
    spec = importlib.util.spec_from_file_location(
        "make_examples_for_tests", ROOT / "resources" / "examples" / "make_examples.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return Path(module.table_and_boxes(str(tmp_path / "t.FCStd")))


def part_entry(data, name):
    (entry,) = [p for p in data["parts"] if p["name"] == name]
    return entry


def assert_clean_failure(proc, *words):
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ")
    for word in words:
        assert word in lines[0]


# --------------------------------------------------------------------------- analyze


def test_analyze_stable_document(stable_file, tmp_path):
    out = tmp_path / "out.json"
    digest = sha256(stable_file)
    proc = cli("analyze", stable_file, "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert "stable" in proc.stdout
    data = json.loads(out.read_text())
    assert data["version"] == 2
    assert data["verdict"] == "stable"
    assert data["motion"] is None

    block = part_entry(data, "Block")
    assert block["fixed"] is False
    mass = STEEL * 30 * 40 * 15 * 1e-9
    assert math.isclose(block["mass_kg"], mass, rel_tol=1e-6)
    assert np.allclose(block["com_mm"], (15, 20, 7.5), atol=1e-6)
    assert all(p["fixed"] for p in data["parts"] if p["name"] != "Block")

    assert data["contacts"]
    total = 0.0
    vertical = 0.0
    for c in data["contacts"]:
        pts = np.asarray(c["points_mm"], dtype=float)
        assert pts.ndim == 2 and pts.shape[1] == 3
        n = np.asarray(c["normal"], dtype=float)
        assert math.isclose(float(np.linalg.norm(n)), 1.0, rel_tol=1e-6)
        assert len(c["force_N"]) == len(pts)
        assert all(f >= -1e-9 for f in c["force_N"])
        total += sum(c["force_N"])
        vertical += n[2] * sum(c["force_N"])
    weight = mass * G
    # the floor carries the weight; the walls, touched at the sides, push with nothing
    assert math.isclose(vertical, weight, rel_tol=1e-5)
    assert math.isclose(total, weight, rel_tol=1e-5)
    assert math.isclose(data["equilibrium"]["total_weight_N"], weight, rel_tol=1e-6)

    assert isinstance(data["timing_s"], dict) and data["timing_s"]
    assert all(isinstance(v, (int, float)) and v >= 0 for v in data["timing_s"].values())
    assert sha256(stable_file) == digest


def test_analyze_unstable_document(unstable_file, tmp_path):
    out = tmp_path / "out.json"
    proc = cli("analyze", unstable_file, "--fixed", "Ground", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["version"] == 2
    assert data["verdict"] == "unstable"
    assert "Over" in data["summary"]
    # --fixed by Label: the object named Floor is labelled Ground
    floor = part_entry(data, "Floor")
    assert floor["label"] == "Ground" and floor["fixed"] is True
    assert part_entry(data, "Over")["fixed"] is False
    over = part_entry(data, "Over")
    assert math.isclose(over["mass_kg"], STEEL * 40 * 20 * 20 * 1e-9, rel_tol=1e-6)
    assert np.allclose(over["com_mm"], (50, 20, 40), atol=1e-6)
    assert set(data["motion"]) == {"Over"}  # the base stays on the floor
    v = np.asarray(data["motion"]["Over"]["v"], dtype=float)
    w = np.asarray(data["motion"]["Over"]["w"], dtype=float)
    assert v[2] < 0  # it falls
    assert w[1] > 0 and abs(w[0]) < 1e-9 and abs(w[2]) < 1e-9  # tipping about +Y over the edge x = 40
    for c in data["contacts"]:
        assert c["force_N"] is None  # no equilibrium, no forces
        assert c["points_mm"]
    assert data["timing_s"]


def test_analyze_tolerance_is_reported(unstable_file, tmp_path):
    out = tmp_path / "out.json"
    proc = cli("analyze", unstable_file, "--fixed", "Floor", "--tolerance", "0.01", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["tolerance"]["gap"] == 0.01
    assert math.isclose(data["tolerance"]["penetration"], 0.02)
    assert "gap tolerance 0.01 mm" in proc.stdout


def test_fixed_name_unknown(unstable_file):
    assert_clean_failure(cli("analyze", unstable_file, "--fixed", "Nowhere"), "Nowhere")


def _garbage(tmp_path):
    path = tmp_path / "x.FCStd"
    path.write_bytes(b"\x00\xffnot a zip archive" * 50)
    return path, ["x.FCStd"]


def _text(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("hello\n")
    return path, ["notes.txt"]


def _missing(tmp_path):
    return tmp_path / "gone.FCStd", ["gone.FCStd"]


def _nothing_fixed(tmp_path):
    return save(tmp_path / "loose.FCStd", _overhang), ["fixed"]


def _overlapping(tmp_path):
    return save(tmp_path / "overlap.FCStd", _overlap), ["Left", "Right"]


@pytest.mark.parametrize("make", [_garbage, _text, _missing, _nothing_fixed, _overlapping],
                         ids=["garbage_fcstd", "txt", "missing", "nothing_fixed", "overlap"])
def test_bad_input_exits_2(make, tmp_path):
    path, words = make(tmp_path)
    digest = sha256(path) if path.exists() else None
    proc = cli("analyze", path)
    assert_clean_failure(proc, *words)
    assert (sha256(path) if path.exists() else None) == digest


def test_unreadable_document_error_is_exactly_one_line(tmp_path):
    path, _ = _garbage(tmp_path)
    proc = cli("analyze", path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.endswith("\n")


# --------------------------------------------------------------------------- fixture


def test_fixture_gravity_table_example(table_file, tmp_path):
    out = tmp_path / "out.json"
    digest = sha256(table_file)
    proc = cli("fixture", table_file, "--mode", "gravity", "--forbid", "Table.Face1", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["verdict_before"] == "unstable"
    assert data["mode"] == "gravity"
    assert data["fixture_needed"] is True and data["fixture_found"] is True
    assert data["verification"]["ok"] is True
    fixels = data["fixels"]
    assert fixels
    assert not any(f["part"] == "Table" and f["face"] == "Face1" for f in fixels)
    under = [f for f in fixels if f["part"] == "Table" and f["point_mm"][0] > 150
             and f["point_mm"][1] > 150 and f["point_mm"][2] <= 100.01]
    assert under, fixels  # a fixel holds up the corner without a leg
    assert any(np.allclose(f["normal"], (0, 0, 1), atol=1e-9) and f["force_N"] > 0 for f in under)
    assert math.isclose(data["total_fixel_force_N"], sum(f["force_N"] for f in fixels), rel_tol=1e-6)
    assert sha256(table_file) == digest


def test_fixture_robust_table_example(table_file, tmp_path):
    out = tmp_path / "out.json"
    proc = cli("fixture", table_file, "--mode", "robust", "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    ver = data["verification"]
    assert data["mode"] == "robust"
    assert data["fixture_found"] is True and ver["ok"] is True
    assert ver["load_cases"] > 1 and ver["load_cases_held"] == ver["load_cases"]
    assert ver["fixels_on_faces"] and ver["fixels_in_regions"]
    assert data["verdict_after"] in ("stable", "neutral")
    assert "fixture verified" in proc.stdout


def test_fixture_unknown_mode_exits_2(table_file):
    assert_clean_failure(cli("fixture", table_file, "--mode", "bogus"), "bogus")


def test_fixture_forbid_unknown_part_exits_2(table_file):
    assert_clean_failure(cli("fixture", table_file, "--mode", "gravity", "--forbid", "Nope.Face3"),
                         "Nope")


def test_fixture_without_allowed_faces_exits_3(table_file, tmp_path):
    out = tmp_path / "out.json"
    proc = cli("fixture", table_file, "--mode", "gravity", "--forbid", "Table", "--json", out)
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    assert proc.returncode == 3, proc.stderr
    assert "no fixture" in proc.stdout
    data = json.loads(out.read_text())
    assert data["fixture_needed"] is True and data["fixture_found"] is False
    assert data["verification"] is None
    assert not any(f["part"] == "Table" for f in data["fixels"])


REOPEN = textwrap.dedent("""
    import json, sys
    from fixturing.cad import import_freecad
    App = import_freecad()
    doc = App.openDocument(sys.argv[1])
    groups = [o for o in doc.Objects if getattr(o, "Role", "") == "FixturingResult"]
    fixels = [o for o in doc.Objects if type(getattr(o, "Proxy", None)).__name__ == "FixelProxy"]
    for o in fixels:
        o.touch()
    doc.recompute()
    print(json.dumps({
        "groups": [{"name": g.Name, "type": type(g.Proxy).__name__, "children": [c.Name for c in g.Group],
                    "verified": g.Verified, "total": float(g.TotalForce.getValueAs("N")), "mode": g.Mode} for g in groups],
        "fixels": [{"name": o.Name, "force": float(o.Force.getValueAs("N")), "face": o.Face, "part": o.PartName,
                    "point": [o.Point.x, o.Point.y, o.Point.z], "valid": o.Shape.isValid(),
                    "volume": o.Shape.Volume,
                    "link": o.Part.Name if o.Part is not None else None} for o in fixels],
    }))
""")


def test_fixture_save_reopens_with_fixels(table_file, tmp_path):
    out = tmp_path / "out.json"
    saved = tmp_path / "with_fixture.FCStd"
    digest = sha256(table_file)
    proc = cli("fixture", table_file, "--mode", "robust", "--json", out, "--save", saved)
    assert proc.returncode == 0, proc.stderr
    assert sha256(table_file) == digest  # the input file is not touched
    data = json.loads(out.read_text())

    reopen = subprocess.run([sys.executable, "-c", REOPEN, str(saved)], cwd=ROOT,
                            capture_output=True, text=True, timeout=TIMEOUT)
    assert reopen.returncode == 0, reopen.stderr
    found = json.loads(reopen.stdout.strip().splitlines()[-1])
    (group,) = found["groups"]
    assert group["type"] == "FixtureProxy"
    assert group["mode"] == "robust" and group["verified"] is True
    assert math.isclose(group["total"], data["total_fixel_force_N"], rel_tol=1e-8, abs_tol=1e-9)
    fixels = sorted(found["fixels"], key=lambda f: f["name"])
    assert len(fixels) == len(data["fixels"])
    assert {f["name"] for f in fixels} <= set(group["children"])
    for saved_fixel, entry in zip(fixels, data["fixels"]):
        assert math.isclose(saved_fixel["force"], entry["force_N"], rel_tol=1e-8, abs_tol=1e-9)
        assert saved_fixel["face"] == entry["face"]
        assert saved_fixel["part"] == entry["part"]
        assert saved_fixel["link"] == entry["part"]
        assert np.allclose(saved_fixel["point"], entry["point_mm"], atol=1e-5)
        assert saved_fixel["valid"] and saved_fixel["volume"] > 0


# --------------------------------------------------------------------------- reports


def test_analyze_report_and_csv(stable_file, tmp_path):
    pytest.importorskip("fixturing.report.html")
    html, table = tmp_path / "r" / "report.html", tmp_path / "r" / "contacts.csv"
    out = tmp_path / "out.json"
    proc = cli("analyze", stable_file, "--json", out, "--report", html, "--csv", table)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    text = html.read_text(encoding="utf-8")
    assert "<html" in text.lower() and "stable" in text
    with table.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == sum(len(c["points_mm"]) for c in data["contacts"])
    weight = STEEL * 30 * 40 * 15 * 1e-9 * G
    assert math.isclose(sum(float(r["force_N"]) for r in rows), weight, rel_tol=1e-9)


def test_fixture_report_and_csv(table_file, tmp_path):
    pytest.importorskip("fixturing.report.html")
    html, table = tmp_path / "report.html", tmp_path / "fixels.csv"
    out = tmp_path / "out.json"
    proc = cli("fixture", table_file, "--mode", "gravity", "--forbid", "Table.Face1",
               "--json", out, "--report", html, "--csv", table)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert html.stat().st_size > 0
    with table.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(data["fixels"])
    assert [r["face"] for r in rows] == [f["face"] for f in data["fixels"]]
    assert math.isclose(sum(float(r["force_N"]) for r in rows), data["total_fixel_force_N"],
                        rel_tol=1e-6)


def test_outputs_never_overwrite_the_input(table_file):
    before = sha256(table_file)
    for flag in ("--save", "--json", "--report", "--csv"):
        proc = cli("fixture", table_file, "--mode", "gravity", flag, table_file)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert "is the input file" in proc.stderr and "Traceback" not in proc.stderr
    assert sha256(table_file) == before


def test_folder_as_input_is_named(tmp_path):
    proc = cli("analyze", tmp_path)
    assert proc.returncode == 2
    assert "is a folder" in proc.stderr


def _body_on_floor(doc):
    import Part
    import Sketcher

    add_box(doc, "Floor", (200, 200, 10), (-100, -100, -10), True)
    body = doc.addObject("PartDesign::Body", "Body")
    sketch = body.newObject("Sketcher::SketchObject", "Sketch")
    pts = [Vector(0, 0, 0), Vector(40, 0, 0), Vector(40, 20, 0), Vector(0, 20, 0)]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        sketch.addGeometry(Part.LineSegment(a, b))
    for k in range(4):
        sketch.addConstraint(Sketcher.Constraint("Coincident", k, 2, (k + 1) % 4, 1))
    pad = body.newObject("PartDesign::Pad", "Pad")
    pad.Profile = sketch
    pad.Length = 30
    doc.recompute()
    sketch.Visibility = False


def test_partdesign_body_is_read_from_a_saved_file(tmp_path):
    """A Body saved in a file must load (PartDesign) and be the one movable part."""
    pytest.importorskip("PartDesign")
    path = save(tmp_path / "body.FCStd", _body_on_floor)
    out = tmp_path / "body.json"
    proc = cli("analyze", path, "--json", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    movable = [p for p in data["parts"] if not p["fixed"]]
    assert [p["name"] for p in movable] == ["Body"]
    assert movable[0]["mass_kg"] == pytest.approx(7850 * 40 * 20 * 30 * 1e-9, rel=1e-9)
    total = sum(sum(c["force_N"]) for c in data["contacts"])
    assert total == pytest.approx(movable[0]["mass_kg"] * 9.80665, rel=1e-6)


def test_zero_gravity_is_refused(stable_file):
    proc = cli("analyze", stable_file, "--gravity", "0", "0", "0")
    assert proc.returncode == 2
    assert "gravity must not be zero" in proc.stderr


def test_step_solids_sharing_one_product_are_told_apart(tmp_path):
    # Part.export writes all solids as one product: labels would repeat.
    import Part

    shape = Part.makeCompound([Part.makeBox(100, 100, 10, Vector(-50, -50, -10)),
                               Part.makeBox(10, 10, 10)])
    step = tmp_path / "one_product.step"
    shape.exportStep(str(step))
    out = tmp_path / "o.json"
    proc = cli("analyze", step, "--fixed", "Solid1", "--json", out)
    assert proc.returncode == 0, proc.stderr
    labels = [p["label"] for p in json.loads(out.read_text())["parts"]]
    assert len(set(labels)) == len(labels)


# --------------------------------------------------------------------------- friction


def _slope(doc):
    """A box on a fixed ramp inclined 20 degrees about Y."""
    ramp = add_box(doc, "Ramp", (300, 100, 10), (-150, -50, -10), True)
    box = add_box(doc, "Crate", (20, 20, 20), (0, -10, 0))
    turn = Placement(Vector(0, 0, 0), Rotation(Vector(0, 1, 0), -20))
    ramp.Placement = turn.multiply(ramp.Placement)
    box.Placement = turn.multiply(box.Placement)


def test_friction_option_holds_a_box_on_a_slope_and_is_reported(tmp_path):
    path = save(tmp_path / "slope.FCStd", _slope)
    thr = math.tan(math.radians(20))
    out = tmp_path / "f.json"
    proc = cli("analyze", path, "--friction", 1.25 * thr, "--cone-edges", 6, "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert "stable" in proc.stdout and "friction" in proc.stdout
    data = json.loads(out.read_text())
    assert data["verdict"] == "stable"
    assert data["friction"]["mu"] == pytest.approx(1.25 * thr)
    assert data["friction"]["cone_edges"] == 6 and data["friction"]["cone"] == "inscribed"
    assert data["min_mu_to_hold"] == pytest.approx(thr, abs=1e-6)
    assert data["held_by_friction"] == {"Crate": 1}
    (c,) = data["contacts"]
    assert c["mu"] == pytest.approx(1.25 * thr)
    # at least the slope's share of the weight (more if the points' forces are not parallel)
    assert sum(c["tangential_N"]) >= STEEL * 20 ** 3 * 1e-9 * G * math.sin(math.radians(20)) - 1e-5
    assert 0 < c["utilisation"] <= 1.0
    out2 = tmp_path / "g.json"
    proc = cli("analyze", path, "--friction", 0.8 * thr, "--json", out2)
    data = json.loads(out2.read_text())
    assert data["verdict"] == "unstable"
    fail = data["failure"]
    assert fail["sliding"] == [0] and "Crate slides down on Ramp" in fail["contacts"][0]["text"]
    plain = tmp_path / "p.json"
    assert cli("analyze", path, "--json", plain).returncode == 0
    data = json.loads(plain.read_text())
    assert data["friction"]["frictionless"] is True and data["min_mu_to_hold"] is None
    assert data["verdict"] == "unstable" and data["failure"] is None


@pytest.mark.parametrize("option,value,word", [
    ("--friction", "-0.1", "--friction"), ("--friction", "nan", "--friction"),
    ("--friction", "wood", "--friction"), ("--fixel-friction", "-1", "--fixel-friction"),
    ("--cone-edges", "2", "--cone-edges"), ("--cone-edges", "eight", "--cone-edges"),
])
def test_bad_friction_options_fail_in_one_line(stable_file, option, value, word):
    assert_clean_failure(cli("analyze", stable_file, option, value), word)


def test_grid_spacing_option_places_frictional_fixels_on_the_grid(tmp_path):
    """A crate on a 20 deg ramp, no friction at the ramp, fixels with mu = 0.5 on
    candidate points 2.5 mm apart: the spacing reaches the run's settings and each
    fixel reports its tangential force and utilisation, within its cone."""
    path = save(tmp_path / "slope.FCStd", _slope)
    out = tmp_path / "f.json"
    proc = cli("fixture", path, "--mode", "gravity", "--fixel-friction", 0.5, "--grid-spacing", 2.5,
               "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["settings"]["grid_spacing_mm"] == 2.5
    assert data["fixels"]
    for f in data["fixels"]:
        assert f["mu"] == 0.5 and 0.0 <= f["utilisation"] <= 1.0 + 1e-6
        assert f["tangential_N"] <= 0.5 * f["force_N"] * (1 + 1e-6) + 1e-9


def test_bad_grid_spacing_fails_in_one_line(stable_file):
    assert_clean_failure(cli("fixture", stable_file, "--grid-spacing", "-1"), "grid_spacing")
