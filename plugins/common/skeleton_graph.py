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
    return keep_components(skel, min_pixels=None)


def keep_components(skel: np.ndarray, min_pixels: int | None) -> np.ndarray:
    """The skeleton restricted to its largest 8-connected component and, if ``min_pixels``
    is given, every other component with at least that many pixels."""
    pix, g = _pixel_graph(skel)
    if len(pix) == 0:
        return skel.copy()
    _, lab = csgraph.connected_components(g, directed=False)
    sizes = np.bincount(lab)
    keep_label = sizes == sizes.max() if min_pixels is None else sizes >= min(min_pixels, sizes.max())
    keep = keep_label[lab]
    out = np.zeros_like(skel)
    out[pix[keep, 0], pix[keep, 1]] = True
    return out


@dataclass
class _Decomposition:
    """Key nodes (junction clusters and dead ends) and the chains between them, as arrays.

    Chain ``c`` runs from key ``chain_a[c]`` to ``chain_b[c]`` over the pixels
    ``members[start[c]:start[c + 1]]`` (ordered), at arc lengths ``member_s`` from key a;
    ``total[c]`` is its length key to key. ``link_*`` are key-key links with no pixels
    between them. Lengths are in cells."""

    pix: np.ndarray
    key_of_pixel: np.ndarray  # key-node id per pixel, -1 for chain pixels
    key_rep: np.ndarray  # (k,) representative pixel index of each key node
    key_is_end: np.ndarray  # (k,) bool, key node is a dead end
    chain_a: np.ndarray
    chain_b: np.ndarray
    total: np.ndarray
    start: np.ndarray  # (nc + 1,)
    members: np.ndarray  # pixel indices, chain after chain
    member_s: np.ndarray
    link_a: np.ndarray
    link_b: np.ndarray
    link_w: np.ndarray

    @property
    def member_chain(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.total)), np.diff(self.start))

    def key_degree(self) -> np.ndarray:
        k = len(self.key_rep)
        return (np.bincount(self.chain_a, minlength=k) + np.bincount(self.chain_b, minlength=k)
                + np.bincount(self.link_a, minlength=k) + np.bincount(self.link_b, minlength=k))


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
    rank = np.empty(nkey, dtype=np.int64)
    rank[np.argsort(first)] = np.arange(nkey)
    key_of_pixel[key_idx] = rank[klab]
    # Representative pixel: the member nearest the cluster mean (then raster order).
    members_k = key_of_pixel[key_idx]
    counts = np.bincount(members_k, minlength=nkey).astype(float)
    mean = np.stack([np.bincount(members_k, pix[key_idx, d], nkey) for d in (0, 1)], 1) / counts[:, None]
    dist = np.linalg.norm(pix[key_idx] - mean[members_k], axis=1)
    by = np.lexsort((key_idx, dist, members_k))
    first_of = np.r_[True, members_k[by][1:] != members_k[by][:-1]]
    rep = np.empty(nkey, dtype=np.int64)
    rep[members_k[by][first_of]] = key_idx[by][first_of]
    key_is_end = np.zeros(nkey, dtype=bool)
    key_is_end[key_of_pixel[key_idx[deg[key_idx] <= 1]]] = True

    coo = g.tocoo()
    u, v, w = coo.row, coo.col, coo.data
    kk = is_key[u] & is_key[v] & (u < v)
    ka, kb, kw = key_of_pixel[u[kk]], key_of_pixel[v[kk]], w[kk]
    diff = ka != kb
    link_a, link_b, link_w = ka[diff], kb[diff], kw[diff]

    empty_i, empty_f = np.zeros(0, dtype=np.int64), np.zeros(0)
    chain_idx = np.flatnonzero(~is_key)
    if len(chain_idx) == 0:
        return _Decomposition(pix, key_of_pixel, rep, key_is_end, empty_i, empty_i, empty_f,
                              np.zeros(1, dtype=np.int64), empty_i, empty_f, link_a, link_b, link_w)
    csub = g[chain_idx][:, chain_idx].tocsr()
    nchain, clab = csgraph.connected_components(csub, directed=False)
    cdeg = np.diff(csub.indptr)
    # Each chain is a path: start it from its lowest-index end pixel.
    ends = np.flatnonzero(cdeg <= 1)
    start_px = np.full(nchain, len(chain_idx), dtype=np.int64)
    np.minimum.at(start_px, clab[ends], ends)
    loops = np.flatnonzero(start_px == len(chain_idx))
    if len(loops):
        # A closed loop of degree-2 pixels (a ring with no junction): anchor each at its
        # first pixel as a key node and decompose again.
        first_px = np.full(nchain, len(chain_idx), dtype=np.int64)
        np.minimum.at(first_px, clab, np.arange(len(chain_idx)))
        extra = chain_idx[first_px[loops]]
        return _decompose(skel, extra if anchors is None else np.r_[anchors, extra])
    arc = csgraph.dijkstra(csub, directed=False, indices=start_px, min_only=True)
    # Chain -> key links: exactly two per chain (one per end; a single-pixel chain has both
    # at the same pixel). Order them by arc length: the first is key a.
    ck = ~is_key[u] & is_key[v]
    cu = np.searchsorted(chain_idx, u[ck])
    ck_chain, ck_key, ck_w, ck_arc = clab[cu], key_of_pixel[v[ck]], w[ck], arc[cu]
    ls = np.lexsort((ck_arc, ck_chain))
    ck_chain, ck_key, ck_w = ck_chain[ls], ck_key[ls], ck_w[ls]
    nlinks = np.bincount(ck_chain, minlength=nchain)
    valid = nlinks == 2  # anything else cannot happen on a thinned skeleton; skip, not guess
    lo = np.searchsorted(ck_chain, np.arange(nchain))
    vc = np.flatnonzero(valid)
    chain_a, w_lo = ck_key[lo[vc]], ck_w[lo[vc]]
    chain_b, w_hi = ck_key[lo[vc] + 1], ck_w[lo[vc] + 1]
    order = np.lexsort((arc, clab))
    order = order[valid[clab[order]]]
    new_id = np.cumsum(valid) - 1
    mchain = new_id[clab[order]]
    sizes = np.bincount(mchain, minlength=len(vc))
    start = np.r_[0, np.cumsum(sizes)].astype(np.int64)
    member_s = arc[order] + w_lo[mchain]
    total = arc[order[start[1:] - 1]] + w_lo + w_hi
    return _Decomposition(pix, key_of_pixel, rep, key_is_end, chain_a, chain_b, total, start,
                          chain_idx[order], member_s, link_a, link_b, link_w)


