"""The launch-vehicle truth trajectory (docs/conventions.md §3): build, save, load and plot it.

The model (C++ ``sins/truth/launch_vehicle.hpp``, documented in ``docs/launch_vehicle.md``) flies a light
two-stage vehicle from the pad to stage-2 cutoff at 500 s on a 360 km circular orbit, solving its
own steering and payload (Newton) and sampling the error-free IMU output every ``dt``.

Stable API (used by ``sins.paper``, ``sins.montecarlo`` and the CLI):

- :func:`launch_vehicle_trajectory` — dict of numpy arrays + ``solution`` dict;
- :func:`launch_vehicle_params` — a ``LaunchVehicleParams`` with keyword overrides;
- :func:`save_npz` / :func:`load_npz` — the ``.npz`` layout of ``python -m sins trajectory``;
- :func:`plot_trajectory` — altitude, speed, attitude angles, specific force and body rates
  (the command ``python -m sins trajectory --out FILE.npz`` is :mod:`sins.commands.trajectory`).

Frames and units: base B (inertial, frozen at lift-off: x down-range, y up, z = x × y), body S
(x = nose); q_B_S (w, x, y, z) takes body vectors to base; SI everywhere (m, s, rad, kg).
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .io import check_output_file, save_figure
from .io import save_npz as write_npz
from .plotting import line, png_bytes

__all__ = [
    "TRUTH_KEYS",
    "launch_vehicle_params",
    "launch_vehicle_trajectory",
    "save_npz",
    "truth_gravity",
    "truth_base_frame",
    "load_npz",
    "plot_trajectory",
    "plot_trajectory_png",
    "summary",
    "PLOT_SUFFIXES",
    "PLOT_DPI",
]

#: Arrays of a truth trajectory (n samples, n−1 increments); all SI, q_B_S as (w, x, y, z).
TRUTH_KEYS = ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "euler", "dtheta_S", "dv_S")

_G0 = 9.80665
_EARTH_RADIUS = 6378137.0


def launch_vehicle_params(**overrides: Any) -> "_core.LaunchVehicleParams":
    """Default scenario parameters with keyword overrides.

    Parameters
    ----------
    **overrides
        Any field of ``sins.LaunchVehicleParams`` (SI units; list them with
        ``sins.LaunchVehicleParams.fields()``), e.g. ``site_latitude=np.radians(62.9)``,
        ``stage2_thrust=120e3``, ``atmosphere_model="none"``, ``gravity_model="j2"``.

    Returns
    -------
    LaunchVehicleParams

    Raises
    ------
    TypeError
        Unknown field name or wrong type (the message starts with the field name).
    ValueError
        A value out of its domain (checked by the C++ validation, message starts with the field).
    """
    p = _core.LaunchVehicleParams(**overrides)
    p.validate()
    return p


def launch_vehicle_trajectory(dt: float = 0.005, **overrides: Any) -> dict[str, Any]:
    """Solve the launch scenario and return its truth trajectory sampled every ``dt``.

    The steering (pitch at staging, linear-tangent rate) and the payload mass are solved so that at
    cutoff (t = 500 s by default) |h − 360 km| < 1 km, |flight-path angle| < 0.05° and
    |v − √(μ/r)| < 1 m/s; the conditions are re-checked on the run at ``dt``. The whole call takes
    about one second at the default dt (100 001 samples), most of it in C++ with the GIL released.

    Parameters
    ----------
    dt : float
        Sample period T0 [s]; ``cutoff_time / dt`` must be an integer. Default 0.005.
    **overrides
        Scenario parameters, see :func:`launch_vehicle_params`.

    Returns
    -------
    dict
        ``t`` (n,) [s]; ``dt`` [s]; ``R_B``, ``V_B`` (n, 3) [m, m/s] base frame; ``q_B_S`` (n, 4)
        (w, x, y, z); ``omega_S`` (n, 3) [rad/s] absolute body rate; ``f_S`` (n, 3) [m/s²] specific
        force (the accelerometers' "apparent acceleration" n_S); ``euler`` (n, 3) (pitch, yaw,
        roll) [rad]; ``dtheta_S``, ``dv_S`` (n − 1, 3) [rad, m/s], the exact integrals of ω_S and
        f_S over each sample (what an ideal IMU delivers); ``solution`` — dict of the solved
        parameters (``pitch_at_staging`` [rad], ``steering_rate`` [1/s], ``payload_mass`` [kg]),
        the cutoff orbit (``orbit_altitude``, ``orbit_eccentricity``, ``orbit_inclination``, …),
        the residuals (``altitude_error`` [m], ``flight_path_angle`` [rad], ``speed_error``
        [m/s], v − √(μ/r), or v − v_p(r) the perigee speed of an elliptic target set by
        ``target_apogee_altitude``, docs/launch_vehicle.md "Elliptic targets") and the run's figures (``liftoff_mass``, ``max_axial_load`` [m/s²],
        ``max_axial_load_g``, ``max_dynamic_pressure`` [Pa], ``separation_time`` [s], …);
        ``params`` — the parameters used (:meth:`LaunchVehicleParams.to_dict`).

    Raises
    ------
    TypeError, ValueError
        Messages start with the offending field (``dt``, ``stage1_thrust``, ``target_altitude`` for
        an unreachable orbit, ``target_apogee_altitude`` for an unreachable elliptic one, …).

    Examples
    --------
    >>> import sins
    >>> tr = sins.launch_vehicle_trajectory()                  # doctest: +SKIP
    >>> tr["solution"]["orbit_altitude"]                       # doctest: +SKIP
    359999.99...
    """
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)):
        raise TypeError(f"dt: expected a number, got {type(dt).__name__}")
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a finite number > 0, got {dt!r}")
    p = launch_vehicle_params(**overrides)
    out = _core.launch_vehicle_truth(p, dt)
    out["params"] = p.to_dict()
    return out


def save_npz(traj: dict[str, Any], path: str | Path) -> Path:
    """Write a trajectory to ``path`` (.npz): the arrays of :data:`TRUTH_KEYS` (SI, q as w, x, y, z),
    ``dt``, and the solution and parameters as JSON strings ``solution_json`` / ``params_json``."""
    path = Path(path)
    arrays = {k: np.asarray(traj[k], dtype=np.float64) for k in TRUTH_KEYS if k in traj}
    missing = [k for k in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S") if k not in arrays]
    if missing:
        raise ValueError(f"traj: missing arrays {missing}")
    arrays["dt"] = np.float64(traj.get("dt", arrays["t"][1] - arrays["t"][0]))
    if traj.get("spin_axis_B") is not None:
        arrays["spin_axis_B"] = np.asarray(traj["spin_axis_B"], dtype=np.float64)
    arrays["solution_json"] = np.array(json.dumps(_jsonable(traj.get("solution", {}))))
    arrays["params_json"] = np.array(json.dumps(_jsonable(traj.get("params", {}))))
    # The file's folder must exist (nothing created by surprise); ".npz" is added when missing.
    path = check_output_file(path, "path", suffix=".npz")
    return write_npz(path, **arrays)


def load_npz(path: str | Path) -> dict[str, Any]:
    """Read a file written by :func:`save_npz` back into the dict layout of
    :func:`launch_vehicle_trajectory` (``solution`` and ``params`` as dicts)."""
    with np.load(Path(path), allow_pickle=False) as z:
        out: dict[str, Any] = {k: z[k] for k in z.files if not k.endswith("_json")}
        out["dt"] = float(out["dt"]) if "dt" in out else float(out["t"][1] - out["t"][0])
        for key in ("solution", "params"):
            name = f"{key}_json"
            out[key] = json.loads(str(z[name])) if name in z.files else {}
    return out


def truth_gravity(truth: Any) -> dict[str, Any]:
    """The gravity model a truth was generated with, as keyword arguments for the SINS
    (``monte_carlo``, ``covariance``, ``integrate_*``): ``{"gravity_model": name, "spin_axis_B":
    (3,) or None}``. The name comes from the truth's ``gravity_model`` (or ``params``), the spin
    axis from its site (``spin_axis_B``); a zonal model without a spin axis is an error (there is
    no default axis)."""
    def get(key: str, default: Any = None) -> Any:
        if isinstance(truth, dict):
            return truth.get(key, default)
        return getattr(truth, key, default)

    name = get("gravity_model")
    if name is None:
        params = get("params", {}) or {}
        name = params.get("gravity_model", "central") if isinstance(params, dict) else "central"
    name = str(np.asarray(name)) if not isinstance(name, str) else name
    spin = get("spin_axis_B")
    if name != "central" and spin is None:
        raise ValueError(f"truth: uses gravity model {name!r} but gives no spin_axis_B for the SINS gravity model")
    return {"gravity_model": name, "spin_axis_B": None if spin is None else np.asarray(spin, dtype=np.float64)}


def truth_base_frame(truth: Any) -> "_core.BaseFrame":
    """The Earth frame of a truth's base frame B (``BaseFrame``: ECEF ↔ B, for GNSS fixes): from the
    launch site of ``launch_vehicle_trajectory`` (``params`` site_latitude, site_longitude,
    site_azimuth [rad], epoch 0) or the geodetic input of ``truth_from_poses`` (``params``
    site_lat_deg, site_lon_deg, azimuth_deg, epoch). ValueError if the truth has neither."""
    params = truth.get("params", {}) if isinstance(truth, dict) else getattr(truth, "params", {})
    params = params or {}
    if "site_latitude" in params and "site_azimuth" in params:
        return _core.BaseFrame.at_site(float(params["site_latitude"]), float(params["site_longitude"]),
                                       float(params["site_azimuth"]), 0.0)
    if "site_lat_deg" in params:
        return _core.BaseFrame.at_site(math.radians(params["site_lat_deg"]), math.radians(params["site_lon_deg"]),
                                       math.radians(params["azimuth_deg"]), float(params["epoch"]))
    raise ValueError("truth: has no Earth-referenced base frame (params of launch_vehicle_trajectory's site, or "
                     "truth_from_poses' site_lat_deg/site_lon_deg/azimuth_deg/epoch)")


def _jsonable(d: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        a = np.asarray(v)
        out[k] = a.tolist() if a.ndim else (a.item() if a.dtype.kind in "fiub" else str(v))
    return out


#: Formats of plot_trajectory(path) and ``python -m sins trajectory --plot`` (from the suffix).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
#: Resolution of the trajectory overview [dots per inch].
PLOT_DPI = 120


def plot_trajectory(traj: dict[str, Any], path: str | Path | None = None, title: str | None = None):
    """Plot altitude, speed, attitude angles, specific force and body rates against time.

    Parameters
    ----------
    traj : dict
        As returned by :func:`launch_vehicle_trajectory` or :func:`load_npz` (needs t, R_B, V_B,
        f_S, omega_S; euler or q_B_S).
    path : path, optional
        Write the figure there (PNG/PDF/SVG by extension) and close it.
    title : str, optional
        Figure title (default: a summary of the solution when present).

    Returns
    -------
    matplotlib.figure.Figure (already closed when ``path`` is given).
    """
    import matplotlib.pyplot as plt

    t = np.asarray(traj["t"])
    R = np.asarray(traj["R_B"])
    V = np.asarray(traj["V_B"])
    f = np.asarray(traj["f_S"])
    w = np.asarray(traj["omega_S"])
    if "euler" in traj:
        eul = np.asarray(traj["euler"])
    else:
        eul = np.array([_core.euler_from_quat(q) for q in np.asarray(traj["q_B_S"])])
    # Each curve min/max-decimated to ≤ 4000 points (sins.plotting.minmax_indices: every peak kept;
    # the arrays are kept intact).
    r = np.linalg.norm(R, axis=1)
    sol = traj.get("solution", {}) or {}
    par = traj.get("params", {}) or {}
    omega_e = 7.292115e-5
    if "site_latitude" in par and "site_azimuth" in par:
        lat, az = float(par["site_latitude"]), float(par["site_azimuth"])
        u = np.array([math.cos(lat) * math.cos(az), math.sin(lat), -math.cos(lat) * math.sin(az)])
        v_rel = V - np.cross(omega_e * u, R)
    else:
        v_rel = None

    fig = plt.figure(figsize=(9, 16))
    grid = fig.add_gridspec(6, 1, height_ratios=(1, 1, 1, 1, 1, 1.3))
    axes = [fig.add_subplot(grid[0])]
    axes += [fig.add_subplot(grid[i], sharex=axes[0]) for i in range(1, 5)]
    axes.append(fig.add_subplot(grid[5]))
    ax = axes[0]
    line(ax, t, (r - _EARTH_RADIUS) / 1e3)
    ax.set_ylabel("altitude |R_B| − R_E [km]")
    ax = axes[1]
    line(ax, t, np.linalg.norm(V, axis=1) / 1e3, label="|V_B| inertial")
    if v_rel is not None:
        line(ax, t, np.linalg.norm(v_rel, axis=1) / 1e3, label="air-relative")
    line(ax, t, np.sqrt(3.986004418e14 / r) / 1e3, ls="--", lw=0.8, label="circular √(μ/r)")
    ax.set_ylabel("speed [km/s]")
    ax.legend(fontsize=8, loc="upper left")
    ax = axes[2]
    for i, name in enumerate(("pitch ϑ", "yaw ψ", "roll γ")):
        line(ax, t, np.degrees(eul[:, i]), label=name)
    ax.set_ylabel("attitude in B [deg]")
    ax.set_title("Euler angles base → body in the launch frame B (inertial, axes frozen at lift-off): "
                 "ϑ is not the pitch above the local horizon", fontsize=8)
    ax.legend(fontsize=8)
    ax = axes[3]
    line(ax, t, f[:, 0] / _G0, label="axial f_S,x")
    line(ax, t, np.linalg.norm(f[:, 1:], axis=1) / _G0, label="lateral |f_S,yz|")
    ax.set_ylabel("specific force [g]")
    ax.legend(fontsize=8)
    ax = axes[4]
    for i, name in enumerate("xyz"):
        line(ax, t, np.degrees(w[:, i]), lw=0.8, label=f"ω_S,{name}")
    ax.set_ylabel("body rate [deg/s]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    # Launch-plane track: the angle travelled around the Earth's centre in the B x-y plane (x down-range,
    # y up the site radius) as a surface arc, against altitude; cross-range z_B beside it.
    ax = axes[5]
    arc_km = _EARTH_RADIUS * np.arctan2(R[:, 0], R[:, 1]) / 1e3
    line(ax, arc_km, (r - _EARTH_RADIUS) / 1e3, label="track in the launch plane")
    ax.set_xlabel("down-range surface arc R_E·atan2(x_B, y_B) [km]")
    ax.set_ylabel("altitude [km]")
    ax.set_title(f"launch-plane track (max cross-range |z_B| = {np.max(np.abs(R[:, 2])) / 1e3:.3g} km)", fontsize=8)
    for a in axes:
        a.grid(True, alpha=0.3)
    if title is None:
        title = "Launch-vehicle truth trajectory"
        if sol:
            title += (f" — cutoff h = {sol.get('orbit_altitude', float('nan')) / 1e3:.3f} km, "
                      f"e = {sol.get('orbit_eccentricity', float('nan')):.1e}, "
                      f"payload {sol.get('payload_mass', float('nan')):.0f} kg, "
                      f"max {sol.get('max_axial_load_g', float('nan')):.2f} g, "
                      f"max q {sol.get('max_dynamic_pressure', float('nan')) / 1e3:.1f} kPa")
    fig.suptitle(title, fontsize=10)
    # Fixed margins (tight_layout would draw the figure once more just to place them).
    fig.subplots_adjust(left=0.1, right=0.97, top=0.965, bottom=0.035, hspace=0.42)
    if path is not None:
        path = Path(path)
        save_figure(fig, check_output_file(path, "path", suffix=".png", suffixes=PLOT_SUFFIXES), dpi=PLOT_DPI)
        plt.close(fig)
    return fig



def plot_trajectory_png(traj: dict[str, Any], title: str | None = None) -> bytes:
    """:func:`plot_trajectory` as PNG bytes: the bytes ``plot_trajectory(traj, "x.png")`` writes."""
    import matplotlib.pyplot as plt

    fig = plot_trajectory(traj, title=title)
    try:
        return png_bytes(fig, dpi=PLOT_DPI)
    finally:
        plt.close(fig)


def summary(traj: dict[str, Any]) -> str:
    """A few lines with the solved parameters, the cutoff orbit and the physics figures."""
    s = traj.get("solution", {}) or {}
    if not s:
        return "(no solution summary)"
    elliptic = bool((traj.get("params", {}) or {}).get("target_apogee_altitude", 0.0))
    return "\n".join([
        f"solved: pitch at staging {s['pitch_at_staging_deg']:.4f} deg, linear-tangent rate "
        f"{s['steering_rate']:.6e} 1/s, payload {s['payload_mass']:.2f} kg ({s['iterations']} Newton iterations)",
        f"cutoff orbit: h = {s['orbit_altitude'] / 1e3:.4f} km (error {s['altitude_error']:.3g} m), "
        f"flight-path angle {s['flight_path_angle_deg']:.3g} deg, {'v - v_perigee' if elliptic else 'v - v_circ'} = {s['speed_error']:.3g} m/s, "
        f"e = {s['orbit_eccentricity']:.2e}, i = {s['orbit_inclination_deg']:.3f} deg, "
        f"perigee/apogee {s['orbit_periapsis_altitude'] / 1e3:.3f}/{s['orbit_apoapsis_altitude'] / 1e3:.3f} km",
        f"vehicle: lift-off {s['liftoff_mass'] / 1e3:.2f} t (T/W {s['liftoff_thrust_to_weight']:.3f}), "
        f"separation at {s['separation_time']:.1f} s, stage-2 ignition at {s['stage2_ignition_time']:.1f} s, "
        f"final mass {s['final_mass']:.1f} kg",
        f"loads: max axial {s['max_axial_load_g']:.3f} g at {s['max_axial_load_time']:.2f} s, max q "
        f"{s['max_dynamic_pressure'] / 1e3:.2f} kPa at {s['max_dynamic_pressure_time']:.2f} s, max body rate "
        f"{math.degrees(s['max_body_rate']):.3f} deg/s",
    ])
