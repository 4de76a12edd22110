"""True BEV occupancy and shortest paths, from the world's solid boxes (evaluation only).

Occupancy follows the mapper's cell states: ``OCCUPIED`` where any solid box reaches into
the height band ``[zmin, zmax]`` above the floor, ``FREE`` on the apartment's floor
elsewhere, ``UNEXPLORED`` (0) off the floor (outside the apartment). A cell counts as
occupied when a box overlaps it at all, as a voxel mapper marks a cell that holds any
surface point. The default band, 0.05-1.0 m (``simulator.occupancy_zmin/zmax``, the
same as mapper=voxel_bev's), keeps the floor out and must stop below the door lintels
(2.05 m), so that an open doorway is free.

Shortest paths run on the map with door leaves removed (all doors open), obstacles
inflated by the robot radius, with skimage's ``MCP_Geometric`` (8-connected, diagonal
steps cost sqrt 2).
"""

from __future__ import annotations

import math

import numpy as np

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, GridFrame

from .layout import Layout

_EPS = 1e-6
_SUPERSAMPLE = 4  # sub-cells per cell side for boxes that are not axis-aligned


def default_frame(layout: Layout, cell: float = 0.075, margin: float = 0.3) -> GridFrame:
    """A grid covering the layout's bounds plus ``margin``, its origin on a cell multiple."""
    xmin, ymin, xmax, ymax = layout.bounds
    ox = math.floor((xmin - margin) / cell) * cell
    oy = math.floor((ymin - margin) / cell) * cell
    nx = int(math.ceil((xmax + margin - ox) / cell))
    ny = int(math.ceil((ymax + margin - oy) / cell))
    return GridFrame(origin=(ox, oy), cell_size=cell, shape=(nx, ny))


def _fill_rect(grid: np.ndarray, frame: GridFrame, x0: float, y0: float, x1: float, y1: float) -> None:
    """Mark every cell the open rectangle (x0, x1) x (y0, y1) overlaps."""
    (ox, oy), cs = frame.origin, frame.cell_size
    i0 = max(int(math.floor((x0 - ox) / cs + _EPS)), 0)
    i1 = min(int(math.ceil((x1 - ox) / cs - _EPS)), grid.shape[0])
    j0 = max(int(math.floor((y0 - oy) / cs + _EPS)), 0)
    j1 = min(int(math.ceil((y1 - oy) / cs - _EPS)), grid.shape[1])
    if i1 > i0 and j1 > j0:
        grid[i0:i1, j0:j1] = True


