"""The medial axis (ridges of the distance transform) with its lookup tables built once.

``skimage.morphology.medial_axis`` rebuilds two 512-entry lookup tables at every call by
labelling 1024 tiny patterns, which costs ~15 ms per call however small the image: half
of a scene-graph update. This module computes the same tables once per process and then
runs the same one-pass thinning that skimage uses (its compiled loop), with ties broken
in raster order instead of by a random permutation, so the result is deterministic with
no generator to pass. If skimage's compiled helpers ever move, it falls back to the
public function.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import ndimage

_EIGHT = np.ones((3, 3), dtype=bool)


@lru_cache(maxsize=1)
def _tables() -> tuple[np.ndarray, np.ndarray]:
    """(keep table, cornerness table) over the 512 3x3 neighbourhood patterns, numbered
    ``sum(2**k)`` over set pixels ``k`` in row-major order (centre = bit 4)."""
    index = np.arange(512)
    patterns = ((index[:, None] >> np.arange(9)) & 1).astype(bool).reshape(512, 3, 3)
    centre = np.zeros((3, 3), dtype=bool)
    centre[1, 1] = True
    components = np.array([ndimage.label(p, _EIGHT)[1] for p in patterns])
    without = np.array([ndimage.label(p & ~centre, _EIGHT)[1] for p in patterns])
    count = patterns.reshape(512, 9).sum(axis=1)
    # Keep a foreground pixel whose removal changes connectivity, or with < 3 pixels set.
    keep = patterns[:, 1, 1] & ((components != without) | (count < 3))
    cornerness = 9 - count  # background pixels around: more "cornery" pixels go last
    return np.ascontiguousarray(keep, dtype=np.uint8), cornerness


def medial_axis(image: np.ndarray, distance: np.ndarray | None = None) -> np.ndarray:
    """Boolean medial axis of the foreground of ``image``. ``distance`` is its Euclidean
    distance transform if the caller already has it."""
    img = np.asarray(image, dtype=bool)
    try:
        from skimage.morphology._skeletonize_various_cy import _skeletonize_loop, _table_lookup_index
    except ImportError:  # pragma: no cover - depends on skimage internals
        from skimage.morphology import medial_axis as sk_medial_axis

        return sk_medial_axis(img, rng=0)
    if img.shape[0] < 3 or img.shape[1] < 3 or not img.any():
        from skimage.morphology import medial_axis as sk_medial_axis

        return sk_medial_axis(img, rng=0)
    keep, cornerness = _tables()
    if distance is None:
        distance = ndimage.distance_transform_edt(img)
    corner = cornerness[_table_lookup_index(np.ascontiguousarray(img, np.uint8))]
    ii, jj = np.nonzero(img)
    # Process thin parts first (small distance), then the cornery pixels last, as skimage.
    order = np.lexsort((np.arange(len(ii)), corner[ii, jj], distance[ii, jj])).astype(np.int32)
    result = np.ascontiguousarray(img, dtype=np.uint8)
    _skeletonize_loop(result, np.ascontiguousarray(ii, dtype=np.intp), np.ascontiguousarray(jj, dtype=np.intp),
                      np.ascontiguousarray(order), keep)
    return result.astype(bool)
