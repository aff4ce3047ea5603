"""Line and plane fixture elements (seed 001): reaction sets, synthesis, verification."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls

from fixturing.core.contacts import find_contacts
from fixturing.core.element_check import verify_elements
from fixturing.core.elements import (FixtureElement, configuration_columns, element_pairs,
                                     reaction_set)
from fixturing.core.errors import InputError
from fixturing.core.fixel_lp import fixel_problem
from fixturing.core.friction import FrictionSettings
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.stability import STABLE
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.wrench import scales
from fixturing.report.csvout import write_fixels_csv
from fixturing.report.jsonout import fixture_dict

G = 9.80665
SIZE = (40.0, 30.0, 20.0)


def _setup(parts, friction=None, **region_kw):
    asm = Assembly(parts, friction=friction or FrictionSettings())
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(**region_kw))
    return asm, tol, contacts, cand


def _box(mass=1.0):
    return box_part("Box", SIZE, (0, 0, 0), mass=mass)


def _face_of(asm, normal):
    """Name of the box face whose outward normal is ``normal``."""
    for f in asm.parts[0].planar_faces:
        if np.allclose(f.normal, normal):
            return f.name
    raise AssertionError(normal)


def _in_cone(G_, v) -> float:
    """Relative residual of the best non-negative combination of the columns of ``G_`` for ``v``."""
    _, r = nnls(G_, v)
    return r / max(np.linalg.norm(v), 1e-300)


def _same_cone(A, B, tol=1e-9) -> bool:
    return (all(_in_cone(B, a) <= tol for a in A.T) and all(_in_cone(A, b) <= tol for b in B.T))


def _analytic_point_wrench(p, n, com, L):
    n = np.asarray(n, float)
    return np.r_[n, np.cross(np.asarray(p, float) - com, n) / L]


def _pair(pairs, face, form):
    (p,) = [q for q in pairs if q.face == face and q.form == form and
            (form != "bar" or abs(q.configs[0].points[1, 0] - q.configs[0].points[0, 0]) > 1e-9)]
    return p


# --------------------------------------------------------------------------- reaction sets


def test_plate_and_bar_reaction_sets_match_the_analytic_cones():
    """Frictionless: the plate's cone is the cone of the wrenches at the region's corners,
    a bar's cone at offset q that of the chord's two ends, and the convex sum over
    the bar's ten pieces is the plate's cone again (the union's convex hull)."""
    asm, tol, contacts, cand = _setup([_box()])
    pairs = element_pairs(asm, cand, ("line", "plane"), 10, tol)
    L, _ = scales(asm)
    com = asm.parts[0].com
    bottom = _face_of(asm, (0, 0, -1))
    (reg,) = [r for r in cand.regions if r.face == bottom]
    lo, hi = reg.polygon.min(0), reg.polygon.max(0)
    corners = [reg.point(s, t) for s in (lo[0], hi[0]) for t in (lo[1], hi[1])]
    up = np.array([0.0, 0.0, 1.0])
    analytic = np.column_stack([_analytic_point_wrench(p, up, com, L) for p in corners])
    plate = _pair(pairs, bottom, "plate")
    assert _same_cone(reaction_set(asm, plate, L), analytic)
    # The plate lies on the face, inside the region (shrunk by the margin).
    pts = plate.configs[0].points
    assert np.allclose(pts[:, 2], 0.0) and pts[:, 0].min() > 0 and pts[:, 0].max() < SIZE[0]
    bars = [p for p in pairs if p.face == bottom and p.form == "bar"]
    assert len(bars) == 2  # along x and along y
    for bar in bars:
        assert len(bar.configs) == 11  # ten pieces: their eleven ends
        assert _same_cone(reaction_set(asm, bar, L), analytic)
        cg = np.array(corners)
        offsets = []
        for cfg in bar.configs:
            a, b = cfg.points
            # The chord at q: a straight segment across the region, end to end.
            along = np.abs(b - a) > 1e-9
            assert along.sum() == 1
            axis = int(np.flatnonzero(~along[:2])[0])
            assert a[axis] == pytest.approx(b[axis])
            k = int(np.flatnonzero(along)[0])
            assert sorted([a[k], b[k]]) == pytest.approx([cg[:, k].min(), cg[:, k].max()])
            offsets.append(a[axis])
        # Ten equal pieces of the offset range across the region.
        assert sorted(offsets) == pytest.approx(np.linspace(cg[:, axis].min(), cg[:, axis].max(), 11))
        for cfg in bar.configs:
            a, b = cfg.points
            exact = np.column_stack([_analytic_point_wrench(p, up, com, L) for p in (a, b)])
            assert _same_cone(configuration_columns(asm, 0, cfg, L, 0.0), exact)


def test_frictional_reaction_sets_lie_in_the_coulomb_cones_and_contain_the_normal_cone():
    mu = 0.3
    asm, tol, contacts, cand = _setup([_box()])
    pairs = element_pairs(asm, cand, ("line", "plane"), 10, tol)
    L, _ = scales(asm)
    com = asm.parts[0].com
    for pr in pairs:
        P = reaction_set(asm, pr, L, mu, edges=8)
        assert P.shape[1] == 8 * sum(len(c.points) for c in pr.configs)
        pts = np.vstack([c.points for c in pr.configs])
        nrm = pr.configs[0].normals[0]
        for k, f in enumerate(P.T):
            fn = f[:3] @ nrm
            ft = f[:3] - fn * nrm
            # Each edge on the Coulomb cone |f_t| = mu f_n (inscribed cone) ...
            assert fn == pytest.approx(1.0) and np.linalg.norm(ft) == pytest.approx(mu)
            # ... applied at one of the sampled contact points.
            p = pts[k // 8]
            assert np.allclose(f[3:], np.cross(p - com, f[:3]) / L)
        # The frictionless cone lies inside the frictional one.
        P0 = reaction_set(asm, pr, L, 0.0)
        assert all(_in_cone(P, v) <= 1e-9 for v in P0.T)


def test_v_block_reaction_set_matches_the_analytic_cone():
    """A V-block's forces are radial (no moment about the cylinder's axis), at
    +-45 degrees from its bisector; over the free circle the pair can push every
    way across the axis."""
    cyl = cylinder_part("Cyl", 5.0, 20.0, (0, 0, 5), (0, 1, 0), mass=1.0)
    asm, tol, contacts, cand = _setup([cyl])
    pairs = element_pairs(asm, cand, ("line",), 10, tol)
    (vb,) = [p for p in pairs if p.form == "v-block"]
    cf = asm.parts[0].face_by_name(vb.face)
    L, _ = scales(asm)
    com = asm.parts[0].com
    a = cf.axis_dir
    for cfg in vb.configs:
        n1, n2 = cfg.normals[0], cfg.normals[2]
        assert n1 @ n2 == pytest.approx(0.0, abs=1e-12)  # a 90-degree V
        for p, n in zip(cfg.points, cfg.normals):
            radial = (p - cf.axis_point) - ((p - cf.axis_point) @ a) * a
            assert np.linalg.norm(radial) == pytest.approx(cf.radius)
            assert np.allclose(n, -radial / cf.radius)
        B = configuration_columns(asm, 0, cfg, L, 0.0)
        analytic = np.column_stack([_analytic_point_wrench(p, n, com, L)
                                    for p, n in zip(cfg.points, cfg.normals)])
        assert _same_cone(B, analytic)
        assert np.allclose(B[3:].T @ a, 0.0)  # no moment about the axis
        assert np.allclose(B[:3].T @ a, 0.0)  # no force along it
    P = reaction_set(asm, vb, L)
    # Any push across the axis through the centre is resisted by some configuration.
    for ang in np.linspace(0, 2 * np.pi, 13):
        d = np.cos(ang) * np.array([1.0, 0, 0]) + np.sin(ang) * np.array([0, 0, 1.0])
        assert _in_cone(P, np.r_[d, 0, 0, 0]) <= 1e-9


# --------------------------------------------------------------------------- held fixtures


def _elements_for(asm, cand, tol, chosen):
    """Elements from (face, form, q-index) choices, as the synthesis would realise them."""
    pairs = element_pairs(asm, cand, ("line", "plane"), 10, tol)
    out = []
    for face, form, j, along in chosen:
        (pr,) = [p for p in pairs if p.face == face and p.form == form and
                 (along is None or np.allclose(np.abs(p.configs[0].points[1] - p.configs[0].points[0])
                                               > 1e-9, along))]
        cfg = pr.configs[j]
        out.append(FixtureElement(pr.part, pr.face, pr.kind, pr.form, pr.region, cfg.points,
                                  cfg.normals, q=cfg.q))
    return out


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_box_on_a_plane_element_and_two_line_elements_is_held(mu):
    """A plate under the box, a bar against -X and one against -Y: held under
    gravity; frictionless, it resists pushes towards the bars and none away from them."""
    fr = FrictionSettings(fixel_mu=mu)
    asm, tol, contacts, cand = _setup([_box()], friction=fr)
    settings = SynthesisSettings(mode="robust", elements=("line", "plane"))
    problem = fixel_problem(asm, contacts, cand, tol, settings)
    bottom, minus_x, minus_y = (_face_of(asm, n) for n in ((0, 0, -1), (-1, 0, 0), (0, -1, 0)))
    els = _elements_for(asm, cand, tol, [(bottom, "plate", 0, None),
                                         (minus_x, "bar", 5, (False, True, False)),
                                         (minus_y, "bar", 5, (True, False, False))])
    gravity_only = verify_elements(asm, contacts, [], els, cand, tol, problem.cases[:1])
    assert gravity_only.ok, gravity_only.messages
    ver = verify_elements(asm, contacts, [], els, cand, tol, problem.cases)
    assert ver.on_face and ver.in_region and ver.outside_parts
    held = {name for name, _ in problem.cases} - {m.split()[2] for m in ver.messages
                                                   if m.startswith("load case")}
    if mu == 0:
        # Level sliding away from the bars stays free; pushes into them and
        # tipping moments on the plate are held, a push away or a twist is not.
        assert ver.verdict != STABLE and "+X" in ver.free_text["Box"] and "+Y" in ver.free_text["Box"]
        assert held == {"gravity", "FX-", "FY-", "FZ-", "FZ+", "MX+", "MX-", "MY+", "MY-"}
    else:
        # Friction 0.3 at the elements takes the disturbances of 0.1 of the weight.
        assert ver.ok and ver.verdict == STABLE and ver.cases_held == ver.cases_total
    # The forces of the gravity case balance the weight, all on the plate.
    from fixturing.core.elements import gravity_forces

    gravity_forces(problem, [], els, [])
    up = sum(float(e.point_forces @ e.normals[:, 2]) for e in els)
    assert up == pytest.approx(G, rel=1e-6)
    assert els[0].force == pytest.approx(G, rel=1e-6)


@pytest.mark.parametrize("mode", ["robust", "immobilise"])
def test_synthesis_with_line_and_plane_elements_is_verified(mode):
    asm, tol, contacts, cand = _setup([_box()])
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, elements=("line", "plane")))
    assert syn.ok and not syn.fixels and syn.elements
    assert {e.kind for e in syn.elements} <= {"line", "plane"}
    assert len({e.region for e in syn.elements}) == len(syn.elements)  # one element per region
    for e in syn.elements:
        face = asm.parts[0].face_by_name(e.face)
        assert np.allclose((e.points - face.origin) @ face.normal, 0.0, atol=tol.gap)
        assert np.allclose(e.normals, -face.normal)
    up = sum(float(e.point_forces @ e.normals[:, 2]) for e in syn.elements)
    if mode == "robust":
        assert up == pytest.approx(G, rel=1e-6)
        assert syn.total_force == pytest.approx(sum(e.force for e in syn.elements))
    else:
        # Form closure of a box by faces: every face has its element.
        assert len(syn.elements) == 6


