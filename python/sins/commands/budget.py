"""``python -m sins budget --out DIR``: the linear covariance error budget
(:func:`sins.budget.error_budget`) as CSV, Markdown, a figure and ``.npz``; with the built-in
launch vehicle also the injection accuracy at cutoff and (``--require``) the sensor requirements
that meet given injection requirements (:mod:`sins.injection`). With ``--gnss-rate HZ`` the budget
of the GNSS-aided system instead (:func:`sins.budget.aided_covariance` with ``budget=True``: the
true error covariance split by source, one column group per aided state) as CSV, Markdown and ``.npz``."""
from __future__ import annotations

import argparse
import time

import numpy as np

from .. import budget, injection, montecarlo, trajectory
from ..io import atomic_write, make_output_dir, save_npz, write_csv
from .common import (SCALAR_HELP, ArgumentError, add_alignment_arguments, add_gnss_arguments, add_truth_argument,
                     alignment_options, check_default_scenario_output, gnss_options, load_truth_argument, output_dir,
                     positive_float, terms_list, validate_alignment)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, type=output_dir,
                        help="output folder for budget.csv/.md/.png/.npz (created, with its parents, if needed)")
    parser.add_argument("--dt", type=positive_float, default=montecarlo.PAPER_T0,
                        help="truth / IMU sample period [s] (default 0.005)")
    parser.add_argument("--output-every", type=positive_float, default=1.0,
                        help="output period [s]; must divide the 500 s flight (default 1)")
    parser.add_argument("--t-table", type=positive_float, default=None,
                        help="time of the budget table [s] (default: the end of the truth, 500 s for the built-in)")
    parser.add_argument("--terms", default="paper", type=terms_list(budget.parse_terms, {"paper": budget.PAPER_TERMS,
                                                                                         "all": budget.MODELLED_TERMS}),
                        help="'paper' (the six of Tables 2-3, default), 'all' (12 modelled sensor terms) or a comma "
                             "list (init.attitude, init.velocity, init.position, init.azimuth accepted)")
    parser.add_argument("--scalar", choices=("double", "float"), default="double", help=SCALAR_HELP)
    parser.add_argument("--require", default=None,
                        help="injection requirements to allocate, e.g. 'h_perigee=5km,i=0.05deg' (RMS, or kσ with "
                             "--require-sigma k): prints and writes the largest σ of each term that meets them")
    parser.add_argument("--require-sigma", type=positive_float, default=1.0,
                        help="the --require values are this many σ (default 1; e.g. 3 for 3σ figures)")
    add_truth_argument(parser)
    add_alignment_arguments(parser)
    add_gnss_arguments(parser, "the budget of the GNSS-aided system instead (sins.aided_covariance(..., budget=True): "
                               "the 15-state filter, tuned to the sensors of --terms, run along the truth on fixes at "
                               "this rate; its true error covariance split by source into budget.csv/.md/.npz)")


def validate(args: argparse.Namespace) -> None:
    """Checks across arguments, before the trajectory is solved."""
    args.truth_data = load_truth_argument(args, args.output_every)
    if args.truth_data is None:
        check_default_scenario_output(args.dt, args.output_every)
    elif args.require is not None:
        raise ArgumentError("--require", "injection requirements need the built-in launch vehicle (not --truth)")
    validate_alignment(args, args.dt if args.truth_data is None else montecarlo.truth_dt(args.truth_data))
    if not args.terms:
        raise ArgumentError("--terms", "a budget needs at least one term ('none' is the ideal mode: nothing to budget)")
    t_end = float(trajectory.launch_vehicle_params().cutoff_time) if args.truth_data is None else \
        float(args.truth_data["t"][-1] - args.truth_data["t"][0])
    if args.t_table is None:
        args.t_table = t_end
    if args.t_table > t_end:
        raise ArgumentError("--t-table", f"must lie within the flight (<= {t_end:g} s), got {args.t_table:g}")
    args.gnss = gnss_options(args)
    if args.gnss is not None:
        for name, given, why in (("--scalar", args.scalar != "double", "the aided covariance runs in double only"),
                                 ("--alignment", args.alignment != "off", "the aided covariance models no pad alignment"),
                                 ("--require", args.require is not None,
                                  "injection requirements are allocated on the free-inertial budget")):
            if given:
                raise ArgumentError(name, f"not with --gnss-rate: {why}")
    args.requirements = None
    if args.require is not None:
        try:
            args.requirements = injection.parse_requirements(args.require, args.require_sigma)
        except ValueError as exc:
            raise ArgumentError("--require", str(exc).removeprefix("require: ")) from None


