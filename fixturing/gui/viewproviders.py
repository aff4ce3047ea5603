# SPDX-License-Identifier: LGPL-2.1-or-later
"""View providers of the result objects: icons, colours, double-click.

:func:`attach` gives a result group and its children their view
providers, colours the pins by force (blue for the smallest force, red for
the largest, grey for pins carrying no force) and paints the fall-down
arrows red.  The App side never calls it: the GUI command that writes a
result does, and the document observer of :func:`install` does for result
groups that appear otherwise -- written by a macro, or in a document
opened from a file saved without the GUI (``fixturing fixture --save``).

Saved documents name the proxy classes below by their import path: never
move or rename them.
"""

from __future__ import annotations

import FreeCAD as App

from . import colors, paths

FIXTURE_TYPE = "Fixturing::Fixture"
FIXEL_TYPE = "Fixturing::Fixel"
ARROW_TYPE = "Fixturing::MotionArrow"
MARKER_TYPE = "Fixturing::ContactMarker"

#: How pins are coloured: by their force, or by their friction utilisation.
BY_FORCE = "force"
BY_UTILISATION = "utilisation"


def _type(obj) -> str:
    return str(getattr(getattr(obj, "Proxy", None), "Type", ""))


def fixels_of(grp) -> list:
    """The fixel (pin) objects of a result group, in order."""
    return [o for o in getattr(grp, "Group", []) if _type(o) == FIXEL_TYPE]


def arrows_of(grp) -> list:
    """The fall-down arrow objects of a result group."""
    return [o for o in getattr(grp, "Group", []) if _type(o) == ARROW_TYPE]


def markers_of(grp) -> list:
    """The contact markers of a result group (in its ``Contacts`` sub-group)."""
    out = []
    for o in getattr(grp, "Group", []):
        if _type(o) == MARKER_TYPE:
            out.append(o)
        out.extend(c for c in getattr(o, "Group", []) or [] if _type(c) == MARKER_TYPE)
    return out


def _force(obj) -> float:
    from ..cad.objects import value_in

    return value_in(obj, "Force", "N")


def pin_force(pin) -> float:
    """A pin's force in N (a quantity, or a bare float in documents saved before units)."""
    return _force(pin)


def has_utilisation(grp) -> bool:
    """True when the result has friction utilisation (pins or contact markers)."""
    return bool(markers_of(grp)) or any("Utilisation" in p.PropertiesList for p in fixels_of(grp))


def utilisation_colors_of(objs) -> dict:
    """Object name -> utilisation colour (grey for objects without a utilisation)."""
    out = {}
    for o in objs:
        u = getattr(o, "Utilisation", None)
        out[o.Name] = colors.LOCATOR_GREY if u is None else colors.utilisation_color(float(u))
    return out


class _ViewProvider:
    """Common part of the view provider proxies (no state of their own)."""

    ICON = "Fixturing"

    def __init__(self, vobj=None):
        if vobj is not None:
            vobj.Proxy = self

    def attach(self, vobj):
        self.ViewObject = vobj
        self.Object = vobj.Object

    def getIcon(self):
        return paths.icon(self.ICON)

    def updateData(self, obj, prop):
        return None

    def onChanged(self, vobj, prop):
        return None

    def dumps(self):
        return None

    def loads(self, state):
        return None

    def __getstate__(self):
        return None

    def __setstate__(self, state):
        return None


class ViewProviderFixture(_ViewProvider):
    """The result group; double-click opens the synthesis task panel."""

    ICON = "Fixturing"

    def doubleClicked(self, vobj):
        from . import taskpanel

        taskpanel.open_panel(vobj.Object.Document)
        return True

    def setupContextMenu(self, vobj, menu):
        return None


class ViewProviderFixel(_ViewProvider):
    """A pin, coloured by its force."""

    ICON = "Fixturing_Fixel"


class ViewProviderContactMarker(_ViewProvider):
    """A contact between parts, coloured by its friction utilisation, drawn in front."""

    ICON = "Fixturing_Contact"

    def attach(self, vobj):
        super().attach(vobj)
        _draw_in_front(vobj)


class ViewProviderLoad(_ViewProvider):
    """A process load: an arrow whose tip touches the point of application."""

    ICON = "Fixturing_AddLoad"

    def attach(self, vobj):
        super().attach(vobj)
        _draw_in_front(vobj)


class ViewProviderFallArrow(_ViewProvider):
    """The fall-down motion of one part, drawn in front of the parts.

    The arrow starts at the part's centre of mass, inside the part: without
    depth test it stays visible through the part that falls.
    """

    ICON = "Fixturing_FallArrow"

    def attach(self, vobj):
        super().attach(vobj)
        _draw_in_front(vobj)


def _draw_in_front(vobj) -> None:
    """Switch the depth test off for one view provider's nodes."""
    try:
        from pivy import coin
    except ImportError:
        return
    root = getattr(vobj, "RootNode", None)
    if root is None:
        return
    for i in range(root.getNumChildren()):
        if isinstance(root.getChild(i), coin.SoDepthBuffer):
            return
    depth = coin.SoDepthBuffer()
    depth.test.setValue(False)
    root.insertChild(depth, 0)


def _set_proxy(obj, cls) -> None:
    vobj = getattr(obj, "ViewObject", None)
    if vobj is None:
        return
    if not isinstance(getattr(vobj, "Proxy", None), cls):
        cls(vobj)


