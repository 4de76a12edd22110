"""A sparse voxel map as a sorted numpy hash: packed int64 voxel keys with one instance label each.

Why not a Python dict or open3d: a frame brings ~10^4 new voxels, and sorted numpy arrays
merge them with a handful of vectorised calls (``searchsorted`` + ``insert``), while a dict
needs a Python loop per voxel. open3d's ``VoxelBlockGrid`` would need ``libusb`` and its
own TSDF semantics; it does not even import on this machine.

Keys are sorted so that the voxels of one BEV column ``(ix, iy)`` are contiguous and ordered
by height: the top voxel of a column within a height band is one ``searchsorted`` away.
"""

from __future__ import annotations

import numpy as np

#: Voxel indices along x and y may range over [-2^20, 2^20): +-78 km at 7.5 cm.
_XY_OFFSET = 1 << 20
_XY_SPAN = 1 << 21
#: Heights: index iz in [-Z_OFFSET, NZ - Z_OFFSET), i.e. -0.6 m .. 4.2 m at 7.5 cm.
NZ = 64
Z_OFFSET = 8
#: ``top_label`` value of a column with no voxel in the band.
NO_VOXEL = -2


def pack_columns(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    """Column keys of voxel xy indices (int64)."""
    return (ix.astype(np.int64) + _XY_OFFSET) * _XY_SPAN + (iy.astype(np.int64) + _XY_OFFSET)


def unpack_columns(col: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return col // _XY_SPAN - _XY_OFFSET, col % _XY_SPAN - _XY_OFFSET


def pack(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """Voxel keys of integer voxel indices; ``iz`` must lie in the supported height range."""
    return pack_columns(ix, iy) * NZ + (iz.astype(np.int64) + Z_OFFSET)


class VoxelStore:
    """Occupied voxels with the instance label last observed in each (``-1``: unlabelled)."""

    def __init__(self, voxel_size: float) -> None:
        self.voxel_size = float(voxel_size)
        self.keys = np.zeros(0, dtype=np.int64)
        self.labels = np.zeros(0, dtype=np.int32)

    def __len__(self) -> int:
        return int(self.keys.size)

    def clear(self) -> None:
        self.keys = np.zeros(0, dtype=np.int64)
        self.labels = np.zeros(0, dtype=np.int32)

    def insert(self, keys: np.ndarray, labels: np.ndarray) -> np.ndarray:
        """Add voxels (duplicates allowed; the last label of a key wins, also over the stored
        one). Returns the unique column keys touched."""
        if keys.size == 0:
            return np.zeros(0, dtype=np.int64)
        # Last occurrence of each key: unique on the reversed arrays keeps first = last.
        rev_keys = keys[::-1]
        ukeys, first = np.unique(rev_keys, return_index=True)
        ulabels = labels[::-1][first].astype(np.int32)
        pos = np.searchsorted(self.keys, ukeys)
        hit = pos < self.keys.size
        hit[hit] = self.keys[pos[hit]] == ukeys[hit]
        self.labels[pos[hit]] = ulabels[hit]
        new = ~hit
        if new.any():
            self.keys = np.insert(self.keys, pos[new], ukeys[new])
            self.labels = np.insert(self.labels, pos[new], ulabels[new])
        return np.unique(ukeys // NZ)

    def remove_label(self, label: int) -> np.ndarray:
        """Delete every voxel carrying ``label``; returns the column keys that changed."""
        mask = self.labels == label
        if not mask.any():
            return np.zeros(0, dtype=np.int64)
        cols = np.unique(self.keys[mask] // NZ)
        self.keys = self.keys[~mask]
        self.labels = self.labels[~mask]
        return cols

    def column_top(self, cols: np.ndarray, iz_low: int, iz_high: int) -> tuple[np.ndarray, np.ndarray]:
        """For each column key, the highest voxel with ``iz_low <= iz <= iz_high``: its ``iz``
        and label, or ``(NO_VOXEL, NO_VOXEL)`` when the band of that column is empty."""
        top_z = np.full(cols.shape, NO_VOXEL, dtype=np.int64)
        top_label = np.full(cols.shape, NO_VOXEL, dtype=np.int32)
        if self.keys.size == 0 or cols.size == 0:
            return top_z, top_label
        base = cols.astype(np.int64) * NZ
        hi = base + (iz_high + Z_OFFSET)
        lo = base + (iz_low + Z_OFFSET)
        idx = np.searchsorted(self.keys, hi, side="right") - 1
        ok = idx >= 0
        ok[ok] = self.keys[idx[ok]] >= lo[ok]
        top_z[ok] = self.keys[idx[ok]] - base[ok] - Z_OFFSET
        top_label[ok] = self.labels[idx[ok]]
        return top_z, top_label

    def centers(self, mask: np.ndarray | None = None) -> np.ndarray:
        """World (x, y, z) centres of the stored voxels (optionally a boolean subset)."""
        keys = self.keys if mask is None else self.keys[mask]
        cols = keys // NZ
        iz = keys % NZ - Z_OFFSET
        ix, iy = unpack_columns(cols)
        return (np.stack([ix, iy, iz], axis=-1).astype(float) + 0.5) * self.voxel_size
