"""``python -m sins paper [--out DIR] [--runs N] ...``: the seed paper's reproduction, the main job
(:func:`sins.paper.reproduce`), with its console summary (:func:`sins.reports.console_summary`)."""
from __future__ import annotations

import argparse

from .. import paper, reports
from ..montecarlo import PAPER_T0
from .common import check_default_scenario_output, int_at_least, nonneg_int, output_dir, positive_float


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m sins paper``."""
    parser.add_argument("--out", default=paper.DEFAULT_OUT, type=output_dir,
                        help="output folder, created with its parents if needed (default: %(default)s)")
    parser.add_argument("--runs", type=int_at_least(2), default=paper.PAPER_RUNS,
                        help=f"realizations per experiment, >= 2 (default: {paper.PAPER_RUNS}, as the paper)")
    parser.add_argument("--seed", type=nonneg_int, default=1, help="base random seed (default: %(default)s)")
    parser.add_argument("--threads", type=nonneg_int, default=0, help="worker threads, 0 = all cores (default: 0)")
    parser.add_argument("--dt", type=positive_float, default=PAPER_T0,
                        help="sample period T0 [s] (default: 0.005 as the paper; coarser = quick look)")
    parser.add_argument("--output-every", type=positive_float, default=1.0, dest="output_every",
                        help="output interval of the statistics [s]; must divide the 500 s flight (default: %(default)s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def validate(args: argparse.Namespace) -> None:
    """Checks across arguments, before the trajectory is solved."""
    check_default_scenario_output(args.dt, args.output_every)


def run(args: argparse.Namespace) -> int:
    """Entry point of ``python -m sins paper`` (errors: the one handler of sins.commands.common)."""
    job = paper.reproduce(args.out, runs=args.runs, seed=args.seed, threads=args.threads, dt=args.dt,
                          output_every=args.output_every, progress=not args.no_progress)
    print(reports.console_summary(job))
    return 0