def prune_spurs(skel: np.ndarray, min_length: float, rounds: int = 3) -> np.ndarray:
    """Remove dead-end branches shorter than ``min_length`` cells that hang off a junction
    (thinning leaves such ticks where a wall is jagged). Branches between two dead ends,
    i.e. a whole component that is a single line, are kept."""
    skel = skel.copy()
    for _ in range(rounds):
        dec = _decompose(skel)
        if len(dec.pix) == 0:
            break
        deg = dec.key_degree()
        end, jn = dec.key_is_end, deg >= 3
        spur_a = end[dec.chain_a] & ~end[dec.chain_b] & jn[dec.chain_b] & (dec.total < min_length)
        spur_b = end[dec.chain_b] & ~end[dec.chain_a] & jn[dec.chain_a] & (dec.total < min_length)
        link_a = end[dec.link_a] & ~end[dec.link_b] & jn[dec.link_b]
        link_b = end[dec.link_b] & ~end[dec.link_a] & jn[dec.link_a]
        drop_keys = np.unique(np.r_[dec.chain_a[spur_a], dec.chain_b[spur_b], dec.link_a[link_a], dec.link_b[link_b]])
        drop_chain = spur_a | spur_b
        if not len(drop_keys) and not drop_chain.any():
            break
        gone = np.zeros(len(dec.pix), dtype=bool)
        gone[dec.members[drop_chain[dec.member_chain]]] = True
        gone[np.isin(dec.key_of_pixel, drop_keys)] = True
        px = dec.pix[gone]
        skel[px[:, 0], px[:, 1]] = False
    return skel


