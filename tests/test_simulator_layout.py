"""Scene specs, scene sets, priors and the layout generator (pure Python, no pybullet).

Reachability is checked here with shapely polygons (free floor eroded by the robot
radius), independently of the raster check the generator itself uses.
"""

from __future__ import annotations

import json
import math
import sys
from functools import lru_cache
from importlib import resources
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box
from shapely.ops import unary_union

from momallm_pipeline_plugins.simulator.layout import (WALL_THICKNESS, FurnitureItem, Layout, PlacedObject,
                                                       build_layout)
from momallm_pipeline_plugins.simulator.scene_sets import list_scenes, procedural_spec, resolve_scene
from momallm_pipeline_plugins.simulator.scene_spec import SceneSpec, SceneSpecError, load_priors

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "plugins" / "simulator" / "data" / "example_spec.yaml"
ROBOT_RADIUS = 0.25
TRAIN = ["Merom_0", "Benevolence_0", "Pomaria_0", "Wainscott_1", "Rs", "Ihlen_0", "Beechwood_1", "Ihlen_1"]
TEST = ["Benevolence_1", "Wainscott_0", "Pomaria_2", "Benevolence_2", "Beechwood_0", "Pomaria_1", "Merom_1"]


@lru_cache(maxsize=None)
def _layout(kind: str, name: str, seed: int) -> Layout:
    if kind == "procedural":
        spec = procedural_spec(int(name))
    elif kind == "igibson_like":
        spec = resolve_scene("igibson_like", name, "train" if name in TRAIN else "test")
    else:
        spec = SceneSpec.from_file(name)
    return build_layout(spec, np.random.default_rng(seed))


CASES = ([("procedural", str(s), s) for s in range(0, 24, 3)]
         + [("igibson_like", h, 1) for h in TRAIN + TEST]
         + [("files", str(EXAMPLE), s) for s in (0, 5)])
IDS = [f"{k}-{Path(n).stem}-{s}" for k, n, s in CASES]


# ----------------------------------------------------------------------------- helpers

def _free_floor(layout: Layout):
    """Floor polygon with all doors open, minus furniture footprints."""
    t = WALL_THICKNESS
    parts = [box(r.xmin, r.ymin, r.xmax, r.ymax) for r in layout.rooms]
    for d in layout.doors:
        cx, cy = d.center
        hw = d.width / 2
        parts.append(box(cx - hw, cy - t, cx + hw, cy + t) if d.wall_axis == "x" else box(cx - t, cy - hw, cx + t, cy + hw))
    floor = unary_union(parts)
    return floor.difference(unary_union([box(*f.footprint()) for f in layout.furniture]))


def _front_zone(f: FurnitureItem, depth: float = 0.6):
    x0, y0, x1, y1 = f.footprint()
    nx_, ny_ = (round(v) for v in f.front_normal())
    return {(0, 1): box(x0, y1, x1, y1 + depth), (0, -1): box(x0, y0 - depth, x1, y0),
            (1, 0): box(x1, y0, x1 + depth, y1), (-1, 0): box(x0 - depth, y0, x0, y1)}[(nx_, ny_)]


def _all_zones(f: FurnitureItem, depth: float = 0.6):
    x0, y0, x1, y1 = f.footprint()
    return [box(x0, y1, x1, y1 + depth), box(x0, y0 - depth, x1, y0), box(x1, y0, x1 + depth, y1),
            box(x0 - depth, y0, x0, y1)]


def _door_point(d, room):
    cx, cy = d.center
    if d.wall_axis == "x":
        return Point(cx, room.ymax - 0.5) if cy > room.ymax else Point(cx, room.ymin + 0.5)
    return Point(room.xmax - 0.5, cy) if cx > room.xmax else Point(room.xmin + 0.5, cy)


# ----------------------------------------------------------------------------- determinism

def test_same_seed_gives_identical_layout_json():
    for spec in (procedural_spec(5), resolve_scene("igibson_like", "Wainscott_0", "test"), SceneSpec.from_file(EXAMPLE)):
        a = json.dumps(build_layout(spec, np.random.default_rng(11)).to_json(), sort_keys=True)
        b = json.dumps(build_layout(spec, np.random.default_rng(11)).to_json(), sort_keys=True)
        c = json.dumps(build_layout(spec, np.random.default_rng(12)).to_json(), sort_keys=True)
        assert a == b
        assert a != c


