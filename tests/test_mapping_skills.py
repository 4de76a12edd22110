"""skills=default on a ray-cast box world: accounting, doors, close, explore, done, invalid input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mapping_synth import BoxWorld, door_open_pose, intrinsics, one_room_scene_graph, room_with_door
from omegaconf import OmegaConf

from momallm_pipeline.data import (
    FREE,
    OCCUPIED,
    Action,
    EpisodeSpec,
    FrontierNode,
    Pose2D,
    RobotState,
    Room,
    SceneGraph,
    SceneObject,
)
from momallm_pipeline.hookspecs import StageContext
from momallm_pipeline_plugins.common import navigation as nav
from momallm_pipeline_plugins.mapper.voxel_bev import VoxelBEVConfig, VoxelBEVMapper
from momallm_pipeline_plugins.skills.default import DefaultSkills, DefaultSkillsConfig
from momallm_pipeline_plugins.skills.motion import Motion

DOOR, TABLE, CABINET, MUG = 7, 3, 4, 5


def setup(start=Pose2D(2.0, 2.0, 0.0), target="mug", **skill_overrides):
    boxes, floor = room_with_door()
    world = BoxWorld(boxes, start, {DOOR: door_open_pose(boxes)}, k=intrinsics(64))
    mapper = VoxelBEVMapper(OmegaConf.structured(VoxelBEVConfig))
    stages = {"simulator": world, "mapper": mapper}
    ctx = StageContext(root_config=OmegaConf.create({}), run_dir=None, hooks=None, stage=stages.__getitem__)
    cfg = OmegaConf.merge(OmegaConf.structured(DefaultSkillsConfig), skill_overrides)
    skills = DefaultSkills(cfg, ctx)
    ep = EpisodeSpec(episode_id="t", scene="boxes", target=target, seed=0, start=start)
    mapper.reset(ep)
    return world, mapper, skills, ep, floor


def scene_graph(mapper) -> SceneGraph:
    return one_room_scene_graph(mapper.state)


def test_step_accounting_matches_hand_counts_on_a_scripted_route():
    world, mapper, _, _, _ = setup(start=Pose2D(1.0, 1.0, 0.0))
    motion = Motion(world, mapper, step_size=0.1, turn_step_deg=10.0, observe_every=3)
    log = motion.start()
    assert motion.turn_to(math.pi / 2) == "arrived"  # 90 deg = 9 turn steps
    assert motion.drive_to(np.array([1.0, 2.0])) == "arrived"  # 1.0 m = 10 steps, no turn
    assert motion.drive_to(np.array([1.25, 2.0])) == "arrived"  # turn -90 deg = 9, 0.25 m = 3 steps
    motion.interact(30)
    assert log.steps == 9 + 10 + 9 + 3 + 30
    assert log.distance == pytest.approx(1.25)
    assert log.interactions == 1
    assert world.frames == (9 + 10 + 9 + 3) // 3  # one frame every 3 motion steps
    assert log.trajectory[-1] == pytest.approx((1.25, 2.0))
    assert world.pose.yaw == pytest.approx(0.0)


def test_reset_looks_around_with_36_steps_and_maps_the_room():
    world, mapper, skills, ep, _ = setup()
    result = skills.reset(ep)
    assert result.status == "success" and result.low_level_steps == 36 and result.distance == 0.0
    assert world.pose == Pose2D(2.0, 2.0, world.pose.yaw) and abs(nav.wrap_angle(world.pose.yaw)) < 1e-9
    assert {TABLE, CABINET, DOOR} <= set(mapper.state.objects)
    assert mapper.state.explored_area > 8.0


def test_go_to_and_open_a_door_steps_through_and_close_works():
    world, mapper, skills, ep, floor = setup()
    skills.reset(ep)
    door_world = mapper.state.frame.to_world(mapper.state.objects[DOOR].footprint)
    door_xy = mapper.state.objects[DOOR].position[:2]
    result = skills.execute(Action("go_to_and_open", "living room", "door", target_id=DOOR), scene_graph(mapper))
    assert result.status == "success", result.reason
    assert result.interactions == 1 and result.low_level_steps >= 30 + result.distance / 0.1 - 1e-6
    assert next(b for b in world.boxes if b.instance_id == DOOR).is_open
    st = mapper.state
    assert st.objects[DOOR].is_open
    assert world.pose.x > door_xy[0] + 0.3, "the robot stepped through into the second room"
    cells = st.frame.to_cell(door_world)  # the grid may have grown: go through world coordinates
    assert (st.occupancy[cells[:, 0], cells[:, 1]] == FREE).mean() > 0.8
    # The doorway is free in the map and a path through it exists on known-free cells only.
    known = nav.build_cost_map(st.occupancy, st.frame, nav.CostParams(unexplored_cost=np.inf))
    a = tuple(st.frame.to_cell((floor[0] + 2.0, floor[1] + 2.0)))
    b = tuple(st.frame.to_cell((floor[0] + 5.0, floor[1] + 2.0)))
    assert st.occupancy[b] == FREE
    assert nav.astar(known, a, b) is not None

    closed = skills.execute(Action("close", "living room", "door", target_id=DOOR), scene_graph(mapper))
    assert closed.status == "success", closed.reason
    assert not next(b for b in world.boxes if b.instance_id == DOOR).is_open
    st = mapper.state
    assert st.objects[DOOR].is_open is False
    known = nav.build_cost_map(st.occupancy, st.frame, nav.CostParams(unexplored_cost=np.inf))
    a = tuple(st.frame.to_cell((floor[0] + 2.0, floor[1] + 2.0)))
    b = tuple(st.frame.to_cell((floor[0] + 5.0, floor[1] + 2.0)))
    here = tuple(st.frame.to_cell(world.pose.xy))
    # The door is a wall again between the robot's side and the other room.
    assert (nav.astar(known, here, a) is None) != (nav.astar(known, here, b) is None)
    again = skills.execute(Action("close", "living room", "door", target_id=DOOR), scene_graph(mapper))
    assert again.status == "invalid_argument" and again.low_level_steps == 0


def test_invalid_actions_do_not_move():
    world, mapper, skills, ep, _ = setup()
    skills.reset(ep)
    calls, pose = world.set_calls, world.pose
    for action in (Action("navigate", "kitchen", "sofa", invalid_reason="no sofa in the kitchen"),
                   Action("navigate", "living room", "sofa", target_id=999),
                   Action("go_to_and_open", "living room", "table", target_id=TABLE),
                   Action("explore", "attic"),
                   Action("fly")):
        result = skills.execute(action, scene_graph(mapper))
        assert result.status == "invalid_argument" and result.reason
        assert result.low_level_steps == 0 and result.distance == 0.0
    assert world.set_calls == calls and world.pose == pose


def test_navigate_explore_and_done():
    world, mapper, skills, ep, _ = setup(start=Pose2D(3.2, 1.0, 0.0))
    skills.reset(ep)
    sg = scene_graph(mapper)
    nav_result = skills.execute(Action("navigate", "living room", "table", target_id=TABLE), sg)
    assert nav_result.status == "success", nav_result.reason
    table = mapper.state.objects[TABLE]
    assert world.pose.distance_to(*table.position[:2]) <= 1.5 + 0.11
    heading = math.atan2(table.position[1] - world.pose.y, table.position[0] - world.pose.x)
    assert abs(nav.wrap_angle(heading - world.pose.yaw)) <= math.radians(10) + 1e-6
    assert nav_result.low_level_steps >= round(nav_result.distance / 0.1)

    done = skills.execute(Action("done"), scene_graph(mapper))
    assert (done.status == "success") == (MUG in mapper.state.objects)

    sg = scene_graph(mapper)
    assert sg.frontiers, "the room's doorway and corners leave frontiers after one navigate"
    f = sg.frontiers[0]
    res = skills.execute(Action("explore", "living room", target_id=f.frontier_id, point=f.point), sg)
    assert res.status == "success", res.reason
    # The named frontier, or (when it cannot be reached) another one of its room.
    same_room = [g.point for g in sg.frontiers if g.room_id == f.room_id]
    if res.reason == "reached the frontier":
        assert min(world.pose.distance_to(*p) for p in same_room) <= 0.4 + 0.11
    else:  # seen into on the way, or from a step back: that frontier's unexplored space is gone
        assert res.reason in ("explored the frontier on the way", "looked at the frontier from a step back")
        seen_r = float(skills.cfg.frontier_seen_radius)
        assert any(not nav.unexplored_near(mapper.state, p, seen_r) for p in same_room)

    # done fails while no instance of the target category has been seen.
    world2, mapper2, skills2, ep2, _ = setup(target="toaster")
    skills2.reset(ep2)
    assert skills2.execute(Action("done"), scene_graph(mapper2)).status == "failure"

