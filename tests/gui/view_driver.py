# SPDX-License-Identifier: LGPL-2.1-or-later
"""Script run inside the FreeCAD GUI by ``test_friction_view_gui.py``.

Friction utilisation in the model (contact markers and pins coloured with a
legend), and the task panel's layouts list stepped through with preview
pins.  Same environment variables as ``driver.py`` (``FIXTURING_GUI_OUT``,
``FIXTURING_GUI_TMP``, ``FIXTURING_GUI_PATH``, ``FIXTURING_EXAMPLE``).
"""

import os
import sys

# The helpers next to this file (script_steps.py); its folder is on the path only for that import.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import script_steps as shared  # noqa: E402
del sys.path[0]

shared.put_first_on_path("FIXTURING_GUI_PATH")

import FreeCAD as App  # noqa: E402
import FreeCADGui as Gui  # noqa: E402

OUT = os.environ["FIXTURING_GUI_OUT"]
TMP = os.environ["FIXTURING_GUI_TMP"]
R = {"checks": {}, "failures": {}}
RECORD = shared.Recorder(OUT, R)
step, wait = RECORD.step, shared.wait


def off(got, want):
    return max(abs(float(a) - float(b)) for a, b in zip(got[:3], want[:3]))


STATE = {}


@step("friction_colours")
def _():
    Gui.activateWorkbench("FixturingWorkbench")
    doc = App.openDocument(os.environ["FIXTURING_EXAMPLE"])
    STATE["doc"] = doc
    wait(0.5)
    from fixturing.gui import colors, taskpanel, viewproviders, workflow

    panel = taskpanel.open_panel(doc)
    grp, run = workflow.fixture(doc, {"mode": "gravity", "friction": 0.3, "fixel_friction": 0.3})
    panel.show_result(grp, run)
    wait(0.3)
    markers = viewproviders.markers_of(grp)
    marker_off = max((off(m.ViewObject.ShapeColor, colors.utilisation_color(m.Utilisation))
                      for m in markers), default=1.0)
    by_force = [tuple(p.ViewObject.ShapeColor[:3]) for p in viewproviders.fixels_of(grp)]
    panel.pin_colouring.setCurrentIndex(1)
    pins = viewproviders.fixels_of(grp)
    pin_off = max((off(p.ViewObject.ShapeColor, colors.utilisation_color(p.Utilisation)) for p in pins),
                  default=1.0)
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    wait(0.5)
    shot = os.path.join(TMP, "friction_view.png")
    Gui.ActiveDocument.ActiveView.saveImage(shot, 800, 600, "White")
    panel.result_box.grab().save(os.path.join(TMP, "friction_panel.png"))
    table = panel.table
    heads = [table.horizontalHeaderItem(c).text() for c in range(table.columnCount())
             if not table.isColumnHidden(c)]
    uses = [table.item(r, 4).text() for r in range(table.rowCount())]
    return {"markers": len(markers), "marker_colour_error": marker_off, "pins": len(pins),
            "pin_colour_error": pin_off, "legend_shown": panel.friction_row.isVisible(),
            "changed": by_force != [tuple(p.ViewObject.ShapeColor[:3]) for p in pins],
            "marker_proxies": sorted({type(m.ViewObject.Proxy).__name__ for m in markers}),
            "columns": heads, "uses": uses, "pin_utilisation": [float(p.Utilisation) for p in pins],
            "shot": shot, "fits": max(w.minimumSizeHint().width() for w in panel.form)}


@step("layouts")
def _():
    from fixturing.gui import preview, taskpanel
    import fixturing.actions as fa

    Gui.Control.closeDialog()
    wait(0.2)
    doc = App.newDocument("BoxOnFloor")
    floor = doc.addObject("Part::Box", "Floor")
    floor.Length, floor.Width, floor.Height = 400, 400, 10
    floor.Placement.Base = App.Vector(-200, -200, -10)
    floor.addProperty("App::PropertyBool", "Fixed", "Fixturing", "")
    floor.Fixed = True
    box = doc.addObject("Part::Box", "Box")
    box.Length, box.Width, box.Height = 100, 80, 60
    box.Placement.Base = App.Vector(-50, -40, 0)
    doc.recompute()
    fa.analyze(doc)
    panel = taskpanel.open_panel(doc)
    wait(0.2)
    before = sorted(o.Name for o in doc.Objects)
    undo = list(doc.UndoNames)
    lr = panel.find_layouts()
    shown = preview.shown(doc)
    first = panel.layouts_status.text()
    pins = panel._layout_pins(lr.ranked[0]) if lr is not None and lr.ranked else []
    # every previewed pin touches the box's surface and points into it
    gaps = [box.Shape.distToShape(__import__("Part").Vertex(App.Vector(*p)))[0] for p, _n in pins]
    row = panel.step_layout(1)
    Gui.ActiveDocument.ActiveView.viewIsometric()
    Gui.SendMsgToActiveView("ViewFit")
    wait(0.3)
    shot = os.path.join(TMP, "layouts_view.png")
    Gui.ActiveDocument.ActiveView.saveImage(shot, 800, 600, "White")
    unchanged = sorted(o.Name for o in doc.Objects) == before and list(doc.UndoNames) == undo
    panel.layouts_box.grab().save(os.path.join(TMP, "layouts_panel.png"))
    count = panel.layouts.count()
    panel.reject()  # the Close button
    wait(0.2)
    cleared = not preview.shown(doc)
    App.closeDocument(doc.Name)
    return {"count": count, "shown": shown, "status": first, "row": row,
            "pins": len(pins), "largest_gap": max(gaps, default=1.0), "unchanged": unchanged,
            "cleared": cleared, "shot": shot}


RECORD.finish()
