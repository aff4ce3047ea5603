"""``fixture --compare-modes``: the report's quality table compares the fixture with the other modes."""

from __future__ import annotations

import json
import re

from test_cli import add_box, cli, save


def test_quality_table_lists_the_fixture_and_the_other_modes(tmp_path):
    """A frictionless box on a floor: gravity needs no fixture; robust and immobilise give
    one.  The robust run's report compares it with immobilise (a verified fixture in form
    closure, every part held: 'yes') and with gravity (no verified fixture: the box stands,
    so the gravity synthesis has nothing to verify)."""
    def build(doc):
        add_box(doc, "Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
        add_box(doc, "Box", (100, 80, 60), (-50, -40, 0))

    doc = save(tmp_path / "box.FCStd", build)
    report, out = tmp_path / "r.html", tmp_path / "r.json"
    r = cli("fixture", doc, "--mode", "robust", "--compare-modes", "--report", report, "--json", out)
    assert r.returncode == 0, r.stderr
    assert "compare: immobilise mode:" in r.stdout
    html = report.read_text(encoding="utf-8")
    table = html[html.index('<table id="quality">'):]
    table = table[:table.index("</table>")]
    rows = re.findall(r"<tr>(.*?)</tr>", table)[1:]
    names = [re.findall(r"<td>(.*?)</td>", row)[0] for row in rows]
    assert names[0] == "this fixture"
    assert {"immobilise mode"} <= set(names) and len(names) == 3
    immob = re.findall(r"<td>(.*?)</td>", rows[names.index("immobilise mode")])
    assert int(immob[1]) >= 6  # a fixture in form closure with the floor needs several fixels
    assert immob[3] == "Box"  # the part in closure
    own = json.loads(out.read_text())
    assert int(re.findall(r"<td>(.*?)</td>", rows[0])[1]) == len(own["fixels"])


def test_layouts_report_lists_the_ranked_layouts(tmp_path):
    """``layouts --report``: one row per ranked layout, as in the JSON; a box on a floor
    has one layout of five points (its open faces) with a positive epsilon."""
    def build(doc):
        add_box(doc, "Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
        add_box(doc, "Box", (100, 80, 60), (-50, -40, 0))

    doc = save(tmp_path / "box.FCStd", build)
    report, out = tmp_path / "lay.html", tmp_path / "lay.json"
    r = cli("layouts", doc, "--part", "Box", "--report", report, "--json", out)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    html = report.read_text(encoding="utf-8")
    table = html[html.index('<table id="layouts">'):]
    rows = re.findall(r"<tr>(.*?)</tr>", table[:table.index("</table>")])[1:]
    assert len(rows) == len(data["layouts"]) >= 1
    cells = re.findall(r"<td>(.*?)</td>", rows[0])
    assert cells[2] == "yes" and float(cells[3]) == float(f"{data['layouts'][0]['epsilon_l1']:.4g}") > 0
    assert cells[4].count("(") == 5
    assert f"{data['nodes_checked']} of {data['tree_nodes']} nodes checked" in html
