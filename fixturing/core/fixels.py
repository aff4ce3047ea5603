"""What a fixture is: fixels, synthesis settings and results.

Data only, shared by the fixel LP/MIP (:mod:`fixturing.core.fixel_lp`),
the independent check of its answers (:mod:`fixturing.core.verification`)
and the step that puts them together (:mod:`fixturing.core.synthesis`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .model import Contact

MODES = ("gravity", "robust", "immobilise", "loads")

#: ``parametric``: force c and moments ds = s c, dt = t c per region (the
#: seed's linearisation, the reference).  ``vertex``: one force per region
#: corner (any point of a convex region is a convex combination of its
#: corners); the same optimum with more columns and no half-plane rows.
FORMS = ("parametric", "vertex")


@dataclass
class Fixel:
    """One fixture contact point.

    Attributes
    ----------
    part : int
    face : str
    point : (3,) array
        Position in mm.
    normal : (3,) array
        Unit force direction, pointing into the part.
    force : float
        Force (N) in the gravity load case.
    region : int
        Index of the candidate region (-1 for a sampled point).
    st : (2,) array
        Plane coordinates in the region (NaN for samples).
    tangential : float or None
        With friction: the tangential part (N) of the fixel's force in the
        gravity case (``force`` is its normal part); None when frictionless.
    utilisation : float or None
        With friction: ``tangential / (fixel mu * force)`` (0 for a purely
        normal force); None when frictionless.
    needed_for : tuple of str or None
        With friction in robust or loads mode, for a fixel that carries no
        load under gravity: the load cases that are not held without it
        (its job: e.g. ``MY-``, the disturbance moment about -Y).  None
        otherwise.
    """

    part: int
    face: str
    point: np.ndarray
    normal: np.ndarray
    force: float
    region: int
    st: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    tangential: float | None = None
    utilisation: float | None = None
    needed_for: tuple[str, ...] | None = None

    def contact(self) -> Contact:
        """The fixel as a point contact with the fixture (``b = -1``)."""
        return Contact(self.part, -1, self.point[None, :], self.normal, "fixel", self.face, "")


@dataclass
class Verification:
    """Checks run on a fixture before it is shown (:mod:`fixturing.core.verification`).

    Attributes
    ----------
    ok : bool
        Every check passed.
    verdict : str
        Stability verdict with the fixels as fixed point contacts.
    free_text : dict
        Part name -> the motions still free, in words.
    residual : float
        Relative equilibrium residual of the gravity case.
    cases_held : int
        Load cases with compressive equilibrium.
    cases_total : int
        Load cases checked.
    on_face : bool
        Every fixel lies on its face.
    in_region : bool
        Every fixel lies in its candidate region.
    messages : list of str
        What failed, or remarks (level motions left free).
    outside_parts : bool
        No fixel lies inside another part.
    """

    ok: bool
    verdict: str
    free_text: dict
    residual: float
    cases_held: int
    cases_total: int
    on_face: bool
    in_region: bool
    messages: list[str] = field(default_factory=list)
    outside_parts: bool = True


@dataclass
class SynthesisResult:
    """A fixture, or the reason there is none.

    Attributes
    ----------
    ok : bool
        True when the fixture passed verification.
    mode : str
    fewest : bool
    fixels : list of Fixel
    total_force : float
        Sum of fixel forces (N) in the gravity case.
    verification : Verification or None
    unheld_parts : list of int
        Parts that cannot be held with the allowed regions.
    solves : list of dict
    lp_fixel_count : int or None
        With ``fewest``: the count the plain LP gives, for comparison.
    mip_gap : float
    message : str
    seconds : float
    n_regions : int
        Candidate regions offered.
    n_samples : int
        Sampled candidate points offered (curved faces).
    rejected : list of Fixel
        When no fixture was found or it failed verification: the candidate
        fixels that were rejected (for diagnosis only; never shown as a
        fixture).  ``fixels`` is then empty.
    elements : list of FixtureElement
        Line and plane elements of the fixture (``fixture --elements``;
        :mod:`fixturing.core.elements`); empty for point fixels only.
    rejected_elements : list of FixtureElement
        Elements of a fixture that failed (for diagnosis only).
    """

    ok: bool
    mode: str
    fewest: bool
    fixels: list[Fixel]
    total_force: float
    verification: Verification | None
    unheld_parts: list[int]
    solves: list[dict]
    lp_fixel_count: int | None = None
    mip_gap: float = 0.0
    message: str = ""
    seconds: float = 0.0
    n_regions: int = 0
    n_samples: int = 0
    rejected: list[Fixel] = field(default_factory=list)
    elements: list = field(default_factory=list)
    rejected_elements: list = field(default_factory=list)


@dataclass
class SynthesisSettings:
    """Options of the synthesis.

    Parameters
    ----------
    mode : str
        ``gravity``, ``robust`` or ``immobilise``.
    fewest : bool
        Minimise the number of fixels (MIP) instead of the total force.
    disturbance : float
        Robust mode: disturbance force as a fraction of each part's weight
        (moments use the same fraction times the part's half size).
    tie_break : float
        Weight of the pull towards region centres (relative to force).
    time_limit : float
        MIP time limit in seconds.
    shared_cases : bool
        Robust and immobilise modes: solve every load case on one shared
        fixel LP whose right-hand side changes from case to case (faster on
        large assemblies).  Fixels are then shared between cases only
        through a lower force cost, so fixtures have more fixels.  The
        default (False) is seed 000's sequence: the fixels found in one load
        case are kept, as fixed contacts free to use, for the next.
    warm_start : bool
        Several load cases: warm-start HiGHS from the previous case's basis
        (the default sequence adds the earlier cases' fixels to the model as
        columns).  False: every case's LP is built and solved afresh.
    form : str
        ``parametric`` (default) or ``vertex``, see :data:`FORMS`.
    margin : float
        mm the centre of mass of every part must stay inside its support
        polygon (extra load cases, see :mod:`fixturing.core.loads`); 0: none.
    loads : tuple of Load
        ``loads`` mode: process loads held one at a time on top of gravity.
    grid_spacing : float
        With fixel friction: spacing (mm) of the candidate points in each
        convex region (0: a quarter of the region's longest extent); the
        corners, edge midpoints and centre are always candidates.
    elements : tuple of str
        Fixture element kinds synthesis may use: ``point``, ``line``,
        ``plane`` (:mod:`fixturing.core.elements`); the default, point
        fixels only, is the method above unchanged.
    element_pieces : int
        Pieces of each element's configuration range (seed 001: ten).
    plane_form : str
        Plane elements as a support ``plate`` on the whole region or as
        three coplanar ``pins``.
    """

    mode: str = "robust"
    fewest: bool = False
    disturbance: float = 0.1
    tie_break: float = 1e-3
    time_limit: float = 30.0
    form: str = "parametric"
    shared_cases: bool = False
    warm_start: bool = True
    margin: float = 0.0
    loads: tuple = ()
    grid_spacing: float = 0.0
    elements: tuple = ("point",)
    element_pieces: int = 10
    plane_form: str = "plate"

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise InputError(f"unknown fixel form {self.form!r}: use one of {', '.join(FORMS)}")
        if self.mode not in MODES:
            raise InputError(f"unknown mode {self.mode!r}: use one of {', '.join(MODES)}")
        if not (self.time_limit is not None and self.time_limit > 0 and math.isfinite(self.time_limit)):
            raise InputError(f"time limit must be a positive number of seconds, got {self.time_limit}")
        if not (math.isfinite(self.margin) and self.margin >= 0):
            raise InputError(f"--margin must be a length >= 0 in mm, got {self.margin}")
        if not (0 < self.disturbance < 10):
            raise InputError(f"disturbance must be between 0 and 10 (fraction of the weight), got {self.disturbance}")
        if not (self.grid_spacing >= 0):
            raise InputError(f"grid spacing must be a length >= 0 in mm, got {self.grid_spacing}")
        if tuple(self.elements) != ("point",):
            from .elements import check_kinds

            self.elements = check_kinds(self.elements)
        if not (isinstance(self.element_pieces, int) and self.element_pieces >= 1):
            raise InputError(f"element pieces must be a whole number >= 1, got {self.element_pieces!r}")
        if self.plane_form not in ("plate", "pins"):
            raise InputError(f"plane element form must be plate or pins, got {self.plane_form!r}")


__all__ = ["FORMS", "MODES", "Fixel", "SynthesisResult", "SynthesisSettings", "Verification"]
