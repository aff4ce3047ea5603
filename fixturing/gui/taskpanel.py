# SPDX-License-Identifier: LGPL-2.1-or-later
"""The task panel of fixture synthesis.

Three boxes in FreeCAD's task view:

* **Fixture synthesis** -- mode, gap tolerance, tip radius, clearance, the
  allowed approach sides, "fewest fixels", and the Run button;
* **Forbidden faces** -- faces where no fixel may go (added from the
  current 3-D selection);
* **Result** -- the verdict in words before and after the fixture, the
  pins with their forces (selecting a row selects the pin in the 3-D
  view) and the colour scale of the forces.

Every widget has an object name (``fixturing_...``) and the panel's
``run()`` is the Run button's slot, so scripts can drive the panel.
"""

from __future__ import annotations

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

from .. import actions
from ..cad import docsettings, preferences
from . import animation, colors, dialogs, paths, runner, selection
from . import viewproviders, workflow

_current = None

APPROACH_SIDES = (("below", "Below"), ("above", "Above"), ("sides", "Sides"))


def current():
    """The open synthesis task panel, or None.

    A panel whose dialog was closed other than by its own buttons (another
    task, the document closed) leaves a reference to deleted Qt widgets;
    it is dropped here instead of raising "Internal C++ object already
    deleted" in the next command that asks for it.
    """
    global _current
    if _current is not None and not _alive(_current):
        try:
            Gui.Selection.removeObserver(_current.observer)
        except Exception:  # noqa: BLE001 - already removed
            pass
        from . import preview

        preview.clear(_current.doc_name)
        _current = None
    return _current


def _alive(panel) -> bool:
    """True while the panel's dialog is open and its widgets exist."""
    if not Gui.Control.activeDialog():
        return False
    try:
        for widget in panel.form:
            widget.objectName()
    except RuntimeError:  # the C++ widget is gone
        return False
    return panel.doc_name in App.listDocuments()


def _int(flag) -> int:
    """An int from a Qt flag under PySide2 and PySide6."""
    try:
        return int(flag)
    except TypeError:
        return int(flag.value)


def open_panel(doc=None):
    """Open the panel for ``doc`` (the active document); returns it or None."""
    doc = doc or App.ActiveDocument
    if doc is None:
        return None
    panel = current()
    if panel is not None and panel.doc_name == doc.Name:
        return panel
    if Gui.Control.activeDialog():
        runner.tell("Fixturing", "Another task is open.",
                    "Close the open task panel first, then start the fixture synthesis again.",
                    warning=True)
        return None
    panel = SynthesisTaskPanel(doc)
    Gui.Control.showDialog(panel)
    return panel


class _Scale(QtGui.QWidget):
    """A colour scale: a gradient bar 16 px high, texts under it."""

    def __init__(self, name: str, parent=None):
        super().__init__(parent)
        self.setObjectName(name)
        self.setMinimumHeight(40)

    def sizeHint(self):
        return QtCore.QSize(120, 40)

    def minimumSizeHint(self):
        return QtCore.QSize(60, 40)

    def _paint_bar(self, painter, stops, filled: bool = True):
        """Paint the bar of colour ``stops`` (light grey when not ``filled``); the rectangle for the texts."""
        rect = self.rect().adjusted(1, 1, -1, -1)
        bar = QtCore.QRect(rect.left(), rect.top(), rect.width(), 16)
        gradient = QtGui.QLinearGradient(bar.left(), 0, bar.right(), 0)
        for t, c in stops:
            gradient.setColorAt(t, QtGui.QColor(colors.to_hex(c)))
        painter.setPen(QtGui.QPen(QtGui.QColor("#555555")))
        painter.setBrush(QtGui.QBrush(gradient if filled else QtGui.QColor("#dddddd")))
        painter.drawRect(bar)
        painter.setPen(QtGui.QPen(self.palette().color(QtGui.QPalette.WindowText)))
        return QtCore.QRect(rect.left(), bar.bottom() + 3, rect.width(), rect.height() - 19)


