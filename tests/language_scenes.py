"""Hand-built scene graphs for the language-grounding tests and benchmark.

Not a test module: imported by ``tests/test_language_*.py`` and ``benchmarks/bench_language.py``.
Every number here is chosen so the expected prompt text can be checked by hand: the robot
stands at (1.0, 0.2) in the hallway; path lengths run along the navigation-graph chains.
"""

from __future__ import annotations

import math
from dataclasses import replace

import networkx as nx

from momallm_pipeline.data import (Action, Door, EpisodeSpec, FrontierNode, GridFrame, NavGraph, Pose2D,
                                   RobotState, Room, SceneGraph, SceneObject, SkillResult, StepRecord)

# room id -> (label, chain of node positions)
ROOM_CHAINS = {
    0: ("hallway", [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)]),
    1: ("kitchen", [(4.0, 0.0), (5.0, 0.0), (6.0, 0.0), (7.0, 0.0)]),
    2: ("living_room", [(0.0, 1.0), (0.0, 2.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)]),
    3: ("bedroom-1", [(3.0, 1.0), (3.0, 2.0), (3.0, 3.0)]),
    4: ("bedroom-2", [(7.0, float(y)) for y in range(1, 16)]),
}
# edges joining the chains (first node id of each pair by position)
JOINS = [((3.0, 0.0), (4.0, 0.0)), ((0.0, 0.0), (0.0, 1.0)), ((3.0, 0.0), (3.0, 1.0)), ((7.0, 0.0), (7.0, 1.0))]


def _obj(iid, category, kind, room, x, y, state=None, openable=False):
    return SceneObject(instance_id=iid, category=category, kind=kind, room_id=room, position=(x, y, 0.5),
                       viewpoint=(x, y - 0.8), openable=openable or state is not None, state=state)


def nav_graph(chains=ROOM_CHAINS, joins=JOINS) -> tuple[NavGraph, dict[int, int]]:
    g = nx.Graph()
    by_pos: dict[tuple[float, float], int] = {}
    node_room: dict[int, int] = {}
    for rid, (_, chain) in chains.items():
        prev, prev_p = None, None
        for p in chain:
            n = len(by_pos)
            by_pos[p] = n
            node_room[n] = rid
            g.add_node(n, pos=p, cell=(int(p[0] * 10), int(p[1] * 10)))
            if prev is not None:
                g.add_edge(prev, n, length=math.dist(prev_p, p))
            prev, prev_p = n, p
    for a, b in joins:
        g.add_edge(by_pos[a], by_pos[b], length=1.0)
    frame = GridFrame(origin=(-2.0, -2.0), cell_size=0.1, shape=(120, 200))
    return NavGraph(graph=g, frame=frame), node_room


def apartment() -> SceneGraph:
    """Five rooms, doors in every state, containers, frontiers of both kinds."""
    graph, node_room = nav_graph()
    rooms = {rid: Room(rid, label, [n for n, r in node_room.items() if r == rid],
                       centroid=(sum(p[0] for p in chain) / len(chain), sum(p[1] for p in chain) / len(chain)))
             for rid, (label, chain) in ROOM_CHAINS.items()}
    objects = [
        _obj(10, "shoe_cabinet", "receptacle", 0, 1.2, 0.8, state="closed"),
        _obj(101, "door", "door", 0, 1.5, -0.5, state="closed"),
        _obj(102, "door", "door", 0, 2.0, -0.5, state="closed"),
        _obj(100, "door", "door", 0, 3.5, 0.0, state="open"),
        _obj(20, "fridge", "receptacle", 1, 7.2, 0.6, state="closed"),
        _obj(21, "cabinet", "receptacle", 1, 4.5, 0.6, state="closed"),
        _obj(22, "cabinet", "receptacle", 1, 5.0, 0.6, state="closed"),
        _obj(23, "cabinet", "receptacle", 1, 5.5, 0.6, state="closed"),
        _obj(24, "oven", "receptacle", 1, 6.0, 0.6, state="closed"),
        _obj(25, "dining_table", "furniture", 1, 6.2, 0.3),
        _obj(26, "apple", "object", 1, 6.2, 0.3),
        _obj(30, "sofa", "furniture", 2, 0.5, 2.0),
        _obj(31, "tv_stand", "furniture", 2, 0.5, 4.0),
        _obj(32, "dresser", "receptacle", 2, -0.5, 3.0, state="open"),
        _obj(33, "coffee_table", "furniture", 2, 0.4, 3.0),
        _obj(104, "door", "door", 2, -0.5, 5.0, state="open"),
        _obj(40, "bed", "furniture", 3, 3.5, 2.5),
        _obj(41, "wardrobe", "receptacle", 3, 2.5, 3.0, state="closed"),
        _obj(42, "chair", "furniture", 3, 3.5, 1.5),
        _obj(43, "chair", "furniture", 3, 3.6, 1.2),
        _obj(50, "bed", "furniture", 4, 7.5, 10.0),
        _obj(51, "nightstand", "receptacle", 4, 7.5, 11.0, state="closed"),
        _obj(103, "door", "door", 4, 7.0, 15.5, state="closed"),
    ]
    doors = {
        100: Door(100, "open", (3.5, 0.0), (0, 1)),
        101: Door(101, "closed", (1.5, -0.5), (0,)),
        102: Door(102, "closed", (2.0, -0.5), (0,)),
        103: Door(103, "closed", (7.0, 15.5), (4,)),
        104: Door(104, "open", (-0.5, 5.0), (2,)),
    }
    frontiers = [
        FrontierNode(0, "leading_out", 2, (0.0, 5.5), size=12),
        FrontierNode(1, "within_room", 1, (6.5, 0.5), size=5),
        FrontierNode(2, "leading_out", 4, (7.0, 14.8), size=9),
        FrontierNode(3, "leading_out", 0, (0.0, -0.8), size=7),
    ]
    return SceneGraph(rooms=rooms, objects={o.instance_id: o for o in objects}, doors=doors, frontiers=frontiers,
                      robot=RobotState(Pose2D(1.0, 0.2, 0.0), 0), room_links={(0, 1), (0, 2), (0, 3), (1, 4)},
                      nav_graph=graph, node_room=node_room)


