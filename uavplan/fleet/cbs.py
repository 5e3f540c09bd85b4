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

Meta-agents (Sharon, Stern, Felner and Sturtevant 2012, *Meta-agent conflict-based search*,
with the merge-and-restart of Boyarski et al. 2015). Two agents swapping ends of a
corridor, or one that must leave its goal for another to pass, give *symmetric* conflicts:
each split delays one agent by one tick and the lower bound creeps up by one every few
thousand nodes. So once more than ``merge_threshold`` (B) conflicts between two groups of
agents have been split, the two groups become one *meta-agent* of at most ``max_group``
agents, planned by :func:`~uavplan.fleet.spacetime.joint.joint_astar` (an A* over their joint
state, the same conflict rule between its members, the members' own constraints kept), and
the search starts again from a new root with the groups as they are now. A joint search
that stops at its limit leaves the two groups apart for good; one that runs out of states
at the root proves that the group cannot reach its goals at all, and CBS stops there.

What keeps the meta-agents cheap: the joint search chooses its members' moves one at a
time (operator decomposition, see :mod:`~uavplan.fleet.spacetime.joint`), and a group's plan
is kept by the constraints of its members, so when another node (or a later node of
the same tree) asks for the same group under the same constraints, the plan found before
is reused instead of searched again. The low level's avoidance table is built once per
node from every path, and each group's view leaves that group's paths out (exactly the
counts of a table of the others).

Why the answer stays optimal: for *any* partition of the agents into groups, the argument
above holds group by group. A node's cost is the sum of its groups' least costs under the
node's constraints, and every conflict-free solution that keeps the node's constraints
restricts to a plan of each group that keeps them, so the cost is a lower bound on every
solution below the node. (A group's least cost depends only on its members' constraints
and the agents parked for good, the same for the whole run; the other agents' paths only
break ties among least-cost plans. So a plan reused for equal constraints is least too.)
A conflict is only ever between agents of two different groups
(a joint plan has none inside), and every conflict-free solution avoids one of its two
actions, so the two children keep every solution of their parent. A restart begins a new
tree whose root keeps every solution of the problem, and the plans found before it stay
valid (incumbents); the number of restarts is bounded (each one joins two groups). So the
first conflict-free node taken off the open list, in the last tree, is least. A child
whose low-level search stopped at its limit (``max_expansions``, ``joint_expansions``) is
dropped without a proof; the answer then says it is not proved least (``optimal=False``).

Limits: after ``time_limit_s`` or ``node_limit`` high-level nodes (counted over all the
trees), CBS returns the best conflict-free plan it knows (a conflict-free node it
generated, or the prioritized plan it started from) with ``optimal=False`` and a message
that says so and gives the lower bound.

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
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.conflicts import AvoidanceTable, ReservationTable, conflicts_between
from uavplan.fleet.spacetime.joint import JOINT_MAX_EXPANSIONS, joint_astar
from uavplan.fleet.spacetime.model import UNREACHABLE, FleetSolution
from uavplan.fleet.spacetime.search import MAX_EXPANSIONS, Constraints, spacetime_astar

_NO_CONSTRAINTS = Constraints()
#: how many of a node's earliest conflicts are tried for a cardinal one
CANDIDATES = 4
#: conflicts split between two groups of agents after which they are merged (MA-CBS's B)
MERGE_THRESHOLD = 8
#: most agents in one meta-agent (a joint search grows with the power of its size)
MAX_GROUP = 3


@dataclass
class _Node:
    cost: int
    paths: dict
    constraints: dict
    conflicts: list


@dataclass(frozen=True)
class _Plan:
    """The low level's answer for one group: paths of its members and their sum of arrival times."""

    found: bool
    paths: dict
    cost: int
    reason: str | None
    message: str
    expanded: int
    result: Any


def cbs(problem: Any, *, time_limit_s: float = 10.0, node_limit: int = 20_000,
        max_expansions: int = MAX_EXPANSIONS, incumbent: FleetSolution | None = None, try_orders: int = 10,
        seed: int = 0, merge_threshold: int | None = MERGE_THRESHOLD, max_group: int = MAX_GROUP,
        joint_expansions: int = JOINT_MAX_EXPANSIONS, trace: Callable[..., None] | None = None) -> FleetSolution:
    """Optimal timed paths for all agents (sum of arrival times), within limits.

    Parameters
    ----------
    problem : SpaceTimeProblem
    time_limit_s : float
        Wall-clock budget [s], the prioritized start included.
    node_limit : int
        Most high-level nodes to expand.
    max_expansions : int
        Bound on each single-agent low-level search.
    incumbent : FleetSolution, optional
        A known conflict-free plan (default: :func:`~uavplan.fleet.prioritized.prioritized`
        with ``try_orders`` and ``seed``); returned when CBS stops early and finds nothing better.
    merge_threshold : int or None
        Two groups of agents are merged into one meta-agent when more than this many
        conflicts between them were split (None: never merge, plain CBS).
    max_group : int
        Most agents in one meta-agent.
    joint_expansions : int
        Bound on each joint search of a meta-agent.
    trace : callable(event, node, **info), optional
        Told what the high level does, for step-by-step views (:mod:`uavplan.fleet.cbs_steps`):
        ``"pop"`` (a node taken off the open list), ``"bypass"`` (its paths replaced, put back),
        ``"restart"`` (the new root after a merge, ``merged=`` the group) and ``"split"``
        (``conflict=`` the one split, ``children=`` ``[(agent, constraints, child node or None)]``).
        The nodes have ``cost``, ``paths``, ``constraints`` and ``conflicts``; read them, never change them.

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
    stats = {"nodes": 0, "generated": 1, "expanded": 0, "bypasses": 0, "lower_bound": 0, "merges": 0,
             "pruned_by_limit": 0, "joint_reused": 0}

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
        stats["expanded"] += r.n_expanded
        if r.found:
            root_paths[a] = r.path
        else:
            failures[a] = r
    agents = set(root_paths)
    group: dict = {a: (a,) for a in agents}  # agent -> the sorted members of its group
    joint_plans: dict = {}  # (members, their constraints) -> the meta-agent's plan

    def plan(members: tuple, constraints: dict, avoid: Any) -> _Plan:
        if len(members) == 1:
            x = members[0]
            r = spacetime_astar(problem, x, reservations=static, constraints=constraints.get(x), avoid=avoid,
                                max_expansions=max_expansions)
            p = _Plan(r.found, {x: r.path} if r.found else {}, r.path.arrival if r.found else 0, r.reason,
                      r.message, r.n_expanded, r)
        else:
            # a meta-agent's plan depends on its members' constraints only (the others' paths break ties):
            # the same constraints met again in another node reuse it
            key = (members, tuple(_constraints_key(constraints.get(m)) for m in members))
            p = joint_plans.get(key)
            if p is not None:
                stats["joint_reused"] += 1
                return p
            j = joint_astar(problem, members, reservations=static, constraints=constraints, avoid=avoid,
                            max_expansions=joint_expansions, deadline=deadline)
            p = _Plan(j.found, j.paths, j.cost, j.reason, j.message, j.n_expanded, j)
            if j.found or j.reason != "limit":
                joint_plans[key] = p
        stats["expanded"] += p.expanded
        if not p.found and p.reason == "limit":
            stats["pruned_by_limit"] += 1
        return p

    def inter(conflicts: list) -> list:
        """The conflicts between agents of different groups (a group's own plan has none)."""
        return [c for c in conflicts if group[c[1]] != group[c[2]]]

    def updated(conflicts: list, paths: dict, members: tuple) -> list:
        """The conflicts after a group's paths changed: the others' as before, the group's recomputed."""
        return sorted([c for c in conflicts if c[1] not in members and c[2] not in members]
                      + inter(conflicts_between(problem, paths, among=members)))

    def proved(what: str) -> str:
        """The message of a plan found: optimal, unless a low-level search cut a branch off at its limit."""
        n = stats["pruned_by_limit"]
        if not n:
            return f"optimal: {what}"
        return f"{what}, but {n} low-level search(es) stopped at their limit: the plan is not proved least"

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
    split_counts: dict = {}  # (agent, agent) -> conflicts between them split so far
    refused: set = set()  # pairs of groups whose joint search stopped at its limit
    while open_heap:
        cost, _n, _s, node = heapq.heappop(open_heap)
        if trace is not None:
            trace("pop", node)
        stats["lower_bound"] = cost
        if incumbent_cost is not None and cost >= incumbent_cost:
            stats["time_s"] = time.perf_counter() - t_start
            return FleetSolution(incumbent.strategy, incumbent.paths, {**failures, **incumbent.failures},
                                 not stats["pruned_by_limit"],
                                 proved(f"CBS's lower bound {cost} reached the cost of the {incumbent.strategy} plan"),
                                 incumbent.order, {**incumbent.stats, **stats})
        if not node.conflicts:
            stats["time_s"] = time.perf_counter() - t_start
            return FleetSolution("cbs", node.paths, failures, not stats["pruned_by_limit"],
                                 proved(f"CBS found a conflict-free plan after {stats['nodes']} nodes"), (), stats)
        if stats["nodes"] >= node_limit:
            return best_known(f"node limit of {node_limit} reached", cost)
        if time.perf_counter() > deadline:
            return best_known(f"time limit of {time_limit_s:g} s reached after {stats['nodes']} nodes", cost)
        stats["nodes"] += 1
        avoid: dict = {}
        # split on a cardinal conflict (both children dearer) if one of the first few is; else semi-cardinal
        chosen, chosen_conflict, chosen_rank, bypassed = None, None, -1, False
        for conflict in _candidates(node.conflicts, CANDIDATES):
            t, a, b = conflict
            kids = [(x, *_replan(problem, node, x, t, group[x], avoid, plan)) for x in (a, b)]
            rank = 0
            for x, _cons, r in kids:
                members = group[x]
                dearer = not r.found or r.cost > sum(node.paths[m].arrival for m in members)
                rank += dearer
                if not dearer:  # same cost: a bypass if it also has fewer conflicts
                    paths = {**node.paths, **r.paths}
                    conflicts = updated(node.conflicts, paths, members)
                    if len(conflicts) < len(node.conflicts):
                        node.paths, node.conflicts = paths, conflicts
                        stats["bypasses"] += 1
                        bypassed = True
                        break
            if bypassed:
                break
            if rank > chosen_rank:
                chosen, chosen_conflict, chosen_rank = kids, conflict, rank
            if rank == 2:
                break
        if bypassed:
            if trace is not None:
                trace("bypass", node)
            heapq.heappush(open_heap, (node.cost, len(node.conflicts), next(seq), node))
            continue
        # MA-CBS: two groups that keep meeting are planned together from now on, the search begins anew
        _t, a, b = chosen_conflict
        split_counts[a, b] = split_counts.get((a, b), 0) + 1
        ga, gb = group[a], group[b]
        if (merge_threshold is not None and len(ga) + len(gb) <= max_group and (ga, gb) not in refused
                and sum(split_counts.get((min(u, v), max(u, v)), 0) for u in ga for v in gb) > merge_threshold):
            merged = tuple(sorted(ga + gb))
            others = [p for y, p in root_paths.items() if y not in merged]
            r = plan(merged, {}, AvoidanceTable(problem, others))
            if r.found:
                for m in merged:
                    group[m] = merged
                root_paths = {**root_paths, **r.paths}
                root = _Node(sum(p.arrival for p in root_paths.values()), root_paths, {},
                             inter(conflicts_between(problem, root_paths)))
                stats["merges"] += 1
                stats["generated"] += 1
                open_heap = [(root.cost, len(root.conflicts), next(seq), root)]
                if trace is not None:
                    trace("restart", root, merged=merged)
                continue
            if r.reason != "limit":  # the group cannot arrive together even without the others
                names = ", ".join(repr(problem.agents[m].name) for m in merged)
                return best_known(f"agents {names} cannot all reach their goals without a conflict ({r.message})",
                                  cost)
            refused.add((ga, gb))
        children = []
        for x, cons, r in chosen:
            if not r.found:
                children.append((x, cons, None))
                continue
            paths = {**node.paths, **r.paths}
            members = group[x]
            conflicts = updated(node.conflicts, paths, members)
            child_cost = node.cost - sum(node.paths[m].arrival for m in members) + r.cost
            child = _Node(child_cost, paths, {**node.constraints, x: cons}, conflicts)
            if not conflicts and (incumbent_cost is None or child_cost < incumbent_cost):
                incumbent = FleetSolution("cbs", paths, failures, False, "", (), {})
                incumbent_cost = child_cost
            stats["generated"] += 1
            children.append((x, cons, child))
            heapq.heappush(open_heap, (child.cost, len(child.conflicts), next(seq), child))
        if trace is not None:
            trace("split", node, conflict=chosen_conflict, children=children)
    return best_known("every branch ran out of paths", stats["lower_bound"])


def _replan(problem: Any, node: _Node, x: int, t: int, members: tuple, avoid: dict, plan: Any) -> tuple:
    """Agent x's group replanned when x may not do what it did at tick t: (x's constraints, the plan).

    ``avoid`` caches the avoidance table of the other groups' paths, per group, for this node.
    """
    t0, act, _seg = node.paths[x].at(t)
    cons = node.constraints.get(x, _NO_CONSTRAINTS).adding(t0, act, problem.agents[x].goal)
    if members not in avoid:
        if None not in avoid:  # every agent's path, once per node; each group's table leaves its own out
            avoid[None] = AvoidanceTable(problem, list(node.paths.values()))
        avoid[members] = avoid[None].excluding([node.paths[m] for m in members])
    return cons, plan(members, {**node.constraints, x: cons}, avoid[members])


def _constraints_key(cons: Constraints | None) -> tuple:
    """A hashable form of one agent's constraints (equal constraints, equal keys)."""
    if cons is None or (not cons.forbidden and cons.goal_wait_until < 0):
        return ()
    return (cons.goal_wait_until, tuple(sorted((t, tuple(sorted(v))) for t, v in cons.forbidden.items())))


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