class ColorScale(_Scale):
    """The force colour scale: a gradient bar with the smallest and largest force."""

    def __init__(self, parent=None):
        super().__init__("fixturing_legend", parent)
        self.range = None

    def set_range(self, rng) -> None:
        self.range = rng
        self.setToolTip("" if rng is None else
                        f"Pin colours: blue {rng[0]:.4g} N ... red {rng[1]:.4g} N; grey: no load")
        self.update()

    def paintEvent(self, event):  # noqa: N802 - Qt's name
        painter = QtGui.QPainter(self)
        painter.setRenderHint(QtGui.QPainter.Antialiasing)
        text_rect = self._paint_bar(painter, colors.STOPS, filled=self.range is not None)
        if self.range is None:
            painter.drawText(text_rect, QtCore.Qt.AlignHCenter | QtCore.Qt.AlignTop, "no loaded pins")
        else:
            lo, hi = self.range
            painter.drawText(text_rect, QtCore.Qt.AlignLeft | QtCore.Qt.AlignTop, f"{lo:.4g} N")
            painter.drawText(text_rect, QtCore.Qt.AlignRight | QtCore.Qt.AlignTop, f"{hi:.4g} N")
        painter.end()


class UtilisationScale(_Scale):
    """The friction utilisation colour scale: 0 (no tangential load) to 1 (about to slip)."""

    def __init__(self, parent=None):
        super().__init__("fixturing_utilisation_legend", parent)
        self.setToolTip("Contact markers (and pins, when chosen) coloured by friction utilisation "
                        "|f_t| / (mu f_n): green unused, yellow half, red about to slip")

    def paintEvent(self, event):  # noqa: N802 - Qt's name
        painter = QtGui.QPainter(self)
        text_rect = self._paint_bar(painter, colors.UTILISATION_STOPS)
        painter.drawText(text_rect, QtCore.Qt.AlignLeft | QtCore.Qt.AlignTop, "0")
        painter.drawText(text_rect, QtCore.Qt.AlignHCenter | QtCore.Qt.AlignTop, "0.5")
        painter.drawText(text_rect, QtCore.Qt.AlignRight | QtCore.Qt.AlignTop, "1 slips")
        painter.end()


def _use_tip(pin) -> str:
    """Tooltip of a pin's utilisation: the equilibrium it comes from."""
    from ..cad.objects import value_in

    if "Utilisation" not in pin.PropertiesList:
        return ""
    fn, ft = value_in(pin, "NormalForce", "N"), value_in(pin, "TangentialForce", "N")
    return (f"Friction utilisation |f_t| / (mu f_n) = {float(pin.Utilisation):.3g} (1: about to slip), "
            f"mu {float(pin.Friction):.3g}, with {fn:.4g} N normal and {ft:.4g} N tangential in the "
            "gravity case")


def _html(text: str) -> str:
    from html import escape

    return escape(str(text))


def _box(name: str, title: str, icon: str):
    """A box of the panel (object name, title, icon) and its vertical layout."""
    w = QtGui.QWidget()
    w.setObjectName(name)
    w.setWindowTitle(title)
    w.setWindowIcon(QtGui.QIcon(paths.icon(icon)))
    return w, QtGui.QVBoxLayout(w)


def _label(name: str) -> QtGui.QLabel:
    """An empty word-wrapped label named ``name`` (filled in later)."""
    label = QtGui.QLabel("")
    label.setObjectName(name)
    label.setWordWrap(True)
    return label


def _button(text: str, name: str, slot, tip: str = "", icon: str = "") -> QtGui.QPushButton:
    """A push button named ``name`` that calls ``slot`` (with an icon of :mod:`paths` when given)."""
    button = QtGui.QPushButton(QtGui.QIcon(paths.icon(icon)), text) if icon else QtGui.QPushButton(text)
    button.setObjectName(name)
    if tip:
        button.setToolTip(tip)
    button.clicked.connect(slot)
    return button


def _swatch(color, size: int = 12) -> QtGui.QIcon:
    pix = QtGui.QPixmap(size, size)
    pix.fill(QtGui.QColor(colors.to_hex(color)))
    return QtGui.QIcon(pix)


class _SelectionObserver:
    """Keeps the pin table's selection in step with the 3-D selection."""

    def __init__(self, panel):
        self.panel = panel

    def _sync(self, *args):
        try:
            self.panel.sync_from_selection()
        except RuntimeError:  # the panel's widgets are gone
            pass

    addSelection = removeSelection = setSelection = clearSelection = _sync  # noqa: N815