def resegmented(sg: SceneGraph) -> SceneGraph:
    """The same apartment after re-segmentation: the kitchen's east half (x >= 6) became a
    new room 5, which the classifier calls "dining room"; the kitchen is renamed "cookery"."""
    node_room = dict(sg.node_room)
    pos = {n: sg.nav_graph.graph.nodes[n]["pos"] for n in sg.nav_graph.graph.nodes}
    for n, r in node_room.items():
        if r == 1 and pos[n][0] >= 6.0:
            node_room[n] = 5
    rooms = dict(sg.rooms)
    rooms[1] = replace(rooms[1], label="cookery", nodes=[n for n, r in node_room.items() if r == 1], centroid=(4.5, 0.0))
    rooms[5] = Room(5, "dining room", [n for n, r in node_room.items() if r == 5], centroid=(6.5, 0.0))
    objects = {iid: (replace(o, room_id=5) if o.room_id == 1 and o.position[0] >= 6.0 else o)
               for iid, o in sg.objects.items()}
    frontiers = [replace(f, frontier_id=f.frontier_id + 10, room_id=5) if f.room_id == 1 else
                 replace(f, frontier_id=f.frontier_id + 10) for f in sg.frontiers]
    return replace(sg, rooms=rooms, objects=objects, frontiers=frontiers, node_room=node_room,
                   room_links=sg.room_links | {(1, 5)})


def start_scene() -> SceneGraph:
    """The first step of an episode: one room, a few objects, frontiers only."""
    chains = {0: ("room-0", [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)])}
    graph, node_room = nav_graph(chains, [])
    rooms = {0: Room(0, "kitchen", [0, 1, 2], centroid=(1.0, 0.0))}
    objects = [_obj(5, "countertop", "furniture", 0, 1.0, 0.8), _obj(6, "cabinet", "receptacle", 0, 1.5, 0.8, "closed"),
               _obj(7, "cabinet", "receptacle", 0, 2.5, 0.8, "closed"), _obj(8, "door", "door", 0, 2.6, 0.0, "closed")]
    return SceneGraph(rooms=rooms, objects={o.instance_id: o for o in objects},
                      doors={8: Door(8, "closed", (2.6, 0.0), (0,))},
                      frontiers=[FrontierNode(0, "leading_out", 0, (-0.5, 0.0), size=4)],
                      robot=RobotState(Pose2D(1.0, 0.0, 0.0), 0), nav_graph=graph, node_room=node_room)


def episode(target: str = "mug") -> EpisodeSpec:
    return EpisodeSpec(episode_id="e0", scene="handmade", target=target, seed=0, start=Pose2D(1.0, 0.2))


def fuzzy_episode() -> EpisodeSpec:
    return EpisodeSpec(episode_id="f0", scene="handmade", target="cereal_box", seed=0, start=Pose2D(1.0, 0.0),
                       accepted=("cereal_box", "milk", "banana"), query="Find me something for breakfast.")


def record(step: int, action: Action, status: str, reason: str = "", steps: int = 10,
           changed: bool = True) -> StepRecord:
    return StepRecord(step=step, action=action, result=SkillResult(status, reason, low_level_steps=steps,
                                                                  state_changed=changed),
                      low_level_steps_total=10 * step, distance_total=1.0 * step, robot_pose=Pose2D(1.0, 0.2))


def history() -> list[StepRecord]:
    """Six past steps (h = 5 shows the last five): navigations, an open, an invalid reply,
    a failed explore."""
    return [
        record(0, Action("navigate", "hallway", "shoe cabinet", 10, (1.2, 0.8)), "success"),
        record(1, Action("navigate", "kitchen", "dining table", 25, (6.2, 0.3)), "success"),
        record(2, Action("go_to_and_open", "living room", "dresser", 32, (-0.5, 3.0)), "success"),
        record(3, Action("navigate", "garage", "car", invalid_reason="no room named 'garage'",
                         raw="navigate(garage, car)"), "invalid_argument", "no room named 'garage'", 0, False),
        record(4, Action("explore", "kitchen", None, 1, (6.5, 0.5)), "failure", "path blocked", 25, True),
        record(5, Action("go_to_and_open", "kitchen", "cabinet", 22, (5.0, 0.6)), "success"),
    ]
