"""SearchExplorer headless: what its canvases show after n steps, edits that re-run, bad entries refused.

The canvases are read as the browser receives them (one byte per node for the map and the search
state, int32 indices for the route and the tree), and the mouse through the messages the browser
sends (``press``/``drag``/``release`` with a node index). Expected states come from the search
itself stopped after ``n`` expansions (``run_search(..., max_expansions=n)``), and expected route
costs from networkx on the same map, never from the explorer.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

pytest.importorskip("ipywidgets")
pytest.importorskip("anywidget")

from uavplan.errors import InvalidInputError
from uavplan.search import run_search
from uavplan.ui.search_canvas import CLOSED, NONE, OPEN, WALL
from uavplan.ui.search_explorer import SearchExplorer
from uavplan.world import GridGraph

THESIS = ["....#.....", "###.#.....", "....#.....", "....#...#.", "....#...#.", "........#.", "...####.#.",
          "........#.", "........#.", ".........."]
#: A* with 3 x Manhattan finds a route of cost 14 from (3, 0) to (3, 6) here; the shortest costs 10
TRAP = [".......", ".....#.", "#..#.#.", "...#.#.", "#..#.#.", ".#.....", ".#.#..."]


def blocked_of(rows):
    return np.array([[ch == "#" for ch in r] for r in rows])


def shortest(blocked, start, goal, diagonal=False) -> float:
    """Least cost on the grid by networkx (4-connected; unit steps)."""
    g = nx.grid_2d_graph(*blocked.shape)
    g.remove_nodes_from([tuple(c) for c in np.argwhere(blocked)])
    return float(nx.shortest_path_length(g, start, goal))


def shown(ex, algorithm):
    """What the algorithm's canvas holds: node -> state, the route and the tree as cells."""
    c = ex.panels[algorithm].canvas
    cols = c.cols
    cell = lambda i: divmod(i, cols)  # grid canvases number cells row by row from the top left
    states = c.state_array()
    return ({cell(i): int(s) for i, s in enumerate(states) if s != NONE},
            [cell(i) for i in c.route_indices()],
            {cell(a): cell(b) for a, b in c.tree_pairs()})


def make(rows=THESIS, start=(0, 0), goal=(9, 9), algorithms=("bfs", "dijkstra", "astar"), **kw):
    return SearchExplorer(rows, start, goal, list(algorithms), view3d="static", **kw)


def test_after_n_presses_of_step_every_canvas_shows_the_search_stopped_after_n_expansions():
    ex = make(algorithms=("bfs", "dfs", "astar", "bidirectional"))
    graph = GridGraph(blocked_of(THESIS), 4)
    for n in (0, 10, 17):
        while ex.k < n:
            ex.stepper.forward_button.click()
        for a in ex.algorithms:
            stopped = run_search(graph, (0, 0), (9, 9), a, max_expansions=n)
            states, route, tree = shown(ex, a)
            want_open = set(stopped.open) | set(stopped.extra.get("open_backward", ()))
            want_closed = set(stopped.closed) | set(stopped.extra.get("closed_backward", ()))
            assert {c for c, s in states.items() if s == OPEN} == want_open, (a, n)
            assert {c for c, s in states.items() if s == CLOSED} == want_closed, (a, n)
            counters = ex.panels[a].counters.value
            assert f'"uavplan-explorer-expanded">{n}<' in counters
            assert f'"uavplan-explorer-open">{len(want_open)}<' in counters
            if n:
                current = stopped.expanded[-1]
                assert ex.panels[a].canvas.current == current[0] * 10 + current[1]
                # the route so far is a chain of tree edges from the root to the current node
                assert current in (route[0], route[-1])
                assert all(tree[c] == p for c, p in zip(route[1:], route)) or all(
                    tree[c] == p for c, p in zip(route, route[1:]))
            else:
                assert route == [] and ex.panels[a].canvas.current == -1


def test_the_last_step_shows_the_route_found_and_its_cost_and_the_slider_goes_there():
    ex = make(algorithms=("grassfire", "dfs", "astar"))
    ex.stepper.slider.value = ex.stepper.slider.max  # the slider dragged to its end
    best = shortest(blocked_of(THESIS), (0, 0), (9, 9))
    for a in ex.algorithms:
        _states, route, _tree = shown(ex, a)
        assert route[0] == (0, 0) and route[-1] == (9, 9)
        steps = np.abs(np.diff(np.asarray(route), axis=0)).sum(axis=1)
        assert np.all(steps == 1) and not any(blocked_of(THESIS)[c] for c in route)
        c = ex.counters(a)
        assert c["found"] and c["route_cost"] == len(route) - 1
        assert "goal reached" in ex.panels[a].status.value
    assert ex.counters("astar")["route_cost"] == ex.counters("grassfire")["route_cost"] == best == 18
    assert ex.counters("dfs")["route_cost"] > best


