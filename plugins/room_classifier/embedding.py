"""room_classifier=embedding: offline zero-shot room types from sentence embeddings.

Each room type has a short description of what such a room holds. Every object category
in a room votes for the types by a softmax (``temperature``) over the cosine
similarities between its embedding and the descriptions' (all-MiniLM-L6-v2, int8 ONNX,
``common.minilm``); furniture and receptacles vote with weight 1, small objects with
``object_weight``, because a bowl or a book says little about the room it was left in.
The type with the most votes wins. Rooms with no seen objects get ``empty_label``.

The choices were made on the igibson_like *train* houses (76 rooms, scripted full
exploration; ``benchmarks/eval_scene_graph_igibson.py --split train --show-labels``):
the plain mean similarity over categories named 57% of the rooms right, weighted softmax
votes 71%. The test houses were not used for tuning. Results are cached by object list,
and every category and description is embedded once per process.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.errors import UserError
from momallm_pipeline.hookspecs import StageImpl, hookimpl

DEFAULT_ROOM_TYPES: dict[str, str] = {
    "kitchen": "a kitchen with a stove, an oven, a fridge, a sink, a dishwasher and kitchen cabinets",
    "living room": "a living room with a sofa, armchairs, a coffee table and a tv",
    "dining room": "a dining room with a dining table and chairs",
    "bedroom": "a bedroom with a bed, a nightstand, a wardrobe and a dresser",
    "bathroom": "a bathroom with a toilet, a sink, a bathtub and a shower",
    "corridor": "a corridor or hallway, a passage with few objects",
    "office": "an office with a desk, an office chair, a bookcase and a filing cabinet",
    "storage room": "a storage room with shelves, boxes and storage cabinets",
    "utility room": "a utility room with a washing machine, a clothes dryer and a laundry basket",
    "garage": "a garage with a car, a workbench and a tool chest",
    "closet": "a closet with a wardrobe and shelves of clothes",
    "child's room": "a child's room with a crib, toys and a small bed",
    "playroom": "a playroom with toys, board games, a play table and small chairs",
    "entryway": "an entryway by the front door with a shoe cabinet, a coat rack and keys",
    "exercise room": "an exercise room with a treadmill, an exercise bike and weights",
    "television room": "a television room with a tv, a sofa and a tv stand",
    "pantry room": "a pantry with shelves of food, canned food, cereal and jars",
    "staircase": "a staircase with stairs and a railing",
}


@dataclass
class RoomType:
    """One candidate: ``label`` is what planners see, ``description`` what is embedded."""

    label: str = ""
    description: str = ""


@dataclass
class EmbeddingClassifierConfig(StageConfig):
    """``room_types``: the candidates (a list, so an override replaces it whole).
    ``empty_label``: label of a room with no seen objects (most often a corridor).
    ``include_doors``: count doors among a room's objects (off: every room has them).
    ``object_weight``: vote weight of an object of kind ``object`` (furniture and
    receptacles: 1). ``temperature``: softmax temperature over cosine similarities
    (smaller: each category votes for its single best type)."""

    impl: str = "embedding"
    room_types: list[RoomType] = field(
        default_factory=lambda: [RoomType(k, v) for k, v in DEFAULT_ROOM_TYPES.items()])
    empty_label: str = "corridor"
    include_doors: bool = False
    object_weight: float = 0.1
    temperature: float = 0.05


class EmbeddingRoomClassifier:
    def __init__(self, config, context=None) -> None:
        from momallm_pipeline_plugins.common.room_labels import clean_label

        types = list(config.room_types)
        if not types:
            raise UserError("room_classifier.room_types: needs at least one room type")
        for k, t in enumerate(types):
            if not str(t.label).strip() or not str(t.description).strip():
                raise UserError(f"room_classifier.room_types[{k}]: needs a label and a description")
        self.labels = [clean_label(t.label) for t in types]
        self.descriptions = [str(t.description) for t in types]
        self.empty_label = clean_label(config.empty_label)
        self.include_doors = bool(config.include_doors)
        self.object_weight = float(config.object_weight)
        self.temperature = float(config.temperature)
        if self.object_weight < 0:
            raise UserError(f"room_classifier.object_weight: must be >= 0, got {self.object_weight}")
        if self.temperature <= 0:
            raise UserError(f"room_classifier.temperature: must be > 0, got {self.temperature}")
        self._type_vectors: np.ndarray | None = None
        self._category_vectors: dict[str, np.ndarray] = {}
        self._cache: dict[tuple[tuple[str, float], ...], str] = {}

    def reset(self, episode=None) -> None:
        """Labels depend only on object lists, so the caches outlive episodes."""

    def _vectors(self, texts: list[str]) -> np.ndarray:
        from momallm_pipeline_plugins.common.minilm import get_encoder

        missing = [t for t in dict.fromkeys(texts) if t not in self._category_vectors]
        if missing:
            for t, v in zip(missing, get_encoder().encode(missing)):
                self._category_vectors[t] = v
        return np.stack([self._category_vectors[t] for t in texts])

    def label_for(self, categories: list[str], kinds: list[str] | None = None) -> str:
        """The best room type for object categories (and their kinds, for the weights)."""
        kinds = kinds if kinds is not None else ["furniture"] * len(categories)
        weight: dict[str, float] = {}
        for c, k in zip(categories, kinds):
            name = c.replace("_", " ").strip().lower()
            if name:
                w = self.object_weight if k == "object" else 1.0
                weight[name] = max(weight.get(name, 0.0), w)
        key = tuple(sorted(weight.items()))
        if not key or sum(weight.values()) <= 0:
            return self.empty_label
        if key not in self._cache:
            if self._type_vectors is None:
                from momallm_pipeline_plugins.common.minilm import get_encoder

                self._type_vectors = get_encoder().encode(self.descriptions)
            names = [n for n, _ in key]
            w = np.array([v for _, v in key])
            sims = self._vectors(names) @ self._type_vectors.T  # (categories, types)
            votes = np.exp((sims - sims.max(axis=1, keepdims=True)) / self.temperature)
            votes /= votes.sum(axis=1, keepdims=True)
            self._cache[key] = self.labels[int(np.argmax((w[:, None] * votes).sum(axis=0)))]
        return self._cache[key]

    def classify(self, scene_graph) -> Mapping[int, str]:
        from momallm_pipeline_plugins.common.room_labels import make_unique

        raw = {}
        for rid in scene_graph.rooms:
            objs = [o for o in scene_graph.objects_in(rid) if self.include_doors or o.kind != "door"]
            raw[rid] = self.label_for([o.category for o in objs], [o.kind for o in objs])
        return make_unique(raw)


@hookimpl
def momallm_room_classifiers():
    return [StageImpl(name="embedding", factory=EmbeddingRoomClassifier, schema=EmbeddingClassifierConfig,
                      description="offline zero-shot room types: MiniLM embeddings of object lists (onnxruntime)")]
