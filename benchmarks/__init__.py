"""Benchmarks of the Fixturing pipeline (``python -m benchmarks.run``)."""
