"""CBS's sum of arrival times equals a brute-force optimum on tiny instances (grids up to 5 x 5).

The oracle is a joint-state Dijkstra written here from the rules alone, sharing no code
with the planners: the state is every agent's place (and, for drones, how far into a
take-off or landing it is) plus which agents have finished (stay on their goal for good);
each tick costs the number of agents not finished. Conflicts are decided by sampling the
two agents' boxes at 8 moments of every tick (exact for these integer moves: the
distances along an axis cross the separation only at quarter ticks).
"""

from __future__ import annotations

import heapq
import itertools

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st

from uavplan.constraints import TELLO
from uavplan.fleet import plan_fleet
from uavplan.fleet.cbs import cbs
from uavplan.fleet.check import check_fleet, check_mapf
from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.model import GridProblem
from uavplan.fleet.spacetime.schedule import StepTiming
from uavplan.world.voxel_map import VoxelMap

#: a short take-off (2 ticks) and landing (1 tick), so that the joint state space stays small
SHORT = StepTiming(tick_s=1.0, takeoff_ticks=2, land_ticks=1, takeoff_s=2.0, land_s=1.0)
TAUS = [(2 * k + 1) / 16 for k in range(8)]


# -- the 2D oracle: vertex and swap conflicts ---------------------------------------------------
def mapf_optimum(blocked, starts, goals):
    """Least sum of arrival times (None when there is no conflict-free plan)."""
    w, h = blocked.shape
    n = len(starts)

    def moves(c):
        x, y = c
        out = [c]
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = x + dx, y + dy
            if 0 <= a < w and 0 <= b < h and not blocked[a, b]:
                out.append((a, b))
        return out

    start = (tuple(map(tuple, starts)), (False,) * n)
    dist = {start: 0}
    heap = [(0, start)]
    while heap:
        d, state = heapq.heappop(heap)
        if d > dist[state]:
            continue
        cells, done = state
        if all(done):
            return d
        for x in range(n):  # finishing is free
            if not done[x] and cells[x] == tuple(goals[x]):
                nxt = (cells, done[:x] + (True,) + done[x + 1:])
                if d < dist.get(nxt, 1 << 60):
                    dist[nxt] = d
                    heapq.heappush(heap, (d, nxt))
        options = [[cells[x]] if done[x] else moves(cells[x]) for x in range(n)]
        cost = d + sum(not f for f in done)
        for choice in itertools.product(*options):
            if len(set(choice)) < n:
                continue
            if any(choice[a] == cells[b] and choice[b] == cells[a] and cells[a] != cells[b]
                   for a in range(n) for b in range(a + 1, n)):
                continue
            nxt = (tuple(choice), done)
            if cost < dist.get(nxt, 1 << 60):
                dist[nxt] = cost
                heapq.heappush(heap, (cost, nxt))
    return None


