"""Bring your own trajectory: exact IMU signals from a sampled pose history or from waypoints.

The interpolants and the integration are the C++ ones (``sins/truth/pose_spline.hpp``,
``truth_from_poses.hpp``, ``waypoints.hpp``; guarantees and rules in ``docs/own_trajectories.md``):
a not-a-knot quintic spline (C⁴) through the positions, a normalised quintic spline through the
sign-aligned quaternions (C⁴ on SO(3)), ω_S and the acceleration as their exact derivatives,
f_S = C_S_B·(A_B − g_B(R_B)), and the increments Δθ_S = ∫ω_S dt, Δv_S = ∫f_S dt over each IMU
sample by Gauss–Legendre quadrature on the polynomial pieces.

Stable API:

- :func:`truth_from_poses` — the truth dict (the layout of ``sins.launch_vehicle_trajectory``);
- :func:`truth_from_waypoints` — the same from timed waypoints (attitude given or derived);
- :func:`read_poses` — a pose CSV (the layouts of :data:`POSE_LAYOUTS`);
- :func:`write_imu_log` / :func:`replay_initial_state` — the truth as a replay input log;
- :func:`validation_report` — how far the spline departs from the samples, peak ω / f;
- the command ``python -m sins truth --poses FILE.csv ...`` is :mod:`sins.commands.truth`.

Geodetic input (``lat_deg``, ``lon_deg``, ``height_m`` on WGS 84, attitude as NED roll/pitch/yaw
``rpy_deg`` or as ``q_B_S``) is turned into the inertial base frame B of ``BaseFrame.at_site``:
the local frame of the FIRST sample (x along ``azimuth_deg`` from north, y up the geodetic
normal), frozen at the first time stamp (epoch = t[0]) — the same rule as ``sins.replay``; the
Earth's spin axis in B comes from it, so every gravity model works.
"""
from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import _core
from .io import atomic_write, check_output_dir, check_output_file, make_output_dir, read_table, save_figure
from .replay import INCREMENT_COLUMNS, RATE_COLUMNS
from .trajectory import truth_base_frame

__all__ = [
    "POSE_LAYOUTS",
    "truth_from_poses",
    "truth_from_waypoints",
    "read_poses",
    "write_imu_log",
    "replay_initial_state",
    "validation_report",
    "with_file_line",
]

#: Accepted CSV headers (any column order; extra columns are ignored):
#: base frame + quaternion, or geodetic + NED roll/pitch/yaw.
POSE_LAYOUTS = {
    "base": ("t", "R_B_x", "R_B_y", "R_B_z", "q_B_S_w", "q_B_S_x", "q_B_S_y", "q_B_S_z"),
    "geodetic": ("t", "lat_deg", "lon_deg", "height_m", "roll_deg", "pitch_deg", "yaw_deg"),
}
GRAVITY_MODELS = ("central", "j2", "wgs84")
_EARTH_RATE = 7.292115e-5


def _array(x: Any, name: str, cols: int | None) -> np.ndarray:
    if x is None:
        raise TypeError(f"{name}: required")
    try:
        a = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected an array of numbers") from None
    if cols is None:
        if a.ndim != 1:
            raise ValueError(f"{name}: expected shape (n,), got {a.shape}")
    elif a.ndim != 2 or a.shape[1] != cols:
        raise ValueError(f"{name}: expected shape (n, {cols}), got {a.shape}")
    return a


def _first_nonfinite(a: np.ndarray, name: str) -> None:
    bad = ~np.isfinite(a)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        raise ValueError(f"{name}: row {row}: non-finite value")


def _gravity(gravity: str, spin_axis_B: Any) -> tuple[str, np.ndarray | None]:
    if not isinstance(gravity, str) or gravity not in GRAVITY_MODELS:
        raise ValueError(f"gravity: expected one of {', '.join(GRAVITY_MODELS)}, got {gravity!r}")
    spin = None if spin_axis_B is None else _array(spin_axis_B, "spin_axis_B", None)
    if spin is not None and spin.shape != (3,):
        raise ValueError(f"spin_axis_B: expected shape (3,), got {spin.shape}")
    if gravity != "central" and spin is None:
        raise ValueError(f"gravity: {gravity!r} needs the Earth's spin axis: give geodetic input (lat_deg, lon_deg, "
                         "height_m) or spin_axis_B")
    return gravity, spin


