"""explore() on a frontier the robot already stands on, in a real pybullet apartment.

The head camera cannot see the floor within ~0.4 m of the base, so after the first look
around an unexplored ring remains at the robot's feet. Exploring it by standing on it
changes nothing; the skill must step back and look at it.
"""

from __future__ import annotations

import math

from hydra import compose, initialize_config_module

from momallm_pipeline.config import store_schemas
from momallm_pipeline.data import Action
from momallm_pipeline.plugins import get_host
from momallm_pipeline.runner import StageSet, build_scene_graph
from momallm_pipeline_plugins.common import navigation as nav


def test_explore_looks_at_a_frontier_at_the_robots_feet(tmp_path):
    host = get_host()
    store_schemas(host)
    with initialize_config_module(config_module="momallm_pipeline_conf", version_base="1.3"):
        cfg = compose("config", overrides=["planner=greedy", "task.max_episodes=1", "output.progress=off"])
    stages = StageSet(cfg, host, tmp_path)
    sim, mapper, skills = stages["simulator"], stages["mapper"], stages["skills"]
    episode = sim.episodes(cfg.task, int(cfg.seed))[0]
    sim.reset(episode)
    mapper.reset(episode)
    skills.reset(episode)
    sg = build_scene_graph(stages, mapper.state)
    here = sim.robot_pose().xy
    seen_r = float(cfg.skills.frontier_seen_radius)
    at_feet = [f for f in sg.frontiers if math.dist(f.point, here) <= float(cfg.skills.frontier_radius)]
    assert at_feet, "this scene's start leaves a frontier at the robot's feet"
    frontier = at_feet[0]
    result = skills.execute(Action("explore", sg.rooms[frontier.room_id].label, target_id=frontier.frontier_id,
                                   point=frontier.point), sg)
    assert result.status == "success" and result.reason == "looked at the frontier from a step back", result.reason
    assert result.distance > 0 and result.low_level_steps > 0
    assert not nav.unexplored_near(mapper.state, frontier.point, seen_r)
    sim.shutdown()
