"""Closed-loop ascent: the vehicle guided on its own navigation, one truth per realization
(``sins.closed_loop.run_closed_loop``; the C++ core is ``sins/analysis/closed_loop.hpp``, bound as
``sins._core._closed_loop``; docs/closed_loop.md).

Every realization flies the launch vehicle of :func:`sins.trajectory.launch_vehicle_params` with
its own sensor errors (and, with the ``vehicle.*`` terms, its own thrust, I_sp, payload and
lift-off attitude): the upper stage's predictor–corrector linear-tangent guidance is re-solved
every ``guidance_cycle`` from the *navigated* state, the engine is cut off when the navigated
orbital energy reaches the target's, and the attitude loop drives the navigated attitude onto the
command. The injection error of a realization is its **true** orbit at cutoff minus the nominal
closed loop's (exact sensors, no dispersions) — ``true.<el> − nominal true.<el>`` for the elements
of :data:`sins.injection.ELEMENTS`.

The open-loop injection analysis (:mod:`sins.injection`) predicts it linearly: guidance puts the
navigated state on target, so the true state misses it by −δx, and the element error is −J·δx.
:func:`compare_linear` sets the two side by side, one term at a time. The guidance is planar (it
steers pitch only), so it does not steer the orbit plane: cross-track navigation errors of
accelerometer (or initial velocity/position) terms do not move the true plane, and the true
inclination and raan errors are far below the linear prediction (reason code
``planar_guidance``), while attitude errors tilt the true thrust and move the plane as predicted.

Error terms: the sensor and initial-condition terms of :func:`sins.term_names` and
:data:`VEHICLE_TERMS`, whose 1σ defaults are :data:`VEHICLE_SIGMA` (this library's defaults for a
study, not figures of any vehicle); ``dispersions=`` overrides them.

Units: SI (m, m/s, rad, kg, s); tables in m, km, deg as their headers say.
"""
from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .budget import error_budget
from .injection import ELEMENT_UNITS, ELEMENTS, InjectionAccuracy, budget_injection
from .io import check_output_file, save_figure, save_npz, write_csv
from .montecarlo import collect_chunks, default_sensor, plain_mapping
from .montecarlo import parse_terms as parse_sensor_terms
from .plotting import band, line
from .sensors import params_from_state, params_state
from .stats import rms_interval
from .trajectory import launch_vehicle_params, launch_vehicle_trajectory, truth_gravity

__all__ = [
    "VEHICLE_TERMS", "VEHICLE_SIGMA", "RECORD_NAMES", "COMPARED_ELEMENTS", "IN_PLANE_ELEMENTS", "REASONS",
    "parse_terms", "split_terms", "ClosedLoopResult", "run_closed_loop", "linear_prediction",
    "ClosedLoopComparison", "compare_linear", "plot_closed_loop",
]

#: The vehicle dispersion terms (SensorId::vehicle streams in C++), beside the sensor/init terms.
VEHICLE_TERMS = ("vehicle.thrust", "vehicle.isp", "vehicle.payload_mass", "vehicle.liftoff_attitude")
#: This library's default 1σ of each vehicle term: thrust 1 % and I_sp 0.3 % (relative, each
#: stage independently), payload mass 20 kg, lift-off attitude 0.2° per base axis [rad]. Study
#: defaults chosen for this library, not data of any vehicle.
VEHICLE_SIGMA = {"vehicle.thrust": 0.01, "vehicle.isp": 0.003, "vehicle.payload_mass": 20.0,
                 "vehicle.liftoff_attitude": math.radians(0.2)}
#: The field of the C++ VehicleDispersions (``dispersions=`` of ``_core._closed_loop``) per term.
_FIELD = {"vehicle.thrust": "thrust", "vehicle.isp": "isp", "vehicle.payload_mass": "payload_mass",
          "vehicle.liftoff_attitude": "liftoff_attitude"}
#: Columns of the records (``_core.closed_loop_record_names()``).
RECORD_NAMES: tuple[str, ...] = tuple(_core.closed_loop_record_names())
_COL = {n: i for i, n in enumerate(RECORD_NAMES)}
#: Elements the guidance puts on target (through the navigated state) and those it does not steer.
IN_PLANE_ELEMENTS = ("a", "e", "e_x", "e_y", "h_perigee", "h_apogee")
COMPARED_ELEMENTS = IN_PLANE_ELEMENTS + ("i", "raan")
_PLANE_ELEMENTS = ("i", "raan")
_ANGLES = ("raan", "u", "eq_L")  # differences wrapped to (−π, π]
#: Reason codes of :func:`compare_linear`'s verdicts.
REASONS = {
    "planar_guidance": "the guidance steers pitch only, so it does not steer the orbit plane: cross-track "
                       "navigation errors that do not tilt the thrust do not move the true plane",
    "no_linear_prediction": "a vehicle dispersion: the open-loop navigation analysis has no such term",
    "unexplained": "outside the 99 % interval, with no known reason",
}
#: Terms whose navigation error is not an attitude error: with planar guidance the true plane stays.
_PLANE_UNSTEERED = ("accel.", "init.velocity", "init.position")


