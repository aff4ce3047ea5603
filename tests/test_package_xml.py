"""Consistency checks of package.xml (FreeCAD addon metadata); no FreeCAD needed."""

import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NS = "https://wiki.freecad.org/Package_Metadata"
Q = "{%s}" % NS


@pytest.fixture(scope="module")
def package():
    return ET.parse(ROOT / "package.xml").getroot()


@pytest.fixture(scope="module")
def workbench(package):
    workbenches = package.findall(f"{Q}content/{Q}workbench")
    assert len(workbenches) == 1, "expected exactly one <workbench> content item"
    return workbenches[0]


def text(element, tag):
    child = element.find(Q + tag)
    assert child is not None, f"<{tag}> missing under <{element.tag.replace(Q, '')}>"
    assert child.text and child.text.strip(), f"<{tag}> is empty"
    return child.text.strip()


def test_root_element_and_namespace(package):
    assert package.tag == Q + "package"
    assert package.get("format") == "1"


def test_required_elements_present(package):
    for tag in ("name", "description", "version", "maintainer", "license"):
        text(package, tag)
    assert text(package, "name") == "Fixturing"
    assert package.find(Q + "maintainer").get("email")
    assert package.find(Q + "content") is not None


def test_only_known_top_level_elements(package):
    known = {
        "name", "description", "version", "date", "maintainer", "author",
        "license", "url", "icon", "content", "depend", "conflict", "replace",
        "tag", "freecadmin", "freecadmax", "pythonmin",
    }
    found = {child.tag.replace(Q, "") for child in package}
    assert found <= known, f"unexpected elements: {sorted(found - known)}"


def test_date_is_iso(package):
    date = package.find(Q + "date")
    if date is not None:
        assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", date.text.strip())


def test_urls(package):
    urls = {url.get("type"): url.text.strip() for url in package.findall(Q + "url")}
    assert urls.get("repository", "").startswith("https://")
    assert urls.get("bugtracker", "").startswith("https://")


def test_license_file_exists(package):
    license_ = package.find(Q + "license")
    assert license_.text.strip() == "LGPL-2.1-or-later"
    path = ROOT / license_.get("file")
    assert path.is_file()
    assert "GNU LESSER GENERAL PUBLIC LICENSE" in path.read_text(encoding="utf-8")


def test_icons_exist(package, workbench):
    for element in (package, workbench):
        icon = text(element, "icon")
        path = ROOT / icon
        assert path.is_file(), icon
        assert ET.parse(path).getroot().tag == "{http://www.w3.org/2000/svg}svg"


def test_workbench_content(workbench):
    assert text(workbench, "subdirectory") == "./"
    version = tuple(int(part) for part in text(workbench, "freecadmin").split("."))
    assert version <= (0, 20), "must load on FreeCAD 0.20"
    for name in ("Init.py", "InitGui.py"):
        assert (ROOT / text(workbench, "subdirectory") / name).is_file(), name


def test_workbench_classname_defined_in_initgui(workbench):
    classname = text(workbench, "classname")
    tree = ast.parse((ROOT / "InitGui.py").read_text(encoding="utf-8"))
    classes = {
        node.name: node for node in tree.body if isinstance(node, ast.ClassDef)
    }
    assert classname in classes, f"class {classname} not defined in InitGui.py"
    bases = [ast.unparse(base) for base in classes[classname].bases]
    assert any(base.endswith("Workbench") for base in bases), bases
    registered = [
        ast.unparse(node.value)
        for node in tree.body
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call)
    ]
    assert any(
        call.endswith(f"addWorkbench({classname}())") for call in registered
    ), "InitGui.py does not register the workbench"


def test_version_matches_package(package):
    source = (ROOT / "fixturing" / "__init__.py").read_text(encoding="utf-8")
    versions = [
        node.value.value
        for node in ast.parse(source).body
        if isinstance(node, ast.Assign)
        and any(getattr(t, "id", None) == "__version__" for t in node.targets)
        and isinstance(node.value, ast.Constant)
    ]
    assert versions, "__version__ not set in fixturing/__init__.py"
    assert text(package, "version") == versions[-1]


def test_python_dependencies_declared(package):
    depends = {
        dep.text.strip(): dep.get("type") for dep in package.findall(Q + "depend")
    }
    for name in ("numpy", "scipy", "highspy", "shapely"):
        assert depends.get(name) == "python", name
    for dep in package.findall(Q + "depend"):
        assert dep.get("type") in (None, "automatic", "internal", "addon", "python")
        assert dep.get("optional") in (None, "true", "false")
