"""The compiled search loop behind :func:`uavplan.search.kernel.grid.grid_astar` (numba).

Everything here works on flat (C-order) indices into the caller's occupancy array, read
in place: nothing of the map's size is copied. A 2D map is a 3D one whose third axis has
length 1.

Why hand-written: scipy, networkx and scikit-image have shortest-path routines, but none
follows the no-corner-cutting diagonal rule on an array without first building a graph of
every voxel (far too much memory for 89 M voxels), and none is an A* on arrays.

Search state per cell: ``g`` (float64, 8 bytes; bits all zero = never reached, the start
holds -0.0), ``parent`` (uint8, 1 byte: ``m + 1`` = reached by move ``m``, ``START`` =
the start) and, for A* on the heap, ``pos`` (int32, 4 bytes: the cell's heap row + 1),
allocated zeroed by the caller as anonymous memory maps, so that the operating system
only backs the pages the search touches. :func:`run` searches on state arrays kept by the
caller and zeroes again, through the list of reached cells, only what the search wrote.

Moves: the neighbours' occupancy is read once per expansion into a bit mask (bit ``m`` =
the end of move ``m`` is inside the map and free); a diagonal's bounding box consists of
cells that are themselves ends of shorter moves, so move ``m`` is allowed exactly when
``free & need[m] == need[m]``.

Open list, in the order of the reference :func:`uavplan.search.best_first.best_first`:
smallest ``f = g + h`` first, then smallest ``h`` (nearer the goal), then first in, first
out (the order of pushing). Two implementations, chosen by the caller:

* a 4-ary heap of rows ``[f, h, seq, cell]`` (float64; ``seq`` and ``cell`` are exact
  integers below 2**53; 32 bytes a row) for any costs; ``f`` is ``g + h``, the very
  operation the reference uses, so ties break identically (the keys are all different,
  ``seq`` being unique, so any exact priority queue pops the same order; four children a
  row halve the levels a removal goes down). The popped cell's ``g`` is read from ``g``
  (its row is updated with every improvement) or, for the zero heuristic, is ``f``. With
  ``pos`` (A*), a cell reached more cheaply while queued has its row updated (new ``g``
  and a new ``seq``, as the reference's new entry would have) and moved up, instead of a
  second row being added: the reference skips its stale rows when popped, so both take
  the same live entries off in the same order, but the kernel pops each cell once.
  Without ``pos`` (Dijkstra, where improvements are rare) stale rows are skipped as in
  the reference.
* a bucket queue, when every ``g`` and ``h`` is an integer (4/6-connected grids with the
  manhattan or zero heuristic, both consistent, so a step adds 0, 1 or 2 to ``f``): four
  ``f`` levels in a ring, each an array of first-in-first-out lists indexed by ``h``,
  with the lowest possibly non-empty ``h`` remembered per level; entries are ``[cell,
  next]`` rows (16 bytes) of a pool whose freed rows are reused. Push and pop are O(1)
  amortised, against O(log n) for the heap.

The open list is as large as the frontier, not the map. The bucket operations are
written out inside the loop rather than called: numba increments and decrements the
reference count of every array passed to a function with loops, which would cost more
than the operations themselves (the heap's sift functions pass two arrays and do
log n work per call, so there it does not matter). Which queue, and whether a trace is
kept, is fixed at compile time: the optional arguments are ``None`` or arrays, and numba
compiles the branches of an argument that is ``None`` away.

The rest is the reference loop line for line: the same order of moves, the same
stale-entry test, the same cost margin ``eps``; so the kernel expands the same cells in
the same order and returns the same route.
"""

from __future__ import annotations

import math

import numpy as np

from uavplan.search.kernel._jit import jit

START = 255  # parent code of the start cell
EXHAUSTED, FOUND, TRACE_FULL = 0, 1, 2  # search statuses
LEVELS = 4  # f levels in the bucket ring: a unit step adds at most 2 to f

# Heuristic codes (see uavplan.search.kernel.grid.HEURISTIC_CODES).
H_ZERO, H_MANHATTAN, H_EUCLIDEAN, H_OCTILE, H_FACE = 0, 1, 2, 3, 4

