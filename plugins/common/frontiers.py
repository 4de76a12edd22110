"""Frontier detection on a BEV occupancy grid.

A frontier cell is a free cell 8-adjacent to an unexplored cell. Frontier cells are
clustered by 8-connectivity; each cluster is represented by its medoid cell, so the
point a robot drives to is always a real frontier cell (a centroid of a curved frontier
can fall inside a wall). Shared by the mapper (which fills ``MapState.frontiers``) and
the room segmenter (which adds the leading-out / within-room semantics).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from momallm_pipeline.data import FREE, UNEXPLORED, Frontier, GridFrame

_EIGHT = np.ones((3, 3), dtype=bool)

#: Largest number of cells used to evaluate a medoid. Bigger clusters are evaluated on an
#: evenly spaced subsample of their cells, which keeps the cost O(cells) instead of O(cells^2).
MEDOID_SAMPLE = 256


def frontier_mask(occupancy: np.ndarray) -> np.ndarray:
    """Boolean mask of free cells with an unexplored cell among their 8 neighbours."""
    unexplored = occupancy == UNEXPLORED
    near_unexplored = ndimage.binary_dilation(unexplored, structure=_EIGHT)
    return (occupancy == FREE) & near_unexplored


def _medoid(cells: np.ndarray) -> np.ndarray:
    """The cell of ``cells`` (N, 2) with the smallest summed distance to the others.

    For N > MEDOID_SAMPLE both the candidates and the reference set are an evenly spaced
    subsample (the cells come in raster order, so the subsample spans the cluster)."""
    n = len(cells)
    if n <= 2:
        return cells[0]
    idx = np.unique(np.linspace(0, n - 1, min(n, MEDOID_SAMPLE)).round().astype(int))
    sample = cells[idx].astype(float)
    d = np.sqrt(((sample[:, None, :] - sample[None, :, :]) ** 2).sum(-1)).sum(1)
    return cells[idx[int(np.argmin(d))]]


def detect_frontiers(occupancy: np.ndarray, frame: GridFrame, min_size: int = 4) -> list[Frontier]:
    """Frontier clusters of ``occupancy`` (UNEXPLORED/FREE/OCCUPIED, x first).

    Clusters with fewer than ``min_size`` cells are dropped (single noisy cells at the edge
    of a depth image are not worth a trip). Ids are 0..n-1 in the raster order of each
    cluster's first cell (``i`` major, then ``j``), so the same map gives the same ids.
    """
    mask = frontier_mask(occupancy)
    labels, n = ndimage.label(mask, structure=_EIGHT)
    if n == 0:
        return []
    cells = np.argwhere(labels)  # raster order
    lab = labels[cells[:, 0], cells[:, 1]]
    order = np.argsort(lab, kind="stable")  # group by label, raster order inside a group
    cells, lab = cells[order], lab[order]
    starts = np.flatnonzero(np.r_[True, lab[1:] != lab[:-1]])
    groups = np.split(cells, starts[1:])
    # ndimage.label numbers clusters in the raster order of their first cell already.
    out: list[Frontier] = []
    for group in groups:
        if len(group) < min_size:
            continue
        medoid = _medoid(group)
        x, y = frame.to_world(medoid)
        out.append(Frontier(frontier_id=len(out), cells=group, point=(float(x), float(y))))
    return out
