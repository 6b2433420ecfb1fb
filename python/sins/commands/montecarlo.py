"""``python -m sins montecarlo --terms gyro.bias --runs 30 --seed 1 --out FILE.npz``: a Monte Carlo
error analysis (:func:`sins.montecarlo.monte_carlo`) written as ``.npz``; with ``--gnss-rate HZ`` of
the GNSS-aided system (every realization runs the filter on its own simulated fixes; the file then
also holds the filter's NEES and NIS, docs/aided_navigation.md §7)."""
from __future__ import annotations

import argparse

import numpy as np

from .. import injection, montecarlo, trajectory
from ..io import save_npz
from .common import (FORM_HELP, SCALAR_HELP, ArgumentError, add_alignment_arguments, add_truth_argument,
                     alignment_options, check_default_scenario_output, int_at_least, load_truth_argument, nonneg_float,
                     nonneg_int, output_file, positive_float, terms_list, time_window, validate_alignment)

_GNSS_SIGMA = "3,0.1"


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
    g = p.add_argument_group("GNSS-aided (--gnss-rate)")
    g.add_argument("--gnss-rate", type=positive_float, default=None, dest="gnss_rate",
                   help="GNSS fix rate [Hz]: every realization runs the GNSS-aided filter on its own simulated "
                        "position + velocity fixes (the filter tuned to the sensors of --terms)")
    g.add_argument("--gnss-sigma", default=_GNSS_SIGMA, dest="gnss_sigma",
                   help=f"white 1σ of the fixes per N/E/D axis: POSITION,VELOCITY [m, m/s] (default {_GNSS_SIGMA})")
    g.add_argument("--gnss-latency", type=nonneg_float, default=0.0, dest="gnss_latency",
                   help="arrival minus time of validity of each fix [s] (default 0)")
    g.add_argument("--gnss-outage", action="append", default=[], type=time_window, dest="gnss_outage",
                   help="START,END [s]: no fixes inside (repeatable)")
    g.add_argument("--gain", choices=("per_realization", "scheduled"), default="per_realization",
                   help="the filter's gains: each realization's own (default) or those of one filter run along "
                        "the truth, ~10x faster (docs/aided_navigation.md §7.2)")


def validate(args: argparse.Namespace) -> None:
    """Checks across arguments, before the trajectory is solved: the output period against the
    default scenario's duration and step (or against the --truth file's), and the alignment options."""
    args.truth_data = load_truth_argument(args, args.output_every)
    if args.truth_data is None:
        check_default_scenario_output(args.dt, args.output_every)
    validate_alignment(args, args.dt if args.truth_data is None else montecarlo.truth_dt(args.truth_data))
    if args.gnss_rate is None:
        for name, v, default in (("--gnss-sigma", args.gnss_sigma, _GNSS_SIGMA), ("--gnss-latency", args.gnss_latency, 0.0),
                                 ("--gnss-outage", args.gnss_outage, []), ("--gain", args.gain, "per_realization")):
            if v != default:
                raise ArgumentError(name, "applies with --gnss-rate only")
        args.gnss = None
        return
    try:
        sr, sv = (float(x) for x in args.gnss_sigma.split(","))
    except ValueError:
        raise ArgumentError("--gnss-sigma", f"expected POSITION,VELOCITY [m, m/s], got {args.gnss_sigma!r}") from None
    if not (np.isfinite([sr, sv]).all() and sr > 0 and sv > 0):
        raise ArgumentError("--gnss-sigma", f"expected two finite numbers > 0, got {args.gnss_sigma!r}")
    args.gnss = {"rate_hz": args.gnss_rate, "sigma_r_white_ned": sr, "sigma_v_white_ned": sv,
                 "latency": args.gnss_latency, "outages": [tuple(w) for w in args.gnss_outage]}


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
