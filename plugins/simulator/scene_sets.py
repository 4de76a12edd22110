"""Scene sets: named collections of scene specs.

* ``procedural``: ``apartment_<N>`` is a random apartment drawn with seed N: 4-12 rooms
  around a corridor (a second, cross corridor from 10 rooms on). Train names use even N,
  test names odd N, so the splits never share an apartment.
* ``igibson_like``: the room programs and furniture inventories of the 15 iGibson
  interactive houses (``data/igibson_like.json``, derived from bddl by
  ``scripts/derive_igibson_like.py``), with the MoMa-LLM paper's train/test split. The
  houses carry no geometry here; the floor plan is generated from the room list.
* ``files``: the name is a path to a user's YAML/JSON spec file.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

import numpy as np

from momallm_pipeline_plugins.simulator.scene_spec import SceneSpec, SceneSpecError

SCENE_SETS = ("procedural", "igibson_like", "files")
SPLITS = ("train", "test")
#: Number of names ``list_scenes("procedural", split)`` returns.
PROCEDURAL_LIST_SIZE = 10

#: Extra rooms a procedural apartment draws from, with weights (after the core rooms).
_EXTRA_ROOMS = {"bedroom": 3.0, "bathroom": 1.5, "closet": 1.5, "dining_room": 1.2, "storage_room": 1.0,
                "private_office": 1.0, "childs_room": 0.8, "utility_room": 0.6, "pantry_room": 0.5,
                "playroom": 0.4, "television_room": 0.4, "entryway": 0.5, "exercise_room": 0.2, "garage": 0.2}
_UNIQUE = {"kitchen", "living_room", "dining_room", "utility_room", "pantry_room", "garage", "entryway",
           "television_room", "exercise_room", "playroom"}


def procedural_spec(seed: int) -> SceneSpec:
    """A random apartment program: 4-12 rooms (corridors included), seeded."""
    rng = np.random.default_rng([seed, 0x5EED])
    n = int(rng.integers(4, 13))
    rooms = ["corridor", "kitchen", "living_room", "bedroom", "bathroom"][: max(4, min(n, 5))]
    if n >= 10:
        rooms.append("corridor")
    names = list(_EXTRA_ROOMS)
    w = np.array([_EXTRA_ROOMS[k] for k in names])
    while len(rooms) < n:
        k = names[int(rng.choice(len(names), p=w / w.sum()))]
        if k in _UNIQUE and k in rooms:
            continue
        rooms.append(k)
    d = {"name": f"apartment_{seed}", "seed": seed, "rooms": [{"type": r} for r in rooms], "on_overflow": "drop"}
    return SceneSpec.from_dict(d, source=f"procedural/apartment_{seed}")


@lru_cache(maxsize=1)
def igibson_houses() -> dict:
    text = resources.files("momallm_pipeline_plugins.simulator").joinpath("data/igibson_like.json").read_text()
    return json.loads(text)


def igibson_spec(name: str) -> SceneSpec:
    data = igibson_houses()
    house = data["houses"].get(name)
    if house is None:
        raise SceneSpecError(f"task.scenes: unknown igibson_like house {name!r} "
                             f"(known: {', '.join(sorted(data['houses']))})")
    d = {"name": name, "rooms": house["rooms"], "on_overflow": "drop"}
    return SceneSpec.from_dict(d, source=f"igibson_like/{name}")


def list_scenes(scene_set: str, split: str) -> list[str]:
    """Scene names in a set and split (``files`` has no built-in list)."""
    _check(scene_set, split)
    if scene_set == "procedural":
        first = 0 if split == "train" else 1
        return [f"apartment_{first + 2 * k}" for k in range(PROCEDURAL_LIST_SIZE)]
    if scene_set == "igibson_like":
        return list(igibson_houses()["split"][split])
    return []


def resolve_scene(scene_set: str, name: str, split: str = "test") -> SceneSpec:
    """The spec for ``name`` in ``scene_set``. ``split`` is checked for igibson_like
    houses so a test-split run cannot silently use a train house."""
    _check(scene_set, split)
    if scene_set == "procedural":
        prefix = "apartment_"
        tail = name[len(prefix):] if name.startswith(prefix) else ""
        if not tail.isdigit():
            raise SceneSpecError(f"task.scenes: procedural scene names are 'apartment_<N>' (N >= 0), got {name!r}")
        return procedural_spec(int(tail))
    if scene_set == "igibson_like":
        spec = igibson_spec(name)
        if name not in igibson_houses()["split"][split]:
            raise SceneSpecError(f"task.scenes: igibson_like house {name!r} is not in the {split!r} split")
        return spec
    return SceneSpec.from_file(name)


def _check(scene_set: str, split: str) -> None:
    if scene_set not in SCENE_SETS:
        raise SceneSpecError(f"task.scene_set: unknown scene set {scene_set!r} (known: {', '.join(SCENE_SETS)})")
    if split not in SPLITS:
        raise SceneSpecError(f"task.split: expected 'train' or 'test', got {split!r}")
