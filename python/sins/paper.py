"""The seed paper's reproduction, the main job: ``python -m sins paper --out DIR``.

The job is the study ``examples/studies/paper.toml`` (shipped as ``sins/data/studies/paper.toml``;
docs/studies.md), run by :mod:`sins.study` with this command's options applied
(:func:`paper_study`) and assembled into the paper's outputs (:func:`job_from_study`). The
study holds the default launch-vehicle scenario (docs/conventions.md §3) and the Table 1 sensors
(docs/conventions.md §4), and runs

- the six one-term-at-a-time Monte Carlo experiments (gyro / accelerometer systematic bias,
  white noise, random walk), each beside the linear covariance prediction;
- the ideal mode (no sensor errors: errors at round-off; the paper's Fig. 4);
- the eq. (12) check (gyro white noise only, the paper's own σ_WN = 0.0041 rad/s of its Fig. 5,
  500× Table 1's: σ_θ(t) = σ_WN·√(T0·t));

then writes Tables 2–3 (CSV + Markdown), the figures (PNG), ``report.md`` and the raw statistics
(``paper_results.npz``) into the output folder, and prints the tables beside the paper's values.
The columns and files are documented in docs/paper_reproduction.md.

Python use::

    import sins
    job = sins.paper.reproduce("out", runs=30, seed=1)
    job.tables["table2"][0]["R_axis_m"]

The paper's numbers and closed forms are :mod:`sins.seed_paper` (re-exported here: ``sins.paper.
PAPER_SIGMAS``, ``sins.paper.infer_paper_statistics``, …), its tables and report :mod:`sins.reports`,
its figures :mod:`sins.figures`; the command ``python -m sins paper`` is :mod:`sins.commands.paper`.
This module is the job layer (docs/architecture.md): it runs the study and writes the report.
"""
from __future__ import annotations

import dataclasses
import math
import os
import time
from types import SimpleNamespace
from typing import Any

import numpy as np

from . import _core
from . import figures as _figures
from . import reports as _reports
from . import study as _study
from .alignment import comparison, default_alignment, table_rows as alignment_rows
from .io import check_output_dir
from .montecarlo import PAPER_T0
from .seed_paper import (  # noqa: F401  (the paper's numbers, part of sins.paper's API)
    ACCEL_TERMS, DOMINANCE, EQ12_EXPERIMENT, EQ12_SIGMA_WN, FACTOR, GYRO_TERMS, IDEAL_EXPERIMENT, LEVEL,
    PAPER_RUNS, PAPER_SET, PAPER_SIGMAS, PAPER_TABLE1, QUANTITIES, STATISTICS, STUDY_FILE, T_TABLE, TERM_LABELS,
    TERMS, UNIT_SUFFIX, Experiment, PaperJob, compared_statistic, eq12_check, experiment_of, first_order_references,
    ideal_errors, infer_paper_statistics, inference, paper_study_problem, table_index, tail_off_params,
)
from .seed_paper import job_from_study as _job_without_tables
from .study.schema import StudyError
from .trajectory import truth_gravity

__all__ = [
    "PAPER_SIGMAS",
    "TERMS",
    "GYRO_TERMS",
    "ACCEL_TERMS",
    "QUANTITIES",
    "PaperJob",
    "infer_paper_statistics",
    "reproduce",
    "paper_study",
    "check_study",
    "job_from_study",
    "DEFAULT_OUT",
]

#: Default output folder of ``python -m sins paper`` (the README's).
DEFAULT_OUT = "out/paper"


