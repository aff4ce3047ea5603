"""The workbench in the real FreeCAD GUI (one FreeCAD run, see conftest.py).

Each test checks one step of ``driver.py``: commands run through
``Gui.runCommand``, dialogs answered by the driver's autopilot, the task
panel's Run button clicked, the 3-D view rendered to PNG files.
"""

from __future__ import annotations

import os
import re

import pytest

ALL_COMMANDS = [
    "Fixturing_Analyze", "Fixturing_Synthesize", "Fixturing_MarkFixed", "Fixturing_MarkMovable",
    "Fixturing_SetDensity", "Fixturing_SetFriction", "Fixturing_ForbidFaces", "Fixturing_AddLoad",
    "Fixturing_AnimateFall",
    "Fixturing_ClearResults", "Fixturing_ExportReport", "Fixturing_Preferences",
]


def test_freecad_ran_to_the_end(gui_run):
    results, output, _ = gui_run
    assert results.get("done"), f"driver did not finish (exit {results.get('exit')}):\n{output[-3000:]}"
    assert results["exit"] == 0
    # How long it took is not asserted (a shared machine may be slow); the
    # run is bounded by the harness' timeout (conftest.TIMEOUT_S).


def test_no_traceback_in_output(gui_run, step):
    results, output, _ = gui_run
    assert "Traceback" not in output, output[output.find("Traceback") - 200:][:3000]
    report = step("report_view")
    assert not report["traceback"], report["text"]


def test_no_unexpected_dialogs(gui_run):
    results, _, _ = gui_run
    assert results.get("unexpected_dialogs") == []
    handled = [d for d in results.get("dialogs", []) if "handler_error" in d]
    assert handled == []


def test_workbench_activates_with_commands(step):
    wb = step("workbench")
    assert wb["active"] == "FixturingWorkbench"
    assert wb["commands"] == ALL_COMMANDS
    assert wb["missing"] == []
    assert wb["toolbar"] and wb["menu"] == ["&Fixturing"]
    assert all(wb["icons"].values()), wb["icons"]
    assert wb["shapely"].startswith("2.")


def test_error_shown_in_message_box_and_document_unchanged(step):
    err = step("error_message")
    dialog = err["dialog"]
    assert dialog["class"] == "QMessageBox" and dialog["expected"] == "error"
    assert "table_and_boxes" in dialog["text"] + dialog["informative"]
    assert "nothing is fixed" in dialog["informative"]
    assert not dialog["details"], "a workbench error must not come with a traceback"
    assert err["unchanged"]


def test_mark_fixed_and_movable(step):
    r = step("mark_fixed")
    assert r["fixed"] and r["undo_name"] == "Fixturing: mark fixed"
    assert not r["fixed_after_undo"]
    assert r["movable"] and r["floor_fixed"]


def test_set_friction_dialog_is_one_undo_step(step):
    r = step("set_friction")
    assert r["friction"] == pytest.approx(0.45)
    assert r["group"] == "Fixturing"
    assert r["steps"] == 1 and r["undo_name"] == "Fixturing: set friction"
    assert not r["after_undo"] and r["pending"] == 0


def test_add_load_on_a_picked_face_is_one_undo_step(step):
    r = step("add_load")
    assert r["dialog"] == "fixturing_load_dialog" and r["pending"] == 0
    assert r["count"] == 1 and r["steps"] == 1 and r["undo_name"] == "Fixturing: add load"
    assert r["part"] == "StandingBox" and r["face"] == "Face2"
    assert r["magnitude"] == pytest.approx(15.0)
    assert r["direction"] == pytest.approx([-1.0, 0.0, 0.0])
    assert r["on_face"] < 1e-6
    assert r["view_proxy"] == "ViewProviderLoad"
    assert r["after_undo"] == 0


def test_density_and_mass_dialog(step):
    r = step("set_density")
    assert r["density"] == pytest.approx(2700.0)
    assert r["mass"] == pytest.approx(0.7)
    assert r["types"] == ["App::PropertyFloat", "App::PropertyFloat"]
    assert r["pending"] == 0
    assert r["undo"] == ["Fixturing: set mass", "Fixturing: set density"]


def test_analyze_writes_red_fall_arrows_in_one_undo_step(step):
    r = step("analyze")
    assert r["dialog"]["expected"] == "verdict" and "unstable" in r["dialog"]["text"].lower()
    assert r["group"] and r["arrows"] >= 1
    assert all(c == [0.85, 0.05, 0.05] for c in r["arrow_colours"])
    assert r["undo_names"] == ["Fixturing: analyse stability"]
    assert r["undo_restores"] and r["redo_back"]


def test_fall_animation_leaves_document_alone(step):
    r = step("analyze")
    assert r["playing"], "the analysis of an unstable assembly starts the animation"
    assert r["animation_unchanged"] and r["stopped"]
    # The moving copies are drawn: the frame differs from the still view.
    assert r["frame_stats"]["reddish"] > r["stats"]["reddish"]


def test_forbid_faces_command_stores_in_document(step):
    r = step("forbid_command")
    assert r["stored"] == ["LeaningBox.Face2"]
    assert r["undone"] == [] and r["redone"] == ["LeaningBox.Face2"]


