"""Stage 5 of a study, write (:func:`write`): tables (CSV + Markdown), figures, ``report.md``,
``study_results.npz``, ``study.json`` and ``resolved.toml`` — the resolved study from which
``python -m sins study DIR/resolved.toml`` reproduces the outputs bit for bit; :func:`execute`
runs the stages 3-5 of a resolved study (with ``output.paper``, the paper's outputs too:
:mod:`sins.seed_paper`, :mod:`sins.reports`)."""
from __future__ import annotations

import json
import math
import os
import time
from typing import Any

import numpy as np

from .. import reports as _reports
from ..closed_loop import plot_closed_loop
from ..io import json_default, make_output_dir, save_figure, save_npz, write_csv, write_text
from ..seed_paper import job_from_study
from ..trajectory import plot_trajectory
from .planning import plan
from .resolution import orbit_text, truth_duration
from .running import StudyResult, run_plan
from .schema import to_toml

__all__ = ["QUANTITIES", "UNIT_SUFFIX", "closed_loop_file_stem", "experiment_rows", "consistency_columns", "comparison_rows",
           "experiments_markdown", "comparison_markdown", "figure_sigma", "figure_comparison", "write", "report_markdown", "execute"]

#: Quantity key -> (table unit, factor SI -> unit, symbol), as in the paper job's tables.
QUANTITIES = {"R": ("m", 1.0, "σ_R"), "V": ("m/s", 1.0, "σ_V"), "theta": ("deg", 180.0 / math.pi, "σ_θ")}
UNIT_SUFFIX = {"R": "m", "V": "mps", "theta": "deg"}


# ---- tables -----------------------------------------------------------------------------------------
def experiment_rows(r: StudyResult) -> list[dict[str, Any]]:
    """One row per experiment at cutoff (the last output), table units (m, m/s, deg)."""
    rows = []
    for name, x in r.experiments.items():
        e = x.experiment
        row: dict[str, Any] = {"experiment": name, "sensors": e.sensors, "terms": "+".join(e.terms) or "none",
                               "runs": e.runs, "seed": e.seed, "t_s": float(x.t[-1])}
        for q, (_unit, scale, _sym) in QUANTITIES.items():
            u = UNIT_SUFFIX[q]
            st = x.stats[q]
            axis = float(st["rms_axis"][-1]) * scale
            # An error identical in every run (round-off: an accelerometer term's attitude, the
            # ideal mode) has no sampling distribution: its interval collapses to the value (as
            # in the paper's tables, sins.reports).
            deterministic = float(st["std"][-1]) * scale <= 1e-6 * axis
            row[f"{q}_axis_{u}"] = axis
            row[f"{q}_axis_lo_{u}"] = axis if deterministic else float(st["rms_axis_lo"][-1]) * scale
            row[f"{q}_axis_hi_{u}"] = axis if deterministic else float(st["rms_axis_hi"][-1]) * scale
            row[f"{q}_deterministic"] = deterministic
            row[f"{q}_3d_{u}"] = float(st["rms3d"][-1]) * scale
            row[f"{q}_cov_axis_{u}"] = float(x.cov_axis[q][-1]) * scale if x.cov_axis is not None else math.nan
            row[f"{q}_cov_3d_{u}"] = math.sqrt(3.0) * row[f"{q}_cov_axis_{u}"]
        if x.mc.consistency is not None:  # [gnss]: the aided filter's consistency (docs/studies.md)
            row.update(consistency_columns(x.mc))
        rows.append(row)
    return rows


def consistency_columns(mc: Any) -> dict[str, Any]:
    """The aided Monte Carlo's consistency at cutoff: ``nees_per_dof`` (mean NEES / 9 at the last
    output: 1 for a consistent filter), ``nis_per_dof`` (Σ NIS / Σ dim of the fixes of the last
    output window; NaN when it had none), ``nis_per_dof_flight`` (the same over the whole flight) and
    ``fixes_rejected`` (by the χ² gate, over the flight and every run)."""
    c = mc.consistency
    dof = float(np.sum(c[:, 5]))
    return {"nees_per_dof": float(mc.nees[-1]) / 9.0, "nis_per_dof": float(mc.nis[-1]),
            "nis_per_dof_flight": float(np.sum(c[:, 4])) / dof if dof > 0 else math.nan,
            "fixes_rejected": int(round(float(np.sum(mc.fixes_rejected)) * mc.runs))}


