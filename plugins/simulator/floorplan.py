"""Floor plans: rooms as axis-aligned rectangles around a circulation spine, plus doors.

The plan is a "spine" (the first corridor, or a hub room such as the living room when
the spec has no corridor) with rooms in a row above and below it, one room at each end,
and small rooms (closets, pantries, en-suite bathrooms, extra storage) set behind the row
room they open into. A second corridor becomes a cross corridor at the right end with a
column of rooms beyond it. Every room gets a door to the room it was attached to, so the
door graph is a spanning tree by construction; spec adjacency and a few natural pairs
(kitchen-dining, ...) add doors where two rooms share a wall. Interiors of neighbouring
rooms are exactly one wall thickness apart so shared walls coincide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momallm_pipeline_plugins.simulator.layout import WALL_THICKNESS, RoomBox
from momallm_pipeline_plugins.simulator.scene_spec import CORRIDOR_TYPES, SceneSpec, SceneSpecError, load_priors

#: Rooms that are set behind a parent row room, with the parent types they prefer.
BACK_PARENTS = {
    "closet": ("bedroom", "childs_room", "private_office", "entryway"),
    "pantry_room": ("kitchen", "dining_room"),
    "bathroom": ("bedroom", "childs_room"),
    "storage_room": ("garage", "kitchen", "utility_room", "playroom", "exercise_room", "private_office", "bedroom"),
    "utility_room": ("kitchen", "garage", "bathroom"),
    "staircase": ("entryway", "living_room"),
}
#: Hub preference when the spec has no corridor.
HUB_TYPES = ("living_room", "entryway", "dining_room", "television_room", "kitchen")
#: Room-type pairs that get a connecting door when they end up sharing a wall.
OPEN_PAIRS = {frozenset(p) for p in [("kitchen", "dining_room"), ("dining_room", "living_room"),
                                      ("kitchen", "pantry_room"), ("living_room", "television_room")]}
DOOR_MARGIN = 0.15  # min. distance (m) between a door opening and a wall corner
MIN_BACK_WIDTH = 1.8  # a back room narrower than this is not worth a door (m)


@dataclass(frozen=True)
class DoorPlan:
    """A door in the wall shared by rooms ``a`` and ``b``: the wall runs along ``axis``
    at ``coord`` (y for "x" walls, x for "y" walls); ``center`` is along the wall."""

    a: int
    b: int
    axis: str
    coord: float
    center: float
    width: float


@dataclass
class Plan:
    rooms: list[RoomBox]
    doors: list[DoorPlan]
    spine: int


def _snap(v: float) -> float:
    return float(np.round(v / 0.05) * 0.05)


def room_sizes(spec: SceneSpec, rng: np.random.Generator, corridor_width: float) -> list[tuple[float, float]]:
    """(x, y) interior size per room; sampled sizes shrink toward the low end of each
    type's range as the room count grows, so 12+ room houses stay plausible in area."""
    types = load_priors()["room_types"]
    n = len(spec.rooms)
    hi_frac = 1.0 if n <= 6 else max(0.45, 1.0 - 0.07 * (n - 6))
    out = []
    for r in spec.rooms:
        if r.room_type in CORRIDOR_TYPES:
            w = min(r.size) if r.size else corridor_width
            out.append((w, w))
            continue
        if r.size is not None:
            out.append(r.size)
            continue
        lo, hi = types[r.room_type]["side"]
        top = lo + (hi - lo) * hi_frac
        w, d = _snap(rng.uniform(lo, top)), _snap(rng.uniform(lo, top))
        need = _floor_need(r.furniture or ())
        if w * d < need:  # a listed inventory needs room: grow both sides (at most 30 % past the range)
            k = min(math.sqrt(need / (w * d)), 1.3 * hi / max(w, d))
            w, d = _snap(w * k), _snap(d * k)
        out.append((w, d))
    return out


def _floor_need(furniture) -> float:
    """Rough floor area (m^2) a listed inventory needs: footprints with their front
    zones, doubled for circulation, plus door zones."""
    rec = load_priors()["receptacles"]
    a = sum(rec[c]["size"][0] * (rec[c]["size"][1] + 0.6) for c in furniture)
    return 2.0 * a + 2.0 if furniture else 0.0


