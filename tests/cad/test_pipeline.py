"""End-to-end analyses of FreeCAD documents and STEP files through ``fixturing.api``.

Each test builds an assembly in FreeCAD (headless), runs the whole pipeline
(reader, contacts, exact checks, LPs) and checks the physics of the answer:
verdicts, contact points, contact forces against the weight, moving parts.
"""

from __future__ import annotations

import math
import uuid

import numpy as np
import pytest

from fixturing.cad import import_freecad

FreeCAD = import_freecad()

import Part  # noqa: E402
from FreeCAD import Placement, Rotation, Vector  # noqa: E402
from shapely.geometry import MultiPoint  # noqa: E402

import fixturing.api as fx  # noqa: E402
from fixturing.core.errors import InputError  # noqa: E402

G = 9.80665
STEEL = 7850.0  # the default density (kg/m^3)

# --------------------------------------------------------------------------- helpers

# (name, (length, width, height), base position, fixed)
OFFSET_TOWER = [
    ("Floor", (200, 200, 10), (-50, -50, -10), True),
    ("A", (40, 40, 30), (0, 0, 0), False),
    ("B", (40, 40, 30), (12, 4, 30), False),
    ("C", (40, 40, 30), (20, 10, 60), False),
]
# B's centre of mass (50, 20, 40) lies beyond A's edge x = 40: B tips over it.
TIPPED = [
    ("Floor", (200, 200, 10), (-50, -50, -10), True),
    ("A", (40, 40, 30), (0, 0, 0), False),
    ("B", (40, 20, 20), (30, 10, 30), False),
]
SCENES = {"offset_tower": OFFSET_TOWER, "tipped_box": TIPPED}


def new_document():
    return FreeCAD.newDocument("P" + uuid.uuid4().hex[:10])


def close(doc):
    if doc is not None and doc.Name in FreeCAD.listDocuments():
        FreeCAD.closeDocument(doc.Name)


def add_box(doc, name, size=(10, 10, 10), pos=(0, 0, 0), placement=None):
    obj = doc.addObject("Part::Box", name)
    obj.Length, obj.Width, obj.Height = size
    obj.Placement = placement if placement is not None else Placement(Vector(*pos), Rotation())
    return obj


def mark_fixed(obj):
    obj.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
    obj.Fixed = True
    return obj


def add_floor(doc, size=(200, 200, 10), pos=(-100, -100, -10)):
    return mark_fixed(add_box(doc, "Floor", size, pos))


def build_plain(doc, spec):
    for name, size, pos, fixed in spec:
        obj = add_box(doc, name, size, pos)
        if fixed:
            mark_fixed(obj)
    doc.recompute()


def run_file(path, **kw):
    """analyze_path on a file, closing the documents the call opened."""
    before = set(FreeCAD.listDocuments())
    try:
        return fx.analyze_path(str(path), **kw)
    finally:
        for name in set(FreeCAD.listDocuments()) - before:
            FreeCAD.closeDocument(name)


def as_fcstd(spec, tmp_path):
    doc = new_document()
    try:
        build_plain(doc, spec)
        path = tmp_path / "plain.FCStd"
        doc.saveAs(str(path))
    finally:
        close(doc)
    return run_file(path)


def as_step(spec, tmp_path):
    solids = [Part.makeBox(*size, Vector(*pos)) for _, size, pos, _ in spec]
    path = tmp_path / "assembly.step"
    Part.makeCompound(solids).exportStep(str(path))
    assert spec[0][3] and not any(f for *_, f in spec[1:])  # the floor is Solid1
    return run_file(path, fixed=["Solid1"])


