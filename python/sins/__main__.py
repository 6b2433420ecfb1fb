"""Command line: ``python -m sins <command> ...`` (also installed as the ``sins`` script).

Commands: paper (the seed paper's reproduction, the main job), study (a trade study from one TOML
file, docs/studies.md), trajectory, montecarlo, budget, truth (a truth from your own poses or
waypoints, docs/own_trajectories.md), replay (a recorded IMU log on the rotating Earth).
Each command lives in its own module exposing ``add_arguments(parser)``, ``run(args)`` and
optionally ``validate(args)``; every one goes through the same error handler, argument checks and
atomic output writer (:mod:`sins.cli`, whose docstring says how to add a command in three steps).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from . import cli

#: name -> (module, one-line help). A new subcommand is one line here (see sins.cli).
COMMANDS = {
    "paper": ("sins.paper", "reproduce the seed paper's Tables 2-3 and Figures 4-6"),
    "trajectory": ("sins.trajectory", "generate the launch-vehicle truth trajectory (.npz)"),
    "montecarlo": ("sins.montecarlo", "run a Monte Carlo error analysis (.npz)"),
    "budget": ("sins.budget", "linear covariance error budget (CSV, Markdown, plot)"),
    "study": ("sins.study", "run a trade study from one TOML file (vehicle, site, orbit, sensor sets, experiments)"),
    "truth": ("sins.poses", "truth from your own pose history or waypoints (CSV) -> truth .npz (+ validation report)"),
    "replay": ("sins.replay", "navigate a recorded IMU log on the rotating Earth (.npz in lat/lon/height, NED, rpy)"),
}
_COMMANDS = COMMANDS  # former name


def build_parser() -> cli.Parser:
    parser = cli.Parser(prog="sins", description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=cli.Parser)
    for name, (modname, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the traceback of an error")
        p.set_defaults(_module=modname)
        try:
            importlib.import_module(modname).add_arguments(p)
        except ImportError:  # command not built yet
            p.set_defaults(_missing=True)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    command = next((a for a in argv if a in COMMANDS), "")

    def action() -> int:
        args = build_parser().parse_args(argv)
        if getattr(args, "_missing", False):
            raise cli.ArgumentError("", f"command {args.command!r} is not available in this build")
        module = importlib.import_module(args._module)
        validate = getattr(module, "validate", None)
        if validate is not None:
            validate(args)  # checks across arguments, still before any work
        return int(module.run(args) or 0)

    return cli.handle_errors(command, debug, action)


if __name__ == "__main__":
    sys.exit(main())
