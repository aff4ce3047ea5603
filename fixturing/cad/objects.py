"""Document objects of the workbench's results.

Saved ``.FCStd`` files store the import path of these proxy classes
(``fixturing.cad.objects``): never move or rename them.  They need no GUI:
a document with a fixture opens and recomputes in ``freecadcmd``.
"""

from __future__ import annotations

import FreeCAD as App
import Part

RESULT_ROLE = "FixturingResult"


def _vec(v) -> App.Vector:
    return App.Vector(float(v[0]), float(v[1]), float(v[2]))


def pin_shape(point: App.Vector, normal: App.Vector, length: float, radius: float) -> Part.Shape:
    """A pin touching ``point`` and lying outside the part.

    ``normal`` points into the part; the pin's cone tip sits on the point
    and its shaft extends against the normal.
    """
    n = App.Vector(normal)
    if n.Length == 0:
        n = App.Vector(0, 0, 1)
    n.normalize()
    tip_len = min(length * 0.3, radius * 3.0)
    cone_base = point - n * tip_len
    cone = Part.makeCone(radius, radius * 0.15, tip_len, cone_base, n)
    shaft = Part.makeCylinder(radius * 0.6, length - tip_len, point - n * length, n)
    return shaft.fuse(cone).removeSplitter()


def arrow_shape(start: App.Vector, vector: App.Vector, radius: float) -> Part.Shape:
    """An arrow from ``start`` along ``vector`` (its length is the arrow's)."""
    length = vector.Length
    if length <= 0:
        return Part.Shape()
    d = App.Vector(vector)
    d.normalize()
    head = min(length * 0.35, radius * 5)
    shaft = Part.makeCylinder(radius, length - head, start, d)
    cone = Part.makeCone(radius * 2.5, 0.0, head, start + d * (length - head), d)
    return shaft.fuse(cone)


class _Proxy:
    """Common serialisation for the proxies (FreeCAD 0.20 and 1.x)."""

    TYPE = ""

    def __init__(self, obj=None):
        self.Type = self.TYPE
        if obj is not None:
            obj.Proxy = self

    def dumps(self):
        """State saved with the document (FreeCAD 0.21+)."""
        return {"Type": self.TYPE}

    def loads(self, state):
        """Restore the state saved by :meth:`dumps`."""
        self.Type = self.TYPE
        return None

    def __getstate__(self):
        return self.dumps()

    def __setstate__(self, state):
        self.loads(state)

    def onDocumentRestored(self, obj):
        """Re-attach after loading."""
        obj.Proxy = self


class FixtureProxy(_Proxy):
    """The group that holds one fixture result."""

    TYPE = "Fixturing::Fixture"

    def __init__(self, obj):
        super().__init__(obj)
        add = obj.addProperty
        add("App::PropertyString", "Role", "Fixturing", "Marks the workbench's result group")
        add("App::PropertyString", "Mode", "Fixturing", "Synthesis mode")
        add("App::PropertyString", "VerdictBefore", "Fixturing", "Stability without the fixture")
        add("App::PropertyString", "VerdictAfter", "Fixturing", "Stability with the fixture")
        add("App::PropertyString", "Summary", "Fixturing", "The result in words")
        add("App::PropertyBool", "Verified", "Fixturing", "The fixture passed verification")
        add("App::PropertyFloat", "TotalForce", "Fixturing", "Sum of fixel forces (N), gravity case")
        add("App::PropertyFloat", "GapTolerance", "Fixturing", "Contact gap tolerance used (mm)")
        obj.Role = RESULT_ROLE

    def execute(self, obj):
        """Nothing to compute: the children carry the geometry."""
        return None


class FixelProxy(_Proxy):
    """One fixel: a pin whose tip touches a face of a part."""

    TYPE = "Fixturing::Fixel"

    def __init__(self, obj):
        super().__init__(obj)
        add = obj.addProperty
        add("App::PropertyLink", "Part", "Fixel", "The part the fixel touches")
        add("App::PropertyString", "PartName", "Fixel", "Part name in the analysis")
        add("App::PropertyString", "SubPath", "Fixel", "Selection path of the part")
        add("App::PropertyString", "Face", "Fixel", "Face of the part (FaceN)")
        add("App::PropertyVector", "Point", "Fixel", "Contact point (mm)")
        add("App::PropertyVector", "Normal", "Fixel", "Force direction, into the part")
        add("App::PropertyFloat", "Force", "Fixel", "Force in the gravity case (N)")
        add("App::PropertyFloat", "PinLength", "Fixel", "Drawn pin length (mm)")
        add("App::PropertyFloat", "PinRadius", "Fixel", "Drawn pin radius (mm)")
        obj.setEditorMode("Point", 1)
        obj.setEditorMode("Normal", 1)
        obj.setEditorMode("Force", 1)

    def execute(self, obj):
        """Build the pin from the stored point and normal."""
        obj.Shape = pin_shape(obj.Point, obj.Normal, obj.PinLength, obj.PinRadius)


class MotionArrowProxy(_Proxy):
    """The fall-down motion of one part, as an arrow at its centre of mass."""

    TYPE = "Fixturing::MotionArrow"

    def __init__(self, obj):
        super().__init__(obj)
        add = obj.addProperty
        add("App::PropertyLink", "Part", "Motion", "The moving part")
        add("App::PropertyString", "PartName", "Motion", "Part name in the analysis")
        add("App::PropertyVector", "Start", "Motion", "Centre of mass (mm)")
        add("App::PropertyVector", "Velocity", "Motion", "Direction of the fall (normalised)")
        add("App::PropertyVector", "AngularVelocity", "Motion", "Rotation rate (rad per unit time)")
        add("App::PropertyFloat", "ArrowLength", "Motion", "Drawn length (mm)")
        add("App::PropertyFloat", "ArrowRadius", "Motion", "Drawn radius (mm)")

    def execute(self, obj):
        """Build the arrow from the stored start and direction."""
        v = App.Vector(obj.Velocity)
        if v.Length > 0:
            v.normalize()
        obj.Shape = arrow_shape(obj.Start, v * obj.ArrowLength, obj.ArrowRadius)
