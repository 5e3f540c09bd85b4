"""The space-time model: nodes, timed actions and the motion of an agent during each tick.

Beyond the thesis (Reibán 2021, section VI-C plans without time). Time is discrete
(*ticks*, see :func:`uavplan.fleet.spacetime.schedule.step_timing`); an agent is always at a *node*
at the start of its actions, and each action (wait, move, take-off, landing) lasts a whole
number of ticks. For the conflict rules (:mod:`uavplan.fleet.spacetime.conflicts`) every tick of an
action is a :class:`Segment`: the box the agent may be in, moving linearly from its box
at the start of the tick to its box at the end (a point for a hover or a move, a pad
column during take-off and landing).

Two problems share this model:

:class:`GridProblem`
    The classic multi-agent path finding model on a 2D grid (libMultiRobotPlanning,
    MovingAI MAPF): 4-connected unit moves and waits; agents stay on their goals.
:class:`VoxelProblem`
    Drones in a voxel room under :class:`~uavplan.constraints.FlightLimits`: each drone
    waits on its start pad, takes off up its pad column to the take-off layer, flies (6, 18
    or 26 moves, or hovers) through free voxels between the minimum and maximum layers,
    lands from the landing layer above its goal pad, and stays there.

Coordinates of the segments are in voxel (cell) units, ``(i + 0.5, j + 0.5, k + 0.5)``
for a voxel centre and height 0 (the floor) for a drone on a pad; cost is the *arrival
time* in ticks (when the agent reaches its goal for good), summed over agents.

Examples
--------
>>> import numpy as np
>>> p = GridProblem(np.zeros((3, 1), bool), [(0, 0)], [(2, 0)])
>>> int(p.heuristic(0)[p.node((0, 0))]), [a.kind for a in p.actions(0, p.node((1, 0)))]
(2, ['wait', 'move', 'move'])
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uavplan.constraints import FlightLimits, resolve_limits
from uavplan.errors import CellError, InvalidInputError
from uavplan.fleet.spacetime.schedule import StepTiming, step_timing
from uavplan.route.plan import cruise_blocked
from uavplan.world.grid_graph import GridGraph, step_cost

#: Tick distance of a node that cannot reach the goal.
UNREACHABLE = np.iinfo(np.int64).max // 4

Point = tuple[float, float, float]


class Segment:
    """Where an agent may be during one tick (a box moving linearly), and which cells it touches.

    Attributes
    ----------
    uid : int
        Unique within a problem (segments are shared between agents and reused).
    lo0, hi0, lo1, hi1 : (x, y, z)
        Corners of the box at the start and at the end of the tick [cells]; a point when
        ``lo == hi``.
    cells : tuple of int
        Flat indices of the grid cells (voxels) the box passes through or next to.
    src, dst : int
        The node at the start and the end of the action this tick belongs to.
    """

    __slots__ = ("cells", "dst", "hi0", "hi1", "lo0", "lo1", "src", "uid")

    def __init__(self, uid: int, lo0: Point, hi0: Point, lo1: Point, hi1: Point, cells: tuple[int, ...],
                 src: int, dst: int) -> None:
        self.uid, self.cells, self.src, self.dst = uid, cells, src, dst
        self.lo0, self.hi0, self.lo1, self.hi1 = lo0, hi0, lo1, hi1

    def box(self) -> tuple[Point, Point]:
        """The box swept during the tick."""
        return (tuple(min(a, b) for a, b in zip(self.lo0, self.lo1)),
                tuple(max(a, b) for a, b in zip(self.hi0, self.hi1)))

    def __repr__(self) -> str:
        return f"Segment({self.uid}, {self.src}->{self.dst})"


@dataclass(frozen=True, eq=False)
class Action:
    """One step of an agent: from node ``src`` to node ``dst`` in ``ticks`` ticks.

    ``kind`` is ``"wait"`` (hover, or stay on a pad), ``"move"``, ``"takeoff"`` or
    ``"land"``; ``segments`` holds one :class:`Segment` per tick.
    """

    uid: int
    kind: str
    src: int
    dst: int
    ticks: int
    segments: tuple[Segment, ...]


@dataclass(frozen=True, eq=False)
class AgentPath:
    """The timed path of one agent: actions with their start ticks, then parked on the goal.

    Attributes
    ----------
    agent : int
        Index of the agent in its problem.
    steps : tuple of (int, Action)
        Start tick and action, in order; the first starts at tick 0.
    arrival : int
        Tick from which the agent stays on its goal (its cost).
    parked : Action
        The wait on the goal (repeated for ever after ``arrival``).
    """

    agent: int
    steps: tuple[tuple[int, Action], ...]
    arrival: int
    parked: Action
    _per_tick: list = field(default_factory=list, repr=False, compare=False)
    cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def cost(self) -> int:
        return self.arrival

    def per_tick(self) -> list[tuple[int, Action, Segment]]:
        """``(start tick of the action, action, segment)`` for every tick before the arrival."""
        if not self._per_tick and self.arrival:
            for t0, act in self.steps:
                for seg in act.segments:
                    self._per_tick.append((t0, act, seg))
        return self._per_tick

    def at(self, t: int) -> tuple[int, Action, Segment]:
        """The action running during tick ``t`` (after the arrival: the wait on the goal, started at ``t``)."""
        if t < self.arrival:
            return self.per_tick()[t]
        return t, self.parked, self.parked.segments[0]

    def nodes(self) -> list[int]:
        """The node at every tick boundary ``0 .. arrival`` (the source node while an action runs)."""
        out = []
        for _t0, act in self.steps:
            out.extend([act.src] * act.ticks)
        out.append(self.parked.dst)
        return out


@dataclass(frozen=True)
class Agent:
    """One agent of a problem: its name and its start and goal nodes."""

    name: Any
    start: int
    goal: int


class SpaceTimeProblem:
    """What the space-time searches need from a model (see the two subclasses).

    Attributes
    ----------
    shape : (nx, ny, nz)
        Grid of the cells that segments register in (``nz = 1`` in 2D).
    agents : list of Agent
    rule : conflict rule
        From :mod:`uavplan.fleet.spacetime.conflicts`.
    tick_s : float
        Seconds per tick (1 for the 2D MAPF model).
    """

    def __init__(self, shape: tuple[int, int, int], agents: list[Agent], rule: Any, tick_s: float) -> None:
        self.shape = tuple(int(n) for n in shape)
        self.agents = agents
        self.rule = rule
        self.tick_s = tick_s
        self._uid = itertools.count()
        self._shared: dict[int, list[Action]] = {}
        self._extra: list[dict[int, list[Action]]] = [{} for _ in agents]
        self._waits: dict[int, Action] = {}
        self._h: dict[int, np.ndarray] = {}
        self._hl: dict[int, list[int]] = {}
        self._near: dict[int, tuple[int, ...]] = {}
        self._seg_near: dict[int, tuple[int, ...]] = {}

    # -- to be provided by a model ------------------------------------------------------------
    def point(self, node: int) -> Point:
        raise NotImplementedError

    def cell(self, node: int) -> int:
        raise NotImplementedError

    def _shared_actions(self, node: int) -> list[Action]:
        raise NotImplementedError

    def _distance_field(self, agent: int) -> np.ndarray:
        raise NotImplementedError

    # -- shared machinery ---------------------------------------------------------------------
    @property
    def n_agents(self) -> int:
        return len(self.agents)

    def actions(self, agent: int, node: int) -> list[Action]:
        """Everything agent ``agent`` may do at ``node``."""
        shared = self._shared.get(node)
        if shared is None:
            shared = self._shared[node] = self._shared_actions(node)
        extra = self._extra[agent].get(node)
        return shared + extra if extra else shared

    def wait(self, node: int) -> Action:
        """The one-tick wait at ``node``."""
        act = self._waits.get(node)
        if act is None:
            p = self.point(node)
            seg = self.segment(p, p, p, p, (self.cell(node),), node, node)
            act = self._waits[node] = Action(next(self._uid), "wait", node, node, 1, (seg,))
        return act

    def move(self, src: int, dst: int, ticks: int, kind: str = "move") -> Action:
        """A straight move from ``src`` to ``dst`` at constant speed over ``ticks`` ticks."""
        ax, ay, az = (float(c) for c in self.point(src))
        bx, by, bz = (float(c) for c in self.point(dst))
        dx, dy, dz = bx - ax, by - ay, bz - az
        cells = (self.cell(src), self.cell(dst))
        segs = []
        p0 = (ax, ay, az)
        for k in range(ticks):
            p1 = (ax + dx * (k + 1) / ticks, ay + dy * (k + 1) / ticks, az + dz * (k + 1) / ticks)
            segs.append(self.segment(p0, p0, p1, p1, cells, src, dst))
            p0 = p1
        return Action(next(self._uid), kind, src, dst, ticks, tuple(segs))

    def segment(self, lo0: Point, hi0: Point, lo1: Point, hi1: Point, cells: tuple[int, ...], src: int,
                dst: int) -> Segment:
        return Segment(next(self._uid), lo0, hi0, lo1, hi1, cells, src, dst)

    def heuristic(self, agent: int) -> np.ndarray:
        """Ticks from every node to agent ``agent``'s goal with the others ignored (``UNREACHABLE``: none)."""
        h = self._h.get(agent)
        if h is None:
            h = self._h[agent] = self._distance_field(agent)
        return h

    def heuristic_list(self, agent: int) -> list[int]:
        """:meth:`heuristic` as a list of Python ints (what the searches index, faster than the array)."""
        hl = self._hl.get(agent)
        if hl is None:
            hl = self._hl[agent] = self.heuristic(agent).tolist()
        return hl

    def near(self, cell: int) -> tuple[int, ...]:
        """Cells whose segments may conflict with a segment touching ``cell`` (the rule's radius)."""
        out = self._near.get(cell)
        if out is None:
            rx, ry, rz = self.rule.radius
            nx, ny, nz = self.shape
            i, rest = divmod(cell, ny * nz)
            j, k = divmod(rest, nz)
            out = tuple(
                (a * ny + b) * nz + c
                for a in range(max(0, i - rx), min(nx, i + rx + 1))
                for b in range(max(0, j - ry), min(ny, j + ry + 1))
                for c in range(max(0, k - rz), min(nz, k + rz + 1)))
            self._near[cell] = out
        return out

    def segment_near(self, seg: Segment) -> tuple[int, ...]:
        """The union of :meth:`near` over the cells of ``seg``."""
        out = self._seg_near.get(seg.uid)
        if out is None:
            if len(seg.cells) == 1:
                out = self.near(seg.cells[0])
            else:
                out = tuple(sorted({c for cell in seg.cells for c in self.near(cell)}))
            self._seg_near[seg.uid] = out
        return out

    def single_agent_cost(self, agent: int) -> int:
        """The agent's arrival time alone in the map [ticks] (``UNREACHABLE`` when it cannot arrive)."""
        return int(self.heuristic(agent)[self.agents[agent].start])


