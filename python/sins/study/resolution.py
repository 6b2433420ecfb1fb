"""Stage 2 of a study, resolve (:func:`resolve`): every key of the parsed file checked (an unknown key
is an error, not ignored), defaults filled in, quantities in SI (:mod:`sins.study.units`);
:func:`prepare` is parse + ``--set``/``--runs``/``--out`` + resolve, nothing run or written."""
from __future__ import annotations

import difflib
import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .. import calibration as _cal
from ..aiding import GAINS
from ..calibration_flight import LAYOUTS, plan_parameters
from ..sensors import PARAM_FIELDS, sensor_params
from ..seed_paper import PAPER_SET, paper_study_problem
from ..trajectory import load_npz, truth_base_frame, truth_gravity
from .schema import (CALIBRATION_DWELL, CALIBRATION_KEYS, CALIBRATION_LAYOUTS, DEFAULT_RUNS, DEFAULT_SAMPLE_PERIOD, EXPERIMENT_KEYS, FIGURES, GNSS_DEFAULTS, GNSS_KEYS, GRAVITY,
                     MODES, ORBIT_KEYS, OUTPUT_KEYS, SET_KEYS, SET_PRESETS, SIM_KEYS, SITE_KEYS, TABLES, TOP_KEYS, TRUTH_ARRAYS,
                     TRUTH_KEYS, VEHICLE_TERMS, StudyError, apply_set, as_bool, as_int, as_str, check_keys, choice_list, load,
                     sensor_term_names, show, table_of)
from .units import ELSEWHERE, quantity, resolve_sensor, vehicle_fields, vehicle_value

__all__ = ["resolve", "prepare", "load_truth", "truth_duration", "launch_overrides", "launch_params", "resolve_gnss",
           "aided_unmodelled", "resolve_calibration", "calibration_plan", "set_objects", "target_orbit", "orbit_text"]


def load_truth(raw: Any, base: Path) -> tuple[str, dict[str, Any]]:
    """[truth] file = "…npz": the absolute path and the loaded truth (StudyError naming truth.file)."""
    traw = table_of(raw, "truth")
    check_keys(traw, "truth", TRUTH_KEYS)
    if "file" not in traw:
        raise StudyError("truth.file", "missing: the truth .npz (from `python -m sins truth` or `trajectory`)")
    name = as_str(traw["file"], "truth.file")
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
    raw = table_of(raw, "the study")
    check_keys(raw, "", TOP_KEYS)
    defaults = _core.LaunchVehicleParams().to_dict()
    res: dict[str, Any] = {}
    for k in ("title", "description"):
        res[k] = as_str(raw.get(k, ""), k)
    if "truth" in raw:
        return _resolve_on_truth(raw, res, Path(base) if base is not None else Path.cwd())
    return _resolve_scenario(raw, res, defaults, Path(base) if base is not None else Path.cwd())


def _resolve_on_truth(raw: dict[str, Any], res: dict[str, Any], base: Path) -> dict[str, Any]:
    """A study on a given truth file: no [vehicle], [site], [orbit] (the file is the trajectory);
    [simulation] dt and gravity are the file's."""
    for k in ("vehicle", "site", "orbit"):
        if k in raw:
            raise StudyError(k, f"not with truth.file: the trajectory comes from the file (remove [{k}])")
    path, truth = load_truth(raw["truth"], base)
    res["truth"] = {"file": path}
    t = np.asarray(truth["t"], dtype=float)
    dt = float(truth["dt"])
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise StudyError("truth.file", f"{path!r}: the samples must be equally spaced (dt = {dt:g} s)")
    try:
        gravity = truth_gravity(truth)["gravity_model"]
    except ValueError as exc:
        raise StudyError("truth.file", str(exc)) from None
    mraw = table_of(raw.get("simulation", {}), "simulation")
    for key, have in (("dt", dt), ("gravity", gravity)):
        if key in mraw:
            given = quantity(mraw[key], "time", "simulation.dt") if key == "dt" else mraw[key]
            if given != have:
                raise StudyError(f"simulation.{key}", f"the truth file fixes it: {have!r}, got {show(mraw[key])}")
    raw = {**raw, "simulation": {**mraw, "dt": dt, "gravity": gravity}}
    _resolve_rest(raw, res, truth_duration(truth), paper_allowed=False, t_start=float(t[0]), base=base)
    if "gnss" in res:
        try:
            truth_base_frame(truth)
        except ValueError as exc:
            raise StudyError("gnss", f"the fixes need the truth's Earth-referenced base frame: {exc}") from None
    return res


