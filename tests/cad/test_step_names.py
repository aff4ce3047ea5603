"""STEP solids carry the names of their STEP products.

FreeCAD's importer labels a shape that has no name of its own by its shape
type (``SOLID``) inside an ``App::Part`` named after the product, and makes
repeated labels unique with a suffix (``Bracket001``).  The parts are named
after the product the user knows: ``Plate``, and ``Bracket#1``,
``Bracket#2`` for the two solids of product ``Bracket``, the same on
FreeCAD 0.20 and 1.0.
"""

from __future__ import annotations

import json
import uuid

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

from fixturing.cad.reader import product_labels, read  # noqa: E402

from clikit import cli  # noqa: E402


def _bracket_step(path, x2=20.0):
    """Product ``Bracket`` (one shape: two 10 mm cubes, the second at ``x2``)
    standing on product ``Plate`` (50 x 50 x 2 mm under z = 0)."""
    import Import
    import Part

    doc = FreeCAD.newDocument("S" + uuid.uuid4().hex[:8])
    try:
        twin = doc.addObject("Part::Feature", "Twin")
        twin.Label = "Bracket"
        twin.Shape = Part.makeCompound([Part.makeBox(10, 10, 10),
                                        Part.makeBox(10, 10, 10, FreeCAD.Vector(x2, 0, 0))])
        plate = doc.addObject("Part::Feature", "Slab")
        plate.Label = "Plate"
        plate.Shape = Part.makeBox(50, 50, 2, FreeCAD.Vector(0, 0, -2))
        doc.recompute()
        Import.export([twin, plate], str(path))
    finally:
        FreeCAD.closeDocument(doc.Name)
    return path


def test_product_labels_number_the_solids_of_one_product():
    assert product_labels(["Plate", "Bracket", "Bracket", "", "Pin"]) == [
        "Plate", "Bracket#1", "Bracket#2", "Solid4", "Pin"]


def test_solids_of_one_product_are_name_hash_k_and_read_as_themselves(tmp_path):
    step = _bracket_step(tmp_path / "bracket.step")
    parts = read(step).assembly.parts
    assert [p.label for p in parts] == ["Bracket#1", "Bracket#2", "Plate"]
    assert [p.name for p in parts] == ["Solid1", "Solid2", "Solid3"]
    # each label is the solid at its place in the file: the second cube is at x = 20..30
    assert parts[1].com[0] > parts[0].com[0] + 15


def test_cli_and_json_name_the_falling_solid_by_its_product(tmp_path):
    # The second cube overhangs the plate's edge (x = 50) by 6 mm: its centre is outside.
    step = _bracket_step(tmp_path / "overhang.step", x2=46.0)
    out = tmp_path / "r.json"
    proc = cli("analyze", step, "--fixed", "Plate", "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    data = json.loads(out.read_text())
    assert [p["label"] for p in data["parts"]] == ["Bracket#1", "Bracket#2", "Plate"]
    assert [p["label"] for p in data["parts"] if p["fixed"]] == ["Plate"]
    assert data["verdict"] == "unstable"
    label_of = {p["name"]: p["label"] for p in data["parts"]}
    assert {label_of[n] for n in data["motion"]} == {"Bracket#2"}
    assert "Bracket#2 would fall" in proc.stdout
    assert "\n  Bracket#2: " in proc.stdout  # its motion line
    assert "SOLID" not in proc.stdout and "Solid2" not in proc.stdout
    # the product's solids are usable names for options
    proc = cli("analyze", step, "--fixed", "Plate", "Bracket#2", "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["verdict"] in ("stable", "neutral")
    # the product's name alone names both its solids: an error that lists them and says how to take all
    proc = cli("analyze", step, "--fixed", "Plate", "Bracket")
    assert proc.returncode == 2
    assert "--fixed Bracket matches 2 parts: Bracket#1" in proc.stderr and "'Bracket#*'" in proc.stderr
    assert "Traceback" not in proc.stderr
    proc = cli("analyze", step, "--fixed", "Bracket#*", "--json", out)
    assert proc.returncode == 0, proc.stderr
    assert [p["label"] for p in json.loads(out.read_text())["parts"] if p["fixed"]] == ["Bracket#1", "Bracket#2"]
