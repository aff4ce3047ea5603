"""The pipeline in core: run_analysis and run_fixture with their options."""

from __future__ import annotations

import pytest

from fixturing.core.errors import InputError
from fixturing.core.model import Assembly
from fixturing.core.pipeline import (
    AnalysisOptions,
    FixtureOptions,
    fixture_needed,
    run_analysis,
    run_fixture,
)
from fixturing.core.polyhedron import box_part, rotation
from fixturing.core.regions import RegionSettings
from fixturing.core.stability import NEUTRAL, UNSTABLE
from fixturing.core.synthesis import SynthesisSettings
from fixturing.core.tolerance import Tolerances


def standing():
    return Assembly([box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True),
                     box_part("Box", (10, 10, 10), (0, 0, 0))])


def sliding():
    """A box on a fixed frictionless ramp tilted by 20 degrees: it slides off."""
    R = rotation((0, 1, 0), 20)
    return Assembly([box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0),
                              fixed=True),
                     box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))])


def test_options_object_is_the_same_as_the_keywords():
    a = run_analysis(standing(), Tolerances(gap=0.01), source="here")
    b = run_analysis(standing(), options=AnalysisOptions(tolerances=Tolerances(gap=0.01), source="here"))
    assert a.verdict == b.verdict == NEUTRAL  # frictionless: it can slide
    assert a.tolerances == b.tolerances and b.source == "here"
    with pytest.raises(InputError, match="nothing is fixed"):
        run_analysis(Assembly([box_part("Box", (10, 10, 10), (0, 0, 0))]), options=AnalysisOptions())


@pytest.mark.parametrize("fewest", [False, True])
def test_gravity_fixture_of_a_standing_assembly_is_not_synthesised(fewest):
    settings = SynthesisSettings(mode="gravity", fewest=fewest)
    out = run_fixture(standing(), FixtureOptions(synthesis=settings))
    assert out.analysis.verdict == NEUTRAL
    assert out.synthesis is None and out.candidates is None
    assert "synthesis" not in out.analysis.timings


def test_fixture_needed_by_mode_verdict_and_fewest():
    res = run_analysis(standing())
    assert not fixture_needed(res, SynthesisSettings(mode="gravity"))
    # --fewest follows the same rule: the fewest fixels for a standing assembly are none.
    assert not fixture_needed(res, SynthesisSettings(mode="gravity", fewest=True))
    assert fixture_needed(res, SynthesisSettings(mode="gravity", fewest=True, margin=0.1))
    assert fixture_needed(res, SynthesisSettings(mode="robust", fewest=True))
    assert fixture_needed(res, SynthesisSettings(mode="robust"))
    assert fixture_needed(run_analysis(sliding()), SynthesisSettings(mode="gravity"))


def test_run_fixture_holds_a_sliding_box():
    options = FixtureOptions(synthesis=SynthesisSettings(mode="robust"),
                             regions=RegionSettings(forbid=["Ramp"]))
    out = run_fixture(sliding(), options)
    assert out.analysis.verdict == UNSTABLE
    syn = out.synthesis
    assert syn.ok and syn.fixels and syn.verification.verdict != UNSTABLE
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    assert all(f.part == 1 for f in syn.fixels)  # never on the forbidden ramp
    assert out.candidates.regions and {"candidates", "synthesis"} <= set(out.analysis.timings)
    # With the fixels, the gravity case is in equilibrium to the LP tolerance.
    assert syn.verification.residual <= out.analysis.tolerances.lp_feasibility
    assert syn.total_force > 0


def test_every_tolerance_is_explained_and_reported():
    """Each threshold has a sentence in the docstring and is in the results."""
    import dataclasses

    import inspect

    # cleandoc: Python 3.13 strips docstring indentation itself, 3.11 does not.
    doc = "\n" + inspect.cleandoc(Tolerances.__doc__)
    names = [f.name for f in dataclasses.fields(Tolerances)]
    assert len(names) >= 20
    for name in names:
        assert f"\n{name} : float" in doc or f", {name} : float" in doc or f"\n{name}, " in doc, name
    res = run_analysis(standing())
    assert set(res.tolerances.as_dict()) == set(names)


def test_direction_words_follow_the_tolerance():
    """The free motions are named by world axes within ``axis_word_cos``."""
    named = run_analysis(standing()).stability.free_text(standing())
    exact = run_analysis(standing(), Tolerances(axis_word_cos=1.0)).stability.free_text(standing())
    assert "X" in named["Box"] and "(" not in named["Box"]
    assert "(1.00, 0.00, 0.00)" in exact["Box"] or "(0.00, 1.00, 0.00)" in exact["Box"]
