"""``python -m sins calibrate --plan six|twelve|eighteen|FILE.toml [--dwell S] [--imu PRESET|FILE.toml]
--out DIR``: a calibration plan's residual errors and what they leave of the flight
(:mod:`sins.calibration`, :mod:`sins.calibration_flight`; docs/calibration.md §6–§7, §9).

Every run of a plan also simulates one realization of the IMU through it (``--seed``,
``--realization``), estimates, and writes the calibration file ``calibration.json``/``.csv``
(per parameter the estimate, the realization's true value, estimate − true and the predicted σ, in
datasheet units) and the figure ``calibration.png``. With ``--log FILE`` the samples come from a
recorded calibration log instead (CSV ``t, gyro_x, …, accel_z``, ``--log-form increment|rate``, its
time base checked against the plan): ``calibration.json``/``.csv``/``.png`` without true values,
``residuals.csv``/``.md`` (the σ predicted for ``--imu``) and ``plan.toml``.

Writes into DIR: ``residuals.csv``/``.md`` (per estimated parameter the residual σ in datasheet
units, its white-noise, random-walk and fixture parts, and the σ before), ``residual_sensors.toml``
(the calibrated sensor set, in the format ``replay --imu-model`` and a study's ``[sensors.NAME]``
read), ``flight.csv``/``.md`` (the paper scenario's Tables 2–3 bias rows and the injection accuracy
at cutoff, uncalibrated and after the plan, covariance and Monte Carlo) and ``plan.toml`` (the plan
as a plan file). With ``--require-perigee KM --require-inclination DEG`` the shortest-plan search
instead: ``shortest_plan.csv``/``.md`` and the plan found as ``plan.toml``; with ``--rate DEG/S`` the
search includes a rate table at that rate after the positions and searches its turns too (up to
``--max-turns``, default 10), the gyro then calibrated in bias, scale factor and misalignment.

``--method kf`` runs the systematic calibration instead (docs/calibration.md §10): the aided filter
(33 states with the misalignments when the IMU has one, else 21) with zero-velocity and known-position updates on one simulated realization through a
continuous plan — ``--plan continuous`` (whole turns about each axis, ``--rate``) or ``--plan six``
(the six positions of ``--dwell`` s joined by turns at ``--rate``) — writing ``systematic.csv``/``.md``
(per filter state the prior σ, the filter's σ, the estimate, the true value and the error),
``residual_sensors.toml`` (:func:`sins.calibration.calibrated_systematic`) and the figure
``systematic.png`` (the σ along the plan, :func:`sins.figures.figure_systematic`); not the flight, a plan
file, ``--log`` or the search."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from .. import calibration, calibration_flight, figures, montecarlo, trajectory
from ..io import atomic_write, dumps_json, make_output_dir, save_figure, write_csv, write_text
from ..sensors import params_from_state
from ..study.schema import SET_PRESETS
from .common import ArgumentError, int_at_least, nonneg_int, output_dir, positive_float, sensor_set

#: The plan presets of --plan: name -> layout of sins.calibration_flight.LAYOUTS.
PLAN_PRESETS = ("six", "twelve", "eighteen")
#: The dwell per position of a preset plan without --dwell [s].
DEFAULT_DWELL = 60.0
#: The calibration methods of --method: the least squares of segment means, the systematic filter.
METHODS = ("ls", "kf")
#: The continuous plans of --method kf: name -> builder(dwell [s], rate [rad/s]).
KF_PLANS = {"continuous": lambda dwell, rate: calibration.continuous_rotation(rate),
            "six": lambda dwell, rate: calibration.six_position_sequence(dwell, rate)}
#: The most turns of the rate table the shortest-plan search with --rate tries without --max-turns.
DEFAULT_MAX_TURNS = 10
#: The turn rate of --method kf without --rate [deg/s].
DEFAULT_RATE_DEG = 10.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--plan", default=None, metavar="six|twelve|eighteen|continuous|FILE.toml",
                        help="the calibration plan: the 6-position test, the 12- or 18-position tumble, or a plan file "
                             "([[positions]] with euler_deg = [r, p, y] or a 3x3 matrix, and dwell; docs/calibration.md); "
                             "--method kf: continuous (whole turns about each axis) or six (the positions joined by turns)")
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
    parser.add_argument("--seed", type=nonneg_int, default=1,
                        help="seed of the Monte Carlo and of the simulated calibration run (default 1)")
    parser.add_argument("--realization", type=nonneg_int, default=0,
                        help="realization of the IMU drawn for the simulated calibration run (default 0)")
    parser.add_argument("--log", default=None, metavar="FILE.csv",
                        help="estimate from a recorded calibration log (CSV with the columns "
                             f"{', '.join(calibration.LOG_COLUMNS)}; its samples the plan's, at the 0.005 s period) "
                             "instead of simulating the plan")
    parser.add_argument("--log-form", choices=("increment", "rate"), default="increment",
                        help="the log's samples: increments [rad, m/s] per sample (default) or rates [rad/s, m/s²]")
    parser.add_argument("--threads", type=nonneg_int, default=0, help="C++ threads (0 = all cores)")
    parser.add_argument("--method", choices=METHODS, default="ls",
                        help="ls: the least squares of segment means (default); kf: the systematic calibration, the "
                             "aided filter (biases, scale factors and, if the IMU has one, misalignments) with zero-velocity "
                             "updates on a continuous plan (--plan continuous|six)")
    parser.add_argument("--rate", type=positive_float, default=None, metavar="DEG/S",
                        help=f"--method kf: the turn rate [deg/s] (default {DEFAULT_RATE_DEG:g}); the shortest-plan "
                             "search: the rate of a rate table after the positions, whose turns are searched too")
    parser.add_argument("--max-turns", type=int_at_least(1), default=None, metavar="N",
                        help=f"the shortest-plan search with --rate: at most N turns of the table (default "
                             f"{DEFAULT_MAX_TURNS})")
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
    if args.method == "kf":
        _validate_kf(args, dt)
        return
    if args.max_turns is not None and (not args.search or args.rate is None):
        raise ArgumentError("--max-turns", "only with the shortest-plan search and --rate (the table it searches)")
    if args.rate is not None and not args.search:
        raise ArgumentError("--rate", "only with --method kf or the shortest-plan search (a rate table's rate is in "
                                      "its plan file)")
    if args.search and args.log is not None:
        raise ArgumentError("--log", "not with the shortest-plan search")
    if args.search:
        if args.plan is not None and args.plan not in PLAN_PRESETS:
            raise ArgumentError("--plan", f"the search runs over the layouts {', '.join(PLAN_PRESETS)}, not a plan file")
        if args.dwell is not None:
            raise ArgumentError("--dwell", "not with the shortest-plan search (the dwell is what it searches)")
        args.layouts = (args.plan,) if args.plan is not None else ("six", "eighteen")
        if args.rate is not None:  # one turn of the table, a whole number of samples
            n = 360.0 / args.rate / dt
            if abs(n - round(n)) > 1e-6:
                raise ArgumentError("--rate", f"one turn at {args.rate:g} deg/s ({360.0 / args.rate:g} s) is not a whole "
                                              f"number of the {dt:g} s sample period")
        return
    if args.plan is None:
        raise ArgumentError("--plan", f"give a plan ({', '.join(PLAN_PRESETS)} or FILE.toml), or --require-perigee "
                                      "and --require-inclination for the shortest-plan search")
    if args.plan in PLAN_PRESETS:
        args.plan_obj = calibration_flight.LAYOUTS[args.plan](DEFAULT_DWELL if args.dwell is None else args.dwell)
        _check_whole_samples(args.plan_obj, dt, None)
        args.gyro_parameters, args.accel_parameters = calibration_flight.plan_parameters(args.plan_obj)
        _read_log(args, dt)
        return
    path = Path(args.plan).expanduser()
    if not path.is_file():
        raise ArgumentError("--plan", f"expected {', '.join(PLAN_PRESETS)} or a plan file, got {args.plan!r}")
    pf = calibration.load_plan(path, args.dwell)
    _check_whole_samples(pf.plan, dt, path)
    args.plan_obj, args.site, args.fixture_errors = pf.plan, pf.site, pf.fixture_errors
    args.gyro_parameters, args.accel_parameters = calibration_flight.plan_parameters(pf.plan)
    args.file_parameters = pf.parameters
    if pf.parameters is not None:  # the file's [parameters] (e.g. the gyro's g_sensitivity)
        args.gyro_parameters, args.accel_parameters = pf.parameters["gyro"], pf.parameters["accel"]
    try:  # what the plan cannot separate, refused now (cheap: the least squares' gain only)
        calibration.calibrated(args.gyro, args.accel, pf.plan, pf.site, dt, pf.fixture_errors,
                               args.gyro_parameters, args.accel_parameters)
    except ValueError as exc:
        raise ArgumentError("--plan", f"{path}: {exc}") from None
    _read_log(args, dt)


def _validate_kf(args: argparse.Namespace, dt: float) -> None:
    """--method kf: a continuous preset plan, none of the least-squares options."""
    args.log_samples = None
    for given, flag in ((args.search, "--require-perigee/--require-inclination"), (args.log is not None, "--log"),
                        (args.max_turns is not None, "--max-turns")):
        if given:
            raise ArgumentError(flag.split("/")[0], "not with --method kf")
    if args.plan not in KF_PLANS:
        raise ArgumentError("--plan", f"--method kf needs a continuous plan: {' or '.join(KF_PLANS)}, got {args.plan!r}")
    if args.plan == "continuous" and args.dwell is not None:
        raise ArgumentError("--dwell", "not with --plan continuous (it never pauses)")
    rate = math.radians(DEFAULT_RATE_DEG if args.rate is None else args.rate)
    args.plan_obj = KF_PLANS[args.plan](DEFAULT_DWELL if args.dwell is None else args.dwell, rate)
    for seg in args.plan_obj.segments:
        n = seg.duration / dt
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            flag = "--rate" if seg.rate != 0.0 else "--dwell"
            raise ArgumentError(flag, f"the segment {seg.name!r} lasts {seg.duration:g} s, not a whole number of the "
                                      f"{dt:g} s sample period")


def _run_kf(args: argparse.Namespace, dt: float) -> int:
    plan = args.plan_obj
    result = calibration.systematic_calibration(plan, args.gyro, args.accel, args.seed, args.realization, args.site, dt)
    gyro, accel = calibration.calibrated_systematic(args.gyro, args.accel, plan, args.site, dt, result=result)
    rows = calibration_flight.systematic_rows(result)
    md = calibration_flight.systematic_markdown(rows, plan)
    comment = (f"The sensor set after the systematic calibration {plan.name!r} ({plan.duration:g} s) of the IMU\n"
               f"{args.imu} (python -m sins calibrate --method kf, seed {args.seed}, realization {args.realization}): "
               + ("the\n33-state filter's bias, scale-factor and misalignment σ; noise terms" if result.misalignment
                  else "the\n21-state filter's bias and scale-factor σ; misalignment and noise terms")
               + " unchanged; every field SI.")
    toml = calibration_flight.sensor_set_toml(gyro, accel, dt, comment)
    out = make_output_dir(args.out, "--out")
    write_csv(out / "systematic.csv", rows)
    with atomic_write(out / "systematic.md", "w") as fh:
        fh.write("# Systematic calibration\n\n" + md)
    write_text(out / "residual_sensors.toml", toml)
    save_figure(figures.figure_systematic(result), out / "systematic.png")
    print(md)
    print("calibrate: wrote " + ", ".join(str(out / n) for n in ("systematic.csv", "systematic.md",
                                                                 "residual_sensors.toml", "systematic.png")))
    return 0


def _read_log(args: argparse.Namespace, dt: float) -> None:
    """--log read and checked against the plan's time base now (before any work)."""
    args.log_samples = None
    if args.log is None:
        return
    path = Path(args.log).expanduser()
    if not path.is_file():
        raise ArgumentError("--log", f"no such file: {args.log!r}")
    try:
        args.log_samples = calibration.read_calibration_log(path, args.plan_obj, dt)
    except ValueError as exc:
        raise ArgumentError("--log", str(exc)) from None


