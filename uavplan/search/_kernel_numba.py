"""The compiled loop behind :func:`uavplan.search.kernel.grid_astar` (numba, no Python objects).

Everything here works on flat indices into a *padded* grid: the caller surrounds the map
with one layer of blocked cells, so that a cell taken off the open list never needs a
bounds check (every cell a move can touch exists, and the border refuses the move).

Why hand-written: scipy, networkx and scikit-image have shortest-path routines, but none
implements the no-corner-cutting diagonal rule on an array without first building a
graph of every voxel (too much memory for 89 M voxels) and none is an A* on arrays.

Search state per padded cell: ``g`` (float64, 8 bytes) and ``parent`` (uint8, 1 byte:
0 = never reached, ``m + 1`` = reached by move ``m``, ``START`` = the start). Both are
allocated zeroed by the caller with ``numpy.zeros`` (``calloc``), so the operating system
only backs the pages the search touches.

The open list is a binary heap of entries ``(g, h, seq, index)`` ordered by
``f = g + h``, then ``h`` (nearer the goal first), then ``seq`` (first in, first out): the
same order as the reference :func:`uavplan.search.best_first.best_first`, so the kernel
expands the same cells in the same order and returns the same route.
"""

from __future__ import annotations

import math
import os
import tempfile

import numpy as np

START = 255  # parent code of the start cell

# Heuristic codes (see uavplan.search.kernel.HEURISTIC_CODES).
H_ZERO, H_MANHATTAN, H_EUCLIDEAN, H_OCTILE, H_FACE = 0, 1, 2, 3, 4

# The same float64 constants as uavplan.search.heuristics, so h is bit-identical.
_C2 = math.sqrt(2.0) - 1.0
_C3 = math.sqrt(3.0) - math.sqrt(2.0)
_SQRT2 = math.sqrt(2.0)


def _jit(fn):
    """``numba.njit(cache=True)``, with a temporary cache folder when no other is writable.

    numba caches next to the source, else in the user's cache folder; when neither can be
    written (a read-only install and home), use ``$TMPDIR/uavplan-numba``; if even that
    fails, compile without a cache (correct, only slower to start).
    """
    import numba

    try:
        return numba.njit(cache=True)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        pass
    fallback = os.path.join(tempfile.gettempdir(), "uavplan-numba")
    try:
        os.makedirs(fallback, exist_ok=True)
        numba.config.CACHE_DIR = fallback
        return numba.njit(cache=True)(fn)
    except (OSError, RuntimeError):
        return numba.njit(cache=False)(fn)


