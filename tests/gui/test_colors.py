"""The force colour scale (pure Python, no FreeCAD)."""

from __future__ import annotations

import ast
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fixturing.gui import colors  # noqa: E402


def test_scale_runs_from_blue_to_red():
    lo, hi = colors.scale_color(0.0), colors.scale_color(1.0)
    assert lo[2] > 0.8 and lo[0] < 0.2
    assert hi[0] > 0.8 and hi[2] < 0.2
    assert colors.scale_color(-1) == lo and colors.scale_color(2) == hi


def test_zero_force_pins_are_grey_and_range_ignores_them():
    forces = [0.0, 2.0, 1.0, 3.0, 1e-12]
    cols = colors.force_colors(forces)
    assert cols[0] == colors.LOCATOR_GREY and cols[4] == colors.LOCATOR_GREY
    assert cols[2] == colors.scale_color(0.0)
    assert cols[3] == colors.scale_color(1.0)
    assert cols[1] == pytest.approx(colors.scale_color(0.5))
    assert colors.force_range(forces) == (1.0, 3.0)


def test_all_zero_and_single_force():
    assert colors.force_range([0.0, 0.0]) is None
    assert colors.force_colors([0.0]) == [colors.LOCATOR_GREY]
    assert colors.force_colors([5.0]) == [colors.scale_color(1.0)]
    assert colors.force_range([]) is None


def test_hex():
    assert colors.to_hex((1, 0, 0)) == "#ff0000"
    assert colors.to_hex((0, 0.5, 1)) == "#0080ff"


def _module_level_imports(path: Path) -> set:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("module", ["__init__", "actions", "docsettings", "colors", "paths"])
def test_macro_side_modules_need_no_gui(module):
    """Documents and recorded macros use these modules in freecadcmd too."""
    names = _module_level_imports(ROOT / "fixturing" / "gui" / f"{module}.py")
    assert not names & {"FreeCADGui", "PySide", "PySide2", "PySide6", "pivy"}, names


def test_initgui_imports_nothing_heavy_at_top_level():
    names = _module_level_imports(ROOT / "InitGui.py")
    assert names <= {"FreeCADGui"}, names


def test_every_command_has_an_icon():
    text = (ROOT / "fixturing" / "gui" / "commands.py").read_text(encoding="utf-8")
    names = sorted(set(__import__("re").findall(r'NAME = "(Fixturing_\w+)"', text)))
    assert len(names) == 12
    for name in names:
        path = ROOT / "resources" / "icons" / f"{name}.svg"
        assert path.is_file(), name
        assert "<svg" in path.read_text(encoding="utf-8")
    assert os.path.isfile(ROOT / "resources" / "icons" / "preferences-fixturing.svg")
