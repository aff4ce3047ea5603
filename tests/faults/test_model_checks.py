"""Never answer about a model that was not read: missing links, deep nesting,
invalid or stale geometry, a gap tolerance too large for the parts, loose
Fixed values, result objects without their proxies."""

from __future__ import annotations

import json
import re
import uuid
import zipfile

import pytest

from faultkit import (add_box, assert_one_line_failure, cli, digests, linked_assembly, save_doc)

import fixturing.api as fx
from fixturing.core.errors import InputError


# ------------------------------------------------------------------ missing external documents


def test_missing_linked_document_names_link_and_file(tmp_path):
    asm, part = linked_assembly(tmp_path / "src", missing_part=True)
    assert not part.exists()
    before = digests(asm)
    proc = cli("analyze", asm, "--json", tmp_path / "r.json")
    assert_one_line_failure(proc, 2, "PartLink", "Box", "parts/part.FCStd", "not found")
    assert not (tmp_path / "r.json").exists()
    assert digests(asm) == before


def test_missing_linked_document_in_an_open_document(tmp_path):
    """In memory the file name is gone; the link is still named."""
    import FreeCAD

    asm, part = linked_assembly(tmp_path / "src", missing_part=True)
    doc = FreeCAD.openDocument(str(asm))
    try:
        with pytest.raises(InputError, match="PartLink.*missing"):
            fx.analyze_path(doc)
    finally:
        for name in list(FreeCAD.listDocuments()):
            if FreeCAD.getDocument(name).FileName == str(asm):
                FreeCAD.closeDocument(name)


def test_present_linked_document_gives_three_parts(linked_files):
    asm, _ = linked_files
    run = fx.analyze_path(asm)
    assert len(run.analysis.assembly.parts) == 3


# ------------------------------------------------------------------ nesting


def _nested(levels: int):
    def build(doc):
        add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
        parent = None
        for k in range(levels):
            part = doc.addObject("App::Part", f"Level{k}")
            if parent is not None:
                parent.addObject(part)
            parent = part
        box = add_box(doc, "Deep", (10, 10, 10), (0, 0, 0))
        parent.addObject(box)
    return build


def test_deep_nesting_is_an_error_not_a_lost_part(tmp_path):
    path = save_doc(tmp_path / "deep.FCStd", _nested(70))
    before = digests(path)
    proc = cli("analyze", path)
    assert_one_line_failure(proc, 2, "nested", "levels deep")
    assert digests(path) == before


def test_moderate_nesting_is_read(tmp_path):
    path = save_doc(tmp_path / "nested.FCStd", _nested(20))
    run = fx.analyze_path(path)
    assert {p.name for p in run.analysis.assembly.parts} == {"Floor", "Deep"}


# ------------------------------------------------------------------ invalid geometry


def _feature(doc, name, shape):
    obj = doc.addObject("Part::Feature", name)
    obj.Shape = shape
    return obj


def _open_shell(doc):
    import Part

    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    box = Part.makeBox(20, 20, 20)
    _feature(doc, "OpenBox", Part.Solid(Part.Shell(box.Faces[:5])))


def _bowtie(doc):
    import FreeCAD
    import Part

    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    pts = [FreeCAD.Vector(*p) for p in ((0, 0, 0), (20, 20, 0), (20, 0, 0), (0, 20, 0), (0, 0, 0))]
    _feature(doc, "Bowtie", Part.Face(Part.makePolygon(pts)).extrude(FreeCAD.Vector(0, 0, 10)))


def _inside_out(doc):
    import Part

    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    _feature(doc, "InsideOut", Part.makeBox(20, 20, 20).reversed())


def _failed_box(doc):
    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    box = add_box(doc, "Stale", (20, 20, 20), (0, 0, 0))
    doc.recompute()
    box.Length = -5  # the recompute fails; the 20 mm shape stays
    doc.recompute()


@pytest.mark.parametrize("build,name,words", [
    (_open_shell, "OpenBox", ("not closed", "Check geometry")),
    (_bowtie, "Bowtie", ("Check geometry",)),
    (_failed_box, "Stale", ("Invalid", "stale")),
    (_inside_out, "InsideOut", ("inside out", "negative", "-8000", "Check geometry")),
])
def test_invalid_geometry_is_refused_with_the_object_named(tmp_path, build, name, words):
    path = save_doc(tmp_path / f"{name}.FCStd", build)
    before = digests(path)
    proc = cli("analyze", path, "--json", tmp_path / "r.json")
    assert_one_line_failure(proc, 2, name, *words)
    assert not (tmp_path / "r.json").exists()
    assert digests(path) == before


