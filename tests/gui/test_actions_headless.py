"""The GUI's document actions without a GUI (as a replayed macro runs them).

These run in the test process with FreeCAD's App side only, like
``freecadcmd``: the lines the GUI records must work there.
"""

from __future__ import annotations

import shutil
import sys
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fixturing.core.errors import InputError  # noqa: E402

try:
    from fixturing.cad import import_freecad  # noqa: E402

    App = import_freecad()
except InputError:  # pragma: no cover - FreeCAD missing
    pytest.skip("FreeCAD is not importable", allow_module_level=True)

EXAMPLE = ROOT / "resources" / "examples" / "table_and_boxes.FCStd"


@pytest.fixture
def doc(tmp_path):
    path = tmp_path / f"t{uuid.uuid4().hex[:8]}.FCStd"
    shutil.copyfile(EXAMPLE, path)
    document = App.openDocument(str(path))
    document.UndoMode = 1
    yield document
    App.closeDocument(document.Name)


@pytest.fixture
def fa():
    import fixturing.actions as actions

    return actions


def test_old_macro_path_reexports_the_macro_api():
    """Macros recorded earlier start with ``import fixturing.gui.actions as fa``."""
    import fixturing.actions as new
    import fixturing.gui.actions as old

    assert old.__all__ == new.__all__
    for name in new.__all__:
        assert getattr(old, name) is getattr(new, name), name
    for name in ("analyze", "fixture", "set_fixed", "set_density", "forbid_faces",
                 "export_report", "clear_results", "allow_faces", "set_forbidden"):
        assert name in old.__all__


def test_old_settings_path_reexports_the_settings_proxy():
    """Files saved earlier name ``fixturing.gui.docsettings.SettingsProxy``."""
    from fixturing.cad import docsettings as new
    from fixturing.gui import docsettings as old

    assert old.SettingsProxy is new.SettingsProxy
    assert old.forbidden is new.forbidden and old.get is new.get


def test_no_gui_modules_loaded(fa):
    assert "FreeCADGui" not in sys.modules or App.GuiUp


def test_fixture_is_one_transaction(doc, fa):
    n = len(doc.Objects)
    grp = fa.fixture(doc, mode="gravity")
    assert grp.Name == "Fixture" and doc.UndoNames == [fa.T_FIXTURE]
    pins = [o for o in grp.Group if o.Name.startswith("Fixel")]
    fixels = fa.last_run(doc).synthesis.fixels
    # The pins record the computed fixels, force and point, in order.
    assert pins and [p.Force.getValueAs("N") for p in pins] == pytest.approx([f.force for f in fixels])
    assert [c for p in pins for c in p.Point] == pytest.approx([float(c) for f in fixels for c in f.point])
    assert '"kind": "fixture"' in grp.RunOptions
    doc.undo()
    assert len(doc.Objects) == n


def test_error_aborts_and_leaves_document(doc, fa):
    n = len(doc.Objects)
    with pytest.raises(InputError, match="NoSuchPart"):
        fa.fixture(doc, forbid=["NoSuchPart.Face1"])
    assert len(doc.Objects) == n and doc.UndoNames == []
    with pytest.raises(InputError, match="no object named"):
        fa.set_fixed(doc, ["Nope"])
    with pytest.raises(InputError, match="positive"):
        fa.set_density(doc, ["Table"], density=-1.0)
    assert doc.UndoNames == []


def test_fixed_density_mass_and_forbidden(doc, fa):
    fa.set_fixed(doc, ["Table"], True)
    assert doc.Table.Fixed is True
    fa.set_fixed(doc, ["Table"], False)
    assert doc.Table.Fixed is False
    fa.set_density(doc, ["StandingBox"], density=2700)
    assert doc.StandingBox.Density == 2700.0
    fa.set_density(doc, ["StandingBox"], mass=1.5)
    assert doc.StandingBox.Mass == 1.5 and "Density" not in doc.StandingBox.PropertiesList
    fa.forbid_faces(doc, ["StandingBox.Face6", "StandingBox.Face6", "LeaningBox.Face2"])
    assert fa.forbidden_faces(doc) == ["StandingBox.Face6", "LeaningBox.Face2"]
    fa.allow_faces(doc, ["StandingBox.Face6"])
    assert fa.forbidden_faces(doc) == ["LeaningBox.Face2"]
    assert len(doc.UndoNames) == 6
    doc.undo()
    assert fa.forbidden_faces(doc) == ["StandingBox.Face6", "LeaningBox.Face2"]


def test_set_friction_is_one_transaction_and_reaches_the_analysis(doc, fa):
    fa.set_friction(doc, ["StandingBox", "LeaningBox"], 0.4)
    assert doc.UndoNames == [fa.T_FRICTION]
    assert doc.StandingBox.Friction == 0.4 and doc.LeaningBox.getGroupOfProperty("Friction") == "Fixturing"
    from fixturing import api

    run = api.analyze_path(doc)
    names = {p.name: p.friction for p in run.analysis.assembly.parts}
    assert names["StandingBox"] == 0.4 and names["Table"] is None
    assert run.analysis.stability.friction is not None
    doc.undo()
    assert "Friction" not in doc.StandingBox.PropertiesList


