"""``python -m sins trajectory --out FILE.npz [--dt 0.005] [--plot FILE.png]``: the launch-vehicle
truth (:mod:`sins.trajectory`) solved, written as ``.npz`` and optionally plotted."""
from __future__ import annotations

import argparse
import math
from typing import Any

from .. import trajectory
from .common import ArgumentError, output_file, positive_float


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``python -m sins trajectory``."""
    p.add_argument("--out", required=True, type=output_file(".npz"),
                   help="output .npz (t, R_B, V_B, q_B_S, omega_S, f_S, euler, dtheta_S, dv_S, dt, solution_json, "
                        "params_json; SI, q as w, x, y, z); the suffix is added when missing")
    p.add_argument("--dt", type=positive_float, default=0.005, help="sample period T0 [s] (default 0.005)")
    p.add_argument("--plot", default=None, type=output_file(".png", trajectory.PLOT_SUFFIXES),
                   help="also write the overview plot (.png, .pdf or .svg)")
    p.add_argument("--latitude-deg", type=float, default=None, help="launch latitude [deg] (default 45)")
    p.add_argument("--azimuth-deg", type=float, default=None, help="launch azimuth [deg] (default 90)")
    p.add_argument("--gravity", choices=("central", "j2", "wgs84"), default=None,
                   help="gravity model of the truth (default central); the spin axis comes from the site")
    p.add_argument("--atmosphere", choices=("us_standard_1976", "exponential", "none"), default=None,
                   help="drag model (default us_standard_1976)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="override any LaunchVehicleParams field (SI), repeatable, e.g. --set stage2_thrust=120e3")


def validate(args: argparse.Namespace) -> None:
    """Checks before the trajectory is solved: the scenario overrides, and --dt against the flight time."""
    args.overrides = _overrides(args)
    try:
        p = trajectory.launch_vehicle_params(**args.overrides)
    except (TypeError, ValueError) as e:  # messages start with the offending field
        raise ArgumentError("--set" if args.set else "", str(e)) from None
    steps = float(p.cutoff_time) / args.dt
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ArgumentError("--dt", f"must divide the flight time {float(p.cutoff_time):g} s, got {args.dt:g}")


def _parse_value(text: str) -> Any:
    t = text.strip()
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    if "," in t:
        return [float(x) for x in t.split(",")]
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    overrides: dict[str, Any] = {}
    if args.latitude_deg is not None:
        overrides["site_latitude"] = math.radians(args.latitude_deg)
    if args.azimuth_deg is not None:
        overrides["site_azimuth"] = math.radians(args.azimuth_deg)
    if args.gravity is not None:
        overrides["gravity_model"] = args.gravity
    if args.atmosphere is not None:
        overrides["atmosphere_model"] = args.atmosphere
    for item in args.set:
        if "=" not in item:
            raise ArgumentError("--set", f"expected FIELD=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        overrides[k.strip()] = _parse_value(v)
    return overrides


def run(args: argparse.Namespace) -> int:
    """Run ``python -m sins trajectory``: generate, write the .npz (and the plot), print a summary."""
    overrides = getattr(args, "overrides", None)
    traj = trajectory.launch_vehicle_trajectory(dt=args.dt, **(_overrides(args) if overrides is None else overrides))
    out = trajectory.save_npz(traj, args.out)
    print(trajectory.summary(traj))
    print(f"{traj['t'].size} samples every {traj['dt']} s -> {out}")
    if args.plot:
        trajectory.plot_trajectory(traj, args.plot)
        print(f"plot -> {args.plot}")
    return 0