def test_layout_json_round_trip():
    lay = _layout("procedural", "9", 9)
    back = Layout.from_json(json.loads(json.dumps(lay.to_json())))
    assert back == lay


# ----------------------------------------------------------------------------- geometry

@pytest.mark.parametrize("kind,name,seed", CASES, ids=IDS)
def test_layout_invariants(kind, name, seed):
    lay = _layout(kind, name, seed)
    rooms = {r.room_id: r for r in lay.rooms}
    # rooms are disjoint, one wall thickness apart at least
    rs = list(rooms.values())
    for i, a in enumerate(rs):
        for b in rs[i + 1:]:
            assert box(a.xmin, a.ymin, a.xmax, a.ymax).intersection(box(b.xmin, b.ymin, b.xmax, b.ymax)).area < 1e-9
    # furniture: no overlaps, inside its room, off every door's clear zone
    fps = [box(*f.footprint()) for f in lay.furniture]
    for i, a in enumerate(fps):
        for b in fps[i + 1:]:
            assert a.intersection(b).area < 1e-9, "furniture overlaps"
    for f, fp in zip(lay.furniture, fps):
        r = rooms[f.room_id]
        assert box(r.xmin, r.ymin, r.xmax, r.ymax).buffer(1e-6).contains(fp), f"{f.category} outside its room"
        assert abs(f.yaw / (math.pi / 2) - round(f.yaw / (math.pi / 2))) < 1e-9
    for d in lay.doors:
        assert 0.9 <= d.width <= 1.0
        assert d.swing_into in d.rooms and d.hinge in ("min", "max")
        cx, cy = d.center
        for rid in d.rooms:
            r = rooms[rid]
            # the 0.9 m zone in front of the door, on this room's side
            if d.wall_axis == "x":
                zone = box(cx - d.width / 2, r.ymax - 0.9, cx + d.width / 2, r.ymax) if cy > r.ymax else \
                    box(cx - d.width / 2, r.ymin, cx + d.width / 2, r.ymin + 0.9)
            else:
                zone = box(r.xmax - 0.9, cy - d.width / 2, r.xmax, cy + d.width / 2) if cx > r.xmax else \
                    box(r.xmin, cy - d.width / 2, r.xmin + 0.9, cy + d.width / 2)
            assert all(zone.intersection(fp).area < 1e-9 for fp in fps), "furniture in a door's clear zone"
        # the opening is really cut out of the walls
        for w in lay.walls:
            seg = box(min(w.start[0], w.end[0]) - w.thickness / 2, min(w.start[1], w.end[1]) - w.thickness / 2,
                      max(w.start[0], w.end[0]) + w.thickness / 2, max(w.start[1], w.end[1]) + w.thickness / 2)
            assert not seg.contains(Point(cx, cy)), "a wall covers a door opening"
    # every room reachable from every other through doors
    g = nx.Graph()
    g.add_nodes_from(rooms)
    g.add_edges_from(d.rooms for d in lay.doors)
    assert nx.is_connected(g)
    # every receptacle's front reachable by a 0.5 m robot from the doors (all doors open)
    free = _free_floor(lay).buffer(-ROBOT_RADIUS)
    seeds = [_door_point(d, rooms[rid]) for d in lay.doors for rid in d.rooms]
    comps = [p for p in getattr(free, "geoms", [free]) if any(p.contains(s) for s in seeds)]
    assert comps, "no door approach point is free"
    reach = unary_union(comps)
    assert len(comps) == 1, "free floor is split into pieces between doors"
    for f in lay.furniture:
        if f.kind != "receptacle":
            continue
        zones = _all_zones(f) if f.category == "dining_table" else [_front_zone(f)]
        assert any(reach.intersects(z) for z in zones), f"{f.category} {f.item_id} cannot be reached"
    # objects: inside ones within a compartment of a closed container, on ones on top
    items = {f.item_id: f for f in lay.furniture}
    for o in lay.objects:
        host = items[o.container_id]
        assert o.room_id == host.room_id
        corners = _object_corners(o, host)
        if o.relation == "inside":
            assert host.interior and host.articulation in ("revolute", "prismatic")
            x0, y0, z0, x1, y1, z1 = host.compartments()[o.part]
            assert corners[:, 0].min() >= x0 - 1e-6 and corners[:, 0].max() <= x1 + 1e-6
            assert corners[:, 1].min() >= y0 - 1e-6 and corners[:, 1].max() <= y1 + 1e-6
            assert corners[:, 2].min() >= z0 - 1e-6 and corners[:, 2].max() <= z1 + 1e-6
        else:
            assert o.relation == "on"
            w, dd, h = host.size
            assert abs(corners[:, 2].min() - h) < 0.005
            assert np.abs(corners[:, 0]).max() <= w / 2 + 1e-6 and np.abs(corners[:, 1]).max() <= dd / 2 + 1e-6
    # objects on one surface do not overlap
    by_surface: dict = {}
    for o in lay.objects:
        by_surface.setdefault((o.container_id, o.relation, o.part), []).append(o)
    for objs in by_surface.values():
        rects = []
        for o in objs:
            c = _object_corners(o, items[o.container_id])
            rects.append(box(c[:, 0].min(), c[:, 1].min(), c[:, 0].max(), c[:, 1].max()))
        for i, a in enumerate(rects):
            for b in rects[i + 1:]:
                assert a.intersection(b).area < 1e-9