# ---- the job --------------------------------------------------------------------------------------
def reproduce(out: str | os.PathLike | None, runs: int = 30, seed: int = 1, threads: int = 0,
              dt: float = 0.005, output_every: float = 1.0, progress: bool = True,
              level: float = LEVEL, write: bool = True) -> PaperJob:
    """Run the paper reproduction (the study paper.toml with these options) and (``write=True``)
    write its outputs into ``out``.

    Parameters
    ----------
    out : path
        Output folder: checked before any work (ValueError naming ``out`` if it cannot be written),
        created with its parents only when the files are written. Ignored when ``write`` is False.
    runs : int
        Monte Carlo realizations per experiment (paper: 30). ≥ 2.
    seed : int
        Base seed of every experiment (same seed → bit-identical results, any thread count).
    threads : int
        Worker threads for the Monte Carlo engine; 0 = all cores.
    dt : float
        Simulation step [s] of the truth and the IMU samples (paper: 0.005). A coarser step gives
        a quick look at the same physical sensors (they are always built at the paper's
        T0 = 0.005 s); the trajectory re-solves its steering at that step.
    output_every : float
        Output interval of the statistics [s].
    progress : bool
        Show a tqdm progress bar over the experiments.
    level : float
        Confidence level of the chi-square intervals.

    Returns
    -------
    PaperJob
    """
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 2:
        raise ValueError(f"runs: must be an integer >= 2, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0, got {seed!r}")
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
        raise ValueError(f"threads: must be an integer >= 0, got {threads!r}")
    for name, v in (("dt", dt), ("output_every", output_every)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
    if not (0.0 < level < 1.0):
        raise ValueError(f"level: must lie in (0, 1), got {level!r}")

    if write:
        if out is None:
            raise ValueError("out: an output folder is required when write=True")
        check_output_dir(out, "out")  # fail now, not after the computation; created at write time

    t_start = time.perf_counter()
    res = paper_study(runs=runs, seed=seed, threads=threads, dt=dt, output_every=output_every, level=level, out=out)
    # The paper job writes the paper's outputs only (the generic study tables come with
    # `python -m sins study examples/studies/paper.toml`).
    res["output"].update(tables=[], figures=[])
    pool = None
    if write:
        _figures.decimation_enabled()  # a bad SINS_FIGURE_DECIMATION raises before any work
        # The figure workers fork now (no threads yet) and import matplotlib while we compute; each
        # figure is handed to them as soon as its data exist, and written to disk at the end.
        pool = _figures.start_pool()
    try:
        plan = _study.plan(res)
        if pool is not None:
            pool.submit("trajectory", "fig_trajectory.png", traj=_plot_truth(plan.truth))
        r = _study.run_plan(plan, progress=progress, on_result=_EarlyFigures(pool, plan) if pool is not None else None)
        command = "python -m sins paper " + " ".join(
            [f"--out {out}" if out is not None else "", f"--runs {runs}", f"--seed {seed}",
             f"--threads {threads}", f"--dt {dt:g}", f"--output-every {output_every:g}"]).strip()
        job = job_from_study(r, command=command, out=out)
        job.timings["compute"] = time.perf_counter() - t_start
        if write:
            def appendix() -> str:
                # Beyond the paper (issue 15): initial-condition and pad-alignment rows and figure, in
                # their own files and a section appended to report.md; Tables 2-3 are not touched.
                t0 = time.perf_counter()
                text = alignment_section(r.plan.truth, out, runs=int(runs), seed=int(seed),
                                         threads=int(threads), output_every=float(output_every),
                                         figures=pool, **truth_gravity(r.plan.truth))
                job.timings["alignment"] = time.perf_counter() - t0
                return text

            t0 = time.perf_counter()
            _reports.write_all(job, out, traj=r.plan.truth, t_start=t_start, pool=pool, appendix=appendix)
            job.timings["write"] = time.perf_counter() - t0 - job.timings["alignment"]
    finally:
        if pool is not None:
            pool.close()
    job.timings["total"] = time.perf_counter() - t_start
    if write:
        _reports.write_run_json(job, out)
    return job


#: The truth's fields that the trajectory overview draws (sins.trajectory.plot_trajectory).
_PLOT_TRUTH_KEYS = ("t", "R_B", "V_B", "f_S", "omega_S", "euler", "q_B_S", "solution", "params")


def _plot_truth(traj: Any) -> dict[str, Any]:
    """The truth restricted to what the overview draws (less to send to a figure worker)."""
    keys = [k for k in _PLOT_TRUTH_KEYS if k in traj and not (k == "q_B_S" and "euler" in traj)]
    return {k: traj[k] for k in keys}



def alignment_section(truth, out, runs: int, seed: int, threads: int = 0, output_every: float = 1.0,
                      t: float = 500.0, figures=None, **gravity) -> str:
    """The paper job's extra section (beside, never inside, Tables 2–3): computes the
    initial-condition and pad-alignment rows and comparison (:mod:`sins.alignment`), writes
    ``alignment.csv``, ``alignment.md`` and ``fig_alignment.png`` into ``out``
    (:func:`sins.reports.write_alignment`) and returns the Markdown section. ``figures``: a
    sins.figures.FigurePool to render the figure in (written by its ``wait``), else it is drawn
    here."""
    gyro, accel = _core.gyro_oius1000mm(0.005), _core.accel_ce1940(0.005)
    rows = alignment_rows(truth, t=t, gyro=gyro, accel=accel, output_every=output_every, **gravity)
    cmp = comparison(truth, gyro=gyro, accel=accel, runs=runs, seed=seed + 2000, threads=threads,
                     output_every=output_every, **gravity)
    return _reports.write_alignment(out, rows, cmp, default_alignment(), runs, figures=figures)


def paper_study(runs: int = PAPER_RUNS, seed: int = 1, threads: int = 0, dt: float = PAPER_T0,
                output_every: float = 1.0, level: float = LEVEL, out: str | os.PathLike | None = None) -> dict[str, Any]:
    """The resolved paper study (examples/studies/paper.toml) with the paper command's options:
    ``runs`` for every experiment with error terms (the ideal mode keeps its 2), one ``seed``."""
    res = _study.resolve(_study.load(_study.bundled(STUDY_FILE)))
    res["simulation"].update(dt=float(dt), output_every=float(output_every), threads=int(threads), level=float(level))
    for e in res["experiment"]:
        if e["terms"]:
            e["runs"] = int(runs)
        e["seed"] = int(seed)
    if out is not None:
        res["output"]["directory"] = os.fspath(out)
    return _study.resolve(res)  # the same checks as a file (dt dividing the flight, ...)


def check_study(res: dict[str, Any]) -> None:
    """A resolved study with ``output.paper = true`` has what the paper's outputs are made of
    (:func:`sins.seed_paper.paper_study_problem`); StudyError naming ``output.paper`` if not."""
    problem = paper_study_problem(res)
    if problem is not None:
        raise StudyError("output.paper", problem)


def job_from_study(r: Any, command: str | None = None, out: str | os.PathLike | None = None) -> PaperJob:
    """The paper job (Tables 2-3, the ideal mode, the eq. (12) check, injection accuracy) from a
    study run (:func:`sins.study.run_plan`) of a study that passes :func:`check_study`."""
    return _reports.add_tables(_job_without_tables(r, command=command, out=out))


class _EarlyFigures:
    """sins.study.run_plan's ``on_result``: hands Fig. 6 (the gyro terms), Fig. 7 (the accelerometer
    terms), Fig. 4 (ideal mode) and Fig. 5 (eq. 12) to the figure pool as soon as their experiments
    are done, from the same pieces :func:`job_from_study` assembles (so the same figures)."""

    _FIGURES = (("fig6", "fig6_gyro_terms.png", GYRO_TERMS), ("fig7", "fig7_accel_terms.png", ACCEL_TERMS))

    def __init__(self, pool: Any, plan: Any) -> None:
        self._pool = pool
        self._plan = plan
        self._single: dict[str, Any] = {}
        self._sent: set[str] = set()

    def __call__(self, name: str, x: Any) -> None:
        e = x.experiment
        if e.sensors == PAPER_SET and len(e.terms) == 1:
            self._single.setdefault(e.terms[0], x)
        for key, file, terms in self._FIGURES:
            if key not in self._sent and all(t in self._single for t in terms):
                t_out = self._single[terms[0]].t
                job = SimpleNamespace(t=t_out, k_table=table_index(t_out), inference=inference(),
                                      experiments={t: experiment_of(t, self._single[t]) for t in terms})
                self._pool.submit(key, file, _plots_slim(job))
                self._sent.add(key)
        if name == IDEAL_EXPERIMENT and "fig4" not in self._sent:
            self._pool.submit("fig4", "fig4_ideal_mode.png", SimpleNamespace(
                t=x.t, ideal=ideal_errors(x), params=tail_off_params(self._plan.truth)))
            self._sent.add("fig4")
        if name == EQ12_EXPERIMENT and "fig5" not in self._sent:
            self._pool.submit("fig5", "fig5_eq12.png", SimpleNamespace(eq12=eq12_check(x)))
            self._sent.add("fig5")


def _plots_slim(job: Any) -> Any:
    """The experiments without their realizations (no figure of the terms draws them)."""
    job.experiments = {t: dataclasses.replace(e, runs={}) for t, e in job.experiments.items()}
    return job
