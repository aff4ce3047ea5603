"""Broad phase: pairs of parts whose bounding boxes come within the gap."""

from __future__ import annotations

import numpy as np


def candidate_pairs(bboxes: np.ndarray, gap: float, fixed: np.ndarray | None = None) -> np.ndarray:
    """Sweep and prune over axis-aligned boxes.

    Parameters
    ----------
    bboxes : (n, 6) array
        ``xmin, ymin, zmin, xmax, ymax, zmax`` per part.
    gap : float
        Boxes closer than this count as overlapping.
    fixed : (n,) bool array, optional
        Pairs of two fixed parts are dropped (they exchange no forces that
        matter).

    Returns
    -------
    (m, 2) int array
        Index pairs ``i < j``, sorted.
    """
    boxes = np.asarray(bboxes, dtype=float).reshape(-1, 6)
    n = len(boxes)
    if n < 2:
        return np.zeros((0, 2), dtype=int)
    lo = boxes[:, :3] - 0.5 * gap  # two boxes widened by half the gap each
    hi = boxes[:, 3:] + 0.5 * gap  # overlap exactly when they are within the gap
    axis = int(np.argmax(hi.max(0) - lo.min(0)))
    order = np.argsort(lo[:, axis], kind="stable")
    lo_s, hi_s = lo[order], hi[order]
    starts = lo_s[:, axis]
    # For each box, the boxes that start before it ends are the candidates.
    ends = np.searchsorted(starts, hi_s[:, axis], side="right")
    out: list[np.ndarray] = []
    for k in range(n):
        stop = ends[k]
        if stop <= k + 1:
            continue
        cand = np.arange(k + 1, stop)
        ok = np.all((lo_s[cand] <= hi_s[k]) & (hi_s[cand] >= lo_s[k]), axis=1)
        cand = cand[ok]
        if len(cand):
            out.append(np.column_stack((np.full(len(cand), order[k]), order[cand])))
    if not out:
        return np.zeros((0, 2), dtype=int)
    pairs = np.sort(np.vstack(out), axis=1)
    if fixed is not None:
        fixed = np.asarray(fixed, dtype=bool)
        pairs = pairs[~(fixed[pairs[:, 0]] & fixed[pairs[:, 1]])]
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
