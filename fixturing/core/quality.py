"""Grasp and fixture quality metrics (seed 003, section 7).

* **Ferrari-Canny epsilon**: the radius of the largest ball about the origin
  inside the set of wrenches the contacts can apply with bounded forces.
  ``L1``: the convex hull of all primitive wrenches (the contact normal
  forces sum to at most 1 N).  ``Linf``: the Minkowski sum of the hulls of
  ``{0}`` and each contact's primitive wrenches (every normal force at most
  1 N).  Moments are divided by a characteristic length ``L`` (reported with
  the value): epsilon is in N per N of contact force, i.e. dimensionless.
* **Expected-force metric** (Brost & Goldberg, cited by seed 003): the
  largest contact normal force needed to resist each of a list of expected
  loads, minimised by an LP per load.

Columns come from :func:`fixturing.core.closure.contact_wrenches`, where
each friction-cone edge has normal component 1 (so the bounds above are on
normal forces).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import lp
from .closure import ContactWrenches
from .errors import InputError

#: Largest number of points a Minkowski-sum step may produce before the
#: L-infinity epsilon gives up (it then reports NaN and says why).
LINF_POINT_LIMIT = 3000

#: Largest number of contact points for the L-infinity epsilon.
LINF_MAX_CONTACTS = 12

#: Largest number of primitive wrenches (contact points times cone edges) for
#: the L1 epsilon.  The six-dimensional hull of friction-cone edges around a
#: pin in a hole is nearly flat, with nearly all points on it: qhull took
#: 2 s for 424 such wrenches, 6 s for 624 and 40 s for 1024 (about n^3.5),
#: and did not finish in minutes for the 6944 of a bushing's 868 contact
#: points.  Beyond the limit the value is not computed and the note says so.
L1_MAX_WRENCHES = 400


@dataclass
class Epsilon:
    """A Ferrari-Canny value with the length it was computed with.

    Attributes
    ----------
    value : float
        Radius of the largest ball (0 when the origin is not inside, NaN
        when it could not be computed).
    norm : str
        ``L1`` or ``Linf``.
    length : float
        Characteristic length in mm that divides the moments.
    direction : (6,) array or None
        Unit normal of the nearest facet: the weakest wrench direction.
    note : str
    """

    value: float
    norm: str
    length: float
    direction: np.ndarray | None = None
    note: str = ""

    def as_dict(self) -> dict:
        """For JSON reports."""
        return {"value": None if not np.isfinite(self.value) else float(self.value),
                "norm": self.norm, "characteristic_length_mm": self.length,
                "weakest_direction": None if self.direction is None else
                [float(x) for x in self.direction], "note": self.note}


def _hull_epsilon(points: np.ndarray) -> tuple[float, np.ndarray | None, str]:
    """Distance from the origin to the boundary of conv(points) (points in rows)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) < 7 or np.linalg.matrix_rank(points - points.mean(0), tol=1e-9) < 6:
        return 0.0, None, "the wrenches do not span six dimensions"
    try:
        hull = ConvexHull(points)
    except QhullError as exc:  # pragma: no cover - degenerate input
        return float("nan"), None, f"qhull failed: {str(exc).splitlines()[0]}"
    offsets = -hull.equations[:, -1]  # n . x <= offset inside, n unit
    k = int(np.argmin(offsets))
    if offsets[k] <= 1e-12:
        return 0.0, hull.equations[k, :-1].copy(), "the origin is not inside the wrench hull"
    return float(offsets[k]), hull.equations[k, :-1].copy(), ""


def epsilon_l1(cw: ContactWrenches, limit: bool = True) -> Epsilon:
    """Ferrari-Canny epsilon with the contact normal forces summing to 1.

    With ``limit`` and more than :data:`L1_MAX_WRENCHES` primitive wrenches
    it is 0 when they do not positively span R^6 (an LP decides), and
    otherwise not computed (NaN, with the reason in the note).

    Parameters
    ----------
    cw : ContactWrenches
    limit : bool
        Apply :data:`L1_MAX_WRENCHES` (the quality report).  A caller that
        needs the number to compare placements (``layouts``) passes False:
        the hull is then built whatever its size.

    Returns
    -------
    Epsilon
    """
    if limit and cw.G.shape[1] > L1_MAX_WRENCHES:
        outside = _not_spanning(cw.G)
        if outside:  # no ball at all: decided without the hull
            return Epsilon(0.0, "L1", cw.length, None, outside)
        return Epsilon(float("nan"), "L1", cw.length, None,
                       f"not computed for more than {L1_MAX_WRENCHES} contact wrenches "
                       f"({cw.G.shape[1]}: {cw.n_contacts} contact points)")
    value, direction, note = _hull_epsilon(cw.G.T)
    return Epsilon(value, "L1", cw.length, direction, note)


