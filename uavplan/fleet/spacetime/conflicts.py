"""When two agents conflict, and the tables the space-time searches use to avoid it.

Two rules (both compare the :class:`~uavplan.fleet.spacetime.model.Segment` of two agents
during the same tick):

:class:`VertexSwapRule`
    The classic multi-agent path finding rule: two agents in the same cell at the same
    time (a *vertex* conflict), or two agents swapping cells in one tick (a *swap* or edge
    conflict). Rotations (a cycle of agents each moving into the cell another leaves) are
    allowed. Used for the published 2D instances.
:class:`SeparationRule`
    Drones: two drone centres closer than the separation at any moment of the tick, along
    all three axes at once (Reibán 2021, Table I: apart when at least 0.5 m apart along x,
    or y, or z). Exact over continuous time for boxes moving linearly (the drone's pad
    column during take-off and landing, a point otherwise). It contains the vertex and swap
    conflicts, and also forbids what the classic rule allows: following another drone
    round a corner, or flying into a voxel it leaves sideways, where the two centres pass
    within 0.35 m of each other.

Examples
--------
>>> rule = SeparationRule((1.0, 1.0, 1.0))   # 0.5 m voxels, 0.5 m separation
>>> from uavplan.fleet.spacetime.model import Segment
>>> a = Segment(0, (0, 0, 1), (0, 0, 1), (1, 0, 1), (1, 0, 1), (), 0, 1)   # moves +x
>>> b = Segment(1, (1, 0, 1), (1, 0, 1), (1, 1, 1), (1, 1, 1), (), 1, 2)   # leaves sideways
>>> rule.conflict(a, b), VertexSwapRule().conflict(a, b)
(True, False)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

_EPS = 1e-9


class VertexSwapRule:
    """Vertex and swap (edge) conflicts on the nodes (classic MAPF)."""

    radius = (0, 0, 0)
    margin = (0.5, 0.5, 0.5)

    def conflict(self, a: Any, b: Any) -> bool:
        """Both segments end on one node, or they swap nodes."""
        return a.dst == b.dst or (a.src == b.dst and a.dst == b.src and a.src != a.dst)

    def __repr__(self) -> str:
        return "VertexSwapRule()"


class SeparationRule:
    """Conflict when two boxes come closer than ``separation`` along every axis at some moment.

    Parameters
    ----------
    separation : (sx, sy, sz)
        Least centre distance along x, y and z [cells]: the separation in metres divided
        by the voxel size (0.5 m / 0.5 m = 1 voxel; 0.5 m / 0.2 m = 2.5 voxels).
    """

    def __init__(self, separation: Sequence[float]) -> None:
        self.separation = tuple(float(s) for s in separation)
        if len(self.separation) != 3 or not all(s > 0 for s in self.separation):
            raise ValueError(f"separation must be three positive numbers of cells, got {separation!r}")
        #: any position of a segment is within half a cell of one of its cells, so two positions
        #: closer than s along an axis belong to cells at most ceil(s) apart (see ``near``)
        self.radius = tuple(math.ceil(s - _EPS) for s in self.separation)
        self.margin = self.separation
        self._memo: dict = {}

    @classmethod
    def from_limits(cls, limits: Any, voxel_size: float) -> SeparationRule:
        """The rule of :class:`~uavplan.constraints.FlightLimits` for voxels of ``voxel_size`` [m]."""
        h, v = limits.separation_horizontal_m / voxel_size, limits.separation_vertical_m / voxel_size
        return cls((h, h, v))

    def conflict(self, a: Any, b: Any) -> bool:
        key = (a.uid, b.uid) if a.uid < b.uid else (b.uid, a.uid)
        hit = self._memo.get(key)
        if hit is None:
            hit = self._memo[key] = boxes_come_close(a, b, self.separation)
        return hit

    def __repr__(self) -> str:
        return f"SeparationRule({self.separation})"


def boxes_come_close(a: Any, b: Any, separation: Sequence[float]) -> bool:
    """Whether two linearly moving boxes are closer than ``separation`` on every axis at one moment.

    Along an axis the gap between the boxes is ``max(lo_b - hi_a, lo_a - hi_b)`` (negative
    when they overlap); both terms are linear in the time ``tau`` of the tick, so the
    moments when the gap is below the separation form an interval. The boxes conflict when
    the intervals of the three axes meet in more than an instant (an open set: touching
    the separation exactly is apart).
    """
    lo_t, hi_t = 0.0, 1.0
    for ax in range(3):
        s = separation[ax]
        for c, m in ((b.lo0[ax] - a.hi0[ax], (b.lo1[ax] - b.lo0[ax]) - (a.hi1[ax] - a.hi0[ax])),
                     (a.lo0[ax] - b.hi0[ax], (a.lo1[ax] - a.lo0[ax]) - (b.hi1[ax] - b.hi0[ax]))):
            # need c + m * tau < s
            if abs(m) < _EPS:
                if c >= s - _EPS:
                    return False
            elif m > 0:
                hi_t = min(hi_t, (s - c) / m)
            else:
                lo_t = max(lo_t, (s - c) / m)
            if hi_t - lo_t <= _EPS:
                return False
    return True


class ReservationTable:
    """The segments of the agents planned so far, by tick and cell (the hard table of prioritized planning).

    A segment is registered under every cell :meth:`SpaceTimeProblem.segment_near` gives,
    so a candidate segment only needs to look at its own cells. Agents parked for ever (on
    their goal after arrival, or on their start when they got no path) are kept apart.
    """

    def __init__(self, problem: Any) -> None:
        self.problem = problem
        self.rule = problem.rule
        self.by_tick: list[dict[int, list]] = []
        self.by_cell: dict[int, list] = {}
        self.forever: dict[int, list] = {}  # cell -> [(from tick, segment, agent)]
        self.horizon = 0  # ticks after which nothing changes

    def add_path(self, path: Any) -> None:
        """Reserve an agent's path, and its goal from its arrival on."""
        for t, (_t0, _act, seg) in enumerate(path.per_tick()):
            self.add(seg, t, path.agent)
        self.add_forever(path.parked.segments[0], path.arrival, path.agent)

    def add(self, seg: Any, t: int, agent: int) -> None:
        while len(self.by_tick) <= t:
            self.by_tick.append({})
        table = self.by_tick[t]
        for c in self.problem.segment_near(seg):
            table.setdefault(c, []).append((seg, agent))
            self.by_cell.setdefault(c, []).append((t, seg, agent))
        self.horizon = max(self.horizon, t + 1)

    def add_forever(self, seg: Any, t_from: int, agent: int) -> None:
        for c in self.problem.segment_near(seg):
            self.forever.setdefault(c, []).append((t_from, seg, agent))
        self.horizon = max(self.horizon, t_from)

    @property
    def empty(self) -> bool:
        """Nothing reserved (then the searches skip the table)."""
        return not self.by_tick and not self.forever

    def blocking(self, seg: Any, t: int) -> int | None:
        """The agent whose reservation conflicts with ``seg`` during tick ``t``, or None."""
        conflict = self.rule.conflict
        if t < len(self.by_tick):
            table = self.by_tick[t]
            for c in seg.cells:
                for other, agent in table.get(c, ()):
                    if conflict(seg, other):
                        return agent
        for c in seg.cells:
            for t_from, other, agent in self.forever.get(c, ()):
                if t >= t_from and conflict(seg, other):
                    return agent
        return None

    def goal_blocker(self, seg: Any, t: int) -> int | None:
        """An agent that conflicts with ``seg`` repeated at every tick from ``t`` on, or None."""
        conflict = self.rule.conflict
        for c in seg.cells:
            for t_other, other, agent in self.by_cell.get(c, ()):
                if t_other >= t and conflict(seg, other):
                    return agent
            for _t_from, other, agent in self.forever.get(c, ()):
                if conflict(seg, other):
                    return agent
        return None

    def forever_blocker(self, seg: Any) -> int | None:
        """An agent parked for ever in conflict with ``seg`` (then ``seg`` can never be held for good)."""
        conflict = self.rule.conflict
        for c in seg.cells:
            for _t, other, agent in self.forever.get(c, ()):
                if conflict(seg, other):
                    return agent
        return None


