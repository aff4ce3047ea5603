"""The one tolerance object of the workbench.

Every geometric and numerical threshold used by the pipeline lives here, so
that a result can report exactly which settings produced it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace


@dataclass(frozen=True)
class Tolerances:
    """Thresholds used by contact extraction, the LPs and verification.

    Parameters
    ----------
    gap : float
        Largest distance (mm) between two surfaces that still counts as a
        contact.  ``None``-like values are resolved by :meth:`resolved`.
    angle_deg : float
        Largest angle (degrees) between two face normals that still counts as
        parallel (coplanar faces, anti-parallel normals).
    penetration : float
        Largest interpenetration depth (mm) accepted silently; deeper overlaps
        are errors.  Defaults to ``2 * gap``.
    area : float
        Smallest contact patch area (mm^2) kept; smaller patches are treated
        as edge or vertex contacts.
    relative_gap : float
        Default gap as a fraction of the model's size (bounding-box diagonal)
        when ``gap`` is not given.
    lp_feasibility : float
        Relative residual accepted for equilibrium ``|W c + g| / |g|``.
    motion : float
        Relative size below which a velocity or energy rate counts as zero.
    """

    gap: float = 0.0
    angle_deg: float = 0.5
    penetration: float = 0.0
    area: float = 0.0
    relative_gap: float = 1e-5
    lp_feasibility: float = 1e-6
    motion: float = 1e-6

    def resolved(self, model_size: float) -> "Tolerances":
        """Fill in the size-relative defaults for a model of ``model_size`` mm.

        Parameters
        ----------
        model_size : float
            Diagonal of the model's bounding box in mm.

        Returns
        -------
        Tolerances
            A copy with ``gap``, ``penetration`` and ``area`` set.
        """
        size = max(float(model_size), 1e-9)
        gap = self.gap if self.gap > 0 else max(size * self.relative_gap, 1e-4)
        pen = self.penetration if self.penetration > 0 else 2.0 * gap
        area = self.area if self.area > 0 else gap * gap
        return replace(self, gap=gap, penetration=pen, area=area)

    def as_dict(self) -> dict:
        """Return the settings as a plain dictionary (for reports)."""
        return asdict(self)
