"""Jump point search on 2D 8-connected grids without corner cutting (compiled, numba).

Harabor and Grastien (2011), *Online graph pruning for pathfinding on grid maps*, AAAI, in
the variant that forbids cutting corners (a diagonal step needs both cells beside it free, the
rule of :func:`~uavplan.search.kernel.grid.grid_astar` and of the MovingAI benchmarks), with
the rows and columns scanned 64 cells at a time as bits (Harabor and Grastien 2014, *Improving
jump point search*, ICAPS). It returns a least-cost route, the same cost as
``grid_astar(blocked, s, t, 8)``, but usually not the same route and never the same
exploration: an A* over *jump points* only (ordered by ``f``, then by smaller ``h``).

Why it is exact. Among the least-cost routes between two cells there is always one that goes
diagonally before it goes straight wherever both orders cost the same. JPS follows only such
routes: from a cell reached diagonally it goes on diagonally or along the diagonal's two
straight parts; from a cell reached straight it goes on straight, and turns (sideways, or
diagonally forward to that side) only towards a *forced* side: a free side cell whose cell
behind is blocked, so that no diagonal from the previous cell could have reached it. A scan
stops, and queues a *jump point*, only where such a route may turn: the goal; a cell reached
straight that has a forced side; a cell reached diagonally from which one of its two straight
scans finds a jump point. A route through any other cell of a scan and then sideways is never
shorter than one that turned earlier, so passing those cells over loses no least cost. (A jump
point reached at the same cost from two parents keeps the first, and with it the first one's
directions; that a canonical least-cost route runs through the kept parent is what the tests
check, not something proved here.) The tests check every cost against networkx's Dijkstra on
random maps (also across the 64-bit word boundaries of the bit rows) and against the MovingAI
optimum.

Costs are counted exactly as ``a`` straight and ``b`` diagonal steps, ``a + b sqrt 2`` [cells].

Why hand-written: scanning cells between jump points is the algorithm taught here; no
library in the stack does JPS with this corner rule on an array.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.kernel._bits import leading_zeros, trailing_zeros
from uavplan.search.kernel._jit import inline, jit
from uavplan.search.kernel._loop import landmark_bound
from uavplan.search.kernel.grid import _cell, _result
from uavplan.search.kernel.landmarks import choose_landmarks, search_from_goal
from uavplan.search.result import UNREACHABLE, SearchResult
from uavplan.world.grid_graph import occupancy

_SQRT2 = math.sqrt(2.0)
_C2 = math.sqrt(2.0) - 1.0
# the eight directions (dr, dc): the start is expanded in all of them
_DIRECTIONS = np.array([(-1, 0), (0, 1), (1, 0), (0, -1), (-1, 1), (1, 1), (1, -1), (-1, -1)], np.int64)


@jit
def _free(blocked, rows, cols, r, c):
    """Whether cell ``(r, c)`` is inside the map and free."""
    return 0 <= r < rows and 0 <= c < cols and blocked[r * cols + c] == 0


@jit
def _octile(r, c, gr, gc):
    dr = abs(r - gr)
    dc = abs(c - gc)
    if dr < dc:
        dr, dc = dc, dr
    return dr + _C2 * dc


@jit
def _estimate(table, tol, cell, goal, r, c, gr, gc):
    """The search's heuristic at ``cell = (r, c)``: octile, raised by the landmarks when given."""
    h = _octile(r, c, gr, gc)
    if table is not None:
        lm = landmark_bound(table, cell, goal, tol)
        if lm > h:
            return lm
    return h


@jit
def _forced_straight(blocked, rows, cols, r, c, dr, dc):
    """At ``(r, c)``, moved to by the straight step ``(dr, dc)``: is a cell beside it free while
    the cell behind that one is blocked (so it can only be reached through ``(r, c)``)?"""
    if dr == 0:
        return ((_free(blocked, rows, cols, r - 1, c) and not _free(blocked, rows, cols, r - 1, c - dc))
                or (_free(blocked, rows, cols, r + 1, c) and not _free(blocked, rows, cols, r + 1, c - dc)))
    return ((_free(blocked, rows, cols, r, c - 1) and not _free(blocked, rows, cols, r - dr, c - 1))
            or (_free(blocked, rows, cols, r, c + 1) and not _free(blocked, rows, cols, r - dr, c + 1)))


@jit
def _step_allowed(blocked, rows, cols, r, c, dr, dc):
    """Whether the step ``(dr, dc)`` from ``(r, c)`` is allowed (a diagonal needs both side cells)."""
    if not _free(blocked, rows, cols, r + dr, c + dc):
        return False
    if dr != 0 and dc != 0:
        return _free(blocked, rows, cols, r + dr, c) and _free(blocked, rows, cols, r, c + dc)
    return True