def test_task_panel_synthesises_pins_with_forces(step):
    r = step("synthesize")
    assert r["listed"] == ["LeaningBox.Face2"]
    assert r["after_forbid"] == ["LeaningBox.Face2", "StandingBox.Face6"]
    assert r["stored_forbidden"] == r["after_forbid"]
    assert r["group"] and r["pins"] >= 3 and len(r["forces"]) == r["pins"]
    assert max(r["forces"]) > 0
    assert r["undo_names"] == ["Fixturing: synthesise fixture"]
    assert r["rows"] == r["pins"]
    assert "unstable" in r["before_text"] and "stable" in r["after_text"]


def test_pins_coloured_by_force_with_grey_locators(step):
    r = step("synthesize")
    assert r["colours_match"]
    zero = sum(1 for f in r["forces"] if abs(f) < 1e-9)
    assert r["grey_pins"] == zero
    assert r["coloured_pins"] == r["pins"] - zero
    lo, hi = r["legend"]
    loaded = [f for f in r["forces"] if abs(f) >= 1e-9]
    assert lo == pytest.approx(min(loaded)) and hi == pytest.approx(max(loaded))


def test_table_row_selects_pin_in_3d_view(step):
    r = step("synthesize")
    assert r["first_pin"] and r["selected"] == [r["first_pin"]]
    assert r["rows_from_view"] == r["expected_rows"]


def test_saved_result_reopens_with_view_providers(step):
    r = step("reopen")
    assert r["pins"] > 0 and r["same_colours"]
    assert r["proxies"] == ["ViewProviderFixel", "ViewProviderFixture"]
    assert r["icon"]
    assert r["forbidden"] == ["LeaningBox.Face2", "StandingBox.Face6"]
    assert r["settings_in_tree"] is False


def test_fixture_saved_by_the_command_line_opens_with_coloured_pins(step):
    r = step("cli_saved_colours")
    assert r["pins"] >= 2
    assert r["proxies"] == ["ViewProviderFixel", "ViewProviderFixture"]
    assert r["colour_error"] <= 1.0 / 255 + 1e-6
    if len(set(r["forces"])) > 1:
        assert r["distinct_colours"] > 1


def test_one_undo_removes_the_whole_fixture(step):
    r = step("undo_fixture")
    assert r["undo_name"] == "Fixturing: synthesise fixture"
    assert r["pins"] > 0 and r["gone"] == r["pins"]
    assert r["previous_result_mode"] == "analysis", "undo brings back the previous result"
    assert r["redo_back"]


@pytest.mark.parametrize("name", ["fixture", "analysis"])
def test_rendered_view_is_not_blank(step, name):
    r = step("screenshot" if name == "fixture" else "analyze")
    stats = r["stats"]
    assert os.path.isfile(r["shot"])
    assert (stats["width"], stats["height"]) == (1000, 800)
    assert 0.05 < stats["nonwhite"] < 0.98
    assert stats["variance"] > 200
    assert stats["colours"] >= 5


def test_screenshot_shows_coloured_pins(step):
    r = step("screenshot")
    assert r["stats"]["bluish"] > 0 or r["stats"]["reddish"] > 0
    assert r["window_stats"]["nonwhite"] > 0.3, "the 3-D view is painted into the window picture"


def test_export_report_writes_html_and_json(step):
    r = step("export_report")
    assert r["html"] and r["html_size"] > 1000
    assert r["json"] and "fixels" in r["json_keys"]
    assert r["pending"] == 0
    # The rendered pictures plus FreeCAD's own 3-D view of the fixture.
    assert r["has_3d_view"] and r["images"] >= 2


def test_preferences_page_saves_values(step):
    r = step("preferences")
    assert r["dialog"]["name"].endswith("DlgPreferences")
    assert r["density"] == pytest.approx(1234.0)
    assert r["tip_radius"] == pytest.approx(0.5)


def test_cancel_leaves_document_unchanged(step):
    r = step("cancel")
    assert r["dialog"]["class"] == "QProgressDialog"
    assert r["result"] and r["unchanged"]
    assert r["seconds"] < 5, "Cancel returns without waiting for the solver"
    assert r["idle_later"]


def test_clear_results_is_one_undo_step(step):
    r = step("clear_results")
    assert r["cleared"] and r["removed"] > 1 and r["undo_restores"]


def test_task_panel_closes(step):
    assert step("close_panel")["closed"]


def test_stale_task_panel_is_dropped_when_its_dialog_closes(step):
    r = step("stale_panel")
    assert r["opened"] and r["dropped"] and not r["deleted_error"], r["report"]


def test_task_panel_fits_the_default_combo_view(step):
    # 264 px wide by default, less the task box frames (about 30 px)
    assert step("stale_panel")["widest"] <= 234


def test_recorded_lines_call_actions(gui_run):
    results, _, _ = gui_run
    lines = [ln for ln in results["macro"] if not ln.startswith("import ")]
    calls = [re.match(r"fa\.(\w+)\(App\.getDocument\('table_and_boxes'\)", ln) for ln in lines]
    assert all(calls), lines
    names = [m.group(1) for m in calls]
    assert names == ["set_fixed", "set_fixed", "set_density", "set_density", "set_friction", "add_load",
                     "analyze",
                     "forbid_faces", "fixture", "export_report", "clear_results"]
