# SPDX-License-Identifier: LGPL-2.1-or-later
"""The workbench's commands (toolbar buttons and menu entries).

Importing this module registers them with ``Gui.addCommand``.  Commands
that change the document do it through ``Gui.doCommand`` calls of
:mod:`fixturing.actions`, so macros record them.
"""

from __future__ import annotations

import os

import FreeCAD as App
import FreeCADGui as Gui

from .. import actions
from . import animation, dialogs, hooks, paths, runner, selection, taskpanel, workflow


def _doc():
    return App.ActiveDocument


def _idle_doc() -> bool:
    return App.ActiveDocument is not None and not runner.busy()


def _has_results(doc) -> bool:
    return doc is not None and actions.result_group(doc) is not None


def _labels(objs) -> str:
    return ", ".join(o.Label for o in objs)


def _call(action: str, name: str, doc, *args, **kwargs) -> bool:
    """Run ``actions.name`` through :func:`runner.doc_call`; False (error shown in words) when it fails.

    ``action`` says what failed in the message ("set the friction").
    """
    try:
        runner.doc_call(name, doc, *args, **kwargs)
    except Exception as exc:  # noqa: BLE001 - shown in words
        runner.show_error(exc, action=action, doc=doc)
        return False
    return True


class _Command:
    """Common parts: resources from class attributes."""

    NAME = ""
    ICON = ""
    MENU = ""
    TIP = ""
    ACCEL = ""

    def GetResources(self):  # noqa: N802 - FreeCAD's name
        res = {"Pixmap": paths.icon(self.ICON or self.NAME), "MenuText": self.MENU, "ToolTip": self.TIP}
        if self.ACCEL:
            res["Accel"] = self.ACCEL
        return res

    def IsActive(self):  # noqa: N802
        return _idle_doc()


class AnalyzeCommand(_Command):
    NAME = "Fixturing_Analyze"
    MENU = "Analyse stability"
    TIP = ("Check whether the parts stand under gravity; red arrows show how the "
           "parts that are not held would fall")

    def Activated(self):  # noqa: N802
        doc = _doc()
        result = workflow.analyze(doc)
        if result is None:
            return
        _grp, run = result
        res = run.analysis
        unstable = res.verdict == "unstable"
        if unstable:
            animation.play(doc)
        runner.status(res.summary())
        if unstable:
            advice = ("The red arrows show how the parts would fall. Use 'Synthesise fixture' "
                      "to hold them.")
        elif res.verdict == "stable":
            advice = "The assembly stands under gravity without a fixture."
        else:
            advice = ("No part falls under gravity, but some parts can move without resistance "
                      "(frictionless contacts). A fixture in robust or immobilise mode holds them.")
        text = res.summary()
        runner.tell("Fixturing: stability", text[:1].upper() + text[1:] + ".", advice,
                    warning=unstable)


class SynthesizeCommand(_Command):
    NAME = "Fixturing_Synthesize"
    MENU = "Synthesise fixture..."
    TIP = "Open the task panel that finds fixels (pins) holding the parts"

    def Activated(self):  # noqa: N802
        taskpanel.open_panel(_doc())


class _SelectionCommand(_Command):
    """Commands that act on the selected objects."""

    WHAT = ""

    def selected(self):
        doc = _doc()
        objs = selection.selected_objects(doc)
        if not objs:
            runner.tell("Fixturing", "Nothing selected.",
                        f"Select the parts to {self.WHAT} in the tree or the 3-D view first.",
                        warning=True)
        return doc, objs

    def IsActive(self):  # noqa: N802
        return _idle_doc() and bool(Gui.Selection.getSelection())


class _DialogCommand(_SelectionCommand):
    """Selection commands that ask a dialog (``DIALOG``) for values, then :meth:`apply` them."""

    DIALOG = None

    def Activated(self):  # noqa: N802
        doc, objs = self.selected()
        if not objs:
            return
        dialog = self.DIALOG(objs)
        if runner.exec_dialog(dialog):
            self.apply(doc, objs, dialog.values())

    def apply(self, doc, objs, values: dict) -> None:
        """Apply the dialog's ``values`` to the selected ``objs`` of ``doc``."""
        raise NotImplementedError


class _FaceCommand(_Command):
    """Commands that act on the faces selected in the 3-D view."""

    def IsActive(self):  # noqa: N802
        return _idle_doc() and bool(Gui.Selection.getSelectionEx())


