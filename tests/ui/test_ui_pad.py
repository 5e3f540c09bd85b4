"""ControlPad: sticks from buttons, keys and a gamepad; the emulated drone moves the way they say."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("ipywidgets")

from uavplan.errors import InvalidInputError
from uavplan.tello.testing import LoopbackGuard
from uavplan.ui import ControlPad
from uavplan.ui.control_pad import KEYS, MOVES, gamepad_rc, rc_for
from uavplan.ui.flight_control import FlightControl

SCALE = 20.0


@given(st.sampled_from(sorted(MOVES)), st.integers(10, 100))
def test_each_command_moves_exactly_one_stick(command, speed):
    sticks = rc_for(command, speed)
    axis, sign = MOVES[command]
    assert [abs(v) for i, v in enumerate(sticks) if i != axis] == [0, 0, 0]
    assert sticks[axis] == sign * speed


def test_the_sticks_mean_what_the_sdk_says():
    # rc a b c d: a left/right, b forward/back, c up/down, d yaw (SDK 2.0 guide)
    assert rc_for("right", 30) == (30, 0, 0, 0) and rc_for("left", 30) == (-30, 0, 0, 0)
    assert rc_for("forward", 30) == (0, 30, 0, 0) and rc_for("back", 30) == (0, -30, 0, 0)
    assert rc_for("up", 30) == (0, 0, 30, 0) and rc_for("down", 30) == (0, 0, -30, 0)
    assert rc_for("yaw_right", 30) == (0, 0, 0, 30) and rc_for("stop", 30) == (0, 0, 0, 0)
    with pytest.raises(InvalidInputError, match="unknown pad command"):
        rc_for("barrel_roll", 30)


@given(st.lists(st.floats(-1.5, 1.5), min_size=4, max_size=4), st.integers(10, 100))
def test_gamepad_sticks_are_bounded_signed_and_rest_in_the_dead_zone(axes, speed):
    lx, ly, rx, ry = axes
    sticks = gamepad_rc(axes, speed)
    # left stick: right is +a, up (negative y on a gamepad) is forward +b; right stick: up climbs, right turns
    wanted = (lx, -ly, -ry, rx)
    for v, w in zip(sticks, wanted):
        assert abs(v) <= speed
        assert (v == 0) == (abs(w) < 0.1)
        assert v == 0 or (v > 0) == (w > 0)
    assert gamepad_rc([0, -1, 0, 0], speed) == (0, speed, 0, 0)


@pytest.mark.udp
def test_buttons_and_keys_move_the_emulated_drone_and_stop_it():
    with LoopbackGuard() as guard:
        control = FlightControl()
        pad = ControlPad(control, speed=50, pulse_s=1.0)
        assert all(b.disabled for b in pad.buttons.values())  # nothing to move yet
        control.connect_emulator({1: "127.0.0.11", 2: "127.0.0.12"}, {1: (0, 0, 0), 2: (1, 0, 0)},
                                 time_scale=SCALE)
        try:
            assert pad.drone == 1 and list(pad.drone_input.options) == [1, 2]
            with pytest.raises(InvalidInputError, match="take off first"):
                pad.press("forward")
            control.takeoff()
            assert not any(b.disabled for b in pad.buttons.values())

            def pose(host="127.0.0.11"):
                t = control.emulator.truth(host)
                return np.array([t["x"][-1], t["y"][-1], t["z"][-1]])

            start = pose()
            pad.buttons["forward"].click()  # 1 drone second at 50 %: about 0.5 m along +x (yaw 0)
            time.sleep(3.0 / SCALE)
            assert pad.sent[-1] == (1, (0, 0, 0, 0))  # the pulse ended with a stop
            moved = pose() - start
            assert 0.3 < moved[0] < 0.8 and abs(moved[1]) < 0.05 and abs(moved[2]) < 0.05
            still = pose()
            time.sleep(1.0 / SCALE)
            assert np.allclose(pose(), still, atol=0.01)

            # keys through ipympl's own messages, as the browser sends them: w held climbs
            canvas = pad.keypad.canvas
            canvas.manager.handle_json({"type": "key_press", "key": "kw", "guiEvent": {}})
            assert pad.sent[-1] == (1, (0, 0, 50, 0))
            canvas.manager.handle_json({"type": "key_press", "key": "kArrowRight", "guiEvent": {}})
            assert pad.sent[-1] == (1, (50, 0, 50, 0))  # two keys at once add up
            canvas.manager.handle_json({"type": "key_release", "key": "kw", "guiEvent": {}})
            assert pad.sent[-1] == (1, (50, 0, 0, 0))
            canvas.manager.handle_json({"type": "key_press", "key": "k ", "guiEvent": {}})
            assert pad.sent[-1] == (1, (0, 0, 0, 0))  # space stops everything
            assert np.allclose(pose("127.0.0.12")[:2], (1.0, 0.0), atol=0.01)  # the other drone never moved
            pad.stick([0.0, 0.0, 0.0, -1.0])  # a gamepad's right stick up: climb
            assert pad.sent[-1] == (1, (0, 0, 50, 0))
            pad.press("stop")
            control.land()
            assert all(b.disabled for b in pad.buttons.values())
        finally:
            control.close()
    assert guard.violations == []


def test_every_key_is_a_known_command():
    assert set(KEYS.values()) <= set(MOVES) | {"stop"}