def comparison_rows(r: StudyResult) -> list[dict[str, Any]]:
    """One row per sensor set at cutoff: the covariance 3-D RMS σ_R, σ_V, σ_θ of all its terms
    together (the error budget's root-sum-square), the Monte Carlo 3-D RMS of its all-terms
    experiment when there is one, and the dominant term of each quantity with its share of the
    variance."""
    rows = []
    for s, b in r.plan.budgets.items():
        active = r.plan.active.get(s, ())
        row: dict[str, Any] = {"sensors": s, "terms": "+".join(active)}
        together = [x for x in r.experiments.values()
                    if x.experiment.sensors == s and active and set(active) <= set(x.experiment.terms)]
        mc = together[-1] if together else None
        row["mc_experiment"] = mc.experiment.name if mc else ""
        for q, key in (("R", "R_B"), ("V", "V_B"), ("theta", "phi_B")):
            unit, scale, _sym = QUANTITIES[q]
            u = UNIT_SUFFIX[q]
            var = {t: float(np.sum(np.asarray(getattr(c, f"rms_{key}"))[-1] ** 2)) for t, c in b.contributions.items()}
            total = float(np.sqrt(np.sum(np.asarray(getattr(b.total, f"rms_{key}"))[-1] ** 2)))
            row[f"{q}_cov_3d_{u}"] = total * scale
            row[f"{q}_mc_3d_{u}"] = float(mc.stats[q]["rms3d"][-1]) * scale if mc else math.nan
            dom = max(var, key=lambda t: var[t]) if var else ""
            row[f"{q}_dominant"] = dom
            row[f"{q}_dominant_share"] = var[dom] / sum(var.values()) if var and sum(var.values()) > 0 else math.nan
        rows.append(row)
    return rows


def _g(v: float, digits: int = 4) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}g}"