def plan_floor(spec: SceneSpec, rng: np.random.Generator, t: float = WALL_THICKNESS) -> Plan:
    n = len(spec.rooms)
    types = [r.room_type for r in spec.rooms]
    cw = spec.corridor_width if spec.corridor_width is not None else _snap(rng.uniform(1.2, 1.5))
    sizes = room_sizes(spec, rng, cw)
    corridors = [i for i in range(n) if types[i] in CORRIDOR_TYPES]
    if corridors:
        spine = corridors[0]
        spine2 = corridors[1] if len(corridors) > 1 else None
    else:
        spine2 = None
        hubs = [i for t_ in HUB_TYPES for i in range(n) if types[i] == t_]
        spine = hubs[0] if hubs else max(range(n), key=lambda i: sizes[i][0] * sizes[i][1])
    # extra corridors beyond two become short hall rooms in the rows
    for i in corridors[2:]:
        sizes[i] = (cw, _snap(rng.uniform(2.5, 3.5)))
    spine_set = {spine} | ({spine2} if spine2 is not None else set())
    adj = set(spec.adjacency)
    must_touch_spine = {b if a in spine_set else a for a, b in adj if (a in spine_set) != (b in spine_set)}

    others = [i for i in range(n) if i not in spine_set]
    order = list(rng.permutation(others))
    max_front = (10 if corridors else 6) + (1 if spine2 is None else 4) + 1

    # --- back rooms: small rooms set behind a parent row room -----------------------
    back_of: dict[int, int] = {}
    # spec adjacency between two non-spine rooms: the smaller goes behind the larger
    for a, b in sorted(adj):
        if a in spine_set or b in spine_set:
            continue
        small, big = sorted((a, b), key=lambda i: sizes[i][0] * sizes[i][1])
        if small in must_touch_spine or small in back_of or big in back_of:
            continue
        back_of[small] = big
    for i in order:
        if i in back_of or i in must_touch_spine or i in back_of.values():
            continue
        prefs = BACK_PARENTS.get(types[i])
        if not prefs:
            continue
        wants = types[i] in ("closet", "pantry_room") or (
            types[i] == "bathroom" and sum(types[j] == "bathroom" and j not in back_of for j in others) > 1)
        if not wants and len(others) - len(back_of) <= max_front:
            continue
        for pt in prefs:
            parents = [j for j in order if types[j] == pt and j not in back_of and j != i]
            if parents:
                back_of[i] = parents[0]
                break
    # still too many front rooms: attach the smallest to any row room
    front = [i for i in order if i not in back_of]
    while len(front) > max_front:
        i = min((j for j in front if j not in must_touch_spine and j not in back_of.values()),
                key=lambda j: sizes[j][0] * sizes[j][1], default=None)
        if i is None:
            break
        parent = next((j for j in front if j != i and j not in back_of), None)
        if parent is None:
            break
        back_of[i] = parent
        front.remove(i)

    # --- slots: ends, cross-corridor column, two rows --------------------------------
    front = [i for i in order if i not in back_of]
    parents_needed = set(back_of.values())
    left_end = right_end = None
    column: list[int] = []
    cand_end = [i for i in front if i not in parents_needed]
    if len(front) >= 4 and cand_end:
        left_end = cand_end[0]
        front.remove(left_end)
        cand_end = cand_end[1:]
    if spine2 is not None:
        k = max(1, len(front) // 3)
        column = [i for i in front if i not in parents_needed][:k]
        front = [i for i in front if i not in column]
    elif len(front) >= 5 and cand_end:
        right_end = cand_end[0]
        front.remove(right_end)
    # rows: keep spec-adjacent pairs consecutive, balance the row lengths
    chains = _chains(front, adj)
    rows: list[list[int]] = [[], []]
    lens = [0.0, 0.0]
    for ch in sorted(chains, key=lambda c: -sum(_row_width(i, sizes, back_of) for i in c)):
        k = int(np.argmin(lens))
        rows[k].extend(ch)
        lens[k] += sum(_row_width(i, sizes, back_of) for i in ch) + t * len(ch)

    # --- coordinates ------------------------------------------------------------------
    S = cw if spine in corridors else sizes[spine][1]
    widths = {i: _row_width(i, sizes, back_of) for i in front}
    row_len = [sum(widths[i] for i in r) + t * max(0, len(r) - 1) for r in rows]
    L = max(row_len + [3.0 if spine in corridors else sizes[spine][0]])
    boxes: dict[int, tuple[float, float, float, float]] = {spine: (0.0, 0.0, L, S)}
    for side, row in ((1, rows[0]), (-1, rows[1])):
        x = 0.0
        for i in row:
            w, d = widths[i], sizes[i][1]
            boxes[i] = (x, S + t, x + w, S + t + d) if side > 0 else (x, -t - d, x + w, -t)
            x += w + t
    if left_end is not None:
        w, d = sizes[left_end]
        d = max(d, min(S, 6.0))
        y0 = S / 2 - d / 2
        boxes[left_end] = (-t - w, y0, -t, y0 + d)
    if right_end is not None:
        w, d = sizes[right_end]
        d = max(d, min(S, 6.0))
        y0 = S / 2 - d / 2
        boxes[right_end] = (L + t, y0, L + t + w, y0 + d)
    if spine2 is not None:
        ys = [boxes[i][1] for i in rows[1]] + [0.0]
        ye = [boxes[i][3] for i in rows[0]] + [S]
        y_lo, y_hi = min(ys), max(ye)
        col_len = sum(sizes[i][1] for i in column) + t * max(0, len(column) - 1)
        if col_len > y_hi - y_lo:
            extra = col_len - (y_hi - y_lo)
            y_lo, y_hi = y_lo - extra / 2, y_hi + extra / 2
        boxes[spine2] = (L + t, y_lo, L + t + cw, y_hi)
        y = y_lo + ((y_hi - y_lo) - col_len) / 2
        x0 = L + 2 * t + cw
        for i in column:
            w, d = sizes[i]
            boxes[i] = (x0, y, x0 + w, y + d)
            y += d + t
    # back rooms behind their parents
    for parent in sorted(set(back_of.values())):
        kids = [i for i in order if back_of.get(i) == parent]
        px0, py0, px1, py1 = boxes[parent]
        top = py0 >= S  # parent in the top row (or a back room chain upwards)
        x = px0
        for i in kids:
            w = min(sizes[i][0], px1 - x)
            d = sizes[i][1]
            boxes[i] = (x, py1 + t, x + w, py1 + t + d) if top else (x, py0 - t - d, x + w, py0 - t)
            x += w + t

    rooms = [RoomBox(i, types[i], *[round(v, 4) for v in boxes[i]]) for i in range(n)]
    _check_disjoint(rooms, spec)

    # --- doors: tree edges first, then adjacency and natural pairs ------------------------
    tree: list[tuple[int, int]] = []
    for side_row in rows:
        tree += [(spine, i) for i in side_row]
    tree += [(spine, i) for i in (left_end, right_end) if i is not None]
    if spine2 is not None:
        tree.append((spine, spine2))
        tree += [(spine2, i) for i in column]
    tree += [(p, i) for i, p in back_of.items()]
    extra = [p for p in adj if tuple(sorted(p)) not in {tuple(sorted(e)) for e in tree}]
    doors: list[DoorPlan] = []
    used: set[frozenset] = set()
    # Tree doors first, then the spec's extra adjacencies (the rng draws keep this order).
    for (a, b), requested in [(e, False) for e in tree] + [(e, True) for e in extra]:
        door = _door(rooms[a], rooms[b], spec.door_width, rng, t)
        if door is None:
            ra, rb = spec.rooms[a].name, spec.rooms[b].name
            raise SceneSpecError(
                f"adjacency: rooms {ra!r} and {rb!r} could not be placed wall to wall in {spec.source!r}"
                if requested else
                f"rooms: no wall wide enough for a door between {ra!r} and {rb!r} in {spec.source!r}")
        doors.append(door)
        used.add(frozenset((a, b)))
    for a in range(n):
        for b in range(a + 1, n):
            if frozenset((a, b)) in used or frozenset((types[a], types[b])) not in OPEN_PAIRS:
                continue
            door = _door(rooms[a], rooms[b], spec.door_width, rng, t)
            if door is not None and rng.random() < 0.8:
                doors.append(door)
                used.add(frozenset((a, b)))
    return Plan(rooms=rooms, doors=doors, spine=spine)


def _row_width(i: int, sizes, back_of) -> float:
    """A row room is at least as wide as the back rooms set behind it."""
    kids = [sizes[k][0] for k, p in back_of.items() if p == i]
    need = sum(max(MIN_BACK_WIDTH, w) for w in kids) + WALL_THICKNESS * max(0, len(kids) - 1)
    return max(sizes[i][0], need)


def _chains(front: list[int], adj: set[tuple[int, int]]) -> list[list[int]]:
    """Group rooms into runs that keep requested neighbours consecutive (paths only)."""
    nbr: dict[int, list[int]] = {i: [] for i in front}
    for a, b in sorted(adj):
        if a in nbr and b in nbr and len(nbr[a]) < 2 and len(nbr[b]) < 2:
            nbr[a].append(b)
            nbr[b].append(a)
    seen: set[int] = set()
    chains = []
    for i in front:
        if i in seen or len(nbr[i]) == 2:
            continue
        ch, prev, cur = [], None, i
        while cur is not None and cur not in seen:
            ch.append(cur)
            seen.add(cur)
            nxt = [j for j in nbr[cur] if j != prev and j not in seen]
            prev, cur = cur, (nxt[0] if nxt else None)
        chains.append(ch)
    for i in front:  # cycles: cut anywhere
        if i not in seen:
            seen.add(i)
            chains.append([i])
    return chains


def shared_wall(a: RoomBox, b: RoomBox, t: float = WALL_THICKNESS):
    """(axis, coord, lo, hi) of the wall two rooms share, or None."""
    eps = 1e-6
    if abs(b.xmin - a.xmax - t) < eps or abs(a.xmin - b.xmax - t) < eps:
        coord = a.xmax + t / 2 if abs(b.xmin - a.xmax - t) < eps else a.xmin - t / 2
        lo, hi = max(a.ymin, b.ymin), min(a.ymax, b.ymax)
        return ("y", coord, lo, hi) if hi > lo else None
    if abs(b.ymin - a.ymax - t) < eps or abs(a.ymin - b.ymax - t) < eps:
        coord = a.ymax + t / 2 if abs(b.ymin - a.ymax - t) < eps else a.ymin - t / 2
        lo, hi = max(a.xmin, b.xmin), min(a.xmax, b.xmax)
        return ("x", coord, lo, hi) if hi > lo else None
    return None


def _door(a: RoomBox, b: RoomBox, width: float, rng: np.random.Generator, t: float) -> DoorPlan | None:
    wall = shared_wall(a, b, t)
    if wall is None:
        return None
    axis, coord, lo, hi = wall
    free = hi - lo - width
    if free < 2 * DOOR_MARGIN - 1e-9:
        return None
    m = min(0.3, free / 2)
    c_lo, c_hi = lo + width / 2 + m, hi - width / 2 - m
    if free <= 2 * m:
        c = (lo + hi) / 2
    elif rng.random() < 0.75:  # doors mostly sit near a corner, leaving long walls for furniture
        jitter = rng.uniform(0.0, min(0.4, c_hi - c_lo))
        c = c_lo + jitter if rng.random() < 0.5 else c_hi - jitter
    else:
        c = rng.uniform(c_lo, c_hi)
    c = float(np.clip(_snap(c), lo + width / 2 + DOOR_MARGIN, hi - width / 2 - DOOR_MARGIN))
    return DoorPlan(a=a.room_id, b=b.room_id, axis=axis, coord=round(coord, 4), center=round(c, 4), width=width)


def _check_disjoint(rooms: list[RoomBox], spec: SceneSpec) -> None:
    for i, a in enumerate(rooms):
        for b in rooms[i + 1:]:
            if a.xmin < b.xmax - 1e-6 and b.xmin < a.xmax - 1e-6 and a.ymin < b.ymax - 1e-6 and b.ymin < a.ymax - 1e-6:
                raise AssertionError(f"floor plan overlap between rooms {a.room_id} and {b.room_id} of {spec.name!r}")
