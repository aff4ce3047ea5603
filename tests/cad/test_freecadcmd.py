"""The workbench inside FreeCAD's own console: registered tests and a macro."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FREECADCMD = shutil.which("freecadcmd") or shutil.which("FreeCADCmd")

pytestmark = pytest.mark.skipif(FREECADCMD is None, reason="freecadcmd is not installed")


def _env(home: Path) -> dict:
    """A private HOME with the workbench linked into FreeCAD's Mod folder."""
    for mod in (home / ".local/share/FreeCAD/Mod", home / ".FreeCAD/Mod"):
        mod.mkdir(parents=True, exist_ok=True)
        (mod / "Fixturing").symlink_to(ROOT)
    env = dict(os.environ)
    env["HOME"] = str(home)
    # FreeCAD's own Python does not see the project's virtual environment.
    site = sysconfig.get_paths()["purelib"]
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), site, env.get("PYTHONPATH", "")])
    return env


def test_registered_tests_pass_in_freecadcmd(tmp_path):
    out = subprocess.run([FREECADCMD, "-t", "fixturing.tests_freecad"], env=_env(tmp_path / "home"),
                         capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "OK" in text, text
    assert "Traceback" not in text, text


def test_macro_in_freecadcmd_matches_cli(tmp_path):
    example = tmp_path / "t.FCStd"
    sys.path.insert(0, str(ROOT / "resources" / "examples"))
    try:
        import make_examples
    finally:
        sys.path.pop(0)
    make_examples.table_and_boxes(str(example))
    result = tmp_path / "macro.json"
    macro = tmp_path / "macro.py"
    macro.write_text(
        "import FreeCAD as App\n"
        "import fixturing.api as fx\n"
        f"doc = App.openDocument({str(example)!r})\n"
        "run = fx.fixture_document(doc, mode='gravity', forbid=['Table.Face1'])\n"
        f"fx.write_outputs(run, json_path={str(result)!r})\n"
        "from fixturing.cad.results import write_results\n"
        "grp = write_results(doc, run)\n"
        f"open({str(tmp_path / 'count.txt')!r}, 'w').write(str(len(grp.Group)))\n"
    )
    out = subprocess.run([FREECADCMD, str(macro)], env=_env(tmp_path / "home"), capture_output=True,
                         text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Traceback" not in out.stdout + out.stderr
    data = json.loads(result.read_text())
    assert data["verdict_before"] == "unstable"
    assert data["verification"]["ok"] is True
    under = [f for f in data["fixels"] if f["label"] == "Table"]
    assert len(under) == 1 and under[0]["normal"] == [0.0, 0.0, 1.0]
    x, y, z = under[0]["point_mm"]
    assert x > 150 and y > 150 and z <= 100.01  # under the corner without a leg
    assert int((tmp_path / "count.txt").read_text()) >= len(data["fixels"])