def _resolve_scenario(raw: dict[str, Any], res: dict[str, Any], defaults: dict[str, Any], base: Path) -> dict[str, Any]:
    """A study of the launch-vehicle scenario: [vehicle], [site], [orbit] solved by the launch solver."""

    # [vehicle]
    vraw = table_of(raw.get("vehicle", {}), "vehicle")
    fields = vehicle_fields()
    for k in vraw:
        if k in ELSEWHERE:
            raise StudyError(f"vehicle.{k}", f"set this in the study file as {ELSEWHERE[k]}")
    check_keys(vraw, "vehicle", list(fields))
    vehicle: dict[str, Any] = {}
    for name, (kind, dim) in fields.items():
        v = vraw.get(name)
        d = defaults[name]
        vehicle[name] = (vehicle_value(v, kind, dim, f"vehicle.{name}") if v is not None else
                         (np.asarray(d, dtype=float).tolist() if kind == "vector" else d))
    res["vehicle"] = vehicle

    # [site]
    sraw = table_of(raw.get("site", {}), "site")
    check_keys(sraw, "site", SITE_KEYS)
    site = {"latitude": quantity(sraw.get("latitude", defaults["site_latitude"]), "angle", "site.latitude"),
            "longitude": quantity(sraw.get("longitude", defaults["site_longitude"]), "angle", "site.longitude"),
            "height": quantity(sraw.get("height", defaults["site_altitude"]), "length", "site.height"),
            "azimuth": quantity(sraw.get("azimuth", defaults["site_azimuth"]), "angle", "site.azimuth"),
            "geodetic": as_bool(sraw.get("geodetic", defaults["site_geodetic"]), "site.geodetic")}
    if abs(site["latitude"]) > math.pi / 2:
        raise StudyError("site.latitude", f"expected an angle in [-90 deg, 90 deg], got {show(sraw['latitude'])}")
    if abs(site["longitude"]) > 2 * math.pi:
        raise StudyError("site.longitude", f"expected an angle in [-360 deg, 360 deg], got {show(sraw['longitude'])}")
    if abs(site["azimuth"]) > 2 * math.pi:
        raise StudyError("site.azimuth", f"expected an angle in [-360 deg, 360 deg], got {show(sraw['azimuth'])}")
    res["site"] = site

    # [orbit]
    oraw = table_of(raw.get("orbit", {}), "orbit")
    check_keys(oraw, "orbit", ORBIT_KEYS)
    if "altitude" in oraw and ("perigee" in oraw or "apogee" in oraw):
        raise StudyError("orbit.perigee" if "perigee" in oraw else "orbit.apogee",
                         "give either orbit.altitude (circular) or orbit.perigee and orbit.apogee, not both")
    if ("perigee" in oraw) != ("apogee" in oraw):
        missing = "apogee" if "perigee" in oraw else "perigee"
        raise StudyError(f"orbit.{missing}", "missing: orbit.perigee and orbit.apogee go together")
    # perigee = apogee is the circular target (the solver's original residual); perigee < apogee an
    # elliptic one inserted at perigee (LaunchVehicleParams.target_apogee_altitude).
    elliptic = False
    if "perigee" in oraw:
        hp = quantity(oraw["perigee"], "length", "orbit.perigee")
        ha = quantity(oraw["apogee"], "length", "orbit.apogee")
        if not hp > 0:
            raise StudyError("orbit.perigee", f"expected an altitude > 0, got {show(oraw['perigee'])}")
        if not ha >= hp:
            raise StudyError("orbit.apogee", f"expected an apogee at or above the perigee ({show(oraw['perigee'])}), "
                             f"got {show(oraw['apogee'])}")
        altitude, elliptic = hp, ha != hp
    else:
        altitude = quantity(oraw.get("altitude", defaults["target_altitude"]), "length", "orbit.altitude")
    cutoff = quantity(oraw.get("cutoff_time", defaults["cutoff_time"]), "time", "orbit.cutoff_time")
    if not altitude > 0:
        raise StudyError("orbit.altitude", f"expected an altitude > 0, got {show(oraw.get('altitude', altitude))}")
    if not cutoff > 0:
        raise StudyError("orbit.cutoff_time", f"expected a time > 0, got {show(oraw.get('cutoff_time'))}")
    # The resolved table is itself a valid [orbit] (resolved.toml is read back).
    res["orbit"] = ({"perigee": hp, "apogee": ha, "cutoff_time": cutoff} if elliptic
                    else {"altitude": altitude, "cutoff_time": cutoff})
    _resolve_rest(raw, res, cutoff, paper_allowed=True, base=base)

    # The scenario as a whole: the C++ configuration-time validation, reported by key path.
    try:
        params = launch_params(res)
    except (ValueError, TypeError) as exc:  # messages start with the flat field name
        field, _, msg = str(exc).partition(": ")
        raise StudyError(ELSEWHERE.get(field, f"vehicle.{field}"), msg or str(exc)) from None
    try:
        params.validate()
    except (ValueError, TypeError) as exc:
        field = str(exc).split(":", 1)[0]
        raise StudyError(ELSEWHERE.get(field, f"vehicle.{field}"), "value out of range "
                         "(rejected by LaunchVehicleParams.validate; see docs/launch_vehicle.md)") from None
    if res["output"]["paper"]:
        problem = paper_study_problem(res)
        if problem is not None:
            raise StudyError("output.paper", problem)
    return res


