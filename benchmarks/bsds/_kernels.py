"""Compiled (numba) kernels of the BSDS evaluation: thinning and incremental matching.

- :func:`thin`: ``skimage.morphology.thin`` bit for bit (Guo & Hall's two
  subiterations with skimage's lookup tables), visiting the foreground pixels once per
  table and then only the neighbours of the pixels just deleted, instead of
  correlating the whole image twice per iteration.
- :func:`update_matching`: one annotator's minimum-distance maximum-cardinality
  matching kept up to date while predicted pixels come and go from one threshold to
  the next (a primal-dual method with warm start; see the function).
"""

from __future__ import annotations

import heapq

import numpy as np
from numba import njit
from skimage.morphology._skeletonize import G123_LUT, G123P_LUT

__all__ = ["thin", "update_matching"]

# cache=True: compiled once per machine into __pycache__ (or NUMBA_CACHE_DIR).
_JIT = {"cache": True, "nogil": True, "boundscheck": False}

# Neighbour offsets (row, column) and their bits: skimage's mask [[8, 4, 2], [16, 0, 1],
# [32, 64, 128]] correlated with the image.
_DY = np.array([0, -1, -1, -1, 0, 1, 1, 1], dtype=np.int64)
_DX = np.array([1, 1, 0, -1, -1, -1, 0, 1], dtype=np.int64)
_LUTS = np.stack([G123_LUT, G123P_LUT]).astype(np.uint8)


@njit(**_JIT)
def _thin_padded(image, luts, dy, dx):
    # image: uint8 with a zero border of one pixel (skimage correlates with mode
    # "constant", i.e. zeros outside). Subiterations j = 0, 1, 2, ... alternate the two
    # lookup tables; each decides its pixels on the image as it was before it (parallel
    # thinning). A pixel not deleted at j - 2, the last time the same table judged it,
    # keeps that verdict unless a neighbour was deleted since (at j - 2 or j - 1): so
    # after the first two, a subiteration examines only the neighbours of recent
    # deletions instead of every pixel still on. It stops after two subiterations in a
    # row that delete nothing, where skimage's loop stops, at the same image.
    width = image.shape[1]
    flat = image.ravel()
    offsets = dy * width + dx
    candidates = np.flatnonzero(flat)
    n_candidates = candidates.size
    deleted = np.empty((2, candidates.size), dtype=np.int64)
    n_deleted = np.zeros(2, dtype=np.int64)
    seen = np.full(flat.size, -1, dtype=np.int32)  # the subiteration that queued a pixel
    j = 0
    while True:
        s = j % 2
        n = 0
        for k in range(n_candidates):
            i = candidates[k]
            code = 0
            for b in range(8):
                code |= flat[i + offsets[b]] << b
            if luts[s, code]:
                deleted[s, n] = i
                n += 1
        for k in range(n):
            flat[deleted[s, k]] = 0
        n_deleted[s] = n
        if j >= 1 and n == 0 and n_deleted[1 - s] == 0:
            return image
        j += 1
        if j == 1:
            # The second table has judged no pixel yet: every pixel still on.
            kept = 0
            for k in range(n_candidates):
                if flat[candidates[k]]:
                    candidates[kept] = candidates[k]
                    kept += 1
            n_candidates = kept
            continue
        n_candidates = 0
        for t in range(2):
            for k in range(n_deleted[t]):
                i = deleted[t, k]
                for b in range(8):
                    q = i + offsets[b]
                    if flat[q] and seen[q] != j:
                        seen[q] = j
                        candidates[n_candidates] = q
                        n_candidates += 1


def thin(image) -> np.ndarray:
    """``skimage.morphology.thin(image)`` (to convergence), compiled.

    Parameters
    ----------
    image : ndarray of bool, shape (H, W)

    Returns
    -------
    ndarray of bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> square = np.zeros((7, 7), dtype=bool); square[1:-1, 2:-2] = True
    >>> int(thin(square).sum())
    3
    """
    padded = np.pad(np.asarray(image, dtype=bool).view(np.uint8), 1)
    return _thin_padded(padded, _LUTS, _DY, _DX)[1:-1, 1:-1].astype(bool)


