"""The bundled example's robust fixture with friction (mu = 0.3 between parts and at fixels).

Without friction it needs 18 fixels, most of them locators that only stop a
slide.  With friction the fixture is far smaller and holds all 13 load cases
within the cones.  A fixel left without load under gravity is kept only for
load cases that friction cannot resist, and they are named: on this example
the pin on the leaning box, whose contact with the standing box carries
little normal force, is needed by disturbance moments (and by two slide
cases), never by slide cases alone.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

import fixturing.api as fx  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "resources" / "examples" / "table_and_boxes.FCStd"
MOMENTS = {f"M{a}{s}" for a in "XYZ" for s in "+-"}


def test_robust_fixture_with_friction_has_no_slide_locator():
    run = fx.fixture_path(str(EXAMPLE), mode="robust", friction=0.3, fixel_friction=0.3)
    syn = run.synthesis
    assert syn is not None and syn.ok, syn.message if syn else "no synthesis"
    ver = syn.verification
    assert ver.cases_held == ver.cases_total == 13
    assert 0 < len(syn.fixels) <= 4  # far fewer than the frictionless 18
    for f in syn.fixels:
        assert f.utilisation is not None and f.utilisation <= 1.0 + 1e-6
        if f.force > 0.0:
            assert f.needed_for is None
        else:
            # A locator without load: named cases need it, and not only slides.
            assert f.needed_for and set(f.needed_for) & MOMENTS, f.needed_for
    # The loaded fixels push: their normal forces point into their parts' faces.
    parts = run.analysis.assembly.parts
    for f in syn.fixels:
        face = parts[f.part].face_by_name(f.face)
        assert np.dot(f.normal, face.normal) < 0
