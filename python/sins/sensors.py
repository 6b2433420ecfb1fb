"""Sensor error parameters in datasheet units, and one-call corruption of truth arrays.

The C++ core stores SI values (``sins.SensorErrorParams``; rad/s for a gyro, m/s² for an
accelerometer). This module builds them from the units engineers read off datasheets.

Scheme
------
``sensor_params(kind, dt=None, **fields)`` takes each field either

* as a number or a (3,) sequence — then it is **SI** for that field (as in ``SensorErrorParams``);
* as a string ``"<value> <unit>"`` — e.g. ``bias="1 deg/h"``, ``arw="0.1 deg/sqrt(h)"``;
* as a tuple ``(value_or_3_values, "<unit>")`` — e.g. ``bias=([1, 2, 1], "deg/h")``.

Field names are those of ``SensorErrorParams`` plus readable aliases:

=========================  =====================================  ================================
name (aliases)             meaning                                accepted units (gyro | accel)
=========================  =====================================  ================================
bias_sigma (bias)          turn-on bias σ_S, per run              deg/h, deg/s, rad/s | ug, mg, g, m/s^2
white_noise_density        N: angle / velocity random walk        deg/sqrt(h), deg/h/sqrt(Hz),
(arw, vrw, white_noise)                                           deg/s/sqrt(Hz), rad/sqrt(s) |
                                                                  m/s/sqrt(h), ug/sqrt(Hz),
                                                                  m/s^2/sqrt(Hz), m/s/sqrt(s)
rate_random_walk (rrw)     K: rate / acceleration random walk     deg/h/sqrt(h), rad/s/sqrt(s) |
                                                                  ug/sqrt(h), m/s^2/sqrt(h),
                                                                  m/s^2/sqrt(s)
bias_instability           IEEE B, modelled as a Gauss–Markov     as bias_sigma
                           with σ_b = 1.076·B (sins.units)
bias_instability_sigma     σ_b of that Gauss–Markov directly      as bias_sigma
bias_instability_time      its correlation time T_c               s, min, h
(correlation_time)
quantization               quantiser step q of the increment      arcsec, deg, rad, urad | m/s, mm/s
(quantization_step)
quantization_coefficient   IEEE Q (= q/√12)                       as quantization
range                      measurement range                      deg/s, rad/s | g, m/s^2
scale_factor,              relative scale-factor error, fixed /   ppm, %, - (fraction)
scale_factor_sigma         σ per run
misalignment,              misalignment matrix (3, 3) fixed /     arcsec, arcmin, deg, mrad, rad
misalignment_sigma         σ per run of each off-diagonal
g_sensitivity,             gyro only: g-sensitivity G (3, 3),     deg/h/g, deg/s/g, rad/s/g,
g_sensitivity_sigma        rate error G·f; fixed / σ per run of   rad/s/(m/s^2) | (none)
                           each of its 9 elements
sigma_wn                   seed paper: white σ per sample of dt   as bias_sigma (needs dt)
sigma_star                 seed paper: σ* of eq. (10)             as bias_sigma (needs dt)
=========================  =====================================  ================================

Unit strings are case-sensitive for the SI prefixes, accept ``°``, ``µ``/``μ``, ``√``, ``hr``,
``Hz`` and spaces, e.g. ``"0.15 °/√h"``, ``"25 µg/√Hz"``, ``"3 deg/hr/rt-hr"``.
"""
from __future__ import annotations

import math
import re
from typing import Any, Mapping

import numpy as np

from . import _core

__all__ = ["sensor_params", "field_si", "field_dimension", "field_names", "normalise_unit", "imu_params", "corrupt", "parse_quantity", "UNITS",
           "PARAM_FIELDS", "params_state", "params_from_state"]

#: The fields of a SensorErrorParams (SI), in the order the .npz files and study tables list them.
PARAM_FIELDS = (
    "bias_sigma",
    "white_noise_density",
    "rate_random_walk",
    "bias_instability_sigma",
    "bias_instability_time",
    "quantization",
    "range",
    "scale_factor",
    "misalignment",
    "scale_factor_sigma",
    "misalignment_sigma",
    "g_sensitivity",
    "g_sensitivity_sigma",
)


