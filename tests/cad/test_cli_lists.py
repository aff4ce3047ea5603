"""Long lists on stdout are cut at a dozen lines and say how many more the outputs hold."""

from __future__ import annotations

import json

import pytest

from test_cli import add_box, cli, save

N = 14  # boxes, more than the 12 lines a list shows


@pytest.fixture(scope="module")
def ledge_doc(tmp_path_factory):
    """Fourteen boxes each hanging over the edge of a fixed floor: each one tips."""
    path = tmp_path_factory.mktemp("lists") / "ledge.FCStd"

    def build(doc):
        add_box(doc, "Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
        for k in range(N):
            # 14 mm long from x = 196: the centre of mass at x = 203 lies 3 mm past the
            # floor's edge at x = 200, so each box tips off it.
            add_box(doc, f"B{k:02d}", (14, 10, 10), (196, -150 + 20 * k, 0))
    return save(path, build)


def test_fixture_lists_are_cut_and_name_the_rest(ledge_doc, tmp_path):
    out = tmp_path / "fx.json"
    r = cli("fixture", ledge_doc, "--mode", "gravity", "--json", out)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    n_fixels = len(data["fixels"])
    assert n_fixels > 12
    lines = r.stdout.splitlines()
    fixel_lines = [ln for ln in lines if ln.startswith("  fixel ")]
    assert len(fixel_lines) == 12
    assert f"  ... and {n_fixels - 12} more fixels (all of them in the JSON, CSV and report)" in lines
    falling = [ln for ln in lines if ln.startswith("  B") and ": " in ln]
    assert len(falling) == 12
    assert f"  ... and {N - 12} more falling parts (all of them in the JSON, CSV and report)" in lines
    quality = [ln for ln in lines if ln.startswith("  quality: B")]
    assert len(quality) == 12
    # The assembly's own quality lines are never cut.
    assert any(ln.startswith("  quality: gravity may tilt") for ln in lines)
