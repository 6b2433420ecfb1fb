"""Stage 1 of a study, the file (docs/studies.md): its keys, the value checks every stage uses
(:class:`StudyError` names the key path), parsing (:func:`load`, :func:`loads`, the ``--set``
overrides :func:`apply_set`) and the TOML writer of the resolved study (:func:`to_toml`)."""
from __future__ import annotations

import difflib
import json
import math
import os
import re
import sys
from pathlib import Path
from typing import Any

from .. import _core
from .. import closed_loop as _closed_loop

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = [
    "StudyError", "bundled", "load", "loads", "apply_set", "to_toml", "sensor_term_names", "show", "unknown_key",
    "table_of", "check_keys", "as_bool", "as_int", "as_str", "choice_list",
    "TOP_KEYS", "TRUTH_KEYS", "TRUTH_ARRAYS", "SITE_KEYS", "ORBIT_KEYS", "SIM_KEYS", "GRAVITY", "SET_KEYS",
    "SET_PRESETS", "SENSOR_PRESETS", "CALIBRATION_KEYS", "CALIBRATION_LAYOUTS", "CALIBRATION_DWELL", "EXPERIMENT_KEYS", "MODES", "VEHICLE_TERMS", "GNSS_KEYS", "GNSS_DEFAULTS", "OUTPUT_KEYS", "TABLES", "FIGURES",
    "DEFAULT_RUNS", "DEFAULT_SAMPLE_PERIOD",
]


class StudyError(ValueError):
    """A bad study file: ``StudyError("vehicle.stage2_thrust", 'expected a force like "120 kN", ...')``."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}" if path else message)
        self.path = path


def sensor_term_names() -> tuple[str, ...]:
    """The sensor error terms of sins.term_names() (gyro.*, accel.*): a study's experiments switch
    sensor terms; the init.* terms need init= / alignment= settings a study file does not carry yet."""
    return tuple(t for t in _core.term_names() if not t.startswith("init."))


def show(v: Any) -> str:
    """A value as the user wrote it (TOML-ish)."""
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, dict):
        return "a table"
    return repr(v)


def unknown_key(path: str, key: str, known: list[str]) -> StudyError:
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return StudyError(f"{path}.{key}" if path else key,
                      f"unknown key{hint}; expected one of: {', '.join(known)}")


def table_of(v: Any, path: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise StudyError(path, f"expected a table ([{path}]), got {show(v)}")
    return v


def check_keys(d: dict[str, Any], path: str, known: list[str]) -> None:
    for k in d:
        if k not in known:
            raise unknown_key(path, k, known)


def as_bool(v: Any, path: str) -> bool:
    if not isinstance(v, bool):
        raise StudyError(path, f"expected true or false, got {show(v)}")
    return v


def as_int(v: Any, path: str, low: int, high: int | None = None) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise StudyError(path, f"expected an integer >= {low}, got {show(v)}")
    if v < low or (high is not None and v > high):
        rng = f"in {low}..{high}" if high is not None else f">= {low}"
        raise StudyError(path, f"expected an integer {rng}, got {v}")
    return v


def as_str(v: Any, path: str, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(v, str):
        what = f"one of {', '.join(map(repr, choices))}" if choices else "a string"
        raise StudyError(path, f"expected {what}, got {show(v)}")
    if choices is not None and v not in choices:
        close = difflib.get_close_matches(v, choices, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise StudyError(path, f"expected one of {', '.join(map(repr, choices))}, got {show(v)}{hint}")
    return v


def choice_list(v: Any, path: str, choices: tuple[str, ...]) -> list[str]:
    if not isinstance(v, list):
        raise StudyError(path, f"expected a list of {', '.join(map(repr, choices))}, got {show(v)}")
    out = []
    for i, x in enumerate(v):
        out.append(as_str(x, f"{path}[{i}]", choices))
    return out



# ---- the keys of a study file ----------------------------------------------------------------
TOP_KEYS = ["title", "description", "truth", "vehicle", "site", "orbit", "simulation", "gnss", "sensors", "experiment",
            "output"]
TRUTH_KEYS = ["file"]
#: What a truth file must hold (the layout of `python -m sins trajectory` and `python -m sins truth`).
TRUTH_ARRAYS = ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S")
SITE_KEYS = ["latitude", "longitude", "height", "azimuth", "geodetic"]
ORBIT_KEYS = ["altitude", "perigee", "apogee", "cutoff_time"]
SIM_KEYS = ["dt", "output_every", "coning_samples", "gravity", "threads", "level"]
GRAVITY = ("central", "j2", "wgs84")
SET_KEYS = ["preset", "sample_period", "gyro", "accel", "calibration"]
#: The optional [sensors.NAME.calibration] table: the set flies as calibrated by this plan (docs/studies.md).
CALIBRATION_KEYS = ["plan", "dwell"]
#: The plan layouts a calibration may name (sins.calibration_flight.LAYOUTS), besides a plan file.
CALIBRATION_LAYOUTS = ("six", "twelve", "eighteen")
#: The dwell per position of a layout without ``dwell`` [s] (the calibrate command's default).
CALIBRATION_DWELL = 60.0
#: Sensor-set presets -> (gyro preset, accel preset).
SET_PRESETS = {"paper_table1": ("oius1000mm", "ce1940"), "tactical_mems": ("tactical_mems", "tactical_mems")}
SENSOR_PRESETS = {"gyro": ("none", "oius1000mm", "tactical_mems"), "accel": ("none", "ce1940", "tactical_mems")}
EXPERIMENT_KEYS = ["name", "sensors", "terms", "mode", "runs", "seed"]
MODES = ("together", "each", "each_then_all", "closed_loop")
#: The vehicle dispersion terms a ``mode = "closed_loop"`` experiment may also switch on.
VEHICLE_TERMS = _closed_loop.VEHICLE_TERMS
#: The optional [gnss] table: with it every experiment runs GNSS-aided (docs/studies.md).
GNSS_KEYS = ["rate", "sigma_position", "sigma_velocity", "latency", "outages", "gain"]
#: Defaults of [gnss] (SI): the fixes' white σ per NED axis, their latency (the `montecarlo` command's).
GNSS_DEFAULTS = {"sigma_position": 3.0, "sigma_velocity": 0.1, "latency": 0.0}
OUTPUT_KEYS = ["directory", "tables", "figures", "paper"]
TABLES = ("experiments", "comparison")
FIGURES = ("trajectory", "sigma", "comparison")
DEFAULT_RUNS = 30
DEFAULT_SAMPLE_PERIOD = 0.005



# ---- parse ------------------------------------------------------------------------------------------
def bundled(name: str) -> Path:
    """A study shipped with the package (``paper.toml``, ...; examples/studies/ links to them)."""
    return Path(__file__).resolve().parent.parent / "data" / "studies" / name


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