_ONE = np.uint64(1)
_TOP = np.uint64(63)


@inline
def _scan(bits, line, pos, d, goal_line, goal_pos):
    """Scan along ``line`` from ``pos`` in direction ``d`` (+1 or -1), 64 cells a word: the
    number of steps to the first jump point (the goal, or a free cell with a free cell beside it
    whose cell behind is blocked), or -1 if a blocked cell comes first.

    ``bits[line + 1]`` are the line's free cells as bits (bit ``p`` = cell ``p - 1``; the
    padding bits before and after the line and the padding lines are 0: blocked); lines
    ``line`` and ``line + 2`` are its two sides.
    """
    a = line + 1  # (rows of bits are indexed in place: a row view would cost two reference counts)
    n_words = bits.shape[1]
    p0 = pos + 1
    w = p0 >> 6
    first = True
    while True:
        me = bits[a, w]
        up = bits[a - 1, w]
        dn = bits[a + 1, w]
        if d > 0:  # the cell behind a side cell is the one before it on its line
            up_behind = up << _ONE
            dn_behind = dn << _ONE
            if w > 0:
                up_behind |= bits[a - 1, w - 1] >> _TOP
                dn_behind |= bits[a + 1, w - 1] >> _TOP
        else:
            up_behind = up >> _ONE
            dn_behind = dn >> _ONE
            if w + 1 < n_words:
                up_behind |= bits[a - 1, w + 1] << _TOP
                dn_behind |= bits[a + 1, w + 1] << _TOP
        stop = ~me | (up & ~up_behind) | (dn & ~dn_behind)
        if first:  # only the cells beyond pos
            shift = np.uint64(p0 & 63)
            if d > 0:
                stop &= ~((_ONE << shift) | ((_ONE << shift) - _ONE))
            else:
                stop &= (_ONE << shift) - _ONE
            first = False
        if stop != 0:
            if d > 0:
                p = w * 64 + np.int64(trailing_zeros(stop))
            else:
                p = w * 64 + 63 - np.int64(leading_zeros(stop))
            x = p - 1
            k = (x - pos) * d
            kg = (goal_pos - pos) * d if goal_line == line else -1
            if (me >> np.uint64(p & 63)) & _ONE == 0:  # a blocked cell: the goal only if before it
                return kg if 0 < kg < k else -1
            return kg if 0 < kg <= k else k
        w += d


@inline
def _jump_straight(rowbits, colbits, r, c, dr, dc, gr, gc):
    """Scan from ``(r, c)`` in the straight direction ``(dr, dc)``: the number of steps to the
    first jump point (the goal or a forced cell), or -1 if the scan hits a wall first."""
    if dr == 0:
        return _scan(rowbits, r, c, dc, gr, gc)
    return _scan(colbits, c, r, dr, gc, gr)


@inline
def _jump(blocked, rows, cols, rowbits, colbits, r, c, dr, dc, gr, gc):
    """Scan from ``(r, c)`` in direction ``(dr, dc)``: steps to the first jump point, or -1."""
    if dr == 0 or dc == 0:
        return _jump_straight(rowbits, colbits, r, c, dr, dc, gr, gc)
    k = 0
    while _step_allowed(blocked, rows, cols, r, c, dr, dc):
        r += dr
        c += dc
        k += 1
        if r == gr and c == gc:
            return k
        if (_jump_straight(rowbits, colbits, r, c, dr, 0, gr, gc) >= 0
                or _jump_straight(rowbits, colbits, r, c, 0, dc, gr, gc) >= 0):
            return k
    return -1


@jit
def _sign(v):
    if v > 0:
        return 1
    return -1 if v < 0 else 0


@jit
def _put(heap, i, f, h, cell):
    """Write the heap row ``[f, h, cell]`` at ``i``."""
    heap[i, 0] = f
    heap[i, 1] = h
    heap[i, 2] = cell


@inline
def _heap_push(heap, n, f, h, cell):
    """Binary min-heap of rows ``[f, h, cell]`` ordered by ``f``, then ``h`` (nearer the goal
    first: among routes of equal estimate the search goes on with the deepest); add a row (the
    caller made room)."""
    i = n
    while i > 0:
        up = (i - 1) >> 1
        if heap[up, 0] < f or (heap[up, 0] == f and heap[up, 1] <= h):
            break
        _put(heap, i, heap[up, 0], heap[up, 1], heap[up, 2])
        i = up
    _put(heap, i, f, h, cell)


