# SPDX-License-Identifier: LGPL-2.1-or-later
"""Dialogs: density or mass, friction, the preferences page, file names.

Widgets carry object names (``fixturing_...``) so that scripts and tests
can find and fill them.
"""

from __future__ import annotations

import os

import FreeCAD as App
from PySide import QtCore, QtGui

from ..cad import preferences
from . import paths, runner

MODES = (
    ("gravity", "Gravity", "Hold the parts against their weight only"),
    ("robust", "Robust", "Hold the parts against their weight and small disturbances"),
    ("immobilise", "Immobilise", "Hold the parts against any load"),
    ("loads", "Loads", "Hold the parts against their weight plus each process load of the "
                       "document's Loads group"),
)


def _spin(name: str, lo: float, hi: float, decimals: int, suffix: str = "", special: str = "",
          step: float = 1.0, tip: str = "") -> QtGui.QDoubleSpinBox:
    box = QtGui.QDoubleSpinBox()
    box.setObjectName(name)
    box.setRange(lo, hi)
    box.setDecimals(decimals)
    box.setSingleStep(step)
    if suffix:
        box.setSuffix(suffix)
    if special:
        box.setSpecialValueText(special)
    if tip:
        box.setToolTip(tip)
    return box


#: Spin boxes of the settings that the preferences page, the task panel and
#: the dialogs share: key: (lowest, highest, decimals, suffix, special text, step).
SETTING_SPINS = {
    "tolerance": (0.0, 1000.0, 5, " mm", "automatic", 0.001),
    "density": (1e-3, 1e6, 3, " kg/m³", "", 100.0),
    "clearance": (0.0, 1e5, 3, " mm", "automatic", 1.0),
    "tip_radius": (0.0, 1e4, 3, " mm", "point", 1.0),
    "friction": (0.0, 10.0, 3, "", "frictionless", 0.05),
}


def setting_spin(key: str, name: str, tip: str) -> QtGui.QDoubleSpinBox:
    """The spin box of the setting ``key`` of :data:`SETTING_SPINS`, named ``name``."""
    lo, hi, decimals, suffix, special, step = SETTING_SPINS[key]
    return _spin(name, lo, hi, decimals, suffix, special=special, step=step, tip=tip)


def mode_combo(name: str = "fixturing_mode", loads: bool = False) -> QtGui.QComboBox:
    """The synthesis modes (``loads`` too, where a run has the document's loads at hand)."""
    combo = QtGui.QComboBox()
    combo.setObjectName(name)
    modes = [m for m in MODES if loads or m[0] != "loads"]
    for i, (key, text, tip) in enumerate(modes):
        combo.addItem(text, key)
        combo.setItemData(i, tip, QtCore.Qt.ToolTipRole)
    combo.setToolTip("What the fixture must resist:\n" + "\n".join(f"{t}: {d}" for _, t, d in modes))
    return combo


def set_mode(combo: QtGui.QComboBox, mode: str) -> None:
    for i in range(combo.count()):
        if combo.itemData(i) == mode:
            combo.setCurrentIndex(i)
            return


def mode_of(combo: QtGui.QComboBox) -> str:
    return str(combo.itemData(combo.currentIndex()))


# --------------------------------------------------------------------------- per-object dialogs


def _object_dialog_header(dialog: QtGui.QDialog, name: str, title: str, icon: str,
                          objects) -> QtGui.QVBoxLayout:
    """Name, title and icon of a dialog about ``objects``; its layout with the list of them."""
    dialog.setObjectName(name)
    dialog.setWindowTitle(title)
    dialog.setWindowIcon(QtGui.QIcon(paths.icon(icon)))
    names = ", ".join(getattr(o, "Label", o.Name) for o in objects[:6])
    if len(objects) > 6:
        names += f" and {len(objects) - 6} more"
    layout = QtGui.QVBoxLayout(dialog)
    intro = QtGui.QLabel(f"Applies to: <b>{names}</b>")
    intro.setWordWrap(True)
    layout.addWidget(intro)
    return layout