def _fill_rotated(grid: np.ndarray, frame: GridFrame, centre, half, yaw: float) -> None:
    """Mark cells a rotated rectangle overlaps, by testing sub-cell sample points."""
    (ox, oy), cs = frame.origin, frame.cell_size
    c, s = math.cos(yaw), math.sin(yaw)
    ex, ey = abs(c) * half[0] + abs(s) * half[1], abs(s) * half[0] + abs(c) * half[1]
    i0, i1 = max(int((centre[0] - ex - ox) // cs), 0), min(int((centre[0] + ex - ox) // cs) + 1, grid.shape[0])
    j0, j1 = max(int((centre[1] - ey - oy) // cs), 0), min(int((centre[1] + ey - oy) // cs) + 1, grid.shape[1])
    if i1 <= i0 or j1 <= j0:
        return
    sub = (np.arange(_SUPERSAMPLE) + 0.5) / _SUPERSAMPLE
    xs = ox + (np.arange(i0, i1)[:, None] + sub[None, :]).reshape(-1) * cs
    ys = oy + (np.arange(j0, j1)[:, None] + sub[None, :]).reshape(-1) * cs
    dx, dy = xs[:, None] - centre[0], ys[None, :] - centre[1]
    inside = (np.abs(c * dx + s * dy) <= half[0]) & (np.abs(-s * dx + c * dy) <= half[1])
    hit = inside.reshape(i1 - i0, _SUPERSAMPLE, j1 - j0, _SUPERSAMPLE).any(axis=(1, 3))
    grid[i0:i1, j0:j1] |= hit


def rasterise_boxes(boxes: dict[str, np.ndarray], frame: GridFrame, zmin: float, zmax: float) -> np.ndarray:
    """Boolean (nx, ny) grid of cells overlapped by a box that reaches into [zmin, zmax]."""
    grid = np.zeros(frame.shape, dtype=bool)
    centre, half, yaw = boxes["centre"], boxes["half"], boxes["yaw"]
    in_band = (centre[:, 2] - half[:, 2] < zmax) & (centre[:, 2] + half[:, 2] > zmin)
    for k in np.nonzero(in_band)[0]:
        q = (yaw[k] / (math.pi / 2)) % 2.0
        quarter = round(q)
        if abs(q - quarter) < 1e-6:  # axis-aligned: exact cell ranges
            hx, hy = (half[k, 1], half[k, 0]) if quarter % 2 else (half[k, 0], half[k, 1])
            _fill_rect(grid, frame, centre[k, 0] - hx, centre[k, 1] - hy, centre[k, 0] + hx, centre[k, 1] + hy)
        else:
            _fill_rotated(grid, frame, centre[k], half[k], float(yaw[k]))
    return grid


def floor_mask(layout: Layout, frame: GridFrame) -> np.ndarray:
    """Cells on the apartment's floor: room interiors and door openings."""
    grid = np.zeros(frame.shape, dtype=bool)
    for r in layout.rooms:
        _fill_rect(grid, frame, r.xmin, r.ymin, r.xmax, r.ymax)
    thick = max((w.thickness for w in layout.walls), default=0.1)
    for d in layout.doors:
        hx, hy = (d.width / 2, thick / 2 + 0.01) if d.wall_axis == "x" else (thick / 2 + 0.01, d.width / 2)
        _fill_rect(grid, frame, d.center[0] - hx, d.center[1] - hy, d.center[0] + hx, d.center[1] + hy)
    return grid


def occupancy_grid(layout: Layout, boxes: dict[str, np.ndarray], frame: GridFrame, zmin: float,
                   zmax: float) -> np.ndarray:
    """uint8 BEV: FREE on floor, OCCUPIED where a box reaches into the band, else UNEXPLORED."""
    occ = np.full(frame.shape, UNEXPLORED, dtype=np.uint8)
    occ[floor_mask(layout, frame)] = FREE
    occ[rasterise_boxes(boxes, frame, zmin, zmax)] = OCCUPIED
    return occ


def traversable(occupancy: np.ndarray, frame: GridFrame, radius: float) -> np.ndarray:
    """Free cells whose centre keeps ``radius`` from every non-free cell's edge."""
    from scipy.ndimage import distance_transform_edt

    free = occupancy == FREE
    clearance = (distance_transform_edt(free) - 0.5) * frame.cell_size
    return free & (clearance >= radius - _EPS)


def path_cost_field(trav: np.ndarray, frame: GridFrame, start_xy) -> tuple[np.ndarray, float]:
    """Path length (m) from ``start_xy`` to every traversable cell (inf elsewhere). A start
    off the traversable set is snapped to the nearest traversable cell; the snap distance
    is returned and is not part of the field."""
    from skimage.graph import MCP_Geometric

    if not trav.any():
        return np.full(trav.shape, np.inf), 0.0
    cell = frame.to_cell(start_xy)
    snap = 0.0
    if not (frame.contains(cell) and trav[tuple(cell)]):
        idx = np.argwhere(trav)
        centres = frame.to_world(idx)
        k = int(np.argmin(np.linalg.norm(centres - np.asarray(start_xy), axis=1)))
        snap = float(np.linalg.norm(centres[k] - np.asarray(start_xy)))
        cell = idx[k]
    costs = np.where(trav, 1.0, np.inf)
    mcp = MCP_Geometric(costs, fully_connected=True)
    cum, _ = mcp.find_costs([tuple(int(v) for v in cell)])
    field = np.where(trav, cum * frame.cell_size, np.inf)
    return field, snap


def approach_mask(frame: GridFrame, target_xy, radius: float, region=None) -> np.ndarray:
    """Cells whose centre lies within ``radius`` of ``target_xy`` and inside ``region``
    (xmin, ymin, xmax, ymax; the target's room, so no approach counts through a wall)."""
    (ox, oy), cs = frame.origin, frame.cell_size
    xs = ox + (np.arange(frame.shape[0]) + 0.5) * cs
    ys = oy + (np.arange(frame.shape[1]) + 0.5) * cs
    mask = np.hypot(xs[:, None] - float(target_xy[0]), ys[None, :] - float(target_xy[1])) <= radius
    if region is not None:
        x0, y0, x1, y1 = region
        mask &= ((xs >= x0) & (xs <= x1))[:, None] & ((ys >= y0) & (ys <= y1))[None, :]
    return mask


def approach_length(field: np.ndarray, mask: np.ndarray) -> float:
    """Shortest path length (m) to any cell of ``mask``; inf if none is reachable."""
    return float(field[mask].min()) if mask.any() else math.inf


def shortest_path(trav: np.ndarray, frame: GridFrame, start_xy, goal_mask: np.ndarray) -> np.ndarray | None:
    """World (x, y) points of a shortest path from ``start_xy`` to the nearest cell of
    ``goal_mask``, or None when there is none."""
    from skimage.graph import MCP_Geometric

    s = frame.to_cell(start_xy)
    if not (frame.contains(s) and trav[tuple(s)]):
        return None
    mcp = MCP_Geometric(np.where(trav, 1.0, np.inf), fully_connected=True)
    cum, _ = mcp.find_costs([tuple(int(v) for v in s)])
    cand = np.where(goal_mask & trav, cum, np.inf)
    goal = np.unravel_index(int(np.argmin(cand)), cand.shape)
    if not math.isfinite(cand[goal]):
        return None
    return frame.to_world(np.asarray(mcp.traceback(goal)))
