"""Stage 3 of a study, plan (:func:`plan`): the trajectory solved (an unreachable orbit is an error
naming ``orbit.altitude``), the experiments expanded (``mode = "each"``/``"each_then_all"``,
``terms = "all"``) and their cost counted (:func:`calibrate`, :meth:`Plan.table`)."""
from __future__ import annotations

import dataclasses
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import trajectory as _trajectory
from ..aiding import gnss_settings
from ..budget import MODELLED_TERMS, aided_covariance, covariance, error_budget
from ..montecarlo import monte_carlo
from ..trajectory import truth_base_frame, truth_gravity
from .resolution import launch_overrides, load_truth, orbit_text, set_objects, truth_duration
from .schema import StudyError, sensor_term_names
from .units import ELSEWHERE, vehicle_fields

__all__ = ["Experiment", "Plan", "plan", "calibrate", "modelled_terms", "sensor_objects", "gnss_arguments",
           "SourceSigma", "AidedBudget", "aided_budget"]


@dataclasses.dataclass
class Experiment:
    """One expanded experiment: a sensor set and the error terms switched on."""

    name: str
    sensors: str
    terms: tuple[str, ...]
    runs: int
    seed: int
    #: ``mode = "closed_loop"``: the closed-loop ascent of these terms (sins.closed_loop), each
    #: term beside its open-loop linear prediction, instead of the Monte Carlo.
    closed_loop: bool = False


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
                     f"{r['orbit']['cutoff_time']:g} s, {orbit_text(r['orbit'])} "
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
        mod = modelled_terms(e.terms)
        first_single = next((x for x in self.experiments
                             if x.sensors == e.sensors and len(modelled_terms(x.terms)) == 1), None)
        cov = c.get("seconds_per_covariance", 0.0) if mod and (len(mod) > 1 or first_single is e) else 0.0
        return e.runs * self.steps * per_m + cov

    def _budget_sets(self) -> list[str]:
        if "comparison" not in self.resolved["output"]["tables"] and \
                "comparison" not in self.resolved["output"]["figures"]:
            return []
        return list(dict.fromkeys(e.sensors for e in self.experiments if e.terms))


def gnss_arguments(res: dict[str, Any]) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    """The ``gnss=`` and ``aided=`` arguments of :func:`sins.monte_carlo` for a resolved study's
    [gnss] table (:func:`sins.aiding.gnss_settings`; the filter model = the truth model, the library's
    default), or (None, None) without it."""
    g = res.get("gnss")
    if g is None:
        return None, None
    return (gnss_settings(g["rate"], g["sigma_position"], g["sigma_velocity"], g["latency"], g["outages"]),
            {"gain": g["gain"]})


@dataclasses.dataclass
class SourceSigma:
    """One source's true per-axis RMS of an aided budget (n_out, 3) [m, m/s, rad], named as
    :class:`sins.budget.CovarianceResult`'s so that the study's tables read either."""

    t: np.ndarray
    rms_R_B: np.ndarray
    rms_V_B: np.ndarray
    rms_phi_B: np.ndarray


@dataclasses.dataclass
class AidedBudget:
    """A sensor set's aided error budget in the shape of :class:`sins.budget.ErrorBudget` that the
    comparison table reads (``terms``, ``contributions``, ``total``): the sources of
    :func:`sins.aided_covariance` ``(..., budget=True)`` (its sensor terms and the GNSS noise), the
    total being Σ (``result``, the :class:`sins.budget.AidedCovarianceResult`)."""

    terms: tuple[str, ...]
    contributions: dict[str, SourceSigma]
    total: Any
    result: Any


def aided_budget(truth, gnss: dict[str, Any], gyro, accel, terms: tuple[str, ...], output_every: float,
                 coning_samples: int) -> AidedBudget:
    """The aided budget of ``terms`` (modelled ones only) of one sensor set (filter model = truth model)."""
    r = aided_covariance(truth, gnss, gyro=gyro, accel=accel, terms=modelled_terms(terms), output_every=output_every,
                         coning_samples=coning_samples, budget=True)
    contributions = {name: SourceSigma(r.t, sig["R_B"], sig["V_B"], sig["phi_B"]) for name, sig in r.sigma_term.items()}
    return AidedBudget(tuple(r.terms), contributions, r, r)


def modelled_terms(terms: tuple[str, ...]) -> tuple[str, ...]:
    """The subset of ``terms`` the linear covariance analysis models (sins.budget.MODELLED_TERMS)."""
    return tuple(t for t in terms if t in MODELLED_TERMS)


def sensor_objects(d: dict[str, Any]):
    """A resolved sensor set as the (gyro, accel) it flies (calibrated if it names a calibration:
    :func:`sins.study.resolution.set_objects`)."""
    return set_objects(d)


