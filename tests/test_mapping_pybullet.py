"""The mapper and skills in the real pybullet apartments: map accuracy against the simulator's
true occupancy, and a door opened by the skills becoming passable in the map."""

from __future__ import annotations

import numpy as np
import pytest
from mapping_synth import one_room_scene_graph
from omegaconf import OmegaConf

from momallm_pipeline.config import TaskConfig
from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, Action, Pose2D
from momallm_pipeline.hookspecs import StageContext
from momallm_pipeline_plugins.common import navigation as nav
from momallm_pipeline_plugins.mapper.voxel_bev import VoxelBEVConfig, VoxelBEVMapper
from momallm_pipeline_plugins.simulator.bullet_backend import PybulletSimulator
from momallm_pipeline_plugins.simulator.pybullet import PybulletConfig
from momallm_pipeline_plugins.skills.default import DefaultSkills, DefaultSkillsConfig


@pytest.fixture(scope="module")
def world():
    cfg = OmegaConf.structured(PybulletConfig)
    cfg.occupancy_zmin, cfg.occupancy_zmax = 0.05, 1.0  # the mapper's default height band
    sim = PybulletSimulator(cfg)
    task = OmegaConf.structured(TaskConfig)
    task.scene_set, task.scenes, task.episodes_per_scene = "igibson_like", ["Wainscott_0"], 1
    episode = sim.episodes(task, 0)[0]
    sim.reset(episode)
    yield sim, episode
    sim.shutdown()


def resample(state, frame) -> np.ndarray:
    """The mapper's BEV looked up at the centres of another grid's cells."""
    ii, jj = np.mgrid[0:frame.shape[0], 0:frame.shape[1]]
    cells = state.frame.to_cell(frame.to_world(np.stack([ii, jj], -1).reshape(-1, 2)))
    inside = state.frame.contains(cells)
    out = np.zeros(len(cells), np.uint8)
    out[inside] = state.occupancy[cells[inside, 0], cells[inside, 1]]
    return out.reshape(frame.shape)


def test_bev_after_exploring_a_room_matches_true_occupancy(world):
    sim, episode = world
    sim.reset(episode)
    mapper = VoxelBEVMapper(OmegaConf.structured(VoxelBEVConfig))
    mapper.reset(episode)
    room = next(r for r in sim.world.layout.rooms
                if r.xmin <= episode.start.x <= r.xmax and r.ymin <= episode.start.y <= r.ymax)
    rng = np.random.default_rng(0)
    spots = [episode.start]
    while len(spots) < 5:  # look around from a few free places of the start room
        p = Pose2D(rng.uniform(room.xmin + 0.4, room.xmax - 0.4), rng.uniform(room.ymin + 0.4, room.ymax - 0.4))
        if sim.set_robot_pose(p):
            spots.append(p)
    for p in spots:
        for yaw in np.linspace(0, 2 * np.pi, 12, endpoint=False):
            sim.set_robot_pose(Pose2D(p.x, p.y, float(yaw)), check_collision=False)
            mapper.update(sim.observe())
    truth, frame = sim.true_occupancy()
    mine = resample(mapper.state, frame)
    explored = mine != UNEXPLORED
    for state in (FREE, OCCUPIED):
        a, b = (mine == state) & explored, (truth == state) & explored
        iou = (a & b).sum() / (a | b).sum()
        assert iou >= 0.9, (state, iou)
    # The room itself was covered: most of its true free floor is explored.
    ii, jj = np.mgrid[0:frame.shape[0], 0:frame.shape[1]]
    xy = frame.to_world(np.stack([ii, jj], -1))
    in_room = (xy[..., 0] > room.xmin) & (xy[..., 0] < room.xmax) & (xy[..., 1] > room.ymin) & (xy[..., 1] < room.ymax)
    assert explored[in_room & (truth == FREE)].mean() > 0.9


def test_skills_open_a_real_door_and_the_map_lets_a_path_through(world):
    sim, episode = world
    sim.reset(episode)
    mapper = VoxelBEVMapper(OmegaConf.structured(VoxelBEVConfig))
    mapper.reset(episode)
    stages = {"simulator": sim, "mapper": mapper}
    ctx = StageContext(root_config=OmegaConf.create({}), run_dir=None, hooks=None, stage=stages.__getitem__)
    skills = DefaultSkills(OmegaConf.structured(DefaultSkillsConfig), ctx)
    skills.reset(episode)
    doors = {i: o for i, o in mapper.state.objects.items() if o.kind == "door" and not o.is_open}
    assert doors, "the start room shows a closed door"
    iid = min(doors, key=lambda i: sim.robot_pose().distance_to(*doors[i].position[:2]))
    before = mapper.state.frame.to_world(doors[iid].footprint)
    result = skills.execute(Action("go_to_and_open", "room", "door", target_id=iid), one_room_scene_graph(mapper.state))
    assert result.status == "success", result.reason
    assert sim.world.instances[iid].is_open and mapper.state.objects[iid].is_open
    # The leaf went into the room the layout hangs the door for (the skill stood clear of
    # its sweep, so it did not have to swing the other way, e.g. into a corridor).
    door = sim.world.instances[iid].door
    boxes = sim.world.boxes()
    leaf = boxes["centre"][np.nonzero(boxes["uid"] == sim.world.instances[iid].uid)[0][0], :2]
    into = np.asarray(sim.world.layout.room(door.swing_into).center)
    assert np.dot(leaf - np.asarray(door.center), into - np.asarray(door.center)) > 0
    st = mapper.state
    cells = st.frame.to_cell(before)
    assert (st.occupancy[cells[:, 0], cells[:, 1]] != OCCUPIED).mean() > 0.8
    # Through the doorway on known free cells: from the start to where the robot stepped.
    known = nav.build_cost_map(st.occupancy, st.frame, nav.CostParams(unexplored_cost=np.inf))
    path = nav.astar(known, tuple(st.frame.to_cell(episode.start.xy)), tuple(st.frame.to_cell(sim.robot_pose().xy)))
    assert path is not None
    assert not np.any(st.occupancy[path[:, 0], path[:, 1]] == OCCUPIED)