def params_state(p) -> dict:
    """A SensorErrorParams as a plain dict of numpy arrays (picklable: executors, the .npz); a dict
    is copied, None gives {}."""
    if p is None:
        return {}
    if isinstance(p, dict):
        return dict(p)
    return {f: np.array(getattr(p, f)) for f in PARAM_FIELDS if hasattr(p, f)}


def params_from_state(state: dict):
    """The SensorErrorParams of a :func:`params_state` dict; ValueError naming an unknown field."""
    p = _core.SensorErrorParams()
    for k, v in state.items():
        if not hasattr(p, k):
            raise ValueError(f"sensor parameters: unknown field {k!r}")
        setattr(p, k, float(v) if np.ndim(v) == 0 else np.asarray(v, dtype=float))
    return p


_DEG = math.pi / 180.0
_G0 = 9.80665

#: Accepted units per dimension, as SI factors (value_SI = value · factor).
UNITS: dict[str, dict[str, float]] = {
    "gyro_rate": {"rad/s": 1.0, "mrad/s": 1e-3, "deg/s": _DEG, "deg/h": _DEG / 3600.0, "arcsec/s": _DEG / 3600.0},
    "gyro_density": {"rad/sqrt(s)": 1.0, "rad/s/sqrt(hz)": 1.0, "deg/sqrt(h)": _DEG / 60.0,
                     "deg/h/sqrt(hz)": _DEG / 3600.0, "deg/s/sqrt(hz)": _DEG, "deg/sqrt(s)": _DEG},
    "gyro_rw": {"rad/s/sqrt(s)": 1.0, "rad/s^1.5": 1.0, "deg/h/sqrt(h)": _DEG / 3600.0 / 60.0,
                "deg/h^1.5": _DEG / 3600.0 / 60.0, "deg/s/sqrt(s)": _DEG},
    "gyro_quantum": {"rad": 1.0, "mrad": 1e-3, "urad": 1e-6, "deg": _DEG, "arcsec": _DEG / 3600.0},
    "accel_rate": {"m/s^2": 1.0, "g": _G0, "mg": _G0 * 1e-3, "ug": _G0 * 1e-6},
    "accel_density": {"m/s/sqrt(s)": 1.0, "m/s^2/sqrt(hz)": 1.0, "m/s/sqrt(h)": 1.0 / 60.0,
                      "ug/sqrt(hz)": _G0 * 1e-6, "mg/sqrt(hz)": _G0 * 1e-3, "ft/s/sqrt(h)": 0.3048 / 60.0},
    "accel_rw": {"m/s^2/sqrt(s)": 1.0, "m/s^2.5": 1.0, "m/s^2/sqrt(h)": 1.0 / 60.0, "ug/sqrt(h)": _G0 * 1e-6 / 60.0,
                 "mg/sqrt(h)": _G0 * 1e-3 / 60.0},
    "accel_quantum": {"m/s": 1.0, "mm/s": 1e-3},
    "relative": {"": 1.0, "-": 1.0, "1": 1.0, "ppm": 1e-6, "%": 1e-2},
    "angle": {"rad": 1.0, "mrad": 1e-3, "urad": 1e-6, "deg": _DEG, "arcmin": _DEG / 60.0, "arcsec": _DEG / 3600.0},
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0},
    "length": {"m": 1.0, "km": 1e3, "mm": 1e-3, "ft": 0.3048, "nmi": 1852.0},
    # The launch vehicle's quantities (sins.study's [vehicle] table): exact SI definitions.
    "force": {"N": 1.0, "kN": 1e3, "MN": 1e6, "kgf": _G0, "tf": _G0 * 1e3, "lbf": 0.45359237 * _G0},
    "mass": {"kg": 1.0, "t": 1e3, "g": 1e-3, "lb": 0.45359237},
    "area": {"m^2": 1.0, "cm^2": 1e-4, "ft^2": 0.3048 ** 2},
    "density": {"kg/m^3": 1.0, "g/cm^3": 1e3},
    "frequency": {"hz": 1.0, "khz": 1e3},
    "inverse_time": {"1/s": 1.0, "1/min": 1.0 / 60.0, "1/h": 1.0 / 3600.0},
    # The gyro's g-sensitivity: rate error per unit specific force (g = the standard 9.80665 m/s²).
    "gyro_g_sensitivity": {"rad/s/(m/s^2)": 1.0, "rad/s/g": 1.0 / _G0, "deg/s/g": _DEG / _G0,
                           "deg/h/g": _DEG / 3600.0 / _G0},
}

