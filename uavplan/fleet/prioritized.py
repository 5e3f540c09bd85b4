"""Prioritized planning in space and time (beyond the thesis, Reibán 2021, section VI-C).

The thesis plans drone by drone and makes each earlier route a permanent obstacle. Here
the drones are still planned one after the other, but each with space-time A*
(:func:`~uavplan.fleet.spacetime.search.spacetime_astar`) against a reservation table of
the earlier *timed* paths: a later drone may use the same air as an earlier one, at
another time. A drone that gets no path stays on its start pad (and is reserved there for
ever). When the given order leaves drones without a path, other orders are tried, a
bounded number (:func:`uavplan.fleet.order.candidate_orders`: each failed drone first,
all failed first, then seeded random orders); the best attempt plans the most agents,
then has the least sum of arrival times.

Prioritized planning is fast but neither complete nor optimal: an early agent that parks
on a later agent's way can block it whatever the later one does.

Examples
--------
>>> import numpy as np
>>> from uavplan.fleet.spacetime.model import GridProblem
>>> blocked = np.ones((5, 2), bool); blocked[:, 0] = False; blocked[2, 1] = False
>>> p = GridProblem(blocked, [(1, 0), (0, 0)], [(3, 0), (4, 0)])   # libMultiRobotPlanning simple1b
>>> first = prioritized(p, try_orders=0)
>>> first.sum_of_costs, sorted(first.failures)    # the first agent parks in the second one's way
(2, [1])
>>> retried = prioritized(p)
>>> retried.sum_of_costs, retried.order, retried.failures
(8, (1, 0), {})
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.fleet.order import candidate_orders
from uavplan.fleet.spacetime.conflicts import ReservationTable
from uavplan.fleet.spacetime.model import FleetSolution
from uavplan.fleet.spacetime.search import MAX_EXPANSIONS, spacetime_astar

#: reasons of a failed search that another order might cure
ORDER_DEPENDENT = ("blocked", "limit")


def prioritized(problem: Any, order: Sequence[int] | None = None, *, try_orders: int = 10, seed: int = 0,
                max_expansions: int = MAX_EXPANSIONS, time_limit_s: float | None = None) -> FleetSolution:
    """Plan the agents one after the other in space and time.

    Parameters
    ----------
    problem : SpaceTimeProblem
    order : sequence of int, optional
        Agent indices, highest priority first (default: as given).
    try_orders : int
        When some agents fail, try up to this many other orders (0: the given order only).
    seed : int
        Seeds the random orders.
    max_expansions : int
        Bound on the states of each agent's search.
    time_limit_s : float, optional
        No new order is started after this many seconds.

    Returns
    -------
    FleetSolution
        ``optimal`` is always False (prioritized planning proves nothing).
    """
    t_start = time.perf_counter()
    n = problem.n_agents
    base = tuple(range(n)) if order is None else tuple(int(a) for a in order)
    if sorted(base) != list(range(n)):
        raise InvalidInputError(f"order {list(base)} must list every agent index 0..{n - 1} exactly once")
    if try_orders < 0:
        raise InvalidInputError(f"try_orders must be 0 or more, got {try_orders}")
    best = plan_in_order(problem, base, max_expansions)
    tried = 1
    expanded = best.stats["expanded"]
    if try_orders and best.failures:
        failed = [a for a in base if a in best.failures and best.failures[a].reason in ORDER_DEPENDENT]
        for candidate in candidate_orders(base, failed, try_orders, np.random.default_rng(seed)):
            if time_limit_s is not None and time.perf_counter() - t_start > time_limit_s:
                break
            attempt = plan_in_order(problem, candidate, max_expansions)
            tried += 1
            expanded += attempt.stats["expanded"]
            if score(attempt) > score(best):
                best = attempt
            if not best.failures:
                break
    message = (f"all {n} agents planned" if not best.failures else
               f"{len(best.failures)} of {n} agents got no path after {tried} order(s)")
    return FleetSolution("prioritized", best.paths, best.failures, False, message, best.order,
                         {"orders_tried": tried, "expanded": expanded, "time_s": time.perf_counter() - t_start})


def plan_in_order(problem: Any, order: Sequence[int], max_expansions: int = MAX_EXPANSIONS) -> FleetSolution:
    """Prioritized planning in ``order``; an agent that gets no path stays on its start for good.

    The agents planned before a failed one did not know it would stay, so when an agent
    fails the pass is repeated with every failed agent on its start from the beginning
    (the others plan round it), until a pass adds no new failure.
    """
    failures: dict = {}
    expanded = 0
    while True:
        table = ReservationTable(problem)
        for a in failures:
            table.add_forever(problem.wait(problem.agents[a].start).segments[0], 0, a)
        paths, new = {}, {}
        for a in order:
            if a in failures:
                continue
            r = spacetime_astar(problem, a, reservations=table, max_expansions=max_expansions)
            expanded += r.n_expanded
            if r.found:
                paths[a] = r.path
                table.add_path(r.path)
            else:
                new[a] = r
                table.add_forever(problem.wait(problem.agents[a].start).segments[0], 0, a)
        failures.update(new)
        if not new or all(paths_safe_from(problem, paths, a) for a in new):
            break
    return FleetSolution("prioritized", paths, failures, False, "", tuple(order), {"expanded": expanded})


def paths_safe_from(problem: Any, paths: dict, agent: int) -> bool:
    """Whether no path meets ``agent`` standing on its start for good."""
    table = ReservationTable(problem)
    table.add_forever(problem.wait(problem.agents[agent].start).segments[0], 0, agent)
    return all(table.blocking(seg, t) is None for p in paths.values() for t, (_t0, _a, seg) in enumerate(p.per_tick())
               ) and all(table.forever_blocker(p.parked.segments[0]) is None for p in paths.values())


def score(solution: FleetSolution) -> tuple[int, int]:
    """Agents planned (more is better), then minus the sum of arrival times (less is better)."""
    return len(solution.paths), -solution.sum_of_costs
