"""A NavGraph as flat arrays (node positions, edge index pairs, lengths, a CSR matrix).

Graph algorithms here run in scipy on these arrays: networkx is the exchange format
between stages, not the engine, because its Python-level loops cost milliseconds per
call on graphs of a few hundred nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from momallm_pipeline.data import NavGraph


@dataclass
class GraphArrays:
    nodes: list[int]  # node ids, index k <-> nodes[k]
    pos: np.ndarray  # (n, 2) world metres
    edges: np.ndarray  # (m, 2) node indices
    lengths: np.ndarray  # (m,) metres

    def csr(self, keep: np.ndarray | None = None) -> sparse.csr_matrix:
        """Symmetric length matrix, restricted to the edges where ``keep`` is True."""
        e, w = self.edges, self.lengths
        if keep is not None:
            e, w = e[keep], w[keep]
        n = len(self.nodes)
        # Zero-length edges would vanish from a sparse matrix; give them a tiny length.
        w = np.maximum(w, 1e-9)
        return sparse.coo_matrix((np.r_[w, w], (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])),
                                 shape=(n, n)).tocsr()


def graph_arrays(nav_graph: NavGraph) -> GraphArrays:
    g = nav_graph.graph
    nodes = list(g.nodes)
    index = {n: k for k, n in enumerate(nodes)}
    pos = np.array([g.nodes[n]["pos"] for n in nodes], dtype=float).reshape(-1, 2)
    edges, lengths = [], []
    for a, b, data in g.edges(data=True):
        edges.append((index[a], index[b]))
        length = data.get("length")
        lengths.append(float(np.linalg.norm(pos[index[a]] - pos[index[b]])) if length is None else float(length))
    return GraphArrays(nodes=nodes, pos=pos, edges=np.array(edges, dtype=int).reshape(-1, 2),
                       lengths=np.array(lengths, dtype=float))
