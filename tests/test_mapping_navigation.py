"""Cost map, A*, region search and path helpers of plugins/common/navigation.py."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, GridFrame
from momallm_pipeline_plugins.common import navigation as nav

FRAME = GridFrame(origin=(0.0, 0.0), cell_size=0.1, shape=(40, 40))


def random_grid(seed: int, density: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    grid = rng.choice([FREE, UNEXPLORED, OCCUPIED], size=FRAME.shape, p=[0.7 - density, 0.3, density])
    return grid.astype(np.uint8)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.45),
       a=st.tuples(st.integers(0, 39), st.integers(0, 39)), b=st.tuples(st.integers(0, 39), st.integers(0, 39)))
def test_astar_and_region_paths_never_cross_occupied_cells(seed, density, a, b):
    grid = random_grid(seed, density)
    grid[a] = FREE
    grid[b] = FREE
    cost = nav.build_cost_map(grid, FRAME, nav.CostParams(lethal_radius=0.0))
    path = nav.astar(cost, a, b)
    if path is not None:
        assert tuple(path[0]) == a and tuple(path[-1]) == b
        assert not np.any(grid[path[:, 0], path[:, 1]] == OCCUPIED)
        steps = np.abs(np.diff(path, axis=0))
        assert steps.max(initial=0) <= 1  # 8-connected moves only
        waypoints = nav.shortcut(path, cost)
        for p, q in zip(waypoints, waypoints[1:]):
            seg = nav.segment_cells(p, q)
            assert not np.any(grid[seg[:, 0], seg[:, 1]] == OCCUPIED)
        assert nav.path_length(waypoints, FRAME.cell_size) <= nav.path_length(path, FRAME.cell_size) + 1e-9
    region = np.zeros(FRAME.shape, dtype=bool)
    region[b] = True
    found = nav.path_to_region(cost, a, region)
    assert (found is None) == (path is None)
    if found is not None:
        cells, _ = found
        assert not np.any(grid[cells[:, 0], cells[:, 1]] == OCCUPIED)
        assert tuple(cells[-1]) == b


def test_unreachable_goal_gives_none_and_cost_ordering():
    grid = np.full(FRAME.shape, FREE, np.uint8)
    grid[20, :] = OCCUPIED
    cost = nav.build_cost_map(grid, FRAME)
    assert nav.astar(cost, (5, 5), (35, 5)) is None
    # Unexplored costs more than free; inflated more than unexplored; occupied and the
    # lethal ring around it are impassable.
    grid = np.full(FRAME.shape, FREE, np.uint8)
    grid[:, 30:] = UNEXPLORED
    grid[10, 10] = OCCUPIED
    p = nav.CostParams()
    w = nav.build_cost_map(grid, FRAME, p).weights
    assert w[30, 5] == 1.0
    assert w[30, 35] == p.unexplored_cost
    assert p.lethal_radius < 0.3 < p.inflation_radius
    assert w[10, 13] == p.inflation_cost  # 0.3 m away
    assert np.isinf(w[10, 11]) and np.isinf(w[10, 10])  # 0.1 m away, and the obstacle itself


def test_goal_region_needs_line_of_sight():
    grid = np.full(FRAME.shape, FREE, np.uint8)
    grid[20, 5:35] = OCCUPIED  # a wall at x = 2.0..2.1 m
    cost = nav.build_cost_map(grid, FRAME)
    target = (1.55, 2.0)  # just west of the wall
    region = nav.goal_region(cost, grid, target, radius=1.2)
    cells = np.argwhere(region)
    assert len(cells) > 0
    assert np.all(cells[:, 0] < 20), "cells behind the wall cannot see the target"
    free_side = nav.goal_region(cost, grid, target, radius=1.2, need_line_of_sight=False)
    assert np.any(np.argwhere(free_side)[:, 0] > 20)


def test_path_length_and_poses():
    cells = np.array([[0, 0], [3, 0], [3, 4]])
    assert nav.path_length(cells, 0.1) == pytest.approx(0.7)
    poses = nav.waypoints_to_poses(FRAME.to_world(cells), final_yaw=0.5)
    assert poses[0].yaw == pytest.approx(0.0)
    assert poses[1].yaw == pytest.approx(np.pi / 2)
    assert poses[2].yaw == pytest.approx(0.5)


def test_door_footprint_axes():
    fp = np.stack([np.full(12, 10), np.arange(5, 17)], axis=-1)  # a panel along y
    centre, normal = nav.footprint_axes(fp, FRAME)
    assert abs(normal[0]) == pytest.approx(1.0, abs=1e-6)
    assert centre == pytest.approx(FRAME.to_world(fp).mean(axis=0))
    assert nav.footprint_axes(np.array([[1, 1], [1, 2], [2, 1], [2, 2]]), FRAME) is None


def test_door_standing_cells_outside_both_possible_sweeps():
    """A closed 0.9 m leaf along x at y = 0 (hinge side unknown): the cells kept are farther
    than leaf length + clearance from both of its ends, on both sides."""
    frame = GridFrame(origin=(-3.0, -3.0), cell_size=0.075, shape=(80, 80))
    xs = np.arange(0.0, 0.9 + 1e-9, 0.075)
    fp = np.unique(frame.to_cell(np.stack([xs, np.zeros_like(xs)], -1)), axis=0)
    region = np.ones(frame.shape, dtype=bool)
    clear = nav.outside_door_sweep(region, frame, fp, clearance=0.3)
    pts = frame.to_world(np.argwhere(np.ones(frame.shape, dtype=bool))).reshape(80, 80, 2)
    ends = frame.to_world(fp[[0, -1]])
    reach = float(ends[1, 0] - ends[0, 0]) + 0.3
    d = np.minimum(np.linalg.norm(pts - ends[0], axis=-1), np.linalg.norm(pts - ends[1], axis=-1))
    assert np.array_equal(clear, d >= reach)
    assert clear[tuple(frame.to_cell((0.45, 1.5)))] and clear[tuple(frame.to_cell((0.45, -1.5)))]
    assert not clear[tuple(frame.to_cell((0.45, 0.6)))]  # in front of the door, inside the sweep
    assert nav.outside_door_sweep(region, frame, fp[:2], 0.3) is None  # too small to give an axis