# -- the 3D oracle: drones with take-off, landing and separation -----------------------------
def drone_optimum(vm, drones, limits, timing):
    """Least sum of arrival times [ticks] of drones (None when there is no conflict-free plan)."""
    band = limits.layers(vm.voxel_size, vm.shape[2])
    top, low = band.takeoff_layer, band.landing_layer
    floor = vm.origin[2]
    sep = np.array([limits.separation_horizontal_m] * 2 + [limits.separation_vertical_m]) - 1e-9
    nx, ny, _nz = vm.shape

    def centre(i, j, k):
        return np.array(vm.center((i, j, k)))

    def pad_point(p):
        c = centre(p[0], p[1], 0)
        c[2] = floor
        return c

    def air(vox):
        i, j, k = vox
        return 0 <= i < nx and 0 <= j < ny and low <= k <= band.max_layer and not vm.blocked[i, j, k]

    def column(p, k):
        lo = pad_point(p)
        hi = centre(p[0], p[1], k)
        return ("box", lo, hi)

    def successors(state, start, goal):
        """(next state, motion during the tick) for one drone."""
        kind = state[0]
        out = []
        if kind == "g":
            p = state[1]
            out.append((state, ("line", pad_point(p), pad_point(p))))
            if p == start and air((*p, top)) and not vm.blocked[p[0], p[1], : top + 1].any():
                nxt = ("t", p, timing.takeoff_ticks - 1) if timing.takeoff_ticks > 1 else ("a", (*p, top))
                out.append((nxt, column(p, top)))
        elif kind == "t":
            p, r = state[1], state[2]
            out.append((("t", p, r - 1) if r > 1 else ("a", (*p, top)), column(p, top)))
        elif kind == "l":
            p, r = state[1], state[2]
            out.append((("l", p, r - 1) if r > 1 else ("g", p), column(p, low)))
        else:
            vox = state[1]
            here = centre(*vox)
            out.append((state, ("line", here, here)))
            for axis in range(3):
                for s in (1, -1):
                    o = list(vox)
                    o[axis] += s
                    o = tuple(o)
                    if air(o):
                        out.append((("a", o), ("line", here, centre(*o))))
            if vox == (*goal, low) and not vm.blocked[goal[0], goal[1], : low + 1].any():
                nxt = ("l", goal, timing.land_ticks - 1) if timing.land_ticks > 1 else ("g", goal)
                out.append((nxt, column(goal, low)))
        return out

    def boxes(motion, tau):
        if motion[0] == "line":
            p = motion[1] + (motion[2] - motion[1]) * tau
            return p, p
        return motion[1], motion[2]

    def clash(m1, m2):
        for tau in TAUS:
            lo1, hi1 = boxes(m1, tau)
            lo2, hi2 = boxes(m2, tau)
            gap = np.maximum(np.maximum(lo2 - hi1, lo1 - hi2), 0)
            if np.all(gap < sep):
                return True
        return False

    memo = {}

    def clash_memo(m1, m2):
        key = (m1[0], tuple(m1[1]), tuple(m1[2]), m2[0], tuple(m2[1]), tuple(m2[2]))
        if key not in memo:
            memo[key] = clash(m1, m2)
        return memo[key]

    n = len(drones)
    starts = [tuple(d[1]) for d in drones]
    goals = [tuple(d[2]) for d in drones]
    init = (tuple(("g", s) for s in starts), (False,) * n)
    dist = {init: 0}
    heap = [(0, 0, init)]
    counter = itertools.count()
    while heap:
        d, _c, state = heapq.heappop(heap)
        if d > dist[state]:
            continue
        places, done = state
        if all(done):
            return d
        for x in range(n):
            if not done[x] and places[x] == ("g", goals[x]):
                nxt = (places, done[:x] + (True,) + done[x + 1:])
                if d < dist.get(nxt, 1 << 60):
                    dist[nxt] = d
                    heapq.heappush(heap, (d, next(counter), nxt))
        options = []
        for x in range(n):
            if done[x]:
                g = pad_point(goals[x])
                options.append([(places[x], ("line", g, g))])
            else:
                options.append(successors(places[x], starts[x], goals[x]))
        cost = d + sum(not f for f in done)
        for choice in itertools.product(*options):
            if any(clash_memo(choice[a][1], choice[b][1]) for a in range(n) for b in range(a + 1, n)):
                continue
            nxt = (tuple(c[0] for c in choice), done)
            if cost < dist.get(nxt, 1 << 60):
                dist[nxt] = cost
                heapq.heappush(heap, (cost, next(counter), nxt))
    return None


# -- the tests ----------------------------------------------------------------------------------
def test_oracles_on_known_answers():
    # libMultiRobotPlanning simple1: 8; circle: 4 (a rotation)
    blocked = np.ones((5, 2), bool)
    blocked[:, 0] = False
    blocked[2, 1] = False
    assert mapf_optimum(blocked, [(0, 0), (1, 0)], [(4, 0), (3, 0)]) == 8
    assert mapf_optimum(np.zeros((2, 2), bool), [(0, 0), (1, 0), (1, 1), (0, 1)],
                        [(1, 0), (1, 1), (0, 1), (0, 0)]) == 4
    assert mapf_optimum(np.zeros((2, 1), bool), [(0, 0), (1, 0)], [(1, 0), (0, 0)]) is None
    # one drone alone in a corridor: take-off 2, three moves (one of them the descent), landing 1
    vm = VoxelMap(np.zeros((3, 1, 3), bool), 0.5)
    assert drone_optimum(vm, [(1, (0, 0), (2, 0))], TELLO, SHORT) == 2 + 2 + 1 + 1


def grid_instances(max_agents, max_w=4, max_h=3, max_blocked=3):
    @st.composite
    def build(draw):
        w = draw(st.integers(2, max_w))
        h = draw(st.integers(2, max_h))
        cells = [(x, y) for x in range(w) for y in range(h)]
        blocked_cells = draw(st.lists(st.sampled_from(cells), max_size=max_blocked, unique=True))
        blocked = np.zeros((w, h), bool)
        for c in blocked_cells:
            blocked[c] = True
        free = [c for c in cells if not blocked[c]]
        n = draw(st.integers(2, max_agents))
        assume(len(free) >= n)
        starts = draw(st.permutations(free))[:n]
        goals = draw(st.permutations(free))[:n]
        return blocked, starts, goals
    return build()


def blocked_at(w, h, cells):
    blocked = np.zeros((w, h), bool)
    for c in cells:
        blocked[c] = True
    return blocked