def parse_terms(terms) -> tuple[str, ...]:
    """Term names of a closed-loop study: those of :func:`sins.term_names` and :data:`VEHICLE_TERMS`
    (a comma-separated string or an iterable; ``"none"`` / ``()`` for the nominal flight).
    ValueError/TypeError naming ``terms``."""
    if isinstance(terms, str):
        if not terms.strip():
            raise ValueError("terms: empty string; give term names, or 'none' / () for the nominal flight")
        terms = () if terms.strip().lower() == "none" else tuple(t.strip() for t in terms.split(","))
    if terms is None:
        return ()
    terms = tuple(terms)
    vehicle = tuple(t for t in terms if isinstance(t, str) and t in VEHICLE_TERMS)
    try:
        sensor = parse_sensor_terms(tuple(t for t in terms if t not in vehicle))
    except ValueError as exc:
        if "unknown error term" in str(exc):
            raise ValueError(f"{exc}, {', '.join(VEHICLE_TERMS)}") from None
        raise
    if len(set(vehicle)) != len(vehicle):
        raise ValueError(f"terms: duplicate term in {','.join(terms)!r}")
    if "init.azimuth" in sensor:
        raise ValueError("terms: init.azimuth needs the pad alignment, which the closed loop does not fly")
    return tuple(t for t in terms if t in sensor or t in vehicle)