def _calibration_run(args: argparse.Namespace, dt: float):
    groups = {"gyro": args.gyro_parameters, "accel": args.accel_parameters}
    if args.log_samples is not None:
        run = calibration.estimate_run(args.plan_obj, args.site, dt, args.log_samples, args.log_form,
                                       {"gyro": args.gyro, "accel": args.accel}, groups, args.fixture_errors)
        return run, f"recorded log {args.log} ({args.log_form}s)"
    run = calibration.simulate_calibration(args.plan_obj, args.gyro, args.accel, args.seed, args.realization,
                                           args.site, dt, None, args.fixture_errors, args.gyro_parameters,
                                           args.accel_parameters)
    return run, (f"simulated: IMU {args.imu}, seed {args.seed}, realization {args.realization}, "
                 "SensorErrorModel streams (seed, realization, sensor), perfect fixture")


def _write_calibration(out: Path, run, source: str) -> list[str]:
    write_text(out / "calibration.json", dumps_json(calibration_flight.calibration_document(run, source)) + "\n")
    write_csv(out / "calibration.csv", calibration_flight.calibration_rows(run))
    save_figure(figures.figure_calibration(run), out / "calibration.png")
    return ["calibration.json", "calibration.csv", "calibration.png"]


def run(args: argparse.Namespace) -> int:
    dt = montecarlo.PAPER_T0
    if args.method == "kf":
        return _run_kf(args, dt)
    truth = trajectory.launch_vehicle_trajectory(dt=dt)
    if args.search:
        table = {} if args.rate is None else {
            "table_rate": math.radians(args.rate),
            "max_turns": DEFAULT_MAX_TURNS if args.max_turns is None else args.max_turns}
        res = calibration_flight.shortest_plan(args.require_perigee * 1e3, math.radians(args.require_inclination),
                                               args.gyro, args.accel, truth, args.layouts, dt=dt, **table)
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
    run, source = _calibration_run(args, dt)
    res_md = calibration_flight.residual_markdown(rows, plan)
    if args.log_samples is not None:
        out = make_output_dir(args.out, "--out")
        names = _write_calibration(out, run, source)
        write_csv(out / "residuals.csv", rows)
        with atomic_write(out / "residuals.md", "w") as fh:
            fh.write("# Calibration residuals\n\n" + res_md)
        write_text(out / "plan.toml", calibration.plan_to_toml(plan, args.site, args.fixture_errors, getattr(args, "file_parameters", None)))
        print(res_md)
        names += ["residuals.csv", "residuals.md", "plan.toml"]
        print("calibrate: wrote " + ", ".join(str(out / n) for n in names))
        return 0
    cases = calibration_flight.through_the_flight([plan], args.gyro, args.accel, truth, runs=args.runs, seed=args.seed,
                                                  site=args.site, dt=dt, fixture_errors=args.fixture_errors,
                                                  threads=args.threads, **groups)
    flight_md = calibration_flight.flight_markdown(cases)
    comment = (f"The sensor set after the calibration plan {plan.name!r} ({len(plan)} positions, {plan.duration:g} s)\n"
               f"of the IMU {args.imu} (python -m sins calibrate): residual bias, scale-factor and misalignment σ,\n"
               "noise terms unchanged; every field SI (SensorErrorParams). Read by replay --imu-model and as a\n"
               "study's [sensors.NAME].")
    toml = calibration_flight.sensor_set_toml(cases[1].gyro, cases[1].accel, dt, comment)
    plan_toml = calibration.plan_to_toml(plan, args.site, args.fixture_errors, getattr(args, "file_parameters", None))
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
    names = ["residuals.csv", "residuals.md", "residual_sensors.toml", "flight.csv", "flight.md", "plan.toml"]
    names += _write_calibration(out, run, source)
    print(res_md)
    print(flight_md)
    print("calibrate: wrote " + ", ".join(str(out / n) for n in names))
    return 0