def as_nested_parts(spec, tmp_path):
    """Boxes inside two nested App::Part containers, same global geometry."""
    doc = new_document()
    try:
        outer = doc.addObject("App::Part", "Outer")
        inner = doc.addObject("App::Part", "Inner")
        outer.addObject(inner)
        outer.Placement = Placement(Vector(120, -40, 15), Rotation(Vector(1, 2, 3), 35))
        inner.Placement = Placement(Vector(7, -3, 11), Rotation())
        to_local = outer.Placement.multiply(inner.Placement).inverse()
        for name, size, pos, fixed in spec:
            obj = add_box(doc, name, size,
                          placement=to_local.multiply(Placement(Vector(*pos), Rotation())))
            inner.addObject(obj)
            if fixed:
                mark_fixed(obj)
        doc.recompute()
        for name, size, pos, _ in spec:
            shape = Part.getShape(outer, f"Inner.{name}.")
            expected = Part.makeBox(*size, Vector(*pos))
            got = shape.BoundBox
            want = expected.BoundBox
            assert all(abs(getattr(got, k) - getattr(want, k)) < 1e-6
                       for k in ("XMin", "YMin", "ZMin", "XMax", "YMax", "ZMax"))
        return fx.analyze_path(doc)
    finally:
        close(doc)


def as_links(spec, tmp_path):
    """Movable boxes shown through App::Link objects; the originals are hidden elsewhere."""
    doc = new_document()
    try:
        for name, size, pos, fixed in spec:
            if fixed:
                mark_fixed(add_box(doc, name, size, pos))
                continue
            proto = add_box(doc, name + "Proto", size, (500, 500, 500))
            proto.Visibility = False
            link = doc.addObject("App::Link", name)
            link.LinkedObject = proto
            link.Placement = Placement(Vector(*pos), Rotation())
        doc.recompute()
        return fx.analyze_path(doc)
    finally:
        close(doc)


REPRESENTATIONS = {
    "fcstd": as_fcstd,
    "step": as_step,
    "nested_app_parts": as_nested_parts,
    "links": as_links,
}


def total_points(res):
    return sum(len(c.points) for c in res.contacts)


def moving_coms(res):
    """Centres of mass of the falling parts, sorted, as an (n, 3) array."""
    coms = sorted(tuple(res.assembly.parts[m.part].com) for m in res.stability.motion)
    return np.array(coms).reshape(-1, 3)


def movable_weight(res):
    return G * sum(p.mass for p in res.assembly.parts if not p.fixed)


def force_on_fixed(res):
    """Sum of contact forces exerted by fixed parts (N)."""
    parts = res.assembly.parts
    return sum(float(f.sum()) for c, f in zip(res.contacts, res.contact_forces())
               if c.b >= 0 and parts[c.b].fixed)


def polygon_area_xy(points):
    return MultiPoint([tuple(p[:2]) for p in points]).convex_hull.area


def snapshot(doc):
    """Everything a user could see of a document's objects, as strings."""
    out = {}
    for obj in doc.Objects:
        props = {}
        for prop in obj.PropertiesList:
            if prop in ("Shape", "ExpressionEngine"):
                continue
            try:
                props[prop] = str(getattr(obj, prop))
            except Exception:  # noqa: BLE001 - some properties cannot be read
                continue
        if hasattr(obj, "Shape"):
            props["Shape.BoundBox"] = str(obj.Shape.BoundBox)
        out[obj.Name] = props
    return out