def tick_distances(free: np.ndarray, sources: Sequence[tuple[int, ...]], moves: Sequence[tuple[tuple, int]],
                   no_cutting: bool = True) -> np.ndarray:
    """Least ticks from every free cell to the nearest source, moving through free cells.

    A vectorised Bellman-Ford over the grid: every sweep relaxes all cells along every
    move at once (numpy shifts), until nothing changes; the number of sweeps is the
    longest route in moves. Moves are symmetric ``(offset, ticks)``; with ``no_cutting``
    a diagonal move needs every cell of its bounding box free (as :class:`GridGraph`).
    Hand-written because scipy's csgraph would need the grid as a sparse graph and is not
    a core dependency.

    >>> free = np.ones((3, 3, 1), bool); free[1, 0:2, 0] = False
    >>> d = tick_distances(free, [(0, 0, 0)], [((1, 0, 0), 1), ((-1, 0, 0), 1), ((0, 1, 0), 1), ((0, -1, 0), 1)])
    >>> np.where(d < UNREACHABLE, d, -1)[:, :, 0]
    array([[ 0,  1,  2],
           [-1, -1,  3],
           [ 6,  5,  4]])
    """
    free = np.asarray(free, dtype=bool)
    dist = np.full(free.shape, UNREACHABLE, dtype=np.int64)
    for s in sources:
        if free[tuple(s)]:
            dist[tuple(s)] = 0
    valid = []
    for offset, ticks in moves:
        ok = _shifted(free, offset) & free
        if no_cutting:
            for corner in GridGraph._box(tuple(offset)):
                ok &= _shifted(free, corner)
        valid.append((offset, ticks, ok))
    if all(ticks == 1 for _o, ticks, _ok in valid):  # unit moves: a breadth-first wave of boolean masks
        frontier = dist == 0
        reached = frontier.copy()
        d = 0
        while frontier.any():
            d += 1
            wave = np.zeros_like(frontier)
            for offset, _ticks, ok in valid:
                wave |= ok & _shifted(frontier, offset)
            wave &= ~reached
            dist[wave] = d
            reached |= wave
            frontier = wave
        return dist
    while True:
        best = dist.copy()
        for offset, ticks, ok in valid:
            cand = _shifted(dist, offset, UNREACHABLE) + ticks
            np.minimum(best, np.where(ok, cand, UNREACHABLE), out=best)
        if np.array_equal(best, dist):
            return dist
        dist = best