# field -> (dimension for gyro, dimension for accel)
_FIELDS: dict[str, tuple[str, str]] = {
    "bias_sigma": ("gyro_rate", "accel_rate"),
    "white_noise_density": ("gyro_density", "accel_density"),
    "rate_random_walk": ("gyro_rw", "accel_rw"),
    "bias_instability_sigma": ("gyro_rate", "accel_rate"),
    "bias_instability": ("gyro_rate", "accel_rate"),
    "bias_instability_time": ("time", "time"),
    "quantization": ("gyro_quantum", "accel_quantum"),
    "quantization_coefficient": ("gyro_quantum", "accel_quantum"),
    "range": ("gyro_rate", "accel_rate"),
    "scale_factor": ("relative", "relative"),
    "scale_factor_sigma": ("relative", "relative"),
    "misalignment": ("angle", "angle"),
    "misalignment_sigma": ("angle", "angle"),
    "g_sensitivity": ("gyro_g_sensitivity", "gyro_g_sensitivity"),  # refused for an accelerometer (field_si)
    "g_sensitivity_sigma": ("gyro_g_sensitivity", "gyro_g_sensitivity"),
    "sigma_wn": ("gyro_rate", "accel_rate"),
    "sigma_star": ("gyro_rate", "accel_rate"),
}
_ALIASES = {
    "bias": "bias_sigma", "turn_on_bias": "bias_sigma",
    "arw": "white_noise_density", "vrw": "white_noise_density", "white_noise": "white_noise_density",
    "rrw": "rate_random_walk", "acceleration_random_walk": "rate_random_walk",
    "correlation_time": "bias_instability_time",
    "quantization_step": "quantization",
}
_SCALAR_FIELDS = {"bias_instability_time", "range", "misalignment_sigma", "g_sensitivity_sigma"}
_GYRO_ONLY = {"g_sensitivity", "g_sensitivity_sigma"}


def normalise_unit(u: str) -> str:
    s = u.strip().replace(" ", "")
    for a, b in (("°", "deg"), ("º", "deg"), ("µ", "u"), ("μ", "u"), ("″", "arcsec"), ("′", "arcmin"), ("²", "^2"),
                 ("³", "^3")):
        s = s.replace(a, b)
    s = re.sub(r"√\(?([A-Za-z]+)\)?", r"sqrt(\1)", s)
    s = re.sub(r"sqrt([A-Za-z]+)", r"sqrt(\1)", s)
    s = re.sub(r"(?<!sq)rt-?([A-Za-z]+)", r"sqrt(\1)", s)
    s = s.replace("/s2", "/s^2")
    s = re.sub(r"\bhr\b|hr(?=[/)^]|$)", "h", s)
    s = s.replace("degrees", "deg").replace("degree", "deg")
    s = s.replace("Hz", "hz").replace("HZ", "hz")
    return s


