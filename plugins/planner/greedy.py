"""``planner=greedy``: the candidate with the lowest path cost from the robot (the paper's
greedy baseline). Candidates: every frontier plus every closed openable object and door
(``plugins/common/candidates.py``). It gets the ground-truth done: the runner ends the
episode as a success once the target has been seen (``stops_when_target_seen``).
The cost is the accumulated cost-map cost of the cheapest path into the place the skill
would stand (Dijkstra, i.e. A* with a zero heuristic, run once for all candidates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import Action
from momallm_pipeline.hookspecs import StageImpl, hookimpl

from momallm_pipeline_plugins.common import candidates as cand
from momallm_pipeline_plugins.common import navigation as nav


@dataclass
class GreedyConfig(StageConfig):
    """Greedy planner. Standing radii and cost-map weights are read from the ``skills``
    config (so the ranking matches what the skills will drive), falling back to the
    defaults of ``candidates.RegionParams`` and ``navigation.CostParams`` for skill
    executors that do not have them. Distances in metres."""

    impl: str = "greedy"
    revisit_radius: float = 0.75  # skip frontiers this close to an earlier explore target


def settings(config, context) -> tuple[cand.RegionParams, nav.CostParams]:
    """Region and cost parameters: the skills' values where present, else the defaults."""
    root = getattr(context, "root_config", None)
    skills = root.skills if root is not None and root.get("skills") is not None else {}

    def pick(params, key):
        return float(skills[key]) if key in skills else params.__dataclass_fields__[key].default

    region_keys = ("frontier_radius", "interact_radius", "interact_min_distance")
    regions = cand.RegionParams(**{k: pick(cand.RegionParams, k) for k in region_keys},
                                revisit_radius=float(config.revisit_radius))
    costs = nav.CostParams(**{k: pick(nav.CostParams, k) for k in nav.CostParams.__dataclass_fields__})
    return regions, costs


class GreedyPlanner:
    stops_when_target_seen = True

    def __init__(self, config, context) -> None:
        self.regions, self.costs = settings(config, context)
        self._counts: list[int] = []

    def reset(self, episode, rng: np.random.Generator) -> None:
        self._counts = []

    def plan(self, scene_graph, history) -> Action:
        options = cand.candidates(scene_graph, history, self.regions)
        self._counts.append(len(options))
        if not options:
            return Action(name="done")
        costs = cand.candidate_costs(scene_graph, options, self.regions, self.costs)
        if not np.isfinite(costs).any():
            return Action(name="done")
        return options[int(np.argmin(costs))].action

    def episode_extra(self) -> dict:
        return {"mean_candidates": round(float(np.mean(self._counts)), 2) if self._counts else 0.0}


@hookimpl
def momallm_planners():
    return [StageImpl(name="greedy", factory=GreedyPlanner, schema=GreedyConfig,
                      description="baseline: cheapest frontier or closed door/container by path cost")]