def test_failed_recompute_in_an_open_document():
    import FreeCAD

    doc = FreeCAD.newDocument("S" + uuid.uuid4().hex[:8])
    try:
        _failed_box(doc)
        assert "Invalid" in doc.getObject("Stale").State
        with pytest.raises(InputError, match="Stale.*stale"):
            fx.analyze_path(doc)
    finally:
        FreeCAD.closeDocument(doc.Name)


# ------------------------------------------------------------------ gap tolerance against part size


def _tiny_resting(doc):
    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    add_box(doc, "Sliver", (1e-5, 10, 10), (0, 0, 0))


def _two_boxes(doc):
    add_box(doc, "Floor", (200, 200, 10), (-50, -50, -10), True)
    add_box(doc, "Left", (20, 20, 20), (0, 0, 0))
    add_box(doc, "Right", (20, 20, 20), (40, 0, 0))


def test_default_tolerance_too_large_for_a_tiny_part(tmp_path):
    path = save_doc(tmp_path / "tiny.FCStd", _tiny_resting)
    proc = cli("analyze", path)
    assert_one_line_failure(proc, 2, "default gap tolerance", "Sliver", "1e-05")


def _long_floor(doc):
    add_box(doc, "Floor", (80000, 100, 10), (0, 0, -10), True)  # 80 m long, 10 mm thick
    add_box(doc, "Crate", (20, 20, 20), (40000, 40, 0))


def test_default_tolerance_of_a_long_model_is_kept_below_the_thinnest_part(tmp_path):
    # 1e-5 of the 80 m diagonal is 0.8 mm, more than 5 % of the 10 mm floor:
    # the default comes down to 0.5 mm instead of refusing a tolerance the user never gave.
    path = save_doc(tmp_path / "long.FCStd", _long_floor)
    run = fx.analyze_path(path)
    assert run.analysis.tolerances.gap == pytest.approx(0.5)
    assert run.analysis.verdict == "neutral"  # rests on the floor, frictionless sliding free
    assert len(run.analysis.contacts) == 1


@pytest.mark.parametrize("tol", ["50", "1000", "1.5"])
def test_explicit_tolerance_too_large_is_refused(tmp_path, tol):
    path = save_doc(tmp_path / "two.FCStd", _two_boxes)
    proc = cli("analyze", path, "--tolerance", tol)
    line = assert_one_line_failure(proc, 2, "gap tolerance", "too large", "smallest dimension")
    assert "10 mm" in line  # the floor is the thinnest part


def test_small_explicit_tolerance_is_accepted(tmp_path):
    path = save_doc(tmp_path / "two.FCStd", _two_boxes)
    run = fx.analyze_path(path, tolerance=0.4)
    assert run.analysis.tolerances.gap == 0.4
    assert run.analysis.verdict == "neutral"


# ------------------------------------------------------------------ Fixed parsed strictly


def _string_fixed(value):
    def build(doc):
        floor = add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
        assert floor
        box = add_box(doc, "Box", (20, 20, 20), (0, 0, 0))
        box.addProperty("App::PropertyString", "Fixed", "Fixturing", "as some scripts write it")
        box.Fixed = value
    return build


@pytest.mark.parametrize("value,fixed", [("False", False), ("false", False), ("0", False),
                                         ("no", False), ("True", True), ("yes", True)])
def test_string_fixed_values_are_parsed_strictly(tmp_path, value, fixed):
    path = save_doc(tmp_path / "s.FCStd", _string_fixed(value))
    if fixed:
        with pytest.raises(InputError, match="every part is fixed"):
            fx.analyze_path(path)
        return
    run = fx.analyze_path(path)
    box = next(p for p in run.analysis.assembly.parts if p.name == "Box")
    assert box.fixed is False
    assert run.analysis.verdict == "neutral"  # a box on a floor can slide


def test_unparseable_fixed_value_names_the_object(tmp_path):
    path = save_doc(tmp_path / "s.FCStd", _string_fixed("maybe"))
    proc = cli("analyze", path)
    assert_one_line_failure(proc, 2, "Box", "Fixed", "maybe")


# ------------------------------------------------------------------ result objects without proxies


