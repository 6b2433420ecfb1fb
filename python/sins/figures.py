"""Figures of the paper job (PNG, matplotlib's object API: no pyplot state, no display needed).

- ``fig4_ideal_mode.png``    ideal mode errors (paper Fig. 4);
- ``fig5_eq12.png``          30 realizations of one attitude-error axis with σ_WN = 0.0041 rad/s, and
                             σ(t) against σ_WN·√(T0·t) (paper Fig. 5, eq. 12);
- ``fig6_gyro_terms.png``    σ(t) of position, velocity, attitude for each gyro term (paper Fig. 6 a–c);
- ``fig7_accel_terms.png``   the same for the accelerometer terms (not in the paper);
- ``fig_trajectory.png``     the trajectory overview (sins.trajectory.plot_trajectory);
- ``calibration.png``        a calibration run (``python -m sins calibrate``, :func:`figure_calibration`).
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from . import calibration as _cal
from . import calibration_flight as _calflight
from . import seed_paper as _paper
from .alignment import plot_comparison
from .injection import plot_injection
from .io import atomic_write
from .plotting import MAX_CURVE_POINTS, band, decimation_enabled, line, minmax_indices, png_bytes  # noqa: F401
from .trajectory import plot_trajectory_png

__all__ = ["make_figures", "start_figures", "start_pool", "FigurePool", "figure_workers", "minmax_indices",
           "figure_ideal", "figure_eq12", "figure_terms", "figure_calibration", "figure_systematic"]

_AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
_RAD2DEG = 180.0 / math.pi


def _title_y(q: str) -> float | None:
    """Title height for a panel of quantity ``q``: 1.0 (the top of the axes) for R and V, whose
    plain tick labels have no offset text, which is where matplotlib's automatic placement puts it
    too, without measuring every tick label per title; None (automatic: above the "1e-11" offset
    text) for the attitude panels."""
    return None if q == "theta" else 1.0


def _figure(rows: int, cols: int, size: tuple[float, float], **adjust: float):
    """A Figure with a rows × cols grid and fixed margins (fractions of the figure; a layout engine
    such as "constrained" doubles the rendering time of a 3 × 3 grid)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(**{"left": 0.07, "right": 0.98, "bottom": 0.12, "top": 0.85, "wspace": 0.3,
                           "hspace": 0.45, **adjust})
    return fig, axes


_GROUP_TITLES = {"bias": "bias", "scale_factor": "scale factor", "misalignment": "misalignment",
                 "g_sensitivity": "g-sensitivity"}


