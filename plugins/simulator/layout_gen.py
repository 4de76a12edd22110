"""``build_layout``: scene spec -> floor plan -> walls and doors -> furniture -> objects.

Each stage draws from the one generator it is given, in a fixed order, so the same spec
and generator state give the same layout. Ids are unique across the layout: doors
first, then furniture, then objects.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from momallm_pipeline_plugins.simulator.floorplan import plan_floor
from momallm_pipeline_plugins.simulator.furnish import PlacementError, Want, furnish_room, sample_inventory
from momallm_pipeline_plugins.simulator.layout import (DOOR_HEIGHT, DOOR_THICKNESS, WALL_HEIGHT, WALL_THICKNESS,
                                                       DoorSlot, Layout, RoomBox, WallSegment)
from momallm_pipeline_plugins.simulator.populate import ObjectPlacementError, Populator
from momallm_pipeline_plugins.simulator.scene_spec import SceneSpec, SceneSpecError


def build_layout(spec: SceneSpec, rng: np.random.Generator, seed: int | None = None) -> Layout:
    """Generate the apartment ``spec`` describes. ``seed`` is only recorded in
    ``Layout.seed`` (default: ``spec.seed`` or 0); all randomness comes from ``rng``."""
    t = WALL_THICKNESS
    plan = plan_floor(spec, rng, t)
    rooms = plan.rooms
    doors: list[DoorSlot] = []
    for k, dp in enumerate(plan.doors):
        ra, rb = rooms[dp.a], rooms[dp.b]
        center = (dp.center, dp.coord) if dp.axis == "x" else (dp.coord, dp.center)
        into = _swing_room(ra, rb, plan.spine)
        doors.append(DoorSlot(door_id=k + 1, center=(round(center[0], 4), round(center[1], 4)), width=dp.width,
                              wall_axis=dp.axis, rooms=(dp.a, dp.b), hinge=str(rng.choice(["min", "max"])),
                              swing_into=into, height=DOOR_HEIGHT, thickness=DOOR_THICKNESS))
    walls = build_walls(rooms, doors, t)

    by_room: dict[int, list[DoorSlot]] = defaultdict(list)
    for d in doors:
        for rid in d.rooms:
            by_room[rid].append(d)
    furniture = []
    next_id = len(doors) + 1
    for i, rs in enumerate(spec.rooms):
        wants: list[Want] = []
        if rs.furniture is not None:
            wants += [Want(c, True, "spec") for c in rs.furniture]
        if rs.furniture is None or rs.fill == "priors":
            wants += [Want(c, False, "priors") for c in sample_inventory(rs.room_type, rng)]
        # requested objects need their receptacle: add one if the inventory lacks it
        for req in rs.objects:
            if not any(w.category == req.receptacle for w in wants):
                wants.append(Want(req.receptacle, True, "objects"))
        try:
            items, _ = furnish_room(rooms[i], by_room[i], wants, rng, next_id,
                                    on_fail="error" if spec.on_overflow == "error" else "drop")
        except PlacementError as exc:
            raise SceneSpecError(f"rooms[{i}].furniture: {exc} in {spec.source!r}") from None
        furniture += items
        next_id += len(items)

    pop = Populator(furniture, {r.room_id: r.room_type for r in rooms}, rng, density=spec.object_density)
    objects = []
    for i, rs in enumerate(spec.rooms):
        for j, req in enumerate(rs.objects):
            try:
                objects += pop.request(i, req, next_id + len(objects))
            except ObjectPlacementError as exc:
                raise SceneSpecError(f"rooms[{i}].objects[{j}]: {exc} in {spec.source!r}") from None
    objects += pop.sample(next_id + len(objects))

    xs = [v for r in rooms for v in (r.xmin, r.xmax)]
    ys = [v for r in rooms for v in (r.ymin, r.ymax)]
    bounds = (round(min(xs) - t, 4), round(min(ys) - t, 4), round(max(xs) + t, 4), round(max(ys) + t, 4))
    rec_seed = seed if seed is not None else (spec.seed if spec.seed is not None else 0)
    return Layout(name=spec.name, seed=int(rec_seed), rooms=rooms, walls=walls, doors=doors, furniture=furniture,
                  objects=objects, bounds=bounds, spec_name=spec.name)


def _swing_room(a: RoomBox, b: RoomBox, spine: int) -> int:
    """Doors swing into rooms, not into the corridor; between rooms, into the larger."""
    if a.room_id == spine or a.room_type == "corridor":
        return b.room_id
    if b.room_id == spine or b.room_type == "corridor":
        return a.room_id
    return a.room_id if a.area >= b.area else b.room_id


def build_walls(rooms: list[RoomBox], doors: list[DoorSlot], t: float = WALL_THICKNESS,
                height: float = WALL_HEIGHT) -> list[WallSegment]:
    """Wall centre-lines around every room (shared walls merged), door openings cut out.
    Segments run t/2 past each interior corner so corners close."""
    h_lines: dict[float, list[list[float]]] = defaultdict(list)  # y -> [x0, x1] intervals
    v_lines: dict[float, list[list[float]]] = defaultdict(list)  # x -> [y0, y1]
    for r in rooms:
        for y in (r.ymin - t / 2, r.ymax + t / 2):
            h_lines[round(y, 4)].append([r.xmin - t / 2, r.xmax + t / 2])
        for x in (r.xmin - t / 2, r.xmax + t / 2):
            v_lines[round(x, 4)].append([r.ymin - t / 2, r.ymax + t / 2])
    cuts_h: dict[float, list[tuple[float, float]]] = defaultdict(list)
    cuts_v: dict[float, list[tuple[float, float]]] = defaultdict(list)
    for d in doors:
        cx, cy = d.center
        if d.wall_axis == "x":
            cuts_h[round(cy, 4)].append((cx - d.width / 2, cx + d.width / 2))
        else:
            cuts_v[round(cx, 4)].append((cy - d.width / 2, cy + d.width / 2))
    walls: list[WallSegment] = []
    for y in sorted(h_lines):
        for a, b in _subtract(_merge(h_lines[y]), cuts_h.get(y, [])):
            walls.append(WallSegment(start=(round(a, 4), y), end=(round(b, 4), y), thickness=t, height=height))
    for x in sorted(v_lines):
        for a, b in _subtract(_merge(v_lines[x]), cuts_v.get(x, [])):
            walls.append(WallSegment(start=(x, round(a, 4)), end=(x, round(b, 4)), thickness=t, height=height))
    return walls


def _merge(iv: list[list[float]]) -> list[tuple[float, float]]:
    iv = sorted(iv)
    out: list[list[float]] = []
    for a, b in iv:
        if out and a <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], b)
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def _subtract(iv: list[tuple[float, float]], cuts: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out = []
    for a, b in iv:
        pieces = [(a, b)]
        for c0, c1 in sorted(cuts):
            nxt = []
            for p0, p1 in pieces:
                if c1 <= p0 or c0 >= p1:
                    nxt.append((p0, p1))
                    continue
                if c0 > p0:
                    nxt.append((p0, c0))
                if c1 < p1:
                    nxt.append((c1, p1))
            pieces = nxt
        out += [(p0, p1) for p0, p1 in pieces if p1 - p0 > 1e-3]
    return out

