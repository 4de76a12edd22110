"""Hand-built BEV apartments with known answers, for the scene-graph tests.

Rooms are axis-aligned rectangles of free cells (half-open cell ranges ``(i0, j0, i1,
j1)``) surrounded by walls ``WALL`` cells thick; everything else is unexplored. Doors are
doorways carved through the wall between two rooms, with a door object at the doorway's
centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from momallm_pipeline.data import FREE, OCCUPIED, GridFrame, GroundTruth, MapState, Pose2D, SeenObject

CELL = 0.075
WALL = 2
DOOR_WIDTH = 12


@dataclass
class SynthApartment:
    occupancy: np.ndarray
    frame: GridFrame
    rooms: dict[int, tuple[int, int, int, int]]
    objects: dict[int, SeenObject] = field(default_factory=dict)
    object_room: dict[int, int] = field(default_factory=dict)
    links: set[tuple[int, int]] = field(default_factory=set)
    robot: tuple[float, float] = (0.0, 0.0)
    room_types: dict[int, str] = field(default_factory=dict)

    def world(self, i: float, j: float) -> tuple[float, float]:
        x, y = self.frame.to_world(np.array([i, j], dtype=float))
        return float(x), float(y)

    def add_door(self, a: int, b: int, at: int, width: int = DOOR_WIDTH, is_open: bool = True,
                 swung: bool = False) -> int:
        """Carve a doorway between rooms ``a`` and ``b`` (adjacent across one wall) centred
        on cell ``at`` along the wall, and add its door object. Returns the door's id.

        ``swung``: the open leaf stands at a right angle to the wall in the higher-index
        room, hinged at the doorway's low end, as a mapper sees it: occupied cells, the
        door's footprint, and its position at the leaf's centre (off the doorway)."""
        ra, rb = self.rooms[a], self.rooms[b]
        lo = at - width // 2
        if ra[2] <= rb[0] or rb[2] <= ra[0]:  # side by side along i: the wall runs along j
            left, right = (ra, rb) if ra[2] <= rb[0] else (rb, ra)
            i0, i1 = left[2], right[0]
            if is_open:
                self.occupancy[i0:i1, lo:lo + width] = FREE
            centre = ((i0 + i1 - 1) / 2, lo + (width - 1) / 2)
        else:  # stacked along j: the wall runs along i
            low, high = (ra, rb) if ra[3] <= rb[1] else (rb, ra)
            j0, j1 = low[3], high[1]
            if is_open:
                self.occupancy[lo:lo + width, j0:j1] = FREE
            centre = (lo + (width - 1) / 2, (j0 + j1 - 1) / 2)
        did = 1000 + len([o for o in self.objects.values() if o.kind == "door"])
        x, y = self.world(*centre)
        footprint = np.zeros((0, 2), dtype=int)
        if swung and is_open:
            if ra[2] <= rb[0] or rb[2] <= ra[0]:
                i_start = right[0]
                footprint = np.stack([np.arange(i_start, i_start + width), np.full(width, lo)], 1)
            else:
                j_start = high[1]
                footprint = np.stack([np.full(width, lo), np.arange(j_start, j_start + width)], 1)
            self.occupancy[footprint[:, 0], footprint[:, 1]] = OCCUPIED
            x, y = self.world(*footprint.mean(axis=0))
        self.objects[did] = SeenObject(did, "door", "door", (x, y, 1.0), (x, y), 0.0,
                                       openable=True, is_open=is_open, footprint=footprint)
        if is_open:
            self.links.add((min(a, b), max(a, b)))
        return did

    def add_object(self, oid: int, cell: tuple[float, float], viewpoint_cell: tuple[float, float],
                   room: int, category: str = "box") -> None:
        x, y = self.world(*cell)
        vx, vy = self.world(*viewpoint_cell)
        self.objects[oid] = SeenObject(oid, category, "object", (x, y, 0.5), (vx, vy),
                                       math.hypot(x - vx, y - vy))
        self.object_room[oid] = room

    def map_state(self) -> MapState:
        return MapState(occupancy=self.occupancy.copy(), frame=self.frame, objects=dict(self.objects),
                        robot_pose=Pose2D(*self.robot))

    def ground_truth(self) -> GroundTruth:
        polys = {}
        for rid, (i0, j0, i1, j1) in self.rooms.items():
            x0, y0 = np.asarray(self.frame.origin) + np.array([i0, j0]) * CELL
            x1, y1 = np.asarray(self.frame.origin) + np.array([i1, j1]) * CELL
            polys[rid] = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        types = {rid: self.room_types.get(rid, "room") for rid in self.rooms}
        return GroundTruth(room_types=types, room_polygons=polys, object_room=dict(self.object_room),
                           object_container={}, object_category={k: o.category for k, o in self.objects.items()},
                           target_instances=[], shortest_path_length=0.0, occupancy=self.occupancy,
                           frame=self.frame)


def apartment(rooms: dict[int, tuple[int, int, int, int]], shape: tuple[int, int] = (160, 120)) -> SynthApartment:
    """Rooms as interior rectangles; walls around each; the rest unexplored."""
    occ = np.zeros(shape, dtype=np.uint8)
    for i0, j0, i1, j1 in rooms.values():
        occ[i0 - WALL:i1 + WALL, j0 - WALL:j1 + WALL] = OCCUPIED
    for i0, j0, i1, j1 in rooms.values():
        occ[i0:i1, j0:j1] = FREE
    frame = GridFrame(origin=(0.0, 0.0), cell_size=CELL, shape=shape)
    apt = SynthApartment(occupancy=occ, frame=frame, rooms=dict(rooms))
    first = next(iter(rooms.values()))
    apt.robot = apt.world((first[0] + first[2]) / 2, (first[1] + first[3]) / 2)
    return apt


def grid_apartment(widths: list[int], heights: list[int], door_at: dict[tuple[int, int], float],
                   origin: tuple[int, int] = (4, 4)) -> SynthApartment:
    """Rooms on a grid: ``widths`` (cells along i) by ``heights`` (along j), room id
    ``row * len(widths) + col``. ``door_at`` maps a pair of neighbouring room ids to where
    along the shared wall (0..1) its doorway is."""
    rooms = {}
    j = origin[1]
    for r, h in enumerate(heights):
        i = origin[0]
        for c, w in enumerate(widths):
            rooms[r * len(widths) + c] = (i, j, i + w, j + h)
            i += w + WALL
        j += h + WALL
    shape = (origin[0] * 2 + sum(widths) + WALL * len(widths), origin[1] * 2 + sum(heights) + WALL * len(heights))
    apt = apartment(rooms, shape)
    for (a, b), frac in door_at.items():
        ra, rb = rooms[a], rooms[b]
        if ra[2] <= rb[0] or rb[2] <= ra[0]:
            lo, hi = max(ra[1], rb[1]), min(ra[3], rb[3])
        else:
            lo, hi = max(ra[0], rb[0]), min(ra[2], rb[2])
        at = int(round(lo + DOOR_WIDTH / 2 + 1 + frac * (hi - lo - DOOR_WIDTH - 2)))
        apt.add_door(a, b, at)
    return apt
