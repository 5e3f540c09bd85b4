"""The harness itself: Lab opens a notebook in a fresh workspace, runs all cells, widgets render."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.browser


def test_run_all_renders_a_widget_and_makes_no_outside_request(lab):
    name = lab.server.add_cells("harness.ipynb", [
        "import ipywidgets as w\nlabel = w.Label('harness ' + str(6 * 7))\nlabel",
        "label.value = label.value + ' updated'",
    ])
    lab.open_notebook(name)
    lab.run_all()
    label = lab.page.locator(".widget-label", has_text="harness 42")
    label.wait_for()
    assert label.inner_text() == "harness 42 updated"
    assert lab.errors() == []
    lab.screenshot("harness")
    assert lab.blocked_requests == []
