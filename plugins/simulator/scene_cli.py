"""``momallm-scene SPEC_OR_SET [--seed N] --out DIR``: draw generated apartments.

SPEC_OR_SET is ``<set>/<name>`` (``igibson_like/Wainscott_0``, ``procedural/apartment_3``),
a whole set (``igibson_like``: every scene of ``--split``), or a path to a YAML/JSON spec
file. For each scene it writes ``<scene>.png`` (top-down picture with one sampled
episode's start, targets and shortest path) and ``<scene>.json`` (ground truth: rooms
with type and polygon, doors, furniture, objects with room and container, the episode,
and the full layout).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

SETS = ("procedural", "igibson_like")


def parse_target(arg: str, split: str | None) -> list[tuple[str, str, str]]:
    """(scene_set, name, split) triples that SPEC_OR_SET names. A named house takes the
    split it belongs to unless ``split`` is given; a whole set defaults to test."""
    from .scene_sets import list_scenes

    path = Path(arg)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or path.is_file():
        if not path.is_file():
            raise ValueError(f"SPEC_OR_SET: spec file {arg!r} does not exist")
        return [("files", str(path), split or "test")]
    if arg in SETS:
        return [(arg, n, split or "test") for n in list_scenes(arg, split or "test")]
    head, _, name = arg.partition("/")
    if head in SETS and name:
        if split is None:
            split = next((s for s in ("test", "train") if name in list_scenes(head, s)), "test")
        return [(head, name, split)]
    raise ValueError(f"SPEC_OR_SET: {arg!r} is neither a spec file nor <set>/<name> or <set> (sets: {', '.join(SETS)})")


def scene_record(sim, payload: dict[str, Any], episode) -> dict[str, Any]:
    """The ground-truth JSON of one scene (and its sampled episode)."""
    world = sim.world
    lay = world.layout
    truth = sim.ground_truth() if episode is not None else None
    rooms = [{"id": r.room_id, "type": r.room_type, "polygon": [list(p) for p in r.polygon()],
              "area": round(r.area, 3)} for r in lay.rooms]
    doors, furniture, objects = [], [], []
    for iid, inst in sorted(world.instances.items()):
        if inst.kind == "door":
            d = inst.door
            doors.append({"instance_id": iid, "center": list(d.center), "width": d.width, "rooms": list(d.rooms),
                          "wall_axis": d.wall_axis, "hinge": d.hinge, "swing_into": d.swing_into})
        elif inst.kind == "object":
            objects.append({"instance_id": iid, "category": inst.category, "room": inst.room_id,
                            "container": inst.container, "relation": inst.relation,
                            "position": [round(v, 4) for v in inst.center]})
        else:
            f = inst.item
            furniture.append({"instance_id": iid, "category": inst.category, "kind": inst.kind, "room": inst.room_id,
                              "footprint": [round(v, 4) for v in f.footprint()], "height": f.size[2],
                              "articulation": f.articulation, "parts": f.parts, "front_normal": list(f.front_normal())})
    record = {"scene": lay.name, "scene_set": payload["scene_set"], "source": payload["name"],
              "layout_seed": payload["layout_seed"], "bounds": list(lay.bounds), "rooms": rooms, "doors": doors,
              "furniture": furniture, "objects": objects}
    if episode is not None:
        record["episode"] = {"episode_id": episode.episode_id, "target": episode.target,
                             "start": {"x": episode.start.x, "y": episode.start.y, "yaw": episode.start.yaw},
                             "target_instances": truth.target_instances,
                             "shortest_path_length": truth.shortest_path_length}
    record["layout"] = lay.to_json()
    return record


def render_scene(sim, payload: dict[str, Any], out: Path, episode_seed: int, with_episode: bool = True) -> tuple[Path, Path]:
    from momallm_pipeline_plugins.simulator.episodes import sample_scene, scene_label

    from .scene_figure import draw_layout

    episode = None
    if with_episode:
        episode = sample_scene(sim, payload, 1, episode_seed)[0]
        sim.reset(episode)
    else:
        sim.load_scene(payload)
    record = scene_record(sim, payload, episode)
    label = scene_label(payload["scene_set"], payload["name"])
    png, js = out / f"{label}.png", out / f"{label}.json"
    lay = sim.world.layout
    title = f"{payload['scene_set']}/{label} (layout seed {payload['layout_seed']}): {len(lay.rooms)} rooms, " \
            f"{len(lay.furniture)} furniture, {len(lay.objects)} objects"
    kwargs: dict[str, Any] = {}
    if episode is not None:
        from .ground_truth import shortest_path

        ids = record["episode"]["target_instances"]
        targets = [sim.world.instances[i].center[:2] for i in ids]
        frame, trav = sim.nav_map()
        goal = np.zeros(trav.shape, dtype=bool)
        for i in ids:
            goal |= sim.approach_mask(sim.world.instances[i])
        kwargs = dict(start=episode.start, targets=targets, target_label=episode.target,
                      path=shortest_path(trav, frame, (episode.start.x, episode.start.y), goal))
        title += f"; episode: find {episode.target.replace('_', ' ')}, " \
                 f"shortest path {record['episode']['shortest_path_length']:.1f} m"
    draw_layout(lay, str(png), title=title, **kwargs)
    js.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    return png, js


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="momallm-scene", description=__doc__.split("\n\n")[0])
    parser.add_argument("spec_or_set", metavar="SPEC_OR_SET",
                        help="<set>/<name> (procedural/apartment_3, igibson_like/Wainscott_0), a set, or a spec file")
    parser.add_argument("--seed", type=int, default=0, help="layout seed (the simulator's layout_seed; default 0)")
    parser.add_argument("--episode-seed", type=int, default=0, help="seed of the episode drawn on the picture")
    parser.add_argument("--split", default=None, choices=("train", "test"),
                        help="split (default: the named house's own split; test for a whole set)")
    parser.add_argument("--no-episode", action="store_true", help="draw the scene without start and targets")
    parser.add_argument("--out", required=True, help="output directory")
    args = parser.parse_args(argv)

    from .scene_spec import SceneSpecError

    try:
        scenes = parse_target(args.spec_or_set, args.split)
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        from .bullet_backend import PybulletSimulator

        sim = PybulletSimulator({"layout_seed": args.seed})
        try:
            for scene_set, name, split in scenes:
                payload = {"scene_set": scene_set, "name": name, "split": split, "layout_seed": args.seed}
                png, js = render_scene(sim, payload, out, args.episode_seed, with_episode=not args.no_episode)
                print(f"wrote {png} and {js}")
        finally:
            sim.shutdown()
    except (SceneSpecError, ValueError, RuntimeError) as exc:
        print(f"momallm-scene: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
