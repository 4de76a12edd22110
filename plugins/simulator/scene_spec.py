"""Scene specification: what an apartment must contain, validated before generation.

A spec names rooms (type, optional size, optional furniture inventory and objects) and
optional door adjacency; ``layout_gen.build_layout`` turns it into geometry. The file
format (YAML or JSON) is documented in ``SCENE_SPEC.md``. Every validation failure raises
:class:`SceneSpecError` with the field path and the file, e.g.
``rooms[2].size: expected two positive numbers, got [3, -1] in 'my.yaml'``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from momallm_pipeline.errors import UserError

#: Room types whose rooms are circulation space: they host doors to other rooms.
CORRIDOR_TYPES = ("corridor",)

_TOP_KEYS = {"name", "seed", "rooms", "adjacency", "door_width", "corridor_width", "object_density",
             "on_overflow", "description"}
_ROOM_KEYS = {"name", "type", "size", "furniture", "fill", "objects"}
_OBJ_KEYS = {"category", "on", "in", "count"}


class SceneSpecError(UserError):
    """A malformed scene specification; the message names the field and the file."""


@lru_cache(maxsize=1)
def load_priors() -> dict[str, Any]:
    """The committed priors (data/priors.json): vocabulary and probabilities."""
    text = resources.files("momallm_pipeline_plugins.simulator").joinpath("data/priors.json").read_text()
    return json.loads(text)


@dataclass(frozen=True)
class ObjectRequest:
    """``count`` objects of ``category`` that must be placed ``relation`` ("on" or
    "inside") a receptacle of category ``receptacle`` in the same room."""

    category: str
    receptacle: str
    relation: str
    count: int = 1


@dataclass(frozen=True)
class RoomSpec:
    """One room. ``size`` is the interior (x, y) extent in metres, or None to sample it
    from the room type's range. ``furniture`` lists receptacle/furniture categories (one
    entry per item) or is None to sample from the priors; ``fill`` = "priors" adds
    prior-sampled items to a given list."""

    name: str
    room_type: str
    size: tuple[float, float] | None = None
    furniture: tuple[str, ...] | None = None
    fill: str = "exact"
    objects: tuple[ObjectRequest, ...] = ()


@dataclass(frozen=True)
class SceneSpec:
    """A validated apartment specification. ``adjacency`` holds index pairs into
    ``rooms`` that must share a door. ``on_overflow`` says what happens to listed
    furniture that does not fit: "error" (raise) or "drop"."""

    name: str
    rooms: tuple[RoomSpec, ...]
    adjacency: tuple[tuple[int, int], ...] = ()
    seed: int | None = None
    door_width: float = 0.9
    corridor_width: float | None = None
    object_density: float = 1.0
    on_overflow: str = "error"
    source: str = "<dict>"

    def room_index(self, name: str) -> int:
        for i, r in enumerate(self.rooms):
            if r.name == name:
                return i
        raise KeyError(name)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_file(cls, path: str | Path) -> "SceneSpec":
        p = Path(path)
        src = str(path)
        if not p.is_file():
            raise SceneSpecError(f"scene spec file not found: {src!r}")
        text = p.read_text()
        try:
            if p.suffix.lower() == ".json":
                data = json.loads(text)
            else:
                import yaml

                data = yaml.safe_load(text)
        except Exception as exc:  # parse errors from json or yaml, reported in one line
            msg = str(exc).replace("\n", " ")
            raise SceneSpecError(f"cannot parse {src!r}: {msg}") from None
        if isinstance(data, dict) and "name" not in data:
            data = {**data, "name": p.stem}
        return cls.from_dict(data, source=src)

    @classmethod
    def from_dict(cls, d: Any, source: str = "<dict>") -> "SceneSpec":
        return _Validator(source).spec(d)

    def to_dict(self) -> dict[str, Any]:
        """The spec in file form (round-trips through ``from_dict``)."""
        rooms = []
        for r in self.rooms:
            e: dict[str, Any] = {"name": r.name, "type": r.room_type}
            if r.size is not None:
                e["size"] = list(r.size)
            if r.furniture is not None:
                e["furniture"] = list(r.furniture)
                e["fill"] = r.fill
            if r.objects:
                e["objects"] = [{"category": o.category, ("in" if o.relation == "inside" else "on"): o.receptacle,
                                 "count": o.count} for o in r.objects]
            rooms.append(e)
        out: dict[str, Any] = {"name": self.name, "rooms": rooms,
                               "adjacency": [[self.rooms[a].name, self.rooms[b].name] for a, b in self.adjacency],
                               "door_width": self.door_width, "object_density": self.object_density,
                               "on_overflow": self.on_overflow}
        if self.seed is not None:
            out["seed"] = self.seed
        if self.corridor_width is not None:
            out["corridor_width"] = self.corridor_width
        return out


class _Validator:
    """Checks one spec document; every error names its field path and the source."""

    def __init__(self, source: str):
        self.source = source
        pri = load_priors()
        self.room_types = set(pri["room_types"])
        self.receptacles = pri["receptacles"]
        self.objects = set(pri["objects"])

    def fail(self, where: str, msg: str) -> SceneSpecError:
        return SceneSpecError(f"{where}: {msg} in {self.source!r}")

    def _number(self, where: str, v: Any, lo: float, hi: float) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(where, f"expected a number, got {v!r}")
        if not lo <= float(v) <= hi:
            raise self.fail(where, f"expected a value in [{lo}, {hi}], got {v!r}")
        return float(v)

    def _name(self, where: str, v: Any) -> str:
        if not isinstance(v, str) or not v.strip():
            raise self.fail(where, f"expected a non-empty string, got {v!r}")
        return v.strip()

    def _unknown_keys(self, where: str, d: dict, allowed: set[str]) -> None:
        extra = sorted(set(map(str, d)) - allowed)
        if extra:
            raise self.fail(f"{where}{extra[0]}" if where else extra[0],
                            f"unknown field (allowed: {', '.join(sorted(allowed))})")

    def spec(self, d: Any) -> SceneSpec:
        if not isinstance(d, dict):
            raise self.fail("<top>", f"expected a mapping with 'rooms', got {type(d).__name__}")
        self._unknown_keys("", d, _TOP_KEYS)
        name = self._name("name", d.get("name", "scene"))
        seed = d.get("seed")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
            raise self.fail("seed", f"expected a non-negative integer, got {seed!r}")
        door_width = self._number("door_width", d.get("door_width", 0.9), 0.7, 1.2)
        cw = d.get("corridor_width")
        cw = None if cw is None else self._number("corridor_width", cw, 1.0, 2.5)
        density = self._number("object_density", d.get("object_density", 1.0), 0.0, 5.0)
        overflow = d.get("on_overflow", "error")
        if overflow not in ("error", "drop"):
            raise self.fail("on_overflow", f"expected 'error' or 'drop', got {overflow!r}")
        rooms_raw = d.get("rooms")
        if not isinstance(rooms_raw, list) or not rooms_raw:
            raise self.fail("rooms", f"expected a non-empty list of rooms, got {rooms_raw!r}")
        if len(rooms_raw) > 40:
            raise self.fail("rooms", f"at most 40 rooms are supported, got {len(rooms_raw)}")
        rooms: list[RoomSpec] = []
        counts: dict[str, int] = {}
        for i, r in enumerate(rooms_raw):
            rooms.append(self.room(f"rooms[{i}]", r, counts))
        names = [r.name for r in rooms]
        for i, n in enumerate(names):
            if names.index(n) != i:
                raise self.fail(f"rooms[{i}].name", f"duplicate room name {n!r}")
        if sum(r.room_type not in CORRIDOR_TYPES for r in rooms) == 0:
            raise self.fail("rooms", "needs at least one room that is not a corridor")
        adjacency = self.adjacency(d.get("adjacency", []), names)
        return SceneSpec(name=name, rooms=tuple(rooms), adjacency=adjacency, seed=seed, door_width=door_width,
                         corridor_width=cw, object_density=density, on_overflow=overflow, source=self.source)

    def room(self, where: str, r: Any, counts: dict[str, int]) -> RoomSpec:
        if isinstance(r, str):
            r = {"type": r}
        if not isinstance(r, dict):
            raise self.fail(where, f"expected a mapping or a room type, got {r!r}")
        self._unknown_keys(f"{where}.", r, _ROOM_KEYS)
        if "type" not in r:
            raise self.fail(f"{where}.type", "missing (one of: " + ", ".join(sorted(self.room_types)) + ")")
        rtype = r["type"]
        if rtype not in self.room_types:
            raise self.fail(f"{where}.type",
                            f"unknown room type {rtype!r} (known: {', '.join(sorted(self.room_types))})")
        k = counts.get(rtype, 0)
        counts[rtype] = k + 1
        name = self._name(f"{where}.name", r.get("name", f"{rtype}_{k}"))
        size = r.get("size")
        if size is not None:
            ok = (isinstance(size, (list, tuple)) and len(size) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in size))
            if not ok:
                raise self.fail(f"{where}.size", f"expected two positive numbers, got {size!r}")
            if not all(1.0 <= v <= 20.0 for v in size):
                raise self.fail(f"{where}.size", f"each side must be within [1.0, 20.0] m, got {list(size)!r}")
            size = (float(size[0]), float(size[1]))
        furniture = r.get("furniture")
        if furniture is not None:
            furniture = self.furniture(f"{where}.furniture", furniture)
        fill = r.get("fill", "exact" if furniture is not None else "priors")
        if fill not in ("exact", "priors"):
            raise self.fail(f"{where}.fill", f"expected 'exact' or 'priors', got {fill!r}")
        objects = self.object_requests(f"{where}.objects", r.get("objects", []))
        return RoomSpec(name=name, room_type=rtype, size=size, furniture=furniture, fill=fill, objects=objects)

    def furniture(self, where: str, items: Any) -> tuple[str, ...]:
        if not isinstance(items, list):
            raise self.fail(where, f"expected a list of categories, got {items!r}")
        out: list[str] = []
        for j, it in enumerate(items):
            w = f"{where}[{j}]"
            count = 1
            if isinstance(it, dict):
                self._unknown_keys(f"{w}.", it, {"category", "count"})
                cat = it.get("category")
                count = it.get("count", 1)
                if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 20:
                    raise self.fail(f"{w}.count", f"expected an integer in [1, 20], got {count!r}")
                w = f"{w}.category"
            else:
                cat = it
            if cat not in self.receptacles:
                raise self.fail(w, f"unknown furniture category {cat!r} (known: {', '.join(sorted(self.receptacles))})")
            out.extend([cat] * count)
        return tuple(out)

    def object_requests(self, where: str, items: Any) -> tuple[ObjectRequest, ...]:
        if not isinstance(items, list):
            raise self.fail(where, f"expected a list, got {items!r}")
        out = []
        for j, it in enumerate(items):
            w = f"{where}[{j}]"
            if not isinstance(it, dict):
                raise self.fail(w, f"expected a mapping like {{category: mug, in: cabinet}}, got {it!r}")
            if True in it:  # YAML 1.1 reads a bare `on:` key as the boolean true
                it = {("on" if k is True else k): v for k, v in it.items()}
            self._unknown_keys(f"{w}.", it, _OBJ_KEYS)
            cat = it.get("category")
            if cat not in self.objects:
                raise self.fail(f"{w}.category", f"unknown object category {cat!r}")
            if ("on" in it) == ("in" in it):
                raise self.fail(w, "give exactly one of 'on' or 'in' (the receptacle category)")
            rel = "inside" if "in" in it else "on"
            rec = it["in"] if rel == "inside" else it["on"]
            key = f"{w}.{'in' if rel == 'inside' else 'on'}"
            info = self.receptacles.get(rec)
            if info is None or info["kind"] != "receptacle":
                raise self.fail(key, f"{rec!r} is not a receptacle category")
            if rel == "inside" and not info["interior"]:
                raise self.fail(key, f"{rec!r} has no interior; use 'on'")
            count = it.get("count", 1)
            if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 10:
                raise self.fail(f"{w}.count", f"expected an integer in [1, 10], got {count!r}")
            out.append(ObjectRequest(category=cat, receptacle=rec, relation=rel, count=count))
        return tuple(out)

    def adjacency(self, adj: Any, names: list[str]) -> tuple[tuple[int, int], ...]:
        if not isinstance(adj, list):
            raise self.fail("adjacency", f"expected a list of [room, room] pairs, got {adj!r}")
        out: list[tuple[int, int]] = []
        for j, pair in enumerate(adj):
            w = f"adjacency[{j}]"
            if not isinstance(pair, (list, tuple)) or len(pair) != 2:
                raise self.fail(w, f"expected a pair of room names, got {pair!r}")
            idx = []
            for k, n in enumerate(pair):
                if n not in names:
                    raise self.fail(f"{w}[{k}]", f"unknown room {n!r} (rooms: {', '.join(names)})")
                idx.append(names.index(n))
            if idx[0] == idx[1]:
                raise self.fail(w, f"a room cannot neighbour itself ({pair[0]!r})")
            key = (min(idx), max(idx))
            if key not in out:
                out.append(key)
        return tuple(out)