# --------------------------------------------------------------------------- same assembly, four inputs


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("representation", sorted(REPRESENTATIONS))
def test_same_assembly_same_answer(scene, representation, tmp_path, no_new_documents):
    spec = SCENES[scene]
    ref_doc = new_document()
    try:
        build_plain(ref_doc, spec)
        ref = fx.analyze_path(ref_doc).analysis
    finally:
        close(ref_doc)
    res = REPRESENTATIONS[representation](spec, tmp_path).analysis

    # same parts in the same places (global geometry)
    assert len(res.assembly.parts) == len(ref.assembly.parts)
    for p, q in zip(res.assembly.parts, ref.assembly.parts):
        assert p.fixed == q.fixed
        assert np.allclose(p.bbox, q.bbox, atol=1e-6)
        assert np.allclose(p.com, q.com, atol=1e-6)
        assert math.isclose(p.mass, q.mass, rel_tol=1e-9)

    assert res.verdict == ref.verdict
    assert len(res.contacts) == len(ref.contacts)
    assert total_points(res) == total_points(ref)
    if scene == "offset_tower":
        assert ref.verdict != "unstable"
        total = float(res.stability.forces.sum())
        assert math.isclose(total, float(ref.stability.forces.sum()), rel_tol=1e-6)
        # the fixed floor carries the whole weight of the tower
        assert math.isclose(force_on_fixed(res), movable_weight(res), rel_tol=1e-6)
        assert not res.stability.motion
    else:
        assert ref.verdict == "unstable"
        assert res.stability.forces is None
        assert moving_coms(res).shape == moving_coms(ref).shape
        assert np.allclose(moving_coms(res), moving_coms(ref), atol=1e-6)
        assert np.allclose(moving_coms(res), [(50.0, 20.0, 40.0)], atol=1e-6)  # only the overhanging box
        (motion,) = res.stability.motion
        assert motion.v[2] < 0  # its centre of mass goes down


# --------------------------------------------------------------------------- forces and masses


def test_box_on_floor_forces_equal_weight_of_density(doc):
    add_floor(doc)
    block = add_box(doc, "Block", (30, 20, 10), (5, 5, 0))
    block.addProperty("App::PropertyFloat", "Density")
    block.Density = 2700.0
    doc.recompute()
    run = fx.analyze_path(doc)
    res = run.analysis
    part = res.assembly.parts[res.assembly.index("Block")]
    volume = block.Shape.Volume
    assert math.isclose(volume, 6000.0, rel_tol=1e-12)
    assert math.isclose(part.mass, 2700.0 * volume * 1e-9, rel_tol=1e-12)
    data = fx.result_dict(run)
    (entry,) = [p for p in data["parts"] if p["name"] == "Block"]
    assert math.isclose(entry["mass_kg"], 2700.0 * volume * 1e-9, rel_tol=1e-6)
    assert res.verdict == "neutral"  # frictionless: it can slide and spin on the floor
    (contact,) = res.contacts
    assert contact.kind == "face"
    assert np.allclose(contact.normal, (0, 0, 1))
    pts = np.asarray(contact.points)
    assert np.allclose(pts[:, 2], 0.0)
    assert math.isclose(polygon_area_xy(pts), 600.0, rel_tol=1e-9)
    forces = res.contact_forces()[0]
    assert np.all(forces >= -1e-12)
    assert math.isclose(float(forces.sum()), part.mass * G, rel_tol=1e-9)
    # the moments balance too: the resultant acts below the centre of mass
    centre = (forces[:, None] * pts).sum(axis=0) / forces.sum()
    assert np.allclose(centre[:2], part.com[:2], atol=1e-6)


# --------------------------------------------------------------------------- cylinders


def lying_cylinder(doc):
    add_floor(doc)
    cyl = doc.addObject("Part::Cylinder", "Roller")
    cyl.Radius, cyl.Height = 10, 50
    # axis along +Y from y = -25 to 25, resting on the floor (z = 0)
    cyl.Placement = Placement(Vector(0, -25, 10), Rotation(Vector(1, 0, 0), -90))
    doc.recompute()
    bb = cyl.Shape.BoundBox
    assert math.isclose(bb.YMin, -25.0, abs_tol=1e-9) and math.isclose(bb.YMax, 25.0, abs_tol=1e-9)
    assert abs(bb.ZMin) < 1e-9
    return cyl


