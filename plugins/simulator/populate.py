"""Small objects on and inside receptacles, drawn from receptacle -> object priors.

For each receptacle the number of objects on its top and in each compartment is Poisson
with the receptacle's rate (scaled by the spec's ``object_density``); each category is
drawn from P(o | receptacle, relation) * (eps + P(o | room type)), restricted to objects
that fit. Objects are axis-aligned with their container (optionally turned 90 deg) and
never overlap one another on the same surface.
"""

from __future__ import annotations

import math

import numpy as np

from momallm_pipeline_plugins.simulator.layout import FurnitureItem, PlacedObject
from momallm_pipeline_plugins.simulator.scene_spec import ObjectRequest, load_priors

MARGIN = 0.02  # free edge around objects on a surface or in a compartment (m)
HEADROOM = 0.02  # min. gap between an inside object's top and the compartment ceiling (m)
MAX_ON = 6
MAX_INSIDE = 4


def surfaces(item: FurnitureItem) -> list[tuple[str, int, tuple[float, float, float, float], float, float]]:
    """(relation, part, local rect, floor z, free height) of every place objects can go."""
    out = []
    w, d, h = item.size
    info = load_priors()["receptacles"][item.category]
    if item.kind == "receptacle" and info["on_rate"] > 0:
        out.append(("on", 0, (-w / 2, -d / 2, w / 2, d / 2), h, 0.6))
    for k, (x0, y0, z0, x1, y1, z1) in enumerate(item.compartments()):
        out.append(("inside", k, (x0, y0, x1, y1), z0, z1 - z0))
    return out


def _fits(osize, rect, height) -> list[bool]:
    """Which of the two in-plane orientations (0, 90 deg) fit the rect and height."""
    rw, rd = rect[2] - rect[0] - 2 * MARGIN, rect[3] - rect[1] - 2 * MARGIN
    if osize[2] > height - HEADROOM:
        return [False, False]
    return [osize[0] <= rw and osize[1] <= rd, osize[1] <= rw and osize[0] <= rd]


class ObjectPlacementError(RuntimeError):
    """A requested object could not be placed."""


class SurfacePacker:
    """Non-overlapping rectangles on one surface, by rejection sampling."""

    def __init__(self, rect):
        self.rect = rect
        self.taken: list[tuple[float, float, float, float]] = []

    def put(self, ex: float, ey: float, rng: np.random.Generator, tries: int = 30):
        x0, y0, x1, y1 = self.rect
        lo_x, hi_x = x0 + MARGIN + ex / 2, x1 - MARGIN - ex / 2
        lo_y, hi_y = y0 + MARGIN + ey / 2, y1 - MARGIN - ey / 2
        if lo_x > hi_x or lo_y > hi_y:
            return None
        for _ in range(tries):
            cx, cy = rng.uniform(lo_x, hi_x), rng.uniform(lo_y, hi_y)
            r = (cx - ex / 2 - 0.01, cy - ey / 2 - 0.01, cx + ex / 2 + 0.01, cy + ey / 2 + 0.01)
            if all(r[0] >= t[2] or t[0] >= r[2] or r[1] >= t[3] or t[1] >= r[3] for t in self.taken):
                self.taken.append(r)
                return cx, cy
        return None


class Populator:
    """Fills receptacles of a layout; keeps one packer per surface so requested and
    sampled objects share space."""

    def __init__(self, furniture: list[FurnitureItem], room_types: dict[int, str], rng: np.random.Generator,
                 density: float = 1.0):
        self.pri = load_priors()
        self.items = [f for f in furniture if f.kind == "receptacle"]
        self.room_types = room_types
        self.rng = rng
        self.density = density
        self.packers: dict[tuple[int, str, int], SurfacePacker] = {}
        self.objects: list[PlacedObject] = []

    def _packer(self, item: FurnitureItem, rel: str, part: int, rect) -> SurfacePacker:
        key = (item.item_id, rel, part)
        if key not in self.packers:
            self.packers[key] = SurfacePacker(rect)
        return self.packers[key]

    def _put(self, item, cat, rel, part, rect, z0, height, oid) -> PlacedObject | None:
        osize = self.pri["objects"][cat]["size"]
        ok = _fits(osize, rect, height)
        if not any(ok):
            return None
        turn = bool(ok[1] and (not ok[0] or self.rng.random() < 0.5))
        ex, ey = (osize[1], osize[0]) if turn else (osize[0], osize[1])
        spot = self._packer(item, rel, part, rect).put(ex, ey, self.rng)
        if spot is None:
            return None
        wx, wy = item.to_world(*spot)
        yaw = (item.yaw + (math.pi / 2 if turn else 0.0)) % (2 * math.pi)
        z = z0 + 0.001 + osize[2] / 2
        return PlacedObject(object_id=oid, category=cat, room_id=item.room_id, container_id=item.item_id,
                            relation=rel, position=(round(wx, 4), round(wy, 4), round(z, 4)),
                            size=tuple(float(v) for v in osize), part=part, yaw=round(yaw, 6))

    def request(self, room_id: int, req: ObjectRequest, first_id: int) -> list[PlacedObject]:
        """Place a spec's requested objects in receptacles of the named category."""
        hosts = [f for f in self.items if f.room_id == room_id and f.category == req.receptacle]
        out: list[PlacedObject] = []
        for _ in range(req.count):
            placed = None
            for host in self.rng.permutation(len(hosts)) if hosts else []:
                item = hosts[int(host)]
                sfs = [s for s in surfaces(item) if s[0] == req.relation]
                for k in self.rng.permutation(len(sfs)) if sfs else []:
                    rel, part, rect, z0, hgt = sfs[int(k)]
                    placed = self._put(item, req.category, rel, part, rect, z0, hgt, first_id + len(out))
                    if placed is not None:
                        break
                if placed is not None:
                    break
            if placed is None:
                where = "in" if req.relation == "inside" else "on"
                why = "no such receptacle in the room" if not hosts else "no space left"
                raise ObjectPlacementError(f"cannot put {req.category!r} {where} a {req.receptacle!r}: {why}")
            out.append(placed)
        self.objects += out
        return out

    def sample(self, first_id: int) -> list[PlacedObject]:
        eps = self.pri["room_object_eps"]
        out: list[PlacedObject] = []
        for item in self.items:
            table = self.pri["receptacle_object"].get(item.category, {})
            room_aff = self.pri["room_object"].get(self.room_types[item.room_id], {})
            info = self.pri["receptacles"][item.category]
            for rel, part, rect, z0, hgt in surfaces(item):
                probs = table.get(rel)
                if not probs:
                    continue
                rate = (info["on_rate"] if rel == "on" else info["inside_rate"]) * self.density
                n = min(int(self.rng.poisson(rate)), MAX_ON if rel == "on" else MAX_INSIDE)
                if n == 0:
                    continue
                cats = [c for c in probs if any(_fits(self.pri["objects"][c]["size"], rect, hgt))]
                if not cats:
                    continue
                w = np.array([probs[c] * ((eps + room_aff.get(c, 0.0)) if room_aff else 1.0) for c in cats])
                w = w / w.sum()
                for _ in range(n):
                    cat = cats[int(self.rng.choice(len(cats), p=w))]
                    o = self._put(item, cat, rel, part, rect, z0, hgt, first_id + len(out))
                    if o is not None:
                        out.append(o)
        self.objects += out
        return out
