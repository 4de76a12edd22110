"""room_classifier=ground_truth: the oracle, for ablations that isolate segmentation and
planning from naming. Each room takes the true type held by most of its graph nodes
(nodes in doorways or walls, inside no true room, do not vote). Never a planner input
beyond the labels a real classifier would also produce.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.diagnostics import true_room_of_points
from momallm_pipeline.errors import UserError
from momallm_pipeline.hookspecs import StageImpl, hookimpl


@dataclass
class GroundTruthClassifierConfig(StageConfig):
    """``unknown_label``: label of a room none of whose nodes lies in a true room."""

    impl: str = "ground_truth"
    unknown_label: str = "room"


class GroundTruthRoomClassifier:
    def __init__(self, config, context) -> None:
        if context is None or context.ground_truth is None:
            raise UserError("room_classifier=ground_truth: the run gave this oracle no ground truth")
        self._ground_truth = context.ground_truth
        self.unknown_label = str(config.unknown_label)

    def reset(self, episode=None) -> None:
        """Nothing to forget: ground truth is fetched fresh at every call."""

    def classify(self, scene_graph) -> Mapping[int, str]:
        from momallm_pipeline_plugins.common.room_labels import clean_label, make_unique

        gt = self._ground_truth()
        graph = scene_graph.nav_graph.graph if scene_graph.nav_graph is not None else None
        raw: dict[int, str] = {}
        for rid, room in scene_graph.rooms.items():
            pts = np.array([graph.nodes[n]["pos"] for n in room.nodes], dtype=float) \
                if graph is not None and room.nodes else np.array([room.centroid], dtype=float)
            truth = true_room_of_points(pts, gt.room_polygons)
            votes = Counter(gt.room_types.get(int(t), "") for t in truth if t >= 0)
            votes.pop("", None)
            raw[rid] = clean_label(votes.most_common(1)[0][0]) if votes else self.unknown_label
        return make_unique(raw)


@hookimpl
def momallm_room_classifiers():
    return [StageImpl(name="ground_truth", factory=GroundTruthRoomClassifier,
                      schema=GroundTruthClassifierConfig, oracle=True,
                      description="oracle: each room takes the majority true room type of its nodes")]
