"""Scene-graph update time per high-level step on the synthetic BEV apartments.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_scene_graph.py [--repeats 30] [--skeleton medial_axis]

For each apartment (4, 8, 12, 24 rooms, clean and furnished; ``benchmarks/data/synthetic_bev``,
a copy of ``shared/bench``) it times one full update as the runner does it, split into
its parts: graph (GVD skeleton, sparsification, networkx graph), rooms (door-density
cuts, components, links), assignment (objects and doors to rooms) and frontiers
(detection, hole filling, rooms, robot room). It prints median and p95 milliseconds
and the total per square metre explored, which should stay flat as apartments grow.
Every run also checks the answers (rooms, links, object rooms), so a fast wrong build
cannot pass unnoticed.

For scale: the original MoMa-LLM release needed about 1.0 s (4 rooms), 3.1 s (8), 6.9 s
(12) and 14.7 s (12, furnished) per step on identical inputs on a 2-core machine.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from momallm_pipeline_plugins.common.bench_maps import bench_paths, load_bench_map
from momallm_pipeline_plugins.graph_builder.voronoi import VoronoiConfig, VoronoiGraphBuilder
from momallm_pipeline_plugins.room_segmenter.door_density import DoorDensityConfig, DoorDensitySegmenter

DATA = Path(__file__).resolve().parent / "data" / "synthetic_bev"
RELEASE_SECONDS = {"synthetic_4rooms": 1.0, "synthetic_8rooms": 3.1, "synthetic_12rooms": 6.9,
                   "synthetic_12rooms_furnished": 14.7}
PARTS = ("graph", "rooms", "assignment", "frontiers", "total")


def check(bench, sg) -> str:
    """'ok' when rooms, links and object rooms all match the answers, else what is wrong."""
    truth = {}
    for rid, room in sg.rooms.items():
        cells = np.array([sg.nav_graph.graph.nodes[n]["cell"] for n in room.nodes])
        t = set(bench.true_room[cells[:, 0], cells[:, 1]].tolist()) - {-1}
        if len(t) != 1:
            return f"room {rid} spans {sorted(t)}"
        truth[rid] = t.pop()
    if sorted(truth.values()) != list(range(bench.n_rooms)):
        return f"{len(truth)} rooms for {bench.n_rooms}"
    if {tuple(sorted((truth[a], truth[b]))) for a, b in sg.room_links} != bench.door_links:
        return "links differ from doors"
    wrong = sum(truth[o.room_id] != bench.ground_truth.object_room[o.instance_id]
                for o in sg.objects.values() if o.kind != "door")
    return "ok" if wrong == 0 else f"{wrong} objects misplaced"


def time_one(bench, builder, segmenter) -> tuple[dict[str, float], object]:
    t0 = time.perf_counter()
    graph = builder.build(bench.map_state)
    t1 = time.perf_counter()
    sg = segmenter.segment(bench.map_state, graph)
    t2 = time.perf_counter()
    parts = {"graph": t1 - t0, **segmenter.timings, "total": t2 - t0}
    return parts, sg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=30, help="timed updates per apartment")
    ap.add_argument("--skeleton", default="medial_axis", choices=("medial_axis", "thin"))
    ap.add_argument("--assignment", default="viewpoint", choices=("viewpoint", "nearest"))
    ap.add_argument("--data", type=Path, default=DATA)
    args = ap.parse_args()

    builder = VoronoiGraphBuilder(OmegaConf.structured(VoronoiConfig(skeleton=args.skeleton)))
    segmenter = DoorDensitySegmenter(OmegaConf.structured(DoorDensityConfig(object_assignment=args.assignment)))
    paths = bench_paths(args.data)
    if not paths:
        raise SystemExit(f"no synthetic_*rooms*.npz in {args.data}")
    time_one(load_bench_map(paths[0]), builder, segmenter)  # imports and first-call set-up

    header = (f"{'apartment':30s} {'m2':>6s} {'nodes':>5s} "
              + " ".join(f"{p + ' med/p95':>17s}" for p in PARTS) + f" {'ms/100m2':>8s} {'vs release':>10s} check")
    print(f"scene-graph update, ms (median/p95 of {args.repeats}); skeleton={args.skeleton}, "
          f"assignment={args.assignment}")
    print(header)
    print("-" * len(header))
    for path in paths:
        bench = load_bench_map(path)
        runs, sg = [], None
        for _ in range(args.repeats):
            parts, sg = time_one(bench, builder, segmenter)
            runs.append([parts[p] for p in PARTS])
        ms = np.asarray(runs) * 1000.0
        med, p95 = np.median(ms, axis=0), np.percentile(ms, 95, axis=0)
        area = bench.map_state.explored_area
        release = RELEASE_SECONDS.get(path.stem)
        speedup = f"{release * 1000 / med[-1]:9.0f}x" if release else f"{'':>10s}"
        cols = " ".join(f"{m:8.1f}/{p:<8.1f}" for m, p in zip(med, p95))
        print(f"{path.stem:30s} {area:6.1f} {sg.nav_graph.graph.number_of_nodes():5d} {cols} "
              f"{med[-1] / area * 100:8.2f} {speedup} {check(bench, sg)}")


if __name__ == "__main__":
    main()
