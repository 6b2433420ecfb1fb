"""GNSS-aided navigation of a recorded IMU log: :func:`aided_replay` runs the error-state filter
(``flight/error_state_filter.hpp``) over the log and a GNSS solution file, and :func:`rts_smooth`
the fixed-interval Rauch–Tung–Striebel smoother over the filter's stored history (the command is
``python -m sins replay --gnss``, :mod:`sins.commands.replay`; docs/aided_replay.md).

The per-sample loop, the fixes (applied at the first update instant that reaches their time of
validity: the latency is applied by the filter, never by shifting data), the outage windows (the
fixes inside them held out: compared, not applied) and the history the smoother needs run in C++
(``analysis/aided_replay.hpp``, GIL released). This module validates everything first — the log
(:func:`sins.replay.read_imu_log`), the GNSS file (:func:`sins.gnss.read_gnss_solution`, then
:func:`sins.gnss.check_within` the log's span), the tuning and the outages — so a bad input raises
one ``ValueError``/``TypeError`` naming the line and field or the argument, before any work. A
filter that stops (P no longer positive definite, or ``max_rejections`` fixes in a row refused by
the χ² gate: a diverging filter) raises a ValueError naming the fix's file line; nothing is
returned half-done and no NaN is ever output.

Smoother (error-state form with feedback; signs of the filter: δx = x̂ − x, corrections
subtracted, Ĉ = (I − [φ×])·C). After each update the filter's error mean is zero, so with P⁺_k,
Φ_k (δx⁺_k → δx⁻_{k+1}), P⁻_{k+1} and the correction δx̂_{k+1} fed back at k+1 (δx⁻_{k+1} =
δx⁺_{k+1} + δx̂_{k+1}, the reset Jacobian's second-order term neglected), the RTS recursion is

    C_k = P⁺_k Φ_kᵀ (P⁻_{k+1})⁻¹
    δx^s_k = C_k (δx^s_{k+1} + δx̂_{k+1}),         δx^s_N = 0
    P^s_k = P⁺_k + C_k (P^s_{k+1} − P⁻_{k+1}) C_kᵀ,  P^s_N = P⁺_N

and the smoothed state is the filtered one corrected: R − δR^s, V − δV^s, q ← exp(φ^s)∘q
(C = (I + [φ×])·Ĉ to first order), b − δb^s. (P⁻)⁻¹ is taken on the correlation form (a state of
zero σ, e.g. a bias the IMU model leaves out, drops out), so the 14 decades between a position and
a bias variance set no tolerance. Storage: three n×n matrices per output row; the output grid is
``output_rate`` (default 10 Hz when smoothing) and a run above ``max_smoother_bytes`` is refused.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import _core
from .gnss import GnssSolution, check_within, read_gnss_solution
from .io import save_figure
from .replay import GRAVITY_MODELS, check_initial_position, finite_number, read_imu_log, vector3
from .sensors import imu_params

__all__ = ["FIX_OUTCOMES", "DEFAULT_MAX_SMOOTHER_BYTES", "aided_replay", "rts_smooth", "imu_model_params",
           "plot_aided", "innovation_rows", "solution_rows"]

#: analysis/aided_replay.hpp FixOutcome, by code.
FIX_OUTCOMES = ("not_reached", "applied", "rejected", "held_out", "out_of_sequence")
#: The smoother's history is refused above this size [bytes] (3 n×n + n doubles per output row).
DEFAULT_MAX_SMOOTHER_BYTES = 512 * 2**20
_EARTH_RATE = float(_core.constants["earth_rate"])  # [rad/s]
#: ErrorStateFilterConfig::chi2_gate: the χ²_d quantile 1 − 1e-4, d = 1..6 (for the figure).
_CHI2_GATE = tuple(float(g) for g in _core.error_state_chi2_gate)


def _sigma3(v: Any, name: str, positive: bool = False) -> np.ndarray:
    """A σ given as one number (all axes) or three."""
    a = np.asarray(v, dtype=float).reshape(-1) if not isinstance(v, (str, bytes)) else None
    if a is None or a.size not in (1, 3):
        raise ValueError(f"{name}: expected one number or three (per axis), got {v!r}")
    a = np.full(3, a[0]) if a.size == 1 else a
    if not np.all(np.isfinite(a)) or np.any(a < 0) or (positive and np.any(a <= 0)):
        raise ValueError(f"{name}: must be finite and {'> 0' if positive else '>= 0'}, got {v!r}")
    return a


def imu_model_params(imu_model: Any) -> Any:
    """The filter's IMU model as ``_core.ImuErrorParams`` (SI): an ``ImuErrorParams``, or a
    sensor set as a study file resolves one (``{"gyro": {field: SI value}, "accel": {...}}``,
    e.g. ``sins.study.resolve(...)["sensors"][name]``, the fields of ``SensorErrorParams``)."""
    if isinstance(imu_model, _core.ImuErrorParams):
        return imu_model
    if isinstance(imu_model, Mapping):
        unknown = [k for k in imu_model if k not in ("gyro", "accel", "sample_period")]
        if unknown:
            raise ValueError(f"imu_model: unknown key {unknown[0]!r} (expected gyro, accel[, sample_period])")
        if "gyro" not in imu_model or "accel" not in imu_model:
            raise ValueError("imu_model: a sensor set needs both 'gyro' and 'accel'")
        p = imu_params(dict(imu_model["gyro"]), dict(imu_model["accel"]))
        for kind in ("gyro", "accel"):
            try:
                getattr(p, kind).validate()
            except ValueError as exc:
                raise ValueError(f"imu_model.{kind}: {exc}") from None
        return p
    raise TypeError(f"imu_model: expected an ImuErrorParams or a sensor-set mapping, got {type(imu_model).__name__}")


def _outages(outages: Any) -> np.ndarray:
    if outages is None:
        return np.zeros((0, 2))
    out = []
    for i, w in enumerate(outages):
        try:
            s, e = (float(x) for x in w)
        except (TypeError, ValueError):
            raise ValueError(f"outages[{i}]: expected (START, END) [s], got {w!r}") from None
        if not (math.isfinite(s) and math.isfinite(e) and s < e):
            raise ValueError(f"outages[{i}]: expected finite START < END [s], got {w!r}")
        out.append((s, e))
    return np.array(out, dtype=float).reshape(-1, 2)


def _mount_quat(mount_rpy_deg: Any) -> np.ndarray | None:
    if mount_rpy_deg is None:
        return None
    m = np.radians(vector3(mount_rpy_deg, "mount"))
    return _core.quat_from_rpy(m.reshape(1, 3))[0]


def aided_replay(imu: Any, gnss: GnssSolution | str | os.PathLike, lat_deg: float, lon_deg: float, height_m: float,
                 v_ned: Any = (0.0, 0.0, 0.0), rpy_deg: Any = (0.0, 0.0, 0.0), *, imu_model: Any,
                 sigma_attitude_deg: Any = 1.0, sigma_velocity: Any = 0.5, sigma_position: Any = 10.0,
                 lever_arm: Any = (0.0, 0.0, 0.0), sigma_lever_arm: Any = 0.0, gnss_sigma: Any = None,
                 use_velocity: bool = True, outages: Sequence[Sequence[float]] | None = None, smooth: bool = False,
                 output_rate: float | None = None, max_rejections: int = 10, input: str = "increments",
                 gravity: str = "wgs84", coning_samples: int = 1, mount_rpy_deg: Any = None,
                 columns: Mapping[str, str] | str | None = None, max_gap: float | None = None,
                 time_offset_s: float = 0.0, max_smoother_bytes: int = DEFAULT_MAX_SMOOTHER_BYTES,
                 scale_factors: bool = False, misalignment: bool = False) -> dict[str, Any]:
    """Navigate a recorded IMU log with the GNSS-aided filter (module docstring).

    Parameters
    ----------
    imu : log path or mapping of arrays (:func:`sins.replay.read_imu_log`).
    gnss : a :class:`sins.gnss.GnssSolution` or a solution file (CSV / RTKLIB .pos) on the log's
        clock (``time_offset_s`` added when reading a file).
    lat_deg, lon_deg, height_m, v_ned, rpy_deg : initial state at the log's first time stamp.
    imu_model : the filter's tuning, :func:`imu_model_params` (datasheet values through a study
        sensor set, SI here): white noise, bias, bias instability, rate random walk.
    sigma_attitude_deg [deg], sigma_velocity [m/s], sigma_position [m] : initial 1σ (one number
        or three, axes of the base frame B = the local level frame at the start).
    lever_arm : antenna from the IMU in body axes [m]; sigma_lever_arm > 0 estimates it (18 states).
    gnss_sigma : 1σ per N, E, D [m] (one number or three) for a file without σ columns; ignored
        (refused) when the file has them.
    use_velocity : apply the file's velocities too when it has them (with their σ).
    outages : (start, end) windows [s] on the log's clock: fixes inside are held out.
    smooth : also return the RTS-smoothed solution (``result["smoothed"]``).
    output_rate : output rows per second (default: every update instant; 10 Hz when smoothing);
        rows at the fix instants are always added.
    max_rejections : stop after this many fixes in a row refused by the χ² gate.
    input, gravity, coning_samples, mount_rpy_deg, columns, max_gap : as :func:`sins.replay.replay`.
    max_smoother_bytes : refuse a smoother history larger than this.
    scale_factors : also estimate the gyro and accelerometer scale factors (the 21-state layout,
        ``ErrorState21``; their prior σ is ``imu_model``'s ``scale_factor_sigma``); not with an
        estimated lever arm (no 24-state build).
    misalignment : also estimate the six off-diagonals of each triad's misalignment M, with the
        scale factors (the 33-state layout, ``ErrorState33``: the compensation by the whole matrix
        (I + diag(k̂) + M̂)⁻¹; prior σ ``imu_model``'s ``misalignment_sigma``); not with an estimated
        lever arm.

    Returns
    -------
    dict: t (n,) [s], lat_deg, lon_deg, height_m, v_ned, rpy_deg, R_B, V_B, q_B_S, sample_index,
    updated; sigma_r_ned, sigma_R_B, sigma_V_B (n, 3) [m, m/s], sigma_attitude_deg (n, 3);
    gyro_bias_S [rad/s], accel_bias_S [m/s²] and their σ, lever_arm_S and its σ, gyro_scale_S,
    accel_scale_S [-] and their σ (zero without ``scale_factors``), gyro_misalignment_S,
    accel_misalignment_S (n, 6) [rad] (M̂'s off-diagonals (0,1), (0,2), (1,0), (1,2), (2,0), (2,1)) and
    their σ (zero without ``misalignment``), P_last (n_states, n_states) the
    covariance at the last row (error_state_layout.hpp order); ``fixes``: dict
    t, line, outcome (str), t_applied, dim, y (m, 6) (ẑ − z in B), sigma (m, 6), nis; counts;
    ``smoothed`` (if smooth): the same navigation keys plus σ; C_B_E0, n_states.
    """
    if isinstance(smooth, (bool, np.bool_)) is False:
        raise TypeError(f"smooth: expected a bool, got {type(smooth).__name__}")
    if isinstance(scale_factors, (bool, np.bool_)) is False:
        raise TypeError(f"scale_factors: expected a bool, got {type(scale_factors).__name__}")
    if isinstance(misalignment, (bool, np.bool_)) is False:
        raise TypeError(f"misalignment: expected a bool, got {type(misalignment).__name__}")
    lat, lon, h = check_initial_position(lat_deg, lon_deg, height_m)
    v0 = vector3(v_ned, "v_ned")
    rpy = np.radians(vector3(rpy_deg, "rpy"))
    if gravity not in GRAVITY_MODELS:
        raise ValueError(f"gravity: expected one of {', '.join(GRAVITY_MODELS)}, got {gravity!r}")
    if isinstance(coning_samples, bool) or not isinstance(coning_samples, (int, np.integer)) \
            or not 1 <= coning_samples <= 4:
        raise ValueError(f"coning_samples: must be 1, 2, 3 or 4, got {coning_samples!r}")
    if isinstance(max_rejections, bool) or not isinstance(max_rejections, (int, np.integer)) or max_rejections < 1:
        raise ValueError(f"max_rejections: must be an integer >= 1, got {max_rejections!r}")
    if input not in ("increments", "rates"):
        raise ValueError(f"input: expected 'increments' or 'rates', got {input!r}")
    params = imu_model_params(imu_model)
    s_att = np.radians(_sigma3(sigma_attitude_deg, "sigma_attitude_deg"))
    s_v = _sigma3(sigma_velocity, "sigma_velocity")
    s_r = _sigma3(sigma_position, "sigma_position")
    lever = vector3(lever_arm, "lever_arm")
    s_lever = _sigma3(sigma_lever_arm, "sigma_lever_arm")
    estimate_lever = bool(np.any(s_lever > 0))
    if estimate_lever and scale_factors:
        raise ValueError("scale_factors: not available with an estimated lever arm (sigma_lever_arm > 0): "
                         "there is no 24-state build")
    if estimate_lever and misalignment:
        raise ValueError("misalignment: not available with an estimated lever arm (sigma_lever_arm > 0): "
                         "there is no 36-state build")
    outs = _outages(outages)
    mount = _mount_quat(mount_rpy_deg)
    log = read_imu_log(imu, input, columns, max_gap)
    t = log["t"]
    sol = gnss if isinstance(gnss, GnssSolution) else read_gnss_solution(gnss, time_offset_s=time_offset_s)
    check_within(sol, float(t[0]), float(t[-1]))
    if sol.sigma_r_ned is None:
        if gnss_sigma is None:
            raise ValueError(f"gnss_sigma: {sol.path} has no sigma columns (sigma_n_m, sigma_e_m, sigma_d_m): "
                             "give the fixes' 1-sigma N,E,D [m]")
        sig_r = np.tile(_sigma3(gnss_sigma, "gnss_sigma", positive=True), (len(sol), 1))
    else:
        if gnss_sigma is not None:
            raise ValueError(f"gnss_sigma: {sol.path} has its own sigma columns; leave gnss_sigma unset")
        sig_r = sol.sigma_r_ned
    vel = bool(use_velocity) and sol.v_E is not None and sol.sigma_v_ned is not None
    N = int(coning_samples) if input == "increments" else 1
    update_period = float(np.median(np.diff(t))) * N
    if output_rate is None:
        output_rate = 10.0 if smooth else 1.0 / update_period
    output_rate = finite_number(output_rate, "output_rate")
    if not output_rate > 0:
        raise ValueError(f"output_rate: must be > 0 [Hz], got {output_rate!r}")
    stride = max(1, int(round(1.0 / (output_rate * update_period))))
    n_states = 18 if estimate_lever else (33 if misalignment else (21 if scale_factors else 15))
    if smooth:
        instants = 1 + (len(t) - 1) // N
        rows = -(-instants // stride) + len(sol)
        need = rows * (3 * n_states * n_states + n_states) * 8
        if need > max_smoother_bytes:
            raise ValueError(f"output_rate: the smoother's history would take {need / 2**20:.0f} MiB "
                             f"({rows} rows x {n_states} states) > max_smoother_bytes = "
                             f"{max_smoother_bytes / 2**20:.0f} MiB: lower output_rate")
    out = _core._aided_replay(
        t, log["a"], log["b"], input == "increments", math.radians(lat), math.radians(lon), h, v0, rpy, mount,
        gravity, N, log["max_gap"] * (1 + 1e-9), params, s_r, s_v, s_att, lever, s_lever, estimate_lever,
        np.ascontiguousarray(sol.t), np.ascontiguousarray(sol.r_E), np.ascontiguousarray(sig_r),
        np.ascontiguousarray(sol.v_E) if vel else None, np.ascontiguousarray(sol.sigma_v_ned) if vel else None,
        outs, stride, int(max_rejections), bool(smooth), 1.0, bool(scale_factors), bool(misalignment))
    if not out["ok"]:
        k = int(out["failed_fix"])
        if k >= 0:
            where = f"{sol.path}:{int(sol.line[k])}: fix at t = {float(sol.t[k])!r} s"
            if out["status_code"] == _core.Status.measurement_rejected:
                raise ValueError(f"{where}: {max_rejections} fixes in a row rejected by the chi-square gate "
                                 f"(last NIS {float(out['fix_nis'][k]):.4g}): the filter diverges; check imu_model, "
                                 "the initial sigmas, lever_arm and the GNSS time offset")
            if out["status_code"] == _core.Status.not_positive_definite:
                raise ValueError(f"{where}: the filter stopped: its covariance is no longer positive definite "
                                 f"({out['status']}); check imu_model and the initial sigmas")
            raise ValueError(f"{where}: the filter stopped ({out['status']})")
        k = int(out["failed_at"])
        raise ValueError(f"imu: sample {k} (t = {float(t[k])!r} s): the aided replay stopped ({out['status']})")
    res = _navigation(out)
    res.update(sigma_r_ned=out["sigma_r_ned"], sigma_R_B=out["sigma_R_B"], sigma_V_B=out["sigma_V_B"],
               sigma_attitude_deg=np.degrees(out["sigma_attitude_B"]), gyro_bias_S=out["gyro_bias_S"],
               accel_bias_S=out["accel_bias_S"], sigma_gyro_bias_S=out["sigma_gyro_bias_S"],
               sigma_accel_bias_S=out["sigma_accel_bias_S"], lever_arm_S=out["lever_arm_S"],
               sigma_lever_arm_S=out["sigma_lever_arm_S"], gyro_scale_S=out["gyro_scale_S"],
               accel_scale_S=out["accel_scale_S"], sigma_gyro_scale_S=out["sigma_gyro_scale_S"],
               sigma_accel_scale_S=out["sigma_accel_scale_S"], gyro_misalignment_S=out["gyro_misalignment_S"],
               accel_misalignment_S=out["accel_misalignment_S"],
               sigma_gyro_misalignment_S=out["sigma_gyro_misalignment_S"],
               sigma_accel_misalignment_S=out["sigma_accel_misalignment_S"], P_last=out["P_last"],
               sample_index=out["sample_index"],
               updated=out["updated"].astype(bool), C_B_E0=out["C_B_E0"], n_states=int(out["n_states"]),
               unused_samples=int(out["unused_samples"]), outages=outs, gnss_path=sol.path)
    oc = out["fix_outcome"]
    res["fixes"] = {"t": np.asarray(sol.t), "line": np.asarray(sol.line), "outcome": np.array(FIX_OUTCOMES)[oc],
                    "t_applied": out["fix_t_applied"], "dim": out["fix_dim"], "y": out["fix_y"],
                    "sigma": out["fix_sigma"], "nis": out["fix_nis"]}
    res["counts"] = {name: int(np.sum(oc == i)) for i, name in enumerate(FIX_OUTCOMES)}
    if smooth:
        frame = _core.BaseFrame.at_site(math.radians(lat), math.radians(lon), 0.0, float(t[0]))
        res["smoothed"] = rts_smooth(out, frame)
    return res


def _navigation(out: Mapping[str, Any]) -> dict[str, Any]:
    lon = np.degrees(out["lon"])
    return {"t": out["t"], "lat_deg": np.degrees(out["lat"]), "lon_deg": (lon + 180.0) % 360.0 - 180.0,
            "height_m": out["height"], "v_ned": out["v_ned"], "rpy_deg": np.degrees(out["rpy"]), "R_B": out["R_B"],
            "V_B": out["V_B"], "q_B_S": out["q_B_S"]}


def _inv_correlation(P: np.ndarray) -> np.ndarray:
    """P⁻¹ through the correlation form (zero-variance states left out: their rows/columns 0)."""
    d = np.diag(P).copy()
    s = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    Cr = s[:, None] * P * s[None, :]
    keep = d > 0
    inv = np.zeros_like(P)
    inv[np.ix_(keep, keep)] = np.linalg.inv(Cr[np.ix_(keep, keep)])
    return s[:, None] * inv * s[None, :]


def _quat_mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = p.T
    w2, x2, y2, z2 = q.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def _quat_from_rotvec(phi: np.ndarray) -> np.ndarray:
    a = np.linalg.norm(phi, axis=1)
    k = np.where(a > 1e-12, np.sin(0.5 * a) / np.where(a > 1e-12, a, 1.0), 0.5)
    return np.concatenate([np.cos(0.5 * a)[:, None], phi * k[:, None]], axis=1)


def rts_smooth(out: Mapping[str, Any], frame: Any) -> dict[str, Any]:
    """Fixed-interval RTS smoother over the history of ``_core._aided_replay(..., smooth=True)``
    (module docstring); ``frame`` the run's BaseFrame for the Earth terms. Returns the smoothed
    navigation keys (as :func:`aided_replay`), σ's (sigma_r_ned, sigma_R_B, sigma_V_B,
    sigma_attitude_deg), biases and their σ, and dx (n, n_states) the smoothed error estimate."""
    Pp, Phi, Pn, dxn = (np.asarray(out[k]) for k in ("P_post", "Phi", "P_prior_next", "dx_next"))
    R = len(Pp)
    ns = Pp.shape[1]
    dxs = np.zeros((R, ns))
    Ps = np.empty_like(Pp)
    Ps[-1] = Pp[-1]
    for k in range(R - 2, -1, -1):
        C = Pp[k] @ Phi[k].T @ _inv_correlation(Pn[k])
        dxs[k] = C @ (dxs[k + 1] + dxn[k])
        Ps[k] = Pp[k] + C @ (Ps[k + 1] - Pn[k]) @ C.T
        Ps[k] = 0.5 * (Ps[k] + Ps[k].T)
    R_B = out["R_B"] - dxs[:, 0:3]
    V_B = out["V_B"] - dxs[:, 3:6]
    q = _quat_mul(_quat_from_rotvec(dxs[:, 6:9]), out["q_B_S"])
    q /= np.linalg.norm(q, axis=1)[:, None]
    e = frame.earth_from_base(R_B, V_B, q, out["t"])
    sm = _navigation({"t": out["t"], "lat": e["lat"], "lon": e["lon"], "height": e["height"], "v_ned": e["v_ned"],
                      "rpy": e["rpy"], "R_B": R_B, "V_B": V_B, "q_B_S": q})
    diag = np.sqrt(np.maximum(np.einsum("kii->ki", Ps), 0.0))
    # σ of position in NED at the smoothed position: C_N_B P_RR C_N_Bᵀ.
    C_B_E0 = np.asarray(out["C_B_E0"])
    th = _EARTH_RATE * (out["t"] - out["t"][0])
    c, s = np.cos(th), np.sin(th)
    Rz = np.zeros((R, 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, s, -s, c, 1.0
    C_B_E = C_B_E0[None] @ Rz
    C_E_N = _core.ecef_from_ned_matrix(e["lat"], e["lon"])
    C_N_B = np.transpose(C_B_E @ C_E_N, (0, 2, 1))
    P_ned = C_N_B @ Ps[:, 0:3, 0:3] @ np.transpose(C_N_B, (0, 2, 1))
    sm.update(sigma_r_ned=np.sqrt(np.maximum(np.einsum("kii->ki", P_ned), 0.0)), sigma_R_B=diag[:, 0:3],
              sigma_V_B=diag[:, 3:6], sigma_attitude_deg=np.degrees(diag[:, 6:9]),
              gyro_bias_S=out["gyro_bias_S"] - dxs[:, 9:12], accel_bias_S=out["accel_bias_S"] - dxs[:, 12:15],
              sigma_gyro_bias_S=diag[:, 9:12], sigma_accel_bias_S=diag[:, 12:15], dx=dxs, P=Ps)
    return sm


def solution_rows(res: Mapping[str, Any], smoothed: bool = False) -> list[dict[str, Any]]:
    """CSV rows of the filtered (or smoothed) solution with its σ and sensor-error estimates."""
    r = res["smoothed"] if smoothed else res
    rows = []
    for k in range(len(r["t"])):
        row: dict[str, Any] = {"t": float(r["t"][k]), "lat_deg": float(r["lat_deg"][k]),
                               "lon_deg": float(r["lon_deg"][k]), "height_m": float(r["height_m"][k])}
        for i, a in enumerate("ned"):
            row[f"v_{a}"] = float(r["v_ned"][k, i])
        for i, a in enumerate(("roll", "pitch", "yaw")):
            row[f"{a}_deg"] = float(r["rpy_deg"][k, i])
        for i, a in enumerate("ned"):
            row[f"sigma_{a}_m"] = float(r["sigma_r_ned"][k, i])
        for i, a in enumerate("xyz"):
            row[f"sigma_V_B{a}_mps"] = float(r["sigma_V_B"][k, i])
        for i, a in enumerate("xyz"):
            row[f"sigma_att_B{a}_deg"] = float(r["sigma_attitude_deg"][k, i])
        for i, a in enumerate("xyz"):
            row[f"gyro_bias_{a}_rad_s"] = float(r["gyro_bias_S"][k, i])
        for i, a in enumerate("xyz"):
            row[f"accel_bias_{a}_m_s2"] = float(r["accel_bias_S"][k, i])
        for i, a in enumerate("xyz"):
            row[f"sigma_gyro_bias_{a}_rad_s"] = float(r["sigma_gyro_bias_S"][k, i])
        for i, a in enumerate("xyz"):
            row[f"sigma_accel_bias_{a}_m_s2"] = float(r["sigma_accel_bias_S"][k, i])
        if not smoothed:
            row["updated"] = int(r["updated"][k])
        rows.append(row)
    return rows


def innovation_rows(res: Mapping[str, Any]) -> list[dict[str, Any]]:
    """CSV rows of the fixes: line, t, outcome, t_applied, innovation y (B axes) and its σ, NIS."""
    f = res["fixes"]
    names = ("y_Rx_m", "y_Ry_m", "y_Rz_m", "y_Vx_mps", "y_Vy_mps", "y_Vz_mps")
    rows = []
    for i in range(len(f["t"])):
        row: dict[str, Any] = {"line": int(f["line"][i]), "t": float(f["t"][i]), "outcome": str(f["outcome"][i]),
                               "t_applied": "" if not math.isfinite(f["t_applied"][i]) else float(f["t_applied"][i]),
                               "dim": int(f["dim"][i])}
        for j, nme in enumerate(names):
            row[nme] = float(f["y"][i, j])
            row["sigma_" + nme] = float(f["sigma"][i, j])
        row["nis"] = float(f["nis"][i])
        rows.append(row)
    return rows


def plot_aided(res: Mapping[str, Any], path: str | os.PathLike, title: str = "aided replay") -> Path:
    """Figure: position σ (N, E, D; filtered, and smoothed if present) with the outages shaded,
    the position innovations normalised by their σ, and the NIS of each fix."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = float(res["t"][0])
    t = res["t"] - t0
    f = res["fixes"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    for ax in axes:
        for s, e in res["outages"]:
            ax.axvspan(s - t0, e - t0, color="0.85", zorder=0)
    for i, a in enumerate("NED"):
        lw = (2.6, 1.4, 1.4)[i]  # N drawn wider: on a level run N and E often coincide
        axes[0].plot(t, res["sigma_r_ned"][:, i], color=f"C{i}", lw=lw, label=f"σ {a} filtered")
        if "smoothed" in res:
            axes[0].plot(t, res["smoothed"]["sigma_r_ned"][:, i], color=f"C{i}", lw=lw, ls="--", label=f"σ {a} smoothed")
    axes[0].set_ylabel("position σ [m]")
    axes[0].set_yscale("log")
    axes[0].legend(loc="upper left", ncol=2, fontsize=8)
    tf = f["t"] - t0
    for code, mk, lab in (("applied", "o", "applied"), ("rejected", "x", "rejected"), ("held_out", "s", "held out")):
        sel = f["outcome"] == code
        if not np.any(sel):
            continue
        for i, a in enumerate("xyz"):
            sig = np.where(f["sigma"][sel, i] > 0, f["sigma"][sel, i], 1.0)
            axes[1].plot(tf[sel], f["y"][sel, i] / sig, mk, ms=3, color=f"C{i}",
                         label=(f"{lab} {a}" if code == "applied" else (f"{lab} (x, y, z)" if i == 0 else None)),
                         mfc="none" if mk == "s" else None)
        axes[2].plot(tf[sel], f["nis"][sel], mk, ms=3, label=lab, mfc="none" if mk == "s" else None)
    dims = sorted({int(d) for d in f["dim"] if d > 0})
    for d in dims:  # the filter's gate: the χ²_d quantile 1 − 1e-4 (ErrorStateFilterConfig::chi2_gate)
        axes[2].axhline(_CHI2_GATE[d - 1], color="k", ls="--", lw=0.8, label=f"gate χ²_{d} (1 − 1e-4)")
    axes[1].set_ylabel("position innovation / σ (B axes)")
    axes[1].legend(loc="upper left", ncol=4, fontsize=8)
    axes[2].set_ylabel("NIS")
    axes[2].set_yscale("log")
    axes[2].legend(loc="upper left", ncol=3, fontsize=8)
    axes[-1].set_xlabel("time since the first sample [s] (grey: outages, fixes held out)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    p = save_figure(fig, Path(path), dpi=110)
    plt.close(fig)
    return p
