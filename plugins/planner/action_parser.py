"""Reading an LLM reply into a grounded :class:`Action`, without ever evaluating it.

Two steps. :func:`extract_call` finds the command in the reply text (the ``Command:`` line,
else the last function call) and splits it into a name and arguments. :func:`resolve`
matches those arguments against the scene graph: case, quotes, hyphens and underscores,
plural forms, counters, state words and distance adjectives are normalised away, and
when several instances match the nearest one (by path length) is taken. Anything that
does not match gives an Action with ``invalid_reason`` set, which the skills answer with
``invalid_argument`` without moving.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Sequence

from momallm_pipeline.data import ACTION_NAMES, Action, SceneGraph, SceneObject

from momallm_pipeline_plugins.common import scene_text as st

#: The Action name for replies that name no known command (never "stop" or "done").
INVALID = "invalid"
ARITY = {"navigate": 2, "go_to_and_open": 2, "close": 2, "explore": 1, "done": 0}
_MAX_RAW = 160

# a name, then arguments that may hold one level of parentheses: explore(living room (near))
_CALL = re.compile(r"([A-Za-z_][A-Za-z0-9_\-]*)\s*\(((?:[^()\n]|\([^()\n]{0,80}\)){0,400})\)")
_COMMAND_LINE = re.compile(r"(?im)^[\s*#>\-`_]*command[\s*`_]*[:\-]")
_QUOTES = "\"'`“”‘’*[]{}<>"
_NUMBER_WORDS = {"one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
                 "several", "some", "many"}
_ARTICLES = {"the", "a", "an"}
_ID_REF = re.compile(r"^(?:(?P<kind>object|obj|instance|id|room|frontier)\s*[:# ]?\s*|#)(?P<id>\d+)$")


@dataclass(frozen=True)
class RawCall:
    """A function call as written: ``name`` lower-cased, ``args`` stripped, ``text`` verbatim."""

    name: str
    args: tuple[str, ...]
    text: str


def _canonical_name(name: str) -> str:
    name = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", name)  # goToAndOpen -> go_To_And_Open
    return re.sub(r"[\s\-]+", "_", name.strip()).lower()


def _split_args(inner: str) -> tuple[str, ...]:
    if not inner.strip():
        return ()
    out = []
    for part in inner.split(","):
        part = part.strip()
        part = re.sub(r"^[A-Za-z_]+\s*=\s*", "", part)  # room_name="kitchen" -> "kitchen"
        out.append(part.strip().strip(_QUOTES).strip())
    return tuple(out)


def extract_call(text: str) -> RawCall | None:
    """The command of a reply: the first known-action call after the last ``Command:`` label,
    else the last known-action call anywhere, else the first call of any name. None if the
    text holds no function call at all."""
    text = text or ""
    labels = list(_COMMAND_LINE.finditer(text))
    region = text[labels[-1].end():] if labels else text
    calls = list(_CALL.finditer(region))
    if not calls and labels:
        calls = list(_CALL.finditer(text))
        labels = []
    if not calls:
        return None
    known = [m for m in calls if _canonical_name(m.group(1)) in ACTION_NAMES]
    if known:
        m = known[0] if labels else known[-1]
    else:
        m = calls[0]
    return RawCall(_canonical_name(m.group(1)), _split_args(m.group(2)), m.group(0).strip())


# -- name normalisation -------------------------------------------------------------------
def normalise(text: str) -> str:
    """Lower case, no quotes or brackets, hyphens and underscores as spaces, single spaces,
    no leading article, no trailing punctuation."""
    text = text.lower()
    for ch in _QUOTES:
        text = text.replace(ch, " ")
    text = re.sub(r"[\-_/]+", " ", text)
    text = re.sub(r"[.;:!?]+$", "", text.strip())
    words = text.split()
    while words and words[0] in _ARTICLES:
        words = words[1:]
    return " ".join(words)


def _strip_adjectives(words: list[str], bins: st.DistanceBins) -> list[str]:
    text = " " + " ".join(words) + " "
    for adj in sorted(bins.words, key=len, reverse=True):
        text = re.sub(rf"\(\s*{re.escape(adj)}\s*\)", " ", text)
        text = text.replace(f" {adj} ", " ")
    return text.split()


def _compact(text: str) -> str:
    return text.replace(" ", "")


@dataclass(frozen=True)
class ObjectQuery:
    """A written object name reduced to what it asks for: a head (singular, normalised), an
    optional state, an optional instance id."""

    head: str
    state: str | None
    instance_id: int | None


def object_query(written: str, bins: st.DistanceBins) -> ObjectQuery:
    text = normalise(written)
    m = _ID_REF.match(text)
    if m and m.group("kind") not in ("room", "frontier"):
        return ObjectQuery("", None, int(m.group("id")))
    words = _strip_adjectives(text.replace("(", " ").replace(")", " ").split(), bins)
    while words and (words[0].isdigit() or words[0] in _NUMBER_WORDS):
        words = words[1:]
    state = None
    kept = []
    for w in words:
        if w in st.STATE_WORDS and state is None and len(words) > 1:
            state = st.STATE_WORDS[w]
        else:
            kept.append(w)
    instance_id = None
    if len(kept) > 1 and kept[-1].isdigit():  # "cabinet 12": category plus instance id
        instance_id = int(kept[-1])
        kept = kept[:-1]
    return ObjectQuery(" ".join(kept), state, instance_id)


def name_keys(text: str) -> frozenset[str]:
    """Comparison keys of a name: normalised, spaces removed, with the head noun as written and
    singularised (both, since inflect's singular of a singular word may differ from it)."""
    words = normalise(text).split()
    if not words:
        return frozenset()
    keys = {_compact(" ".join(words))}
    keys.add(_compact(" ".join(words[:-1] + [st.singular(words[-1])])))
    return frozenset(keys)


def _ends_with(category_words: list[str], head: str) -> bool:
    """Whether a multi-word category ends with the written words (singular or as written)."""
    words = head.split()
    if not words or len(category_words) <= len(words):
        return False
    tail = category_words[-len(words):]
    forms = {" ".join(words), " ".join(words[:-1] + [st.singular(words[-1])])}
    return " ".join(tail) in forms or " ".join(tail[:-1] + [st.singular(tail[-1])]) in forms


# -- matching -----------------------------------------------------------------------------
class SceneMatcher:
    """Name lookups on one scene graph (build one per decision)."""

    def __init__(self, sg: SceneGraph, bins: st.DistanceBins | None = None) -> None:
        self.sg = sg
        self.bins = bins or st.DistanceBins()
        self._room_keys = {rid: name_keys(r.label) for rid, r in sg.rooms.items()}
        self._room_types = {rid: name_keys(re.sub(r"\s+\d+$", "", normalise(r.label)))
                            for rid, r in sg.rooms.items()}
        self._object_keys = {o.instance_id: name_keys(o.category) for o in sg.objects.values()}
        self._object_words = {o.instance_id: normalise(o.category).split() for o in sg.objects.values()}
        self._dist_cache: dict[tuple[float, float], float] = {}

    def distance(self, xy: tuple[float, float]) -> float:
        key = (round(float(xy[0]), 4), round(float(xy[1]), 4))
        if key not in self._dist_cache:
            self._dist_cache[key] = self.sg.path_distance(st.robot_xy(self.sg), key)
        return self._dist_cache[key]

    def rooms_named(self, written: str) -> list[int]:
        """Room ids the written name can mean: an exact name, else every room of that type
        (``bedroom`` for ``bedroom-1`` and ``bedroom-2``), else a ``room:<id>`` reference."""
        text = normalise(written)
        m = _ID_REF.match(text)
        if m and m.group("kind") == "room" and int(m.group("id")) in self.sg.rooms:
            return [int(m.group("id"))]
        keys = name_keys(" ".join(_strip_adjectives(text.replace("(", " ").replace(")", " ").split(), self.bins)))
        if not keys:
            return []
        exact = [rid for rid, k in self._room_keys.items() if k & keys]
        if exact:
            return sorted(exact)
        return sorted(rid for rid, k in self._room_types.items() if k & keys)

    def objects_matching(self, query: ObjectQuery, room_ids: list[int]) -> list[SceneObject]:
        pool = [o for o in self.sg.objects.values() if o.room_id in room_ids]
        keys = name_keys(query.head)
        if query.instance_id is not None:
            hit = [o for o in pool if o.instance_id == query.instance_id
                   and (not keys or self._object_keys[o.instance_id] & keys)]
            if hit or not keys:
                return hit
        if not keys:
            return []
        hits = [o for o in pool if self._object_keys[o.instance_id] & keys]
        if not hits:  # "table" for the room's only kind of table, "dining table"
            hits = [o for o in pool if _ends_with(self._object_words[o.instance_id], query.head)]
        if query.state is not None:
            in_state = [o for o in hits if o.state == query.state]
            hits = in_state or hits
        return hits

    def nearest(self, objects: list[SceneObject]) -> SceneObject:
        return min(objects, key=lambda o: (self.distance(st.object_xy(o)), o.instance_id))

    def rooms_with(self, query: ObjectQuery) -> list[int]:
        return sorted({o.room_id for o in self.objects_matching(query, list(self.sg.rooms))
                       if o.room_id is not None})

    def room_list(self) -> str:
        return ", ".join(st.room_name(self.sg.rooms[r].label) for r in sorted(self.sg.rooms)) or "none"


# -- resolution ---------------------------------------------------------------------------
def _raw_text(call: RawCall | None, reply: str) -> str:
    text = call.text if call is not None else (reply.strip().splitlines() or ["(empty reply)"])[-1]
    return text[:_MAX_RAW]


def _invalid(name: str, reason: str, raw: str, room: str | None = None, obj: str | None = None) -> Action:
    return Action(name=name, room=room, object=obj, invalid_reason=reason, raw=raw)


def resolve(call: RawCall | None, reply: str, sg: SceneGraph, bins: st.DistanceBins | None = None,
            explore_skip_radius: float = 0.5, failed_explores: Sequence[tuple[float, float]] = ()) -> Action:
    """The Action a parsed call means in ``sg`` (see the module docstring). ``explore`` goes
    to the room's nearest leading-out frontier, else its nearest within-room one, passing
    over frontiers closer than ``explore_skip_radius`` metres to the robot (standing on a
    frontier that is still one, going there again would do nothing) or to a point in
    ``failed_explores`` (where an explore already failed), as long as the room has others."""
    matcher = SceneMatcher(sg, bins)
    raw = _raw_text(call, reply)
    if call is None:
        return _invalid(INVALID, "no command found; write one call such as explore(room_name)", raw)
    if call.name not in ARITY:
        return _invalid(INVALID, f"unknown command {call.name!r}; commands are {', '.join(ACTION_NAMES)}", raw)
    if call.name == "done":
        return _resolve_done(call, matcher, raw)
    need = ARITY[call.name]
    if len(call.args) != need:
        form = "(room_name)" if need == 1 else "(room_name, object_name)"
        return _invalid(call.name, f"{call.name} takes {need} argument{'s' * (need > 1)} {form}, "
                                   f"got {len(call.args)}", raw)
    room_text = call.args[0]
    rooms = matcher.rooms_named(room_text)
    if call.name == "explore":
        return _resolve_explore(call, matcher, rooms, raw, explore_skip_radius, failed_explores)
    obj_text = call.args[1]
    query = object_query(obj_text, matcher.bins)
    if not rooms:
        where = matcher.rooms_with(query)
        hint = (f"; a {obj_text} is in: " + ", ".join(st.room_name(sg.rooms[r].label) for r in where)
                if where else f"; rooms are: {matcher.room_list()}")
        return _invalid(call.name, f"no room named {room_text!r}{hint}", raw, room_text, obj_text)
    hits = matcher.objects_matching(query, rooms)
    if not hits:
        where = [r for r in matcher.rooms_with(query) if r not in rooms]
        names = ", ".join(st.room_name(sg.rooms[r].label) for r in where)
        hint = f"; it is in: {names}" if names else ""
        return _invalid(call.name, f"no {obj_text!r} in {st.room_name(sg.rooms[rooms[0]].label)}{hint}",
                        raw, room_text, obj_text)
    if query.state is None:  # "close(hallway, door)" means an open door, "go_to_and_open" a closed one
        wanted = {"close": lambda o: o.state == "open", "go_to_and_open": lambda o: o.state != "open"}.get(call.name)
        if wanted is not None:
            hits = [o for o in hits if wanted(o)] or hits
    obj = matcher.nearest(hits)
    room_label = st.room_name(sg.rooms[obj.room_id].label)
    name = st.category_name(obj.category)
    if call.name == "go_to_and_open" and obj.state == "open":
        return Action(call.name, room_label, name, obj.instance_id, st.object_xy(obj),
                      invalid_reason=f"the {name} is already open", raw=raw)
    if call.name == "close" and obj.state == "closed":
        return Action(call.name, room_label, name, obj.instance_id, st.object_xy(obj),
                      invalid_reason=f"the {name} is already closed", raw=raw)
    return Action(call.name, room_label, name, obj.instance_id, st.object_xy(obj), raw=raw)


def _resolve_explore(call: RawCall, matcher: SceneMatcher, rooms: list[int], raw: str,
                     skip_radius: float, failed: Sequence[tuple[float, float]]) -> Action:
    sg = matcher.sg
    room_text = call.args[0]
    if not rooms:
        return _invalid("explore", f"no room named {room_text!r}; rooms are: {matcher.room_list()}", raw, room_text)
    rx, ry = st.robot_xy(sg)
    here = [f for r in rooms for f in sg.frontiers_in(r)]
    away = [f for f in here if math.hypot(f.point[0] - rx, f.point[1] - ry) >= skip_radius]
    fresh = [f for f in away if all(math.hypot(f.point[0] - x, f.point[1] - y) >= skip_radius for x, y in failed)]
    pool = fresh or away or here
    for kind in ("leading_out", "within_room"):
        frontiers = [f for f in pool if f.kind == kind]
        if frontiers:
            f = min(frontiers, key=lambda f: (matcher.distance(f.point), f.frontier_id))
            return Action("explore", st.room_name(sg.rooms[f.room_id].label), None, f.frontier_id,
                          (float(f.point[0]), float(f.point[1])), raw=raw)
    label = st.room_name(sg.rooms[rooms[0]].label)
    return _invalid("explore", f"{label} has no unexplored space", raw, room_text)


def _resolve_done(call: RawCall, matcher: SceneMatcher, raw: str) -> Action:
    """done() is always valid; optional (room, object) arguments name the chosen object and
    are resolved when they can be, for the record (fuzzy search)."""
    args = call.args
    if not args:
        return Action("done", raw=raw)
    obj_text = args[-1]
    rooms = matcher.rooms_named(args[0]) if len(args) > 1 else []
    query = object_query(obj_text, matcher.bins)
    hits = matcher.objects_matching(query, rooms) if rooms else []
    if not hits:
        hits = matcher.objects_matching(query, list(matcher.sg.rooms))
    if not hits:
        return Action("done", args[0] if len(args) > 1 else None, obj_text, raw=raw)
    obj = matcher.nearest(hits)
    return Action("done", st.room_name(matcher.sg.rooms[obj.room_id].label), st.category_name(obj.category),
                  obj.instance_id, st.object_xy(obj), raw=raw)


def parse_action(reply: str, sg: SceneGraph, bins: st.DistanceBins | None = None,
                 explore_skip_radius: float = 0.5, failed_explores: Sequence[tuple[float, float]] = ()) -> Action:
    """Reply text -> grounded Action (never raises on any text)."""
    return resolve(extract_call(reply), reply, sg, bins, explore_skip_radius, failed_explores)
