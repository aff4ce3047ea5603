"""Friction utilisation in the model and the layouts list, in the real FreeCAD GUI.

``view_driver.py`` runs in its own FreeCAD (started like ``driver.py``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from conftest import HERE, _command, _linked_home, _script_env

TIMEOUT_S = 150


@pytest.fixture(scope="module")
def view_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("view")
    out = tmp / "view.json"
    env = _script_env(_linked_home(tmp), out, tmp)
    cmd = _command(HERE / "view_driver.py", tmp / "freecad.log")
    try:
        proc = subprocess.run(cmd, env=env, cwd=str(tmp), capture_output=True, text=True,
                              timeout=TIMEOUT_S)
        output = proc.stdout + proc.stderr
    except subprocess.TimeoutExpired as exc:
        output = f"timeout: {exc}"
    results = json.loads(out.read_text(encoding="utf-8")) if out.exists() else {}
    assert results.get("done"), output[-3000:]
    return results


def _check(results, name):
    assert name not in results["failures"], results["failures"][name]
    return results["checks"][name]


def test_markers_and_pins_coloured_by_utilisation_with_a_legend(view_run):
    r = _check(view_run, "friction_colours")
    assert r["markers"] >= 3 and r["marker_proxies"] == ["ViewProviderContactMarker"]
    assert r["marker_colour_error"] < 1e-6
    assert r["pins"] >= 1 and r["pin_colour_error"] < 1e-6
    assert r["legend_shown"]
    assert r["columns"] == ["Part", "N", "Use"]
    assert r["uses"] == [f"{u:.2f}" for u in r["pin_utilisation"]]
    assert all(0.0 <= u <= 1.0 + 1e-6 for u in r["pin_utilisation"])
    assert r["fits"] <= 234, "the panel must fit the combo view's default width"
    assert os.path.getsize(r["shot"]) > 5000


def test_layouts_list_steps_through_preview_pins_without_changing_the_document(view_run):
    """A box on a floor: the five faces open to fixels give one layout of five points
    that, with the floor, hold the box (seed 003: seven frictionless contacts, the floor's
    four corners among them)."""
    r = _check(view_run, "layouts")
    assert r["count"] >= 1 and r["shown"]
    assert r["pins"] == 5 and r["largest_gap"] < 1e-6
    assert "pin(s) shown" in r["status"]
    assert r["unchanged"] and r["cleared"]
