"""Which scenes a task names, how a scene's layout is made, and episode sampling.

An episode (METHOD.md): a random start in free space, and a target category with no
instance in the start room and at least one instance reachable from the start (possibly
inside a closed container), not visible from the start pose. Sampling is seeded per
scene from ``(seed, scene key)``, so adding a scene leaves the others' episodes alone.

``EpisodeSpec.scene_payload`` holds what ``reset`` needs to rebuild the scene:
``{"scene_set", "name", "split", "layout_seed", "layout_digest"}`` (the digest guards a saved
episode set against a changed layout generator); a payload may instead carry a whole
``"layout"`` (``Layout.to_json()``), which is then used as it is.
"""

from __future__ import annotations

import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from momallm_pipeline.data import EpisodeSpec, Pose2D, load_episodes
from momallm_pipeline.errors import UserError

if TYPE_CHECKING:  # pragma: no cover
    from .bullet_backend import PybulletSimulator
    from .layout import Layout


class EpisodeSamplingError(UserError):
    """The task's episodes cannot be made (no valid draw, a bad episode or query file); the
    message names the scene or file and the reason, and the CLI prints it as one line."""


def scene_key(payload: Mapping[str, Any]) -> str:
    """Identifies a built scene: equal keys give the identical world."""
    if "layout" in payload:
        blob = json.dumps(payload["layout"], sort_keys=True).encode()
        return f"layout:{payload.get('name', '?')}:{zlib.crc32(blob):08x}"
    return f"{payload['scene_set']}/{payload['name']}@{payload.get('layout_seed', 0)}"


def layout_digest(layout: "Layout") -> str:
    """A fingerprint of a layout, stored with sampled episodes: a saved episode set is only
    valid on the very layout it was drawn on (the generator may change between versions)."""
    return f"{zlib.crc32(json.dumps(layout.to_json(), sort_keys=True).encode()):08x}"


def scene_label(scene_set: str, name: str) -> str:
    """The scene's short name in episode ids and results (a spec file's stem for files)."""
    return Path(name).stem if scene_set == "files" else name


def load_layout(payload: Mapping[str, Any]) -> "Layout":
    """Build the layout a payload names (deterministic in the layout seed)."""
    from .layout import Layout, build_layout
    from .scene_sets import resolve_scene

    if "layout" in payload:
        return Layout.from_json(payload["layout"])
    spec = resolve_scene(payload["scene_set"], payload["name"], payload.get("split", "test"))
    layout = build_layout(spec, np.random.default_rng(int(payload.get("layout_seed", 0))))
    return layout


def task_payloads(task: Any, layout_seed: int) -> list[dict[str, Any]]:
    """One scene payload per scene of the task (all scenes of the split when none named)."""
    from .scene_sets import list_scenes

    scene_set = str(task.scene_set)
    split = str(task.get("split", "test"))
    names = list(task.scenes or []) or list_scenes(scene_set, split)
    if not names:
        raise EpisodeSamplingError(f"task.scenes is empty and scene set {scene_set!r} has no scenes in split {split!r}")
    return [{"scene_set": scene_set, "name": str(n), "split": split, "layout_seed": int(layout_seed)} for n in names]


@dataclass(frozen=True)
class FuzzyQuery:
    query: str
    accepted: tuple[str, ...]