def _rate(imu_rate: Any) -> float:
    if isinstance(imu_rate, bool) or not isinstance(imu_rate, (int, float, np.integer, np.floating)):
        raise TypeError(f"imu_rate: expected a number [Hz], got {type(imu_rate).__name__}")
    r = float(imu_rate)
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"imu_rate: must be a finite number > 0 [Hz], got {imu_rate!r}")
    return r


def _poses_in_base(t: Any, R_B: Any, q_B_S: Any, lat_deg: Any, lon_deg: Any, height_m: Any, rpy_deg: Any,
                   spin_axis_B: Any, azimuth_deg: float, need_attitude: bool = True) -> dict[str, Any]:
    """(t, R_B, q_B_S or None, spin_axis_B or None, frame info) from base-frame or geodetic input."""
    t = _array(t, "t", None)
    _first_nonfinite(t, "t")
    geodetic = any(v is not None for v in (lat_deg, lon_deg, height_m))
    if geodetic and R_B is not None:
        raise TypeError("R_B: give either R_B (base frame) or lat_deg/lon_deg/height_m (geodetic), not both")
    if q_B_S is not None and rpy_deg is not None:
        raise TypeError("rpy_deg: give either q_B_S or rpy_deg, not both")
    frame_info: dict[str, Any] = {"input": "geodetic" if geodetic else "base"}
    if geodetic:
        lat, lon, h = (_array(v, n, None) for v, n in ((lat_deg, "lat_deg"), (lon_deg, "lon_deg"), (height_m, "height_m")))
        for a, n in ((lat, "lat_deg"), (lon, "lon_deg"), (h, "height_m")):
            if a.shape != t.shape:
                raise ValueError(f"{n}: expected shape {t.shape} (as t), got {a.shape}")
            _first_nonfinite(a, n)
        bad = np.flatnonzero(np.abs(lat) > 90.0)
        if bad.size:
            raise ValueError(f"lat_deg: row {int(bad[0])}: {lat[bad[0]]!r} is outside [-90, 90]")
        if not (isinstance(azimuth_deg, (int, float)) and math.isfinite(azimuth_deg)):
            raise ValueError(f"azimuth_deg: must be a finite number, got {azimuth_deg!r}")
        frame = _core.BaseFrame.at_site(math.radians(lat[0]), math.radians(lon[0]), math.radians(azimuth_deg),
                                        float(t[0]))
        if rpy_deg is not None:
            rpy = _array(rpy_deg, "rpy_deg", 3)
            if rpy.shape[0] != t.shape[0]:
                raise ValueError(f"rpy_deg: expected shape ({t.shape[0]}, 3), got {rpy.shape}")
            _first_nonfinite(rpy, "rpy_deg")
        else:
            rpy = np.zeros((t.size, 3))
        st = frame.base_from_earth(np.radians(lat), np.radians(lon), h, np.zeros((t.size, 3)), np.radians(rpy), t)
        R = st["R_B"]
        q = st["q_B_S"] if rpy_deg is not None else None
        spin = frame.spin_axis_B()
        frame_info.update(site_lat_deg=float(lat[0]), site_lon_deg=float(lon[0]), azimuth_deg=float(azimuth_deg),
                          epoch=float(frame.epoch), C_B_E0=np.asarray(frame.C_B_E0).tolist())
    else:
        if rpy_deg is not None:
            raise TypeError("rpy_deg: roll/pitch/yaw are relative to NED and need the geodetic position "
                            "(lat_deg, lon_deg, height_m); with R_B give q_B_S")
        R = _array(R_B, "R_B", 3)
        q = None
        spin = None if spin_axis_B is None else _array(spin_axis_B, "spin_axis_B", None)
    if q_B_S is not None:
        q = _array(q_B_S, "q_B_S", 4)
    for a, n in ((R, "R_B"), (q, "q_B_S")):
        if a is not None and a.shape[0] != t.shape[0]:
            raise ValueError(f"{n}: expected {t.shape[0]} rows (as t), got {a.shape[0]}")
    if need_attitude and q is None:
        raise TypeError("q_B_S: the attitude is required (q_B_S, or rpy_deg with geodetic input)")
    return {"t": t, "R_B": R, "q_B_S": q, "spin_axis_B": spin, "frame": frame_info}