def _shifted(a: np.ndarray, offset: Sequence[int], fill: Any = False) -> np.ndarray:
    """``out[c] = a[c + offset]`` (``fill`` outside the array)."""
    out = np.full(a.shape, fill, dtype=a.dtype)
    src, dst = [], []
    for o, n in zip(offset, a.shape):
        if o >= 0:
            src.append(slice(o, n))
            dst.append(slice(0, n - o))
        else:
            src.append(slice(0, n + o))
            dst.append(slice(-o, n))
    out[tuple(dst)] = a[tuple(src)]
    return out


# ----------------------------------------------------------------------------------------------
class GridProblem(SpaceTimeProblem):
    """Classic MAPF on a 2D grid: 4-connected unit moves and waits, vertex and swap conflicts.

    Parameters
    ----------
    blocked : array_like of bool, shape (width, height)
        Indexed ``[x, y]`` (transpose a row-major ``(rows, columns)`` map).
    starts, goals : sequence of (x, y)
    names : sequence, optional
        Agent names (default ``0 .. n-1``).
    rule : conflict rule, optional
        Default :class:`uavplan.fleet.spacetime.conflicts.VertexSwapRule`.

    Raises
    ------
    CellError
        A start or goal outside the grid or on a blocked cell (the message names the agent).
    InvalidInputError
        Two agents on one start or one goal, or starts and goals of different lengths.
    """

    MOVES = ((1, 0), (-1, 0), (0, 1), (0, -1))

    def __init__(self, blocked: Any, starts: Sequence[Sequence[int]], goals: Sequence[Sequence[int]],
                 names: Sequence[Any] | None = None, rule: Any = None) -> None:
        from uavplan.fleet.spacetime.conflicts import VertexSwapRule

        self.blocked = np.asarray(blocked, dtype=bool)
        if self.blocked.ndim != 2:
            raise InvalidInputError(f"a grid problem needs a 2D map, got shape {self.blocked.shape}")
        if len(starts) != len(goals):
            raise InvalidInputError(f"{len(starts)} starts but {len(goals)} goals")
        names = list(range(len(starts))) if names is None else list(names)
        w, h = self.blocked.shape
        self.shape = (w, h, 1)
        agents = []
        for name, s, g in zip(names, starts, goals):
            for role, c in (("start", s), ("goal", g)):
                c = tuple(int(v) for v in c)
                if not (0 <= c[0] < w and 0 <= c[1] < h):
                    raise CellError(f"agent {name!r}: its {role} {c} is outside the {w} x {h} grid", c)
                if self.blocked[c]:
                    raise CellError(f"agent {name!r}: its {role} {c} is on an obstacle", c)
            agents.append(Agent(name, self.node(s), self.node(g)))
        check_distinct(agents, names)
        super().__init__((w, h, 1), agents, rule or VertexSwapRule(), 1.0)

    def node(self, xy: Sequence[int]) -> int:
        return int(xy[0]) * self.shape[1] + int(xy[1])

    def xy(self, node: int) -> tuple[int, int]:
        return divmod(node, self.shape[1])

    def point(self, node: int) -> Point:
        x, y = self.xy(node)
        return (float(x), float(y), 0.0)

    def cell(self, node: int) -> int:
        return node

    def _shared_actions(self, node: int) -> list[Action]:
        x, y = self.xy(node)
        w, h = self.blocked.shape
        out = [self.wait(node)]
        for dx, dy in self.MOVES:
            a, b = x + dx, y + dy
            if 0 <= a < w and 0 <= b < h and not self.blocked[a, b]:
                out.append(self.move(node, self.node((a, b)), 1))
        return out

    def _distance_field(self, agent: int) -> np.ndarray:
        goal = self.xy(self.agents[agent].goal)
        moves = [((dx, dy, 0), 1) for dx, dy in self.MOVES]
        return tick_distances(~self.blocked[:, :, None], [(*goal, 0)], moves).reshape(-1)


