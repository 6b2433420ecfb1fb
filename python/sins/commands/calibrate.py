"""``python -m sins calibrate --plan six|twelve|eighteen|FILE.toml [--dwell S] [--imu PRESET|FILE.toml]
--out DIR``: a calibration plan's residual errors and what they leave of the flight
(:mod:`sins.calibration`, :mod:`sins.calibration_flight`; docs/calibration.md §6–§7).

Writes into DIR: ``residuals.csv``/``.md`` (per estimated parameter the residual σ in datasheet
units, its white-noise, random-walk and fixture parts, and the σ before), ``residual_sensors.toml``
(the calibrated sensor set, in the format ``replay --imu-model`` and a study's ``[sensors.NAME]``
read), ``flight.csv``/``.md`` (the paper scenario's Tables 2–3 bias rows and the injection accuracy
at cutoff, uncalibrated and after the plan, covariance and Monte Carlo) and ``plan.toml`` (the plan
as a plan file). With ``--require-perigee KM --require-inclination DEG`` the shortest-plan search
instead: ``shortest_plan.csv``/``.md`` and the plan found as ``plan.toml``."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from .. import calibration, calibration_flight, montecarlo, trajectory
from ..io import atomic_write, make_output_dir, write_csv, write_text
from ..sensors import params_from_state
from ..study.schema import SET_PRESETS
from .common import ArgumentError, int_at_least, nonneg_int, output_dir, positive_float, sensor_set

#: The plan presets of --plan: name -> layout of sins.calibration_flight.LAYOUTS.
PLAN_PRESETS = ("six", "twelve", "eighteen")
#: The dwell per position of a preset plan without --dwell [s].
DEFAULT_DWELL = 60.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--plan", default=None, metavar="six|twelve|eighteen|FILE.toml",
                        help="the calibration plan: the 6-position test, the 12- or 18-position tumble, or a plan file "
                             "([[positions]] with euler_deg = [r, p, y] or a 3x3 matrix, and dwell; docs/calibration.md)")
    parser.add_argument("--dwell", type=positive_float, default=None,
                        help=f"dwell per position [s] (a preset plan: default {DEFAULT_DWELL:g}; a plan file: for the "
                             "positions that give none); a whole number of the 0.005 s sample period")
    parser.add_argument("--imu", default="paper_table1", metavar="PRESET|FILE.toml",
                        help=f"the IMU calibrated and flown: a set preset ({', '.join(SET_PRESETS)}; default "
                             "paper_table1, the seed paper's Table 1) or a sensor-set TOML (as --imu-model of replay)")
    parser.add_argument("--out", required=True, type=output_dir,
                        help="output folder (created, with its parents, if needed)")
    parser.add_argument("--runs", type=int_at_least(2), default=30,
                        help="Monte Carlo realizations beside the covariance (default 30, the paper's)")
    parser.add_argument("--seed", type=nonneg_int, default=1, help="Monte Carlo seed (default 1)")
    parser.add_argument("--threads", type=nonneg_int, default=0, help="C++ threads (0 = all cores)")
    parser.add_argument("--require-perigee", type=positive_float, default=None, metavar="KM",
                        help="search the shortest plan meeting 3σ h_perigee <= KM (with --require-inclination)")
    parser.add_argument("--require-inclination", type=positive_float, default=None, metavar="DEG",
                        help="search the shortest plan meeting 3σ inclination <= DEG (with --require-perigee)")


def _check_whole_samples(plan, dt: float, file: Path | None) -> None:
    for p, seg in enumerate(plan.segments):
        n = seg.duration / dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            where = (f"{file}: rate_table (2π·turns/rate)" if seg.rate != 0.0 else f"{file}: positions[{p}].dwell") \
                if file is not None else "--dwell"
            raise ArgumentError(where, f"{seg.duration:g} s is not a whole number of the {dt:g} s sample period")


def validate(args: argparse.Namespace) -> None:
    """Every input read and checked before any work: the plan (file), the IMU, the requirement."""
    dt = montecarlo.PAPER_T0
    args.search = args.require_perigee is not None or args.require_inclination is not None
    if args.search and (args.require_perigee is None or args.require_inclination is None):
        missing = "--require-inclination" if args.require_inclination is None else "--require-perigee"
        raise ArgumentError(missing, "the shortest-plan search needs both --require-perigee and --require-inclination")
    imu = sensor_set(args.imu, "--imu")
    args.gyro, args.accel = params_from_state(imu["gyro"]), params_from_state(imu["accel"])
    args.site, args.fixture_errors, args.plan_obj, args.layouts = calibration.Site(), None, None, None
    if args.search:
        if args.plan is not None and args.plan not in PLAN_PRESETS:
            raise ArgumentError("--plan", f"the search runs over the layouts {', '.join(PLAN_PRESETS)}, not a plan file")
        if args.dwell is not None:
            raise ArgumentError("--dwell", "not with the shortest-plan search (the dwell is what it searches)")
        args.layouts = (args.plan,) if args.plan is not None else ("six", "eighteen")
        return
    if args.plan is None:
        raise ArgumentError("--plan", f"give a plan ({', '.join(PLAN_PRESETS)} or FILE.toml), or --require-perigee "
                                      "and --require-inclination for the shortest-plan search")
    if args.plan in PLAN_PRESETS:
        args.plan_obj = calibration_flight.LAYOUTS[args.plan](DEFAULT_DWELL if args.dwell is None else args.dwell)
        _check_whole_samples(args.plan_obj, dt, None)
        args.gyro_parameters, args.accel_parameters = calibration_flight.plan_parameters(args.plan_obj)
        return
    path = Path(args.plan).expanduser()
    if not path.is_file():
        raise ArgumentError("--plan", f"expected {', '.join(PLAN_PRESETS)} or a plan file, got {args.plan!r}")
    pf = calibration.load_plan(path, args.dwell)
    _check_whole_samples(pf.plan, dt, path)
    args.plan_obj, args.site, args.fixture_errors = pf.plan, pf.site, pf.fixture_errors
    args.gyro_parameters, args.accel_parameters = calibration_flight.plan_parameters(pf.plan)
    try:  # what the plan cannot separate, refused now (cheap: the least squares' gain only)
        calibration.calibrated(args.gyro, args.accel, pf.plan, pf.site, dt, pf.fixture_errors,
                               args.gyro_parameters, args.accel_parameters)
    except ValueError as exc:
        raise ArgumentError("--plan", f"{path}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    dt = montecarlo.PAPER_T0
    truth = trajectory.launch_vehicle_trajectory(dt=dt)
    if args.search:
        res = calibration_flight.shortest_plan(args.require_perigee * 1e3, math.radians(args.require_inclination),
                                               args.gyro, args.accel, truth, args.layouts, dt=dt)
        md = calibration_flight.shortest_plan_markdown(res)
        out = make_output_dir(args.out, "--out")
        write_csv(out / "shortest_plan.csv", calibration_flight.shortest_plan_rows(res))
        with atomic_write(out / "shortest_plan.md", "w") as fh:
            fh.write("# The shortest calibration plan meeting the injection requirement\n\n" + md)
        written = ["shortest_plan.csv", "shortest_plan.md"]
        if res.plan is not None:
            write_text(out / "plan.toml", calibration.plan_to_toml(res.plan, args.site, args.fixture_errors))
            written.append("plan.toml")
        print(md)
        print("calibrate: wrote " + ", ".join(str(out / n) for n in written))
        return 0
    plan = args.plan_obj
    groups = {"gyro_parameters": args.gyro_parameters, "accel_parameters": args.accel_parameters}
    rows = calibration_flight.residual_rows(args.gyro, args.accel, plan, args.site, dt, args.fixture_errors, **groups)
    cases = calibration_flight.through_the_flight([plan], args.gyro, args.accel, truth, runs=args.runs, seed=args.seed,
                                                  site=args.site, dt=dt, fixture_errors=args.fixture_errors,
                                                  threads=args.threads, **groups)
    res_md = calibration_flight.residual_markdown(rows, plan)
    flight_md = calibration_flight.flight_markdown(cases)
    comment = (f"The sensor set after the calibration plan {plan.name!r} ({len(plan)} positions, {plan.duration:g} s)\n"
               f"of the IMU {args.imu} (python -m sins calibrate): residual bias, scale-factor and misalignment σ,\n"
               "noise terms unchanged; every field SI (SensorErrorParams). Read by replay --imu-model and as a\n"
               "study's [sensors.NAME].")
    toml = calibration_flight.sensor_set_toml(cases[1].gyro, cases[1].accel, dt, comment)
    plan_toml = calibration.plan_to_toml(plan, args.site, args.fixture_errors)
    out = make_output_dir(args.out, "--out")
    write_csv(out / "residuals.csv", rows)
    with atomic_write(out / "residuals.md", "w") as fh:
        fh.write("# Calibration residuals\n\n" + res_md)
    write_text(out / "residual_sensors.toml", toml)
    write_csv(out / "flight.csv", calibration_flight.flight_rows(cases))
    with atomic_write(out / "flight.md", "w") as fh:
        fh.write("# Through the flight\n\nThe default launch-vehicle scenario (seed paper), cutoff at "
                 f"{float(truth['t'][-1]):g} s; σ per axis pooled √(Σσ²/3); Monte Carlo {args.runs} runs, seed "
                 f"{args.seed}, its 95 % χ² interval; 3σ = 3 × RMS.\n\n" + flight_md)
    write_text(out / "plan.toml", plan_toml)
    print(res_md)
    print(flight_md)
    names = ["residuals.csv", "residuals.md", "residual_sensors.toml", "flight.csv", "flight.md", "plan.toml"]
    print("calibrate: wrote " + ", ".join(str(out / n) for n in names))
    return 0