def experiments_markdown(rows: list[dict[str, Any]]) -> str:
    aided = bool(rows) and "nees_per_dof" in rows[0]
    lines = ["| experiment | sensors | runs | σ_R per-axis [m] (95 % CI) | cov | σ_V per-axis [m/s] (95 % CI) | cov "
             "| σ_θ per-axis [deg] (95 % CI) | cov |" + (" NEES/9 | NIS/dof | rejected |" if aided else ""),
             "|---|---|---|---|---|---|---|---|---|" + ("---|---|---|" if aided else "")]
    for r in rows:
        cells = [f"`{r['experiment']}`", r["sensors"], str(r["runs"])]
        for q in QUANTITIES:
            u = UNIT_SUFFIX[q]
            ci = ("(same in every run)" if r[f"{q}_deterministic"] else
                  f"[{_g(r[f'{q}_axis_lo_{u}'], 3)}, {_g(r[f'{q}_axis_hi_{u}'], 3)}]")
            cells += [f"{_g(r[f'{q}_axis_{u}'])} {ci}", _g(r[f"{q}_cov_axis_{u}"])]
        if aided:
            cells += [_g(r["nees_per_dof"], 3), _g(r["nis_per_dof"], 3), str(r["fixes_rejected"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| sensor set | σ_R 3-D [m] | σ_V 3-D [m/s] | σ_θ 3-D [deg] | dominant in R | dominant in V "
             "| dominant in θ |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = [r["sensors"]]
        for q in QUANTITIES:
            u = UNIT_SUFFIX[q]
            mc = r[f"{q}_mc_3d_{u}"]
            cells.append(_g(r[f"{q}_cov_3d_{u}"]) + (f" (MC {_g(mc)})" if not math.isnan(mc) else ""))
        for q in QUANTITIES:
            share = r[f"{q}_dominant_share"]
            cells.append(f"`{r[f'{q}_dominant']}` ({share * 100:.0f} %)" if r[f"{q}_dominant"] else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# ---- figures ----------------------------------------------------------------------------------------
def _figure(rows: int, cols: int, size: tuple[float, float], **adjust: float):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.subplots_adjust(**{"left": 0.07, "right": 0.98, "bottom": 0.14, "top": 0.84, "wspace": 0.3, **adjust})
    return fig, axes


def figure_sigma(r: StudyResult):
    """σ(t) of every experiment, one row per sensor set: Monte Carlo per-axis RMS (solid) and
    covariance (dashed, the terms it models)."""
    import matplotlib

    sets = list(dict.fromkeys(x.experiment.sensors for x in r.experiments.values()))
    n = len(sets)
    height = 3.3 * n + 0.9
    fig, axes = _figure(n, 3, (15, height), left=0.06, right=0.8, bottom=0.45 / height, top=1.0 - 0.6 / height,
                        hspace=0.35)
    cmap = matplotlib.colormaps["tab20"]
    for i, s in enumerate(sets):
        xs = [x for x in r.experiments.values() if x.experiment.sensors == s]
        for j, x in enumerate(xs):
            color = cmap(j % 20)
            label = "+".join(x.experiment.terms) if 0 < len(x.experiment.terms) <= 2 else (
                f"{len(x.experiment.terms)} terms together" if x.experiment.terms else "ideal (no term)")
            for ax, (q, (_unit, scale, _sym)) in zip(axes[i], QUANTITIES.items()):
                y = x.stats[q]["rms_axis"] * scale
                ax.plot(x.t[1:], y[1:], color=color, lw=1.2, label=f"{x.experiment.name.split(':')[-1]}: {label}"
                        if ":" not in x.experiment.name else label)
                if x.cov_axis is not None:
                    ax.plot(x.t[1:], x.cov_axis[q][1:] * scale, color=color, lw=0.9, ls="--")
        for ax, (q, (unit, _s, sym)) in zip(axes[i], QUANTITIES.items()):
            ax.set_yscale("log")
            ax.set_ylabel(f"{sym} per-axis RMS [{unit}]")
            ax.set_title(f"sensor set {s!r}", fontsize=9)
            ax.grid(True, alpha=0.3)
            if i == n - 1:
                ax.set_xlabel("t [s]")
        axes[i, 2].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=7, frameon=False)
    fig.suptitle("σ(t) per experiment — Monte Carlo (solid), linear covariance (dashed)", fontsize=10)
    return fig


def figure_comparison(rows: list[dict[str, Any]]):
    """Per quantity, one bar per sensor set: covariance 3-D RMS at cutoff, Monte Carlo diamond, the
    dominant term written on the bar."""
    fig, axes = _figure(1, 3, (13, 4.2), bottom=0.1, top=0.86)
    x = np.arange(len(rows))
    for ax, (q, (unit, _s, sym)) in zip(axes[0], QUANTITIES.items()):
        u = UNIT_SUFFIX[q]
        vals = np.array([r[f"{q}_cov_3d_{u}"] for r in rows])
        mcs = np.array([r[f"{q}_mc_3d_{u}"] for r in rows])
        ax.bar(x, vals, color="tab:blue", alpha=0.7, label="covariance")
        if np.any(np.isfinite(mcs)):
            ax.plot(x, mcs, "D", color="tab:red", ms=7, label="Monte Carlo")
        for xi, r, v, m in zip(x, rows, vals, mcs):
            if r[f"{q}_dominant"] and v > 0:
                top = max(v, m) if np.isfinite(m) else v
                ax.annotate(f"{r[f'{q}_dominant']}\n{r[f'{q}_dominant_share'] * 100:.0f} %", (xi, top * 1.15),
                            textcoords="offset points", xytext=(0, 3), ha="center", fontsize=7)
        ax.set_yscale("log")
        ax.set_xticks(x)
        ax.set_xticklabels([r["sensors"] for r in rows], fontsize=8)
        ax.set_ylabel(f"{sym} 3-D RMS at cutoff [{unit}]")
        ax.grid(True, axis="y", alpha=0.3)
        lo, hi = np.nanmin(np.r_[vals, mcs][np.r_[vals, mcs] > 0]), np.nanmax(np.r_[vals, mcs])
        ax.set_ylim(lo / 3, hi * 8)
    axes[0, 0].legend(fontsize=8, loc="upper left")
    fig.suptitle("Sensor sets compared at cutoff: all terms together (bar: covariance, ◆: Monte Carlo), "
                 "dominant term and its share of the variance", fontsize=10)
    return fig


# ---- write ------------------------------------------------------------------------------------------
def closed_loop_file_stem(name: str) -> str:
    """``closed_loop_<name>`` with every character of the experiment's name outside [A-Za-z0-9_-]
    replaced by ``_`` (``s:closed_loop`` → ``closed_loop_s_closed_loop``): its files' stem."""
    return "closed_loop_" + "".join(c if c.isalnum() or c in "_-" else "_" for c in name)


def _npz_payload(r: StudyResult) -> dict[str, np.ndarray]:
    d: dict[str, np.ndarray] = {}
    for name, c in r.closed_loop.items():
        d[f"{name}.closed_loop.records"] = c.together.records
        d[f"{name}.closed_loop.nominal"] = c.together.nominal
        d[f"{name}.closed_loop.envelope.t"] = c.together.t_envelope
        d[f"{name}.closed_loop.envelope.altitude"] = c.together.altitude
        d[f"{name}.closed_loop.envelope.speed"] = c.together.speed
    for name, x in r.experiments.items():
        d[f"{name}.t"] = x.t
        for q in QUANTITIES:
            for s, arr in x.stats[q].items():
                d[f"{name}.{q}.{s}"] = np.asarray(arr)
            if x.cov_axis is not None:
                d[f"{name}.{q}.cov_axis"] = x.cov_axis[q]
        if x.mc.consistency is not None:
            for k in ("nees", "nis", "fixes_rejected"):
                d[f"{name}.{k}"] = np.asarray(getattr(x.mc, k))
    for s, b in r.plan.budgets.items():
        d[f"budget.{s}.t"] = np.asarray(b.total.t)
        for t, c in list(b.contributions.items()) + [("total", b.total)]:
            for key in ("R_B", "V_B", "phi_B"):
                d[f"budget.{s}.{t}.rms_{key}"] = np.asarray(getattr(c, f"rms_{key}"))
    return d


def write(r: StudyResult, out: str | os.PathLike, paper_job: Any = None) -> list[str]:
    """Write the study's outputs into ``out`` (created at write time, atomic files); returns the
    file names. ``paper_job`` (a :class:`sins.paper.PaperJob`) adds the seed paper's outputs."""
    res = r.plan.resolved
    outp = make_output_dir(out, "--out")
    files: list[str] = []
    report_name = "report.md"
    if paper_job is not None:
        files += _reports.write_all(paper_job, outp, traj=r.plan.truth)
        report_name = "study.md"
    rows = experiment_rows(r)
    comp = comparison_rows(r)
    tables, figures = res["output"]["tables"], res["output"]["figures"]
    if "experiments" in tables and rows:
        write_csv(outp / "experiments.csv", rows)
        write_text(outp / "experiments.md", experiments_markdown(rows))
        files += ["experiments.csv", "experiments.md"]
    if "comparison" in tables and comp:
        write_csv(outp / "comparison.csv", comp)
        write_text(outp / "comparison.md", comparison_markdown(comp))
        files += ["comparison.csv", "comparison.md"]
    figs: dict[str, str] = {}
    if "trajectory" in figures and paper_job is None:  # the paper job draws it already
        plot_trajectory(r.plan.truth, outp / "fig_trajectory.png")
        figs["trajectory"] = "fig_trajectory.png"
    if "sigma" in figures and r.experiments:
        save_figure(figure_sigma(r), outp / "fig_sigma.png")
        figs["sigma"] = "fig_sigma.png"
    if "comparison" in figures and comp:
        save_figure(figure_comparison(comp), outp / "fig_comparison.png")
        figs["comparison"] = "fig_comparison.png"
    files += list(figs.values())
    closed: dict[str, tuple[str, str]] = {}
    for name, c in r.closed_loop.items():  # a closed-loop experiment's own table and figure
        stem = closed_loop_file_stem(name)
        write_csv(outp / f"{stem}.csv", c.comparison.rows)
        write_text(outp / f"{stem}.md", c.comparison.markdown())
        save_figure(plot_closed_loop(c.together, c.linear, title=f"{name}: closed-loop ascent of "
                                     f"{','.join(c.experiment.terms)}, {c.together.runs} runs"), outp / f"fig_{stem}.png")
        closed[name] = (f"{stem}.md", f"fig_{stem}.png")
        files += [f"{stem}.csv", f"{stem}.md", f"fig_{stem}.png"]
    save_npz(outp / "study_results.npz", **_npz_payload(r))
    files.append("study_results.npz")
    write_text(outp / "resolved.toml", to_toml(res))
    files.append("resolved.toml")
    files += [report_name, "study.json"]
    write_text(outp / report_name, report_markdown(r, rows, comp, figs, files, closed))
    payload = {"title": res["title"], "experiments": rows, "comparison": comp, "timings_s": r.timings,
               "closed_loop": {name: c.comparison.rows for name, c in r.closed_loop.items()},
               "solution": {k: v for k, v in r.plan.truth["solution"].items()}, "files": files,
               "active_terms": {s: list(t) for s, t in r.plan.active.items()}}
    write_text(outp / "study.json", json.dumps(payload, indent=2, ensure_ascii=False, default=json_default))
    return files


def report_markdown(r: StudyResult, rows: list[dict[str, Any]], comp: list[dict[str, Any]], figs: dict[str, str],
                    files: list[str], closed: dict[str, tuple[str, str]] | None = None) -> str:
    res = r.plan.resolved
    sim = res["simulation"]
    if "truth" in res:
        scenario = [f"- truth: the file `{res['truth']['file']}`, {truth_duration(r.plan.truth):g} s "
                    f"(its own trajectory: no launch solution);"]
    else:
        sol = r.plan.truth["solution"]
        s, o = res["site"], res["orbit"]
        scenario = [
            f"- site: latitude {math.degrees(s['latitude']):.4g}°, longitude {math.degrees(s['longitude']):.4g}°, "
            f"height {s['height']:g} m, azimuth {math.degrees(s['azimuth']):.4g}° "
            f"({'WGS 84 geodetic' if s['geodetic'] else 'spherical, geocentric'} site);",
            f"- target: {orbit_text(o)}, cutoff at {o['cutoff_time']:g} s; reached "
            f"h = {sol['orbit_altitude'] / 1e3:.3f} km, e = {sol['orbit_eccentricity']:.2e}, inclination "
            f"{sol['orbit_inclination_deg']:.3f}°, payload {sol['payload_mass']:.1f} kg, lift-off mass "
            f"{sol['liftoff_mass'] / 1e3:.2f} t, max axial load {sol['max_axial_load_g']:.2f} g;"]
    if "gnss" in res:
        g = res["gnss"]
        outages = ", ".join(f"[{a:g}, {b:g}) s" for a, b in g["outages"]) or "none"
        scenario.append(f"- GNSS-aided: fixes at {g['rate']:g} Hz, white σ {g['sigma_position']:g} m and "
                        f"{g['sigma_velocity']:g} m/s per NED axis, latency {g['latency']:g} s, outages {outages}, "
                        f"{g['gain'].replace('_', ' ')} gains; the filter tuned to each experiment's sensor terms; "
                        "`cov` is the aided covariance's true σ, NEES/9 and NIS/dof the filter's consistency at "
                        "cutoff (1 when consistent), `rejected` the fixes its χ² gate refused;")
    L = [f"# {res['title'] or 'Study'}", ""]
    if res["description"]:
        L += [res["description"], ""]
    L += ["Reproduce: `python -m sins study resolved.toml` (the resolved study beside this report: every default "
          "filled in, SI units; docs/studies.md).", "",
          "## Scenario", "", *scenario,
          f"- simulation: step {sim['dt']:g} s ({r.plan.steps} steps), outputs every {sim['output_every']:g} s, "
          f"{sim['coning_samples']} coning sample(s), gravity {sim['gravity']}, "
          f"{int(round(sim['level'] * 100))} % intervals.", "",
          "## Experiments at cutoff", "",
          "Monte Carlo per-axis RMS with its chi-square interval, beside the linear covariance (`cov`, the terms "
          "it models; n/a for quantization alone or the ideal mode).", "", experiments_markdown(rows)]
    for name, c in r.closed_loop.items():
        L += [f"## Closed-loop ascent: `{name}`", "", c.comparison.markdown()]
        if closed and name in closed:
            L += [f"![{name}]({closed[name][1]})", ""]
    if comp:
        L += ["## Sensor sets compared", "",
              "All of a set's active terms together at cutoff: the covariance error budget's root-sum-square "
              "(3-D RMS), the Monte Carlo 3-D RMS of the set's all-terms experiment when there is one, and the "
              "term that dominates each quantity with its share of the variance.", "", comparison_markdown(comp)]
    for key, title in (("comparison", "comparison"), ("sigma", "σ(t) per experiment"), ("trajectory", "trajectory")):
        if key in figs:
            L += [f"![{title}]({figs[key]})", ""]
    L += ["## Timings", "", ", ".join(f"{k} {v:.2f} s" for k, v in r.timings.items()), "", "## Files", ""]
    L += [f"- `{f}`" for f in files]
    return "\n".join(L) + "\n"


def execute(res: dict[str, Any], progress: bool = True, write_outputs: bool = True) -> tuple[StudyResult, list[str]]:
    """Plan, run and write a resolved study; returns the result and the files written."""
    t0 = time.perf_counter()
    p = plan(res)
    r = run_plan(p, progress=progress)
    files: list[str] = []
    job = None
    if res["output"]["paper"]:
        job = _reports.add_tables(job_from_study(r))
    r.timings["compute"] = time.perf_counter() - t0
    if write_outputs:
        files = write(r, res["output"]["directory"], paper_job=job)
        if job is not None:
            _reports.write_run_json(job, res["output"]["directory"])
            files.append("run.json")
    r.timings["total"] = time.perf_counter() - t0
    return r, files
