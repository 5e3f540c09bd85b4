"""A* and Dijkstra on 2D/3D occupancy arrays, compiled with numba, for large maps.

The same search as the readable :func:`uavplan.search.astar` over a
:class:`uavplan.search.GridGraph` (Reibán 2021, Algorithm 5, Fig. 37), with the same
moves, the same no-corner-cutting rule, the same order of trying neighbours and the same
tie-breaking, so it returns the same route and expands the same cells in the same order
(``trace=True`` shows it) -- only a hundred to a thousand times faster.

Memory: the map is read in place (no copy); the search state is 9 bytes a cell (float64
``g``, uint8 parent move), plus 4 for A* on the heap (the cell's place in the open list)
13 at most, in memory maps that the operating system fills only where the search goes;
the open list holds 16 or 32 bytes per queued cell. On maps of up to ``REUSE_CELLS``
(2**20) cells the state arrays (with a list of the reached cells, 8 bytes more a cell)
are kept per thread from one call to the next, and only the cells a search reached are
zeroed after it, so a short query on a small map allocates and clears nothing of the
map's size. A route across the 89 M voxels of
the Warframe ``A1`` map fits in memory. See :mod:`uavplan.search.kernel._loop` for the
open lists (a bucket queue for unit costs, a binary heap otherwise) and the tie-breaking.

Connectivity and step costs [cells]: 4 or 8 in 2D, 6, 18 or 26 in 3D; an axis step costs
1, a face diagonal sqrt 2, a cube diagonal sqrt 3, and a diagonal is allowed only when
every cell of its bounding box is free.

Heuristics (``"auto"`` picks the tightest admissible one for the connectivity):

==========  ==============================================================  ==========
connectivity  ``"auto"``                                                    admissible
==========  ==============================================================  ==========
4, 6        manhattan ``d0 + d1 + d2``                                      all four
8, 26       octile ``d0 + (sqrt2 - 1) d1 + (sqrt3 - sqrt2) d2``             not manhattan
18          face-diagonal distance (below)                                  not manhattan
==========  ==============================================================  ==========

(``d0 >= d1 >= d2`` are the sorted absolute coordinate differences.) With 18 moves there
is no cube diagonal, so the octile distance is admissible but not tight: the exact
obstacle-free distance is ``(d0 - d1 - d2) + sqrt2 (d1 + d2)`` when ``d0 >= d1 + d2``
(diagonals pair the long axis with the two short ones), otherwise
``sqrt2 * floor(s / 2) + (s mod 2)`` with ``s = d0 + d1 + d2`` (every face diagonal covers
two units of ``s``, and an odd ``s`` needs one axis step, since a face diagonal never
changes the parity of ``x + y + z``). Being the true distance in the obstacle-free graph,
of which every map's graph is a subgraph, it is consistent. ``"manhattan"`` on a diagonal
grid overestimates; it is accepted (as in the reference) but the route may then not be
the shortest.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import mmap
import operator
import threading
from collections.abc import Sequence

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.kernel import _loop as _k
from uavplan.search.result import UNREACHABLE, SearchResult
from uavplan.world.grid_graph import GridGraph, cell_index, neighbour_offsets, occupancy, step_cost

HEURISTIC_CODES = {
    "zero": _k.H_ZERO,
    "manhattan": _k.H_MANHATTAN,
    "euclidean": _k.H_EUCLIDEAN,
    "octile": _k.H_OCTILE,
}
# the reference search's module (its tie margin EPS, if it has one, is followed here)
_REFERENCE = importlib.import_module("uavplan.search.best_first")
_LAZY_BYTES = 1 << 20  # state arrays at least this large are memory-mapped
AUTO = {4: "manhattan", 6: "manhattan", 8: "octile", 18: "face-diagonal", 26: "octile"}


def grid_astar(
    blocked: np.ndarray,
    start: Sequence[int],
    goal: Sequence[int],
    connectivity: int,
    heuristic: str = "auto",
    trace: bool = False,
) -> SearchResult:
    """Least-cost route between two cells of a 2D or 3D occupancy array (compiled A*).

    Parameters
    ----------
    blocked : numpy.ndarray of bool, 2D ``(rows, columns)`` or 3D ``(x, y, z)``
        True where a cell (voxel) is occupied.
    start, goal : tuple of int
        Cells, as indices into ``blocked``.
    connectivity : int
        4 or 8 (2D); 6, 18 or 26 (3D).
    heuristic : {"auto", "manhattan", "euclidean", "octile", "zero"}
        Estimate of the remaining cost [cells]; see the module docstring. ``"zero"``
        gives Dijkstra's search.
    trace : bool
        Keep the exploration (``expanded``, ``queued``, ``distance``), for small maps
        and figures. Without it those are empty / ``None`` and only the counts are kept
        in ``extra``.

    Returns
    -------
    SearchResult
        ``algorithm="grid_astar"``; ``path`` is a list of int tuples from start to goal;
        ``cost`` in cells; ``extra`` holds ``n_expanded``, ``n_queued`` and the
        ``heuristic`` used.

    Raises
    ------
    CellError
        ``start`` or ``goal`` is outside the array or blocked (the message names it).
    InvalidInputError
        ``blocked`` is not 2D or 3D, or the connectivity or heuristic is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
    >>> grid_astar(blocked, (0, 0), (9, 9), 4).cost
    18.0
    >>> r = grid_astar(np.zeros((3, 3, 3), bool), (0, 0, 0), (2, 2, 2), 26)
    >>> r.path, round(r.cost, 6)
    ([(0, 0, 0), (1, 1, 1), (2, 2, 2)], 3.464102)
    """
    return _run(blocked, start, goal, connectivity, heuristic, trace, "grid_astar")


def grid_dijkstra(
    blocked: np.ndarray, start: Sequence[int], goal: Sequence[int], connectivity: int, trace: bool = False
) -> SearchResult:
    """Dijkstra's search on an occupancy array: :func:`grid_astar` with the zero heuristic.

    Reibán 2021, Algorithm 4. Same parameters and result as :func:`grid_astar`
    (``algorithm="grid_dijkstra"``).

    Examples
    --------
    >>> import numpy as np
    >>> grid_dijkstra(np.zeros((4, 4), bool), (0, 0), (3, 3), 8).cost == 3 * 2 ** 0.5
    True
    """
    return _run(blocked, start, goal, connectivity, "zero", trace, "grid_dijkstra")


def grid_distances(blocked: np.ndarray, source: Sequence[int], connectivity: int) -> np.ndarray:
    """The least cost from ``source`` to every cell [cells]: Dijkstra's search run until the open
    list is empty (the kernel of :func:`grid_dijkstra`, with no goal).

    Same moves, costs and corner rule as :func:`grid_astar`. Returns a float64 array of the map's
    shape: 0 at ``source``, ``inf`` at blocked cells and cells it cannot reach. Used for the
    landmarks of :class:`~uavplan.search.kernel.jps.JumpPointGrid`; a distance field in itself.

    Raises
    ------
    CellError
        ``source`` is outside the array or blocked.
    InvalidInputError
        A bad connectivity for the map's dimensions.

    Examples
    --------
    >>> import numpy as np
    >>> d = grid_distances(np.zeros((2, 3), bool), (0, 0), 8)
    >>> [round(float(v), 3) for v in d.ravel()]
    [0.0, 1.0, 2.0, 1.0, 1.414, 2.414]
    """
    blocked = occupancy(blocked)
    shape3, strides, offset, cost, need, delta = _layout(blocked.shape, connectivity)
    source = _cell(blocked, source, "source")
    flat_map = np.ascontiguousarray(blocked).view(np.uint8).reshape(-1)
    s = sum(c * k for c, k in zip(source, strides))
    lists = _bucket_lists(int(shape3.sum()) - 2) if _unit_costs("zero", connectivity) else None
    n = flat_map.size
    g = np.zeros(n, np.float64)
    parent = np.zeros(n, np.uint8)
    heap, pool = np.empty((4096, 4), np.float64), np.empty((4096, 2), np.int64)
    # goal -1: no cell is the goal, so the search stops only when every reachable cell is expanded
    _k.search(flat_map, shape3, s, -1, delta, offset, cost, need, _k.H_ZERO, _tie_margin(), g, parent, None,
              None, lists, None, heap, pool)
    out = np.where(parent != 0, g, np.inf)  # parent 0: never reached
    out[s] = 0.0  # (-0.0)
    return out.reshape(blocked.shape)


def _bucket_lists(width: int) -> np.ndarray:
    """The bucket queue's empty lists for h below ``width`` (``LEVELS`` f levels; see ``_loop.search``)."""
    return np.full((_k.LEVELS * width, 2), -1, np.int64)


