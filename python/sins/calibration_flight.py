"""Calibrate before you fly, through the flight: the seed paper's scenario flown with an IMU as it
comes (Table 1) and after a calibration plan, and the shortest plan that meets an injection
requirement (docs/calibration.md §6–§7).

For each case (the IMU uncalibrated, then after each plan, :func:`sins.calibration.calibrated`)
:func:`through_the_flight` gives the bias rows of the paper's Tables 2–3 — σ_R, σ_V, σ_θ at cutoff
of the terms ``gyro.bias`` and ``accel.bias``, from the linear covariance and from a Monte Carlo of
``runs`` realizations beside it — and the injection accuracy at cutoff (3σ of h_perigee and of the
inclination, :mod:`sins.injection`) of those terms and of every active term together (RSS).

:func:`shortest_plan` searches the dwell per position of the 6- and 18-position plans for the
shortest total time whose flight meets a 3σ h_perigee and inclination requirement: first by the
closed route (:func:`sins.injection.allocate_requirements` on the plan-dependent terms together,
whose residual σ scale as T^(−1/2) while white noise dominates them), then by direct evaluation
on the dwell grid (a multiple of the calibration's sample period), so that the plan found meets
the requirement and the plan one step shorter does not.

The library layer: everything here computes and returns; nothing parses arguments or writes files.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from . import _core
from . import budget as _budget
from . import calibration as _cal
from . import injection as _injection
from . import montecarlo as _montecarlo
from . import stats as _stats
from . import trajectory as _trajectory
from .sensors import PARAM_FIELDS, UNITS, normalise_unit

__all__ = [
    "FLIGHT_TERMS", "LAYOUTS", "PLAN_TERMS", "FlightCase", "through_the_flight", "flight_rows", "flight_markdown",
    "injection_3sigma", "ShortestPlan", "shortest_plan", "table_time", "shortest_plan_rows", "shortest_plan_markdown",
    "residual_rows", "residual_markdown", "sensor_set_toml", "plan_parameters", "parameter_unit",
    "calibration_rows", "calibration_document", "position_residual_rows", "systematic_rows", "systematic_markdown",
]

#: The rows of Tables 2–3 a calibration changes: the systematic biases.
FLIGHT_TERMS = ("gyro.bias", "accel.bias")
#: The plan layouts :func:`shortest_plan` searches: name -> plan constructor of one dwell [s].
LAYOUTS: dict[str, Callable[[float], _cal.Plan]] = {"six": _cal.six_position, "twelve": _cal.twelve_position,
                                                     "eighteen": _cal.eighteen_position}
#: The terms whose σ a calibration sets (the rest, the flight's own noise, do not depend on the plan).
PLAN_TERMS = tuple(f"{s}.{k}" for s in ("gyro", "accel") for k in ("bias", "scale_factor", "misalignment"))
_ALL_GROUPS = ("bias", "scale_factor", "misalignment")
_RAD2DEG = 180.0 / math.pi
_QTY = (("R", "R_B", 1.0), ("V", "V_B", 1.0), ("theta", "phi_B", _RAD2DEG))


def plan_parameters(plan: _cal.Plan) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The parameter groups (gyro, accel) a plan calibrates by default (the calibrate command's and a
    study's): the gyro in bias alone from static positions (the Earth rate leaves its scale factor and
    misalignment at ~10³ ppm), in all three groups when the plan has a rate table; the accelerometer
    in all three when it has static positions, not at all from a rate table alone (its axes never
    point down there: bias and scale factor not separable)."""
    if not isinstance(plan, _cal.Plan):
        raise TypeError(f"plan: expected a sins.calibration.Plan, got {type(plan).__name__}")
    turning = any(s.rate != 0.0 for s in plan.segments)
    static = any(s.rate == 0.0 for s in plan.segments)
    return (_ALL_GROUPS if turning else ("bias",)), (_ALL_GROUPS if static else ())


def _default_truth(truth):
    return _trajectory.launch_vehicle_trajectory(dt=_montecarlo.PAPER_T0) if truth is None else truth


def _default_imu(gyro, accel):
    g = _montecarlo.default_sensor("gyro") if gyro is None else gyro
    a = _montecarlo.default_sensor("accel") if accel is None else accel
    for name, p in (("gyro", g), ("accel", a)):
        if not isinstance(p, _core.SensorErrorParams):
            raise TypeError(f"{name}: expected a SensorErrorParams, got {type(p).__name__}")
    return g, a


def _active_terms(gyro, accel) -> tuple[str, ...]:
    """The modelled terms whose parameter is not zero for this IMU (the others contribute nothing)."""
    field_of = {"bias": "bias_sigma", "white_noise": "white_noise_density", "random_walk": "rate_random_walk",
                "bias_instability": "bias_instability_sigma", "scale_factor": "scale_factor_sigma",
                "misalignment": "misalignment_sigma", "g_sensitivity": "g_sensitivity_sigma"}
    out = []
    for term in _budget.MODELLED_TERMS:
        sensor, kind = term.split(".", 1)
        p = gyro if sensor == "gyro" else accel
        if np.any(np.asarray(getattr(p, field_of[kind]), dtype=float) != 0):
            out.append(term)
    return tuple(out)


def injection_3sigma(acc: _injection.InjectionAccuracy) -> tuple[float, float]:
    """(3·RMS of h_perigee [m], 3·RMS of the inclination [rad]): the "3σ" figures of a requirement,
    read as 3 × the RMS (the convention of ``budget --require-sigma 3``; h_perigee is not Gaussian
    at a circular target, docs/injection_accuracy.md §3)."""
    return 3.0 * float(acc.rms["h_perigee"]), 3.0 * float(acc.rms["i"])


