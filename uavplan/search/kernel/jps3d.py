"""Jump point search on 3D 26-connected voxel maps without corner cutting (compiled, numba).

The 2D search of :mod:`uavplan.search.kernel.jps` carried to voxels, with the kernel's move
rule: a move along one, two or three axes costs 1, sqrt 2 or sqrt 3 [cells] and needs every
voxel of its bounding box free (:func:`~uavplan.search.kernel.grid.grid_astar` at 26 neighbours
and the MovingAI 3D benchmarks). It returns the same least cost as
``grid_astar(blocked, s, t, 26)``, usually by another route of that cost: an A* over *jump
points* only, ordered by ``f``, then by smaller ``h``, with the same octile estimate.

The pruning. A route's moves can be taken in any order at the same cost, and where the boxes
are free a least-cost route can take its three-axis moves first, then its two-axis ones, then
its straight ones, each a *part* of the one before (its non-zero axes among the earlier
move's, with the same signs). From a voxel reached by move ``m`` the search goes on only by
the parts of ``m`` (7 after a three-axis move, 3 after a two-axis one, 1 after a straight one),
and turns elsewhere only where a move *opens*: a move ``t`` across ``m`` (on the axes ``m``
leaves at 0) allowed at the voxel but not at every voxel of the box behind it (the previous
voxel and, after a two-axis move, the previous voxel plus each of the move's two straight parts:
the box's two other corners), so that no earlier turn could have made it at the same cost.
There ``t`` and ``t`` plus each part of ``m`` are tried too. Any other move from the voxel ends
where a route that turned one voxel earlier arrives at least as cheaply (through the box
behind, which is free). Nothing opens across a three-axis move.

What is jumped. A straight move scans on voxel by voxel and stops at the first voxel where a
move across it opens (the 3 x 3 ring around the line is read as one byte and looked up in
:data:`_ACROSS`), at the goal, or after :data:`MAX_SCAN` voxels; that voxel is the next jump
point. A diagonal move goes one voxel, and every voxel it reaches is a jump point (the search
of Sturtevant and Rabin 2016, *Canonical orderings on grids*, IJCAI, in 3D). Stopping more often
only adds jump points, so it never changes the cost. Why not more: scanning diagonals too, as 2D
jump point search does, sweeps whole volumes from every jump point in open space (on one long
Warframe A1 route, where A* takes 4–5 s, a first version took 86 s), and so do long straight
scans (up to 255 voxels: 17 s; tabled, 3.0 s; docs/planning.md).
A prepared grid (``VoxelJumpPointGrid(..., jump_table=True)``, the default) does every straight
scan once, from every free voxel in each of the 6 directions, into a table of one byte each
(:func:`_straight_jumps`; Harabor and Grastien 2012's JPS+): a straight jump then costs one read
and a check for the goal on its line, and is bounded at :data:`MAX_TABLED_JUMP` voxels instead.
:func:`voxel_jps`, for one route, scans. At a jump point the 26 neighbours are read once as a bit
mask, and tables (:func:`_move_tables`) give the moves to try.

Ties. A cost is kept exactly, as its moves by kind, and (without landmarks) ``f`` is the sum of
those counts and the octile distance's, made into a float by one formula (:func:`_value`): equal
costs give
equal floats, so the open list's tie rule (smaller ``h`` first: the deepest) works on the wide
plateaus of equal ``f`` that 26 neighbours make in open space. Summed step by step in floats,
equal costs differ in the last bits, and the search spreads over the plateau (2.4 times the
jump points on an open room, in the tests).

That these routes are found is what the tests check: every cost against Dijkstra on random
maps of every density, every route move by move, and the MovingAI optima. (A jump point
reached at the same cost from two parents keeps the first, as in 2D, and with it the first one's
moves; no case is known where this loses the least cost, but it is not proved here.)

Costs are counted exactly as ``a`` straight, ``b`` two-axis and ``c`` three-axis moves,
``a + b sqrt 2 + c sqrt 3`` [cells].

Why hand-written: the pruning and the scans are the algorithm taught here; no library in the
stack does jump point search on voxels with this corner rule.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.kernel._bits import trailing_zeros
from uavplan.search.kernel._jit import inline, jit
from uavplan.search.kernel._loop import START, descending, grow, landmark_bound, sift_down, sift_up, split
from uavplan.search.kernel.grid import _cell, _lazy_zeros, _result
from uavplan.search.kernel.jps import no_route, own_map
from uavplan.search.kernel.landmarks import choose_landmarks, search_from_goal
from uavplan.search.result import SearchResult
from uavplan.world.grid_graph import GridGraph, occupancy

_SQRT2 = math.sqrt(2.0)
_SQRT3 = math.sqrt(3.0)
# the 26 moves (dx, dy, dz): the start is expanded along all of them
_MOVES = np.array([m for m in np.ndindex(3, 3, 3) if m != (1, 1, 1)], np.int64) - 1
# the ring around a straight line: position k = (i, j) on the line's two other axes (see _ring)
_RING = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)], np.int64)


def _across_table() -> np.ndarray:
    """For each ring byte (bit k set = ring voxel k free), the moves across the line that it
    allows, as a byte in the same positions: a one-axis move needs its own voxel free, a
    two-axis move its voxel and the two beside it."""
    where = {tuple(v): k for k, v in enumerate(_RING.tolist())}
    table = np.zeros(256, np.uint8)
    for ring in range(256):
        out = 0
        for k, (i, j) in enumerate(_RING.tolist()):
            need = [(i, j)] + ([(i, 0), (0, j)] if i != 0 and j != 0 else [])
            if all(ring >> where[v] & 1 for v in need):
                out |= 1 << k
        table[ring] = out
    return table


#: ring byte -> the moves across a straight line that it allows (bit positions as in _RING)
_ACROSS = _across_table()
#: the longest straight scan [voxels]: its end is then a jump point (see the module docstring)
MAX_SCAN = 8


@jit
def _ring(pad, q, u, v):
    """The 8 voxels around ``q`` across a straight line (strides ``u``, ``v`` of its two other
    axes) as a byte: bit k set where voxel ``q + i u + j v`` (``(i, j) = _RING[k]``) is free."""
    out = 0
    k = 0
    for i in range(-1, 2):
        for j in range(-1, 2):
            if i == 0 and j == 0:
                continue
            if pad[q + i * u + j * v] == 0:
                out |= 1 << k
            k += 1
    return out


@inline
def _scan_straight(pad, q, o, u, v, goal, across):
    """From ``q`` along stride ``o`` (across strides ``u``, ``v``): the steps to the first jump
    point (the goal, or a voxel where a move across the line opens), or -1 at a blocked voxel."""
    before = across[_ring(pad, q, u, v)]
    k = 0
    while True:
        q += o
        if pad[q] != 0:
            return -1
        k += 1
        if q == goal:
            return k
        now = across[_ring(pad, q, u, v)]
        if now & ~before or k == MAX_SCAN:
            return k
        before = now


#: the longest jump a prepared grid's table holds [voxels] (int8): a longer free line gets a jump
#: point every this many voxels (an extra jump point, as MAX_SCAN makes, never changes the cost)
MAX_TABLED_JUMP = 127


@jit
def _straight_jumps(pad, delta, across_u, across_v, across, straight):
    """For every free voxel and each straight move (columns: the moves ``straight``, in pairs of
    opposite signs): the scan of :func:`_scan_straight` done once, without a goal: ``d > 0`` the
    next jump point is ``d`` voxels on (at most :data:`MAX_TABLED_JUMP`), ``d <= 0`` a blocked
    voxel comes after ``-d`` free ones. (Harabor and Grastien 2012's JPS+ preprocessing.)"""
    n = pad.size
    out = np.zeros((n, straight.size), np.int8)
    ring = np.zeros(n, np.uint8)  # the moves across the line that each voxel allows
    for c in range(straight.size):
        m = straight[c]
        o, u, v = delta[m], across_u[m], across_v[m]
        if c % 2 == 0:  # a new axis: its rings
            for q in range(n):
                if pad[q] == 0:
                    ring[q] = across[_ring(pad, q, u, v)]
        for i in range(n):
            q = n - 1 - i if o > 0 else i  # the voxel ahead is done first
            if pad[q] != 0:
                continue
            w = q + o
            if pad[w] != 0:
                continue  # 0: blocked right ahead
            if ring[w] & ~ring[q]:
                d = 1
            else:
                ahead = np.int64(out[w, c])
                d = ahead + 1 if ahead > 0 else ahead - 1
                if d > MAX_TABLED_JUMP or d < -MAX_TABLED_JUMP:
                    d = MAX_TABLED_JUMP
            out[q, c] = d
    return out


@jit
def _tabled_jump(jumps, node, m, x, y, z, gx, gy, gz):
    """The straight move ``m`` from voxel ``node = (x, y, z)`` by the table: steps to the next
    jump point (the goal if it comes first), or -1 if a blocked voxel comes first."""
    d = np.int64(jumps[node, _COLUMN[m]])
    mx, my, mz = _MOVES[m, 0], _MOVES[m, 1], _MOVES[m, 2]
    k = 0  # the goal's distance ahead on this line (0: not on it)
    if mx != 0 and gy == y and gz == z:
        k = (gx - x) * mx
    elif my != 0 and gx == x and gz == z:
        k = (gy - y) * my
    elif mz != 0 and gx == x and gy == y:
        k = (gz - z) * mz
    if d > 0:
        return k if 0 < k <= d else d
    return k if 0 < k <= -d else -1


def _move_tables() -> tuple[np.ndarray, ...]:
    """Per move ``m`` of :data:`_MOVES` (bit ``m`` of a mask): the moves whose end voxels its
    bounding box is made of (``need``), its parts (``natural``; row 26, the start: every move),
    and the moves that may open across it, as rows ``(t, r, f)`` of ``forced``: move ``t`` opens
    at a voxel when the voxels ``need[t]`` around it are free but not all of ``r`` (the same
    move's voxels from each voxel of the box behind), and then the moves ``f`` are tried too."""
    moves = [tuple(v) for v in _MOVES.tolist()]
    index = {v: k for k, v in enumerate(moves)}

    def mask(vectors) -> int:
        return sum(1 << index[v] for v in set(vectors))

    def box(m):  # the non-zero corners of m's bounding box: m's parts, m itself included
        return [m, *GridGraph._box(m)]

    def add(*vs):
        return tuple(int(sum(c)) for c in zip(*vs))

    need = np.array([mask(box(m)) for m in moves], np.int64)
    natural = np.append(need, (1 << 26) - 1)  # a move's parts are its box's corners; row 26: the start
    forced = np.zeros((26, 8, 3), np.int64)
    n_forced = np.zeros(26, np.int64)
    for k, m in enumerate(moves):
        if all(m):
            continue  # nothing is across a three-axis move
        parts = box(m)
        behind = [add(tuple(-c for c in m), e) for e in [(0, 0, 0), *GridGraph._box(m)]]
        for t in moves:
            if any(t[a] != 0 for a in range(3) if m[a] != 0):
                continue  # not across m
            r = [add(b, e) for b in behind for e in box(t)]
            f = [t] + [add(t, p) for p in parts]
            forced[k, n_forced[k]] = (need[index[t]], mask(r), mask(f))
            n_forced[k] += 1
    kind = np.array([sum(c != 0 for c in m) for m in moves], np.int64)
    return need, natural, forced, n_forced, kind


_NEED, _NATURAL, _FORCED, _N_FORCED, _KIND = _move_tables()
#: the straight moves, opposite signs side by side (columns of the jump table), and each move's column
_STRAIGHT = np.array(sorted(np.flatnonzero(_KIND == 1), key=lambda m: (np.flatnonzero(_MOVES[m])[0], _MOVES[m].sum())),
                     np.int64)
_COLUMN = np.full(26, -1, np.int64)
_COLUMN[_STRAIGHT] = np.arange(6)


#: a cost is kept exactly as its moves by kind, 21 bits each, in one int64:
#: ``straight | face << 21 | space << 42``
_FIELD = 21
_MASK = (1 << _FIELD) - 1
#: the most moves of one kind a search counts (beyond it, the route is refused: a voxel is
#: expanded only with counts up to this, and a jump adds at most MAX_TABLED_JUMP to one, so none
#: can overflow its 21 bits)
MAX_MOVES = _MASK - MAX_TABLED_JUMP
_UNIT = np.array([1 << (_FIELD * (k - 1)) for k in _KIND], np.int64)
EXHAUSTED, FOUND, TOO_LONG = 0, 1, 2


@jit
def _value(a, b, c):
    """``a + b sqrt 2 + c sqrt 3`` [cells], always by this one formula: 1, sqrt 2 and sqrt 3
    are independent over the rationals, so two costs are equal exactly when their counts are,
    and then their floats are too (ties stay ties, whatever the order of the moves)."""
    return a + _SQRT2 * b + _SQRT3 * c


@jit
def _unpack(packed):
    """The move counts ``(straight, face, space)`` of a packed cost (see :data:`_FIELD`)."""
    return packed & _MASK, (packed >> _FIELD) & _MASK, packed >> (2 * _FIELD)


@jit
def _octile(x, y, z, gx, gy, gz):
    """The octile distance to the goal as moves by kind ``(straight, face, space)``: with the
    axis distances sorted, ``d0 - d1`` straight, ``d1 - d2`` face and ``d2`` space diagonals."""
    d0, d1, d2 = descending(abs(x - gx), abs(y - gy), abs(z - gz))
    return d0 - d1, d1 - d2, d2


@jit
def _f_h(table, tol, cell, goal, a, b, c, x, y, z, gx, gy, gz):
    """``(f, h)`` at ``cell = (x, y, z)`` reached at the cost of ``(a, b, c)`` moves: exact
    counts for the octile estimate; raised by the landmarks (a float) when given."""
    ha, hb, hc = _octile(x, y, z, gx, gy, gz)
    h = _value(ha, hb, hc)
    if table is not None:
        lm = landmark_bound(table, cell, goal, tol)
        if lm > h:
            return _value(a, b, c) + lm, lm
    return _value(a + ha, b + hb, c + hc), h


@jit
def _search(pad, sx, sy, start, goal, delta, across_u, across_v, g, move, length, pos, queued, heap, table, tol,
            across, most, jumps):
    """A* over jump points on the padded map ``pad`` (flat, strides ``sx``, ``sy``, 1), with the
    kernel's indexed 4-ary heap (rows ``[f, h, seq, voxel]``: by ``f``, then smaller ``h``, then
    first queued) and decrease-key. Fills ``g`` (the cost as packed move counts, see
    :data:`_FIELD`), ``move`` (the move that reached a voxel, plus 1; START at the start; 0: not
    reached) and ``length`` (its steps), ``queued`` (every voxel written, for clearing);
    ``table``/``tol`` the landmarks (None: the octile estimate only); ``jumps`` the straight
    jumps tabled (:func:`_straight_jumps`; None: scanned). A cost must drop by more than 1e-9 to
    replace a known one. A voxel reached by more than ``most`` moves of one kind
    stops the search (TOO_LONG) before its counts could overflow.
    Returns ``status, n_expanded, n_queued, heap`` (the heap may have been grown)."""
    inv_x = 1.0 / sx
    inv_y = 1.0 / sy
    gx, rest = split(goal, sx, inv_x)
    gy, gz = split(rest, sy, inv_y)
    x, rest = split(start, sx, inv_x)
    y, z = split(rest, sy, inv_y)
    g[start] = 0
    move[start] = START
    queued[0] = start
    n_queued = 1
    f0, h0 = _f_h(table, tol, start, goal, 0, 0, 0, x, y, z, gx, gy, gz)
    sift_up(heap, pos, 0, f0, h0, 0.0, start)
    size = 1
    seq = 1.0
    n_expanded = 0
    while size > 0:
        if size + 26 > heap.shape[0]:  # room for an expansion's pushes, made outside the hot loop
            heap = grow(heap)
        room = heap.shape[0] - 26
        while size > 0 and size <= room:
            node = np.int64(heap[0, 3])
            pos[node] = 0
            last = size - 1
            if last > 0:
                sift_down(heap, pos, 0, last, heap[last, 0], heap[last, 1], heap[last, 2], heap[last, 3])
            size -= 1
            n_expanded += 1
            if node == goal:
                return FOUND, n_expanded, n_queued, heap
            packed = g[node]
            ga, gb, gc = _unpack(packed)
            if ga > most or gb > most or gc > most:
                return TOO_LONG, n_expanded, n_queued, heap
            free = 0
            for m in range(26):
                if pad[node + delta[m]] == 0:
                    free |= 1 << m
            code = move[node]
            if code == START:
                want = _NATURAL[26]
            else:
                m0 = code - 1
                want = _NATURAL[m0]
                for k in range(_N_FORCED[m0]):
                    t = _FORCED[m0, k, 0]
                    r = _FORCED[m0, k, 1]
                    if free & t == t and free & r != r:
                        want |= _FORCED[m0, k, 2]
            x, rest = split(node, sx, inv_x)
            y, z = split(rest, sy, inv_y)
            while want != 0:
                m = np.int64(trailing_zeros(np.uint64(want)))
                want &= want - 1
                if free & _NEED[m] != _NEED[m]:
                    continue  # not allowed
                steps = 1
                kind = _KIND[m]
                if kind == 1:
                    if jumps is None:
                        steps = _scan_straight(pad, node, delta[m], across_u[m], across_v[m], goal, across)
                    else:
                        steps = _tabled_jump(jumps, node, m, x, y, z, gx, gy, gz)
                    if steps < 0:
                        continue
                j = node + steps * delta[m]
                na, nb, nc = ga + (steps if kind == 1 else 0), gb + (steps if kind == 2 else 0), gc + (
                    steps if kind == 3 else 0)
                if move[j] != 0:
                    oa, ob, oc = _unpack(g[j])
                    if not _value(na, nb, nc) < _value(oa, ob, oc) - 1e-9:
                        continue
                else:
                    queued[n_queued] = j
                    n_queued += 1
                g[j] = packed + steps * _UNIT[m]
                move[j] = m + 1
                length[j] = steps
                fj, hj = _f_h(table, tol, j, goal, na, nb, nc, x + steps * _MOVES[m, 0], y + steps * _MOVES[m, 1],
                              z + steps * _MOVES[m, 2], gx, gy, gz)
                if pos[j] > 0:  # update its entry
                    i = pos[j] - 1
                    if sift_up(heap, pos, i, fj, hj, seq, j) == i:
                        sift_down(heap, pos, i, size, fj, hj, seq, j)
                else:
                    sift_up(heap, pos, size, fj, hj, seq, j)
                    size += 1
                seq += 1.0
    return EXHAUSTED, n_expanded, n_queued, heap


@jit
def _route(move, length, delta, sx, sy, start, goal):
    """The voxels ``(x, y, z)`` of the map from ``start`` to ``goal`` (padded flat indices),
    each jump filled in voxel by voxel, and the route's moves by kind ``(straight, two-axis,
    three-axis)``."""
    n = 1
    node = goal
    while node != start:
        m = move[node] - 1
        n += length[node]
        node -= length[node] * delta[m]
    out = np.empty((n, 3), np.int64)
    kinds = np.zeros(3, np.int64)
    node = goal
    k = n - 1
    _put_voxel(out, k, node, sx, sy)
    while node != start:
        m = move[node] - 1
        kinds[_KIND[m] - 1] += length[node]
        for _ in range(length[node]):
            node -= delta[m]
            k -= 1
            _put_voxel(out, k, node, sx, sy)
    return out, kinds


@jit
def _put_voxel(out, k, node, sx, sy):
    """Row ``k`` of ``out``: the map voxel ``(x, y, z)`` of the padded flat index ``node``."""
    x, rest = divmod(node, sx)
    y, z = divmod(rest, sy)
    out[k, 0], out[k, 1], out[k, 2] = x - 1, y - 1, z - 1


@jit
def _clear(g, move, length, pos, queued, n_queued):
    for i in range(n_queued):
        c = queued[i]
        g[c] = 0
        move[c] = 0
        length[c] = 0
        pos[c] = 0


def padded(blocked: np.ndarray) -> np.ndarray:
    """``blocked`` (3D, bool) with a blocked voxel added on every side: every move from a voxel
    of the map then stays inside the array."""
    return np.pad(blocked, 1, constant_values=True)


class _State:
    """A search's arrays (lazily zeroed: the OS provides a page when it is first written); only
    the voxels a search wrote are reset after it, so that the next route can use them."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.g = _lazy_zeros(n, np.int64)
        self.move = _lazy_zeros(n, np.uint8)
        self.length = _lazy_zeros(n, np.uint8)
        self.pos = _lazy_zeros(n, np.int32)
        self.queued = np.empty(n, np.int64)
        self.heap = np.empty((1024, 4), np.float64)


#: a grid of up to this many voxels (padded) keeps its search arrays between routes, per thread
#: (22 bytes a voxel, so at most 352 MiB per grid and thread, of which only the pages a search
#: wrote are resident); a larger one gets fresh arrays every route
REUSE_CELLS = 1 << 24
#: the largest map (padded) [voxels]: a heap row's place is kept as an int32
MAX_VOXELS = 2**31 - 1


class VoxelJumpPointGrid:
    """A 3D occupancy map prepared for 26-connected jump point search: padded by a blocked
    voxel on every side, made once, so that many routes on one map pay for it once. A grid of up
    to :data:`REUSE_CELLS` voxels (padded) also keeps its search arrays between routes, in each
    thread that routes on it (22 bytes a voxel, freed with the grid).

    With ``jump_table`` (the default) every straight scan is done once, here, into a table of
    6 bytes a voxel (:func:`_straight_jumps`), and a route's straight jumps are read from it;
    without, they are scanned, bounded at :data:`MAX_SCAN` voxels, as :func:`voxel_jps` does.

    The map is copied: changing the array afterwards does not change this grid. With
    ``landmarks=k`` (0 to 32) the estimate is raised by ``k`` landmarks' tabled distances, as
    in :class:`~uavplan.search.kernel.jps.JumpPointGrid` (``8 k`` bytes a voxel, ``k + 1``
    Dijkstra searches of the whole map, once).

    Examples
    --------
    >>> import numpy as np
    >>> grid = VoxelJumpPointGrid(np.zeros((4, 5, 3), bool))
    >>> r = grid.route((0, 0, 0), (3, 4, 2))
    >>> r.extra["space_diagonal"], r.extra["face_diagonal"], r.extra["straight"]
    (2, 1, 1)
    """

    def __init__(self, blocked: np.ndarray, landmarks: int = 0, jump_table: bool = True) -> None:
        blocked = occupancy(blocked)
        voxels = math.prod(n + 2 for n in blocked.shape)
        if blocked.ndim == 3 and voxels > MAX_VOXELS:
            raise InvalidInputError(f"the map of {blocked.size:,} voxels is too large for voxel jump point search "
                                    f"(at most {MAX_VOXELS:,} with a voxel of padding on every side)")
        try:
            self.blocked = own_map(blocked, 3, "voxel jump point search")
            box = padded(self.blocked)
        except MemoryError:
            raise InvalidInputError(f"the map of {blocked.size:,} voxels does not fit in memory twice (its copy "
                                    "and the padded one)") from None
        _, ny, nz = box.shape
        sx, sy = ny * nz, nz
        self._strides = (sx, sy)
        self._delta = _MOVES @ np.array([sx, sy, 1], np.int64)
        # per straight move: the strides of its two other axes (for reading the ring around it)
        self._across_u = np.where(_MOVES[:, 0] != 0, sy, sx) * (_KIND == 1)
        self._across_v = np.where(_MOVES[:, 2] != 0, sy, 1) * (_KIND == 1)
        # the table covers the padded map (its cells' flat indices are the search's)
        cells, self._table, self._tol = choose_landmarks(box, landmarks, 26)
        #: the landmark voxels ``(x, y, z)`` (empty without landmarks)
        self.landmarks = [tuple(v - 1 for v in cell) for cell in cells]
        self._pad = box.view(np.uint8).reshape(-1)
        self._kept = threading.local()  # (per thread: the search arrays kept between routes)
        self._jumps = None
        if jump_table:
            try:
                self._jumps = _straight_jumps(self._pad, self._delta, self._across_u, self._across_v, _ACROSS,
                                              _STRAIGHT)
            except MemoryError:
                raise InvalidInputError(f"the jump table of {blocked.size:,} voxels (7 bytes a voxel) does not fit in "
                                        "memory; pass jump_table=False") from None

    def __getstate__(self) -> dict:
        """For pickling and copying: everything but the kept search arrays (made again on use)."""
        state = self.__dict__.copy()
        del state["_kept"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._kept = threading.local()

    def route(self, start: Sequence[int], goal: Sequence[int]) -> SearchResult:
        """A least-cost 26-connected route from ``start`` to ``goal`` (voxels ``(x, y, z)``);
        see :func:`voxel_jps`."""
        blocked = self.blocked
        start = _cell(blocked, start, "start")
        goal = _cell(blocked, goal, "goal")
        sx, sy = self._strides
        n = self._pad.size
        state = getattr(self._kept, "state", None)
        self._kept.state = None  # taken: a call that fails half-way leaves no half-cleared arrays behind
        if state is None:
            try:
                state = _State(n)
            except (MemoryError, OSError):  # (the lazily zeroed arrays are memory maps)
                raise InvalidInputError(f"the search arrays for {n:,} voxels ({22 * n / 2**30:.1f} GiB) do not fit "
                                        "in memory") from None
        s = (start[0] + 1) * sx + (start[1] + 1) * sy + start[2] + 1
        t = (goal[0] + 1) * sx + (goal[1] + 1) * sy + goal[2] + 1
        backwards = search_from_goal(self._table, s, t)
        if backwards:  # (the route is reversed below)
            s, t = t, s
        status, n_expanded, n_queued, state.heap = _search(
            self._pad, sx, sy, s, t, self._delta, self._across_u, self._across_v, state.g, state.move, state.length,
            state.pos, state.queued, state.heap, self._table, self._tol, _ACROSS,
            min(MAX_MOVES, _MASK - MAX_TABLED_JUMP), self._jumps)
        found = status == FOUND
        if found:
            path, kinds = _route(state.move, state.length, self._delta, sx, sy, s, t)
        _clear(state.g, state.move, state.length, state.pos, state.queued, n_queued)
        if n <= REUSE_CELLS:
            self._kept.state = state
        extra = {"n_expanded": int(n_expanded), "n_queued": int(n_queued), "landmarks": len(self.landmarks),
                 "from_goal": backwards}
        if status == TOO_LONG:
            raise InvalidInputError(
                f"{start!r} -> {goal!r}: the search reached routes of more than {MAX_MOVES:,} moves of one kind, "
                "beyond what voxel_jps counts; use grid_astar")
        if not found:
            return no_route("voxel_jps", start, goal, extra)
        a, b, c = (int(v) for v in kinds)
        extra.update(straight=a, face_diagonal=b, space_diagonal=c)
        cells = list(map(tuple, path.tolist()))
        return _result(path=cells[::-1] if backwards else cells, cost=a + _SQRT2 * b + _SQRT3 * c, found=True,
                       expanded=[], queued=[], distance=None, algorithm="voxel_jps", extra=extra)


def voxel_jps(blocked: np.ndarray, start: Sequence[int], goal: Sequence[int]) -> SearchResult:
    """A least-cost 26-connected route on a 3D occupancy array by jump point search.

    Moves of one, two and three axes cost 1, sqrt 2 and sqrt 3 and may not cut corners (every
    voxel of a move's bounding box must be free), as in ``grid_astar(blocked, start, goal, 26)``,
    whose cost it returns (see the module docstring for why); the route may be another one of
    the same cost. It scans straight lines; for many routes on one map, make a
    :class:`VoxelJumpPointGrid` once, which tables them.

    Parameters
    ----------
    blocked : numpy.ndarray of bool, shape (nx, ny, nz)
        True where a voxel is occupied.
    start, goal : tuple of int
        Voxels ``(x, y, z)``.

    Returns
    -------
    SearchResult
        ``algorithm="voxel_jps"``; ``path`` is every voxel of the route; ``cost`` in cells,
        counted exactly from ``extra``'s ``straight``, ``face_diagonal`` and ``space_diagonal``
        move counts; ``extra`` also holds ``n_expanded`` and ``n_queued`` (jump points). No
        trace.

    Raises
    ------
    CellError
        ``start`` or ``goal`` is outside the array, blocked or not a voxel index.
    InvalidInputError
        ``blocked`` is not a 3D array of booleans or real numbers, or has more than :data:`MAX_VOXELS`
        voxels with its padding, or does not fit in memory; the search reached routes of more than
        :data:`MAX_MOVES` moves of one kind.
    """
    return VoxelJumpPointGrid(blocked, jump_table=False).route(start, goal)
