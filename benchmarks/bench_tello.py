"""Tello client and state receiver on loopback, side by side with a bare socket and djitellopy.

1. Command round trip: ``battery?`` to an emulated drone that answers at once
   (zero latency), timed from the call to its return: a bare UDP socket (the floor),
   ``uavplan.tello.Tello.send``, and djitellopy 2.5.0 (in a subprocess: it binds fixed
   ports) with its ``send_read_command``.
2. State receiver capacity: a separate process sends real state lines from 50 loopback
   addresses at rising rates; the largest rate received without loss, in lines per
   second. And the parsers alone on the same lines: ours against djitellopy's.

Run: ``.venv/bin/python benchmarks/bench_tello.py`` (about 1 min; ``--quick`` for less).
Numbers are medians over the run; this script prints a Markdown table and ratios.
"""

from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
import time

import numpy as np

from uavplan.sdk import parse_state
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.tello import Emulator, StateReceiver, Tello
from uavplan.tello.addresses import fleet_addresses

INSTANT = FlightEnvelope(latency=(0.0, 0.0))

DJI_RTT = r"""
import json, socket, sys, time
from djitellopy import Tello
cfg = json.loads(sys.argv[1])
Tello.CONTROL_UDP_PORT, Tello.STATE_UDP_PORT = cfg["control_port"], cfg["state_port"]
Tello.LOGGER.setLevel("WARNING")
_bind = socket.socket.bind
socket.socket.bind = lambda s, a: _bind(s, ("127.0.0.1", a[1]) if a[0] in ("", "0.0.0.0") else a)
t = Tello(cfg["ip"]); t.address = (cfg["ip"], cfg["port"])
t.send_control_command("command")
times = []
for _ in range(cfg["n"]):
    time.sleep(0.12)  # past its own 0.1 s spacing between commands
    t0 = time.perf_counter(); t.send_read_command("battery?"); times.append(time.perf_counter() - t0)
print(json.dumps(times))
"""

BLAST = r"""
import json, socket, sys, time
cfg = json.loads(sys.argv[1])
socks = []
for ip in cfg["ips"]:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind((ip, 0)); socks.append(s)
lines = [l.encode() for l in cfg["lines"]]
dest = ("127.0.0.1", cfg["port"])
rate, seconds = cfg["rate"], cfg["seconds"]
n = int(rate * seconds); sent = 0; start = time.perf_counter()
while sent < n:
    due = int((time.perf_counter() - start) * rate) + 1
    while sent < min(due, n):
        socks[sent % len(socks)].sendto(lines[sent % len(lines)], dest); sent += 1
    time.sleep(0.0005)
print(sent)
"""


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _summary(times: list[float]) -> tuple[float, float]:
    a = np.array(times) * 1e3
    return float(np.median(a)), float(np.percentile(a, 99))


