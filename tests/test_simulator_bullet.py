"""The pybullet backend: determinism, camera geometry, articulation, episodes, errors."""

from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from omegaconf import OmegaConf

from momallm_pipeline.config import TaskConfig
from momallm_pipeline.data import FREE, OCCUPIED, EpisodeSpec, Pose2D, load_episodes, save_episodes
from momallm_pipeline_plugins.simulator.bullet_backend import PybulletSimulator
from momallm_pipeline_plugins.simulator.layout import (DoorSlot, FurnitureItem, Layout, PlacedObject, RoomBox,
                                                       WallSegment)
from momallm_pipeline_plugins.simulator.pybullet import PybulletConfig
from momallm_pipeline_plugins.simulator.scene_spec import SceneSpecError

SCENE = {"scene_set": "procedural", "name": "apartment_1", "split": "test", "layout_seed": 0}


def two_rooms(table_in_front: bool = False) -> Layout:
    """A hand-made kitchen | bedroom layout with one door, a cabinet holding a mug, a
    table with an apple, a sofa (not openable). Room interiors are 0.1 m (a wall) apart."""
    t, h = 0.1, 2.5
    rooms = [RoomBox(0, "kitchen", 0.0, 0.0, 4.0, 3.0), RoomBox(1, "bedroom", 4.1, 0.0, 8.1, 3.0)]
    walls = [WallSegment((-0.05, -0.05), (8.15, -0.05), t, h), WallSegment((-0.05, 3.05), (8.15, 3.05), t, h),
             WallSegment((-0.05, -0.05), (-0.05, 3.05), t, h), WallSegment((8.15, -0.05), (8.15, 3.05), t, h),
             WallSegment((4.05, -0.05), (4.05, 1.05), t, h), WallSegment((4.05, 1.95), (4.05, 3.05), t, h)]
    doors = [DoorSlot(1, (4.05, 1.5), 0.9, "y", (0, 1), "min", 1)]
    furniture = [FurnitureItem(2, "cabinet", "receptacle", 0, (1.0, 2.725), (0.8, 0.55, 0.9), 0.0, "revolute", 2, True),
                 FurnitureItem(3, "dining_table", "receptacle", 0, (2.0, 0.8), (1.2, 0.8, 0.75), 0.0, None, 0, False),
                 FurnitureItem(4, "sofa", "receptacle", 1, (6.5, 2.55), (2.0, 0.9, 0.8), 0.0, None, 0, False)]
    if table_in_front:
        furniture.append(FurnitureItem(5, "side_table", "receptacle", 0, (1.0, 2.2), (0.5, 0.4, 0.6), 0.0, None, 0, False))
    objects = [PlacedObject(10, "mug", 0, 2, "inside", (1.0, 2.72, 0.07), (0.09, 0.09, 0.1)),
               PlacedObject(11, "apple", 0, 3, "on", (2.0, 0.8, 0.79), (0.08, 0.08, 0.08))]
    return Layout("two_rooms", 0, rooms, walls, doors, furniture, objects, (-0.1, -0.1, 8.2, 3.1))


def inline(layout: Layout) -> dict:
    return {"scene_set": "inline", "name": layout.name, "layout": layout.to_json()}


def iid_of(sim, category: str) -> int:
    return next(i for i, inst in sim.world.instances.items() if inst.category == category)


@pytest.fixture(scope="module")
def sim():
    s = PybulletSimulator({"width": 96, "height": 96})
    yield s
    s.shutdown()


def task(**kw):
    cfg = OmegaConf.structured(TaskConfig)
    cfg.scene_set, cfg.scenes, cfg.episodes_per_scene = "procedural", ["apartment_1"], 6
    for k, v in kw.items():
        cfg[k] = v
    return cfg


def digest(obs) -> str:
    h = hashlib.sha256()
    for a in (obs.rgb, obs.depth, obs.instance, obs.semantic):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


