"""Saved documents name the workbench's proxy classes by module path.

``tests/data/fixture_saved_by_gui_0.FCStd`` is a fixture of the bundled
example saved by the FreeCAD 0.20 GUI before the App-side modules moved
out of ``fixturing.gui``: its module paths must keep working, and what a
document saved now stores is pinned too.  Moving or renaming one of these
classes breaks users' files, so these tests fail first.
"""

from __future__ import annotations

import importlib
import re
import shutil
import zipfile
from pathlib import Path

import pytest

from fixturing.cad import import_freecad

App = import_freecad()

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "fixture_saved_by_gui_0.FCStd"
EXAMPLE = Path(__file__).resolve().parents[2] / "resources" / "examples" / "table_and_boxes.FCStd"

#: (file in the archive, module, class) of every Python proxy in the golden file.
GOLDEN_PATHS = {
    ("Document.xml", "fixturing.cad.objects", "FixtureProxy"),
    ("Document.xml", "fixturing.cad.objects", "FixelProxy"),
    ("Document.xml", "fixturing.cad.objects", "MotionArrowProxy"),
    ("Document.xml", "fixturing.gui.docsettings", "SettingsProxy"),
    ("GuiDocument.xml", "fixturing.gui.viewproviders", "ViewProviderFixture"),
    ("GuiDocument.xml", "fixturing.gui.viewproviders", "ViewProviderFixel"),
    ("GuiDocument.xml", "fixturing.gui.viewproviders", "ViewProviderFallArrow"),
}
#: What a document saved without the GUI stores now.
CURRENT_PATHS = {
    ("Document.xml", "fixturing.cad.objects", "FixtureProxy"),
    ("Document.xml", "fixturing.cad.objects", "FixelProxy"),
    ("Document.xml", "fixturing.cad.objects", "MotionArrowProxy"),
    ("Document.xml", "fixturing.cad.docsettings", "SettingsProxy"),
}

_PROXY = re.compile(r'module="([^"]+)"\s+class="([^"]+)"')


def stored_paths(path: Path) -> set[tuple[str, str, str]]:
    """(archive member, module, class) of every Python object FreeCAD stored."""
    out = set()
    with zipfile.ZipFile(path) as archive:
        for member in ("Document.xml", "GuiDocument.xml"):
            if member in archive.namelist():
                text = archive.read(member).decode("utf-8")
                out.update((member, m, c) for m, c in _PROXY.findall(text) if m.startswith("fixturing"))
    return out


def test_golden_file_stores_exactly_the_pinned_paths():
    assert stored_paths(GOLDEN) == GOLDEN_PATHS


@pytest.mark.parametrize("member,module,cls", sorted(GOLDEN_PATHS | CURRENT_PATHS))
def test_every_stored_path_still_imports(member, module, cls):
    assert isinstance(getattr(importlib.import_module(module), cls), type)


def test_golden_file_opens_with_its_proxies(tmp_path, no_new_documents):
    from fixturing.cad import docsettings, objects, results

    path = tmp_path / GOLDEN.name
    shutil.copyfile(GOLDEN, path)
    doc = App.openDocument(str(path))
    try:
        (grp,) = results.find_results(doc)
        assert isinstance(grp.Proxy, objects.FixtureProxy)
        kinds = {type(o.Proxy).__name__ for o in grp.Group}
        assert kinds == {"FixelProxy", "MotionArrowProxy"}
        pins = [o for o in grp.Group if isinstance(o.Proxy, objects.FixelProxy)]
        assert len(pins) == 3 and all(p.Shape.isValid() and p.Shape.Volume > 0 for p in pins)
        settings = docsettings.find(doc)
        assert isinstance(settings.Proxy, docsettings.SettingsProxy)
        assert docsettings.forbidden(doc) == ["LeaningBox.Face2"]
        doc.recompute()
        assert all(p.Shape.isValid() for p in pins)
    finally:
        App.closeDocument(doc.Name)


def test_a_document_saved_now_stores_the_current_paths(tmp_path, no_new_documents):
    import fixturing.actions as fa

    src = tmp_path / "example.FCStd"
    shutil.copyfile(EXAMPLE, src)
    doc = App.openDocument(str(src))
    try:
        fa.set_forbidden(doc, ["LeaningBox.Face2"])
        fa.fixture(doc, mode="gravity")
        saved = tmp_path / "saved.FCStd"
        doc.saveCopy(str(saved))
    finally:
        App.closeDocument(doc.Name)
    assert stored_paths(saved) == CURRENT_PATHS


def _stored_floats(path: Path) -> dict[tuple[str, str], float]:
    """(object, property) -> value of every bare-float property the file stores."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("Document.xml"))
    out = {}
    for obj in root.iter("Object"):
        name = obj.get("name")
        for prop in obj.iter("Property"):
            if prop.get("type") == "App::PropertyFloat":
                out[(name, prop.get("name"))] = float(prop.find("Float").get("value"))
    return out


def test_old_float_properties_become_forces_and_lengths_on_opening(tmp_path, no_new_documents):
    """The golden file stores Force, PinLength, TotalForce, ... as bare floats (N, mm).
    Opened now they are App::PropertyForce / App::PropertyLength with the same values
    in N and mm (FreeCAD's force base unit is mN: 1000 times the value), keep their
    read-only mode, and survive a save and a second opening unchanged."""
    from fixturing.cad import objects, results

    old = _stored_floats(GOLDEN)
    units = {k: v for k, v in old.items() if k[1] in objects.UNIT_PROPERTIES}
    assert {p for _, p in units} >= {"Force", "PinLength", "PinRadius", "TotalForce", "ArrowLength"}
    path = tmp_path / GOLDEN.name
    shutil.copyfile(GOLDEN, path)
    doc = App.openDocument(str(path))
    try:
        for (name, prop), value in units.items():
            obj = doc.getObject(name)
            kind, unit = objects.UNIT_PROPERTIES[prop]
            assert obj.getTypeIdOfProperty(prop) == kind, (name, prop)
            assert getattr(obj, prop).getValueAs(unit) == pytest.approx(value, rel=1e-12), (name, prop)
            if prop == "Force":
                assert getattr(obj, prop).Value == pytest.approx(1000.0 * value, rel=1e-12)
                assert obj.getEditorMode("Force") == ["ReadOnly"]
        (grp,) = results.find_results(doc)
        pins = [o for o in grp.Group if isinstance(o.Proxy, objects.FixelProxy)]
        doc.recompute()
        assert all(p.Shape.isValid() and p.Shape.Volume > 0 for p in pins)
        again = tmp_path / "again.FCStd"
        doc.saveCopy(str(again))
    finally:
        App.closeDocument(doc.Name)
    assert not {k for k in _stored_floats(again) if k[1] in objects.UNIT_PROPERTIES}
    doc = App.openDocument(str(again))
    try:
        for (name, prop), value in units.items():
            unit = objects.UNIT_PROPERTIES[prop][1]
            assert getattr(doc.getObject(name), prop).getValueAs(unit) == pytest.approx(value, rel=1e-12)
    finally:
        App.closeDocument(doc.Name)