class MarkFixedCommand(_SelectionCommand):
    NAME = "Fixturing_MarkFixed"
    MENU = "Mark as fixed"
    TIP = "Mark the selected parts as fixed (ground, table): they never move"
    WHAT = "mark as fixed"
    VALUE = True

    def Activated(self):  # noqa: N802
        doc, objs = self.selected()
        if not objs or not _call(self.WHAT, "set_fixed", doc, [o.Name for o in objs], self.VALUE):
            return
        state = "fixed" if self.VALUE else "movable"
        runner.status(f"{_labels(objs)} marked {state}")


class MarkMovableCommand(MarkFixedCommand):
    NAME = "Fixturing_MarkMovable"
    MENU = "Mark as movable"
    TIP = "Mark the selected parts as movable (the default)"
    WHAT = "mark as movable"
    VALUE = False


class SetDensityCommand(_DialogCommand):
    NAME = "Fixturing_SetDensity"
    MENU = "Set density or mass..."
    TIP = "Give the selected parts a density (kg/m³) or a mass (kg)"
    WHAT = "give a density or mass"
    DIALOG = dialogs.DensityDialog

    def apply(self, doc, objs, values):
        if not _call("set the density or mass", "set_density", doc, [o.Name for o in objs], **values):
            return
        key, value = next(iter(values.items()))
        unit = "kg/m³" if key == "density" else "kg"
        runner.status(f"{key} {value:g} {unit} set on {_labels(objs)}")


class SetFrictionCommand(_DialogCommand):
    NAME = "Fixturing_SetFriction"
    MENU = "Set friction..."
    TIP = "Give the selected parts a coefficient of friction (the Friction property)"
    WHAT = "give a coefficient of friction"
    DIALOG = dialogs.FrictionDialog

    def apply(self, doc, objs, values):
        mu = values["friction"]
        if _call("set the friction", "set_friction", doc, [o.Name for o in objs], mu):
            runner.status(f"friction {mu:g} set on {_labels(objs)}")


class ForbidFacesCommand(_FaceCommand):
    NAME = "Fixturing_ForbidFaces"
    MENU = "Forbid faces"
    TIP = ("Forbid fixels on the faces selected in the 3-D view (added to the open "
           "synthesis panel, or stored in the document)")

    def Activated(self):  # noqa: N802
        doc = _doc()
        faces = selection.selected_faces(doc)
        if not faces:
            runner.tell("Fixturing", "No faces selected.",
                        "Select the faces where no fixel may go in the 3-D view first.", warning=True)
            return
        panel = taskpanel.current()
        if panel is not None and panel.doc_name == doc.Name:
            added = panel.add_forbidden(faces)
            runner.status(f"{added} face(s) added to the synthesis panel's forbidden faces")
            return
        if _call("store the forbidden faces", "forbid_faces", doc, faces):
            runner.status(f"forbidden faces: {', '.join(actions.forbidden_faces(doc))}")


class AddLoadCommand(_FaceCommand):
    NAME = "Fixturing_AddLoad"
    MENU = "Add process load..."
    TIP = ("Place a process load (clamping or machining force) on the face picked in the 3-D "
           "view; Loads mode holds gravity plus each load")

    def Activated(self):  # noqa: N802
        doc = _doc()
        picks = selection.picked_faces(doc)
        if len(picks) != 1:
            runner.tell("Fixturing", "Pick one face." if picks else "No face selected.",
                        "Select the one face the load acts on in the 3-D view first.", warning=True)
            return
        face, point = picks[0]
        from ..cad import loadobjects

        try:
            shape = loadobjects.face_of(doc, face)[3]
        except Exception as exc:  # noqa: BLE001 - shown in words
            runner.show_error(exc, action="add the load", doc=doc)
            return
        if point is not None and loadobjects.off_face(shape, point) > loadobjects.on_face_tolerance(shape):
            point = None  # a selection made without a pick (tree, macro): the face's centre
        dialog = dialogs.LoadDialog(face)
        if not runner.exec_dialog(dialog):
            return
        values = dialog.values()
        kwargs = {"point": list(point) if point is not None else None, "label": values["label"]}
        direction = values["direction"]
        if not _call("add the load", "add_load", doc, face, values["magnitude"],
                     list(direction) if direction is not None else None, **kwargs):
            return
        from . import viewproviders

        viewproviders.attach_loads(doc)
        runner.status(f"load of {values['magnitude']:g} N placed on {face}")


