"""How right the scene graph is, measured against the simulator's ground truth.

Stored under ``diagnostics`` in each episode record and never shown to a planner. Only
core data types are used, so any segmenter's output can be scored.

**Units.** When the scene graph carries its map state, the units are the explored free
cells of the BEV map: each gets the predicted room of its nearest room node by path
length through free space (a multi-source Dijkstra on the 8-connected free cells), and
the true room whose polygon holds its centre. Without a map the units are the graph
nodes. Units in no true room (doorways, walls) are ignored. Let ``n[r, t]`` be the
number of units in predicted room ``r`` and true room ``t`` (``r = none`` for units no
predicted room reaches). True rooms with less than ``MIN_TRUE_ROOM_AREA`` m^2 explored
(or fewer than ``MIN_TRUE_ROOM_NODES`` nodes) are left out: a glimpse through a doorway
is not a room yet.

- ``room_purity``: ``sum_r max_t n[r, t] / sum_r sum_t n[r, t]`` over predicted rooms:
  the share of predicted-room area lying in its predicted room's majority true room.
  Low when rooms are merged (under-segmentation).
- ``room_coverage``: ``sum_t max_r n[r, t] / sum_t sum_r n[r, t]`` over true rooms,
  ``none`` counting in the denominator only: the share of explored true-room area lying
  in the predicted room that covers most of its true room (inverse purity). Low when
  rooms are split or left out.
- ``over_segmented``: true rooms that are the majority true room of two or more
  predicted rooms.
- ``under_segmented``: predicted rooms that hold at least half of each of two or more
  true rooms.
- ``object_room_accuracy``: share of the scene graph's non-door objects with a known
  true room whose predicted room's majority true room is that room.
- ``room_label_accuracy``: share of predicted rooms (with a majority true room) whose
  label, without its ``-<n>`` suffix, names that room's true type, after normalising case,
  underscores and apostrophes and mapping the synonyms in :data:`LABEL_SYNONYMS`.

Every value is ``None`` when there is nothing to score (no rooms, or no objects).
"""

from __future__ import annotations

import re
from typing import Any, Mapping

import numpy as np

from .data import FREE, GroundTruth, SceneGraph

MIN_TRUE_ROOM_AREA = 1.0  # m^2 of explored free cells for a true room to count
MIN_TRUE_ROOM_NODES = 2  # graph nodes, when no map is available

#: Open-set names that mean the same room type (after normalisation).
LABEL_SYNONYMS: dict[str, str] = {
    "hallway": "corridor", "hall": "corridor", "passage": "corridor", "passageway": "corridor",
    "private office": "office", "home office": "office", "study": "office",
    "lounge": "living room", "family room": "living room", "sitting room": "living room",
    "washroom": "bathroom", "restroom": "bathroom", "toilet": "bathroom",
    "laundry room": "utility room", "laundry": "utility room",
    "pantry": "pantry room", "storage": "storage room", "tv room": "television room",
    "kids room": "childs room", "nursery": "childs room", "gym": "exercise room",
    "foyer": "entryway", "entrance": "entryway", "entrance hall": "entryway",
}

KEYS = ("room_purity", "room_coverage", "over_segmented", "under_segmented",
        "object_room_accuracy", "room_label_accuracy")


def normalise_label(label: str) -> str:
    t = re.sub(r"-\d+$", "", str(label).strip().lower())
    t = t.replace("_", " ").replace("'", "")
    t = re.sub(r"\s+", " ", t).strip()
    return LABEL_SYNONYMS.get(t, t)


def true_room_of_points(points: np.ndarray, polygons: Mapping[int, list]) -> np.ndarray:
    """The true room id of each world (x, y) point (-1 outside every polygon; the first
    polygon listed wins where polygons overlap)."""
    import shapely

    points = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.full(len(points), -1, dtype=np.int64)
    for rid, poly in polygons.items():
        if len(poly) >= 3 and len(points):
            inside = shapely.contains_xy(shapely.Polygon(poly), points[:, 0], points[:, 1])
            out[inside & (out < 0)] = int(rid)
    return out