# -- determinism -------------------------------------------------------------------------
def test_same_seed_gives_same_scene_episodes_and_frames():
    runs = []
    for _ in range(2):
        s = PybulletSimulator({"width": 64, "height": 64})
        try:
            eps = s.episodes(task(episodes_per_scene=3), seed=7)
            frames = []
            for ep in eps:
                s.reset(ep)
                frames.append(digest(s.observe()))
            runs.append((json.dumps(s.world.layout.to_json(), sort_keys=True), [e.to_json() for e in eps], frames))
        finally:
            s.shutdown()
    assert runs[0] == runs[1]
    assert len(set(runs[0][2])) == 3  # three different starts, three different frames


def test_other_seeds_change_episodes_and_layout(sim):
    a = [e.start for e in sim.episodes(task(episodes_per_scene=3), seed=1)]
    b = [e.start for e in sim.episodes(task(episodes_per_scene=3), seed=2)]
    assert a != b
    sim.load_scene(SCENE)
    lay0 = sim.world.layout.to_json()
    sim.load_scene({**SCENE, "layout_seed": 1})
    assert sim.world.layout.to_json() != lay0


# -- camera ------------------------------------------------------------------------------
def backprojection_errors(sim, poses):
    """Distances between back-projected depth pixels and rayTest hits, and the share of
    pixels whose instance differs from the body the ray hits."""
    import pybullet as pb

    errs, mismatch, total = [], 0, 0
    for pose in poses:
        assert sim.set_robot_pose(pose, check_collision=False)
        o = sim.observe()
        k = o.intrinsics
        v, u = np.nonzero(o.depth > 0)
        z = o.depth[v, u].astype(float)
        cam = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z, np.ones_like(z)], 1)
        pts = (cam @ o.camera_to_world.T)[:, :3]
        eye = o.camera_position
        ends = eye + (pts - eye) / np.linalg.norm(pts - eye, axis=1, keepdims=True) * 10.0
        hits = pb.rayTestBatch([eye.tolist()] * len(pts), ends.tolist(), physicsClientId=sim.client)
        errs.append(np.linalg.norm(np.array([h[3] for h in hits]) - pts, axis=1))
        inst, _ = sim.world.lookup(np.array([h[0] for h in hits]))
        mismatch += int((inst != o.instance[v, u]).sum())
        total += len(v)
    return np.concatenate(errs), mismatch / total


def sample_poses(sim, n, seed=0):
    frame, trav = sim.nav_map()
    cells = np.argwhere(trav)
    rng = np.random.default_rng(seed)
    poses = []
    while len(poses) < n:
        xy = frame.to_world(cells[rng.integers(len(cells))])
        p = Pose2D(float(xy[0]), float(xy[1]), float(rng.uniform(-math.pi, math.pi)))
        if sim.set_robot_pose(p):
            poses.append(p)
    return poses


def test_depth_backprojection_matches_raytest(sim):
    sim.load_scene(SCENE)
    err, mismatch = backprojection_errors(sim, sample_poses(sim, 4))
    assert len(err) > 20000
    # a few pixels exactly on a silhouette edge graze a face that the ray misses; every
    # other pixel lands on the ray's hit to well under 1 cm
    assert np.mean(err < 0.01) > 0.999
    assert np.median(err) < 1e-3
    assert mismatch < 1e-3
    o = sim.observe()
    assert o.depth.max() <= 5.0 and (o.depth == 0).any() | (o.depth > 0).all()
    assert o.intrinsics.cx == 48.0 and o.intrinsics.cy == 47.0  # TinyRenderer's convention
    assert np.allclose(o.intrinsics.fx, 48 / math.tan(math.radians(60)))
    r = o.camera_to_world[:3, :3]
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    assert np.isclose(o.camera_position[2], 1.1)


EGL_CHILD = r"""
import json, sys, numpy as np
sys.path.insert(0, sys.argv[1])
from test_simulator_bullet import backprojection_errors, sample_poses, SCENE
from momallm_pipeline_plugins.simulator.bullet_backend import PybulletSimulator
sim = PybulletSimulator({"width": 64, "height": 48, "renderer": "egl"})
sim.load_scene(SCENE)
err, mismatch = backprojection_errors(sim, sample_poses(sim, 2))
print("RESULT " + json.dumps({"ok": float(np.mean(err < 0.01)), "mismatch": mismatch, "cx": sim.intrinsics.cx}))
"""


