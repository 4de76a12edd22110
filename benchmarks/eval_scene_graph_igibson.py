"""How right the scene graph is on the igibson_like test houses, fully explored.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/eval_scene_graph_igibson.py [--scenes A B] [--figures DIR]

Scripted exploration, per house: every door is opened (the robot is placed in front of
it and uses the simulator's own ``open``), then the robot visits the centre of every room
in a greedy nearest-first tour, following A* paths on the simulator's traversable map,
rendering a frame every ``--step`` metres and turning a full circle at each room centre.
Every frame goes through ``mapper=voxel_bev``. The final map goes through
``graph_builder=voronoi`` and ``room_segmenter=door_density`` (viewpoint and nearest
object assignment), the ``embedding`` and ``ground_truth`` room classifiers, and
``momallm_pipeline.diagnostics`` against the simulator's ground truth.

Rooms that the house joins by an opening without a door (e.g. kitchen and dining room)
cannot be told apart by a door-based method; they show up as under-segmentation.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from momallm_pipeline.data import Pose2D
from momallm_pipeline.diagnostics import compute_diagnostics
from momallm_pipeline.hookspecs import StageContext


def open_all_doors(sim) -> tuple[int, int]:
    """Open every door from a pose in front of it; (opened, doors)."""
    world = sim.world
    doors = [i for i in world.instances.values() if i.kind == "door"]
    opened = 0
    for inst in doors:
        slot = inst.door
        cx, cy = slot.center
        nx, ny = (0.0, 1.0) if slot.wall_axis == "x" else (1.0, 0.0)
        done = False
        for side in (1.0, -1.0):
            for dist in (1.0, 0.8, 1.3, 0.6):
                x, y = cx + side * nx * dist, cy + side * ny * dist
                if not sim.set_robot_pose(Pose2D(x, y, math.atan2(cy - y, cx - x))):
                    continue
                ok, _ = sim.open(inst.iid)
                if ok:
                    done = True
                    break
            if done:
                break
        opened += int(done)
    return opened, len(doors)


def room_goals(sim, frame, trav) -> dict[int, tuple[int, int]]:
    """Per room, the traversable cell inside it nearest its centre."""
    goals = {}
    cells = np.argwhere(trav)
    xy = frame.to_world(cells)
    for room in sim.world.layout.rooms:
        inside = (xy[:, 0] > room.xmin) & (xy[:, 0] < room.xmax) & (xy[:, 1] > room.ymin) & (xy[:, 1] < room.ymax)
        if not inside.any():
            continue
        c = np.array([(room.xmin + room.xmax) / 2, (room.ymin + room.ymax) / 2])
        k = np.flatnonzero(inside)[np.argmin(np.linalg.norm(xy[inside] - c, axis=1))]
        goals[room.room_id] = (int(cells[k, 0]), int(cells[k, 1]))
    return goals


def explore(sim, mapper, episode, step: float = 0.3, turns: int = 8) -> dict:
    """Drive the scripted tour, mapping every frame; returns counts."""
    import pyastar2d

    frame, trav = sim.nav_map()
    weights = np.where(trav, 1.0, np.inf).astype(np.float32)
    goals = room_goals(sim, frame, trav)
    start_cell = tuple(int(v) for v in frame.to_cell(episode.start.xy))
    if not trav[start_cell]:
        free = np.argwhere(trav)
        start_cell = tuple(free[np.argmin(np.abs(free - np.asarray(start_cell)).sum(1))])
    frames, rejected = 0, 0

    def look(pose: Pose2D) -> None:
        nonlocal frames, rejected
        if sim.set_robot_pose(pose, check_collision=True):
            mapper.update(sim.observe())
            frames += 1
        else:
            rejected += 1

    def spin(cell) -> None:
        x, y = frame.to_world(np.asarray(cell))
        for k in range(turns):
            look(Pose2D(float(x), float(y), 2 * math.pi * k / turns))

    here = start_cell
    spin(here)
    todo = dict(goals)
    stride = max(1, int(round(step / frame.cell_size)))
    while todo:
        rid = min(todo, key=lambda r: math.dist(todo[r], here))
        goal = todo.pop(rid)
        path = pyastar2d.astar_path(weights, here, goal, allow_diagonal=True)
        if path is None:
            continue
        pts = frame.to_world(path[::stride])
        for k in range(1, len(pts)):
            d = pts[k] - pts[k - 1]
            look(Pose2D(float(pts[k, 0]), float(pts[k, 1]), float(math.atan2(d[1], d[0]))))
        spin(goal)
        here = goal
    return {"frames": frames, "rejected": rejected, "rooms_visited": len(goals)}


def labelled(sg, labels):
    """The scene graph with the classifier's labels, as the runner applies them."""
    return replace(sg, rooms={r: replace(room, label=labels.get(r, room.label)) for r, room in sg.rooms.items()})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", nargs="*", default=None, help="igibson_like houses (default: all of the split)")
    ap.add_argument("--split", default="test", choices=("train", "test"))
    ap.add_argument("--show-labels", action="store_true", help="print each room's true type and embedding label")
    ap.add_argument("--dump-rooms", type=Path, default=None,
                    help="write each room's true type and objects (category, kind) as JSON, for tuning classifiers")
    ap.add_argument("--step", type=float, default=0.3, help="metres between frames along the tour")
    ap.add_argument("--figures", type=Path, default=None, help="write a scene-graph figure per house here")
    ap.add_argument("--components", default="all", choices=("all", "largest"),
                    help="graph_builder.components (largest: the paper's rule)")
    args = ap.parse_args()

    from momallm_pipeline_plugins.graph_builder.voronoi import VoronoiConfig, VoronoiGraphBuilder
    from momallm_pipeline_plugins.mapper.voxel_bev import VoxelBEVConfig, VoxelBEVMapper
    from momallm_pipeline_plugins.room_classifier.embedding import EmbeddingClassifierConfig, EmbeddingRoomClassifier
    from momallm_pipeline_plugins.room_classifier.ground_truth import (
        GroundTruthClassifierConfig,
        GroundTruthRoomClassifier,
    )
    from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter
    from momallm_pipeline_plugins.simulator.bullet_backend import PybulletSimulator
    from momallm_pipeline_plugins.simulator.pybullet import PybulletConfig
    from momallm_pipeline_plugins.simulator.scene_sets import list_scenes

    scenes = args.scenes or list_scenes("igibson_like", args.split)
    sim = PybulletSimulator(OmegaConf.structured(PybulletConfig()))
    mapper = VoxelBEVMapper(OmegaConf.structured(VoxelBEVConfig()))
    builder = VoronoiGraphBuilder(OmegaConf.structured(VoronoiConfig(components=args.components)))
    by_view = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig(object_assignment="viewpoint")))
    by_near = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig(object_assignment="nearest")))
    embedding = EmbeddingRoomClassifier(OmegaConf.structured(EmbeddingClassifierConfig()))
    oracle = GroundTruthRoomClassifier(OmegaConf.structured(GroundTruthClassifierConfig()),
                                       StageContext(OmegaConf.create({}), Path("."), None, lambda n: None,
                                                    ground_truth=lambda: sim.ground_truth()))

    # Warm up (imports, lookup tables) so the per-house timing is one steady-state update.
    from momallm_pipeline_plugins.common.bench_maps import load_bench_map

    warm = load_bench_map(Path(__file__).resolve().parent / "data" / "synthetic_bev" / "synthetic_4rooms.npz")
    by_view.segment(warm.map_state, builder.build(warm.map_state))

    cols = ("house", "rooms", "pred", "frames", "purity", "coverage", "over", "under",
            "obj_view", "obj_near", "lab_emb", "lab_gt", "sg_ms")
    print(" ".join(f"{c:>9s}" if i else f"{c:16s}" for i, c in enumerate(cols)))
    rows, dump = [], []
    task = OmegaConf.create({"kind": "object", "scene_set": "igibson_like", "scenes": [], "split": args.split,
                             "episodes_per_scene": 1, "max_episodes": None, "fuzzy_queries": None})
    for name in scenes:
        task.scenes = [name]
        (episode,) = sim.episodes(task, 0)
        sim.reset(episode)
        opened, n_doors = open_all_doors(sim)
        mapper.reset(episode)
        t0 = time.perf_counter()
        stats = explore(sim, mapper, episode, step=args.step)
        t_explore = time.perf_counter() - t0
        ms = mapper.state
        gt = sim.ground_truth()
        t0 = time.perf_counter()
        graph = builder.build(ms)
        sg_view = by_view.segment(ms, graph)
        t_sg = (time.perf_counter() - t0) * 1000
        sg_near = by_near.segment(ms, graph)
        d_view = compute_diagnostics(sg_view, gt)
        d_near = compute_diagnostics(sg_near, gt)
        sg_emb = labelled(sg_view, embedding.classify(sg_view))
        sg_gt = labelled(sg_view, oracle.classify(sg_view))
        lab_emb = compute_diagnostics(sg_emb, gt)["room_label_accuracy"]
        for rid, room in sg_emb.rooms.items():
            if args.show_labels:
                from momallm_pipeline_plugins.common.room_labels import room_categories

                print(f"    {room.label:18s} true {sg_gt.rooms[rid].label:18s} objects {room_categories(sg_emb, rid)}")
            dump.append({"house": name, "true": sg_gt.rooms[rid].label, "embedding": room.label,
                         "objects": [(o.category, o.kind) for o in sg_emb.objects_in(rid)]})
        lab_gt = compute_diagnostics(sg_gt, gt)["room_label_accuracy"]
        row = {"house": name, "rooms": len(gt.room_types), "pred": len(sg_view.rooms), "frames": stats["frames"],
               "purity": d_view["room_purity"], "coverage": d_view["room_coverage"],
               "over": d_view["over_segmented"], "under": d_view["under_segmented"],
               "obj_view": d_view["object_room_accuracy"], "obj_near": d_near["object_room_accuracy"],
               "lab_emb": lab_emb, "lab_gt": lab_gt, "sg_ms": t_sg}
        rows.append(row)
        print(" ".join(_fmt(row[c]) if i else f"{row[c]:16s}" for i, c in enumerate(cols)),
              f"  (doors opened {opened}/{n_doors}, explored {ms.explored_area:.0f} m2 in {t_explore:.0f} s)",
              flush=True)
        if args.figures is not None:
            from momallm_pipeline_plugins.viz.scene_graph_figure import draw_scene_graph

            draw_scene_graph(sg_emb, args.figures / f"scene_graph_{name}.png",
                             title=f"{name}: purity {d_view['room_purity']:.2f}, objects {d_view['object_room_accuracy']:.2f}")
    if rows:
        mean = {c: float(np.mean([r[c] for r in rows if r[c] is not None])) for c in cols[1:]}
        print(" ".join(_fmt(mean[c]) if i else f"{'mean':16s}" for i, c in enumerate(cols)))
    sim.shutdown()
    if args.dump_rooms is not None:
        import json

        args.dump_rooms.write_text(json.dumps(dump, indent=1))


def _fmt(v) -> str:
    if v is None:
        return f"{'-':>9s}"
    if isinstance(v, (int, np.integer)):
        return f"{int(v):9d}"
    return f"{v:9.3f}" if abs(v) <= 1.0 else f"{v:9.1f}"


if __name__ == "__main__":
    main()
