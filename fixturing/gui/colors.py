# SPDX-License-Identifier: LGPL-2.1-or-later
"""The result colours, shared with the reports: see :mod:`fixturing.core.colors`."""

from __future__ import annotations

from ..core.colors import (  # noqa: F401 - re-exported for the GUI modules
    ARROW_RED,
    LOAD_BROWN,
    LOCATOR_GREY,
    STOPS,
    UTILISATION_STOPS,
    force_colors,
    force_range,
    is_zero_force,
    scale_color,
    to_hex,
    utilisation_color,
)