@_jit
def heuristic(code, a0, a1, a2, b0, b1, b2):
    """Estimate from cell ``a`` to cell ``b`` (cells; the third axis is 0 in 2D)."""
    if code == H_ZERO:
        return 0.0
    d0 = abs(a0 - b0)
    d1 = abs(a1 - b1)
    d2 = abs(a2 - b2)
    if code == H_MANHATTAN:
        return float(d0 + d1 + d2)
    if code == H_EUCLIDEAN:
        return math.sqrt(float(d0 * d0 + d1 * d1 + d2 * d2))
    # sort so that d0 >= d1 >= d2
    if d0 < d1:
        d0, d1 = d1, d0
    if d1 < d2:
        d1, d2 = d2, d1
    if d0 < d1:
        d0, d1 = d1, d0
    if code == H_OCTILE:
        return d0 + _C2 * d1 + _C3 * d2
    # H_FACE: exact obstacle-free distance with axis and face-diagonal moves only (18-connected)
    if d0 >= d1 + d2:
        return (d0 - d1 - d2) + _SQRT2 * (d1 + d2)
    s = d0 + d1 + d2
    return _SQRT2 * (s // 2) + (s % 2)


@_jit
def _less(g, h, s, i, j):
    """Heap order: entry ``i`` before entry ``j``."""
    fi = g[i] + h[i]
    fj = g[j] + h[j]
    if fi != fj:
        return fi < fj
    if h[i] != h[j]:
        return h[i] < h[j]
    return s[i] < s[j]


@_jit
def _swap(g, h, s, c, i, j):
    g[i], g[j] = g[j], g[i]
    h[i], h[j] = h[j], h[i]
    s[i], s[j] = s[j], s[i]
    c[i], c[j] = c[j], c[i]


@_jit
def _grow_f(a):
    out = np.empty(2 * a.size, a.dtype)
    out[: a.size] = a
    return out


@_jit
def search(blocked, shape, start, goal, delta, offset, cost, box, n_box, hcode, eps, g, parent, trace):
    """Best-first search on the padded flat grid.

    Parameters
    ----------
    blocked : uint8[:]    padded occupancy, flat (1 = blocked; the border is blocked)
    shape : int64[3]      padded shape (the third axis is 1 for a 2D map)
    start, goal : int     flat indices
    delta : int64[K]      flat index step of each move, in the order moves are tried
    offset : int64[K, 3]  the same moves as coordinate offsets
    cost : float64[K]     step lengths [cells]
    box : int64[K, 6]     flat offsets of the other cells each move's bounding box holds
    n_box : int64[K]      how many of ``box[m]`` are used
    hcode : int           heuristic code
    eps : float           a cost lower by less than ``eps`` (relative) does not replace a known one
    g, parent : float64[:], uint8[:]   zeroed state arrays of the padded size (filled here)
    trace : bool          keep the expanded and queued orders

    Returns
    -------
    found, n_expanded, n_queued, expanded (int64[:]), queued (int64[:])
    """
    s0 = shape[1] * shape[2]
    s1 = shape[2]
    gq0 = goal // s0
    gq1 = (goal - gq0 * s0) // s1
    gq2 = goal - gq0 * s0 - gq1 * s1
    q0 = start // s0
    q1 = (start - q0 * s0) // s1
    q2 = start - q0 * s0 - q1 * s1
    n_moves = delta.size

    cap = 1024
    hg = np.empty(cap, np.float64)
    hh = np.empty(cap, np.float64)
    hs = np.empty(cap, np.int64)
    hc = np.empty(cap, np.int64)
    expanded = np.empty(1024 if trace else 1, np.int64)
    queued = np.empty(1024 if trace else 1, np.int64)

    g[start] = 0.0
    parent[start] = START
    h0 = heuristic(hcode, q0, q1, q2, gq0, gq1, gq2)
    hg[0] = 0.0
    hh[0] = h0
    hs[0] = 0
    hc[0] = start
    size = 1
    seq = 1
    n_expanded = 0
    n_queued = 1
    if trace:
        queued[0] = start
    found = False

    while size > 0:
        # pop the top entry
        gi = hg[0]
        node = hc[0]
        size -= 1
        if size > 0:
            hg[0] = hg[size]
            hh[0] = hh[size]
            hs[0] = hs[size]
            hc[0] = hc[size]
            i = 0
            while True:
                left = 2 * i + 1
                if left >= size:
                    break
                best = left
                right = left + 1
                if right < size and _less(hg, hh, hs, right, left):
                    best = right
                if _less(hg, hh, hs, best, i):
                    _swap(hg, hh, hs, hc, best, i)
                    i = best
                else:
                    break
        if gi > g[node]:
            continue  # stale: the cell was reached more cheaply since
        if trace:
            if n_expanded == expanded.size:
                expanded = _grow_f(expanded)
            expanded[n_expanded] = node
        n_expanded += 1
        if node == goal:
            found = True
            break
        c0 = node // s0
        c1 = (node - c0 * s0) // s1
        c2 = node - c0 * s0 - c1 * s1
        for m in range(n_moves):
            other = node + delta[m]
            if blocked[other]:
                continue
            clear = True
            for b in range(n_box[m]):
                if blocked[node + box[m, b]]:
                    clear = False
                    break
            if not clear:
                continue
            new_g = gi + cost[m]
            if parent[other] == 0:
                if trace:
                    if n_queued == queued.size:
                        queued = _grow_f(queued)
                    queued[n_queued] = other
                n_queued += 1
            elif not new_g < g[other] - eps * new_g:
                continue
            g[other] = new_g
            parent[other] = m + 1
            h_other = heuristic(hcode, c0 + offset[m, 0], c1 + offset[m, 1], c2 + offset[m, 2], gq0, gq1, gq2)
            # push
            if size == hg.size:
                hg = _grow_f(hg)
                hh = _grow_f(hh)
                hs = _grow_f(hs)
                hc = _grow_f(hc)
            i = size
            hg[i] = new_g
            hh[i] = h_other
            hs[i] = seq
            hc[i] = other
            size += 1
            seq += 1
            while i > 0:
                up = (i - 1) // 2
                if _less(hg, hh, hs, i, up):
                    _swap(hg, hh, hs, hc, i, up)
                    i = up
                else:
                    break
    kept_expanded = n_expanded if trace else 0
    kept_queued = n_queued if trace else 0
    return found, n_expanded, n_queued, expanded[:kept_expanded], queued[:kept_queued]


@_jit
def walk_back(parent, delta, goal):
    """Flat indices of the route from the start to ``goal`` (follow the parent moves)."""
    n = 1
    node = goal
    while parent[node] != START:
        node -= delta[parent[node] - 1]
        n += 1
    out = np.empty(n, np.int64)
    node = goal
    for k in range(n - 1, -1, -1):
        out[k] = node
        if k > 0:
            node -= delta[parent[node] - 1]
    return out