def _object_dialog_footer(dialog: QtGui.QDialog, layout: QtGui.QVBoxLayout, text: str) -> None:
    """A grey note and the OK / Cancel buttons at the bottom of ``layout``."""
    note = QtGui.QLabel(text)
    note.setWordWrap(True)
    note.setStyleSheet("color: gray")
    layout.addWidget(note)
    buttons = QtGui.QDialogButtonBox(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)
    buttons.accepted.connect(dialog.accept)
    buttons.rejected.connect(dialog.reject)
    layout.addWidget(buttons)


# --------------------------------------------------------------------------- density / mass


class DensityDialog(QtGui.QDialog):
    """Ask for a density (kg/m^3) or a mass (kg) for the selected objects."""

    def __init__(self, objects, parent=None):
        super().__init__(parent or runner.main_window())
        layout = _object_dialog_header(self, "fixturing_density_dialog", "Fixturing: density or mass",
                                       "Fixturing_SetDensity", objects)
        form = QtGui.QFormLayout()
        self.density_radio = QtGui.QRadioButton("Density")
        self.density_radio.setObjectName("fixturing_use_density")
        self.mass_radio = QtGui.QRadioButton("Mass")
        self.mass_radio.setObjectName("fixturing_use_mass")
        self.density = setting_spin("density", "fixturing_density",
                                    "Density of the material; the mass follows from the volume")
        self.mass = _spin("fixturing_mass", 1e-4, 1e6, 4, " kg", step=0.1,
                          tip="Mass of each selected object (split by volume over its solids)")
        form.addRow(self.density_radio, self.density)
        form.addRow(self.mass_radio, self.mass)
        layout.addLayout(form)
        _object_dialog_footer(self, layout, "Parts without a density or mass use the default density "
                                            "from the preferences.")
        self.density_radio.toggled.connect(self._update)
        first = objects[0]
        density = float(getattr(first, "Density", 0) or 0) if "Density" in first.PropertiesList else 0.0
        mass = float(getattr(first, "Mass", 0) or 0) if "Mass" in first.PropertiesList else 0.0
        self.density.setValue(density or float(preferences.load()["density"]))
        self.mass.setValue(mass or 1.0)
        (self.mass_radio if mass and not density else self.density_radio).setChecked(True)
        self._update()

    def _update(self, *_):
        self.density.setEnabled(self.density_radio.isChecked())
        self.mass.setEnabled(self.mass_radio.isChecked())

    def values(self) -> dict:
        """``{"density": x}`` or ``{"mass": x}``."""
        if self.density_radio.isChecked():
            return {"density": float(self.density.value())}
        return {"mass": float(self.mass.value())}


# --------------------------------------------------------------------------- friction


class FrictionDialog(QtGui.QDialog):
    """Ask for a coefficient of friction for the selected objects."""

    def __init__(self, objects, parent=None):
        super().__init__(parent or runner.main_window())
        layout = _object_dialog_header(self, "fixturing_friction_dialog", "Fixturing: friction",
                                       "Fixturing_SetFriction", objects)
        form = QtGui.QFormLayout()
        self.friction = _spin("fixturing_friction", 0.0, 10.0, 3, step=0.05,
                              tip="Coefficient of (static) friction; a contact uses the smaller "
                                  "of its two parts' values")
        form.addRow("Coefficient of friction:", self.friction)
        layout.addLayout(form)
        _object_dialog_footer(self, layout, "0 makes the part's contacts frictionless. Parts without a "
                                            "value use the default coefficient of the preferences (or "
                                            "the task panel).")
        first = objects[0]
        value = 0.3
        if "Friction" in first.PropertiesList:
            try:
                value = float(first.Friction)
            except (TypeError, ValueError):
                pass
        self.friction.setValue(value)

    def values(self) -> dict:
        """``{"friction": mu}``."""
        return {"friction": float(self.friction.value())}


# --------------------------------------------------------------------------- process loads

#: Directions offered for a load: key, text, vector (None: into the face).
LOAD_DIRECTIONS = (
    ("normal", "Into the face", None),
    ("+x", "+X", (1.0, 0.0, 0.0)), ("-x", "-X", (-1.0, 0.0, 0.0)),
    ("+y", "+Y", (0.0, 1.0, 0.0)), ("-y", "-Y", (0.0, -1.0, 0.0)),
    ("+z", "+Z", (0.0, 0.0, 1.0)), ("-z", "-Z", (0.0, 0.0, -1.0)),
    ("custom", "Custom", "custom"),
)


