"""``python -m sins replay --imu FILE --lat .. --lon .. --out OUT.npz``: a recorded IMU log navigated
on the rotating Earth (:func:`sins.replay.replay`), optionally aligned on a stationary window
(:func:`sins.replay.stationary_alignment`) and compared with a reference trajectory
(:func:`sins.replay.compare_reference`, :func:`sins.replay.plot_errors`).

With ``--gnss FILE`` the log is navigated with the GNSS-aided filter (:func:`sins.aided.aided_replay`),
tuned by ``--imu-model`` (a sensor set as a study file writes one, or a set preset), optionally
with ``--outage START,END`` windows (fixes held out) and ``--smooth`` (the RTS smoother); beside
``--out`` it writes OUT_solution.csv (filtered solution, σ, estimated sensor errors),
OUT_smoothed.csv (with --smooth), OUT_innovations.csv (per fix: outcome, innovation, σ, NIS) and
the figure OUT_aided.png."""
from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..aided import aided_replay, innovation_rows, plot_aided, solution_rows
from ..replay import (GAP_FACTOR, OUTPUT_KEYS, compare_reference, plot_errors, replay, stationary_alignment,
                      vector3)
from ..io import check_output_file, save_npz, write_csv
from ..study.schema import SET_PRESETS
from .common import (ArgumentError, input_file, int_at_least, nonneg_float, number, output_file, positive_float,
                     sensor_set, time_window)


def _latitude(text: str) -> float:
    """``type=`` for --lat: a geodetic latitude in [-90, 90] degrees."""
    v = number(text, "deg")
    if not -90.0 <= v <= 90.0:
        raise argparse.ArgumentTypeError(f"{v!r} deg is outside [-90, 90]")
    return v


def _finite(text: str) -> float:
    v = number(text)
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text}")
    return v


def _coning(text: str) -> int:
    if text not in ("1", "2", "3", "4"):
        raise argparse.ArgumentTypeError(f"must be 1, 2, 3 or 4, got {text!r}")
    return int(text)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--imu", required=True, type=input_file,
                   help="IMU log: CSV/whitespace text with a header row, or .npz")
    p.add_argument("--out", required=True, type=output_file(".npz", suffixes=(".npz",)),
                   help="output .npz (t, lat_deg, lon_deg, height_m, v_ned, rpy_deg, R_B, V_B, q_B_S)")
    p.add_argument("--input", default="increments",
                   help="increments (dtheta [rad], dv [m/s]; default) or rates (gyro [rad/s], accel [m/s^2])")
    p.add_argument("--columns", default=None, help="map the canonical names to the log's, e.g. t=time,dtheta_x=gx,...")
    p.add_argument("--lat", type=_latitude, required=True, help="initial geodetic latitude [deg]")
    p.add_argument("--lon", type=_finite, required=True, help="initial longitude [deg]")
    p.add_argument("--height", type=_finite, default=0.0, help="initial height above the WGS 84 ellipsoid [m] (default 0)")
    p.add_argument("--v-ned", default="0,0,0", dest="v_ned", help="initial velocity N,E,D [m/s] (default 0,0,0)")
    p.add_argument("--rpy", default=None, help="initial roll,pitch,yaw [deg] (default 0,0,0, or from --align)")
    p.add_argument("--align", default=None, help="START,END [s]: static alignment over this stationary window sets "
                   "roll and pitch (levelling) and yaw (gyrocompass, unless --rpy gives it)")
    p.add_argument("--mount", default=None, help="IMU axes relative to the body: roll,pitch,yaw [deg] (default: the same)")
    p.add_argument("--gravity", default="wgs84", help="wgs84 (default), j2 or central")
    p.add_argument("--coning-samples", type=_coning, default=1, dest="coning_samples",
                   help="1..4 samples per update (default 1: output at every sample)")
    p.add_argument("--max-gap", type=positive_float, default=None, dest="max_gap",
                   help=f"largest accepted step [s] (default {GAP_FACTOR} x the median step)")
    p.add_argument("--reference", default=None, type=input_file,
                   help="reference trajectory (CSV/npz: t, lat_deg, lon_deg, height_m, v_n,v_e,v_d "
                   "[, roll_deg,pitch_deg,yaw_deg]) -> error series in --out and a figure")
    p.add_argument("--plot", default=None, type=output_file(".png", suffixes=(".png",)),
                   help="figure of the errors against --reference (default OUT_errors.png)")
    p.add_argument("--scalar", default="double", help="double (default) or float (the flight build)")
    g = p.add_argument_group("GNSS-aided (--gnss)")
    g.add_argument("--gnss", default=None, type=input_file,
                   help="GNSS solution file (CSV t,lat_deg,lon_deg,height_m[,sigma_n_m,...] or RTKLIB .pos) on the "
                   "log's clock: run the aided filter")
    g.add_argument("--imu-model", default=None, dest="imu_model",
                   help="the filter's tuning: a sensor-set TOML as a study file writes one (FILE.toml: a study with "
                   "one [sensors.NAME], FILE.toml:NAME, or a bare set with preset/sample_period/[gyro]/[accel]) "
                   f"or a set preset ({', '.join(SET_PRESETS)})")
    g.add_argument("--lever-arm", default="0,0,0", dest="lever_arm", help="antenna from the IMU, body axes X,Y,Z [m]")
    g.add_argument("--sigma-lever-arm", type=nonneg_float, default=0.0, dest="sigma_lever_arm",
                   help="initial 1σ of the lever arm [m]; > 0 estimates it (default 0: taken as known)")
    g.add_argument("--outage", action="append", default=[], type=time_window, help="START,END [s]: fixes inside are held out "
                   "(repeatable)")
    g.add_argument("--smooth", action="store_true", help="also the fixed-interval RTS smoothed solution")
    g.add_argument("--sigma-attitude", type=nonneg_float, default=1.0, dest="sigma_attitude",
                   help="initial attitude 1σ [deg] (default 1)")
    g.add_argument("--sigma-velocity", type=nonneg_float, default=0.5, dest="sigma_velocity",
                   help="initial velocity 1σ [m/s] (default 0.5)")
    g.add_argument("--sigma-position", type=nonneg_float, default=10.0, dest="sigma_position",
                   help="initial position 1σ [m] (default 10)")
    g.add_argument("--gnss-sigma", default=None, dest="gnss_sigma",
                   help="fix 1σ N,E,D [m] (one or three numbers) for a file without sigma columns")
    g.add_argument("--gnss-time-offset", type=_finite, default=0.0, dest="gnss_time_offset",
                   help="added to the GNSS file's times [s] (t_imu = t_file + offset)")
    g.add_argument("--output-rate", type=positive_float, default=None, dest="output_rate",
                   help="output rows per second (default: every update; 10 Hz with --smooth)")
    g.add_argument("--max-rejections", type=int_at_least(1), default=10, dest="max_rejections",
                   help="stop after this many fixes in a row rejected by the chi-square gate (default 10)")


