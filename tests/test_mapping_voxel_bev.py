"""mapper=voxel_bev on ray-cast box worlds with known geometry."""

from __future__ import annotations

import numpy as np
import pytest
from mapping_synth import Box, intrinsics, render, room_with_door, true_occupancy
from omegaconf import OmegaConf

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, EpisodeSpec, Pose2D
from momallm_pipeline_plugins.common import navigation as nav
from momallm_pipeline_plugins.mapper.voxel_bev import VoxelBEVConfig, VoxelBEVMapper

K = intrinsics(96)
DOOR = 7


def make_mapper(**overrides) -> VoxelBEVMapper:
    cfg = OmegaConf.merge(OmegaConf.structured(VoxelBEVConfig), overrides)
    return VoxelBEVMapper(cfg)


def episode(x: float, y: float) -> EpisodeSpec:
    return EpisodeSpec(episode_id="t", scene="boxes", target="mug", seed=0, start=Pose2D(x, y, 0.0))


def look_around(mapper, boxes, spots, n=12):
    for x, y in spots:
        for yaw in np.linspace(0, 2 * np.pi, n, endpoint=False):
            mapper.update(render(boxes, Pose2D(x, y, float(yaw)), K))
    return mapper.state


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


def test_bev_matches_true_occupancy_over_explored_area():
    boxes, floor = room_with_door()
    mapper = make_mapper()
    mapper.reset(episode(2.0, 2.0))
    state = look_around(mapper, boxes, [(2.0, 2.0), (1.0, 1.5), (3.0, 3.0)])
    truth = true_occupancy(boxes, state.frame, floor)
    explored = state.occupancy != UNEXPLORED
    free_iou = iou((state.occupancy == FREE) & explored, (truth == FREE) & explored)
    occ_iou = iou((state.occupancy == OCCUPIED) & explored, (truth == OCCUPIED) & explored)
    assert free_iou >= 0.9 and occ_iou >= 0.9, (free_iou, occ_iou)
    # The first room is essentially fully explored: its floor is known almost everywhere.
    room1 = np.zeros_like(explored)
    c0 = state.frame.to_cell((floor[0] + 0.2, floor[1] + 0.2))
    c1 = state.frame.to_cell((floor[0] + 3.8, floor[1] + 3.8))
    room1[c0[0]:c1[0], c0[1]:c1[1]] = True
    assert explored[room1 & (truth == FREE)].mean() > 0.95
    # Nothing beyond the closed door and the walls was seen.
    far = state.frame.to_cell((floor[0] + 6.0, floor[1] + 2.0))
    assert state.occupancy[far[0], far[1]] == UNEXPLORED
    assert state.explored_area == pytest.approx(explored.sum() * 0.075 ** 2)


def test_incremental_update_equals_full_rebuild():
    boxes, _ = room_with_door()
    mapper = make_mapper()
    mapper.reset(episode(2.0, 2.0))
    state = look_around(mapper, boxes, [(2.0, 2.0), (1.2, 2.8)], n=8)
    grid = mapper.grid
    ci, cj = np.mgrid[0:grid.shape[0], 0:grid.shape[1]]
    cols = np.stack([ci.ravel() + grid.x0, cj.ravel() + grid.y0], axis=-1)
    from momallm_pipeline_plugins.mapper.voxel_store import pack_columns

    _, top = mapper.store.column_top(pack_columns(cols[:, 0], cols[:, 1]), *mapper._iz_band)
    rebuilt = np.where(grid.floor_seen.ravel(), FREE, UNEXPLORED)
    rebuilt[top != -2] = OCCUPIED
    assert np.array_equal(rebuilt.reshape(grid.shape), state.occupancy)


def test_seen_rule_and_closest_viewpoint():
    boxes, _ = room_with_door()
    mapper = make_mapper()
    mapper.reset(episode(3.0, 1.0))
    far_obs = render(boxes, Pose2D(3.3, 0.7, np.pi * 0.75), K)
    mug_px = int((far_obs.instance == 5).sum())
    assert 0 < mug_px <= 50  # a small object with few pixels ...
    mapper.update(far_obs)
    objects = mapper.state.objects
    assert 5 in objects and objects[5].category == "mug"  # ... still counts (any pixel rule)
    first = objects[5].viewpoint_distance
    mapper.update(render(boxes, Pose2D(2.4, 2.4, np.pi * 0.6), K))
    objects = mapper.state.objects
    assert objects[5].viewpoint == pytest.approx((2.4, 2.4))
    assert objects[5].viewpoint_distance < first
    assert objects[5].max_pixels > mug_px

    # A large object seen with <= 50 pixels is not yet seen.
    strict = make_mapper(min_pixels=10_000)
    strict.reset(episode(2.0, 2.0))
    strict.update(render(boxes, Pose2D(2.4, 2.4, np.pi * 0.6), K))
    assert 3 not in strict.state.objects and 5 in strict.state.objects


