"""``fixture --elements``: line and plane elements through FreeCAD, their markers and outputs."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

import Part  # noqa: E402
from FreeCAD import Placement, Rotation, Vector  # noqa: E402

import fixturing.api as fx  # noqa: E402
from fixturing.cad import results  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
G = 9.80665


def _box_on_table(doc):
    table = doc.addObject("Part::Box", "Table")
    table.Length, table.Width, table.Height = 200, 200, 10
    table.Placement = Placement(Vector(-50, -50, -10), Rotation())
    table.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
    table.Fixed = True
    box = doc.addObject("Part::Box", "Block")
    box.Length, box.Width, box.Height = 40, 30, 20
    box.addProperty("App::PropertyFloat", "Mass")
    box.Mass = 1.0
    roller = doc.addObject("Part::Cylinder", "Roller")
    roller.Radius, roller.Height = 5, 30
    roller.Placement = Placement(Vector(80, 0, 20), Rotation(Vector(1, 0, 0), -90))
    roller.addProperty("App::PropertyFloat", "Mass")
    roller.Mass = 0.5
    doc.recompute()
    return table, box, roller


def test_elements_become_markers_in_the_model(doc):
    _box_on_table(doc)
    run = fx.fixture_path(doc, mode="gravity", elements=["line", "plane"], forbid=["Table"],
                          clearance=10)
    syn = run.synthesis
    assert syn.ok, syn.message
    forms = {run.analysis.assembly.parts[e.part].label: e.form for e in syn.elements}
    assert forms.get("Roller") == "v-block"
    grp = results.write_results(doc, run)
    markers = [o for o in grp.Group if o.Name.startswith("Element")]
    assert len(markers) == len(syn.elements)
    for ob, e in zip(markers, syn.elements):
        assert ob.Shape.isValid() and ob.Shape.Volume > 0
        assert ob.Kind == e.kind and ob.Form == e.form
        # Force and length carry their units (a force property's base unit is the mN).
        assert float(ob.Force.getValueAs("N")) == pytest.approx(e.force)
        assert ob.getTypeIdOfProperty("PinLength") == "App::PropertyLength"
        part_obj = doc.getObject(run.analysis.assembly.parts[e.part].object_name)
        # The marker touches the part at its contact points and lies outside it.
        for p in e.points:
            v = Vector(*p)
            assert ob.Shape.distToShape(Part.Vertex(v))[0] < 1e-3
        common = ob.Shape.common(part_obj.Shape)
        assert common.Volume < 1e-6 * part_obj.Shape.Volume
    # A second analysis of the document ignores the markers (they are results),
    # and a new result replaces them.
    again = fx.analyze_path(doc)
    assert len(again.analysis.assembly.parts) == 3
    grp2 = results.write_results(doc, run)
    assert len(results.find_results(doc)) == 1
    assert len([o for o in doc.Objects if o.Name.startswith("Element")]) == len(syn.elements)
    n_children = len(grp2.Group)
    assert results.clear_results(doc) == n_children + 1
    assert not [o for o in doc.Objects if o.Name.startswith("Element")]


def test_cli_writes_elements_to_json_csv_and_html(doc, tmp_path):
    _box_on_table(doc)
    src = tmp_path / "blocks.FCStd"
    doc.saveAs(str(src))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "fixturing", "fixture", str(src), "--mode", "gravity",
                           "--elements", "line", "plane", "--forbid", "Table", "--clearance", "10",
                           "--json", str(out / "r.json"), "--csv", str(out / "r.csv"),
                           "--report", str(out / "r.html"), "--save", str(out / "fx.FCStd")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "element E1:" in proc.stdout
    data = json.loads((out / "r.json").read_text())
    assert data["settings"]["elements"] == ["line", "plane"]
    els = data["elements"]
    assert els and {e["kind"] for e in els} <= {"line", "plane"}
    # Gravity case: the block stands on the table; the elements carry the
    # roller's weight (0.5 kg), vertical forces balance.
    up = sum(np.asarray(e["point_forces_N"]) @ np.asarray(e["normals"])[:, 2] for e in els)
    up += sum(f["force_N"] * f["normal"][2] for f in data["fixels"])
    assert up == pytest.approx(0.5 * G, rel=1e-6)
    rows = list(csv.DictReader((out / "r.csv").open()))
    assert len(rows) == len(data["fixels"]) + sum(len(e["points_mm"]) for e in els)
    assert {r["kind"] for r in rows} >= {"line (v-block)"}
    html = (out / "r.html").read_text()
    assert 'id="elements"' in html and "v-block" in html
    pins = subprocess.run([sys.executable, "-m", "fixturing", "fixture", str(src), "--mode", "robust",
                           "--elements", "plane", "--plane-form", "pins", "--forbid", "Table", "--exclude", "Roller",
                           "--json", str(out / "p.json")], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert pins.returncode == 0, pins.stdout + pins.stderr
    pj = json.loads((out / "p.json").read_text())
    assert pj["settings"]["plane_form"] == "pins"
    assert pj["elements"] and all(e["form"] == "pins" and len(e["points_mm"]) == 3 for e in pj["elements"])
    bad = subprocess.run([sys.executable, "-m", "fixturing", "fixture", str(src), "--elements", "wedge"],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "wedge" in bad.stdout + bad.stderr
    assert "Traceback" not in bad.stdout + bad.stderr


def test_closure_reads_elements_from_the_json_and_the_saved_document(doc, tmp_path):
    """A box held by elements alone (immobilise mode): closure finds it in form
    closure from the run's JSON and from the markers of the saved copy."""
    base = doc.addObject("Part::Box", "Base")  # fixed, apart from the block
    base.Placement = Placement(Vector(200, 0, 0), Rotation())
    base.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
    base.Fixed = True
    box = doc.addObject("Part::Box", "Block")
    box.Length, box.Width, box.Height = 40, 30, 20
    doc.recompute()
    src = tmp_path / "block.FCStd"
    doc.saveAs(str(src))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "fixturing", "fixture", str(src), "--mode", "immobilise",
                           "--elements", "line", "plane", "--forbid", "Base", "--json", str(out / "r.json"),
                           "--save", str(out / "fx.FCStd")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads((out / "r.json").read_text())
    assert data["elements"] and not data["fixels"]
    for extra in (["--fixels", str(out / "r.json")], []):
        target = src if extra else out / "fx.FCStd"
        cl = subprocess.run([sys.executable, "-m", "fixturing", "closure", str(target), *extra,
                             "--json", str(out / "c.json")],
                            cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert cl.returncode == 0, cl.stdout + cl.stderr
        q = json.loads((out / "c.json").read_text())
        assert q["fixel_count"] == sum(len(e["points_mm"]) for e in data["elements"])
        assert q["parts"]["Block"]["closure"] is True, q["parts"]["Block"]


def test_bundled_example_with_elements_is_verified():
    """The table and boxes of seed 000: plates on its faces hold it as the fixels do
    (the same gravity forces), and no plate or bar sits on a sliver region."""
    src = ROOT / "resources" / "examples" / "table_and_boxes.FCStd"
    pts = fx.fixture_path(src, mode="gravity")
    els = fx.fixture_path(src, mode="gravity", elements=["line", "plane"])
    assert pts.synthesis.ok and els.synthesis.ok, els.synthesis.message
    assert els.synthesis.total_force == pytest.approx(pts.synthesis.total_force, rel=1e-6)
    asm = els.analysis.assembly
    for e in els.synthesis.elements:
        size = asm.parts[e.part].size
        assert np.ptp(e.points, axis=0).max() > 1e-3 * size
        if e.kind == "plane":  # a plate, not a sliver: wide across its longest side too
            d = e.points - e.points[0]
            k = int(np.argmax(np.linalg.norm(d, axis=1)))
            u = d[k] / np.linalg.norm(d[k])
            assert np.linalg.norm(d - np.outer(d @ u, u), axis=1).max() > 1e-3 * size
