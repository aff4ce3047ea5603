"""Fixturing workbench: stability analysis and fixture synthesis for assemblies."""

__version__ = "0.1.0"
