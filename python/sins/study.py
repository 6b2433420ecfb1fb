"""Trade studies from one TOML file: ``python -m sins study FILE.toml [--out DIR] [--runs N]
[--set key.path=value ...] [--dry-run]``.

A study file names a vehicle, a launch site, a target orbit, the simulation settings, one or more
sensor sets (presets or datasheet values) and the experiments to run (which set, which error
terms, how many Monte Carlo runs, which seed). The keys are documented one by one in
docs/studies.md; the seed paper's job is itself the study ``examples/studies/paper.toml``.

The command works in five stages, and nothing is written before the last one:

1. **parse** (:func:`load`): TOML (``tomllib``; ``tomli`` before Python 3.11), then the
   ``--set`` overrides (:func:`apply_set`);
2. **resolve** (:func:`resolve`): every key checked (an unknown key is an error, not ignored),
   defaults filled in, quantities converted to SI with the datasheet-unit parser of
   :mod:`sins.sensors` (``"120 kN"``, ``"64.6 t"``, ``"0.1 deg/sqrt(h)"``); an error names the key
   path and what was expected (``vehicle.stage2_thrust: expected a force like "120 kN", got
   "120 kg"``);
3. **plan** (:func:`plan`): the trajectory is solved (an unreachable orbit is an error naming
   ``orbit.altitude``), the experiments are expanded (``mode = "each"``/``"each_then_all"``,
   ``terms = "all"``) and their cost counted;
4. **run** (:func:`run_plan`): each experiment's Monte Carlo beside its linear covariance, and each
   sensor set's covariance error budget (the dominant term);
5. **write** (:func:`write`): tables (CSV + Markdown), figures, ``report.md``, ``study_results.npz``,
   ``study.json`` and ``resolved.toml`` — the resolved study (every default filled in, SI) from
   which ``python -m sins study DIR/resolved.toml`` reproduces the outputs bit for bit.

Python use::

    import sins.study as st
    resolved = st.resolve(st.load("examples/studies/paper.toml"))
    result = st.run_plan(st.plan(resolved))
"""
from __future__ import annotations

import argparse
import dataclasses
import difflib
import json
import math
import os
import re
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = [
    "StudyError", "bundled", "load", "loads", "apply_set", "resolve", "to_toml", "plan", "calibrate", "run_plan",
    "execute", "prepare", "write",
    "Plan", "StudyResult", "ExperimentResult", "comparison_rows", "add_arguments", "validate",
]

#: Quantity key -> (table unit, factor SI -> unit, symbol), as in the paper job's tables.
QUANTITIES = {"R": ("m", 1.0, "σ_R"), "V": ("m/s", 1.0, "σ_V"), "theta": ("deg", 180.0 / math.pi, "σ_θ")}
_UNIT_SUFFIX = {"R": "m", "V": "mps", "theta": "deg"}
_MC_ATTR = {"R": "runs_R_B", "V": "runs_V_B", "theta": "runs_phi_B"}


class StudyError(ValueError):
    """A bad study file: ``StudyError("vehicle.stage2_thrust", 'expected a force like "120 kN", ...')``."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}" if path else message)
        self.path = path


# ---- small helpers ----------------------------------------------------------------------------------

def _sensor_term_names() -> tuple[str, ...]:
    """The sensor error terms of sins.term_names() (gyro.*, accel.*): a study's experiments switch
    sensor terms; the init.* terms need init= / alignment= settings a study file does not carry yet."""
    from . import _core

    return tuple(t for t in _core.term_names() if not t.startswith("init."))


def _show(v: Any) -> str:
    """A value as the user wrote it (TOML-ish)."""
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, dict):
        return "a table"
    return repr(v)


def _unknown(path: str, key: str, known: list[str]) -> StudyError:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return StudyError(f"{path}.{key}" if path else key,
                      f"unknown key{hint}; expected one of: {', '.join(known)}")


def _table(v: Any, path: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise StudyError(path, f"expected a table ([{path}]), got {_show(v)}")
    return v


def _check_keys(d: dict[str, Any], path: str, known: list[str]) -> None:
    for k in d:
        if k not in known:
            raise _unknown(path, k, known)


def _bool(v: Any, path: str) -> bool:
    if not isinstance(v, bool):
        raise StudyError(path, f"expected true or false, got {_show(v)}")
    return v


def _int(v: Any, path: str, low: int, high: int | None = None) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise StudyError(path, f"expected an integer >= {low}, got {_show(v)}")
    if v < low or (high is not None and v > high):
        rng = f"in {low}..{high}" if high is not None else f">= {low}"
        raise StudyError(path, f"expected an integer {rng}, got {v}")
    return v


def _str(v: Any, path: str, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(v, str):
        what = f"one of {', '.join(map(repr, choices))}" if choices else "a string"
        raise StudyError(path, f"expected {what}, got {_show(v)}")
    if choices is not None and v not in choices:
        close = difflib.get_close_matches(v, choices, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise StudyError(path, f"expected one of {', '.join(map(repr, choices))}, got {_show(v)}{hint}")
    return v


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


def _what(dim: str) -> str:
    word, example = _DIMENSION_WORDS.get(dim, (f"a {dim.replace('_', ' ')} quantity", ""))
    return f'{word} like "{example}"' if example else word


def _quantity(v: Any, dim: str, path: str) -> float:
    """A scalar quantity: a number (SI) or a '<value> <unit>' string -> SI float."""
    from .sensors import parse_quantity

    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise StudyError(path, f"expected {_what(dim)}, got {_show(v)}")
    if isinstance(v, str):
        try:
            x = float(parse_quantity(v, dim, path))
        except (ValueError, TypeError):
            raise StudyError(path, f"expected {_what(dim)}, got {_show(v)}") from None
    else:
        x = float(v)
    if not math.isfinite(x):
        raise StudyError(path, f"expected a finite value, got {_show(v)}")
    return x


def _vector(v: Any, dim: str, path: str) -> list[float]:
    if not isinstance(v, list) or len(v) != 3:
        raise StudyError(path, f"expected 3 values (x, y, z), each {_what(dim)}, got {_show(v)}")
    return [_quantity(x, dim, f"{path}[{i}]") for i, x in enumerate(v)]


# ---- parse ------------------------------------------------------------------------------------------
def bundled(name: str) -> Path:
    """A study shipped with the package (``paper.toml``, ...; examples/studies/ links to them)."""
    return Path(__file__).with_name("data") / "studies" / name


def loads(text: str, source: str = "<string>") -> dict[str, Any]:
    """Parse study TOML text (StudyError naming ``source`` on a syntax error)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(source, f"not valid TOML: {exc}") from None


