"""Notebook 07 in JupyterLab in headless Chromium: what a person clicks and types, and what they see.

The notebook is opened and run once (Run All) for the module; the tests then use its live
widgets in order: blocks clicked into the builder's grid, an invalid start typed into the
drone table, Plan pressed with a block over a landing pad, and the flight panel's
Connect and Take-off on the emulator.

How the tests read the page:

* the grid is one image on a ``<canvas>``: a click counts when the pixel at the cell's
  centre turns the block colour (what the eye sees) and the status line counts it;
* errors and the failure notice are text next to the fields and in the plan view;
* the height: the flight panel writes each drone's latest height (its state's ``tof``, in
  cm) in a text label next to the live plots, four times a second; the test reads that
  label before and after Take-off, and also checks that the live plot's image was
  replaced meanwhile. A label is robust where reading a curve out of the plot's pixels
  is not.

Edit latency (click to changed pixel) is measured and written to
``out/test-artifacts/browser/latency.json``, never asserted.
"""

from __future__ import annotations

import json
import re
import statistics
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

NOTEBOOK = Path(__file__).resolve().parents[2] / "notebooks" / "07_builder_and_planner.py"
BLOCK_RGB = (90, 90, 90)  # uavplan.ui.grid_canvas.PALETTE[BLOCK]


@pytest.fixture(scope="module")
def nb(lab_page_factory, lab_server):
    """The notebook opened in a fresh workspace and run to its end."""
    lab = lab_page_factory()
    lab.open_notebook(lab_server.add_notebook(NOTEBOOK))
    lab.run_all(timeout=240)
    yield lab
    lab.page.close()
    lab_server.shutdown_kernels()


class Grid:
    """A builder's layer grid on the page: cell geometry from its CSS classes, clicks, pixels."""

    def __init__(self, lab, builder_index: int) -> None:
        self.lab = lab
        self.builder = lab.page.locator(".uavplan-builder").nth(builder_index)
        self.widget = self.builder.locator(".uavplan-builder-grid")
        classes = self.widget.get_attribute("class")
        self.nx, self.ny = (int(v) for v in re.search(r"uavplan-grid-size-(\d+)x(\d+)", classes).groups())
        self.cell = int(re.search(r"uavplan-grid-cell-(\d+)", classes).group(1))
        self.margin = int(re.search(r"uavplan-grid-margin-(\d+)", classes).group(1))
        self.canvas = self.widget.locator("canvas").first
        self.height = self.margin + self.ny * self.cell + 2

    def centre(self, i: int, j: int, at: float = 0.5) -> tuple[float, float]:
        """A point of cell (i, j) from the canvas's top-left corner [CSS px] (y grows upwards in the
        room); ``at`` 0.5 is the centre, 0.2 near its lower-left corner (beside a pad's mark)."""
        return self.margin + (i + at) * self.cell, self.height - (self.margin + (j + at) * self.cell)

    def pixel(self, i: int, j: int) -> tuple[int, int, int]:
        """The colour the cell shows (read beside the centre, where pads have their mark)."""
        x, y = self.centre(i, j, at=0.2)
        handle = self.canvas.element_handle()
        rgba = self.lab.page.evaluate("([c, x, y]) => Array.from(c.getContext('2d').getImageData(x, y, 1, 1).data)",
                                      [handle, x, y])
        return tuple(rgba[:3])

    def click(self, i: int, j: int) -> float:
        """Click a cell and wait until its pixel changes; the seconds that took."""
        before = self.pixel(i, j)
        self.canvas.scroll_into_view_if_needed()
        box = self.canvas.bounding_box()
        x, y = self.centre(i, j)
        handle = self.canvas.element_handle()
        t0 = time.perf_counter()
        self.lab.page.mouse.click(box["x"] + x, box["y"] + y)
        x, y = self.centre(i, j, at=0.2)
        self.lab.page.wait_for_function(
            """([c, x, y, old]) => {
                const p = c.getContext('2d').getImageData(x, y, 1, 1).data;
                return p[0] !== old[0] || p[1] !== old[1] || p[2] !== old[2];
            }""", arg=[handle, x, y, list(before)], polling="raf", timeout=10_000)
        return time.perf_counter() - t0