@pytest.mark.parametrize("bad", [-0.5, float("nan"), "oak"])
def test_bad_friction_leaves_the_document_unchanged(doc, fa, bad):
    with pytest.raises(InputError, match="coefficient of friction"):
        fa.set_friction(doc, ["StandingBox"], bad)
    assert doc.UndoNames == [] and "Friction" not in doc.StandingBox.PropertiesList


def test_analyze_and_fixture_take_friction_options(doc, fa):
    fa.analyze(doc, friction=0.5, cone_edges=6)
    run = fa.last_run(doc)
    assert run.analysis.assembly.friction.mu == 0.5 and run.analysis.assembly.friction.edges == 6


def test_prepared_run_is_used_once(doc, fa):
    from fixturing import api

    run = api.analyze_path(doc)
    fa.prepare(doc, "analyze", {}, run)
    fa.analyze(doc)
    assert fa.last_run(doc) is run
    fa.prepare(doc, "analyze", {"tolerance": 0.1}, run)
    fa.analyze(doc)  # other options: solves again
    assert fa.last_run(doc) is not run


def test_export_report_after_reopen(doc, fa, tmp_path):
    fa.analyze(doc)
    fa._last.clear()  # as after reopening: the run is computed again
    written = fa.export_report(doc, tmp_path / "r" / "report.html")
    names = sorted(p.name for p in written)
    assert names == ["report.html", "report.json"]


def test_settings_object_survives_save(doc, fa, tmp_path):
    fa.forbid_faces(doc, ["StandingBox.Face6"])
    path = tmp_path / "saved.FCStd"
    doc.saveCopy(str(path))
    again = App.openDocument(str(path))
    try:
        assert again.Name != doc.Name
        assert fa.forbidden_faces(again) == ["StandingBox.Face6"]
        grp = fa.fixture(again, mode="gravity")
        assert '"forbid": ["StandingBox.Face6"]' in grp.RunOptions
    finally:
        App.closeDocument(again.Name)


def test_recorded_macro_replays_without_gui(gui_run, tmp_path):
    """The lines recorded in the GUI run on a fresh copy of the file."""
    lines = gui_run[0].get("macro") or []
    assert lines, "the GUI run recorded no macro lines"
    path = tmp_path / "table_and_boxes.FCStd"
    shutil.copyfile(EXAMPLE, path)
    if "table_and_boxes" in App.listDocuments():
        App.closeDocument("table_and_boxes")
    (tmp_path / "report").mkdir()
    document = App.openDocument(str(path))
    assert document.Name == "table_and_boxes"
    try:
        namespace = {"App": App, "FreeCAD": App}
        for line in lines:
            line = line.replace(str(gui_run[2]), str(tmp_path))
            exec(compile(line, "<macro>", "exec"), namespace)  # noqa: S102 - the recorded macro
        assert document.getObject("Fixture") is None  # the last line cleared the results
        assert document.Table.Fixed is True and document.LeaningBox.Density == 2700.0
        assert (tmp_path / "report" / "table_report.html").is_file()
    finally:
        App.closeDocument(document.Name)


def test_friction_result_has_contact_markers_and_pin_utilisation(doc, fa, tmp_path):
    """With friction the result marks every loaded contact between parts by a ball at
    its centre, and each pin and marker records mu, its forces and the utilisation
    |f_t| / (mu f_n) of an equilibrium of the fixtured assembly: inside the cones
    (utilisation <= 1), the tangential force at most mu times the normal one; the
    frictionless fixture gets neither (its document stays as before)."""
    from fixturing.cad import objects

    grp = fa.fixture(doc, mode="gravity", friction=0.3, fixel_friction=0.3)
    assert doc.UndoNames == [fa.T_FIXTURE]
    run = fa.last_run(doc)
    pins = [o for o in grp.Group if o.Name.startswith("Fixel")]
    (contacts,) = [o for o in grp.Group if o.Name.startswith("Contacts")]
    markers = list(contacts.Group)
    assert markers and all(isinstance(m.Proxy, objects.ContactMarkerProxy) for m in markers)
    assert len(markers) == len([c for c in run.analysis.contacts if c.b >= 0])
    for m in markers + pins:
        mu = m.Friction
        assert mu == pytest.approx(0.3)
        assert 0.0 <= m.Utilisation <= 1.0 + 1e-6, m.Name
        normal = m.NormalForce
        # a sum over points of |f_t| <= mu f_n holds point by point
        assert m.TangentialForce.getValueAs("N") <= mu * normal.getValueAs("N") * (1 + 1e-6) + 1e-9
    for m in markers:
        assert m.Shape.isValid() and m.Shape.Volume > 0
        assert m.Shape.BoundBox.Center.distanceToPoint(m.Point) < 1e-6
    weight = sum(p.mass for p in run.analysis.assembly.parts if not p.fixed) * 9.80665
    assert sum(m.NormalForce.getValueAs("N") for m in markers) > 0.1 * weight
    # the reader never takes the markers for parts
    again = fa.analyze(doc)
    assert len(again.Group) >= 0 and len(fa.last_run(doc).analysis.assembly.parts) == len(
        run.analysis.assembly.parts)
    doc.undo()
    doc.undo()
    plain = fa.fixture(doc, mode="gravity")
    assert not [o for o in plain.Group if o.Name.startswith("Contacts")]
    assert all("Utilisation" not in p.PropertiesList for p in plain.Group)