def load(path: str | os.PathLike) -> dict[str, Any]:
    """Read and parse a study file (not yet validated: see :func:`resolve`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise StudyError(os.fspath(path), f"cannot read the study file: {exc.strerror or exc}") from None
    return loads(text, os.fspath(path))


_INDEX = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\[(\d+)\]$")


def _split_path(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for part in path.split("."):
        m = _INDEX.match(part)
        if m:
            parts += [m.group(1), int(m.group(2))]
        elif part.isdigit():
            parts.append(int(part))
        elif part:
            parts.append(part)
        else:
            raise StudyError(path, "empty component in the key path")
    return parts


def apply_set(raw: dict[str, Any], item: str) -> dict[str, Any]:
    """Apply one ``key.path=value`` override (``--set``) to a parsed study, in place; returns it.

    The value is read as a TOML value (``"120 kN"``, ``0.05``, ``["gyro.bias"]``, ``true``); text
    that is not a TOML value is taken as a string (``vehicle.stage2_thrust=120 kN``). Array
    entries are addressed ``experiment[0].runs`` (or ``experiment.0.runs``). The result is
    validated by :func:`resolve` exactly like the file.
    """
    if "=" not in item:
        raise StudyError("--set", f"expected key.path=value, got {item!r}")
    key, text = (s.strip() for s in item.split("=", 1))
    if not key:
        raise StudyError("--set", f"expected key.path=value, got {item!r}")
    try:
        value = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        value = text
    parts = _split_path(key)
    node: Any = raw
    walked: list[str] = []
    for i, part in enumerate(parts[:-1]):
        name = ".".join(walked) or "the study"
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                n = len(node) if isinstance(node, list) else 0
                raise StudyError(key, f"{name} has {n} entries, no index {part}")
            node = node[part]
            walked[-1] = f"{walked[-1]}[{part}]"
        else:
            if not isinstance(node, dict):
                raise StudyError(key, f"{name} is not a table")
            if part not in node:
                nxt = parts[i + 1]
                node[part] = [] if isinstance(nxt, int) else {}
            node = node[part]
            walked.append(part)
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise StudyError(key, "no such array entry")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise StudyError(key, f"{'.'.join(walked)} is not a table")
        node[last] = value
    return raw


# ---- resolve ----------------------------------------------------------------------------------------
TOP_KEYS = ["title", "description", "truth", "vehicle", "site", "orbit", "simulation", "sensors", "experiment",
            "output"]
TRUTH_KEYS = ["file"]
#: What a truth file must hold (the layout of `python -m sins trajectory` and `python -m sins truth`).
TRUTH_ARRAYS = ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S")
#: LaunchVehicleParams fields that belong to another table of the study file.
_ELSEWHERE = {"site_latitude": "site.latitude", "site_longitude": "site.longitude", "site_altitude": "site.height",
              "site_azimuth": "site.azimuth", "site_geodetic": "site.geodetic", "target_altitude": "orbit.altitude",
              "cutoff_time": "orbit.cutoff_time", "gravity_model": "simulation.gravity"}
#: The unit written in a LaunchVehicleParams field's description -> the sins.sensors.UNITS dimension.
_DOC_UNIT = {"N": "force", "s": "time", "kg": "mass", "m": "length", "m^2": "area", "kg/m^3": "density",
             "-": "relative", "rad/s": "gyro_rate", "rad": "angle", "Hz": "frequency", "1/s": "inverse_time"}
SITE_KEYS = ["latitude", "longitude", "height", "azimuth", "geodetic"]
ORBIT_KEYS = ["altitude", "perigee", "apogee", "cutoff_time"]
SIM_KEYS = ["dt", "output_every", "coning_samples", "gravity", "threads", "level"]
GRAVITY = ("central", "j2", "wgs84")
SET_KEYS = ["preset", "sample_period", "gyro", "accel"]
#: Sensor-set presets -> (gyro preset, accel preset).
SET_PRESETS = {"paper_table1": ("oius1000mm", "ce1940"), "tactical_mems": ("tactical_mems", "tactical_mems")}
SENSOR_PRESETS = {"gyro": ("none", "oius1000mm", "tactical_mems"), "accel": ("none", "ce1940", "tactical_mems")}
EXPERIMENT_KEYS = ["name", "sensors", "terms", "mode", "runs", "seed"]
MODES = ("together", "each", "each_then_all")
OUTPUT_KEYS = ["directory", "tables", "figures", "paper"]
TABLES = ("experiments", "comparison")
FIGURES = ("trajectory", "sigma", "comparison")
DEFAULT_RUNS = 30
DEFAULT_SAMPLE_PERIOD = 0.005


def _vehicle_fields() -> dict[str, tuple[str, str | None]]:
    """LaunchVehicleParams fields of the [vehicle] table -> (kind, unit dimension), from the
    library's own field list and descriptions (a new C++ field appears here by itself)."""
    from . import _core

    defaults = _core.LaunchVehicleParams().to_dict()
    out: dict[str, tuple[str, str | None]] = {}
    for name, doc in _core.LaunchVehicleParams.fields().items():
        if name in _ELSEWHERE:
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


def _vehicle_value(v: Any, kind: str, dim: str | None, path: str) -> Any:
    if kind == "bool":
        return _bool(v, path)
    if kind == "int":
        return _int(v, path, 1)
    if kind == "str":
        return _str(v, path)
    if dim is None:  # a field whose unit the study does not know: SI numbers only
        dim = "relative"
    if kind == "vector":
        return _vector(v, dim, path)
    return _quantity(v, dim, path)


def _resolve_sensor(kind: str, raw: Any, set_preset: str | None, dt: float, path: str) -> dict[str, Any]:
    """One sensor triad -> every SensorErrorParams field in SI (lists for vectors/matrices)."""
    from . import _core
    from .montecarlo import _PARAM_FIELDS
    from .sensors import field_dimension, field_si

    raw = _table(raw if raw is not None else {}, path)
    preset = raw.get("preset", SET_PRESETS[set_preset][0 if kind == "gyro" else 1] if set_preset else "none")
    preset = _str(preset, f"{path}.preset", SENSOR_PRESETS[kind])
    base = {"none": _core.SensorErrorParams, "oius1000mm": lambda: _core.gyro_oius1000mm(dt),
            "ce1940": lambda: _core.accel_ce1940(dt), "tactical_mems": getattr(_core, f"{kind}_tactical_mems")}[preset]()
    p = _core.SensorErrorParams()
    for f in _PARAM_FIELDS:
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
                    raise _unknown(path, key, _sensor_field_names()) from None
                value = np.array([_quantity(x, dim, f"{kpath}[{i}]") for i, x in enumerate(value.ravel())]
                                 ).reshape(value.shape)
            elif any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in value.ravel()):
                raise StudyError(kpath, f"expected numbers or '<value> <unit>' strings, got {_show(value.tolist())}")
            else:
                value = value.astype(float)
        elif isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise StudyError(kpath, f"expected a number, a '<value> <unit>' string or 3 of them, got {_show(value)}")
        try:
            name, arr = field_si(kind, key, value, dt)
        except TypeError:
            raise _unknown(path, key, _sensor_field_names()) from None
        except ValueError as exc:
            msg = str(exc)
            if "unit" in msg or "cannot read" in msg:
                try:
                    dim = field_dimension(kind, key)
                except KeyError:
                    dim = ""
                raise StudyError(kpath, f"expected {_what(dim)}, got {_show(raw[key])}") from None
            raise StudyError(kpath, msg.split(": ", 1)[-1]) from None
        if name in seen:
            raise StudyError(kpath, f"sets {name} again (already set by {path}.{seen[name]})")
        seen[name] = key
        if not np.all(np.isfinite(arr)):
            raise StudyError(kpath, "must be finite")
        if name not in ("scale_factor", "misalignment") and np.any(arr < 0):
            raise StudyError(kpath, f"must be >= 0 (a standard deviation, time or step), got {_show(raw[key])}")
        try:
            setattr(p, name, float(arr) if arr.ndim == 0 and np.ndim(getattr(p, name)) == 0 else
                    (np.full(3, float(arr)) if arr.ndim == 0 else arr))
        except (ValueError, TypeError) as exc:
            raise StudyError(kpath, str(exc).split(": ", 1)[-1]) from None
    out: dict[str, Any] = {}
    for f in _PARAM_FIELDS:
        a = np.asarray(getattr(p, f), dtype=float)
        out[f] = a.tolist() if a.ndim else float(a)
    return out


def _sensor_field_names() -> list[str]:
    from .sensors import _ALIASES, _FIELDS

    return ["preset"] + sorted(set(_FIELDS) | set(_ALIASES))


