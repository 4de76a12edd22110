"""Leading-out vs within-room frontiers, by filling the holes of the explored map.

An unexplored patch enclosed by explored cells (the far corner of a room behind a
table, a spot the camera never saw) is a hole of the explored region: filling the holes
makes it explored. Unexplored space that connects to the unknown outside (through a
doorway or past the end of a corridor) is not enclosed and stays unexplored. A frontier
that touches a cell still unexplored after filling leads out to new space; the others
are unexplored areas within a room.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy import ndimage

from momallm_pipeline.data import UNEXPLORED, Frontier, FrontierKind

from .gvd import explored_bbox

def outside_unexplored(occupancy: np.ndarray) -> np.ndarray:
    """Mask of unexplored cells that hole filling leaves unexplored (open to the unknown).

    Computed on the explored bounding box plus one unexplored ring, which joins every
    region that reaches the box edge to the outside, exactly as on the full map."""
    out = occupancy == UNEXPLORED
    box = explored_bbox(occupancy, margin=1)
    if box is None:
        return out
    explored = occupancy[box] != UNEXPLORED
    explored = np.pad(explored, 1, constant_values=False)
    # 4-connected background: an unexplored region leaks out only through an edge, not
    # through the diagonal gap between two wall cells.
    filled = ndimage.binary_fill_holes(explored)[1:-1, 1:-1]
    out[box] = ~filled
    return out


def frontier_kinds(occupancy: np.ndarray, frontiers: Sequence[Frontier]) -> list[FrontierKind]:
    """``leading_out`` or ``within_room`` for each frontier (same order)."""
    if not frontiers:
        return []
    outside = outside_unexplored(occupancy)
    cells = np.concatenate([np.asarray(f.cells, dtype=int).reshape(-1, 2) for f in frontiers])
    owner = np.repeat(np.arange(len(frontiers)), [len(np.asarray(f.cells).reshape(-1, 2)) for f in frontiers])
    leads = np.zeros(len(frontiers), dtype=bool)
    nx, ny = occupancy.shape
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            i, j = cells[:, 0] + di, cells[:, 1] + dj
            ok = (i >= 0) & (j >= 0) & (i < nx) & (j < ny)
            hit = np.zeros(len(cells), dtype=bool)
            hit[ok] = outside[i[ok], j[ok]]
            leads[owner[hit]] = True
    return ["leading_out" if x else "within_room" for x in leads]