def _paint(obj, color, transparency: int = 0, visible: bool = True) -> None:
    vobj = getattr(obj, "ViewObject", None)
    if vobj is None:
        return
    color = tuple(float(c) for c in color[:3])
    vobj.ShapeColor = color
    if "Transparency" in vobj.PropertiesList:
        vobj.Transparency = transparency
    if "LineColor" in vobj.PropertiesList:
        vobj.LineColor = tuple(0.35 * c for c in color)
    if "DisplayMode" in vobj.PropertiesList:
        try:
            vobj.DisplayMode = "Shaded"
        except Exception:  # noqa: BLE001 - older view providers lack the mode
            pass
    vobj.Visibility = visible


def pin_colors(grp) -> dict:
    """Object name -> colour of every pin of ``grp`` (from their Force)."""
    pins = fixels_of(grp)
    cols = colors.force_colors([_force(p) for p in pins])
    return {p.Name: c for p, c in zip(pins, cols)}


def force_range(grp):
    """(smallest, largest) non-zero pin force of ``grp``, or None."""
    return colors.force_range(_force(p) for p in fixels_of(grp))


def _attached(grp) -> bool:
    vobj = getattr(grp, "ViewObject", None)
    return vobj is not None and isinstance(getattr(vobj, "Proxy", None), ViewProviderFixture)


def attach_all(doc, only_new: bool = True) -> int:
    """Attach view providers to the result groups of ``doc``.

    Parameters
    ----------
    doc : App.Document
    only_new : bool
        Skip groups that already have their view provider (keeps what the
        user changed since, such as an arrow made visible).

    Returns
    -------
    int
        The groups attached.
    """
    from ..cad.objects import RESULT_ROLE

    count = 0
    attach_loads(doc)
    for obj in list(getattr(doc, "Objects", []) or []):
        if getattr(obj, "Role", "") != RESULT_ROLE:
            continue
        if only_new and _attached(obj):
            continue
        attach(obj)
        count += 1
    return count


class _ResultObserver:
    """App document observer: result groups get view providers when they appear.

    A recompute ends every write of a result; a document opened from a file
    is handled once its loading is done (the next turn of the event loop).
    """

    def slotRecomputedDocument(self, doc):  # noqa: N802 - FreeCAD's slot name
        try:
            attach_all(doc)
        except Exception:  # noqa: BLE001 - never break a recompute for colours
            pass

    def slotCreatedDocument(self, doc):  # noqa: N802 - FreeCAD's slot name
        name = doc.Name
        try:
            from PySide import QtCore
        except ImportError:
            return
        QtCore.QTimer.singleShot(0, lambda: _attach_by_name(name))


def _attach_by_name(name: str) -> None:
    doc = App.listDocuments().get(name)
    if doc is not None:
        try:
            attach_all(doc)
        except Exception:  # noqa: BLE001 - cosmetic only
            pass


_OBSERVER: _ResultObserver | None = None


def install() -> bool:
    """Register the document observer once (GUI only); True if it is active."""
    global _OBSERVER
    if not App.GuiUp:
        return False
    if _OBSERVER is None:
        _OBSERVER = _ResultObserver()
        App.addDocumentObserver(_OBSERVER)
        for doc in App.listDocuments().values():
            attach_all(doc)
    return True


def attach_loads(doc) -> int:
    """Give the document's load objects their view provider and colour; returns how many."""
    from ..cad.loadobjects import load_objects

    count = 0
    for obj in load_objects(doc):
        vobj = getattr(obj, "ViewObject", None)
        if vobj is None or isinstance(getattr(vobj, "Proxy", None), ViewProviderLoad):
            continue
        _set_proxy(obj, ViewProviderLoad)
        _paint(obj, colors.LOAD_BROWN)
        count += 1
    return count


def paint_pins(grp, by: str = BY_FORCE) -> dict:
    """Colour the pins of ``grp`` by force or by friction utilisation; returns name -> colour."""
    pins = fixels_of(grp)
    if by == BY_UTILISATION and any("Utilisation" in p.PropertiesList for p in pins):
        painted = utilisation_colors_of(pins)
    else:
        painted = pin_colors(grp)
    for obj in pins:
        _paint(obj, painted.get(obj.Name, colors.LOCATOR_GREY))
    return painted


def attach(grp, run=None) -> None:
    """Give a result group's objects their view providers and colours.

    Parameters
    ----------
    grp : App.DocumentObject
        A group made by :func:`fixturing.cad.results.write_results`.
    run : fixturing.api.Run, optional
        Not needed: colours come from the pins' ``Force`` properties, so
        the same call recolours a result read back from a file.
    """
    if not App.GuiUp or grp is None:
        return
    _set_proxy(grp, ViewProviderFixture)
    painted = pin_colors(grp)
    # With pins, the fall-down arrows (the motion without the fixture) are
    # hidden at first; "Show fall-down motion" still animates it.
    show_arrows = not painted
    for obj in getattr(grp, "Group", []):
        kind = _type(obj)
        if kind == FIXEL_TYPE:
            _set_proxy(obj, ViewProviderFixel)
            _paint(obj, painted.get(obj.Name, colors.LOCATOR_GREY))
        elif kind == ARROW_TYPE:
            _set_proxy(obj, ViewProviderFallArrow)
            _paint(obj, colors.ARROW_RED, visible=show_arrows)
    for obj in markers_of(grp):
        _set_proxy(obj, ViewProviderContactMarker)
        _paint(obj, colors.utilisation_color(float(getattr(obj, "Utilisation", 0.0))))