def _opened_parts(lay: Layout):
    """Floor polygons of every open container part: leaves turned 90 deg at their outer
    hinges, drawers pulled out 0.9 of the depth."""
    out = []
    for f in lay.furniture:
        w, d, _ = f.size
        if f.articulation == "prismatic":
            local = [(-w / 2, -d / 2 - 0.9 * d, w / 2, -d / 2)]
        elif f.articulation == "revolute":
            leaf = w / max(1, f.parts)
            hinges = [-w / 2 + k * leaf if (k + 0.5) <= f.parts / 2 else -w / 2 + (k + 1) * leaf
                      for k in range(max(1, f.parts))]
            local = [(x - 0.02, -d / 2 - leaf, x + 0.02, -d / 2) for x in hinges]
        else:
            continue
        for x0, y0, x1, y1 in local:
            (ax, ay), (bx, by) = f.to_world(x0, y0), f.to_world(x1, y1)
            out.append(box(min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)))
    return out


OPEN_CASES = CASES + [("igibson_like", h, 0) for h in TEST]  # seed 0: the benchmark's layouts


@pytest.mark.parametrize("kind,name,seed", OPEN_CASES, ids=[f"{k}-{Path(n).stem}-{s}" for k, n, s in OPEN_CASES])
def test_doors_stay_connected_with_containers_open(kind, name, seed):
    """A baseline opens containers and never closes them: with every container door and
    drawer of a room open, a 0.5 m robot still gets from each door of the room to the
    others. (Benevolence_2's washer, opened in its 1.45 m corridor, left a 0.25 m gap and
    cut the flat in two.)"""
    lay = _layout(kind, name, seed)
    opened = unary_union(_opened_parts(lay))
    for room in lay.rooms:
        doors = [d for d in lay.doors if room.room_id in d.rooms]
        if len(doors) < 2:
            continue
        floor = box(room.xmin, room.ymin, room.xmax, room.ymax).difference(
            unary_union([box(*f.footprint()) for f in lay.furniture if f.room_id == room.room_id] + [opened]))
        free = floor.buffer(-ROBOT_RADIUS)
        seeds = [_door_point(d, room) for d in doors]
        comps = [p for p in getattr(free, "geoms", [free]) if any(p.contains(q) for q in seeds)]
        assert len(comps) == 1 and all(comps[0].contains(q) for q in seeds), \
            f"{room.room_type} {room.room_id}: its doors are cut apart once everything is open"