def test_a_click_on_the_route_makes_a_wall_and_every_search_runs_again_around_it():
    rows = ["......", "......", "......", "......"]
    ex = make(rows, (0, 0), (3, 5), ("bfs", "astar"))
    ex.to_end()
    _s, route, _t = shown(ex, "astar")
    cell = route[len(route) // 2]
    canvas = ex.panels["astar"].canvas
    runs = ex.rerun_count
    canvas.send_event("press", cell[0] * 6 + cell[1])
    canvas.send_event("release")
    assert ex.rerun_count == runs + 1
    for a in ("bfs", "astar"):
        assert ex.panels[a].canvas.base_array()[cell[0] * 6 + cell[1]] == WALL
        _s, new_route, _t = shown(ex, a)
        assert cell not in new_route and new_route[-1] == (3, 5)  # still at the end: the new route
    # a drag from a free cell paints walls across, one re-run per new cell
    canvas.send_event("press", 2 * 6 + 1)
    for c in (2, 3, 4):
        canvas.send_event("drag", 2 * 6 + c)
    canvas.send_event("release")
    walls = ex.world.blocked
    assert walls[2, 1:5].all() and walls[cell] and walls.sum() == 5
    assert ex.counters("astar")["route_cost"] == shortest(walls, (0, 0), (3, 5))
    canvas.send_event("press", 2 * 6 + 2)  # a press on a wall removes it
    canvas.send_event("release")
    assert not ex.world.blocked[2, 2] and ex.world.blocked.sum() == 4


def test_start_and_goal_move_by_dragging_their_marks_or_by_click_to_place():
    ex = make(["....", "....", "...."], (0, 0), (2, 3), ("bfs",))
    canvas = ex.panels["bfs"].canvas
    canvas.send_event("press", 0)  # on the S
    canvas.send_event("drag", 1)
    canvas.send_event("drag", 5)
    canvas.send_event("release")
    assert ex.start == (1, 1) and canvas.start == 5 and ex.start_input.value == "(1, 1)"
    assert not ex.world.blocked.any()  # moving the start paints no wall
    ex.mode_input.value = "goal"
    canvas.send_event("press", 4)
    canvas.send_event("release")
    assert ex.goal == (1, 0) and canvas.goal == 4
    ex.to_end()
    assert ex.counters("bfs")["route_cost"] == 1


def test_a_clicked_cell_shows_g_h_f_and_parent_of_each_search():
    rows = ["......"] * 5
    ex = make(rows, (0, 0), (4, 5), ("dijkstra", "astar", "weighted_astar"), weight=2.0)
    ex.to_end()
    ex.mode_input.value = "inspect"
    canvas = ex.panels["astar"].canvas
    canvas.send_event("press", 2 * 6 + 3)  # cell (2, 3)
    values = ex.inspect((2, 3))
    for a, d in values.items():
        if d["g"] is None:
            continue
        assert d["g"] == 5  # an open 4-connected grid: g is the Manhattan distance from the start
        assert d["h"] == (0 if a == "dijkstra" else 2 + 2)
        assert d["f"] == d["g"] + (2.0 if a == "weighted_astar" else 1.0) * d["h"]
        assert d["parent"] in ((1, 3), (2, 2))
    assert values["dijkstra"]["state"] == "closed"
    assert '<tr data-algorithm="astar">' in ex.inspector.value
    assert not ex.world.blocked.any()  # inspecting changes nothing
    assert canvas.selected == 2 * 6 + 3


@pytest.mark.parametrize(("field", "text", "complaint"), [
    ("start_input", "99, 99", "outside the 10 x 10 grid"),
    ("start_input", "__import__('os').getcwd()", "is not 2 whole numbers"),
    ("start_input", "1, 0", "is a wall"),
    ("goal_input", "0, 0", "already the start"),
    ("heuristic_input", "manhatan", "unknown heuristic"),
    ("heuristic_input", "manhattan*inf", "factor"),
    ("weight_input", "0.5", "from 1 to 100"),
    ("weight_input", "2**9999", "not a number"),
])
def test_an_invalid_entry_is_reported_and_changes_nothing(field, text, complaint):
    ex = make()
    ex.forward(5)
    before = (ex.start, ex.goal, ex.heuristic, ex.weight, dict(ex.results), ex.k, ex.rerun_count)
    getattr(ex, field).value = text
    assert complaint in ex.message.value
    assert (ex.start, ex.goal, ex.heuristic, ex.weight, dict(ex.results), ex.k, ex.rerun_count) == before


def test_a_wall_on_the_start_and_an_unknown_algorithm_are_refused_without_change():
    ex = make()
    ex.panels["bfs"].canvas.send_event("press", 99)  # the G: begins moving the goal, paints nothing
    ex.panels["bfs"].canvas.send_event("release")
    with pytest.raises(InvalidInputError, match="is the start"):
        ex.set_walls([(0, 0)])
    with pytest.raises(InvalidInputError, match="unknown algorithm"):
        ex.set_algorithms(["bfs", "quantum"])
    assert not ex.world.blocked[0, 0] and not ex.world.blocked[9, 9] and ex.algorithms == ["bfs", "dijkstra", "astar"]
    ex.panels["bfs"].canvas._message(None, {"event": "press", "index": 10 ** 6}, [])  # not a node: ignored
    ex.panels["bfs"].canvas._message(None, {"event": "press", "index": "3"}, [])
    assert int(ex.world.blocked.sum()) == int(blocked_of(THESIS).sum())


def test_an_inadmissible_heuristic_is_named_and_the_longer_route_shown():
    ex = make(TRAP, (3, 0), (3, 6), ("dijkstra", "astar"))
    assert "is admissible here" in ex.admissibility.value
    ex.heuristic_input.value = "manhattan*3"
    assert ex.heuristic == "manhattan*3"
    text = ex.admissibility.value
    assert "NOT admissible" in text and "astar finds a route of cost 14" in text and "shortest (10)" in text
    ex.to_end()
    best = shortest(blocked_of(TRAP), (3, 0), (3, 6))
    _s, route, _t = shown(ex, "astar")
    assert best == 10 and len(route) - 1 == ex.counters("astar")["route_cost"] == 14
    assert ex.counters("dijkstra")["route_cost"] == best
    ex.heuristic_input.value = "default"
    assert "is admissible here" in ex.admissibility.value and ex.counters("astar")["route_cost"] == best


def test_connectivity_8_reruns_with_diagonal_moves():
    ex = make(["....", "....", "...."], (0, 0), (2, 3), ("astar",))
    ex.to_end()
    assert ex.counters("astar")["route_cost"] == 5
    ex.connectivity_input.value = 8
    assert ex.counters("astar")["route_cost"] == pytest.approx(1 + 2 * np.sqrt(2))  # kept at the end
    assert "octile" in ex.admissibility.value


def test_a_voxel_room_shows_the_layer_of_the_node_being_expanded_or_a_pinned_one():
    blocked = np.zeros((5, 4, 3), bool)
    blocked[2, :, :2] = True  # a wall two layers high across x = 2: the route climbs to layer 2
    ex = SearchExplorer(blocked, (0, 0, 0), (4, 0, 0), ["bfs", "astar"], connectivity=6, view3d="static")
    for _ in range(30):
        ex.forward()
        for a in ex.algorithms:
            v = ex.view(a)
            layer = v.current[2] if v.current is not None else 0
            assert ex.panels[a].layer == layer
            i, j, _k = v.current
            # canvas rows are y from the top, columns x: the current voxel's index on its layer
            assert ex.panels[a].canvas.current == (4 - 1 - j) * 5 + i
    ex.to_end()
    v = ex.view("astar")
    assert max(n[2] for n in v.route) == 2 and v.route_cost == 8
    ex.set_layer(1)
    canvas = ex.panels["astar"].canvas
    assert ex.panels["astar"].layer == 1 and list(canvas.base_array()[[2, 7, 12, 17]]) == [WALL] * 4
    on_layer = [(n[0], n[1]) for n in v.route if n[2] == 1]
    shown_cells = [(x % 5, 3 - x // 5) for x in canvas.route_indices() if x >= 0]
    assert shown_cells == on_layer and len(on_layer) == 2  # up at x = 1, down at x = 4
    # the route leaves layer 1 to climb over the wall: the line breaks there, never crossing the wall
    pieces = " ".join(map(str, canvas.route_indices())).split("-1")
    assert len(pieces) == 2 and all(p.strip() for p in pieces)
    canvas.send_event("press", 3 * 5 + 3)  # a wall at (3, 0) on layer 1
    canvas.send_event("release")
    assert ex.world.blocked[3, 0, 1] and not ex.world.blocked[3, 0, 0]
    assert ex.view3d.routes["astar"].shape[1] == 3  # the 3D view follows (static backend here)


def test_the_k3d_view_holds_the_room_and_each_route_in_metres():
    pytest.importorskip("k3d")
    blocked = np.zeros((4, 3, 2), bool)
    blocked[1, 1, 0] = True
    from uavplan.world.voxel_map import VoxelMap

    ex = SearchExplorer(VoxelMap(blocked, 0.5), (0, 0, 0), (3, 2, 0), ["astar"], view3d="k3d")
    ex.to_end()
    line = ex.view3d._k3d_routes["astar"]
    route = ex.view("astar").route
    assert np.allclose(line.vertices, (np.asarray(route) + 0.5) * 0.5)
    ids = ex.view3d._voxels.voxels  # k3d's [z, y, x]
    assert ids.shape == (2, 3, 4) and ids[0, 1, 1] == 1 and ids.sum() == 1


def test_a_roadmap_node_taken_out_reroutes_and_names_are_typed_as_labels():
    g = nx.Graph()
    pos = {"A": (0, 0), "B": (1, 1), "C": (1, -1), "D": (2, 0)}
    g.add_weighted_edges_from([("A", "B", 1.5), ("B", "D", 1.5), ("A", "C", 2.0), ("C", "D", 2.0)])
    ex = SearchExplorer(g, "A", "D", ["dijkstra", "astar"], pos=pos, view3d="static")
    ex.to_end()
    assert ex.counters("astar")["route_cost"] == 3.0
    ex.panels["astar"].canvas.send_event("press", ex.world.index("B"))
    ex.panels["astar"].canvas.send_event("release")
    assert ex.counters("astar")["route_cost"] == ex.counters("dijkstra")["route_cost"] == 4.0
    ex.goal_input.value = "E"
    assert "not a node of the roadmap" in ex.message.value and ex.goal == "D"
    ex.start_input.value = "C"
    assert ex.start == "C" and ex.counters("astar")["route_cost"] == 2.0


def test_any_run_exports_as_a_gif_and_any_step_as_a_still(tmp_path):
    from PIL import Image

    ex = make(["......", "..##..", "......"], (0, 0), (2, 5), ("bfs", "astar"))
    gif = ex.save_animation(tmp_path / "run.gif", max_frames=12, dpi=40)
    with Image.open(gif) as im:
        assert im.size[0] > im.size[1]  # two panels side by side
        first = np.asarray(im.convert("RGB")).copy()
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"))
        assert 2 <= im.n_frames <= 12
    assert not np.array_equal(first, last)
    ex.export_path.value = str(tmp_path / "missing" / "x.gif")
    ex.gif_button.click()
    assert "does not exist" in ex.export_message.value
    png = ex.save_still(tmp_path / "step.png", k=3, dpi=40)
    assert png.stat().st_size > 1000
    with pytest.raises(InvalidInputError, match="step 999"):
        ex.save_still(tmp_path / "x.png", k=999)


def test_the_builder_can_show_its_room_in_k3d_and_follows_each_edit():
    pytest.importorskip("k3d")
    from uavplan.ui import EnvironmentBuilder

    b = EnvironmentBuilder((2.0, 1.5, 1.0), 0.5, view3d="k3d")
    b.toggle(3, 1)
    b.flush_preview()
    b.show_pads([(0, 0)], [(3, 2)])
    b.paint([(0, 2)], layer=1)
    b.flush_preview()
    ids = b.view3d._voxels.voxels  # [z, y, x]
    assert ids.shape == (2, 3, 4) and {tuple(z) for z in np.argwhere(ids)} == {(0, 1, 3), (1, 2, 0)}
    assert np.allclose(b.view3d.marks["goal"], [[1.75, 1.25, 0.0]])
    with pytest.raises(InvalidInputError, match="view3d"):
        EnvironmentBuilder((1.0, 1.0, 1.0), 0.5, view3d="vr")


def test_an_unreachable_goal_ends_with_no_route_and_says_why():
    ex = make(["..#..", "..#..", "..#.."], (0, 0), (2, 4), ("bfs", "astar"))
    ex.to_end()
    for a in ex.algorithms:
        _s, route, _t = shown(ex, a)
        assert route == [] and ex.counters(a)["route_cost"] == float("inf") and not ex.counters(a)["found"]
        assert "cannot be reached" in ex.panels[a].status.value
        assert '"uavplan-explorer-cost">–<' in ex.panels[a].counters.value
    ex.toggle_wall((1, 2))  # open the wall: a route again, shown at once (the explorer was at its end)
    assert ex.counters("astar")["route_cost"] == 6


@pytest.mark.parametrize(("shape", "connectivity"), [((9, 7), 4), ((9, 7), 8), ((5, 4, 3), 6), ((5, 4, 3), 18),
                                                     ((5, 4, 3), 26)])
def test_the_explorers_precomputed_neighbour_lists_equal_the_grid_graphs_in_order(shape, connectivity):
    import itertools

    from uavplan.ui._explorer_worlds import MemoGridGraph

    rng = np.random.default_rng(sum(shape) + connectivity)
    for _ in range(3):
        blocked = rng.random(shape) < 0.3
        fast, plain = MemoGridGraph(blocked, connectivity), GridGraph(blocked, connectivity)
        for cell in itertools.product(*map(range, shape)):
            assert list(fast.neighbours(cell)) == list(plain.neighbours(cell)), cell


def test_settings_changed_from_code_show_in_their_boxes():
    ex = make(TRAP, (3, 0), (3, 6), ("astar", "weighted_astar"))
    ex.set_heuristic("manhattan*3.0")
    assert ex.heuristic_input.value == "manhattan*3" and ex.heuristic == "manhattan*3"
    ex.set_weight(1.5)
    assert ex.weight_input.value == "1.5" and ex.weight == 1.5
    runs = ex.rerun_count
    ex.set_heuristic("default")
    assert ex.heuristic_input.value == "default" and ex.heuristic is None and ex.rerun_count == runs + 1


def test_theta_star_runs_beside_a_star_on_grids_and_is_refused_on_roadmaps():
    from uavplan.errors import InvalidInputError
    from uavplan.search import line_of_sight

    ex = make(algorithms=("astar", "theta", "lazy_theta"), connectivity=8)
    ex.to_end()
    blocked = blocked_of(THESIS)
    for a in ("theta", "lazy_theta"):
        _states, route, _tree = shown(ex, a)
        assert route[0] == (0, 0) and route[-1] == (9, 9)
        # the any-angle route is drawn by its turning points, each pair in line of sight, and is never
        # longer than the 8-connected A* route (its length by the points, independent of the counters)
        assert all(line_of_sight(blocked, p, q) for p, q in zip(route, route[1:]))
        length = sum(float(np.hypot(*np.subtract(q, p))) for p, q in zip(route, route[1:]))
        assert ex.counters(a)["route_cost"] == pytest.approx(length)
        assert length <= ex.counters("astar")["route_cost"] + 1e-9
    g = nx.Graph()
    g.add_edge("A", "B", weight=1.0)
    with pytest.raises(InvalidInputError, match="unknown algorithm 'theta'"):
        SearchExplorer(g, "A", "B", ["theta"], pos={"A": (0, 0), "B": (1, 0)}, view3d="static")


def test_jump_point_search_runs_on_8_connected_grids_and_says_why_not_with_4_moves():
    from uavplan.errors import InvalidInputError

    ex = make(algorithms=("astar", "jps"), connectivity=8)
    ex.to_end()
    blocked = blocked_of(THESIS)
    _states, route, _tree = shown(ex, "jps")
    assert route[0] == (0, 0) and route[-1] == (9, 9)
    # jump points joined by straight or diagonal runs of free cells, as long as A*'s least route
    length = 0.0
    for p, q in zip(route, route[1:]):
        dr, dc = q[0] - p[0], q[1] - p[1]
        n = max(abs(dr), abs(dc))
        assert dr in (0, n, -n) and dc in (0, n, -n)
        assert all(not blocked[p[0] + k * np.sign(dr), p[1] + k * np.sign(dc)] for k in range(n + 1))
        length += n * (2 ** 0.5 if dr and dc else 1.0)
    assert length == pytest.approx(ex.counters("astar")["route_cost"])
    assert ex.counters("jps")["expanded"] < ex.counters("astar")["expanded"]
    ex.set_connectivity(4)
    assert "8-connected" in ex.panels["jps"].status.value and "astar" not in ex.errors
    with pytest.raises(InvalidInputError, match="unknown algorithm 'jps'"):
        SearchExplorer(np.zeros((3, 3, 2), bool), (0, 0, 0), (2, 2, 1), ["jps"], view3d="static")


def test_go_to_moves_every_search_to_step_k_like_the_other_explorers_and_refuses_a_bad_step():
    from uavplan.errors import InvalidInputError

    ex, pressed = make(), make()
    ex.go_to(12)
    for _ in range(12):
        pressed.stepper.forward_button.click()
    assert ex.k == pressed.k == 12
    assert all(shown(ex, a) == shown(pressed, a) for a in ex.algorithms)
    for bad in (-1, ex.n_steps, 2.5, True, "3"):
        with pytest.raises(InvalidInputError, match="step"):
            ex.go_to(bad)
        assert ex.k == 12