def parse_quantity(value: Any, dimension: str, name: str) -> np.ndarray:
    """A datasheet quantity → SI float64 array (shape () or (3,) or (3, 3)).

    ``value`` is a number/array (already SI), a string ``"<value> <unit>"`` or a tuple
    ``(values, "<unit>")``; ``dimension`` is a key of :data:`UNITS`. Raises ValueError/TypeError
    naming ``name``.
    """
    unit = None
    if isinstance(value, str):
        parts = value.strip().split(None, 1)
        try:
            number = float(parts[0])
        except (ValueError, IndexError):
            raise ValueError(f"{name}: cannot read a number in {value!r} (expected '<value> <unit>')") from None
        unit = parts[1] if len(parts) > 1 else ""
        arr = np.asarray(number, dtype=float)
    elif isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
        arr = _real_array(value[0], name)
        unit = value[1]
    else:
        arr = _real_array(value, name)
    if unit is not None:
        table = UNITS[dimension]
        key = normalise_unit(unit)
        if key not in table:
            raise ValueError(f"{name}: unit {unit!r} is not a {dimension.replace('_', ' ')} unit; "
                             f"accepted: {', '.join(repr(k) for k in table if k)}")
        arr = arr * table[key]
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: must be finite, got {arr!r}")
    return arr


def _real_array(value: Any, name: str) -> np.ndarray:
    if isinstance(value, (bool, np.bool_)) or value is None:
        raise TypeError(f"{name}: expected a number, an array of numbers or a '<value> <unit>' string, got {value!r}")
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected real numbers, got dtype {arr.dtype}")
    return arr.astype(float)


def field_names() -> list[str]:
    """Every field name :func:`sensor_params` and :func:`field_si` accept (with the aliases), sorted."""
    return sorted(set(_FIELDS) | set(_ALIASES))


def field_si(kind: str, name: str, value: Any, dt: float | None = None) -> tuple[str, np.ndarray]:
    """One datasheet field of :func:`sensor_params` → (``SensorErrorParams`` field name, SI value).

    ``name`` may be an alias (``bias``, ``arw``, ``sigma_wn`` …, module docstring); the value is
    converted as :func:`sensor_params` does (``sigma_wn``/``sigma_star`` need ``dt``). Raises
    TypeError for an unknown field, ValueError (naming ``name``) for a bad unit, shape or value.
    """
    if kind not in ("gyro", "accel"):
        raise ValueError(f"kind: expected 'gyro' or 'accel', got {kind!r}")
    col = 0 if kind == "gyro" else 1
    raw_name = name
    name = _ALIASES.get(raw_name, raw_name)
    if name not in _FIELDS:
        raise TypeError(f"sensor_params: unknown field {raw_name!r}; known: "
                        f"{', '.join(sorted(set(_FIELDS) | set(_ALIASES)))}")
    arr = parse_quantity(value, _FIELDS[name][col], raw_name)
    if name in _GYRO_ONLY and kind == "accel" and np.any(arr != 0):
        raise ValueError(f"{raw_name}: the gyro's g-sensitivity; an accelerometer has none (only 0 is accepted)")
    if name in ("sigma_wn", "sigma_star"):
        if dt is None:
            raise ValueError(f"{raw_name}: the seed paper's per-sample form needs dt (the sample period T0 [s])")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: must be finite and > 0, got {dt!r}")
        arr = arr * math.sqrt(dt)
        name = "white_noise_density" if name == "sigma_wn" else "rate_random_walk"
    elif name == "bias_instability":
        arr = arr * float(_core.gauss_markov_sigma_from_bias_instability(1.0))
        name = "bias_instability_sigma"
    elif name == "quantization_coefficient":
        arr = arr * math.sqrt(12.0)
        name = "quantization"
    if name in _SCALAR_FIELDS and arr.ndim != 0:
        raise ValueError(f"{raw_name}: expected a scalar, got shape {arr.shape}")
    return name, arr


def field_dimension(kind: str, name: str) -> str:
    """The :data:`UNITS` dimension of a :func:`sensor_params` field (or alias) for ``kind``."""
    return _FIELDS[_ALIASES.get(name, name)][0 if kind == "gyro" else 1]