def _heuristic_name(heuristic: str, connectivity: int) -> str:
    if heuristic == "auto":
        return AUTO[connectivity]
    if not isinstance(heuristic, str) or heuristic not in HEURISTIC_CODES:
        raise InvalidInputError(
            f"unknown heuristic {heuristic!r}; choose one of auto, {', '.join(HEURISTIC_CODES)}"
        )
    return heuristic


def _tie_margin() -> float:
    """The reference's relative margin under which a cheaper cost counts as a tie (0 if none)."""
    return float(getattr(_REFERENCE, "EPS", 0.0))


def _unit_costs(name: str, connectivity: int) -> bool:
    """Whether every g and h is an integer, so that the O(1) bucket queue applies."""
    return connectivity in (4, 6) and name in ("manhattan", "zero")


def _code(name: str) -> int:
    return _k.H_FACE if name == "face-diagonal" else HEURISTIC_CODES[name]


@functools.cache
def _move_table(ndim: int, connectivity: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The moves in :class:`GridGraph`'s order: offsets ``(K, 3)`` [cells], costs ``(K,)``
    [cells] and, per move, the bit mask of the moves whose end cells must be free for it
    (its own end and the rest of its bounding box). Raises for a bad ndim or connectivity."""
    offsets = neighbour_offsets(ndim, connectivity)
    index = {o: m for m, o in enumerate(offsets)}
    offset = np.zeros((len(offsets), 3), np.int64)
    offset[:, :ndim] = offsets
    cost = np.array([step_cost(o) for o in offsets], np.float64)
    need = np.array([sum(1 << index[c] for c in (o, *GridGraph._box(o))) for o in offsets], np.int64)
    return offset, cost, need


class _Cells(GridGraph):
    """:meth:`GridGraph.check_node` (the same checks and messages) without the move list."""

    def __init__(self, blocked: np.ndarray) -> None:  # the moves are not needed: no super().__init__
        self.blocked = blocked
        self.shape = blocked.shape


def _cell(blocked: np.ndarray, cell, role: str) -> tuple[int, ...]:
    """``cell`` as a tuple of int, if it is a free cell of ``blocked``; otherwise raise
    :meth:`GridGraph.check_node`'s error."""
    try:  # the fast path: ints and numpy integers only (operator.index refuses 1.5 and "1")
        out = tuple(map(operator.index, cell)) if not isinstance(cell, (str, bytes)) else ()
    except TypeError:
        out = cell_index(cell, role)  # whole-number floats pass; anything else raises CellError
    shape = blocked.shape
    if len(out) == len(shape):
        for c, n in zip(out, shape):
            if not 0 <= c < n:
                break
        else:
            if not blocked[out]:
                return out
    _Cells(blocked).check_node(cell, role)
    raise AssertionError("unreachable")  # pragma: no cover  (check_node raised)


def _layout(shape: tuple[int, ...], connectivity: int) -> tuple:
    """Per map shape and connectivity: the shape as 3D (a 2D map has a third axis of length
    1), the strides of a flat index [cells] and the moves (offsets, flat index steps, costs,
    bounding-box masks). Raises for a bad ndim or connectivity."""
    try:
        hash(connectivity)
    except TypeError:  # (a list, an array): not a number at all
        raise InvalidInputError(
            f"connectivity {connectivity!r} is not valid: 4 or 8 in 2D; 6, 18 or 26 in 3D") from None
    return _cached_layout(tuple(shape), connectivity)


@functools.lru_cache(maxsize=64)
def _cached_layout(shape: tuple[int, ...], connectivity: int) -> tuple:
    offset, cost, need = _move_table(len(shape), connectivity)
    shape3 = shape + (1,) * (3 - len(shape))
    strides = (shape3[1] * shape3[2], shape3[2], 1)
    delta = offset @ np.array(strides, np.int64)
    return np.array(shape3, np.int64), strides[: len(shape)], offset, cost, need, delta


def _lazy_zeros(n: int, dtype) -> np.ndarray:
    """A zeroed array whose memory the OS provides page by page, when first touched.

    An anonymous memory map is zero by definition and costs nothing until written, so a
    search that stays in one corner of an 89 M voxel map pays for that corner only.
    (``numpy.zeros`` is only lazy until the allocator recycles freed memory; then it
    clears the whole array first.) Small arrays come from ``numpy.zeros``.
    """
    nbytes = n * np.dtype(dtype).itemsize
    if nbytes < _LAZY_BYTES:
        return np.zeros(n, dtype)
    private = {"flags": mmap.MAP_PRIVATE} if hasattr(mmap, "MAP_PRIVATE") else {}  # POSIX; not shared memory
    return np.frombuffer(mmap.mmap(-1, nbytes, **private), dtype)


class _State:
    """A search's per-cell state ``g``, ``parent``, ``pos`` and the list of reached cells
    (``queued``), kept per thread between calls on maps of up to :data:`REUSE_CELLS` cells.

    After each search only the cells it reached are zeroed again (:func:`_loop.clear`), so a
    short query on a small map allocates and clears nothing of the map's size. Larger maps
    get fresh lazily zeroed arrays every call (and nothing is kept).
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.g = _lazy_zeros(n, np.float64)
        self.parent = _lazy_zeros(n, np.uint8)
        self.pos = _lazy_zeros(n, np.int32)
        self.queued = np.empty(n, np.int64)
        self.heap = np.empty((4096, 4), np.float64)  # open-list room, grown by the kernel when needed
        self.pool = np.empty((4096, 2), np.int64)
        self.busy = False


REUSE_CELLS = 1 << 20  # maps of up to this many cells reuse the per-thread state arrays
_kept = threading.local()


def _state(n: int) -> _State:
    """The thread's kept state arrays, for at least ``n <= REUSE_CELLS`` cells, zeroed."""
    state = getattr(_kept, "state", None)
    if state is None or state.n < n or state.busy:  # busy: re-entered (cannot happen in a kernel call)
        state = _State(max(n, min(REUSE_CELLS, 2 * state.n if state is not None else 4096)))
        _kept.state = state
    return state


#: the largest bucket ring a landmark search allocates per call [rows]; beyond it, the heap
_MAX_BUCKET_ROWS = 1 << 16


def _run(blocked, start, goal, connectivity, heuristic, trace, algorithm, table=None, tol=0.0,
         longest=0.0) -> SearchResult:
    """The search of :func:`grid_astar`; with ``table`` (landmark distances, see
    :mod:`uavplan.search.kernel.landmarks`, the largest finite one ``longest``) its heuristic is
    raised to their bound. Unit costs keep the bucket queue when the bound is an exact integer
    (``tol`` 0) and the ring, as wide as the largest h, stays small."""
    blocked = occupancy(blocked)
    shape3, strides, offset, cost, need, delta = _layout(blocked.shape, connectivity)
    name = _heuristic_name(heuristic, connectivity)
    start = _cell(blocked, start, "start")
    goal = _cell(blocked, goal, "goal")
    flat_map = np.ascontiguousarray(blocked).view(np.uint8).reshape(-1)  # no copy for a C-ordered map
    s = sum(c * k for c, k in zip(start, strides))
    t = sum(c * k for c, k in zip(goal, strides))
    args = (flat_map, shape3, s, t, delta, offset, cost, need, _code(name), _tie_margin())
    lists = None  # the open list: a heap, unless every g and h is an integer
    if _unit_costs(name, connectivity) and (table is None or tol == 0.0):
        width = int(shape3.sum()) - 2  # manhattan's largest h, plus one
        if table is None:
            lists = _bucket_lists(width)
        elif _k.LEVELS * max(width, int(longest) + 1) <= _MAX_BUCKET_ROWS:
            lists = _bucket_lists(max(width, int(longest) + 1))
    uses_pos = lists is None and (name != "zero" or table is not None)  # A* on the heap: cells improve while queued
    marks = (table, tol)
    n = flat_map.size
    if trace:
        return _traced(blocked, args, lists, uses_pos, n, start, goal, algorithm, name, marks)
    if n > REUSE_CELLS:
        return _large(blocked, args, lists, uses_pos, n, start, goal, algorithm, name, marks)
    state = _state(n)
    state.busy = True
    try:
        status, n_expanded, n_queued, total, path = _k.run(
            *args, state.g, state.parent, state.queued, lists, state.pos if uses_pos else None, state.heap,
            state.pool, blocked.ndim, *marks)
    except BaseException:  # (a failed allocation inside the search): the state may not be zeroed
        _kept.state = None
        raise
    finally:
        state.busy = False
    extra = {"n_expanded": int(n_expanded), "n_queued": int(n_queued), "heuristic": name}
    if status != _k.FOUND:
        return _unreachable(start, goal, n_expanded, expanded=[], queued=[], distance=None, algorithm=algorithm,
                            extra=extra)
    return _result(path=list(map(tuple, path.tolist())), cost=float(total), found=True, expanded=[], queued=[],
                   distance=None, algorithm=algorithm, extra=extra)


_DEFAULTS = {f.name: f.default for f in dataclasses.fields(SearchResult) if f.default is not dataclasses.MISSING}


def _result(**fields) -> SearchResult:
    """``SearchResult(**fields)`` given every field without a plain default, a few microseconds
    sooner: the frozen dataclass's ``__init__`` sets its thirteen fields one by one through
    ``object.__setattr__``, which is most of a small query's time outside the search."""
    if type(SearchResult.__dict__.get("__slots__")) is not type(None):  # pragma: no cover  (no instance dict)
        return SearchResult(**fields)
    out = object.__new__(SearchResult)
    out.__dict__.update(_DEFAULTS)
    out.__dict__.update(fields)
    out.__post_init__()
    return out


def _large(blocked, args, lists, uses_pos, n, start, goal, algorithm, name, marks=(None, 0.0)) -> SearchResult:
    """A search on a large map, on fresh lazily zeroed state arrays (no list of reached cells)."""
    g = _lazy_zeros(n, np.float64)
    parent = _lazy_zeros(n, np.uint8)
    pos = _lazy_zeros(n, np.int32) if uses_pos else None
    heap, pool = np.empty((4096, 4), np.float64), np.empty((4096, 2), np.int64)
    status, n_expanded, n_queued = _k.search(*args, g, parent, None, None, lists, pos, heap, pool, *marks)
    extra = {"n_expanded": int(n_expanded), "n_queued": int(n_queued), "heuristic": name}
    if status != _k.FOUND:
        return _unreachable(start, goal, n_expanded, expanded=[], queued=[], distance=None, algorithm=algorithm,
                            extra=extra)
    t, shape3, delta = args[3], args[1], args[4]
    path = list(map(tuple, _k.route(parent, delta, t, shape3, blocked.ndim).tolist()))
    return _result(path=path, cost=float(g[t]) + 0.0, found=True, expanded=[], queued=[], distance=None,
                   algorithm=algorithm, extra=extra)


def _unreachable(start, goal, n_expanded, **common) -> SearchResult:
    return SearchResult(
        path=[], cost=float("inf"), found=False, reason=UNREACHABLE,
        message=f"the goal {goal!r} cannot be reached from the start {start!r}: "
        f"the search exhausted the {int(n_expanded)} cells reachable from the start",
        **common,
    )


def _traced(blocked, args, lists, uses_pos, n, start, goal, algorithm, name, marks=(None, 0.0)) -> SearchResult:
    """A search keeping its exploration, on fresh state arrays (the distance map is returned)."""
    shape = blocked.shape
    shape3, delta = args[1], args[4]
    # each cell is queued once, but may be expanded again (inconsistent heuristic)
    expanded, queued = np.empty(n, np.int64), np.empty(n, np.int64)
    while True:
        g = _lazy_zeros(n, np.float64)
        parent = _lazy_zeros(n, np.uint8)
        pos = _lazy_zeros(n, np.int32) if uses_pos else None
        heap, pool = np.empty((4096, 4), np.float64), np.empty((4096, 2), np.int64)
        status, n_expanded, n_queued = _k.search(*args, g, parent, expanded, queued, lists, pos, heap, pool, *marks)
        if status != _k.TRACE_FULL:
            break
        expanded = np.empty(2 * expanded.size, np.int64)
        if lists is not None:
            lists[:] = -1

    def cells(flat: np.ndarray) -> list[tuple[int, ...]]:
        return [tuple(c) for c in np.stack(np.unravel_index(flat, shape), axis=1).tolist()]

    extra = {"n_expanded": int(n_expanded), "n_queued": int(n_queued), "heuristic": name}
    common = dict(
        expanded=cells(expanded[:n_expanded]),
        queued=cells(queued[:n_queued]),
        distance=np.where(parent.reshape(shape) == 0, np.inf, g.reshape(shape) + 0.0),  # -0.0 -> 0.0
        algorithm=algorithm,
        extra=extra,
    )
    if status != _k.FOUND:
        return _unreachable(start, goal, n_expanded, **common)
    path = list(map(tuple, _k.route(parent, delta, args[3], shape3, blocked.ndim).tolist()))
    return SearchResult(path=path, cost=float(g[args[3]]) + 0.0, found=True, **common)