def test_fewest_elements_are_fewer_and_verified():
    asm, tol, contacts, cand = _setup([_box()], friction=FrictionSettings(fixel_mu=0.5, edges=4))
    plain = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="immobilise", elements=("line", "plane")))
    few = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="immobilise", fewest=True,
                                                                 elements=("line", "plane")))
    assert plain.ok and few.ok
    assert len(few.elements) <= len(plain.elements)
    # With friction two opposite plane/line elements squeeze the box into force closure.
    assert len(few.elements) == 2


def test_v_block_holds_a_lying_cylinder():
    cyl = cylinder_part("Cyl", 5.0, 20.0, (0, 0, 5), (0, 1, 0), mass=1.0)
    asm, tol, contacts, cand = _setup([cyl])
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity", elements=("line",)))
    assert syn.ok and [e.form for e in syn.elements] == ["v-block"]
    e = syn.elements[0]
    up = float(e.point_forces @ e.normals[:, 2])
    assert up == pytest.approx(G, rel=1e-6)
    assert e.centre[2] < 5.0  # under the axis


def test_an_element_on_a_forbidden_face_is_never_chosen():
    box = _box()
    asm, tol, contacts, cand = _setup([box], friction=FrictionSettings(fixel_mu=0.5),
                                      forbid=["Box.Face1", "Box.Face2"])
    pairs = element_pairs(asm, cand, ("line", "plane"), 10, tol)
    assert pairs and not {p.face for p in pairs} & {"Face1", "Face2"}
    for mode in ("gravity", "robust"):
        syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, elements=("line", "plane")))
        assert syn.ok, syn.message
        assert syn.elements and not {e.face for e in syn.elements} & {"Face1", "Face2"}
    cyl = cylinder_part("Cyl", 5.0, 20.0, (0, 0, 5), (0, 1, 0), mass=1.0)
    asm, tol, contacts, cand = _setup([cyl], forbid=[f"Cyl.{cyl.curved_faces[0].name}"])
    assert not [p for p in element_pairs(asm, cand, ("line",), 10, tol) if p.form == "v-block"]


