"""Scene layout: the geometry a simulator backend builds bodies from.

A :class:`Layout` is pure data (no pybullet): rooms as axis-aligned rectangles, solid
wall pieces with door openings already cut out, hinged door slots, furniture and
receptacles, and small objects on or inside receptacles. ``build_layout`` (below) turns a
validated :class:`~momallm_pipeline_plugins.simulator.scene_spec.SceneSpec` into one.

Frames and units: world frame, metres, z up, floor at z = 0, yaw in radians CCW from +x.

Conventions the backend relies on (beyond LAYOUT_CONTRACT.md):

* Furniture local frame: origin at the footprint centre on the floor, local x along the
  width (``size[0]``), local y along the depth (``size[1]``), z up. The **front** (doors,
  drawer fronts, the side a robot approaches from) is the local **-y** face. World
  rotation is ``R(yaw)``, so the front normal in world is ``(sin yaw, -cos yaw)``; use
  :meth:`FurnitureItem.front_normal`. ``yaw`` is a multiple of pi/2.
* Closed containers (``interior=True``) are boxes with panels of thickness
  :data:`PANEL` on every side; the front panel(s) are the doors or drawer fronts.
  Revolute containers: one compartment, ``parts`` doors side by side across the width,
  hinged on the outer vertical edges. Prismatic containers: ``parts`` drawers stacked
  along z, each a compartment that slides out along the front normal.
  :meth:`FurnitureItem.compartments` gives each compartment's interior box in the local
  frame; objects "inside" lie within one (``PlacedObject.part`` says which).
* Objects "on" rest on the top surface: ``position[2] - size[2] / 2 == item height``.
  ``PlacedObject.size`` is the object's own (x, y, z) extent; ``PlacedObject.yaw`` turns
  it about z (it is the container's yaw, or that plus pi/2).
* Ids are unique across the whole layout: doors 1..D, then furniture, then objects.
  Room ids are the indices of the spec's rooms. ``Layout.seed`` records the seed
  passed to ``build_layout`` (default: the spec's ``seed``, else 0).
* Walls are centre-line segments that run t/2 past interior corners so corners close;
  door leaves are as tall as the walls (no lintel).

Optional fields added to the contract (compatible defaults): ``DoorSlot.height`` (2.4 m = wall height),
``DoorSlot.thickness`` (0.04 m, the leaf), ``PlacedObject.part`` (0: which compartment /
drawer an inside object is in), ``PlacedObject.yaw`` (0.0), ``Layout.spec_name`` ("").
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

#: Panel thickness (m) of closed containers: sides, back, top, bottom, doors, drawer fronts.
PANEL = 0.02
#: Wall thickness (m) and height (m) used by the generator.
WALL_THICKNESS = 0.10
WALL_HEIGHT = 2.4
#: Hinged room-door leaf height and thickness (m). The leaf fills the opening up to the
#: wall top, so walls need no lintel piece above doors (WallSegment has no base height).
DOOR_HEIGHT = 2.4
DOOR_THICKNESS = 0.04


@dataclass(frozen=True)
class RoomBox:
    """One room: axis-aligned interior rectangle (wall centre-lines excluded)."""

    room_id: int
    room_type: str
    xmin: float
    ymin: float
    xmax: float
    ymax: float

    def polygon(self) -> list[tuple[float, float]]:
        """Counter-clockwise corners, starting at (xmin, ymin)."""
        return [(self.xmin, self.ymin), (self.xmax, self.ymin), (self.xmax, self.ymax), (self.xmin, self.ymax)]

    @property
    def width(self) -> float:
        return self.xmax - self.xmin

    @property
    def depth(self) -> float:
        return self.ymax - self.ymin

    @property
    def area(self) -> float:
        return self.width * self.depth

    @property
    def center(self) -> tuple[float, float]:
        return ((self.xmin + self.xmax) / 2.0, (self.ymin + self.ymax) / 2.0)

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (self.xmin + margin <= x <= self.xmax - margin) and (self.ymin + margin <= y <= self.ymax - margin)


@dataclass(frozen=True)
class WallSegment:
    """A solid wall piece on a wall centre-line (openings already cut out)."""

    start: tuple[float, float]
    end: tuple[float, float]
    thickness: float
    height: float

    @property
    def length(self) -> float:
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])


@dataclass(frozen=True)
class DoorSlot:
    """A hinged door in a wall opening; starts closed (leaf in the opening's plane).

    ``wall_axis`` is "x" when the wall runs along x (door leaf spans x, swings in y).
    ``hinge`` is the end of the opening ("min" or "max" along ``wall_axis``) carrying the
    hinge; ``swing_into`` is the room the leaf swings into when opened.
    """

    door_id: int
    center: tuple[float, float]
    width: float
    wall_axis: str
    rooms: tuple[int, int]
    hinge: str
    swing_into: int
    height: float = DOOR_HEIGHT
    thickness: float = DOOR_THICKNESS

    def hinge_point(self) -> tuple[float, float]:
        """World (x, y) of the hinge axis (at the opening's end, on the wall centre-line)."""
        s = -1.0 if self.hinge == "min" else 1.0
        cx, cy = self.center
        if self.wall_axis == "x":
            return (cx + s * self.width / 2.0, cy)
        return (cx, cy + s * self.width / 2.0)


@dataclass(frozen=True)
class FurnitureItem:
    """A piece of furniture or a receptacle. Front = local -y face (see module doc)."""

    item_id: int
    category: str
    kind: str
    room_id: int
    center: tuple[float, float]
    size: tuple[float, float, float]
    yaw: float
    articulation: str | None
    parts: int
    interior: bool

    def front_normal(self) -> tuple[float, float]:
        """Unit world vector pointing out of the front face, into the room."""
        return (_clean(math.sin(self.yaw)), _clean(-math.cos(self.yaw)))

    def world_extent(self) -> tuple[float, float]:
        """Axis-aligned world footprint extents (x, y); yaw is a multiple of pi/2."""
        quarter = int(round(self.yaw / (math.pi / 2.0))) % 2
        return (self.size[1], self.size[0]) if quarter else (self.size[0], self.size[1])

    def footprint(self) -> tuple[float, float, float, float]:
        """World axis-aligned footprint (xmin, ymin, xmax, ymax)."""
        ex, ey = self.world_extent()
        return (self.center[0] - ex / 2.0, self.center[1] - ey / 2.0, self.center[0] + ex / 2.0, self.center[1] + ey / 2.0)

    def front_point(self, offset: float = 0.0) -> tuple[float, float]:
        """World (x, y) on the front face centre, pushed ``offset`` metres out of it."""
        nx, ny = self.front_normal()
        d = self.size[1] / 2.0 + offset
        return (self.center[0] + nx * d, self.center[1] + ny * d)

    def compartments(self) -> list[tuple[float, float, float, float, float, float]]:
        """Interior boxes (x0, y0, z0, x1, y1, z1) in the local frame, one per compartment.

        Empty for items without an interior. Revolute: one compartment behind all doors.
        Prismatic: ``parts`` drawers stacked bottom to top, separated by a panel each.
        """
        if not self.interior:
            return []
        w, d, h = self.size
        x0, x1 = -w / 2.0 + PANEL, w / 2.0 - PANEL
        y0, y1 = -d / 2.0 + PANEL, d / 2.0 - PANEL
        if self.articulation == "prismatic" and self.parts > 1:
            pitch = (h - PANEL) / self.parts
            return [(x0, y0, PANEL + i * pitch, x1, y1, PANEL + (i + 1) * pitch - PANEL) for i in range(self.parts)]
        return [(x0, y0, PANEL, x1, y1, h - PANEL)]

    def to_world(self, lx: float, ly: float) -> tuple[float, float]:
        """Local (x, y) to world (x, y)."""
        c, s = _clean(math.cos(self.yaw)), _clean(math.sin(self.yaw))
        return (self.center[0] + c * lx - s * ly, self.center[1] + s * lx + c * ly)

    def to_local(self, wx: float, wy: float) -> tuple[float, float]:
        """World (x, y) to local (x, y)."""
        c, s = _clean(math.cos(self.yaw)), _clean(math.sin(self.yaw))
        dx, dy = wx - self.center[0], wy - self.center[1]
        return (c * dx + s * dy, -s * dx + c * dy)


@dataclass(frozen=True)
class PlacedObject:
    """A small object on (top surface) or inside (a compartment of) a receptacle."""

    object_id: int
    category: str
    room_id: int
    container_id: int
    relation: str
    position: tuple[float, float, float]
    size: tuple[float, float, float]
    part: int = 0
    yaw: float = 0.0


@dataclass
class Layout:
    """A whole apartment. ``bounds`` = (xmin, ymin, xmax, ymax) including outer walls."""

    name: str
    seed: int
    rooms: list[RoomBox]
    walls: list[WallSegment]
    doors: list[DoorSlot]
    furniture: list[FurnitureItem]
    objects: list[PlacedObject]
    bounds: tuple[float, float, float, float]
    spec_name: str = ""

    def room(self, room_id: int) -> RoomBox:
        for r in self.rooms:
            if r.room_id == room_id:
                return r
        raise KeyError(f"no room {room_id} in layout {self.name!r}")

    def item(self, item_id: int) -> FurnitureItem:
        for f in self.furniture:
            if f.item_id == item_id:
                return f
        raise KeyError(f"no furniture item {item_id} in layout {self.name!r}")

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict (tuples become lists)."""
        return {
            "name": self.name,
            "seed": self.seed,
            "spec_name": self.spec_name,
            "bounds": list(self.bounds),
            "rooms": [asdict(r) for r in self.rooms],
            "walls": [_lists(asdict(w)) for w in self.walls],
            "doors": [_lists(asdict(d)) for d in self.doors],
            "furniture": [_lists(asdict(f)) for f in self.furniture],
            "objects": [_lists(asdict(o)) for o in self.objects],
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> "Layout":
        return cls(
            name=d["name"],
            seed=int(d["seed"]),
            spec_name=d.get("spec_name", ""),
            bounds=tuple(d["bounds"]),
            rooms=[RoomBox(**r) for r in d["rooms"]],
            walls=[WallSegment(start=tuple(w["start"]), end=tuple(w["end"]), thickness=w["thickness"], height=w["height"])
                   for w in d["walls"]],
            doors=[DoorSlot(**{**x, "center": tuple(x["center"]), "rooms": tuple(x["rooms"])}) for x in d["doors"]],
            furniture=[FurnitureItem(**{**x, "center": tuple(x["center"]), "size": tuple(x["size"])}) for x in d["furniture"]],
            objects=[PlacedObject(**{**x, "position": tuple(x["position"]), "size": tuple(x["size"])}) for x in d["objects"]],
        )


def _clean(v: float) -> float:
    """Snap sin/cos of multiples of pi/2 to exact 0/±1 so footprints stay exact."""
    r = round(v)
    return float(r) if abs(v - r) < 1e-9 else v


def _lists(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in d.items()}


def build_layout(spec, rng) -> Layout:
    """Generate a :class:`Layout` from a validated ``SceneSpec`` with ``rng``
    (``np.random.Generator``); deterministic given the generator's state. The generator
    lives in ``layout_gen`` so that importing these dataclasses stays cheap."""
    from momallm_pipeline_plugins.simulator.layout_gen import build_layout as _build

    return _build(spec, rng)