@given(grid_instances(3, max_w=5, max_h=5, max_blocked=6))
# two agents swapping through a dead end: plain CBS spent 28,000 nodes on it without a proof
@example((blocked_at(4, 3, [(0, 0), (1, 1)]), [(0, 1), (0, 2)], [(0, 2), (0, 1)]))
def test_cbs_equals_the_brute_force_optimum_on_tiny_grids(inst):
    blocked, starts, goals = inst
    best = mapf_optimum(blocked, starts, goals)
    assume(best is not None)
    p = GridProblem(blocked, starts, goals)
    # a node limit, not a clock: the meta-agents need a few dozen nodes at most on these grids
    s = cbs(p, time_limit_s=20, node_limit=300)
    assert s.optimal and not s.failures
    assert s.sum_of_costs == best
    xy = [[p.xy(n) for n in s.paths[a].nodes()] for a in range(len(starts))]
    assert check_mapf(blocked, starts, goals, xy) == []


def drone_rooms(max_drones):
    @st.composite
    def build(draw):
        nx = draw(st.integers(2, 3))
        ny = draw(st.integers(1, 2))
        shape = (nx, ny, 3)
        air = [(i, j, k) for i in range(nx) for j in range(ny) for k in (1, 2)]
        obstacles = draw(st.lists(st.sampled_from(air), max_size=2, unique=True))
        vm = VoxelMap.from_voxels(shape, obstacles, 0.5)
        floor = [(i, j) for i in range(nx) for j in range(ny)]
        n = draw(st.integers(2, max_drones))
        assume(len(floor) >= n)
        starts = draw(st.permutations(floor))[:n]
        goals = draw(st.permutations(floor))[:n]
        return vm, [(k + 1, s, g) for k, (s, g) in enumerate(zip(starts, goals))]
    return build()


@given(drone_rooms(2))
def test_cbs_equals_the_brute_force_optimum_for_two_drones(inst):
    vm, drones = inst
    best = drone_optimum(vm, drones, TELLO, SHORT)
    assume(best is not None)
    r = plan_fleet(vm, drones, TELLO, strategy="cbs", timing=SHORT, time_limit_s=20)
    assert r.all_planned and r.optimal, r.message
    assert r.sum_of_costs_s == best * SHORT.tick_s
    assert check_fleet(r).ok


@pytest.mark.parametrize("shape, obstacles, drones", [
    # two drones swapping pads in a 2 x 1 room: the classic rules would let them pass
    # closer than 0.5 m (one tick cheaper than the separation allows)
    ((2, 1, 3), [], [(1, (0, 0), (1, 0)), (2, (1, 0), (0, 0))]),
    ((3, 2, 3), [(1, 1, 2), (2, 0, 1)], [(1, (0, 1), (1, 1)), (2, (2, 1), (0, 1))]),
    ((3, 1, 3), [(0, 0, 2)], [(1, (2, 0), (1, 0)), (2, (1, 0), (2, 0))]),
])
def test_cbs_keeps_the_separation_where_the_classic_rules_would_not(shape, obstacles, drones):
    vm = VoxelMap.from_voxels(shape, obstacles, 0.5)
    best = drone_optimum(vm, drones, TELLO, SHORT)
    r = plan_fleet(vm, drones, TELLO, strategy="cbs", timing=SHORT)
    assert r.optimal and r.sum_of_costs_s == best
    assert check_fleet(r).ok


@pytest.mark.parametrize("drones", [
    # three drones in a 3 x 2 room, two layers of cruise: every drone crosses another's way
    [(1, (0, 0), (2, 1)), (2, (2, 1), (0, 0)), (3, (1, 0), (1, 1))],
    [(1, (0, 0), (2, 0)), (2, (2, 0), (0, 0)), (3, (0, 1), (2, 1))],
])
def test_cbs_equals_the_brute_force_optimum_for_three_drones(drones):
    vm = VoxelMap(np.zeros((3, 2, 3), bool), 0.5)
    best = drone_optimum(vm, drones, TELLO, SHORT)
    assert best is not None
    r = plan_fleet(vm, drones, TELLO, strategy="cbs", timing=SHORT, time_limit_s=30)
    assert r.optimal and r.sum_of_costs_s == best
    assert check_fleet(r).ok


@given(grid_instances(4))
def test_cbs_is_never_worse_than_prioritized(inst):
    blocked, starts, goals = inst
    p = GridProblem(blocked, starts, goals)
    pp = prioritized(p, try_orders=5)
    assume(pp.complete)
    s = cbs(p, time_limit_s=20, node_limit=50_000, incumbent=pp)
    assert s.complete and s.sum_of_costs <= pp.sum_of_costs
    assert s.optimal