class SynthesisTaskPanel:
    """Fixture synthesis: settings, forbidden faces, Run, result table."""

    def __init__(self, doc):
        global _current
        self.doc_name = doc.Name
        prefs = preferences.load()
        self.setup = self._build_setup(prefs)
        self.forbidden_box = self._build_forbidden()
        self.result_box = self._build_result()
        self.layouts_box = self._build_layouts()
        self.form = [self.setup, self.forbidden_box, self.result_box, self.layouts_box]
        self.layout_run = None
        for entry in docsettings.forbidden(doc):
            self._add_forbidden_item(entry)
        grp = actions.result_group(doc)
        if grp is not None:
            self.show_result(grp, actions.last_run(doc))
        else:
            self.before.setText("Not analysed yet: press Run to analyse the assembly "
                                "and synthesise a fixture.")
        self._selecting = False
        self.observer = _SelectionObserver(self)
        Gui.Selection.addObserver(self.observer)
        _current = self

    # ------------------------------------------------------------------ widgets

    @property
    def doc(self):
        return App.listDocuments().get(self.doc_name)

    def _build_setup(self, prefs) -> QtGui.QWidget:
        w, layout = _box("fixturing_setup", "Fixture synthesis", "Fixturing_Synthesize")
        # FreeCAD's combo view is about 260 px wide by default: labels go above
        # their fields when a row is too wide, and the long texts are tooltips.
        form = QtGui.QFormLayout()
        form.setRowWrapPolicy(QtGui.QFormLayout.WrapLongRows)
        self.mode = dialogs.mode_combo("fixturing_mode", loads=True)
        dialogs.set_mode(self.mode, str(prefs["mode"]))
        self.tolerance = dialogs.setting_spin("tolerance", "fixturing_tolerance",
                                              "Largest gap still counted as contact")
        self.tolerance.setValue(float(prefs["tolerance"]))
        self.tip_radius = dialogs.setting_spin("tip_radius", "fixturing_tip_radius", "Radius of a fixel's tip")
        self.tip_radius.setValue(float(prefs["tip_radius"]))
        self.clearance = dialogs.setting_spin("clearance", "fixturing_clearance",
                                              "Free length a fixel needs along the face normal")
        self.clearance.setValue(float(prefs["clearance"]))
        self.friction = dialogs.setting_spin("friction", "fixturing_friction_default",
                                             "Coefficient of friction of contacts whose "
                                             "parts have no Friction property")
        self.friction.setValue(float(prefs.get("friction", 0.0)))
        self.fixel_friction = dialogs.setting_spin("friction", "fixturing_fixel_friction",
                                                   "Coefficient of friction at the fixel tips")
        self.fixel_friction.setValue(float(prefs.get("fixel_friction", 0.0)))
        self._friction_prefs = (float(self.friction.value()), float(self.fixel_friction.value()))
        form.addRow("Mode:", self.mode)
        form.addRow("Gap:", self.tolerance)
        form.addRow("Tip radius:", self.tip_radius)
        form.addRow("Clearance:", self.clearance)
        form.addRow("Friction, parts:", self.friction)
        form.addRow("Friction, fixels:", self.fixel_friction)
        sides = QtGui.QGridLayout()
        sides.setContentsMargins(0, 0, 0, 0)
        self.approach = {}
        for key, text in APPROACH_SIDES:
            box = QtGui.QCheckBox(text)
            box.setObjectName(f"fixturing_approach_{key}")
            box.setChecked(True)
            box.setToolTip(f"Fixels may approach from {text.lower()}")
            k = len(self.approach)
            sides.addWidget(box, k // 2, k % 2)
            self.approach[key] = box
        form.addRow("Approach:", sides)
        layout.addLayout(form)
        self.fewest = QtGui.QCheckBox("Fewest fixels")
        self.fewest.setToolTip("Fewest fixels: a mixed-integer program (slower)")
        self.fewest.setObjectName("fixturing_fewest")
        layout.addWidget(self.fewest)
        buttons = QtGui.QHBoxLayout()
        self.run_button = _button("Run", "fixturing_run", self.run, icon="Fixturing_Synthesize",
                                  tip="Analyse the assembly and synthesise a fixture")
        self.animate_button = _button("Show fall", "fixturing_animate", self.animate,
                                      icon="Fixturing_AnimateFall",
                                      tip="Animate how the parts fall without the fixture")
        buttons.addWidget(self.run_button, 1)
        buttons.addWidget(self.animate_button, 1)
        layout.addLayout(buttons)
        self.status = _label("fixturing_status")
        layout.addWidget(self.status)
        return w

    def _build_forbidden(self) -> QtGui.QWidget:
        w, layout = _box("fixturing_forbidden_box", "Forbidden faces", "Fixturing_ForbidFaces")
        self.forbidden = QtGui.QListWidget()
        self.forbidden.setObjectName("fixturing_forbidden")
        self.forbidden.setSelectionMode(QtGui.QAbstractItemView.ExtendedSelection)
        self.forbidden.setMaximumHeight(84)
        self.forbidden.setToolTip("No fixel is placed on these faces")
        layout.addWidget(self.forbidden)
        row = QtGui.QHBoxLayout()
        self.add_button = _button("Add selected faces", "fixturing_forbid_add", self.add_selected_faces,
                                  tip="Add the faces selected in the 3-D view")
        self.remove_button = _button("Remove", "fixturing_forbid_remove", self.remove_forbidden)
        row.addWidget(self.add_button)
        row.addWidget(self.remove_button)
        layout.addLayout(row)
        return w

    def _build_result(self) -> QtGui.QWidget:
        w, layout = _box("fixturing_result_box", "Result", "Fixturing")
        self.before = _label("fixturing_before")
        self.after = _label("fixturing_after")
        layout.addWidget(self.before)
        layout.addWidget(self.after)
        self.quality = _label("fixturing_quality")
        self.quality.setToolTip("Closure (held against any load), Ferrari-Canny epsilon (L1: unit sum "
                                "of contact forces, Linf: unit largest force; moments divided by L), "
                                "the centre of mass inside the support polygon and the tilt of "
                                "gravity the fixture takes")
        self.quality.setVisible(False)
        layout.addWidget(self.quality)
        legend = QtGui.QHBoxLayout()
        self.legend = ColorScale()
        grey = QtGui.QLabel()
        grey.setPixmap(_swatch(colors.LOCATOR_GREY).pixmap(12, 12))
        legend.addWidget(QtGui.QLabel("Force:"))
        legend.addWidget(self.legend, 1)
        legend.addWidget(grey)
        legend.addWidget(QtGui.QLabel("0 N"))
        layout.addLayout(legend)
        # With friction: the utilisation legend (contact markers) and the choice
        # of what the pins' colours show.
        self.friction_row = QtGui.QWidget()
        self.friction_row.setObjectName("fixturing_friction_row")
        rows = QtGui.QVBoxLayout(self.friction_row)
        rows.setContentsMargins(0, 0, 0, 0)
        ulegend = QtGui.QHBoxLayout()
        ulegend.addWidget(QtGui.QLabel("Friction use:"))
        self.utilisation_legend = UtilisationScale()
        ulegend.addWidget(self.utilisation_legend, 1)
        rows.addLayout(ulegend)
        colour_row = QtGui.QHBoxLayout()
        colour_row.addWidget(QtGui.QLabel("Pin colours:"))
        self.pin_colouring = QtGui.QComboBox()
        self.pin_colouring.setObjectName("fixturing_pin_colours")
        self.pin_colouring.addItem("Force", viewproviders.BY_FORCE)
        self.pin_colouring.addItem("Friction use", viewproviders.BY_UTILISATION)
        self.pin_colouring.setToolTip("Colour the pins by their force or by their friction "
                                      "utilisation (the contact markers always show utilisation)")
        self.pin_colouring.currentIndexChanged.connect(self._recolour_pins)
        colour_row.addWidget(self.pin_colouring, 1)
        rows.addLayout(colour_row)
        self.friction_row.setVisible(False)
        self._frictional = False
        self.group_name = ""
        layout.addWidget(self.friction_row)
        self.table = QtGui.QTableWidget(0, 5)
        self.table.setObjectName("fixturing_fixels")
        self.table.setHorizontalHeaderLabels(["Pin", "Part", "Face", "Force (N)", "Use"])
        self.table.horizontalHeaderItem(4).setToolTip("Friction utilisation |f_t| / (mu f_n)")
        self.table.setSelectionBehavior(QtGui.QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QtGui.QAbstractItemView.ExtendedSelection)
        self.table.setEditTriggers(QtGui.QAbstractItemView.NoEditTriggers)
        self.table.verticalHeader().setVisible(False)
        header = self.table.horizontalHeader()
        header.setStretchLastSection(False)
        try:  # every column readable at the combo view's default width
            for col, mode in ((0, "ResizeToContents"), (1, "Stretch"), (2, "ResizeToContents"),
                              (3, "ResizeToContents"), (4, "ResizeToContents")):
                header.setSectionResizeMode(col, getattr(QtGui.QHeaderView, mode))
        except AttributeError:  # Qt 4 names
            header.setStretchLastSection(True)
        self.table.setMinimumHeight(160)
        self.table.itemSelectionChanged.connect(self._select_pins)
        layout.addWidget(self.table)
        return w

    def _build_layouts(self) -> QtGui.QWidget:
        w, layout = _box("fixturing_layouts_box", "Layouts", "Fixturing_Fixel")
        row = QtGui.QHBoxLayout()
        row.addWidget(QtGui.QLabel("Part:"))
        self.layout_part = QtGui.QComboBox()
        self.layout_part.setObjectName("fixturing_layout_part")
        self.layout_part.setToolTip("The part whose fixture layouts are enumerated (seed 001's "
                                    "search over sets of contact pairs); run an analysis first")
        row.addWidget(self.layout_part, 1)
        layout.addLayout(row)
        self.layouts_button = _button("Find layouts", "fixturing_layouts_find", self.find_layouts,
                                      tip="Enumerate topologically different layouts of point fixels "
                                          "on the part's open faces, ranked by epsilon")
        layout.addWidget(self.layouts_button)
        self.layouts = QtGui.QListWidget()
        self.layouts.setObjectName("fixturing_layouts")
        self.layouts.setWordWrap(True)
        self.layouts.setMinimumHeight(90)
        self.layouts.setToolTip("Select a layout to see its pins (drawn in the view only; the "
                                "document does not change)")
        self.layouts.currentRowChanged.connect(self.show_layout)
        layout.addWidget(self.layouts)
        steps = QtGui.QHBoxLayout()
        self.layout_prev = _button("Previous", "fixturing_layout_prev", lambda: self.step_layout(-1))
        self.layout_next = _button("Next", "fixturing_layout_next", lambda: self.step_layout(1))
        steps.addWidget(self.layout_prev)
        steps.addWidget(self.layout_next)
        layout.addLayout(steps)
        self.layouts_status = _label("fixturing_layouts_status")
        layout.addWidget(self.layouts_status)
        return w

    def _fill_layout_parts(self, run) -> None:
        if run is None:
            return
        current = self.layout_part.currentText()
        self.layout_part.clear()
        for p in run.analysis.assembly.parts:
            if not p.fixed:
                self.layout_part.addItem(p.label or p.name, p.name)
        k = self.layout_part.findText(current)
        if k >= 0:
            self.layout_part.setCurrentIndex(k)

    # ------------------------------------------------------------------ layouts

    def find_layouts(self):
        """Enumerate and rank the layouts of the chosen part (the Find layouts button)."""
        from .. import layouts_run

        doc = self.doc
        if doc is None:
            return None
        if self.layout_part.count() == 0:
            self._fill_layout_parts(actions.last_run(doc))
        if self.layout_part.count() == 0:
            self.layouts_status.setText("Run an analysis or synthesis first: the parts come from it.")
            return None
        part = str(self.layout_part.itemData(self.layout_part.currentIndex()))
        mu = float(self.friction.value())
        forbid = self.forbidden_entries()
        self.layouts_button.setEnabled(False)
        try:
            lr = runner.run_in_background(
                lambda: layouts_run.layouts_path(doc, part=part, top=10, friction=mu, forbid=forbid),
                label=f"Enumerating fixture layouts of {self.layout_part.currentText()}...")
        except runner.Cancelled:
            self.layouts_status.setText("Layout search cancelled.")
            return None
        except Exception as exc:  # noqa: BLE001 - shown in words
            runner.show_error(exc, action="enumerate layouts", doc=doc)
            return None
        finally:
            self.layouts_button.setEnabled(True)
        self.set_layouts(lr)
        return lr

    def set_layouts(self, lr) -> None:
        """Fill the list from a :class:`fixturing.layouts_run.LayoutsRun`."""
        from . import preview

        self.layout_run = lr
        self.layouts.blockSignals(True)
        self.layouts.clear()
        for k, r in enumerate(lr.ranked, 1):
            state = "closure" if r.closed else "no closure"
            text = f"{k}. {state}, epsilon {r.epsilon:.3g}: {', '.join(r.names)}"
            item = QtGui.QListWidgetItem(text)
            item.setToolTip(text)
            self.layouts.addItem(item)
        self.layouts.blockSignals(False)
        s = lr.search
        self.layouts_status.setText(f"{lr.part}: {len(s.layouts)} candidate layout(s), "
                                    f"{s.checked} of {s.tree_size} nodes checked; best {len(lr.ranked)} "
                                    "listed.")
        preview.clear(self.doc)
        if lr.ranked:
            self.layouts.setCurrentRow(0)

    def show_layout(self, row: int) -> int:
        """Draw the pins of layout ``row`` (preview only); returns the pins drawn."""
        from . import preview

        doc = self.doc
        lr = self.layout_run
        if doc is None or lr is None or not 0 <= row < len(lr.ranked):
            preview.clear(doc)
            return 0
        r = lr.ranked[row]
        pins = self._layout_pins(r)
        size = 2.0 * lr.length
        count = preview.show(doc, pins, 0.25 * size, 0.025 * size)
        self.layouts_status.setText(f"Layout {row + 1} of {len(lr.ranked)}: {count} pin(s) shown "
                                    f"(epsilon {r.epsilon:.3g}); the document is unchanged.")
        return count

    def _layout_pins(self, r) -> list:
        """(point, normal into the part) of every pin of a ranked layout."""
        lr = self.layout_run
        normals = getattr(lr, "normals", None) or []
        out = []
        for idx, pts in zip(r.pairs, r.points):
            n = normals[idx] if idx < len(normals) else (0.0, 0.0, 1.0)
            for pt in pts:
                out.append((tuple(float(c) for c in pt), tuple(float(c) for c in n)))
        return out

    def step_layout(self, delta: int) -> int:
        """Show the previous (-1) or next (+1) layout; returns the row shown."""
        n = self.layouts.count()
        if n == 0:
            return -1
        row = (max(self.layouts.currentRow(), 0) + delta) % n
        self.layouts.setCurrentRow(row)
        return row

    # ------------------------------------------------------------------ options

    def options(self) -> dict:
        """The options of :func:`fixturing.actions.fixture` the widgets show."""
        approach = [k for k, box in self.approach.items() if box.isChecked()]
        if len(approach) == len(self.approach):
            approach = []
        tolerance = float(self.tolerance.value())
        clearance = float(self.clearance.value())
        # Friction is passed only when it differs from the preferences (which
        # the run reads anyway), so recorded macros stay as short as before.
        mu, fmu = float(self.friction.value()), float(self.fixel_friction.value())
        friction = {}
        if mu != self._friction_prefs[0]:
            friction["friction"] = mu
        if fmu != self._friction_prefs[1]:
            friction["fixel_friction"] = fmu
        out = {
            "mode": dialogs.mode_of(self.mode),
            "tolerance": tolerance if tolerance > 0 else None,
            "tip_radius": float(self.tip_radius.value()),
            "clearance": clearance if clearance > 0 else None,
            "forbid": self.forbidden_entries(),
            "approach": approach,
            "fewest": bool(self.fewest.isChecked()),
        }
        out.update(friction)
        return out

    def forbidden_entries(self) -> list[str]:
        return [self.forbidden.item(i).text() for i in range(self.forbidden.count())]

    def _add_forbidden_item(self, entry: str) -> bool:
        if entry in self.forbidden_entries():
            return False
        item = QtGui.QListWidgetItem(QtGui.QIcon(paths.icon("Fixturing_ForbidFaces")), entry)
        self.forbidden.addItem(item)
        return True

    def add_forbidden(self, entries) -> int:
        """Add ``Object.FaceN`` entries to the list; returns how many were new."""
        return sum(1 for e in entries if self._add_forbidden_item(str(e)))

    def add_selected_faces(self) -> int:
        faces = selection.selected_faces(self.doc)
        if not faces:
            self.status.setText("Select one or more faces in the 3-D view first.")
            return 0
        added = self.add_forbidden(faces)
        self.status.setText(f"{added} face(s) added to the forbidden faces.")
        return added

    def remove_forbidden(self) -> int:
        rows = sorted({self.forbidden.row(i) for i in self.forbidden.selectedItems()}, reverse=True)
        for row in rows:
            self.forbidden.takeItem(row)
        return len(rows)

    # ------------------------------------------------------------------ running

    def run(self):
        """Analyse and synthesise with the panel's options (the Run button)."""
        doc = self.doc
        if doc is None:
            return None
        options = self.options()
        if not any(box.isChecked() for box in self.approach.values()):
            runner.tell("Fixturing", "No approach side allowed.",
                        "Tick at least one of Below, Above and Sides.", warning=True)
            return None
        self.status.setText("Running...")
        self.run_button.setEnabled(False)
        try:
            result = workflow.fixture(doc, options)
        finally:
            self.run_button.setEnabled(True)
        if result is None:
            self.status.setText("No change to the document.")
            return None
        grp, run = result
        self.show_result(grp, run)
        return grp

    def animate(self):
        doc = self.doc
        if doc is None:
            return None
        anim = animation.play(doc)
        if anim is None:
            self.status.setText("No fall-down motion to show: run an analysis of an unstable "
                                "assembly first.")
        return anim

    def show_result(self, grp, run=None) -> None:
        """Fill the verdict labels, the pin table and the legend from ``grp``."""
        if run is not None:
            before, after = workflow.summary(run)
        else:
            analysis = grp.Mode == "analysis"
            before = f"{grp.VerdictBefore}: {grp.Summary}" if analysis else grp.VerdictBefore
            after = "" if analysis else f"{grp.VerdictAfter}: {grp.Summary}"
        self.before.setText(f"<b>Without fixture:</b> {before}")
        self.after.setText(f"<b>With fixture:</b> {after}" if after else "")
        self.group_name = grp.Name
        self._fill_layout_parts(run)
        lines = list(getattr(grp, "Quality", []) or [])
        if not lines and run is not None and getattr(run, "quality", None) is not None:
            lines = run.quality.summary_lines(run.analysis.assembly)
        self.quality.setText("<b>Quality:</b><ul style='margin-left:-20px'>"
                             + "".join(f"<li>{_html(t)}</li>" for t in lines) + "</ul>" if lines else "")
        self.quality.setVisible(bool(lines))
        pins = viewproviders.fixels_of(grp)
        force_painted = viewproviders.pin_colors(grp)
        frictional = viewproviders.has_utilisation(grp)
        self._frictional = frictional
        self.friction_row.setVisible(frictional)
        # Five columns do not fit the combo view's default width: with friction
        # the face moves into the part's cell (and its tooltip).
        self.table.setColumnHidden(4, not frictional)
        self.table.setColumnHidden(2, frictional)
        self.table.setColumnHidden(0, frictional)  # the pin's colour moves to its part's cell
        self.table.horizontalHeaderItem(3).setText("N" if frictional else "Force (N)")
        painted = viewproviders.paint_pins(grp, self.pin_colouring_mode())
        self.table.blockSignals(True)
        self.table.setRowCount(len(pins))
        for row, pin in enumerate(pins):
            part = pin.Part.Label if pin.Part is not None else pin.PartName
            use = getattr(pin, "Utilisation", None)
            cells = [pin.Name, part, pin.Face,
                     f"{viewproviders.pin_force(pin):.4g}", "" if use is None else f"{float(use):.2f}"]
            for col, text in enumerate(cells):
                item = QtGui.QTableWidgetItem(text)
                item.setData(QtCore.Qt.UserRole, pin.Name)
                item.setToolTip(f"{pin.Name}: {part}.{pin.Face}" if col == 1 else
                                _use_tip(pin) if col == 4 else "")
                if col == 0 or (col == 1 and frictional):
                    item.setIcon(_swatch(painted.get(pin.Name, colors.LOCATOR_GREY)))
                if col in (3, 4):
                    item.setTextAlignment(_int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter))
                self.table.setItem(row, col, item)
        self.table.resizeColumnsToContents()
        self.table.blockSignals(False)
        self.legend.set_range(viewproviders.force_range(grp))
        total = sum(viewproviders.pin_force(p) for p in pins)
        locators = sum(1 for p in pins if force_painted.get(p.Name) == colors.LOCATOR_GREY)
        text = f"{len(pins)} pin(s), total force {total:.4g} N"
        if locators:
            text += f", {locators} locating pin(s) without load"
        self.status.setText(text + "." if pins else "No pins.")

    def pin_colouring_mode(self) -> str:
        """``force`` or ``utilisation``: what the pins' colours show."""
        if not self._frictional:
            return viewproviders.BY_FORCE
        return str(self.pin_colouring.itemData(self.pin_colouring.currentIndex()))

    def _recolour_pins(self, *args) -> None:
        doc = self.doc
        grp = doc.getObject(getattr(self, "group_name", "")) if doc is not None else None
        if grp is None:
            return
        painted = viewproviders.paint_pins(grp, self.pin_colouring_mode())
        for row in range(self.table.rowCount()):
            for col in (0, 1) if self._frictional else (0,):
                item = self.table.item(row, col)
                if item is not None:
                    item.setIcon(_swatch(painted.get(item.data(QtCore.Qt.UserRole), colors.LOCATOR_GREY)))

    def _select_pins(self):
        doc = self.doc
        if doc is None:
            return
        names = []
        for item in self.table.selectedItems():
            name = item.data(QtCore.Qt.UserRole)
            if name and name not in names:
                names.append(name)
        self._selecting = True
        try:
            selection.select_objects(doc, names)
        finally:
            self._selecting = False

    def sync_from_selection(self) -> None:
        """Select the table rows of the pins selected in the tree or 3-D view."""
        doc = self.doc
        if self._selecting or doc is None:
            return
        names = {o.Name for o in Gui.Selection.getSelection(doc.Name)}
        model = self.table.selectionModel()
        self.table.blockSignals(True)
        try:
            self.table.clearSelection()
            for row in range(self.table.rowCount()):
                item = self.table.item(row, 0)
                if item is not None and item.data(QtCore.Qt.UserRole) in names:
                    flags = QtCore.QItemSelectionModel.Select | QtCore.QItemSelectionModel.Rows
                    model.select(self.table.model().index(row, 0), flags)
        finally:
            self.table.blockSignals(False)

    def selected_pins(self) -> list[str]:
        """Names of the pins whose rows are selected."""
        rows = sorted({i.row() for i in self.table.selectedItems()})
        return [self.table.item(r, 0).data(QtCore.Qt.UserRole) for r in rows]

    def select_row(self, row: int) -> None:
        """Select a row of the pin table (and so the pin in the 3-D view)."""
        self.table.clearSelection()
        self.table.selectRow(row)

    # ------------------------------------------------------------------ task dialog

    def getStandardButtons(self):  # noqa: N802 - FreeCAD's name
        return _int(QtGui.QDialogButtonBox.Close)

    def isAllowedAlterSelection(self):  # noqa: N802
        return True

    def isAllowedAlterView(self):  # noqa: N802
        return True

    def isAllowedAlterDocument(self):  # noqa: N802
        return True

    def _close(self):
        global _current
        from . import preview

        preview.clear(self.doc)
        if _current is self:
            _current = None
        try:
            Gui.Selection.removeObserver(self.observer)
        except Exception:  # noqa: BLE001 - already removed
            pass
        Gui.Control.closeDialog()
        return True

    def accept(self):
        return self._close()

    def reject(self):
        return self._close()