def check_distinct(agents: Sequence[Agent], names: Sequence[Any], what: str = "agents") -> None:
    """Raise naming the agents that share a start or a goal."""
    for role in ("start", "goal"):
        seen: dict = {}
        for a in agents:
            node = getattr(a, role)
            if node in seen:
                raise InvalidInputError(f"{what} {seen[node]!r} and {a.name!r} have the same {role}")
            seen[node] = a.name


# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DroneSpec:
    """One drone of a :class:`VoxelProblem`: its id and its take-off and landing pads ``(i, j)``."""

    id: Any
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]


class VoxelProblem(SpaceTimeProblem):
    """Drones in a voxel room: pads, take-off and landing columns, cruise voxels, timing.

    Parameters
    ----------
    voxel_map : VoxelMap
    drones : sequence of DroneSpec (or anything with ``id``, ``start_cell``, ``goal_cell``)
        Pads must be on the floor, distinct and free (checked by the caller,
        :func:`uavplan.fleet.time_aware.validate_drones`).
    limits : FlightLimits or preset name
        Layers, moves (6, 18 or 26), speed, separation. ``reserve_pad_columns`` is not
        used: a pad column is occupied only while its drone takes off or lands there.
        ``support_below`` keeps a free voxel under every cruise voxel (static obstacles).
    rule : conflict rule, optional
        Default :class:`uavplan.fleet.spacetime.conflicts.SeparationRule` from the limits.
    timing : StepTiming, optional
        Default :func:`uavplan.fleet.spacetime.schedule.step_timing`.

    Nodes: the flat index of a voxel for a drone in the air; ``n_voxels + i * ny + j`` for
    a drone standing on the pad ``(i, j)``.
    """

    def __init__(self, voxel_map: Any, drones: Sequence[Any], limits: FlightLimits | str = "tello",
                 rule: Any = None, timing: StepTiming | None = None) -> None:
        from uavplan.fleet.spacetime.conflicts import SeparationRule

        self.voxel_map = voxel_map
        self.limits = limits = resolve_limits(limits)
        nx, ny, nz = voxel_map.shape
        self.band = limits.layers(voxel_map.voxel_size, nz)
        self.timing = timing or step_timing(limits, voxel_map.voxel_size, nz)
        self.allowed = ~cruise_blocked(voxel_map.blocked, self.band, limits.support_below)
        self.n_voxels = nx * ny * nz
        self.drones = [DroneSpec(d.id, tuple(d.start_cell), tuple(d.goal_cell)) for d in drones]
        self.shape = (nx, ny, nz)
        agents = [Agent(d.id, self.pad_node(d.start_cell), self.pad_node(d.goal_cell)) for d in self.drones]
        self._graph = GridGraph(~self.allowed, limits.connectivity)
        self._steps: list | None = None
        super().__init__((nx, ny, nz), agents, rule or SeparationRule.from_limits(limits, voxel_map.voxel_size),
                         self.timing.tick_s)
        for a, d in enumerate(self.drones):
            extra = self._extra[a]
            top = self.voxel_node((*d.start_cell, self.band.takeoff_layer))
            if self.allowed.flat[top] and self._column_free(d.start_cell, self.band.takeoff_layer):
                extra.setdefault(agents[a].start, []).append(self._column(agents[a].start, top, "takeoff"))
            low = self.voxel_node((*d.goal_cell, self.band.landing_layer))
            if self.allowed.flat[low] and self._column_free(d.goal_cell, self.band.landing_layer):
                extra.setdefault(low, []).append(self._column(low, agents[a].goal, "land"))

    # -- nodes ---------------------------------------------------------------------------------
    def voxel_node(self, ijk: Sequence[int]) -> int:
        _nx, ny, nz = self.shape
        return (int(ijk[0]) * ny + int(ijk[1])) * nz + int(ijk[2])

    def pad_node(self, ij: Sequence[int]) -> int:
        return self.n_voxels + int(ij[0]) * self.shape[1] + int(ij[1])

    def is_pad(self, node: int) -> bool:
        return node >= self.n_voxels

    def voxel(self, node: int) -> tuple[int, int, int]:
        """``(i, j, k)`` of a node (``k = 0`` for a pad)."""
        _nx, ny, nz = self.shape
        if node >= self.n_voxels:
            i, j = divmod(node - self.n_voxels, ny)
            return (i, j, 0)
        i, rest = divmod(node, ny * nz)
        j, k = divmod(rest, nz)
        return (i, j, k)

    def point(self, node: int) -> Point:
        i, j, k = self.voxel(node)
        return (i + 0.5, j + 0.5, 0.0 if self.is_pad(node) else k + 0.5)

    def cell(self, node: int) -> int:
        return self.voxel_node(self.voxel(node))

    # -- actions ---------------------------------------------------------------------------------
    def _column_free(self, pad: Sequence[int], top: int) -> bool:
        return not self.voxel_map.blocked[pad[0], pad[1], : top + 1].any()

    def _column(self, src: int, dst: int, kind: str) -> Action:
        """Take-off (pad -> voxel above) or landing (voxel -> pad below): the drone fills the column."""
        ticks = self.timing.takeoff_ticks if kind == "takeoff" else self.timing.land_ticks
        i, j, k = self.voxel(dst if kind == "takeoff" else src)
        lo, hi = (i + 0.5, j + 0.5, 0.0), (i + 0.5, j + 0.5, k + 0.5)
        cells = tuple(self.voxel_node((i, j, c)) for c in range(k + 1))
        seg = self.segment(lo, hi, lo, hi, cells, src, dst)
        return Action(next(self._uid), kind, src, dst, ticks, (seg,) * ticks)

    def _shared_actions(self, node: int) -> list[Action]:
        out = [self.wait(node)]
        if self.is_pad(node):
            return out
        if self._steps is None:  # the graph's moves, in its order: (offset, ticks, flat offsets of the swept box)
            self._allowed_flat = self.allowed.ravel().tolist()
            self._steps = [(o, self.timing.move_ticks(step_cost(o)), tuple(GridGraph._box(tuple(o))))
                           for o in self._graph.offsets]
        nx, ny, nz = self.shape
        free = self._allowed_flat
        i, j, k = self.voxel(node)
        for (oi, oj, ok), ticks, box in self._steps:
            a, b, c = i + oi, j + oj, k + ok
            if not (0 <= a < nx and 0 <= b < ny and 0 <= c < nz) or not free[(a * ny + b) * nz + c]:
                continue
            if all(free[((i + bi) * ny + j + bj) * nz + k + bk] for bi, bj, bk in box):
                out.append(self.move(node, (a * ny + b) * nz + c, ticks))
        return out

    def _distance_field(self, agent: int) -> np.ndarray:
        d = self.drones[agent]
        offsets = self._graph.offsets
        moves = [(o, self.timing.move_ticks(float(np.linalg.norm(o)))) for o in offsets]
        low = (*d.goal_cell, self.band.landing_layer)
        air = tick_distances(self.allowed, [low], moves).reshape(-1)
        h = np.full(self.n_voxels + self.shape[0] * self.shape[1], UNREACHABLE, dtype=np.int64)
        goal = self.agents[agent].goal
        h[goal] = 0
        if self._extra[agent].get(self.voxel_node(low)):  # the landing exists
            reach = air < UNREACHABLE
            h[: self.n_voxels][reach] = air[reach] + self.timing.land_ticks
        start = self.agents[agent].start
        if start != goal and self._extra[agent].get(start):
            top = self.voxel_node((*d.start_cell, self.band.takeoff_layer))
            if h[top] < UNREACHABLE:
                h[start] = h[top] + self.timing.takeoff_ticks
        return h

    def column_problem(self, agent: int) -> str | None:
        """Why the drone cannot take off or land at all (an obstacle in a pad column), or None."""
        d = self.drones[agent]
        if not self._extra[agent].get(self.agents[agent].start) and d.start_cell != d.goal_cell:
            return f"its climb column above the start pad {d.start_cell} is blocked or outside the cruise layers"
        low = self.voxel_node((*d.goal_cell, self.band.landing_layer))
        if not self._extra[agent].get(low) and d.start_cell != d.goal_cell:
            return f"its descent column above the goal pad {d.goal_cell} is blocked or outside the cruise layers"
        return None


