"""room_segmenter=door_density: rooms from door-density edge cuts on the Voronoi graph.

1. Rooms: every seen door carries a Gaussian; edges whose line integral of the mixture
   exceeds ``cut_threshold`` are cut (``common.door_density``). Nodes left without edges
   are dropped, as are components with less than ``min_room_length`` metres of edges;
   each remaining component is a room.
2. Room links: two rooms are neighbours when the unseparated graph joins them directly
   (a cut edge) or through nodes that belong to no room (a doorway's dropped nodes).
   This is the paper's "shortest path between them passes through only those two rooms"
   evaluated locally, so no path search per room pair is needed.
3. Objects -> rooms by viewpoint path cost (``object_assignment: viewpoint``) or by the
   nearest room node (``nearest``, the ablation); ``common.room_assignment``. Closed doors
   are objects of the room they were seen from; every door also lists the rooms it joins.
4. Frontiers: leading out vs within room by hole filling (``common.frontier_semantics``),
   each in the room of its nearest room node.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import (
    Door,
    FrontierNode,
    MapState,
    NavGraph,
    RobotState,
    Room,
    SceneGraph,
    SceneObject,
)
from momallm_pipeline.errors import UserError
from momallm_pipeline.hookspecs import StageImpl, hookimpl

ASSIGNMENT_METHODS = ("viewpoint", "nearest")


@dataclass
class DoorDensityConfig(StageConfig):
    """``door_sigma``: metres, standard deviation of each door's Gaussian.
    ``cut_threshold``: dimensionless edge score above which an edge is cut (1.0 = an edge
    passing straight through a door centre; see ``common.door_density``).
    ``min_room_length``: metres of graph edges a component needs to count as a room.
    ``object_assignment``: ``viewpoint`` (path cost from the viewpoint) or ``nearest``.
    ``candidate_radius``: metres; room nodes this close to an object are its candidates.
    ``object_distance_weight``: dimensionless weight of the candidate-object distance in
    the viewpoint cost (1.0 is the paper's plain sum, which ties all candidates on the
    line of sight; see ``common.room_assignment``).
    ``frontier_min_size``: cells; smaller frontier clusters are ignored (used only when the
    map state carries no frontiers of its own).
    ``door_anchor``: where an open door's Gaussian sits: ``doorway`` (the doorway found by
    swinging the open leaf's footprint shut, ``common.door_anchor``; the door's position
    when that fails) or ``position`` (the centre of its observed points, which for an
    open leaf is beside the doorway)."""

    impl: str = "door_density"
    door_sigma: float = 0.15
    cut_threshold: float = 0.2
    min_room_length: float = 1.2
    object_assignment: str = "viewpoint"
    candidate_radius: float = 2.5
    object_distance_weight: float = 1.5
    frontier_min_size: int = 4
    door_anchor: str = "doorway"


@dataclass
class RoomPartition:
    """The rooms of one graph: per-node room (-1 = none), cut edges, links, door rooms."""

    node_room: np.ndarray
    cut: np.ndarray
    links: set[tuple[int, int]]
    door_rooms: dict[int, tuple[int, ...]]


def _component_labels(n: int, edges: np.ndarray, keep: np.ndarray) -> np.ndarray:
    from scipy import sparse
    from scipy.sparse import csgraph

    e = edges[keep]
    g = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n))
    return csgraph.connected_components(g, directed=False)[1]


def partition_rooms(pos: np.ndarray, edges: np.ndarray, lengths: np.ndarray,
                    doors: dict[int, tuple[float, float]], sigma: float, threshold: float,
                    min_room_length: float) -> RoomPartition:
    """Cut the graph at doors and label rooms 0..k-1 (ordered by their lowest node index)."""
    from momallm_pipeline_plugins.common.door_density import door_contributions

    n, m = len(pos), len(edges)
    door_ids = list(doors)
    door_xy = np.array([doors[d] for d in door_ids], dtype=float).reshape(-1, 2)
    contrib = door_contributions(pos[edges[:, 0]], pos[edges[:, 1]], door_xy, sigma) \
        if m else np.zeros((0, len(door_ids)))
    cut = contrib.sum(axis=1) > threshold if m else np.zeros(0, dtype=bool)
    kept = ~cut
    deg = np.bincount(edges[kept].ravel(), minlength=n) if m else np.zeros(n, dtype=int)
    comp = _component_labels(n, edges, kept) if n else np.zeros(0, dtype=int)
    size = np.bincount(comp[edges[kept, 0]], weights=lengths[kept], minlength=comp.max() + 1 if n else 0)
    good = size >= min_room_length
    if n and not good.any() and size.size and size.max() > 0:
        good[np.argmax(size)] = True  # a small first view is still one room, not none
    ok_node = (deg > 0) & good[comp] if n else np.zeros(0, dtype=bool)
    node_room = np.full(n, -1, dtype=np.int64)
    if ok_node.any():
        first = {}
        for k in np.flatnonzero(ok_node):
            first.setdefault(int(comp[k]), len(first))
        lut = np.full(comp.max() + 1, -1, dtype=np.int64)
        for c, r in first.items():
            lut[c] = r
        node_room = np.where(ok_node, lut[comp], -1)

    # Gaps: connected groups of room-less nodes in the unseparated graph, and the rooms
    # each touches.
    free = node_room < 0
    gap = _component_labels(n, edges, free[edges[:, 0]] & free[edges[:, 1]]) if n else comp
    gap_rooms: dict[int, set[int]] = {}
    ra, rb = node_room[edges[:, 0]], node_room[edges[:, 1]]
    for a_free, b_room, a in ((ra < 0, rb, edges[:, 0]), (rb < 0, ra, edges[:, 1])):
        sel = a_free & (b_room >= 0)
        for g_id, r in zip(gap[a[sel]], b_room[sel]):
            gap_rooms.setdefault(int(g_id), set()).add(int(r))
    links: set[tuple[int, int]] = set()
    direct = (ra >= 0) & (rb >= 0) & (ra != rb)
    for a, b in zip(ra[direct], rb[direct]):
        links.add((int(min(a, b)), int(max(a, b))))
    for rooms in gap_rooms.values():
        rs = sorted(rooms)
        links.update((a, b) for i, a in enumerate(rs) for b in rs[i + 1:])

    # Door -> rooms: the rooms at the ends of the cut edges that this door dominates.
    door_rooms: dict[int, tuple[int, ...]] = {}
    if m and door_ids:
        owner = np.argmax(contrib, axis=1)
        for col, did in enumerate(door_ids):
            sel = np.flatnonzero(cut & (owner == col))
            rooms: set[int] = set()
            for k in edges[sel].ravel():
                if node_room[k] >= 0:
                    rooms.add(int(node_room[k]))
                else:
                    rooms.update(gap_rooms.get(int(gap[k]), ()))
            if len(rooms) > 2:  # keep the two rooms whose nodes come closest to the door
                d = np.linalg.norm(pos - door_xy[col], axis=1)
                rooms = set(sorted(rooms, key=lambda r: float(d[node_room == r].min()))[:2])
            if rooms:
                door_rooms[did] = tuple(sorted(rooms))
    return RoomPartition(node_room=node_room, cut=cut, links=links, door_rooms=door_rooms)


class DoorDensitySegmenter:
    """The ``RoomSegmenter`` stage. ``timings`` holds the seconds of the last call's
    parts (rooms, assignment, frontiers), for the benchmark."""

    def __init__(self, config, context=None) -> None:
        self.sigma = float(config.door_sigma)
        self.threshold = float(config.cut_threshold)
        self.min_room_length = float(config.min_room_length)
        self.assignment = str(config.object_assignment)
        self.radius = float(config.candidate_radius)
        self.object_weight = float(config.object_distance_weight)
        self.frontier_min_size = int(config.frontier_min_size)
        self.door_anchor = str(config.door_anchor)
        if self.door_anchor not in ("doorway", "position"):
            raise UserError(f"room_segmenter.door_anchor: must be doorway|position, got {self.door_anchor!r}")
        if self.assignment not in ASSIGNMENT_METHODS:
            raise UserError(f"room_segmenter.object_assignment: must be one of "
                             f"{'|'.join(ASSIGNMENT_METHODS)}, got {self.assignment!r}")
        for name in ("sigma", "threshold", "radius", "object_weight"):
            if getattr(self, name) <= 0:
                key = {"sigma": "door_sigma", "threshold": "cut_threshold", "radius": "candidate_radius",
                       "object_weight": "object_distance_weight"}[name]
                raise UserError(f"room_segmenter.{key}: must be > 0, got {getattr(self, name)}")
        self.timings: dict[str, float] = {}

    def _door_points(self, map_state: MapState, doors: dict) -> dict[int, tuple[float, float]]:
        from momallm_pipeline_plugins.common.door_anchor import doorway_anchor

        out = {}
        for did, o in doors.items():
            point = None
            if self.door_anchor == "doorway" and o.is_open and len(o.footprint):
                point = doorway_anchor(o.footprint, map_state.occupancy, map_state.frame)
            out[did] = point if point is not None else (float(o.position[0]), float(o.position[1]))
        return out

    def segment(self, map_state: MapState, nav_graph: NavGraph) -> SceneGraph:
        from momallm_pipeline_plugins.common.frontier_semantics import frontier_kinds
        from momallm_pipeline_plugins.common.frontiers import detect_frontiers
        from momallm_pipeline_plugins.common.nav_arrays import graph_arrays
        from momallm_pipeline_plugins.common.room_assignment import assign_by_viewpoint, assign_nearest

        t0 = time.perf_counter()
        ga = graph_arrays(nav_graph)
        seen_doors = {i: o for i, o in map_state.objects.items() if o.kind == "door"}
        part = partition_rooms(ga.pos, ga.edges, ga.lengths, self._door_points(map_state, seen_doors),
                               self.sigma, self.threshold, self.min_room_length)
        node_room = part.node_room
        rooms: dict[int, Room] = {}
        for rid in np.unique(node_room[node_room >= 0]):
            members = np.flatnonzero(node_room == rid)
            c = ga.pos[members].mean(axis=0)
            rooms[int(rid)] = Room(room_id=int(rid), label=f"room-{int(rid)}",
                                   nodes=[ga.nodes[k] for k in members],
                                   centroid=(float(c[0]), float(c[1])))
        t1 = time.perf_counter()

        # Objects: every seen object except open doors, which are links, not contents.
        # Open doors are assigned too: a door off the graph still needs its own room.
        placed = [o for o in map_state.objects.values() if not (o.kind == "door" and o.is_open)]
        everything = placed + [d for d in seen_doors.values() if d.is_open]
        pts = np.array([o.position[:2] for o in everything], dtype=float).reshape(-1, 2)
        if self.assignment == "viewpoint":
            vps = np.array([o.viewpoint for o in everything], dtype=float).reshape(-1, 2)
            room_of, _ = assign_by_viewpoint(pts, vps, ga.pos, node_room, ga.csr(), self.radius,
                                             self.object_weight)
        else:
            room_of, _ = assign_nearest(pts, ga.pos, node_room)
        room_by_id = {o.instance_id: (int(r) if r >= 0 else None) for o, r in zip(everything, room_of)}
        objects = {o.instance_id: SceneObject(
            instance_id=o.instance_id, category=o.category, kind=o.kind,
            room_id=room_by_id[o.instance_id], position=tuple(float(v) for v in o.position),
            viewpoint=(float(o.viewpoint[0]), float(o.viewpoint[1])), openable=o.openable,
            state=None if o.is_open is None else ("open" if o.is_open else "closed"))
            for o in placed}
        doors: dict[int, Door] = {}
        for did, o in seen_doors.items():
            own = room_by_id.get(did)
            joined = part.door_rooms.get(did) if o.is_open else None
            doors[did] = Door(instance_id=did,
                              state=None if o.is_open is None else ("open" if o.is_open else "closed"),
                              position=(float(o.position[0]), float(o.position[1])),
                              rooms=joined or ((own,) if own is not None else ()))
        links = set(part.links)
        for d in doors.values():
            if d.state == "open" and len(d.rooms) == 2:
                links.add((d.rooms[0], d.rooms[1]))
        t2 = time.perf_counter()

        frontiers = map_state.frontiers or detect_frontiers(map_state.occupancy, map_state.frame,
                                                            self.frontier_min_size)
        kinds = frontier_kinds(map_state.occupancy, frontiers)
        f_pts = np.array([f.point for f in frontiers], dtype=float).reshape(-1, 2)
        f_room, _ = assign_nearest(f_pts, ga.pos, node_room)
        fnodes = [FrontierNode(frontier_id=f.frontier_id, kind=k, room_id=int(r) if r >= 0 else None,
                               point=(float(f.point[0]), float(f.point[1])), size=f.size)
                  for f, k, r in zip(frontiers, kinds, f_room)]
        for f in fnodes:
            if f.kind == "within_room" and f.room_id in rooms:
                rooms[f.room_id].has_unexplored = True
        robot_room, _ = assign_nearest(np.array([map_state.robot_pose.xy]), ga.pos, node_room)
        t3 = time.perf_counter()
        self.timings = {"rooms": t1 - t0, "assignment": t2 - t1, "frontiers": t3 - t2}
        return SceneGraph(
            rooms=rooms, objects=objects, doors=doors, frontiers=fnodes,
            robot=RobotState(pose=map_state.robot_pose,
                             room_id=int(robot_room[0]) if robot_room[0] >= 0 else None),
            room_links=links, nav_graph=nav_graph, map_state=map_state,
            cut_edges=[(ga.nodes[a], ga.nodes[b]) for a, b in ga.edges[part.cut]],
            node_room={ga.nodes[k]: int(r) for k, r in enumerate(node_room) if r >= 0})


@hookimpl
def momallm_room_segmenters():
    return [StageImpl(name="door_density", factory=DoorDensitySegmenter, schema=DoorDensityConfig,
                      description="door-density edge cuts on the Voronoi graph; viewpoint object assignment")]
