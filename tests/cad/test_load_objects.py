"""Process loads as document objects (the ``Loads`` group), read like ``--load``."""

from __future__ import annotations

import json
import math

import pytest

from test_cli import FreeCAD, add_box, cli, save


def _with_load(doc):
    import fixturing.actions as fa

    add_box(doc, "Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    add_box(doc, "Box", (100, 80, 60), (-50, -40, 0))
    doc.recompute()
    # Face2 of a Part::Box is its +X side: a 20 N push into it, at its centre.
    fa.add_load(doc, "Box.Face2", 20.0, label="side push")


@pytest.fixture(scope="module")
def load_doc(tmp_path_factory):
    return save(tmp_path_factory.mktemp("loads") / "box_with_load.FCStd", _with_load)


def test_add_load_is_one_undo_step_into_the_face_at_its_centre(no_new_documents):
    import fixturing.actions as fa
    from fixturing.cad import loadobjects

    doc = FreeCAD.newDocument("LoadUndo")
    try:
        doc.UndoMode = 1
        add_box(doc, "Box", (100, 80, 60), (-50, -40, 0))
        doc.recompute()
        n = len(doc.Objects)
        ob = fa.add_load(doc, "Box.Face6", 12.5)  # the top face
        assert doc.UndoNames == [fa.T_LOAD]
        assert len(doc.Objects) == n + 2  # the Loads group and the load
        assert loadobjects.find_group(doc).Group == [ob]
        assert (ob.Point.x, ob.Point.y, ob.Point.z) == pytest.approx((0.0, 0.0, 60.0))
        assert (ob.Direction.x, ob.Direction.y, ob.Direction.z) == pytest.approx((0.0, 0.0, -1.0))
        assert ob.Magnitude.getValueAs("N") == pytest.approx(12.5)
        # drawn as an arrow outside the part, its tip on the point
        assert ob.Shape.isValid() and ob.Shape.BoundBox.ZMin == pytest.approx(60.0, abs=1e-6)
        assert ob.Shape.common(doc.getObject("Box").Shape).Volume < 1e-9
        fa.add_load(doc, "Box.Face1", 3.0, [0, 1, 0], point=[-50, 0, 10], moment=[0, 0, 5])
        assert len(fa.loads(doc)) == 2
        doc.undo()
        doc.undo()
        assert len(doc.Objects) == n
        for bad, words in ((("Box.Face99", 1.0), "no face"), (("Nothing.Face1", 1.0), "no object"),
                           (("Box.Face1", -2.0), "positive"), (("Box.Face1", 1.0, [0, 0, 0]), "zero")):
            with pytest.raises(Exception) as err:
                fa.add_load(doc, *bad)
            assert words in str(err.value) and "\n" not in str(err.value)
            assert len(doc.Objects) == n
    finally:
        FreeCAD.closeDocument(doc.Name)


def test_document_loads_drive_mode_loads_and_the_quality(load_doc, tmp_path):
    """With no --load on the command line, the document's load object is the process
    load: the loads-mode fixture holds gravity plus it (two load cases, both verified),
    and the expected force for it is at least its 20 N (one contact must take it).
    A gravity fixture of the same box has nothing to do (the box stands)."""
    out = tmp_path / "fx.json"
    r = cli("fixture", load_doc, "--mode", "loads", "--json", out)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["fixture_found"] and data["fixels"]
    assert data["verification"]["load_cases"] == 2
    (ld,) = data["settings"]["loads"]
    assert ld["name"] == "side push" and ld["force_N"] == pytest.approx([-20.0, 0.0, 0.0])
    assert ld["at_mm"] == pytest.approx([50.0, 0.0, 30.0])
    per = data["quality"]["parts"]["Box"]["expected_force_per_load_N"]
    assert per["side push"] >= 20.0 - 1e-6
    # The same file's closure run reads the load too: with no fixels a frictionless
    # box cannot resist a sideways push.
    cl = tmp_path / "cl.json"
    r = cli("closure", load_doc, "--json", cl)
    assert r.returncode == 0, r.stderr
    per = json.loads(cl.read_text())["parts"]["Box"]["expected_force_per_load_N"]
    assert per["side push"] is None or math.isinf(float(per["side push"]))


def test_a_load_on_a_part_left_out_is_a_one_line_error(load_doc):
    r = cli("fixture", load_doc, "--mode", "loads", "--exclude", "Box")
    assert r.returncode == 2 and "side push" in r.stderr and "Traceback" not in r.stderr


def test_a_point_off_the_face_is_refused(no_new_documents):
    import fixturing.actions as fa
    from fixturing.core.errors import InputError

    doc = FreeCAD.newDocument("LoadOff")
    try:
        add_box(doc, "Box", (100, 80, 60), (-50, -40, 0))
        doc.recompute()
        n = len(doc.Objects)
        with pytest.raises(InputError, match="off the face"):
            fa.add_load(doc, "Box.Face6", 1.0, point=[0, 0, 0])  # the top face is at z = 60
        assert len(doc.Objects) == n
        ob = fa.add_load(doc, "Box.Face6", 1.0, point=[10, 5, 60])
        assert (ob.Point.x, ob.Point.y, ob.Point.z) == pytest.approx((10.0, 5.0, 60.0))
    finally:
        FreeCAD.closeDocument(doc.Name)