def _reduce(points: np.ndarray) -> np.ndarray:
    """The vertices of conv(points) (all points when they are not full-dimensional)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) <= 7:
        return points
    if np.linalg.matrix_rank(points - points.mean(0), tol=1e-9) < points.shape[1]:
        return np.unique(np.round(points, 12), axis=0)
    try:
        return points[ConvexHull(points).vertices]
    except QhullError:  # pragma: no cover
        return points


def _not_spanning(G: np.ndarray) -> str:
    """Why the columns of ``G`` (6, m) do not positively span R^6, or ``""`` when they do."""
    from .closure import MARGIN_TOL, RANK_TOL, positive_span_margin

    s = np.linalg.svd(G, compute_uv=False) if G.shape[1] else np.zeros(0)
    if G.shape[1] < 7 or int(np.sum(s > RANK_TOL * max(float(s.max()), 1.0))) < 6:
        return "the wrenches do not span six dimensions"
    if positive_span_margin(G) <= MARGIN_TOL:
        return "the origin is not inside the wrench hull"
    return ""


def epsilon_linf(cw: ContactWrenches) -> Epsilon:
    """Ferrari-Canny epsilon with every contact normal force at most 1.

    The wrench set is the Minkowski sum over contacts of
    ``conv({0} U edges_i)``, built one contact at a time and reduced to
    its vertices after each step.

    Parameters
    ----------
    cw : ContactWrenches

    Returns
    -------
    Epsilon
    """
    outside = _not_spanning(cw.G)
    if outside:
        # 0 lies inside the Minkowski sum exactly when the primitive wrenches
        # positively span R^6; on its boundary (a box resting on a floor, with
        # or without friction) the largest ball has radius 0.
        return Epsilon(0.0, "Linf", cw.length, None, outside)
    if cw.n_contacts > LINF_MAX_CONTACTS:
        return Epsilon(float("nan"), "Linf", cw.length, None,
                       f"not computed for more than {LINF_MAX_CONTACTS} contact points")
    acc = np.zeros((1, 6))
    for i in range(cw.n_contacts):
        own = np.vstack([np.zeros((1, 6)), cw.G[:, cw.owner == i].T])
        if len(acc) * len(own) > LINF_POINT_LIMIT:
            return Epsilon(float("nan"), "Linf", cw.length, None,
                           f"more than {LINF_POINT_LIMIT} candidate points; use fewer cone edges")
        acc = _reduce((acc[:, None, :] + own[None, :, :]).reshape(-1, 6))
    value, direction, note = _hull_epsilon(acc)
    return Epsilon(value, "Linf", cw.length, direction, note)


@dataclass
class ExpectedForce:
    """The expected-force metric: largest contact force over the expected loads.

    Attributes
    ----------
    value : float
        Max over loads of the smallest achievable largest normal force (N);
        ``inf`` when some load cannot be resisted at all.
    per_load : list of float
        The same per load.
    names : list of str
    forces : list of (n_contacts,) arrays
        Normal force on each contact for each load (NaN where not held).
    """

    value: float
    per_load: list[float]
    names: list[str]
    forces: list[np.ndarray] = field(default_factory=list)


def min_max_force(cw: ContactWrenches, load: np.ndarray, backend: str | None = None
                  ) -> tuple[float, np.ndarray]:
    """Smallest largest contact normal force that balances a load.

    Parameters
    ----------
    cw : ContactWrenches
    load : (6,) array
        The external wrench in ``cw``'s units (see :meth:`ContactWrenches.wrench`).

    Returns
    -------
    (float, (n_contacts,) array)
        ``inf`` and NaNs when the contacts cannot balance the load.
    """
    m, n = cw.G.shape[1], cw.n_contacts
    # variables lam (m), s ; min s ; G lam = -load ; sum_{k in i} lam_k - s <= 0
    c = np.zeros(m + 1)
    c[-1] = 1.0
    A_eq = np.hstack([cw.G, np.zeros((6, 1))])
    A_ub = np.zeros((n, m + 1))
    A_ub[cw.owner, np.arange(m)] = 1.0
    A_ub[:, -1] = -1.0
    res = lp.solve(c, A_eq=A_eq, b_eq=-np.asarray(load, dtype=float), A_ub=A_ub, b_ub=np.zeros(n),
                   backend=backend)
    if not res.ok:
        return float("inf"), np.full(n, np.nan)
    lam = res.x[:m]
    per = np.bincount(cw.owner, weights=lam, minlength=n)
    return float(res.x[-1]), per


def expected_force(cw: ContactWrenches, loads: list[tuple[str, np.ndarray]],
                   backend: str | None = None) -> ExpectedForce:
    """The expected-force metric over named loads (seed 003, Brost & Goldberg).

    Parameters
    ----------
    cw : ContactWrenches
    loads : list of (name, (6,) array)
        External wrenches in ``cw``'s units.

    Returns
    -------
    ExpectedForce
    """
    if not loads:
        raise InputError("the expected-force metric needs at least one load")
    vals, forces = [], []
    for _, w in loads:
        v, per = min_max_force(cw, w, backend)
        vals.append(v)
        forces.append(per)
    return ExpectedForce(max(vals), vals, [n for n, _ in loads], forces)