def _resolve_rest(raw: dict[str, Any], res: dict[str, Any], cutoff: float, paper_allowed: bool,
                  t_start: float = 0.0, base: Path | None = None) -> None:
    """[simulation], [gnss], [sensors.*], [[experiment]], [output] into ``res`` (flight time ``cutoff``
    [s] from the truth's first time ``t_start`` [s]; a relative calibration plan file read from ``base``)."""
    defaults = _core.LaunchVehicleParams().to_dict()
    # [simulation]
    mraw = table_of(raw.get("simulation", {}), "simulation")
    check_keys(mraw, "simulation", SIM_KEYS)
    sim = {"dt": quantity(mraw.get("dt", 0.005), "time", "simulation.dt"),
           "output_every": quantity(mraw.get("output_every", 1.0), "time", "simulation.output_every"),
           "coning_samples": as_int(mraw.get("coning_samples", 2), "simulation.coning_samples", 1, 4),
           "gravity": as_str(mraw.get("gravity", defaults["gravity_model"]), "simulation.gravity", GRAVITY),
           "threads": as_int(mraw.get("threads", 0), "simulation.threads", 0),
           "level": mraw.get("level", 0.95)}
    if isinstance(sim["level"], bool) or not isinstance(sim["level"], (int, float)) or not 0 < sim["level"] < 1:
        raise StudyError("simulation.level", f"expected a confidence level in (0, 1), got {show(sim['level'])}")
    sim["level"] = float(sim["level"])
    for key in ("dt", "output_every"):
        if not sim[key] > 0:
            raise StudyError(f"simulation.{key}", f"expected a time > 0, got {show(mraw.get(key))}")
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
    sets_raw = table_of(raw.get("sensors", {}), "sensors")
    if not sets_raw:
        sets_raw = {"paper": {"preset": "paper_table1"}}
    sets: dict[str, Any] = {}
    for name, sraw_ in sets_raw.items():
        path = f"sensors.{name}"
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_-]*$", name):
            raise StudyError(path, "a sensor-set name must be letters, digits, '_' or '-'")
        s = table_of(sraw_, path)
        check_keys(s, path, SET_KEYS)
        preset = as_str(s["preset"], f"{path}.preset", tuple(SET_PRESETS)) if "preset" in s else None
        period = quantity(s.get("sample_period", DEFAULT_SAMPLE_PERIOD), "time", f"{path}.sample_period")
        if not period > 0:
            raise StudyError(f"{path}.sample_period", f"expected a time > 0, got {show(s.get('sample_period'))}")
        sets[name] = {"sample_period": period,
                      "gyro": resolve_sensor("gyro", s.get("gyro"), preset, period, f"{path}.gyro"),
                      "accel": resolve_sensor("accel", s.get("accel"), preset, period, f"{path}.accel")}
        if "calibration" in s:
            sets[name]["calibration"] = resolve_calibration(s["calibration"], f"{path}.calibration",
                                                            base if base is not None else Path.cwd())
            set_objects(sets[name], path)  # the calibration computed once now: its refusals by key path
    res["sensors"] = sets

    # [[experiment]]
    exps_raw = raw.get("experiment", [{"terms": "all", "mode": "each_then_all"}])
    if not isinstance(exps_raw, list) or not exps_raw:
        raise StudyError("experiment", "expected one or more [[experiment]] tables")
    known_terms = list(sensor_term_names())
    exps = []
    closed = [i for i, e in enumerate(exps_raw) if isinstance(e, dict) and e.get("mode") == "closed_loop"]
    names: set[str] = set()
    for i, e in enumerate(exps_raw):
        path = f"experiment[{i}]"
        e = table_of(e, path)
        check_keys(e, path, EXPERIMENT_KEYS)
        if "sensors" in e:
            sname = as_str(e["sensors"], f"{path}.sensors")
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
                                 f"{show(terms_raw)}")
            terms: Any = terms_raw if terms_raw == "all" else []
        elif isinstance(terms_raw, list):
            terms = []
            for j, t in enumerate(terms_raw):
                if not isinstance(t, str):
                    raise StudyError(f"{path}.terms[{j}]", f"expected a term name, got {show(t)}")
                if t in VEHICLE_TERMS:
                    if i not in closed:
                        raise StudyError(f"{path}.terms[{j}]", f"{show(t)} is a vehicle dispersion: it needs "
                                         'mode = "closed_loop"')
                elif t not in known_terms:
                    close = difflib.get_close_matches(t, known_terms, n=1, cutoff=0.6)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise StudyError(f"{path}.terms[{j}]", f"unknown error term {show(t)}{hint}; known: "
                                     f"{', '.join(known_terms)}")
                if t in terms:
                    raise StudyError(f"{path}.terms[{j}]", f"term {show(t)} listed twice")
                terms.append(t)
        else:
            raise StudyError(f"{path}.terms", f"expected a list of term names, \"all\" or \"none\", got {show(terms_raw)}")
        mode = as_str(e.get("mode", "together"), f"{path}.mode", MODES)
        if mode != "together" and terms == []:
            raise StudyError(f"{path}.mode", f"{mode!r} needs terms (got none)")
        if mode == "closed_loop" and "truth" in raw:
            raise StudyError(f"{path}.mode", '"closed_loop" flies the launch vehicle of [vehicle], [site] and [orbit], '
                             "not truth.file")
        if mode == "closed_loop" and "gnss" in raw:
            raise StudyError(f"{path}.mode", '"closed_loop" guides on the free-inertial navigation: not with [gnss]')
        runs = as_int(e.get("runs", DEFAULT_RUNS), f"{path}.runs", 2)
        seed = as_int(e.get("seed", 1), f"{path}.seed", 0)
        default_name = f"{sname}:closed_loop" if mode == "closed_loop" else sname if mode != "together" else (
            f"{sname}:" + ("all" if terms == "all" else "+".join(terms) if terms else "ideal"))
        name = as_str(e.get("name", default_name), f"{path}.name")
        if not name or name in names:
            raise StudyError(f"{path}.name", f"experiment names must be unique and not empty, got {show(name)}")
        names.add(name)
        exps.append({"name": name, "sensors": sname, "terms": terms, "mode": mode, "runs": runs, "seed": seed})
    res["experiment"] = exps

    # [output]
    outraw = table_of(raw.get("output", {}), "output")
    check_keys(outraw, "output", OUTPUT_KEYS)
    out = {"directory": as_str(outraw.get("directory", "out/study"), "output.directory"),
           "tables": choice_list(outraw.get("tables", list(TABLES)), "output.tables", TABLES),
           "figures": choice_list(outraw.get("figures", list(FIGURES)), "output.figures", FIGURES),
           "paper": as_bool(outraw.get("paper", False), "output.paper")}
    if not out["directory"]:
        raise StudyError("output.directory", "expected a folder name, got an empty string")
    res["output"] = out

    if out["paper"] and not paper_allowed:
        raise StudyError("output.paper", "the paper's outputs are made of the launch-vehicle scenario, not of "
                         "truth.file")
    if out["paper"] and "calibration" in sets.get(PAPER_SET, {}):
        raise StudyError(f"sensors.{PAPER_SET}.calibration", "not with output.paper: the paper's Tables 2-3 are of the "
                         "IMU as it comes (the paper report's §11 flies it calibrated)")

    # [gnss]: after the experiments, whose terms the aided covariance must model
    if "gnss" in raw:
        res["gnss"] = resolve_gnss(raw["gnss"], t_start, cutoff)
        if out["paper"]:
            raise StudyError("output.paper", "the paper's outputs are free-inertial: not with [gnss]")
        flown = {n: _fields(set_objects(d, f"sensors.{n}")) for n, d in sets.items()}  # calibrated where asked
        for i, e in enumerate(exps):
            terms = sensor_term_names() if e["terms"] == "all" else e["terms"]
            for j, t in enumerate(terms):
                why = aided_unmodelled(t, flown[e["sensors"]], f"sensors.{e['sensors']}")
                if why:
                    path = f"experiment[{i}].terms" + ("" if e["terms"] == "all" else f"[{j}]")
                    raise StudyError(path, f"experiment {e['name']!r}: the term {t!r} ({why}) is not modelled by the "
                                     "aided covariance of [gnss] (sins.aided_covariance); leave it out of the terms")