@inline
def _heap_pop(heap, n):
    """Remove the first row of a heap of ``n`` rows; returns its cell."""
    cell = np.int64(heap[0, 2])
    n -= 1
    f = heap[n, 0]
    h = heap[n, 1]
    last = heap[n, 2]
    i = 0
    while True:
        ch = 2 * i + 1
        if ch >= n:
            break
        if ch + 1 < n and (heap[ch + 1, 0] < heap[ch, 0]
                           or (heap[ch + 1, 0] == heap[ch, 0] and heap[ch + 1, 1] < heap[ch, 1])):
            ch += 1
        if heap[ch, 0] > f or (heap[ch, 0] == f and heap[ch, 1] >= h):
            break
        _put(heap, i, heap[ch, 0], heap[ch, 1], heap[ch, 2])
        i = ch
    _put(heap, i, f, h, last)
    return cell


@jit
def _search(blocked, rows, cols, rowbits, colbits, start, goal, straight, diagonal, parent, touched, heap, table,
            tol):
    """A* over jump points. ``straight``/``diagonal`` (int32, -1 = not reached) count the steps
    of the best known route to a cell (a closed cell holds ``-2 - straight``), ``parent`` its
    previous jump point, ``touched`` receives every cell written (for clearing); ``table``
    (None, or the landmarks' distances: :func:`~uavplan.search.kernel._loop.landmark_bound`)
    and ``tol`` the heuristic.
    A closed cell is never opened again: both estimates are consistent (the octile distance,
    and the landmark bound up to its rounding, below ``tol``), and a cost must drop by more
    than 1e-9 to count as cheaper.
    Returns ``found, n_expanded, n_touched, heap`` (the heap may have been grown)."""
    gr, gc = goal // cols, goal % cols
    straight[start] = 0
    diagonal[start] = 0
    parent[start] = start
    touched[0] = start
    n_touched = 1
    sr, sc = start // cols, start % cols
    h0 = _estimate(table, tol, start, goal, sr, sc, gr, gc)
    _heap_push(heap, 0, h0, h0, start)
    size = 1
    n_expanded = 0
    while size > 0:
        # Room for the eight pushes of an expansion is made here, outside the hot loop, which then
        # never replaces the heap (a replaced array costs reference counting on every step).
        if size + 8 > heap.shape[0]:
            bigger = np.empty((2 * heap.shape[0], 3), np.float64)
            bigger[:size] = heap[:size]
            heap = bigger
        room = heap.shape[0] - 8
        while size > 0 and size <= room:
            node = _heap_pop(heap, size)
            size -= 1
            if straight[node] < -1:
                continue  # already closed (a stale entry)
            a = straight[node]
            b = diagonal[node]
            straight[node] = -2 - a  # closed; the count is kept as -2 - a
            n_expanded += 1
            if node == goal:
                straight[node] = a
                return True, n_expanded, n_touched, heap
            r, c = node // cols, node % cols
            p = parent[node]
            pr, pc = p // cols, p % cols
            dr0 = _sign(r - pr)
            dc0 = _sign(c - pc)
            for k in range(8):
                dr = _DIRECTIONS[k, 0]
                dc = _DIRECTIONS[k, 1]
                if node != start:  # prune: only the directions a canonical route may take from here
                    if dr0 != 0 and dc0 != 0:  # arrived diagonally: go on, or along its two parts
                        if not ((dr == dr0 and dc == dc0) or (dr == dr0 and dc == 0) or (dr == 0 and dc == dc0)):
                            continue
                    elif dr0 == 0:  # arrived horizontally: forward, or towards a forced side cell
                        if dr != 0 and not (dc in (0, dc0) and _free(blocked, rows, cols, r + dr, c)
                                            and not _free(blocked, rows, cols, r + dr, c - dc0)):
                            continue
                        if dr == 0 and dc != dc0:
                            continue
                    else:  # arrived vertically
                        if dc != 0 and not (dr in (0, dr0) and _free(blocked, rows, cols, r, c + dc)
                                            and not _free(blocked, rows, cols, r - dr0, c + dc)):
                            continue
                        if dc == 0 and dr != dr0:
                            continue
                steps = _jump(blocked, rows, cols, rowbits, colbits, r, c, dr, dc, gr, gc)
                if steps < 0:
                    continue
                jr, jc = r + steps * dr, c + steps * dc
                j = jr * cols + jc
                if straight[j] < -1:
                    continue  # closed
                na = a + (steps if dr == 0 or dc == 0 else 0)
                nb = b + (steps if dr != 0 and dc != 0 else 0)
                new_g = na + _SQRT2 * nb
                if straight[j] >= 0:
                    if not new_g < straight[j] + _SQRT2 * diagonal[j] - 1e-9:
                        continue
                else:
                    touched[n_touched] = j
                    n_touched += 1
                straight[j] = na
                diagonal[j] = nb
                parent[j] = node
                hj = _estimate(table, tol, j, goal, jr, jc, gr, gc)
                _heap_push(heap, size, new_g + hj, hj, j)
                size += 1
    return False, n_expanded, n_touched, heap


