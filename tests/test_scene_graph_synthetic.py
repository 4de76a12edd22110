"""Scene graph on hand-built maps with known answers: rooms, links, object assignment,
frontier semantics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf
from scene_synth import apartment, grid_apartment

from momallm_pipeline.data import FREE, OCCUPIED, UNEXPLORED
from momallm_pipeline_plugins.common.frontier_semantics import frontier_kinds
from momallm_pipeline_plugins.common.frontiers import detect_frontiers
from momallm_pipeline_plugins.graph_builder.voronoi import build_voronoi_graph
from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter


def scene_graph(apt, **overrides):
    ms = apt.map_state()
    seg = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig(**overrides)))
    return seg.segment(ms, build_voronoi_graph(ms))


def true_room_of_cell(apt, cell):
    for rid, (i0, j0, i1, j1) in apt.rooms.items():
        if i0 <= cell[0] < i1 and j0 <= cell[1] < j1:
            return rid
    return None


def room_truth(apt, sg):
    """Predicted room id -> the true room holding all its nodes (asserts there is one)."""
    out = {}
    for rid, room in sg.rooms.items():
        truths = {true_room_of_cell(apt, sg.nav_graph.graph.nodes[n]["cell"]) for n in room.nodes}
        truths.discard(None)
        assert len(truths) == 1, f"predicted room {rid} spans true rooms {truths}"
        out[rid] = truths.pop()
    return out


def check_rooms_and_links(apt, sg):
    truth = room_truth(apt, sg)
    assert sorted(truth.values()) == sorted(apt.rooms), "one predicted room per true room"
    links = {tuple(sorted((truth[a], truth[b]))) for a, b in sg.room_links}
    assert links == apt.links
    for door in sg.doors.values():
        assert len(door.rooms) == 2
    return truth


def test_two_rooms_one_door_become_two_rooms():
    apt = apartment({0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}, (114, 68))
    did = apt.add_door(0, 1, 34)
    sg = scene_graph(apt)
    truth = check_rooms_and_links(apt, sg)
    assert sg.cut_edges, "the doorway edge is cut"
    assert {truth[r] for r in sg.doors[did].rooms} == {0, 1}
    assert sg.robot.room_id is not None and truth[sg.robot.room_id] == 0


def test_long_corridor_with_three_doors():
    # A 1.2 m corridor along the bottom with three rooms above it, one door each.
    apt = apartment({0: (4, 4, 142, 20), 1: (4, 22, 48, 72), 2: (50, 22, 94, 72), 3: (96, 22, 142, 72)},
                    (146, 76))
    doors = {r: apt.add_door(0, r, at) for r, at in ((1, 26), (2, 72), (3, 119))}
    sg = scene_graph(apt)
    truth = check_rooms_and_links(apt, sg)
    corridor = [rid for rid, t in truth.items() if t == 0]
    assert len(corridor) == 1, "the doors along the corridor do not split it"
    for r, did in doors.items():
        assert {truth[x] for x in sg.doors[did].rooms} == {0, r}


@pytest.mark.parametrize("stacked", [False, True], ids=["wall along j", "wall along i"])
def test_open_leaf_beside_the_doorway_still_separates_the_rooms(stacked):
    # A mapper puts an open door at its leaf's centre, half a width into the room: the
    # doorway is found again from the leaf's footprint.
    rooms = {0: (4, 4, 40, 64), 1: (4, 66, 40, 110)} if stacked else {0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}
    apt = apartment(rooms, (44, 114) if stacked else (114, 68))
    did = apt.add_door(0, 1, 22 if stacked else 34, swung=True)
    doorway = apt.world(21.5, 64.5) if stacked else apt.world(54.5, 33.5)
    leaf = apt.objects[did].position
    assert np.hypot(leaf[0] - doorway[0], leaf[1] - doorway[1]) > 0.5
    found = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig()))._door_points(
        apt.map_state(), {did: apt.objects[did]})[did]
    assert np.hypot(found[0] - doorway[0], found[1] - doorway[1]) < 0.1
    check_rooms_and_links(apt, scene_graph(apt))
    assert len(scene_graph(apt, door_anchor="position").rooms) != 2, "the leaf's centre is the wrong place"


@pytest.mark.parametrize("unseen_wall,leaf_gap", [(True, 0), (False, 1)], ids=["unseen wall row", "leaf off wall"])
def test_doorway_found_despite_an_unseen_wall_row_or_a_leaf_off_the_wall(unseen_wall, leaf_gap):
    # As real maps show it: the wall row next to the hinge was never seen (unexplored is
    # neither wall nor floor), or the leaf stands a cell off the wall face.
    apt = apartment({0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}, (114, 68))
    did = apt.add_door(0, 1, 34, swung=True)
    door = apt.objects[did]
    occ = apt.occupancy
    if unseen_wall:
        occ[55, 20:28] = UNEXPLORED  # one of the two wall rows, beyond the hinge
    occ[door.footprint[:, 0], door.footprint[:, 1]] = FREE
    door.footprint = door.footprint + np.array([leaf_gap, 0])
    occ[door.footprint[:, 0], door.footprint[:, 1]] = OCCUPIED
    found = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig()))._door_points(
        apt.map_state(), {did: door})[did]
    doorway = apt.world(54.5, 33.5)
    assert np.hypot(found[0] - doorway[0], found[1] - doorway[1]) < 0.2  # ~1 sigma; the leaf's gap shows
    check_rooms_and_links(apt, scene_graph(apt))


def test_doors_without_doorways_do_not_link_rooms():
    # A closed door is a wall on the map: the rooms stay apart, the door is an object.
    apt = apartment({0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}, (114, 68))
    did = apt.add_door(0, 1, 34, is_open=False)
    sg = scene_graph(apt)
    assert sg.room_links == set()
    assert sg.objects[did].kind == "door" and sg.objects[did].state == "closed"
    assert sg.doors[did].rooms == (sg.objects[did].room_id,)


def test_object_behind_wall_goes_to_the_room_it_was_seen_from():
    # A wide room next to a narrow corridor; the door between them is at the far end. An
    # object against the shared wall is nearer the corridor's graph nodes than its own
    # room's, but was seen from inside its own room.
    apt = apartment({0: (4, 4, 58, 74), 1: (60, 4, 74, 74)}, (78, 78))
    apt.add_door(0, 1, 66)
    apt.add_object(1, cell=(56, 30), viewpoint_cell=(36, 30), room=0)
    apt.add_object(2, cell=(62, 20), viewpoint_cell=(67, 40), room=1)  # an easy one in the corridor
    by_view = scene_graph(apt, object_assignment="viewpoint")
    by_near = scene_graph(apt, object_assignment="nearest")
    tv, tn = room_truth(apt, by_view), room_truth(apt, by_near)
    assert tv[by_view.objects[1].room_id] == 0
    assert tn[by_near.objects[1].room_id] == 1, "nearest-node assignment pulls it through the wall"
    assert tv[by_view.objects[2].room_id] == 1 and tn[by_near.objects[2].room_id] == 1


def test_object_seen_through_a_doorway_lands_on_the_far_side():
    apt = apartment({0: (4, 4, 54, 64), 1: (56, 4, 110, 64)}, (114, 68))
    apt.add_door(0, 1, 34)
    apt.add_object(7, cell=(75, 34), viewpoint_cell=(30, 34), room=1)
    sg = scene_graph(apt)
    assert room_truth(apt, sg)[sg.objects[7].room_id] == 1


def test_hole_filling_tells_interior_patch_from_doorway_to_new_space():
    apt = apartment({0: (4, 4, 64, 54)}, (90, 60))
    occ = apt.occupancy
    occ[20:30, 20:30] = UNEXPLORED  # a patch the camera never saw, inside the room
    occ[4:12, 4:12] = UNEXPLORED  # an unseen corner, against the walls
    occ[64:66, 24:36] = FREE  # a doorway in the east wall
    occ[66:70, 24:36] = FREE  # a glimpse of floor beyond it; past that, unexplored
    frontiers = detect_frontiers(occ, apt.frame)
    kinds = frontier_kinds(occ, frontiers)
    by_place = {}
    for f, k in zip(frontiers, kinds):
        i, j = f.cells.mean(axis=0)
        place = "door" if i > 63 else ("corner" if i < 14 and j < 14 else "patch")
        by_place.setdefault(place, set()).add(k)
    assert by_place == {"door": {"leading_out"}, "corner": {"within_room"}, "patch": {"within_room"}}
    sg = scene_graph(apt)
    assert {f.kind for f in sg.frontiers} == {"leading_out", "within_room"}
    (rid,) = sg.rooms
    assert all(f.room_id == rid for f in sg.frontiers)
    assert sg.rooms[rid].has_unexplored


def test_a_diagonal_gap_in_a_wall_does_not_make_a_patch_lead_out():
    # Hole filling joins unexplored cells by edges only: a chain of unseen cells that
    # reaches the outside only through diagonal steps between wall cells is a hole.
    apt = apartment({0: (4, 4, 40, 40)}, (46, 46))  # walls occupy i, j in [2, 4)
    occ = apt.occupancy
    occ[4:10, 4:10] = UNEXPLORED  # an unseen corner against the walls
    occ[3, 3] = UNEXPLORED  # the wall cells on the corner's diagonal were never seen
    occ[2, 2] = UNEXPLORED
    assert occ[2, 3] == OCCUPIED and occ[3, 2] == OCCUPIED and occ[1, 2] == UNEXPLORED
    assert frontier_kinds(occ, detect_frontiers(occ, apt.frame)) == ["within_room"]


ROOM_SIDES = st.integers(min_value=34, max_value=60)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(widths=st.lists(ROOM_SIDES, min_size=1, max_size=3), heights=st.lists(ROOM_SIDES, min_size=1, max_size=3),
       data=st.data())
def test_random_grid_apartments_are_segmented_into_their_rooms(widths, heights, data):
    """Any grid of rooms joined by a spanning set of doors at random places along the
    walls: one room per true room and exactly the door links."""
    if len(widths) * len(heights) < 2:
        widths = widths + [40]
    cols = len(widths)
    pairs = []
    for r in range(len(heights)):
        for c in range(cols):
            k = r * cols + c
            if c + 1 < cols:
                pairs.append((k, k + 1))
            if r + 1 < len(heights):
                pairs.append((k, k + cols))
    # Keep a spanning tree plus a random subset of the other walls.
    keep = set()
    parent = list(range(cols * len(heights)))

    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x

    order = data.draw(st.permutations(pairs))
    for a, b in order:
        if find(a) != find(b):
            parent[find(a)] = find(b)
            keep.add((a, b))
        elif data.draw(st.booleans()):
            keep.add((a, b))
    door_at = {p: data.draw(st.floats(min_value=0.0, max_value=1.0)) for p in sorted(keep)}
    apt = grid_apartment(widths, heights, door_at)
    sg = scene_graph(apt)
    check_rooms_and_links(apt, sg)


def test_empty_map_gives_an_empty_scene_graph():
    apt = apartment({0: (4, 4, 40, 40)}, (46, 46))
    apt.occupancy[:] = UNEXPLORED
    sg = scene_graph(apt)
    assert sg.rooms == {} and sg.frontiers == [] and sg.robot.room_id is None


@pytest.mark.parametrize("key,value", [("object_assignment", "closest"), ("door_sigma", 0.0),
                                       ("cut_threshold", -1.0), ("door_anchor", "hinge")])
def test_bad_config_values_are_refused_with_the_key_named(key, value):
    cfg = OmegaConf.structured(DoorDensityConfig(**{key: value}))
    with pytest.raises(ValueError, match=key):
        DoorDensitySegmenter(cfg)
