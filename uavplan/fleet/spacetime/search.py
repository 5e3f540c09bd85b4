"""Space-time A*: one agent's fastest path among the timed paths of others (beyond the thesis).

The search runs over states ``(node, tick)``; every action of the model
(:class:`~uavplan.fleet.spacetime.model.SpaceTimeProblem`) is an edge that costs its ticks, so
the cost of a path is its arrival time. Three kinds of company:

* ``reservations`` (:class:`~uavplan.fleet.spacetime.conflicts.ReservationTable`): the paths of
  agents planned before, never to be met (prioritized planning; also agents parked for
  ever);
* ``constraints`` (:class:`Constraints`): actions this agent may not start at given ticks
  (the constraints of a CBS node);
* ``avoid`` (:class:`~uavplan.fleet.spacetime.conflicts.AvoidanceTable`): paths met as rarely as
  possible among the fastest ones (CBS's tie-break).

The heuristic is the agent's exact arrival time alone in the map
(:meth:`~uavplan.fleet.spacetime.model.SpaceTimeProblem.heuristic`), which is consistent, so the
first goal state taken off the open list is optimal. The goal counts only when the agent
can stay there for good: no constraint and no reservation meets it there later.

After the last tick at which anything is reserved or constrained, the world no longer
changes, so states later than that are merged by node; the search space is finite and
an agent with no path is reported (``found=False``) instead of searched for ever.

Examples
--------
>>> import numpy as np
>>> from uavplan.fleet.spacetime.model import GridProblem
>>> from uavplan.fleet.spacetime.conflicts import ReservationTable
>>> p = GridProblem(np.zeros((3, 2), bool), [(0, 0), (2, 0)], [(2, 0), (0, 0)])
>>> first = spacetime_astar(p, 0).path
>>> table = ReservationTable(p); table.add_path(first)
>>> second = spacetime_astar(p, 1, reservations=table)
>>> first.arrival, second.path.arrival, [p.xy(n) for n in second.path.nodes()]
(2, 4, [(2, 0), (2, 1), (1, 1), (0, 1), (0, 0)])
"""

from __future__ import annotations

import heapq
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from uavplan.fleet.spacetime.model import UNREACHABLE, Action, AgentPath

#: default bound on the states one search takes off its open list
MAX_EXPANSIONS = 200_000


@dataclass(frozen=True)
class Constraints:
    """Actions one agent may not start at given ticks (CBS).

    Attributes
    ----------
    forbidden : dict
        tick -> frozenset of action uids not to start at that tick.
    goal_wait_until : int
        The agent may not be parked on its goal during any tick up to this one (-1: none).
    horizon : int
        The latest constrained tick (0 when there is none).
    """

    forbidden: dict = field(default_factory=dict)
    goal_wait_until: int = -1
    horizon: int = 0

    def adding(self, t0: int, action: Action, goal: int) -> Constraints:
        """A copy that also forbids starting ``action`` at tick ``t0``."""
        forbidden = dict(self.forbidden)
        forbidden[t0] = forbidden.get(t0, frozenset()) | {action.uid}
        goal_wait = self.goal_wait_until
        if action.kind == "wait" and action.src == goal:
            goal_wait = max(goal_wait, t0)
        return Constraints(forbidden, goal_wait, max(self.horizon, t0))

    def __len__(self) -> int:
        return sum(len(v) for v in self.forbidden.values())


@dataclass(frozen=True)
class SpaceTimeResult:
    """A path, or why there is none.

    Attributes
    ----------
    found : bool
    path : AgentPath or None
    reason : str or None
        ``"unreachable"`` (no path even alone), ``"blocked"`` (the others close every
        path), ``"limit"`` (the search stopped after ``max_expansions`` states).
    message : str
    n_expanded : int
        States taken off the open list.
    blockers : tuple
        Agents whose reservations cut the search most often, most first.
    """

    found: bool
    path: AgentPath | None = None
    reason: str | None = None
    message: str = ""
    n_expanded: int = 0
    blockers: tuple = ()


