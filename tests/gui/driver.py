# SPDX-License-Identifier: LGPL-2.1-or-later
"""Script run inside the real FreeCAD GUI by ``test_workbench_gui.py``.

Started as ``freecad driver.py``: FreeCAD executes it once its main window
is up.  It drives the Fixturing workbench the way a user would -- every
command through ``Gui.runCommand``, modal dialogs answered by an
"autopilot" timer that fills in and accepts the dialog that is open --
and writes what it saw to the JSON file named by ``FIXTURING_GUI_OUT``.
It ends FreeCAD with ``os._exit``; it never raises (failures are recorded).

Environment:

``FIXTURING_GUI_OUT``   the JSON file to write
``FIXTURING_GUI_TMP``   a directory for screenshots and reports
``FIXTURING_GUI_PATH``  directories to put first on ``sys.path``
                        (FreeCAD clears PYTHONPATH at start-up)
``FIXTURING_EXAMPLE``   the document to open
"""

import os
import sys

# The helpers next to this file (script_steps.py); its folder is on the path only for that import.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import script_steps as shared  # noqa: E402
del sys.path[0]

shared.put_first_on_path("FIXTURING_GUI_PATH")

import contextlib  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402

import FreeCAD as App  # noqa: E402
import FreeCADGui as Gui  # noqa: E402
from PySide import QtCore, QtGui  # noqa: E402

OUT = os.environ["FIXTURING_GUI_OUT"]
TMP = os.environ["FIXTURING_GUI_TMP"]
EXAMPLE = os.environ["FIXTURING_EXAMPLE"]

R = {"checks": {}, "failures": {}, "dialogs": [], "unexpected_dialogs": [], "macro": [],
     "info": {}, "timings": {}}
RECORD = shared.Recorder(OUT, R)
step, wait = RECORD.step, shared.wait


# --------------------------------------------------------------------------- autopilot


class Autopilot:
    """Answers modal dialogs: the next queued handler gets the dialog."""

    def __init__(self):
        self.queue = []
        self.timer = QtCore.QTimer()
        self.timer.setInterval(40)
        self.timer.timeout.connect(self.poll)
        self.timer.start()

    def expect(self, kind, handler=None):
        self.queue.append((kind, handler))

    def pending(self):
        return len(self.queue)

    @staticmethod
    def describe(widget):
        info = {"class": type(widget).__name__, "title": widget.windowTitle(),
                "name": widget.objectName()}
        if isinstance(widget, QtGui.QMessageBox):
            info["text"] = widget.text()
            info["informative"] = widget.informativeText()
            info["details"] = bool(widget.detailedText())
        return info

    def poll(self):
        widget = QtGui.QApplication.activeModalWidget()
        if widget is None or not widget.isVisible():
            return
        is_progress = isinstance(widget, QtGui.QProgressDialog)
        if is_progress and not (self.queue and self.queue[0][0] == "progress"):
            return
        info = self.describe(widget)
        if not self.queue:
            R["unexpected_dialogs"].append(info)
            widget.reject() if hasattr(widget, "reject") else widget.close()
            return
        kind, handler = self.queue.pop(0)
        info["expected"] = kind
        R["dialogs"].append(info)
        try:
            if handler is not None:
                handler(widget)
            elif isinstance(widget, QtGui.QMessageBox):
                (widget.defaultButton() or widget.buttons()[0]).click()
            else:
                widget.accept()
        except Exception:  # noqa: BLE001
            info["handler_error"] = traceback.format_exc().replace("Traceback", "TB")
            widget.reject() if hasattr(widget, "reject") else widget.close()


PILOT = Autopilot()


def last_dialog():
    return R["dialogs"][-1] if R["dialogs"] else {}


# --------------------------------------------------------------------------- helpers


@contextlib.contextmanager
def opened_copy(path, doc, settle):
    """Open the saved file ``path`` for a step; close it afterwards and make ``doc`` active again."""
    copy = App.openDocument(path)
    wait(settle)
    try:
        yield copy
    finally:
        App.closeDocument(copy.Name)
        App.setActiveDocument(doc.Name)
        Gui.setActiveDocument(doc.Name)


