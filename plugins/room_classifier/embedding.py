"""room_classifier=embedding: offline zero-shot room types from sentence embeddings.

Each room type has a short description of what such a room holds. A room's score for a
type is the mean cosine similarity between the embeddings of its object categories and
the type's description (all-MiniLM-L6-v2, int8 ONNX, ``common.minilm``); the best type
wins. Averaging per-category similarities worked better than embedding the whole list
as one sentence (on lists of a room's most likely furniture, 16 of 20 rooms right versus
13-15), because one long list drifts towards generic "room" words. Rooms with no seen
objects get ``empty_label``. Results are cached by object list, and every category and
description is embedded once per process.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from momallm_pipeline.config import StageConfig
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
    ``include_doors``: count doors among a room's objects (off: every room has them)."""

    impl: str = "embedding"
    room_types: list[RoomType] = field(
        default_factory=lambda: [RoomType(k, v) for k, v in DEFAULT_ROOM_TYPES.items()])
    empty_label: str = "corridor"
    include_doors: bool = False


class EmbeddingRoomClassifier:
    def __init__(self, config, context=None) -> None:
        from momallm_pipeline_plugins.common.room_labels import clean_label

        types = list(config.room_types)
        if not types:
            raise ValueError("room_classifier.room_types: needs at least one room type")
        for k, t in enumerate(types):
            if not str(t.label).strip() or not str(t.description).strip():
                raise ValueError(f"room_classifier.room_types[{k}]: needs a label and a description")
        self.labels = [clean_label(t.label) for t in types]
        self.descriptions = [str(t.description) for t in types]
        self.empty_label = clean_label(config.empty_label)
        self.include_doors = bool(config.include_doors)
        self._type_vectors: np.ndarray | None = None
        self._category_vectors: dict[str, np.ndarray] = {}
        self._cache: dict[tuple[str, ...], str] = {}

    def reset(self, episode=None) -> None:
        """Labels depend only on object lists, so the caches outlive episodes."""

    def _vectors(self, texts: list[str]) -> np.ndarray:
        from momallm_pipeline_plugins.common.minilm import get_encoder

        missing = [t for t in dict.fromkeys(texts) if t not in self._category_vectors]
        if missing:
            for t, v in zip(missing, get_encoder().encode(missing)):
                self._category_vectors[t] = v
        return np.stack([self._category_vectors[t] for t in texts])

    def label_for(self, categories: list[str]) -> str:
        """The best room type for a list of object categories."""
        key = tuple(sorted({c.replace("_", " ").strip().lower() for c in categories if c.strip()}))
        if not key:
            return self.empty_label
        if key not in self._cache:
            if self._type_vectors is None:
                from momallm_pipeline_plugins.common.minilm import get_encoder

                self._type_vectors = get_encoder().encode(self.descriptions)
            sims = self._vectors(list(key)) @ self._type_vectors.T  # (objects, types)
            self._cache[key] = self.labels[int(np.argmax(sims.mean(axis=0)))]
        return self._cache[key]

    def classify(self, scene_graph) -> Mapping[int, str]:
        from momallm_pipeline_plugins.common.room_labels import make_unique, room_categories

        raw = {rid: self.label_for(room_categories(scene_graph, rid, self.include_doors))
               for rid in scene_graph.rooms}
        return make_unique(raw)


@hookimpl
def momallm_room_classifiers():
    return [StageImpl(name="embedding", factory=EmbeddingRoomClassifier, schema=EmbeddingClassifierConfig,
                      description="offline zero-shot room types: MiniLM embeddings of object lists (onnxruntime)")]
