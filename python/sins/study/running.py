"""Stage 4 of a study, run (:func:`run_plan`): each experiment's Monte Carlo beside its linear
covariance, and each sensor set's covariance error budget. With [gnss], the Monte Carlo of the
GNSS-aided system (``sins.monte_carlo(..., gnss=, aided=)``) beside its aided covariance
(``sins.aided_covariance``, filter model = truth model)."""
from __future__ import annotations

import dataclasses
import sys
import time
from typing import Any, Callable

import numpy as np

from .. import stats as _stats
from ..budget import aided_covariance, covariance, error_budget
from ..montecarlo import monte_carlo
from ..trajectory import truth_gravity
from .planning import Experiment, Plan, gnss_arguments, modelled_terms

__all__ = ["ExperimentResult", "StudyResult", "run_plan"]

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
        if len(mod) == 1:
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
    return StudyResult(p, out, timings)
