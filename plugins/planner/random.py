"""``planner=random``: a uniformly random candidate (the paper's random baseline).
Candidates: every frontier plus every closed openable object and door
(``plugins/common/candidates.py``), drawn with the episode's generator. It gets the
ground-truth done (``stops_when_target_seen``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import Action
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from momallm_pipeline_plugins.common import candidates as cand


@dataclass
class RandomConfig(StageConfig):
    """Random planner. Distances in metres."""

    impl: str = "random"
    revisit_radius: float = 0.75  # skip frontiers this close to an earlier explore target


class RandomPlanner:
    stops_when_target_seen = True

    def __init__(self, config, context) -> None:
        self.regions = cand.RegionParams(revisit_radius=float(config.revisit_radius))
        self.rng: np.random.Generator | None = None
        self._counts: list[int] = []

    def reset(self, episode, rng: np.random.Generator) -> None:
        self.rng = rng
        self._counts = []

    def plan(self, scene_graph, history) -> Action:
        if self.rng is None:
            raise RuntimeError("planner.plan called before planner.reset")
        options = cand.candidates(scene_graph, history, self.regions)
        self._counts.append(len(options))
        if not options:
            return Action(name="done")
        return options[int(self.rng.integers(len(options)))].action

    def episode_extra(self) -> dict:
        return {"mean_candidates": round(float(np.mean(self._counts)), 2) if self._counts else 0.0}


@hookimpl
def momallm_planners():
    return [StageImpl(name="random", factory=RandomPlanner, schema=RandomConfig,
                      description="baseline: a uniformly random frontier or closed door/container")]
