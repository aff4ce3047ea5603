"""Undo steps: a step on a document with undo off leaves nothing behind for the next one."""

import fixturing.actions as fa
from fixturing.cad import import_freecad

App = import_freecad()


def _box_doc(name, undo):
    doc = App.newDocument(name)
    doc.UndoMode = undo
    box = doc.addObject("Part::Box", "Box")
    box.Length = box.Width = box.Height = 10
    doc.recompute()
    return doc


def test_a_step_on_a_document_without_undo_does_not_leak_into_the_next_document():
    quiet = _box_doc("NoUndo", 0)
    other = None
    try:
        fa.set_density(quiet, ["Box"], density=7850)
        assert quiet.UndoNames == []
        other = _box_doc("WithUndo", 1)
        fa.set_density(other, ["Box"], density=2700)
        assert other.UndoNames == [fa.T_DENSITY]
        other.undo()
        assert not hasattr(other.Box, "Density") or other.Box.Density != 2700
        assert quiet.Box.Density == 7850
    finally:
        App.closeDocument(quiet.Name)
        if other is not None:
            App.closeDocument(other.Name)


def test_a_refused_step_leaves_no_open_transaction_behind():
    doc = _box_doc("Refused", 1)
    try:
        try:
            fa.set_density(doc, ["Box"], density=-1)
        except Exception:  # noqa: BLE001 - refused before or inside the step
            pass
        fa.set_density(doc, ["Box"], density=1000)
        assert doc.UndoNames == [fa.T_DENSITY]
        assert not App.getActiveTransaction()
    finally:
        App.closeDocument(doc.Name)


def test_a_step_that_raises_inside_is_undone_and_closed():
    doc = _box_doc("Raises", 1)
    try:
        try:
            with fa.transaction(doc, "Fixturing: test step"):
                doc.Box.Length = 99
                raise RuntimeError("inside the step")
        except RuntimeError:
            pass
        assert doc.Box.Length == 10
        assert not App.getActiveTransaction()
        assert "Fixturing: test step" not in doc.UndoNames
    finally:
        App.closeDocument(doc.Name)
