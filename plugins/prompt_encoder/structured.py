"""The structured MoMa-LLM prompt: the scene graph as short, grounded lists (paper, Fig. 3).

Rooms with their objects (identical names merged with a counter, states folded into names,
open doors that add no connectivity left out, unexplored space inside a room marked), the
robot's surroundings, the last h actions re-aligned to the current rooms, and the rooms
that lead out to new space or hold closed doors, each with a distance adjective.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import EpisodeSpec, SceneGraph, StepRecord
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from momallm_pipeline_plugins.common import scene_text as st
from momallm_pipeline_plugins.prompt_encoder import prompt_parts as parts

TEMPLATE_VERSION = f"structured-1/{parts.PARTS_VERSION}"


@dataclass
class StructuredConfig(StageConfig):
    """``history_length`` is h, the number of past actions shown. ``near_radius`` (m): objects
    this close to the robot, in its room, are named as its surroundings. Path lengths (m)
    below ``distance_thresholds[k]`` get ``distance_words[k]``; longer ones the last word."""

    impl: str = "structured"
    history_length: int = 5
    near_radius: float = 2.5
    distance_thresholds: list[float] = field(default_factory=lambda: [3.0, 10.0, 20.0])
    distance_words: list[str] = field(default_factory=lambda: ["very close", "near", "far", "distant"])


class StructuredPromptEncoder:
    version = TEMPLATE_VERSION

    def __init__(self, config, context=None) -> None:
        self.history_length = parts.history_length(config)
        self.near_radius = float(config.near_radius)
        self.bins = st.DistanceBins(tuple(float(t) for t in config.distance_thresholds),
                                    tuple(str(w) for w in config.distance_words))

    # -- parts -------------------------------------------------------------------------
    def _surroundings(self, sg: SceneGraph) -> str:
        here = sg.robot.room_id
        rx, ry = st.robot_xy(sg)
        pool = st.listed_objects(sg, here) if here in sg.rooms else [
            o for rid in sorted(sg.rooms) for o in st.listed_objects(sg, rid)]
        near = [st.object_name(o) for o in pool
                if math.hypot(o.position[0] - rx, o.position[1] - ry) <= self.near_radius]
        where = (f"You are in the {st.room_name(sg.rooms[here].label)}" if here in sg.rooms
                 else "You are outside the rooms found so far")
        return f"{where}, next to: [{', '.join(st.counted(near))}]."

    def _room_order(self, sg: SceneGraph) -> list[int]:
        here = sg.robot.room_id
        start = st.robot_xy(sg)
        others = sorted((r for r in sg.rooms if r != here),
                        key=lambda r: (round(sg.path_distance(start, sg.rooms[r].centroid), 6), r))
        return ([here] if here in sg.rooms else []) + others

    def _rooms(self, sg: SceneGraph) -> str:
        lines = ["Rooms and objects found so far:"]
        for rid in self._room_order(sg):
            names = st.counted([st.object_name(o) for o in st.listed_objects(sg, rid)])
            if st.room_has_unexplored(sg, rid):
                names.append("unexplored area")
            lines.append(f"- {st.room_name(sg.rooms[rid].label)}: [{', '.join(names)}]")
        if len(lines) == 1:
            lines.append("- none yet")
        return "\n".join(lines)

    def _with_distance(self, sg: SceneGraph, points_by_room: dict[int, list[tuple[float, float]]]) -> str:
        start = st.robot_xy(sg)
        entries = []
        for rid, points in points_by_room.items():
            d = min(sg.path_distance(start, p) for p in points)
            entries.append((round(d, 6), rid))
        entries.sort()
        return ", ".join(f"{st.room_name(sg.rooms[rid].label)} ({self.bins.adjective(d)})" for d, rid in entries)

    def _leading_out(self, sg: SceneGraph) -> str:
        by_room: dict[int, list[tuple[float, float]]] = {}
        for f in sg.frontiers:
            if f.kind == "leading_out" and f.room_id in sg.rooms:
                by_room.setdefault(f.room_id, []).append(f.point)
        return f"Unexplored space leads out of: [{self._with_distance(sg, by_room)}]"

    def _closed_doors(self, sg: SceneGraph) -> str:
        by_room: dict[int, list[tuple[float, float]]] = {}
        for o in sg.objects.values():
            if o.kind == "door" and o.state == "closed" and o.room_id in sg.rooms:
                by_room.setdefault(o.room_id, []).append(st.object_xy(o))
        return f"Closed doors are in: [{self._with_distance(sg, by_room)}]"

    # -- the stage ---------------------------------------------------------------------
    def scene_text(self, sg: SceneGraph) -> str:
        """The scene part alone (no history or rules), e.g. for token accounting."""
        return "\n".join([self._surroundings(sg), self._rooms(sg), self._leading_out(sg), self._closed_doors(sg)])

    def encode(self, scene_graph: SceneGraph, episode: EpisodeSpec,
               history: Sequence[StepRecord]) -> list[dict[str, str]]:
        sg = scene_graph
        user = "\n".join([
            self._surroundings(sg),
            self._rooms(sg),
            parts.history_text(sg, history, self.history_length),
            self._leading_out(sg),
            self._closed_doors(sg),
            parts.question_and_rules(episode),
        ])
        return [{"role": "system", "content": parts.system_message(episode)},
                {"role": "user", "content": user}]


@hookimpl
def momallm_prompt_encoders():
    return [StageImpl(name="structured", factory=StructuredPromptEncoder, schema=StructuredConfig,
                      description="MoMa-LLM structured prompt: room/object lists, distance adjectives, re-aligned history")]