def _strip_times(d):
    """A result dictionary without its clock readings."""
    if isinstance(d, dict):
        return {k: _strip_times(v) for k, v in d.items() if k not in ("seconds", "timing_s", "iterations")}
    if isinstance(d, list):
        return [_strip_times(v) for v in d]
    return d


def test_frictionless_point_runs_are_unchanged(tmp_path):
    """``elements=('point',)`` is the point-fixel method itself: the same fixels,
    the same forces, the same JSON and CSV (no element field)."""
    from fixturing.core.pipeline import FixtureOptions, run_fixture
    from fixturing.report.csvout import FIXEL_COLUMNS

    tab = box_part("Table", (100, 100, 10), (-30, -30, -10), fixed=True)
    tilt = np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])
    parts = [tab, box_part("Tall", (10, 10, 40), (0, 0, 1e-9), mass=2.0, rotation_matrix=tilt)]
    runs = {}
    for key, kinds in (("default", None), ("point", ["point"]), ("all", ["point", "line", "plane"])):
        kw = {} if kinds is None else {"elements": kinds}
        out = run_fixture(Assembly(parts), FixtureOptions(synthesis=SynthesisSettings(mode="robust", **kw)))
        assert out.synthesis.ok, out.synthesis.message
        runs[key] = out
    a, b = runs["default"].synthesis, runs["point"].synthesis
    assert not a.elements and not b.elements
    assert [(f.face, f.point.tolist(), f.force) for f in a.fixels] == \
        [(f.face, f.point.tolist(), f.force) for f in b.fixels]
    da = fixture_dict(runs["default"].analysis, a, {"mode": "robust"})
    db = fixture_dict(runs["point"].analysis, b, {"mode": "robust"})
    assert "elements" not in da and _strip_times(da) == _strip_times(db)
    header = write_fixels_csv(tmp_path / "a.csv", a, runs["default"].analysis.assembly).read_text().splitlines()[0]
    assert tuple(header.split(",")) == FIXEL_COLUMNS
    # With elements: their fields in the JSON and their points in the CSV.
    c = runs["all"].synthesis
    dc = fixture_dict(runs["all"].analysis, c, {"mode": "robust", "elements": ["point", "line", "plane"]})
    assert len(dc["elements"]) == len(c.elements) > 0
    e0 = dc["elements"][0]
    assert {"kind", "form", "points_mm", "point_forces_N", "force_N", "face", "part"} <= set(e0)
    assert sum(e["force_N"] for e in dc["elements"]) + sum(f["force_N"] for f in dc["fixels"]) == \
        pytest.approx(dc["total_fixel_force_N"], rel=1e-6)
    rows = write_fixels_csv(tmp_path / "c.csv", c, runs["all"].analysis.assembly).read_text().splitlines()
    assert rows[0].endswith("element,kind")
    assert len(rows) == 1 + len(c.fixels) + sum(len(e.points) for e in c.elements)