def figure_calibration(run: _cal.CalibrationRun):
    """A calibration run (:class:`sins.calibration.CalibrationRun`): per sensor (rows) and parameter
    group (columns; the gyro's g-sensitivity a fourth when estimated) estimated − true with the
    predicted ±σ as error bars (a recorded log, without
    truth: the estimate ± σ), datasheet units; the bottom row, per sensor, the per-position residuals
    (measured segment mean − the model's mean after the estimate, per axis, in the bias unit)."""
    if not isinstance(run, _cal.CalibrationRun):
        raise TypeError(f"run: expected a sins.calibration.CalibrationRun, got {type(run).__name__}")
    sensors = list(run.estimates)
    rows = _calflight.calibration_rows(run)
    groups = [g for g in _GROUP_TITLES
              if g != "g_sensitivity" or any(x["parameter"].startswith("g_sensitivity") for x in rows)]
    ncol = len(groups)
    fig, axes = _figure(len(sensors) + 1, ncol, (13.0 * ncol / 3, 3.1 * (len(sensors) + 1)), bottom=0.07, top=0.92,
                        hspace=0.75, left=0.08)
    truth = bool(run.truth)
    what = "estimated − true" if truth else "estimate"
    fig.suptitle(f"Calibration '{run.plan.name}' ({len(run.plan)} segments, {run.plan.duration:g} s): {what} "
                 "with the predicted ±σ; per-position residuals")
    for r, sensor in enumerate(sensors):
        for c, group in enumerate(groups):
            ax = axes[r, c]
            sel = [x for x in rows if x["sensor"] == sensor and x["parameter"].startswith(group)]
            if not sel:
                ax.set_axis_off()
                why = "the gyro's only" if group in _cal.GYRO_ONLY_GROUPS and sensor != "gyro" else "not estimated"
                ax.set_title(f"{sensor} {_GROUP_TITLES[group]}: {why}", fontsize=9)
                continue
            y = np.array([x["error" if truth else "estimate"] for x in sel])
            err = np.array([x.get("sigma", np.nan) for x in sel])
            pos = np.arange(len(sel))
            ax.errorbar(pos, y, yerr=None if np.isnan(err).all() else err, fmt="o", capsize=4, color="tab:blue",
                        label="±σ predicted")
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.set_xticks(pos, [x["parameter"].split("[", 1)[1].rstrip("]") for x in sel])
            ax.set_title(f"{sensor} {_GROUP_TITLES[group]}", fontsize=10)
            ax.set_ylabel(f"{what} [{sel[0]['unit']}]", fontsize=9)
            ax.grid(alpha=0.3)
    res = _calflight.position_residual_rows(run)
    for c in range(ncol):
        ax = axes[len(sensors), c]
        if c >= len(sensors):
            ax.set_axis_off()
            continue
        sensor = sensors[c]
        sel = [x for x in res if x["sensor"] == sensor]
        pos = np.arange(len(sel))
        for i, a in enumerate("xyz"):
            ax.plot(pos, [x[f"residual_{a}"] for x in sel], "o-", ms=3, lw=0.8, color=_AXIS_COLORS[i], label=a)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("position (segment of the plan)", fontsize=9)
        ax.set_ylabel(f"measured − model [{sel[0]['unit']}]", fontsize=9)
        ax.set_title(f"{sensor}: per-position residuals after the estimate", fontsize=10)
        ax.legend(fontsize=8, ncol=3)
        ax.grid(alpha=0.3)
    return fig


def figure_systematic(result: _cal.SystematicCalibration):
    """A systematic calibration (:class:`sins.calibration.SystematicCalibration`): per sensor (rows)
    and parameter group (columns: bias, scale factor, and the misalignment when estimated) the
    filter's σ along the plan relative to its prior σ (log scale; a state of zero prior left out),
    the plan's segment boundaries as vertical lines; the legend gives each state's final
    (estimate − true)/σ."""
    if not isinstance(result, _cal.SystematicCalibration):
        raise TypeError(f"result: expected a sins.calibration.SystematicCalibration, got {type(result).__name__}")
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    groups = ["bias", "scale_factor"] + (["misalignment"] if result.misalignment else [])
    fig, axes = _figure(2, len(groups), (4.6 * len(groups), 7.2), bottom=0.09, top=0.88, hspace=0.45, left=0.08)
    fig.suptitle(f"Systematic calibration '{result.plan.name}' ({result.plan.duration:g} s, "
                 f"{9 + len(result.states)}-state filter): σ along the plan / prior σ; legend: final "
                 "(estimate − true)/σ", fontsize=10)
    t = np.asarray(result.t, dtype=float)
    ends = np.cumsum([sg.duration for sg in result.plan.segments])[:-1]
    z = (result.vector() - result.true_vector()) / np.where(result.sigma > 0, result.sigma, np.nan)
    colors = _AXIS_COLORS + ("tab:orange", "tab:purple", "tab:brown")
    for r, sensor in enumerate(("gyro", "accel")):
        for c, group in enumerate(groups):
            ax = axes[r, c]
            idx = [i for i, n in enumerate(result.states) if n.startswith(f"{sensor}.{group}")]
            drawn = 0
            for k, i in enumerate(idx):
                if not result.prior_sigma[i] > 0:
                    continue
                label = result.states[i].split("[", 1)[1].rstrip("]") + f" ({z[i]:+.2f})"
                ax.semilogy(t, result.sigma_history[:, i] / result.prior_sigma[i], lw=1.0, color=colors[k % 6],
                            label=label)
                drawn += 1
            ax.set_title(f"{sensor} {_GROUP_TITLES[group]}" + ("" if drawn else ": zero prior, not drawn"), fontsize=10)
            if not drawn:
                ax.set_axis_off()
                ax.text(0.5, 0.5, "the IMU has none: its σ stays 0", ha="center", va="center", transform=ax.transAxes,
                        fontsize=9, color="0.4")
                continue
            for e in ends:
                ax.axvline(e, color="0.8", lw=0.6, zorder=0)
            ax.set_ylabel("σ / prior σ", fontsize=9)
            ax.legend(fontsize=7, ncol=2 if drawn > 3 else 1)
            ax.yaxis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))  # 1-2-5: read in a decade
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
            ax.yaxis.set_minor_formatter(NullFormatter())
            if r == 1:
                ax.set_xlabel("time [s]", fontsize=9)
            ax.grid(alpha=0.3, which="both")
    return fig