class AvoidanceTable:
    """How many other agents may be near each cell at each tick (the soft table: ties only).

    CBS's low-level search prefers, among paths of equal cost, the one that meets the
    other agents' current paths least often. Counts are approximate (cells within the rule's
    radius of a segment), which is all a tie-break needs. With ``near=False`` a segment is
    counted only in its own cells (an agent in the cell, or flying in or out of it, during
    the tick): ECBS's focal lists, which rank by these counts, then do not treat every
    neighbouring drone as a conflict.
    """

    def __init__(self, problem: Any, paths: Sequence[Any], near: bool = True) -> None:
        self.problem, self.near = problem, near
        self.arrivals = sorted(p.arrival for p in paths)
        self.horizon = max((p.arrival for p in paths), default=0)
        self.n_cells = n_cells = int(np.prod(problem.shape))
        size = (self.horizon + 1) * n_cells
        if paths:
            regs = [_registrations(problem, p, self.horizon, near) for p in paths]
            keys = np.concatenate([r[0] * n_cells + r[1] for r in regs])
            flat = np.bincount(keys, minlength=size)
        else:
            flat = np.zeros(size, dtype=np.int64)
        # tick * n_cells + cell -> count; a memoryview answers single items as Python ints, fast
        self._counts = memoryview(flat)

    def count(self, seg: Any, t: int) -> int:
        return self._counts[(t if t < self.horizon else self.horizon) * self.n_cells + seg.cells[-1]]

    def excluding(self, paths: Sequence[Any]) -> AvoidanceWithout:
        """The same counts without ``paths`` (some of the table's own): what a table of the others would count."""
        return AvoidanceWithout(self, paths)