def _finish(d: dict[str, Any], p: dict[str, Any], source: str, imu_rate: float, gravity: str,
            fit_figures: dict[str, Any]) -> dict[str, Any]:
    d["params"] = {"source": source, "imu_rate": imu_rate, "gravity_model": gravity, "n_poses": int(p["t"].size),
                   "pose_t0": float(p["t"][0]), "pose_t_end": float(p["t"][-1]), **p["frame"]}
    d["solution"] = fit_figures
    d["gravity_model"] = gravity
    return d


def truth_from_poses(t: Any, R_B: Any = None, q_B_S: Any = None, *, lat_deg: Any = None, lon_deg: Any = None,
                     height_m: Any = None, rpy_deg: Any = None, imu_rate: float, gravity: str = "central",
                     spin_axis_B: Any = None, azimuth_deg: float = 0.0) -> dict[str, Any]:
    """Truth trajectory (exact IMU output) of a sampled pose history.

    Parameters
    ----------
    t : (n,) [s] strictly increasing, n ≥ 6 (quintic spline); any spacing.
    R_B : (n, 3) [m] positions in the Earth-centred inertial base frame; or give
        ``lat_deg``, ``lon_deg`` [deg], ``height_m`` [m] (n,) on WGS 84 (base frame: module docstring).
    q_B_S : (n, 4) (w, x, y, z), body to base, unit within 1e-5 (signs free: the double cover is
        handled); or ``rpy_deg`` (n, 3) NED roll, pitch, yaw [deg] with geodetic input.
    imu_rate : IMU rate [Hz]; any value (no multiple of the pose rate needed); the samples are
        t[0] + k/imu_rate up to the last pose time.
    gravity : ``"central"``, ``"j2"`` or ``"wgs84"``; the last two need the spin axis (geodetic input
        gives it; with R_B pass ``spin_axis_B`` (3,)).
    azimuth_deg : x axis of the base frame from north (geodetic input).

    Returns
    -------
    dict with the keys of ``sins.launch_vehicle_trajectory``: t, dt, R_B, V_B, q_B_S, omega_S, f_S,
    euler, dtheta_S, dv_S, gravity_model, spin_axis_B, solution (fit figures), params (input
    description, base frame).

    Raises
    ------
    ValueError / TypeError naming the field and the row (0-based): unsorted or duplicate times,
    NaN, non-unit quaternions, neighbours more than 90° apart (too sparse), fewer than 6 samples,
    a position within 1000 km of the Earth's centre (R_B is Earth-centred), a bad rate or gravity.
    """
    rate = _rate(imu_rate)
    p = _poses_in_base(t, R_B, q_B_S, lat_deg, lon_deg, height_m, rpy_deg, spin_axis_B, azimuth_deg)
    gravity, spin = _gravity(gravity, p["spin_axis_B"])
    spline = _core.PoseSpline.fit(p["t"], p["R_B"], p["q_B_S"])
    d = _core.truth_from_spline(spline, rate, gravity, spin)
    return _finish(d, p, "poses", rate, gravity, _fit_figures(spline, p))


def truth_from_waypoints(t: Any, R_B: Any = None, q_B_S: Any = None, *, lat_deg: Any = None, lon_deg: Any = None,
                         height_m: Any = None, rpy_deg: Any = None, imu_rate: float, gravity: str = "central",
                         spin_axis_B: Any = None, azimuth_deg: float = 0.0, attitude_rate: float = 100.0,
                         min_speed: float = 1.0) -> dict[str, Any]:
    """Truth trajectory through timed waypoints (``docs/own_trajectories.md`` §4).

    Same inputs as :func:`truth_from_poses`, but n ≥ 2 waypoints (path: the spline of degree
    min(5, n − 1) through them) and the attitude optional: without ``q_B_S``/``rpy_deg`` it is
    derived at ``attitude_rate`` [Hz] — body x along the Earth-relative velocity, the specific
    force in the body x-z plane (coordinated turn; forward-right-down axes). The Earth rate comes
    from the spin axis (geodetic input or ``spin_axis_B``); without one the inertial velocity is used.
    ``min_speed`` [m/s]: least speed for the derived attitude (a standstill is refused, naming the
    segment's first waypoint).
    """
    rate = _rate(imu_rate)
    p = _poses_in_base(t, R_B, q_B_S, lat_deg, lon_deg, height_m, rpy_deg, spin_axis_B, azimuth_deg,
                       need_attitude=False)
    gravity, spin = _gravity(gravity, p["spin_axis_B"])
    for v, n in ((attitude_rate, "attitude_rate"), (min_speed, "min_speed")):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise ValueError(f"{n}: must be a finite number > 0, got {v!r}")
    earth_rate = None if spin is None else _EARTH_RATE * np.asarray(spin) / np.linalg.norm(spin)
    spline = _core.waypoint_spline(p["t"], p["R_B"], p["q_B_S"], gravity, spin, earth_rate, float(attitude_rate),
                                   float(min_speed))
    d = _core.truth_from_spline(spline, rate, gravity, spin)
    figures = {"attitude": "given" if p["q_B_S"] is not None else "velocity-aligned, coordinated turn",
               "max_waypoint_deviation_m": float(np.max(np.linalg.norm(spline.evaluate(p["t"])["R_B"] - p["R_B"], axis=1)))}
    return _finish(d, p, "waypoints", rate, gravity, figures)


