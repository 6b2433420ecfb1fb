"""The aiding of a Monte Carlo or covariance run (``gnss=``, ``aided=`` of :func:`sins.monte_carlo` and
:func:`sins.aided_covariance`; docs/aided_navigation.md §6–7): the user's dicts checked, their
defaults applied (the filter model = the truth model unless told otherwise, the truth's own base
frame), as the plain picklable dict the C++ bindings take; and the names of the filter's
consistency statistics."""
from __future__ import annotations

import numpy as np

from . import _core
from .sensors import params_from_state, params_state
from .trajectory import truth_base_frame

__all__ = ["AIDED_KEYS", "CONSISTENCY_FIELDS", "GAINS", "gnss_settings", "aiding_config", "aiding_for_core", "aiding_npz_config", "plain_mapping"]


def plain_mapping(obj, name: str):
    """None, or a plain dict copy of a mapping (picklable for executors); TypeError naming ``name``."""
    if obj is None:
        return None
    if not hasattr(obj, "items"):
        raise TypeError(f"{name}: expected a dict or None, got {type(obj).__name__}")
    return dict(obj)


AIDED_KEYS = ("base", "gyro", "accel", "sigma_position_B", "sigma_velocity_B", "sigma_attitude_B", "lever_arm_S",
               "chi2_gate", "gain")
#: The columns of MonteCarloResult.consistency (C++ AidedConsistency, aided_monte_carlo.hpp).
CONSISTENCY_FIELDS = ("nees", "nees_R", "nees_V", "nees_phi", "nis_sum", "nis_dof", "fixes_rejected")


#: The filter's gain modes (``aided={"gain": ...}``; docs/aided_navigation.md §7.2), the default first.
GAINS = ("per_realization", "scheduled")


def gnss_settings(rate_hz: float, sigma_position: float, sigma_velocity: float, latency: float = 0.0,
                  outages=()) -> dict:
    """The ``gnss=`` dict of :func:`sins.monte_carlo` / :func:`sins.aided_covariance` for the common
    case: fixes at ``rate_hz`` [Hz] with a white error of ``sigma_position`` [m] and
    ``sigma_velocity`` [m/s] per NED axis (what the fixes also report to the filter), arriving
    ``latency`` [s] after their time of validity, none inside the ``outages`` windows
    ((start, end) [s], start ≤ t < end). The values are checked where they are used (the bindings
    name ``gnss.rate_hz`` …); the command line and the study files build their settings here."""
    return {"rate_hz": float(rate_hz), "sigma_r_white_ned": float(sigma_position),
            "sigma_v_white_ned": float(sigma_velocity), "latency": float(latency),
            "outages": [(float(w[0]), float(w[1])) for w in outages]}


def aiding_config(truth, gnss, aided, terms, init) -> dict | None:
    """The aiding of a run as the plain (picklable) dict the bindings take, every default applied
    (:func:`sins.monte_carlo`'s docstring for ``gnss`` and ``aided``), or None without ``gnss``."""
    if gnss is None:
        if aided is not None:
            raise ValueError("aided: applies with gnss only (the fixes the filter takes)")
        return None
    g = plain_mapping(gnss, "gnss")
    a = plain_mapping(aided, "aided") or {}
    unknown = sorted(set(a) - set(AIDED_KEYS))
    if unknown:
        raise ValueError(f"aided: unknown key {unknown[0]!r} (known: {', '.join(AIDED_KEYS)})")
    base = a.get("base")
    if base is None:
        base = truth_base_frame(truth)
    if not isinstance(base, _core.BaseFrame):
        raise TypeError(f"aided.base: expected a sins.BaseFrame, got {type(base).__name__}")
    init = init or {}

    def sigma(key: str, init_key: str, term: str, default: float):
        if key in a:
            return a[key]
        return init[init_key] if term in terms and init_key in init else default

    gain = a.get("gain", GAINS[0])
    if gain not in GAINS:
        raise ValueError(f"aided.gain: must be 'per_realization' or 'scheduled', got {gain!r}")
    return {
        "base": {"C_B_E0": np.asarray(base.C_B_E0, dtype=float), "epoch": float(base.epoch)},
        "gnss": g,
        "gyro": None if a.get("gyro") is None else params_state(a["gyro"]),
        "accel": None if a.get("accel") is None else params_state(a["accel"]),
        "sigma_position_B": sigma("sigma_position_B", "position_sigma_B", "init.position", 10.0),
        "sigma_velocity_B": sigma("sigma_velocity_B", "velocity_sigma_B", "init.velocity", 0.1),
        "sigma_attitude_B": sigma("sigma_attitude_B", "attitude_sigma_B", "init.attitude", 1e-3),
        "lever_arm_S": a.get("lever_arm_S", g.get("lever_arm_S", 0.0)),
        "chi2_gate": a.get("chi2_gate"),
        "gain": gain,
    }


def aiding_for_core(aided: dict | None) -> dict | None:
    """The binding's form of :func:`aiding_config`'s dict (sensor states back to SensorErrorParams)."""
    if aided is None:
        return None
    return {**aided, **{k: None if aided[k] is None else params_from_state(aided[k]) for k in ("gyro", "accel")}}


def aiding_npz_config(aided: dict) -> dict:
    """The aiding as MonteCarloResult.config entries (flat dicts of arrays and strings, for the .npz)."""
    g = dict(aided["gnss"])
    outages = g.pop("outages", ()) or ()
    cfg_g = {k: np.asarray(v, dtype=float) for k, v in g.items() if v is not None}
    cfg_g["outages"] = np.asarray([[float(w[0]), float(w[1])] for w in outages], dtype=float).reshape(-1, 2)
    cfg_g["outage_names"] = ",".join(str(w[2]) if len(w) > 2 else "" for w in outages)
    cfg_a = {k: np.asarray(aided[k], dtype=float) for k in ("sigma_position_B", "sigma_velocity_B", "sigma_attitude_B",
                                                          "lever_arm_S")}
    cfg_a["gain"] = aided["gain"]
    if aided["chi2_gate"] is not None:
        cfg_a["chi2_gate"] = np.asarray(aided["chi2_gate"], dtype=float)
    out = {"gnss": cfg_g, "aided": cfg_a}
    for k in ("gyro", "accel"):
        if aided[k] is not None:
            out[f"aided_{k}"] = {f: np.asarray(v, dtype=float) for f, v in aided[k].items()}
    return out
