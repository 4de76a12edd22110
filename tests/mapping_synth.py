"""A box world rendered by exact ray casting, for mapper tests that need known geometry.

Axis-aligned boxes with instance ids stand on a floor plane z = 0. ``render`` gives an
Observation exactly as a simulator would (OpenCV camera, z-depth, instance ids, 0 depth
beyond ``far``); ``true_occupancy`` rasterises the boxes that reach into the BEV band.
Test-only helper (not a test module).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from momallm_pipeline.data import (
    FREE,
    OCCUPIED,
    UNEXPLORED,
    CameraIntrinsics,
    FrontierNode,
    GridFrame,
    InstanceInfo,
    MapState,
    Observation,
    Pose2D,
    RobotState,
    Room,
    SceneGraph,
    SceneObject,
)


@dataclass
class Box:
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    instance_id: int = -1
    category: str = "wall"
    kind: str = "furniture"
    openable: bool = False
    is_open: bool | None = None


def intrinsics(size: int = 96, vfov_deg: float = 120.0, far: float = 5.0) -> CameraIntrinsics:
    f = (size / 2) / np.tan(np.radians(vfov_deg) / 2)
    return CameraIntrinsics(width=size, height=size, fx=f, fy=f, cx=(size - 1) / 2, cy=(size - 1) / 2,
                            near=0.05, far=far)


def camera_to_world(pose: Pose2D, height: float = 1.1) -> np.ndarray:
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    t = np.eye(4)
    t[:3, 0] = (s, -c, 0.0)  # camera x: right
    t[:3, 1] = (0.0, 0.0, -1.0)  # camera y: down
    t[:3, 2] = (c, s, 0.0)  # camera z: forward
    t[:3, 3] = (pose.x, pose.y, height)
    return t


def render(boxes: list[Box], pose: Pose2D, k: CameraIntrinsics, height: float = 1.1) -> Observation:
    t = camera_to_world(pose, height)
    v, u = np.mgrid[0:k.height, 0:k.width]
    dirs_cam = np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u, dtype=float)], -1).reshape(-1, 3)
    dirs = dirs_cam @ t[:3, :3].T  # ray parameter s: point = origin + s * dir, z-depth = s
    origin = t[:3, 3]
    best = np.full(dirs.shape[0], np.inf)
    label = np.full(dirs.shape[0], -1, dtype=np.int32)
    with np.errstate(divide="ignore", invalid="ignore"):
        floor_s = np.where(dirs[:, 2] < 0, -origin[2] / dirs[:, 2], np.inf)
        best = np.minimum(best, floor_s)
        inv = 1.0 / dirs
        for b in boxes:
            t1 = (np.asarray(b.lo) - origin) * inv
            t2 = (np.asarray(b.hi) - origin) * inv
            tmin = np.nanmax(np.minimum(t1, t2), axis=1)
            tmax = np.nanmin(np.maximum(t1, t2), axis=1)
            hit = (tmax >= tmin) & (tmin > 0) & (tmin < best)
            best[hit] = tmin[hit]
            label[hit] = b.instance_id
    depth = np.where(best <= k.far, best, 0.0).reshape(k.height, k.width).astype(np.float32)
    label = np.where(depth.ravel() > 0, label, -1).reshape(k.height, k.width)
    visible = set(np.unique(label).tolist())
    infos = {b.instance_id: InstanceInfo(b.instance_id, b.category, b.kind, b.openable, b.is_open)  # type: ignore[arg-type]
             for b in boxes if b.instance_id >= 0 and b.instance_id in visible}
    return Observation(rgb=np.zeros((k.height, k.width, 3), np.uint8), depth=depth, instance=label,
                       semantic=np.full_like(label, -1), categories=(), camera_to_world=t, intrinsics=k,
                       robot_pose=pose, instances=infos)


def true_occupancy(boxes: list[Box], frame: GridFrame, floor: tuple[float, float, float, float],
                   band: tuple[float, float] = (0.05, 1.0)) -> np.ndarray:
    """OCCUPIED where a box reaching into the band overlaps the cell, FREE elsewhere inside
    ``floor`` (xmin, ymin, xmax, ymax), UNEXPLORED outside."""
    nx, ny = frame.shape
    x0, y0 = frame.origin
    cs = frame.cell_size
    xs = x0 + np.arange(nx) * cs
    ys = y0 + np.arange(ny) * cs
    cx, cy = np.meshgrid(xs + cs / 2, ys + cs / 2, indexing="ij")
    occ = np.full((nx, ny), UNEXPLORED, np.uint8)
    inside = (cx >= floor[0]) & (cx < floor[2]) & (cy >= floor[1]) & (cy < floor[3])
    occ[inside] = FREE
    lx, ly = np.meshgrid(xs, ys, indexing="ij")
    for b in boxes:
        if b.lo[2] > band[1] or b.hi[2] < band[0]:
            continue
        over = (lx < b.hi[0]) & (lx + cs > b.lo[0]) & (ly < b.hi[1]) & (ly + cs > b.lo[1])
        occ[over] = OCCUPIED
    return occ


def room_with_door(door_id: int = 7, shift: tuple[float, float] = (0.031, 0.047)
                   ) -> tuple[list[Box], tuple[float, float, float, float]]:
    """Two rooms, 4 x 4 m each, side by side along x, with a closed door between them, a
    table, a cabinet and a mug in the first. Returns the boxes and the floor rectangle.
    ``shift`` moves everything off the 7.5 cm lattice, as real walls are."""
    w, h = 0.1, 2.5
    boxes = [
        Box((-0.1, -0.1, 0), (8.1, 0.0, h)),  # south wall
        Box((-0.1, 4.0, 0), (8.1, 4.1, h)),  # north wall
        Box((-0.1, 0.0, 0), (0.0, 4.0, h)),  # west wall
        Box((8.0, 0.0, 0), (8.1, 4.0, h)),  # east wall
        Box((4.0 - w / 2, 0.0, 0), (4.0 + w / 2, 1.5, h)),  # middle wall, south part
        Box((4.0 - w / 2, 2.5, 0), (4.0 + w / 2, 4.0, h)),  # middle wall, north part
        Box((4.0 - 0.02, 1.5, 0.01), (4.0 + 0.02, 2.5, 2.0), door_id, "door", "door", True, False),
        Box((1.0, 2.8, 0), (2.2, 3.6, 0.75), 3, "table", "furniture"),
        Box((0.0, 0.4, 0), (0.5, 1.2, 0.9), 4, "cabinet", "receptacle", True, False),
        Box((1.5, 3.1, 0.75), (1.58, 3.18, 0.85), 5, "mug", "object"),
    ]
    dx, dy = shift
    moved = [Box((b.lo[0] + dx, b.lo[1] + dy, b.lo[2]), (b.hi[0] + dx, b.hi[1] + dy, b.hi[2]), b.instance_id,
                 b.category, b.kind, b.openable, b.is_open) for b in boxes]
    return moved, (dx, dy, 8.0 + dx, 4.0 + dy)


class BoxWorld:
    """A SimulatorBackend over boxes: a disc robot that collides with boxes lower than
    ``base_height``, and articulated boxes whose open pose is given as another box."""

    def __init__(self, boxes: list[Box], start: Pose2D, open_poses: dict[int, Box] | None = None,
                 k: CameraIntrinsics | None = None, robot_radius: float = 0.2, reach: float = 1.6) -> None:
        self.boxes = list(boxes)
        self.closed = {b.instance_id: b for b in boxes if b.openable}
        self.open_poses = dict(open_poses or {})
        self.pose = start
        self.k = k or intrinsics(64)
        self.robot_radius = robot_radius
        self.reach = reach
        self.frames = 0
        self.set_calls = 0

    def robot_pose(self) -> Pose2D:
        return self.pose

    def collides(self, pose: Pose2D) -> bool:
        r = self.robot_radius
        for b in self.boxes:
            if b.lo[2] > 0.5:
                continue
            cx = min(max(pose.x, b.lo[0]), b.hi[0])
            cy = min(max(pose.y, b.lo[1]), b.hi[1])
            if (cx - pose.x) ** 2 + (cy - pose.y) ** 2 < r * r:
                return True
        return False

    def set_robot_pose(self, pose: Pose2D, check_collision: bool = True) -> bool:
        self.set_calls += 1
        if check_collision and self.collides(pose):
            return False
        self.pose = pose
        return True

    def observe(self) -> Observation:
        self.frames += 1
        return render(self.boxes, self.pose, self.k)

    def _swap(self, iid: int, opening: bool) -> tuple[bool, str]:
        cur = next((b for b in self.boxes if b.instance_id == iid), None)
        if cur is None or iid not in self.closed:
            return False, "not articulated"
        centre = ((cur.lo[0] + cur.hi[0]) / 2, (cur.lo[1] + cur.hi[1]) / 2)
        if np.hypot(centre[0] - self.pose.x, centre[1] - self.pose.y) > self.reach:
            return False, "out of reach"
        if bool(cur.is_open) == opening:
            return False, "already " + ("open" if opening else "closed")
        new = self.open_poses.get(iid) if opening else self.closed[iid]
        if new is None:
            return False, "no open pose"
        new = Box(new.lo, new.hi, iid, cur.category, cur.kind, True, opening)
        self.boxes = [new if b.instance_id == iid else b for b in self.boxes]
        return True, ""

    def open(self, instance_id: int) -> tuple[bool, str]:
        return self._swap(instance_id, True)

    def close(self, instance_id: int) -> tuple[bool, str]:
        return self._swap(instance_id, False)


def door_open_pose(boxes: list[Box], door_id: int = 7) -> Box:
    """The door of :func:`room_with_door` swung 90 degrees into the second room."""
    d = next(b for b in boxes if b.instance_id == door_id)
    x = (d.lo[0] + d.hi[0]) / 2
    return Box((x + 0.05, d.lo[1], d.lo[2]), (x + 1.0, d.lo[1] + 0.04, d.hi[2]), door_id, "door", "door", True, True)


def one_room_scene_graph(st: MapState) -> SceneGraph:
    """A one-room scene graph straight from a map (the skills only need ids and points)."""
    objs = {i: SceneObject(i, o.category, o.kind, 0, o.position, o.viewpoint, o.openable,
                           None if o.is_open is None else ("open" if o.is_open else "closed"))
            for i, o in st.objects.items()}
    fronts = [FrontierNode(f.frontier_id, "leading_out", 0, f.point, f.size) for f in st.frontiers]
    return SceneGraph(rooms={0: Room(0, "living room", [], (0.0, 0.0))}, objects=objs, doors={},
                      frontiers=fronts, robot=RobotState(st.robot_pose, 0), map_state=st)