def test_saved_results_are_not_parts_without_their_proxies(unstable_file, tmp_path):
    saved = tmp_path / "with_fixture.FCStd"
    proc = cli("fixture", unstable_file, "--mode", "gravity", "--save", saved,
               "--json", tmp_path / "f.json")
    assert proc.returncode == 0, proc.stderr
    n_fixels = len(json.loads((tmp_path / "f.json").read_text())["fixels"])
    assert n_fixels > 0
    # As in a FreeCAD without the workbench: the proxies' module cannot be imported.
    orphan = tmp_path / "orphan.FCStd"
    with zipfile.ZipFile(saved) as zin, zipfile.ZipFile(orphan, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "Document.xml":
                data, count = re.subn(rb"fixturing\.cad\.objects", b"no_such_workbench.objects", data)
                assert count >= n_fixels
            zout.writestr(info, data)
    before = digests(orphan)
    out = tmp_path / "a.json"
    proc = cli("analyze", orphan, "--json", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert {p["name"] for p in data["parts"]} == {"Floor", "Base", "Over"}
    assert data["verdict"] == "unstable"
    assert digests(orphan) == before


# ------------------------------------------------------------------ everything fixed


def _all_fixed_differently(doc):
    """Five stacked boxes, each fixed in its own way except Top (fixed by name)."""
    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    frame = doc.addObject("App::Part", "Frame")
    frame.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
    frame.Fixed = True
    frame.addObject(add_box(doc, "Post", (10, 10, 10), (0, 0, 0)))
    grounded = add_box(doc, "Block", (10, 10, 10), (0, 0, 10))
    joint = doc.addObject("App::FeaturePython", "GroundedJoint")
    joint.addProperty("App::PropertyLink", "ObjectToGround")
    joint.ObjectToGround = grounded
    a2 = add_box(doc, "Lid", (10, 10, 10), (0, 0, 20))
    a2.addProperty("App::PropertyBool", "fixedPosition")
    a2.fixedPosition = True
    add_box(doc, "Top", (10, 10, 10), (0, 0, 30))


def test_every_part_fixed_says_which_and_by_what(tmp_path):
    path = save_doc(tmp_path / "fixed.FCStd", _all_fixed_differently)
    before = digests(path)
    proc = cli("analyze", path, "--fixed", "Top", "--json", tmp_path / "r.json")
    line = assert_one_line_failure(proc, 2, "every part is fixed", "--movable")
    assert "Floor (by Fixed property)" in line, line
    assert "Post (by Fixed property of Frame)" in line, line
    assert "Block (by grounded joint GroundedJoint)" in line, line
    assert "Lid (by A2plus fixedPosition)" in line, line
    assert "Top (named with --fixed)" in line, line
    assert not (tmp_path / "r.json").exists()
    # the way out it names works, and then the part is analysed
    proc = cli("analyze", path, "--fixed", "Top", "--movable", "Lid")
    assert proc.returncode == 0, proc.stderr
    assert "Lid" in proc.stdout
    assert digests(path) == before


def test_full_geometry_check_is_skipped_with_a_note_on_a_solid_of_many_edges(tmp_path, monkeypatch):
    from fixturing.cad import solidcheck

    path = save_doc(tmp_path / "two.FCStd", _two_boxes)
    run = fx.analyze_path(path)
    assert not [w for w in run.analysis.warnings if "geometry check skipped" in w]
    monkeypatch.setattr(solidcheck, "MAX_FULL_EDGES", 11)  # a box has 12 edges
    run = fx.analyze_path(path)
    notes = [w for w in run.analysis.warnings if "geometry check skipped" in w]
    assert len(notes) == 3 and all("12 edges, more than 11" in w for w in notes), run.analysis.warnings
    assert any(w.startswith("Left") for w in notes)
    assert run.analysis.verdict == "neutral"  # the analysis goes on


def test_fixture_prints_the_runs_warnings(tmp_path):
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "resources" / "examples" / "table_and_boxes.FCStd"
    proc = cli("fixture", example, "--mode", "gravity", "--fewest", "--time-limit", "0.01",
               "--json", tmp_path / "r.json")
    assert proc.returncode == 3, proc.stderr
    lines = [ln.strip() for ln in proc.stdout.splitlines() if ln.strip().startswith("warning:")]
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["warnings"] and lines == [f"warning: {w}" for w in data["warnings"]]
    assert any("time limit" in ln for ln in lines)