def split_terms(terms) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(sensor and init terms, vehicle terms) of :func:`parse_terms`."""
    terms = parse_terms(terms)
    return tuple(t for t in terms if t not in VEHICLE_TERMS), tuple(t for t in terms if t in VEHICLE_TERMS)


def _dispersions(vehicle_terms: tuple[str, ...], dispersions) -> dict[str, float]:
    """The C++ dispersions of the vehicle terms that are on: σ from ``dispersions`` (keys the terms,
    ``"vehicle.thrust"``, or the C++ fields, ``"thrust"``) else :data:`VEHICLE_SIGMA`."""
    given: dict[str, float] = {}
    if dispersions is not None:
        if not isinstance(dispersions, Mapping):
            raise TypeError(f"dispersions: expected a dict of vehicle terms to 1σ, got {type(dispersions).__name__}")
        for k, v in dispersions.items():
            term = k if k in _FIELD else f"vehicle.{k}" if f"vehicle.{k}" in _FIELD else None
            if term is None:
                raise ValueError(f"dispersions: unknown key {k!r}; known: {', '.join(VEHICLE_TERMS)} "
                                 f"(or {', '.join(_FIELD.values())})")
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise TypeError(f"dispersions.{_FIELD[term]}: expected a number, got {type(v).__name__}")
            if not (math.isfinite(float(v)) and float(v) >= 0.0):
                raise ValueError(f"dispersions.{_FIELD[term]}: σ must be finite and >= 0, got {v!r}")
            given[term] = float(v)
    return {_FIELD[t]: given.get(t, VEHICLE_SIGMA[t]) for t in vehicle_terms}


def _wrap(d: np.ndarray) -> np.ndarray:
    return (d + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class ClosedLoopResult:
    """A closed-loop study's realizations (SI units; ``records`` columns :data:`RECORD_NAMES`).

    ``errors[el]`` (runs,): the true injection error, true.el − nominal true.el (raan, u, eq_L
    wrapped to (−π, π]); ``nav_minus_true[el]`` (runs,): navigated minus true element at the record
    time; ``cutoff_time`` [s], ``propellant_margin`` [kg] (stage-2 propellant left at cutoff),
    ``burnout`` (bool: the stage burnt out before the target energy), ``stalled_cycles``,
    ``record_time`` [s] (runs,); ``nav_dR_B`` [m], ``nav_dV_B`` [m/s] (runs, 3) the navigation
    error at the record time; envelopes: ``t_envelope`` (n,) [s] and ``altitude`` [m], ``speed``
    (inertial) [m/s] (runs, n), the last value held after the record time; ``nominal_altitude``,
    ``nominal_speed`` (n,) of the nominal closed loop. ``solution`` is the open-loop
    ``solve_launch`` dict."""

    terms: tuple[str, ...]
    runs: int
    seed: int
    dt: float
    records: np.ndarray = field(repr=False)
    nominal: np.ndarray = field(repr=False)
    t_envelope: np.ndarray = field(repr=False)
    trajectories: np.ndarray = field(repr=False)  # (runs, n, 2): altitude [m], speed [m/s]
    nominal_trajectory: np.ndarray = field(repr=False)  # (n, 2)
    solution: dict = field(default_factory=dict, repr=False)
    config: dict = field(default_factory=dict, repr=False)
    wall_time: float = 0.0
    names: tuple[str, ...] = RECORD_NAMES

    def __post_init__(self) -> None:
        r, n = self.records, self.nominal
        self.errors = {}
        self.nav_minus_true = {}
        for el in ELEMENTS:
            d = r[:, _COL[f"true.{el}"]] - n[_COL[f"true.{el}"]]
            self.errors[el] = _wrap(d) if el in _ANGLES else d
            m = r[:, _COL[f"nav_minus_true.{el}"]]
            self.nav_minus_true[el] = _wrap(m) if el in _ANGLES else m.copy()
        self.cutoff_time = r[:, _COL["cutoff_time"]].copy()
        self.propellant_margin = r[:, _COL["propellant_margin"]].copy()
        self.burnout = r[:, _COL["burnout"]] != 0.0
        self.stalled_cycles = r[:, _COL["stalled_cycles"]].copy()
        self.record_time = r[:, _COL["record_time"]].copy()
        self.nav_dR_B = r[:, [_COL[f"nav.dR_B.{c}"] for c in "xyz"]].copy()
        self.nav_dV_B = r[:, [_COL[f"nav.dV_B.{c}"] for c in "xyz"]].copy()
        self.altitude = self.trajectories[:, :, 0]
        self.speed = self.trajectories[:, :, 1]
        self.nominal_altitude = self.nominal_trajectory[:, 0]
        self.nominal_speed = self.nominal_trajectory[:, 1]

    def rms(self) -> dict[str, float]:
        """Element → RMS about zero of the true injection error (SI, :data:`sins.injection.ELEMENT_UNITS`)."""
        return {el: float(np.sqrt(np.mean(d * d))) for el, d in self.errors.items()}

    def envelope(self, quantity: str) -> dict[str, np.ndarray]:
        """``{"min", "max", "mean"}`` over the realizations of ``"altitude"`` [m] or ``"speed"`` [m/s], (n,) each."""
        if quantity not in ("altitude", "speed"):
            raise ValueError(f"quantity: 'altitude' or 'speed', got {quantity!r}")
        x = getattr(self, quantity)
        if x.shape[1] == 0:
            empty = np.zeros(0)
            return {"min": empty, "max": empty, "mean": empty}
        return {"min": x.min(axis=0), "max": x.max(axis=0), "mean": x.mean(axis=0)}

    def table(self, level: float = 0.95) -> list[dict]:
        """One row per element: mean, RMS and sample std of the true injection error, the RMS's
        ``level`` χ² interval (dof = runs), and the RMS of navigated − true, in the element's SI unit."""
        rows = []
        for el in ELEMENTS:
            d, m = self.errors[el], self.nav_minus_true[el]
            rms = float(np.sqrt(np.mean(d * d)))
            lo, hi = rms_interval(rms, self.runs, level)
            rows.append({"element": el, "unit": ELEMENT_UNITS[el], "mean": float(np.mean(d)), "rms": rms,
                         "std": float(np.std(d, ddof=1)), "rms_lo": lo, "rms_hi": hi,
                         "nav_minus_true_rms": float(np.sqrt(np.mean(m * m)))})
        return rows

    def markdown(self) -> str:
        """The main elements' errors (a, e, h_p, h_a [m], i, raan [deg]) and the cutoff figures as Markdown."""
        show = {"a": ("m", 1.0), "e": ("-", 1.0), "h_perigee": ("m", 1.0), "h_apogee": ("m", 1.0),
                "i": ("deg", 180.0 / math.pi), "raan": ("deg", 180.0 / math.pi)}
        rows = {r["element"]: r for r in self.table()}
        lines = [f"Closed-loop injection errors, true minus nominal, of {','.join(self.terms) or 'no term'} "
                 f"({self.runs} realizations, seed {self.seed}, dt {self.dt:g} s; 95 % χ² interval of the RMS):", "",
                 "| element | RMS (95 % interval) | mean | RMS of navigated − true |", "|---|---|---|---|"]
        for el, (unit, f) in show.items():
            r = rows[el]
            u = "" if unit == "-" else f" {unit}"
            lines.append(f"| {el} | {r['rms'] * f:.4g}{u} [{r['rms_lo'] * f:.3g}, {r['rms_hi'] * f:.3g}] "
                         f"| {r['mean'] * f:.3g}{u} | {r['nav_minus_true_rms'] * f:.4g}{u} |")
        lines += ["", f"Cutoff time {np.mean(self.cutoff_time):.3f} ± {np.std(self.cutoff_time, ddof=1):.3f} s; "
                      f"propellant margin min {np.min(self.propellant_margin):.1f} kg; burnouts "
                      f"{int(np.sum(self.burnout))}; stalled guidance cycles {int(np.sum(self.stalled_cycles))}."]
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict[str, np.ndarray]:
        """The .npz layout: ``records`` (runs, 39), ``names``, ``nominal`` (39,), ``terms``, ``runs``,
        ``seed``, ``dt``; ``error.<el>`` and ``nav_minus_true.<el>`` (runs,); ``cutoff_time``,
        ``propellant_margin``, ``burnout``, ``record_time`` (runs,); ``envelope.t`` (n,),
        ``envelope.altitude``, ``envelope.speed`` (runs, n), ``envelope.<altitude|speed>_<min|max|mean>``,
        ``envelope.nominal_altitude``, ``envelope.nominal_speed`` (n,); ``solution.<key>`` and the
        config (``config.<key>``, sensor parameters ``config.gyro.<field>``) — all SI."""
        out: dict[str, np.ndarray] = {
            "records": self.records, "names": np.array(self.names), "nominal": self.nominal,
            "terms": np.array(",".join(self.terms)), "runs": np.array(self.runs), "seed": np.array(self.seed),
            "dt": np.array(self.dt), "cutoff_time": self.cutoff_time, "propellant_margin": self.propellant_margin,
            "burnout": self.burnout, "record_time": self.record_time,
            "envelope.t": self.t_envelope, "envelope.altitude": self.altitude, "envelope.speed": self.speed,
            "envelope.nominal_altitude": self.nominal_altitude, "envelope.nominal_speed": self.nominal_speed,
        }
        for q in ("altitude", "speed"):
            for k, v in self.envelope(q).items():
                out[f"envelope.{q}_{k}"] = v
        for el in ELEMENTS:
            out[f"error.{el}"] = self.errors[el]
            out[f"nav_minus_true.{el}"] = self.nav_minus_true[el]
        for k, v in self.solution.items():
            out[f"solution.{k}"] = np.asarray(v)
        for k, v in self.config.items():
            if isinstance(v, dict):
                out.update({f"config.{k}.{f}": np.asarray(x) for f, x in v.items()})
            else:
                out[f"config.{k}"] = np.asarray(v)
        return out

    def to_npz(self, path):
        """Write :meth:`as_dict` atomically (".npz" added when missing); returns the path written."""
        return save_npz(check_output_file(path, "path", suffix=".npz"), **self.as_dict())