@dataclass(frozen=True)
class FleetSolution:
    """Timed paths of the agents of a problem, and the agents that got none.

    Attributes
    ----------
    strategy : str
        ``"prioritized"`` or ``"cbs"``.
    paths : dict
        agent index -> AgentPath.
    failures : dict
        agent index -> the failed search (:class:`~uavplan.fleet.spacetime.search.SpaceTimeResult`).
    optimal : bool
        True when the sum of arrival times is proved least (CBS that finished, or whose
        lower bound met the best plan found); False otherwise.
    message : str
        What happened, in words (which limit stopped CBS, whose plan is returned).
    order : tuple
        Planning order of the agents (prioritized planning).
    stats : dict
        ``time_s``, ``expanded`` (low-level states), ``orders_tried``, ``nodes`` (CBS),
        ``lower_bound`` (CBS), ``merges`` (CBS's meta-agents formed), ``joint_reused``
        (CBS's meta-agent plans reused for equal constraints), ``pruned_by_limit``
        (CBS's children dropped because a low-level search stopped at its limit) ...
    """

    strategy: str
    paths: dict
    failures: dict
    optimal: bool = False
    message: str = ""
    order: tuple = ()
    stats: dict = field(default_factory=dict)

    @property
    def sum_of_costs(self) -> int:
        """Sum of the arrival times of the agents with a path [ticks]."""
        return sum(p.arrival for p in self.paths.values())

    @property
    def makespan(self) -> int:
        """Latest arrival [ticks]."""
        return max((p.arrival for p in self.paths.values()), default=0)

    @property
    def complete(self) -> bool:
        return not self.failures
