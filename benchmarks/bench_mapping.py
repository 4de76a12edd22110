"""Mapping and baseline benchmark: mapper update time per frame, and greedy's episodes.

Runs ``planner=greedy`` (or ``--planner random``) through the real runner on the
``igibson_like`` test scenes and prints one table:

- the mapper's update time per frame (median, p95), split into the integration of the
  frame (voxels + BEV columns) and the full ``update`` (which also builds the MapState:
  object footprints and frontiers);
- per scene: episodes, wall time and low-level steps per episode (median);
- SR / SPL / AUC-E (percent, ``momallm_pipeline.metrics``) over all episodes.

Usage::

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mapping.py --episodes-per-scene 2
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np


def compose_config(args):
    from hydra import compose, initialize_config_module

    overrides = [f"planner={args.planner}", "task.scene_set=igibson_like", f"task.split={args.split}",
                 f"task.episodes_per_scene={args.episodes_per_scene}", "output.progress=off",
                 f"output.episode_figures={'true' if args.figures else 'false'}", f"seed={args.seed}"]
    overrides.append(f"task.scenes=[{','.join(args.scenes)}]")  # empty: every scene of the split
    overrides += args.override
    with initialize_config_module(config_module="momallm_pipeline_conf", version_base="1.3"):
        return compose("config", overrides=overrides)


def instrument_mapper(times: dict[str, list[float]]):
    """Time VoxelBEVMapper._integrate and .update for every frame of the run."""
    from momallm_pipeline_plugins.mapper.voxel_bev import VoxelBEVMapper

    integrate, update = VoxelBEVMapper._integrate, VoxelBEVMapper.update

    def timed_integrate(self, obs):
        t = time.perf_counter()
        integrate(self, obs)
        times["integrate"].append(time.perf_counter() - t)

    def timed_update(self, obs):
        t = time.perf_counter()
        out = update(self, obs)
        times["update"].append(time.perf_counter() - t)
        return out

    VoxelBEVMapper._integrate = timed_integrate
    VoxelBEVMapper.update = timed_update


def instrument_episodes(walls: dict[str, float]):
    """Wall time of every EpisodeRunner.run, by episode id."""
    from momallm_pipeline.runner import EpisodeRunner

    original = EpisodeRunner.run

    def timed(self, episode):
        t = time.perf_counter()
        out = original(self, episode)
        walls[episode.episode_id] = time.perf_counter() - t
        return out

    EpisodeRunner.run = timed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="greedy")
    ap.add_argument("--split", default="test")
    ap.add_argument("--scenes", nargs="*", default=[])
    ap.add_argument("--episodes-per-scene", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--figures", action="store_true", help="also write the per-episode figures")
    ap.add_argument("--out", default=None, help="run directory (default: a temporary one)")
    ap.add_argument("--override", nargs="*", default=[], help="extra Hydra overrides")
    args = ap.parse_args()

    from momallm_pipeline import metrics
    from momallm_pipeline.cli import _load_host
    from momallm_pipeline.outputs import EPISODES_FILE, read_records
    from momallm_pipeline.runner import run

    host = _load_host()
    cfg = compose_config(args)
    times: dict[str, list[float]] = defaultdict(list)
    instrument_mapper(times)
    walls: dict[str, float] = {}
    instrument_episodes(walls)
    run_dir = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench_mapping_"))
    started = time.perf_counter()
    run(cfg, run_dir, host)
    total = time.perf_counter() - started
    records = read_records(run_dir / EPISODES_FILE)

    ms = {k: np.asarray(v) * 1e3 for k, v in times.items()}
    print(f"\nrun dir: {run_dir}   planner: {args.planner}   episodes: {len(records)}   total wall: {total:.0f} s")
    print(f"frames mapped: {len(ms.get('integrate', []))}")
    print("| mapper, per frame | median ms | p95 ms |")
    print("|---|---|---|")
    for key, label in (("integrate", "integrate (voxels + BEV columns)"), ("update", "update (+ MapState, frontiers)")):
        if len(ms.get(key, [])):
            print(f"| {label} | {np.median(ms[key]):.1f} | {np.percentile(ms[key], 95):.1f} |")

    by_scene: dict[str, list[dict]] = defaultdict(list)
    for r in records:
        by_scene[r["scene"]].append(r)
    print("\n| scene | episodes | success | wall s / episode (median) | low-level steps (median) | distance m (median) |")
    print("|---|---|---|---|---|---|")
    for scene, rs in sorted(by_scene.items()):
        wall = [walls.get(r["episode_id"], float("nan")) for r in rs]
        print(f"| {scene} | {len(rs)} | {sum(r['success'] for r in rs)} | {np.nanmedian(wall):.1f} | "
              f"{np.median([r['low_level_steps'] for r in rs]):.0f} | {np.median([r['distance_traveled'] for r in rs]):.1f} |")
    s = metrics.summarize(records, budget=int(cfg.metrics.budget))
    print("\n| planner | episodes | SR | SPL | AUC-E | interactions | distance m |")
    print("|---|---|---|---|---|---|---|")
    print(f"| {args.planner} | {s['episodes']} | {s['success_rate']:.1f} | {s['spl']:.1f} | {s['auc_e']:.1f} | "
          f"{s['object_interactions']:.1f} | {s['distance_traveled']:.1f} |")
    terminations = defaultdict(int)
    for r in records:
        terminations[r["termination"].split(":")[0]] += 1
    print("\nterminations:", json.dumps(dict(terminations)))


if __name__ == "__main__":
    main()
