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


def add_properties(obj, group: str, properties, read_only=(), missing_only: bool = False) -> None:
    """Add properties to a document object, in the order given.

    Parameters
    ----------
    obj : App.DocumentObject
    group : str
        The property group (the editor's section) of all of them.
    properties : sequence of (str, str, str)
        ``(type, name, tooltip)``, e.g. ``("App::PropertyForce", "Force", "Force in the gravity case")``.
    read_only : sequence of str
        Names shown read-only in the property editor (editor mode 1).
    missing_only : bool
        Skip the names the object has already (results of older documents).
    """
    for kind, name, tip in properties:
        if not (missing_only and name in obj.PropertiesList):
            obj.addProperty(kind, name, group, tip)
    for name in read_only:
        obj.setEditorMode(name, 1)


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
        add_properties(obj, "Fixturing", (
            ("App::PropertyString", "Role", "Marks the workbench's result group"),
            ("App::PropertyString", "Mode", "Synthesis mode"),
            ("App::PropertyString", "VerdictBefore", "Stability without the fixture"),
            ("App::PropertyString", "VerdictAfter", "Stability with the fixture"),
            ("App::PropertyString", "Summary", "The result in words"),
            ("App::PropertyBool", "Verified", "The fixture passed verification"),
            ("App::PropertyForce", "TotalForce", "Sum of fixel forces, gravity case"),
            ("App::PropertyLength", "GapTolerance", "Contact gap tolerance used")))
        obj.Role = RESULT_ROLE

    def execute(self, obj):
        """Nothing to compute: the children carry the geometry."""
        return None


class FixelProxy(_Proxy):
    """One fixel: a pin whose tip touches a face of a part."""

    TYPE = "Fixturing::Fixel"

    def __init__(self, obj):
        super().__init__(obj)
        add_properties(obj, "Fixel", (
            ("App::PropertyLink", "Part", "The part the fixel touches"),
            ("App::PropertyString", "PartName", "Part name in the analysis"),
            ("App::PropertyString", "SubPath", "Selection path of the part"),
            ("App::PropertyString", "Face", "Face of the part (FaceN)"),
            ("App::PropertyVector", "Point", "Contact point (mm)"),
            ("App::PropertyVector", "Normal", "Force direction, into the part"),
            ("App::PropertyForce", "Force", "Force in the gravity case"),
            ("App::PropertyLength", "PinLength", "Drawn pin length"),
            ("App::PropertyLength", "PinRadius", "Drawn pin radius")),
            read_only=("Point", "Normal", "Force"))

    def execute(self, obj):
        """Build the pin from the stored point and normal."""
        obj.Shape = pin_shape(obj.Point, obj.Normal, value_in(obj, "PinLength", "mm"),
                              value_in(obj, "PinRadius", "mm"))


class MotionArrowProxy(_Proxy):
    """The fall-down motion of one part, as an arrow at its centre of mass."""

    TYPE = "Fixturing::MotionArrow"

    def __init__(self, obj):
        super().__init__(obj)
        add_properties(obj, "Motion", (
            ("App::PropertyLink", "Part", "The moving part"),
            ("App::PropertyString", "PartName", "Part name in the analysis"),
            ("App::PropertyVector", "Start", "Centre of mass (mm)"),
            ("App::PropertyVector", "Velocity", "Direction of the fall (normalised)"),
            ("App::PropertyVector", "AngularVelocity", "Rotation rate (rad per unit time)"),
            ("App::PropertyLength", "ArrowLength", "Drawn length"),
            ("App::PropertyLength", "ArrowRadius", "Drawn radius")))

    def execute(self, obj):
        """Build the arrow from the stored start and direction."""
        v = App.Vector(obj.Velocity)
        if v.Length > 0:
            v.normalize()
        obj.Shape = arrow_shape(obj.Start, v * value_in(obj, "ArrowLength", "mm"),
                                value_in(obj, "ArrowRadius", "mm"))


def add_friction_properties(obj) -> None:
    """Give a fixel the friction properties of a result with friction."""
    add_properties(obj, "Fixel", (
        ("App::PropertyFloat", "Friction", "Coefficient of friction at the tip"),
        ("App::PropertyForce", "NormalForce",
         "Normal force of the equilibrium the utilisation is taken from (the synthesis' "
         "gravity case: Force)"),
        ("App::PropertyForce", "TangentialForce", "Tangential force in that equilibrium"),
        ("App::PropertyFloat", "Utilisation", "Friction utilisation |f_t| / (mu f_n): 1 is about to slip")),
        read_only=("Friction", "NormalForce", "TangentialForce", "Utilisation"), missing_only=True)


class ContactMarkerProxy(_Proxy):
    """A contact between two parts, marked by a ball coloured by its friction utilisation."""

    TYPE = "Fixturing::ContactMarker"

    def __init__(self, obj):
        super().__init__(obj)
        add_properties(obj, "Contact", (
            ("App::PropertyString", "PartA", "Part the force acts on"),
            ("App::PropertyString", "PartB", "The other part"),
            ("App::PropertyVector", "Point", "Centre of the contact points (mm)"),
            ("App::PropertyVector", "Normal", "Contact normal, into PartA"),
            ("App::PropertyFloat", "Friction", "Coefficient of friction"),
            ("App::PropertyForce", "NormalForce", "Normal force in the gravity case"),
            ("App::PropertyForce", "TangentialForce", "Tangential force in the gravity case"),
            ("App::PropertyFloat", "Utilisation",
             "Friction utilisation |f_t| / (mu f_n) of the most used point: 1 is about to slip"),
            ("App::PropertyLength", "MarkerRadius", "Drawn radius")),
            read_only=("Point", "Normal", "Friction", "NormalForce", "TangentialForce", "Utilisation"))

    def execute(self, obj):
        """A ball at the contact's centre."""
        r = max(value_in(obj, "MarkerRadius", "mm"), 1e-6)
        obj.Shape = Part.makeSphere(r, App.Vector(obj.Point))