def _load_truth(raw: Any, base: Path) -> tuple[str, dict[str, Any]]:
    """[truth] file = "…npz": the absolute path and the loaded truth (StudyError naming truth.file)."""
    from .trajectory import load_npz

    traw = _table(raw, "truth")
    _check_keys(traw, "truth", TRUTH_KEYS)
    if "file" not in traw:
        raise StudyError("truth.file", "missing: the truth .npz (from `python -m sins truth` or `trajectory`)")
    name = _str(traw["file"], "truth.file")
    path = (base / name).resolve()
    try:
        truth = load_npz(path)
    except (OSError, ValueError, KeyError) as exc:
        raise StudyError("truth.file", f"cannot read the truth {os.fspath(path)!r}: {exc}") from None
    missing = [k for k in TRUTH_ARRAYS if k not in truth]
    if missing:
        raise StudyError("truth.file", f"{os.fspath(path)!r} is not a truth file: no {', '.join(missing)}")
    t = np.asarray(truth["t"], dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise StudyError("truth.file", f"{os.fspath(path)!r}: t must be at least 2 increasing finite times")
    return os.fspath(path), truth


def truth_duration(truth: dict[str, Any]) -> float:
    """Flight time of a truth [s]: last minus first sample time."""
    t = np.asarray(truth["t"], dtype=float)
    return float(t[-1] - t[0])


def resolve(raw: dict[str, Any], base: str | os.PathLike | None = None) -> dict[str, Any]:
    """Check every key of a parsed study and return it resolved: defaults filled in, SI units,
    experiments with explicit names, sensors, runs and seeds. Idempotent
    (``resolve(loads(to_toml(r))) == r``). Raises :class:`StudyError` naming the key path.

    ``base``: the folder a relative ``truth.file`` is read from (the study file's folder; default
    the working directory); the resolved study holds the absolute path."""
    from . import _core

    raw = _table(raw, "the study")
    _check_keys(raw, "", TOP_KEYS)
    defaults = _core.LaunchVehicleParams().to_dict()
    res: dict[str, Any] = {}
    for k in ("title", "description"):
        res[k] = _str(raw.get(k, ""), k)
    if "truth" in raw:
        return _resolve_on_truth(raw, res, Path(base) if base is not None else Path.cwd())
    return _resolve_scenario(raw, res, defaults)


def _resolve_on_truth(raw: dict[str, Any], res: dict[str, Any], base: Path) -> dict[str, Any]:
    """A study on a given truth file: no [vehicle], [site], [orbit] (the file is the trajectory);
    [simulation] dt and gravity are the file's."""
    from .trajectory import truth_gravity

    for k in ("vehicle", "site", "orbit"):
        if k in raw:
            raise StudyError(k, f"not with truth.file: the trajectory comes from the file (remove [{k}])")
    path, truth = _load_truth(raw["truth"], base)
    res["truth"] = {"file": path}
    t = np.asarray(truth["t"], dtype=float)
    dt = float(truth["dt"])
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise StudyError("truth.file", f"{path!r}: the samples must be equally spaced (dt = {dt:g} s)")
    try:
        gravity = truth_gravity(truth)["gravity_model"]
    except ValueError as exc:
        raise StudyError("truth.file", str(exc)) from None
    mraw = _table(raw.get("simulation", {}), "simulation")
    for key, have in (("dt", dt), ("gravity", gravity)):
        if key in mraw:
            given = _quantity(mraw[key], "time", "simulation.dt") if key == "dt" else mraw[key]
            if given != have:
                raise StudyError(f"simulation.{key}", f"the truth file fixes it: {have!r}, got {_show(mraw[key])}")
    raw = {**raw, "simulation": {**mraw, "dt": dt, "gravity": gravity}}
    _resolve_rest(raw, res, truth_duration(truth), paper_allowed=False)
    return res


def _resolve_scenario(raw: dict[str, Any], res: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """A study of the launch-vehicle scenario: [vehicle], [site], [orbit] solved by the launch solver."""

    # [vehicle]
    vraw = _table(raw.get("vehicle", {}), "vehicle")
    fields = _vehicle_fields()
    for k in vraw:
        if k in _ELSEWHERE:
            raise StudyError(f"vehicle.{k}", f"set this in the study file as {_ELSEWHERE[k]}")
    _check_keys(vraw, "vehicle", list(fields))
    vehicle: dict[str, Any] = {}
    for name, (kind, dim) in fields.items():
        v = vraw.get(name)
        d = defaults[name]
        vehicle[name] = (_vehicle_value(v, kind, dim, f"vehicle.{name}") if v is not None else
                         (np.asarray(d, dtype=float).tolist() if kind == "vector" else d))
    res["vehicle"] = vehicle

    # [site]
    sraw = _table(raw.get("site", {}), "site")
    _check_keys(sraw, "site", SITE_KEYS)
    site = {"latitude": _quantity(sraw.get("latitude", defaults["site_latitude"]), "angle", "site.latitude"),
            "longitude": _quantity(sraw.get("longitude", defaults["site_longitude"]), "angle", "site.longitude"),
            "height": _quantity(sraw.get("height", defaults["site_altitude"]), "length", "site.height"),
            "azimuth": _quantity(sraw.get("azimuth", defaults["site_azimuth"]), "angle", "site.azimuth"),
            "geodetic": _bool(sraw.get("geodetic", defaults["site_geodetic"]), "site.geodetic")}
    if abs(site["latitude"]) > math.pi / 2:
        raise StudyError("site.latitude", f"expected an angle in [-90 deg, 90 deg], got {_show(sraw['latitude'])}")
    if abs(site["longitude"]) > 2 * math.pi:
        raise StudyError("site.longitude", f"expected an angle in [-360 deg, 360 deg], got {_show(sraw['longitude'])}")
    if abs(site["azimuth"]) > 2 * math.pi:
        raise StudyError("site.azimuth", f"expected an angle in [-360 deg, 360 deg], got {_show(sraw['azimuth'])}")
    res["site"] = site

    # [orbit]
    oraw = _table(raw.get("orbit", {}), "orbit")
    _check_keys(oraw, "orbit", ORBIT_KEYS)
    if "altitude" in oraw and ("perigee" in oraw or "apogee" in oraw):
        raise StudyError("orbit.perigee" if "perigee" in oraw else "orbit.apogee",
                         "give either orbit.altitude (circular) or orbit.perigee and orbit.apogee, not both")
    if ("perigee" in oraw) != ("apogee" in oraw):
        missing = "apogee" if "perigee" in oraw else "perigee"
        raise StudyError(f"orbit.{missing}", "missing: orbit.perigee and orbit.apogee go together")
    if "perigee" in oraw:
        hp = _quantity(oraw["perigee"], "length", "orbit.perigee")
        ha = _quantity(oraw["apogee"], "length", "orbit.apogee")
        if ha != hp:
            raise StudyError("orbit.apogee", f"the launch solver (solve_launch) targets circular orbits only: expected "
                             f"apogee = perigee ({_show(oraw['perigee'])}), got {_show(oraw['apogee'])}")
        altitude = hp
    else:
        altitude = _quantity(oraw.get("altitude", defaults["target_altitude"]), "length", "orbit.altitude")
    cutoff = _quantity(oraw.get("cutoff_time", defaults["cutoff_time"]), "time", "orbit.cutoff_time")
    if not altitude > 0:
        raise StudyError("orbit.altitude", f"expected an altitude > 0, got {_show(oraw.get('altitude', altitude))}")
    if not cutoff > 0:
        raise StudyError("orbit.cutoff_time", f"expected a time > 0, got {_show(oraw.get('cutoff_time'))}")
    res["orbit"] = {"altitude": altitude, "cutoff_time": cutoff}
    _resolve_rest(raw, res, cutoff, paper_allowed=True)

    # The scenario as a whole: the C++ configuration-time validation, reported by key path.
    try:
        params = _launch_params(res)
    except (ValueError, TypeError) as exc:  # messages start with the flat field name
        field, _, msg = str(exc).partition(": ")
        raise StudyError(_ELSEWHERE.get(field, f"vehicle.{field}"), msg or str(exc)) from None
    try:
        params.validate()
    except (ValueError, TypeError) as exc:
        field = str(exc).split(":", 1)[0]
        raise StudyError(_ELSEWHERE.get(field, f"vehicle.{field}"), "value out of range "
                         "(rejected by LaunchVehicleParams.validate; see docs/launch_vehicle.md)") from None
    if res["output"]["paper"]:
        from . import paper as _paper

        _paper.check_study(res)
    return res


def _resolve_rest(raw: dict[str, Any], res: dict[str, Any], cutoff: float, paper_allowed: bool) -> None:
    """[simulation], [sensors.*], [[experiment]], [output] into ``res`` (flight time ``cutoff`` [s])."""
    from . import _core

    defaults = _core.LaunchVehicleParams().to_dict()
    # [simulation]
    mraw = _table(raw.get("simulation", {}), "simulation")
    _check_keys(mraw, "simulation", SIM_KEYS)
    sim = {"dt": _quantity(mraw.get("dt", 0.005), "time", "simulation.dt"),
           "output_every": _quantity(mraw.get("output_every", 1.0), "time", "simulation.output_every"),
           "coning_samples": _int(mraw.get("coning_samples", 2), "simulation.coning_samples", 1, 4),
           "gravity": _str(mraw.get("gravity", defaults["gravity_model"]), "simulation.gravity", GRAVITY),
           "threads": _int(mraw.get("threads", 0), "simulation.threads", 0),
           "level": mraw.get("level", 0.95)}
    if isinstance(sim["level"], bool) or not isinstance(sim["level"], (int, float)) or not 0 < sim["level"] < 1:
        raise StudyError("simulation.level", f"expected a confidence level in (0, 1), got {_show(sim['level'])}")
    sim["level"] = float(sim["level"])
    for key in ("dt", "output_every"):
        if not sim[key] > 0:
            raise StudyError(f"simulation.{key}", f"expected a time > 0, got {_show(mraw.get(key))}")
    steps = cutoff / sim["dt"]
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise StudyError("simulation.dt", f"must divide the flight time orbit.cutoff_time = {cutoff:g} s, "
                         f"got {sim['dt']:g} s")
    stride = sim["output_every"] / sim["dt"]
    n_out = cutoff / sim["output_every"]
    if abs(stride - round(stride)) > 1e-9 * stride or round(stride) < 1:
        raise StudyError("simulation.output_every", f"must be a multiple of simulation.dt = {sim['dt']:g} s, "
                         f"got {sim['output_every']:g} s")
    if abs(n_out - round(n_out)) > 1e-9 * max(n_out, 1.0) or round(n_out) < 1:
        raise StudyError("simulation.output_every", f"must divide the flight time {cutoff:g} s, "
                         f"got {sim['output_every']:g} s")
    res["simulation"] = sim

    # [sensors.NAME]
    sets_raw = _table(raw.get("sensors", {}), "sensors")
    if not sets_raw:
        sets_raw = {"paper": {"preset": "paper_table1"}}
    sets: dict[str, Any] = {}
    for name, sraw_ in sets_raw.items():
        path = f"sensors.{name}"
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_-]*$", name):
            raise StudyError(path, "a sensor-set name must be letters, digits, '_' or '-'")
        s = _table(sraw_, path)
        _check_keys(s, path, SET_KEYS)
        preset = _str(s["preset"], f"{path}.preset", tuple(SET_PRESETS)) if "preset" in s else None
        period = _quantity(s.get("sample_period", DEFAULT_SAMPLE_PERIOD), "time", f"{path}.sample_period")
        if not period > 0:
            raise StudyError(f"{path}.sample_period", f"expected a time > 0, got {_show(s.get('sample_period'))}")
        sets[name] = {"sample_period": period,
                      "gyro": _resolve_sensor("gyro", s.get("gyro"), preset, period, f"{path}.gyro"),
                      "accel": _resolve_sensor("accel", s.get("accel"), preset, period, f"{path}.accel")}
    res["sensors"] = sets

    # [[experiment]]
    exps_raw = raw.get("experiment", [{"terms": "all", "mode": "each_then_all"}])
    if not isinstance(exps_raw, list) or not exps_raw:
        raise StudyError("experiment", "expected one or more [[experiment]] tables")
    known_terms = list(_sensor_term_names())
    exps = []
    names: set[str] = set()
    for i, e in enumerate(exps_raw):
        path = f"experiment[{i}]"
        e = _table(e, path)
        _check_keys(e, path, EXPERIMENT_KEYS)
        if "sensors" in e:
            sname = _str(e["sensors"], f"{path}.sensors")
            if sname not in sets:
                raise StudyError(f"{path}.sensors", f"no sensor set {sname!r}; defined: {', '.join(sets)}")
        elif len(sets) == 1:
            sname = next(iter(sets))
        else:
            raise StudyError(f"{path}.sensors", f"missing: which sensor set ({', '.join(sets)})")
        terms_raw = e.get("terms", "all")
        if isinstance(terms_raw, str):
            if terms_raw not in ("all", "none"):
                raise StudyError(f"{path}.terms", f"expected a list of term names, \"all\" or \"none\", got "
                                 f"{_show(terms_raw)}")
            terms: Any = terms_raw if terms_raw == "all" else []
        elif isinstance(terms_raw, list):
            terms = []
            for j, t in enumerate(terms_raw):
                if not isinstance(t, str):
                    raise StudyError(f"{path}.terms[{j}]", f"expected a term name, got {_show(t)}")
                if t not in known_terms:
                    close = difflib.get_close_matches(t, known_terms, n=1, cutoff=0.6)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise StudyError(f"{path}.terms[{j}]", f"unknown error term {_show(t)}{hint}; known: "
                                     f"{', '.join(known_terms)}")
                if t in terms:
                    raise StudyError(f"{path}.terms[{j}]", f"term {_show(t)} listed twice")
                terms.append(t)
        else:
            raise StudyError(f"{path}.terms", f"expected a list of term names, \"all\" or \"none\", got {_show(terms_raw)}")
        mode = _str(e.get("mode", "together"), f"{path}.mode", MODES)
        if mode != "together" and terms == []:
            raise StudyError(f"{path}.mode", f"{mode!r} needs terms (got none)")
        runs = _int(e.get("runs", DEFAULT_RUNS), f"{path}.runs", 2)
        seed = _int(e.get("seed", 1), f"{path}.seed", 0)
        default_name = sname if mode != "together" else (
            f"{sname}:" + ("all" if terms == "all" else "+".join(terms) if terms else "ideal"))
        name = _str(e.get("name", default_name), f"{path}.name")
        if not name or name in names:
            raise StudyError(f"{path}.name", f"experiment names must be unique and not empty, got {_show(name)}")
        names.add(name)
        exps.append({"name": name, "sensors": sname, "terms": terms, "mode": mode, "runs": runs, "seed": seed})
    res["experiment"] = exps

    # [output]
    outraw = _table(raw.get("output", {}), "output")
    _check_keys(outraw, "output", OUTPUT_KEYS)
    out = {"directory": _str(outraw.get("directory", "out/study"), "output.directory"),
           "tables": _choice_list(outraw.get("tables", list(TABLES)), "output.tables", TABLES),
           "figures": _choice_list(outraw.get("figures", list(FIGURES)), "output.figures", FIGURES),
           "paper": _bool(outraw.get("paper", False), "output.paper")}
    if not out["directory"]:
        raise StudyError("output.directory", "expected a folder name, got an empty string")
    res["output"] = out

    if out["paper"] and not paper_allowed:
        raise StudyError("output.paper", "the paper's outputs are made of the launch-vehicle scenario, not of "
                         "truth.file")


def _choice_list(v: Any, path: str, choices: tuple[str, ...]) -> list[str]:
    if not isinstance(v, list):
        raise StudyError(path, f"expected a list of {', '.join(map(repr, choices))}, got {_show(v)}")
    out = []
    for i, x in enumerate(v):
        out.append(_str(x, f"{path}[{i}]", choices))
    return out


def _launch_overrides(res: dict[str, Any]) -> dict[str, Any]:
    """The resolved study as LaunchVehicleParams fields (SI)."""
    o: dict[str, Any] = {k: (np.asarray(v, dtype=float) if isinstance(v, list) else v)
                         for k, v in res["vehicle"].items()}
    s = res["site"]
    o.update(site_latitude=s["latitude"], site_longitude=s["longitude"], site_altitude=s["height"],
             site_azimuth=s["azimuth"], site_geodetic=s["geodetic"], target_altitude=res["orbit"]["altitude"],
             cutoff_time=res["orbit"]["cutoff_time"], gravity_model=res["simulation"]["gravity"])
    return o


def _launch_params(res: dict[str, Any]):
    from . import _core

    return _core.LaunchVehicleParams(**_launch_overrides(res))


# ---- TOML writer (the resolved study) ---------------------------------------------------------------
def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write the non-finite number {v!r}")
        return repr(v)  # shortest round-trip form: read back bit for bit
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    return k if re.match(r"^[A-Za-z0-9_-]+$", k) else json.dumps(k, ensure_ascii=False)


def _toml_table(lines: list[str], header: str, d: dict[str, Any], array: bool = False) -> None:
    scalars = {k: v for k, v in d.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in d.items() if isinstance(v, dict)}
    if header and (scalars or not tables or array):
        lines.append(f"[[{header}]]" if array else f"[{header}]")
    for k, v in scalars.items():
        lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    if scalars or (header and not tables):
        lines.append("")
    for k, v in tables.items():
        _toml_table(lines, f"{header}.{_toml_key(k)}" if header else _toml_key(k), v)


def to_toml(res: dict[str, Any]) -> str:
    """The resolved study as TOML text (floats in their shortest round-trip form, so that reading
    it back gives the same numbers bit for bit)."""
    lines = ["# The resolved study (sins.study): every default filled in, every quantity in SI",
             "# (m, s, rad, kg, N; sensors as SensorErrorParams fields). `python -m sins study` on this",
             "# file reproduces the outputs of the run that wrote it bit for bit.", ""]
    top = {k: v for k, v in res.items() if not isinstance(v, (dict, list))}
    for k, v in top.items():
        lines.append(f"{k} = {_toml_value(v)}")
    lines.append("")
    for k, v in res.items():
        if isinstance(v, dict):
            _toml_table(lines, k, v)
    for e in res.get("experiment", []):
        _toml_table(lines, "experiment", e, array=True)
    return "\n".join(lines).rstrip() + "\n"


# ---- plan -------------------------------------------------------------------------------------------
@dataclasses.dataclass
class Experiment:
    """One expanded experiment: a sensor set and the error terms switched on."""

    name: str
    sensors: str
    terms: tuple[str, ...]
    runs: int
    seed: int


@dataclasses.dataclass
class Plan:
    """What :func:`run` will do: the solved truth, the sensors, the expanded experiments."""

    resolved: dict[str, Any]
    truth: dict[str, Any]
    sensors: dict[str, tuple[Any, Any]]            # set name -> (gyro, accel) SensorErrorParams
    experiments: list[Experiment]
    budgets: dict[str, Any]                        # set name -> sins.ErrorBudget (comparison) or absent
    active: dict[str, tuple[str, ...]]             # set name -> terms with a non-zero effect
    steps: int                                     # IMU samples of the truth
    seconds: dict[str, float] = dataclasses.field(default_factory=dict)
    calibration: dict[str, float] = dataclasses.field(default_factory=dict)

    def table(self) -> str:
        """The plan as text: experiments × runs × steps, and the time estimate when calibrated."""
        r = self.resolved
        if "truth" in r:
            where = (f"trajectory: {self.steps} steps of {r['simulation']['dt']:g} s over "
                     f"{truth_duration(self.truth):g} s from the truth file {r['truth']['file']}")
        else:
            where = (f"trajectory: {self.steps} steps of {r['simulation']['dt']:g} s to cutoff at "
                     f"{r['orbit']['cutoff_time']:g} s, orbit {r['orbit']['altitude'] / 1e3:g} km "
                     f"(solved: payload {self.truth['solution']['payload_mass']:.1f} kg, inclination "
                     f"{self.truth['solution']['orbit_inclination_deg']:.2f} deg)")
        lines = [f"study: {r['title'] or '(untitled)'}", where,
                 f"{'experiment':<34} {'sensors':<14} {'terms':>5} {'runs':>5} {'run-steps':>12} {'estimate':>9}"]
        total_rs, total_s = 0, 0.0
        per = self.calibration.get("seconds_per_run_step")
        for e in self.experiments:
            rs = e.runs * self.steps
            total_rs += rs
            est = self._estimate(e)
            total_s += est
            lines.append(f"{e.name:<34} {e.sensors:<14} {len(e.terms):>5} {e.runs:>5} {rs:>12d} "
                         + (f"{est:>8.2f}s" if per is not None else f"{'?':>9}"))
        n_b = len(self.budgets) if self.budgets else sum(1 for _ in self._budget_sets())
        lines.append(f"{len(self.experiments)} experiments, {total_rs} run-steps"
                     + (f", {n_b} covariance budget(s)" if n_b else ""))
        if per is not None:
            total_s += n_b * self.calibration.get("seconds_per_budget", 0.0)
            lines.append(f"estimated computing time: {total_s:.1f} s, plus writing the files (the trajectory solved in "
                         f"{self.seconds.get('trajectory', math.nan):.2f} s; calibrated on {self.calibration['runs']} runs: "
                         f"{per * 1e9:.0f} ns per run-step with one term, "
                         f"{self.calibration['seconds_per_run_step_all'] * 1e9:.0f} ns with all, on "
                         f"{self.calibration['threads']} thread(s), "
                         f"covariance {self.calibration.get('seconds_per_covariance', 0.0):.2f} s)")
        return "\n".join(lines)

    def _estimate(self, e: Experiment) -> float:
        per = self.calibration.get("seconds_per_run_step")
        if per is None:
            return math.nan
        c = self.calibration
        m, n_all = len(e.terms), max(2, int(c.get("terms", 2)))
        per_m = per + (c.get("seconds_per_run_step_all", per) - per) * max(0, m - 1) / (n_all - 1)
        # One covariance per experiment of several modelled terms; the one-term experiments of a
        # sensor set share one error budget (run_plan), counted with the first of them.
        mod = _modelled(e.terms)
        first_single = next((x for x in self.experiments
                             if x.sensors == e.sensors and len(_modelled(x.terms)) == 1), None)
        cov = c.get("seconds_per_covariance", 0.0) if mod and (len(mod) > 1 or first_single is e) else 0.0
        return e.runs * self.steps * per_m + cov

    def _budget_sets(self) -> list[str]:
        if "comparison" not in self.resolved["output"]["tables"] and \
                "comparison" not in self.resolved["output"]["figures"]:
            return []
        return list(dict.fromkeys(e.sensors for e in self.experiments if e.terms))


def _modelled(terms: tuple[str, ...]) -> tuple[str, ...]:
    """The subset of ``terms`` the linear covariance analysis models (sins.budget.MODELLED_TERMS)."""
    from .budget import MODELLED_TERMS

    return tuple(t for t in terms if t in MODELLED_TERMS)


def _sensor_objects(d: dict[str, Any]):
    from .sensors import sensor_params

    return (sensor_params("gyro", **d["gyro"]), sensor_params("accel", **d["accel"]))


def _gravity(truth: dict[str, Any]) -> dict[str, Any]:
    from .trajectory import truth_gravity

    return truth_gravity(truth)


def plan(res: dict[str, Any], truth: dict[str, Any] | None = None) -> Plan:
    """Solve the trajectory and expand the experiments of a resolved study (nothing written).

    An unreachable orbit (or any scenario the solver refuses) is a :class:`StudyError` naming the
    key path (``orbit.altitude``, ``vehicle.stage2_thrust``, ...).
    """
    from . import _core
    from .budget import MODELLED_TERMS, error_budget
    from .trajectory import launch_vehicle_trajectory

    seconds: dict[str, float] = {}
    t0 = time.perf_counter()
    if truth is None and "truth" in res:
        truth = _load_truth(res["truth"], Path.cwd())[1]
    elif truth is None:
        try:
            truth = launch_vehicle_trajectory(dt=res["simulation"]["dt"], **_launch_overrides(res))
        except (ValueError, TypeError) as exc:
            field, _, msg = str(exc).partition(": ")
            path = _ELSEWHERE.get(field, f"vehicle.{field}" if field in _vehicle_fields() else field)
            raise StudyError(path, f"the launch solver cannot fly this scenario: {msg or exc}") from None
    seconds["trajectory"] = time.perf_counter() - t0
    sensors = {name: _sensor_objects(d) for name, d in res["sensors"].items()}
    all_terms = _sensor_term_names()
    sim = res["simulation"]
    grav = _gravity(truth)
    # Which terms of each set have an effect: the covariance budget over the modelled terms
    # (non-zero σ at cutoff); a term the covariance does not model counts as active when the
    # sensor field named like its kind (e.g. `quantization`) is non-zero.
    used = list(dict.fromkeys(e["sensors"] for e in res["experiment"]))
    need_budget = [s for s in used if any(e["sensors"] == s and (e["terms"] == "all" and e["mode"] != "together")
                                          for e in res["experiment"])]
    wants_comparison = "comparison" in res["output"]["tables"] or "comparison" in res["output"]["figures"]
    if wants_comparison:
        need_budget = list(dict.fromkeys(need_budget + [e["sensors"] for e in res["experiment"] if e["terms"]]))
    budgets: dict[str, Any] = {}
    active: dict[str, tuple[str, ...]] = {}
    t0 = time.perf_counter()
    for s in need_budget:
        g, a = sensors[s]
        modelled = tuple(t for t in all_terms if t in MODELLED_TERMS)
        b = error_budget(truth, gyro=g, accel=a, terms=modelled, output_every=sim["output_every"], **grav)
        budgets[s] = b
        act = []
        for t in all_terms:
            if t in b.contributions:
                c = b.contributions[t]
                if any(float(np.max(getattr(c, f"rms_{k}")[-1])) > 0 for k in ("R_B", "V_B", "phi_B")):
                    act.append(t)
            else:
                sensor, kind = t.split(".", 1) if "." in t else (t, t)
                p = {"gyro": g, "accel": a}.get(sensor)
                if p is not None and hasattr(p, kind) and np.any(np.asarray(getattr(p, kind)) != 0):
                    act.append(t)
        active[s] = tuple(act)
    seconds["budgets"] = time.perf_counter() - t0
    exps: list[Experiment] = []
    for e in res["experiment"]:
        terms = tuple(active[e["sensors"]]) if e["terms"] == "all" and e["mode"] != "together" else (
            all_terms if e["terms"] == "all" else tuple(e["terms"]))
        if e["mode"] == "together":
            exps.append(Experiment(e["name"], e["sensors"], terms, e["runs"], e["seed"]))
            continue
        for t in terms:
            exps.append(Experiment(f"{e['name']}:{t}", e["sensors"], (t,), e["runs"], e["seed"]))
        if e["mode"] == "each_then_all":
            exps.append(Experiment(f"{e['name']}:all", e["sensors"], terms, e["runs"], e["seed"]))
    names = [e.name for e in exps]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise StudyError("experiment", f"two experiments expand to the same name {dup!r}; give them distinct names")
    steps = int(np.asarray(truth["t"]).size - 1)
    return Plan(res, truth, sensors, exps, budgets if wants_comparison else {}, active, steps, seconds)


def calibrate(p: Plan, runs: int = 8) -> dict[str, float]:
    """Time two short Monte Carlo runs (``runs`` realizations over the first tenth of the flight:
    two blocks of four, so two threads are busy as in the study), one with a single term and one
    with every term, and one covariance; store the rates in ``p.calibration`` for
    :meth:`Plan.table` (an experiment of m terms is estimated between the two, linearly in m)."""
    from . import _core, covariance, monte_carlo

    sim = p.resolved["simulation"]
    n = p.steps
    k = max(12, (n // 10) // 12 * 12)  # a multiple of every coning_samples (1..4): one output at its end
    # The first k samples, as a truth of their own (the output step must divide it: one output).
    cut = {key: np.asarray(p.truth[key])[: k + 1] for key in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S")}
    cut.update({key: np.asarray(p.truth[key])[:k] for key in ("dtheta_S", "dv_S")})
    cut["dt"] = p.truth["dt"]
    grav = _gravity(p.truth)
    g, a = next(iter(p.sensors.values()))
    t_span = float(cut["t"][-1] - cut["t"][0])
    all_terms = _sensor_term_names()
    per = {}
    for label, terms in (("one", all_terms[:1]), ("all", all_terms)):
        best = math.inf
        for _ in range(2):  # the faster of two: the first call of a process pays for its warm-up
            t0 = time.perf_counter()
            monte_carlo(cut, gyro=g, accel=a, terms=terms, runs=runs, seed=0, threads=sim["threads"],
                        output_every=t_span, coning_samples=sim["coning_samples"], progress=False, **grav)
            best = min(best, time.perf_counter() - t0)
        per[label] = best / (runs * k)
    t0 = time.perf_counter()
    covariance(p.truth, gyro=g, accel=a, terms=all_terms[:1], output_every=sim["output_every"], **grav)
    cov = time.perf_counter() - t0
    p.calibration = {"runs": runs, "threads": sim["threads"] or (os.cpu_count() or 1),
                     "seconds_per_run_step": per["one"], "seconds_per_run_step_all": per["all"],
                     "terms": len(all_terms), "seconds_per_covariance": cov, "seconds_per_budget": 4.0 * cov}
    return p.calibration


# ---- run --------------------------------------------------------------------------------------------
@dataclasses.dataclass
class ExperimentResult:
    """One experiment's Monte Carlo and covariance statistics (SI: m, m/s, rad)."""

    experiment: Experiment
    t: np.ndarray                                  # output times [s]
    stats: dict[str, dict[str, np.ndarray]]        # quantity -> sins.stats.vector_error_statistics
    runs_x: dict[str, np.ndarray]                  # quantity -> (runs, n_out, 3)
    mc: Any                                        # sins.MonteCarloResult
    cov: Any | None                                # sins.budget.CovarianceResult of the modelled terms
    cov_axis: dict[str, np.ndarray] | None         # quantity -> pooled per-axis covariance RMS (n_out,)
    seconds: float


@dataclasses.dataclass
class StudyResult:
    plan: Plan
    experiments: dict[str, ExperimentResult]
    timings: dict[str, float]


def _cov_axis(cov: Any) -> dict[str, np.ndarray]:
    """Pooled per-axis RMS(t) = sqrt(mean over axes of σ_i² + mean_i²) (what the MC per-axis RMS estimates)."""
    out = {}
    for q, k in (("R", "R_B"), ("V", "V_B"), ("theta", "phi_B")):
        s = np.asarray(getattr(cov, f"rms_{k}"), dtype=float)
        out[q] = np.sqrt(np.mean(s * s, axis=1))
    return out


def run_plan(p: Plan, progress: bool = True,
             on_result: Callable[[str, ExperimentResult], None] | None = None) -> StudyResult:
    """Run every experiment of the plan: Monte Carlo (same seed → bit-identical, any thread count)
    beside the linear covariance of the terms it models. A tqdm bar over experiments, one over runs.
    ``on_result(name, result)`` is called as each experiment is done (e.g. to start its figures)."""
    from tqdm.auto import tqdm

    from . import covariance, error_budget, monte_carlo
    from . import stats as _stats

    sim = p.resolved["simulation"]
    grav = _gravity(p.truth)
    # The covariance of an experiment of one modelled term is that term's contribution to an error
    # budget (the terms are independent): one budget per sensor set serves all its one-term
    # experiments in one pass (sins.error_budget, the windowed route of docs/covariance.md §3.2),
    # at the cost of about one joint propagation. Experiments of several terms use the joint
    # sins.covariance (the independent route; tests hold the two to round-off).
    single: dict[str, set[str]] = {}
    for e in p.experiments:
        mod = _modelled(e.terms)
        if len(mod) == 1:
            single.setdefault(e.sensors, set()).add(mod[0])
    single_cov: dict[str, dict[str, Any]] = {}

    def experiment_covariance(e: Experiment, mod: tuple[str, ...]) -> Any:
        g, a = p.sensors[e.sensors]
        if len(mod) != 1:
            return covariance(p.truth, gyro=g, accel=a, terms=mod, output_every=sim["output_every"],
                              store_covariance=True, **grav)
        if e.sensors not in single_cov:  # contributions by term name, whatever the order given
            single_cov[e.sensors] = error_budget(p.truth, gyro=g, accel=a, terms=sorted(single[e.sensors]),
                                                 output_every=sim["output_every"], store_covariance=True,
                                                 **grav).contributions
        return single_cov[e.sensors][mod[0]]

    out: dict[str, ExperimentResult] = {}
    timings = dict(p.seconds)
    t_all = time.perf_counter()
    bar_e = tqdm(total=len(p.experiments), desc="experiments", unit="exp", disable=not progress,
                 file=sys.stderr, dynamic_ncols=True, position=0)
    bar_r = tqdm(total=sum(e.runs for e in p.experiments), desc="runs", unit="run", disable=not progress,
                 file=sys.stderr, dynamic_ncols=True, position=1, leave=False)
    try:
        for e in p.experiments:
            t0 = time.perf_counter()
            bar_e.set_postfix_str(e.name)
            g, a = p.sensors[e.sensors]
            done0 = bar_r.n

            def tick(done: int, _total: int, _base: int = done0) -> bool:
                bar_r.update(_base + done - bar_r.n)
                return True

            res = monte_carlo(p.truth, gyro=g, accel=a, terms=e.terms, runs=e.runs, seed=e.seed,
                              threads=sim["threads"], output_every=sim["output_every"], keep_runs=True,
                              progress=False, coning_samples=sim["coning_samples"],
                              callback=tick if progress else None, **grav)
            runs_x = {q: np.asarray(getattr(res, attr), dtype=float) for q, attr in _MC_ATTR.items()}
            st = {q: _stats.vector_error_statistics(x, sim["level"]) for q, x in runs_x.items()}
            mod = _modelled(e.terms)
            cov = cov_axis = None
            if mod:
                cov = experiment_covariance(e, mod)
                cov_axis = _cov_axis(cov)
            out[e.name] = ExperimentResult(e, np.asarray(res.t, dtype=float), st, runs_x, res, cov, cov_axis,
                                           time.perf_counter() - t0)
            timings[e.name] = out[e.name].seconds
            bar_e.update(1)
            if on_result is not None:
                on_result(e.name, out[e.name])
    finally:
        bar_r.close()
        bar_e.close()
    timings["experiments"] = time.perf_counter() - t_all
    return StudyResult(p, out, timings)


# ---- tables -----------------------------------------------------------------------------------------
def experiment_rows(r: StudyResult) -> list[dict[str, Any]]:
    """One row per experiment at cutoff (the last output), table units (m, m/s, deg)."""
    rows = []
    for name, x in r.experiments.items():
        e = x.experiment
        row: dict[str, Any] = {"experiment": name, "sensors": e.sensors, "terms": "+".join(e.terms) or "none",
                               "runs": e.runs, "seed": e.seed, "t_s": float(x.t[-1])}
        for q, (_unit, scale, _sym) in QUANTITIES.items():
            u = _UNIT_SUFFIX[q]
            st = x.stats[q]
            axis = float(st["rms_axis"][-1]) * scale
            # An error identical in every run (round-off: an accelerometer term's attitude, the
            # ideal mode) has no sampling distribution: its interval collapses to the value (as
            # in the paper's tables, sins.report).
            deterministic = float(st["std"][-1]) * scale <= 1e-6 * axis
            row[f"{q}_axis_{u}"] = axis
            row[f"{q}_axis_lo_{u}"] = axis if deterministic else float(st["rms_axis_lo"][-1]) * scale
            row[f"{q}_axis_hi_{u}"] = axis if deterministic else float(st["rms_axis_hi"][-1]) * scale
            row[f"{q}_deterministic"] = deterministic
            row[f"{q}_3d_{u}"] = float(st["rms3d"][-1]) * scale
            row[f"{q}_cov_axis_{u}"] = float(x.cov_axis[q][-1]) * scale if x.cov_axis is not None else math.nan
            row[f"{q}_cov_3d_{u}"] = math.sqrt(3.0) * row[f"{q}_cov_axis_{u}"]
        rows.append(row)
    return rows


def comparison_rows(r: StudyResult) -> list[dict[str, Any]]:
    """One row per sensor set at cutoff: the covariance 3-D RMS σ_R, σ_V, σ_θ of all its terms
    together (the error budget's root-sum-square), the Monte Carlo 3-D RMS of its all-terms
    experiment when there is one, and the dominant term of each quantity with its share of the
    variance."""
    rows = []
    for s, b in r.plan.budgets.items():
        active = r.plan.active.get(s, ())
        row: dict[str, Any] = {"sensors": s, "terms": "+".join(active)}
        together = [x for x in r.experiments.values()
                    if x.experiment.sensors == s and active and set(active) <= set(x.experiment.terms)]
        mc = together[-1] if together else None
        row["mc_experiment"] = mc.experiment.name if mc else ""
        for q, key in (("R", "R_B"), ("V", "V_B"), ("theta", "phi_B")):
            unit, scale, _sym = QUANTITIES[q]
            u = _UNIT_SUFFIX[q]
            var = {t: float(np.sum(np.asarray(getattr(c, f"rms_{key}"))[-1] ** 2)) for t, c in b.contributions.items()}
            total = float(np.sqrt(np.sum(np.asarray(getattr(b.total, f"rms_{key}"))[-1] ** 2)))
            row[f"{q}_cov_3d_{u}"] = total * scale
            row[f"{q}_mc_3d_{u}"] = float(mc.stats[q]["rms3d"][-1]) * scale if mc else math.nan
            dom = max(var, key=lambda t: var[t]) if var else ""
            row[f"{q}_dominant"] = dom
            row[f"{q}_dominant_share"] = var[dom] / sum(var.values()) if var and sum(var.values()) > 0 else math.nan
        rows.append(row)
    return rows


def _g(v: float, digits: int = 4) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}g}"


def experiments_markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| experiment | sensors | runs | σ_R per-axis [m] (95 % CI) | cov | σ_V per-axis [m/s] (95 % CI) | cov "
             "| σ_θ per-axis [deg] (95 % CI) | cov |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = [f"`{r['experiment']}`", r["sensors"], str(r["runs"])]
        for q in QUANTITIES:
            u = _UNIT_SUFFIX[q]
            ci = ("(same in every run)" if r[f"{q}_deterministic"] else
                  f"[{_g(r[f'{q}_axis_lo_{u}'], 3)}, {_g(r[f'{q}_axis_hi_{u}'], 3)}]")
            cells += [f"{_g(r[f'{q}_axis_{u}'])} {ci}", _g(r[f"{q}_cov_axis_{u}"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| sensor set | σ_R 3-D [m] | σ_V 3-D [m/s] | σ_θ 3-D [deg] | dominant in R | dominant in V "
             "| dominant in θ |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = [r["sensors"]]
        for q in QUANTITIES:
            u = _UNIT_SUFFIX[q]
            mc = r[f"{q}_mc_3d_{u}"]
            cells.append(_g(r[f"{q}_cov_3d_{u}"]) + (f" (MC {_g(mc)})" if not math.isnan(mc) else ""))
        for q in QUANTITIES:
            share = r[f"{q}_dominant_share"]
            cells.append(f"`{r[f'{q}_dominant']}` ({share * 100:.0f} %)" if r[f"{q}_dominant"] else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# ---- figures ----------------------------------------------------------------------------------------
def _figure(rows: int, cols: int, size: tuple[float, float], **adjust: float):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(**{"left": 0.07, "right": 0.98, "bottom": 0.14, "top": 0.84, "wspace": 0.3, **adjust})
    return fig, axes


def figure_sigma(r: StudyResult):
    """σ(t) of every experiment, one row per sensor set: Monte Carlo per-axis RMS (solid) and
    covariance (dashed, the terms it models)."""
    import matplotlib

    sets = list(dict.fromkeys(x.experiment.sensors for x in r.experiments.values()))
    n = len(sets)
    height = 3.3 * n + 0.9
    fig, axes = _figure(n, 3, (15, height), left=0.06, right=0.8, bottom=0.45 / height, top=1.0 - 0.6 / height,
                        hspace=0.35)
    cmap = matplotlib.colormaps["tab20"]
    for i, s in enumerate(sets):
        xs = [x for x in r.experiments.values() if x.experiment.sensors == s]
        for j, x in enumerate(xs):
            color = cmap(j % 20)
            label = "+".join(x.experiment.terms) if 0 < len(x.experiment.terms) <= 2 else (
                f"{len(x.experiment.terms)} terms together" if x.experiment.terms else "ideal (no term)")
            for ax, (q, (_unit, scale, _sym)) in zip(axes[i], QUANTITIES.items()):
                y = x.stats[q]["rms_axis"] * scale
                ax.plot(x.t[1:], y[1:], color=color, lw=1.2, label=f"{x.experiment.name.split(':')[-1]}: {label}"
                        if ":" not in x.experiment.name else label)
                if x.cov_axis is not None:
                    ax.plot(x.t[1:], x.cov_axis[q][1:] * scale, color=color, lw=0.9, ls="--")
        for ax, (q, (unit, _s, sym)) in zip(axes[i], QUANTITIES.items()):
            ax.set_yscale("log")
            ax.set_ylabel(f"{sym} per-axis RMS [{unit}]")
            ax.set_title(f"sensor set {s!r}", fontsize=9)
            ax.grid(True, alpha=0.3)
            if i == n - 1:
                ax.set_xlabel("t [s]")
        axes[i, 2].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=7, frameon=False)
    fig.suptitle("σ(t) per experiment — Monte Carlo (solid), linear covariance (dashed)", fontsize=10)
    return fig


def figure_comparison(rows: list[dict[str, Any]]):
    """Per quantity, one bar per sensor set: covariance 3-D RMS at cutoff, Monte Carlo diamond, the
    dominant term written on the bar."""
    fig, axes = _figure(1, 3, (13, 4.2), bottom=0.1, top=0.86)
    x = np.arange(len(rows))
    for ax, (q, (unit, _s, sym)) in zip(axes[0], QUANTITIES.items()):
        u = _UNIT_SUFFIX[q]
        vals = np.array([r[f"{q}_cov_3d_{u}"] for r in rows])
        mcs = np.array([r[f"{q}_mc_3d_{u}"] for r in rows])
        ax.bar(x, vals, color="tab:blue", alpha=0.7, label="covariance")
        if np.any(np.isfinite(mcs)):
            ax.plot(x, mcs, "D", color="tab:red", ms=7, label="Monte Carlo")
        for xi, r, v, m in zip(x, rows, vals, mcs):
            if r[f"{q}_dominant"] and v > 0:
                top = max(v, m) if np.isfinite(m) else v
                ax.annotate(f"{r[f'{q}_dominant']}\n{r[f'{q}_dominant_share'] * 100:.0f} %", (xi, top * 1.15),
                            textcoords="offset points", xytext=(0, 3), ha="center", fontsize=7)
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels([r["sensors"] for r in rows], fontsize=8)
        ax.set_ylabel(f"{sym} 3-D RMS at cutoff [{unit}]")
        ax.grid(True, axis="y", alpha=0.3)
        lo, hi = np.nanmin(np.r_[vals, mcs][np.r_[vals, mcs] > 0]), np.nanmax(np.r_[vals, mcs])
        ax.set_ylim(lo / 3, hi * 8)
    axes[0, 0].legend(fontsize=8, loc="upper left")
    fig.suptitle("Sensor sets compared at cutoff: all terms together (bar: covariance, ◆: Monte Carlo), "
                 "dominant term and its share of the variance", fontsize=10)
    return fig


# ---- write ------------------------------------------------------------------------------------------
def _npz_payload(r: StudyResult) -> dict[str, np.ndarray]:
    d: dict[str, np.ndarray] = {}
    for name, x in r.experiments.items():
        d[f"{name}.t"] = x.t
        for q in QUANTITIES:
            for s, arr in x.stats[q].items():
                d[f"{name}.{q}.{s}"] = np.asarray(arr)
            if x.cov_axis is not None:
                d[f"{name}.{q}.cov_axis"] = x.cov_axis[q]
    for s, b in r.plan.budgets.items():
        d[f"budget.{s}.t"] = np.asarray(b.total.t)
        for t, c in list(b.contributions.items()) + [("total", b.total)]:
            for key in ("R_B", "V_B", "phi_B"):
                d[f"budget.{s}.{t}.rms_{key}"] = np.asarray(getattr(c, f"rms_{key}"))
    return d


def write(r: StudyResult, out: str | os.PathLike, paper_job: Any = None) -> list[str]:
    """Write the study's outputs into ``out`` (created at write time, atomic files); returns the
    file names. ``paper_job`` (a :class:`sins.paper.PaperJob`) adds the seed paper's outputs."""
    from . import cli
    from . import report as _report

    res = r.plan.resolved
    outp = cli.make_output_dir(out, "--out")
    files: list[str] = []
    report_name = "report.md"
    if paper_job is not None:
        files += _report.write_all(paper_job, outp, traj=r.plan.truth)
        report_name = "study.md"
    rows = experiment_rows(r)
    comp = comparison_rows(r)
    tables, figures = res["output"]["tables"], res["output"]["figures"]
    if "experiments" in tables:
        cli.write_csv(outp / "experiments.csv", rows)
        _write_text(outp / "experiments.md", experiments_markdown(rows))
        files += ["experiments.csv", "experiments.md"]
    if "comparison" in tables and comp:
        cli.write_csv(outp / "comparison.csv", comp)
        _write_text(outp / "comparison.md", comparison_markdown(comp))
        files += ["comparison.csv", "comparison.md"]
    figs: dict[str, str] = {}
    if "trajectory" in figures and paper_job is None:  # the paper job draws it already
        from .trajectory import plot_trajectory

        plot_trajectory(r.plan.truth, outp / "fig_trajectory.png")
        figs["trajectory"] = "fig_trajectory.png"
    if "sigma" in figures:
        cli.save_figure(figure_sigma(r), outp / "fig_sigma.png")
        figs["sigma"] = "fig_sigma.png"
    if "comparison" in figures and comp:
        cli.save_figure(figure_comparison(comp), outp / "fig_comparison.png")
        figs["comparison"] = "fig_comparison.png"
    files += list(figs.values())
    cli.save_npz(outp / "study_results.npz", **_npz_payload(r))
    files.append("study_results.npz")
    _write_text(outp / "resolved.toml", to_toml(res))
    files.append("resolved.toml")
    files += [report_name, "study.json"]
    _write_text(outp / report_name, report_markdown(r, rows, comp, figs, files))
    payload = {"title": res["title"], "experiments": rows, "comparison": comp, "timings_s": r.timings,
               "solution": {k: v for k, v in r.plan.truth["solution"].items()}, "files": files,
               "active_terms": {s: list(t) for s, t in r.plan.active.items()}}
    _write_text(outp / "study.json", json.dumps(payload, indent=2, ensure_ascii=False, default=_json_default))
    return files


def _json_default(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


def _write_text(path: Path, text: str) -> None:
    from . import cli

    with cli.atomic_write(path, "w") as fh:
        fh.write(text)


def report_markdown(r: StudyResult, rows: list[dict[str, Any]], comp: list[dict[str, Any]], figs: dict[str, str],
                    files: list[str]) -> str:
    res = r.plan.resolved
    sim = res["simulation"]
    if "truth" in res:
        scenario = [f"- truth: the file `{res['truth']['file']}`, {truth_duration(r.plan.truth):g} s "
                    f"(its own trajectory: no launch solution);"]
    else:
        sol = r.plan.truth["solution"]
        s, o = res["site"], res["orbit"]
        scenario = [
            f"- site: latitude {math.degrees(s['latitude']):.4g}°, longitude {math.degrees(s['longitude']):.4g}°, "
            f"height {s['height']:g} m, azimuth {math.degrees(s['azimuth']):.4g}° "
            f"({'WGS 84 geodetic' if s['geodetic'] else 'spherical, geocentric'} site);",
            f"- target: circular orbit at {o['altitude'] / 1e3:g} km, cutoff at {o['cutoff_time']:g} s; reached "
            f"h = {sol['orbit_altitude'] / 1e3:.3f} km, e = {sol['orbit_eccentricity']:.2e}, inclination "
            f"{sol['orbit_inclination_deg']:.3f}°, payload {sol['payload_mass']:.1f} kg, lift-off mass "
            f"{sol['liftoff_mass'] / 1e3:.2f} t, max axial load {sol['max_axial_load_g']:.2f} g;"]
    L = [f"# {res['title'] or 'Study'}", ""]
    if res["description"]:
        L += [res["description"], ""]
    L += ["Reproduce: `python -m sins study resolved.toml` (the resolved study beside this report: every default "
          "filled in, SI units; docs/studies.md).", "",
          "## Scenario", "", *scenario,
          f"- simulation: step {sim['dt']:g} s ({r.plan.steps} steps), outputs every {sim['output_every']:g} s, "
          f"{sim['coning_samples']} coning sample(s), gravity {sim['gravity']}, "
          f"{int(round(sim['level'] * 100))} % intervals.", "",
          "## Experiments at cutoff", "",
          "Monte Carlo per-axis RMS with its chi-square interval, beside the linear covariance (`cov`, the terms "
          "it models; n/a for quantization alone or the ideal mode).", "", experiments_markdown(rows)]
    if comp:
        L += ["## Sensor sets compared", "",
              "All of a set's active terms together at cutoff: the covariance error budget's root-sum-square "
              "(3-D RMS), the Monte Carlo 3-D RMS of the set's all-terms experiment when there is one, and the "
              "term that dominates each quantity with its share of the variance.", "", comparison_markdown(comp)]
    for key, title in (("comparison", "comparison"), ("sigma", "σ(t) per experiment"), ("trajectory", "trajectory")):
        if key in figs:
            L += [f"![{title}]({figs[key]})", ""]
    L += ["## Timings", "", ", ".join(f"{k} {v:.2f} s" for k, v in r.timings.items()), "", "## Files", ""]
    L += [f"- `{f}`" for f in files]
    return "\n".join(L) + "\n"


# ---- command line -----------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``python -m sins study``."""
    from . import cli

    parser.add_argument("file", type=cli.input_file, help="the study file (TOML, see docs/studies.md)")
    parser.add_argument("--out", default=None, type=cli.output_dir,
                        help="output folder (default: the file's output.directory)")
    parser.add_argument("--runs", type=cli.int_at_least(2), default=None,
                        help="Monte Carlo runs of every experiment that has error terms (overrides the file)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE", dest="set",
                        help="override a key of the file, e.g. --set vehicle.stage2_thrust=\"120 kN\" "
                             "(repeatable; same checks as the file)")
    parser.add_argument("--dry-run", action="store_true", dest="dry_run",
                        help="validate, solve the trajectory, print the plan and a time estimate; write nothing")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")


def prepare(file: str | os.PathLike, sets: list[str] = (), runs: int | None = None,
            out: str | os.PathLike | None = None) -> dict[str, Any]:
    """Parse, apply ``--set``/``--runs``/``--out`` and resolve (nothing run, nothing written)."""
    raw = load(file)
    for item in sets:
        apply_set(raw, item)
    res = resolve(raw, base=Path(file).parent)
    if runs is not None:
        for e in res["experiment"]:
            if e["terms"]:
                e["runs"] = int(runs)
    if out is not None:
        res["output"]["directory"] = os.fspath(out)
    return res


def validate(args: argparse.Namespace) -> None:
    """Everything the file says, checked before any work (errors name the key path)."""
    from . import cli

    args.resolved = prepare(args.file, args.set, args.runs, args.out)
    if not args.dry_run:
        cli.check_output_dir(args.resolved["output"]["directory"], "output.directory")


def execute(res: dict[str, Any], progress: bool = True, write_outputs: bool = True) -> tuple[StudyResult, list[str]]:
    """Plan, run and write a resolved study; returns the result and the files written."""
    t0 = time.perf_counter()
    p = plan(res)
    r = run_plan(p, progress=progress)
    files: list[str] = []
    job = None
    if res["output"]["paper"]:
        from . import paper as _paper

        job = _paper.job_from_study(r)
    r.timings["compute"] = time.perf_counter() - t0
    if write_outputs:
        files = write(r, res["output"]["directory"], paper_job=job)
        if job is not None:
            from . import report as _report

            _report.write_run_json(job, res["output"]["directory"])
            files.append("run.json")
    r.timings["total"] = time.perf_counter() - t0
    return r, files


def run(args: argparse.Namespace) -> int:
    """Entry point of ``python -m sins study`` (errors: the one handler of sins.cli)."""
    res = args.resolved
    if args.dry_run:
        p = plan(res)
        calibrate(p)
        print(p.table())
        print("dry run: nothing written")
        return 0
    r, files = execute(res, progress=not args.no_progress)
    print(comparison_markdown(comparison_rows(r)) if r.plan.budgets else experiments_markdown(experiment_rows(r)))
    print(f"wrote {len(files)} files into {res['output']['directory']}: {', '.join(files)}")
    print(f"wall time {r.timings['total']:.1f} s")
    return 0
