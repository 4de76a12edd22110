"""Where the doorway of an open door is, from the map: the point the door density needs.

A mapper places a door at the centre of its observed points. For a closed door that is
the doorway; for an open one it is the middle of the swung leaf, about half a door width
into the room and half a width to the hinge side, off the graph's path through the
doorway. Cutting edges there splits the wrong thing (the corridor the leaf stands in)
and leaves the doorway whole.

The open leaf's BEV footprint is a line from its hinge. Swinging it back by a quarter
turn about either end, to either side, gives four candidate closed positions; the right
one lies across a gap in a wall: its cells are seen floor, there is seen floor on both
sides of it (a passage, not a wall face), and occupied wall cells (the jambs) continue
beyond both of its ends. That candidate's middle is the doorway.
"""

from __future__ import annotations

import numpy as np

from momallm_pipeline.data import FREE, OCCUPIED, GridFrame

#: Fewest footprint cells (and leaf length, cells) worth estimating from.
MIN_CELLS = 4
MIN_LENGTH_CELLS = 5


def _occupied_near(occ: np.ndarray, leaf: np.ndarray, point: np.ndarray, radius: float) -> bool:
    r = int(np.ceil(radius))
    ci, cj = int(round(point[0])), int(round(point[1]))
    i0, i1 = max(ci - r, 0), min(ci + r + 1, occ.shape[0])
    j0, j1 = max(cj - r, 0), min(cj + r + 1, occ.shape[1])
    if i0 >= i1 or j0 >= j1:
        return False
    ii, jj = np.mgrid[i0:i1, j0:j1]
    near = (ii - point[0]) ** 2 + (jj - point[1]) ** 2 <= radius * radius
    return bool(((occ[i0:i1, j0:j1] == OCCUPIED) & ~leaf[i0:i1, j0:j1] & near).any())


def _inside(points: np.ndarray, shape: tuple[int, int]) -> bool:
    idx = np.round(points)
    return bool(((idx >= 0) & (idx < np.asarray(shape))).all())


def _floor_share(occ: np.ndarray, leaf: np.ndarray, points: np.ndarray) -> float:
    idx = np.round(points).astype(int)
    return float(((occ[idx[:, 0], idx[:, 1]] == FREE) | leaf[idx[:, 0], idx[:, 1]]).mean())


def doorway_anchor(footprint: np.ndarray, occupancy: np.ndarray, frame: GridFrame) -> tuple[float, float] | None:
    """World (x, y) of the doorway of an open door with leaf cells ``footprint`` (N, 2),
    or None when the footprint does not look like a swung leaf next to a wall gap."""
    cells = np.asarray(footprint, dtype=float).reshape(-1, 2)
    if len(cells) < MIN_CELLS:
        return None
    inside = (cells[:, 0] >= 0) & (cells[:, 1] >= 0) & (cells[:, 0] < occupancy.shape[0]) \
        & (cells[:, 1] < occupancy.shape[1])
    cells = cells[inside]
    if len(cells) < MIN_CELLS:
        return None
    leaf = np.zeros(occupancy.shape, dtype=bool)
    leaf[cells[:, 0].astype(int), cells[:, 1].astype(int)] = True
    centre = cells.mean(axis=0)
    _, vecs = np.linalg.eigh(np.cov((cells - centre).T) + 1e-9 * np.eye(2))
    u = vecs[:, -1]  # along the leaf
    t = (cells - centre) @ u
    length = float(t.max() - t.min() + 1.0)
    if length < MIN_LENGTH_CELLS:
        return None
    v = np.array([-u[1], u[0]])
    best, best_score = None, 0.0
    for end in (centre + (t.min() - 0.5) * u, centre + (t.max() + 0.5) * u):
        for side in (v, -v):
            # The leaf swung shut about this end, to this side: a line across the doorway.
            line = end + side * np.linspace(0.5, length - 0.5, max(int(length), 2))[:, None]
            if not _inside(line, occupancy.shape):
                continue
            # The doorway is floor the camera saw: unexplored cells (an unseen stretch of
            # wall) do not count as open.
            open_share = _floor_share(occupancy, leaf, line)
            # A doorway is a passage: seen floor on both sides of the line, across it. A
            # line that runs along a wall face has the wall on one side.
            mid = end + side * (length * np.array([0.3, 0.5, 0.7]))[:, None]
            probes = np.concatenate([mid + s * k * u for s in (1.0, -1.0) for k in (2.0, 3.0, 4.0)])
            passage = _floor_share(occupancy, leaf, probes) if _inside(probes, occupancy.shape) else 0.0
            jambs = _occupied_near(occupancy, leaf, end - side * 1.5, 2.5) and \
                _occupied_near(occupancy, leaf, end + side * (length + 1.0), 2.5)
            if jambs and open_share >= 0.6 and passage >= 0.6 and open_share + passage > best_score:
                best, best_score = end + side * (length / 2.0), open_share + passage
    if best is None:
        return None
    x, y = frame.to_world(best)  # cell-index coordinates: index i is the centre of cell i
    return float(x), float(y)
