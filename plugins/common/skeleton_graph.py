"""A skeleton image -> a sparse navigation graph, without all-pairs shortest paths.

The skeleton's pixels form an 8-connected pixel graph (diagonal links that shortcut a
4-connected corner are dropped, so a staircase line has degree 2 everywhere). Junction
pixels (degree >= 3, adjacent ones merged into one node) and dead ends (degree 1) are
kept; each chain of degree-2 pixels between them becomes a path of nodes resampled every
``spacing`` cells of arc length. Arc lengths come from one multi-source Dijkstra over all
chains at once (scipy.sparse.csgraph), so the cost is linear in skeleton pixels; the
original release's all-pairs search over pixels is what made it take seconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

_SQRT2 = float(np.sqrt(2.0))


@dataclass
class SparseGraph:
    """Nodes as skeleton pixels (crop coordinates) with undirected weighted edges (cells)."""

    pixels: np.ndarray  # (n, 2) int, crop (i, j) of each node
    edges: np.ndarray  # (m, 2) int node indices, a < b, unique
    lengths: np.ndarray  # (m,) float, arc length in cells


def _pixel_graph(skel: np.ndarray) -> tuple[np.ndarray, sparse.csr_matrix]:
    """Pixels (raster order) and their symmetric 8-neighbour CSR graph (weights in cells)."""
    pix = np.argwhere(skel)
    n = len(pix)
    h, w = skel.shape
    pad = np.zeros((h + 2, w + 2), dtype=bool)
    pad[1:-1, 1:-1] = skel
    index = np.full((h + 2, w + 2), -1, dtype=np.int64)
    index[1:-1, 1:-1][skel] = np.arange(n)
    pi, pj = pix[:, 0] + 1, pix[:, 1] + 1
    rows, cols, wts = [], [], []
    for di, dj, weight in ((1, 0, 1.0), (0, 1, 1.0), (1, 1, _SQRT2), (1, -1, _SQRT2)):
        ok = pad[pi + di, pj + dj]
        if di and dj:
            # A diagonal link is redundant when a 4-connected detour through a shared
            # neighbour exists; keeping it would make staircase pixels look like junctions.
            ok &= ~(pad[pi + di, pj] | pad[pi, pj + dj])
        a = np.flatnonzero(ok)
        b = index[pi[a] + di, pj[a] + dj]
        rows.append(a)
        cols.append(b)
        wts.append(np.full(len(a), weight))
    r, c, wt = np.concatenate(rows), np.concatenate(cols), np.concatenate(wts)
    g = sparse.coo_matrix((np.r_[wt, wt], (np.r_[r, c], np.r_[c, r])), shape=(n, n)).tocsr()
    return pix, g


def largest_component(skel: np.ndarray) -> np.ndarray:
    """The skeleton restricted to its largest 8-connected component."""
    pix, g = _pixel_graph(skel)
    if len(pix) == 0:
        return skel.copy()
    ncomp, lab = csgraph.connected_components(g, directed=False)
    keep = lab == np.argmax(np.bincount(lab))
    out = np.zeros_like(skel)
    out[pix[keep, 0], pix[keep, 1]] = True
    return out


@dataclass
class _Decomposition:
    pix: np.ndarray
    key_of_pixel: np.ndarray  # key-node id per pixel, -1 for chain pixels
    key_rep: np.ndarray  # (k,) representative pixel index of each key node
    key_is_end: np.ndarray  # (k,) bool, key node is a dead end
    chains: list[tuple[int, int, np.ndarray, np.ndarray, float]]
    # per chain: (key a, key b, pixel indices ordered a->b, arc length at each, total length)
    key_links: list[tuple[int, int, float]]  # key-key links without chain pixels


def _decompose(skel: np.ndarray, anchors: np.ndarray | None = None) -> _Decomposition:
    pix, g = _pixel_graph(skel)
    n = len(pix)
    deg = np.diff(g.indptr)
    is_key = deg != 2
    if anchors is not None:
        is_key[anchors] = True
    # Merge adjacent junction pixels into one key node; dead ends stay single.
    key_idx = np.flatnonzero(is_key)
    sub = g[key_idx][:, key_idx]
    junction = deg[key_idx] >= 3
    sub = sub.multiply(junction[:, None]).multiply(junction[None, :]).tocsr()
    nkey, klab = csgraph.connected_components(sub, directed=False)
    key_of_pixel = np.full(n, -1, dtype=np.int64)
    # Number key nodes by their first pixel in raster order, for stable ids.
    first = np.full(nkey, n, dtype=np.int64)
    np.minimum.at(first, klab, key_idx)
    order = np.argsort(first)
    rank = np.empty(nkey, dtype=np.int64)
    rank[order] = np.arange(nkey)
    key_of_pixel[key_idx] = rank[klab]
    # Representative pixel: the member nearest the cluster mean.
    members = key_of_pixel[key_idx]
    counts = np.bincount(members, minlength=nkey).astype(float)
    mean = np.stack([np.bincount(members, pix[key_idx, d], nkey) for d in (0, 1)], 1) / counts[:, None]
    dist = np.linalg.norm(pix[key_idx] - mean[members], axis=1)
    by = np.lexsort((key_idx, dist, members))  # per node: nearest to the mean, then raster
    first_of = np.r_[True, members[by][1:] != members[by][:-1]]
    rep = np.empty(nkey, dtype=np.int64)
    rep[members[by][first_of]] = key_idx[by][first_of]
    key_is_end = np.zeros(nkey, dtype=bool)
    key_is_end[key_of_pixel[key_idx[deg[key_idx] <= 1]]] = True

    coo = g.tocoo()
    u, v, w = coo.row, coo.col, coo.data
    # Key-key links between different key nodes (u < v to count each once).
    kk = is_key[u] & is_key[v] & (u < v)
    ka, kb = key_of_pixel[u[kk]], key_of_pixel[v[kk]]
    diff = ka != kb
    key_links = [(int(a), int(b), float(x)) for a, b, x in zip(ka[diff], kb[diff], w[kk][diff])]

    chain_idx = np.flatnonzero(~is_key)
    chains: list[tuple[int, int, np.ndarray, np.ndarray, float]] = []
    if len(chain_idx):
        csub = g[chain_idx][:, chain_idx].tocsr()
        nchain, clab = csgraph.connected_components(csub, directed=False)
        cdeg = np.diff(csub.indptr)
        # Each chain is a path: start it from its lowest-index end pixel.
        ends = np.flatnonzero(cdeg <= 1)
        start = np.full(nchain, len(chain_idx), dtype=np.int64)
        np.minimum.at(start, clab[ends], ends)
        loops = np.flatnonzero(start == len(chain_idx))
        if len(loops):
            # A closed loop of degree-2 pixels (a ring with no junction): anchor each at
            # its first pixel as a key node and decompose again.
            first_px = np.full(nchain, len(chain_idx), dtype=np.int64)
            np.minimum.at(first_px, clab, np.arange(len(chain_idx)))
            extra = chain_idx[first_px[loops]]
            anchors = extra if anchors is None else np.r_[anchors, extra]
            return _decompose(skel, anchors)
        arc = csgraph.dijkstra(csub, directed=False, indices=start, min_only=True)
        # Chain -> key links: exactly two per chain (one per end; a single-pixel chain
        # has both at the same pixel).
        ck = ~is_key[u] & is_key[v]
        cu = np.searchsorted(chain_idx, u[ck])
        ck_chain, ck_key, ck_w, ck_arc = clab[cu], key_of_pixel[v[ck]], w[ck], arc[cu]
        by_chain = np.argsort(ck_chain, kind="stable")
        link_start = np.searchsorted(ck_chain[by_chain], np.arange(nchain + 1))
        pix_order = np.lexsort((arc, clab))
        pix_start = np.searchsorted(clab[pix_order], np.arange(nchain + 1))
        for c in range(nchain):
            links = by_chain[link_start[c]:link_start[c + 1]]
            members = pix_order[pix_start[c]:pix_start[c + 1]]
            if len(links) != 2:
                continue  # cannot happen on a thinned skeleton; skip rather than guess
            lo, hi = links[np.argsort(ck_arc[links], kind="stable")]
            if ck_arc[lo] == ck_arc[hi] and len(members) > 1:
                continue
            s = arc[members] + ck_w[lo]
            total = float(arc[members[-1]] + ck_w[lo] + ck_w[hi])
            chains.append((int(ck_key[lo]), int(ck_key[hi]), chain_idx[members], s, total))
    return _Decomposition(pix, key_of_pixel, rep, key_is_end, chains, key_links)


def prune_spurs(skel: np.ndarray, min_length: float, rounds: int = 3) -> np.ndarray:
    """Remove dead-end branches shorter than ``min_length`` cells that hang off a junction
    (thinning leaves such ticks where a wall is jagged). Branches between two dead ends,
    i.e. a whole component that is a single line, are kept."""
    skel = skel.copy()
    for _ in range(rounds):
        dec = _decompose(skel)
        if len(dec.pix) == 0:
            break
        degree = np.bincount([a for a, b, *_ in dec.chains] + [b for a, b, *_ in dec.chains]
                             + [a for a, b, _ in dec.key_links] + [b for a, b, _ in dec.key_links],
                             minlength=len(dec.key_rep))
        drop: list[np.ndarray] = []
        for a, b, members, _, total in dec.chains:
            for end, other in ((a, b), (b, a)):
                if dec.key_is_end[end] and not dec.key_is_end[other] and degree[other] >= 3 \
                        and total < min_length:
                    drop.append(members)
                    drop.append(np.flatnonzero(dec.key_of_pixel == end))
        for a, b, length in dec.key_links:
            for end, other in ((a, b), (b, a)):
                if dec.key_is_end[end] and not dec.key_is_end[other] and degree[other] >= 3:
                    drop.append(np.flatnonzero(dec.key_of_pixel == end))
        if not drop:
            break
        gone = dec.pix[np.unique(np.concatenate(drop))]
        skel[gone[:, 0], gone[:, 1]] = False
    return skel


def sparsify(skel: np.ndarray, spacing: float) -> SparseGraph:
    """Junctions and dead ends joined by their chains, each chain resampled every
    ~``spacing`` cells of arc length. A chain that would duplicate an existing edge (two
    routes around an obstacle between the same junctions) keeps a midpoint node, so the
    loop survives in a simple graph."""
    dec = _decompose(skel)
    nkey = len(dec.key_rep)
    pixels: list[np.ndarray] = [dec.pix[dec.key_rep]] if nkey else []
    n_nodes = nkey
    edges: dict[tuple[int, int], float] = {}

    def add(a: int, b: int, length: float) -> None:
        if a == b:
            return
        k = (a, b) if a < b else (b, a)
        if k not in edges or length < edges[k]:
            edges[k] = length

    for a, b, length in dec.key_links:
        add(a, b, length)
    for a, b, members, s, total in dec.chains:
        nseg = max(1, int(round(total / spacing)))
        if nseg == 1 and (a == b or ((min(a, b), max(a, b)) in edges)):
            nseg = 3 if a == b else 2  # keep loops and parallel routes as distinct paths
            if len(members) < nseg - 1:
                continue
        targets = np.arange(1, nseg) * (total / nseg)
        pick = np.clip(np.searchsorted(s, targets), 0, len(members) - 1)
        # searchsorted gives the first pixel at or past the target; step back if nearer.
        back = np.clip(pick - 1, 0, len(members) - 1)
        pick = np.where(np.abs(s[back] - targets) < np.abs(s[pick] - targets), back, pick)
        pick = np.unique(pick)
        chain_nodes = [a]
        chain_s = [0.0]
        if len(pick):
            pixels.append(dec.pix[members[pick]])
            chain_nodes += list(range(n_nodes, n_nodes + len(pick)))
            chain_s += list(s[pick])
            n_nodes += len(pick)
        chain_nodes.append(b)
        chain_s.append(total)
        for k in range(len(chain_nodes) - 1):
            add(chain_nodes[k], chain_nodes[k + 1], chain_s[k + 1] - chain_s[k])
    if not pixels:
        return SparseGraph(np.zeros((0, 2), dtype=int), np.zeros((0, 2), dtype=int), np.zeros(0))
    e = np.array(sorted(edges), dtype=int).reshape(-1, 2)
    lengths = np.array([edges[tuple(k)] for k in e.tolist()], dtype=float)
    return SparseGraph(np.concatenate(pixels).astype(int), e, lengths)