# --- incremental matching ----------------------------------------------------------------
#
# Nodes 0..n_pred-1 are candidate predicted pixels, n_pred.. the annotator's pixels; the
# graph (CSR ``indptr``, ``indices``, ``weight``) has an edge for every pair within the
# radius, of weight ``big - distance`` with ``big`` above any total distance a larger
# matching could add: the maximum-weight matching is then the one of maximum cardinality
# and, among those, least total distance. The state is the matching (``mate``, -1 when
# free) and a dual ``y >= 0`` with ``y[u] + y[v] >= weight`` on every edge between active
# nodes, equality on matched edges and ``y == 0`` on free nodes: by LP duality the
# matching is then of maximum weight. A change of the active predicted pixels breaks
# only the last condition, at few nodes ("defects"); each is repaired by one
# Dijkstra-like search of the Hungarian method from it.

_EPS = 1e-9


@njit(**_JIT)
def _repair(root, indptr, indices, weight, active, mate, y, dist, stamp, parent, search):
    """Make the free node ``root`` (``y[root] > 0``) matched, or its dual zero.

    Grows alternating paths from ``root`` by increasing reduced cost (Dijkstra over
    slacks). The search ends at the cheapest of: a free node on the far side (augment
    the path to it), or a near-side node whose dual runs out (flip the path to it,
    which leaves it free with a zero dual). The duals of the settled nodes then move by
    the cost left to the end, which keeps every edge feasible and makes the path tight.
    ``stamp[v] == search``: reached in this search; ``-search``: settled.
    """
    near = [root]
    far = [root]  # typed as a list of node numbers, then emptied
    far.pop()
    dist[root] = 0.0
    stamp[root] = -search
    parent[root] = -1
    # Items (cost, kind, node): kind 0 = a far-side node reached; kind 1 = the dual of a
    # settled near-side node running out.
    heap = [(y[root], 1, root)]
    u = root
    end = -1
    while True:
        # Relax the unmatched edges of the near-side node u just settled.
        for e in range(indptr[u], indptr[u + 1]):
            v = indices[e]
            if not active[v] or stamp[v] == -search or v == mate[u]:
                continue
            cost = dist[u] + max(y[u] + y[v] - weight[e], 0.0)
            if stamp[v] != search or cost < dist[v]:
                dist[v] = cost
                stamp[v] = search
                parent[v] = u
                heapq.heappush(heap, (cost, 0, v))
        cost, kind, v = heapq.heappop(heap)
        while kind == 0 and (stamp[v] == -search or cost > dist[v]):
            cost, kind, v = heapq.heappop(heap)  # stale entries
        if kind == 1:
            end = v
            break
        stamp[v] = -search
        far.append(v)
        u = mate[v]
        if u < 0:
            end = v
            break
        # A matched edge is tight: its near-side end costs what its far-side end does.
        dist[u] = cost
        stamp[u] = -search
        parent[u] = v
        near.append(u)
        heapq.heappush(heap, (cost + y[u], 1, u))
    for u in near:
        y[u] = max(y[u] - (cost - dist[u]), 0.0)
    for v in far:
        y[v] += cost - dist[v]
    if kind == 1:
        # A near-side end leaves its matched partner to the node before it on the path.
        v = mate[end]
        mate[end] = -1
        y[end] = 0.0
        if end == root:
            return
    else:
        v = end
    while True:
        u = parent[v]
        previous = mate[u]
        mate[v] = u
        mate[u] = v
        if u == root:
            return
        v = previous


@njit(**_JIT)
def update_matching(
    removed, added, indptr, indices, weight, active, mate, y, dist, stamp, parent, counter
):
    """Deactivate the predicted nodes ``removed``, activate ``added``, repair the rest.

    Parameters
    ----------
    removed, added : ndarray of int64
        Predicted nodes leaving and entering the map.
    indptr, indices, weight
        The graph (CSR over all nodes, both directions).
    active : ndarray of bool
        Which nodes are present (annotator nodes always are); updated.
    mate, y : ndarray
        The matching and the dual; updated.
    dist, stamp, parent : ndarray
        Scratch of the searches (one entry per node).
    counter : ndarray of int64, shape (1,)
        The search number (stamps tell this search's nodes from older ones); updated.
    """
    defects = []
    for p in removed:
        active[p] = False
        q = mate[p]
        if q >= 0:
            mate[q] = -1
            if y[q] > _EPS:
                defects.append(q)
        mate[p] = -1
        y[p] = 0.0
    for p in added:
        active[p] = True
        best = 0.0
        for e in range(indptr[p], indptr[p + 1]):
            v = indices[e]
            best = max(best, weight[e] - y[v])
        y[p] = best
        if best > _EPS:
            defects.append(p)
    for root in defects:
        if mate[root] < 0 and active[root] and y[root] > _EPS:
            counter[0] += 1
            _repair(root, indptr, indices, weight, active, mate, y, dist, stamp, parent, counter[0])
