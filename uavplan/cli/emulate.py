"""``uavplan emulate``: run a fleet of emulated Tello EDU drones in the foreground.

``uavplan emulate --drones 4 [--base 127.0.0.11] [--time-scale 10] [--seed 1]
[--drift position=2,heading=0.3] [--faults reply_loss=0.02,late=0.01]`` binds drone *i*
to ``base + i`` port 8889 and runs until Ctrl-C (or ``--duration`` wall seconds). A
client then flies it like real drones: ``Swarm(["127.0.0.11", …], time_scale=10)``.
Exit codes: 0 after a clean stop, 2 for invalid options (a non-loopback address, a port
in use, a malformed ``--drift``/``--faults``).
"""

from __future__ import annotations

import argparse
import csv
import sys
import time

from uavplan.errors import InvalidInputError
from uavplan.tello.addresses import COMMAND_PORT, DEFAULT_BASE, STATE_PORT
from uavplan.tello.emulator import FAULT_KINDS, TRUTH_COLUMNS, Drift, Emulator, FaultConfig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--drones", type=int, default=4, help="number of drones (default 4)")
    parser.add_argument("--base", default=DEFAULT_BASE,
                        help=f"address of drone 1, in 127.0.0.0/8 (default {DEFAULT_BASE})")
    parser.add_argument("--port", type=int, default=COMMAND_PORT, help="command port of every drone (default 8889)")
    parser.add_argument("--state-port", type=int, default=STATE_PORT,
                        help="port the state goes to on the sender of `command` (default 8890)")
    parser.add_argument("--time-scale", type=float, default=1.0, help="emulated seconds per wall second (default 1)")
    parser.add_argument("--seed", type=int, default=1, help="seed of every random draw (default 1)")
    parser.add_argument("--drift", default="", help="drift of the true pose, e.g. position=2,heading=0.3,scale=0.02 "
                        "(cm/sqrt(s), deg/sqrt(s), fraction; default none)")
    parser.add_argument("--faults", default="", help="fault rates, e.g. reply_loss=0.02,late=0.01; kinds: "
                        + ", ".join(FAULT_KINDS) + " (default none)")
    parser.add_argument("--battery", type=float, default=100.0, help="battery at power-on in %% (default 100)")
    parser.add_argument("--duration", type=float, default=None, help="stop after this many wall seconds")
    parser.add_argument("--truth-log", default=None, help="write the true poses of every drone to this CSV on exit")


def _write_truth(emu: Emulator, path: str) -> None:
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["host", *TRUTH_COLUMNS, "monotonic"])
        for host in emu.hosts:
            cols = emu.truth(host)
            for i in range(len(cols["t"])):
                out.writerow([host, *(cols[c][i] for c in TRUTH_COLUMNS), cols["monotonic"][i]])


def run(args: argparse.Namespace) -> int:
    try:
        emu = Emulator(args.drones, base=args.base, port=args.port, state_port=args.state_port,
                       time_scale=args.time_scale, seed=args.seed, drift=Drift.parse(args.drift),
                       faults=FaultConfig.parse(args.faults), battery=args.battery)
        emu.start()
    except InvalidInputError as exc:
        print(f"uavplan emulate: {exc}", file=sys.stderr)
        return 2
    try:
        for i, (ip, port) in enumerate(emu.addresses):
            print(f"drone {i + 1}: {ip}:{port}")
        print(f"state to port {emu.state_port} of the sender of `command`; time scale {emu.time_scale:g}; "
              "Ctrl-C to stop", flush=True)
        end = None if args.duration is None else time.monotonic() + args.duration
        while end is None or time.monotonic() < end:
            time.sleep(0.1 if end is None else max(0.0, min(0.1, end - time.monotonic())))
    except KeyboardInterrupt:
        pass
    finally:
        emu.close()
    for host in emu.hosts:
        s = emu.stats(host)
        print(f"{host}: {len(emu.commands(host))} commands, {s.get('state_sent', 0)} state lines", flush=True)
    if emu.errors:
        print(f"uavplan emulate: {len(emu.errors)} internal errors; first:\n{emu.errors[0]}", file=sys.stderr)
    if args.truth_log:
        _write_truth(emu, args.truth_log)
    return 0
