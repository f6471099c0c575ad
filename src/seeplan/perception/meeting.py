"""Where two parts lying end to end meet: a blob that is two parts touching across neighbouring
cells is cut there, not at the cells' border (a part lies up to half a pitch off its cell's
centre, so the border can run through the end of one of them, whose points would then be taken
for the other's).  Used by the first look (:mod:`seeplan.perception.columns`) and by tracking
(:func:`seeplan.perception.column_fit.by_cells`).

Input: the blob's points (table frame, metres), the centres of the two cells.  Output: which
points lie beyond the meeting, on the second cell's side.
"""

from __future__ import annotations

import numpy as np

from seeplan.perception.localize import MIN_POINTS

WINDOW_M = 0.03  # two parts end to end meet this near their cells' border
BIN_M = 0.003
STEP_M = 0.005  # where they meet, the top steps, or dips, by this much


def beyond_meeting(points: np.ndarray, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The points on ``second``'s side of where the two parts meet (a boolean mask)."""
    way = (second - first) / np.linalg.norm(second - first)
    t = (points[:, :2] - (first + second) / 2) @ way  # along the line of the two cells, 0 at their border
    return t >= meeting(t, points[:, 2])


def meeting(t: np.ndarray, z: np.ndarray) -> float:
    """Where two parts end to end meet, along ``t`` (0: the border of their cells), within
    ``WINDOW_M`` of the border: where the top steps from one part's height to the other's, or,
    the parts as high, where it dips deepest (the gap between them); else the border."""
    edges = np.arange(-WINDOW_M, WINDOW_M + BIN_M / 2, BIN_M)
    mids = edges[:-1] + BIN_M / 2
    bins = np.digitize(t, edges) - 1
    tops = np.array([float(np.percentile(z[bins == k], 90)) if (bins == k).any() else 0.0
                     for k in range(len(mids))])
    sides = [z[t < -WINDOW_M], z[t > WINDOW_M]]
    if min(len(x) for x in sides) < MIN_POINTS:
        return 0.0
    before, after = (float(np.percentile(x, 90)) for x in sides)
    if abs(before - after) > STEP_M:  # a step: the cut that best fits each side's height
        misfit = [float(np.abs(tops - np.where(mids < c, before, after)).sum()) for c in edges]
        return float(edges[int(np.argmin(np.array(misfit) + np.abs(edges) * 1e-3))])  # ties: nearest the border
    k = int(np.argmin(tops + np.abs(mids) * 1e-3))
    return float(mids[k]) if tops[k] < min(before, after) - STEP_M else 0.0
