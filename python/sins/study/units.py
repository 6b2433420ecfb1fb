"""Stage 2a of a study, units: a quantity written with its unit (``"120 kN"``, ``"0.1 deg/sqrt(h)"``)
to SI with the datasheet-unit parser of :mod:`sins.sensors`, the [vehicle] fields from the
library's own LaunchVehicleParams descriptions, and one sensor triad to every SensorErrorParams
field in SI (:func:`resolve_sensor`). Errors are :class:`sins.study.schema.StudyError` naming the key."""
from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from .. import _core
from ..sensors import PARAM_FIELDS
from ..sensors import field_dimension, field_names, field_si, parse_quantity
from .schema import SENSOR_PRESETS, SET_PRESETS, StudyError, as_bool, as_int, as_str, show, table_of, unknown_key

__all__ = ["ELSEWHERE", "describe", "quantity", "vector", "vehicle_fields", "vehicle_value", "resolve_sensor",
           "sensor_field_names"]

#: LaunchVehicleParams fields that belong to another table of the study file.
ELSEWHERE = {"site_latitude": "site.latitude", "site_longitude": "site.longitude", "site_altitude": "site.height",
              "site_azimuth": "site.azimuth", "site_geodetic": "site.geodetic", "target_altitude": "orbit.altitude",
              "target_apogee_altitude": "orbit.apogee", "cutoff_time": "orbit.cutoff_time", "gravity_model": "simulation.gravity"}
#: The unit written in a LaunchVehicleParams field's description -> the sins.sensors.UNITS dimension.
_DOC_UNIT = {"N": "force", "s": "time", "kg": "mass", "m": "length", "m^2": "area", "kg/m^3": "density",
             "-": "relative", "rad/s": "gyro_rate", "rad": "angle", "Hz": "frequency", "1/s": "inverse_time"}


#: Words and examples of each unit dimension, for the error messages.
_DIMENSION_WORDS = {
    "force": ("a force", "120 kN"), "mass": ("a mass", "64.6 t"), "time": ("a time", "500 s"),
    "length": ("a length", "360 km"), "area": ("an area", "4.9 m^2"), "density": ("a density", "1.225 kg/m^3"),
    "relative": ("a dimensionless number", "0.3"), "angle": ("an angle", "45 deg"),
    "gyro_rate": ("an angular rate", "10 deg/h"), "frequency": ("a frequency", "10 Hz"),
    "inverse_time": ("a rate", "0.002 1/s"), "accel_rate": ("an acceleration", "100 ug"),
    "gyro_density": ("an angle random walk", "0.1 deg/sqrt(h)"),
    "accel_density": ("a velocity random walk", "50 ug/sqrt(Hz)"),
    "gyro_rw": ("a rate random walk", "2 deg/h/sqrt(h)"), "accel_rw": ("an acceleration random walk", "5 ug/sqrt(h)"),
    "gyro_quantum": ("an angle quantum", "0.02 arcsec"), "accel_quantum": ("a velocity quantum", "1e-5 m/s"),
}


def describe(dim: str) -> str:
    word, example = _DIMENSION_WORDS.get(dim, (f"a {dim.replace('_', ' ')} quantity", ""))
    return f'{word} like "{example}"' if example else word


def quantity(v: Any, dim: str, path: str) -> float:
    """A scalar quantity: a number (SI) or a '<value> <unit>' string -> SI float."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise StudyError(path, f"expected {describe(dim)}, got {show(v)}")
    if isinstance(v, str):
        try:
            x = float(parse_quantity(v, dim, path))
        except (ValueError, TypeError):
            raise StudyError(path, f"expected {describe(dim)}, got {show(v)}") from None
    else:
        x = float(v)
    if not math.isfinite(x):
        raise StudyError(path, f"expected a finite value, got {show(v)}")
    return x


def vector(v: Any, dim: str, path: str) -> list[float]:
    if not isinstance(v, list) or len(v) != 3:
        raise StudyError(path, f"expected 3 values (x, y, z), each {describe(dim)}, got {show(v)}")
    return [quantity(x, dim, f"{path}[{i}]") for i, x in enumerate(v)]


def vehicle_fields() -> dict[str, tuple[str, str | None]]:
    """LaunchVehicleParams fields of the [vehicle] table -> (kind, unit dimension), from the
    library's own field list and descriptions (a new C++ field appears here by itself)."""
    defaults = _core.LaunchVehicleParams().to_dict()
    out: dict[str, tuple[str, str | None]] = {}
    for name, doc in _core.LaunchVehicleParams.fields().items():
        if name in ELSEWHERE:
            continue
        d = defaults[name]
        m = re.search(r"\[([^\]]+)\]", doc)
        dim = _DOC_UNIT.get(m.group(1)) if m else None
        if isinstance(d, bool):
            kind = "bool"
        elif isinstance(d, int):
            kind = "int"
        elif isinstance(d, str):
            kind = "str"
        elif np.ndim(d) == 1:
            kind = "vector"
        else:
            kind = "float"
        out[name] = (kind, dim)
    return out