def validate(args: argparse.Namespace) -> None:
    if args.gnss is None:
        for name, v, default in (("--imu-model", args.imu_model, None), ("--outage", args.outage, []),
                                 ("--smooth", args.smooth, False), ("--gnss-sigma", args.gnss_sigma, None)):
            if v != default:
                raise ArgumentError(name, "applies with --gnss only")
        return
    if args.imu_model is None:
        raise ArgumentError("--imu-model", "--gnss needs the filter's tuning: a sensor-set TOML or a set preset "
                            f"({', '.join(SET_PRESETS)})")
    if args.scalar != "double":
        raise ArgumentError("--scalar", "the aided filter runs in double (got --scalar float)")
    if args.reference is not None:
        raise ArgumentError("--reference", "not with --gnss (compare the written solution CSV instead)")


def run_aided(args: argparse.Namespace, rpy: Any) -> dict[str, Any]:
    """The --gnss job: every output path checked, then the library, then the writes."""
    out = Path(args.out)
    paths = {k: check_output_file(out.with_name(out.stem + suffix), k) for k, suffix in
             (("solution", "_solution.csv"), ("innovations", "_innovations.csv"), ("figure", "_aided.png"))}
    if args.smooth:
        paths["smoothed"] = check_output_file(out.with_name(out.stem + "_smoothed.csv"), "smoothed")
    model = sensor_set(args.imu_model, "--imu-model")
    outages = list(args.outage)
    gs = None
    if args.gnss_sigma is not None:
        try:
            gs = [float(x) for x in args.gnss_sigma.split(",")]
        except ValueError:
            raise ArgumentError("--gnss-sigma", f"expected one or three numbers [m], got {args.gnss_sigma!r}") from None
    res = aided_replay(args.imu, args.gnss, args.lat, args.lon, args.height, args.v_ned, rpy, imu_model=model,
                       sigma_attitude_deg=args.sigma_attitude, sigma_velocity=args.sigma_velocity,
                       sigma_position=args.sigma_position, lever_arm=vector3(args.lever_arm, "lever_arm"),
                       sigma_lever_arm=args.sigma_lever_arm, gnss_sigma=gs, outages=outages, smooth=args.smooth,
                       output_rate=args.output_rate, max_rejections=args.max_rejections, input=args.input,
                       gravity=args.gravity, coning_samples=args.coning_samples, mount_rpy_deg=args.mount,
                       columns=args.columns, max_gap=args.max_gap, time_offset_s=args.gnss_time_offset)
    arrays = {k: res[k] for k in OUTPUT_KEYS}
    for k in ("sigma_r_ned", "sigma_R_B", "sigma_V_B", "sigma_attitude_deg", "gyro_bias_S", "accel_bias_S",
              "sigma_gyro_bias_S", "sigma_accel_bias_S", "lever_arm_S", "sigma_lever_arm_S", "sample_index", "updated",
              "C_B_E0"):
        arrays[k] = res[k]
    for k, v in res["fixes"].items():
        arrays["fix_" + k] = v
    if args.smooth:
        for k in OUTPUT_KEYS + ("sigma_r_ned", "sigma_V_B", "sigma_attitude_deg", "accel_bias_S", "gyro_bias_S"):
            arrays["smoothed_" + k] = res["smoothed"][k]
    save_npz(out, **arrays)
    write_csv(paths["solution"], solution_rows(res))
    if args.smooth:
        write_csv(paths["smoothed"], solution_rows(res, smoothed=True))
    write_csv(paths["innovations"], innovation_rows(res))
    plot_aided(res, paths["figure"], title=f"aided replay of {Path(args.imu).name} with {Path(args.gnss).name}")
    return {"result": res, "out": out, "paths": paths}