@jit
def _route(parent, cols, start, goal):
    """The cells from ``start`` to ``goal``: the jump points' segments filled in cell by cell."""
    n = 1
    node = goal
    while node != start:
        p = parent[node]
        n += max(abs(node // cols - p // cols), abs(node % cols - p % cols))
        node = p
    out = np.empty((n, 2), np.int64)
    k = n - 1
    node = goal
    out[k, 0] = node // cols
    out[k, 1] = node % cols
    while node != start:
        p = parent[node]
        r, c = node // cols, node % cols
        dr = _sign(p // cols - r)
        dc = _sign(p % cols - c)
        steps = max(abs(r - p // cols), abs(c - p % cols))
        for _ in range(steps):
            r += dr
            c += dc
            k -= 1
            out[k, 0] = r
            out[k, 1] = c
        node = p
    return out


@jit
def _clear(straight, diagonal, parent, touched, n_touched):
    for i in range(n_touched):
        c = touched[i]
        straight[c] = -1
        diagonal[c] = -1
        parent[c] = -1


def line_bits(blocked: np.ndarray) -> np.ndarray:
    """The free cells of each row of ``blocked`` as bits, padded by a blocked cell at both ends
    of a row and a blocked row above and below: ``uint64 (rows + 2, words)``, bit ``p`` of row
    ``r + 1`` = cell ``(r, p - 1)`` free."""
    rows, cols = blocked.shape
    words = (cols + 2 + 63) // 64
    padded = np.zeros((rows + 2, words * 64), bool)
    padded[1:rows + 1, 1:cols + 1] = ~blocked
    return np.ascontiguousarray(np.packbits(padded, axis=1, bitorder="little").view("<u8").astype(np.uint64))


def own_map(blocked: np.ndarray, ndim: int, what: str) -> np.ndarray:
    """A read-only copy of the occupancy map ``blocked``, which must have ``ndim`` dimensions."""
    blocked = occupancy(blocked)
    if blocked.ndim != ndim:
        raise InvalidInputError(f"{what} needs a {ndim}D map, got {blocked.ndim} dimensions")
    out = blocked.copy()
    out.flags.writeable = False
    return out


def no_route(algorithm: str, start: tuple, goal: tuple, extra: dict) -> SearchResult:
    """The result of a jump point search that exhausted its jump points (``extra`` as found)."""
    return SearchResult(
        path=[], cost=float("inf"), found=False, reason=UNREACHABLE, expanded=[], queued=[], distance=None,
        algorithm=algorithm, extra=extra,
        message=f"the goal {goal!r} cannot be reached from the start {start!r}: the search exhausted the "
        f"{extra['n_expanded']} jump points reachable from the {'goal' if extra['from_goal'] else 'start'}")


class _State:
    """Per-thread search arrays, kept between calls on maps of the same or a smaller size;
    only the cells a search wrote are reset after it."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.straight = np.full(n, -1, np.int32)
        self.diagonal = np.full(n, -1, np.int32)
        self.parent = np.full(n, -1, np.int64)
        self.touched = np.empty(n, np.int64)
        self.heap = np.empty((1024, 3), np.float64)


_kept = threading.local()
REUSE_CELLS = 1 << 20  # maps up to this many cells keep their arrays (24 bytes a cell) between calls


class JumpPointGrid:
    """A 2D occupancy map prepared for jump point search: its rows and its columns as bits
    (:func:`line_bits`), made once, so that many routes on one map pay for it once.

    The map is copied: changing the array afterwards does not change this grid.

    With ``landmarks=k`` (0 to 32), ``k`` landmarks are chosen and the least cost from each to
    every cell is tabled (:func:`~uavplan.search.kernel.landmarks.choose_landmarks`; ``8 k`` bytes
    a cell, ``k + 1`` Dijkstra searches of the whole map, once; a table over 2 GiB is refused
    before any search). The search then estimates the remaining cost by the larger of the octile
    distance and the *differential heuristic* ``max_k |d(L_k, n) - d(L_k, goal)|`` (see
    :mod:`uavplan.search.kernel.landmarks`): still a lower bound, so the cost is still the least,
    but far tighter where walls make routes detour, so far fewer jump points are expanded. With
    landmarks the search runs from the goal when the nearest landmark is nearer the start
    (``extra["from_goal"]``; the route is given from the start either way).

    Examples
    --------
    >>> import numpy as np
    >>> grid = JumpPointGrid(np.zeros((4, 6), bool))
    >>> grid.route((0, 0), (3, 5)).path
    [(0, 0), (1, 1), (2, 2), (3, 3), (3, 4), (3, 5)]
    """

    def __init__(self, blocked: np.ndarray, landmarks: int = 0) -> None:
        self.blocked = own_map(blocked, 2, "jump point search")
        #: the landmark cells ``(row, column)`` (empty without landmarks)
        self.landmarks, self._table, self._tol = choose_landmarks(self.blocked, landmarks, 8)
        self._flat = self.blocked.view(np.uint8).reshape(-1)
        self._rowbits = line_bits(self.blocked)
        self._colbits = line_bits(self.blocked.T)

    def route(self, start: Sequence[int], goal: Sequence[int]) -> SearchResult:
        """A least-cost route from ``start`` to ``goal`` (cells ``(row, column)``); see
        :func:`grid_jps`."""
        blocked = self.blocked
        start = _cell(blocked, start, "start")
        goal = _cell(blocked, goal, "goal")
        rows, cols = blocked.shape
        n = blocked.size
        state = getattr(_kept, "state", None)
        _kept.state = None  # taken: a call that fails half-way leaves no half-cleared arrays behind
        if state is None or state.n < n:
            state = _State(n)
        s, t = start[0] * cols + start[1], goal[0] * cols + goal[1]
        backwards = search_from_goal(self._table, s, t)
        if backwards:  # (see search_from_goal; the route is reversed below)
            s, t = t, s
        found, n_expanded, n_touched, state.heap = _search(self._flat, rows, cols, self._rowbits, self._colbits, s,
                                                           t, state.straight, state.diagonal, state.parent,
                                                           state.touched, state.heap, self._table, self._tol)
        path = _route(state.parent, cols, s, t) if found else None
        a, b = int(state.straight[t]), int(state.diagonal[t])
        _clear(state.straight, state.diagonal, state.parent, state.touched, n_touched)
        if n <= REUSE_CELLS:
            _kept.state = state
        extra = {"n_expanded": int(n_expanded), "n_queued": int(n_touched), "landmarks": len(self.landmarks),
                 "from_goal": backwards}
        if not found:
            return no_route("grid_jps", start, goal, extra)
        extra.update(straight=a, diagonal=b)
        cells = list(map(tuple, path.tolist()))
        return _result(path=cells[::-1] if backwards else cells, cost=a + _SQRT2 * b, found=True, expanded=[],
                       queued=[], distance=None, algorithm="grid_jps", extra=extra)


def grid_jps(blocked: np.ndarray, start: Sequence[int], goal: Sequence[int]) -> SearchResult:
    """A least-cost 8-connected route on a 2D occupancy array by jump point search.

    Diagonals cost sqrt 2 and may not cut corners (both cells beside a diagonal step must be
    free), as in ``grid_astar(blocked, start, goal, 8)``, whose cost it returns (see the module
    docstring for why); the route may be a different one of the same cost. For many routes on
    one map, make a :class:`JumpPointGrid` once and call its ``route``.

    Parameters
    ----------
    blocked : numpy.ndarray of bool, shape (rows, columns)
        True where a cell is occupied.
    start, goal : tuple of int
        Cells ``(row, column)``.

    Returns
    -------
    SearchResult
        ``algorithm="grid_jps"``; ``path`` is every cell of the route (list of int tuples);
        ``cost`` in cells (``straight + sqrt 2 * diagonal``, counted exactly); ``extra`` holds
        ``n_expanded`` (jump points expanded), ``n_queued`` (jump points queued) and the
        ``straight``/``diagonal`` step counts. No trace.

    Raises
    ------
    CellError
        ``start`` or ``goal`` is outside the array or blocked.
    InvalidInputError
        ``blocked`` is not 2D.

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
    >>> r = grid_jps(blocked, (0, 0), (9, 9))
    >>> round(r.cost, 6), r.path[0], r.path[-1]
    (15.071068, (0, 0), (9, 9))
    """
    return JumpPointGrid(blocked).route(start, goal)