def test_lying_cylinder_line_contact(doc):
    lying_cylinder(doc)
    res = fx.analyze_path(doc).analysis
    (contact,) = res.contacts
    assert contact.kind == "line"
    assert np.allclose(contact.normal, (0, 0, 1))
    pts = np.asarray(contact.points)
    assert pts.shape == (2, 3)
    # both points on the lowest generator x = 0, z = 0, on either side of the centre
    assert np.allclose(pts[:, [0, 2]], 0.0, atol=1e-6)
    assert pts[:, 1].min() < 0 < pts[:, 1].max()
    assert res.verdict == "neutral"
    assert "roll" in res.summary()
    free = res.stability.free_text(res.assembly)
    assert "roll" in free["Roller"]
    part = res.assembly.parts[res.assembly.index("Roller")]
    forces = res.contact_forces()[0]
    assert math.isclose(float(forces.sum()), part.mass * G, rel_tol=1e-9)
    assert math.isclose(forces[0], forces[1], rel_tol=1e-6)  # symmetric about the centre


def test_lying_cylinder_contact_spans_the_whole_generator(doc):
    lying_cylinder(doc)
    res = fx.analyze_path(doc).analysis
    (contact,) = res.contacts
    ys = np.sort(np.asarray(contact.points)[:, 1])
    assert np.allclose(ys, (-25.0, 25.0), atol=1e-6)


def test_cylinder_bridging_two_blocks_at_its_ends(doc):
    for name, y in (("Left", -40.0), ("Right", 23.0)):
        mark_fixed(add_box(doc, name, (40, 17, 20), (-20, y, 0)))
    cyl = doc.addObject("Part::Cylinder", "Roller")
    cyl.Radius, cyl.Height = 10, 50
    cyl.Placement = Placement(Vector(0, -25, 30), Rotation(Vector(1, 0, 0), -90))
    doc.recompute()
    res = fx.analyze_path(doc).analysis
    # the ends y in [-25, -23] and [23, 25] lie on the blocks' tops (z = 20)
    assert res.verdict != "unstable"
    assert len(res.contacts) == 2
    for c in res.contacts:
        ys = np.abs(np.asarray(c.points)[:, 1])
        assert np.all(ys >= 23.0 - 1e-6) and np.all(ys <= 25.0 + 1e-6)


def test_standing_cylinder_face_contact(doc):
    add_floor(doc)
    cyl = doc.addObject("Part::Cylinder", "Post")
    cyl.Radius, cyl.Height = 10, 50
    doc.recompute()
    res = fx.analyze_path(doc).analysis
    (contact,) = res.contacts
    assert contact.kind == "face"
    assert np.allclose(contact.normal, (0, 0, 1))
    pts = np.asarray(contact.points)
    assert len(pts) >= 8
    assert np.allclose(pts[:, 2], 0.0, atol=1e-9)
    r = np.linalg.norm(pts[:, :2], axis=1)
    assert np.all(r <= 10.0 + 1e-6) and np.all(r >= 9.9)  # polygon of the rim circle
    # an inscribed polygon within the chordal deflection (1e-3 of the model size)
    assert math.pi * (10.0 - 0.5) ** 2 < polygon_area_xy(pts) <= math.pi * 100.0
    assert res.verdict == "neutral"
    assert "roll" not in res.summary()
    part = res.assembly.parts[res.assembly.index("Post")]
    assert math.isclose(float(res.contact_forces()[0].sum()), part.mass * G, rel_tol=1e-9)


# --------------------------------------------------------------------------- plate with a hole


