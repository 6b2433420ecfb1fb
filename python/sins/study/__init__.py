"""Trade studies from one TOML file (``python -m sins study FILE.toml``, :mod:`sins.commands.study`).

A study file names a vehicle, a launch site, a target orbit, the simulation settings, one or more
sensor sets (presets or datasheet values) and the experiments to run (which set, which error
terms, how many Monte Carlo runs, which seed). The keys are documented one by one in
docs/studies.md; the seed paper's job is itself the study ``examples/studies/paper.toml``.

A study runs in five stages, one module each, and nothing is written before the last one:

1. **parse** (:mod:`sins.study.schema`: :func:`load`, the ``--set`` overrides :func:`apply_set`;
   the keys, the value checks, :class:`StudyError`, the TOML writer :func:`to_toml`);
2. **resolve** (:mod:`sins.study.resolution`: :func:`resolve`, :func:`prepare`; quantities to SI
   by :mod:`sins.study.units`): every key checked (an unknown key is an error, not ignored),
   defaults filled in, ``"120 kN"``, ``"64.6 t"``, ``"0.1 deg/sqrt(h)"`` converted with the
   datasheet-unit parser of :mod:`sins.sensors`; an error names the key path and what was
   expected (``vehicle.stage2_thrust: expected a force like "120 kN", got "120 kg"``);
3. **plan** (:mod:`sins.study.planning`: :func:`plan`, :func:`calibrate`): the trajectory is solved
   (an unreachable orbit is an error naming ``orbit.altitude``, or ``orbit.apogee`` when elliptic),
   the experiments are expanded (``mode = "each"``/``"each_then_all"``, ``terms = "all"``) and their
   cost counted;
4. **run** (:mod:`sins.study.running`: :func:`run_plan`): each experiment's Monte Carlo beside its
   linear covariance, and each sensor set's covariance error budget (the dominant term);
5. **write** (:mod:`sins.study.outputs`: :func:`write`, :func:`execute`): tables (CSV + Markdown),
   figures, ``report.md``, ``study_results.npz``, ``study.json`` and ``resolved.toml`` — the
   resolved study (every default filled in, SI) from which ``python -m sins study
   DIR/resolved.toml`` reproduces the outputs bit for bit.

Each stage imports only the ones before it (tests/python/test_import_graph.py). Python use::

    import sins.study as st
    resolved = st.resolve(st.load("examples/studies/paper.toml"))
    result = st.run_plan(st.plan(resolved))
"""
from __future__ import annotations

from .schema import (DEFAULT_RUNS, DEFAULT_SAMPLE_PERIOD, EXPERIMENT_KEYS, FIGURES, GNSS_KEYS, GRAVITY, MODES,
                     ORBIT_KEYS, OUTPUT_KEYS, SENSOR_PRESETS, SET_KEYS, SET_PRESETS, SIM_KEYS, SITE_KEYS, TABLES, TOP_KEYS,
                     TRUTH_ARRAYS, TRUTH_KEYS, StudyError, apply_set, bundled, load, loads, to_toml)
from .resolution import prepare, resolve, truth_duration
from .planning import Experiment, Plan, calibrate, plan
from .running import ExperimentResult, StudyResult, run_plan
from .outputs import (QUANTITIES, comparison_markdown, comparison_rows, execute, experiment_rows,
                      experiments_markdown, figure_comparison, figure_sigma, report_markdown, write)

__all__ = [
    "StudyError", "bundled", "load", "loads", "apply_set", "resolve", "to_toml", "plan", "calibrate", "run_plan",
    "execute", "prepare", "write", "truth_duration",
    "Plan", "Experiment", "StudyResult", "ExperimentResult", "comparison_rows", "experiment_rows",
    "experiments_markdown", "comparison_markdown", "figure_sigma", "figure_comparison", "report_markdown",
    "QUANTITIES",
]