def test_open_door_clears_its_voxels_and_lets_a_path_through():
    boxes, floor = room_with_door()
    mapper = make_mapper()
    mapper.reset(episode(2.5, 2.0))
    spot = Pose2D(3.0, 2.0 + floor[1], 0.0)
    state = look_around(mapper, boxes, [(2.5, 2.0), (3.0, 2.0)], n=8)
    door = state.objects[DOOR]
    assert len(door.footprint) >= 8 and not door.is_open
    assert np.all(state.occupancy[door.footprint[:, 0], door.footprint[:, 1]] == OCCUPIED)

    known_only = nav.CostParams(unexplored_cost=np.inf)
    goal_xy = (floor[0] + 5.5, floor[1] + 2.0)

    def path_through(st):
        cost = nav.build_cost_map(st.occupancy, st.frame, known_only)
        a = tuple(st.frame.to_cell((spot.x, spot.y)))  # the grid may have grown: convert anew
        b = tuple(st.frame.to_cell(goal_xy))
        return nav.astar(cost, a, b) if st.frame.contains(np.array(b)) else None

    assert path_through(state) is None

    # Open it: the door leaf swings into the second room.
    opened = [b for b in boxes if b.instance_id != DOOR]
    x = (door.position[0])
    opened.append(Box((x + 0.05, floor[1] + 1.5, 0.01), (x + 1.0, floor[1] + 1.54, 2.0), DOOR, "door", "door",
                      True, True))
    old_cells = door.footprint.copy()
    mapper.forget_instance(DOOR)
    assert np.all(mapper.state.occupancy[old_cells[:, 0], old_cells[:, 1]] != OCCUPIED)
    mapper.update(render(opened, spot, K))
    state = mapper.state
    assert state.objects[DOOR].is_open
    assert (state.occupancy[old_cells[:, 0], old_cells[:, 1]] == FREE).mean() > 0.8
    path = path_through(state)
    assert path is not None
    assert not np.any(state.occupancy[path[:, 0], path[:, 1]] == OCCUPIED)

    # Close it again: after forgetting and re-observing, the doorway is a wall once more.
    mapper.forget_instance(DOOR)
    mapper.update(render(boxes, spot, K))
    state = mapper.state
    assert not state.objects[DOOR].is_open
    assert (state.occupancy[old_cells[:, 0], old_cells[:, 1]] == OCCUPIED).mean() > 0.8
    assert path_through(state) is None


def test_grid_grows_and_keeps_world_alignment():
    boxes, floor = room_with_door()
    mapper = make_mapper(initial_extent=1.0, grow_margin=0.5)
    mapper.reset(episode(0.6, 0.6))
    small = mapper.state.frame
    state = look_around(mapper, boxes, [(1.0, 1.0)], n=6)
    assert state.frame.shape[0] > small.shape[0] and state.frame.shape[1] > small.shape[1]
    reference = make_mapper()
    reference.reset(episode(0.6, 0.6))
    ref = look_around(reference, boxes, [(1.0, 1.0)], n=6)
    # The same world points are in the same state in both grids.
    xy = np.stack(np.meshgrid(np.linspace(0.1, 3.9, 40), np.linspace(0.1, 3.9, 40)), -1).reshape(-1, 2)
    ca, cb = state.frame.to_cell(xy), ref.frame.to_cell(xy)
    assert np.array_equal(state.occupancy[ca[:, 0], ca[:, 1]], ref.occupancy[cb[:, 0], cb[:, 1]])


def test_frontiers_and_robot_footprint():
    boxes, _ = room_with_door()
    mapper = make_mapper()
    mapper.reset(episode(2.0, 2.0))
    state = mapper.state
    c = state.frame.to_cell((2.0, 2.0))
    assert state.occupancy[c[0], c[1]] == FREE  # the robot stands on free floor before any frame
    mapper.update(render(boxes, Pose2D(2.0, 2.0, 0.0), K))
    state = mapper.state
    assert state.frontiers, "a single frame leaves frontiers at the edges of its view"
    for f in state.frontiers:
        cell = state.frame.to_cell(f.point)
        assert state.occupancy[cell[0], cell[1]] == FREE
    assert state.robot_pose == Pose2D(2.0, 2.0, 0.0)
