"""``python -m sins montecarlo --terms gyro.bias --runs 30 --seed 1 --out FILE.npz``: a Monte Carlo
error analysis (:func:`sins.montecarlo.monte_carlo`) written as ``.npz``; with ``--gnss-rate HZ`` of
the GNSS-aided system (every realization runs the filter on its own simulated fixes; the file then
also holds the filter's NEES and NIS, docs/aided_navigation.md §7)."""
from __future__ import annotations

import argparse

import numpy as np

from .. import injection, montecarlo, trajectory
from ..io import save_npz
from .common import (FORM_HELP, SCALAR_HELP, add_alignment_arguments, add_gnss_arguments, add_truth_argument,
                     alignment_options, check_default_scenario_output, gnss_options, int_at_least, load_truth_argument,
                     nonneg_int, output_file, positive_float, terms_list, validate_alignment)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terms", default="gyro.bias", type=terms_list(montecarlo.parse_terms),
                   help="comma-separated error terms, e.g. gyro.bias,accel.white_noise (default gyro.bias); "
                        "'none' for the ideal mode")
    p.add_argument("--runs", type=int_at_least(2), default=30, help="realizations, >= 2 (default 30)")
    p.add_argument("--seed", type=nonneg_int, default=1, help="master seed (default 1)")
    p.add_argument("--threads", type=nonneg_int, default=0, help="C++ threads, 0 = all cores (default 0)")
    p.add_argument("--dt", type=positive_float, default=montecarlo.PAPER_T0,
                   help="IMU sample period T0 [s] (default 0.005)")
    p.add_argument("--output-every", type=positive_float, default=1.0,
                   help="output period [s]; must divide the 500 s flight (default 1)")
    p.add_argument("--form", choices=montecarlo.FORMS, default="increments", help=FORM_HELP)
    p.add_argument("--scalar", choices=montecarlo.SCALARS, default="double", help=SCALAR_HELP)
    p.add_argument("--keep-runs", action="store_true",
                   help="also store every realization's curves, and the orbit-element injection errors at cutoff "
                        "(injection.* keys, see README)")
    p.add_argument("--out", required=True, type=output_file(".npz"),
                   help="output .npz file (the suffix is added when missing)")
    add_truth_argument(p)
    add_alignment_arguments(p)
    add_gnss_arguments(p, "every realization runs the GNSS-aided filter on its own simulated position + velocity "
                          "fixes (the filter tuned to the sensors of --terms)", gain=True)


def validate(args: argparse.Namespace) -> None:
    """Checks across arguments, before the trajectory is solved: the output period against the
    default scenario's duration and step (or against the --truth file's), and the alignment options."""
    args.truth_data = load_truth_argument(args, args.output_every)
    if args.truth_data is None:
        check_default_scenario_output(args.dt, args.output_every)
    validate_alignment(args, args.dt if args.truth_data is None else montecarlo.truth_dt(args.truth_data))
    args.gnss = gnss_options(args)


def run(args: argparse.Namespace) -> int:
    truth = getattr(args, "truth_data", None)
    if truth is None:
        truth = trajectory.launch_vehicle_trajectory(dt=args.dt)
    res = montecarlo.monte_carlo(truth, terms=args.terms, runs=args.runs, seed=args.seed, threads=args.threads,
                                 output_every=args.output_every, form=args.form, scalar=args.scalar,
                                 keep_runs=args.keep_runs, progress=True, **trajectory.truth_gravity(truth),
                                 **alignment_options(args), gnss=args.gnss,
                                 aided=None if args.gnss is None else {"gain": args.gain})
    arrays = res.as_dict()
    inj_text = ""
    if args.keep_runs:  # every realization is there: the orbit-element errors at cutoff too
        inj = injection.monte_carlo_injection(res, truth)
        arrays.update(inj.as_dict())
        inj_text = (f"; injection RMS a {inj.rms['a']:.4g} m, i {np.degrees(inj.rms['i']):.3g} deg, "
                    f"h_perigee {inj.rms['h_perigee']:.4g} m")
    path = save_npz(args.out, **arrays)
    aided_text = ""
    if res.consistency is not None:  # the filter's own view of its errors, against the realizations'
        nis = res.nis[np.isfinite(res.nis)]
        aided_text = f"; GNSS-aided ({args.gain} gain): NEES/9 {np.min(res.nees) / 9:.3g}..{np.max(res.nees) / 9:.3g}"
        if nis.size:
            aided_text += f", NIS per dof {np.min(nis):.3g}..{np.max(nis):.3g}"
    print(f"{','.join(res.terms) or 'ideal mode'}: {res.runs} runs in {res.wall_time:.2f} s; at t = {res.t[-1]:.0f} s "
          f"per-axis RMS: R {res.rms_R[-1]:.4g} m, V {res.rms_V[-1]:.4g} m/s, "
          f"phi {np.degrees(res.rms_phi[-1]):.4g} deg{inj_text}{aided_text} -> {path}")
    return 0