def _number(v, name: str, low: float | None = None, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name}: expected a number, got {type(v).__name__}")
    v = float(v)
    if not math.isfinite(v) or (positive and not v > 0) or (low is not None and v < low):
        raise ValueError(f"{name}: must be finite and {'> 0' if positive else f'>= {low:g}'}, got {v!r}")
    return v


def _integer(v, name: str, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise TypeError(f"{name}: expected an int, got {type(v).__name__}")
    if v < low:
        raise ValueError(f"{name}: must be >= {low}, got {v}")
    return int(v)


def _check_setup(terms, runs, seed, dt, threads, block_size, trajectory_every, dispersions, overrides):
    """Everything checked before any work; returns (params, sensor terms, vehicle terms, C++ dispersions)."""
    sensor_terms, vehicle_terms = split_terms(terms)
    runs = _integer(runs, "runs", 2)
    _integer(seed, "seed", 0)
    _integer(threads, "threads", 0)
    _integer(block_size, "block_size", 1)
    dt = _number(dt, "dt", positive=True)
    trajectory_every = _number(trajectory_every, "trajectory_every", low=0.0)
    disp = _dispersions(vehicle_terms, dispersions)
    params = launch_vehicle_params(**overrides)
    cutoff = float(params.cutoff_time)
    steps = cutoff / dt
    if abs(steps - round(steps)) > 1e-9 * steps or round(steps) < 2:
        raise ValueError(f"dt: must divide the flight time cutoff_time = {cutoff:g} s, got {dt:g} s")
    if trajectory_every > 0:
        k = trajectory_every / dt
        if abs(k - round(k)) > 1e-9 * k or round(k) < 1:
            raise ValueError(f"trajectory_every: must be 0 (none) or a multiple of dt = {dt:g} s, got {trajectory_every:g}")
    return params, sensor_terms, vehicle_terms, disp, runs, dt, trajectory_every


def _run_chunk(params, dt, gyro_state, accel_state, terms, init, dispersions, runs, seed, threads, guide_on_truth,
               kw, first_block, end_block):
    """Executor task: the closed-loop study on blocks [first_block, end_block). Module-level so it pickles."""
    return _core._closed_loop(_core.LaunchVehicleParams(**params), dt, params_from_state(gyro_state),
                              params_from_state(accel_state), terms, init=init, dispersions=dispersions, runs=runs,
                              seed=seed, threads=threads, guide_on_truth=guide_on_truth, first_block=first_block,
                              end_block=end_block, **kw)


def run_closed_loop(
    terms: str | Iterable[str] = ("accel.bias",),
    runs: int = 30,
    seed: int = 1,
    dt: float = 0.02,
    gyro=None,
    accel=None,
    init=None,
    dispersions=None,
    threads: int = 0,
    progress: bool = True,
    guide_on_truth: bool = False,
    trajectory_every: float = 1.0,
    block_size: int = 4,
    callback=None,
    reserve_time: float = 10.0,
    guidance_cycle: float = 1.0,
    terminal_time: float = 2.0,
    predictor_steps: int = 40,
    iterations: int = 1,
    coning_samples: int = 2,
    executor=None,
    chunk_blocks: int | None = None,
    **overrides: Any,
) -> ClosedLoopResult | None:
    """Closed-loop Monte Carlo of the ascent: every realization guided on its own navigation.

    Parameters
    ----------
    terms : sensor/init terms (:func:`sins.term_names`, e.g. ``"accel.bias"``) and vehicle terms
        (:data:`VEHICLE_TERMS`); ``()`` flies the nominal. init.azimuth is refused (no pad alignment).
    runs : realizations (>= 2). seed : master seed (the same streams as :func:`sins.monte_carlo`'s
        per realization, sensor and term; the vehicle's on streams of their own).
    dt : IMU sample period [s]; must divide the flight time (``cutoff_time``, 500 s by default).
    gyro, accel : SensorErrorParams; default the seed paper's Table 1 (:func:`sins.montecarlo.default_sensor`).
    init : σ of the init.* terms, as ``sins.monte_carlo``'s ``init=``.
    dispersions : 1σ of the vehicle terms that are on, by term (``"vehicle.thrust"``) or by C++
        field (``"thrust"``); default :data:`VEHICLE_SIGMA`. A key of a term not in ``terms`` draws nothing.
    threads : C++ threads (0 = all cores); the records are bit-identical for any count.
    progress : a tqdm bar. callback : ``callback(done, total)``; returning False cancels (→ None).
    guide_on_truth : guide on the true state instead of the navigated one (a check of the guidance).
    trajectory_every : period of the altitude/speed envelope samples [s] (a multiple of dt; 0 = none).
    block_size : realizations per reduction leaf (part of the moments' identity, as in monte_carlo).
    executor : a ``concurrent.futures.Executor`` (threads, processes or ``dask.distributed.Client.
        get_executor()``): the runs go out as chunks of ``chunk_blocks`` blocks (default: about 16
        chunks), each a call of the C++ study on blocks [first, end) with ``threads`` C++ threads;
        the records come back in realization order, bit-identical to one call's.
    reserve_time, guidance_cycle, terminal_time, predictor_steps, iterations, coning_samples :
        the C++ ``ClosedLoopConfig`` fields of those names (stage-2 reserve [s of nominal burn],
        guidance period [s], the last seconds flown on the held solution, predictor steps, corrector
        iterations per cycle, coning subsamples).
    **overrides : scenario fields of :func:`sins.trajectory.launch_vehicle_params` (e.g.
        ``target_altitude``, ``stage2_thrust``).

    Raises
    ------
    ValueError, TypeError
        Naming the argument, before any realization: an unknown term, a negative σ, runs < 2, a dt
        that does not divide the flight, an unreachable target (``target_altitude`` /
        ``target_apogee_altitude``), a guidance that cannot fly the nominal (``guidance (…)``).

    Returns
    -------
    ClosedLoopResult, or None when ``callback`` cancels.
    """
    t0 = time.perf_counter()
    params, sensor_terms, vehicle_terms, disp, runs, dt, trajectory_every = _check_setup(
        terms, runs, seed, dt, threads, block_size, trajectory_every, dispersions, overrides)
    gyro = default_sensor("gyro") if gyro is None else gyro
    accel = default_sensor("accel") if accel is None else accel
    init_arg = plain_mapping(init, "init")
    kw = dict(reserve_time=float(reserve_time), guidance_cycle=float(guidance_cycle),
              terminal_time=float(terminal_time), predictor_steps=int(predictor_steps), iterations=int(iterations),
              coning_samples=int(coning_samples), trajectory_every=trajectory_every, block_size=int(block_size))
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=runs, desc="closed loop " + (",".join(sensor_terms + vehicle_terms) or "nominal"),
                   unit="run", leave=False)
    last = [0]

    def report(done, total):
        if bar is not None and done > last[0]:
            bar.update(done - last[0])
            last[0] = done
        return not (callback is not None and callback(done, total) is False)

    n_blocks = -(-runs // int(block_size))
    if chunk_blocks is not None:
        chunk_blocks = _integer(chunk_blocks, "chunk_blocks", 1)
    try:
        if executor is None:
            d = _core._closed_loop(params, dt, gyro, accel, list(sensor_terms), init=init_arg,
                                   dispersions=disp or None, runs=runs, seed=int(seed), threads=int(threads),
                                   guide_on_truth=bool(guide_on_truth), progress=report, **kw)
        else:  # chunks of blocks: every realization's record depends on (seed, r) only
            chunk_blocks = chunk_blocks or max(1, -(-n_blocks // 16))
            starts = list(range(0, n_blocks, chunk_blocks))
            task = (params.to_dict(), dt, params_state(gyro), params_state(accel), list(sensor_terms), init_arg,
                    disp or None, runs, int(seed), int(threads), bool(guide_on_truth), kw)
            futures = [executor.submit(_run_chunk, *task, b, min(b + chunk_blocks, n_blocks)) for b in starts]
            chunks = collect_chunks(futures, starts, chunk_blocks, int(block_size), runs, bar, callback)
            d = None if chunks is None else {
                "cancelled": False, "nominal": chunks[0]["nominal"], "solution": chunks[0]["solution"],
                "nominal_trajectory": chunks[0]["nominal_trajectory"],
                "records": np.concatenate([c["records"] for c in chunks]),
                "trajectories": np.concatenate([c["trajectories"] for c in chunks])}
    finally:
        if bar is not None:
            bar.close()
    if d is None or d.get("cancelled"):
        return None
    n_env = int(d["trajectories"].shape[1])
    nominal_traj = np.asarray(d["nominal_trajectory"]).reshape(n_env, 2)  # the nominal run's own envelope
    config = {"dt": dt, "guide_on_truth": bool(guide_on_truth), "trajectory_every": trajectory_every,
              "block_size": int(block_size), "reserve_time": float(reserve_time),
              "guidance_cycle": float(guidance_cycle), "terminal_time": float(terminal_time),
              "predictor_steps": int(predictor_steps), "iterations": int(iterations),
              "coning_samples": int(coning_samples), "dispersions": dict(disp),
              "gyro": {k: np.asarray(v, dtype=float) for k, v in params_state(gyro).items()},
              "accel": {k: np.asarray(v, dtype=float) for k, v in params_state(accel).items()},
              **({} if init is None else {"init": {k: np.asarray(v, dtype=float) for k, v in init.items()}}),
              "overrides": {k: np.asarray(v) for k, v in overrides.items()}}
    return ClosedLoopResult(
        terms=sensor_terms + vehicle_terms, runs=runs, seed=int(seed), dt=dt, records=np.asarray(d["records"]),
        nominal=np.asarray(d["nominal"]), t_envelope=np.arange(n_env) * trajectory_every,
        trajectories=np.asarray(d["trajectories"]), nominal_trajectory=nominal_traj, solution=dict(d["solution"]),
        config=config, wall_time=time.perf_counter() - t0)


def linear_prediction(terms, dt: float = 0.02, gyro=None, accel=None, init=None,
                      **overrides: Any) -> dict[str, InjectionAccuracy]:
    """The open-loop linear prediction of the injection errors (:func:`sins.injection.budget_injection`
    of :func:`sins.error_budget` along the open-loop truth at ``dt``, cutoff at its last sample): term
    → InjectionAccuracy for each sensor/init term of ``terms`` (vehicle terms have none and are left
    out), and ``"RSS"`` for them together. Empty when ``terms`` has no sensor/init term."""
    sensor_terms, _vehicle = split_terms(terms)
    if not sensor_terms:
        return {}
    truth = launch_vehicle_trajectory(dt=float(dt), **overrides)
    gyro = default_sensor("gyro") if gyro is None else gyro
    accel = default_sensor("accel") if accel is None else accel
    t_end = float(truth["t"][-1] - truth["t"][0])
    b = error_budget(truth, gyro=gyro, accel=accel, terms=sensor_terms, output_every=t_end, store_covariance=True,
                     init=init, **truth_gravity(truth))
    return budget_injection(b, truth)


@dataclass
class ClosedLoopComparison:
    """:func:`compare_linear`'s rows (one per term and element), the closed-loop results and the
    linear predictions by term."""

    rows: list[dict]
    results: dict[str, ClosedLoopResult] = field(repr=False)
    linear: dict[str, InjectionAccuracy] = field(repr=False)
    #: The linear prediction of the sensor/init terms together (None without one).
    rss: InjectionAccuracy | None = field(default=None, repr=False)
    runs: int = 0
    seed: int = 0
    dt: float = 0.0
    level: float = 0.99

    def write_csv(self, path):
        """The rows as CSV (:func:`sins.io.write_csv`, atomic); returns the path."""
        return write_csv(path, self.rows)

    def markdown(self) -> str:
        """The rows as a Markdown table (a, h [m], e [-], i, raan [deg]) with the reason codes explained."""
        lines = [f"Closed loop against the open-loop linear prediction, one term at a time ({self.runs} realizations "
                 f"per term, seed {self.seed}, dt {self.dt:g} s): RMS of the true injection error (true minus "
                 f"nominal), its {self.level * 100:g} % χ² interval (dof = runs), the linear prediction of the "
                 "injection analysis (sins.injection.budget_injection over the covariance budget along the "
                 "open-loop truth), and the verdict: agrees when the prediction lies inside the interval.", "",
                 "| term | element | unit | closed loop RMS | interval | linear | ratio | verdict |",
                 "|---|---|---|---|---|---|---|---|"]
        used = []
        for r in self.rows:
            lin = "—" if math.isnan(r["linear_rms"]) else f"{r['linear_rms']:.4g}"
            ratio = "—" if math.isnan(r["ratio"]) else f"{r['ratio']:.3g}"
            verdict = r["verdict"] + (f" ({r['reason']})" if r["reason"] else "")
            if r["reason"] and r["reason"] not in used:
                used.append(r["reason"])
            lines.append(f"| `{r['term']}` | {r['element']} | {r['unit']} | {r['closed_loop_rms']:.4g} "
                         f"| [{r['closed_loop_lo']:.4g}, {r['closed_loop_hi']:.4g}] | {lin} | {ratio} | {verdict} |")
        if used:
            lines += [""] + [f"- `{c}`: {REASONS[c]}." for c in used]
        burnt = {r["term"]: r["burnouts"] for r in self.rows if r["burnouts"]}
        lines += ["", "Burnouts (stage 2 empty before the navigated energy reached the target's; such a run's "
                      "errors are in its term's RMS): " + (", ".join(f"`{t}` {n} of {self.runs}" for t, n in burnt.items())
                                                           if burnt else "none") + "."]
        return "\n".join(lines) + "\n"


_SHOW = {"a": ("m", 1.0), "e": ("-", 1.0), "e_x": ("-", 1.0), "e_y": ("-", 1.0), "h_perigee": ("m", 1.0),
         "h_apogee": ("m", 1.0), "i": ("deg", 180.0 / math.pi), "raan": ("deg", 180.0 / math.pi)}


def comparison_rows(term: str, result: ClosedLoopResult, linear: InjectionAccuracy | None,
                    level: float = 0.99) -> list[dict]:
    """The rows of one term (see :func:`compare_linear`)."""
    rows = []
    rms = result.rms()
    for el in COMPARED_ELEMENTS:
        unit, f = _SHOW[el]
        cl = rms[el]
        lo, hi = rms_interval(cl, result.runs, level)
        row = {"term": term, "element": el, "unit": unit, "runs": result.runs,
               "burnouts": int(np.sum(result.burnout)), "closed_loop_rms": cl * f,
               "closed_loop_lo": lo * f, "closed_loop_hi": hi * f}
        if linear is None:
            row.update(linear_rms=math.nan, ratio=math.nan, verdict="no prediction", reason="no_linear_prediction")
        else:
            lin = float(linear.rms[el])
            inside = lo <= lin <= hi
            reason = ""
            if not inside:
                reason = ("planar_guidance" if el in _PLANE_ELEMENTS and term.startswith(_PLANE_UNSTEERED)
                          else "unexplained")
            row.update(linear_rms=lin * f, ratio=cl / lin if lin > 0 else math.nan,
                       verdict="agrees" if inside else "differs", reason=reason)
        rows.append(row)
    return rows


#: The keyword arguments of run_closed_loop that set the closed loop (not the scenario).
_LOOP_KEYS = ("reserve_time", "guidance_cycle", "terminal_time", "predictor_steps", "iterations", "coning_samples",
              "block_size", "guide_on_truth")


def compare_linear(terms=("accel.bias", "gyro.bias"), runs: int = 30, seed: int = 1, dt: float = 0.02, gyro=None,
                   accel=None, init=None, dispersions=None, threads: int = 0, progress: bool = True,
                   level: float = 0.99, trajectory_every: float = 0.0, **overrides: Any) -> ClosedLoopComparison:
    """Each term alone: the closed-loop Monte Carlo RMS of the in-plane elements (a, e, e_x, e_y,
    h_perigee, h_apogee) and of i and raan, beside the open-loop linear prediction of the same term
    (:func:`linear_prediction`, same dt and scenario), the RMS's ``level`` χ² interval
    (:func:`sins.stats.rms_interval`, dof = runs; for the norm elements e, h_p, h_a an
    approximation) and the verdict: ``"agrees"`` (prediction inside the interval) or ``"differs"``
    with a reason code of :data:`REASONS` (``planar_guidance``: i/raan of a term whose navigation
    error is not an attitude error — accel.*, init.velocity, init.position; else ``unexplained``);
    vehicle terms get ``"no prediction"`` (``no_linear_prediction``).

    Row keys: term, element, unit (m, -, deg), runs, burnouts (of that term's runs), closed_loop_rms, closed_loop_lo,
    closed_loop_hi, linear_rms (NaN for vehicle terms), ratio (closed loop / linear), verdict, reason.
    Other arguments as :func:`run_closed_loop` (every term flown with the same seed; its
    closed-loop settings, ``reserve_time`` … ``guide_on_truth``, are passed on, the rest of
    ``overrides`` is the scenario)."""
    loop = {k: overrides.pop(k) for k in _LOOP_KEYS if k in overrides}
    terms = parse_terms(terms)
    if not terms:
        raise ValueError("terms: give at least one term to compare")
    if not (isinstance(level, (int, float)) and 0.0 < float(level) < 1.0):
        raise ValueError(f"level: must lie in (0, 1), got {level!r}")
    gyro = default_sensor("gyro") if gyro is None else gyro
    accel = default_sensor("accel") if accel is None else accel
    # Every argument checked before the first term runs.
    _check_setup(terms, runs, seed, dt, threads, loop.get("block_size", 4), trajectory_every, dispersions, overrides)
    linear = linear_prediction(terms, dt=dt, gyro=gyro, accel=accel, init=init, **overrides)
    results: dict[str, ClosedLoopResult] = {}
    rows: list[dict] = []
    for t in terms:
        res = run_closed_loop(terms=(t,), runs=runs, seed=seed, dt=dt, gyro=gyro, accel=accel, init=init,
                              dispersions=dispersions, threads=threads, progress=progress,
                              trajectory_every=trajectory_every, **loop, **overrides)
        results[t] = res
        rows += comparison_rows(t, res, linear.get(t), level)
    return ClosedLoopComparison(rows, results, {t: v for t, v in linear.items() if t != "RSS"}, linear.get("RSS"),
                                int(runs), int(seed), float(dt), float(level))


def _ellipse(ax, cx: float, cy: float, sx: float, sy: float, **kw):
    th = np.linspace(0.0, 2.0 * math.pi, 181)
    return ax.plot(cx + sx * np.cos(th), cy + sy * np.sin(th), **kw)


def plot_closed_loop(result: ClosedLoopResult, linear: InjectionAccuracy | None = None, path=None, title: str = ""):
    """2×2 figure: altitude [km] and inertial speed [km/s] envelopes against t (min–max band, mean,
    the nominal closed loop), the true injection errors Δh_perigee [km] against Δi [deg] and Δa [km]
    against Δe, each with the 3σ ellipse of the linear prediction ``linear`` (an InjectionAccuracy
    of the same terms, e.g. ``linear_prediction(terms)["RSS"]``) when given. The injection analysis
    gives each element's mean and σ, not their covariance, so the ellipse is axis-aligned: centre
    the means, semi-axes 3σ (the legend says so). Returns the matplotlib Figure; written to
    ``path`` (atomically) when given."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 8.5), dpi=110)
    axes = fig.subplots(2, 2)
    t = result.t_envelope
    for ax, q, scale, label in ((axes[0, 0], "altitude", 1e-3, "altitude [km]"),
                                (axes[0, 1], "speed", 1e-3, "inertial speed [km/s]")):
        env = result.envelope(q)
        if t.size:
            band(ax, t, env["min"] * scale, env["max"] * scale, color="tab:blue", alpha=0.3,
                 label=f"min–max of {result.runs} runs")
            line(ax, t, env["mean"] * scale, color="tab:blue", lw=1.2, label="mean")
            nominal = getattr(result, f"nominal_{q}")
            line(ax, t, nominal * scale, color="black", lw=0.9, ls="--", label="nominal closed loop")
            ax.legend(fontsize=8, loc="lower right")
        else:
            ax.text(0.5, 0.5, "no envelope (trajectory_every = 0)", ha="center", va="center", transform=ax.transAxes)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    deg = 180.0 / math.pi
    panels = ((axes[1, 0], ("i", deg, "Δi [deg]"), ("h_perigee", 1e-3, "Δh_perigee [km]")),
              (axes[1, 1], ("e", 1.0, "Δe [-]"), ("a", 1e-3, "Δa [km]")))
    for ax, (ex, fx, lx), (ey, fy, ly) in panels:
        x, y = result.errors[ex] * fx, result.errors[ey] * fy
        ax.plot(x, y, ".", color="tab:red", ms=4, label=f"closed loop ({result.runs} runs)")
        if linear is not None:
            _ellipse(ax, linear.mean[ex] * fx, linear.mean[ey] * fy, 3.0 * linear.std[ex] * fx,
                     3.0 * linear.std[ey] * fy, color="black", lw=1.0, label="linear prediction, 3σ (axis-aligned)")
            ax.set_title("ellipse axis-aligned: the injection analysis gives each element's σ, not their covariance",
                         fontsize=7)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel(lx)
        ax.set_ylabel(ly)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", framealpha=0.6)
    fig.suptitle(title or f"Closed-loop ascent, {','.join(result.terms) or 'nominal'}: envelopes and true injection "
                          f"errors (true − nominal), dt {result.dt:g} s", fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.93, wspace=0.25, hspace=0.25)
    if path is not None:
        save_figure(fig, path)
    return fig
