"""Planning on the BEV map: the cost map, A* paths, goal regions around objects, and base poses.

Cost map (METHOD.md "Skills"): free cells cost 1 per cell, unexplored cells
``unexplored_cost``, cells within ``inflation_radius`` of an occupied cell
``inflation_cost`` (very expensive, not forbidden: a narrow doorway must stay passable),
a linear extra up to ``margin_cost`` within ``margin`` beyond that (paths keep to the
middle of corridors). Occupied cells, and cells closer than ``lethal_radius`` to one (the
base would collide there: the robot radius plus half a cell, since a cell's distance is
measured between cell centres), are impassable (``inf``); the robot may still plan out of
that zone when it stands in it.

Two searches on that cost map, from libraries:

- :func:`astar` (pyastar2d, C++): one start, one goal cell.
- :func:`cost_field` / :func:`path_to_region` (``skimage.graph.MCP_Geometric``): Dijkstra
  from the robot to many goal cells at once, for "the cheapest cell of a region" and for
  ranking many candidate targets with one search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momallm_pipeline.data import OCCUPIED, UNEXPLORED, GridFrame, MapState, Pose2D


@dataclass(frozen=True)
class CostParams:
    """Weights of the navigation cost map (per cell; free = 1). Distances in metres."""

    unexplored_cost: float = 5.0
    lethal_radius: float = 0.28
    inflation_radius: float = 0.4
    inflation_cost: float = 100.0
    margin: float = 0.3
    margin_cost: float = 4.0

    @classmethod
    def from_config(cls, cfg) -> "CostParams":
        return cls(**{k: float(cfg[k]) for k in cls.__dataclass_fields__ if k in cfg})


@dataclass
class CostMap:
    """``weights`` (float32, ``inf`` = impassable) on ``frame``, and each cell's distance to
    the nearest occupied cell (``clearance``, metres)."""

    weights: np.ndarray
    clearance: np.ndarray
    frame: GridFrame
    params: CostParams

    def passable(self, cells: np.ndarray) -> np.ndarray:
        inside = self.frame.contains(cells)
        out = np.zeros(len(cells), dtype=bool)
        c = cells[inside]
        out[inside] = np.isfinite(self.weights[c[:, 0], c[:, 1]])
        return out


def build_cost_map(occupancy: np.ndarray, frame: GridFrame, params: CostParams = CostParams()) -> CostMap:
    occupied = occupancy == OCCUPIED
    if occupied.any():
        from scipy import ndimage  # here, not at the top: planners import this module at CLI start

        clearance = ndimage.distance_transform_edt(~occupied) * frame.cell_size
    else:
        clearance = np.full(occupancy.shape, np.inf)
    w = np.ones(occupancy.shape, dtype=np.float32)
    w[occupancy == UNEXPLORED] = params.unexplored_cost
    if params.margin > 0:
        near = (clearance >= params.inflation_radius) & (clearance < params.inflation_radius + params.margin)
        frac = 1.0 - (clearance[near] - params.inflation_radius) / params.margin
        w[near] += (params.margin_cost * frac).astype(np.float32)
    inflated = clearance < params.inflation_radius
    w[inflated] = np.maximum(w[inflated], np.float32(params.inflation_cost))  # never cheaper than unexplored
    w[occupied | (clearance < params.lethal_radius)] = np.inf
    return CostMap(weights=w, clearance=clearance, frame=frame, params=params)


def cost_map_of(state: MapState, params: CostParams = CostParams()) -> CostMap:
    return build_cost_map(state.occupancy, state.frame, params)


def _with_passable(cost: CostMap, cells: list[tuple[int, int]], escape: int = 2) -> np.ndarray:
    """A copy of the weights in which the given cells, and the lethal-zone cells within
    ``escape`` cells of them, are passable (at the inflated cost). The robot may stand where
    the map puts it a little too close to an obstacle; it must still be able to plan its way
    out. Occupied cells (clearance 0) stay impassable."""
    w = cost.weights
    copied = False
    nx, ny = w.shape
    for i, j in cells:
        i0, i1 = max(0, i - escape), min(nx, i + escape + 1)
        j0, j1 = max(0, j - escape), min(ny, j + escape + 1)
        block = w[i0:i1, j0:j1]
        fix = ~np.isfinite(block) & (cost.clearance[i0:i1, j0:j1] > 0)
        if not np.isfinite(w[i, j]) or fix.any():
            if not copied:
                w = w.copy()
                copied = True
            w[i0:i1, j0:j1][fix] = np.float32(cost.params.inflation_cost)
            w[i, j] = np.float32(min(float(w[i, j]), cost.params.inflation_cost)) if np.isfinite(w[i, j]) \
                else np.float32(cost.params.inflation_cost)
    return w


def astar(cost: CostMap, start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray | None:
    """Cell path ``(N, 2)`` from ``start`` to ``goal`` (both included), or None."""
    import pyastar2d

    if not (cost.frame.contains(np.array(start)) and cost.frame.contains(np.array(goal))):
        return None
    if cost.clearance[tuple(goal)] <= 0:
        return None  # the goal is an obstacle
    w = _with_passable(cost, [tuple(start)])
    if not np.isfinite(w[tuple(goal)]):  # a goal in the lethal zone is reachable, at a price
        w = w.copy() if w is cost.weights else w
        w[tuple(goal)] = np.float32(cost.params.inflation_cost)
    path = pyastar2d.astar_path(w, tuple(map(int, start)), tuple(map(int, goal)), allow_diagonal=True)
    return None if path is None else np.asarray(path, dtype=int)


def cost_field(cost: CostMap, start: tuple[int, int]):
    """Accumulated cost from ``start`` to every cell (``inf`` where unreachable) and the
    MCP object for traceback."""
    from skimage.graph import MCP_Geometric

    w = _with_passable(cost, [tuple(start)]).astype(np.float64)
    mcp = MCP_Geometric(w, fully_connected=True)
    field, _ = mcp.find_costs([tuple(map(int, start))])
    return field, mcp


def path_to_region(cost: CostMap, start: tuple[int, int], region: np.ndarray) -> tuple[np.ndarray, float] | None:
    """The cheapest path from ``start`` into the boolean ``region`` mask: (cells, cost), or
    None when no cell of it can be reached. Dijkstra stops at the first region cell reached."""
    from skimage.graph import MCP_Geometric

    ends = np.argwhere(region & np.isfinite(cost.weights))
    if len(ends) == 0 or not cost.frame.contains(np.array(start)):
        return None
    if region[tuple(start)]:
        return np.array([start], dtype=int), 0.0
    w = _with_passable(cost, [tuple(start)]).astype(np.float64)
    mcp = MCP_Geometric(w, fully_connected=True)
    field, _ = mcp.find_costs([tuple(map(int, start))], ends=[tuple(e) for e in ends], find_all_ends=False)
    reached = field[ends[:, 0], ends[:, 1]]
    k = int(np.argmin(reached))
    if not np.isfinite(reached[k]):
        return None
    return np.asarray(mcp.traceback(tuple(ends[k])), dtype=int), float(reached[k])


def path_length(cells: np.ndarray, cell_size: float) -> float:
    """Metres along a cell path (centre to centre)."""
    if len(cells) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(cells.astype(float), axis=0), axis=1).sum() * cell_size)


def segment_cells(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cells ``(K, 2)`` a straight segment between cell centres ``a`` and ``b`` passes
    (sampled at least every half cell; an odd sample count keeps a diagonal step between
    neighbours off the shared corner, which would otherwise land in a third cell)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n = int(math.ceil(np.abs(b - a).max() * 2)) + 1
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    pts = np.floor(a + 0.5 + t * (b - a)).astype(int)
    keep = np.r_[True, np.any(pts[1:] != pts[:-1], axis=1)]
    return pts[keep]


def line_of_sight(occupancy: np.ndarray, sources: np.ndarray, target: np.ndarray,
                  see_through: np.ndarray | None = None) -> np.ndarray:
    """For each source cell ``(N, 2)``, whether the segment to ``target`` (a cell) crosses no
    occupied cell, except those flagged in ``see_through`` (the target's own footprint)."""
    if len(sources) == 0:
        return np.zeros(0, dtype=bool)
    src = sources.astype(float)
    tgt = np.asarray(target, dtype=float)
    n = max(1, int(math.ceil(np.abs(src - tgt).max() * 2)))
    t = np.linspace(0.0, 1.0, n + 1)[None, :, None]
    pts = np.floor(src[:, None, :] + 0.5 + t * (tgt - src)[:, None, :]).astype(int)
    pts[..., 0] = np.clip(pts[..., 0], 0, occupancy.shape[0] - 1)
    pts[..., 1] = np.clip(pts[..., 1], 0, occupancy.shape[1] - 1)
    blocked = occupancy[pts[..., 0], pts[..., 1]] == OCCUPIED
    if see_through is not None:
        blocked &= ~see_through[pts[..., 0], pts[..., 1]]
    return ~blocked.any(axis=1)


def goal_region(cost: CostMap, occupancy: np.ndarray, target_xy: tuple[float, float], radius: float,
                footprint: np.ndarray | None = None, min_distance: float = 0.0,
                need_line_of_sight: bool = True) -> np.ndarray:
    """Cells from which the robot can act on a target: within ``radius`` (and beyond
    ``min_distance``) of ``target_xy``, passable and out of the inflated zone, and with a
    clear line of sight to the target (its own ``footprint`` cells do not block)."""
    frame = cost.frame
    nx, ny = frame.shape
    r = int(math.ceil(radius / frame.cell_size)) + 1
    tc = frame.to_cell(target_xy)
    i0, i1 = max(0, tc[0] - r), min(nx, tc[0] + r + 1)
    j0, j1 = max(0, tc[1] - r), min(ny, tc[1] + r + 1)
    mask = np.zeros((nx, ny), dtype=bool)
    if i0 >= i1 or j0 >= j1:
        return mask
    ii, jj = np.mgrid[i0:i1, j0:j1]
    cells = np.stack([ii.ravel(), jj.ravel()], axis=-1)
    d = np.linalg.norm(frame.to_world(cells) - np.asarray(target_xy), axis=1)
    ok = (d <= radius) & (d >= min_distance)
    ok &= np.isfinite(cost.weights[cells[:, 0], cells[:, 1]])
    ok &= cost.clearance[cells[:, 0], cells[:, 1]] >= cost.params.inflation_radius
    cells = cells[ok]
    if need_line_of_sight and len(cells):
        through = None
        if footprint is not None and len(footprint):
            through = np.zeros((nx, ny), dtype=bool)
            fp = footprint[frame.contains(footprint)]
            through[fp[:, 0], fp[:, 1]] = True
        tcell = np.clip(tc, 0, [nx - 1, ny - 1])
        cells = cells[line_of_sight(occupancy, cells, tcell, through)]
    mask[cells[:, 0], cells[:, 1]] = True
    return mask


def shortcut(cells: np.ndarray, cost: CostMap) -> np.ndarray:
    """Waypoint cells of a path with straight shortcuts ("string pulling"): a shortcut is
    taken only if every cell it crosses is passable, no costlier than the worst cell of the
    stretch it replaces and no closer to an obstacle than that stretch comes, so it never
    cuts a corner the planner avoided."""
    if len(cells) <= 2:
        return cells
    w = cost.weights
    clear = cost.clearance
    out = [0]
    i = 0
    n = len(cells)
    while i < n - 1:
        j = i + 1  # neighbours on the path are always joinable
        while j + 1 < n:
            seg = segment_cells(cells[i], cells[j + 1])
            ws = w[seg[:, 0], seg[:, 1]]
            stretch = cells[i:j + 2]
            if not (np.all(np.isfinite(ws)) and ws.max() <= w[stretch[:, 0], stretch[:, 1]].max()
                    and clear[seg[:, 0], seg[:, 1]].min() >= clear[stretch[:, 0], stretch[:, 1]].min()):
                break
            j += 1
        out.append(j)
        i = j
    return cells[out]


def waypoints_to_poses(points: np.ndarray, final_yaw: float | None = None) -> list[Pose2D]:
    """World waypoints ``(N, 2)`` -> base poses heading along each segment (the last pose
    keeps the last heading, or takes ``final_yaw``)."""
    poses: list[Pose2D] = []
    yaw = 0.0
    for k in range(len(points)):
        if k + 1 < len(points):
            d = points[k + 1] - points[k]
            if np.hypot(*d) > 1e-9:
                yaw = math.atan2(d[1], d[0])
        elif final_yaw is not None:
            yaw = final_yaw
        poses.append(Pose2D(float(points[k][0]), float(points[k][1]), yaw))
    return poses


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def footprint_axes(footprint: np.ndarray, frame: GridFrame) -> tuple[np.ndarray, np.ndarray] | None:
    """Centre (world x, y) and unit normal of a flat footprint (a door panel): the normal is
    the footprint's minor principal axis. None when the footprint is too small to tell."""
    if footprint is None or len(footprint) < 3:
        return None
    pts = frame.to_world(footprint)
    centre = pts.mean(axis=0)
    cov = np.cov((pts - centre).T)
    evals, evecs = np.linalg.eigh(cov)
    if evals[1] <= 1e-12 or evals[0] / evals[1] > 0.25:  # not elongated: no meaningful normal
        return None
    return centre, evecs[:, 0]


def object_region(cost: CostMap, occupancy: np.ndarray, target_xy: tuple[float, float], radius: float,
                  footprint: np.ndarray | None = None, min_distance: float = 0.0) -> np.ndarray:
    """Where to stand to act on an object: :func:`goal_region` with its footprint see-through."""
    return goal_region(cost, occupancy, target_xy, radius, footprint, min_distance)


def outside_door_sweep(region: np.ndarray, frame: GridFrame, footprint: np.ndarray, clearance: float) -> np.ndarray | None:
    """The cells of ``region`` outside both discs a closed door leaf (its BEV ``footprint``)
    could sweep when it opens: centred on either end of the leaf (the hinge is not known),
    radius the leaf's length plus ``clearance`` (the robot's radius and a margin). None when
    the footprint gives no leaf axis."""
    axes = footprint_axes(footprint, frame)
    if axes is None:
        return None
    centre, normal = axes
    along = np.array([-normal[1], normal[0]])
    t = (frame.to_world(footprint) - centre) @ along
    ends = centre + np.outer([t.min(), t.max()], along)
    reach = float(t.max() - t.min()) + clearance
    out = region.copy()
    cells = np.argwhere(region)
    if len(cells) == 0:
        return out
    pts = frame.to_world(cells)
    inside = (np.linalg.norm(pts[:, None, :] - ends[None, :, :], axis=-1) < reach).any(axis=1)
    out[cells[inside, 0], cells[inside, 1]] = False
    return out


def restrict_to_cone(region: np.ndarray, frame: GridFrame, apex_xy: tuple[float, float], direction: np.ndarray,
                     max_angle_deg: float, one_sided: bool = False) -> np.ndarray:
    """The cells of ``region`` within ``max_angle_deg`` of ``direction`` seen from ``apex_xy``
    (of either ``direction`` or its opposite unless ``one_sided``), e.g. in front of a door."""
    out = region.copy()
    cells = np.argwhere(region)
    if len(cells) == 0:
        return out
    d = frame.to_world(cells) - np.asarray(apex_xy)
    dot = d @ np.asarray(direction, dtype=float)
    if not one_sided:
        dot = np.abs(dot)
    cosang = dot / np.maximum(np.linalg.norm(d, axis=1), 1e-9)
    drop = cosang < math.cos(math.radians(max_angle_deg))
    out[cells[drop, 0], cells[drop, 1]] = False
    return out


def point_region(cost: CostMap, point: tuple[float, float], radius: float) -> np.ndarray:
    """Passable, uninflated cells within ``radius`` of ``point`` (no line-of-sight test):
    where to stand to reach a frontier. Falls back to any passable cell if all are inflated."""
    frame = cost.frame
    nx, ny = frame.shape
    r = int(math.ceil(radius / frame.cell_size)) + 1
    pc = frame.to_cell(point)
    mask = np.zeros((nx, ny), dtype=bool)
    i0, i1 = max(0, pc[0] - r), min(nx, pc[0] + r + 1)
    j0, j1 = max(0, pc[1] - r), min(ny, pc[1] + r + 1)
    if i0 >= i1 or j0 >= j1:
        return mask
    ii, jj = np.mgrid[i0:i1, j0:j1]
    cells = np.stack([ii.ravel(), jj.ravel()], axis=-1)
    near = np.linalg.norm(frame.to_world(cells) - np.asarray(point), axis=1) <= radius
    cells = cells[near & np.isfinite(cost.weights[cells[:, 0], cells[:, 1]])]
    roomy = cost.clearance[cells[:, 0], cells[:, 1]] >= cost.params.inflation_radius
    if roomy.any():
        cells = cells[roomy]
    mask[cells[:, 0], cells[:, 1]] = True
    return mask


def unexplored_near(state: MapState, point: tuple[float, float], radius: float) -> bool:
    """Whether any unexplored cell lies within ``radius`` of ``point`` (a frontier that is
    still open)."""
    frame = state.frame
    r = int(math.ceil(radius / frame.cell_size))
    c = frame.to_cell(point)
    i0, j0 = max(0, c[0] - r), max(0, c[1] - r)
    window = state.occupancy[i0:c[0] + r + 1, j0:c[1] + r + 1]
    if window.size == 0:
        return True  # outside the grid: nothing known there
    cells = np.argwhere(window == UNEXPLORED) + [i0, j0]
    if len(cells) == 0:
        return False
    return bool((np.linalg.norm(frame.to_world(cells) - np.asarray(point), axis=1) <= radius).any())