class AvoidanceWithout:
    """An :class:`AvoidanceTable` less a few of its paths, without a new table (CBS: every group but one).

    Counts, and the ``horizon`` (the latest arrival of the paths left), equal those of a table
    built from the paths left alone: their parked segments are counted up to the whole table's
    horizon, and the paths taken out are subtracted cell by cell.
    """

    def __init__(self, table: AvoidanceTable, paths: Sequence[Any]) -> None:
        left = list(table.arrivals)
        for p in paths:
            left.remove(p.arrival)
        self.horizon = max(left, default=0)
        self.n_cells = n_cells = table.n_cells
        self._counts = table._counts
        own: dict[int, int] = {}
        for p in paths:
            ticks, cells = _registrations(table.problem, p, table.horizon, table.near)
            for k in (ticks * n_cells + cells).tolist():
                own[k] = own.get(k, 0) + 1
        self._own = own

    def count(self, seg: Any, t: int) -> int:
        k = (t if t < self.horizon else self.horizon) * self.n_cells + seg.cells[-1]
        own = self._own.get(k)
        return self._counts[k] - own if own else self._counts[k]


def _registrations(problem: Any, path: Any, horizon: int, near: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(ticks, cells) of a path's registrations up to ``horizon``; the path's own part is cached on it."""
    name = "registrations" if near else "own cells"
    cells_of = problem.segment_near if near else (lambda seg: seg.cells)
    own = path.cache.get(name)
    if own is None:
        ticks, cells = [], []
        for t, (_t0, _act, seg) in enumerate(path.per_tick()):
            c = cells_of(seg)
            ticks.extend([t] * len(c))
            cells.extend(c)
        parked = np.asarray(cells_of(path.parked.segments[0]), dtype=np.int64)
        own = path.cache[name] = (np.asarray(ticks, dtype=np.int64), np.asarray(cells, dtype=np.int64), parked)
    ticks, cells, parked = own
    later = np.arange(path.arrival, horizon + 1, dtype=np.int64)
    return (np.concatenate([ticks, np.repeat(later, len(parked))]),
            np.concatenate([cells, np.tile(parked, len(later))]))


def path_boxes(path: Any, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Swept box of every tick ``0 .. horizon-1`` of a path, as two ``(horizon, 3)`` arrays [cells]."""
    own = path.cache.get("boxes")
    if own is None:
        own = path.cache["boxes"] = np.asarray([seg.box() for _t0, _a, seg in path.per_tick()],
                                               dtype=float).reshape(-1, 2, 3)
    parked = np.asarray(path.parked.segments[0].box(), dtype=float)
    arr = np.concatenate([own[:horizon], np.broadcast_to(parked, (max(0, horizon - len(own)), 2, 3))])
    return arr[:, 0], arr[:, 1]


def conflicts_between(problem: Any, paths: dict[int, Any],
                      among: Sequence[int] | None = None) -> list[tuple[int, int, int]]:
    """Conflicts ``(tick, agent_a, agent_b)`` of a set of paths, earliest first.

    Parameters
    ----------
    problem : SpaceTimeProblem
    paths : dict
        agent -> AgentPath (each parked on its goal after its arrival).
    among : sequence of int, optional
        Only the conflicts that involve one of these agents (the others were checked before).

    Notes
    -----
    A broad phase in numpy (the swept boxes of all pairs of agents at all ticks, closer
    than the rule's margin on every axis) picks the candidates; the rule decides each.
    """
    agents = sorted(paths)
    if len(agents) < 2:
        return []
    horizon = max(1, max(paths[a].arrival for a in agents))
    lo = np.empty((len(agents), horizon, 3))
    hi = np.empty((len(agents), horizon, 3))
    for n, a in enumerate(agents):
        lo[n], hi[n] = path_boxes(paths[a], horizon)
    margin = np.asarray(problem.rule.margin) - _EPS
    rows = range(len(agents)) if among is None else [agents.index(a) for a in among if a in paths]
    found: list[tuple[int, int, int]] = []
    rule = problem.rule
    seen = set()
    for r in rows:
        gap = np.maximum(lo - hi[r], lo[r] - hi)  # (agents, horizon, 3)
        close = np.all(gap < margin, axis=2)
        close[r] = False
        for n, t in zip(*np.nonzero(close)):
            a, b = agents[r], agents[n]
            key = (min(a, b), max(a, b), int(t))
            if key in seen:
                continue
            seen.add(key)
            if rule.conflict(paths[a].at(int(t))[2], paths[b].at(int(t))[2]):
                found.append((int(t), key[0], key[1]))
    found.sort()
    return found