def test_plate_with_hole_contact_patch_is_the_overlap(doc):
    support = mark_fixed(add_box(doc, "Support", (50, 60, 20)))
    # the support's edge x = 50 runs through the hole's centre
    cut = Part.makeBox(80, 40, 5, Vector(0, 0, 20)).cut(Part.makeCylinder(8, 20, Vector(50, 20, 10)))
    plate = doc.addObject("Part::Feature", "Plate")
    plate.Shape = cut.Solids[0]
    doc.recompute()
    res = fx.analyze_path(doc).analysis
    assert res.verdict != "unstable"
    (contact,) = res.contacts
    assert contact.kind == "face"
    assert np.allclose(contact.normal, (0, 0, 1))  # into the plate, from below
    pts = np.asarray(contact.points)

    bottom = [f for f in plate.Shape.Faces
              if isinstance(f.Surface, Part.Plane) and abs(f.BoundBox.ZMax - 20) < 1e-9]
    top = [f for f in support.Shape.Faces if abs(f.BoundBox.ZMin - 20) < 1e-9]
    overlap = bottom[0].common(top[0])
    exact_area = 50 * 40 - math.pi * 8 ** 2 / 2
    assert math.isclose(overlap.Area, exact_area, rel_tol=1e-6)
    for p in pts:  # every point lies on the overlap (not in the hole, not beside it)
        assert overlap.distToShape(Part.Vertex(Vector(*p)))[0] < 1e-6
    boundary = np.array([tuple(v.Point) for v in overlap.Vertexes])
    assert math.isclose(polygon_area_xy(pts), polygon_area_xy(boundary), rel_tol=1e-6)
    assert math.isclose(polygon_area_xy(pts), 2000.0, rel_tol=1e-6)

    part = res.assembly.parts[res.assembly.index("Plate")]
    assert math.isclose(part.volume, 80 * 40 * 5 - math.pi * 64 * 5, rel_tol=1e-6)
    assert math.isclose(part.mass, STEEL * part.volume * 1e-9, rel_tol=1e-12)
    assert math.isclose(float(res.contact_forces()[0].sum()), part.mass * G, rel_tol=1e-9)


# --------------------------------------------------------------------------- bad input


def _empty(doc):
    return [doc.Label]


def _only_shell(doc):
    skin = doc.addObject("Part::Feature", "Skin")
    skin.Shape = Part.Shell(Part.makeBox(5, 5, 5).Faces)
    return ["Skin", "shell"]


def _nothing_fixed(doc):
    add_box(doc, "Base", (50, 50, 5))
    add_box(doc, "Top", pos=(0, 0, 5))
    return ["fixed"]


def _zero_density(doc):
    add_floor(doc)
    block = add_box(doc, "Block")
    block.addProperty("App::PropertyFloat", "Density")
    block.Density = 0.0
    return ["Block", "Density"]


def _negative_mass(doc):
    add_floor(doc)
    block = add_box(doc, "Block")
    block.addProperty("App::PropertyFloat", "Mass")
    block.Mass = -2.0
    return ["Block", "Mass"]


def _overlapping(doc):
    add_floor(doc)
    add_box(doc, "Left", (20, 20, 20))
    add_box(doc, "Right", (20, 20, 20), (18, 0, 0))  # 2 mm into Left
    return ["Left", "Right"]


def _nan_placement(doc):
    add_floor(doc)
    add_box(doc, "Broken", placement=Placement(Vector(0, float("nan"), 0), Rotation()))
    return ["Broken"]


BAD_DOCUMENTS = {
    "empty": _empty,
    "only_a_shell": _only_shell,
    "nothing_fixed": _nothing_fixed,
    "zero_density": _zero_density,
    "negative_mass": _negative_mass,
    "overlapping_parts": _overlapping,
    "nan_placement": _nan_placement,
}


@pytest.mark.parametrize("case", sorted(BAD_DOCUMENTS))
def test_bad_document_raises_and_leaves_it_unchanged(case, doc, no_new_documents):
    words = BAD_DOCUMENTS[case](doc)
    doc.recompute()
    count = len(doc.Objects)
    before = snapshot(doc)
    with pytest.raises(InputError) as err:
        fx.analyze_path(doc)
    message = str(err.value)
    for word in words:
        assert word in message
    assert "Traceback" not in message
    assert len(doc.Objects) == count
    assert snapshot(doc) == before