class LoadDialog(QtGui.QDialog):
    """Ask for the direction and magnitude of a process load on a picked face."""

    def __init__(self, face: str, parent=None):
        super().__init__(parent or runner.main_window())
        self.setObjectName("fixturing_load_dialog")
        self.setWindowTitle("Fixturing: process load")
        self.setWindowIcon(QtGui.QIcon(paths.icon("Fixturing_AddLoad")))
        layout = QtGui.QVBoxLayout(self)
        intro = QtGui.QLabel(f"On face: <b>{face}</b>")
        intro.setWordWrap(True)
        layout.addWidget(intro)
        form = QtGui.QFormLayout()
        self.magnitude = _spin("fixturing_load_magnitude", 0.001, 1e7, 3, " N", step=1.0,
                               tip="Magnitude of the force (a clamping or machining force)")
        self.magnitude.setValue(10.0)
        self.direction = QtGui.QComboBox()
        self.direction.setObjectName("fixturing_load_direction")
        for key, text, _vec in LOAD_DIRECTIONS:
            self.direction.addItem(text, key)
        self.direction.setToolTip("Direction of the force; 'Into the face' pushes against the "
                                  "face's outward normal at the point")
        custom = QtGui.QHBoxLayout()
        self.custom = []
        for axis in "XYZ":
            box = _spin(f"fixturing_load_d{axis.lower()}", -1e6, 1e6, 3, step=0.1,
                        tip=f"{axis} component of the custom direction")
            custom.addWidget(box)
            self.custom.append(box)
        self.custom[2].setValue(-1.0)
        self.label = QtGui.QLineEdit()
        self.label.setObjectName("fixturing_load_label")
        self.label.setPlaceholderText("automatic")
        form.addRow("Magnitude:", self.magnitude)
        form.addRow("Direction:", self.direction)
        form.addRow("Custom:", custom)
        form.addRow("Name:", self.label)
        layout.addLayout(form)
        _object_dialog_footer(self, layout, "The load acts at the picked point (or the face's "
                                            "centre). 'Synthesise fixture' in Loads mode holds "
                                            "gravity plus each load.")
        self.direction.currentIndexChanged.connect(self._update)
        self._update()

    def _update(self, *_):
        custom = self.direction.itemData(self.direction.currentIndex()) == "custom"
        for box in self.custom:
            box.setEnabled(custom)

    def values(self) -> dict:
        """``{"magnitude": N, "direction": (x, y, z) or None, "label": str}``."""
        key = self.direction.itemData(self.direction.currentIndex())
        vec = dict((k, v) for k, _t, v in LOAD_DIRECTIONS)[key]
        if vec == "custom":
            vec = tuple(float(b.value()) for b in self.custom)
        return {"magnitude": float(self.magnitude.value()), "direction": vec,
                "label": self.label.text().strip()}


# --------------------------------------------------------------------------- preferences


