"""Which room an object belongs to: through the viewpoint it was seen from, or the nearest node.

The viewpoint rule (METHOD.md "Rooms"): candidates are room nodes within ``radius`` of
the object; the cost of a candidate is the graph path from the node nearest the object's
viewpoint to the candidate, plus the straight distances object-candidate and
viewpoint-node. The object joins the room of the cheapest candidate. The object-candidate
distance is weighted by ``object_weight``: with the paper's plain sum (1.0) every
candidate on the straight line from the viewpoint to the object costs the same, so an
object seen through a doorway ties between the nodes on both sides of it; a weight a
little above 1 breaks the tie towards the candidate nearest the object, among those the
graph reaches without a detour. An object seen
through a doorway still lands on the far side (the path runs through the door), while an
object against a wall cannot be pulled into the room behind it, whose nodes are close in
a straight line but far along the graph. All sources are searched in one multi-source
call of scipy's Dijkstra over the sparse graph, never all pairs.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csgraph


def _pairwise(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    from scipy.spatial.distance import cdist

    return cdist(a, b)


def assign_nearest(points: np.ndarray, node_pos: np.ndarray, node_room: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Room (and node) of the nearest room node to each point; -1 where there is none."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    in_room = np.flatnonzero(node_room >= 0)
    if len(points) == 0 or len(in_room) == 0:
        return np.full(len(points), -1), np.full(len(points), -1)
    best = in_room[np.argmin(_pairwise(points, node_pos[in_room]), axis=1)]
    return node_room[best], best


def assign_by_viewpoint(points: np.ndarray, viewpoints: np.ndarray, node_pos: np.ndarray,
                        node_room: np.ndarray, graph, radius: float, object_weight: float = 1.5
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Room (and node) of each object by viewpoint path cost.

    ``points``/``viewpoints`` are ``(k, 2)`` world metres, ``node_pos`` ``(n, 2)``,
    ``node_room`` ``(n,)`` (-1 for nodes in no room), ``graph`` the unseparated graph as a
    symmetric scipy sparse matrix of edge lengths (metres). With no candidate within
    ``radius`` every room node is a candidate; an object whose viewpoint node reaches no
    room node falls back to the nearest room node."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    viewpoints = np.asarray(viewpoints, dtype=float).reshape(-1, 2)
    in_room = np.flatnonzero(node_room >= 0)
    k = len(points)
    if k == 0 or len(in_room) == 0:
        return np.full(k, -1), np.full(k, -1)
    view_d = _pairwise(viewpoints, node_pos)
    view_node = np.argmin(view_d, axis=1)
    view_gap = view_d[np.arange(k), view_node]
    sources, src_of = np.unique(view_node, return_inverse=True)
    to_obj = _pairwise(points, node_pos[in_room])  # (k, r)
    # Bounded search, exact: a candidate beyond the search limit L costs more than L, so
    # an object whose best candidate found costs at most L is settled. L is about the
    # cost of a candidate next to the object reached in a straight line; the few objects
    # it does not settle are searched again without a limit. This keeps the cost linear
    # in the number of objects instead of objects x graph size.
    limit = float(np.max(np.linalg.norm(viewpoints - points, axis=1)) + object_weight * radius + 1.0)
    # Candidates: room nodes within the radius; an object with none takes every room node.
    allowed = to_obj <= radius
    allowed[~allowed.any(axis=1)] = True
    penalty = np.where(allowed, object_weight * to_obj, np.inf)

    def best(path_rows: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cost = path_rows + penalty[rows]
        pick = np.argmin(cost, axis=1)
        return pick, cost[np.arange(len(rows)), pick]

    path = csgraph.dijkstra(graph, directed=False, indices=sources, limit=limit)[:, in_room]  # (u, r)
    pick, value = best(path[src_of], np.arange(k))
    redo = np.flatnonzero(~(value <= limit))
    if len(redo):
        again, again_of = np.unique(src_of[redo], return_inverse=True)
        full = csgraph.dijkstra(graph, directed=False, indices=sources[again])[:, in_room]
        pick[redo], value[redo] = best(full[again_of], redo)
    unreachable = ~np.isfinite(value)
    pick[unreachable] = np.argmin(to_obj[unreachable], axis=1)
    node = in_room[pick]
    return node_room[node], node
