"""``python -m sins montecarlo --terms gyro.bias --runs 30 --seed 1 --out FILE.npz``: a Monte Carlo
error analysis (:func:`sins.montecarlo.monte_carlo`) written as ``.npz``; with ``--gnss-rate HZ`` of
the GNSS-aided system (every realization runs the filter on its own simulated fixes; the file then
also holds the filter's NEES and NIS, docs/aided_navigation.md §7).

``--closed-loop``: the closed-loop ascent instead (:func:`sins.closed_loop.run_closed_loop`, every
realization guided on its own navigation; the ``vehicle.*`` terms too): FILE.npz (records, names,
nominal, envelopes), FILE.png (:func:`sins.closed_loop.plot_closed_loop` with the linear
prediction's 3σ ellipses) and, with ``--compare``, FILE_comparison.md/.csv
(:func:`sins.closed_loop.compare_linear`: each term alone against the open-loop linear prediction).
Every path is checked before any work and nothing is written until everything is computed."""
from __future__ import annotations

import argparse

import numpy as np

from .. import closed_loop, injection, montecarlo, trajectory
from ..alignment import DEFAULT_ALIGN_TIME, DEFAULT_AZIMUTH_SIGMA_ARCSEC
from ..io import check_output_file, save_figure, save_npz, write_csv, write_text
from .common import (FORM_HELP, GNSS_SIGMA, SCALAR_HELP, ArgumentError, add_alignment_arguments, add_gnss_arguments, add_truth_argument,
                     alignment_options, check_default_scenario_output, gnss_options, int_at_least, load_truth_argument,
                     nonneg_int, output_file, positive_float, terms_list, validate_alignment)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terms", default=("gyro.bias",), type=terms_list(closed_loop.parse_terms),
                   help="comma-separated error terms, e.g. gyro.bias,accel.white_noise (default gyro.bias); "
                        "'none' for the ideal mode; with --closed-loop also vehicle.thrust, vehicle.isp, "
                        "vehicle.payload_mass, vehicle.liftoff_attitude (1σ 1 %%, 0.3 %%, 20 kg, 0.2 deg: "
                        "sins.closed_loop.VEHICLE_SIGMA)")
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
    cl = p.add_argument_group("closed-loop ascent (--closed-loop)")
    cl.add_argument("--closed-loop", action="store_true", dest="closed_loop",
                    help="fly every realization guided on its own navigation (sins.closed_loop): writes FILE.npz "
                         "(records, names, nominal, envelopes every --output-every s) and FILE.png; --dt is the IMU "
                         "step (0.02 s is plenty: ~20 ms per realization); the init.* options apply, while --truth, "
                         "--gnss-*, --form rates, --scalar float, --keep-runs and the alignment options are refused")
    cl.add_argument("--compare", action="store_true",
                    help="with --closed-loop: also each term alone against the open-loop linear prediction of the "
                         "injection analysis (--runs realizations per term), FILE_comparison.md and .csv")
    add_truth_argument(p)
    add_alignment_arguments(p)
    add_gnss_arguments(p, "every realization runs the GNSS-aided filter on its own simulated position + velocity "
                          "fixes (the filter tuned to the sensors of --terms)", gain=True)


def _validate_closed_loop(args: argparse.Namespace) -> None:
    """--closed-loop: the options that have no meaning there refused, the outputs checked."""
    refused = [("--truth", args.truth is not None), ("--gnss-rate", args.gnss_rate is not None),
               ("--gnss-sigma", args.gnss_sigma != GNSS_SIGMA), ("--gnss-latency", args.gnss_latency != 0.0),
               ("--gnss-outage", bool(args.gnss_outage)), ("--form rates", args.form != "increments"),
               ("--scalar float", args.scalar != "double"), ("--keep-runs", args.keep_runs),
               ("--alignment", args.alignment != "off"), ("--align-time", args.align_time != DEFAULT_ALIGN_TIME),
               ("--azimuth-sigma-arcsec", args.azimuth_sigma_arcsec != DEFAULT_AZIMUTH_SIGMA_ARCSEC)]
    for name, given in refused:
        if given:
            raise ArgumentError(name.split()[0], f"{name} has no meaning with --closed-loop (the closed loop flies its "
                                "own launch vehicle on the increment form in double, from the true attitude, free "
                                "inertial; every realization's record is kept)")
    if "init.azimuth" in args.terms:
        raise ArgumentError("--terms", "init.azimuth needs the pad alignment, which --closed-loop does not fly")
    check_default_scenario_output(args.dt, args.output_every)
    stem = args.out.with_suffix("")
    args.png = check_output_file(stem.with_name(stem.name + ".png"), "--out")
    args.comparison = ((check_output_file(stem.with_name(stem.name + "_comparison.md"), "--out"),
                        check_output_file(stem.with_name(stem.name + "_comparison.csv"), "--out"))
                       if args.compare else None)
    args.truth_data, args.gnss = None, None


def validate(args: argparse.Namespace) -> None:
    """Checks across arguments, before the trajectory is solved: the output period against the
    default scenario's duration and step (or against the --truth file's), and the alignment options;
    with --closed-loop, the options it refuses and its outputs."""
    if args.closed_loop:
        _validate_closed_loop(args)
        return
    if args.compare:
        raise ArgumentError("--compare", "needs --closed-loop")
    vehicle = [t for t in args.terms if t in closed_loop.VEHICLE_TERMS]
    if vehicle:
        raise ArgumentError("--terms", f"{vehicle[0]} is a vehicle dispersion: it needs --closed-loop")
    args.truth_data = load_truth_argument(args, args.output_every)
    if args.truth_data is None:
        check_default_scenario_output(args.dt, args.output_every)
    validate_alignment(args, args.dt if args.truth_data is None else montecarlo.truth_dt(args.truth_data))
    args.gnss = gnss_options(args)


def run_closed_loop(args: argparse.Namespace) -> int:
    """--closed-loop: compute everything (the study, the linear prediction, the figure, the
    comparison), then write."""
    init = alignment_options(args)["init"]
    res = closed_loop.run_closed_loop(terms=args.terms, runs=args.runs, seed=args.seed, dt=args.dt, init=init,
                                      threads=args.threads, progress=True, trajectory_every=args.output_every)
    linear = closed_loop.linear_prediction(args.terms, dt=args.dt, init=init)
    fig = closed_loop.plot_closed_loop(res, linear.get("RSS"))
    cmp = None
    if args.comparison is not None:
        cmp = closed_loop.compare_linear(args.terms, runs=args.runs, seed=args.seed, dt=args.dt, init=init,
                                         threads=args.threads, progress=True)
    path = save_npz(args.out, **res.as_dict())
    save_figure(fig, args.png)
    written = [path, args.png]
    if cmp is not None:
        written += [write_text(args.comparison[0], cmp.markdown()), write_csv(args.comparison[1], cmp.rows)]
    rms = res.rms()
    print(f"closed loop {','.join(res.terms) or 'nominal'}: {res.runs} runs in {res.wall_time:.2f} s; injection RMS "
          f"a {rms['a']:.4g} m, h_perigee {rms['h_perigee']:.4g} m, i {np.degrees(rms['i']):.3g} deg; "
          f"burnouts {int(np.sum(res.burnout))} -> {', '.join(str(p) for p in written)}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.closed_loop:
        return run_closed_loop(args)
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