@dataclass
class FlightCase:
    """One case of :func:`through_the_flight`: ``name``, the ``plan`` (None: uncalibrated), the
    sensor set flown (``gyro``, ``accel``), ``rows`` (term -> cells at cutoff, table units m, m/s,
    deg: ``{q}_cov_axis``, ``{q}_cov_3d`` from the covariance, ``{q}_mc_axis`` with its 95 %
    χ² interval ``{q}_mc_lo``/``{q}_mc_hi`` and dof ``{q}_mc_dof`` from the Monte Carlo, for q in R,
    V, theta; and ``hp3_m``, ``i3_deg`` of the term from the covariance, ``hp3_mc_m``, ``i3_mc_deg``
    from the Monte Carlo), ``injection`` (term -> InjectionAccuracy of every active term and
    ``"RSS"``), and ``hp3``, ``i3`` (3σ of all terms together [m, rad])."""

    name: str
    plan: Any
    gyro: Any
    accel: Any
    rows: dict[str, dict[str, float]]
    injection: dict[str, _injection.InjectionAccuracy]
    hp3: float
    i3: float
    runs: int = 0
    terms: tuple = ()
    budget: Any = field(default=None, repr=False)


def _flight_budget(truth, gyro, accel, output_every: float):
    terms = _active_terms(gyro, accel)
    b = _budget.error_budget(truth, gyro, accel, terms=terms, output_every=output_every, store_covariance=True,
                             **_trajectory.truth_gravity(truth))
    return b, _injection.budget_injection(b, truth)


def _case(name, plan, truth, gyro, accel, runs, seed, output_every, threads) -> FlightCase:
    b, acc = _flight_budget(truth, gyro, accel, output_every)
    grav = _trajectory.truth_gravity(truth)
    rows: dict[str, dict[str, float]] = {}
    for term in FLIGHT_TERMS:
        row: dict[str, float] = {}
        res = b.contributions.get(term)
        P = res.covariance[-1] if res is not None else np.zeros((9, 9))
        mc = None
        if runs:
            mc = _montecarlo.monte_carlo(truth, gyro, accel, terms=(term,), runs=runs, seed=seed, threads=threads,
                                         output_every=output_every, keep_runs=True, progress=False, **grav)
        for q, key, f in _QTY:
            sl = {"R": slice(0, 3), "V": slice(3, 6), "theta": slice(6, 9)}[q]
            var = np.clip(np.diag(P)[sl], 0.0, None)
            row[f"{q}_cov_axis"] = float(np.sqrt(np.mean(var))) * f
            row[f"{q}_cov_3d"] = float(np.sqrt(np.sum(var))) * f
            if mc is not None:
                st = _stats.vector_error_statistics(getattr(mc, f"runs_{key}")[:, -1:, :])
                row[f"{q}_mc_axis"] = float(st["rms_axis"][0]) * f
                row[f"{q}_mc_lo"] = float(st["rms_axis_lo"][0]) * f
                row[f"{q}_mc_hi"] = float(st["rms_axis_hi"][0]) * f
                row[f"{q}_mc_dof"] = float(st["dof_rms"][0])
        hp3, i3 = injection_3sigma(acc[term]) if term in acc else (0.0, 0.0)
        row["hp3_m"], row["i3_deg"] = hp3, i3 * _RAD2DEG
        if mc is not None:
            mci = _injection.monte_carlo_injection(mc, truth)
            row["hp3_mc_m"], row["i3_mc_deg"] = 3.0 * mci.rms["h_perigee"], 3.0 * mci.rms["i"] * _RAD2DEG
        rows[term] = row
    hp3, i3 = injection_3sigma(acc["RSS"])
    return FlightCase(name, plan, gyro, accel, rows, acc, hp3, i3, int(runs), tuple(b.terms), b)


def through_the_flight(plans: Sequence[_cal.Plan], gyro=None, accel=None, truth=None, runs: int = 30, seed: int = 1,
                       site: _cal.Site | None = None, dt: float = _montecarlo.PAPER_T0,
                       fixture_errors: _cal.FixtureErrors | None = None, gyro_parameters=("bias",),
                       accel_parameters=_ALL_GROUPS, output_every: float = 50.0, threads: int = 0) -> list[FlightCase]:
    """The paper scenario flown with ``gyro``, ``accel`` (SensorErrorParams, SI; default the seed
    paper's Table 1 IMU) as they come and after each calibration plan of ``plans``
    (:func:`sins.calibration.calibrated` at ``site``, sample period ``dt``, ``fixture_errors``,
    estimating ``gyro_parameters`` — the bias alone by default: from the Earth rate a static plan
    would leave the gyro scale factor and misalignment at ~10³ ppm, far above the Table 1 IMU's
    none — and ``accel_parameters``). ``truth``: the launch-vehicle truth (default
    ``sins.launch_vehicle_trajectory(dt=0.005)``); ``runs`` ≥ 2 realizations of the Monte Carlo
    beside the covariance (0: covariance only), ``seed`` its seed. Returns the uncalibrated
    :class:`FlightCase` first, then one per plan."""
    if isinstance(plans, _cal.Plan):
        plans = [plans]
    plans = list(plans)
    for j, p in enumerate(plans):
        if not isinstance(p, _cal.Plan):
            raise TypeError(f"plans[{j}]: expected a sins.calibration.Plan, got {type(p).__name__}")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 0 or runs == 1:
        raise ValueError(f"runs: expected 0 (covariance only) or an integer >= 2, got {runs!r}")
    gyro, accel = _default_imu(gyro, accel)
    truth = _default_truth(truth)
    cases = [_case("uncalibrated", None, truth, gyro, accel, runs, seed, output_every, threads)]
    for p in plans:
        g2, a2 = _cal.calibrated(gyro, accel, p, site, dt, fixture_errors, gyro_parameters, accel_parameters)
        cases.append(_case(f"{p.name}, {p.duration:g} s", p, truth, g2, a2, runs, seed, output_every, threads))
    return cases


