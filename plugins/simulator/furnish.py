"""Furniture placement inside one room.

Items go against walls, back to the wall and front into the room, largest first. A
candidate position is kept only if its footprint stays inside the room, overlaps no
other item, no door clear zone and no other item's approach zone, and if after placing
it the robot can still reach every item's front from the doors, and still pass between the
doors with every door and drawer of the room's furniture open (rasterised checks in
``layout_check``). Dining tables stand free in the room with chairs tucked at their long
sides. Among valid positions, ones snug against a corner or a neighbour are preferred so
kitchens form runs of units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from momallm_pipeline_plugins.simulator import layout_check as lc
from momallm_pipeline_plugins.simulator.layout import FurnitureItem, RoomBox
from momallm_pipeline_plugins.simulator.scene_spec import load_priors

#: Room types where only shallow items fit along the walls (circulation space).
NARROW_TYPES = ("corridor",)
FREE_STANDING = frozenset({"dining_table"})
#: At most this many of one category are sampled into a room from the priors.
MAX_PER_ROOM = {"chair": 6, "cabinet": 4, "kitchen_drawers": 2, "countertop": 2, "bookcase": 2, "floor_lamp": 2,
                "pot_plant": 2, "nightstand": 2, "dresser": 1, "bed": 1, "sofa": 1, "fridge": 1, "oven": 1,
                "dishwasher": 1, "stove": 1, "sink": 1, "car": 1, "toilet": 1, "bathtub": 1, "shower_stall": 1}
#: Yaw per wall so that the item's front (local -y) faces into the room.
WALL_YAW = {"south": math.pi, "north": 0.0, "west": math.pi / 2, "east": 3 * math.pi / 2}
GAP = 0.02  # gap between an item's back and the wall (m)
STEP = 0.05  # candidate spacing along a wall (m)


@dataclass
class Want:
    """One item to place: category, whether the spec demanded it, and where it came from."""

    category: str
    required: bool
    origin: str


class PlacementError(RuntimeError):
    """A required item could not be placed."""


def sample_inventory(room_type: str, rng: np.random.Generator) -> list[str]:
    """Draw a room's furniture from P(receptacle | room type) and mean counts."""
    pri = load_priors()
    table = pri["room_receptacle"].get(room_type, {})
    out: list[str] = []
    for rec, e in table.items():
        if rng.random() < e["p"]:
            n = 1 + int(rng.poisson(max(0.0, e["mean_count"] - 1.0)))
            out += [rec] * min(n, MAX_PER_ROOM.get(rec, 2))
    if room_type not in NARROW_TYPES and not any(pri["receptacles"][c]["kind"] == "receptacle" for c in out):
        best = next((c for c in table if pri["receptacles"][c]["kind"] == "receptacle"), None)
        if best is not None:
            out.append(best)
    return out


def item_size(category: str, room_type: str, rng: np.random.Generator) -> tuple[float, float, float]:
    """Footprint (width, depth, height) with a little variety in width."""
    w, d, h = load_priors()["receptacles"][category]["size"]
    if category == "bed" and room_type == "childs_room":
        w, d = 1.0, 2.0
    if category in ("countertop", "console_table", "sideboard", "bookcase", "shelving_unit", "desk", "sofa"):
        w = float(np.round(w * rng.uniform(0.8, 1.2) / STEP) * STEP)
    return (round(w, 3), round(d, 3), round(h, 3))


def _approach_depth(category: str, size: tuple[float, float, float]) -> float:
    """Floor depth kept free in front: the approach zone, or the swing of a door leaf
    or the throw of a drawer, whichever is larger."""
    info = load_priors()["receptacles"][category]
    if info["articulation"] == "revolute":
        return max(lc.REACH_DEPTH, size[0] / max(1, info["parts"]) + 0.05)
    if info["articulation"] == "prismatic":
        return max(lc.REACH_DEPTH, 0.8 * size[1] + 0.05)
    return lc.REACH_DEPTH