class PreferencesWidget(QtGui.QWidget):
    """The workbench's defaults (stored in FreeCAD's parameters)."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("fixturing_preferences")
        self.setWindowTitle("Fixturing")
        layout = QtGui.QVBoxLayout(self)
        group = QtGui.QGroupBox("Defaults for analyses and fixtures")
        form = QtGui.QFormLayout(group)
        self.tolerance = setting_spin("tolerance", "fixturing_pref_tolerance",
                                      "Largest gap still counted as contact; "
                                      "automatic: relative to the model size")
        self.density = setting_spin("density", "fixturing_pref_density",
                                    "Density of parts without a Density or Mass property")
        self.mode = mode_combo("fixturing_pref_mode")
        self.clearance = setting_spin("clearance", "fixturing_pref_clearance",
                                      "Free length a fixel needs along the face normal; "
                                      "automatic: half a part size")
        self.tip_radius = setting_spin("tip_radius", "fixturing_pref_tip_radius",
                                       "Radius of a fixel's tip: regions shrink by it")
        self.disturbance = _spin("fixturing_pref_disturbance", 0.0, 10.0, 3, special="",
                                 step=0.05, tip="Robust mode: disturbance as a fraction of the weight")
        self.time_limit = _spin("fixturing_pref_time_limit", 1.0, 36000.0, 0, " s", step=10.0,
                                tip="Time limit of the fewest-fixels search")
        self.friction = setting_spin("friction", "fixturing_pref_friction",
                                     "Coefficient of friction of contacts whose parts have "
                                     "no Friction property")
        self.fixel_friction = setting_spin("friction", "fixturing_pref_fixel_friction",
                                           "Coefficient of friction at the fixel tips")
        self.cone_edges = _spin("fixturing_pref_cone_edges", 3.0, 64.0, 0, step=1.0,
                                tip="Edges of each polyhedral friction cone (inscribed)")
        form.addRow("Gap tolerance:", self.tolerance)
        form.addRow("Default density:", self.density)
        form.addRow("Fixture mode:", self.mode)
        form.addRow("Approach clearance:", self.clearance)
        form.addRow("Fixel tip radius:", self.tip_radius)
        form.addRow("Robust disturbance:", self.disturbance)
        form.addRow("Fewest-fixels time limit:", self.time_limit)
        form.addRow("Friction between parts:", self.friction)
        form.addRow("Friction at fixels:", self.fixel_friction)
        form.addRow("Friction cone edges:", self.cone_edges)
        layout.addWidget(group)
        layout.addStretch(1)

    def load(self, values: dict | None = None) -> None:
        v = preferences.load() if values is None else values
        self.tolerance.setValue(float(v["tolerance"]))
        self.density.setValue(float(v["density"]))
        set_mode(self.mode, str(v["mode"]))
        self.clearance.setValue(float(v["clearance"]))
        self.tip_radius.setValue(float(v["tip_radius"]))
        self.disturbance.setValue(float(v["disturbance"]))
        self.time_limit.setValue(float(v["time_limit"]))
        self.friction.setValue(float(v.get("friction", 0.0)))
        self.fixel_friction.setValue(float(v.get("fixel_friction", 0.0)))
        self.cone_edges.setValue(float(v.get("cone_edges", 8.0)))

    def values(self) -> dict:
        return {
            "tolerance": float(self.tolerance.value()),
            "density": float(self.density.value()),
            "mode": mode_of(self.mode),
            "clearance": float(self.clearance.value()),
            "tip_radius": float(self.tip_radius.value()),
            "disturbance": float(self.disturbance.value()),
            "time_limit": float(self.time_limit.value()),
            "friction": float(self.friction.value()),
            "fixel_friction": float(self.fixel_friction.value()),
            "cone_edges": float(self.cone_edges.value()),
        }

    def save(self) -> None:
        preferences.save(self.values())


class FixturingPreferencePage:
    """Page of FreeCAD's preferences dialog (``Gui.addPreferencePage``)."""

    def __init__(self, parent=None):
        self.form = PreferencesWidget(parent)

    def loadSettings(self):
        self.form.load()

    def saveSettings(self):
        self.form.save()


def save_file_name(title: str, default: str, filters: str) -> str:
    """A file name from a save dialog ("" when cancelled).

    Follows FreeCAD's "use the system file dialog" preference.
    """
    dialog = QtGui.QFileDialog(runner.main_window(), title, default, filters)
    dialog.setObjectName("fixturing_file_dialog")
    dialog.setAcceptMode(QtGui.QFileDialog.AcceptSave)
    dialog.setFileMode(QtGui.QFileDialog.AnyFile)
    suffix = os.path.splitext(default)[1].lstrip(".")
    if suffix:
        dialog.setDefaultSuffix(suffix)
    params = App.ParamGet("User parameter:BaseApp/Preferences/Dialog")
    if params.GetBool("DontUseNativeDialog", False):
        dialog.setOption(QtGui.QFileDialog.DontUseNativeDialog, True)
    if not runner.exec_dialog(dialog):
        return ""
    files = dialog.selectedFiles()
    return files[0] if files else ""


def default_report_path(doc) -> str:
    """``<document folder>/<document name>_fixture.html`` (home folder if unsaved)."""
    folder = os.path.dirname(getattr(doc, "FileName", "") or "") or os.path.expanduser("~")
    stem = os.path.splitext(os.path.basename(getattr(doc, "FileName", "") or ""))[0] or doc.Label
    return os.path.join(folder, f"{stem}_fixture.html")