def flight_rows(cases: Sequence[FlightCase]) -> list[dict[str, Any]]:
    """The through-the-flight table: one row per (case, term) of :data:`FLIGHT_TERMS` and one
    ``RSS`` row per case (all active terms, covariance), table units (m, m/s, deg; hp3 [km])."""
    out = []
    for c in cases:
        for term, r in c.rows.items():
            row: dict[str, Any] = {"case": c.name, "term": term, "runs": c.runs}
            for q in ("R", "V", "theta"):
                u = {"R": "m", "V": "mps", "theta": "deg"}[q]
                row[f"{q}_cov_axis_{u}"] = r[f"{q}_cov_axis"]
                if f"{q}_mc_axis" in r:
                    row[f"{q}_mc_axis_{u}"] = r[f"{q}_mc_axis"]
                    row[f"{q}_mc_lo_{u}"] = r[f"{q}_mc_lo"]
                    row[f"{q}_mc_hi_{u}"] = r[f"{q}_mc_hi"]
            row["hp3_km"] = r["hp3_m"] / 1e3
            row["i3_deg"] = r["i3_deg"]
            if "hp3_mc_m" in r:
                row["hp3_mc_km"] = r["hp3_mc_m"] / 1e3
                row["i3_mc_deg"] = r["i3_mc_deg"]
            out.append(row)
        out.append({"case": c.name, "term": "RSS (" + ", ".join(c.terms) + ")", "runs": 0,
                    "hp3_km": c.hp3 / 1e3, "i3_deg": c.i3 * _RAD2DEG})
    return out


def _g(v, d: int = 4) -> str:
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}g}"


def flight_markdown(cases: Sequence[FlightCase]) -> str:
    """:func:`flight_rows` as Markdown: per case and bias term, the per-axis σ at cutoff, covariance
    and Monte Carlo [95 % interval], and the 3σ injection errors; the RSS line of every active term."""
    lines = ["| case | term | σ_R per axis [m]: cov / MC [95 %] | σ_V [m/s]: cov / MC | σ_θ [deg]: cov / MC "
             "| 3σ h_p [km]: cov / MC | 3σ i [deg]: cov / MC |", "|---|---|---|---|---|---|---|"]
    for c in cases:
        for term, r in c.rows.items():
            cells = []
            for q in ("R", "V", "theta"):
                s = _g(r[f"{q}_cov_axis"])
                if f"{q}_mc_axis" in r:
                    s += f" / {_g(r[f'{q}_mc_axis'])} [{_g(r[f'{q}_mc_lo'], 3)}, {_g(r[f'{q}_mc_hi'], 3)}]"
                cells.append(s)
            hp = _g(r["hp3_m"] / 1e3) + (f" / {_g(r['hp3_mc_m'] / 1e3)}" if "hp3_mc_m" in r else "")
            inc = _g(r["i3_deg"], 3) + (f" / {_g(r['i3_mc_deg'], 3)}" if "i3_mc_deg" in r else "")
            lines.append(f"| {c.name} | `{term}` | " + " | ".join(cells) + f" | {hp} | {inc} |")
        lines.append(f"| {c.name} | **RSS** of {len(c.terms)} terms | | | | **{_g(c.hp3 / 1e3)}** | "
                     f"**{_g(c.i3 * _RAD2DEG, 3)}** |")
    return "\n".join(lines) + "\n"


# ---- the shortest plan --------------------------------------------------------------------------------

@dataclass
class ShortestPlan:
    """The result of :func:`shortest_plan`: the ``plan`` found (None when no plan meets the
    requirement) and its ``layout``, ``dwell`` [s] per position, ``turns`` of the rate table after
    the positions (0: none), ``total`` [s] (the positions' dwells and the table's turning time), its
    flight's ``hp3``, ``i3`` [m, rad] (3σ, all terms) and ``margin`` (requirement / value, the
    smaller of the two: ≥ 1 meets); ``shorter``: (dwell, hp3, i3) one grid step shorter with the
    same turns (it fails; None at the shortest dwell of the grid). ``candidates``: per layout the
    best of its turns (the closed route's dwell where it ran, the grid dwell found, its numbers) and
    ``by_turns``, per number of turns searched, the same for that table. ``requirement``: (hp3, i3)
    [m, rad]; ``floor``: (hp3, i3) of the terms the plan leaves as they are (with a table searched,
    the terms no table sets), the limit as the dwell grows without its random walk; ``table``:
    (rate [rad/s], axes) of the rate table searched, or None; ``reason`` why nothing was found."""

    plan: Any
    layout: str
    dwell: float
    total: float
    hp3: float
    i3: float
    margin: float
    shorter: tuple | None
    candidates: dict[str, dict[str, Any]]
    requirement: tuple[float, float]
    floor: tuple[float, float]
    reason: str = ""
    turns: int = 0
    table: tuple | None = None


def _plan(layout: str, dwell: float, table: tuple | None, turns: int) -> _cal.Plan:
    """The layout's positions at ``dwell`` [s], then (``turns`` ≥ 1) the rate table (rate, axes)."""
    plan = LAYOUTS[layout](dwell)
    return plan + _cal.rate_table(table[0], turns, axes=table[1]) if turns else plan


def table_time(rate: float, turns: int, axes: str = "xyz") -> float:
    """The turning time [s] of :func:`sins.calibration.rate_table` (its duration; 0 without turns):
    ±``rate`` for ``turns`` whole turns about each axis of ``axes``, 2·len(axes)·2π·turns/rate."""
    return _cal.rate_table(rate, turns, axes=axes).duration if turns else 0.0


