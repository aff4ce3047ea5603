"""The marks a document puts on its parts: fixed or not, mass, friction.

A mark is a property of a part's object, or of a container or link above
it (the most specific one wins), or a joint elsewhere in the document:

* ``Fixed`` (bool, this workbench), ``fixedPosition`` (bool, A2plus) and
  FreeCAD 1.0 grounded joints (``ObjectToGround``) fix what the object
  shows; so do the names given with ``--fixed`` (:func:`fixed_flags`, the
  one place that checks them).
* ``Mass`` (kg) is the mass of everything its object shows, split by
  volume over its solids; ``Density`` (kg/m^3) applies to each solid;
  otherwise the default density does (:func:`masses`).
* ``Friction`` (a dimensionless coefficient) is read by :func:`frictions`.

To add a mark, add a reader function here that walks :func:`owners` and
reads values with :func:`flag` or :func:`number`, add its result to
:class:`Marks` and fill it in :func:`read_marks`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from fixturing.core.errors import InputError

from .assembly import welded_to_ground
from .tree import SolidRecord, display_name, link_values, property_names

from . import import_freecad

FreeCAD = import_freecad()

#: Density of steel in kg/m^3, the default for objects without Mass/Density.
DEFAULT_DENSITY = 7850.0

#: Boolean properties that fix what their object shows: this workbench's
#: own and A2plus'.
FIXED_PROPERTIES: tuple[str, ...] = ("Fixed", "fixedPosition")

#: Property of a FreeCAD 1.0 grounded joint naming the grounded object.
GROUNDED_PROPERTY = "ObjectToGround"

#: Property holding a Coulomb friction coefficient.
FRICTION_PROPERTY = "Friction"


@dataclass
class Marks:
    """What the marks say about each record, in record order.

    Attributes
    ----------
    fixed : list of bool
        The part does not move.
    masses : list of float
        Mass in kg (0 for a fixed part whose mass cannot be read).
    friction : list of float or None
        The ``Friction`` coefficient of the part, None where none is set.
    fixed_by : list of str
        Why each part is fixed, in words ("" for a movable part; see
        :func:`fixed_reasons`); empty when not known.
    """

    fixed: list[bool] = field(default_factory=list)
    masses: list[float] = field(default_factory=list)
    friction: list[float | None] = field(default_factory=list)
    fixed_by: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- values


def number(value: Any, unit: str, obj: Any, prop: str) -> float:
    """Convert a float, int, string or FreeCAD Quantity to a float in ``unit``.

    Parameters
    ----------
    value : float, int, str or FreeCAD.Units.Quantity
        The property's value.  A dimensionless quantity is taken as is.
    unit : str
        The unit wanted, e.g. ``"kg"`` or ``"kg/m^3"``.
    obj : App.DocumentObject
        The object holding the property (for messages).
    prop : str
        The property's name (for messages).

    Returns
    -------
    float
        The value in ``unit``.

    Raises
    ------
    InputError
        Naming ``obj`` and ``prop`` when the value is not a number or not
        expressible in ``unit``.
    """
    if isinstance(value, bool):
        raise InputError(f"{display_name(obj)}: {prop} must be a number, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            value = FreeCAD.Units.Quantity(value)
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{display_name(obj)}: {prop} {value!r} is not a quantity") from exc
    if hasattr(value, "Value"):
        unit_obj = getattr(value, "Unit", None)
        try:
            dimensionless = unit_obj is None or unit_obj == FreeCAD.Units.Unit()
        except Exception:  # noqa: BLE001
            dimensionless = False
        if dimensionless:
            return float(value.Value)
        try:
            return float(value.getValueAs(unit))
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{display_name(obj)}: {prop} {value} cannot be expressed in {unit}") from exc
    raise InputError(f"{display_name(obj)}: {prop} must be a number, got {value!r}")


def _positive(value: float, obj: Any, prop: str, unit: str) -> float:
    """Return ``value`` or raise InputError naming ``obj`` if it is not > 0."""
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{display_name(obj)}: {prop} must be positive, got {value!r} {unit}")
    return value


def flag(obj: Any, prop: str) -> bool:
    """Truth value of a boolean property, False when it does not exist.

    Parameters
    ----------
    obj : App.DocumentObject
    prop : str

    Returns
    -------
    bool
    """
    if prop not in property_names(obj):
        return False
    try:
        value = getattr(obj, prop)
    except Exception:  # noqa: BLE001
        return False
    return parse_bool(value, obj, prop)


_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0", "")


def parse_bool(value: Any, obj: Any, prop: str) -> bool:
    """A bool-like property value, parsed strictly (the string "False" is false).

    Parameters
    ----------
    value : Any
        ``True``/``False``, the integers 0 and 1, or one of the strings
        true/false, yes/no, on/off, 1/0 (any case, empty = false).
    obj : App.DocumentObject
        For the message.
    prop : str

    Returns
    -------
    bool

    Raises
    ------
    InputError
        Any other value, naming the object and the property.
    """
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    if isinstance(value, float) and value in (0.0, 1.0):
        return bool(value)
    if isinstance(value, str):
        text = value.strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
    raise InputError(f"{display_name(obj)}: {prop} must be true or false, got {value!r}")


def owners(rec: SolidRecord) -> list[tuple[Any, tuple]]:
    """Objects whose properties apply to a record, most specific first.

    Parameters
    ----------
    rec : SolidRecord

    Returns
    -------
    list of (App.DocumentObject, tuple)
        Each entry is ``(object, key)``; ``key`` identifies the instance
        (its position in the tree), so that a ``Mass`` on one object is
        shared by exactly the solids shown through that instance.
    """
    if not rec.entries:
        return [(o, (o.Name, ())) for o in reversed(rec.chain)]
    result: list[tuple[Any, tuple]] = []
    tokens = [t for t, _ in rec.entries]
    for i in range(len(rec.entries) - 1, -1, -1):
        key = tuple(tokens[: i + 1])
        for obj in rec.entries[i][1]:
            if obj is not None:
                result.append((obj, (obj.Name, key)))
    return result


def _key(obj: Any) -> tuple[str, str]:
    """Document-wide identity of an object: ``(document name, object name)``."""
    return (obj.Document.Name, obj.Name)


def check_density(density: float) -> float:
    """Validate the default density.

    Parameters
    ----------
    density : float
        kg/m^3.

    Returns
    -------
    float
        The density, kg/m^3.

    Raises
    ------
    InputError
        If it is not a positive finite number.
    """
    try:
        d = float(density)
    except (TypeError, ValueError) as exc:
        raise InputError(f"density must be a number in kg/m^3, got {density!r}") from exc
    if not (math.isfinite(d) and d > 0):
        raise InputError(f"density must be positive, got {density!r} kg/m^3")
    return d


def volume(rec: SolidRecord) -> float:
    """Signed volume (mm^3) of a record's solid, computed once.

    Parameters
    ----------
    rec : SolidRecord

    Returns
    -------
    float
    """
    if rec.volume is None:
        rec.volume = float(rec.solid.Volume)
    return rec.volume


# --------------------------------------------------------------------------- fixed


def grounded(doc: Any) -> set[tuple[str, str]]:
    """Objects grounded by FreeCAD 1.0 grounded joints.

    Parameters
    ----------
    doc : App.Document or None

    Returns
    -------
    set of (str, str)
        ``(document name, object name)`` of every ``ObjectToGround``, and
        of every object held to one by a Fixed joint or a rigid
        sub-assembly (:func:`fixturing.cad.assembly.welded_to_ground`).
    """
    return set(grounded_by(doc))


def grounded_by(doc: Any) -> dict[tuple[str, str], str]:
    """What grounds each grounded object, in words (see :func:`grounded`).

    Parameters
    ----------
    doc : App.Document or None

    Returns
    -------
    dict
        ``(document name, object name)`` to ``"grounded joint NAME"`` or
        ``"a Fixed joint or rigid sub-assembly to a grounded part"``.
    """
    direct: dict[tuple[str, str], str] = {}
    if doc is None:
        return direct
    for obj in doc.Objects:
        if GROUNDED_PROPERTY not in property_names(obj):
            continue
        target = getattr(obj, GROUNDED_PROPERTY, None)
        for t in link_values(target):
            direct.setdefault(_key(t), f"grounded joint {display_name(obj)}")
    if not direct:
        return direct
    welded = welded_to_ground(doc, set(direct))
    return {k: direct.get(k, "a Fixed joint or rigid sub-assembly to a grounded part") for k in welded}


def _name_keys(records: list[SolidRecord]) -> tuple[list[set[str]], list[set[str]]]:
    """Names that select each record: in the tree, and only behind links."""
    tree_keys: list[set[str]] = []
    shown_keys: list[set[str]] = []
    for r in records:
        tree = {r.name, r.label, r.name.split("#")[0]}
        shown: set[str] = set()
        for _, objs in r.entries:
            for j, o in enumerate(objs):
                if o is not None:
                    (tree if j == 0 else shown).update((o.Name, o.Label))
        tree_keys.append(tree)
        shown_keys.append(shown - tree)
    return tree_keys, shown_keys


def fixed_flags(records: list[SolidRecord], doc: Any | None = None,
                fixed_names: Sequence[str] = ()) -> list[bool]:
    """Fixed flag of every record: its marks, then the names given.

    Parameters
    ----------
    records, doc, fixed_names
        As for :func:`fixed_reasons`, whose reasons these flags are.

    Returns
    -------
    list of bool

    Raises
    ------
    InputError
        As :func:`fixed_reasons` does.
    """
    return [bool(r) for r in fixed_reasons(records, doc, fixed_names)]


#: What a true ``FIXED_PROPERTIES`` entry is called in messages.
_PROPERTY_WORDS = {"Fixed": "Fixed property", "fixedPosition": "A2plus fixedPosition"}


def _own_reason(rec: SolidRecord, objs: list, ground: dict) -> str:
    """Why the document fixes one record, or "" (its own object first, then above it)."""
    for o in objs:
        for p in FIXED_PROPERTIES:
            if flag(o, p):
                whose = "" if o is rec.obj else f" of {display_name(o)}"
                return f"{_PROPERTY_WORDS.get(p, p)}{whose}"
    for o in objs:
        why = ground.get(_key(o))
        if why:
            return why if o is rec.obj else f"{why} (on {display_name(o)})"
    return ""


def fixed_reasons(records: list[SolidRecord], doc: Any | None = None,
                  fixed_names: Sequence[str] = ()) -> list[str]:
    """Why every record is fixed, in words; "" for a part that may move.

    Parameters
    ----------
    records : list of SolidRecord
    doc : App.Document, optional
        The document, for its grounded joints (None for shape files).
    fixed_names : sequence of str
        Extra fixed parts, by part name, object Name or Label.  A name of
        an object in the tree fixes what that object shows; a name found
        only behind links (a hidden original) fixes every copy.

    Returns
    -------
    list of str
        ``"Fixed property"``, ``"Fixed property of Assembly"``,
        ``"A2plus fixedPosition"``, ``"grounded joint GroundedJoint"``, ...
        and ``"--fixed"`` for the names given.

    Raises
    ------
    InputError
        For a name that selects no record, listing the names available.
    """
    ground = grounded_by(doc)
    reasons = [_own_reason(r, [o for o, _ in owners(r)], ground) for r in records]
    wanted = [str(n) for n in (fixed_names or ())]
    if not wanted:
        return reasons
    tree_keys, shown_keys = _name_keys(records)
    unknown = []
    for n in wanted:
        hits = [i for i, keys in enumerate(tree_keys) if n in keys]
        if not hits:  # only shown through links: fix every copy
            hits = [i for i, keys in enumerate(shown_keys) if n in keys]
        if not hits:
            unknown.append(n)
        for i in hits:
            reasons[i] = reasons[i] or "--fixed"
    if unknown:
        available = ", ".join(sorted({r.name for r in records} | {r.label for r in records}))
        raise InputError(
            f"unknown part name(s) for fixed: {', '.join(unknown)}; available: {available}"
        )
    return reasons


# --------------------------------------------------------------------------- mass


def masses(records: list[SolidRecord], fixed: list[bool], density: float) -> list[float]:
    """Mass (kg) of every record from Mass / Density properties or ``density``.

    Parameters
    ----------
    records : list of SolidRecord
    fixed : list of bool
        Fixed parts never fail on mass: an invalid value gives them 0.
    density : float
        kg/m^3 for solids without ``Mass`` or ``Density``.

    Returns
    -------
    list of float

    Raises
    ------
    InputError
        For a non-positive or non-numeric ``Mass``/``Density`` of a part
        that is not fixed, naming its object.
    """
    volumes = [abs(volume(r)) for r in records]
    owner_lists = [owners(r) for r in records]
    # Total volume per Mass holder instance, for splitting a Mass by volume.
    share: dict[tuple, float] = {}
    holders: list[tuple | None] = []
    for own, vol in zip(owner_lists, volumes):
        holder = None
        for obj, key in own:
            props = property_names(obj)
            if "Mass" in props:
                holder = key
                break
            if "Density" in props:
                break
        holders.append(holder)
        if holder is not None:
            share[holder] = share.get(holder, 0.0) + vol
    result = []
    for own, vol, holder, is_fixed in zip(owner_lists, volumes, holders, fixed):
        try:
            result.append(_mass_of(own, vol, holder, share, density))
        except InputError:
            if is_fixed:
                result.append(0.0)
            else:
                raise
    return result


def _mass_of(own: list, vol: float, holder: tuple | None, share: dict, density: float) -> float:
    """Mass of one solid from the first owner with ``Mass`` or ``Density``."""
    for obj, key in own:
        props = property_names(obj)
        if "Mass" in props and key == holder:
            total = _positive(number(obj.Mass, "kg", obj, "Mass"), obj, "Mass", "kg")
            whole = share.get(holder, vol)
            return total * (vol / whole if whole > 0 else 1.0)
        if "Density" in props:
            rho = _positive(number(obj.Density, "kg/m^3", obj, "Density"), obj, "Density", "kg/m^3")
            return rho * vol * 1e-9
    return density * vol * 1e-9


# --------------------------------------------------------------------------- friction


def frictions(records: list[SolidRecord]) -> list[float | None]:
    """The ``Friction`` coefficient of every record (None where none is set).

    The most specific object with the property decides, as for ``Mass``.

    Parameters
    ----------
    records : list of SolidRecord

    Returns
    -------
    list of float or None

    Raises
    ------
    InputError
        For a value that is not a finite non-negative number, naming the
        object.
    """
    result: list[float | None] = []
    for r in records:
        mu = None
        for obj, _ in owners(r):
            if FRICTION_PROPERTY in property_names(obj):
                mu = number(getattr(obj, FRICTION_PROPERTY), "", obj, FRICTION_PROPERTY)
                if not (math.isfinite(mu) and mu >= 0):
                    raise InputError(f"{display_name(obj)}: {FRICTION_PROPERTY} must be a "
                                     f"non-negative number, got {mu!r}")
                break
        result.append(mu)
    return result


# --------------------------------------------------------------------------- all of them


def read_marks(records: list[SolidRecord], doc: Any | None, fixed_names: Sequence[str],
               density: float) -> Marks:
    """Read every mark of every record.

    Parameters
    ----------
    records : list of SolidRecord
    doc : App.Document or None
        The document (grounded joints); None for shape files.
    fixed_names : sequence of str
        Extra fixed parts (see :func:`fixed_reasons`).
    density : float
        Default density, kg/m^3 (validated here).

    Returns
    -------
    Marks

    Raises
    ------
    InputError
        For a bad density, an unknown fixed name or an invalid mark.
    """
    rho = check_density(density)
    why = fixed_reasons(records, doc, fixed_names)
    fixed = [bool(w) for w in why]
    return Marks(fixed=fixed, masses=masses(records, fixed, rho), friction=frictions(records),
                 fixed_by=why)


__all__ = [
    "DEFAULT_DENSITY",
    "FIXED_PROPERTIES",
    "FRICTION_PROPERTY",
    "GROUNDED_PROPERTY",
    "Marks",
    "check_density",
    "fixed_flags",
    "fixed_reasons",
    "flag",
    "frictions",
    "grounded",
    "grounded_by",
    "masses",
    "number",
    "owners",
    "read_marks",
    "volume",
]