def _rotation_angles(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """Angles [rad] of the rotations between rows of two (n, 4) quaternion arrays (either sign):
    2·atan2(|vec(ā∘b)|, |w(ā∘b)|), accurate down to round-off (an arccos of the dot product is not)."""
    a = q_a / np.linalg.norm(q_a, axis=1, keepdims=True)
    b = q_b / np.linalg.norm(q_b, axis=1, keepdims=True)
    w = np.sum(a * b, axis=1)
    v = a[:, :1] * b[:, 1:] - b[:, :1] * a[:, 1:] - np.cross(a[:, 1:], b[:, 1:])
    return 2.0 * np.arctan2(np.linalg.norm(v, axis=1), np.abs(w))


def _fit_figures(spline: Any, p: dict[str, Any]) -> dict[str, Any]:
    """How closely the spline reproduces the samples (round-off), and the largest rotation between
    neighbouring samples (the fit refuses more than 90°)."""
    at = spline.evaluate(p["t"])
    q = np.asarray(p["q_B_S"])
    step = _rotation_angles(q[1:], q[:-1])
    return {
        "sample_residual_R_m": float(np.max(np.linalg.norm(at["R_B"] - p["R_B"], axis=1))),
        "sample_residual_attitude_rad": float(np.max(_rotation_angles(at["q_B_S"], q))),
        "max_step_rotation_deg": float(np.degrees(step.max())) if step.size else 0.0,
    }


# ---- files ----------------------------------------------------------------------------------------
def read_poses(path: str | os.PathLike) -> dict[str, Any]:
    """Read a pose CSV (comma-separated, one header row, ``#`` comments); the header must contain
    one of :data:`POSE_LAYOUTS`. Returns the keyword arguments of :func:`truth_from_poses`
    (``t`` and ``R_B``/``q_B_S`` or ``lat_deg``/``lon_deg``/``height_m``/``rpy_deg``) plus
    ``_lines`` (the file line of each row, for messages). ValueError naming ``FILE:LINE``."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"poses: no such file {str(path)!r}")
    found: list[str] = []

    def columns(header: list[str], line: int) -> list[tuple[str, int]]:
        for name, cols in POSE_LAYOUTS.items():
            if all(c in header for c in cols):
                found.append(name)
                return [(c, header.index(c)) for c in cols]
        raise ValueError(f"{path}:{line}: header [{', '.join(header)}] has neither layout: "
                         + "; ".join(f"{n}: {','.join(c)}" for n, c in POSE_LAYOUTS.items()))

    a, line_no = read_table(path, columns)
    layout = found[0]
    out: dict[str, Any] = {"t": a[:, 0], "_lines": line_no, "_path": str(path), "_layout": layout}
    if layout == "base":
        out["R_B"], out["q_B_S"] = a[:, 1:4].copy(), a[:, 4:8].copy()
    else:
        out["lat_deg"], out["lon_deg"], out["height_m"] = a[:, 1].copy(), a[:, 2].copy(), a[:, 3].copy()
        out["rpy_deg"] = a[:, 4:7].copy()
    return out


def with_file_line(exc: Exception, poses: Mapping[str, Any]) -> ValueError:
    """A 'field: row i: reason' message rewritten as 'FILE:LINE (row i): field: reason'."""
    msg = str(exc)
    m = re.match(r"^([A-Za-z_]+): row (\d+): (.*)$", msg)
    if not m or "_lines" not in poses:
        return ValueError(f"{poses.get('_path', 'poses')}: {msg}")
    row = int(m.group(2))
    lines = poses["_lines"]
    if row >= len(lines):
        return ValueError(f"{poses['_path']}: {msg}")
    return ValueError(f"{poses['_path']}:{int(lines[row])} (row {row}): {m.group(1)}: {m.group(3)}")


def write_imu_log(path: str | os.PathLike, truth: Mapping[str, Any], input: str = "increments") -> Path:
    """Write a truth's IMU output as a replay input log (``sins.replay`` / ``python -m sins replay``):
    CSV with the header ``t,dtheta_x,...,dv_z`` (increments: row k holds the integrals over
    (t[k-1], t[k]], row 0 zeros) or ``t,gyro_x,...,accel_z`` (rates: ω_S, f_S at t[k]), 17
    significant digits, written atomically. The IMU axes are the body axes S."""
    if input not in ("increments", "rates"):
        raise ValueError(f"input: expected 'increments' or 'rates', got {input!r}")
    t = np.asarray(truth["t"], dtype=np.float64)
    if input == "increments":
        a = np.vstack([np.zeros((1, 3)), np.asarray(truth["dtheta_S"])])
        b = np.vstack([np.zeros((1, 3)), np.asarray(truth["dv_S"])])
    else:
        a, b = np.asarray(truth["omega_S"]), np.asarray(truth["f_S"])
    cols = INCREMENT_COLUMNS if input == "increments" else RATE_COLUMNS
    log = {"t": t}
    for i in range(3):
        log[cols[1 + i]] = a[:, i]
        log[cols[4 + i]] = b[:, i]
    out = check_output_file(path, "path")
    with atomic_write(out, "w") as fh:
        data = np.column_stack([log[c] for c in cols])
        np.savetxt(fh, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
    return out


def replay_initial_state(truth: Mapping[str, Any], k: int = 0) -> dict[str, Any]:
    """The truth's state at sample k (negative: from the end) in Earth terms — the keyword arguments ``lat_deg``,
    ``lon_deg``, ``height_m``, ``v_ned``, ``rpy_deg`` of ``sins.replay`` — through the truth's base
    frame (geodetic input: ``params['C_B_E0']``, ``params['epoch']``)."""
    par = truth.get("params", {}) or {}
    if "site_lat_deg" not in par:
        raise ValueError("truth: has no Earth-referenced base frame (params site_lat_deg/site_lon_deg/azimuth_deg/"
                         "epoch: geodetic input only)")
    frame = truth_base_frame(truth)
    n = int(np.asarray(truth["t"]).size)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not -n <= k < n:
        raise ValueError(f"k: must be a sample index in [-{n}, {n}), got {k!r}")
    k = int(k) % n
    sl = slice(k, k + 1)
    e = frame.earth_from_base(np.asarray(truth["R_B"])[sl], np.asarray(truth["V_B"])[sl],
                              np.asarray(truth["q_B_S"])[sl], np.asarray(truth["t"], dtype=np.float64)[sl])
    return {"lat_deg": math.degrees(e["lat"][0]), "lon_deg": math.degrees(e["lon"][0]), "height_m": float(e["height"][0]),
            "v_ned": tuple(float(x) for x in e["v_ned"][0]), "rpy_deg": tuple(float(x) for x in np.degrees(e["rpy"][0]))}


# ---- validation report (issue 14 item 4) ----------------------------------------------------------
def validation_report(poses: Mapping[str, Any], truth: Mapping[str, Any], out_dir: str | os.PathLike,
                      ) -> dict[str, Any]:
    """Figure and numbers of how the spline relates to the samples, written to ``out_dir``
    (``validation.png``, ``validation.md``, ``validation.json``).

    Numbers: the residual at the samples (round-off), the leave-every-other-sample-out check (the
    spline fitted to the even rows, evaluated at the odd ones: an estimate of the error of a fit
    at half the rate; the full fit's is ≈ 2⁻⁶ of it for smooth motion, docs/own_trajectories.md
    §5), the largest rotation between neighbours (refused above 90°), and the peak |ω_S|, |f_S| the
    spline implies, against the samples' own finite-difference rate.
    """
    out = check_output_dir(out_dir, "out_dir")
    p = _poses_in_base(poses["t"], poses.get("R_B"), poses.get("q_B_S"), poses.get("lat_deg"), poses.get("lon_deg"),
                       poses.get("height_m"), poses.get("rpy_deg"), poses.get("spin_axis_B"),
                       poses.get("azimuth_deg", 0.0))
    t, R, q = p["t"], p["R_B"], p["q_B_S"]
    spline = _core.PoseSpline.fit(t, R, q)
    fig_numbers = _fit_figures(spline, p)
    cv = {"R_m": None, "attitude_rad": None}
    cv_t = cv_R = cv_a = None
    if t.size >= 12:
        even = slice(0, None, 2)
        half = _core.PoseSpline.fit(t[even], R[even], q[even])
        odd = np.arange(1, t.size, 2)
        odd = odd[t[odd] <= t[even][-1]]
        at = half.evaluate(t[odd])
        cv_t = t[odd]
        cv_R = np.linalg.norm(at["R_B"] - R[odd], axis=1)
        cv_a = _rotation_angles(at["q_B_S"], q[odd])
        cv = {"R_m": float(cv_R.max()), "attitude_rad": float(cv_a.max())}
    w = np.linalg.norm(np.asarray(truth["omega_S"]), axis=1)
    f = np.linalg.norm(np.asarray(truth["f_S"]), axis=1)
    tt = np.asarray(truth["t"])
    step = _rotation_angles(q[1:], q[:-1])
    fd_rate = step / np.diff(t)
    numbers = {
        **fig_numbers,
        "half_rate_fit_departure_R_m": cv["R_m"],
        "half_rate_fit_departure_attitude_rad": cv["attitude_rad"],
        "peak_omega_rad_s": float(w.max()),
        "peak_omega_time_s": float(tt[int(w.argmax())]),
        "peak_f_m_s2": float(f.max()),
        "peak_f_time_s": float(tt[int(f.argmax())]),
        "peak_sample_rate_rad_s": float(fd_rate.max()) if fd_rate.size else 0.0,
        "n_samples": int(t.size),
        "imu_samples": int(tt.size),
    }
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    ax = axes[0]
    if cv_t is not None:
        ax.semilogy(cv_t, np.maximum(cv_R, 1e-16), ".", ms=3, label="position |ΔR| [m]")
        ax.semilogy(cv_t, np.maximum(np.degrees(cv_a), 1e-16), ".", ms=3, label="attitude [deg]")
        ax.axhline(8 * np.finfo(float).eps * float(np.max(np.linalg.norm(R, axis=1))), color="C0", lw=0.8, ls="--",
                   label="round-off of |R_B| (8 ulp)")
        ax.legend(fontsize=8)
    ax.set_ylabel("half-rate fit − sample")
    ax.set_title("Spline fitted to every other sample, evaluated at the omitted ones "
                 "(the full fit errs ≈ 2⁻⁶ of this for smooth motion)", fontsize=9)
    ax = axes[1]
    step_every = max(1, tt.size // 5000)
    ax.semilogy(tt[::step_every], np.maximum(np.degrees(w[::step_every]), 1e-12), lw=0.8, label="|ω_S| of the spline")
    ax.semilogy(0.5 * (t[1:] + t[:-1]), np.maximum(np.degrees(fd_rate), 1e-12), ".", ms=2,
                label="rotation between samples / Δt")
    ax.axhline(np.degrees(0.5 * math.pi / np.min(np.diff(t))), color="r", lw=0.8, ls="--",
               label="90° per sample (refused above)")
    ax.set_ylabel("angular rate [deg/s] (log)")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(tt[::step_every], f[::step_every], lw=0.8, label="|f_S| of the spline")
    ax.axvline(numbers["peak_f_time_s"], color="k", lw=0.5, ls=":")
    ax.set_ylabel("specific force [m/s²]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Pose-spline validation: {t.size} samples, peak |ω| {math.degrees(numbers['peak_omega_rad_s']):.3g}"
                 f" deg/s, peak |f| {numbers['peak_f_m_s2']:.3g} m/s²", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.97))
    out = make_output_dir(out, "out_dir")
    save_figure(fig, out / "validation.png", dpi=110)
    plt.close(fig)
    md = ["# Pose-spline validation", "", "| quantity | value |", "|---|---|"]
    md += [f"| {k} | {v:.6g} |" if isinstance(v, float) else f"| {k} | {v} |" for k, v in numbers.items()]
    with atomic_write(out / "validation.md", "w") as fh:
        fh.write("\n".join(md) + "\n")
    with atomic_write(out / "validation.json", "w") as fh:
        json.dump(numbers, fh, indent=1)
    return numbers
