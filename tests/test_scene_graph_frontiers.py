"""Frontier detection: which cells, how they cluster, the medoid, stable ids."""

from __future__ import annotations

import numpy as np

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, GridFrame
from momallm_pipeline_plugins.common.frontiers import detect_frontiers, frontier_mask

FRAME = GridFrame(origin=(-1.0, 2.0), cell_size=0.1, shape=(60, 40))


def grid():
    occ = np.full(FRAME.shape, UNEXPLORED, dtype=np.uint8)
    occ[10:50, 5:35] = FREE
    return occ


def test_frontier_cells_are_free_cells_touching_unexplored_ones():
    occ = grid()
    occ[10:50, 5] = OCCUPIED  # a wall along one side: no frontier there
    mask = frontier_mask(occ)
    assert (occ[mask] == FREE).all()
    assert not mask[20, 6] and mask[20, 34]
    # Every masked cell has an unexplored 8-neighbour, and every free border cell is masked.
    pad = np.pad(occ == UNEXPLORED, 1)
    near = np.zeros_like(mask)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            near |= pad[1 + di:1 + di + occ.shape[0], 1 + dj:1 + dj + occ.shape[1]]
    assert (mask == ((occ == FREE) & near)).all()


def test_separate_clusters_medoids_and_ids():
    occ = np.full(FRAME.shape, OCCUPIED, dtype=np.uint8)
    occ[5:55, 5:35] = FREE
    occ[20:30, 0:5] = FREE  # a doorway on the low-j side, open to unexplored space
    occ[20:30, 0] = UNEXPLORED
    occ[40:52, 36:] = UNEXPLORED  # unexplored beyond the high-j wall...
    occ[40:52, 35] = FREE  # ...seen through an opening
    occ[30, 20] = UNEXPLORED  # a single unseen cell: an 8-cell ring of frontier around it
    fronts = detect_frontiers(occ, FRAME, min_size=4)
    assert [f.frontier_id for f in fronts] == list(range(len(fronts)))
    assert len(fronts) == 3
    for f in fronts:
        assert (occ[f.cells[:, 0], f.cells[:, 1]] == FREE).all()
        medoid = FRAME.to_cell(f.point)
        assert any((f.cells == medoid).all(axis=1)), "the point is one of the cluster's cells"
    # Raster order of each cluster's first cell: the doorway (i=20) first, then the ring
    # around (30, 20), then the opening at i=40.
    firsts = [tuple(f.cells[0]) for f in fronts]
    assert firsts == sorted(firsts)
    door = fronts[0]
    assert door.size == 10 and FRAME.to_cell(door.point)[0] in (24, 25)
    assert len(detect_frontiers(occ, FRAME, min_size=9)) == 2  # the 8-cell ring is dropped


def test_same_map_same_frontiers():
    occ = grid()
    a = detect_frontiers(occ, FRAME)
    b = detect_frontiers(occ.copy(), FRAME)
    assert [(f.frontier_id, f.point, f.size) for f in a] == [(f.frontier_id, f.point, f.size) for f in b]


def test_medoid_of_a_long_frontier_is_near_its_middle():
    occ = np.full((2000, 3), OCCUPIED, dtype=np.uint8)
    occ[:, 1] = FREE
    occ[:, 2] = UNEXPLORED
    frame = GridFrame(origin=(0.0, 0.0), cell_size=0.05, shape=occ.shape)
    (f,) = detect_frontiers(occ, frame)
    assert f.size == 2000
    assert abs(frame.to_cell(f.point)[0] - 1000) <= 8  # subsampled medoid, within a sample step


def test_nothing_unexplored_means_no_frontiers():
    occ = np.full(FRAME.shape, FREE, dtype=np.uint8)
    assert detect_frontiers(occ, FRAME) == []