def figure_ideal(job: Any):
    """Paper Fig. 4: errors of the ideal (error-free) mode, per base-frame axis."""
    fig, axes = _figure(1, 3, (13, 4.4), left=0.06, top=0.80, bottom=0.13)
    t = job.t
    # Units that need no axis offset: position in mm, velocity in µm/s (truncation), attitude in deg
    # with a power-of-ten multiplier (round-off ~1e-11°).
    units = {"R": ("mm", 1e3), "V": ("µm/s", 1e6), "theta": ("deg", _RAD2DEG)}
    for ax, (q, (_a, _unit, _scale, sym)) in zip(axes[0], _paper.QUANTITIES.items()):
        unit, scale = units[q]
        x = job.ideal[q] * scale
        for i, name in enumerate("xyz"):
            line(ax, t, x[:, i], color=_AXIS_COLORS[i], lw=1.0, label=f"{name}_B")
        word = {"R": "position error δR", "V": "velocity error δV", "theta": "attitude error φ"}[q]
        ax.set_title(f"{word}", pad=12, y=_title_y(q))
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{word.split()[-1]} [{unit}]")
        ax.grid(True, alpha=0.3)
        if q == "theta":
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3), useOffset=False)
        else:
            ax.ticklabel_format(axis="y", style="plain", useOffset=False)
    axes[0, 0].legend(loc="best", fontsize=8)
    t1, tail = job.params.get("stage1_cutoff_s"), job.params.get("stage1_tail_off_s")
    jump = (f"\nthe step in δR at {t1:.0f}–{t1 + tail:.0f} s: the stage-1 thrust tail-off (specific force to zero in "
            f"{tail:g} s) raises the position update's truncation error" if t1 is not None and tail is not None else "")
    fig.suptitle("Fig. 4 — ideal mode (error-free IMU fed to the SINS): δR and δV are the algorithm's truncation, "
                 "φ is round-off" + jump, fontsize=10)
    return fig