def _cell_units(scene_graph: SceneGraph) -> tuple[np.ndarray, np.ndarray] | None:
    """World points of explored free cells and their predicted room (-1 = none)."""
    from scipy import sparse
    from scipy.sparse import csgraph

    ms, ng = scene_graph.map_state, scene_graph.nav_graph
    if ms is None or ng is None:
        return None
    free = ms.occupancy == FREE
    cells = np.argwhere(free)
    if len(cells) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    index = np.full(free.shape, -1, dtype=np.int64)
    index[cells[:, 0], cells[:, 1]] = np.arange(len(cells))
    rows, cols, wts = [], [], []
    nx_, ny_ = free.shape
    for di, dj, w in ((1, 0, 1.0), (0, 1, 1.0), (1, 1, 2 ** 0.5), (1, -1, 2 ** 0.5)):
        i, j = cells[:, 0] + di, cells[:, 1] + dj
        ok = (i >= 0) & (j >= 0) & (i < nx_) & (j < ny_)
        a = np.flatnonzero(ok)
        b = index[i[ok], j[ok]]
        a, b = a[b >= 0], b[b >= 0]
        rows.append(a)
        cols.append(b)
        wts.append(np.full(len(a), w))
    r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(wts)
    g = sparse.coo_matrix((np.r_[w, w], (np.r_[r, c], np.r_[c, r])), shape=(len(cells),) * 2).tocsr()
    sources, source_room = [], []
    for node, room in scene_graph.node_room.items():
        if node not in ng.graph:
            continue
        ci, cj = ng.graph.nodes[node].get("cell", ms.frame.to_cell(ng.graph.nodes[node]["pos"]))
        if 0 <= ci < nx_ and 0 <= cj < ny_ and index[ci, cj] >= 0:
            sources.append(int(index[ci, cj]))
            source_room.append(int(room))
    pred = np.full(len(cells), -1, dtype=np.int64)
    if sources:
        src, first = np.unique(np.asarray(sources), return_index=True)
        lut = np.full(len(cells), -1, dtype=np.int64)
        lut[src] = np.asarray(source_room)[first]
        dist, _, origin = csgraph.dijkstra(g, directed=False, indices=src, min_only=True,
                                           return_predecessors=True)
        reached = np.isfinite(dist) & (origin >= 0)
        pred[reached] = lut[origin[reached]]
    return ms.frame.to_world(cells), pred


def _node_units(scene_graph: SceneGraph) -> tuple[np.ndarray, np.ndarray]:
    ng = scene_graph.nav_graph
    if ng is None or ng.graph.number_of_nodes() == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    nodes, pos = ng.positions()
    return pos, np.array([scene_graph.node_room.get(n, -1) for n in nodes], dtype=np.int64)


def compute_diagnostics(scene_graph: SceneGraph | None, ground_truth: GroundTruth | None) -> dict[str, Any]:
    """The six diagnostics of DESIGN.md (see the module docstring for the definitions),
    plus ``predicted_rooms``, ``true_rooms_explored`` and ``diagnostic_units``."""
    out: dict[str, Any] = {k: None for k in KEYS}
    if scene_graph is None or ground_truth is None:
        return out
    units = _cell_units(scene_graph)
    unit_kind = "cells"
    if units is None:
        units, unit_kind = _node_units(scene_graph), "nodes"
    points, pred = units
    truth = true_room_of_points(points, ground_truth.room_polygons)
    keep = truth >= 0
    points, pred, truth = points[keep], pred[keep], truth[keep]
    if unit_kind == "cells":
        cell = scene_graph.map_state.frame.cell_size
        min_units = MIN_TRUE_ROOM_AREA / (cell * cell)
    else:
        min_units = MIN_TRUE_ROOM_NODES
    t_ids, t_counts = np.unique(truth, return_counts=True)
    big = set(t_ids[t_counts >= min_units].tolist())
    sel = np.isin(truth, list(big))
    pred, truth = pred[sel], truth[sel]
    out["predicted_rooms"] = len(scene_graph.rooms)
    out["true_rooms_explored"] = len(big)
    out["diagnostic_units"] = unit_kind

    r_ids = sorted(scene_graph.rooms)
    t_list = sorted(big)
    n = np.zeros((len(r_ids) + 1, len(t_list)), dtype=np.int64)  # last row: no predicted room
    r_pos = {r: k for k, r in enumerate(r_ids)}
    t_pos = {t: k for k, t in enumerate(t_list)}
    if len(pred):
        rows = np.array([r_pos.get(int(p), len(r_ids)) for p in pred])
        cols = np.array([t_pos[int(t)] for t in truth])
        np.add.at(n, (rows, cols), 1)
    assigned = n[:-1]
    majority: dict[int, int] = {}
    for k, rid in enumerate(r_ids):
        if assigned[k].sum() > 0:
            majority[rid] = t_list[int(np.argmax(assigned[k]))]
    if assigned.sum() > 0:
        out["room_purity"] = float(assigned.max(axis=1).sum() / assigned.sum())
        out["over_segmented"] = int(sum(1 for t in t_list if list(majority.values()).count(t) >= 2))
        absorbed = np.zeros(len(r_ids), dtype=int)
        t_total = n.sum(axis=0)
        for j in range(len(t_list)):
            k = int(np.argmax(assigned[:, j]))
            if t_total[j] and assigned[k, j] * 2 >= t_total[j]:
                absorbed[k] += 1
        out["under_segmented"] = int((absorbed >= 2).sum())
    if n.sum() > 0 and len(r_ids):
        out["room_coverage"] = float(assigned.max(axis=0).sum() / n.sum())
        out["room_cell_coverage"] = float(assigned.sum() / n.sum())

    judged = [o for o in scene_graph.objects.values()
              if o.kind != "door" and o.instance_id in ground_truth.object_room]
    if judged:
        ok = sum(1 for o in judged
                 if o.room_id is not None and majority.get(o.room_id) == ground_truth.object_room[o.instance_id])
        out["object_room_accuracy"] = float(ok / len(judged))
    if majority:
        ok = sum(1 for rid, t in majority.items()
                 if normalise_label(scene_graph.rooms[rid].label)
                 == normalise_label(ground_truth.room_types.get(t, "")))
        out["room_label_accuracy"] = float(ok / len(majority))
    return out