def run_replay(args: argparse.Namespace) -> dict[str, Any]:
    """The replay job behind the command; raises ValueError/TypeError before writing anything."""
    out = Path(args.out)
    plot = None
    if args.reference is not None:
        plot = Path(args.plot) if args.plot else check_output_file(out.with_name(out.stem + "_errors.png"), "plot")
    rpy = args.rpy if args.rpy is not None else "0,0,0"
    if args.gnss is not None and args.align is None:
        return run_aided(args, vector3(rpy, "rpy"))
    align = None
    if args.align is not None:
        try:
            w = tuple(float(x) for x in args.align.split(","))
        except ValueError:
            raise ValueError(f"align: expected START,END [s], got {args.align!r}") from None
        if len(w) != 2:
            raise ValueError(f"align: expected START,END [s], got {args.align!r}")
        yaw = None if args.rpy is None else float(vector3(args.rpy, "rpy")[2])
        align = stationary_alignment(args.imu, w, args.lat, args.lon, args.height, yaw, args.input, args.columns,
                                     args.mount)
        rpy = (align["roll_deg"], align["pitch_deg"], align["yaw_deg"])
        if args.gnss is not None:
            return run_aided(args, rpy)
    res = replay(args.imu, args.lat, args.lon, args.height, args.v_ned, rpy, input=args.input, gravity=args.gravity,
                 coning_samples=args.coning_samples, mount_rpy_deg=args.mount, columns=args.columns,
                 max_gap=args.max_gap, scalar=args.scalar)
    err = compare_reference(res, args.reference) if args.reference is not None else None
    arrays = {k: res[k] for k in OUTPUT_KEYS}
    arrays.update(sample_index=res["sample_index"], unused_samples=np.int64(res["unused_samples"]),
                  C_B_E0=res["C_B_E0"], spin_axis_B=res["spin_axis_B"], gravity=np.array(res["gravity"]),
                  coning_samples=np.int64(res["coning_samples"]))
    if align is not None:
        arrays.update(align_rpy_deg=np.array([align["roll_deg"], align["pitch_deg"], align["yaw_deg"]]),
                      align_accel_bias_vertical=np.float64(align["accel_bias_vertical"]),
                      align_gyro_bias_S=align["gyro_bias_S"])
    if err is not None:
        arrays.update(err)
        arrays["t_err"] = arrays.pop("t")
        arrays["t"] = res["t"]
    save_npz(out, **arrays)
    if err is not None and plot is not None:
        plot_errors(err, plot, title=f"replay of {Path(args.imu).name} vs {Path(args.reference).name}")
    return {"result": res, "errors": err, "out": out, "plot": plot if err is not None else None}


def run(args: argparse.Namespace) -> int:
    """Entry point of ``python -m sins replay``: errors (ValueError/TypeError naming the line,
    sample, field or argument) reach the one handler of :mod:`sins.commands.common` (one line, exit
    code 2, nothing written)."""
    job = run_replay(args)
    res = job["result"]
    if "paths" in job:
        c = res["counts"]
        print(f"aided replay: {len(res['t'])} rows ({res['t'][-1] - res['t'][0]:.3f} s), fixes: {c['applied']} applied, "
              f"{c['rejected']} rejected, {c['held_out']} held out, {c['out_of_sequence']} out of sequence, "
              f"{c['not_reached']} not reached -> {job['out']}")
        print("wrote " + ", ".join(str(p) for p in job["paths"].values()))
        return 0
    print(f"replayed {len(res['t'])} rows ({res['t'][-1] - res['t'][0]:.3f} s, gravity {res['gravity']}) -> {job['out']}")
    print(f"final: lat {res['lat_deg'][-1]:.8f} deg, lon {res['lon_deg'][-1]:.8f} deg, height {res['height_m'][-1]:.3f} m, "
          f"v_ned {np.array2string(res['v_ned'][-1], precision=4)} m/s, rpy {np.array2string(res['rpy_deg'][-1], precision=4)} deg")
    if res["unused_samples"]:
        print(f"note: the last {res['unused_samples']} samples do not fill a {res['coning_samples']}-sample update and were not used")
    if job["errors"] is not None:
        e = job["errors"]
        print(f"vs reference: max horizontal {e['err_horizontal_m'].max():.4g} m, max vertical {e['err_vertical_m'].max():.4g} m,"
              f" max |dv| {np.abs(e['err_v_ned']).max():.4g} m/s; figure {job['plot']}")
    return 0
