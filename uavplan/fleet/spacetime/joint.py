"""Joint space-time A*: the least sum of arrival times of a few agents planned together.

The low level of a *meta-agent* of conflict-based search (Sharon et al. 2012, *Meta-agent
conflict-based search*): the agents of a group move at once, one tick at a time, over
the joint state (each agent's node, or the action it is in the middle of and how far,
or *done*: parked on its goal for good). During a tick every agent that stands on a node
starts one of its actions (a wait included) or, on its goal, finishes; the others go on
with their actions. A tick costs the number of agents not done, so the cost of a joint
path is the sum of the agents' arrival times, as in
:func:`~uavplan.fleet.spacetime.search.spacetime_astar`.

Two agents of the group may never be in conflict under the problem's rule during a tick
(their :class:`~uavplan.fleet.spacetime.model.Segment` compared by ``problem.rule.conflict``,
a finished agent by its parked segment), which is the test
:func:`~uavplan.fleet.spacetime.conflicts.conflicts_between` applies to the finished plan; each
agent also keeps its own CBS constraints and never meets a reservation, as in the
single-agent search.

The heuristic is the sum of the agents' exact single-agent arrival times from where they
are (the time left of a running action plus the distance from its end), which is
consistent: in one tick each term drops by at most the 1 tick that agent costs, and
finishing costs nothing and needs the term to be 0. So the first state with every agent
done taken off the open list is optimal. After the last tick at which anything is
reserved or constrained, states are merged by the agents' places alone (the world no
longer changes), so the search space is finite.

Operator decomposition (Standley 2010, *Finding optimal solutions to cooperative
pathfinding problems*): a tick is chosen one member at a time, each choice an entry of the
open list of its own (the members chosen so far at their new places with their tick's
segments, the others where they were), so a joint state does not generate every
combination of its members' actions at once, only those whose first choices stay cheap.
Each choice costs what that member's tick costs and changes only its own term of the
heuristic, by at most that cost, so the heuristic stays consistent over the intermediate
entries too; only whole joint states are merged and closed, and the first joint state
taken off the list is still reached at its least cost. A member's option is checked
against the earlier members' segments only when the box of all its options comes within
the rule's margin of them (the broad phase of
:func:`~uavplan.fleet.spacetime.conflicts.conflicts_between`, which no conflict escapes).
Among entries of equal ``f``, the one with the smaller heuristic (further on) is taken
first, then the one meeting the other agents less (``avoid``).

Examples
--------
Two agents swapping ends of a corridor with one side pocket: one must step aside.

>>> import numpy as np
>>> from uavplan.fleet.spacetime.model import GridProblem
>>> blocked = np.ones((3, 2), bool); blocked[:, 0] = False; blocked[1, 1] = False
>>> r = joint_astar(GridProblem(blocked, [(0, 0), (2, 0)], [(2, 0), (0, 0)]), [0, 1])
>>> r.found, r.cost, sorted(p.arrival for p in r.paths.values())
(True, 7, [3, 4])
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from uavplan.fleet.spacetime.model import UNREACHABLE, AgentPath

#: default bound on the joint states one search takes off its open list
JOINT_MAX_EXPANSIONS = 50_000

_DONE = -1
_FINISH = "finish"


@dataclass(frozen=True)
class JointResult:
    """Paths of a group of agents, or why there are none.

    Attributes
    ----------
    found : bool
    paths : dict
        agent -> :class:`~uavplan.fleet.spacetime.model.AgentPath` (empty when not found).
    cost : int
        Sum of the agents' arrival times [ticks].
    reason : str or None
        ``"unreachable"`` (an agent cannot arrive even alone), ``"blocked"`` (no joint
        plan under the constraints and reservations), ``"limit"`` (the search stopped after
        ``max_expansions`` states or at the deadline).
    message : str
    n_expanded : int
        Joint states taken off the open list.
    """

    found: bool
    paths: dict = field(default_factory=dict)
    cost: int = 0
    reason: str | None = None
    message: str = ""
    n_expanded: int = 0


def joint_astar(problem: Any, agents: Sequence[int], *, reservations: Any = None, constraints: dict | None = None,
                avoid: Any = None, max_expansions: int = JOINT_MAX_EXPANSIONS,
                deadline: float | None = None) -> JointResult:
    """The group's least sum of arrival times, its members never in conflict (see the module notes).

    Parameters
    ----------
    problem : SpaceTimeProblem
    agents : sequence of int
        The members of the group (indices into ``problem.agents``).
    reservations : ReservationTable, optional
        Segments never to be met (agents parked for ever).
    constraints : dict, optional
        agent -> :class:`~uavplan.fleet.spacetime.search.Constraints` of the members.
    avoid : AvoidanceTable, optional
        The other agents' paths, met as rarely as possible among the cheapest joint paths.
    max_expansions : int
        Bound on the joint states taken off the open list.
    deadline : float, optional
        A :func:`time.perf_counter` value after which the search gives up (``reason="limit"``).

    Returns
    -------
    JointResult
    """
    members = list(agents)
    n = len(members)
    specs = [problem.agents[a] for a in members]
    hs = [problem.heuristic_list(a) for a in members]
    for spec, h in zip(specs, hs):
        if h[spec.start] >= UNREACHABLE:
            return JointResult(False, reason="unreachable",
                               message=f"{spec.name!r} cannot reach its goal even alone in the map")
    parked = [problem.wait(s.goal) for s in specs]
    parked_seg = [p.segments[0] for p in parked]
    if reservations is not None:
        for spec, seg in zip(specs, parked_seg):
            other = reservations.forever_blocker(seg)
            if other is not None:
                return JointResult(False, reason="blocked", message=f"{spec.name!r}: its goal is too close to "
                                   f"where {problem.agents[other].name!r} stays for good")
    constraints = constraints or {}
    cons = [constraints.get(a) for a in members]
    forbidden = [c.forbidden if c is not None else {} for c in cons]
    goal_wait = [c.goal_wait_until if c is not None else -1 for c in cons]
    # the avoidance table only breaks ties: states after the last reservation or constraint are merged
    # by places even while it still changes (its counts then come from the first path that got there)
    t_cap = 1 + max([reservations.horizon if reservations is not None else 0]
                    + [c.horizon for c in cons if c is not None])
    blocking = reservations.blocking if reservations is not None else None
    count = avoid.count if avoid is not None else None
    conflict = problem.rule.conflict
    memo: dict = {}

    def options(i: int, place: Any, t: int) -> list:
        """(next place, segment, cost, heuristic after, avoidance count, what starts) of agent i during tick t."""
        key = (i, place, t if t < t_cap else t_cap)
        out = memo.get(key)
        if out is not None:
            return out
        h = hs[i]
        if place == _DONE:
            out = [(_DONE, parked_seg[i], 0, 0, 0, None)]
        elif isinstance(place, tuple):
            act, k = place
            seg = act.segments[k]
            out = []
            if blocking is None or blocking(seg, t) is None:
                nxt = act.dst if k + 1 == act.ticks else (act, k + 1)
                out.append((nxt, seg, 1, act.ticks - k - 1 + h[act.dst], count(seg, t) if count else 0, None))
        else:
            out = []
            spec = specs[i]
            if place == spec.goal and t > goal_wait[i] and (
                    reservations is None or reservations.goal_blocker(parked_seg[i], t) is None):
                out.append((_DONE, parked_seg[i], 0, 0, 0, _FINISH))
            banned = forbidden[i].get(t)
            for act in problem.actions(members[i], place):
                if banned is not None and act.uid in banned:
                    continue
                seg = act.segments[0]
                if blocking is not None and blocking(seg, t) is not None:
                    continue
                h2 = h[act.dst]
                if h2 >= UNREACHABLE:
                    continue
                nxt = act.dst if act.ticks == 1 else (act, 1)
                out.append((nxt, seg, 1, act.ticks - 1 + h2, count(seg, t) if count else 0, act))
        memo[key] = out
        return out

    boxes: dict = {}
    reaches: dict = {}
    margin = tuple(m - 1e-9 for m in problem.rule.margin)

    def seg_box(seg: Any) -> tuple:
        b = boxes.get(seg.uid)
        if b is None:
            b = boxes[seg.uid] = seg.box()
        return b

    def reach(i: int, place: Any, t: int) -> tuple:
        """The box that holds every segment of agent i's options during tick t."""
        key = (i, place, t if t < t_cap else t_cap)
        r = reaches.get(key)
        if r is None:
            bs = [seg_box(o[1]) for o in options(i, place, t)]
            r = reaches[key] = (tuple(min(b[0][ax] for b in bs) for ax in range(3)),
                                tuple(max(b[1][ax] for b in bs) for ax in range(3)))
        return r

    def apart(box: tuple, lo: tuple, hi: tuple) -> bool:
        """Whether a segment's box is at least the rule's margin from the box (lo, hi) along some axis
        (then no segment inside that box conflicts with it; the broad phase of ``conflicts_between``)."""
        blo, bhi = box
        for ax in range(3):
            if blo[ax] - hi[ax] >= margin[ax] or lo[ax] - bhi[ax] >= margin[ax]:
                return True
        return False

    def hplace(i: int, place: Any) -> int:
        """Agent i's heuristic where it is: 0 when done, the rest of a running action plus the distance after."""
        if place == _DONE:
            return 0
        if isinstance(place, tuple):
            act, k = place
            return act.ticks - k + hs[i][act.dst]
        return hs[i][place]

    def grow(i: int, places: tuple, segs: tuple, starts: tuple, g: int, c: int, hh: int, t: int,
             pkey: tuple) -> None:
        """Choose agent i's option for tick t (operator decomposition); push what comes of it."""
        opts = options(i, places[i], t)
        h_before = hplace(i, places[i])
        last = i + 1 == n
        if segs:  # the broad phase: only the members chosen before whose segment comes near any option
            lo, hi = reach(i, places[i], t)
            near = [prev for prev in segs if not apart(seg_box(prev), lo, hi)]
        else:
            near = ()
        for o in opts:
            seg = o[1]
            if near and any(conflict(seg, prev) for prev in near):
                continue
            pl = places[:i] + (o[0],) + places[i + 1:]
            g2, c2, h2 = g + o[2], c + o[4], hh - h_before + o[3]
            what = starts + (o[5],)
            if last:  # a whole tick chosen: a joint state at t + 1
                t2 = t + 1
                key2 = (pl, t2 if t2 < t_cap else t_cap)
                if key2 in closed:
                    continue
                old = best.get(key2)
                if old is not None and old <= (g2, c2):
                    continue
                best[key2] = (g2, c2)
                parent[key2] = (pkey, t, what)
                push(g2 + h2, c2, h2, g2, 0, pl, t2, None, (), ())
            else:
                n_next = len(options(i + 1, pl[i + 1], t))
                if n_next == 0:
                    continue
                if n_next == 1:  # nothing to choose for the next agent: go on at once
                    grow(i + 1, pl, segs + (seg,), what, g2, c2, h2, t, pkey)
                    continue
                push(g2 + h2, c2, h2, g2, i + 1, pl, t, pkey, segs + (seg,), what)

    seq = 0

    def push(f: int, c: int, h: int, g: int, i: int, places: tuple, t: int, pkey: Any, segs: tuple,
             starts: tuple) -> None:
        nonlocal seq
        seq += 1
        heapq.heappush(open_heap, (f, h, c, seq, g, i, places, t, pkey, segs, starts))

    start = tuple(s.start for s in specs)
    h0 = sum(hs[i][s.start] for i, s in enumerate(specs))
    # open entries (f, count, h, seq, g, next agent to choose, places, tick, parent state, segments, starts):
    # a joint state when the next agent is 0, else a tick chosen for the first agents only
    open_heap = [(h0, 0, h0, 0, 0, 0, start, 0, None, (), ())]
    best: dict = {(start, 0): (0, 0)}
    parent: dict = {(start, 0): None}
    closed: set = set()
    expanded = popped = 0
    while open_heap:
        _f, hh, c, _s, g, i, places, t, pkey, segs, starts = heapq.heappop(open_heap)
        popped += 1
        if i == 0:
            key = (places, t if t < t_cap else t_cap)
            if key in closed:
                continue
            closed.add(key)
            expanded += 1
            if all(p == _DONE for p in places):
                paths = _walk_back(members, parent, key, parked)
                return JointResult(True, paths, g, n_expanded=expanded)
            pkey = key
        if expanded >= max_expansions or (deadline is not None and popped % 64 == 0
                                          and time.perf_counter() > deadline):
            return JointResult(False, reason="limit", n_expanded=expanded,
                               message=f"agents {[s.name for s in specs]}: the joint space-time search stopped "
                               f"after {expanded} states")
        grow(i, places, segs, starts, g, c, hh, t, pkey)
    return JointResult(False, reason="blocked", n_expanded=expanded,
                       message=f"agents {[s.name for s in specs]}: no joint timed path to their goals is left")


def _walk_back(members: list, parent: dict, key: tuple, parked: list) -> dict:
    """The members' paths from the parent links of the final joint state."""
    steps: list[list] = [[] for _ in members]
    arrival = [0] * len(members)
    while parent[key] is not None:
        key, t, starts = parent[key]
        for i, what in enumerate(starts):
            if what is _FINISH:
                arrival[i] = t
            elif what is not None:
                steps[i].append((t, what))
    return {a: AgentPath(a, tuple(reversed(steps[i])), arrival[i], parked[i]) for i, a in enumerate(members)}