def status_blocks(builder) -> int:
    return int(re.match(r"(\d+) blocks", builder.locator(".uavplan-builder-status").inner_text()).group(1))


def test_run_all_shows_every_widget_without_errors(nb):
    assert nb.errors() == []
    for css in (".uavplan-builder", ".uavplan-setup", ".uavplan-plan-view", ".uavplan-flight-panel",
                ".uavplan-control-pad"):
        assert nb.page.locator(css).count() >= 1, css
    assert nb.blocked_requests == []


def test_clicked_blocks_appear_in_the_grid_and_in_the_room(nb):
    grid = Grid(nb, 0)
    assert (grid.nx, grid.ny) == (6, 6)
    before = status_blocks(grid.builder)
    assert before == 14  # the thesis's environment 1, built by the notebook
    for cell in [(2, 1), (2, 2), (1, 4)]:
        grid.click(*cell)
        assert grid.pixel(*cell) == BLOCK_RGB
    nb.page.wait_for_function("(el) => el.innerText.startsWith('17 blocks')",
                              arg=grid.builder.locator(".uavplan-builder-status").element_handle())
    grid.click(1, 4)  # a second click removes the block
    assert grid.pixel(1, 4) != BLOCK_RGB
    nb.page.wait_for_function("(el) => el.innerText.startsWith('16 blocks')",
                              arg=grid.builder.locator(".uavplan-builder-status").element_handle())
    grid.builder.scroll_into_view_if_needed()
    time.sleep(1.5)  # the 3D view follows a quarter of a second after the last edit
    nb.screenshot("builder", grid.builder, readme=True)


def test_an_invalid_start_is_marked_next_to_its_field_and_blocks_plan(nb):
    row = nb.page.locator(".uavplan-setup-row").nth(1)
    start = row.locator(".uavplan-setup-start input")
    error = row.locator(".uavplan-setup-start-error")
    plan_button = nb.page.locator(".uavplan-plan-button")
    start.fill("9, 9")
    error.filter(has_text="(9, 9) is outside the floor").wait_for()
    nb.page.wait_for_function("(b) => b.disabled", arg=plan_button.element_handle())
    start.fill("1, 1")
    error.filter(has_text="(1, 1) is on a block").wait_for()
    row.scroll_into_view_if_needed()
    nb.screenshot("setup-invalid-start", nb.page.locator(".uavplan-setup"))
    start.fill("0, 2")
    nb.page.wait_for_function("(e) => e.innerText.trim() === ''", arg=error.element_handle())
    nb.page.wait_for_function("(b) => !b.disabled", arg=plan_button.element_handle())


def test_plan_names_the_drone_whose_route_cannot_be_built(nb):
    grid = Grid(nb, 0)
    handle = grid.builder.locator(".uavplan-builder-layer .noUi-handle").first
    handle.focus()
    nb.page.keyboard.press("ArrowRight")  # the layer slider: layer 0 -> 1
    grid.builder.locator(".uavplan-builder-layer-height", has_text="0.5–1 m").wait_for()
    grid.click(5, 5)  # a block over drone 4's landing pad, 0.5-1 m up
    nb.page.locator(".uavplan-plan-button").click()
    dialog = nb.page.locator(".uavplan-failure-dialog")
    dialog.wait_for()
    text = dialog.inner_text()
    assert "Route not built for drone 4" in text and "(5, 5, 1)" in text
    assert dialog.count() == 1  # the other three are planned
    nb.page.locator(".uavplan-plan-message", has_text="3 of 4 drones planned").wait_for()
    view = nb.page.locator(".uavplan-plan-view")
    view.scroll_into_view_if_needed()
    time.sleep(1.0)  # the 3D view's frame comes when the browser asks for it
    nb.screenshot("plan-failure", view, readme=True)
    grid.builder.locator(".uavplan-builder-undo").click()
    nb.page.locator(".uavplan-plan-button").click()
    nb.page.locator(".uavplan-plan-message", has_text="4 of 4 drones planned").wait_for()
    nb.page.wait_for_function("() => document.querySelectorAll('.uavplan-failure-dialog').length === 0")


