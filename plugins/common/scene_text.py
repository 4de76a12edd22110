"""How the language stages name parts of a scene graph.

The prompt encoders write these names, the action parser matches replies against them and
the grammar builder lets a constrained decoder produce only them, so all three must agree:
they all come from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence

import numpy as np

from momallm_pipeline.data import Action, SceneGraph, SceneObject
from momallm_pipeline.errors import UserError

#: How an articulated object's state is folded into its name ("closed cabinet").
STATE_PREFIX = {"open": "opened", "closed": "closed"}
#: Every word a reply may use for a state; the value is the graph state it asks for.
STATE_WORDS = {"opened": "open", "open": "open", "closed": "closed", "shut": "closed"}


@dataclass(frozen=True)
class DistanceBins:
    """Path length -> adjective: below ``thresholds[k]`` metres gives ``words[k]``, beyond the
    last threshold ``words[-1]``."""

    thresholds: tuple[float, ...] = (3.0, 10.0, 20.0)
    words: tuple[str, ...] = ("very close", "near", "far", "distant")

    def __post_init__(self) -> None:
        if len(self.words) != len(self.thresholds) + 1:
            raise UserError(f"distance bins: {len(self.thresholds)} thresholds need "
                             f"{len(self.thresholds) + 1} words, got {len(self.words)}")
        if list(self.thresholds) != sorted(self.thresholds):
            raise UserError(f"distance bins: thresholds must increase, got {list(self.thresholds)}")

    def adjective(self, metres: float) -> str:
        for limit, word in zip(self.thresholds, self.words):
            if metres < limit:
                return word
        return self.words[-1]


@lru_cache(maxsize=1)
def inflector():
    import inflect

    return inflect.engine()


def category_name(category: str) -> str:
    """A category as prose: ``coffee_table`` -> ``coffee table``."""
    return " ".join(category.replace("_", " ").split()).lower()


def room_name(label: str) -> str:
    """A room label as prose: ``living_room`` -> ``living room``; ``bedroom-2`` stays."""
    return " ".join(label.replace("_", " ").split())


def object_name(obj: SceneObject) -> str:
    """The object's name with its state folded in: ``closed cabinet``, ``opened drawer``."""
    base = category_name(obj.category)
    prefix = STATE_PREFIX.get(obj.state or "")
    return f"{prefix} {base}" if prefix else base


def plural(name: str) -> str:
    """``closed cabinet`` -> ``closed cabinets`` (inflect pluralises the head noun)."""
    words = name.split()
    words[-1] = inflector().plural_noun(words[-1])
    return " ".join(words)


def singular(word: str) -> str:
    """``cabinets`` -> ``cabinet``; singular words are returned unchanged."""
    out = inflector().singular_noun(word)
    return out if out else word


def counted(names: Sequence[str]) -> list[str]:
    """Identical names merged with a counter, alphabetically: ``[2 chairs, table]``."""
    counts: dict[str, int] = {}
    for n in names:
        counts[n] = counts.get(n, 0) + 1
    return [n if c == 1 else f"{c} {plural(n)}" for n, c in sorted(counts.items())]


def robot_xy(sg: SceneGraph) -> tuple[float, float]:
    return sg.robot.pose.xy


def object_xy(obj: SceneObject) -> tuple[float, float]:
    return (float(obj.position[0]), float(obj.position[1]))


def room_at(sg: SceneGraph, xy: Sequence[float]) -> int | None:
    """The room of world ``xy``: the room of the nearest navigation-graph node that has one,
    else the room with the nearest centroid (None without rooms)."""
    if sg.nav_graph is not None and sg.node_room:
        nodes, pos = sg.nav_graph.positions()
        keep = [k for k, n in enumerate(nodes) if n in sg.node_room]
        if keep:
            d = np.linalg.norm(pos[keep] - np.asarray(xy[:2], dtype=float), axis=1)
            return sg.node_room[nodes[keep[int(np.argmin(d))]]]
    if not sg.rooms:
        return None
    ids = sorted(sg.rooms)
    cents = np.array([sg.rooms[r].centroid for r in ids], dtype=float)
    return ids[int(np.argmin(np.linalg.norm(cents - np.asarray(xy[:2], dtype=float), axis=1)))]


def open_door_adds_connectivity(sg: SceneGraph, obj: SceneObject) -> bool:
    """An open door is worth listing only while it leads somewhere not yet known: it touches
    fewer than two known rooms. Between two known rooms the room list already says they
    connect, so the door adds nothing."""
    door = sg.doors.get(obj.instance_id)
    if door is None:
        return True
    known = {r for r in door.rooms if r in sg.rooms}
    return len(known) < 2


def listed_objects(sg: SceneGraph, room_id: int) -> list[SceneObject]:
    """The objects of a room that the structured prompt lists (open doors that add no
    connectivity are left out), in instance-id order."""
    out = []
    for obj in sorted(sg.objects_in(room_id), key=lambda o: o.instance_id):
        if obj.kind == "door" and obj.state == "open" and not open_door_adds_connectivity(sg, obj):
            continue
        out.append(obj)
    return out


def room_has_unexplored(sg: SceneGraph, room_id: int) -> bool:
    """Unexplored space inside the room: a within-room frontier, or the segmenter's flag."""
    room = sg.rooms[room_id]
    return room.has_unexplored or bool(sg.frontiers_in(room_id, "within_room"))


def realigned_call(action: Action, sg: SceneGraph) -> str:
    """A past action as a call written with the current scene's room names.

    Each past action keeps what it referred to (``target_id``, ``point``). The room is looked
    up again in the current graph, so a re-segmented or renamed room shows its new name.
    Actions that never resolved are shown as the LLM wrote them."""
    if action.name in ("done", "stop"):
        return "done()"
    if action.invalid_reason is not None and action.target_id is None and action.point is None:
        return action.call()
    room_id: int | None = None
    obj_text = action.object
    if action.name != "explore" and action.target_id is not None and action.target_id in sg.objects:
        obj = sg.objects[action.target_id]
        room_id = obj.room_id
        obj_text = category_name(obj.category)
    elif action.name == "explore" and action.point is None and action.target_id is not None:
        match = [f for f in sg.frontiers if f.frontier_id == action.target_id]
        if match:
            room_id = match[0].room_id
    if room_id is None and action.point is not None:
        room_id = room_at(sg, action.point)
    room_text = room_name(sg.rooms[room_id].label) if room_id in sg.rooms else (action.room or "unknown room")
    if action.name == "explore":
        return f"explore({room_text})"
    return f"{action.name}({room_text}, {obj_text})"
