"""Conflict-based search: the least sum of arrival times in space and time (beyond the thesis).

Sharon, Stern, Felner and Sturtevant (2015), *Conflict-based search for optimal
multi-agent pathfinding*, Artificial Intelligence 219. The high level searches a tree of
constraint sets, cheapest first; each node has one timed path per agent, the fastest under
that agent's constraints (:func:`~uavplan.fleet.spacetime.search.spacetime_astar`). The
earliest conflict of a node (:func:`~uavplan.fleet.spacetime.conflicts.conflicts_between`) is
split in two children: in one, the first agent may not start the action it was doing at
that tick when it did; in the other, the second agent may not. Every conflict-free
solution keeps one of the two, so the first conflict-free node taken off the open list
is optimal for the sum of arrival times on the discretised model.

With the drones' separation rule a conflict is between two *actions* (a move, a hover, a
take-off column), not two cells, and the constraints forbid actions (start tick, action),
which keeps the split sound for any conflict the rule reports.

Three classic improvements (Boyarski et al. 2015, *ICBS*): the low level breaks ties
towards paths that meet the other agents least (a conflict-avoidance table); among the
first few conflicts of a node, CBS splits on a *cardinal* one (both children dearer) if
there is one, else a semi-cardinal one, which raises the lower bound fastest; and a child
whose new path costs the same as its parent's with fewer conflicts replaces the parent's
path instead of branching (the *bypass*).

Limits: after ``time_limit_s`` or ``node_limit`` high-level nodes, CBS returns the best
conflict-free plan it knows (a conflict-free node it generated, or the prioritized plan it
started from) with ``optimal=False`` and a message that says so and gives the lower bound.

Examples
--------
>>> import numpy as np
>>> from uavplan.fleet.spacetime.model import GridProblem
>>> blocked = np.ones((5, 2), bool); blocked[:, 0] = False; blocked[2, 1] = False
>>> s = cbs(GridProblem(blocked, [(0, 0), (1, 0)], [(4, 0), (3, 0)]))   # libMultiRobotPlanning simple1
>>> s.sum_of_costs, s.optimal
(8, True)
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass
from typing import Any

from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.conflicts import AvoidanceTable, ReservationTable, conflicts_between
from uavplan.fleet.spacetime.model import UNREACHABLE, FleetSolution
from uavplan.fleet.spacetime.search import MAX_EXPANSIONS, Constraints, spacetime_astar

_NO_CONSTRAINTS = Constraints()
#: how many of a node's earliest conflicts are tried for a cardinal one
CANDIDATES = 4


@dataclass
class _Node:
    cost: int
    paths: dict
    constraints: dict
    conflicts: list


def cbs(problem: Any, *, time_limit_s: float = 10.0, node_limit: int = 20_000,
        max_expansions: int = MAX_EXPANSIONS, incumbent: FleetSolution | None = None, try_orders: int = 10,
        seed: int = 0) -> FleetSolution:
    """Optimal timed paths for all agents (sum of arrival times), within limits.

    Parameters
    ----------
    problem : SpaceTimeProblem
    time_limit_s : float
        Wall-clock budget [s], the prioritized start included.
    node_limit : int
        Most high-level nodes to expand.
    max_expansions : int
        Bound on each low-level search.
    incumbent : FleetSolution, optional
        A known conflict-free plan (default: :func:`~uavplan.fleet.prioritized.prioritized`
        with ``try_orders`` and ``seed``); returned when CBS stops early and finds nothing better.

    Returns
    -------
    FleetSolution
        ``optimal`` True when CBS finished (or its lower bound reached the incumbent's
        cost); agents that cannot reach their goal even alone are in ``failures``.
    """
    t_start = time.perf_counter()
    deadline = t_start + time_limit_s
    if incumbent is None:
        incumbent = prioritized(problem, try_orders=try_orders, seed=seed, max_expansions=max_expansions,
                                time_limit_s=time_limit_s / 2)
    stats = {"nodes": 0, "generated": 1, "expanded": 0, "bypasses": 0, "lower_bound": 0}

    # agents that cannot arrive even alone stay on their pads; they are hard obstacles for the others
    static = ReservationTable(problem)
    failures: dict = {}
    root_paths: dict = {}
    for a in range(problem.n_agents):
        if problem.single_agent_cost(a) >= UNREACHABLE:
            failures[a] = spacetime_astar(problem, a)  # says why at once
            static.add_forever(problem.wait(problem.agents[a].start).segments[0], 0, a)
    for a in range(problem.n_agents):
        if a in failures:
            continue
        r = spacetime_astar(problem, a, reservations=static, avoid=AvoidanceTable(problem, list(root_paths.values())),
                            max_expansions=max_expansions)
        stats["expanded"] += r.expanded
        if r.found:
            root_paths[a] = r.path
        else:
            failures[a] = r
    agents = set(root_paths)

    def best_known(reason: str, lower: int) -> FleetSolution:
        stats["lower_bound"] = lower
        stats["time_s"] = time.perf_counter() - t_start
        found = incumbent
        head = f"CBS stopped: {reason}; lower bound {lower} ticks"
        if found is not None and set(found.paths) >= agents:
            msg = f"{head}; returning the best plan found ({found.strategy}, sum of costs {found.sum_of_costs})"
        else:
            msg = f"{head}; no conflict-free plan for every agent was found, returning the prioritized plan"
        return FleetSolution(found.strategy if found is not None else "cbs", found.paths, found.failures, False,
                             msg, found.order, {**found.stats, **stats, "stopped": reason})

    incumbent_cost = incumbent.sum_of_costs if set(incumbent.paths) >= agents else None
    root = _Node(sum(p.arrival for p in root_paths.values()), root_paths, {},
                 conflicts_between(problem, root_paths))
    seq = itertools.count()
    open_heap = [(root.cost, len(root.conflicts), next(seq), root)]
    while open_heap:
        cost, _n, _s, node = heapq.heappop(open_heap)
        stats["lower_bound"] = cost
        if incumbent_cost is not None and cost >= incumbent_cost:
            stats["time_s"] = time.perf_counter() - t_start
            return FleetSolution(incumbent.strategy, incumbent.paths, {**failures, **incumbent.failures}, True,
                                 f"optimal: CBS's lower bound {cost} reached the cost of the {incumbent.strategy} "
                                 f"plan", incumbent.order, {**incumbent.stats, **stats})
        if not node.conflicts:
            stats["time_s"] = time.perf_counter() - t_start
            return FleetSolution("cbs", node.paths, failures, True,
                                 f"optimal: CBS found a conflict-free plan after {stats['nodes']} nodes", (), stats)
        if stats["nodes"] >= node_limit:
            return best_known(f"node limit of {node_limit} reached", cost)
        if time.perf_counter() > deadline:
            return best_known(f"time limit of {time_limit_s:g} s reached after {stats['nodes']} nodes", cost)
        stats["nodes"] += 1
        avoid: dict = {}
        # split on a cardinal conflict (both children dearer) if one of the first few is; else semi-cardinal
        chosen, chosen_rank, bypassed = None, -1, False
        for t, a, b in _candidates(node.conflicts, CANDIDATES):
            kids = [(x, *_replan(problem, node, x, t, static, avoid, max_expansions, stats)) for x in (a, b)]
            rank = 0
            for x, _cons, r in kids:
                dearer = not r.found or r.path.arrival > node.paths[x].arrival
                rank += dearer
                if not dearer:  # same cost: a bypass if it also has fewer conflicts
                    paths = {**node.paths, x: r.path}
                    conflicts = _updated(problem, node.conflicts, paths, x)
                    if len(conflicts) < len(node.conflicts):
                        node.paths, node.conflicts = paths, conflicts
                        stats["bypasses"] += 1
                        bypassed = True
                        break
            if bypassed:
                break
            if rank > chosen_rank:
                chosen, chosen_rank = kids, rank
            if rank == 2:
                break
        if bypassed:
            heapq.heappush(open_heap, (node.cost, len(node.conflicts), next(seq), node))
            continue
        for x, cons, r in chosen:
            if not r.found:
                continue
            paths = {**node.paths, x: r.path}
            conflicts = _updated(problem, node.conflicts, paths, x)
            child_cost = node.cost - node.paths[x].arrival + r.path.arrival
            child = _Node(child_cost, paths, {**node.constraints, x: cons}, conflicts)
            if not conflicts and (incumbent_cost is None or child_cost < incumbent_cost):
                incumbent = FleetSolution("cbs", paths, failures, False, "", (), {})
                incumbent_cost = child_cost
            stats["generated"] += 1
            heapq.heappush(open_heap, (child.cost, len(child.conflicts), next(seq), child))
    return best_known("every branch ran out of paths", stats["lower_bound"])


def _replan(problem: Any, node: _Node, x: int, t: int, static: Any, avoid: dict, max_expansions: int,
            stats: dict) -> tuple:
    """Agent x's best path when it may not do what it did at tick t: (its constraints, the search result).

    ``avoid`` caches the avoidance table of the other agents' paths, per agent, for this node.
    """
    t0, act, _seg = node.paths[x].at(t)
    cons = node.constraints.get(x, _NO_CONSTRAINTS).adding(t0, act, problem.agents[x].goal)
    if x not in avoid:
        avoid[x] = AvoidanceTable(problem, [p for y, p in node.paths.items() if y != x])
    r = spacetime_astar(problem, x, reservations=static, constraints=cons, avoid=avoid[x],
                        max_expansions=max_expansions)
    stats["expanded"] += r.expanded
    return cons, r


def _candidates(conflicts: list, k: int) -> list:
    """The earliest conflicts, at most one per pair of agents, at most ``k``."""
    out, pairs = [], set()
    for c in conflicts:
        if (c[1], c[2]) not in pairs:
            pairs.add((c[1], c[2]))
            out.append(c)
            if len(out) == k:
                break
    return out


def _updated(problem: Any, conflicts: list, paths: dict, x: int) -> list:
    """The conflicts after agent x's path changed: the others' as before, x's recomputed."""
    return sorted([c for c in conflicts if x not in c[1:]] + conflicts_between(problem, paths, among=[x]))