def run(args: argparse.Namespace) -> int:
    requirements = getattr(args, "requirements", None)
    t0 = time.perf_counter()
    own = getattr(args, "truth_data", None)
    # The default launch-vehicle scenario (sins.trajectory), sampled every dt, unless --truth.
    truth = trajectory.launch_vehicle_trajectory(dt=args.dt) if own is None else own
    t_truth = time.perf_counter() - t0
    if args.gnss is not None:
        return _run_aided(args, truth, t_truth)
    # The SINS configured with the gravity model the truth was generated with (the ideal mode).
    b = budget.error_budget(truth, terms=args.terms, output_every=args.output_every, scalar=args.scalar,
                            store_covariance=True, **trajectory.truth_gravity(truth), **alignment_options(args))
    md = b.markdown(args.t_table)
    out = make_output_dir(args.out, "--out")
    with atomic_write(out / "budget.csv", "w") as fh:
        b.write_csv(fh, args.t_table)
    with atomic_write(out / "budget.md", "w") as fh:
        fh.write("# Linear covariance error budget\n\n")
        scenario = (f"Default launch-vehicle scenario, T0 = {args.dt} s" if own is None else
                    f"Truth {args.truth} (T0 = {float(truth['dt']):g} s)")
        fh.write(f"{scenario}, seed paper Table 1 sensors "
                 f"(gyro ОИУС1000ММ, accelerometer ЦЕ1940). Computed in {b.wall_time:.3f} s "
                 f"(truth {t_truth:.2f} s).\n\n")
        fh.write(md)
    b.plot(out / "budget.png")
    save_npz(out / "budget.npz", **b.as_dict())
    print(md)
    written = ["budget.csv", "budget.md", "budget.png", "budget.npz"]
    if own is not None:  # orbit-element errors at cutoff are the launch vehicle's question, not any truth's
        print(f"budget: {len(b.terms)} terms over {b.total.t[-1]:g} s in {b.wall_time:.3f} s (truth {args.truth}, "
              "no injection accuracy); wrote " + ", ".join(str(out / n) for n in written))
        return 0
    # Injection accuracy at cutoff (the last output), and the requirement allocation.
    acc = injection.budget_injection(b, truth)
    inj_md = injection.injection_markdown(acc, float(b.total.t[-1]))
    write_csv(out / "injection.csv", injection.injection_table(acc))
    with atomic_write(out / "injection.md", "w") as fh:
        fh.write("# Injection accuracy\n\n" + inj_md)
    injection.plot_injection(acc, out / "injection.png")
    print(inj_md)
    written += ["injection.csv", "injection.md", "injection.png"]
    if requirements is not None:
        i = len(b.total.t) - 1
        parts = {n: (r.covariance[i], np.concatenate([r.mean_R_B[i], r.mean_V_B[i]]))
                 for n, r in b.contributions.items()}
        k, x0 = injection.equator_frame(truth["spin_axis_B"])
        alloc = injection.allocate_requirements(parts, requirements, truth["R_B"][-1], truth["V_B"][-1], k, x0)
        rows = injection.allocation_rows(alloc, {"gyro": montecarlo.default_sensor("gyro"),
                                                 "accel": montecarlo.default_sensor("accel")})
        write_csv(out / "requirements.csv", rows)
        req_md = injection.allocation_markdown(rows, requirements)
        with atomic_write(out / "requirements.md", "w") as fh:
            fh.write("# Sensor requirements from the injection accuracy\n\n" + req_md)
        print(req_md)
        written += ["requirements.csv", "requirements.md"]
    print(f"budget: {len(b.terms)} terms over {b.total.t[-1]:g} s in {b.wall_time:.3f} s; wrote "
          + ", ".join(str(out / n) for n in written))
    return 0


def _run_aided(args: argparse.Namespace, truth, t_truth: float) -> int:
    """``--gnss-rate``: the aided per-term budget into budget.csv, budget.md, budget.npz."""
    t0 = time.perf_counter()
    cov = budget.aided_covariance(truth, args.gnss, terms=args.terms, init=alignment_options(args)["init"],
                                  output_every=args.output_every, budget=True)
    wall = time.perf_counter() - t0
    md = cov.markdown(args.t_table)
    out = make_output_dir(args.out, "--out")
    with atomic_write(out / "budget.csv", "w") as fh:
        cov.write_csv(fh, args.t_table)
    g = args.gnss
    scenario = (f"Default launch-vehicle scenario, T0 = {args.dt} s" if args.truth is None else
                f"Truth {args.truth} (T0 = {float(truth['dt']):g} s)")
    outages = ", ".join(f"[{a:g}, {b:g}) s" for a, b in g["outages"]) or "none"
    with atomic_write(out / "budget.md", "w") as fh:
        fh.write("# GNSS-aided error budget\n\n")
        fh.write(f"{scenario}, seed paper Table 1 sensors (gyro ОИУС1000ММ, accelerometer ЦЕ1940), the filter tuned "
                 f"to them; GNSS fixes at {g['rate_hz']:g} Hz, white σ {g['sigma_r_white_ned']:g} m and "
                 f"{g['sigma_v_white_ned']:g} m/s per NED axis, latency {g['latency']:g} s, outages {outages}. "
                 f"Computed in {wall:.3f} s (truth {t_truth:.2f} s).\n\n")
        fh.write(md)
    save_npz(out / "budget.npz", **cov.as_dict())
    print(md)
    written = ["budget.csv", "budget.md", "budget.npz"]
    print(f"budget: GNSS-aided, {len(cov.terms)} sources over {cov.t[-1]:g} s in {wall:.3f} s; wrote "
          + ", ".join(str(out / n) for n in written))
    return 0
