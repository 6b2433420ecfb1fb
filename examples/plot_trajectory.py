"""Generate the default launch-vehicle truth trajectory, print its solution and plot it.

Usage::

    python examples/plot_trajectory.py [--dt 0.005] [--out trajectory.png] [--latitude-deg 45]

Shows: altitude, inertial and air-relative speed, pitch/yaw/roll, axial and lateral specific force
(in g) and the body rates against time, with the solved cutoff orbit in the title. The same plot
is written by ``python -m sins trajectory --out FILE.npz --plot FILE.png``.
"""
from __future__ import annotations

import argparse
import math

import sins
from sins.trajectory import plot_trajectory, summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, default=0.005, help="sample period T0 [s]")
    ap.add_argument("--out", default="trajectory.png", help="figure file")
    ap.add_argument("--latitude-deg", type=float, default=45.0, help="launch latitude [deg]")
    ap.add_argument("--azimuth-deg", type=float, default=90.0, help="launch azimuth [deg]")
    args = ap.parse_args()

    traj = sins.launch_vehicle_trajectory(dt=args.dt, site_latitude=math.radians(args.latitude_deg),
                                          site_azimuth=math.radians(args.azimuth_deg))
    print(summary(traj))
    plot_trajectory(traj, args.out)
    print(f"figure -> {args.out}")


if __name__ == "__main__":
    main()
