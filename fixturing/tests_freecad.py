# SPDX-License-Identifier: LGPL-2.1-or-later
"""Headless checks run inside FreeCAD.

Registered by the workbench's Init.py, so with the workbench installed in a
FreeCAD Mod directory::

    freecadcmd -t fixturing.tests_freecad

Outside FreeCAD (with FreeCAD's lib directory on sys.path, as in the
project's .venv)::

    python -m unittest fixturing.tests_freecad

The checks make sure every App-side module of the package (everything but
``fixturing.gui``) imports in console mode without dragging in FreeCADGui,
which would break ``freecadcmd`` and batch use.
"""

import ast
import importlib
import importlib.util
import os
import pkgutil
import sys
import unittest

import FreeCAD

PACKAGE = "fixturing"

# Never imported by these checks: GUI code, and the ``python -m`` entry point
# (importing it would run the command line interface).
SKIPPED = (PACKAGE + ".gui", PACKAGE + ".__main__")

# Modules an App-side module must not import at module level (importing them
# lazily, inside a function that only runs in the GUI, is fine).
GUI_MODULES = ("FreeCADGui",)


def _skipped(name):
    return any(name == skip or name.startswith(skip + ".") for skip in SKIPPED)


def app_modules():
    """(name, path, is_package) for every App module of the package.

    Walks the source tree with pkgutil without importing anything, so that
    sub-packages which are skipped (``fixturing.gui``) are never executed.
    """
    root = importlib.util.find_spec(PACKAGE)
    found = [(PACKAGE, root.origin, True)]
    pending = [(PACKAGE, list(root.submodule_search_locations))]
    while pending:
        prefix, paths = pending.pop()
        for info in sorted(pkgutil.iter_modules(paths), key=lambda m: m.name):
            name = prefix + "." + info.name
            if _skipped(name):
                continue
            spec = info.module_finder.find_spec(name)
            if spec is None:
                continue
            found.append((name, spec.origin, info.ispkg))
            if info.ispkg and spec.submodule_search_locations:
                pending.append((name, list(spec.submodule_search_locations)))
    return sorted(found)


def module_level_imports(path):
    """Top-level names of modules imported outside functions in ``path``."""
    with open(path, encoding="utf-8") as handle:
        tree = ast.parse(handle.read(), filename=path)
    names = set()
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module.split(".")[0])
        stack.extend(ast.iter_child_nodes(node))
    return names


class FreeCADAppTests(unittest.TestCase):
    """App-only checks: no GUI, no document needed."""

    def test_freecad_version(self):
        major, minor = (int(part) for part in FreeCAD.Version()[:2])
        self.assertGreaterEqual((major, minor), (0, 20))

    def test_part_module(self):
        import Part

        box = Part.makeBox(2, 3, 4)
        self.assertAlmostEqual(box.Volume, 24.0, places=9)

    def test_app_modules_found(self):
        names = [name for name, _, _ in app_modules()]
        self.assertIn(PACKAGE, names)
        self.assertIn(PACKAGE + ".tests_freecad", names)
        for name in names:
            self.assertFalse(_skipped(name), name)

    def test_no_module_level_gui_imports(self):
        for name, path, _ in app_modules():
            if not path or not path.endswith(".py"):
                continue
            with self.subTest(module=name):
                bad = sorted(module_level_imports(path) & set(GUI_MODULES))
                self.assertEqual(
                    bad,
                    [],
                    "{} ({}) imports GUI modules at module level".format(
                        name, os.path.relpath(path)
                    ),
                )

    def test_app_modules_import_without_gui(self):
        # In the GUI (or once some module pulled FreeCADGui in) the check can
        # only confirm that the modules import; the first culprit is named.
        gui_loaded = bool(getattr(FreeCAD, "GuiUp", False)) or (
            "FreeCADGui" in sys.modules
        )
        for name, _, _ in app_modules():
            with self.subTest(module=name):
                importlib.import_module(name)
                if not gui_loaded and "FreeCADGui" in sys.modules:
                    gui_loaded = True
                    self.fail("importing {} loaded FreeCADGui".format(name))

if __name__ == "__main__":
    unittest.main()