def _evaluate(plan: _cal.Plan, truth, gyro, accel, site, dt, fe, gp, ap, output_every):
    g2, a2 = _cal.calibrated(gyro, accel, plan, site, dt, fe, gp, ap)
    _, acc = _flight_budget(truth, g2, a2, output_every)
    return injection_3sigma(acc["RSS"]), acc


def _first_meeting(hi_of: Callable[[int], tuple[float, float]], meets: Callable[[tuple], bool], n_max: int,
                   start: int = 1):
    """The smallest grid index n in [``start``, n_max] whose flight meets, by steps doubling from
    ``start`` (start, start + 1, start + 3, start + 7, …) and then bisecting the last bracket:
    (n, its (hp3, i3), (n − 1, its (hp3, i3)), or None when n = start), or None when n_max does not
    meet. Exact while meeting is monotone in n below the n found (white noise dominating the
    residuals); n meets and n − 1 does not in any case."""
    lo, n, width = None, start, 1
    while True:
        v = hi_of(n)
        if meets(v):
            break
        if n >= n_max:
            return None
        lo, n, width = (n, v), min(n + width, n_max), 2 * width
    while lo is not None and n - lo[0] > 1:
        mid = (lo[0] + n) // 2
        m = hi_of(mid)
        if meets(m):
            n, v = mid, m
        else:
            lo = (mid, m)
    return n, v, lo