def vehicle_value(v: Any, kind: str, dim: str | None, path: str) -> Any:
    if kind == "bool":
        return as_bool(v, path)
    if kind == "int":
        return as_int(v, path, 1)
    if kind == "str":
        return as_str(v, path)
    if dim is None:  # a field whose unit the study does not know: SI numbers only
        dim = "relative"
    if kind == "vector":
        return vector(v, dim, path)
    return quantity(v, dim, path)


def resolve_sensor(kind: str, raw: Any, set_preset: str | None, dt: float, path: str) -> dict[str, Any]:
    """One sensor triad -> every SensorErrorParams field in SI (lists for vectors/matrices)."""
    raw = table_of(raw if raw is not None else {}, path)
    preset = raw.get("preset", SET_PRESETS[set_preset][0 if kind == "gyro" else 1] if set_preset else "none")
    preset = as_str(preset, f"{path}.preset", SENSOR_PRESETS[kind])
    base = {"none": _core.SensorErrorParams, "oius1000mm": lambda: _core.gyro_oius1000mm(dt),
            "ce1940": lambda: _core.accel_ce1940(dt), "tactical_mems": getattr(_core, f"{kind}_tactical_mems")}[preset]()
    p = _core.SensorErrorParams()
    for f in PARAM_FIELDS:
        setattr(p, f, getattr(base, f))
    seen: dict[str, str] = {}
    for key, value in raw.items():
        if key == "preset":
            continue
        kpath = f"{path}.{key}"
        if isinstance(value, list):
            value = np.asarray(value, dtype=object)
            if value.dtype == object and any(isinstance(x, str) for x in value.ravel()):
                # per-axis strings with units: convert each, same dimension
                try:
                    dim = field_dimension(kind, key)
                except KeyError:
                    raise unknown_key(path, key, sensor_field_names()) from None
                value = np.array([quantity(x, dim, f"{kpath}[{i}]") for i, x in enumerate(value.ravel())]
                                 ).reshape(value.shape)
            elif any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in value.ravel()):
                raise StudyError(kpath, f"expected numbers or '<value> <unit>' strings, got {show(value.tolist())}")
            else:
                value = value.astype(float)
        elif isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise StudyError(kpath, f"expected a number, a '<value> <unit>' string or 3 of them, got {show(value)}")
        try:
            name, arr = field_si(kind, key, value, dt)
        except TypeError:
            raise unknown_key(path, key, sensor_field_names()) from None
        except ValueError as exc:
            msg = str(exc)
            if "unit" in msg or "cannot read" in msg:
                try:
                    dim = field_dimension(kind, key)
                except KeyError:
                    dim = ""
                raise StudyError(kpath, f"expected {describe(dim)}, got {show(raw[key])}") from None
            raise StudyError(kpath, msg.split(": ", 1)[-1]) from None
        if name in seen:
            raise StudyError(kpath, f"sets {name} again (already set by {path}.{seen[name]})")
        seen[name] = key
        if not np.all(np.isfinite(arr)):
            raise StudyError(kpath, "must be finite")
        if name not in ("scale_factor", "misalignment") and np.any(arr < 0):
            raise StudyError(kpath, f"must be >= 0 (a standard deviation, time or step), got {show(raw[key])}")
        try:
            setattr(p, name, float(arr) if arr.ndim == 0 and np.ndim(getattr(p, name)) == 0 else
                    (np.full(3, float(arr)) if arr.ndim == 0 else arr))
        except (ValueError, TypeError) as exc:
            raise StudyError(kpath, str(exc).split(": ", 1)[-1]) from None
    out: dict[str, Any] = {}
    for f in PARAM_FIELDS:
        a = np.asarray(getattr(p, f), dtype=float)
        out[f] = a.tolist() if a.ndim else float(a)
    return out


def sensor_field_names() -> list[str]:
    return ["preset"] + field_names()