class AnimateFallCommand(_Command):
    NAME = "Fixturing_AnimateFall"
    MENU = "Show fall-down motion"
    TIP = "Animate how the parts would fall (the document is not changed)"

    def Activated(self):  # noqa: N802
        doc = _doc()
        if animation.play(doc) is None:
            runner.status("no fall-down motion to show")

    def IsActive(self):  # noqa: N802
        doc = _doc()
        return doc is not None and bool(animation.arrows(doc))


class ClearResultsCommand(_Command):
    NAME = "Fixturing_ClearResults"
    MENU = "Clear results"
    TIP = "Remove the fixture, pins and fall-down arrows from the document"

    def Activated(self):  # noqa: N802
        doc = _doc()
        animation.stop(doc)
        if not _call("clear the results", "clear_results", doc):
            return
        panel = taskpanel.current()
        if panel is not None and panel.doc_name == doc.Name:
            panel.table.setRowCount(0)
            panel.legend.set_range(None)
            panel.after.setText("")
        runner.status("results cleared")

    def IsActive(self):  # noqa: N802
        return _idle_doc() and _has_results(_doc())


class ExportReportCommand(_Command):
    NAME = "Fixturing_ExportReport"
    MENU = "Export report..."
    TIP = "Write an HTML report, and the results as JSON next to it"

    def Activated(self):  # noqa: N802
        doc = _doc()
        path = dialogs.save_file_name("Export fixturing report", dialogs.default_report_path(doc),
                                      "HTML report (*.html *.htm)")
        if not path:
            return
        if not os.path.splitext(path)[1]:
            path += ".html"
        from PySide import QtCore, QtGui

        QtGui.QApplication.setOverrideCursor(QtGui.QCursor(QtCore.Qt.WaitCursor))
        try:
            runner.do_command("import fixturing.actions as fa")
            runner.do_command(f"fa.export_report(App.getDocument({doc.Name!r}), {path!r})")
        except Exception as exc:  # noqa: BLE001 - shown in words
            QtGui.QApplication.restoreOverrideCursor()
            runner.show_error(exc, action="write the report")
            return
        QtGui.QApplication.restoreOverrideCursor()
        json_path = os.path.splitext(path)[0] + ".json"
        runner.status(f"report written to {path} (results: {os.path.basename(json_path)})")


class PreferencesCommand(_Command):
    NAME = "Fixturing_Preferences"
    MENU = "Preferences..."
    TIP = "Default tolerance, density, mode, clearance, tip radius and friction"

    def Activated(self):  # noqa: N802
        Gui.showPreferences("Fixturing", 0)

    def IsActive(self):  # noqa: N802
        return True


_CLASSES = (AnalyzeCommand, SynthesizeCommand, MarkFixedCommand, MarkMovableCommand,
            SetDensityCommand, SetFrictionCommand, ForbidFacesCommand, AddLoadCommand, AnimateFallCommand,
            ClearResultsCommand,
            ExportReportCommand, PreferencesCommand)

#: Every command name, in menu order.
COMMANDS = [cls.NAME for cls in _CLASSES]
#: The toolbar ("Separator" entries split it).
TOOLBAR = ["Fixturing_Analyze", "Fixturing_Synthesize", "Separator",
           "Fixturing_MarkFixed", "Fixturing_MarkMovable", "Fixturing_SetDensity",
           "Fixturing_SetFriction", "Fixturing_ForbidFaces", "Fixturing_AddLoad", "Separator",
           "Fixturing_AnimateFall", "Fixturing_ClearResults", "Fixturing_ExportReport"]
#: The "Fixturing" menu.
MENU = TOOLBAR + ["Separator", "Fixturing_Preferences"]
#: Right-click menu of the tree and the 3-D view.
CONTEXT = ["Fixturing_MarkFixed", "Fixturing_MarkMovable", "Fixturing_SetDensity",
           "Fixturing_SetFriction", "Fixturing_ForbidFaces"]


def register() -> None:
    """Register the commands (done once, on import) and the preferences page."""
    for cls in _CLASSES:
        Gui.addCommand(cls.NAME, cls())


def register_preferences() -> None:
    """Add the preferences page and the icon path (once per FreeCAD run)."""
    global _prefs_done
    if _prefs_done:
        return
    _prefs_done = True
    hooks.install()
    Gui.addIconPath(paths.ICON_DIR)
    Gui.addPreferencePage(dialogs.FixturingPreferencePage, "Fixturing")


_prefs_done = False
register()
