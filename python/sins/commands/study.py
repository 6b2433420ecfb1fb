"""``python -m sins study FILE.toml [--out DIR] [--runs N] [--set key.path=value ...] [--dry-run]``:
a trade study from one TOML file (:mod:`sins.study`, docs/studies.md): parse and resolve in
``validate`` (nothing run), then plan, run and write (or, ``--dry-run``, the plan and its time
estimate only)."""
from __future__ import annotations

import argparse

from .. import study
from ..io import check_output_dir
from .common import input_file, int_at_least, output_dir


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m sins study``."""
    parser.add_argument("file", type=input_file, help="the study file (TOML, see docs/studies.md)")
    parser.add_argument("--out", default=None, type=output_dir,
                        help="output folder (default: the file's output.directory)")
    parser.add_argument("--runs", type=int_at_least(2), default=None,
                        help="Monte Carlo runs of every experiment that has error terms (overrides the file)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE", dest="set",
                        help="override a key of the file, e.g. --set vehicle.stage2_thrust=\"120 kN\" "
                             "(repeatable; same checks as the file)")
    parser.add_argument("--dry-run", action="store_true", dest="dry_run",
                        help="validate, solve the trajectory, print the plan and a time estimate; write nothing")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def validate(args: argparse.Namespace) -> None:
    """Everything the file says, checked before any work (errors name the key path)."""
    args.resolved = study.prepare(args.file, args.set, args.runs, args.out)
    if not args.dry_run:
        check_output_dir(args.resolved["output"]["directory"], "output.directory")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``python -m sins study`` (errors: the one handler of sins.commands.common)."""
    res = args.resolved
    if args.dry_run:
        p = study.plan(res)
        study.calibrate(p)
        print(p.table())
        print("dry run: nothing written")
        return 0
    r, files = study.execute(res, progress=not args.no_progress)
    print(study.comparison_markdown(study.comparison_rows(r)) if r.plan.budgets
          else study.experiments_markdown(study.experiment_rows(r)))
    print(f"wrote {len(files)} files into {res['output']['directory']}: {', '.join(files)}")
    print(f"wall time {r.timings['total']:.1f} s")
    return 0