def figure_eq12(job: Any, axis: int = 2):
    """Paper Fig. 5: realizations of φ_axis and σ(t) vs eq. (12) σ_WN·√(T0·t)."""
    e = job.eq12
    t = e["t"]
    st = e["stats"]
    fig, axes = _figure(1, 2, (12, 4.2), left=0.07, top=0.86, bottom=0.12, wspace=0.22)
    ax = axes[0, 0]
    runs = e["runs_phi_B"][:, :, axis] * _RAD2DEG
    for r in runs:
        line(ax, t, r, lw=0.6, alpha=0.7)
    ax.set_title(f"{runs.shape[0]} realizations of φ_{'xyz'[axis]} (σ_WN = {e['sigma_wn']} rad/s, T0 = {e['T0']:g} s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"attitude error φ_{'xyz'[axis]} (base frame) [deg]")
    ax.grid(True, alpha=0.3)
    ax = axes[0, 1]
    band(ax, t, st["rms_axis_lo"] * _RAD2DEG, st["rms_axis_hi"] * _RAD2DEG, color="tab:blue", alpha=0.2,
          label="95 % interval (chi-square)")
    line(ax, t, st["rms_axis"] * _RAD2DEG, color="tab:blue", lw=1.4, label="Monte Carlo σ_θ (per-axis RMS)")
    single = np.sqrt(np.mean(e["runs_phi_B"][:, :, axis] ** 2, axis=0)) * _RAD2DEG
    line(ax, t, single, color="tab:cyan", lw=0.8, alpha=0.8, label=f"Monte Carlo RMS of φ_{'xyz'[axis]} only")
    line(ax, t, e["expected"] * _RAD2DEG, color="tab:red", lw=1.6, ls="--", label="eq. (12): σ_WN·√(T0·t)")
    ax.set_title("σ of the attitude error vs eq. (12)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("σ_θ [deg]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Fig. 5 — check of the gyro white-noise model against eq. (12)")
    return fig


def figure_terms(job: Any, terms: tuple[str, ...], title: str):
    """σ(t) of position, velocity, attitude (columns) for each term (rows): the statistic compared
    with the paper (3-D RMS for R and V, per-axis RMS for θ, as the paper's numbers imply) with its
    95 % band, the other statistic dotted, the covariance σ in the compared statistic, and the
    paper's value at 500 s."""
    n = len(terms)
    fig, axes = _figure(n, 3, (14, 3.4 * n + 1.2), left=0.065, right=0.985, top=1.0 - 1.25 / (3.4 * n + 1.2),
                        bottom=0.5 / (3.4 * n + 1.2), wspace=0.25, hspace=0.5)
    t = job.t
    words = {"axis": "per-axis RMS", "3d": "3-D RMS"}
    for i, term in enumerate(terms):
        e = job.experiments[term]
        for j, (q, (_a, unit, scale, sym)) in enumerate(_paper.QUANTITIES.items()):
            ax = axes[i, j]
            st = e.stats[q]
            stat = _paper.compared_statistic(q, job.inference)
            key, other = ("rms3d", "rms_axis") if stat == "3d" else ("rms_axis", "rms3d")
            factor = math.sqrt(3.0) if stat == "3d" else 1.0
            # An error identical in every run (round-off: the accelerometer rows' attitude) has no
            # sampling interval; draw it without a band.
            deterministic = bool(np.all(st["std"][1:] <= 1e-6 * st["rms_axis"][1:]))
            if not deterministic:
                band(ax, t, st[key + "_lo"] * scale, st[key + "_hi"] * scale, color="tab:blue",
                      alpha=0.2, label=f"95 % interval of the {words[stat]}")
            line(ax, t, st[key] * scale, color="tab:blue", lw=1.4,
                  label=f"Monte Carlo, {words[stat]} (compared)" + (" — same in every run" if deterministic else ""))
            line(ax, t, st[other] * scale, color="tab:purple", lw=0.9, ls=":",
                  label=f"Monte Carlo, {words['3d' if stat == 'axis' else 'axis']}")
            if e.cov_axis is not None and not deterministic:
                line(ax, t, factor * e.cov_axis[q] * scale, color="black", lw=1.0, ls="--",
                      label=f"covariance, {words[stat]}")
            paper_v = _paper.PAPER_SIGMAS[term][j]
            ax.plot([t[job.k_table]], [paper_v], marker="*", ms=11, color="tab:red", ls="none", clip_on=False,
                    zorder=5, label="paper, t = 500 s")
            top = max(float(np.max(st[key + "_hi"] * scale)) if not deterministic else float(np.max(st[key] * scale)),
                      float(np.max(st[other] * scale)), paper_v)
            ax.set_ylim(0.0, (1.35 if deterministic else 1.12) * top)  # room for the star (and the note)
            ax.set_xlim(float(t[0]), float(t[-1]) * 1.03)
            if deterministic:  # the lines are those of the legend in panel a); say what differs
                ax.text(0.02, 0.96, "round-off: the same in every run (no band, no covariance)",
                        transform=ax.transAxes, va="top", fontsize=7)
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{sym} [{unit}]")
            ax.grid(True, alpha=0.3)
            if q == "theta":
                ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)
            else:
                ax.ticklabel_format(axis="y", style="plain", useOffset=False)
            letter = "abcdefgh"[i]
            if j == 0:
                ax.set_title(f"{letter}) {_paper.TERM_LABELS[term]}: position", loc="left", fontsize=10, pad=12,
                             y=_title_y(q))
            else:
                ax.set_title({"V": "velocity", "theta": "attitude"}[q], loc="left", fontsize=10, pad=12,
                             y=_title_y(q))
    axes[0, 0].legend(loc="upper left", fontsize=7, framealpha=0.9)
    inf = job.inference
    fig.suptitle(f"{title}\n(the paper's values match our {words[inf['vector']]} for R, V and our "
                 f"{words[inf['attitude']]} for θ: report.md §3; that statistic is drawn with its 95 % band)",
                 fontsize=11)
    return fig


# Figures are rendered in this many worker processes (fork; Linux): matplotlib is single-threaded
# and the figures are independent, so two cores halve the figure phase. 1 = in this process.
_FIGURE_WORKERS_ENV = "SINS_FIGURE_WORKERS"
#: The report's figures, in the report's order (a pool may render others, e.g. fig_alignment.png).
REPORT_FIGURES = ("trajectory", "fig4", "fig5", "fig6", "fig7", "injection")


def _figure_tasks(job: Any) -> list[tuple[str, str]]:
    """(key, file name) of every figure of the job, the slowest first (for the worker pool)."""
    tasks = [("injection", "fig_injection.png")] if getattr(job, "injection", None) else []
    return tasks + [("trajectory", "fig_trajectory.png"), ("fig6", "fig6_gyro_terms.png"),
                    ("fig7", "fig7_accel_terms.png"), ("fig5", "fig5_eq12.png"), ("fig4", "fig4_ideal_mode.png")]


def _render(key: str, job: Any, traj: Any) -> bytes:
    """Build one figure and return its PNG bytes. ``job``: the PaperJob (or, for ``alignment``, the
    sins.alignment.comparison dict); ``traj``: the truth (``trajectory`` only)."""
    import io

    if key == "trajectory":
        return plot_trajectory_png(traj)
    if key == "injection":
        buf = io.BytesIO()
        plot_injection({t: d["cov"] for t, d in job.injection.items()}, buf,
                                  title="Injection accuracy per paper term: RMS of true minus target elements at "
                                        "cutoff (bars: covariance)",
                                  monte_carlo={t: d["mc"] for t, d in job.injection.items()})
        return buf.getvalue()
    if key == "alignment":
        buf = io.BytesIO()
        plot_comparison(job, buf)
        return buf.getvalue()
    fig = {"fig4": lambda: figure_ideal(job),
           "fig5": lambda: figure_eq12(job),
           "fig6": lambda: figure_terms(job, _paper.GYRO_TERMS,
                                        "Fig. 6 — gyro error terms: σ(t) of position, velocity, attitude"),
           "fig7": lambda: figure_terms(job, _paper.ACCEL_TERMS,
                                        "Accelerometer error terms: σ(t) of position, velocity, attitude "
                                        "(attitude: round-off, the SINS attitude does not use the "
                                        "accelerometers)")}[key]()
    return png_bytes(fig)


def _slim(job: Any) -> Any:
    """The job without what no figure draws (every realization of the six terms, the decimated
    truth), so that a task sent to a worker pickles ~0.3 MB instead of ~8 MB."""
    import dataclasses

    if not dataclasses.is_dataclass(job):
        return job
    return dataclasses.replace(job, trajectory={}, experiments={
        t: dataclasses.replace(e, runs={}) for t, e in job.experiments.items()})


def _warm_up() -> None:
    """matplotlib's import (~0.4 s of CPU), in the first figure worker while the parent computes."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


def _work(tasks: Any, results: Any) -> None:
    """A figure worker's loop: (task id, key, job, traj) -> (task id, PNG bytes, None) or
    (task id, None, the exception); None ends it."""
    while True:
        item = tasks.get()
        if item is None:
            return
        tid, key, job, traj = item
        try:
            results.put((tid, _render(key, job, traj), None))
        except Exception as exc:  # re-raised by FigurePool.wait in the parent
            import pickle

            try:
                pickle.dumps(exc)
            except Exception:
                exc = RuntimeError(f"figure {key!r}: {type(exc).__name__}: {exc}")
            results.put((tid, None, exc))


def _serve(tasks: Any, results: Any, workers: int) -> None:
    """The first figure worker: imports matplotlib once, then forks the other workers from itself
    (they inherit the import instead of repeating it) and works beside them."""
    import multiprocessing

    _warm_up()
    ctx = multiprocessing.get_context("fork")
    others = [ctx.Process(target=_work, args=(tasks, results), daemon=True) for _ in range(workers - 1)]
    for w in others:
        w.start()
    results.put(("pids", [w.pid for w in others], None))  # for FigurePool.close (after the forks)
    _work(tasks, results)
    for w in others:
        w.join()


def figure_workers() -> int:
    """Worker processes for the figures: ``SINS_FIGURE_WORKERS`` if set (≥ 1), else min(2, cores);
    1 where fork is not available."""
    import multiprocessing

    env = os.environ.get(_FIGURE_WORKERS_ENV, "").strip()
    if env:
        if not env.isdigit() or int(env) < 1:
            raise ValueError(f"{_FIGURE_WORKERS_ENV}: expected an integer >= 1, got {env!r}")
        n = int(env)
    else:
        n = min(2, os.cpu_count() or 1)
    return n if "fork" in multiprocessing.get_all_start_methods() else 1


class FigurePool:
    """Figures rendered while the caller goes on: :meth:`submit` hands one figure to a worker
    process (or renders it at once when there is one worker); :meth:`wait` writes every finished
    figure into ``out`` (atomically, from this process: nothing is written before the caller asks)
    and returns {key: file name}. Start it *before* the computation (:func:`start_pool`): the
    first worker forks while this process has no threads yet, imports matplotlib meanwhile, and
    forks the others from itself (:func:`_serve`)."""

    def __init__(self, workers: int | None = None) -> None:
        n = figure_workers() if workers is None else int(workers)
        self._server: Any = None
        self._pids: list[int] = []
        self._tasks: list[tuple[str, str, Any]] = []  # (key, file name, PNG bytes or task id)
        self._n = n
        if n > 1:
            import multiprocessing

            ctx = multiprocessing.get_context("fork")
            self._queue, self._results = ctx.Queue(), ctx.Queue()
            self._server = ctx.Process(target=_serve, args=(self._queue, self._results, n), daemon=False)
            self._server.start()

    def submit(self, key: str, name: str, job: Any = None, traj: Any = None) -> None:
        """Render figure ``key`` (see :func:`_render`) as file ``name``."""
        if self._server is None:
            self._tasks.append((key, name, _render(key, job, traj)))
        else:
            tid = len(self._tasks)
            self._queue.put((tid, key, job, traj))
            self._tasks.append((key, name, tid))

    def submitted(self) -> set[str]:
        return {k for k, _n, _r in self._tasks}

    def _collect(self) -> dict[int, bytes]:
        import queue

        want = {r for _k, _n, r in self._tasks if not isinstance(r, bytes)}
        got: dict[int, bytes] = {}
        while want - got.keys():
            try:
                tid, png, exc = self._results.get(timeout=1.0)
            except queue.Empty:
                if not self._server.is_alive():
                    raise RuntimeError("a figure worker process ended before its figures were done") from None
                continue
            if tid == "pids":
                self._pids = list(png)
            elif exc is not None:
                raise exc
            else:
                got[tid] = png
        return got

    def wait(self, out: str | os.PathLike) -> dict[str, str]:
        """Block until every submitted figure is rendered, write them into ``out`` and return
        {key: file name}; re-raises a worker's error (then nothing is written)."""
        got = self._collect() if self._server is not None else {}
        pngs = [(k, n, r if isinstance(r, bytes) else got[r]) for k, n, r in self._tasks]
        out = Path(out)
        for _k, n, png in pngs:
            with atomic_write(out / n) as fh:
                fh.write(png)
        self._tasks = []
        return {k: n for k, n, _png in pngs}

    def close(self) -> None:
        """Stop the workers (idempotent): each idle one ends at once, a busy one is terminated."""
        if self._server is None:
            return
        import queue
        import signal
        import time

        busy = any(not isinstance(r, bytes) for _k, _n, r in self._tasks)  # figures not waited for
        for _ in range(self._n):
            self._queue.put(None)
        if not busy:
            self._server.join(timeout=5.0)  # idle workers end at once
        if self._server.is_alive():  # busy (an error elsewhere): stop the worker and its siblings
            # First the siblings' pids (sent right after the forks; the first worker may still be
            # importing matplotlib): terminated before it forks, or between its forks and that
            # message, a sibling would outlive the pool.
            deadline = time.monotonic() + 30.0
            while not self._pids and self._server.is_alive() and time.monotonic() < deadline:
                try:
                    tid, pids, _exc = self._results.get(timeout=0.2)
                except queue.Empty:
                    continue
                if tid == "pids":
                    self._pids = list(pids)
            self._server.terminate()
            self._server.join()
            for pid in self._pids:
                try:
                    os.kill(pid, signal.SIGTERM)
                except OSError:
                    pass
        self._queue.cancel_join_thread()
        self._results.cancel_join_thread()
        self._queue.close()
        self._results.close()
        self._server = None

    def __enter__(self) -> "FigurePool":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def start_pool(workers: int | None = None) -> FigurePool:
    """A :class:`FigurePool` of :func:`figure_workers` processes (started now)."""
    return FigurePool(workers)


class FigureJob:
    """The job's figures being rendered (see :func:`start_figures`); :meth:`wait` writes them and
    returns {key: file name} of the report's figures, in the report's order."""

    def __init__(self, job: Any, out: str | os.PathLike, traj: Any, pool: FigurePool | None = None) -> None:
        self._out = Path(out)
        self._own = pool is None
        self._pool = start_pool(min(figure_workers(), len(_figure_tasks(job)))) if pool is None else pool
        done = self._pool.submitted()
        slim = _slim(job)
        for key, name in _figure_tasks(job):
            if key not in done:
                self._pool.submit(key, name, traj=traj) if key == "trajectory" else self._pool.submit(key, name, slim)

    def wait(self) -> dict[str, str]:
        """Blocks until every figure is written; re-raises a worker's error."""
        try:
            written = self._pool.wait(self._out)
        finally:
            if self._own:
                self._pool.close()
        return {k: written[k] for k in REPORT_FIGURES if k in written}


def start_figures(job: Any, out: str | os.PathLike, traj: Any, pool: FigurePool | None = None) -> FigureJob:
    """Start rendering every figure of ``job`` (in ``pool``, or in a pool of :func:`figure_workers`
    processes of its own) and return at once; the caller writes its other files meanwhile and then
    calls :meth:`FigureJob.wait`, which writes the figures into ``out``."""
    return FigureJob(job, out, traj, pool)


def make_figures(job: Any, out: str | os.PathLike, traj: Any) -> dict[str, str]:
    """Write every figure into ``out``; ``traj`` is the full truth (for the overview). Returns
    {key: file name}. The files are the same whatever the number of worker processes (each is
    rendered by one process and written by this one, atomically)."""
    return start_figures(job, out, traj).wait()
