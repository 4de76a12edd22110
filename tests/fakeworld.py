"""A tiny deterministic world that implements every stage, for testing the core alone.

Rooms lie in a row along x, 4 m apart, joined by open passages. The robot starts in room 0
and the target sits in the last room. Walking to the next room costs 40 low-level steps
and 4 m. Test-only: it is registered by the tests, never shipped as a user-facing stage.
"""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import (
    FREE,
    Action,
    CameraIntrinsics,
    EpisodeSpec,
    GridFrame,
    GroundTruth,
    MapState,
    NavGraph,
    Observation,
    Pose2D,
    RobotState,
    Room,
    SceneGraph,
    SceneObject,
    SeenObject,
    SkillResult,
)
from momallm_pipeline.hookspecs import StageImpl, hookimpl

ROOM_SPACING = 4.0
STEPS_PER_ROOM = 40


@dataclass
class LineWorldConfig(StageConfig):
    impl: str = "test_line"
    rooms: int = 3
    episodes: int = 4
    interrupt_at_episode: int = -1  # send SIGTERM to ourselves when resetting this episode
    crash_at_episode: int = -1  # raise when resetting this episode


@dataclass
class PlainConfig(StageConfig):
    impl: str = "test_line"


class LineWorld:
    def __init__(self, config, context) -> None:
        self.cfg = config
        self.resets: list[str] = []
        self.room = 0

    def episodes(self, task, seed):
        rng = np.random.default_rng(seed)
        return [EpisodeSpec(episode_id=f"line-{k}", scene="line", target="mug",
                            seed=int(rng.integers(0, 2**31)), start=Pose2D(0.0, 0.0, 0.0))
                for k in range(int(self.cfg.episodes))]

    def reset(self, episode):
        k = int(episode.episode_id.split("-")[1])
        if k == self.cfg.crash_at_episode:
            raise RuntimeError("simulated crash")
        if k == self.cfg.interrupt_at_episode:
            os.kill(os.getpid(), signal.SIGTERM)
        self.resets.append(episode.episode_id)
        self.room = 0

    def observe(self):
        h = w = 2
        return Observation(
            rgb=np.zeros((h, w, 3), np.uint8), depth=np.zeros((h, w), np.float32),
            instance=np.full((h, w), -1, np.int32), semantic=np.full((h, w), -1, np.int32),
            categories=("mug",), camera_to_world=np.eye(4),
            intrinsics=CameraIntrinsics(w, h, 1.0, 1.0, 1.0, 1.0, 0.1, 5.0),
            robot_pose=self.robot_pose(), instances={})

    def robot_pose(self):
        return Pose2D(self.room * ROOM_SPACING, 0.0, 0.0)

    def set_robot_pose(self, pose, check_collision=True):
        self.room = int(round(pose.x / ROOM_SPACING))
        return True

    def open(self, instance_id):
        return False, "nothing here opens"

    def close(self, instance_id):
        return False, "nothing here closes"

    def ground_truth(self):
        last = int(self.cfg.rooms) - 1
        return GroundTruth(room_types={i: "room" for i in range(last + 1)}, room_polygons={},
                           object_room={99: last}, object_container={}, object_category={99: "mug"},
                           target_instances=[99], shortest_path_length=last * ROOM_SPACING)


class LineMapper:
    def __init__(self, config, context) -> None:
        self.sim = context.stage("simulator")

    def reset(self, episode):
        self.visited = {0}

    def update(self, observation):
        self.visited.add(int(round(observation.robot_pose.x / ROOM_SPACING)))
        return self.state

    def forget_instance(self, instance_id):
        pass

    @property
    def state(self):
        objects = {}
        last = int(self.sim.cfg.rooms) - 1
        if last in self.visited:
            objects[99] = SeenObject(99, "mug", "object", (last * ROOM_SPACING, 0.0, 0.8),
                                     (last * ROOM_SPACING, 0.0), 0.5)
        return MapState(occupancy=np.full((4, 4), FREE, np.uint8),
                        frame=GridFrame((0.0, 0.0), 1.0, (4, 4)), objects=objects,
                        robot_pose=self.sim.robot_pose())


class LineGraph:
    def __init__(self, config, context) -> None:
        pass

    def build(self, map_state):
        import networkx as nx

        return NavGraph(graph=nx.Graph(), frame=map_state.frame)


