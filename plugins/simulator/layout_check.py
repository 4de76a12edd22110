"""Geometric checks for furniture placement: rasterised free space, robot reachability, overlaps.

Used by the furniture placer, per room while it places (``furnish``); the layout tests
check whole apartments independently, with shapely. A robot of radius ``ROBOT_RADIUS`` +
``CLEARANCE`` fits where the Euclidean distance transform of free floor exceeds that
radius (scipy.ndimage); reachable space is the connected component of that eroded free
space holding the door approach points.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from momallm_pipeline_plugins.simulator.layout import FurnitureItem, RoomBox

RES = 0.05  # raster cell (m)
ROBOT_RADIUS = 0.25  # half the 0.5 m robot footprint (m)
CLEARANCE = 0.03  # extra free margin around the robot (m)
GEN_MARGIN = 0.05  # the generator demands this much more, so raster phase never flips a check (m)
REACH_DEPTH = 0.6  # the robot's centre must get this close to a receptacle's front (m)
DOOR_ZONE_DEPTH = 1.0  # clear floor kept on both sides of every door (m)
DOOR_ZONE_SIDE = 0.15  # the zone is this much wider than the opening on each side (m)
DOOR_SEED_DEPTH = 0.5  # door approach point, this far into the room from the wall (m)

Rect = tuple[float, float, float, float]


def overlaps(a: Rect, b: Rect, eps: float = 1e-6) -> bool:
    """True if two (x0, y0, x1, y1) rectangles share area (touching is fine)."""
    return a[0] < b[2] - eps and b[0] < a[2] - eps and a[1] < b[3] - eps and b[1] < a[3] - eps


def inside(a: Rect, box: Rect, eps: float = 1e-6) -> bool:
    return a[0] >= box[0] - eps and a[1] >= box[1] - eps and a[2] <= box[2] + eps and a[3] <= box[3] + eps


def room_rect(r: RoomBox) -> Rect:
    return (r.xmin, r.ymin, r.xmax, r.ymax)


def door_zone(door, room: RoomBox, depth: float = DOOR_ZONE_DEPTH) -> Rect:
    """The clear zone on ``room``'s side of ``door`` (inside the room interior)."""
    cx, cy = door.center
    hw = door.width / 2 + DOOR_ZONE_SIDE
    if door.wall_axis == "x":
        if cy > room.ymax - 1e-6:  # door on the room's top wall
            return (cx - hw, room.ymax - depth, cx + hw, room.ymax)
        return (cx - hw, room.ymin, cx + hw, room.ymin + depth)
    if cx > room.xmax - 1e-6:
        return (room.xmax - depth, cy - hw, room.xmax, cy + hw)
    return (room.xmin, cy - hw, room.xmin + depth, cy + hw)


def door_seed(door, room: RoomBox) -> tuple[float, float]:
    cx, cy = door.center
    if door.wall_axis == "x":
        return (cx, room.ymax - DOOR_SEED_DEPTH) if cy > room.ymax - 1e-6 else (cx, room.ymin + DOOR_SEED_DEPTH)
    return (room.xmax - DOOR_SEED_DEPTH, cy) if cx > room.xmax - 1e-6 else (room.xmin + DOOR_SEED_DEPTH, cy)


def reach_zones(item: FurnitureItem, free_standing: bool = False, depth: float = REACH_DEPTH) -> list[Rect]:
    """Floor rectangles from which the item can be reached: its front (or every side)."""
    x0, y0, x1, y1 = item.footprint()
    sides = {
        (0.0, 1.0): (x0, y1, x1, y1 + depth), (0.0, -1.0): (x0, y0 - depth, x1, y0),
        (1.0, 0.0): (x1, y0, x1 + depth, y1), (-1.0, 0.0): (x0 - depth, y0, x0, y1),
    }
    if free_standing:
        return list(sides.values())
    nx_, ny_ = item.front_normal()
    return [sides[(round(nx_), round(ny_))]]


class Grid:
    """A boolean raster over ``bounds`` with cell size ``res``."""

    def __init__(self, bounds: Rect, res: float = RES):
        self.x0, self.y0 = bounds[0], bounds[1]
        self.res = res
        self.shape = (int(np.ceil((bounds[3] - bounds[1]) / res)) + 1, int(np.ceil((bounds[2] - bounds[0]) / res)) + 1)
        self.a = np.zeros(self.shape, dtype=bool)

    def window(self, r: Rect) -> tuple[slice, slice]:
        """Cells whose centres lie inside the rectangle."""
        c0 = int(np.ceil((r[0] - self.x0) / self.res - 0.5 - 1e-9))
        c1 = int(np.floor((r[2] - self.x0) / self.res - 0.5 + 1e-9)) + 1
        r0 = int(np.ceil((r[1] - self.y0) / self.res - 0.5 - 1e-9))
        r1 = int(np.floor((r[3] - self.y0) / self.res - 0.5 + 1e-9)) + 1
        return slice(max(r0, 0), max(min(r1, self.shape[0]), 0)), slice(max(c0, 0), max(min(c1, self.shape[1]), 0))

    def set(self, r: Rect, value: bool) -> None:
        self.a[self.window(r)] = value

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return (int(np.floor((y - self.y0) / self.res)), int(np.floor((x - self.x0) / self.res)))


def reachable_mask(free: np.ndarray, res: float, seeds: list[tuple[int, int]],
                   radius: float = ROBOT_RADIUS + CLEARANCE) -> np.ndarray:
    """Cells a robot centre can reach from the seeds (eroded free space, connected).
    All-False unless every seed is free and all seeds lie in one component, so a room
    whose furniture cuts one door off from another fails the check."""
    padded = np.pad(free, 1, constant_values=False)
    ok = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * res > radius
    labels, _ = ndimage.label(ok)
    ids = {int(labels[s]) if 0 <= s[0] < free.shape[0] and 0 <= s[1] < free.shape[1] else 0 for s in seeds}
    if len(ids) != 1 or 0 in ids:
        return np.zeros_like(ok)
    return labels == ids.pop()


LEAF_DEPTH = 0.06  # floor strip an open revolute leaf occupies across its thickness, with slack (m)
DRAWER_THROW = 0.9  # share of an item's depth a drawer slides out (the simulator's default extension)


def open_front_rects(item: FurnitureItem) -> list[Rect]:
    """Floor rectangles the open parts of an articulated item occupy: each revolute leaf
    turned 90 deg at its outer hinge (a strip as long as the leaf, out from the front), or
    the drawers pulled out across the whole front. Empty for items that do not open."""
    if item.articulation not in ("revolute", "prismatic"):
        return []
    w, d, _ = item.size
    if item.articulation == "prismatic":
        local = [(-w / 2, -d / 2 - DRAWER_THROW * d, w / 2, -d / 2)]
    else:
        parts = max(1, item.parts)
        leaf = w / parts
        local = []
        for k in range(parts):
            left = -w / 2 + k * leaf
            x = left if (k + 0.5) <= parts / 2.0 else left + leaf  # hinge at the outer edge
            local.append((x - LEAF_DEPTH / 2, -d / 2 - leaf, x + LEAF_DEPTH / 2, -d / 2))
    out = []
    for x0, y0, x1, y1 in local:
        corners = np.array([item.to_world(x0, y0), item.to_world(x1, y1)])
        out.append((float(corners[:, 0].min()), float(corners[:, 1].min()),
                    float(corners[:, 0].max()), float(corners[:, 1].max())))
    return out


def zone_hit(grid: Grid, mask: np.ndarray, zone: Rect) -> bool:
    return bool(mask[grid.window(zone)].any())