def sensor_params(kind: str = "gyro", dt: float | None = None, **fields: Any) -> "_core.SensorErrorParams":
    """Build ``SensorErrorParams`` (SI) from datasheet-unit fields.

    Parameters
    ----------
    kind : {'gyro', 'accel'}
        Sensor type; selects the unit tables (rad/s vs m/s²).
    dt : float, optional
        Sample period T0 [s]; required only by the seed paper's per-sample fields ``sigma_wn`` and
        ``sigma_star`` (N = σ_WN·√T0, K = σ*·√T0).
    **fields
        See the module docstring for names, aliases and units. Scalars apply to the three axes;
        (3,) values are per axis; ``misalignment`` is (3, 3) with a zero diagonal; ``g_sensitivity``
        (gyro only) is the full (3, 3) G.

    Returns
    -------
    SensorErrorParams

    Raises
    ------
    TypeError
        Unknown field name, or a value that is not a number / string / (value, unit) tuple.
    ValueError
        Unknown or incompatible unit, negative σ, non-finite value, wrong shape, missing ``dt``.

    Examples
    --------
    >>> g = sensor_params("gyro", bias="10 deg/h", arw="0.1 deg/sqrt(h)", rrw="2 deg/h/sqrt(h)",
    ...                   bias_instability="1 deg/h", correlation_time="300 s", scale_factor_sigma="300 ppm")
    >>> a = sensor_params("accel", bias="1 mg", vrw="50 ug/sqrt(Hz)")
    """
    if kind not in ("gyro", "accel"):
        raise ValueError(f"kind: expected 'gyro' or 'accel', got {kind!r}")
    si: dict[str, np.ndarray] = {}
    for raw_name, value in fields.items():
        name, arr = field_si(kind, raw_name, value, dt)
        if name in si:
            raise TypeError(f"sensor_params: {raw_name!r} sets {name!r} twice")
        si[name] = arr
    p = _core.SensorErrorParams()
    for name, arr in si.items():
        try:
            setattr(p, name, float(arr) if arr.ndim == 0 and name in _SCALAR_FIELDS else arr)
        except ValueError as e:  # re-raise with the user's spelling of the field
            raise ValueError(str(e)) from None
    return p


def imu_params(gyro: Mapping[str, Any] | Any | None = None, accel: Mapping[str, Any] | Any | None = None,
               dt: float | None = None) -> "_core.ImuErrorParams":
    """``ImuErrorParams`` from two dicts of datasheet fields (or ready ``SensorErrorParams``)."""
    def one(p, kind):
        if p is None:
            return _core.SensorErrorParams()
        if isinstance(p, _core.SensorErrorParams):
            return p
        if isinstance(p, Mapping):
            return sensor_params(kind, dt=dt, **p)
        raise TypeError(f"{kind}: expected a dict of fields or a SensorErrorParams, got {type(p).__name__}")
    return _core.ImuErrorParams(one(gyro, "gyro"), one(accel, "accel"))


def corrupt(truth: np.ndarray, params: Any, dt: float, seed: int = 0, realization: int = 0, sensor: str = "gyro",
            form: str = "increment", specific_force: np.ndarray | None = None) -> np.ndarray:
    """Corrupt a truth array with one realization of a sensor triad's errors.

    Parameters
    ----------
    truth : (N, 3) float64 ndarray
        True increments [unit·s] (``form="increment"``) or rates [unit] (``form="rate"``).
    params : SensorErrorParams or dict
        SI parameters, or a dict of datasheet fields passed to :func:`sensor_params` (with
        ``kind=sensor`` and ``dt``).
    dt : float
        Sample period T0 [s].
    seed, realization : int
        Master seed and realization index; the same values give bit-identical output.
    sensor : {'gyro', 'accel'}
        Stream family (and unit table for a dict).
    form : {'increment', 'rate'}
    specific_force : (N, 3) float64 ndarray, optional
        The true specific force of the same samples (increments [m/s] or rates [m/s²], as
        ``form``) for a gyro's g-sensitivity G·f; required (ValueError) when ``params`` has one.

    Returns
    -------
    (N, 3) float64 ndarray
    """
    if isinstance(params, Mapping):
        params = sensor_params(sensor if isinstance(sensor, str) else str(sensor).split(".")[-1], dt=dt, **params)
    elif not isinstance(params, _core.SensorErrorParams):
        raise TypeError(f"params: expected a SensorErrorParams or a dict of fields, got {type(params).__name__}")
    return _core.corrupt(truth, params, dt, seed, realization, sensor, form, specific_force)
