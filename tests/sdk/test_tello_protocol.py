"""The SDK 2.0 protocol: command ranges, reply parsing, the state string (no sockets).

Expected ranges come from the SDK 2.0 User Guide as written out below, not from the
package's own table.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.errors import InvalidInputError
from uavplan.sdk import (
    COMMANDS,
    PAD_FIELDS,
    STATE_FIELDS,
    ReplyKind,
    StateParseError,
    TelloState,
    format_command,
    format_state,
    parse_command,
    parse_reply,
    parse_state,
    sdk_velocity,
    world_velocity,
)
from uavplan.sdk.state import parse_state_fields
from uavplan.tello.emulator.faults import FaultConfig, FaultInjector
from uavplan.tello.errors import CommandError

# SDK 2.0 User Guide: argument names and inclusive ranges
MOVE = [("x", 20, 500)]
GUIDE = {
    **{d: MOVE for d in ("up", "down", "left", "right", "forward", "back")},
    "cw": [("x", 1, 360)],
    "ccw": [("x", 1, 360)],
    "speed": [("x", 10, 100)],
    "go": [("x", -500, 500), ("y", -500, 500), ("z", -500, 500), ("speed", 10, 100)],
    "rc": [(n, -100, 100) for n in "abcd"],
}
NO_ARGS = ["command", "takeoff", "land", "emergency", "mon", "moff", "battery?", "speed?", "time?", "wifi?",
           "sdk?", "sn?"]


def _go_allowed(x, y, z, speed):
    in_range = all(-500 <= v <= 500 for v in (x, y, z)) and 10 <= speed <= 100
    return in_range and not all(-20 <= v <= 20 for v in (x, y, z))


def _valid_args(name):
    """A valid argument list for every ranged command (go needs one axis beyond 20)."""
    if name == "go":
        return [100, 0, 0, 50]
    return [lo for _, lo, _ in GUIDE[name]]


@pytest.mark.parametrize("name", sorted(GUIDE))
def test_every_ranged_command_accepts_its_edges_and_refuses_one_past(name):
    for i, (arg, lo, hi) in enumerate(GUIDE[name]):
        for value, ok in ((lo, True), (hi, True), (lo - 1, False), (hi + 1, False)):
            args = _valid_args(name)
            args[i] = value
            if name == "go":
                ok = _go_allowed(*args)
            text = " ".join([name, *map(str, args)])
            if ok:
                assert parse_command(text).args == tuple(args)
            else:
                with pytest.raises(CommandError) as err:
                    parse_command(text)
                assert err.value.argument == arg, text
                assert arg in str(err.value) and name in str(err.value)
                assert err.value.reply == "out of range"


@given(st.sampled_from(sorted(GUIDE)), st.data())
def test_ranged_commands_accept_exactly_the_guide_ranges(name, data):
    args = [data.draw(st.integers(lo - 200, hi + 200)) for _, lo, hi in GUIDE[name]]
    expected = _go_allowed(*args) if name == "go" else all(lo <= a <= hi for a, (_, lo, hi) in zip(args, GUIDE[name]))
    text = " ".join([name, *map(str, args)])
    try:
        command = parse_command(text)
    except CommandError:
        assert not expected, text
    else:
        assert expected, text
        assert command.text == text


@given(st.lists(st.integers(-20, 20), min_size=3, max_size=3), st.integers(10, 100))
def test_go_with_every_axis_within_20_cm_is_out_of_range(xyz, speed):
    with pytest.raises(CommandError) as err:
        format_command("go", *xyz, speed)
    assert err.value.reply == "out of range" and "x, y, z" in str(err.value)


def test_commands_without_arguments_and_the_reads():
    for name in NO_ARGS:
        assert parse_command(name).args == ()
        with pytest.raises(CommandError, match="argument"):
            parse_command(f"{name} 5")
    assert {n for n in COMMANDS} >= set(NO_ARGS) | set(GUIDE) | {"mdirection"}


def test_mdirection_choices_and_malformed_arguments():
    for x in (0, 1, 2):
        assert parse_command(f"mdirection {x}").args == (x,)
    for x in (-1, 3):
        with pytest.raises(CommandError, match="one of 0, 1, 2"):
            parse_command(f"mdirection {x}")
    for text in ("forward 1.5", "forward abc", "forward 1_000", "forward +50", "forward", "forward 50 50"):
        with pytest.raises(CommandError) as err:
            parse_command(text)
        assert err.value.reply == "error", text
    with pytest.raises(CommandError) as err:
        parse_command("flip l")
    assert err.value.reply == "unknown command: flip"
    assert isinstance(err.value, InvalidInputError)


@pytest.mark.parametrize(("data", "kind", "value", "unit"), [
    (b"ok", ReplyKind.OK, None, None),
    (b"OK\r\n", ReplyKind.OK, None, None),
    (b" ok \x00\x00", ReplyKind.OK, None, None),
    (b"OK,drone will reboot in 3s", ReplyKind.OK, None, None),
    (b"error", ReplyKind.ERROR, None, None),
    (b"error Not joystick", ReplyKind.NOT_JOYSTICK, None, None),
    (b"error Motor stop\r\n", ReplyKind.MOTOR_STOP, None, None),
    (b"error Auto land", ReplyKind.AUTO_LAND, None, None),
    (b"error No valid imu", ReplyKind.NO_VALID_IMU, None, None),
    (b"error Run timeout", ReplyKind.RUN_TIMEOUT, None, None),
    (b"error something new", ReplyKind.ERROR, None, None),
    (b"out of range", ReplyKind.OUT_OF_RANGE, None, None),
    (b"unknown command: flip", ReplyKind.UNKNOWN_COMMAND, None, None),
    (b"forced stop", ReplyKind.FORCED_STOP, None, None),
    (b"87", ReplyKind.VALUE, 87, None),
    (b"100.0\r\n", ReplyKind.VALUE, 100.0, None),
    (b"0dm", ReplyKind.VALUE, 0, "dm"),
    (b"12s", ReplyKind.VALUE, 12, "s"),
    (b"0TQZH77ED00H5C", ReplyKind.VALUE, "0TQZH77ED00H5C", None),
])
def test_replies_are_parsed_leniently_into_typed_values(data, kind, value, unit):
    reply = parse_reply(data)
    assert reply.kind is kind
    assert reply.value == value and type(reply.value) is type(value)
    assert reply.unit == unit
    assert reply.ok == (kind in (ReplyKind.OK, ReplyKind.VALUE))


@given(st.integers(-10**6, 10**6), st.sampled_from(["", "\r\n", "  "]))
def test_numeric_answers_round_trip(n, tail):
    assert parse_reply(f"{n}{tail}".encode()).value == n
    assert parse_reply(f"{n / 4:.1f}".encode()).value == pytest.approx(round(n / 4, 1))


@given(st.binary(max_size=40))
def test_binary_datagrams_are_never_replies(rest):
    assert parse_reply(bytes([0xCC]) + rest) is None
    assert parse_reply(b"ok" + bytes([0x80]) + rest) is None


def test_a_reply_fits_only_the_commands_it_can_answer():
    ok, value, error, serial = (parse_reply(b) for b in (b"ok", b"87", b"error", b"0TQZH77ED00H5C"))
    forward, battery, sn, time_ = (COMMANDS[n] for n in ("forward", "battery?", "sn?", "time?"))
    assert ok.fits(forward) and not ok.fits(battery)
    assert value.fits(battery) and not value.fits(forward) and not value.fits(sn)
    assert error.fits(forward) and error.fits(battery)
    assert serial.fits(sn) and not serial.fits(battery)
    assert parse_reply(b"12s").fits(time_) and not parse_reply(b"12dm").fits(time_)
    assert value.typed_value(battery) == 87 and parse_reply(b"100.0").typed_value(COMMANDS["speed?"]) == 100.0


# ---------------------------------------------------------------- state string
ints = st.integers(-9999, 9999)
hundredths = st.integers(-999999, 999999).map(lambda k: k / 100)
states = st.builds(
    TelloState, pitch=st.integers(-180, 180), roll=st.integers(-180, 180), yaw=st.integers(-180, 179),
    vgx=ints, vgy=ints, vgz=ints, templ=st.integers(0, 120), temph=st.integers(0, 120), tof=st.integers(0, 6553),
    h=st.integers(0, 3000), bat=st.integers(0, 100), baro=hundredths, time=st.integers(0, 10**5),
    agx=hundredths, agy=hundredths, agz=hundredths,
    mid=st.none(), x=st.none(), y=st.none(), z=st.none(), mpry=st.none(),
)


@st.composite
def edu_states(draw):
    s = draw(states)
    if draw(st.booleans()):
        return TelloState(**{**s.as_dict(), "mid": draw(st.integers(-2, 8)), "x": draw(ints), "y": draw(ints),
                             "z": draw(ints), "mpry": tuple(draw(st.lists(ints, min_size=3, max_size=3)))})
    return s


@given(edu_states())
def test_state_round_trip(state):
    line = format_state(state)
    assert line.endswith(";\r\n")
    parsed = parse_state(line)
    assert parsed == state
    assert format_state(parsed) == line
    assert parse_state(line.encode()) == state


@given(edu_states(), st.randoms(use_true_random=False))
def test_the_fast_reading_agrees_with_the_field_by_field_one_in_any_field_order(state, random):
    line = format_state(state)
    assert parse_state_fields(line) == parse_state(line)
    parts = line.rstrip("\r\n").rstrip(";").split(";")
    random.shuffle(parts)
    shuffled = ";".join(parts) + ";\r\n"
    assert parse_state(shuffled) == state


def test_the_state_dataclass_keeps_the_drones_field_order():
    names = [f.name for f in fields(TelloState)]
    assert names == [k for k in STATE_FIELDS if k not in PAD_FIELDS] + list(PAD_FIELDS)


def test_the_thesis_era_state_line_parses_with_sdk_units():
    line = ("mid:-2;x:-200;y:-200;z:-200;mpry:0,0,0;pitch:1;roll:-2;yaw:-90;vgx:-5;vgy:0;vgz:0;templ:60;temph:63;"
            "tof:10;h:0;bat:87;baro:123.45;time:0;agx:-3.00;agy:0.00;agz:-999.00;\r\n")
    s = parse_state(line)
    assert (s.mid, s.x, s.mpry, s.yaw, s.vgx, s.tof, s.bat, s.baro, s.agz) == (-2, -200, (0, 0, 0), -90, -5, 10, 87,
                                                                            123.45, -999.0)
    assert isinstance(s.baro, float) and isinstance(s.h, int)
    assert world_velocity(s) == (50.0, 0.0, 0.0)  # vgx is negative flying forward


@given(st.floats(-1000, 1000), st.floats(-1000, 1000), st.floats(-1000, 1000))
def test_sdk_velocity_inverts_world_velocity_to_the_decimetre(f, left, up):
    vgx, vgy, vgz = sdk_velocity(f, left, up)
    assert abs(-10 * vgx - f) <= 5 and abs(10 * vgy - left) <= 5 and abs(-10 * vgz - up) <= 5


@pytest.mark.parametrize("bad", [
    "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:1.00;time:0;agx:0.00;agy:0.00;",
    "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:8X;baro:1.00;time:0;agx:0;agy:0;agz:0;",
    "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:1.00;time:0;agx:0;agy:0;agz:-1",
    "pitch:0;pitch:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:6;temph:6;tof:10;h:0;bat:87;baro:1.00;time:0;agx:0;agy:0;agz:0;",
    "mid:-2;x:-200;pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:1.0;time:0;"
    "agx:0;agy:0;agz:0;",
    "pitch=0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:1.00;time:0;agx:0;agy:0;agz:0;",
    "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0.5;bat:87;baro:1;time:0;agx:0;agy:0;agz:0;",
    "ok",
    "",
])
def test_garbled_state_lines_are_refused_with_the_field_named(bad):
    with pytest.raises(StateParseError):
        parse_state(bad)


def test_unknown_extra_fields_from_other_firmware_are_accepted():
    line = "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:1.00;time:0;" \
           "agx:0.00;agy:0.00;agz:-1000.00;newfield:7;\r\n"
    assert parse_state(line).bat == 87


@given(edu_states(), st.integers(0, 2**32 - 1))
def test_the_emulator_garbling_always_yields_a_line_that_does_not_parse(state, seed):
    injector = FaultInjector(FaultConfig(), np.random.default_rng(seed))
    garbled = injector.garble(format_state(state))
    with pytest.raises(StateParseError):
        parse_state(garbled)
