# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the scripts run inside the FreeCAD GUI share: steps recorded to JSON.

``driver.py``, ``view_driver.py`` and ``user_driver.py`` are started as
``freecad script.py``; each runs its steps once the main window is up and
writes what it saw to a JSON file that the tests read.  They import this
file with its folder on ``sys.path`` for that import only (taken off again
at once): ``user_driver.py`` must find the workbench only through the user
Mod link.  It imports nothing but the standard library (FreeCAD's Qt only
when :func:`wait` runs); pytest never collects it (no ``test_`` name).
"""

import json
import os
import sys
import time
import traceback


def put_first_on_path(variable: str) -> None:
    """Put the directories listed in the environment ``variable`` first on ``sys.path``.

    FreeCAD clears ``PYTHONPATH`` at start-up; the tests hand the repository
    and the virtual environment's site-packages this way instead.
    """
    for entry in reversed([p for p in os.environ.get(variable, "").split(os.pathsep) if p]):
        if entry in sys.path:
            sys.path.remove(entry)
        sys.path.insert(0, entry)


def wait(seconds: float) -> None:
    """Let FreeCAD's event loop run for ``seconds`` (timers, redraws, dialogs)."""
    from PySide import QtCore, QtGui

    end = time.monotonic() + seconds
    while time.monotonic() < end:
        QtGui.QApplication.processEvents(QtCore.QEventLoop.AllEvents, 20)
        time.sleep(0.01)


class Recorder:
    """The results of one script (``checks``, ``failures``), written to ``out`` after every step.

    A results dict with a ``timings`` entry also gets each step's seconds.
    """

    def __init__(self, out: str, results: dict):
        self.out = out
        self.results = results

    def save(self) -> None:
        """Write the results (to a temporary name first: a reader never sees half a file)."""
        with open(self.out + ".part", "w", encoding="utf-8") as handle:
            json.dump(self.results, handle, indent=1, default=str)
        os.replace(self.out + ".part", self.out)

    def step(self, name: str):
        """Decorator: run a step at once, record its returned value or its failure.

        A failing step is recorded with its traceback (spelled ``TB``, so a
        test looking for "Traceback" in FreeCAD's output does not see it) and
        the next steps still run.
        """

        def wrap(func):
            t0 = time.monotonic()
            try:
                value = func()
                self.results["checks"][name] = value if value is not None else True
            except Exception:  # noqa: BLE001 - recorded, the next steps still run
                self.results["failures"][name] = traceback.format_exc().replace("Traceback", "TB")
            if "timings" in self.results:
                self.results["timings"][name] = round(time.monotonic() - t0, 2)
            self.save()
            return func

        return wrap

    def finish(self, cleanup=None) -> None:
        """Mark the run done, save, call ``cleanup`` (errors ignored), end FreeCAD at once.

        ``os._exit``: no quit dialog asks about the documents left open.
        """
        self.results["done"] = True
        self.save()
        if cleanup is not None:
            try:
                cleanup()
            except Exception:  # noqa: BLE001 - the results are saved already
                pass
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)