def shortest_plan(h_perigee_3sigma: float, inclination_3sigma: float, gyro=None, accel=None, truth=None,
                  layouts: Sequence[str] = ("six", "eighteen"), site: _cal.Site | None = None,
                  dt: float = _montecarlo.PAPER_T0, step: float | None = None,
                  fixture_errors: _cal.FixtureErrors | None = None, gyro_parameters=("bias",),
                  accel_parameters=_ALL_GROUPS, output_every: float = 50.0, reference_dwell: float = 1.0,
                  max_dwell: float = 3600.0, table_rate: float | None = None, table_axes: str = "xyz",
                  max_turns: int = 10, min_turns: int = 0, table_gyro_parameters=_ALL_GROUPS) -> ShortestPlan:
    """The shortest calibration plan (total time) of ``layouts`` (keys of :data:`LAYOUTS`) whose
    flight meets 3σ h_perigee ≤ ``h_perigee_3sigma`` [m] and 3σ inclination ≤
    ``inclination_3sigma`` [rad] with every active term on (3σ read as 3 × RMS,
    :func:`injection_3sigma`). The dwell per position runs on a grid of ``step`` [s] (default
    ``dt``, the calibration's sample period), at most ``max_dwell``.

    With ``table_rate`` [rad/s] the number of turns of a rate table after the positions
    (:func:`sins.calibration.rate_table` about ``table_axes``) is searched too, from ``min_turns``
    to ``max_turns`` (0: the positions alone), its turning time (:func:`table_time`) counted in the
    total; a plan with turns calibrates the gyro in ``table_gyro_parameters`` (default bias, scale
    factor and misalignment, which the table separates), one without in ``gyro_parameters``. The
    turns run upward and stop once the table's time alone, with the shortest dwell, reaches the
    best total found: every number of turns that could be shorter is searched.

    Closed route, per layout without a table: the terms the plan sets (those of :data:`PLAN_TERMS`
    in ``gyro_parameters`` and ``accel_parameters``) at ``reference_dwell`` taken together as one
    contribution, the others as they are, through
    :func:`sins.injection.allocate_requirements`: the largest factor s on their σ that meets the
    requirement with the others on. While white noise dominates the residuals, σ ∝ T^(−1/2), so
    T = T_ref/s²; repeated once from that T (the random walk's part, ∝ T^(1/2), then enters at the
    right dwell). Direct evaluation: the grid dwell ⌈T/step⌉·step, moved down while one step
    shorter still meets and up until it meets (each step a full :func:`calibrated` → error budget →
    injection accuracy). With a table the gyro's table-calibrated terms do not scale with the dwell,
    so the dwell is found by direct evaluation alone: doubling from one step, then bisection, to the
    dwell that meets with one step shorter failing. ValueError naming an argument; a requirement no
    plan meets (the plan-independent terms alone break it) gives ``plan=None`` with the ``reason``
    and numbers."""
    for name, v in (("h_perigee_3sigma", h_perigee_3sigma), ("inclination_3sigma", inclination_3sigma),
                    ("reference_dwell", reference_dwell), ("max_dwell", max_dwell)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
    step = float(dt if step is None else step)
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step: must be a finite number > 0 [s], got {step!r}")
    n_step = step / dt
    if abs(n_step - round(n_step)) > 1e-9 * max(n_step, 1.0) or round(n_step) < 1:
        raise ValueError(f"step: must be a whole number of dt = {dt!r} s, got {step!r}")
    if isinstance(layouts, str):
        layouts = (layouts,)
    layouts = tuple(layouts)
    if not layouts:
        raise ValueError("layouts: expected one or more of " + ", ".join(LAYOUTS))
    for lay in layouts:
        if lay not in LAYOUTS:
            raise ValueError(f"layouts: unknown layout {lay!r}; known: {', '.join(LAYOUTS)}")
    table = None
    turn_range = range(0, 1)
    if table_rate is not None:
        v = table_rate
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise ValueError(f"table_rate: must be a finite number > 0 [rad/s], got {v!r}")
        for name, v in (("min_turns", min_turns), ("max_turns", max_turns)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ValueError(f"{name}: must be an integer ≥ 0, got {v!r}")
        if max_turns < max(min_turns, 1):
            raise ValueError(f"max_turns: must be ≥ max(min_turns, 1) = {max(min_turns, 1)}, got {max_turns!r}")
        _cal.rate_table(float(table_rate), 1, axes=table_axes)  # refuses bad axes, naming them
        table = (float(table_rate), table_axes)
        turn_range = range(int(min_turns), int(max_turns) + 1)
        for n in turn_range:  # a turning segment must be whole samples of dt
            seg = 2.0 * math.pi * n / table[0] / dt
            if n and abs(seg - round(seg)) > 1e-6:
                raise ValueError(f"table_rate: one turn at {table_rate!r} rad/s ({2 * math.pi / table[0]!r} s) is "
                                 f"not a whole number of dt = {dt!r} s ({n} turns: {seg * dt!r} s)")
    gyro, accel = _default_imu(gyro, accel)
    truth = _default_truth(truth)
    req = (float(h_perigee_3sigma), float(inclination_3sigma))
    requirements = {"h_perigee": req[0] / 3.0, "i": req[1] / 3.0}
    R, V = np.asarray(truth["R_B"][-1], dtype=float), np.asarray(truth["V_B"][-1], dtype=float)
    k, x0 = _injection.equator_frame(truth["spin_axis_B"])
    n_max = math.floor(max_dwell / step)

    def meets(hi: tuple[float, float]) -> bool:
        return hi[0] <= req[0] and hi[1] <= req[1]

    def hi_at(lay: str, n: int, turns: int) -> tuple[float, float]:
        gp = table_gyro_parameters if turns else gyro_parameters
        return _evaluate(_plan(lay, n * step, table, turns), truth, gyro, accel, site, dt, fixture_errors, gp,
                         accel_parameters, output_every)[0]

    def estimated(gp) -> set[str]:
        """The terms a plan calibrating the gyro in ``gp`` sets (the others keep their σ: plan-independent)."""
        return {f"gyro.{k}" for k in gp} | {f"accel.{k}" for k in accel_parameters}

    def allowed_dwell(layout: str, t_ref: float) -> tuple[float, tuple[float, float]]:
        g2, a2 = _cal.calibrated(gyro, accel, LAYOUTS[layout](t_ref), site, dt, fixture_errors, gyro_parameters,
                                 accel_parameters)
        b, _ = _flight_budget(truth, g2, a2, output_every)
        i = len(b.total.t) - 1
        cal_P, cal_m = np.zeros((9, 9)), np.zeros(6)
        parts = {}
        for n, r in b.contributions.items():
            P, m = r.covariance[i], np.concatenate([r.mean_R_B[i], r.mean_V_B[i]])
            if n in estimated(gyro_parameters):
                cal_P, cal_m = cal_P + P, cal_m + m
            else:
                parts[n] = (P, m)
        others_P = sum((p for p, _ in parts.values()), np.zeros((9, 9)))
        others_m = sum((m for _, m in parts.values()), np.zeros(6))
        floor = injection_3sigma(_injection.injection_accuracy(others_P, R, V, k, x0))
        # The others as one part: "with_others" of the calibration is the same (its base is their sum
        # either way) and the allocation bisects for 2 parts, not one per term (5x less time).
        two = {"others": (others_P, others_m), "calibration": (cal_P, cal_m)}
        s = _injection.allocate_requirements(two, requirements, R, V, k, x0)["calibration"]["with_others"]
        return (t_ref / (s * s) if s > 0 else math.inf), floor

    def static_search(lay: str) -> dict[str, Any]:
        """The layout without a table: the closed route, then the grid (the docstring's first route)."""
        t1, fl = allowed_dwell(lay, float(reference_dwell))
        if not math.isfinite(t1):
            return {"closed_dwell": math.inf, "dwell": math.nan, "reason": "others", "floor": fl}
        t2, _ = allowed_dwell(lay, max(1, round(t1 / step)) * step)  # the refinement, from a grid dwell
        n = min(max(1, math.ceil(t2 / step - 1e-9)), n_max)
        hi = hi_at(lay, n, 0)
        if not meets(hi):  # up: doubling steps from n + 1, then bisection (a gyro term the plan leaves is
            # not ∝ T^(−1/2), so the closed route may fall far short)
            up = _first_meeting(lambda m: hi_at(lay, m, 0), meets, n_max, n + 1) if n < n_max else None
            if up is None:
                return {"closed_dwell": t2, "dwell": math.nan, "reason": "max_dwell", "floor": fl}
            lo = up[2] if up[2] is not None else (n, hi)
            return {"closed_dwell": t2, "closed_dwell_first": t1, "n": up[0], "hi": up[1],
                    "shorter": (lo[0] * step, lo[1][0], lo[1][1]), "floor": fl}
        shorter = None
        while n > 1:
            lo = hi_at(lay, n - 1, 0)
            if meets(lo):
                n, hi = n - 1, lo
            else:
                shorter = ((n - 1) * step, lo[0], lo[1])
                break
        return {"closed_dwell": t2, "closed_dwell_first": t1, "n": n, "hi": hi, "shorter": shorter, "floor": fl}

    def floor_of(gp) -> tuple[float, float]:
        """3σ (h_perigee, i) of the terms a plan calibrating the gyro in ``gp`` leaves as they are."""
        b, _ = _flight_budget(truth, gyro, accel, output_every)
        i = len(b.total.t) - 1
        P = sum((r.covariance[i] for n, r in b.contributions.items() if n not in estimated(gp)), np.zeros((9, 9)))
        return injection_3sigma(_injection.injection_accuracy(P, R, V, k, x0))

    def table_search(lay: str, turns: int) -> dict[str, Any]:
        found = _first_meeting(lambda n: hi_at(lay, n, turns), meets, n_max)
        if found is None:
            return {"closed_dwell": math.nan, "dwell": math.nan, "reason": "max_dwell"}
        n, hi, lo = found
        return {"closed_dwell": math.nan, "n": n, "hi": hi,
                "shorter": None if lo is None else (lo[0] * step, lo[1][0], lo[1][1])}

    candidates: dict[str, dict[str, Any]] = {}
    floor = (math.nan, math.nan)
    table_floor = floor_of(table_gyro_parameters) if table is not None else None
    for lay in layouts:
        P = len(LAYOUTS[lay](step))
        by_turns: dict[int, dict[str, Any]] = {}
        best: dict[str, Any] | None = None
        for turns in turn_range:
            t_table = table_time(table[0], turns, table[1]) if turns else 0.0
            if best is not None and t_table + P * step >= best["total"]:
                break  # this table alone, with the shortest dwell, is already no shorter
            if turns and not meets(table_floor):
                by_turns[turns] = {"closed_dwell": math.nan, "dwell": math.nan, "reason": "others"}
                break  # the terms no table sets break it: no number of turns meets it
            c = static_search(lay) if turns == 0 else table_search(lay, turns)
            if "floor" in c:
                floor = c.pop("floor")
            if "n" in c:
                n, hi = c.pop("n"), c.pop("hi")
                c.update({"dwell": n * step, "positions": P, "turns": turns, "table_time": t_table,
                          "total": P * n * step + t_table, "hp3": hi[0], "i3": hi[1],
                          "margin": min(req[0] / hi[0], req[1] / hi[1])})
                if best is None or c["total"] < best["total"]:
                    best = c
            by_turns[turns] = c
        if best is None:
            last = by_turns[max(by_turns)]
            candidates[lay] = {"closed_dwell": last.get("closed_dwell", math.nan), "dwell": math.nan,
                               "reason": last.get("reason", "max_dwell"), "by_turns": by_turns}
        else:
            candidates[lay] = dict(best, by_turns=by_turns)
    found = [lay for lay in layouts if math.isfinite(candidates[lay].get("dwell", math.nan))]
    if table_floor is not None:  # the limit with a table: the terms it leaves as they are
        floor = table_floor
    if not found:
        tab = f" with up to {max(turn_range)} turns of the table" if table else ""
        why = [f"{lay}: " + ("the plan-independent terms alone give 3σ h_perigee "
                             f"{floor[0] / 1e3:.4g} km, inclination {floor[1] * _RAD2DEG:.4g} deg"
                             if candidates[lay]["reason"] == "others"
                             else f"no dwell up to {max_dwell:g} s{tab} meets it")
               for lay in layouts]
        return ShortestPlan(None, "", math.nan, math.nan, math.nan, math.nan, 0.0, None, candidates, req, floor,
                            "no plan meets the requirement: " + "; ".join(why), 0, table)
    # Shortest total time; a tie goes to the fewer positions (fewer turns, which the model does not
    # time), then to the fewer turns of the table.
    best = min(found, key=lambda lay: (candidates[lay]["total"], candidates[lay]["positions"],
                                       candidates[lay]["turns"]))
    c = candidates[best]
    return ShortestPlan(_plan(best, c["dwell"], table, c["turns"]), best, c["dwell"], c["total"], c["hp3"], c["i3"],
                        c["margin"], c["shorter"], candidates, req, floor, "", c["turns"], table)


def shortest_plan_rows(result: ShortestPlan) -> list[dict[str, Any]]:
    """One row per layout and number of turns searched: the closed route's dwell (NaN with a table),
    the grid dwell found, the turns and the table's time, total time, 3σ h_perigee [km] and
    inclination [deg], the margin, and the failing one-step-shorter dwell."""
    rows = []
    for lay, best in result.candidates.items():
        for turns, c in best.get("by_turns", {0: best}).items():
            sh = c.get("shorter")
            rows.append({"layout": lay, "turns": turns, "closed_dwell_s": c.get("closed_dwell", math.nan),
                         "dwell_s": c.get("dwell", math.nan), "positions": len(LAYOUTS[lay](1.0)),
                         "table_s": table_time(result.table[0], turns, result.table[1]) if turns else 0.0,
                         "total_s": c.get("total", math.nan),
                         "hp3_km": c.get("hp3", math.nan) / 1e3, "i3_deg": c.get("i3", math.nan) * _RAD2DEG,
                         "margin": c.get("margin", math.nan),
                         "shorter_dwell_s": sh[0] if sh else math.nan,
                         "shorter_hp3_km": sh[1] / 1e3 if sh else math.nan,
                         "shorter_i3_deg": sh[2] * _RAD2DEG if sh else math.nan,
                         "chosen": result.plan is not None and lay == result.layout and turns == result.turns})
    return rows


def shortest_plan_markdown(result: ShortestPlan) -> str:
    req = f"3σ h_perigee ≤ {result.requirement[0] / 1e3:g} km, 3σ i ≤ {result.requirement[1] * _RAD2DEG:g} deg"
    lines = [f"Requirement: {req} (3σ = 3 × RMS, every active term on). Plan-independent terms alone: "
             f"{result.floor[0] / 1e3:.4g} km, {result.floor[1] * _RAD2DEG:.3g} deg.", ""]
    if result.table is not None:
        lines[0] += (f" A rate table at {result.table[0] * _RAD2DEG:g} deg/s about {result.table[1]} after the "
                     "positions, its turns searched (its turning time counted in the total).")
    if result.plan is None:
        lines.append(f"**{result.reason}.**")
    else:
        tab = f" and {result.turns} turn{'s' if result.turns != 1 else ''} of the table" if result.turns else ""
        lines.append(f"Shortest plan: **{result.layout}-position, {result.dwell:g} s per position{tab}, "
                     f"{result.total:g} s in all**: 3σ h_perigee {result.hp3 / 1e3:.4g} km, i "
                     f"{result.i3 * _RAD2DEG:.3g} deg, margin ×{result.margin:.4g}.")
    lines += ["", "| layout | turns | closed-route dwell [s] | grid dwell [s] | table [s] | total [s] | 3σ h_p [km] "
              "| 3σ i [deg] | margin | one step shorter: dwell [s], 3σ h_p [km] |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for r in shortest_plan_rows(result):
        lines.append(f"| {r['layout']}{' (chosen)' if r['chosen'] else ''} | {r['turns']} | {_g(r['closed_dwell_s'])} | "
                     f"{_g(r['dwell_s'])} | {_g(r['table_s'])} | {_g(r['total_s'])} | {_g(r['hp3_km'])} | "
                     f"{_g(r['i3_deg'], 3)} | {_g(r['margin'], 4)} | {_g(r['shorter_dwell_s'])}, "
                     f"{_g(r['shorter_hp3_km'])} |")
    return "\n".join(lines) + "\n"


# ---- the residual table and the sensor file ------------------------------------------------------------

#: Datasheet unit of each parameter group per sensor: (sins.sensors.UNITS dimension, unit).
_UNIT = {("gyro", "bias"): ("gyro_rate", "deg/h"), ("accel", "bias"): ("accel_rate", "ug"),
         ("gyro", "scale_factor"): ("relative", "ppm"), ("accel", "scale_factor"): ("relative", "ppm"),
         ("gyro", "misalignment"): ("angle", "arcsec"), ("accel", "misalignment"): ("angle", "arcsec"),
         ("gyro", "g_sensitivity"): ("gyro_g_sensitivity", "deg/h/g")}


def _factor(sensor: str, group: str) -> tuple[float, str]:
    if (sensor, group) not in _UNIT:
        raise ValueError(f"parameter: {group!r} is the gyro's only (the {sensor} has no such parameter)")
    dim, unit = _UNIT[(sensor, group)]
    return UNITS[dim][normalise_unit(unit)], unit


def parameter_unit(sensor: str, parameter: str) -> tuple[float, str]:
    """(SI per datasheet unit, the unit) of one of :data:`sins.calibration.PARAMETER_NAMES` of a
    sensor ('gyro' bias °/h, 'accel' bias µg; scale factor ppm; misalignment arcsec; the gyro's
    g-sensitivity °/h/g, i.e. rad/s per m/s² × 180·3600/π × 9.80665)."""
    if sensor not in ("gyro", "accel"):
        raise ValueError(f"sensor: must be 'gyro' or 'accel', got {sensor!r}")
    if parameter not in _cal.PARAMETER_NAMES:
        raise ValueError(f"parameter: expected one of {', '.join(_cal.PARAMETER_NAMES)}, got {parameter!r}")
    return _factor(sensor, parameter.split("[", 1)[0])


def calibration_rows(run: _cal.CalibrationRun) -> list[dict[str, Any]]:
    """One row per sensor and estimated parameter of a :class:`sins.calibration.CalibrationRun`, in
    datasheet units (:func:`parameter_unit`): ``estimate``, ``sigma`` (the predicted residual σ, when
    the run has it) and, for a simulated run, ``true`` (the realization's value) and ``error``
    (estimate − true)."""
    if not isinstance(run, _cal.CalibrationRun):
        raise TypeError(f"run: expected a sins.calibration.CalibrationRun, got {type(run).__name__}")
    rows = []
    for sensor, est in run.estimates.items():
        pred, true = run.predicted.get(sensor), run.truth.get(sensor)
        for idx, (name, on) in enumerate(zip(_cal.PARAMETER_NAMES, est.estimated)):
            if not on:
                continue
            f, unit = parameter_unit(sensor, name)
            row: dict[str, Any] = {"sensor": sensor, "parameter": name, "unit": unit, "estimate": float(est.theta[idx]) / f}
            if true is not None:
                row["true"] = float(true[idx]) / f
                row["error"] = float(est.theta[idx] - true[idx]) / f
            if pred is not None:
                row["sigma"] = float(pred.sigma[idx]) / f
            rows.append(row)
    return rows


def position_residual_rows(run: _cal.CalibrationRun) -> list[dict[str, Any]]:
    """Per segment of the plan and sensor: the measured mean minus the model's mean after the
    estimate (the fit's residuals), per axis in the bias unit (°/h, µg)."""
    rows = []
    for sensor, est in run.estimates.items():
        f, unit = parameter_unit(sensor, "bias[x]")
        for p, seg in enumerate(run.plan.segments):
            rows.append({"sensor": sensor, "position": p, "name": seg.name, "unit": unit,
                         **{f"residual_{a}": float(est.residuals[p, i]) / f for i, a in enumerate("xyz")}})
    return rows


def calibration_document(run: _cal.CalibrationRun, source: str = "") -> dict[str, Any]:
    """The calibration file's content (``calibration.json``): the plan, the site, the sample period,
    ``source`` (how the samples were obtained) and per sensor the estimated parameters
    {name: {estimate, unit[, true, error][, sigma]}} as :func:`calibration_rows`."""
    sensors: dict[str, Any] = {}
    for r in calibration_rows(run):
        sensors.setdefault(r["sensor"], {})[r["parameter"]] = {k: v for k, v in r.items()
                                                               if k not in ("sensor", "parameter")}
    return {"plan": run.plan.name, "positions": len(run.plan), "duration_s": run.plan.duration,
            "sample_period_s": run.dt, "site": {"latitude_deg": math.degrees(run.site.latitude),
                                                "height_m": run.site.height},
            "source": source, "convention": "x~ = (I + diag(k) + M) x + b; M[i,j] sensor axis i to body axis j",
            "sensors": sensors}


def residual_rows(gyro, accel, plan: _cal.Plan, site: _cal.Site | None = None, dt: float = _montecarlo.PAPER_T0,
                  fixture_errors: _cal.FixtureErrors | None = None, gyro_parameters=("bias",),
                  accel_parameters=_ALL_GROUPS) -> list[dict[str, Any]]:
    """Per sensor and estimated parameter: the residual σ after ``plan`` in datasheet units (bias
    °/h or µg, scale factor ppm, misalignment arcsec) and its parts (white noise, random walk,
    fixture), beside the σ before (the IMU as given)."""
    gyro, accel = _default_imu(gyro, accel)
    site = _cal.Site() if site is None else site
    before_field = {"bias": "bias_sigma", "scale_factor": "scale_factor_sigma", "misalignment": "misalignment_sigma",
                    "g_sensitivity": "g_sensitivity_sigma"}
    rows = []
    for sensor, p, groups in (("gyro", gyro, gyro_parameters), ("accel", accel, accel_parameters)):
        if not groups:
            continue
        r = _cal.residual_covariance(plan, site, p, sensor, dt, groups, fixture_errors)
        parts = {k: np.sqrt(np.clip(np.diag(getattr(r, k)), 0.0, None)) for k in ("white", "random_walk", "fixture")}
        for idx, (name, on) in enumerate(zip(_cal.PARAMETER_NAMES, r.estimated)):
            if not on:
                continue
            group = name.split("[", 1)[0]
            f, unit = _factor(sensor, group)
            before = np.asarray(getattr(p, before_field[group], 0.0), dtype=float)
            b = float(before) if before.ndim == 0 else float(before[idx % 3])
            rows.append({"sensor": sensor, "parameter": name, "unit": unit, "before": b / f,
                         "sigma": float(r.sigma[idx]) / f, "white": float(parts["white"][idx]) / f,
                         "random_walk": float(parts["random_walk"][idx]) / f, "fixture": float(parts["fixture"][idx]) / f})
    return rows


def residual_markdown(rows: Sequence[dict[str, Any]], plan: _cal.Plan) -> str:
    lines = [f"Residual σ after the plan {plan.name!r} ({len(plan)} positions, {plan.duration:g} s): the analytic "
             "covariance of the least-squares estimate (sins.calibration.residual_covariance), its parts, and the σ "
             "before calibration.", "",
             "| sensor | parameter | unit | before | residual σ | white noise | random walk | fixture |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['sensor']} | `{r['parameter']}` | {r['unit']} | {_g(r['before'])} | **{_g(r['sigma'])}** | "
                     f"{_g(r['white'])} | {_g(r['random_walk'])} | {_g(r['fixture'])} |")
    return "\n".join(lines) + "\n"


def systematic_rows(result: _cal.SystematicCalibration) -> list[dict[str, Any]]:
    """One row per sensor state of the systematic calibration's filter (bias, scale factor and,
    with them, the misalignments per sensor and axis, ``result.states``;
    :func:`sins.calibration.systematic_calibration`) in datasheet units
    (:func:`parameter_unit`): ``estimate``, ``true`` (the realization's value), ``error``
    (estimate − true), ``sigma`` (the filter's final σ) and ``prior`` (its initial σ)."""
    if not isinstance(result, _cal.SystematicCalibration):
        raise TypeError(f"result: expected a sins.calibration.SystematicCalibration, got {type(result).__name__}")
    est, true = result.vector(), result.true_vector()
    rows = []
    for i, state in enumerate(result.states):
        sensor, name = state.split(".", 1)
        f, unit = parameter_unit(sensor, name)
        rows.append({"sensor": sensor, "parameter": name, "unit": unit, "estimate": float(est[i]) / f,
                     "true": float(true[i]) / f, "error": float(est[i] - true[i]) / f,
                     "sigma": float(result.sigma[i]) / f, "prior": float(result.prior_sigma[i]) / f})
    return rows


def systematic_markdown(rows: Sequence[dict[str, Any]], plan: _cal.Plan) -> str:
    mis = any(r["parameter"].startswith("misalignment") for r in rows)
    lines = [f"The systematic calibration through the plan {plan.name!r} ({len(plan)} segments, {plan.duration:g} s): "
             f"the {33 if mis else 21}-state aided filter with zero-velocity and known-position updates "
             "(sins.calibration.systematic_calibration). "
             + ("The misalignments are estimated with the biases and scale factors." if mis else
                "The misalignment is not estimated (the IMU has none): it keeps its prior."), "",
             "| sensor | parameter | unit | prior σ | filter σ | estimate | true | error |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['sensor']} | `{r['parameter']}` | {r['unit']} | {_g(r['prior'])} | **{_g(r['sigma'])}** | "
                     f"{_g(r['estimate'])} | {_g(r['true'])} | {_g(r['error'])} |")
    return "\n".join(lines) + "\n"

def _toml_number(v: float) -> str:
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"sensor set: cannot write the non-finite number {x!r} to TOML")
    return repr(x)


def sensor_set_toml(gyro, accel, sample_period: float, comment: str = "") -> str:
    """A sensor set as the TOML a study file's ``[sensors.NAME]`` or ``--imu-model`` reads (a bare
    set: ``sample_period``, ``[gyro]``, ``[accel]``, each with ``preset = "none"`` and every
    SensorErrorParams field in SI, floats in their shortest round-trip form); ``comment`` lines
    head the file."""
    lines = [f"# {c}" if c else "#" for c in comment.splitlines()] if comment else []
    lines += [f"sample_period = {_toml_number(sample_period)}", ""]
    for name, p in (("gyro", gyro), ("accel", accel)):
        lines += [f"[{name}]", 'preset = "none"']
        for f in PARAM_FIELDS:
            a = np.asarray(getattr(p, f), dtype=float)
            if a.ndim == 0:
                lines.append(f"{f} = {_toml_number(a)}")
            elif a.ndim == 1:
                lines.append(f"{f} = [" + ", ".join(_toml_number(x) for x in a) + "]")
            else:
                lines.append(f"{f} = [" + ", ".join("[" + ", ".join(_toml_number(x) for x in r) + "]" for r in a) + "]")
        lines.append("")
    return "\n".join(lines)
