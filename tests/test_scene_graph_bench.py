"""Every shared/bench apartment: its true rooms, room links matching its doors, objects in
their rooms, frontiers sorted and placed, the robot's room."""

from __future__ import annotations

import os
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from omegaconf import OmegaConf

from momallm_pipeline.data import FREE
from momallm_pipeline.diagnostics import compute_diagnostics
from momallm_pipeline_plugins.common.bench_maps import bench_paths, load_bench_map
from momallm_pipeline_plugins.graph_builder.voronoi import VoronoiConfig, VoronoiGraphBuilder
from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter

BENCH = Path(os.environ.get("MOMALLM_BENCH_DIR",
                            Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "synthetic_bev"))
PATHS = bench_paths(BENCH) if BENCH.is_dir() else []


def test_bench_maps_are_there():
    assert len(PATHS) == 8, f"expected the 8 bench apartments in {BENCH}"


@pytest.fixture(scope="module", params=PATHS, ids=lambda p: p.stem)
def built(request):
    bench = load_bench_map(request.param)
    graph = VoronoiGraphBuilder(OmegaConf.structured(VoronoiConfig())).build(bench.map_state)
    sg = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig())).segment(bench.map_state, graph)
    return bench, sg


def true_of_room(bench, sg):
    """Predicted room -> its true room; asserts each predicted room lies in one true room
    (nodes on the doorway cells between rooms, in no true room, are ignored)."""
    out = {}
    for rid, room in sg.rooms.items():
        cells = np.array([sg.nav_graph.graph.nodes[n]["cell"] for n in room.nodes])
        truth = set(bench.true_room[cells[:, 0], cells[:, 1]].tolist()) - {-1}
        assert len(truth) == 1, f"room {rid} spans true rooms {truth}"
        out[rid] = truth.pop()
    return out


def test_graph_is_one_component_on_free_cells(built):
    bench, sg = built
    g = sg.nav_graph.graph
    assert nx.is_connected(g)
    cells = np.array([g.nodes[n]["cell"] for n in g])
    assert (bench.map_state.occupancy[cells[:, 0], cells[:, 1]] == FREE).all()
    lengths = np.array([d["length"] for *_, d in g.edges(data=True)])
    assert lengths.max() < 1.0, "chains are resampled (~0.6 m)"


def test_rooms_are_the_true_rooms(built):
    bench, sg = built
    truth = true_of_room(bench, sg)
    assert sorted(truth.values()) == list(range(bench.n_rooms))


def test_room_links_match_the_doors(built):
    bench, sg = built
    truth = true_of_room(bench, sg)
    assert {tuple(sorted((truth[a], truth[b]))) for a, b in sg.room_links} == bench.door_links
    for door in sg.doors.values():
        assert door.state == "open"
        joined = tuple(sorted(truth[r] for r in door.rooms))
        exterior = len(joined) == 1 and joined[0] in bench.exterior_door_rooms
        assert joined in bench.door_links or exterior


def test_objects_are_in_their_rooms(built):
    bench, sg = built
    truth = true_of_room(bench, sg)
    placed = [o for o in sg.objects.values() if o.kind != "door"]
    assert len(placed) == len(bench.ground_truth.object_room)
    for o in placed:
        assert truth[o.room_id] == bench.ground_truth.object_room[o.instance_id]
    assert not [o for o in sg.objects.values() if o.kind == "door"], "open doors are links, not contents"


def test_frontiers_are_sorted_and_placed(built):
    bench, sg = built
    truth = true_of_room(bench, sg)
    frame = bench.map_state.frame
    leading = [f for f in sg.frontiers if f.kind == "leading_out"]
    assert len(leading) == 1 and truth[leading[0].room_id] in bench.exterior_door_rooms
    within = [f for f in sg.frontiers if f.kind == "within_room"]
    # The bench leaves an unexplored corner in every third room.
    assert len(within) == len(range(1, bench.n_rooms, 3))
    for f in within:
        cell = frame.to_cell(f.point)
        assert truth[f.room_id] == bench.true_room[cell[0], cell[1]]
        assert sg.rooms[f.room_id].has_unexplored


def test_robot_room_and_diagnostics(built):
    bench, sg = built
    truth = true_of_room(bench, sg)
    cell = bench.map_state.frame.to_cell(bench.map_state.robot_pose.xy)
    assert truth[sg.robot.room_id] == bench.true_room[cell[0], cell[1]]
    d = compute_diagnostics(sg, bench.ground_truth)
    assert d["room_purity"] > 0.99 and d["room_coverage"] > 0.99
    assert d["over_segmented"] == 0 and d["under_segmented"] == 0
    assert d["object_room_accuracy"] == 1.0


def test_path_distance_follows_the_graph(built):
    bench, sg = built
    g = sg.nav_graph.graph
    nodes = sorted(g)
    a, b = nodes[0], nodes[-1]
    pa, pb = g.nodes[a]["pos"], g.nodes[b]["pos"]
    expected = nx.shortest_path_length(g, a, b, weight="length")
    assert sg.path_distance(pa, pb) == pytest.approx(max(expected, float(np.hypot(*np.subtract(pa, pb)))))
    # Through walls the path is longer than the straight line.
    assert sg.path_distance(pa, pb) >= float(np.hypot(*np.subtract(pa, pb)))
