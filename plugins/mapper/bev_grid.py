"""The BEV grid of the voxel mapper: per-column evidence and the three-state occupancy.

The grid is aligned with the voxel lattice (one cell per voxel column) and grows when a
frame touches a column outside it, so no scene bounds are needed up front. Growth keeps
the lattice: cell (i, j) is voxel column (x0 + i, y0 + j).
"""

from __future__ import annotations

import math

import numpy as np

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, GridFrame

from .voxel_store import NO_VOXEL


class BevGrid:
    """``floor_seen``: the floor of the column was observed (a floor point, a low ray, or the
    robot standing there). ``top_label``: instance label of the column's top voxel in the
    band, ``NO_VOXEL`` if the band is empty. ``occupancy`` follows from both:
    occupied if the band holds a voxel, else free if the floor was seen, else unexplored."""

    def __init__(self, voxel_size: float, center: tuple[float, float], extent: float, margin: float) -> None:
        self.voxel_size = float(voxel_size)
        self.margin = max(1, int(math.ceil(margin / voxel_size)))
        half = max(1, int(math.ceil(extent / 2 / voxel_size)))
        cx, cy = (int(math.floor(c / voxel_size)) for c in center)
        self.x0, self.y0 = cx - half, cy - half
        shape = (2 * half, 2 * half)
        self.floor_seen = np.zeros(shape, dtype=bool)
        self.top_label = np.full(shape, NO_VOXEL, dtype=np.int32)
        self.occupancy = np.zeros(shape, dtype=np.uint8)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupancy.shape  # type: ignore[return-value]

    @property
    def frame(self) -> GridFrame:
        vs = self.voxel_size
        return GridFrame(origin=(self.x0 * vs, self.y0 * vs), cell_size=vs, shape=self.shape)

    def voxel_index(self, xy: np.ndarray) -> np.ndarray:
        """World (..., 2) -> voxel column indices (..., 2)."""
        return np.floor(np.asarray(xy) / self.voxel_size).astype(np.int64)

    def ensure(self, ij: np.ndarray) -> None:
        """Grow so that every voxel column in ``ij`` (N, 2) lies inside, plus the margin."""
        if ij.size == 0:
            return
        lo = ij.min(axis=0)
        hi = ij.max(axis=0)
        nx, ny = self.shape
        if lo[0] >= self.x0 and lo[1] >= self.y0 and hi[0] < self.x0 + nx and hi[1] < self.y0 + ny:
            return
        x0 = min(self.x0, int(lo[0]) - self.margin)
        y0 = min(self.y0, int(lo[1]) - self.margin)
        x1 = max(self.x0 + nx, int(hi[0]) + 1 + self.margin)
        y1 = max(self.y0 + ny, int(hi[1]) + 1 + self.margin)
        sl = (slice(self.x0 - x0, self.x0 - x0 + nx), slice(self.y0 - y0, self.y0 - y0 + ny))
        for name, fill in (("floor_seen", False), ("top_label", NO_VOXEL), ("occupancy", UNEXPLORED)):
            old = getattr(self, name)
            new = np.full((x1 - x0, y1 - y0), fill, dtype=old.dtype)
            new[sl] = old
            setattr(self, name, new)
        self.x0, self.y0 = x0, y0

    def cells(self, ij: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Array indices of voxel columns (call :meth:`ensure` first)."""
        return ij[:, 0] - self.x0, ij[:, 1] - self.y0

    def refresh(self, ci: np.ndarray, cj: np.ndarray) -> None:
        """Recompute the occupancy of the given cells from their evidence."""
        state = np.where(self.floor_seen[ci, cj], FREE, UNEXPLORED).astype(np.uint8)
        state[self.top_label[ci, cj] != NO_VOXEL] = OCCUPIED
        self.occupancy[ci, cj] = state
