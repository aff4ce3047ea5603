"""FreeCAD-free core of the Fixturing workbench: contacts, wrenches, LPs."""
