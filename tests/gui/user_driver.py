# SPDX-License-Identifier: LGPL-2.1-or-later
"""Script run inside the real FreeCAD GUI by ``test_user_install.py``.

FreeCAD is started as a user starts it after ``make install``: no
``PYTHONPATH``, no virtual environment, the workbench found only through
the link in the user Mod folder.  The script activates the workbench,
records its toolbar, runs the missing-packages command when that is what
the toolbar holds, saves screenshots and ends FreeCAD with ``os._exit``.

Environment:

``FIXTURING_USER_OUT``    the JSON file to write
``FIXTURING_USER_TMP``    a directory for the screenshots
``FIXTURING_USER_BLOCK``  comma-separated modules to make unimportable
                          (a user's Python without them)
"""

import importlib.abc
import os
import sys

# The helpers next to this file (script_steps.py); its folder is on the path
# only for that import, so the workbench is still found only through the
# user Mod link.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import script_steps as shared  # noqa: E402
del sys.path[0]

OUT = os.environ["FIXTURING_USER_OUT"]
TMP = os.environ["FIXTURING_USER_TMP"]
BLOCK = [m for m in os.environ.get("FIXTURING_USER_BLOCK", "").split(",") if m]


class _Blocker(importlib.abc.MetaPathFinder):
    """Refuses the blocked modules, as a Python without them would."""

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCK:
            raise ModuleNotFoundError(f"No module named '{name}'", name=name)
        return None


if BLOCK:
    sys.meta_path.insert(0, _Blocker())

import FreeCAD as App  # noqa: E402
import FreeCADGui as Gui  # noqa: E402
from PySide import QtCore, QtGui  # noqa: E402

R = {"checks": {}, "failures": {}}
RECORD = shared.Recorder(OUT, R)
step, wait = RECORD.step, shared.wait


def toolbar():
    mw = Gui.getMainWindow()
    bars = [t for t in mw.findChildren(QtGui.QToolBar) if t.objectName() == "Fixturing"]
    return bars[0] if bars else None


@step("python")
def _():
    return {"sys_path": list(sys.path), "executable": sys.executable,
            "prefix": sys.prefix, "base_prefix": sys.base_prefix,
            "version": list(App.Version()[:3]), "user_app_data": App.getUserAppDataDir(),
            "pythonpath": os.environ.get("PYTHONPATH"), "virtual_env": os.environ.get("VIRTUAL_ENV")}


@step("workbench")
def _():
    assert "FixturingWorkbench" in Gui.listWorkbenches(), sorted(Gui.listWorkbenches())
    mw = Gui.getMainWindow()
    mw.resize(1280, 900)
    Gui.activateWorkbench("FixturingWorkbench")
    wait(1.0)
    bar = toolbar()
    actions = [] if bar is None else [a for a in bar.actions() if not a.isSeparator()]
    import fixturing

    info = {"active": Gui.activeWorkbench().__class__.__name__,
            "toolbar": [a.objectName() for a in actions],
            "toolbar_text": [a.text() for a in actions],
            "toolbar_visible": bool(bar is not None and bar.isVisible()),
            "hidden_actions": [a.objectName() for a in actions
                               if bar is not None and not bar.widgetForAction(a).isVisible()],
            "menu": [a.text() for a in mw.menuBar().actions() if "Fixturing" in a.text()],
            "fixturing_file": fixturing.__file__,
            "commands": sorted(c for c in Gui.listCommands() if c.startswith("Fixturing_"))}
    if "fixturing.gui.commands" in sys.modules:
        commands = sys.modules["fixturing.gui.commands"]
        info["expected_toolbar"] = [c for c in commands.TOOLBAR if c != "Separator"]
        import shapely

        info["shapely"] = shapely.__version__
        info["shapely_file"] = shapely.__file__
    return info


@step("missing_packages")
def _():
    if "Fixturing_MissingPackages" not in Gui.listCommands():
        return {"ran": False}
    seen = {}

    def answer():
        box = QtGui.QApplication.activeModalWidget()
        if box is None:
            QtCore.QTimer.singleShot(200, answer)
            return
        seen["class"] = type(box).__name__
        seen["title"] = box.windowTitle()
        seen["text"] = box.text() if hasattr(box, "text") else ""
        box.grab().save(os.path.join(TMP, "missing_dialog.png"))
        box.accept()

    QtCore.QTimer.singleShot(300, answer)
    Gui.runCommand("Fixturing_MissingPackages")
    wait(0.3)
    return {"ran": True, "dialog": seen}


@step("screenshot")
def _():
    mw = Gui.getMainWindow()
    wait(0.5)
    window = os.path.join(TMP, "user_window.png")
    mw.grab().save(window)
    bar = toolbar()
    shot = {"window": window}
    if bar is not None:
        bar_png = os.path.join(TMP, "user_toolbar.png")
        bar.grab().save(bar_png)
        shot["toolbar"] = bar_png
        shot["toolbar_size"] = [bar.width(), bar.height()]
    return shot


RECORD.finish()