# The same float64 constants as uavplan.search.heuristics, so h is bit-identical.
_C2 = math.sqrt(2.0) - 1.0
_C3 = math.sqrt(3.0) - math.sqrt(2.0)
_SQRT2 = math.sqrt(2.0)


@jit
def descending(d0, d1, d2):
    """The three numbers sorted, largest first."""
    if d0 < d1:
        d0, d1 = d1, d0
    if d1 < d2:
        d1, d2 = d2, d1
    if d0 < d1:
        d0, d1 = d1, d0
    return d0, d1, d2


@jit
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
    d0, d1, d2 = descending(d0, d1, d2)
    if code == H_OCTILE:
        return d0 + _C2 * d1 + _C3 * d2
    # H_FACE: exact obstacle-free distance with axis and face-diagonal moves only (18-connected)
    if d0 >= d1 + d2:
        return (d0 - d1 - d2) + _SQRT2 * (d1 + d2)
    s = d0 + d1 + d2
    return _SQRT2 * (s // 2) + (s % 2)


@jit
def landmark_bound(table, cell, goal, tol):
    """The differential heuristic: ``max_k |d(L_k, cell) - d(L_k, goal)| - tol``, a lower bound of
    the cost from ``cell`` to ``goal`` by the triangle inequality (``table[cell, k]`` = the least
    cost from landmark ``k`` to ``cell``; inf where unreachable, which proves nothing and is
    passed over). ``tol`` covers the rounding of the tabled sums, so the bound stays admissible."""
    best = 0.0
    for k in range(table.shape[1]):
        a = table[cell, k]
        b = table[goal, k]
        if a < math.inf and b < math.inf:
            d = abs(a - b)
            if d > best:
                best = d
    return best - tol


@jit
def grow(a):
    """``a`` with twice the rows (the first rows copied)."""
    out = np.empty((2 * a.shape[0],) + a.shape[1:], a.dtype)
    out[: a.shape[0]] = a
    return out


@jit
def before(fa, ha, sa, fb, hb, sb):
    """Open-list order: ``(f, h, seq)`` of entry a comes before that of entry b."""
    if fa != fb:
        return fa < fb
    if ha != hb:
        return ha < hb
    return sa < sb


@jit
def put(heap, pos, i, f, h, seq, cell):
    """Write the row ``[f, h, seq, cell]`` at ``i``; ``pos`` (or None) records where."""
    heap[i, 0] = f
    heap[i, 1] = h
    heap[i, 2] = seq
    heap[i, 3] = cell
    if pos is not None:
        pos[np.int64(cell)] = i + 1


@jit
def sift_up(heap, pos, i, f, h, seq, cell):
    """Put the row ``[f, h, seq, cell]`` into the hole at ``i``, moving larger parents
    down until it fits; returns where it went."""
    while i > 0:
        up = (i - 1) >> 2
        if not before(f, h, seq, heap[up, 0], heap[up, 1], heap[up, 2]):
            break
        put(heap, pos, i, heap[up, 0], heap[up, 1], heap[up, 2], heap[up, 3])
        i = up
    put(heap, pos, i, f, h, seq, cell)
    return i


@jit
def sift_down(heap, pos, i, n, f, h, seq, cell):
    """Put the row ``[f, h, seq, cell]`` into the hole at ``i`` of a heap of ``n`` rows,
    moving smaller children up until it fits."""
    while True:
        c = 4 * i + 1
        if c >= n:
            break
        end = min(c + 4, n)
        fc = heap[c, 0]
        hc = heap[c, 1]
        sc = heap[c, 2]
        for j in range(c + 1, end):
            if before(heap[j, 0], heap[j, 1], heap[j, 2], fc, hc, sc):
                c = j
                fc = heap[j, 0]
                hc = heap[j, 1]
                sc = heap[j, 2]
        if not before(fc, hc, sc, f, h, seq):
            break
        put(heap, pos, i, fc, hc, sc, heap[c, 3])
        i = c
    put(heap, pos, i, f, h, seq, cell)


@jit
def split(a, d, inv):
    """``(a // d, a % d)`` for ``0 <= a < 2**52`` and ``d > 0``, with ``inv = 1 / d``: a
    multiplication and a correction instead of an integer division (several times slower)."""
    q = np.int64(a * inv)
    r = a - q * d
    if r < 0:
        q -= 1
        r += d
    elif r >= d:
        q += 1
        r -= d
    return q, r


@jit
def search(blocked, shape, start, goal, delta, offset, cost, need, hcode, eps, g, parent, expanded, queued, lists,
           pos, heap, pool, table=None, tol=0.0):
    """Best-first search on the flat grid.

    Parameters
    ----------
    blocked : uint8[:]    occupancy, flat in C order (nonzero = blocked)
    shape : int64[3]      grid shape (the third axis is 1 for a 2D map)
    start, goal : int     flat indices
    delta : int64[K]      flat index step of each move, in the order moves are tried
    offset : int64[K, 3]  the same moves as coordinate offsets
    cost : float64[K]     step lengths [cells]
    need : int64[K]       bit mask of the moves whose end cells must be free for move m
                          (its own end and the rest of its bounding box)
    hcode : int           heuristic code
    eps : float           a cost lower by less than ``eps`` (relative) does not replace a known one
    g : float64[:]        zeroed (filled here: 0 means never reached; the start gets -0.0)
    parent : uint8[:]     zeroed (filled here: ``m + 1`` = reached by move m, START)
    expanded, queued : int64[:] or None
                          filled with the cells in the order they are expanded / first
                          queued (``queued`` must hold every cell); ``None`` compiles a
                          version without the trace; ``queued`` without
                          ``expanded`` is the list of the cells whose state was written,
                          for :func:`clear`
    lists : int64[LEVELS * width, 2] filled with -1, or None
                          the bucket queue's lists (integer costs and heuristic only; ``width``
                          above every h: ``n0 + n1 + n2 - 2`` for manhattan); ``None``
                          compiles the heap version
    pos : int32[:] or None
                          zeroed; heap mode only: ``pos[cell] - 1`` is the cell's heap row (0:
                          none), so that a cheaper route updates the cell's entry instead of
                          adding one (``None``: add one, and skip stale entries when popped)

    heap : float64[R, 4], pool : int64[R, 2]
                          room for the open list (R >= 64; replaced by larger arrays, inside
                          the search only, when it needs more)
    table : float64[n, K] or None, tol : float
                          landmark distances (:func:`landmark_bound`): ``h`` is then the larger
                          of the heuristic and the bound; with the bucket queue only for exact
                          integer distances and ``tol`` 0; None compiles the plain version

    Returns
    -------
    status, n_expanded, n_queued
        ``status`` is FOUND, EXHAUSTED (no route) or TRACE_FULL (``expanded`` is full:
        call again with a longer one).
    """
    if table is not None and lists is not None and tol != 0.0:
        raise ValueError("landmark bounds lowered by a rounding margin are not integers: they need the heap")
    n0, n1, n2 = shape[0], shape[1], shape[2]
    s0 = n1 * n2
    s1 = n2
    n_moves = delta.size
    flat_axis2 = True  # a 2D map: no move changes the third index
    for m in range(n_moves):
        if offset[m, 2] != 0:
            flat_axis2 = False
    gbits = g.view(np.int64)
    inv0 = 1.0 / s0
    inv1 = 1.0 / s1
    gq0 = goal // s0
    gq1 = (goal - gq0 * s0) // s1
    gq2 = goal - gq0 * s0 - gq1 * s1
    q0 = start // s0
    q1 = (start - q0 * s0) // s1
    q2 = start - q0 * s0 - q1 * s1
    h_start = heuristic(hcode, q0, q1, q2, gq0, gq1, gq2)
    if table is not None:
        h_start = max(h_start, landmark_bound(table, start, goal, tol))

    # Both queues exist (the unused one small), but only one is compiled into the loop.
    # heap: rows [g, h, seq, cell]
    # buckets: lists[level * width + h] = [head, tail] pool rows (-1: empty);
    # level[L] = [lowest maybe-non-empty h, entries]; pool rows [cell, next]
    # every h is below width: the sum of (n - 1) plus one for the manhattan distance, more for
    # landmark bounds (the caller sizes ``lists`` to the largest distance in the table)
    width = n0 + n1 + n2 - 2 if lists is None else lists.shape[0] // LEVELS
    level = np.zeros((LEVELS, 2), np.int64)
    level[:, 0] = width
    free_row = -1  # head of the list of reusable pool rows
    used_rows = 0
    f_now = np.int64(h_start)  # the bucket queue's current f level

    g[start] = -0.0  # reached (its bits are not all zero), and -0.0 + w == w
    parent[start] = START
    if lists is not None:
        lv = f_now % LEVELS
        k = lv * width + f_now  # h = f at the start
        pool[0, 0] = start
        pool[0, 1] = -1
        lists[k, 0] = 0
        lists[k, 1] = 0
        level[lv, 0] = f_now
        level[lv, 1] = 1
        used_rows = 1
    else:
        sift_up(heap, pos, 0, 0.0 + h_start, h_start, 0.0, start)
    size = 1
    seq = 1.0
    n_expanded = 0
    n_queued = 1
    if queued is not None:
        queued[0] = start
    status = EXHAUSTED

    while size > 0 and status == EXHAUSTED:
        # Room for the pushes of many expansions is made here, outside the hot loop, which
        # then never replaces an array (that would add reference counting to every step).
        if lists is not None:
            if used_rows + n_moves > pool.shape[0]:
                pool = grow(pool)
            room = pool.shape[0] - n_moves
        else:
            if size + n_moves > heap.shape[0]:
                heap = grow(heap)
            room = heap.shape[0] - n_moves
        fill = used_rows if lists is not None else size
        while size > 0 and fill <= room:
            # ---- take the first entry off the open list ----
            if lists is not None:
                lv = f_now % LEVELS
                while level[lv, 1] == 0:
                    f_now += 1
                    lv = f_now % LEVELS
                h_int = level[lv, 0]
                k = lv * width + h_int
                while lists[k, 0] < 0:
                    h_int += 1
                    k += 1
                e = lists[k, 0]
                lists[k, 0] = pool[e, 1]
                if lists[k, 0] < 0:
                    lists[k, 1] = -1
                level[lv, 1] -= 1
                level[lv, 0] = h_int if level[lv, 1] > 0 else width
                pool[e, 1] = free_row
                free_row = e
                node = pool[e, 0]
                gi = float(f_now - h_int)
            else:
                node = np.int64(heap[0, 3])
                if pos is not None:
                    pos[node] = 0
                    gi = g[node]  # the entry is updated with every improvement: never stale
                else:
                    gi = heap[0, 0]  # the zero heuristic: f = g + 0.0 = g
                last = size - 1
                if last > 0:
                    sift_down(heap, pos, 0, last, heap[last, 0], heap[last, 1], heap[last, 2], heap[last, 3])
            size -= 1

            if gi > g[node]:
                continue  # stale: the cell was reached more cheaply since
            if expanded is not None:
                if n_expanded == expanded.size:
                    status = TRACE_FULL
                    break
                expanded[n_expanded] = node
            n_expanded += 1
            if node == goal:
                status = FOUND
                break

            # ---- which moves are allowed ----
            c0, rest = split(node, s0, inv0)
            c1, c2 = split(rest, s1, inv1)
            free = 0
            if 0 < c0 < n0 - 1 and 0 < c1 < n1 - 1 and (flat_axis2 or 0 < c2 < n2 - 1):
                for m in range(n_moves):
                    if blocked[node + delta[m]] == 0:
                        free |= 1 << m
            else:  # on the map's edge: moves that leave it are refused
                for m in range(n_moves):
                    o0 = c0 + offset[m, 0]
                    o1 = c1 + offset[m, 1]
                    o2 = c2 + offset[m, 2]
                    if 0 <= o0 < n0 and 0 <= o1 < n1 and 0 <= o2 < n2 and blocked[node + delta[m]] == 0:
                        free |= 1 << m

            # ---- relax them ----
            for m in range(n_moves):
                if free & need[m] != need[m]:
                    continue
                other = node + delta[m]
                new_g = gi + cost[m]
                if gbits[other] == 0:
                    if queued is not None:
                        queued[n_queued] = other
                    n_queued += 1
                elif not new_g < g[other] - eps * new_g:
                    continue
                g[other] = new_g
                parent[other] = m + 1
                h_other = heuristic(hcode, c0 + offset[m, 0], c1 + offset[m, 1], c2 + offset[m, 2], gq0, gq1, gq2)
                if table is not None:
                    h_other = max(h_other, landmark_bound(table, other, goal, tol))
                # ---- put it on the open list ----
                if lists is not None:
                    h_int = np.int64(h_other)
                    f_int = np.int64(new_g) + h_int
                    lv = f_int % LEVELS
                    k = lv * width + h_int
                    e = free_row
                    if e >= 0:
                        free_row = pool[e, 1]
                    else:
                        e = used_rows
                        used_rows += 1
                        fill = used_rows
                    pool[e, 0] = other
                    pool[e, 1] = -1
                    if lists[k, 1] < 0:
                        lists[k, 0] = e
                    else:
                        pool[lists[k, 1], 1] = e
                    lists[k, 1] = e
                    level[lv, 1] += 1
                    if h_int < level[lv, 0]:
                        level[lv, 0] = h_int
                else:
                    f_other = new_g + h_other
                    if pos is not None and pos[other] > 0:  # update its entry
                        i = pos[other] - 1
                        if sift_up(heap, pos, i, f_other, h_other, seq, other) == i:  # f tied, seq grew
                            sift_down(heap, pos, i, size, f_other, h_other, seq, other)
                        size -= 1  # (added back below)
                    else:
                        sift_up(heap, pos, size, f_other, h_other, seq, other)
                    fill = size + 1
                size += 1
                seq += 1.0
    return status, n_expanded, n_queued


@jit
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


@jit
def clear(g, parent, pos, queued, n_queued):
    """Zero the state of the ``n_queued`` cells listed in ``queued`` (every cell a search
    reached), so that the arrays can serve the next search without being cleared whole."""
    for i in range(n_queued):
        c = queued[i]
        g[c] = 0.0
        parent[c] = 0
        if pos is not None:
            pos[c] = 0


@jit
def route(parent, delta, goal, shape, ndim):
    """The route from the start to ``goal`` as cell coordinates ``(n, ndim)`` [cells]."""
    flat = walk_back(parent, delta, goal)
    out = np.empty((flat.size, ndim), np.int64)
    for k in range(flat.size):
        a = flat[k]
        c2 = a % shape[2]
        a //= shape[2]
        c1 = a % shape[1]
        c0 = a // shape[1]
        out[k, 0] = c0
        out[k, 1] = c1
        if ndim == 3:
            out[k, 2] = c2
    return out


@jit
def run(blocked, shape, start, goal, delta, offset, cost, need, hcode, eps, g, parent, queued, lists, pos, heap,
        pool, ndim, table=None, tol=0.0):
    """:func:`search` without a trace on kept state arrays, then the route and :func:`clear`:
    one call from Python instead of three. Returns ``status, n_expanded, n_queued, cost
    [cells], route`` (``route`` as in :func:`route`, no rows if the goal was not reached); ``table``
    and ``tol`` as in :func:`search`."""
    status, n_expanded, n_queued = search(blocked, shape, start, goal, delta, offset, cost, need, hcode, eps, g,
                                          parent, None, queued, lists, pos, heap, pool, table, tol)
    total = np.inf
    if status == FOUND:
        path = route(parent, delta, goal, shape, ndim)
        total = g[goal] + 0.0  # -0.0 -> 0.0
    else:
        path = np.empty((0, ndim), np.int64)
    clear(g, parent, pos, queued, n_queued)
    return status, n_expanded, n_queued, total, path