def round_trip(n: int) -> dict[str, tuple[float, float]]:
    out = {}
    state_port = _free_port()
    with Emulator(1, port=0, state_port=state_port, envelope=INSTANT, seed=1) as emu:
        address = emu.addresses[0]
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as raw:
            raw.bind(("127.0.0.1", 0))
            raw.connect(address)
            raw.settimeout(1.0)
            raw.send(b"command")
            raw.recv(100)
            times = []
            for _ in range(n):
                time.sleep(0.025)
                t0 = time.perf_counter()
                raw.send(b"battery?")
                raw.recv(100)
                times.append(time.perf_counter() - t0)
            out["bare UDP socket"] = _summary(times)
        # command_gap=0: the client's pacing between commands (100 ms by default, as djitellopy) is not
        # part of the round trip; the 25 ms sleep covers its 20 ms floor
        with Tello(address, state_port=None, keepalive=False, envelope=INSTANT, command_gap=0.0) as tello:
            tello.connect()
            times = []
            for _ in range(n):
                time.sleep(0.025)  # past the client's quiet gap between commands
                t0 = time.perf_counter()
                assert tello.send("battery?").ok
                times.append(time.perf_counter() - t0)
            out["uavplan Tello.send"] = _summary(times)
        cfg = {"ip": address[0], "port": address[1], "control_port": _free_port(), "state_port": state_port,
               "n": max(10, n // 4)}
        proc = subprocess.run([sys.executable, "-c", DJI_RTT, json.dumps(cfg)], capture_output=True, text=True,
                              timeout=300)
        if proc.returncode == 0:
            out["djitellopy send_read_command"] = _summary(json.loads(proc.stdout))
        else:
            print("djitellopy run failed:", proc.stderr.strip().splitlines()[-1:], file=sys.stderr)
    return out


def sample_lines(count: int = 200) -> list[str]:
    """Real state lines from an emulated flight."""
    state_port = _free_port()
    with StateReceiver(["127.0.0.11"], port=state_port, time_scale=20) as rx, \
            Emulator(1, port=0, state_port=state_port, time_scale=20, keep_state_lines=True) as emu, \
            Tello(emu.addresses[0], state_receiver=rx, time_scale=20, keepalive=False) as t:
        t.connect()
        t.takeoff()
        t.forward(100)
        t.land()
        lines = emu.state_lines(emu.hosts[0])
    return (lines * (count // len(lines) + 1))[:count]


def capacity(rates: list[int], seconds: float, lines: list[str]) -> list[tuple[int, int, int]]:
    ips = fleet_addresses(50)
    out = []
    for rate in rates:
        with StateReceiver(ips, port=0) as rx:
            cfg = {"ips": ips, "lines": lines, "port": rx.port, "rate": rate, "seconds": seconds}
            proc = subprocess.run([sys.executable, "-c", BLAST, json.dumps(cfg)], capture_output=True, text=True,
                                  timeout=120)
            sent = int(proc.stdout)
            time.sleep(0.3)
            got = sum(rx.count(ip) for ip in ips)
        out.append((rate, sent, got))
    return out


def parse_rates(lines: list[str], repeat: int) -> dict[str, float]:
    out = {}
    t0 = time.perf_counter()
    for _ in range(repeat):
        for line in lines:
            parse_state(line)
    out["uavplan parse_state"] = repeat * len(lines) / (time.perf_counter() - t0)
    try:
        import logging

        from djitellopy import Tello as DjiTello

        DjiTello.LOGGER.setLevel(logging.WARNING)
        t0 = time.perf_counter()
        for _ in range(repeat):
            for line in lines:
                DjiTello.parse_state(line)
        out["djitellopy Tello.parse_state"] = repeat * len(lines) / (time.perf_counter() - t0)
    except ImportError:
        pass
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer samples")
    args = parser.parse_args(argv)
    n = 100 if args.quick else 400
    print("## Command round trip on loopback (`battery?`, emulator answering at once)\n")
    rtt = round_trip(n)
    base = rtt["bare UDP socket"][0]
    print("| client | median [ms] | p99 [ms] | median / bare socket |")
    print("|---|---:|---:|---:|")
    for name, (median, p99) in rtt.items():
        print(f"| {name} | {median:.3f} | {p99:.3f} | {median / base:.1f}x |")
    lines = sample_lines()
    print("\n## State receiver: 50 senders, lines per second received without loss\n")
    rates = [2000, 5000, 10000, 20000] if args.quick else [2000, 5000, 10000, 20000, 40000, 80000]
    results = capacity(rates, 1.0 if args.quick else 2.0, lines)
    print("| offered [lines/s] | sent | received | lost |")
    print("|---:|---:|---:|---:|")
    for rate, sent, got in results:
        print(f"| {rate} | {sent} | {got} | {sent - got} |")
    lossless = [rate for rate, sent, got in results if got == sent]
    print(f"\nlargest rate without loss: {max(lossless) if lossless else 0} lines/s "
          f"(50 drones at 10 Hz need 500)")
    print("\n## Parsing the same state lines\n")
    rates_parse = parse_rates(lines, 50 if args.quick else 250)
    ours = rates_parse["uavplan parse_state"]
    print("| parser | lines/s | ratio to uavplan |")
    print("|---|---:|---:|")
    for name, value in rates_parse.items():
        print(f"| {name} | {value:,.0f} | {value / ours:.2f} |")
    print(f"\n({n} round trips; Python {sys.version.split()[0]})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
