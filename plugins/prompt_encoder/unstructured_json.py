"""The unstructured baseline: the scene graph as SayPlan-style node-link JSON.

Rooms (with their frontiers as raw coordinates), objects with raw instance ids, room and
state, doors, the robot's pose, and the room-object and room-room links, with no counting,
filtering or distance adjectives. The system part, history and rules are the structured
encoder's, so the ablation changes the scene encoding only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Sequence

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import EpisodeSpec, SceneGraph, StepRecord
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from momallm_pipeline_plugins.prompt_encoder import prompt_parts as parts

TEMPLATE_VERSION = f"unstructured_json-1/{parts.PARTS_VERSION}"


@dataclass
class UnstructuredJsonConfig(StageConfig):
    """``history_length`` is h, as for the structured prompt. ``decimals``: coordinates (m) are
    rounded to this many decimals (the graph's raw floats carry sub-millimetre noise)."""

    impl: str = "unstructured_json"
    history_length: int = 5
    decimals: int = 2


def _rounded(value: Any, decimals: int) -> Any:
    if isinstance(value, float):
        return round(value, decimals)
    if isinstance(value, dict):
        return {k: _rounded(v, decimals) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v, decimals) for v in value]
    return value


class UnstructuredJsonPromptEncoder:
    version = TEMPLATE_VERSION

    def __init__(self, config, context=None) -> None:
        self.history_length = parts.history_length(config)
        self.decimals = int(config.decimals)

    def scene_text(self, sg: SceneGraph) -> str:
        graph = _rounded(sg.to_node_link(), self.decimals)
        return "Scene graph (node-link JSON):\n" + json.dumps(graph, ensure_ascii=False)

    def encode(self, scene_graph: SceneGraph, episode: EpisodeSpec,
               history: Sequence[StepRecord]) -> list[dict[str, str]]:
        user = "\n".join([
            self.scene_text(scene_graph),
            parts.history_text(scene_graph, history, self.history_length),
            parts.question_and_rules(episode),
        ])
        return [{"role": "system", "content": parts.system_message(episode)},
                {"role": "user", "content": user}]


@hookimpl
def momallm_prompt_encoders():
    return [StageImpl(name="unstructured_json", factory=UnstructuredJsonPromptEncoder,
                      schema=UnstructuredJsonConfig,
                      description="SayPlan-style ablation: the scene graph as node-link JSON")]
