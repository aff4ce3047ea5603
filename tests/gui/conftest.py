"""Start the real FreeCAD GUI once and let ``driver.py`` exercise the workbench.

How FreeCAD is started, and why:

* ``HOME`` is a temporary directory, so the user's FreeCAD configuration is
  never touched; the repository is linked into that home's user ``Mod``
  directory (``FreeCAD.getUserAppDataDir()/Mod/Fixturing``), which is how
  FreeCAD finds an installed workbench.
* FreeCAD empties ``PYTHONPATH`` at start-up, and ``-P`` appends after the
  system site-packages (where Debian's older shapely would win).  The
  driver therefore puts the repository and the project's virtual
  environment first on ``sys.path`` itself (``FIXTURING_GUI_PATH``).
* ``freecad driver.py`` runs the script once the main window is up; the
  script ends FreeCAD with ``os._exit`` after writing its JSON.  A timeout
  stops a FreeCAD that hangs.
* Without a display the run is wrapped in ``xvfb-run``, when available.
"""

from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
EXAMPLE = ROOT / "resources" / "examples" / "table_and_boxes.FCStd"
TIMEOUT_S = 300


def _venv_site() -> list[str]:
    """site-packages of the venv running the tests (``.venv`` or another one)."""
    if sys.prefix == sys.base_prefix:
        return []
    return sorted(glob.glob(str(Path(sys.prefix) / "lib" / "python3*" / "site-packages")))


def _user_app_data(home: Path) -> Path:
    """FreeCAD's user data directory for ``home`` (asked from FreeCAD itself)."""
    env = dict(os.environ, HOME=str(home))
    try:
        out = subprocess.run(
            [sys.executable, "-c", "import FreeCAD; print(FreeCAD.getUserAppDataDir())"],
            env=env, capture_output=True, text=True, timeout=60,
        )
        path = out.stdout.strip().splitlines()[-1] if out.stdout.strip() else ""
    except (OSError, subprocess.SubprocessError, IndexError):
        path = ""
    return Path(path) if path else home / ".local" / "share" / "FreeCAD"


def _command(script: Path, log_file: Path) -> list[str]:
    freecad = shutil.which("freecad") or shutil.which("FreeCAD")
    if freecad is None:
        pytest.skip("the FreeCAD GUI (freecad) is not installed")
    # FreeCAD 0.20 hands a command line whose first argument is a long
    # option ("--log-file") to its Python interpreter: start with "-P".
    cmd = [freecad, "-P", str(ROOT), "--log-file", str(log_file), str(script)]
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        xvfb = shutil.which("xvfb-run")
        if xvfb is None:
            pytest.skip("no display and no xvfb-run")
        cmd = [xvfb, "-a", "-s", "-screen 0 1280x1024x24"] + cmd
    return cmd


def _linked_home(tmp: Path) -> Path:
    """A new ``tmp/home`` whose FreeCAD user Mod folder links to the repository."""
    home = tmp / "home"
    home.mkdir()
    mod = _user_app_data(home) / "Mod"
    mod.mkdir(parents=True, exist_ok=True)
    (mod / "Fixturing").symlink_to(ROOT, target_is_directory=True)
    return home


def _script_env(home: Path, out_json: Path, tmp: Path) -> dict[str, str]:
    """The environment of a driver script (the variables ``driver.py`` documents)."""
    env = dict(os.environ)
    env.update({
        "HOME": str(home),
        "QTWEBENGINE_DISABLE_SANDBOX": "1",
        "FIXTURING_GUI_OUT": str(out_json),
        "FIXTURING_GUI_TMP": str(tmp),
        "FIXTURING_GUI_PATH": os.pathsep.join([str(ROOT)] + _venv_site()),
        "FIXTURING_EXAMPLE": str(EXAMPLE),
        "PYTHONDONTWRITEBYTECODE": "1",
    })
    env.pop("PYTHONHOME", None)
    return env


@pytest.fixture(scope="session")
def gui_run(tmp_path_factory):
    """Run the driver in FreeCAD; returns (results dict, output text, tmp dir)."""
    tmp = tmp_path_factory.mktemp("gui")
    home = _linked_home(tmp)
    cli_saved = tmp / "cli_saved.FCStd"
    subprocess.run([sys.executable, "-m", "fixturing", "fixture", str(EXAMPLE), "--mode", "gravity",
                    "--save", str(cli_saved)], cwd=str(ROOT), capture_output=True, timeout=300)
    out_json = tmp / "driver.json"
    log_file = tmp / "freecad.log"
    env = _script_env(home, out_json, tmp)
    env.update({
        "FIXTURING_CLI_SAVED": str(cli_saved),
        "PYTHONPATH": os.pathsep.join([str(ROOT)] + _venv_site()),
    })
    cmd = _command(HERE / "driver.py", log_file)
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, env=env, cwd=str(tmp), capture_output=True, text=True,
                              timeout=TIMEOUT_S)
        output = proc.stdout + "\n" + proc.stderr
        code = proc.returncode
    except subprocess.TimeoutExpired as exc:
        output = (exc.stdout or b"").decode(errors="replace") if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        output += "\n" + ((exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) else (exc.stderr or ""))
        code = "timeout"
    seconds = time.monotonic() - t0
    if log_file.exists():
        output += "\n" + log_file.read_text(encoding="utf-8", errors="replace")
    results = json.loads(out_json.read_text(encoding="utf-8")) if out_json.exists() else {}
    results.setdefault("checks", {})
    results.setdefault("failures", {})
    results["exit"] = code
    results["seconds"] = seconds
    _copy_screenshot(results)
    return results, output, tmp


def _copy_screenshot(results: dict) -> None:
    target = os.environ.get("FIXTURING_SCREENSHOT_DIR")
    shot = results.get("checks", {}).get("screenshot")
    if not target or not isinstance(shot, dict):
        return
    source = shot.get("window") or shot.get("shot")
    if source and os.path.isfile(source):
        os.makedirs(target, exist_ok=True)
        shutil.copyfile(source, os.path.join(target, "workbench.png"))


@pytest.fixture
def step(gui_run):
    """``step(name)``: the result of one driver step (fails if the step failed)."""
    return lambda name: _step(gui_run, name)


def _step(gui_run, name: str) -> dict:
    results, output, _ = gui_run
    failures = results.get("failures", {})
    if name in failures:
        pytest.fail(f"step {name!r} failed inside FreeCAD:\n{failures[name]}")
    if name not in results.get("checks", {}):
        tail = "\n".join(output.splitlines()[-40:])
        pytest.fail(f"step {name!r} did not run (FreeCAD exit: {results.get('exit')}); "
                    f"output tail:\n{tail}")
    return results["checks"][name]
