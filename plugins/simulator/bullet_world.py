"""Pybullet bodies built from a :class:`~.layout.Layout`, and their articulation state.

Every body is static (mass 0) and moved kinematically: the simulator never steps
physics. One instance id per pybullet body; an articulated container with its door or
drawer links is one instance. Floors and walls have no instance id (``-1``).

Geometry that matters for the search task:

* room doors are single-link bodies with a revolute joint at the hinge; closed, the leaf
  fills the opening (5 mm gaps), and a lintel above it closes the wall up to its height;
* closed containers are hollow carcasses (bottom, top, back, sides, drawer separators)
  whose front is closed by revolute door links or prismatic drawer links, so an object
  inside is hidden by geometry; drawers carry their contents when they slide out;
* every visual box has the same collision box, so ``rayTest`` sees what the camera sees.

``boxes()`` lists every solid box in world coordinates in the current articulation state,
for the ground-truth occupancy raster and the top-down figure.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .layout import PANEL, WALL_HEIGHT, WALL_THICKNESS, DoorSlot, FurnitureItem, Layout, PlacedObject
from .palette import category_rgba, shade

#: pybullet refuses compound shapes with more than 16 children (more crash or vanish).
MAX_CHILDREN = 16
DOOR_OVERLAP = 0.01  # m a closed room-door leaf reaches into the far jamb (no see-through gap); it starts at the hinge
DOOR_FLOOR_GAP = 0.002  # m between a room-door leaf and the floor
FRONT_OVERLAP = 0.0005  # m neighbouring cabinet doors overlap, so no sight line runs between them
FRONT_GAP = 0.001  # m between stacked drawer fronts (a separator panel lies behind each gap)
TABLE_WORDS = ("table", "desk", "workbench")
ROUND_WORDS = ("bottle", "cup", "mug", "can", "vase", "jar", "glass", "candle", "bowl", "pot",
               "plate", "kettle", "pitcher", "shaker", "roll", "lamp", "plant", "trash", "bucket",
               "ball", "apple", "orange", "pear", "tomato", "onion", "lemon", "potato", "egg")
STRUCTURE = ("floor", "wall", "door")


def vocabulary() -> tuple[str, ...]:
    """Every category the renderer can label: structure, receptacles/furniture and objects
    of the priors. Fixed across scenes, so a semantic index means the same everywhere."""
    priors = json.loads((Path(__file__).parent / "data" / "priors.json").read_text(encoding="utf-8"))
    cats = set(priors["receptacles"]) | set(priors["objects"])
    return STRUCTURE + tuple(sorted(cats - set(STRUCTURE)))


@dataclass
class Part:
    """One door leaf or drawer of an articulated body."""

    link: int
    joint: str  # "revolute" | "prismatic"
    open_values: tuple[float, ...]  # joint targets that count as open, in preference order
    carried: list[int] = field(default_factory=list)  # iids of objects a drawer carries


@dataclass
class Instance:
    iid: int
    uid: int
    category: str
    kind: str  # door | receptacle | furniture | object
    room_id: int
    source_id: int  # door_id / item_id / object_id in the layout
    openable: bool = False
    parts: list[Part] = field(default_factory=list)
    container: int | None = None  # iid of the receptacle an object is on or in
    relation: str | None = None  # "on" | "inside" for objects
    is_open: bool = False
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rest_pose: tuple[tuple[float, float, float], tuple[float, float, float, float]] | None = None
    door: DoorSlot | None = None
    item: FurnitureItem | None = None


@dataclass
class _BoxGroup:
    """Solid boxes rigidly attached to one body link: centres/half extents/yaws in the
    link frame (or already in the world frame, for floors and walls). ``link`` is -1 for
    the base."""

    uid: int
    link: int
    centres: np.ndarray  # (N, 3)
    half: np.ndarray  # (N, 3)
    yaw: np.ndarray  # (N,)
    world_frame: bool
    category: str


def _quat_yaw(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def _yaw_of(quat) -> float:
    x, y, z, w = quat
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class BulletWorld:
    """All bodies of one layout in pybullet client ``client``, plus the instance table."""

    def __init__(self, client: int, layout: Layout, categories: tuple[str, ...] | None = None,
                 door_open_angle: float = math.pi / 2, drawer_extension: float = 0.9) -> None:
        import pybullet as pb

        self.pb = pb
        self.client = client
        self.layout = layout
        self.categories = categories or vocabulary()
        self._cat_index = {c: i for i, c in enumerate(self.categories)}
        self.door_open_angle = float(door_open_angle)
        self.drawer_extension = float(drawer_extension)
        self.instances: dict[int, Instance] = {}
        self.structure_uids: set[int] = set()
        self.floor_uids: set[int] = set()
        self.wall_uids: set[int] = set()
        self._groups: list[_BoxGroup] = []
        self._uid_iid: dict[int, int] = {}
        self._uid_sem: dict[int, int] = {}
        self._next_iid = 1
        self._version = 0  # bumped on every articulation change; keys the box cache
        self._box_cache: dict[tuple[int, bool], dict[str, np.ndarray]] = {}
        self._build()
        self._luts()

    # -- building -----------------------------------------------------------------------
    def _cat(self, category: str) -> int:
        idx = self._cat_index.get(category)
        if idx is None:  # a user spec may name a category the priors lack: extend in place
            self.categories = self.categories + (category,)
            idx = self._cat_index[category] = len(self.categories) - 1
        return idx

    def _shapes(self, boxes: list[tuple], colours: list[tuple]) -> tuple[int, int]:
        """A compound collision + visual shape from (centre, half, yaw) boxes (<= 16)."""
        pb, c = self.pb, self.client
        assert 0 < len(boxes) <= MAX_CHILDREN
        kw = dict(halfExtents=[list(b[1]) for b in boxes])
        pos = [list(b[0]) for b in boxes]
        orn = [list(_quat_yaw(b[2])) for b in boxes]
        col = pb.createCollisionShapeArray([pb.GEOM_BOX] * len(boxes), collisionFramePositions=pos,
                                           collisionFrameOrientations=orn, physicsClientId=c, **kw)
        vis = pb.createVisualShapeArray([pb.GEOM_BOX] * len(boxes), visualFramePositions=pos,
                                        visualFrameOrientations=orn, rgbaColors=[list(x) for x in colours],
                                        physicsClientId=c, **kw)
        return col, vis

    def _static_boxes(self, boxes: list[tuple], colour: tuple, category: str) -> list[int]:
        """Bodies holding world-frame boxes, 16 per body."""
        uids = []
        for k in range(0, len(boxes), MAX_CHILDREN):
            chunk = boxes[k:k + MAX_CHILDREN]
            col, vis = self._shapes(chunk, [colour] * len(chunk))
            uid = self.pb.createMultiBody(0, col, vis, physicsClientId=self.client)
            uids.append(uid)
            self._add_group(uid, -1, chunk, True, category)
        return uids

    def _add_group(self, uid: int, link: int, boxes: list[tuple], world_frame: bool, category: str) -> None:
        self._groups.append(_BoxGroup(
            uid=uid, link=link, centres=np.array([b[0] for b in boxes], float).reshape(-1, 3),
            half=np.array([b[1] for b in boxes], float).reshape(-1, 3),
            yaw=np.array([b[2] for b in boxes], float), world_frame=world_frame, category=category))

    def _new_instance(self, **kw) -> Instance:
        inst = Instance(iid=self._next_iid, **kw)
        self._next_iid += 1
        self.instances[inst.iid] = inst
        self._uid_iid[inst.uid] = inst.iid
        self._uid_sem[inst.uid] = self._cat(inst.category)
        return inst

    def _build(self) -> None:
        lay = self.layout
        t = max((w.thickness for w in lay.walls), default=WALL_THICKNESS)
        floors = [(((r.xmin + r.xmax) / 2, (r.ymin + r.ymax) / 2, -0.01),
                   ((r.xmax - r.xmin) / 2 + t, (r.ymax - r.ymin) / 2 + t, 0.01), 0.0) for r in lay.rooms]
        self.floor_uids = set(self._static_boxes(floors, category_rgba("floor"), "floor"))
        wall_boxes = [self._wall_box(w) for w in lay.walls if w.length > 1e-6]
        wall_boxes += [b for d in lay.doors if (b := self._lintel(d)) is not None]
        self.wall_uids = set(self._static_boxes(wall_boxes, category_rgba("wall"), "wall"))
        self.structure_uids = self.floor_uids | self.wall_uids
        for uid in self.floor_uids:
            self._uid_sem[uid] = self._cat("floor")
        for uid in self.wall_uids:
            self._uid_sem[uid] = self._cat("wall")
        for door in lay.doors:
            self._build_door(door)
        item_iid = {}
        for item in lay.furniture:
            item_iid[item.item_id] = self._build_item(item).iid
        for obj in lay.objects:
            self._build_object(obj, item_iid)

    @staticmethod
    def _wall_box(w) -> tuple:
        """A wall segment as a box (the layout already runs segments past the corners)."""
        (x0, y0), (x1, y1) = w.start, w.end
        length = math.hypot(x1 - x0, y1 - y0)
        yaw = math.atan2(y1 - y0, x1 - x0)
        return (((x0 + x1) / 2, (y0 + y1) / 2, w.height / 2), (length / 2, w.thickness / 2, w.height / 2), yaw)

    def _lintel(self, d: DoorSlot) -> tuple | None:
        height = max((w.height for w in self.layout.walls), default=WALL_HEIGHT)
        thick = max((w.thickness for w in self.layout.walls), default=WALL_THICKNESS)
        if height - d.height < 1e-3:
            return None
        yaw = 0.0 if d.wall_axis == "x" else math.pi / 2
        return ((d.center[0], d.center[1], (height + d.height) / 2), (d.width / 2, thick / 2, (height - d.height) / 2), yaw)

    def _build_door(self, d: DoorSlot) -> None:
        pb, c = self.pb, self.client
        hx, hy = d.hinge_point()
        sign = 1.0 if d.hinge == "min" else -1.0
        e = (sign, 0.0) if d.wall_axis == "x" else (0.0, sign)
        length = d.width + DOOR_OVERLAP
        along = length / 2
        centre = (e[0] * along, e[1] * along, (d.height + DOOR_FLOOR_GAP) / 2)
        half = (length / 2, d.thickness / 2, (d.height - DOOR_FLOOR_GAP) / 2)
        yaw = 0.0 if d.wall_axis == "x" else math.pi / 2
        box = (centre, half, yaw)
        col, vis = self._shapes([box], [category_rgba("door")])
        uid = pb.createMultiBody(0, -1, -1, basePosition=[hx, hy, 0.0], linkMasses=[0], linkCollisionShapeIndices=[col],
                                 linkVisualShapeIndices=[vis], linkPositions=[[0, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
                                 linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
                                 linkParentIndices=[0], linkJointTypes=[pb.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1]],
                                 physicsClientId=c)
        self._add_group(uid, 0, [box], False, "door")
        a = self.door_open_angle
        self._new_instance(uid=uid, category="door", kind="door", room_id=d.rooms[0], source_id=d.door_id,
                           openable=True, parts=[Part(0, "revolute", (a, -a))],
                           center=(d.center[0], d.center[1], d.height / 2), door=d)

    # -- furniture ----------------------------------------------------------------------
    def _build_item(self, item: FurnitureItem) -> Instance:
        pb, c = self.pb, self.client
        w, dpt, h = item.size
        rgb = category_rgba(item.category)[:3]
        hollow = item.interior or (item.articulation is not None and item.parts > 0)
        if hollow:
            base, links = self._container_geometry(item)
        elif any(word in item.category for word in TABLE_WORDS):
            base, links = self._table_geometry(item), []
        elif item.category == "chair":
            base, links = self._chair_geometry(item), []
        else:
            base, links = [((0.0, 0.0, h / 2), (w / 2, dpt / 2, h / 2), 0.0)], []
        base_colours = [rgb] * len(base)
        if hollow:
            base_colours = [shade(rgb, 0.8)] * len(base)
        col, vis = self._shapes(base, [(*x, 1.0) for x in base_colours])
        kwargs = {}
        parts: list[Part] = []
        if links:
            lcol, lvis, lpos, ltype, laxis = [], [], [], [], []
            for k, (frame_pos, boxes, joint, open_value) in enumerate(links):
                lc, lv = self._shapes(boxes, [(*rgb, 1.0)] * len(boxes))
                lcol.append(lc)
                lvis.append(lv)
                lpos.append(list(frame_pos))
                ltype.append(pb.JOINT_REVOLUTE if joint == "revolute" else pb.JOINT_PRISMATIC)
                laxis.append([0, 0, 1] if joint == "revolute" else [0, -1, 0])
                parts.append(Part(k, joint, (open_value,)))
            n = len(links)
            kwargs = dict(linkMasses=[0] * n, linkCollisionShapeIndices=lcol, linkVisualShapeIndices=lvis,
                          linkPositions=lpos, linkOrientations=[[0, 0, 0, 1]] * n,
                          linkInertialFramePositions=[[0, 0, 0]] * n, linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
                          linkParentIndices=[0] * n, linkJointTypes=ltype, linkJointAxis=laxis)
        uid = pb.createMultiBody(0, col, vis, basePosition=[item.center[0], item.center[1], 0.0],
                                 baseOrientation=_quat_yaw(item.yaw), physicsClientId=c, **kwargs)
        self._add_group(uid, -1, base, False, item.category)
        for k, (_, boxes, _, _) in enumerate(links):
            self._add_group(uid, k, boxes, False, item.category)
        kind = item.kind if item.kind in ("receptacle", "furniture") else "furniture"
        return self._new_instance(uid=uid, category=item.category, kind=kind, room_id=item.room_id,
                                  source_id=item.item_id, openable=bool(parts), parts=parts,
                                  center=(item.center[0], item.center[1], h / 2), item=item)

    @staticmethod
    def _table_geometry(item: FurnitureItem) -> list[tuple]:
        w, d, h = item.size
        top = min(0.04, h / 4)
        leg = min(0.05, w / 6, d / 6)
        boxes = [((0.0, 0.0, h - top / 2), (w / 2, d / 2, top / 2), 0.0)]
        for sx in (-1, 1):
            for sy in (-1, 1):
                boxes.append(((sx * (w / 2 - leg), sy * (d / 2 - leg), (h - top) / 2), (leg / 2, leg / 2, (h - top) / 2), 0.0))
        return boxes

    @staticmethod
    def _chair_geometry(item: FurnitureItem) -> list[tuple]:
        w, d, h = item.size
        seat_z, seat_t, leg = min(0.45, h * 0.5), 0.04, 0.04
        boxes = [((0.0, 0.0, seat_z - seat_t / 2), (w / 2, d / 2, seat_t / 2), 0.0),
                 ((0.0, d / 2 - 0.02, (seat_z + h) / 2), (w / 2, 0.02, (h - seat_z) / 2), 0.0)]
        for sx in (-1, 1):
            for sy in (-1, 1):
                boxes.append(((sx * (w / 2 - leg), sy * (d / 2 - leg), (seat_z - seat_t) / 2),
                              (leg / 2, leg / 2, (seat_z - seat_t) / 2), 0.0))
        return boxes

    def _container_geometry(self, item: FurnitureItem) -> tuple[list[tuple], list[tuple]]:
        """Carcass boxes (item frame) and links: (joint frame position, link boxes, joint,
        open value). Front = local -y; revolute doors hinge on their outer vertical edge."""
        w, d, h = item.size
        P = PANEL
        carcass = [
            ((0.0, P / 2, P / 2), (w / 2, d / 2 - P / 2, P / 2), 0.0),  # bottom
            ((0.0, P / 2, h - P / 2), (w / 2, d / 2 - P / 2, P / 2), 0.0),  # top
            ((0.0, d / 2 - P / 2, h / 2), (w / 2 - P, P / 2, h / 2 - P), 0.0),  # back
            ((-w / 2 + P / 2, P / 2, h / 2), (P / 2, d / 2 - P / 2, h / 2 - P), 0.0),  # left side
            ((w / 2 - P / 2, P / 2, h / 2), (P / 2, d / 2 - P / 2, h / 2 - P), 0.0),  # right side
        ]
        comps = item.compartments() or [(-w / 2 + P, -d / 2 + P, P, w / 2 - P, d / 2 - P, h - P)]
        links: list[tuple] = []
        parts = max(1, item.parts)
        if item.articulation == "prismatic":
            for lo, hi in zip(comps[:-1], comps[1:]):  # separators between drawers
                z0, z1 = lo[5], hi[2]
                carcass.append(((0.0, P / 2, (z0 + z1) / 2), (w / 2 - P, d / 2 - P / 2, (z1 - z0) / 2), 0.0))
            travel = self.drawer_extension * (d - 2 * P)
            for k, (x0, y0, z0, x1, y1, z1) in enumerate(comps):
                # staircase: the bottom drawer slides out furthest, each higher one less, so a
                # camera above and in front looks past a drawer into the one below it
                reach_out = travel * (1.0 - k / len(comps))
                front_lo, front_hi = z0 - P / 2 + FRONT_GAP, z1 + P / 2 - FRONT_GAP
                wall_h = max(P, min(0.15, 0.5 * (z1 - z0)))
                frame = (0.0, -d / 2, z0)
                boxes = [
                    ((0.0, P / 2, (front_lo + front_hi) / 2 - z0), (w / 2, P / 2, (front_hi - front_lo) / 2), 0.0),
                    ((0.0, d / 2, -P / 2), (w / 2 - P, d / 2 - P, P / 2), 0.0),  # tray bottom (under z0)
                    ((-w / 2 + P / 2, d / 2, wall_h / 2), (P / 2, d / 2 - P, wall_h / 2), 0.0),
                    ((w / 2 - P / 2, d / 2, wall_h / 2), (P / 2, d / 2 - P, wall_h / 2), 0.0),
                    ((0.0, d - 3 * P / 2, wall_h / 2), (w / 2 - P, P / 2, wall_h / 2), 0.0),
                ]
                links.append((frame, boxes, "prismatic", reach_out))
        else:
            leaf = w / parts
            for k in range(parts):
                left_edge = -w / 2 + k * leaf
                hinge_left = (k + 0.5) <= parts / 2.0  # doors in the left half hinge on the left
                hinge_x = left_edge if hinge_left else left_edge + leaf
                span = leaf + FRONT_OVERLAP
                cx = span / 2 if hinge_left else -span / 2
                boxes = [((cx, P / 2, h / 2), (span / 2, P / 2, h / 2), 0.0)]
                opening = -self.door_open_angle if hinge_left else self.door_open_angle
                links.append(((hinge_x, -d / 2, 0.0), boxes, "revolute", opening))
        return carcass, links

    # -- objects ------------------------------------------------------------------------
    def _build_object(self, obj: PlacedObject, item_iid: dict[int, int]) -> None:
        pb, c = self.pb, self.client
        sx, sy, sz = obj.size
        rgba = category_rgba(obj.category)
        round_ = any(word in obj.category for word in ROUND_WORDS)
        if round_:
            r = min(sx, sy) / 2
            col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=sz, physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=sz, rgbaColor=rgba, physicsClientId=c)
            half = (r, r, sz / 2)
        else:
            half = (sx / 2, sy / 2, sz / 2)
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        orn = _quat_yaw(obj.yaw)
        uid = pb.createMultiBody(0, col, vis, basePosition=list(obj.position), baseOrientation=orn, physicsClientId=c)
        self._add_group(uid, -1, [((0.0, 0.0, 0.0), half, 0.0)], False, obj.category)
        container = item_iid.get(obj.container_id)
        inst = self._new_instance(uid=uid, category=obj.category, kind="object", room_id=obj.room_id,
                                  source_id=obj.object_id, container=container, relation=obj.relation,
                                  center=tuple(obj.position), rest_pose=(tuple(obj.position), orn))
        if container is not None and obj.relation == "inside":
            host = self.instances[container]
            drawers = [p for p in host.parts if p.joint == "prismatic"]
            if drawers:
                drawers[min(max(obj.part, 0), len(drawers) - 1)].carried.append(inst.iid)

    def _luts(self) -> None:
        n = max([*self._uid_iid, *self._uid_sem, 0]) + 2
        self.uid_to_iid = np.full(n + 1, -1, dtype=np.int32)  # index uid + 1 (uid -1 -> slot 0)
        self.uid_to_sem = np.full(n + 1, -1, dtype=np.int32)
        for uid, iid in self._uid_iid.items():
            self.uid_to_iid[uid + 1] = iid
        for uid, sem in self._uid_sem.items():
            self.uid_to_sem[uid + 1] = sem

    # -- state --------------------------------------------------------------------------
    def lookup(self, body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body-uid image -> (instance id image, semantic index image), -1 where none."""
        idx = np.clip(body, -1, len(self.uid_to_iid) - 2) + 1
        return self.uid_to_iid[idx], self.uid_to_sem[idx]

    def set_joint(self, iid: int, values: list[float]) -> None:
        """Set every part of ``iid`` to its joint value, moving carried objects along."""
        pb, c = self.pb, self.client
        inst = self.instances[iid]
        for part, value in zip(inst.parts, values):
            pb.resetJointState(inst.uid, part.link, value, physicsClientId=c)
            if part.carried:
                nx, ny = inst.item.front_normal()
                for oid in part.carried:
                    obj = self.instances[oid]
                    (px, py, pz), orn = obj.rest_pose
                    pb.resetBasePositionAndOrientation(obj.uid, [px + nx * value, py + ny * value, pz], orn,
                                                       physicsClientId=c)
        inst.is_open = any(abs(v) > 1e-9 for v in values)
        self._version += 1

    def close_all(self) -> None:
        for iid, inst in self.instances.items():
            if inst.parts:
                self.set_joint(iid, [0.0] * len(inst.parts))

    def joint_values(self, iid: int) -> list[float]:
        inst = self.instances[iid]
        return [self.pb.getJointState(inst.uid, p.link, physicsClientId=self.client)[0] for p in inst.parts]

    def articulation_state(self) -> dict[int, tuple[float, ...]]:
        """iid -> joint values of every articulated instance that is not closed."""
        return {iid: tuple(self.joint_values(iid)) for iid, inst in self.instances.items() if inst.parts and inst.is_open}

    def boxes(self, skip_doors: bool = False) -> dict[str, np.ndarray]:
        """Every solid box in world coordinates, current state: ``centre`` (N, 3), ``half``
        (N, 3), ``yaw`` (N,), ``uid`` (N,), ``category`` (N,) object array. Cached until
        the next articulation change; callers must not modify the arrays."""
        key = (self._version, skip_doors)
        if key not in self._box_cache:
            self._box_cache = {k: v for k, v in self._box_cache.items() if k[0] == self._version}
            self._box_cache[key] = self._compute_boxes(skip_doors)
        return self._box_cache[key]

    def _compute_boxes(self, skip_doors: bool) -> dict[str, np.ndarray]:
        pb, c = self.pb, self.client
        cs, hs, ys, us, cats = [], [], [], [], []
        for g in self._groups:
            if skip_doors and g.category == "door":
                continue
            if g.world_frame:
                pos, yaw = np.zeros(3), 0.0
            elif g.link < 0:
                p, q = pb.getBasePositionAndOrientation(g.uid, physicsClientId=c)
                pos, yaw = np.asarray(p), _yaw_of(q)
            else:
                st = pb.getLinkState(g.uid, g.link, computeForwardKinematics=True, physicsClientId=c)
                pos, yaw = np.asarray(st[4]), _yaw_of(st[5])
            cy_, sy_ = math.cos(yaw), math.sin(yaw)
            rot = np.array([[cy_, -sy_, 0.0], [sy_, cy_, 0.0], [0.0, 0.0, 1.0]])
            cs.append(g.centres @ rot.T + pos)
            hs.append(g.half)
            ys.append(g.yaw + yaw)
            us.append(np.full(len(g.yaw), g.uid))
            cats.extend([g.category] * len(g.yaw))
        return {"centre": np.concatenate(cs), "half": np.concatenate(hs), "yaw": np.concatenate(ys),
                "uid": np.concatenate(us), "category": np.array(cats, dtype=object)}

    def body_uids(self) -> list[int]:
        return sorted({g.uid for g in self._groups})