def load_fuzzy_queries(path: str) -> list[FuzzyQuery]:
    """``[{"query": str, "accepted": [category, ...]}, ...]`` from a JSON file, validated."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise EpisodeSamplingError(f"task.fuzzy_queries {path!r}: cannot read JSON: {exc}") from exc
    if not isinstance(data, list) or not data:
        raise EpisodeSamplingError(f"task.fuzzy_queries {path!r}: expected a non-empty list of {{query, accepted}}")
    out = []
    for k, q in enumerate(data):
        if not isinstance(q, dict) or not isinstance(q.get("query"), str) or not q["query"].strip():
            raise EpisodeSamplingError(f"task.fuzzy_queries {path!r}: [{k}].query: expected a non-empty string")
        acc = q.get("accepted")
        if not isinstance(acc, list) or not acc or not all(isinstance(a, str) and a for a in acc):
            raise EpisodeSamplingError(f"task.fuzzy_queries {path!r}: [{k}].accepted: expected a non-empty list of categories")
        out.append(FuzzyQuery(q["query"].strip(), tuple(acc)))
    return out


def _derived_seed(*parts: int) -> int:
    return int(np.random.SeedSequence([int(p) & 0xFFFFFFFF for p in parts]).generate_state(1)[0])


def sample_scene(sim: "PybulletSimulator", payload: Mapping[str, Any], count: int, seed: int,
                 queries: Sequence[FuzzyQuery] | None = None, max_attempts: int = 400) -> list[EpisodeSpec]:
    """``count`` episodes in one scene (builds it in ``sim``)."""
    sim.load_scene(payload)
    world = sim.world
    crc = zlib.crc32(scene_key(payload).encode())
    rng = np.random.default_rng([seed & 0xFFFFFFFF, crc])
    label = scene_label(payload.get("scene_set", "inline"), payload["name"])
    payload = {**payload, "layout_digest": layout_digest(world.layout)}
    frame, trav = sim.nav_map()
    cells = np.argwhere(trav)
    if len(cells) == 0:
        raise EpisodeSamplingError(f"scene {label}: no free floor wide enough for the robot")
    objects = [i for i in world.instances.values() if i.kind == "object"]
    by_cat: dict[str, list] = {}
    for inst in objects:
        by_cat.setdefault(inst.category, []).append(inst)
    rooms = world.layout.rooms
    episodes: list[EpisodeSpec] = []
    attempts = 0
    while len(episodes) < count:
        attempts += 1
        if attempts > max_attempts * max(count, 1):
            raise EpisodeSamplingError(
                f"scene {label}: found only {len(episodes)} of {count} episodes after {attempts - 1} draws "
                f"(each needs a start in a room, a target category absent from it and reachable, not visible)")
        cell = cells[rng.integers(len(cells))]
        xy = frame.to_world(cell) + rng.uniform(-0.5, 0.5, 2) * frame.cell_size
        room = next((r for r in rooms if r.contains(float(xy[0]), float(xy[1]))), None)
        if room is None:
            continue
        pose = Pose2D(float(xy[0]), float(xy[1]), float(rng.uniform(-math.pi, math.pi)))
        if not sim.set_robot_pose(pose, check_collision=True):
            continue
        field = sim.path_field(pose)
        lengths = {i.iid: sim.approach_length(field, i) for i in objects}
        options = _options(by_cat, lengths, room.room_id, queries)
        if not options:
            continue
        order = rng.permutation(len(options))
        visible = None
        for k in order:
            target, accepted, query = options[int(k)]
            if visible is None:
                visible = sim.visible_categories(pose)
            if any(a in visible for a in accepted):
                continue
            n = len(episodes)
            episodes.append(EpisodeSpec(
                episode_id=f"{label}-{n}", scene=label, target=target, seed=_derived_seed(seed, crc, n),
                start=pose, accepted=accepted if query else (), query=query, scene_payload=dict(payload)))
            break
    return episodes


def _options(by_cat, lengths, start_room: int, queries):
    """(target, accepted, query) choices valid for a start in ``start_room``."""
    def reachable(cat: str) -> float:
        return min((lengths[i.iid] for i in by_cat.get(cat, [])), default=math.inf)

    if queries is None:
        out = []
        for cat, insts in sorted(by_cat.items()):
            if any(i.room_id == start_room for i in insts) or not math.isfinite(reachable(cat)):
                continue
            out.append((cat, (cat,), None))
        return out
    out = []
    for q in queries:  # as for a category: nothing accepted in the start room, one reachable
        accepted = [i for c in q.accepted for i in by_cat.get(c, [])]
        outside = [i for i in accepted if math.isfinite(lengths[i.iid])]
        if not outside or any(i.room_id == start_room for i in accepted):
            continue
        nearest = min(outside, key=lambda i: lengths[i.iid])
        out.append((nearest.category, q.accepted, q.query))
    return out


def task_episodes(sim: "PybulletSimulator", task: Any, seed: int) -> list[EpisodeSpec]:
    """The task's episodes: loaded from ``task.episodes_file`` or sampled per scene."""
    if task.get("episodes_file"):
        try:
            episodes = load_episodes(task.episodes_file)
        except (OSError, ValueError) as exc:
            raise EpisodeSamplingError(f"task.episodes_file {str(task.episodes_file)!r}: {exc}") from None
    else:
        queries = None
        if str(task.get("kind", "object")) == "fuzzy":
            if not task.get("fuzzy_queries"):
                raise EpisodeSamplingError("task.kind=fuzzy needs task.fuzzy_queries (a JSON file of {query, accepted})")
            queries = load_fuzzy_queries(str(task.fuzzy_queries))
        per_scene = int(task.get("episodes_per_scene", 25))
        episodes = []
        for payload in task_payloads(task, sim.layout_seed):
            episodes.extend(sample_scene(sim, payload, per_scene, seed, queries,
                                         max_attempts=int(sim.cfg.max_start_draws)))
    if task.get("max_episodes") is not None:
        episodes = episodes[: int(task.max_episodes)]
    return episodes
