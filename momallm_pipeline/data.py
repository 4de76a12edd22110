"""The data passed between stages.

Units and frames, everywhere in this module:

- **world frame**: metres, right-handed, ``z`` up, the floor at ``z = 0``. The simulator
  chooses the origin. Yaw is in radians, counter-clockwise from the ``+x`` axis.
- **map frame**: BEV grid cells ``(i, j)`` with ``i`` along world ``x`` and ``j`` along
  world ``y`` (so ``grid[i, j]``, x first, as in ``shared/bench``). Cell ``(i, j)``
  covers ``origin + [i, i+1) * cell_size`` in x and likewise in y; its centre is
  ``origin + (i + 0.5) * cell_size``. See :class:`GridFrame`.
- **camera frame**: OpenCV convention, ``x`` right, ``y`` down, ``z`` forward;
  ``Observation.camera_to_world`` maps camera coordinates to world coordinates.

Stages never mutate a value they received from another stage; they return new values.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Iterable, Literal, Mapping, Sequence

import numpy as np

# BEV cell states, shared by every mapper and consumer.
UNEXPLORED: int = 0
FREE: int = 1
OCCUPIED: int = 2

#: High-level actions a planner may emit, as named in the paper.
ACTION_NAMES: tuple[str, ...] = ("navigate", "go_to_and_open", "close", "explore", "done")
#: Internal action a planner returns to end an episode without success (never offered to an LLM).
STOP = "stop"

SkillStatus = Literal["success", "failure", "invalid_argument"]
ObjectKind = Literal["door", "receptacle", "furniture", "object"]
FrontierKind = Literal["leading_out", "within_room"]


@dataclass(frozen=True)
class Pose2D:
    """A base pose on the floor: ``x``, ``y`` in metres (world frame), ``yaw`` in radians."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)

    def distance_to(self, x: float, y: float) -> float:
        return math.hypot(self.x - x, self.y - y)


