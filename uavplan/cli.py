"""The ``uavplan`` command line: ``uavplan plan | emulate | fly | analyze | reproduce | bench``.

Each subcommand lives in the module that owns the capability and exposes two functions,
``add_arguments(parser)`` and ``run(args) -> int``; this file only dispatches, so the
command line never imports more than the one subcommand it runs.

Exit codes: 0 success, 2 invalid input (the message names the file and field), 3 a run
that finished with some drones failed.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from uavplan import __version__

#: subcommand -> (module, one-line help). A module that does not exist yet is left out.
COMMANDS: dict[str, tuple[str, str]] = {
    "plan": ("uavplan.fleet.cli", "plan routes for every drone of a room file"),
    "emulate": ("uavplan.tello.cli", "run emulated Tello EDU drones on loopback addresses"),
    "fly": ("uavplan.mission.cli", "fly a plan on the emulator or on real drones"),
    "analyze": ("uavplan.telemetry.cli", "analyse a recorded flight"),
    "reproduce": ("uavplan.reproduce", "reproduce the thesis: run every notebook and experiment"),
    "bench": ("uavplan.bench", "run the benchmarks side by side with peer libraries"),
}


def _available() -> dict[str, tuple[str, str]]:
    out = {}
    for name, (module, text) in COMMANDS.items():
        if importlib.util.find_spec(module) is not None:
            out[name] = (module, text)
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="uavplan", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"uavplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, text) in _available().items():
        p = sub.add_parser(name, help=text, description=text)
        p.set_defaults(_module=module)
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 0
    return int(importlib.import_module(args._module).run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