def _object_corners(o: PlacedObject, host: FurnitureItem) -> np.ndarray:
    """The object's 8 box corners in the host's local frame (x, y, z)."""
    sx, sy, sz = (v / 2 for v in o.size)
    c, s = math.cos(o.yaw), math.sin(o.yaw)
    pts = []
    for dx in (-sx, sx):
        for dy in (-sy, sy):
            wx, wy = o.position[0] + c * dx - s * dy, o.position[1] + s * dx + c * dy
            lx, ly = host.to_local(wx, wy)
            for dz in (-sz, sz):
                pts.append((lx, ly, o.position[2] + dz))
    return np.asarray(pts)


def test_closed_doors_separate_rooms():
    """With doors closed, the free floor of different rooms is not connected."""
    lay = _layout("procedural", "6", 6)
    floor = unary_union([box(r.xmin, r.ymin, r.xmax, r.ymax) for r in lay.rooms])
    assert len(getattr(floor, "geoms", [floor])) == len(lay.rooms)


def test_procedural_apartments_are_realistic():
    counts = []
    for n in range(0, 40):
        spec = procedural_spec(n)
        assert spec.name == f"apartment_{n}"
        assert 4 <= len(spec.rooms) <= 12
        counts.append(len(spec.rooms))
        assert any(r.room_type == "corridor" for r in spec.rooms)
    assert min(counts) <= 5 and max(counts) >= 11
    for n in (3, 8, 17):
        lay = _layout("procedural", str(n), n)
        for r in lay.rooms:
            if r.room_type == "corridor":
                assert 1.2 - 1e-9 <= min(r.width, r.depth) <= 1.5 + 1e-9
            else:
                assert 1.9 <= min(r.width, r.depth) and max(r.width, r.depth) <= 7.0, r
        assert 30 <= sum(r.area for r in lay.rooms) <= 260
        assert sum(f.articulation is not None for f in lay.furniture) >= 2
        assert any(o.relation == "inside" for o in lay.objects)
    # large houses stay plausible in area
    big = _layout("igibson_like", "Wainscott_1", 1)
    assert len(big.rooms) == 16 and sum(r.area for r in big.rooms) < 260


# ----------------------------------------------------------------------------- specs

def _err(d, match: str):
    with pytest.raises(SceneSpecError) as ei:
        SceneSpec.from_dict(d, source="my.yaml")
    msg = str(ei.value)
    assert match in msg and "'my.yaml'" in msg and "\n" not in msg, msg
    return msg


def test_malformed_specs_name_the_field():
    ok_rooms = [{"type": "kitchen"}, {"type": "bedroom", "name": "bed"}]
    _err({"rooms": [{"type": "kitchen", "size": [3, -1]}]}, "rooms[0].size: expected two positive numbers, got [3, -1]")
    _err({"rooms": ok_rooms + [{"type": "laundry"}]}, "rooms[2].type: unknown room type 'laundry'")
    _err({"rooms": [{"name": "x"}]}, "rooms[0].type: missing")
    _err({"rooms": [{"type": "kitchen", "furniture": ["fridge", "hovercraft"]}]},
         "rooms[0].furniture[1]: unknown furniture category 'hovercraft'")
    _err({"rooms": [{"type": "kitchen", "furniture": [{"category": "cabinet", "count": 0}]}]},
         "rooms[0].furniture[0].count")
    _err({"rooms": ok_rooms, "adjacency": [["kitchen_0", "dinning"]]}, "adjacency[0][1]: unknown room 'dinning'")
    _err({"rooms": ok_rooms, "adjacency": [["bed"]]}, "adjacency[0]: expected a pair")
    _err({"rooms": []}, "rooms: expected a non-empty list")
    _err({"rooms": ok_rooms, "door_width": 3}, "door_width: expected a value in [0.7, 1.2]")
    _err({"rooms": ok_rooms, "on_overflow": "maybe"}, "on_overflow")
    _err({"rooms": ok_rooms, "colour": "red"}, "colour: unknown field")
    _err({"rooms": [{"type": "kitchen", "objects": [{"category": "mug", "on": "cabinet", "in": "cabinet"}]}]},
         "rooms[0].objects[0]: give exactly one of 'on' or 'in'")
    _err({"rooms": [{"type": "kitchen", "objects": [{"category": "mug", "in": "countertop"}]}]},
         "rooms[0].objects[0].in: 'countertop' has no interior")
    _err({"rooms": [{"type": "bedroom"}, {"type": "bedroom", "name": "bedroom_0"}]}, "rooms[1].name: duplicate")
    _err({"rooms": [{"type": "corridor"}]}, "needs at least one room that is not a corridor")
    _err([1, 2], "expected a mapping")