def plan(res: dict[str, Any], truth: dict[str, Any] | None = None) -> Plan:
    """Solve the trajectory and expand the experiments of a resolved study (nothing written).

    An unreachable orbit (or any scenario the solver refuses) is a :class:`StudyError` naming the
    key path (``orbit.altitude``, ``vehicle.stage2_thrust``, ...).
    """
    seconds: dict[str, float] = {}
    t0 = time.perf_counter()
    if truth is None and "truth" in res:
        truth = load_truth(res["truth"], Path.cwd())[1]
    elif truth is None:
        try:
            truth = _trajectory.launch_vehicle_trajectory(dt=res["simulation"]["dt"], **launch_overrides(res))
        except (ValueError, TypeError) as exc:
            field, _, msg = str(exc).partition(": ")
            path = ELSEWHERE.get(field, f"vehicle.{field}" if field in vehicle_fields() else field)
            raise StudyError(path, f"the launch solver cannot fly this scenario: {msg or exc}") from None
    seconds["trajectory"] = time.perf_counter() - t0
    sensors = {name: sensor_objects(d) for name, d in res["sensors"].items()}
    all_terms = sensor_term_names()
    sim = res["simulation"]
    grav = truth_gravity(truth)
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
    gnss, _aided = gnss_arguments(res)
    if gnss is not None and wants_comparison:  # the comparison of the aided system: its own budget
        for s in budgets:
            g, a = sensors[s]
            budgets[s] = aided_budget(truth, gnss, g, a, active[s], sim["output_every"], sim["coning_samples"])
    seconds["budgets"] = time.perf_counter() - t0
    exps: list[Experiment] = []
    for e in res["experiment"]:
        terms = tuple(active[e["sensors"]]) if e["terms"] == "all" and e["mode"] != "together" else (
            all_terms if e["terms"] == "all" else tuple(e["terms"]))
        if e["mode"] == "together":
            exps.append(Experiment(e["name"], e["sensors"], terms, e["runs"], e["seed"]))
            continue
        if e["mode"] == "closed_loop":
            exps.append(Experiment(e["name"], e["sensors"], terms, e["runs"], e["seed"], closed_loop=True))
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
    sim = p.resolved["simulation"]
    n = p.steps
    k = max(12, (n // 10) // 12 * 12)  # a multiple of every coning_samples (1..4): one output at its end
    # The first k samples, as a truth of their own (the output step must divide it: one output).
    cut = {key: np.asarray(p.truth[key])[: k + 1] for key in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S")}
    cut.update({key: np.asarray(p.truth[key])[:k] for key in ("dtheta_S", "dv_S")})
    cut["dt"] = p.truth["dt"]
    grav = truth_gravity(p.truth)
    g, a = next(iter(p.sensors.values()))
    t_span = float(cut["t"][-1] - cut["t"][0])
    all_terms = sensor_term_names()
    gnss, aided = gnss_arguments(p.resolved)
    if gnss is not None:  # the aided runs: the fixes of the cut's span (its outages are the study's, cut to it)
        t_cut = float(cut["t"][-1])
        gnss = {**gnss, "outages": [(s0, min(e0, t_cut)) for s0, e0 in gnss["outages"] if s0 < t_cut]}
        aided = {**aided, "base": truth_base_frame(p.truth)}  # the cut has no site of its own
        # every term the aided covariance models with "all" (the study refuses the others by key)
        all_terms = tuple(t for t in all_terms if t in MODELLED_TERMS)
    per = {}
    for label, terms in (("one", all_terms[:1]), ("all", all_terms)):
        best = math.inf
        for _ in range(2):  # the faster of two: the first call of a process pays for its warm-up
            t0 = time.perf_counter()
            monte_carlo(cut, gyro=g, accel=a, terms=terms, runs=runs, seed=0, threads=sim["threads"],
                        output_every=t_span, coning_samples=sim["coning_samples"], progress=False, gnss=gnss,
                        aided=aided, **grav)
            best = min(best, time.perf_counter() - t0)
        per[label] = best / (runs * k)
    t0 = time.perf_counter()
    if gnss is None:
        covariance(p.truth, gyro=g, accel=a, terms=all_terms[:1], output_every=sim["output_every"], **grav)
    else:
        aided_covariance(p.truth, gnss_arguments(p.resolved)[0], gyro=g, accel=a, terms=all_terms[:1],
                         output_every=sim["output_every"], coning_samples=sim["coning_samples"])
    cov = time.perf_counter() - t0
    p.calibration = {"runs": runs, "threads": sim["threads"] or (os.cpu_count() or 1),
                     "seconds_per_run_step": per["one"], "seconds_per_run_step_all": per["all"],
                     "terms": len(all_terms), "seconds_per_covariance": cov, "seconds_per_budget": 4.0 * cov}
    return p.calibration
