"""Fixtures synthesised through ``fixturing.api`` on FreeCAD documents, and the result objects."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

import Part  # noqa: E402
from FreeCAD import Placement, Rotation, Vector  # noqa: E402

import fixturing.api as fx  # noqa: E402
from fixturing.cad import results  # noqa: E402
from fixturing.cad.objects import FixelProxy, FixtureProxy, MotionArrowProxy  # noqa: E402

G = 9.80665
SLOPE = 30.0  # degrees


# --------------------------------------------------------------------------- helpers


def incline_with_block(doc):
    """A fixed box tilted by 30 degrees about Y and a block resting on its top face."""
    incline = doc.addObject("Part::Box", "Incline")
    incline.Length, incline.Width, incline.Height = 200, 100, 20
    incline.Placement = Placement(Vector(0, 0, 0), Rotation(Vector(0, 1, 0), -SLOPE))
    incline.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
    incline.Fixed = True
    block = doc.addObject("Part::Box", "Block")
    block.Length, block.Width, block.Height = 40, 40, 30
    block.Placement = incline.Placement.multiply(Placement(Vector(80, 30, 20), Rotation()))
    block.addProperty("App::PropertyFloat", "Density")
    block.Density = 2700.0
    doc.recompute()
    return incline, block


def uphill():
    a = math.radians(SLOPE)
    return np.array([math.cos(a), 0.0, math.sin(a)])


def fixel_face(run, fixel):
    obj = run.records[fixel.part].obj
    return obj.Shape.Faces[int(fixel.face[4:]) - 1]


def _text(value) -> str:
    """A property value as text; a wrapper object (FreeCAD 1.0's ShapeMaterial) by
    its type, name and UUID, not by its memory address, which a new wrapper changes."""
    text = str(value)
    if " at 0x" in text:
        text = f"{type(value).__name__} {getattr(value, 'Name', '')} {getattr(value, 'UUID', '')}"
    return text


def state(doc, names):
    """What a user sees of the named objects, as strings."""
    out = {}
    for name in names:
        obj = doc.getObject(name)
        props = {p: _text(getattr(obj, p)) for p in obj.PropertiesList if p not in ("Shape", "ExpressionEngine")}
        props["Shape"] = f"{obj.Shape.BoundBox} {obj.Shape.Volume:.9f}"
        out[name] = props
    return out


@pytest.fixture
def robust_run(doc):
    incline_with_block(doc)
    run = fx.fixture_path(doc, mode="robust")
    assert run.synthesis is not None
    return run


# --------------------------------------------------------------------------- the incline


def test_incline_robust_fixture_holds_the_downhill_weight(robust_run):
    run = robust_run
    res, syn = run.analysis, run.synthesis
    assert res.verdict == "unstable"  # frictionless: the block slides down
    assert syn.ok, syn.message
    ver = syn.verification
    assert ver.ok and ver.cases_total > 1 and ver.cases_held == ver.cases_total
    assert ver.verdict in ("stable", "neutral")
    block = res.assembly.parts[res.assembly.index("Block")]
    assert math.isclose(block.mass, 2700.0 * 40 * 40 * 30 * 1e-9, rel_tol=1e-9)
    expected = block.mass * G * math.sin(math.radians(SLOPE))
    assert math.isclose(syn.total_force, expected, rel_tol=1e-6)
    assert math.isclose(sum(f.force for f in syn.fixels), syn.total_force, rel_tol=1e-12)
    # the gravity-case fixel forces push straight up the slope, nothing else
    resultant = sum(f.force * np.asarray(f.normal) for f in syn.fixels)
    assert math.isclose(float(resultant @ uphill()), expected, rel_tol=1e-6)
    assert np.linalg.norm(resultant - (resultant @ uphill()) * uphill()) < 1e-6 * expected
    assert all(not res.assembly.parts[f.part].fixed for f in syn.fixels)


def test_incline_fixels_lie_on_their_faces(robust_run):
    run = robust_run
    syn = run.synthesis
    assert syn.fixels
    for f in syn.fixels:
        face = fixel_face(run, f)
        point = Vector(*map(float, f.point))
        assert face.distToShape(Part.Vertex(point))[0] < 1e-6, f
        # the fixel pushes into the part: against the face's outward normal
        u, v = face.Surface.parameter(point)
        outward = face.normalAt(u, v)
        assert np.allclose(np.asarray(f.normal), -np.array([outward.x, outward.y, outward.z]), atol=1e-9)
    assert syn.total_force == pytest.approx(sum(f.force for f in syn.fixels), rel=1e-12)
    assert syn.total_force > 0  # the incline's box needs holding


# --------------------------------------------------------------------------- result objects


def test_write_results_replaces_previous_result(doc, robust_run):
    run = robust_run
    syn = run.synthesis
    originals = [o.Name for o in doc.Objects]
    before = state(doc, originals)
    arrows = sum(1 for m in run.analysis.stability.motion if np.linalg.norm(m.v) >= 1e-9)
    assert arrows >= 1

    first = results.write_results(doc, run)
    count = len(doc.Objects)
    assert count == len(originals) + 1 + len(syn.fixels) + arrows
    results.write_results(doc, run)
    assert len(doc.Objects) == count
    (group,) = results.find_results(doc)
    with pytest.raises(ReferenceError):
        first.Name  # noqa: B018 - the first result group was removed
    assert state(doc, originals) == before  # the user's objects are untouched

    fixel_objs = [o for o in group.Group if isinstance(o.Proxy, FixelProxy)]
    assert len(fixel_objs) == len(syn.fixels)
    for obj, f in zip(fixel_objs, syn.fixels):
        assert obj.getTypeIdOfProperty("Force") == "App::PropertyForce"
        assert math.isclose(obj.Force.getValueAs("N"), f.force, rel_tol=1e-12, abs_tol=1e-15)
        assert math.isclose(obj.Force.Value, 1000.0 * f.force, rel_tol=1e-12, abs_tol=1e-12)  # mN
        assert obj.Face == f.face and obj.Part.Name == "Block"
    assert group.Verified and group.Mode == "robust"
    assert math.isclose(group.TotalForce.getValueAs("N"), syn.total_force, rel_tol=1e-12)

    # a different result replaces this one
    other = fx.fixture_path(doc, mode="gravity", forbid=["Block.Face2"])
    results.write_results(doc, other)
    (group,) = results.find_results(doc)
    n_other = len(other.synthesis.fixels) if other.synthesis is not None else 0
    assert len(doc.Objects) == len(originals) + 1 + n_other + arrows
    assert state(doc, originals) == before


def test_saved_results_reopen_with_working_proxies(doc, robust_run, tmp_path):
    run = robust_run
    results.write_results(doc, run)
    path = tmp_path / "incline_fixture.FCStd"
    doc.saveAs(str(path))
    FreeCAD.closeDocument(doc.Name)

    reopened = FreeCAD.openDocument(str(path))
    try:
        kinds = {FixtureProxy: 0, FixelProxy: 0, MotionArrowProxy: 0}
        made = [o for o in reopened.Objects if o.Name not in ("Incline", "Block")]
        for obj in made:
            assert obj.Proxy is not None, obj.Name
            kinds[type(obj.Proxy)] += 1
        assert kinds[FixtureProxy] == 1
        assert kinds[FixelProxy] == len(run.synthesis.fixels)
        assert kinds[MotionArrowProxy] >= 1

        block = reopened.getObject("Block")
        fixels = [o for o in made if isinstance(o.Proxy, FixelProxy)]
        for obj in fixels:
            obj.PinLength = 2.0 * obj.PinLength
            obj.touch()
        for obj in made:
            if isinstance(obj.Proxy, MotionArrowProxy):
                obj.touch()
        reopened.recompute()
        for obj in fixels:
            shape = obj.Shape
            assert shape.isValid() and shape.Volume > 0
            tip = Part.Vertex(obj.Point)
            assert shape.distToShape(tip)[0] < 1e-6  # the pin touches its point
            common = shape.common(block.Shape)
            assert common.Volume < 1e-6 * shape.Volume  # and stays outside the part
            length = shape.BoundBox.DiagonalLength
            assert length >= 0.9 * obj.PinLength.Value  # rebuilt with the new length (mm)
        for obj in made:
            if isinstance(obj.Proxy, MotionArrowProxy):
                assert obj.Shape.isValid() and obj.Shape.Volume > 0
    finally:
        FreeCAD.closeDocument(reopened.Name)


def test_saving_a_copy_keeps_the_users_file_name(doc, tmp_path):
    incline_with_block(doc)
    own = tmp_path / "mine.FCStd"
    doc.saveAs(str(own))
    digest = hashlib.sha256(own.read_bytes()).hexdigest()
    run = fx.fixture_path(doc, mode="robust")
    copy = tmp_path / "copy.FCStd"
    fx.write_outputs(run, save=copy)
    assert copy.exists()
    assert hashlib.sha256(own.read_bytes()).hexdigest() == digest
    assert doc.FileName == str(own)


def test_without_a_time_limit_each_fixel_lp_gets_its_size_derived_limit(doc, monkeypatch):
    # README: --time-limit S is per solve, "default: derived from each problem's size".
    # The preference's 30 s is the MIP's (and --fewest's whole run's) only. Before, every
    # fixture LP got 30 s: NIST CTC-02's robust case MY- (16 426 columns, 30.7 s on a
    # loaded machine, derived limit 79 s) stopped there and the run said "no fixture".
    from fixturing.core import budget

    incline_with_block(doc)
    seen = []
    real = budget.solve_seconds

    def spy(n_vars, nnz, *, quadratic=False, requested=None):
        limit = real(n_vars, nnz, quadratic=quadratic, requested=requested)
        seen.append((budget.current().solve, quadratic or requested is not None, limit,
                     budget.derived_seconds(n_vars, nnz)))
        return limit

    monkeypatch.setattr(budget, "solve_seconds", spy)
    assert fx.fixture_path(doc, mode="robust").synthesis.ok
    plain = [(limit, derived) for given, other, limit, derived in seen if not other]
    assert seen and all(given is None for given, *_ in seen)
    assert plain and all(limit == derived for limit, derived in plain)
    seen.clear()
    assert fx.fixture_path(doc, mode="robust", time_limit=7.0).synthesis.ok
    assert seen and all(given == 7.0 and limit <= 7.0 for given, _, limit, _ in seen)
