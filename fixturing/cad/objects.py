"""Document objects of the workbench's results.

Saved ``.FCStd`` files store the import path of these proxy classes
(``fixturing.cad.objects``): never move or rename them.  They need no GUI:
a document with a fixture opens and recomputes in ``freecadcmd``.
"""

from __future__ import annotations

import FreeCAD as App
import Part

RESULT_ROLE = "FixturingResult"

#: Properties that documents saved before units were used stored as bare
#: floats (N and mm): {name: (new type, unit)}.  :func:`migrate_units`
#: converts them when such a document is opened.
UNIT_PROPERTIES = {
    "Force": ("App::PropertyForce", "N"),
    "TangentialForce": ("App::PropertyForce", "N"),
    "NormalForce": ("App::PropertyForce", "N"),
    "TotalForce": ("App::PropertyForce", "N"),
    "PinLength": ("App::PropertyLength", "mm"),
    "PinRadius": ("App::PropertyLength", "mm"),
    "ArrowLength": ("App::PropertyLength", "mm"),
    "ArrowRadius": ("App::PropertyLength", "mm"),
    "GapTolerance": ("App::PropertyLength", "mm"),
    "MarkerRadius": ("App::PropertyLength", "mm"),
}


def quantity(value: float, unit: str):
    """A FreeCAD quantity of ``value`` in ``unit`` (``N``, ``mm``).

    FreeCAD's base unit of force is the millinewton (kg mm / s^2): a bare
    float assigned to an ``App::PropertyForce`` would be read as mN.
    """
    return App.Units.Quantity(f"{float(value)!r} {unit}")


def value_in(obj, name: str, unit: str, default: float = 0.0) -> float:
    """A property's value in ``unit``, whether it is a quantity or a bare float (N, mm).

    Parameters
    ----------
    obj : App.DocumentObject
    name : str
    unit : str
        ``N`` or ``mm``.
    default : float
        When the object has no such property.
    """
    v = getattr(obj, name, None)
    if v is None:
        return float(default)
    if hasattr(v, "getValueAs"):
        return float(v.getValueAs(unit))
    return float(v)


def set_value(obj, name: str, value: float) -> None:
    """Set a property of :data:`UNIT_PROPERTIES` from N or mm (floats in old documents)."""
    kind = obj.getTypeIdOfProperty(name)
    unit = UNIT_PROPERTIES[name][1]
    setattr(obj, name, quantity(value, unit) if kind == UNIT_PROPERTIES[name][0] else float(value))


def migrate_units(obj) -> list[str]:
    """Turn bare-float properties of an old document into force and length properties.

    The value is kept (N and mm), and so are the property's group, tooltip
    and editor mode.

    Returns
    -------
    list of str
        The properties converted.
    """
    done = []
    for name, (kind, unit) in UNIT_PROPERTIES.items():
        if name not in obj.PropertiesList or obj.getTypeIdOfProperty(name) != "App::PropertyFloat":
            continue
        value = float(getattr(obj, name))
        group = obj.getGroupOfProperty(name) or "Fixturing"
        tip = obj.getDocumentationOfProperty(name) or ""
        mode = obj.getEditorMode(name)
        obj.removeProperty(name)
        obj.addProperty(kind, name, group, tip)
        setattr(obj, name, quantity(value, unit))
        if mode:
            obj.setEditorMode(name, mode)
        done.append(name)
    return done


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
        """Re-attach after loading; bare floats of old documents become quantities."""
        obj.Proxy = self
        migrate_units(obj)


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
        add("App::PropertyForce", "TotalForce", "Fixturing", "Sum of fixel forces, gravity case")
        add("App::PropertyLength", "GapTolerance", "Fixturing", "Contact gap tolerance used")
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
        add("App::PropertyForce", "Force", "Fixel", "Force in the gravity case")
        add("App::PropertyLength", "PinLength", "Fixel", "Drawn pin length")
        add("App::PropertyLength", "PinRadius", "Fixel", "Drawn pin radius")
        obj.setEditorMode("Point", 1)
        obj.setEditorMode("Normal", 1)
        obj.setEditorMode("Force", 1)

    def execute(self, obj):
        """Build the pin from the stored point and normal."""
        obj.Shape = pin_shape(obj.Point, obj.Normal, value_in(obj, "PinLength", "mm"),
                              value_in(obj, "PinRadius", "mm"))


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
        add("App::PropertyLength", "ArrowLength", "Motion", "Drawn length")
        add("App::PropertyLength", "ArrowRadius", "Motion", "Drawn radius")

    def execute(self, obj):
        """Build the arrow from the stored start and direction."""
        v = App.Vector(obj.Velocity)
        if v.Length > 0:
            v.normalize()
        obj.Shape = arrow_shape(obj.Start, v * value_in(obj, "ArrowLength", "mm"),
                                value_in(obj, "ArrowRadius", "mm"))


def add_friction_properties(obj) -> None:
    """Give a fixel the friction properties of a result with friction."""
    add = obj.addProperty
    if "Friction" not in obj.PropertiesList:
        add("App::PropertyFloat", "Friction", "Fixel", "Coefficient of friction at the tip")
    if "NormalForce" not in obj.PropertiesList:
        add("App::PropertyForce", "NormalForce", "Fixel",
            "Normal force of the equilibrium the utilisation is taken from (the synthesis' "
            "gravity case: Force)")
    if "TangentialForce" not in obj.PropertiesList:
        add("App::PropertyForce", "TangentialForce", "Fixel", "Tangential force in that equilibrium")
    if "Utilisation" not in obj.PropertiesList:
        add("App::PropertyFloat", "Utilisation", "Fixel",
            "Friction utilisation |f_t| / (mu f_n): 1 is about to slip")
    for name in ("Friction", "NormalForce", "TangentialForce", "Utilisation"):
        obj.setEditorMode(name, 1)


class ContactMarkerProxy(_Proxy):
    """A contact between two parts, marked by a ball coloured by its friction utilisation."""

    TYPE = "Fixturing::ContactMarker"

    def __init__(self, obj):
        super().__init__(obj)
        add = obj.addProperty
        add("App::PropertyString", "PartA", "Contact", "Part the force acts on")
        add("App::PropertyString", "PartB", "Contact", "The other part")
        add("App::PropertyVector", "Point", "Contact", "Centre of the contact points (mm)")
        add("App::PropertyVector", "Normal", "Contact", "Contact normal, into PartA")
        add("App::PropertyFloat", "Friction", "Contact", "Coefficient of friction")
        add("App::PropertyForce", "NormalForce", "Contact", "Normal force in the gravity case")
        add("App::PropertyForce", "TangentialForce", "Contact", "Tangential force in the gravity case")
        add("App::PropertyFloat", "Utilisation", "Contact",
            "Friction utilisation |f_t| / (mu f_n) of the most used point: 1 is about to slip")
        add("App::PropertyLength", "MarkerRadius", "Contact", "Drawn radius")
        for name in ("Point", "Normal", "Friction", "NormalForce", "TangentialForce", "Utilisation"):
            obj.setEditorMode(name, 1)

    def execute(self, obj):
        """A ball at the contact's centre."""
        r = max(value_in(obj, "MarkerRadius", "mm"), 1e-6)
        obj.Shape = Part.makeSphere(r, App.Vector(obj.Point))
