"""``python -m sins truth --poses FILE.csv --imu-rate 200 --out truth.npz``: a truth trajectory from
your own pose history or waypoints (:func:`sins.poses.truth_from_poses`,
:func:`sins.poses.truth_from_waypoints`; docs/own_trajectories.md), written as the ``.npz`` of
``python -m sins trajectory``, with an optional validation report (:func:`sins.poses.validation_report`)."""
from __future__ import annotations

import argparse
import math

import numpy as np

from .. import poses, trajectory
from .common import ArgumentError, input_file, output_dir, output_file, positive_float


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``python -m sins truth``."""
    p.add_argument("--poses", required=True, type=input_file,
                   help="pose CSV: header t,R_B_x,R_B_y,R_B_z,q_B_S_w,q_B_S_x,q_B_S_y,q_B_S_z (base frame [m]) or "
                        "t,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg (WGS 84, NED attitude)")
    p.add_argument("--imu-rate", required=True, type=positive_float, help="IMU rate [Hz]")
    p.add_argument("--out", required=True, type=output_file(".npz"),
                   help="output truth .npz (the keys of 'python -m sins trajectory'); the suffix is added when missing")
    p.add_argument("--gravity", choices=poses.GRAVITY_MODELS, default="central",
                   help="gravity model of the truth (default central; j2/wgs84 need geodetic input or --spin-axis)")
    p.add_argument("--spin-axis", default=None, metavar="X,Y,Z",
                   help="the Earth's spin axis in the base frame (base-frame input with --gravity j2/wgs84)")
    p.add_argument("--azimuth-deg", type=float, default=0.0,
                   help="base frame x axis from north [deg] (geodetic input; default 0)")
    p.add_argument("--waypoints", action="store_true",
                   help="the rows are waypoints (>= 2; path of degree min(5, n-1)); attitude columns still required")
    p.add_argument("--report", default=None, type=output_dir,
                   help="also write the validation report (validation.png/.md/.json) into this folder")


def validate(args: argparse.Namespace) -> None:
    args.spin_axis_B = None
    if args.spin_axis is not None:
        try:
            v = np.array([float(x) for x in args.spin_axis.split(",")])
        except ValueError:
            raise ArgumentError("--spin-axis", f"expected X,Y,Z numbers, got {args.spin_axis!r}") from None
        if v.shape != (3,) or not np.all(np.isfinite(v)) or not np.linalg.norm(v) > 0:
            raise ArgumentError("--spin-axis", f"expected a non-zero vector X,Y,Z, got {args.spin_axis!r}")
        args.spin_axis_B = v / np.linalg.norm(v)
    if not math.isfinite(args.azimuth_deg):
        raise ArgumentError("--azimuth-deg", f"must be finite, got {args.azimuth_deg}")


def run(args: argparse.Namespace) -> int:
    """``python -m sins truth``: read, fit, sample, write the .npz (and the report); nothing is
    written when the poses are refused."""
    rows = poses.read_poses(args.poses)
    kw = {k: v for k, v in rows.items() if not k.startswith("_")}
    if args.spin_axis_B is not None:
        kw["spin_axis_B"] = args.spin_axis_B
    fn = poses.truth_from_waypoints if args.waypoints else poses.truth_from_poses
    try:
        truth = fn(imu_rate=args.imu_rate, gravity=args.gravity, azimuth_deg=args.azimuth_deg, **kw)
    except ValueError as exc:
        raise poses.with_file_line(exc, rows) from None
    numbers = None
    if args.report is not None:
        numbers = poses.validation_report({**kw, "azimuth_deg": args.azimuth_deg}, truth, args.report)
    out = trajectory.save_npz(truth, args.out)
    sol = truth["solution"]
    print(f"{rows['t'].size} {'waypoints' if args.waypoints else 'poses'} ({rows['_layout']} layout) -> "
          f"{truth['t'].size} IMU samples at {args.imu_rate:g} Hz, gravity {args.gravity} -> {out}")
    if "sample_residual_R_m" in sol:
        print(f"spline at the samples: {sol['sample_residual_R_m']:.3g} m, {sol['sample_residual_attitude_rad']:.3g} rad; "
              f"largest rotation between samples {sol['max_step_rotation_deg']:.3g} deg")
    if numbers is not None:
        print(f"report -> {args.report}: peak |omega| {math.degrees(numbers['peak_omega_rad_s']):.4g} deg/s at "
              f"{numbers['peak_omega_time_s']:.3f} s, peak |f| {numbers['peak_f_m_s2']:.4g} m/s^2; half-rate fit "
              f"departs {numbers['half_rate_fit_departure_R_m']} m")
    return 0