def view_proxies(grp, pins):
    """Class names of the view providers of a result group and its pins."""
    return sorted({type(p.ViewObject.Proxy).__name__ for p in pins} | {type(grp.ViewObject.Proxy).__name__})


def doc_state(doc):
    return {"objects": sorted(o.Name for o in doc.Objects), "undo": len(doc.UndoNames),
            "placements": {o.Name: str(o.Placement) for o in doc.Objects if hasattr(o, "Placement")}}


def select(doc, name, sub=""):
    Gui.Selection.clearSelection()
    if sub:
        Gui.Selection.addSelection(doc.Name, name, sub)
    else:
        Gui.Selection.addSelection(doc.Name, name)


def image_stats(path):
    img = QtGui.QImage(path)
    w, h = img.width(), img.height()
    n = nonwhite = 0
    s = s2 = 0.0
    colours = set()
    reddish = bluish = 0
    for y in range(0, h, 4):
        for x in range(0, w, 4):
            c = QtGui.QColor(img.pixel(x, y))
            r, g, b = c.red(), c.green(), c.blue()
            v = (r + g + b) / 3.0
            n += 1
            s += v
            s2 += v * v
            if min(r, g, b) < 235:
                nonwhite += 1
            if r > 150 and g < 110 and b < 110:
                reddish += 1
            if b > 150 and r < 110:
                bluish += 1
            colours.add((r // 16, g // 16, b // 16))
    mean = s / max(n, 1)
    return {"width": w, "height": h, "nonwhite": nonwhite / max(n, 1),
            "variance": s2 / max(n, 1) - mean * mean, "colours": len(colours),
            "reddish": reddish / max(n, 1), "bluish": bluish / max(n, 1)}


def report_view_text():
    mw = Gui.getMainWindow()
    view = mw.findChild(QtGui.QTextEdit, "Report view")
    return view.toPlainText() if view is not None else ""


# --------------------------------------------------------------------------- the steps

R["info"]["user_app_data"] = App.getUserAppDataDir()
R["info"]["version"] = App.Version()[:3]
App.ParamGet("User parameter:BaseApp/Preferences/Dialog").SetBool("DontUseNativeDialog", True)
STATE = {}


@step("workbench")
def _():
    names = Gui.listWorkbenches()
    assert "FixturingWorkbench" in names, sorted(names)
    Gui.activateWorkbench("FixturingWorkbench")
    wait(0.3)
    import fixturing.gui.commands as commands
    from fixturing.gui import runner

    original = runner.do_command

    def recording(line):
        R["macro"].append(line)
        original(line)

    runner.do_command = recording
    mw = Gui.getMainWindow()
    toolbars = [t.objectName() for t in mw.findChildren(QtGui.QToolBar)]
    menus = [a.text() for a in mw.menuBar().actions()]
    registered = set(Gui.listCommands())
    import highspy  # noqa: F401 - the venv's packages are visible
    import shapely

    return {"active": Gui.activeWorkbench().__class__.__name__, "commands": commands.COMMANDS,
            "missing": [c for c in commands.COMMANDS if c not in registered],
            "toolbar": "Fixturing" in toolbars, "menu": [m for m in menus if "Fixturing" in m],
            "shapely": shapely.__version__,
            "icons": {c: os.path.isfile(commands.paths.icon(c)) for c in commands.COMMANDS}}


@step("open")
def _():
    doc = App.openDocument(EXAMPLE)
    wait(0.3)
    STATE["doc"] = doc
    return {"name": doc.Name, "hidden": [o.Name for o in doc.Objects if not o.Visibility]}


@step("error_message")
def _():
    # Bad input: with the floor no longer fixed, nothing holds the parts and
    # the analysis refuses to run.  The document must stay as it was.
    doc = STATE["doc"]
    doc.Floor.Fixed = False
    doc.recompute()
    doc.clearUndos() if hasattr(doc, "clearUndos") else None
    before = doc_state(doc)
    def close(box):
        box.grab().save(os.path.join(TMP, "dialog_error.png"))
        (box.defaultButton() or box.buttons()[0]).click()

    PILOT.expect("error", close)
    Gui.runCommand("Fixturing_Analyze")
    wait(0.2)
    after = doc_state(doc)
    doc.Floor.Fixed = True
    doc.recompute()
    doc.clearUndos() if hasattr(doc, "clearUndos") else None
    return {"dialog": last_dialog(), "unchanged": before == after, "pending": PILOT.pending()}


@step("show_parts")
def _():
    doc = STATE["doc"]
    for obj in doc.Objects:
        obj.ViewObject.Visibility = True
    doc.recompute()
    if hasattr(doc, "clearUndos"):
        doc.clearUndos()
    Gui.SendMsgToActiveView("ViewFit")
    return [o.Name for o in doc.Objects if o.Visibility]


@step("mark_fixed")
def _():
    doc = STATE["doc"]
    select(doc, "Table")
    Gui.runCommand("Fixturing_MarkFixed")
    fixed = bool(getattr(doc.Table, "Fixed", False))
    undo_name = doc.UndoNames[0] if doc.UndoNames else ""
    doc.undo()
    after_undo = "Fixed" in doc.Table.PropertiesList and bool(doc.Table.Fixed)
    select(doc, "StandingBox")
    Gui.runCommand("Fixturing_MarkMovable")
    movable = "Fixed" in doc.StandingBox.PropertiesList and not doc.StandingBox.Fixed
    return {"fixed": fixed, "undo_name": undo_name, "fixed_after_undo": after_undo,
            "movable": movable, "floor_fixed": bool(doc.Floor.Fixed)}


@step("set_density")
def _():
    doc = STATE["doc"]

    def density(dialog):
        dialog.grab().save(os.path.join(TMP, "dialog_density.png"))
        dialog.findChild(QtGui.QRadioButton, "fixturing_use_density").setChecked(True)
        dialog.findChild(QtGui.QDoubleSpinBox, "fixturing_density").setValue(2700.0)
        dialog.accept()

    def mass(dialog):
        dialog.findChild(QtGui.QRadioButton, "fixturing_use_mass").setChecked(True)
        dialog.findChild(QtGui.QDoubleSpinBox, "fixturing_mass").setValue(0.7)
        dialog.accept()

    select(doc, "LeaningBox")
    PILOT.expect("density", density)
    Gui.runCommand("Fixturing_SetDensity")
    select(doc, "StandingBox")
    PILOT.expect("mass", mass)
    Gui.runCommand("Fixturing_SetDensity")
    return {"density": float(getattr(doc.LeaningBox, "Density", 0)),
            "mass": float(getattr(doc.StandingBox, "Mass", 0)),
            "types": [doc.LeaningBox.getTypeIdOfProperty("Density"),
                      doc.StandingBox.getTypeIdOfProperty("Mass")],
            "pending": PILOT.pending(), "undo": list(doc.UndoNames[:2])}


@step("set_friction")
def _():
    doc = STATE["doc"]

    def friction(dialog):
        dialog.grab().save(os.path.join(TMP, "dialog_friction.png"))
        dialog.findChild(QtGui.QDoubleSpinBox, "fixturing_friction").setValue(0.45)
        dialog.accept()

    select(doc, "LeaningBox")
    undo_before = len(doc.UndoNames)
    PILOT.expect("friction", friction)
    Gui.runCommand("Fixturing_SetFriction")
    value = float(getattr(doc.LeaningBox, "Friction", -1.0))
    group = doc.LeaningBox.getGroupOfProperty("Friction") if "Friction" in doc.LeaningBox.PropertiesList else ""
    steps = len(doc.UndoNames) - undo_before
    undo_name = doc.UndoNames[0] if doc.UndoNames else ""
    doc.undo()  # the later steps run on the document as it was
    return {"friction": value, "group": group, "steps": steps, "undo_name": undo_name,
            "after_undo": "Friction" in doc.LeaningBox.PropertiesList, "pending": PILOT.pending()}


@step("add_load")
def _():
    doc = STATE["doc"]
    from fixturing.cad import loadobjects

    seen = {}

    def load(dialog):
        dialog.grab().save(os.path.join(TMP, "dialog_load.png"))
        dialog.findChild(QtGui.QDoubleSpinBox, "fixturing_load_magnitude").setValue(15.0)
        combo = dialog.findChild(QtGui.QComboBox, "fixturing_load_direction")
        combo.setCurrentIndex(combo.findData("-x"))
        seen["name"] = dialog.objectName()
        dialog.accept()

    select(doc, "StandingBox", "Face2")
    undo_before = len(doc.UndoNames)
    PILOT.expect("load", load)
    Gui.runCommand("Fixturing_AddLoad")
    obs = loadobjects.load_objects(doc)
    info = {"count": len(obs), "dialog": seen.get("name"), "steps": len(doc.UndoNames) - undo_before,
            "undo_name": doc.UndoNames[0] if doc.UndoNames else "", "pending": PILOT.pending()}
    if obs:
        ob = obs[0]
        box = doc.StandingBox.Shape.Faces[1]
        info.update({"part": ob.PartName, "face": ob.Face, "magnitude": float(ob.Magnitude.getValueAs("N")),
                     "direction": [ob.Direction.x, ob.Direction.y, ob.Direction.z],
                     "on_face": box.distToShape(__import__("Part").Vertex(ob.Point))[0],
                     "view_proxy": type(ob.ViewObject.Proxy).__name__,
                     "colour": [round(c, 2) for c in ob.ViewObject.ShapeColor[:3]]})
    doc.undo()  # the later steps run on the document as it was
    info["after_undo"] = len(loadobjects.load_objects(doc))
    return info


@step("analyze")
def _():
    doc = STATE["doc"]
    from fixturing.gui import animation, viewproviders

    Gui.Selection.clearSelection()
    before = doc_state(doc)
    PILOT.expect("verdict")
    Gui.runCommand("Fixturing_Analyze")
    grp = doc.getObject("Fixture")
    arrows = viewproviders.arrows_of(grp) if grp is not None else []
    colours = [tuple(round(c, 2) for c in a.ViewObject.ShapeColor[:3]) for a in arrows]
    arrow_sizes = [(a.Label, round(a.ArrowLength.Value, 2), round(a.ArrowRadius.Value, 2)) for a in arrows]
    playing = animation.playing(doc)
    # The animation moves Coin nodes only: nothing in the document changes.
    state = doc_state(doc)
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    wait(0.6)
    during = doc_state(doc)
    # Hold the animation at its largest displacement for the picture: on a
    # busy machine the timer may otherwise leave the moving copies on top of
    # the parts (phase 0) at the moment the frame is taken.
    anim = animation._playing.get(doc.Name)
    if anim is not None:
        anim.timer.stop()
        for ghost in anim.ghosts:
            ghost.pose(1.0)
    frame = os.path.join(TMP, "analysis_motion.png")
    Gui.ActiveDocument.ActiveView.saveImage(frame, 1000, 800, "White")
    animation.stop(doc)
    after_anim = doc_state(doc)
    stopped = not animation.playing(doc)
    wait(0.1)
    shot = os.path.join(TMP, "analysis.png")
    Gui.ActiveDocument.ActiveView.saveImage(shot, 1000, 800, "White")
    undo_names = list(doc.UndoNames)
    doc.undo()
    after_undo = doc_state(doc)
    doc.redo()
    return {"dialog": last_dialog(), "group": grp is not None, "arrows": len(arrows),
            "arrow_colours": colours, "arrow_sizes": arrow_sizes, "playing": playing,
            "animation_unchanged": state == during == after_anim, "stopped": stopped,
            "frame": frame, "frame_stats": image_stats(frame), "undo_names": undo_names[:1],
            "undo_restores": after_undo == before, "shot": shot, "stats": image_stats(shot),
            "redo_back": doc.getObject("Fixture") is not None}


@step("forbid_command")
def _():
    doc = STATE["doc"]
    from fixturing.gui import actions

    select(doc, "LeaningBox", "Face2")
    Gui.runCommand("Fixturing_ForbidFaces")
    stored = actions.forbidden_faces(doc)
    doc.undo()
    undone = actions.forbidden_faces(doc)
    doc.redo()
    return {"stored": stored, "undone": undone, "redone": actions.forbidden_faces(doc)}


@step("synthesize")
def _():
    doc = STATE["doc"]
    from fixturing.gui import colors, taskpanel, viewproviders

    Gui.Selection.clearSelection()
    Gui.runCommand("Fixturing_Synthesize")
    wait(0.3)
    panel = taskpanel.current()
    assert panel is not None, "no task panel"
    STATE["panel"] = panel
    listed = panel.forbidden_entries()
    select(doc, "StandingBox", "Face6")
    Gui.runCommand("Fixturing_ForbidFaces")  # goes to the open panel's list
    added = panel.forbidden_entries()
    from fixturing.gui.dialogs import set_mode

    set_mode(panel.mode, "robust")
    before = doc_state(doc)
    t0 = time.monotonic()
    panel.run_button.click()
    seconds = time.monotonic() - t0
    grp = doc.getObject("Fixture")
    pins = viewproviders.fixels_of(grp) if grp is not None else []
    forces = [viewproviders.pin_force(p) for p in pins]
    got = [tuple(round(c, 3) for c in p.ViewObject.ShapeColor[:3]) for p in pins]
    want = [tuple(round(c, 3) for c in col) for col in colors.force_colors(forces)]
    grey = tuple(round(c, 3) for c in colors.LOCATOR_GREY)
    rows = panel.table.rowCount()
    panel.select_row(0)
    wait(0.1)
    selected = [o.Name for o in Gui.Selection.getSelection()]
    first_pin = panel.table.item(0, 0).text() if rows else ""
    # ...and the other way round: a pin picked in the 3-D view selects its row.
    if len(pins) > 1:
        select(doc, pins[1].Name)
        wait(0.1)
    rows_from_view = panel.selected_pins()
    expected_rows = [pins[1].Name] if len(pins) > 1 else []
    return {"seconds": round(seconds, 2), "listed": listed, "after_forbid": added,
            "group": grp is not None, "pins": len(pins), "forces": forces,
            "colours_match": got == want, "grey_pins": sum(1 for c in got if c == grey),
            "coloured_pins": sum(1 for c in got if c != grey),
            "rows": rows, "selected": selected, "first_pin": first_pin,
            "rows_from_view": rows_from_view, "expected_rows": expected_rows,
            "before_text": panel.before.text(), "after_text": panel.after.text(),
            "legend": panel.legend.range, "changed": before != doc_state(doc),
            "stored_forbidden": list(doc.getObject("FixturingSettings").Forbidden)
            if doc.getObject("FixturingSettings") else None,
            "undo_names": list(doc.UndoNames[:1]), "status": panel.status.text()}


@step("screenshot")
def _():
    doc = STATE["doc"]
    mw = Gui.getMainWindow()
    mw.resize(1280, 960)
    dock = mw.findChild(QtGui.QDockWidget, "Combo View")
    if dock is not None:
        mw.resizeDocks([dock], [440], QtCore.Qt.Horizontal)
    wait(0.5)
    view = Gui.ActiveDocument.ActiveView
    view.viewIsometric()
    # Frame the parts that move and their pins (the floor is much larger).
    Gui.Selection.clearSelection()
    for name in ("Table", "StandingBox", "LeaningBox", "Fixture"):
        Gui.Selection.addSelection(doc.Name, name)
    Gui.SendMsgToActiveView("ViewSelection")
    Gui.Selection.clearSelection()
    wait(0.3)
    shot = os.path.join(TMP, "fixture.png")
    view.saveImage(shot, 1000, 800, "White")
    # The whole window, for people: grab it and paint the 3-D view into it
    # (a grab of the window leaves the OpenGL area empty under Xvfb).
    mdi = mw.findChild(QtGui.QMdiArea)
    subs = [w for w in (mdi.subWindowList() if mdi is not None else [])
            if w.isVisible() and doc.Label in w.windowTitle()]
    sub = subs[0] if subs else None
    window = os.path.join(TMP, "window.png")
    pix = mw.grab()
    if sub is not None and sub.widget() is not None:
        area = sub.widget()
        pos = area.mapTo(mw, QtCore.QPoint(0, 0))
        inner = os.path.join(TMP, "window_3d.png")
        view.saveImage(inner, area.width(), area.height(), "Current")
        painter = QtGui.QPainter(pix)
        painter.drawImage(pos, QtGui.QImage(inner))
        painter.end()
    pix.save(window)
    return {"shot": shot, "stats": image_stats(shot), "window": window,
            "window_stats": image_stats(window), "objects": len(doc.Objects)}


@step("undo_fixture")
def _():
    doc = STATE["doc"]
    from fixturing.gui import viewproviders

    grp = doc.getObject("Fixture")
    pins = [p.Name for p in viewproviders.fixels_of(grp)]
    name = doc.UndoNames[0]
    doc.undo()
    gone = [n for n in pins if doc.getObject(n) is None]
    group_after = doc.getObject("Fixture")
    kind_after = getattr(group_after, "Mode", None)
    doc.redo()
    back = doc.getObject("Fixture") is not None and len(viewproviders.fixels_of(doc.Fixture)) == len(pins)
    return {"undo_name": name, "pins": len(pins), "gone": len(gone),
            "previous_result_mode": kind_after, "redo_back": back}


@step("reopen")
def _():
    doc = STATE["doc"]
    from fixturing.gui import viewproviders

    path = os.path.join(TMP, "saved_with_fixture.FCStd")
    doc.saveCopy(path)
    pins = viewproviders.fixels_of(doc.Fixture)
    colours = {p.Name: tuple(p.ViewObject.ShapeColor[:3]) for p in pins}
    with opened_copy(path, doc, 0.3) as copy:
        grp = copy.getObject("Fixture")
        copied = viewproviders.fixels_of(grp)
        # Colours are saved as 8-bit RGB: compare to within one step.
        same = all(max(abs(a - b) for a, b in zip(p.ViewObject.ShapeColor[:3], colours[p.Name]))
                   <= 1.0 / 255 + 1e-6 for p in copied)
        icon = grp.ViewObject.Proxy.getIcon()
        settings = copy.getObject("FixturingSettings")
        return {"pins": len(copied), "same_colours": same, "proxies": view_proxies(grp, copied),
                "icon": os.path.isfile(icon),
                "forbidden": list(settings.Forbidden) if settings is not None else None,
                "settings_in_tree": bool(settings.ViewObject.ShowInTree) if settings is not None else None}


@step("cli_saved_colours")
def _():
    """A fixture saved by the command line (no view data) opened in the GUI."""
    doc = STATE["doc"]
    from fixturing.gui import colors, viewproviders

    path = os.environ.get("FIXTURING_CLI_SAVED", "")
    if not path or not os.path.isfile(path):
        raise RuntimeError(f"no command-line result to open: {path!r}")
    with opened_copy(path, doc, 0.5) as copy:
        grp = [o for o in copy.Objects if getattr(o, "Role", "") == "FixturingResult"][0]
        pins = viewproviders.fixels_of(grp)
        expected = colors.force_colors([viewproviders.pin_force(p) for p in pins])
        got = [tuple(p.ViewObject.ShapeColor[:3]) for p in pins]
        off = max((max(abs(a - b) for a, b in zip(g, e)) for g, e in zip(got, expected)), default=1.0)
        return {"pins": len(pins), "colour_error": off, "proxies": view_proxies(grp, pins),
                "distinct_colours": len({tuple(round(c, 3) for c in g) for g in got}),
                "forces": [viewproviders.pin_force(p) for p in pins]}


@step("export_report")
def _():
    doc = STATE["doc"]
    target = os.path.join(TMP, "report", "table_report.html")
    os.makedirs(os.path.dirname(target), exist_ok=True)

    def choose(dialog):
        dialog.selectFile(target)
        dialog.accept()

    PILOT.expect("file", choose)
    Gui.runCommand("Fixturing_ExportReport")
    json_path = os.path.splitext(target)[0] + ".json"
    data = json.load(open(json_path, encoding="utf-8")) if os.path.isfile(json_path) else None
    text = open(target, encoding="utf-8").read() if os.path.isfile(target) else ""
    return {"html": os.path.isfile(target), "json": data is not None,
            "html_size": os.path.getsize(target) if os.path.isfile(target) else 0,
            "images": text.count("data:image/png;base64,"),
            "has_3d_view": "FreeCAD 3-D view" in text,
            "json_keys": sorted(data)[:20] if isinstance(data, dict) else None,
            "pending": PILOT.pending()}


@step("preferences")
def _():
    from fixturing.cad import preferences

    def fill(dialog):
        page = dialog.findChild(QtGui.QWidget, "fixturing_preferences")
        assert page is not None, "preferences page not found"
        dialog.grab().save(os.path.join(TMP, "dialog_preferences.png"))
        page.findChild(QtGui.QDoubleSpinBox, "fixturing_pref_density").setValue(1234.0)
        page.findChild(QtGui.QDoubleSpinBox, "fixturing_pref_tip_radius").setValue(0.5)
        dialog.accept()

    old = preferences.load()
    PILOT.expect("preferences", fill)
    Gui.runCommand("Fixturing_Preferences")
    new = preferences.load()
    preferences.save(old)
    return {"density": new["density"], "tip_radius": new["tip_radius"], "pending": PILOT.pending(),
            "dialog": last_dialog()}


@step("cancel")
def _():
    doc = STATE["doc"]
    panel = STATE["panel"]
    from fixturing.gui import runner, workflow

    release = {"go": False}
    real = workflow.api.fixture_path

    def slow(*args, **kwargs):
        end = time.monotonic() + 20
        while not release["go"] and time.monotonic() < end:
            time.sleep(0.02)
        return real(*args, **kwargs)

    def cancel(dialog):
        wait(0.3)
        dialog.cancel()

    api_module = workflow.api
    api_module.fixture_path = slow
    before = doc_state(doc)
    try:
        PILOT.expect("progress", cancel)
        t0 = time.monotonic()
        result = panel.run()
        seconds = time.monotonic() - t0
    finally:
        api_module.fixture_path = real
        release["go"] = True
    after = doc_state(doc)
    busy_right_after = runner.busy()
    deadline = time.monotonic() + 20
    while runner.busy() and time.monotonic() < deadline:
        wait(0.05)
    wait(0.2)
    return {"result": result is None, "unchanged": before == doc_state(doc) == after,
            "seconds": round(seconds, 2), "dialog": last_dialog(), "busy_after_cancel": busy_right_after,
            "idle_later": not runner.busy(), "status": panel.status.text()}


@step("clear_results")
def _():
    doc = STATE["doc"]
    n_before = len(doc.Objects)
    Gui.runCommand("Fixturing_ClearResults")
    cleared = doc.getObject("Fixture") is None
    n_after = len(doc.Objects)
    doc.undo()
    restored = doc.getObject("Fixture") is not None and len(doc.Objects) == n_before
    return {"cleared": cleared, "removed": n_before - n_after, "undo_restores": restored}


@step("close_panel")
def _():
    from fixturing.gui import taskpanel

    panel = STATE["panel"]
    panel.reject()
    wait(0.2)
    return {"closed": taskpanel.current() is None and not Gui.Control.activeDialog()}


@step("stale_panel")
def _():
    """A panel closed behind its back (not by its buttons) is dropped, not used after deletion."""
    from fixturing.gui import taskpanel

    doc = STATE["doc"]
    recorded = len(R["macro"])  # this step's commands are not part of the recorded session
    panel = taskpanel.open_panel(doc)
    opened = panel is not None
    wait(0.2)
    # FreeCAD's combo view is about 264 px wide by default: the panel must fit without clipping.
    widest = max(w.minimumSizeHint().width() for w in panel.form) if opened else 0
    Gui.Control.closeDialog()  # as another task or closing the document would
    wait(0.3)
    before = report_view_text()
    select(doc, "LeaningBox", "Face2")
    Gui.runCommand("Fixturing_ForbidFaces")
    Gui.runCommand("Fixturing_ClearResults")
    wait(0.3)
    new = report_view_text()[len(before):]
    del R["macro"][recorded:]
    return {"opened": opened, "widest": widest, "dropped": taskpanel.current() is None,
            "deleted_error": "already deleted" in new, "report": new[-2000:]}


@step("report_view")
def _():
    text = report_view_text()
    return {"traceback": "Traceback" in text, "text": text[-4000:]}


RECORD.finish(cleanup=lambda: App.closeDocument(STATE["doc"].Name))