def test_take_off_raises_the_emulated_drones_height_in_the_live_panel(nb):
    panel = nb.page.locator(".uavplan-flight-panel")
    panel.scroll_into_view_if_needed()
    takeoff = panel.locator(".uavplan-flight-takeoff")
    assert takeoff.is_disabled()  # the notebook disconnected at its end
    assert not panel.locator(".uavplan-flight-emergency").is_disabled()
    panel.locator(".uavplan-flight-connect").click()
    panel.locator(".uavplan-flight-state", has_text="[on_ground]").wait_for(timeout=30_000)
    panel.locator(".uavplan-preflight", has_text="ready").wait_for()
    assert panel.locator(".uavplan-preflight").inner_text().count("ready") == 4
    # the label is re-rendered four times a second: query it afresh every time
    height = "parseInt(document.querySelector(\".uavplan-flight-panel .uavplan-height[data-drone='1']\").innerText)"
    nb.page.wait_for_function(f"() => {height} === 0")
    plot = panel.locator(".uavplan-flight-live-plot")
    plot_before = plot.get_attribute("src")
    nb.page.wait_for_function("(b) => !b.disabled", arg=takeoff.element_handle())
    takeoff.click()
    nb.page.wait_for_function(f"() => {height} >= 50", timeout=30_000)
    # the label shows the climb while the take-off command still runs (one action at a time: Land is
    # enabled once it has returned, which the browser learns a moment later)
    land = panel.locator(".uavplan-flight-land")
    nb.page.wait_for_function("(b) => !b.disabled", arg=land.element_handle(), timeout=30_000)
    assert land.is_enabled() and takeoff.is_disabled()
    nb.page.wait_for_function("([img, old]) => img.getAttribute('src') !== old",
                              arg=[plot.element_handle(), plot_before], timeout=10_000)
    time.sleep(1.2)  # let the live plot draw the climb before the picture
    nb.screenshot("flight-panel", panel, readme=True)
    land.click()
    nb.page.wait_for_function(f"() => {height} <= 15", timeout=30_000)
    panel.locator(".uavplan-flight-state", has_text="[on_ground]").wait_for(timeout=30_000)
    panel.locator(".uavplan-flight-disconnect").click()
    panel.locator(".uavplan-flight-state", has_text="[disconnected]").wait_for(timeout=30_000)


def test_edit_latency_of_a_20_by_20_layer_is_measured(nb, artifacts):
    grid = Grid(nb, 1)
    assert (grid.nx, grid.ny) == (20, 20)
    cells = [(i, 3) for i in range(2, 8)] + [(i, 15) for i in range(12, 16)]
    latencies = [grid.click(*cell) for cell in cells]
    assert all(grid.pixel(*cell) == BLOCK_RGB for cell in cells)
    nb.page.wait_for_function("(el) => el.innerText.startsWith('154 blocks')",
                              arg=grid.builder.locator(".uavplan-builder-status").element_handle())
    small = Grid(nb, 0)
    small_latencies = [small.click(*cell) for cell in [(2, 0), (2, 0), (1, 2), (1, 2)]]
    report = {"layer_20x20_s": latencies, "layer_6x6_s": small_latencies,
              "median_20x20_s": statistics.median(latencies), "median_6x6_s": statistics.median(small_latencies)}
    (artifacts / "latency.json").write_text(json.dumps(report, indent=1) + "\n")
    print(f"\nclick-to-pixel latency: 20x20 median {report['median_20x20_s'] * 1000:.0f} ms, "
          f"6x6 median {report['median_6x6_s'] * 1000:.0f} ms")