@dataclass(frozen=True)
class GridFrame:
    """Where a BEV grid sits in the world: ``origin`` is the world ``(x, y)`` of cell (0, 0)'s
    lower corner, ``cell_size`` is in metres, ``shape`` is ``(nx, ny)`` cells."""

    origin: tuple[float, float]
    cell_size: float
    shape: tuple[int, int]

    def to_cell(self, xy: Sequence[float] | np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` metres -> integer cells ``(..., 2)`` (not clipped)."""
        xy = np.asarray(xy, dtype=float)
        return np.floor((xy - np.asarray(self.origin)) / self.cell_size).astype(int)

    def to_world(self, cells: Sequence[int] | np.ndarray) -> np.ndarray:
        """Cells ``(..., 2)`` -> world ``(..., 2)`` metres at the cell centres."""
        cells = np.asarray(cells, dtype=float)
        return np.asarray(self.origin) + (cells + 0.5) * self.cell_size

    def contains(self, cells: np.ndarray) -> np.ndarray:
        cells = np.asarray(cells)
        return (
            (cells[..., 0] >= 0)
            & (cells[..., 1] >= 0)
            & (cells[..., 0] < self.shape[0])
            & (cells[..., 1] < self.shape[1])
        )


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels, and the depth range in metres beyond which depth is invalid."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    near: float
    far: float


@dataclass(frozen=True)
class InstanceInfo:
    """What ground-truth perception tells about one instance visible in a frame."""

    instance_id: int
    category: str
    kind: ObjectKind
    openable: bool = False
    is_open: bool | None = None


@dataclass
class Observation:
    """One posed RGB-D frame with ground-truth segmentation.

    ``depth`` is metric z-depth along the optical axis (metres); pixels with no hit or
    beyond ``intrinsics.far`` hold ``0``. ``instance`` holds instance ids, ``-1`` where
    there is none. ``semantic`` indexes ``categories`` (``-1`` for none).
    """

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres
    instance: np.ndarray  # (H, W) int32
    semantic: np.ndarray  # (H, W) int32
    categories: tuple[str, ...]
    camera_to_world: np.ndarray  # (4, 4) float64, OpenCV camera frame -> world
    intrinsics: CameraIntrinsics
    robot_pose: Pose2D
    instances: Mapping[int, InstanceInfo]  # the instances visible in this frame
    low_level_step: int = 0

    @property
    def camera_position(self) -> np.ndarray:
        return self.camera_to_world[:3, 3].copy()


@dataclass
class SeenObject:
    """An instance the robot has seen: its map position and the closest viewpoint.

    ``position`` is the world centre (x, y, z) of its observed points; ``viewpoint`` is the
    world (x, y) of the closest camera position it was seen from, at ``viewpoint_distance``
    metres. ``footprint`` holds the BEV cells ``(N, 2)`` where it is the top voxel.
    """

    instance_id: int
    category: str
    kind: ObjectKind
    position: tuple[float, float, float]
    viewpoint: tuple[float, float]
    viewpoint_distance: float
    openable: bool = False
    is_open: bool | None = None
    max_pixels: int = 0
    footprint: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))


@dataclass
class Frontier:
    """A cluster of free cells next to unexplored ones. ``cells`` is ``(N, 2)`` map cells;
    ``point`` is the world (x, y) of the cluster's medoid cell."""

    frontier_id: int
    cells: np.ndarray
    point: tuple[float, float]

    @property
    def size(self) -> int:
        return int(len(self.cells))


@dataclass
class MapState:
    """The mapper's view of the apartment at one moment.

    ``occupancy[i, j]`` is one of UNEXPLORED / FREE / OCCUPIED (uint8, map frame).
    ``explored_area`` is in square metres. ``voxels`` is an opaque handle to the mapper's
    voxel store, for plugins that know that mapper; others must not rely on it.
    """

    occupancy: np.ndarray
    frame: GridFrame
    objects: dict[int, SeenObject]
    robot_pose: Pose2D
    frontiers: list[Frontier] = field(default_factory=list)
    explored_area: float = 0.0
    voxels: Any = None

    @property
    def explored(self) -> np.ndarray:
        return self.occupancy != UNEXPLORED

    @property
    def seen_categories(self) -> set[str]:
        return {o.category for o in self.objects.values()}


@dataclass
class NavGraph:
    """The navigational Voronoi graph.

    ``graph`` is a ``networkx.Graph``. Nodes are ints with attributes ``pos`` (world
    (x, y), metres) and ``cell`` (map (i, j)); edges carry ``length`` (metres).
    ``clearance`` optionally maps nodes to the distance to the nearest obstacle (metres).
    """

    graph: Any  # networkx.Graph; typed Any so the core does not import networkx eagerly
    frame: GridFrame

    def positions(self) -> tuple[list[int], np.ndarray]:
        nodes = list(self.graph.nodes)
        if not nodes:
            return nodes, np.zeros((0, 2))
        return nodes, np.array([self.graph.nodes[n]["pos"] for n in nodes], dtype=float)

    def _search_index(self) -> tuple[list[int], np.ndarray, Any, dict[int, np.ndarray]]:
        """Nodes, positions, a scipy CSR of edge lengths and a per-source distance cache,
        built once per graph (rebuilt if nodes or edges were added or removed)."""
        key = (self.graph.number_of_nodes(), self.graph.number_of_edges())
        cache = self.__dict__.get("_search_cache")
        if cache is None or cache[0] != key:
            from scipy import sparse

            nodes, pos = self.positions()
            index = {n: k for k, n in enumerate(nodes)}
            rows, cols, weights = [], [], []
            for a, b, data in self.graph.edges(data=True):
                length = data.get("length")
                if length is None:
                    length = float(np.linalg.norm(pos[index[a]] - pos[index[b]]))
                rows.append(index[a])
                cols.append(index[b])
                weights.append(max(float(length), 1e-9))  # a zero would vanish from the matrix
            n = len(nodes)
            csr = sparse.coo_matrix((weights + weights, (rows + cols, cols + rows)), shape=(n, n)).tocsr()
            cache = (key, nodes, pos, csr, {})
            self.__dict__["_search_cache"] = cache
        return cache[1], cache[2], cache[3], cache[4]

    def node_distances(self, source: int) -> np.ndarray:
        """Path lengths (metres, ``inf`` if unreachable) from the node at index ``source`` of
        :meth:`positions` to every node. One single-source Dijkstra per source, cached, so
        the many queries a planner makes from the robot's position cost one search."""
        from scipy.sparse import csgraph

        _, _, csr, cache = self._search_index()
        if source not in cache:
            cache[source] = csgraph.dijkstra(csr, directed=False, indices=source)
        return cache[source]


@dataclass
class Room:
    """A room of the scene graph. ``label`` is the classifier's (unique) name, e.g.
    ``"bedroom-2"``; ``centroid`` is world (x, y)."""

    room_id: int
    label: str
    nodes: list[int]
    centroid: tuple[float, float]
    has_unexplored: bool = False


@dataclass
class SceneObject:
    """An object as the scene graph places it. ``state`` is "open", "closed" or None
    (not articulated). ``position`` is world (x, y, z); ``viewpoint`` world (x, y)."""

    instance_id: int
    category: str
    kind: ObjectKind
    room_id: int | None
    position: tuple[float, float, float]
    viewpoint: tuple[float, float] | None = None
    openable: bool = False
    state: str | None = None


@dataclass
class Door:
    """A seen door. ``rooms`` are the room ids on its sides (one or two; empty if unknown)."""

    instance_id: int
    state: str | None
    position: tuple[float, float]
    rooms: tuple[int, ...] = ()


@dataclass
class FrontierNode:
    """A frontier in the scene graph, with its kind and room."""

    frontier_id: int
    kind: FrontierKind
    room_id: int | None
    point: tuple[float, float]
    size: int = 0


@dataclass
class RobotState:
    pose: Pose2D
    room_id: int | None


@dataclass
class SceneGraph:
    """The dynamic scene graph of one high-level step: what a planner may see.

    ``objects`` includes closed doors as objects of their room (``kind == "door"``);
    ``doors`` lists every seen door with the rooms it joins. ``room_links`` are the
    unordered pairs of neighbouring room ids.
    """

    rooms: dict[int, Room]
    objects: dict[int, SceneObject]
    doors: dict[int, Door]
    frontiers: list[FrontierNode]
    robot: RobotState
    room_links: set[tuple[int, int]] = field(default_factory=set)
    nav_graph: NavGraph | None = None
    map_state: MapState | None = None
    cut_edges: list[tuple[int, int]] = field(default_factory=list)
    node_room: dict[int, int] = field(default_factory=dict)

    # -- queries -----------------------------------------------------------------
    def room_by_label(self, label: str) -> Room | None:
        for room in self.rooms.values():
            if room.label == label:
                return room
        return None

    def objects_in(self, room_id: int) -> list[SceneObject]:
        return [o for o in self.objects.values() if o.room_id == room_id]

    def frontiers_in(self, room_id: int, kind: FrontierKind | None = None) -> list[FrontierNode]:
        return [f for f in self.frontiers if f.room_id == room_id and (kind is None or f.kind == kind)]

    def path_distance(self, start: Sequence[float], goal: Sequence[float]) -> float:
        """Path length in metres from world ``start`` (x, y) to ``goal`` (x, y) through the
        navigation graph: straight to the nearest node at each end, graph path between.
        Falls back to the straight-line distance when there is no graph or no path."""
        straight = math.dist(start[:2], goal[:2])
        if self.nav_graph is None or self.nav_graph.graph.number_of_nodes() == 0:
            return straight
        _, pos, _, _ = self.nav_graph._search_index()
        a = int(np.argmin(np.linalg.norm(pos - np.asarray(start[:2], dtype=float), axis=1)))
        b = int(np.argmin(np.linalg.norm(pos - np.asarray(goal[:2], dtype=float), axis=1)))
        ends = float(np.linalg.norm(pos[a] - start[:2]) + np.linalg.norm(pos[b] - goal[:2]))
        mid = float(self.nav_graph.node_distances(a)[b])
        if not math.isfinite(mid):
            return straight
        return max(straight, ends + mid)

    # -- export ------------------------------------------------------------------
    def to_node_link(self) -> dict[str, Any]:
        """The graph as node-link JSON (rooms, objects, doors, frontiers, robot; room-object,
        room-room, room-frontier and robot-room links). JSON-serialisable."""
        nodes: list[dict[str, Any]] = []
        links: list[dict[str, Any]] = []
        for r in self.rooms.values():
            nodes.append({"id": f"room:{r.room_id}", "type": "room", "label": r.label,
                          "centroid": list(r.centroid), "has_unexplored": r.has_unexplored})
        for o in self.objects.values():
            nodes.append({"id": f"object:{o.instance_id}", "type": "object", "category": o.category,
                          "kind": o.kind, "state": o.state, "position": list(o.position),
                          "viewpoint": None if o.viewpoint is None else list(o.viewpoint)})
            if o.room_id is not None:
                links.append({"source": f"room:{o.room_id}", "target": f"object:{o.instance_id}",
                              "relation": "contains"})
        for d in self.doors.values():
            if d.instance_id not in self.objects:
                nodes.append({"id": f"object:{d.instance_id}", "type": "object", "category": "door",
                              "kind": "door", "state": d.state, "position": list(d.position) + [0.0]})
            for rid in d.rooms:
                links.append({"source": f"room:{rid}", "target": f"object:{d.instance_id}",
                              "relation": "door"})
        for f in self.frontiers:
            nodes.append({"id": f"frontier:{f.frontier_id}", "type": "frontier", "kind": f.kind,
                          "point": list(f.point), "size": f.size})
            if f.room_id is not None:
                links.append({"source": f"room:{f.room_id}", "target": f"frontier:{f.frontier_id}",
                              "relation": "frontier"})
        for a, b in sorted(self.room_links):
            links.append({"source": f"room:{a}", "target": f"room:{b}", "relation": "adjacent"})
        nodes.append({"id": "robot", "type": "robot", "pose": asdict(self.robot.pose)})
        if self.robot.room_id is not None:
            links.append({"source": f"room:{self.robot.room_id}", "target": "robot", "relation": "robot_in"})
        return {"directed": False, "multigraph": False, "graph": {}, "nodes": nodes, "links": links}


@dataclass(frozen=True)
class Action:
    """A high-level action.

    ``name`` is one of :data:`ACTION_NAMES` or :data:`STOP`. ``room`` and ``object`` are the
    names as the planner wrote them; ``target_id`` is the resolved instance id (or
    frontier id for ``explore``), ``point`` its world (x, y). A planner that could not
    resolve the call sets ``invalid_reason``: the skills then return ``invalid_argument``
    without moving.
    """

    name: str
    room: str | None = None
    object: str | None = None
    target_id: int | None = None
    point: tuple[float, float] | None = None
    invalid_reason: str | None = None
    raw: str | None = None

    def call(self) -> str:
        """The action written as a function call, e.g. ``navigate(kitchen, table)``."""
        if self.raw is not None and self.invalid_reason is not None:
            return self.raw
        args = [a for a in (self.room, self.object) if a is not None]
        return f"{self.name}({', '.join(args)})"


@dataclass
class SkillResult:
    """What one skill did. ``distance`` is metres driven; ``trajectory`` the world (x, y)
    points passed; ``state_changed`` says whether anything in the world or map changed."""

    status: SkillStatus
    reason: str = ""
    low_level_steps: int = 0
    distance: float = 0.0
    interactions: int = 0
    trajectory: list[tuple[float, float]] = field(default_factory=list)
    state_changed: bool = False

    @property
    def ok(self) -> bool:
        return self.status == "success"


@dataclass
class StepRecord:
    """One high-level step: the decision and its outcome, with running totals."""

    step: int
    action: Action
    result: SkillResult
    low_level_steps_total: int
    distance_total: float
    robot_pose: Pose2D
    seconds: float = 0.0

    def to_action_record(self) -> dict[str, Any]:
        return {"call": self.action.call(), "result": self.result.status,
                "reason": self.result.reason, "low_level_steps": self.result.low_level_steps}


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run. ``target`` is the target category; for fuzzy tasks ``query`` is
    the request and ``accepted`` the categories that satisfy it. ``scene_payload`` is the
    simulator's own description of the scene (JSON-serialisable)."""

    episode_id: str
    scene: str
    target: str
    seed: int
    start: Pose2D
    accepted: tuple[str, ...] = ()
    query: str | None = None
    scene_payload: Mapping[str, Any] = field(default_factory=dict)

    @property
    def accepted_categories(self) -> tuple[str, ...]:
        return self.accepted or (self.target,)

    @property
    def instruction(self) -> str:
        return self.query or f"find a {self.target}"

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["start"] = asdict(self.start)
        data["accepted"] = list(self.accepted)
        data["scene_payload"] = dict(self.scene_payload)
        return data

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "EpisodeSpec":
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f"episode {data.get('episode_id', '?')}: unknown keys {sorted(unknown)}")
        kwargs = dict(data)
        kwargs["start"] = Pose2D(**kwargs["start"])
        kwargs["accepted"] = tuple(kwargs.get("accepted", ()))
        return cls(**kwargs)


def save_episodes(path: str | Path, episodes: Iterable[EpisodeSpec]) -> None:
    """Write an episode set as JSON lines, so a benchmark can run a fixed set."""
    with open(path, "w", encoding="utf-8") as fh:
        for ep in episodes:
            fh.write(json.dumps(ep.to_json(), sort_keys=True) + "\n")


def load_episodes(path: str | Path) -> list[EpisodeSpec]:
    out = []
    with open(path, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, 1):
            if not line.strip():
                continue
            try:
                out.append(EpisodeSpec.from_json(json.loads(line)))
            except (ValueError, KeyError, TypeError) as exc:
                raise ValueError(f"{path}:{lineno}: bad episode record: {exc}") from exc
    return out


@dataclass
class GroundTruth:
    """The simulator's answers, for evaluation and diagnostics only: no planner reads them.

    ``room_polygons`` maps room id to world (x, y) vertices; ``object_room`` and
    ``object_container`` map instance ids to a room id / container instance id;
    ``occupancy`` is optionally the true BEV map (on ``frame``) in the current articulation
    state, in the mapper's height band; ``shortest_path_length`` (metres) is measured with
    every door open, from the start to the nearest reachable target.
    ``object_position`` optionally maps instance ids to their world (x, y, z) centres (for
    figures and diagnostics).
    """

    room_types: dict[int, str]
    room_polygons: dict[int, list[tuple[float, float]]]
    object_room: dict[int, int]
    object_container: dict[int, int]
    object_category: dict[int, str]
    target_instances: list[int]
    shortest_path_length: float
    occupancy: np.ndarray | None = None
    frame: GridFrame | None = None
    object_position: dict[int, tuple[float, float, float]] = field(default_factory=dict)

    def room_of_point(self, x: float, y: float) -> int | None:
        """The room whose polygon contains world (x, y), or None."""
        from .diagnostics import true_room_of_points  # diagnostics imports this module

        rid = int(true_room_of_points(np.array([[x, y]]), self.room_polygons)[0])
        return None if rid < 0 else rid


@dataclass
class EpisodeResult:
    """One finished episode: the record written to ``episodes.jsonl``."""

    episode_id: str
    scene: str
    target: str
    seed: int
    success: bool
    spl: float
    low_level_steps: int
    high_level_steps: int
    distance_traveled: float
    object_interactions: int
    infeasible_actions: int
    shortest_path_length: float
    termination: str
    actions: list[dict[str, Any]]
    trajectory: list[tuple[float, float]]
    diagnostics: dict[str, Any] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_record(self) -> dict[str, Any]:
        record = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "extra"}
        record["trajectory"] = [[round(float(x), 3), round(float(y), 3)] for x, y in self.trajectory]
        record.update(self.extra)
        return record
