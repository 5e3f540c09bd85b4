"""djitellopy 2.5.0 as an independent client of the emulator.

djitellopy binds fixed ports process-wide (``0.0.0.0:8889`` and ``:8890``), so it runs in
a subprocess, pointed at the emulator by setting ``Tello.CONTROL_UDP_PORT`` and
``STATE_UDP_PORT`` to free ports before the first instance and then
``t.address = (ip, port)``. The subprocess runs under
:class:`~uavplan.tello.testing.LoopbackGuard` with ``rebind_wildcard=True``: djitellopy's
wildcard binds become loopback binds (and are recorded), and any send outside
127.0.0.0/8 fails the test. Its state receiver only ever receives; the guard proves that
nothing it does sends elsewhere.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
import time

import pytest

from uavplan.sdk import STATE_FIELDS, parse_state
from uavplan.tello import Emulator
from uavplan.tello.addresses import is_loopback
from uavplan.tello.testing import loopback_session

pytestmark = pytest.mark.udp

TS = 10.0

FLY = r"""
import json, sys
from uavplan.tello.testing import LoopbackGuard
guard = LoopbackGuard(rebind_wildcard=True).install()
from djitellopy import Tello
cfg = json.loads(sys.argv[1])
Tello.CONTROL_UDP_PORT = cfg["control_port"]
Tello.STATE_UDP_PORT = cfg["state_port"]
Tello.LOGGER.setLevel("WARNING")
t = Tello(cfg["ip"])
t.address = (cfg["ip"], cfg["port"])
out = {}
t.connect()
out["battery"] = t.get_battery()
t.takeoff()
if cfg.get("lose_next"):
    open(cfg["lose_next"], "w").close()  # the test injects a lost reply now
    import time; time.sleep(0.2)
    try:
        t.send_control_command("forward 100", timeout=1)
        out["forward"] = "ok"
    except Exception as exc:
        out["forward"] = repr(exc)
else:
    t.move_forward(100)
    t.rotate_clockwise(90)
    t.move_up(50)
import time; time.sleep(0.3)
out["state"] = t.get_current_state()
out["height"] = t.get_height()
t.land()
t.end()
out["wildcard_binds"] = guard.wildcard_binds
out["destinations"] = sorted(guard.destinations)
out["violations"] = guard.violations
print(json.dumps(out))
"""

PARSE = r"""
import json, sys
from djitellopy import Tello
lines = json.load(sys.stdin)
print(json.dumps([{k: [type(v).__name__, v] for k, v in Tello.parse_state(line).items()} for line in lines]))
"""


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session() as guard:
        yield guard


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fly(emu, state_port, control_port, **extra):
    ip, port = emu.addresses[0]
    cfg = {"ip": ip, "port": port, "state_port": state_port, "control_port": control_port, **extra}
    proc = subprocess.run([sys.executable, "-c", FLY, json.dumps(cfg)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_djitellopy_flies_a_short_mission_on_the_emulator_and_sends_only_to_loopback():
    state_port, control_port = free_port(), free_port()
    with Emulator(1, port=0, state_port=state_port, time_scale=TS, seed=2) as emu:
        out = fly(emu, state_port, control_port)
        host = emu.hosts[0]
        sent = [c for _, _, c in emu.commands(host)]
        truth = emu.truth(host)
    assert sent == ["command", "takeoff", "forward 100", "cw 90", "up 50", "land"]  # get_battery reads the state
    assert out["battery"] == 100 and out["height"] == 130 and out["state"]["h"] == 130
    assert out["state"]["yaw"] == 90 and out["state"]["mpry"] == "0,0,0"
    assert (truth["x"][-1], truth["y"][-1], truth["z"][-1]) == pytest.approx((1.0, 0.0, 0.0))
    # djitellopy asked for wildcard binds (made loopback here); it sent to loopback only
    assert sorted(out["wildcard_binds"]) == sorted([control_port, state_port])
    assert out["violations"] == [] and all(is_loopback(d) for d in out["destinations"])


def test_every_state_line_the_emulator_sends_parses_with_djitellopys_parser():
    state_port, control_port = free_port(), free_port()
    with Emulator(1, port=0, state_port=state_port, time_scale=TS, seed=5, keep_state_lines=True) as emu:
        fly(emu, state_port, control_port)
        lines = emu.state_lines(emu.hosts[0])
    assert len(lines) > 50
    proc = subprocess.run([sys.executable, "-c", PARSE], input=json.dumps(lines), capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    theirs = json.loads(proc.stdout)
    for line, fields in zip(lines, theirs, strict=True):
        ours = parse_state(line)
        assert set(fields) == set(STATE_FIELDS)
        for key, (type_name, value) in fields.items():
            mine = getattr(ours, key)
            if key == "mpry":
                assert type_name == "str" and value == ",".join(map(str, mine))
            else:
                assert type_name == STATE_FIELDS[key][0].__name__, key
                assert value == mine, key


def test_djitellopy_resends_a_motion_after_a_lost_reply_which_is_why_uavplan_has_its_own_client(tmp_path):
    state_port, control_port = free_port(), free_port()
    flag = tmp_path / "lose"
    with Emulator(1, port=0, state_port=state_port, time_scale=TS) as emu:
        host = emu.hosts[0]

        def inject_when_asked():
            while not flag.exists():
                time.sleep(0.01)
            emu.inject(host, "reply_loss")
        watcher = threading.Thread(target=inject_when_asked, daemon=True)
        watcher.start()
        out = fly(emu, state_port, control_port, lose_next=str(flag))
        watcher.join(5)
        sent = [c for _, _, c in emu.commands(host)]
        truth = emu.truth(host)
    assert out["forward"] == "ok"
    assert sent.count("forward 100") == 2  # re-sent after the lost reply: the move ran twice
    assert truth["x"].max() == pytest.approx(2.0)
