"""Simulator benchmark: frames per second at 128 and 256 px, scene build time and memory
for a 12-room apartment, and the cost of the other per-step calls.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_simulator.py [--frames 200] [--scene procedural/apartment_N]

Build time and memory are measured in a fresh child process per resolution, so the RSS
delta is the scene's own (pybullet bodies + layout + instance tables), not this script's.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

CHILD = r"""
import json, math, os, sys, time
import numpy as np

def rss_mb():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20

args = json.loads(sys.argv[1])
from momallm_pipeline.data import Pose2D
from momallm_pipeline_plugins.simulator.bullet_backend import PybulletSimulator
from momallm_pipeline_plugins.simulator.episodes import load_layout
payload = args["payload"]
sim = PybulletSimulator({"width": args["px"], "height": args["px"], "renderer": args["renderer"]})
t0 = time.perf_counter(); layout = load_layout(payload); t_layout = time.perf_counter() - t0
rss0 = rss_mb()
t0 = time.perf_counter(); sim.load_scene(payload); t_build = time.perf_counter() - t0
rss1 = rss_mb()
t0 = time.perf_counter(); frame, trav = sim.nav_map(); t_nav = time.perf_counter() - t0
cells = np.argwhere(trav)
rng = np.random.default_rng(0)
poses = []
while len(poses) < 20:
    xy = frame.to_world(cells[rng.integers(len(cells))])
    p = Pose2D(float(xy[0]), float(xy[1]), float(rng.uniform(-math.pi, math.pi)))
    if sim.set_robot_pose(p):
        poses.append(p)
sim.observe()
n = args["frames"]
t0 = time.perf_counter()
for k in range(n):
    sim.set_robot_pose(poses[k % len(poses)], check_collision=False)
    sim.observe()
t_obs = (time.perf_counter() - t0) / n
t0 = time.perf_counter()
for k in range(200):
    sim.set_robot_pose(poses[k % len(poses)], check_collision=True)
t_pose = (time.perf_counter() - t0) / 200
t0 = time.perf_counter(); occ, _ = sim.true_occupancy(); t_occ = time.perf_counter() - t0
# opening containers: can the robot open it from a stand-off in front, and what shows?
opened = {"revolute": [0, 0, 0, 0], "prismatic": [0, 0, 0, 0]}  # containers, opened, any shown, objects shown/total
t_open, n_open = 0.0, 0
w = sim.world
for iid, inst in w.instances.items():
    inside = [i.iid for i in w.instances.values() if i.container == iid and i.relation == "inside"]
    if not inside or not inst.parts or inst.kind == "door":
        continue
    row = opened[inst.parts[0].joint]
    row[0] += 1
    nx, ny = inst.item.front_normal()
    for off in (0.8, 1.0, 1.2, 1.4):
        x, y = inst.item.front_point(off)
        if not sim.set_robot_pose(Pose2D(x, y, math.atan2(-ny, -nx))):
            continue
        t0 = time.perf_counter(); ok, _ = sim.open(iid); t_open += time.perf_counter() - t0; n_open += 1
        if ok:
            seen = set(sim.observe().instances) & set(inside)
            row[1] += 1; row[2] += bool(seen); row[3] += len(seen) / len(inside)
            sim.close(iid)
            break
from omegaconf import OmegaConf
task = OmegaConf.create({"kind": "object", "scene_set": payload["scene_set"], "scenes": [payload["name"]],
                         "split": payload["split"], "episodes_per_scene": 25})
t0 = time.perf_counter(); eps = sim.episodes(task, 0); t_eps = time.perf_counter() - t0
print(json.dumps({"px": args["px"], "renderer": sim.renderer, "rooms": len(layout.rooms),
                  "bodies": len(sim.world.body_uids()), "objects": len(layout.objects),
                  "furniture": len(layout.furniture), "doors": len(layout.doors),
                  "layout_s": t_layout, "build_s": t_build, "nav_s": t_nav, "rss_mb": rss1 - rss0,
                  "fps": 1.0 / t_obs, "pose_check_ms": t_pose * 1e3, "occupancy_ms": t_occ * 1e3,
                  "episodes_s": t_eps, "n_episodes": len(eps), "opened": opened,
                  "open_ms": 1e3 * t_open / max(n_open, 1)}))
"""


def twelve_room_scene() -> str:
    """The first procedural apartment with 12 rooms."""
    from momallm_pipeline_plugins.simulator.scene_sets import procedural_spec

    for n in range(200):
        if len(procedural_spec(n).rooms) == 12:
            return f"apartment_{n}"
    raise SystemExit("no 12-room procedural apartment among seeds 0..199")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--scene", default=None, help="<set>/<name>; default: the first 12-room procedural apartment")
    ap.add_argument("--renderer", default="tiny", choices=("tiny", "egl"))
    args = ap.parse_args()
    if args.scene:
        scene_set, _, name = args.scene.partition("/")
    else:
        scene_set, name = "procedural", twelve_room_scene()
    payload = {"scene_set": scene_set, "name": name, "split": "test", "layout_seed": 0}
    rows = []
    for px in (128, 256):
        spec = json.dumps({"payload": payload, "px": px, "frames": args.frames, "renderer": args.renderer})
        out = subprocess.run([sys.executable, "-c", CHILD, spec], capture_output=True, text=True,
                             env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
        if out.returncode != 0:
            raise SystemExit(f"benchmark child failed:\n{out.stderr[-3000:]}")
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    r = rows[0]
    print(f"scene {scene_set}/{name}: {r['rooms']} rooms, {r['doors']} doors, {r['furniture']} furniture, "
          f"{r['objects']} objects, {r['bodies']} pybullet bodies; renderer {r['renderer']}")
    print()
    print("| measure | 128 px | 256 px |")
    print("|---|---|---|")
    fmt = [("observe() frames per second", "fps", "{:.1f}"),
           ("observe() ms per frame", None, None),
           ("layout generation (s)", "layout_s", "{:.3f}"),
           ("scene build in pybullet (s)", "build_s", "{:.3f}"),
           ("scene memory, RSS delta (MB)", "rss_mb", "{:.1f}"),
           ("navigation map (s)", "nav_s", "{:.3f}"),
           ("set_robot_pose with collision check (ms)", "pose_check_ms", "{:.3f}"),
           ("true_occupancy() (ms)", "occupancy_ms", "{:.1f}"),
           ("open() incl. swing checks (ms)", "open_ms", "{:.2f}"),
           ("episodes(): 25 sampled (s)", "episodes_s", "{:.2f}")]
    for label, key, f in fmt:
        if key is None:
            print(f"| {label} | {1e3 / rows[0]['fps']:.2f} | {1e3 / rows[1]['fps']:.2f} |")
        else:
            print(f"| {label} | {f.format(rows[0][key])} | {f.format(rows[1][key])} |")
    print()
    print("Containers holding objects, opened from the nearest free stand-off of 0.8/1.0/1.2/1.4 m in front:")
    print()
    print("| joint | px | containers | opened | any content visible | share of contents visible |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        for joint, (n, ok, any_seen, share) in row["opened"].items():
            print(f"| {joint} | {row['px']} | {n} | {ok} | {any_seen} | {share / max(ok, 1):.2f} |")


if __name__ == "__main__":
    main()
