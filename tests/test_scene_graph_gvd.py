"""The GVD skeleton and its sparsification into the navigation graph."""

from __future__ import annotations

import networkx as nx
import numpy as np
from scipy import ndimage
from skimage.morphology import medial_axis as sk_medial_axis

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED, GridFrame, MapState, Pose2D
from momallm_pipeline_plugins.common.medial_axis import medial_axis
from momallm_pipeline_plugins.common.skeleton_graph import largest_component, prune_spurs, sparsify
from momallm_pipeline_plugins.graph_builder.voronoi import build_voronoi_graph


def test_medial_axis_matches_skimage_up_to_tie_breaking():
    rng = np.random.default_rng(3)
    for _ in range(4):
        img = ndimage.binary_opening(rng.random((70, 90)) > 0.3)
        ours, theirs = medial_axis(img), sk_medial_axis(img, rng=0)
        assert not (ours & ~img).any()
        n_ours = ndimage.label(ours, np.ones((3, 3)))[1]
        n_theirs = ndimage.label(theirs, np.ones((3, 3)))[1]
        assert n_ours == n_theirs
        assert abs(int(ours.sum()) - int(theirs.sum())) <= 0.05 * theirs.sum()
    assert (medial_axis(img) == medial_axis(img.copy())).all(), "deterministic"


def test_rectangle_gives_a_spine_with_four_corner_branches():
    img = np.zeros((60, 40), dtype=bool)
    img[5:55, 5:35] = True
    sg = sparsify(largest_component(medial_axis(img)), spacing=8)
    g = nx.Graph()
    g.add_edges_from(map(tuple, sg.edges))
    degree = dict(g.degree)
    ends = sg.pixels[[n for n, d in degree.items() if d == 1]]
    assert len(ends) == 4
    corners = np.array([[5, 5], [5, 34], [54, 5], [54, 34]])
    assert (np.abs(ends[:, None, :] - corners[None]).sum(-1).min(axis=0) <= 3).all()
    assert sum(d == 3 for d in degree.values()) == 2  # the spine's two ends
    assert nx.is_connected(g)


def test_chains_are_resampled_at_the_spacing():
    skel = np.zeros((5, 200), dtype=bool)
    skel[2, 10:190] = True
    sg = sparsify(skel, spacing=20)
    assert len(sg.pixels) == 10  # two ends and 8 samples (179 cells / 20 ~ 9 segments)
    assert np.allclose(sg.lengths.sum(), 179)
    assert sg.lengths.max() - sg.lengths.min() <= 1.0


def test_a_loop_around_an_obstacle_survives():
    img = np.zeros((50, 50), dtype=bool)
    img[5:45, 5:45] = True
    img[20:30, 20:30] = False  # a pillar in the middle
    skel = largest_component(medial_axis(img))
    sg = sparsify(skel, spacing=6)
    g = nx.Graph()
    g.add_edges_from(map(tuple, sg.edges))
    assert len(nx.cycle_basis(g)) == 1


def test_short_spurs_are_pruned_but_a_single_line_is_kept():
    skel = np.zeros((30, 60), dtype=bool)
    skel[15, 5:55] = True
    skel[12:15, 30] = True  # a 3-pixel tick off the middle
    pruned = prune_spurs(skel, min_length=5)
    assert not pruned[12:15, 30].any() and pruned[15, 5:55].all()
    line = np.zeros((30, 60), dtype=bool)
    line[15, 5:9] = True
    assert prune_spurs(line, min_length=10).sum() == 4


def test_graph_stays_on_free_cells_and_off_unexplored_space():
    occ = np.full((80, 60), UNEXPLORED, dtype=np.uint8)
    occ[5:75, 5:55] = OCCUPIED
    occ[7:73, 7:53] = FREE
    occ[40:73, 30:53] = UNEXPLORED  # an unexplored quarter inside
    frame = GridFrame((0.0, 0.0), 0.075, occ.shape)
    ng = build_voronoi_graph(MapState(occ, frame, {}, Pose2D(1, 1)))
    cells = np.array([ng.graph.nodes[n]["cell"] for n in ng.graph])
    assert (occ[cells[:, 0], cells[:, 1]] == FREE).all()
    near_unexplored = ndimage.binary_dilation(occ == UNEXPLORED, iterations=2)
    assert not near_unexplored[cells[:, 0], cells[:, 1]].any(), "the explored border repels the graph"
    for n in ng.graph:
        assert ng.graph.nodes[n]["clearance"] >= 0.15 - 1e-9
    assert nx.is_connected(ng.graph)