def spacetime_astar(problem: Any, agent: int, *, reservations: Any = None, constraints: Constraints | None = None,
                    avoid: Any = None, max_expansions: int = MAX_EXPANSIONS) -> SpaceTimeResult:
    """The agent's earliest arrival among reservations and under constraints (see the module notes).

    Parameters
    ----------
    problem : SpaceTimeProblem
    agent : int
        Index into ``problem.agents``.
    reservations : ReservationTable, optional
    constraints : Constraints, optional
    avoid : AvoidanceTable, optional
    max_expansions : int

    Returns
    -------
    SpaceTimeResult
    """
    spec = problem.agents[agent]
    h = problem.heuristic(agent)
    start, goal = spec.start, spec.goal
    name = spec.name
    if h[start] >= UNREACHABLE:
        return SpaceTimeResult(False, reason="unreachable",
                               message=f"{name!r} cannot reach its goal even alone in the map")
    parked = problem.wait(goal)
    parked_seg = parked.segments[0]
    if reservations is not None:
        other = reservations.forever_blocker(parked_seg)
        if other is not None:
            return SpaceTimeResult(False, reason="blocked", blockers=(problem.agents[other].name,),
                                   message=f"{name!r}: its goal is too close to where "
                                   f"{problem.agents[other].name!r} stays for good")
    forbidden = constraints.forbidden if constraints is not None else {}
    goal_wait_until = constraints.goal_wait_until if constraints is not None else -1
    t_cap = 1 + max(reservations.horizon if reservations is not None else 0,
                    constraints.horizon if constraints is not None else 0,
                    avoid.horizon if avoid is not None else 0)
    blocking = reservations.blocking if reservations is not None else None
    count = avoid.count if avoid is not None else None
    actions = problem.actions

    h0 = int(h[start])
    open_heap = [(h0, 0, h0, 0, start, 0)]
    best: dict = {(start, 0): (0, 0)}
    parent: dict = {(start, 0): None}
    closed: set = set()
    blockers: Counter = Counter()
    seq = 0
    expanded = 0
    while open_heap:
        _f, c, _h, _s, node, t = heapq.heappop(open_heap)
        key = (node, t if t < t_cap else t_cap)
        if key in closed:
            continue
        closed.add(key)
        expanded += 1
        if node == goal and t > goal_wait_until and (
                reservations is None or reservations.goal_blocker(parked_seg, t) is None):
            return SpaceTimeResult(True, path=_walk_back(agent, parent, key, t, parked), n_expanded=expanded)
        if expanded >= max_expansions:
            return SpaceTimeResult(False, reason="limit", n_expanded=expanded, blockers=_top(problem, blockers),
                                   message=f"{name!r}: the space-time search stopped after {expanded} states")
        banned = forbidden.get(t)
        for act in actions(agent, node):
            if banned is not None and act.uid in banned:
                continue
            if blocking is not None:
                hit = None
                for k, seg in enumerate(act.segments):
                    hit = blocking(seg, t + k)
                    if hit is not None:
                        break
                if hit is not None:
                    blockers[hit] += 1
                    continue
            t2 = t + act.ticks
            dst = act.dst
            key2 = (dst, t2 if t2 < t_cap else t_cap)
            if key2 in closed:
                continue
            h2 = h[dst]
            if h2 >= UNREACHABLE:
                continue
            c2 = c
            if count is not None:
                for k, seg in enumerate(act.segments):
                    c2 += count(seg, t + k)
            old = best.get(key2)
            if old is not None and old <= (t2, c2):
                continue
            best[key2] = (t2, c2)
            parent[key2] = (key, act, t)
            seq += 1
            h2 = int(h2)
            heapq.heappush(open_heap, (t2 + h2, c2, h2, seq, dst, t2))
    reason = "blocked" if blockers else "unreachable"
    return SpaceTimeResult(False, reason=reason, n_expanded=expanded, blockers=_top(problem, blockers),
                           message=f"{name!r}: no timed path to its goal is left by the others"
                           if blockers else f"{name!r}: no timed path to its goal under the constraints")


def _walk_back(agent: int, parent: dict, key: tuple, arrival: int, parked: Action) -> AgentPath:
    steps = []
    while parent[key] is not None:
        key, act, t0 = parent[key]
        steps.append((t0, act))
    steps.reverse()
    return AgentPath(agent, tuple(steps), arrival, parked)


def _top(problem: Any, blockers: Counter) -> tuple:
    return tuple(problem.agents[a].name for a, _n in blockers.most_common())