def test_failing_fixture_leaves_document_unchanged(doc, no_new_documents):
    _overlapping(doc)
    doc.recompute()
    left = doc.getObject("Left")
    count, length, base = len(doc.Objects), float(left.Length), tuple(left.Placement.Base)
    before = snapshot(doc)
    with pytest.raises(InputError, match="Left.*Right|Right.*Left"):
        fx.fixture_path(doc, mode="robust")
    assert len(doc.Objects) == count
    assert float(left.Length) == length and tuple(left.Placement.Base) == base
    assert snapshot(doc) == before


def test_overlap_message_uses_labels(doc):
    _overlapping(doc)
    doc.getObject("Right").Label = "Right block"
    doc.recompute()
    with pytest.raises(InputError) as err:
        fx.analyze_path(doc)
    assert "Left" in str(err.value) and "Right block" in str(err.value)


def test_touching_is_not_overlapping(doc):
    add_floor(doc)
    add_box(doc, "Left", (20, 20, 20))
    add_box(doc, "Right", (20, 20, 20), (20, 0, 0))  # side by side, touching
    doc.recompute()
    res = fx.analyze_path(doc).analysis
    assert res.verdict != "unstable"
    kinds = sorted(c.kind for c in res.contacts)
    assert kinds == ["face", "face", "face"]


def save_new(tmp_path, filename, build):
    doc = new_document()
    try:
        build(doc)
        doc.recompute()
        path = tmp_path / filename
        doc.saveAs(str(path))
    finally:
        close(doc)
    return path


def test_nothing_fixed_raises_from_a_file(tmp_path):
    path = save_new(tmp_path, "loose.FCStd", _nothing_fixed)
    before = set(FreeCAD.listDocuments())
    try:
        with pytest.raises(InputError, match="nothing is fixed"):
            fx.analyze_path(str(path))
    finally:
        for name in set(FreeCAD.listDocuments()) - before:
            FreeCAD.closeDocument(name)


def test_failed_file_analysis_closes_its_document(tmp_path):
    path = save_new(tmp_path, "parts.FCStd", _overlapping)
    before = set(FreeCAD.listDocuments())
    try:
        with pytest.raises(InputError, match="overlap"):
            fx.analyze_path(str(path))
        leaked = set(FreeCAD.listDocuments()) - before
        fixed = save_new(tmp_path, "fixed.FCStd", lambda d: (
            add_floor(d), add_box(d, "Left", (20, 20, 20)), add_box(d, "Right", (20, 20, 20), (20, 0, 0))))
        path.write_bytes(fixed.read_bytes())  # the user corrects the file
        res = fx.analyze_path(str(path)).analysis
        assert res.verdict != "unstable"
        assert not leaked
    finally:
        for name in set(FreeCAD.listDocuments()) - before:
            FreeCAD.closeDocument(name)


def _garbage(tmp_path):
    path = tmp_path / "x.FCStd"
    path.write_bytes(bytes(range(256)) * 3)
    return path


