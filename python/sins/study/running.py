"""Stage 4 of a study, run (:func:`run_plan`): each experiment's Monte Carlo beside its linear
covariance, and each sensor set's covariance error budget. With [gnss], the Monte Carlo of the
GNSS-aided system (``sins.monte_carlo(..., gnss=, aided=)``) beside its aided covariance
(``sins.aided_covariance``, filter model = truth model). A ``mode = "closed_loop"`` experiment runs
the closed-loop ascent instead (:func:`sins.closed_loop.compare_linear`: each term alone beside its
open-loop linear prediction, and the envelopes of all its terms together)."""
from __future__ import annotations

import dataclasses
import sys
import time
from typing import Any, Callable

import numpy as np

from .. import stats as _stats
from ..closed_loop import ClosedLoopComparison, ClosedLoopResult, compare_linear, run_closed_loop
from ..budget import aided_covariance, covariance, error_budget
from ..montecarlo import monte_carlo
from ..trajectory import truth_gravity
from .planning import Experiment, Plan, gnss_arguments, modelled_terms
from .resolution import launch_overrides

__all__ = ["ExperimentResult", "ClosedLoopExperiment", "StudyResult", "run_plan"]

_MC_ATTR = {"R": "runs_R_B", "V": "runs_V_B", "theta": "runs_phi_B"}


@dataclasses.dataclass
class ExperimentResult:
    """One experiment's Monte Carlo and covariance statistics (SI: m, m/s, rad)."""

    experiment: Experiment
    t: np.ndarray                                  # output times [s]
    stats: dict[str, dict[str, np.ndarray]]        # quantity -> sins.stats.vector_error_statistics
    runs_x: dict[str, np.ndarray]                  # quantity -> (runs, n_out, 3)
    mc: Any                                        # sins.MonteCarloResult
    cov: Any | None                                # sins.budget.CovarianceResult of the modelled terms
    #                                                (with [gnss]: sins.budget.AidedCovarianceResult)
    cov_axis: dict[str, np.ndarray] | None         # quantity -> pooled per-axis covariance RMS (n_out,)
    seconds: float


@dataclasses.dataclass
class ClosedLoopExperiment:
    """A ``mode = "closed_loop"`` experiment: each term alone against its linear prediction
    (``comparison``), and all its terms together (``together``, its envelopes every output period)
    beside their linear prediction (``linear``, the RSS; None without a sensor term)."""

    experiment: Experiment
    comparison: ClosedLoopComparison
    together: ClosedLoopResult
    linear: Any
    seconds: float


@dataclasses.dataclass
class StudyResult:
    plan: Plan
    experiments: dict[str, ExperimentResult]
    timings: dict[str, float]
    closed_loop: dict[str, ClosedLoopExperiment] = dataclasses.field(default_factory=dict)


def _closed_loop_experiment(p: Plan, e: Experiment, progress: bool) -> ClosedLoopExperiment:
    """The closed-loop ascent of a ``mode = "closed_loop"`` experiment (the study's scenario, step,
    coning samples and threads; the experiment's sensor set, terms, runs and seed)."""
    t0 = time.perf_counter()
    sim = p.resolved["simulation"]
    g, a = p.sensors[e.sensors]
    kw = dict(runs=e.runs, seed=e.seed, dt=sim["dt"], gyro=g, accel=a, threads=sim["threads"], progress=progress,
              coning_samples=sim["coning_samples"], **launch_overrides(p.resolved))
    cmp = compare_linear(e.terms, trajectory_every=sim["output_every"], **kw)
    if len(e.terms) == 1:
        together = cmp.results[e.terms[0]]
        linear = cmp.linear.get(e.terms[0])
    else:
        together = run_closed_loop(e.terms, trajectory_every=sim["output_every"], **kw)
        linear = cmp.rss
    return ClosedLoopExperiment(e, cmp, together, linear, time.perf_counter() - t0)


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

    sim = p.resolved["simulation"]
    grav = truth_gravity(p.truth)
    gnss, aided = gnss_arguments(p.resolved)
    # The covariance of an experiment of one modelled term is that term's contribution to an error
    # budget (the terms are independent): one budget per sensor set serves all its one-term
    # experiments in one pass (sins.error_budget, the windowed route of docs/covariance.md §3.2),
    # at the cost of about one joint propagation. Experiments of several terms use the joint
    # sins.covariance (the independent route; tests hold the two to round-off).
    single: dict[str, set[str]] = {}
    for e in p.experiments:
        mod = modelled_terms(e.terms)
        if len(mod) == 1 and not e.closed_loop:
            single.setdefault(e.sensors, set()).add(mod[0])
    single_cov: dict[str, dict[str, Any]] = {}

    def experiment_covariance(e: Experiment, mod: tuple[str, ...]) -> Any:
        g, a = p.sensors[e.sensors]
        if gnss is not None:  # the aided system: the GNSS noise alone without sensor terms (ideal mode)
            return aided_covariance(p.truth, gnss, gyro=g, accel=a, terms=mod, output_every=sim["output_every"],
                                    coning_samples=sim["coning_samples"])
        if len(mod) != 1:
            return covariance(p.truth, gyro=g, accel=a, terms=mod, output_every=sim["output_every"],
                              store_covariance=True, **grav)
        if e.sensors not in single_cov:  # contributions by term name, whatever the order given
            single_cov[e.sensors] = error_budget(p.truth, gyro=g, accel=a, terms=sorted(single[e.sensors]),
                                                 output_every=sim["output_every"], store_covariance=True,
                                                 **grav).contributions
        return single_cov[e.sensors][mod[0]]

    out: dict[str, ExperimentResult] = {}
    closed: dict[str, ClosedLoopExperiment] = {}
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
            if e.closed_loop:
                closed[e.name] = _closed_loop_experiment(p, e, progress=False)
                timings[e.name] = closed[e.name].seconds
                bar_r.update(e.runs)
                bar_e.update(1)
                continue
            g, a = p.sensors[e.sensors]
            done0 = bar_r.n

            def tick(done: int, _total: int, _base: int = done0) -> bool:
                bar_r.update(_base + done - bar_r.n)
                return True

            res = monte_carlo(p.truth, gyro=g, accel=a, terms=e.terms, runs=e.runs, seed=e.seed,
                              threads=sim["threads"], output_every=sim["output_every"], keep_runs=True,
                              progress=False, coning_samples=sim["coning_samples"],
                              callback=tick if progress else None, gnss=gnss, aided=aided, **grav)
            runs_x = {q: np.asarray(getattr(res, attr), dtype=float) for q, attr in _MC_ATTR.items()}
            st = {q: _stats.vector_error_statistics(x, sim["level"]) for q, x in runs_x.items()}
            mod = modelled_terms(e.terms)
            cov = cov_axis = None
            if mod or gnss is not None:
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
    return StudyResult(p, out, timings, closed)
