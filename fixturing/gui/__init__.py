# SPDX-License-Identifier: LGPL-2.1-or-later
"""Graphical user interface of the Fixturing workbench.

Modules that need Qt or FreeCADGui import them at module level only where
they are GUI-only (commands, task panel, dialogs, view providers).  Two
modules stay importable from ``freecadcmd`` because documents and macros
refer to them:

* :mod:`fixturing.gui.actions` -- every change the GUI makes to a document,
  as plain functions (the commands call them through ``Gui.doCommand`` so
  that macros record and replay them);
* :mod:`fixturing.gui.docsettings` -- the hidden per-document settings
  object (forbidden faces).

This package file itself imports nothing.
"""
