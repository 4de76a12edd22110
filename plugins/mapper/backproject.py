"""Posed depth -> world points, and the floor-level ray samples that mark free space."""

from __future__ import annotations

import numpy as np

from momallm_pipeline.data import Observation


def backproject(obs: Observation, max_depth: float, stride: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World points ``(N, 3)`` of the valid depth pixels, their instance ids ``(N,)`` and
    their pixel indices ``(N, 2)`` as (v, u). ``stride`` subsamples rows and columns.

    Pinhole model in the OpenCV camera frame: ``x = (u - cx) z / fx``, ``y = (v - cy) z / fy``.
    """
    k = obs.intrinsics
    depth = obs.depth[::stride, ::stride]
    v, u = np.nonzero((depth > 0) & (depth <= max_depth) & np.isfinite(depth))
    z = depth[v, u].astype(np.float64)
    v = v * stride
    u = u * stride
    cam = np.stack([(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z], axis=-1)
    rot = obs.camera_to_world[:3, :3]
    world = cam @ rot.T + obs.camera_to_world[:3, 3]
    return world, obs.instance[v, u], np.stack([v, u], axis=-1)


def low_ray_samples(camera: np.ndarray, hits: np.ndarray, height: float, step: float,
                    max_samples: int = 64) -> np.ndarray:
    """World (x, y) samples along each camera->hit ray where the ray runs below ``height``.

    A ray that reaches a hit while passing a column below ``height`` proves that column holds
    nothing taller than that there, so its floor is free. This fills the gaps between the
    floor samples of far pixels (at 5 m a 256 px, 120 deg camera samples the floor only every
    ~0.2 m in range). The hit itself is excluded (it is classified by its own height).
    """
    cz = float(camera[2])
    if cz <= height or hits.size == 0:
        return np.zeros((0, 2))
    low = hits[:, 2] < height
    hits = hits[low]
    if hits.size == 0:
        return np.zeros((0, 2))
    t0 = (cz - height) / (cz - hits[:, 2])  # ray parameter where it drops below `height`
    horiz = np.linalg.norm(hits[:, :2] - camera[:2], axis=1)
    seg = (1.0 - t0) * horiz
    n = np.minimum(np.ceil(seg / step).astype(int), max_samples)
    keep = n > 0
    if not keep.any():
        return np.zeros((0, 2))
    hits, t0, n = hits[keep], t0[keep], n[keep]
    kmax = int(n.max())
    ks = np.arange(kmax)[None, :]
    t = t0[:, None] + (1.0 - t0[:, None]) * ks / n[:, None]
    valid = ks < n[:, None]
    xy = camera[None, None, :2] + t[..., None] * (hits[:, None, :2] - camera[None, None, :2])
    return xy[valid]
