"""Fixtures of the command-line tests."""

from __future__ import annotations

import threading

import pytest

from uavplan.tello.registry import open_objects
from uavplan.tello.testing import LoopbackGuard


@pytest.fixture
def loopback_only():
    """Every socket of the test stays on 127.0.0.0/8, and nothing is left open or flying after it."""
    with LoopbackGuard() as guard:
        yield guard
    assert guard.violations == []
    assert open_objects() == []
    assert not [t.name for t in threading.enumerate() if t.name.startswith("uavplan-mission")]