def test_spec_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "flat.yaml"
    bad.write_text("rooms:\n  - type: kitchen\n    size: [3, -1]\n")
    with pytest.raises(SceneSpecError, match=r"rooms\[0\]\.size: .* in '.*flat\.yaml'"):
        SceneSpec.from_file(bad)
    broken = tmp_path / "broken.yaml"
    broken.write_text("rooms: [kitchen\n")
    with pytest.raises(SceneSpecError, match=r"cannot parse '.*broken\.yaml'"):
        SceneSpec.from_file(broken)
    js = tmp_path / "flat.json"
    js.write_text(json.dumps({"rooms": ["kitchen", "bathroom", "corridor"]}))
    spec = SceneSpec.from_file(js)
    assert spec.name == "flat" and [r.name for r in spec.rooms] == ["kitchen_0", "bathroom_0", "corridor_0"]
    with pytest.raises(SceneSpecError, match="not found"):
        SceneSpec.from_file(tmp_path / "missing.yaml")


def test_unplaceable_listed_furniture_is_an_error_naming_the_room():
    d = {"rooms": ["corridor", {"type": "closet", "size": [2.0, 2.0], "furniture": [{"category": "wardrobe", "count": 6}]}]}
    spec = SceneSpec.from_dict(d, source="tight.yaml")
    with pytest.raises(SceneSpecError, match=r"rooms\[1\]\.furniture: could not place 'wardrobe'.*'tight.yaml'"):
        build_layout(spec, np.random.default_rng(0))
    dropped = build_layout(SceneSpec.from_dict({**d, "on_overflow": "drop"}), np.random.default_rng(0))
    assert 1 <= sum(f.category == "wardrobe" for f in dropped.furniture) < 6


def test_example_spec_validates_builds_and_honours_requests():
    spec = SceneSpec.from_file(EXAMPLE)
    assert spec.name == "example_flat" and len(spec.rooms) == 8 and spec.adjacency
    assert SceneSpec.from_dict(spec.to_dict()).rooms == spec.rooms
    for seed in range(4):
        lay = build_layout(spec, np.random.default_rng(seed))
        names = {i: r.name for i, r in enumerate(spec.rooms)}
        cats = lambda room: sorted(f.category for f in lay.furniture if names[f.room_id] == room)  # noqa: E731
        assert cats("kitchen") == sorted(["fridge", "oven", "dishwasher", "sink", "cabinet", "cabinet",
                                          "kitchen_drawers", "countertop"])
        assert cats("dining") == sorted(["dining_table"] + ["chair"] * 4 + ["sideboard"])
        assert {"sofa", "coffee_table", "tv_stand"} <= set(cats("living"))
        kitchen = spec.room_index("kitchen")
        mugs = [o for o in lay.objects if o.category == "mug" and o.room_id == kitchen and o.relation == "inside"]
        assert mugs and all(lay.item(o.container_id).category == "cabinet" for o in mugs)
        pairs = {frozenset(d.rooms) for d in lay.doors}
        for a, b in spec.adjacency:
            assert frozenset((a, b)) in pairs
        bath = lay.room(spec.room_index("bathroom"))
        assert (bath.width, bath.depth) == pytest.approx((2.6, 2.4))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(sorted(set(load_priors()["room_types"]) - {"corridor"})), min_size=1, max_size=9),
       st.booleans(), st.integers(0, 2**31 - 1))
def test_any_room_program_builds(types, corridor, seed):
    rooms = (["corridor"] if corridor else []) + types
    spec = SceneSpec.from_dict({"rooms": rooms, "on_overflow": "drop"}, source="hypothesis")
    lay = build_layout(spec, np.random.default_rng(seed))
    assert len(lay.rooms) == len(rooms)
    g = nx.Graph()
    g.add_nodes_from(range(len(rooms)))
    g.add_edges_from(d.rooms for d in lay.doors)
    assert nx.is_connected(g)
    assert not [(a, b) for i, a in enumerate(lay.furniture) for b in lay.furniture[i + 1:]
                if box(*a.footprint()).intersection(box(*b.footprint())).area > 1e-9]


