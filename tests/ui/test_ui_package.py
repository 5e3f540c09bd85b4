"""``import uavplan.ui`` stays light: ipywidgets and matplotlib load when a widget is first used."""

from __future__ import annotations

import subprocess
import sys


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-W", "error", "-c", code + "\nimport sys\nprint(' '.join(sys.modules))"],
                         capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_importing_the_package_and_the_checks_loads_no_widget_library():
    loaded = _modules_after("import uavplan.ui, uavplan.ui.entries, uavplan.ui.report_html, uavplan.ui.flight_control")
    assert not {"ipywidgets", "matplotlib", "ipympl", "IPython"} & loaded


def test_a_name_of_the_package_loads_its_widget_on_first_use():
    loaded = _modules_after("import uavplan.ui\nuavplan.ui.DroneSetup")
    assert "uavplan.ui.drone_setup" in loaded and "uavplan.ui.builder" not in loaded
    assert "ipywidgets" not in loaded  # the class is there; ipywidgets comes with the first widget
    import uavplan.ui

    try:
        uavplan.ui.Nothing  # noqa: B018
    except AttributeError as exc:
        assert "no attribute 'Nothing'" in str(exc)
    else:
        raise AssertionError("uavplan.ui.Nothing should not exist")