def test_egl_renderer_backprojects_with_its_own_pixel_centres(tmp_path):
    from momallm_pipeline_plugins.simulator.camera import probe_egl

    ok, why = probe_egl()
    if not ok:
        pytest.skip(f"EGL renderer unavailable on this machine: {why}")
    from pathlib import Path

    out = subprocess.run([sys.executable, "-c", EGL_CHILD, str(Path(__file__).parent)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    res = json.loads(next(line for line in out.stdout.splitlines() if line.startswith("RESULT "))[7:])
    assert res["cx"] == 31.5 and res["ok"] > 0.995 and res["mismatch"] < 0.005


# -- robot and articulation ----------------------------------------------------------------
def test_closed_door_blocks_the_way_and_an_open_one_does_not(sim):
    import pybullet as pb

    sim.load_scene(inline(two_rooms()))
    door = iid_of(sim, "door")
    a, b = (3.2, 1.5), (4.9, 1.5)  # either side of the door, on its axis
    line = [Pose2D(x, 1.5, 0.0) for x in np.linspace(a[0], b[0], 35)]

    def ray_hits():
        return pb.rayTest([*a, 1.0], [*b, 1.0], physicsClientId=sim.client)[0][0]

    assert ray_hits() == sim.world.instances[door].uid
    assert not all(sim.set_robot_pose(p) for p in line)
    assert sim.set_robot_pose(Pose2D(3.3, 1.5, 0.0))
    ok, why = sim.open(door)
    assert ok, why
    assert ray_hits() == -1
    assert all(sim.set_robot_pose(p) for p in line)
    occ, frame = sim.true_occupancy()
    assert occ[tuple(frame.to_cell((4.05, 1.5)))] == FREE  # the doorway
    sim.set_robot_pose(Pose2D(3.3, 1.5, 0.0))
    ok, why = sim.close(door)
    assert ok, why
    occ, frame = sim.true_occupancy()
    assert occ[tuple(frame.to_cell((4.05, 1.5)))] == OCCUPIED
    assert not all(sim.set_robot_pose(p) for p in line)


def test_door_swings_into_its_swing_room(sim):
    """A room door swings into ``swing_into`` (the bedroom here), whichever side the robot
    opens it from; only when the robot stands in that sweep does it swing the other way.
    (Swinging away from the robot put leaves into corridors and closed them.)"""
    sim.load_scene(inline(two_rooms()))
    door = iid_of(sim, "door")
    # kitchen side; bedroom side clear of the sweep (1.5 m from the hinge); bedroom side in the sweep
    for x, side in ((3.3, 1.0), (5.5, 1.0), (4.8, -1.0)):
        sim.world.close_all()
        assert sim.set_robot_pose(Pose2D(x, 1.5, 0.0 if x < 4.05 else math.pi))  # facing the door
        assert sim.open(door)[0]
        leaf = sim.world.boxes()
        k = np.nonzero(leaf["uid"] == sim.world.instances[door].uid)[0][0]
        assert np.sign(leaf["centre"][k, 0] - 4.05) == side, x


def test_opening_a_cabinet_reveals_its_contents(sim):
    sim.load_scene(inline(two_rooms()))
    cabinet, mug = iid_of(sim, "cabinet"), iid_of(sim, "mug")
    assert sim.set_robot_pose(Pose2D(1.0, 1.5, math.pi / 2))  # 0.95 m in front, facing it
    before = sim.observe()
    assert cabinet in before.instances and mug not in before.instances
    assert not before.instances[cabinet].is_open and before.instances[cabinet].openable
    ok, why = sim.open(cabinet)
    assert ok, why
    after = sim.observe()
    assert mug in after.instances and (after.instance == mug).sum() >= 2
    assert after.instances[cabinet].is_open
    mug_index = after.categories.index("mug")
    assert (after.semantic[after.instance == mug] == mug_index).all()
    assert sim.close(cabinet)[0]
    assert mug not in sim.observe().instances


def test_generated_containers_hide_contents_until_opened(sim):
    """In generated apartments: a closed container never shows what is inside it, and
    opening a revolute one from 1.2 m in front shows it."""
    revealed = tested = 0
    for name in ("apartment_1", "apartment_3"):
        sim.load_scene({**SCENE, "name": name})
        world = sim.world
        for iid, inst in world.instances.items():
            inside = [i.iid for i in world.instances.values() if i.container == iid and i.relation == "inside"]
            if not inside or inst.item.articulation != "revolute":
                continue
            x, y = inst.item.front_point(1.2)
            nx, ny = inst.item.front_normal()
            if not sim.set_robot_pose(Pose2D(x, y, math.atan2(-ny, -nx))):
                continue
            assert not set(inside) & set(sim.observe().instances), inst.category
            ok, why = sim.open(iid)
            if not ok:
                assert why.startswith("blocked")
                continue
            tested += 1
            revealed += bool(set(inside) & set(sim.observe().instances))
            assert sim.close(iid)[0]
    assert tested >= 3 and revealed == tested


def test_drawers_carry_their_contents(sim):
    sim.load_scene(SCENE)
    world = sim.world
    dresser = next(i for i in world.instances.values() if i.parts and i.parts[0].joint == "prismatic"
                   and any(p.carried for p in i.parts))
    part = next(p for p in dresser.parts if p.carried)
    obj = world.instances[part.carried[0]]
    before = np.array(world.pb.getBasePositionAndOrientation(obj.uid, physicsClientId=world.client)[0])
    world.set_joint(dresser.iid, [p.open_values[0] for p in dresser.parts])
    after = np.array(world.pb.getBasePositionAndOrientation(obj.uid, physicsClientId=world.client)[0])
    moved = after[:2] - before[:2]
    assert np.allclose(moved / np.linalg.norm(moved), dresser.item.front_normal(), atol=1e-6)
    assert np.isclose(np.linalg.norm(moved), part.open_values[0])
    world.close_all()
    now = np.array(world.pb.getBasePositionAndOrientation(obj.uid, physicsClientId=world.client)[0])
    assert np.allclose(now, before)


def test_open_and_close_failures_say_why(sim):
    sim.load_scene(inline(two_rooms()))
    cabinet, sofa = iid_of(sim, "cabinet"), iid_of(sim, "sofa")
    assert sim.set_robot_pose(Pose2D(3.0, 0.5, math.pi / 2))
    ok, why = sim.open(cabinet)
    assert not ok and why.startswith("too far") and "reach is 1.80 m" in why
    assert sim.set_robot_pose(Pose2D(1.0, 1.5, -math.pi / 2))  # close enough, looking away
    ok, why = sim.open(cabinet)
    assert not ok and why.startswith("not facing")
    ok, why = sim.open(sofa)
    assert not ok and why.startswith("not openable")
    ok, why = sim.close(cabinet)
    assert not ok and "already closed" in why
    ok, why = sim.open(99999)
    assert not ok and "no instance 99999" in why
    assert sim.set_robot_pose(Pose2D(1.0, 1.5, math.pi / 2))
    assert sim.open(cabinet)[0]
    ok, why = sim.open(cabinet)
    assert not ok and "already open" in why
    # the robot in the doors' swing: refused, nothing moves
    sim.world.close_all()
    assert sim.set_robot_pose(Pose2D(1.0, 2.05, math.pi / 2))
    ok, why = sim.open(cabinet)
    assert not ok and why == f"blocked: opening cabinet {cabinet} would hit the robot"
    assert not sim.world.instances[cabinet].is_open and sim.world.joint_values(cabinet) == [0.0, 0.0]
    # furniture in the swing
    sim.load_scene(inline(two_rooms(table_in_front=True)))
    assert sim.set_robot_pose(Pose2D(1.0, 1.3, math.pi / 2))
    ok, why = sim.open(iid_of(sim, "cabinet"))
    assert not ok and "would hit side_table" in why


def test_collision_checks_and_turning(sim):
    sim.load_scene(inline(two_rooms()))
    assert not sim.set_robot_pose(Pose2D(2.0, 0.8, 0.0))  # inside the table
    assert not sim.set_robot_pose(Pose2D(0.1, 1.5, 0.0))  # into the wall
    assert sim.set_robot_pose(Pose2D(0.26, 1.5, 0.0))  # touching distance is fine
    assert sim.set_robot_pose(Pose2D(2.0, 0.8, 0.0), check_collision=False)
    assert sim.robot_pose() == Pose2D(2.0, 0.8, 0.0)
    assert sim.set_robot_pose(Pose2D(1.0, 1.5, 3 * math.pi))  # yaw is wrapped
    assert math.isclose(abs(sim.robot_pose().yaw), math.pi)
    views = [digest(sim.observe())]
    for yaw in (0.5, 1.0):
        sim.set_robot_pose(Pose2D(1.0, 1.5, yaw))
        views.append(digest(sim.observe()))
    assert len(set(views)) == 3


# -- episodes and ground truth -----------------------------------------------------------
def check_episode(sim, ep: EpisodeSpec) -> None:
    sim.reset(ep)
    gt = sim.ground_truth()
    start_room = gt.room_of_point(ep.start.x, ep.start.y)
    assert start_room is not None
    targets = gt.target_instances
    assert targets and all(gt.object_category[i] in ep.accepted_categories for i in targets)
    if ep.query is None:
        assert all(gt.object_room[i] != start_room for i in targets)
    assert 0 < gt.shortest_path_length < 100
    nearest = min(math.dist(ep.start.xy, sim.world.instances[i].center[:2]) for i in targets)
    assert gt.shortest_path_length >= nearest - sim.cfg.approach_radius - 0.1
    obs = sim.observe()
    assert not set(targets) & set(obs.instances)
    assert sim.set_robot_pose(ep.start)  # free space


def test_every_sampled_episode_meets_the_constraints(sim):
    eps = sim.episodes(task(episodes_per_scene=25, scenes=["apartment_1", "apartment_3"]), seed=3)
    assert len(eps) == 50
    assert [e.episode_id for e in eps[:2]] == ["apartment_1-0", "apartment_1-1"]
    assert len({e.episode_id for e in eps}) == 50 and len({e.target for e in eps}) > 5
    for ep in eps:
        check_episode(sim, ep)
        assert ep.scene_payload["scene_set"] == "procedural" and ep.scene_payload["layout_seed"] == 0


def test_targets_may_hide_in_closed_containers(sim):
    hidden = 0
    for ep in sim.episodes(task(episodes_per_scene=25), seed=0):
        sim.reset(ep)
        hidden += any(sim.world.instances[i].relation == "inside" for i in sim.ground_truth().target_instances)
    assert hidden >= 3  # the sampler does not avoid targets stored in closed containers


def test_reset_reuses_the_scene_and_closes_everything(sim):
    eps = sim.episodes(task(episodes_per_scene=2), seed=0)
    sim.reset(eps[0])
    world = sim.world
    door = next(i for i, inst in world.instances.items() if inst.kind == "door")
    world.set_joint(door, [math.pi / 2])
    sim.reset(eps[1])
    assert sim.world is world and not world.instances[door].is_open
    assert sim.robot_pose() == eps[1].start


def test_episode_files_round_trip(sim, tmp_path):
    eps = sim.episodes(task(episodes_per_scene=3), seed=5)
    path = tmp_path / "episodes.jsonl"
    save_episodes(path, eps)
    loaded = sim.episodes(task(episodes_file=str(path), max_episodes=2), seed=999)
    assert loaded == eps[:2] == load_episodes(path)[:2]
    sim.reset(loaded[1])
    assert sim.robot_pose() == eps[1].start
    stale = EpisodeSpec.from_json({**eps[0].to_json(), "scene_payload": {**eps[0].scene_payload, "layout_digest": "0"}})
    for other in ("apartment_3", "apartment_1"):  # a rebuilt and a cached scene
        sim.load_scene({**SCENE, "name": other})
        with pytest.raises(ValueError, match="sample the episodes again"):
            sim.reset(stale)


def test_fuzzy_queries_pick_a_reachable_accepted_category(sim, tmp_path):
    sim.load_scene(SCENE)
    cats = sorted({i.category for i in sim.world.instances.values() if i.kind == "object"})
    qfile = tmp_path / "queries.json"
    qfile.write_text(json.dumps([{"query": "something from the list", "accepted": cats[:6]},
                                 {"query": "a thing that does not exist", "accepted": ["unicorn"]}]))
    eps = sim.episodes(task(kind="fuzzy", fuzzy_queries=str(qfile), episodes_per_scene=4), seed=0)
    assert len(eps) == 4
    for ep in eps:
        assert ep.query == "something from the list" and ep.accepted == tuple(cats[:6]) and ep.target in cats[:6]
        check_episode(sim, ep)
    qfile.write_text(json.dumps([{"query": "x", "accepted": []}]))
    with pytest.raises(Exception, match=r"\[0\]\.accepted"):
        sim.episodes(task(kind="fuzzy", fuzzy_queries=str(qfile)), seed=0)


def test_ground_truth_tables(sim):
    eps = sim.episodes(task(episodes_per_scene=1), seed=0)
    sim.reset(eps[0])
    gt = sim.ground_truth()
    lay = sim.world.layout
    assert gt.room_types == {r.room_id: r.room_type for r in lay.rooms}
    inside = {i: c for i, c in gt.object_container.items()}
    assert inside and all(gt.object_category[c] in {f.category for f in lay.furniture} for c in inside.values())
    assert gt.occupancy.shape == gt.frame.shape and gt.frame.cell_size == 0.075
    assert set(np.unique(gt.occupancy)) <= {0, 1, 2} and (gt.occupancy == FREE).mean() > 0.2
    for inst in sim.world.instances.values():  # every object lies in its room's polygon
        if inst.kind == "object":
            assert gt.room_of_point(*inst.center[:2]) == gt.object_room[inst.iid]


# -- errors ------------------------------------------------------------------------------
def test_malformed_spec_error_names_the_field(tmp_path, capsys):
    from momallm_pipeline_plugins.simulator.scene_cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text("rooms:\n  - type: kitchen\n  - type: bedroom\n    size: [3, -1]\n")
    assert main([str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "rooms[1].size" in err and "bad.yaml" in err and len(err.strip().splitlines()) == 1
    s = PybulletSimulator({"width": 32, "height": 32})
    try:
        with pytest.raises(SceneSpecError, match=r"rooms\[1\]\.size"):
            s.episodes(task(scene_set="files", scenes=[str(bad)]), seed=0)
    finally:
        s.shutdown()


def test_bad_config_values_are_refused():
    with pytest.raises(ValueError, match="simulator.renderer"):
        PybulletSimulator({"renderer": "vulkan"})
    with pytest.raises(ValueError, match="simulator.depth_far"):
        PybulletSimulator({"depth_far": 50.0})
    conf = OmegaConf.load(__import__("pathlib").Path(__file__).parents[1] / "conf" / "simulator" / "pybullet.yaml")
    conf.pop("defaults")
    merged = OmegaConf.merge(OmegaConf.structured(PybulletConfig), conf)  # the YAML mirrors the schema
    assert OmegaConf.to_container(merged) == OmegaConf.to_container(OmegaConf.structured(PybulletConfig))


def test_momallm_scene_writes_picture_and_ground_truth(tmp_path):
    from momallm_pipeline_plugins.simulator.scene_cli import main

    assert main(["procedural/apartment_1", "--out", str(tmp_path)]) == 0
    png, js = tmp_path / "apartment_1.png", tmp_path / "apartment_1.json"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 50_000
    data = json.loads(js.read_text())
    layout = Layout.from_json(data["layout"])
    assert [(r["type"], r["polygon"]) for r in data["rooms"]] == \
        [(r.room_type, [list(p) for p in r.polygon()]) for r in layout.rooms]
    assert data["episode"]["target_instances"] and data["episode"]["shortest_path_length"] > 0
    with pytest.raises(SystemExit):
        main(["--out", str(tmp_path)])
    assert main(["nowhere/thing", "--out", str(tmp_path)]) == 2
