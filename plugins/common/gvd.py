"""The generalized Voronoi diagram of a BEV map's free space, as a skeleton image.

Obstacles are every cell that is not free: occupied cells and unexplored cells, so the
border between explored and unexplored space repels the diagram like a wall. They are
inflated by a few cells so the diagram keeps clear of walls and does not squeeze through
gaps the robot cannot use. The skeleton is the medial axis of what is left, the ridges
of its distance transform (``common.medial_axis``): the GVD of the inflated obstacles,
with a branch into every room corner. ``method="thin"`` takes a topological thinning
instead (skimage's ``skeletonize``): faster and with fewer branches, but open room
interiors get no nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from momallm_pipeline.data import FREE, UNEXPLORED


@dataclass
class FreeSpaceSkeleton:
    """The skeleton of a map crop. ``offset`` is the map cell of the crop's (0, 0);
    ``clearance`` is the distance (cells) from each traversable cell to the nearest
    inflated obstacle, plus the inflation radius, i.e. to the nearest real obstacle."""

    skeleton: np.ndarray  # (h, w) bool
    traversable: np.ndarray  # (h, w) bool
    clearance: np.ndarray  # (h, w) float32, cells
    offset: tuple[int, int]


def _disk(radius: int) -> np.ndarray:
    r = np.arange(-radius, radius + 1)
    return (r[:, None] ** 2 + r[None, :] ** 2) <= radius * radius


def explored_bbox(occupancy: np.ndarray, margin: int) -> tuple[slice, slice] | None:
    """The bounding box of explored cells grown by ``margin`` cells (clipped), or None.

    Everything downstream works on this crop, so the cost grows with the explored area
    rather than with the allocated map."""
    explored = occupancy != UNEXPLORED
    rows = np.flatnonzero(explored.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(explored.any(axis=0))
    i0, i1 = max(rows[0] - margin, 0), min(rows[-1] + margin + 1, occupancy.shape[0])
    j0, j1 = max(cols[0] - margin, 0), min(cols[-1] + margin + 1, occupancy.shape[1])
    return slice(i0, i1), slice(j0, j1)


def free_space_skeleton(occupancy: np.ndarray, inflation_cells: int,
                        method: str = "thin") -> FreeSpaceSkeleton | None:
    """Skeleton of the free space of ``occupancy`` after inflating every non-free cell by
    ``inflation_cells``. ``method``: ``thin`` (topological thinning) or ``medial_axis``
    (ridges of the distance transform, with a branch into every convex corner).
    None when nothing traversable is left."""
    from skimage.morphology import skeletonize

    from .medial_axis import medial_axis

    box = explored_bbox(occupancy, margin=inflation_cells + 2)
    if box is None:
        return None
    crop = occupancy[box]
    blocked = crop != FREE
    if inflation_cells > 0:
        # Pad with "blocked" so the crop edge acts like the unexplored space beyond it.
        padded = np.pad(blocked, inflation_cells, constant_values=True)
        grown = ndimage.binary_dilation(padded, structure=_disk(inflation_cells))
        blocked = grown[inflation_cells:-inflation_cells, inflation_cells:-inflation_cells]
    traversable = ~blocked
    if not traversable.any():
        return None
    distance = ndimage.distance_transform_edt(traversable)
    clearance = distance.astype(np.float32) + float(inflation_cells)
    if method == "thin":
        skeleton = skeletonize(traversable)
    elif method == "medial_axis":
        skeleton = medial_axis(traversable, distance)
    else:
        raise ValueError(f"skeleton method must be 'thin' or 'medial_axis', got {method!r}")
    return FreeSpaceSkeleton(skeleton=skeleton, traversable=traversable, clearance=clearance,
                             offset=(box[0].start, box[1].start))