def _text(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("not a model\n")
    return path


def _missing(tmp_path):
    return tmp_path / "does_not_exist.FCStd"


@pytest.mark.parametrize("make", [_garbage, _text, _missing], ids=["garbage_fcstd", "txt", "missing"])
def test_unreadable_file(make, tmp_path, no_new_documents):
    path = make(tmp_path)
    content = path.read_bytes() if path.exists() else None
    with pytest.raises(InputError) as err:
        fx.analyze_path(str(path))
    assert path.name in str(err.value)
    assert (path.read_bytes() if path.exists() else None) == content


def test_torus_on_floor_rests_on_its_whole_bottom_circle():
    """A torus touches a plane along a circle: the contact hull is that circle."""
    import FreeCAD as App

    import fixturing.api as fx

    doc = App.newDocument("TorusOnFloor")
    try:
        floor = doc.addObject("Part::Box", "Floor")
        floor.Length = floor.Width = 200
        floor.Height = 10
        floor.Placement.Base = App.Vector(-100, -100, -10)
        floor.addProperty("App::PropertyBool", "Fixed")
        floor.Fixed = True
        torus = doc.addObject("Part::Torus", "Torus")
        torus.Radius1, torus.Radius2 = 20, 5
        torus.Placement.Base = App.Vector(0, 0, 5)
        doc.recompute()
        res = fx.analyze_path(doc).analysis
        assert res.verdict == "neutral"  # slides and spins, but stands
        pts = np.vstack([c.points for c in res.contacts])
        radii = np.hypot(pts[:, 0], pts[:, 1])
        assert np.all(np.abs(pts[:, 2]) < 1e-6)
        assert radii.max() == pytest.approx(20.0, abs=0.5)  # the outer support circle
        angles = np.arctan2(pts[:, 1], pts[:, 0])
        assert np.ptp(angles) > 5.5  # all the way round
        total = sum(f.sum() for f in res.contact_forces())
        assert total == pytest.approx(res.assembly.parts[1].mass * 9.80665, rel=1e-6)
    finally:
        App.closeDocument(doc.Name)


def test_step_keeps_product_names_as_labels(tmp_path):
    """STEP parts are Solid1..N; their labels are the products' names, usable for --fixed."""
    import FreeCAD as App
    import Import

    import fixturing.api as fx

    doc = App.newDocument("StepNames")
    try:
        table = doc.addObject("Part::Box", "Table")
        table.Length = table.Width = 100
        table.Placement.Base = App.Vector(-50, -50, -10)
        cube = doc.addObject("Part::Box", "Cube")
        cube.Label = "My cube"
        doc.recompute()
        step = tmp_path / "two.step"
        Import.export([table, cube], str(step))
    finally:
        App.closeDocument(doc.Name)
    before = set(App.listDocuments())
    res = fx.analyze_path(step, fixed=["Table"]).analysis
    assert set(App.listDocuments()) == before  # the import document is closed again
    parts = {p.label: p for p in res.assembly.parts}
    assert set(parts) == {"Table", "My cube"}
    assert parts["Table"].fixed and not parts["My cube"].fixed
    assert sorted(p.name for p in res.assembly.parts) == ["Solid1", "Solid2"]
    assert res.verdict == "neutral"
    with pytest.raises(InputError, match="Nope"):
        fx.analyze_path(step, fixed=["Nope"])


def test_ball_in_a_corner_pocket_touches_floor_and_both_walls():
    """A sphere in a corner: three point contacts; pushed into the corner it stands."""
    import FreeCAD as App

    import fixturing.api as fx

    doc = App.newDocument("BallCorner")
    try:
        cube = doc.addObject("Part::Box", "Cube")
        cube.Length = cube.Width = cube.Height = 50
        tool = doc.addObject("Part::Box", "PocketTool")
        tool.Length = tool.Width = tool.Height = 25
        tool.Placement.Base = App.Vector(25, 25, 25)
        block = doc.addObject("Part::Cut", "Block")
        block.Base, block.Tool = cube, tool
        block.addProperty("App::PropertyBool", "Fixed")
        block.Fixed = True
        ball = doc.addObject("Part::Sphere", "Ball")
        ball.Radius = 10
        ball.Placement.Base = App.Vector(35, 35, 35)
        doc.recompute()
        res = fx.analyze_path(doc, gravity=(-3, -3, -9)).analysis
        normals = sorted(tuple(np.round(c.normal, 6)) for c in res.contacts)
        assert normals == [(0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0)]
        # Gravity pushes it into the corner: it stands, and only turning in
        # place (which moves no material) is left.
        assert res.verdict == "stable"
        assert "ball" in res.summary() or "own axis" in res.summary()
        fixture = fx.fixture_path(doc).synthesis  # robust: holds under small pushes
        assert fixture.ok, fixture.message
    finally:
        App.closeDocument(doc.Name)