# ----------------------------------------------------------------------------- scene sets

def test_igibson_like_has_the_15_houses_with_the_paper_split():
    assert list_scenes("igibson_like", "train") == TRAIN
    assert list_scenes("igibson_like", "test") == TEST
    for h in TRAIN + TEST:
        spec = resolve_scene("igibson_like", h, "train" if h in TRAIN else "test")
        assert spec.name == h and len(spec.rooms) >= 4
    with pytest.raises(SceneSpecError, match="not in the 'train' split"):
        resolve_scene("igibson_like", "Wainscott_0", "train")
    with pytest.raises(SceneSpecError, match="unknown igibson_like house"):
        resolve_scene("igibson_like", "Nowhere_0", "test")
    w0 = resolve_scene("igibson_like", "Wainscott_0", "test")
    assert len(w0.rooms) == 12
    assert sorted(r.room_type for r in w0.rooms).count("living_room") == 3


def test_igibson_like_file_is_reproduced_by_its_script():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import bddl
        from derive_igibson_like import derive
    finally:
        sys.path.pop(0)
    committed = json.loads(resources.files("momallm_pipeline_plugins.simulator")
                           .joinpath("data/igibson_like.json").read_text())
    fresh = derive(Path(bddl.__file__).parent)
    assert fresh["houses"] == committed["houses"] and fresh["split"] == committed["split"]
    assert "MIT" in committed["attribution"]


def test_scene_set_names():
    assert list_scenes("procedural", "train")[:2] == ["apartment_0", "apartment_2"]
    assert list_scenes("procedural", "test")[:2] == ["apartment_1", "apartment_3"]
    assert resolve_scene("procedural", "apartment_7", "test").name == "apartment_7"
    assert resolve_scene("files", str(EXAMPLE), "test").name == "example_flat"
    with pytest.raises(SceneSpecError, match="apartment_<N>"):
        resolve_scene("procedural", "flat_3", "test")
    with pytest.raises(SceneSpecError, match="task.scene_set"):
        resolve_scene("nope", "x", "test")
    with pytest.raises(SceneSpecError, match="task.split"):
        list_scenes("procedural", "val")


# ----------------------------------------------------------------------------- priors

def test_priors_meet_the_minimums_and_are_distributions():
    p = load_priors()
    assert len(p["room_types"]) >= 8
    holders = [k for k, v in p["receptacles"].items() if v["kind"] == "receptacle"]
    assert len(p["receptacles"]) >= 30 and len(holders) >= 30
    assert len(p["objects"]) >= 100
    arts = {v["articulation"] for v in p["receptacles"].values()}
    assert {"revolute", "prismatic", None} <= arts
    for cat in ("cabinet", "wardrobe", "fridge", "dishwasher", "oven"):
        assert p["receptacles"][cat]["articulation"] == "revolute" and p["receptacles"][cat]["interior"]
    for cat in ("dresser", "nightstand"):
        assert p["receptacles"][cat]["articulation"] == "prismatic"
    for rt, table in p["room_receptacle"].items():
        assert rt in p["room_types"]
        assert all(0.0 < e["p"] <= 1.0 and e["mean_count"] >= 1.0 and r in p["receptacles"] for r, e in table.items())
    for rec, rels in p["receptacle_object"].items():
        for rel, dist in rels.items():
            assert rel in ("on", "inside") and abs(sum(dist.values()) - 1.0) < 1e-3
            assert set(dist) <= set(p["objects"])
        if p["receptacles"][rec]["interior"]:
            assert "inside" in rels, f"{rec} has an interior but no inside prior"
    for core in ("kitchen", "living_room", "bedroom", "bathroom"):
        assert len(p["room_receptacle"][core]) >= 5
    assert all(0 < s <= 1.0 for o in p["objects"].values() for s in o["size"])