class RoomFurnisher:
    """Places items one at a time in a room, keeping doors clear and fronts reachable."""

    def __init__(self, room: RoomBox, doors: list, rng: np.random.Generator):
        self.room = room
        self.rng = rng
        self.rect = lc.room_rect(room)
        self.door_zones = [lc.door_zone(d, room) for d in doors]
        self.grid = lc.Grid(self.rect)
        self.grid.set(self.rect, True)
        self.seeds = [self.grid.cell(*lc.door_seed(d, room)) for d in doors]
        self.items: list[FurnitureItem] = []
        self.keepout: list[lc.Rect] = []  # approach zones of placed items (wall items)
        self.zones: list[list[lc.Rect]] = []  # approach zones per placed receptacle
        self.ring_of: dict[int, set[int]] = {}  # table item id -> its keepout indices

    # ------------------------------------------------------------------ candidates
    def _wall_candidates(self, size, depth_keep: float) -> list[tuple[float, float, float, float]]:
        """(cx, cy, yaw, snug score) along all four walls."""
        w, d, _ = size
        r = self.room
        out = []
        for wall, yaw in WALL_YAW.items():
            along_x = wall in ("south", "north")
            lo, hi = (r.xmin, r.xmax) if along_x else (r.ymin, r.ymax)
            if hi - lo < w:
                continue
            depth_room = r.depth if along_x else r.width
            if d + GAP + depth_keep > depth_room + 1e-6:
                continue
            ts = np.arange(lo + w / 2, hi - w / 2 + 1e-9, STEP)
            if wall == "south":
                cs = [(t, r.ymin + GAP + d / 2) for t in ts]
            elif wall == "north":
                cs = [(t, r.ymax - GAP - d / 2) for t in ts]
            elif wall == "west":
                cs = [(r.xmin + GAP + d / 2, t) for t in ts]
            else:
                cs = [(r.xmax - GAP - d / 2, t) for t in ts]
            out += [(cx, cy, yaw, 0.0) for cx, cy in cs]
        return out

    def _free_candidates(self, size, ring: float) -> list[tuple[float, float, float, float]]:
        w, d, _ = size
        r = self.room
        out = []
        for yaw in (0.0, math.pi / 2):
            ex, ey = (w, d) if yaw == 0.0 else (d, w)
            xs = np.arange(r.xmin + ex / 2 + ring, r.xmax - ex / 2 - ring + 1e-9, STEP)
            ys = np.arange(r.ymin + ey / 2 + ring, r.ymax - ey / 2 - ring + 1e-9, STEP)
            out += [(float(x), float(y), yaw, 0.0) for x in xs for y in ys]
        return out

    def _valid(self, item: FurnitureItem, zones: list[lc.Rect], free_standing: bool, ignore: set[int] = frozenset(),
               chair: bool = False) -> bool:
        fp = item.footprint()
        if not lc.inside(fp, self.rect):
            return False
        if any(lc.overlaps(fp, z) for z in self.door_zones):
            return False
        if any(lc.overlaps(fp, o.footprint()) for o in self.items):
            return False
        keep = [k for i, k in enumerate(self.keepout) if i not in ignore] if chair else self.keepout
        if any(lc.overlaps(fp, k) for k in keep):
            return False
        if not free_standing:
            for z in zones:
                if not lc.inside(z, self.rect) or any(lc.overlaps(z, o.footprint()) for o in self.items):
                    return False
        return True

    def _reach_ok(self, extra: FurnitureItem | None, extra_zones: list[lc.Rect] | None) -> bool:
        g = self.grid
        free = g.a.copy()
        for it in self.items + ([extra] if extra is not None else []):
            free[g.window(it.footprint())] = False
        radius = lc.ROBOT_RADIUS + lc.CLEARANCE + lc.GEN_MARGIN
        mask = lc.reachable_mask(free, g.res, self.seeds, radius=radius)
        if self.seeds and not mask.any():  # a door blocked, or doors cut off from each other
            return False
        if len(self.seeds) > 1:  # the doors stay connected with every front open (nothing gets closed again)
            opened = free.copy()
            for it in self.items + ([extra] if extra is not None else []):
                for r in lc.open_front_rects(it):
                    opened[g.window(r)] = False
            if not lc.reachable_mask(opened, g.res, self.seeds, radius=radius).any():
                return False
        all_zones = self.zones + ([extra_zones] if extra_zones else [])
        return all(any(lc.zone_hit(g, mask, z) for z in zs) for zs in all_zones)

    def _snug(self, item: FurnitureItem) -> float:
        """How many sides touch a wall or another item (prefers tidy runs)."""
        x0, y0, x1, y1 = item.footprint()
        r = self.room
        s = sum(abs(a - b) < 0.03 for a, b in ((x0, r.xmin), (x1, r.xmax), (y0, r.ymin), (y1, r.ymax)))
        for o in self.items:
            ox0, oy0, ox1, oy1 = o.footprint()
            if (abs(x0 - ox1) < 1e-6 or abs(x1 - ox0) < 1e-6) and oy0 < y1 and y0 < oy1:
                s += 1
            if (abs(y0 - oy1) < 1e-6 or abs(y1 - oy0) < 1e-6) and ox0 < x1 and x0 < ox1:
                s += 1
        return float(s)

    # ------------------------------------------------------------------ placing
    def place(self, category: str, item_id: int, size, max_tries: int = 12) -> FurnitureItem | None:
        info = load_priors()["receptacles"][category]
        free_standing = category in FREE_STANDING or not info["against_wall"]
        keep = _approach_depth(category, size)
        if free_standing:
            cands = self._free_candidates(size, lc.REACH_DEPTH)
        else:
            cands = self._wall_candidates(size, keep)
        if not cands:
            return None
        items, zone_list, snug = [], [], []
        for cx, cy, yaw, _ in cands:
            it = FurnitureItem(item_id=item_id, category=category, kind=info["kind"], room_id=self.room.room_id,
                               center=(round(float(cx), 4), round(float(cy), 4)), size=tuple(size), yaw=yaw,
                               articulation=info["articulation"], parts=int(info["parts"]),
                               interior=bool(info["interior"]))
            zs = lc.reach_zones(it, free_standing=free_standing, depth=keep if not free_standing else lc.REACH_DEPTH)
            if self._valid(it, zs, free_standing):
                items.append(it)
                zone_list.append((zs, lc.reach_zones(it, free_standing=free_standing)))
                snug.append(self._snug(it) if not free_standing else -self._centre_dist(it))
        if not items:
            return None
        snug_a = np.asarray(snug)
        order = self.rng.permutation(len(items))
        if self.rng.random() < 0.8:  # mostly snug placements, sometimes anywhere
            order = order[np.argsort(-snug_a[order], kind="stable")]
        for k in order[:max_tries]:
            it, (zs, reach) = items[k], zone_list[k]
            if self._reach_ok(it, reach if info["kind"] == "receptacle" else None):
                self._commit(it, zs, reach, free_standing, info["kind"] == "receptacle")
                return it
        return None

    def _centre_dist(self, it: FurnitureItem) -> float:
        cx, cy = self.room.center
        return math.hypot(it.center[0] - cx, it.center[1] - cy)

    def _commit(self, it: FurnitureItem, zones: list[lc.Rect], reach: list[lc.Rect], free_standing: bool,
                receptacle: bool) -> None:
        """Keep ``zones`` (swing/throw area) clear of later items; require ``reach``
        (where the robot stands) to stay reachable."""
        self.items.append(it)
        if free_standing:  # the ring around a table stays clear, except for its chairs
            self.ring_of[it.item_id] = set(range(len(self.keepout), len(self.keepout) + len(zones)))
        self.keepout += zones
        if receptacle:
            self.zones.append(reach)

    def place_chairs_at(self, table: FurnitureItem, n: int, first_id: int, size) -> list[FurnitureItem]:
        """Tuck up to ``n`` chairs along the long sides of a free-standing table."""
        w, d, _ = size
        tx0, ty0, tx1, ty1 = table.footprint()
        long_x = (tx1 - tx0) >= (ty1 - ty0)
        spots = []
        span = (tx1 - tx0) if long_x else (ty1 - ty0)
        k = max(1, int(span // 0.65))
        for side in (-1, 1):
            for j in range(k):
                t = (j + 0.5) / k
                if long_x:
                    cx = tx0 + t * (tx1 - tx0)
                    cy = (ty0 - 0.05 - d / 2) if side < 0 else (ty1 + 0.05 + d / 2)
                    yaw = math.pi if side < 0 else 0.0  # the seat's front faces the table
                else:
                    cy = ty0 + t * (ty1 - ty0)
                    cx = (tx0 - 0.05 - d / 2) if side < 0 else (tx1 + 0.05 + d / 2)
                    yaw = math.pi / 2 if side < 0 else 3 * math.pi / 2
                spots.append((cx, cy, yaw))
        self.rng.shuffle(spots)
        ring = self.ring_of.get(table.item_id, set())
        placed = []
        for cx, cy, yaw in spots:
            if len(placed) >= n:
                break
            it = FurnitureItem(item_id=first_id + len(placed), category="chair", kind="furniture",
                               room_id=self.room.room_id, center=(round(cx, 4), round(cy, 4)), size=tuple(size),
                               yaw=yaw, articulation=None, parts=0, interior=False)
            if self._valid(it, [], True, ignore=ring, chair=True) and self._reach_ok(it, None):
                self.items.append(it)
                placed.append(it)
        return placed


ATTEMPTS = 16  # fresh tries of a room when a required item did not fit


def furnish_room(room: RoomBox, doors: list, wants: list[Want], rng: np.random.Generator, first_id: int,
                 on_fail: str = "drop") -> tuple[list[FurnitureItem], list[Want]]:
    """Place ``wants`` in ``room``; returns the items and the wants that did not fit.
    Greedy placement can paint itself into a corner, so a room whose required items did
    not all fit is furnished again from scratch (up to ATTEMPTS times, same generator;
    a quarter of that when misfits are simply dropped).
    With ``on_fail == "error"`` a required item that still does not fit raises
    PlacementError."""
    best = None
    for _ in range(ATTEMPTS if on_fail == "error" else ATTEMPTS // 4):
        items, failed = _furnish_once(room, doors, wants, rng, first_id)
        missing = [w for w in failed if w.required]
        if best is None or (len(missing), len(failed)) < best[0]:
            best = ((len(missing), len(failed)), items, failed, missing)
        if not missing:
            break
    _, items, failed, missing = best
    if missing and on_fail == "error":
        w = load_priors()["receptacles"][missing[0].category]["size"]
        raise PlacementError(f"could not place {missing[0].category!r} ({w[0]:.2f} x {w[1]:.2f} m) in "
                             f"{room.room_type} room {room.room_id} ({room.width:.1f} x {room.depth:.1f} m) "
                             f"after {ATTEMPTS} attempts")
    return items, failed


def _furnish_once(room: RoomBox, doors: list, wants: list[Want], rng: np.random.Generator,
                  first_id: int) -> tuple[list[FurnitureItem], list[Want]]:
    pri = load_priors()["receptacles"]
    f = RoomFurnisher(room, doors, rng)
    chairs = sum(w.category == "chair" for w in wants)
    rest = [w for w in wants if w.category != "chair"]

    def area(w: Want) -> float:
        s = pri[w.category]["size"]
        return s[0] * s[1]

    rest.sort(key=lambda w: (w.category in FREE_STANDING, not w.required, -area(w)))
    if room.room_type in NARROW_TYPES:
        rest = [w for w in rest if pri[w.category]["size"][1] <= 0.45 or w.required]
    next_id = first_id
    failed: list[Want] = []
    tables: list[FurnitureItem] = []
    for w in rest:
        size = item_size(w.category, room.room_type, rng)
        it = f.place(w.category, next_id, size)
        if it is None:
            failed.append(w)
            continue
        next_id += 1
        if w.category in FREE_STANDING:
            tables.append(it)
    chair_size = tuple(pri["chair"]["size"])
    for table in tables:
        if chairs <= 0:
            break
        got = f.place_chairs_at(table, min(chairs, 6), next_id, chair_size)
        next_id += len(got)
        chairs -= len(got)
    chair_wants = [w for w in wants if w.category == "chair"]
    for k in range(chairs):
        it = f.place("chair", next_id, chair_size)
        if it is None:
            failed.append(chair_wants[len(chair_wants) - chairs + k])
            continue
        next_id += 1
    return f.items, failed
