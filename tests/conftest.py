"""A headless, isolated harness: Agg backend, a private matplotlib config, one BLAS thread.

The shared reference data (../shared or $UAVPLAN_SHARED) is found through
:func:`uavplan.data.shared_path`; tests that need it skip with the reason when it is
missing, except under CI (CI set to anything), where a missing folder is a failure.
"""

from __future__ import annotations

import os
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MPLCONFIGDIR", tempfile.mkdtemp(prefix="uavplan-mpl-"))
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

from uavplan.data import shared_dir  # noqa: E402

# `make test` and CI: derandomized, so every run draws the same examples (a failure is
# reproducible and never comes and goes). `make test-all` explores: new random examples every
# run, five times as many; whatever it finds becomes an explicit @example.
settings.register_profile(
    "uavplan", deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=60,
    derandomize=True, database=None, print_blob=True,
)
settings.register_profile(
    "explore", deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=300,
    derandomize=False, print_blob=True,
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "uavplan"))


@pytest.fixture(scope="session")
def shared():
    """The shared data folder; skips (or fails under CI) when it is missing."""
    root = shared_dir()
    if not (root / "benchmarks").is_dir() or not (root / "data").is_dir():
        message = f"shared data not found at {root} (set UAVPLAN_SHARED)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return root


def pytest_collection_modifyitems(config, items):
    """Real-drone tests run only when UAVPLAN_HARDWARE=1."""
    if os.environ.get("UAVPLAN_HARDWARE") == "1":
        return
    skip = pytest.mark.skip(reason="needs real Tello drones; set UAVPLAN_HARDWARE=1 to run")
    for item in items:
        if "hardware" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(autouse=True)
def _agg_backend():
    """Keep matplotlib on Agg: importing ipympl (the widget tests do, even at collection) makes
    it the backend, and its toolbar then warns in every later test that makes a figure."""
    import sys

    if "matplotlib" in sys.modules:
        import matplotlib

        if (matplotlib.rcParams._get_backend_or_none() or "").lower() != "agg":
            matplotlib.use("Agg")
    yield