def test_bad_element_kind_is_refused():
    with pytest.raises(InputError, match="wedge"):
        SynthesisSettings(elements=("point", "wedge"))
    with pytest.raises(InputError, match="plate or pins"):
        SynthesisSettings(elements=("plane",), plane_form="disc")


def test_three_coplanar_pins_form(tmp_path):
    asm, tol, contacts, cand = _setup([_box()])
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust", elements=("plane",),
                                                                 plane_form="pins"))
    assert syn.ok and all(e.form == "pins" and len(e.points) == 3 for e in syn.elements)
    # The three pins span a triangle of the region (the largest of its corners).
    for e in syn.elements:
        area = 0.5 * np.linalg.norm(np.cross(e.points[1] - e.points[0], e.points[2] - e.points[0]))
        reg = cand.regions[e.region]
        assert area == pytest.approx(reg.area / 2, rel=1e-6)  # half of a rectangle


def test_element_check_shares_no_code_with_the_formulation():
    """The check of an element fixture must not reuse what chose the elements."""
    import ast
    from pathlib import Path

    import fixturing.core.element_check as ec

    tree = ast.parse(Path(ec.__file__).read_text(encoding="utf-8"))
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not {"fixel_lp", "elements", "synthesis"} & {m.rsplit(".", 1)[-1] for m in names}


def test_mip_without_an_answer_falls_back_to_the_rounded_reaction_set_lp():
    """A time limit too short for any MIP answer: the reaction-set LP's strongest
    configuration per region is taken and the fixture still verified."""
    asm, tol, contacts, cand = _setup([_box()], friction=FrictionSettings(fixel_mu=0.5, edges=4))
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="immobilise", elements=("line", "plane"),
                                                                 fewest=True, time_limit=1e-6))
    names = [s["lp"] for s in syn.solves]
    assert any(n.endswith("(rounded)") for n in names), names
    assert syn.ok, syn.message
    assert len({e.region for e in syn.elements}) == len(syn.elements)
