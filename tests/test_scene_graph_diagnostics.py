"""Diagnostics against ground truth, on hand-built scene graphs with known answers."""

from __future__ import annotations

import dataclasses

import networkx as nx
import pytest
from scene_synth import apartment

from momallm_pipeline.data import NavGraph, Pose2D, RobotState, Room, SceneGraph, SceneObject
from momallm_pipeline.diagnostics import KEYS, compute_diagnostics, normalise_label


def two_room_apartment():
    """Two 40x40-cell rooms (3 m square) joined by a doorway in the middle of their wall."""
    apt = apartment({0: (4, 4, 44, 44), 1: (46, 4, 86, 44)}, (90, 48))
    apt.add_door(0, 1, 24)
    apt.room_types = {0: "living_room", 1: "corridor"}
    return apt


def graph_for(apt, nodes: dict[int, tuple[tuple[int, int], int]], labels: dict[int, str],
              objects: dict[int, int] | None = None, with_map: bool = True) -> SceneGraph:
    """``nodes``: node id -> (cell, predicted room). Nodes of one room are chained."""
    g = nx.Graph()
    for n, (cell, _) in nodes.items():
        g.add_node(n, pos=apt.world(*cell), cell=cell)
    ids = sorted(nodes)
    for a, b in zip(ids, ids[1:]):
        g.add_edge(a, b, length=1.0)
    rooms = {}
    for rid, label in labels.items():
        members = [n for n, (_, r) in nodes.items() if r == rid]
        rooms[rid] = Room(rid, label, members, apt.world(*nodes[members[0]][0]))
    objs = {}
    for oid, rid in (objects or {}).items():
        o = apt.objects[oid]
        objs[oid] = SceneObject(oid, o.category, o.kind, rid, o.position)
    return SceneGraph(rooms=rooms, objects=objs, doors={}, frontiers=[],
                      robot=RobotState(Pose2D(0, 0), None), nav_graph=NavGraph(g, apt.frame),
                      map_state=apt.map_state() if with_map else None,
                      node_room={n: r for n, (_, r) in nodes.items()})


@pytest.mark.parametrize("with_map", [True, False], ids=["cells", "nodes"])
def test_perfect_segmentation(with_map):
    apt = two_room_apartment()
    apt.add_object(1, (10, 10), (20, 20), room=0)
    apt.add_object(2, (70, 30), (60, 20), room=1)
    sg = graph_for(apt, {0: ((24, 20), 0), 1: ((24, 28), 0), 2: ((66, 20), 1), 3: ((66, 28), 1)},
                   {0: "living room", 1: "hallway"}, objects={1: 0, 2: 1}, with_map=with_map)
    d = compute_diagnostics(sg, apt.ground_truth())
    assert d["diagnostic_units"] == ("cells" if with_map else "nodes")
    assert d["room_purity"] == 1.0 and d["room_coverage"] == 1.0
    assert d["over_segmented"] == 0 and d["under_segmented"] == 0
    assert d["object_room_accuracy"] == 1.0
    assert d["room_label_accuracy"] == 1.0  # "hallway" is a corridor


def test_merged_rooms_are_under_segmented():
    apt = two_room_apartment()
    sg = graph_for(apt, {0: ((24, 24), 0), 1: ((66, 24), 0)}, {0: "living room"})
    d = compute_diagnostics(sg, apt.ground_truth())
    assert d["room_purity"] == pytest.approx(0.5)
    assert d["room_coverage"] == pytest.approx(1.0)
    assert d["under_segmented"] == 1 and d["over_segmented"] == 0
    assert d["predicted_rooms"] == 1 and d["true_rooms_explored"] == 2


def test_split_room_is_over_segmented():
    apt = two_room_apartment()
    # Room 0 split into a left and a right half (nodes at i=14 and i=34, boundary at i=24).
    sg = graph_for(apt, {0: ((14, 24), 0), 1: ((34, 24), 1), 2: ((56, 24), 2)},
                   {0: "living room-1", 1: "living room-2", 2: "kitchen"})
    d = compute_diagnostics(sg, apt.ground_truth())
    assert d["room_purity"] == pytest.approx(1.0)
    # Room 0's best predicted room holds half of it: coverage = (800 + 1600) / 3200.
    assert d["room_coverage"] == pytest.approx(0.75, abs=0.01)
    assert d["over_segmented"] == 1 and d["under_segmented"] == 0
    assert d["room_label_accuracy"] == pytest.approx(2 / 3)  # both halves are living rooms; kitchen is wrong


def test_object_accuracy_counts_wrong_and_missing_rooms_and_skips_doors():
    apt = two_room_apartment()
    apt.add_object(1, (10, 10), (20, 20), room=0)
    apt.add_object(2, (12, 12), (20, 20), room=0)
    apt.add_object(3, (70, 30), (60, 20), room=1)
    apt.add_object(4, (72, 30), (60, 20), room=1)
    sg = graph_for(apt, {0: ((24, 24), 0), 1: ((66, 24), 1)}, {0: "a", 1: "b"},
                   objects={1: 0, 2: 1, 3: 1, 4: None})
    door = next(o for o in apt.objects.values() if o.kind == "door")
    sg.objects[door.instance_id] = SceneObject(door.instance_id, "door", "door", 0, door.position, state="closed")
    d = compute_diagnostics(sg, apt.ground_truth())
    assert d["object_room_accuracy"] == pytest.approx(0.5)  # 1 and 3 right; 2 wrong; 4 unplaced


def test_small_glimpses_of_a_true_room_do_not_count():
    apt = two_room_apartment()
    apt.occupancy[50:86, 4:44] = 0  # room 1 barely seen: only 4 columns of cells beyond the door
    sg = graph_for(apt, {0: ((24, 24), 0)}, {0: "living room"})
    d = compute_diagnostics(sg, apt.ground_truth())
    assert d["true_rooms_explored"] == 1 and d["under_segmented"] == 0 and d["room_purity"] == 1.0


def test_nothing_to_score_gives_none():
    apt = two_room_apartment()
    assert compute_diagnostics(None, apt.ground_truth()) == {k: None for k in KEYS}
    empty = graph_for(apt, {0: ((24, 24), 0)}, {0: "x"})
    empty = dataclasses.replace(empty, rooms={}, node_room={})
    d = compute_diagnostics(empty, apt.ground_truth())
    assert all(d[k] is None for k in KEYS)


def test_label_normalisation():
    assert normalise_label("Living_Room-2") == "living room"
    assert normalise_label("child's room") == normalise_label("childs_room")
    assert normalise_label("Hallway-1") == "corridor"
    assert normalise_label("bedroom") != normalise_label("bathroom")
