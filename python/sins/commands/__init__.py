"""Command line: ``python -m sins <command> ...`` (also installed as the ``sins`` script).

The command layer (docs/architecture.md, layer 7).

Commands: paper (the seed paper's reproduction, the main job), study (a trade study from one TOML
file, docs/studies.md), trajectory, montecarlo, budget, truth (a truth from your own poses or
waypoints, docs/own_trajectories.md), replay (a recorded IMU log on the rotating Earth), calibrate
(a calibration plan through the flight, docs/calibration.md), emulate (IMU frames over UDP or a
pseudo-terminal in real time for hardware in the loop, docs/hil.md).

One module per subcommand, ``sins.commands.<name>``, each ``add_arguments(parser)``, optionally
``validate(args)`` (checks across arguments, before any work), and ``run(args)``: parse → call the
library → write. The shared argument checkers, argument groups and the one error handler are
:mod:`sins.commands.common` (whose docstring says how to add a command in three steps); this
module is the dispatcher (:data:`COMMANDS`, :func:`build_parser`, :func:`main`). Nothing below this
layer imports it (docs/architecture.md; tests/python/test_import_graph.py).
"""
from __future__ import annotations

import argparse
import sys
from types import ModuleType

from . import budget, calibrate, emulate, montecarlo, paper, replay, study, trajectory, truth
from .common import ArgumentError, Parser, handle_errors

__all__ = ["COMMANDS", "build_parser", "main"]

#: name -> (module, one-line help). A new subcommand is one line here (see sins.commands.common).
COMMANDS: dict[str, tuple[ModuleType, str]] = {
    "paper": (paper, "reproduce the seed paper's Tables 2-3 and Figures 4-6"),
    "trajectory": (trajectory, "generate the launch-vehicle truth trajectory (.npz)"),
    "montecarlo": (montecarlo, "run a Monte Carlo error analysis (.npz)"),
    "budget": (budget, "linear covariance error budget (CSV, Markdown, plot)"),
    "study": (study, "run a trade study from one TOML file (vehicle, site, orbit, sensor sets, experiments)"),
    "truth": (truth, "truth from your own pose history or waypoints (CSV) -> truth .npz (+ validation report)"),
    "replay": (replay, "navigate a recorded IMU log on the rotating Earth (.npz in lat/lon/height, NED, rpy)"),
    "calibrate": (calibrate, "a calibration plan's residual errors, its sensor set and the flight after it; or the "
                             "shortest plan meeting an injection requirement"),
    "emulate": (emulate, "stream one realization's IMU frames over UDP or a pseudo-terminal in real time, with "
                         "faults (hardware in the loop)"),
}


def build_parser() -> Parser:
    parser = Parser(prog="sins", description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=Parser)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error")
        p.set_defaults(_command_module=module)
        module.add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    command = next((a for a in argv if a in COMMANDS), "")

    def action() -> int:
        args = build_parser().parse_args(argv)
        module = getattr(args, "_command_module", None)
        if module is None:
            raise ArgumentError("", f"command {args.command!r} is not available")
        validate = getattr(module, "validate", None)
        if validate is not None:
            validate(args)  # checks across arguments, still before any work
        return int(module.run(args) or 0)

    return handle_errors(command, debug, action)
