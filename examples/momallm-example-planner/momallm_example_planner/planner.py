"""``planner=explore_first``: a baseline that exhausts frontiers before opening anything.

It reads only the scene graph: the closest leading-out frontier first (or any frontier),
then the closest closed door, then the closest closed container. Like the built-in
baselines it relies on the runner's ground-truth stop once the target is seen.
"""

from __future__ import annotations

from dataclasses import dataclass

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import STOP, Action
from momallm_pipeline.hookspecs import StageImpl, hookimpl


@dataclass
class ExploreFirstConfig(StageConfig):
    impl: str = "explore_first"
    prefer_leading_out: bool = True


class ExploreFirstPlanner:
    stops_when_target_seen = True

    def __init__(self, config, context) -> None:
        self.prefer_leading_out = bool(config.prefer_leading_out)

    def reset(self, episode, rng) -> None:
        self.rng = rng

    def plan(self, scene_graph, history) -> Action:
        robot = scene_graph.robot.pose.xy
        rooms = scene_graph.rooms

        def label(room_id):
            return rooms[room_id].label if room_id in rooms else "unknown room"

        frontiers = list(scene_graph.frontiers)
        if self.prefer_leading_out and any(f.kind == "leading_out" for f in frontiers):
            frontiers = [f for f in frontiers if f.kind == "leading_out"]
        if frontiers:
            f = min(frontiers, key=lambda f: scene_graph.path_distance(robot, f.point))
            return Action("explore", room=label(f.room_id), target_id=f.frontier_id, point=f.point)
        closed = [o for o in scene_graph.objects.values() if o.openable and o.state == "closed"]
        for kind in ("door", None):
            group = [o for o in closed if (o.kind == "door") == (kind == "door")]
            if group:
                o = min(group, key=lambda o: scene_graph.path_distance(robot, o.position[:2]))
                return Action("go_to_and_open", room=label(o.room_id), object=o.category,
                              target_id=o.instance_id, point=o.position[:2])
        return Action(STOP, raw="nothing left to explore or open")

    def episode_extra(self) -> dict:
        return {}


@hookimpl
def momallm_planners():
    return [StageImpl(name="explore_first", factory=ExploreFirstPlanner, schema=ExploreFirstConfig,
                      description="example plugin: frontiers first, then doors, then containers")]
