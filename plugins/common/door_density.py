"""The door-density score of graph edges: how much of a door-centred Gaussian an edge crosses.

Every seen door carries an isotropic Gaussian of width ``sigma`` (equal weights). An
edge's score is the line integral of the mixture along the edge, in closed form: for a
straight segment the 2-D Gaussian splits into a factor across the segment and a 1-D
Gaussian along it, whose integral is a difference of normal CDFs. Each Gaussian is
unnormalised (peak 1) and the integral is divided by ``sigma * sqrt(2 pi)``, so the score
is dimensionless: 1.0 for an edge that runs straight through a door centre and extends
well past it on both sides, about 0.5 for an edge that ends at the door centre, and ~0
for an edge more than ~3 sigma away from every door.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr


def door_contributions(starts: np.ndarray, ends: np.ndarray, doors: np.ndarray,
                       sigma: float) -> np.ndarray:
    """Per-edge, per-door scores ``(m, d)`` for segments ``starts[k] -> ends[k]`` (``(m, 2)``
    metres) and door centres ``doors`` (``(d, 2)`` metres). Sum over axis 1 for the
    mixture score."""
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    doors = np.asarray(doors, dtype=float).reshape(-1, 2)
    if len(starts) == 0 or len(doors) == 0:
        return np.zeros((len(starts), len(doors)))
    seg = ends - starts
    length = np.linalg.norm(seg, axis=1)
    safe = np.where(length > 0, length, 1.0)
    u = seg / safe[:, None]
    rel = doors[None, :, :] - starts[:, None, :]  # (m, d, 2)
    t0 = np.einsum("mdk,mk->md", rel, u)  # along-edge coordinate of the door's foot point
    h2 = np.maximum((rel ** 2).sum(-1) - t0 ** 2, 0.0)  # squared distance across the edge
    along = ndtr((length[:, None] - t0) / sigma) - ndtr(-t0 / sigma)
    out = np.exp(-h2 / (2.0 * sigma * sigma)) * along
    out[length == 0] = 0.0
    return out
