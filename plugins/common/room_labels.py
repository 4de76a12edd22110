"""Room label hygiene shared by the room classifiers: cleaning and making labels unique.

A planner refers to rooms by label, so labels must be unique and plain: ``bedroom-1`` and
``bedroom-2`` for two bedrooms, lower case, no punctuation an LLM could trip over.
"""

from __future__ import annotations

import re
from collections import Counter
from typing import Mapping

#: Longest label kept (characters); longer LLM answers are cut at a word boundary.
MAX_LABEL_CHARS = 32


def clean_label(text: str, fallback: str = "room") -> str:
    """Lower case, underscores to spaces, only letters, digits, spaces, hyphens and
    apostrophes, at most :data:`MAX_LABEL_CHARS` characters; ``fallback`` if nothing is left."""
    t = str(text).strip().lower().replace("_", " ")
    t = re.sub(r"[^a-z0-9' \-]", " ", t)
    t = re.sub(r"(?<![a-z])'|'(?![a-z])", " ", t)  # apostrophes only inside words (child's)
    t = re.sub(r"\s+", " ", t).strip(" -'")
    if len(t) > MAX_LABEL_CHARS:
        t = t[:MAX_LABEL_CHARS].rsplit(" ", 1)[0].strip(" -'")
    return t or fallback


def make_unique(labels: Mapping[int, str]) -> dict[int, str]:
    """Number duplicated labels ``<label>-1``, ``<label>-2``... in room-id order; unique
    labels stay as they are. A generated name never collides with another room's label."""
    counts = Counter(labels.values())
    taken = {lab for lab, c in counts.items() if c == 1}
    out: dict[int, str] = {}
    next_index: dict[str, int] = {}
    for rid in sorted(labels):
        lab = labels[rid]
        if counts[lab] == 1:
            out[rid] = lab
            continue
        k = next_index.get(lab, 1)
        while f"{lab}-{k}" in taken:
            k += 1
        out[rid] = f"{lab}-{k}"
        taken.add(out[rid])
        next_index[lab] = k + 1
    return out


def room_categories(scene_graph, room_id: int, include_doors: bool = False) -> list[str]:
    """Categories of the objects in a room, sorted, with repeats (doors left out unless
    asked: every room has them, so they say nothing about its type)."""
    return sorted(o.category for o in scene_graph.objects_in(room_id)
                  if include_doors or o.kind != "door")