class LineSegmenter:
    def __init__(self, config, context) -> None:
        self.mapper = context.stage("mapper")

    def segment(self, map_state, nav_graph):
        rooms = {i: Room(i, f"room-{i}", [], (i * ROOM_SPACING, 0.0)) for i in sorted(self.mapper.visited)}
        objects = {o.instance_id: SceneObject(o.instance_id, o.category, o.kind, max(rooms), o.position)
                   for o in map_state.objects.values()}
        return SceneGraph(rooms=rooms, objects=objects, doors={}, frontiers=[],
                          robot=RobotState(map_state.robot_pose, None), nav_graph=nav_graph,
                          map_state=map_state)


class LineClassifier:
    def __init__(self, config, context) -> None:
        pass

    def classify(self, scene_graph):
        return {rid: f"hall-{rid + 1}" for rid in scene_graph.rooms}


class LineEncoder:
    def __init__(self, config, context) -> None:
        pass

    def encode(self, scene_graph, episode, history):
        return [{"role": "user", "content": f"rooms: {sorted(r.label for r in scene_graph.rooms.values())}"}]


class WalkPlanner:
    stops_when_target_seen = True

    def __init__(self, config, context) -> None:
        pass

    def reset(self, episode, rng):
        self.rng = rng

    def plan(self, scene_graph, history):
        return Action("explore", room=scene_graph.rooms[max(scene_graph.rooms)].label)

    def episode_extra(self):
        return {"walk_planner": True}


class LineSkills:
    def __init__(self, config, context) -> None:
        self.sim = context.stage("simulator")
        self.mapper = context.stage("mapper")

    def reset(self, episode):
        self.mapper.update(self.sim.observe())
        return SkillResult("success", "looked around", low_level_steps=36)

    def execute(self, action, scene_graph):
        if action.name != "explore":
            return SkillResult("invalid_argument", f"{action.name} is not supported here")
        before = self.sim.robot_pose()
        self.sim.set_robot_pose(Pose2D(before.x + ROOM_SPACING, 0.0, 0.0))
        self.mapper.update(self.sim.observe())
        return SkillResult("success", "", low_level_steps=STEPS_PER_ROOM, distance=ROOM_SPACING,
                           trajectory=[self.sim.robot_pose().xy], state_changed=True)


class EchoLLM:
    def __init__(self, config, context) -> None:
        pass

    def complete(self, messages, *, grammar=None, tag=""):
        from momallm_pipeline.hookspecs import LLMReply

        return LLMReply(text="Command: done()", model="echo")


def _impl(name, factory, schema=PlainConfig):
    return [StageImpl(name=name, factory=factory, schema=schema, description="test world")]


class LineWorldPlugin:
    """All stages of the line world, as one plugin object."""

    @hookimpl
    def momallm_simulators(self):
        return _impl("test_line", LineWorld, LineWorldConfig)

    @hookimpl
    def momallm_mappers(self):
        return _impl("test_line", LineMapper)

    @hookimpl
    def momallm_graph_builders(self):
        return _impl("test_line", LineGraph)

    @hookimpl
    def momallm_room_segmenters(self):
        return _impl("test_line", LineSegmenter)

    @hookimpl
    def momallm_room_classifiers(self):
        return _impl("test_line", LineClassifier)

    @hookimpl
    def momallm_prompt_encoders(self):
        return _impl("test_line", LineEncoder)

    @hookimpl
    def momallm_planners(self):
        return _impl("test_line", WalkPlanner)

    @hookimpl
    def momallm_skill_executors(self):
        return _impl("test_line", LineSkills)

    @hookimpl
    def momallm_llm_backends(self):
        return _impl("test_line", EchoLLM)


GROUPS = ("simulator", "mapper", "graph_builder", "room_segmenter", "room_classifier",
          "prompt_encoder", "planner", "skills", "llm")


def write_conf(root: Path) -> Path:
    """Config files selecting the line world in every group, under ``root``."""
    for group in GROUPS:
        (root / group).mkdir(parents=True, exist_ok=True)
        (root / group / "test_line.yaml").write_text(
            "defaults:\n  - test_line_schema\n  - _self_\nimpl: test_line\n", encoding="utf-8")
    return root


def overrides(conf_root: Path, *extra: str) -> list[str]:
    return [f"hydra.searchpath=[file://{conf_root}]", *(f"{g}=test_line" for g in GROUPS),
            "output.progress=off", *extra]