def resolve_calibration(raw: Any, path: str, base: Path) -> dict[str, Any]:
    """[sensors.NAME.calibration] resolved: ``plan`` a layout (:data:`CALIBRATION_LAYOUTS`) or a plan
    file (docs/calibration.md §7; relative to ``base``, kept as an absolute path) and ``dwell`` [s] per
    position (a layout's: default :data:`CALIBRATION_DWELL`; a plan file's: the default of the positions
    without their own, none if not given). The file is read now: its errors name ``path.plan``."""
    c = table_of(raw, path)
    check_keys(c, path, CALIBRATION_KEYS)
    if "plan" not in c:
        raise StudyError(f"{path}.plan", f"missing: one of {', '.join(map(repr, CALIBRATION_LAYOUTS))} or a plan "
                         "file \"FILE.toml\"")
    plan = as_str(c["plan"], f"{path}.plan")
    out: dict[str, Any] = {}
    if "dwell" in c:
        d = c["dwell"]
        try:
            dwell = quantity(d, "time", f"{path}.dwell")
        except StudyError:
            raise StudyError(f"{path}.dwell", f'expected a time like "60 s", got {show(d)}') from None
        if not (math.isfinite(dwell) and dwell > 0):
            raise StudyError(f"{path}.dwell", f"expected a time > 0, got {show(d)}")
    else:
        dwell = None
    if plan in CALIBRATION_LAYOUTS:
        out["plan"] = plan
        out["dwell"] = float(CALIBRATION_DWELL if dwell is None else dwell)
        return out
    if not plan.endswith(".toml"):
        close = difflib.get_close_matches(plan, CALIBRATION_LAYOUTS, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise StudyError(f"{path}.plan", f"expected one of {', '.join(map(repr, CALIBRATION_LAYOUTS))} or a plan file "
                         f"\"FILE.toml\", got {show(plan)}{hint}")
    out["plan"] = os.fspath((base / plan).resolve())
    if dwell is not None:
        out["dwell"] = float(dwell)
    calibration_plan(out, path)  # read it now
    return out


def calibration_plan(cal: dict[str, Any], path: str = "calibration") -> _cal.PlanFile:
    """The plan of a resolved calibration (:func:`resolve_calibration`) with its site and fixture
    errors (a layout: the default site, no fixture errors). StudyError naming ``path.plan``."""
    if cal["plan"] in CALIBRATION_LAYOUTS:
        return _cal.PlanFile(LAYOUTS[cal["plan"]](float(cal["dwell"])), _cal.Site(), _cal.FixtureErrors())
    try:
        return _cal.load_plan(cal["plan"], cal.get("dwell"))
    except ValueError as exc:
        raise StudyError(f"{path}.plan", str(exc)) from None


def set_objects(d: dict[str, Any], path: str = "sensors"):
    """A resolved sensor set as the (gyro, accel) SensorErrorParams it flies: as given, or — with a
    ``calibration`` — :func:`sins.calibration.calibrated` of them by its plan, sampled at the set's
    ``sample_period``, estimating the groups of :func:`sins.calibration_flight.plan_parameters`, or
    those of the plan file's ``[parameters]`` when it has one (e.g. the gyro's g_sensitivity) — the
    residual set ``python -m sins calibrate`` writes. StudyError naming ``path.calibration.*``."""
    g, a = sensor_params("gyro", **d["gyro"]), sensor_params("accel", **d["accel"])
    if "calibration" not in d:
        return g, a
    cpath = f"{path}.calibration"
    pf = calibration_plan(d["calibration"], cpath)
    gp, ap = plan_parameters(pf.plan)
    if pf.parameters is not None:  # the file's [parameters], as the calibrate command takes them
        gp, ap = pf.parameters["gyro"], pf.parameters["accel"]
    try:
        return _cal.calibrated(g, a, pf.plan, pf.site, float(d["sample_period"]), pf.fixture_errors, gp, ap)
    except ValueError as exc:
        msg = str(exc)
        key = "dwell" if msg.startswith("dt:") else "plan"
        raise StudyError(f"{cpath}.{key}", f"{msg.split(': ', 1)[-1]} (the set's sample_period)"
                         if key == "dwell" else msg) from None


def _fields(objects) -> dict[str, Any]:
    """(gyro, accel) SensorErrorParams as the resolved field dicts aided_unmodelled reads."""
    return {name: {f: np.asarray(getattr(p, f), dtype=float).tolist() for f in PARAM_FIELDS}
            for name, p in zip(("gyro", "accel"), objects)}


def resolve_gnss(raw: Any, t_start: float, duration: float) -> dict[str, Any]:
    """The [gnss] table in SI: ``rate`` [Hz], ``sigma_position`` [m], ``sigma_velocity`` [m/s],
    ``latency`` [s], ``outages`` ([start, end] [s] inside the truth's span [t_start, t_start +
    duration], start < end, sorted and not overlapping), ``gain``. StudyError naming the key."""
    g = table_of(raw, "gnss")
    check_keys(g, "gnss", GNSS_KEYS)
    if "rate" not in g:
        raise StudyError("gnss.rate", 'missing: the fix rate, e.g. rate = "1 Hz"')

    def positive(key: str, dim: str, words: str) -> float:
        v = g.get(key, GNSS_DEFAULTS.get(key))
        try:
            x = quantity(v, dim, f"gnss.{key}")
        except StudyError:
            raise StudyError(f"gnss.{key}", f"expected {words}, got {show(v)}") from None
        if not x > 0:
            raise StudyError(f"gnss.{key}", f"expected {words} > 0, got {show(v)}")
        return x

    out = {"rate": positive("rate", "frequency", 'a frequency like "1 Hz"'),
           "sigma_position": positive("sigma_position", "length", 'a length like "3 m"'),
           "sigma_velocity": positive("sigma_velocity", "accel_quantum", 'a velocity like "0.1 m/s"')}
    if out["rate"] * duration >= 1e7:
        raise StudyError("gnss.rate", f"more than 1e7 fixes over the {duration:g} s flight, got {show(g['rate'])}")
    lat = g.get("latency", GNSS_DEFAULTS["latency"])
    try:
        out["latency"] = quantity(lat, "time", "gnss.latency")
    except StudyError:
        raise StudyError("gnss.latency", f'expected a time like "0.2 s", got {show(lat)}') from None
    if out["latency"] < 0:
        raise StudyError("gnss.latency", f"expected a time >= 0, got {show(lat)}")
    t_end = t_start + duration
    windows_raw = g.get("outages", [])
    if not isinstance(windows_raw, list):
        raise StudyError("gnss.outages", f'expected a list of [start, end] times like [["100 s", "160 s"]], '
                         f"got {show(windows_raw)}")
    if len(windows_raw) > 16:
        raise StudyError("gnss.outages", f"at most 16 windows (the library's GnssErrorParams), got {len(windows_raw)}")
    windows: list[list[float]] = []
    for k, w in enumerate(windows_raw):
        path = f"gnss.outages[{k}]"
        if not isinstance(w, list) or len(w) != 2:
            raise StudyError(path, f'expected [start, end] like ["100 s", "160 s"], got {show(w)}')
        a, b = (quantity(x, "time", f"{path}[{m}]") for m, x in enumerate(w))
        if not a < b:
            raise StudyError(path, f"expected start < end, got {show(w)}")
        if a < t_start or b > t_end:
            raise StudyError(path, f"must lie inside the truth's span [{t_start:g} s, {t_end:g} s], got {show(w)}")
        if windows and a < windows[-1][1]:
            raise StudyError(path, f"the windows must be sorted and not overlap: starts at {a:g} s, before the end "
                             f"{windows[-1][1]:g} s of gnss.outages[{k - 1}]")
        windows.append([a, b])
    out["outages"] = windows
    out["gain"] = as_str(g.get("gain", GAINS[0]), "gnss.gain", GAINS)
    return out


#: Sensor fields a term switches on that the aided covariance does not model (refused when not zero).
_AIDED_UNMODELLED = {"quantization": ("quantization",), "misalignment": ("misalignment", "misalignment_sigma"),
                     "scale_factor": ("scale_factor",), "g_sensitivity": ("g_sensitivity", "g_sensitivity_sigma")}


def aided_unmodelled(term: str, sensors: dict[str, Any], path: str) -> str:
    """Why the aided covariance cannot model ``term`` of a resolved sensor set (its non-zero field,
    ``path.gyro.misalignment_sigma = ...``), or "" when it can (sins.aided_covariance: no fixed scale
    factors, misalignments or quantization)."""
    sensor, _, kind = term.partition(".")
    if sensor not in ("gyro", "accel"):
        return ""
    for f in _AIDED_UNMODELLED.get(kind, ()):
        v = sensors[sensor][f]
        if np.any(np.asarray(v, dtype=float) != 0):
            return f"{path}.{sensor}.{f} = {show(v)}"
    return ""


def target_orbit(orbit: dict[str, Any]) -> tuple[float, float]:
    """(perigee [m], apogee [m]) of a resolved [orbit] table; apogee = perigee when circular."""
    if "perigee" in orbit:
        return orbit["perigee"], orbit["apogee"]
    return orbit["altitude"], orbit["altitude"]


def orbit_text(orbit: dict[str, Any]) -> str:
    """``"circular orbit at 360 km"`` or ``"200 × 400 km orbit"`` (perigee × apogee), for reports."""
    hp, ha = target_orbit(orbit)
    return f"{hp / 1e3:g} × {ha / 1e3:g} km orbit" if ha != hp else f"circular orbit at {hp / 1e3:g} km"


def launch_overrides(res: dict[str, Any]) -> dict[str, Any]:
    """The resolved study as LaunchVehicleParams fields (SI); an elliptic [orbit] sets
    target_apogee_altitude (0, the circular target, otherwise)."""
    o: dict[str, Any] = {k: (np.asarray(v, dtype=float) if isinstance(v, list) else v)
                         for k, v in res["vehicle"].items()}
    s = res["site"]
    hp, ha = target_orbit(res["orbit"])
    o.update(site_latitude=s["latitude"], site_longitude=s["longitude"], site_altitude=s["height"],
             site_azimuth=s["azimuth"], site_geodetic=s["geodetic"], target_altitude=hp,
             target_apogee_altitude=ha if ha != hp else 0.0,
             cutoff_time=res["orbit"]["cutoff_time"], gravity_model=res["simulation"]["gravity"])
    return o


def launch_params(res: dict[str, Any]):
    return _core.LaunchVehicleParams(**launch_overrides(res))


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
