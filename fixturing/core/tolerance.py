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
    force_residual_factor : float
        The force LP's answer counts as an equilibrium while its relative
        residual stays below this multiple of ``lp_feasibility`` (the
        solver's own tolerance; verification then asks for ``lp_feasibility``).
    motion_keep_qp, motion_keep_lp : float
        The clean fall-down motion (least squares with HiGHS' QP, else least
        L1) must keep at least this fraction of the steepest motion's rate
        of energy loss.
    moving_part : float
        A part takes part in a motion when its largest velocity component
        exceeds this fraction of the motion's largest one.
    zero_work : float
        A zero-work motion exists when the LP that looks for one reaches more
        than this fraction of its random direction's L1 norm.
    rank : float
        Singular values below this (times the largest one, where that exceeds
        1) count as zero when the free motions of a part are found.
    unit_zero : float
        Components of unit vectors below this count as zero (level motions,
        separating directions, snapped axes, edge-on faces); a world axis
        lies in a span when its projection exceeds ``1 - unit_zero``.
    same_axis : float
        Two unit directions are the same, and an axis is vertical, when their
        dot product exceeds ``1 - same_axis``.
    axis_word_cos : float
        A direction whose cosine with a world axis exceeds this (about 2.6
        degrees) is named by that axis ("+X"); a one-sided motion that close
        to a two-sided slide is that slide.
    same_normal_cos : float
        Two normals agree (two fixels within the gap are one; a contact
        pushes along a face's normal) when their cosine exceeds this.
    fixel_force : float
        A candidate region keeps its fixel when the LP's force there exceeds
        this fraction of the largest fixel force.
    load_zero : float
        A disturbance load case with no component above this (scaled) is
        dropped (a body of revolution needs no hold about its axis).
    reduced_cost : float
        Column generation over faces (:mod:`fixturing.core.face_pricing`):
        the master LP's duals must price every vertex of every face left
        unbuilt at ``>= -reduced_cost`` (the reduced cost of a unit fixel
        force, which costs 1; else every face is built), and the LP over the
        built regions is the answer when it is within this fraction of the
        master's optimum.  HiGHS' dual feasibility tolerance.  The same
        bound prices the regions left out of a robust load case's working
        LP (:mod:`fixturing.core.region_pricing`).
    hull_shrink_slack : float
        The polygon priced for a face not built is its hull shrunk by this
        fraction less than its regions are (so that it contains them
        whatever the rounding of the face's area).
    certificate_share : float
        Verification's level certificate (a dual point of the non-level
        motion LP) counts when its residual is below this share of that
        LP's own threshold.
    region_slack : float
        Verification accepts a fixel this fraction of its part's size (a
        part smaller than 1 mm counts as 1 mm) outside its region's boundary.
    support_edge : float
        A centre of mass whose distance to its support polygon's edge is at
        most this fraction of the support points' spread (at least 1 mm) is
        on the edge: a ball on one point support is 1e-14 mm from it,
        neither inside nor outside.
    element_width : float
        A line or plane element needs a candidate region at least this
        fraction of its part's size wide (no plate on a sliver).
    patch_depth_factor : float
        Contact points within this many gaps (plus ``unit_zero`` mm) of a
        face's plane belong to its contact patch (a patch may span parallel
        steps).
    convexity : float
        A polygon is convex when its convex hull's area exceeds its own by at
        most this fraction; slabs narrower than this (mm) are dropped when a
        region is cut into convex pieces.
    max_gap_fraction : float
        The gap (given or default) may be at most this fraction of the
        smallest dimension of every part; larger gaps find spurious
        contacts and are refused.
    slip_speed : float
        In a failure motion with friction, a contact point slides (or opens)
        when its tangential (normal) speed exceeds this fraction of the
        fastest contact point's speed.
    friction_leans : float
        A part counts as held by friction when a contact's utilisation
        ``|f_t| / (mu f_n)`` exceeds this (or it could slide without friction).
    mu_accuracy : float
        Absolute accuracy of the smallest coefficient of friction that holds
        (bisection on the force LP).
    friction_round_off : float
        With friction, a fixel whose LP force is below this fraction of the
        load case's largest load (a load that friction alone holds) is dropped.
    support_force : float
        With friction, a cone edge carries load in an equilibrium (and so
        can neither open nor slide in a zero-work motion) when its force
        exceeds this fraction of the largest one.
    lock_rank : float
        The loaded cone edges of one contact lock its two parts together
        when the smallest singular value of their wrenches exceeds this
        fraction of the largest (full rank 6, clearly).
    artificial_share : float
        A robust load case's working LP over some of the regions
        (:mod:`fixturing.core.region_pricing`) is the full LP's answer only
        when its artificial columns carry at most this fraction of
        ``lp_feasibility`` times the case's load (``|b|_1``, at least 1);
        else every region is added.
    certificate_support : float
        The zero-work certificate built from the load cases' forces uses
        the columns whose summed force exceeds this fraction of the largest
        (its residual is checked whatever it is).
    """

    gap: float = 0.0
    angle_deg: float = 0.5
    penetration: float = 0.0
    area: float = 0.0
    relative_gap: float = 1e-5
    lp_feasibility: float = 1e-6
    motion: float = 1e-6
    force_residual_factor: float = 1e3
    motion_keep_qp: float = 0.05
    motion_keep_lp: float = 0.9
    moving_part: float = 1e-6
    zero_work: float = 1e-7
    rank: float = 1e-9
    unit_zero: float = 1e-9
    same_axis: float = 1e-6
    axis_word_cos: float = 0.999
    same_normal_cos: float = 0.999
    fixel_force: float = 1e-7
    load_zero: float = 1e-12
    region_slack: float = 1e-6
    reduced_cost: float = 1e-7
    hull_shrink_slack: float = 1e-9
    certificate_share: float = 0.1
    patch_depth_factor: float = 2.0
    convexity: float = 1e-9
    max_gap_fraction: float = 0.05
    slip_speed: float = 1e-4
    friction_leans: float = 1e-3
    mu_accuracy: float = 1e-7
    friction_round_off: float = 1e-9
    support_force: float = 1e-6
    lock_rank: float = 1e-6
    element_width: float = 1e-3
    support_edge: float = 1e-9
    certificate_support: float = 1e-6
    artificial_share: float = 1e-3

    def resolved(self, model_size: float, largest_gap: float = float("inf")) -> "Tolerances":
        """Fill in the size-relative defaults for a model of ``model_size`` mm.

        Parameters
        ----------
        model_size : float
            Diagonal of the model's bounding box in mm.
        largest_gap : float, optional
            A default gap is at most this (mm; the parts' limit, see
            ``max_gap_fraction``), and never below 1e-4 mm.  A given gap
            is kept as it is.

        Returns
        -------
        Tolerances
            A copy with ``gap``, ``penetration`` and ``area`` set.
        """
        size = max(float(model_size), 1e-9)
        gap = self.gap if self.gap > 0 else max(min(size * self.relative_gap, largest_gap), 1e-4)
        pen = self.penetration if self.penetration > 0 else 2.0 * gap
        area = self.area if self.area > 0 else gap * gap
        return replace(self, gap=gap, penetration=pen, area=area)

    def as_dict(self) -> dict:
        """Return the settings as a plain dictionary (for reports)."""
        return asdict(self)
