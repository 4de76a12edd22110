"""Loading the synthetic BEV apartments of ``shared/bench`` as pipeline inputs.

Each ``synthetic_<N>rooms[_furnished].npz`` holds an occupancy grid (x first), the true
room of every room cell and a JSON ``meta`` with doors, objects and the robot. This module
turns one into a :class:`MapState` (doors and objects as :class:`SeenObject` entries) and a
:class:`GroundTruth`, so tests and benchmarks feed the scene-graph stages exactly what a
mapper would.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from momallm_pipeline.data import FREE, GridFrame, GroundTruth, MapState, Pose2D, SeenObject

#: Door instance ids start here so they never clash with the bench's object ids (1..N).
DOOR_ID_BASE = 10_000


@dataclass
class BenchMap:
    """One bench apartment: the pipeline input plus the answers."""

    name: str
    map_state: MapState
    ground_truth: GroundTruth
    true_room: np.ndarray  # (nx, ny) int16 room id per room cell, -1 elsewhere
    door_links: set[tuple[int, int]]  # room pairs joined by an interior door
    exterior_door_rooms: set[int]  # rooms with a doorway into unexplored space
    n_rooms: int
    furnished: bool


def bench_frame(meta: dict, shape: tuple[int, int]) -> GridFrame:
    """The bench says ``world = (cell - origin_cell) * cell_m`` for a cell; GridFrame puts
    cell centres at ``origin + (cell + 0.5) * cell_size``, so shift by half a cell."""
    cell = float(meta["cell_m"])
    oc = np.asarray(meta["origin_cell"], dtype=float)
    origin = -(oc + 0.5) * cell
    return GridFrame(origin=(float(origin[0]), float(origin[1])), cell_size=cell, shape=tuple(shape))


def _room_polygons(true_room: np.ndarray, frame: GridFrame) -> dict[int, list[tuple[float, float]]]:
    """Rooms are axis-aligned rectangles: the bounding box of their cells, in world metres
    (cell corners), including cells the bench left unexplored inside the room."""
    polys: dict[int, list[tuple[float, float]]] = {}
    for rid in np.unique(true_room[true_room >= 0]):
        ii, jj = np.nonzero(true_room == rid)
        x0, y0 = np.asarray(frame.origin) + np.array([ii.min(), jj.min()]) * frame.cell_size
        x1, y1 = np.asarray(frame.origin) + np.array([ii.max() + 1, jj.max() + 1]) * frame.cell_size
        polys[int(rid)] = [(float(x0), float(y0)), (float(x1), float(y0)),
                           (float(x1), float(y1)), (float(x0), float(y1))]
    return polys


def load_bench_map(path: str | Path) -> BenchMap:
    """Read one bench ``.npz`` into map state and ground truth."""
    path = Path(path)
    try:
        data = np.load(path)
        occupancy = np.asarray(data["occupancy"], dtype=np.uint8)
        true_room = np.asarray(data["true_room"], dtype=np.int16)
        meta = json.loads(str(data["meta"]))
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"{path}: not a bench map ({type(exc).__name__}: {exc})") from exc
    frame = bench_frame(meta, occupancy.shape)
    cell = frame.cell_size

    objects: dict[int, SeenObject] = {}
    door_links: set[tuple[int, int]] = set()
    exterior: set[int] = set()
    for k, door in enumerate(meta["doors"]):
        x, y = frame.to_world(np.asarray(door["cell"], dtype=float))
        iid = DOOR_ID_BASE + k
        objects[iid] = SeenObject(
            instance_id=iid, category="door", kind="door", position=(float(x), float(y), 1.0),
            viewpoint=(float(x), float(y)), viewpoint_distance=0.0, openable=True,
            is_open=bool(door.get("open", True)))
        rooms = tuple(sorted(int(r) for r in door["rooms"]))
        if door.get("exterior", False):
            exterior.update(rooms)
        elif len(rooms) == 2:
            door_links.add(rooms)
    object_room: dict[int, int] = {}
    object_category: dict[int, str] = {}
    for obj in meta["objects"]:
        iid = int(obj["id"])
        x, y = frame.to_world(np.asarray(obj["cell"], dtype=float))
        vx, vy = frame.to_world(np.asarray(obj["viewpoint_cell"], dtype=float))
        objects[iid] = SeenObject(
            instance_id=iid, category="object", kind="object",
            position=(float(x), float(y), float(obj.get("height_m", 0.5))),
            viewpoint=(float(vx), float(vy)), viewpoint_distance=math.hypot(x - vx, y - vy))
        object_room[iid] = int(obj["room"])
        object_category[iid] = "object"

    rx, ry = frame.to_world(np.asarray(meta["robot_cell"], dtype=float))
    map_state = MapState(occupancy=occupancy, frame=frame, objects=objects,
                         robot_pose=Pose2D(float(rx), float(ry), 0.0),
                         explored_area=float((occupancy == FREE).sum()) * cell * cell)
    polygons = _room_polygons(true_room, frame)
    ground_truth = GroundTruth(
        room_types={rid: "room" for rid in polygons}, room_polygons=polygons,
        object_room=object_room, object_container={}, object_category=object_category,
        target_instances=[], shortest_path_length=0.0, occupancy=occupancy, frame=frame)
    return BenchMap(name=path.stem, map_state=map_state, ground_truth=ground_truth,
                    true_room=true_room, door_links=door_links, exterior_door_rooms=exterior,
                    n_rooms=int(meta["rooms"]), furnished=bool(meta.get("furnished", False)))


def bench_paths(directory: str | Path) -> list[Path]:
    """The bench maps in ``directory``, ordered by room count, clean before furnished."""
    def key(p: Path) -> tuple[int, bool]:
        stem = p.stem.replace("synthetic_", "")
        return int(stem.split("rooms")[0]), stem.endswith("_furnished")
    return sorted(Path(directory).glob("synthetic_*rooms*.npz"), key=key)