def sparsify(skel: np.ndarray, spacing: float) -> SparseGraph:
    """Junctions and dead ends joined by their chains, each chain resampled every
    ~``spacing`` cells of arc length. A chain that would duplicate an existing edge (two
    routes around an obstacle between the same junctions) keeps a midpoint node, and a
    loop from a junction back to itself keeps two, so loops survive in a simple graph."""
    dec = _decompose(skel)
    nkey, nc = len(dec.key_rep), len(dec.total)
    if nkey == 0:
        return SparseGraph(np.zeros((0, 2), dtype=int), np.zeros((0, 2), dtype=int), np.zeros(0))
    a, b, total = dec.chain_a, dec.chain_b, dec.total
    nseg = np.maximum(1, np.round(total / spacing)).astype(np.int64)
    lo_k, hi_k = np.minimum(a, b), np.maximum(a, b)
    code = lo_k * nkey + hi_k
    link_codes = np.minimum(dec.link_a, dec.link_b) * nkey + np.maximum(dec.link_a, dec.link_b)
    direct = nseg == 1
    nseg[direct & (a == b)] = 3
    # Direct chains repeating a key link or an earlier direct chain's pair get a midpoint.
    single = np.flatnonzero(direct & (a != b))
    _, first_seen = np.unique(code[single], return_index=True)
    repeat = np.ones(len(single), dtype=bool)
    repeat[first_seen] = False
    repeat |= np.isin(code[single], link_codes)
    nseg[single[repeat]] = 2

    # Resampling targets for all chains at once, searched in one sorted array of
    # (chain, arc length) keys.
    ntarget = nseg - 1
    cid = np.repeat(np.arange(nc), ntarget)
    j = np.arange(len(cid)) - np.repeat(np.cumsum(ntarget) - ntarget, ntarget) + 1
    target = j * total[cid] / nseg[cid]
    big = float(total.max() + 1.0) if nc else 1.0
    mchain = dec.member_chain
    keys = mchain * big + dec.member_s
    pick = np.searchsorted(keys, cid * big + target)
    first_m, last_m = dec.start[cid], dec.start[cid + 1] - 1
    ok = last_m >= first_m
    pick, back = np.clip(pick, first_m, last_m), np.clip(pick - 1, first_m, last_m)
    nearer = np.abs(dec.member_s[back] - target) < np.abs(dec.member_s[pick] - target)
    pick = np.unique(np.where(nearer, back, pick)[ok])  # sorted: chain, then arc length
    pick_chain = mchain[pick]
    sample_id = nkey + np.arange(len(pick))
    pick_s = dec.member_s[pick]

    us, vs, ws = [dec.link_a, a], [dec.link_b, b], [dec.link_w, total]
    has = np.zeros(nc, dtype=bool)
    has[pick_chain] = True
    keep_direct = ~has
    us[1], vs[1], ws[1] = a[keep_direct], b[keep_direct], total[keep_direct]
    if len(pick):
        first = np.r_[True, pick_chain[1:] != pick_chain[:-1]]
        last = np.r_[pick_chain[1:] != pick_chain[:-1], True]
        us += [a[pick_chain[first]], sample_id[:-1][~last[:-1]], sample_id[last]]
        vs += [sample_id[first], sample_id[1:][~last[:-1]], b[pick_chain[last]]]
        ws += [pick_s[first], np.diff(pick_s)[~last[:-1]], total[pick_chain[last]] - pick_s[last]]
    u, v, w = np.concatenate(us), np.concatenate(vs), np.concatenate(ws)
    u, v = np.minimum(u, v), np.maximum(u, v)
    keep = u != v
    u, v, w = u[keep], v[keep], w[keep]
    order = np.lexsort((w, v, u))  # per pair, shortest first
    u, v, w = u[order], v[order], w[order]
    first_pair = np.r_[True, (u[1:] != u[:-1]) | (v[1:] != v[:-1])]
    pixels = np.concatenate([dec.pix[dec.key_rep], dec.pix[dec.members[pick]]]).astype(int)
    return SparseGraph(pixels, np.stack([u[first_pair], v[first_pair]], 1).astype(int), w[first_pair])
