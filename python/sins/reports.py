"""Tables (CSV / Markdown), ``report.md``, raw ``.npz`` and the console summary of the paper job.

Every number here is computed by :func:`sins.paper.reproduce` (the statistics by :mod:`sins.study`
and :mod:`sins.seed_paper`); this module formats and writes them. Column definitions:
docs/paper_reproduction.md (and the README section "The paper job"). Reports layer
(docs/architecture.md): imports the library, the foundation and :mod:`sins.figures`, never the
study, the job or the commands.
"""
from __future__ import annotations

import csv
import math
import os
import time
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from . import figures as _figures
from . import injection as _inj
from . import seed_paper as p
from . import stats as _stats
from .alignment import DEFAULT_AZIMUTH_SIGMA_ARCSEC, DEFAULT_INIT, markdown as alignment_markdown, plot_comparison
from .io import atomic_write, dumps_json, make_output_dir, save_npz, write_csv, write_text
from .sensors import UNITS

__all__ = ["table_columns", "table_rows", "add_tables", "write_all", "write_run_json", "write_alignment",
           "console_summary", "markdown_table", "conclusions", "report_markdown", "aided_rows", "calibration_rows"]


def table_columns() -> list[str]:
    """CSV columns of table2.csv / table3.csv, in order (documented in docs/paper_reproduction.md)."""
    cols = ["term", "description", "t_s", "runs"]
    for q in p.QUANTITIES:
        u = p.UNIT_SUFFIX[q]
        cols += [f"{q}_axis_{u}", f"{q}_axis_lo_{u}", f"{q}_axis_hi_{u}",
                 f"{q}_3d_{u}", f"{q}_3d_lo_{u}", f"{q}_3d_hi_{u}",
                 f"{q}_std_{u}", f"{q}_std_lo_{u}", f"{q}_std_hi_{u}",
                 f"{q}_dof", f"{q}_dof_std",
                 f"{q}_cov_axis_{u}", f"{q}_cov_3d_{u}",
                 f"{q}_paper_{u}", f"{q}_compared", f"{q}_ratio", f"{q}_ratio_axis", f"{q}_ratio_3d",
                 f"{q}_mc_over_cov", f"{q}_deterministic"]
    return cols


def table_rows(job: Any, terms: Iterable[str]) -> list[dict[str, Any]]:
    """One row per term at t = job.t[job.k_table], in table units (m, m/s, deg)."""
    k = job.k_table
    level = job.params["level"]
    rows = []
    for term in terms:
        e = job.experiments[term]
        row: dict[str, Any] = {"term": term, "description": p.TERM_LABELS[term], "t_s": float(job.t[k]),
                               "runs": job.params["runs"]}
        for qi, (q, (_attr, _unit, scale, _sym)) in enumerate(p.QUANTITIES.items()):
            u = p.UNIT_SUFFIX[q]
            st = e.stats[q]
            axis = float(st["rms_axis"][k]) * scale
            std = float(st["std"][k]) * scale
            dof, dof_std = float(st["dof_rms"][k]), float(st["dof_std"][k])
            # A deterministic error (the same in every run: the accelerometer rows' attitude,
            # pure round-off) has no sampling distribution: its interval collapses to the value.
            deterministic = std <= 1e-6 * axis
            # Exact chi-square interval at the table epoch (as for the time series, sins.stats).
            lo, hi = (axis, axis) if deterministic else _stats.rms_interval(axis, dof, level)
            slo, shi = (std, std) if deterministic else _stats.rms_interval(std, dof_std, level)
            cov_axis = float(e.cov_axis[q][k]) * scale if e.cov_axis is not None else math.nan
            paper = p.PAPER_SIGMAS[term][qi]
            compared = p.compared_statistic(q, job.inference)
            r3 = math.sqrt(3.0)
            row.update({
                f"{q}_axis_{u}": axis, f"{q}_axis_lo_{u}": lo, f"{q}_axis_hi_{u}": hi,
                f"{q}_3d_{u}": r3 * axis, f"{q}_3d_lo_{u}": r3 * lo, f"{q}_3d_hi_{u}": r3 * hi,
                f"{q}_std_{u}": std, f"{q}_std_lo_{u}": slo, f"{q}_std_hi_{u}": shi,
                f"{q}_dof": dof, f"{q}_dof_std": dof_std,
                f"{q}_cov_axis_{u}": cov_axis, f"{q}_cov_3d_{u}": r3 * cov_axis,
                f"{q}_paper_{u}": paper, f"{q}_compared": compared,
                f"{q}_ratio": (axis if compared == "axis" else r3 * axis) / paper,
                f"{q}_ratio_axis": axis / paper, f"{q}_ratio_3d": r3 * axis / paper,
                f"{q}_mc_over_cov": axis / cov_axis if cov_axis > 0 else math.nan,
                f"{q}_deterministic": deterministic,
            })
        rows.append(row)
    return rows


# ---- formatting -------------------------------------------------------------------------------------
def _g(v: float, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return f"{v:.{digits}g}"


def _ci(v: float, lo: float, hi: float) -> str:
    if lo == hi == v:
        return f"{_g(v)} (same in every run)"
    return f"{_g(v)} [{_g(lo, 3)}, {_g(hi, 3)}]"


_STAT_SHORT = {"axis": "per-axis", "3d": "3-D"}


def _is_roundoff(term: str, q: str) -> bool:
    """The accelerometer rows' attitude cells: round-off in both works (the SINS attitude does not
    use the accelerometers, eq. 11), so a ratio of two round-off levels carries no information."""
    return term.startswith("accel") and q == "theta"


def _ratio_text(row: dict[str, Any], q: str) -> str:
    if _is_roundoff(row["term"], q):
        return "round-off"
    return f"{row[f'{q}_ratio']:.3g} ({_STAT_SHORT[row[f'{q}_compared']]})"


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """Long-format Markdown table: one line per (term, quantity)."""
    lines = ["| term | quantity | per-axis RMS [95 % CI] | 3-D RMS [95 % CI] | sample std [95 % CI] "
             "| covariance σ (per-axis) | paper | ours/paper |",
             "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        for q, (_a, unit, _s, sym) in p.QUANTITIES.items():
            u = p.UNIT_SUFFIX[q]
            lines.append("| " + " | ".join([
                f"`{row['term']}`" if q == "R" else "",
                f"{sym} [{unit}]",
                _ci(row[f"{q}_axis_{u}"], row[f"{q}_axis_lo_{u}"], row[f"{q}_axis_hi_{u}"]),
                _ci(row[f"{q}_3d_{u}"], row[f"{q}_3d_lo_{u}"], row[f"{q}_3d_hi_{u}"]),
                _ci(row[f"{q}_std_{u}"], row[f"{q}_std_lo_{u}"], row[f"{q}_std_hi_{u}"]),
                _g(row[f"{q}_cov_axis_{u}"]),
                _g(row[f"{q}_paper_{u}"], 6),
                _ratio_text(row, q),
            ]) + " |")
    return "\n".join(lines) + "\n"


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    cols = table_columns()
    with atomic_write(path, "w") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in rows:
            w.writerow([f"{row[c]:.10g}" if isinstance(row[c], float) else row[c] for c in cols])



def add_tables(job: Any) -> Any:
    """``job.tables``: the rows of Table 2 (gyro terms) and Table 3 (accelerometer terms); returns ``job``."""
    job.tables = {"table2": table_rows(job, p.GYRO_TERMS), "table3": table_rows(job, p.ACCEL_TERMS)}
    return job

# ---- conclusions (computed from the numbers) --------------------------------------------------------
def _row(job: Any, term: str) -> dict[str, Any]:
    for rows in job.tables.values():
        for r in rows:
            if r["term"] == term:
                return r
    raise KeyError(term)


def conclusions(job: Any) -> dict[str, Any]:
    """The checks the issue asks for, as numbers and booleans."""
    out: dict[str, Any] = {"cells": [], "dominance": {}, "runs": job.params["runs"], "factor": p.FACTOR}
    lo_band, hi_band = 1.0 / p.FACTOR, p.FACTOR
    for term in p.TERMS:
        r = _row(job, term)
        for q in p.QUANTITIES:
            u = p.UNIT_SUFFIX[q]
            ratio = r[f"{q}_ratio"]
            # The 95 % chi-square interval of the compared statistic, over the paper's value: the
            # cell is "within" ×FACTOR only if the whole interval is inside [1/FACTOR, FACTOR],
            # "outside" if it is wholly beyond, else "undecided" (too few runs to tell).
            st = r[f"{q}_compared"]
            ci_lo, ci_hi = (r[f"{q}_{st}_lo_{u}"] / r[f"{q}_paper_{u}"], r[f"{q}_{st}_hi_{u}"] / r[f"{q}_paper_{u}"])
            verdict = ("within" if lo_band <= ci_lo and ci_hi <= hi_band else
                       "outside" if ci_hi < lo_band or ci_lo > hi_band else "undecided")
            out["cells"].append({"term": term, "quantity": q, "ratio": ratio, "compared": st,
                                 "ratio_axis": r[f"{q}_ratio_axis"], "ratio_3d": r[f"{q}_ratio_3d"],
                                 "ci_ratio": (ci_lo, ci_hi), "verdict": verdict,
                                 "within_factor": lo_band <= ratio <= hi_band,
                                 "within_factor_axis": lo_band <= r[f"{q}_ratio_axis"] <= hi_band})
    for kind, terms in (("gyro", p.GYRO_TERMS), ("accel", p.ACCEL_TERMS)):
        bias = _row(job, terms[0])
        for q in ("R", "V"):
            u = p.UNIT_SUFFIX[q]
            factors = {t: bias[f"{q}_axis_{u}"] / _row(job, t)[f"{q}_axis_{u}"] for t in terms[1:]}
            # One-sided 95 % lower bound of each factor σ_bias/σ_term: the two estimates are
            # independent, each σ̂²·k/σ² ~ χ²_k (k its effective dof), so their squared ratio over the
            # true one is F(k_bias, k_term)-distributed: σ_b/σ_t ≥ (σ̂_b/σ̂_t)/sqrt(F_0.95).
            factors_lo = {t: factors[t] / math.sqrt(_f_ppf(0.95, bias[f"{q}_dof"], _row(job, t)[f"{q}_dof"]))
                          for t in terms[1:]}
            paper_factors = {t: bias[f"{q}_paper_{u}"] / _row(job, t)[f"{q}_paper_{u}"] for t in terms[1:]}
            out["dominance"][f"{kind}.{q}"] = {"ours": factors, "ours_lo": factors_lo, "paper": paper_factors,
                                               "min_ours": min(factors.values()),
                                               "min_ours_lo": min(factors_lo.values())}
    out["accel_theta_max_deg"] = max(_row(job, t)["theta_axis_deg"] for t in p.ACCEL_TERMS)
    out["rv_within_factor"] = all(c["within_factor"] for c in out["cells"] if c["quantity"] in ("R", "V"))
    rv = [c for c in out["cells"] if c["quantity"] in ("R", "V")]
    out["rv_verdicts"] = {v: sum(c["verdict"] == v for c in rv) for v in ("within", "undecided", "outside")}
    out["bias_dominates_50x"] = all(d["min_ours"] >= p.DOMINANCE for d in out["dominance"].values())
    out["bias_dominates_lo"] = all(d["min_ours_lo"] >= p.DOMINANCE for d in out["dominance"].values())
    out["reproduced"] = out["rv_verdicts"]["within"] == len(rv) and out["bias_dominates_lo"]
    # Monte Carlo vs covariance: is the covariance σ inside the MC 95 % interval?
    agree = []
    for term in p.TERMS:
        r = _row(job, term)
        for q in p.QUANTITIES:
            u = p.UNIT_SUFFIX[q]
            if term.startswith("accel") and q == "theta":
                continue  # round-off on both sides
            c = r[f"{q}_cov_axis_{u}"]
            agree.append((term, q, r[f"{q}_axis_lo_{u}"] <= c <= r[f"{q}_axis_hi_{u}"], r[f"{q}_mc_over_cov"]))
    out["mc_vs_cov"] = agree
    ideal = {q: float(np.max(np.linalg.norm(x, axis=1))) for q, x in job.ideal.items()}
    out["ideal_max"] = ideal
    return out


_QTY_WORD = {"R": "position", "V": "velocity", "theta": "attitude"}


def _ours(r: dict[str, Any], q: str, stat: str) -> float:
    return r[f"{q}_{stat}_{p.UNIT_SUFFIX[q]}"]


def _explain(job: Any, term: str, q: str, stat: str) -> str:
    """A physics explanation of one cell's ratio ours/paper in statistic ``stat``."""
    r = _row(job, term)
    unit = p.QUANTITIES[q][1]
    ours, paper = _ours(r, q, stat), r[f"{q}_paper_{p.UNIT_SUFFIX[q]}"]
    ratio = ours / paper
    parts = [f"`{term}` {_QTY_WORD[q]} ({_STAT_SHORT[stat]}): ours {_g(ours)} {unit} vs paper {_g(paper, 6)} {unit} "
             f"(×{ratio:.2f})."]
    if term.startswith("accel") and q == "theta":
        return parts[0] + (" The attitude solution does not use the accelerometers at all (eq. 11), so this cell is "
                           "the ideal mode's round-off in both works; its ratio carries no information.")
    ref = job.references.get(term, {}).get(q)
    if ref is not None:
        ref_s = ref * (math.sqrt(3.0) if stat == "3d" else 1.0)
        parts.append(f"The sensor-and-time closed form of this statistic (first order, gravity feedback neglected, "
                     f"our attitude history) is {_g(ref_s)} {unit}: ours/closed form = {ours / ref_s:.2f}, "
                     f"paper/closed form = {paper / ref_s:.2f}.")
    if term.startswith("gyro") and q in ("R", "V"):
        th_stat = p.compared_statistic("theta", job.inference)
        th = _ours(r, "theta", th_stat) / r["theta_paper_deg"]
        parts.append(f"The same term's attitude cell is ×{th:.2f} the paper's, so {_QTY_WORD[q]} error per unit "
                     f"attitude error is ×{ratio / th:.2f} the paper's. That ratio does not depend on the sensor: "
                     "gyro errors reach V and R only through δV̇ = f_B × φ, i.e. through the specific-force "
                     "history (thrust-to-weight, burn and staging times, where the pitch-over puts f relative "
                     "to φ) of a trajectory the paper does not publish; ours is a light two-stage vehicle "
                     f"(∫|f|dt = {_g(job.params.get('int_f', math.nan))} m/s, axial load up to "
                     f"{_g(job.solution.get('max_axial_load_g', math.nan), 3)} g).")
    u = p.UNIT_SUFFIX[q]
    cov = r[f"{q}_cov_axis_{u}"]
    if cov > 0:
        inside = r[f"{q}_axis_lo_{u}"] <= cov <= r[f"{q}_axis_hi_{u}"]
        cov_ratio = cov * (math.sqrt(3.0) if stat == "3d" else 1.0) / paper
        parts.append(f"The linear covariance (no sampling error) gives ours/paper = {cov_ratio:.2f} for the same "
                     f"statistic, and lies {'inside' if inside else 'outside'} the 95 % interval of our "
                     f"{job.params['runs']}-run estimate (MC/covariance = {r[f'{q}_axis_{u}'] / cov:.2f})"
                     + (": the gap is not a sampling accident of our runs." if not (1 / p.FACTOR <= cov_ratio <= p.FACTOR)
                        else "."))
    return " ".join(parts)


def _f_ppf(p: float, dfn: float, dfd: float) -> float:
    """Quantile of the F distribution: SciPy's ``fdtri`` (what ``scipy.stats.f.ppf`` calls; importing
    scipy.special takes 0.3 s less than scipy.stats)."""
    from scipy.special import fdtri

    return float(fdtri(dfn, dfd, p))


def _tail_off_text(job: Any) -> str:
    """The ideal mode's position-error step: where it is, measured from the curve, and why."""
    t1, tail = job.params.get("stage1_cutoff_s"), job.params.get("stage1_tail_off_s")
    r = np.linalg.norm(job.ideal["R"], axis=1)
    if t1 is None or tail is None or r.size < 3:
        return ""
    k = int(np.argmax(np.abs(np.diff(r))))
    return (f" The largest change of |δR| between two outputs ({_g(abs(r[k + 1] - r[k]) * 1e3, 3)} mm) is at "
            f"t = {job.t[k]:g}–{job.t[k + 1]:g} s, in the stage-1 thrust tail-off ({t1:g}–{t1 + tail:g} s, the "
            "specific force falling to zero): that fast change of the input raises the position update's truncation "
            "error for that second (Fig. 4's step).")


def _ci_width(dof: float, level: float = 0.95) -> tuple[float, float]:
    """σ/σ̂ range of an RMS from ``dof`` squared samples (chi-square): (lo, hi) factors."""
    return tuple(float(x) for x in _stats.rms_interval(1.0, dof, level))  # type: ignore[return-value]


def _solution_lines(sol: dict[str, Any]) -> list[str]:
    if not sol:
        return ["- (the trajectory reported no solution summary)"]
    lines = []
    for k, v in sol.items():
        if isinstance(v, float):
            lines.append(f"- `{k}` = {v:.6g}")
        elif isinstance(v, list) and len(v) <= 12:
            lines.append(f"- `{k}` = [" + ", ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in v) + "]")
        else:
            lines.append(f"- `{k}` = {v}")
    return lines


def _inference_lines(job: Any) -> list[str]:
    inf = job.inference
    lo, hi = inf["sampling_range"]
    L = ["The paper does not define its σ, but its own numbers say which reading fits. Bounds and exact "
         "values that hold for **any** trajectory (above the Earth's surface, 500 s) and any attitude "
         "history follow from Table 1 and the first-order error equations "
         f"(`sins.paper.infer_paper_statistics` gives the derivation); the paper's {inf['paper_runs']}-run "
         f"estimate lies within ×[{lo:.3f}, {hi:.3f}] of its σ with 95 % probability (chi-square, the widest "
         f"case: {inf['paper_runs']} degrees of freedom):", "",
         f"| paper cell | closed form | reading | value | plausible {inf['paper_runs']}-run range | paper | fits |",
         "|---|---|---|---|---|---|---|"]
    for e in inf["evidence"]:
        rng = (f"≤ {_g(e['plausible_hi'], 6)}" if e["kind"] == "upper bound"
               else f"[{_g(e['plausible_lo'], 6)}, {_g(e['plausible_hi'], 6)}]")
        L.append(f"| {e['cell']} | {e['kind']} | {_STAT_SHORT[e['candidate']]} | {_g(e['prediction'])} | {rng} | "
                 f"{_g(e['paper'], 6)} | {'yes' if e['fits'] else '**no**'} |")
    def reading(group: str) -> str:
        fit = inf[group + "_fitting"]
        if len(fit) == 1:
            return f"only the **{_STAT_SHORT[fit[0]]}**"
        if not fit:
            return f"neither reading (we keep the **{_STAT_SHORT[inf[group]]}**)"
        return f"both readings (we keep the **{_STAT_SHORT[inf[group]]}**)"

    L += ["", f"So the paper's σ_R and σ_V (one reading for both: its eq. 7 defines them alike, as the σ of a "
          f"vector's error) fit {reading('vector')}, and its σ_θ fits {reading('attitude')}, as its eq. (12) — a "
          "one-angle formula — implies. These are the statistics compared below (`*_ratio`); both the per-axis and "
          "the 3-D ratio are in the tables. The choice uses only the paper's numbers and closed forms, "
          "never our simulation's results.", ""]
    return L


def report_markdown(job: Any, figures: dict[str, str]) -> str:
    """The text of report.md."""
    c = conclusions(job)
    pr = job.params
    t_tab = pr["t_table"]
    L = []
    L += ["# Seed paper reproduction: SINS error budget of a launch vehicle", "",
          "Regenerated by `sins` (this repository). Reproduce it exactly with:", "",
          "```", pr["command"], "```", "",
          f"Runs per experiment {pr['runs']}, seed {pr['seed']}, simulation step {pr['dt']:g} s (sensors quoted at "
          f"the paper's T0 = {pr['T0']:g} s), statistics every {pr['output_every']:g} s, tables at t = {t_tab:g} s, "
          f"{int(round(pr['level'] * 100))} % intervals. Wall time {job.timings.get('total', math.nan):.1f} s on "
          f"{pr['cpu_count']} cores (sins {pr['sins_version']}, numpy {pr['numpy']}, Python {pr['python']}).", ""]
    site = (f"launched from latitude {pr['site_latitude_deg']:g}° at azimuth {pr['site_azimuth_deg']:g}° "
            f"(the paper gives no site; ours is the scenario's default)" if "site_latitude_deg" in pr else
            "launch site not recorded")
    L += ["## 1. Scenario", "",
          "Default launch-vehicle scenario (docs/conventions.md §3): two stages, commanded pitch programme "
          "tracked by an attitude loop, " + site + "; its steering parameters are solved so that the vehicle "
          "is on a 360 km circular orbit at cutoff (`sins.launch_vehicle_trajectory`). Its summary:", "",
          "```", job.scenario_text, "```", "", "<details><summary>every field of the solution</summary>", ""]
    L += _solution_lines(job.solution)
    L += ["", "</details>", ""]
    if "trajectory" in figures:
        L += [f"![trajectory overview]({figures['trajectory']})", ""]
    g, a = pr["gyro"], pr["accel"]
    t1 = p.PAPER_TABLE1

    def t1c(kind: str, term: str) -> str:
        v, unit = t1[kind][term]
        return f"{_g(v)} {unit}"

    L += ["## 2. Sensors (paper Table 1)", "",
          "| term | gyro ОИУС1000ММ | accelerometer ЦЕ1940 | as used (SI, per axis) |", "|---|---|---|---|",
          f"| systematic bias σ_S | {t1c('gyro', 'bias')} | {t1c('accel', 'bias')} | gyro {_g(g['bias'])} rad/s, "
          f"accel {_g(a['bias'])} m/s² |",
          f"| white noise σ_WN per sample | {t1c('gyro', 'white_noise')} | {t1c('accel', 'white_noise')} | density "
          f"N = σ_WN·√T0: gyro {_g(g['N'])} rad/√s, accel {_g(a['N'])} m/s/√s |",
          f"| random walk σ* (eq. 10) | {t1c('gyro', 'random_walk')} | {t1c('accel', 'random_walk')} | K = σ*·√T0: "
          f"gyro {_g(g['K'])} rad/s/√s, accel {_g(a['K'])} m/s²/√s |", ""]
    L += ["## 3. Statistics, and which one the paper's σ is", "",
          "For the error vector δx in the base frame over the realizations (attitude error φ: the small "
          "rotation between true and computed Λ), with M = mean over runs of δx·δxᵀ:", "",
          "- **per-axis RMS** `sqrt(tr M / 3)`: the σ of one axis, pooled over the three;",
          "- **3-D RMS** `sqrt(tr M)` (= √3 × per-axis): the RMS of |δx|;",
          "- **sample std**, pooled over the axes (about the sample mean, ddof = 1).", "",
          "All are traces, hence the same in B and S. Intervals: chi-square with Satterthwaite's effective "
          "degrees of freedom `n·(tr M)²/tr(M²)` (between n and 3n; 3n only for three independent, equally "
          "large axes). The covariance column is the linear covariance prediction (docs/conventions.md §5) of the same "
          "per-axis σ, free of sampling noise. An error that is the same in every run (the accelerometer "
          "rows' attitude: round-off) has no interval.", ""]
    L += _inference_lines(job)
    e12 = job.eq12
    k12 = e12["k"]
    st = e12["stats"]
    L += ["## 4. Model checks", "",
          "**Ideal mode** (no sensor error; paper Fig. 4): maximum over the flight of "
          f"|δR| = {_g(c['ideal_max']['R'])} m, |δV| = {_g(c['ideal_max']['V'])} m/s, "
          f"|φ| = {_g(c['ideal_max']['theta'] * 180 / math.pi)}° — round-off and algorithm error only, "
          "far below every table cell." + _tail_off_text(job), ""]
    if "fig4" in figures:
        L += [f"![Fig. 4 ideal mode]({figures['fig4']})", ""]
    wn_t1 = p.PAPER_TABLE1["gyro"]["white_noise"][0]
    L += [f"**Eq. (12)** (paper Fig. 5): gyro white noise only, σ_WN = {e12['sigma_wn']} rad/s per sample, "
          f"T0 = {e12['T0']:g} s — the value the paper itself uses for this check, {e12['sigma_wn'] / wn_t1:.0f}× "
          f"Table 1's {_g(wn_t1)} rad/s (the paper does not say why; the check holds for any σ_WN, and a large one "
          f"puts the curve far above round-off). We use it to repeat the paper's own check, not to model the "
          f"Table 1 gyro. At t = {e12['t'][k12]:g} s the per-axis RMS attitude error over "
          f"{pr['runs']} runs is {_g(st['rms_axis'][k12] * 180 / math.pi)}° "
          f"[{_g(st['rms_axis_lo'][k12] * 180 / math.pi, 3)}, {_g(st['rms_axis_hi'][k12] * 180 / math.pi, 3)}]°, "
          f"against σ_WN·√(T0·t) = {_g(e12['expected'][k12] * 180 / math.pi)}° (ratio {e12['ratio']:.3f}; "
          f"{'inside' if e12['in_ci'] else 'OUTSIDE'} the 95 % interval).", ""]
    if "fig5" in figures:
        L += [f"![Fig. 5 eq. (12) check]({figures['fig5']})", ""]
    L += [f"## 5. Table 2 — gyro terms (t = {t_tab:g} s)", "", markdown_table(job.tables["table2"])]
    if "fig6" in figures:
        L += [f"![Fig. 6 gyro terms]({figures['fig6']})", ""]
    L += [f"## 6. Table 3 — accelerometer terms (t = {t_tab:g} s)", "", markdown_table(job.tables["table3"])]
    if "fig7" in figures:
        L += [f"![accelerometer terms]({figures['fig7']})", ""]
    # comparison
    L += ["## 7. Comparison with the paper, cell by cell", "",
          f"A cell is **within ×{p.FACTOR:g}** of the paper when the whole 95 % interval of our compared statistic "
          f"({pr['runs']} runs) lies within [paper/{p.FACTOR:g}, paper×{p.FACTOR:g}], **outside** when the whole "
          "interval lies beyond, and **undecided** when the interval straddles a limit (too few runs to tell).", "",
          f"| term | quantity | ours/paper | 95 % interval / paper | per-axis | 3-D | within ×{p.FACTOR:g} "
          "| first-order closed form (per-axis) | ours/closed form | MC/covariance |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for cell in c["cells"]:
        term, q = cell["term"], cell["quantity"]
        r = _row(job, term)
        u = p.UNIT_SUFFIX[q]
        ref = job.references.get(term, {}).get(q)
        mc_cov = r[f"{q}_mc_over_cov"]
        if _is_roundoff(term, q):
            L.append(f"| `{term}` | {p.QUANTITIES[q][3]} | round-off | — | round-off | round-off | n/a (round-off) "
                     "| — | — | — |")
            continue
        within = {"within": "yes", "outside": "**no**", "undecided": "undecided"}[cell["verdict"]]
        lo_r, hi_r = cell["ci_ratio"]
        L.append(f"| `{term}` | {p.QUANTITIES[q][3]} | **{cell['ratio']:.3g}** ({_STAT_SHORT[cell['compared']]}) | "
                 f"[{lo_r:.3g}, {hi_r:.3g}] | {cell['ratio_axis']:.3g} | {cell['ratio_3d']:.3g} | {within} | "
                 + (f"{_g(ref)} | {(r[f'{q}_axis_{u}'] / ref):.3g} | " if ref is not None else "— | — | ")
                 + (f"{mc_cov:.3g} |" if math.isfinite(mc_cov) else "— |"))
    geo = job.references["_geometry"]
    L += ["", "First-order closed forms: sensor model and time only, gravity feedback neglected, bias terms "
          "with our attitude history (`sins.paper.first_order_references`).", "",
          "How the errors arise (first order, docs/conventions.md §5: φ̇ = −C·δω, δV̇ = f_B × φ + C·δn + G·δR):", "",
          "- accelerometer terms enter δV̇ directly: their R and V cells depend on the sensor and the flight "
          "time, and on the trajectory only through the attitude history C(t) (a body-fixed bias is partly "
          f"averaged out by the pitch-over: ‖∫C dt‖_F/√3 = {_g(geo['A_rms'])} s against T = {_g(geo['T'])} s) "
          "and, by a few per cent, the gravity gradient G;",
          "- gyro terms enter the attitude the same way (their θ cells are sensor-and-time closed forms), "
          "but reach velocity and position only through f_B × φ, i.e. in proportion to the specific-force "
          "history — thrust, mass flow, staging — of a trajectory the paper does not publish;",
          "- the attitude solution does not use the accelerometers (eq. 11), so the accelerometer rows' θ is "
          "the ideal mode's round-off in both works and its ratio carries no information.", ""]
    informative = [cl for cl in c["cells"] if not _is_roundoff(cl["term"], cl["quantity"])]
    outside = [cl for cl in informative if cl["verdict"] == "outside"]
    undecided = [cl for cl in informative if cl["verdict"] == "undecided"]
    if outside:
        L += [f"**Cells outside ×{p.FACTOR:g} of the paper (whole 95 % interval), explained:**", ""]
        L += ["- " + _explain(job, cl["term"], cl["quantity"], cl["compared"]) for cl in outside]
        L += [""]
    if undecided:
        L += [f"**Undecided with {pr['runs']} runs** (the 95 % interval straddles a ×{p.FACTOR:g} limit; more "
              "runs are needed to tell): " + "; ".join(
                  f"`{cl['term']}` {p.QUANTITIES[cl['quantity']][3]} ×{cl['ratio']:.2f} "
                  f"[{cl['ci_ratio'][0]:.2f}, {cl['ci_ratio'][1]:.2f}]" for cl in undecided) + ".", ""]
    if not outside and not undecided:
        L += [f"Every position and velocity cell, and every gyro attitude cell, lies within a factor of "
              f"{p.FACTOR:g} of the paper's value in the statistic its numbers imply, with its whole 95 % "
              f"interval ({pr['runs']} runs).", ""]
    outside_axis = [cl for cl in informative if cl["compared"] != "axis" and not cl["within_factor_axis"]]
    if outside_axis:
        L += [f"Read per axis instead, {len(outside_axis)} cell(s) fall outside ×2:", ""]
        L += ["- " + _explain(job, cl["term"], cl["quantity"], "axis") for cl in outside_axis]
        L += [""]
    # conclusions
    L += ["## 8. Conclusions (computed from the numbers above)", ""]
    for key, d in c["dominance"].items():
        kind, q = key.split(".")
        word = "gyro" if kind == "gyro" else "accelerometer"
        items = ", ".join(f"{f:.0f}× the {t.split('.')[1].replace('_', ' ')}" for t, f in d["ours"].items())
        pitems = ", ".join(f"{f:.0f}×" for f in d["paper"].values())
        L.append(f"- {word} {_QTY_WORD[q]} error: the systematic bias gives {items} term (paper: {pitems}).")
    min_dom = min(d["min_ours"] for d in c["dominance"].values())
    n_rv = sum(cl["within_factor"] for cl in c["cells"] if cl["quantity"] != "theta")
    n_rv_axis = sum(cl["within_factor_axis"] for cl in c["cells"] if cl["quantity"] != "theta")
    min_dom_lo = min(d["min_ours_lo"] for d in c["dominance"].values())
    dom = p.DOMINANCE
    L += [f"- Systematic bias terms dominate noise and random walk by at least {min_dom:.0f}× in σ_R and σ_V "
          f"(one-sided 95 % lower bound {min_dom_lo:.0f}× from {pr['runs']} runs, F distribution of a ratio "
          f"of two independent σ estimates; the paper's \"two orders of magnitude\" "
          f"read as ≥ {dom:.0f}×, i.e. 100 within the same factor-{p.FACTOR:g} band as the cells): "
          + ("the paper's conclusion — the systematic components must be removed by calibration and initial "
             "alignment — is reproduced." if c["bias_dominates_lo"] else
             (f"the point estimates agree with the paper's conclusion, but {pr['runs']} runs do not establish it "
              f"at the {dom:.0f}× level." if c["bias_dominates_50x"] else
              f"the paper's conclusion is NOT reproduced at the {dom:.0f}× level.")),
          f"- Accelerometer terms leave the attitude at round-off: max per-axis σ_θ = "
          f"{_g(c['accel_theta_max_deg'])}° ({'<' if c['accel_theta_max_deg'] < 1e-8 else '≥'} 10⁻⁸°).",
          f"- Position/velocity cells within ×{p.FACTOR:g} of the paper with their whole 95 % interval: "
          f"{c['rv_verdicts']['within']} of 12 ({c['rv_verdicts']['undecided']} undecided, "
          f"{c['rv_verdicts']['outside']} outside) in the statistic the paper's numbers imply "
          f"({_STAT_SHORT[job.inference['vector']]}); point estimates within ×{p.FACTOR:g}: {n_rv} of 12, "
          f"{n_rv_axis} of 12 read per axis.",
          ("- **Verdict: the paper's Tables 2–3 and its conclusion are reproduced** (every R/V cell within "
           f"×{p.FACTOR:g} and the bias dominance established at 95 %)." if c["reproduced"] else
           f"- **Verdict: not established by this run** — {pr['runs']} runs per experiment "
           f"{'leave cells undecided' if c['rv_verdicts']['undecided'] else 'do not support every claim'}; "
           f"with {pr['runs']} runs a σ is known only within ×[{_ci_width(pr['runs'])[0]:.2f}, "
           f"{_ci_width(pr['runs'])[1]:.2f}] (95 %, per axis, {pr['runs']} degrees of freedom)."),
          f"- Gyro attitude cells: ours/paper = "
          + ", ".join(f"{cl['ratio']:.2f}" for cl in c["cells"] if cl["term"].startswith("gyro") and cl["quantity"] == "theta")
          + f" ({_STAT_SHORT[job.inference['attitude']]}).",
          f"- Monte Carlo vs covariance: the covariance σ lies inside the Monte Carlo 95 % interval in "
          f"{sum(1 for a in c['mc_vs_cov'] if a[2])} of {len(c['mc_vs_cov'])} cells "
          f"(about 5 % are expected outside by chance).", ""]
    if job.injection:
        L += _injection_lines(job, figures)
    if getattr(job, "aided", None):
        L += _aided_lines(job)
    if getattr(job, "calibration", None):
        L += _calibration_lines(job)
    L += ["## 12. Files", "",
          "- `table2.csv`, `table3.csv` — the tables, every column (see docs/paper_reproduction.md);",
          "- `table2.md`, `table3.md` — the same, readable;",
          "- `paper_results.npz` — every statistic behind the tables and figures (SI units: m, m/s, rad);",
          "- `run.json` — parameters, timings, solution, conclusions;",
          "- `injection.csv`, `injection.md` — injection accuracy per term (covariance and Monte Carlo);"]
    for name in figures.values():
        L.append(f"- `{name}`")
    L += [""]
    return "\n".join(L)


def aided_rows(job: Any) -> list[dict[str, Any]]:
    """Per source of the GNSS-aided experiment (sins.seed_paper.aided_experiment): the 3-D σ of the
    position and velocity errors at cutoff and the injection σ of h_perigee and i, free-inertial
    (the Tables' covariance, the paper terms only) and with GNSS (its share of the true Σ), then the
    aided total."""
    a = job.aided
    cov, inj = a["cov"], a["injection"]
    rows = []
    for term in list(cov.terms) + ["total"]:
        P = cov.P_true[-1] if term == "total" else cov.contribution[term][-1]
        row = {"term": term,
               "aided_R_m": float(np.sqrt(np.trace(P[0:3, 0:3]))), "aided_V_mps": float(np.sqrt(np.trace(P[3:6, 3:6]))),
               "aided_h_perigee_m": inj[term].rms["h_perigee"], "aided_i_deg": math.degrees(inj[term].rms["i"])}
        if term in a["free_sigma3d"]:
            row["free_R_m"], row["free_V_mps"] = a["free_sigma3d"][term]
            row["free_h_perigee_m"] = job.injection[term]["cov"].rms["h_perigee"]
            row["free_i_deg"] = math.degrees(job.injection[term]["cov"].rms["i"])
        rows.append(row)
    return rows


def _aided_lines(job: Any) -> list[str]:
    a = job.aided
    g, f = a["gnss"], a["filter"]
    rows = aided_rows(job)
    L = ["## 10. With GNSS aiding (beyond the paper)", "",
         f"The same IMU (all six terms of Tables 2-3 together) with a GNSS-aided 15-state error-state filter "
         f"(docs/aided_navigation.md): position + velocity fixes at {g['rate_hz']:g} Hz from t = {g['first_fix_t']:g} s, "
         f"white σ {g['sigma_r_white_ned']:g} m and {g['sigma_v_white_ned']:g} m/s per N/E/D axis, the filter tuned "
         f"to the sensors (filter model = truth model), its initial σ {f['sigma_position_B']:g} m, "
         f"{f['sigma_velocity_B']:g} m/s, {f['sigma_attitude_B']:g} rad. Linear covariance (sins.aided_covariance): "
         f"each source's share of the true error at cutoff (t = {job.t[-1]:g} s) beside the free-inertial "
         "covariance of the same term (3-D σ of δR and δV; injection σ of the perigee height and the inclination "
         "when guidance steers the navigated state, §9).", "",
         "| source | σ_R free, m | σ_R aided, m | σ_V free, m/s | σ_V aided, m/s | σ_h_perigee free → aided, m "
         "| σ_i free → aided, ° |",
         "|---|---|---|---|---|---|---|"]
    for r in rows:
        free = "free_R_m" in r
        name = "**total (aided)**" if r["term"] == "total" else f"`{r['term']}`"
        L.append(f"| {name} | {_g(r['free_R_m']) if free else '–'} | {_g(r['aided_R_m'])} | "
                 f"{_g(r['free_V_mps']) if free else '–'} | {_g(r['aided_V_mps'])} | "
                 f"{(_g(r['free_h_perigee_m']) + ' → ') if free else ''}{_g(r['aided_h_perigee_m'])} | "
                 f"{(_g(r['free_i_deg']) + ' → ') if free else ''}{_g(r['aided_i_deg'])} |")
    terms = [r for r in rows if "free_R_m" in r]
    worst = max(terms, key=lambda r: r["aided_h_perigee_m"])
    ab = next(r for r in terms if r["term"] == "accel.bias")
    tot = rows[-1]
    L += ["", f"- With GNSS the accelerometer bias, which dominates the free-inertial injection error, gives "
          f"{_g(ab['free_h_perigee_m'])} m → {_g(ab['aided_h_perigee_m'])} m of perigee-height σ "
          f"(×{ab['free_h_perigee_m'] / ab['aided_h_perigee_m']:.2g} less); the largest sensor share with GNSS is "
          f"`{worst['term']}`'s, and the aided total is σ_h_perigee {_g(tot['aided_h_perigee_m'])} m, "
          f"σ_i {_g(tot['aided_i_deg'])}° (the GNSS noise's own share included).", ""]
    return L


def calibration_rows(job: Any) -> list[dict[str, Any]]:
    """The rows of report §11 (sins.seed_paper.calibration_experiment): per case (uncalibrated, then
    after each plan) and bias term of Tables 2–3, the per-axis σ_R [m], σ_V [m/s], σ_θ [deg] at
    cutoff and the 3σ h_perigee [m] and inclination [deg] of the term, from the covariance
    (sins.calibration_flight.through_the_flight); for the uncalibrated case also the paper job's own
    Monte Carlo of the term (its Tables' per-axis RMS and its injection RMS × 3). Then per case the
    3σ of every active term together (``term`` = "RSS")."""
    rows = []
    for c in job.calibration["cases"]:
        plan = c.plan
        base = {"case": c.name, "positions": len(plan) if plan is not None else 0,
                "plan_s": plan.duration if plan is not None else 0.0,
                "accel_bias_sigma": float(np.max(c.accel.bias_sigma)), "gyro_bias_sigma": float(np.max(c.gyro.bias_sigma))}
        for term, r in c.rows.items():
            row = dict(base, term=term, R_cov_m=r["R_cov_axis"], V_cov_mps=r["V_cov_axis"], theta_cov_deg=r["theta_cov_axis"],
                       hp3_cov_m=r["hp3_m"], i3_cov_deg=r["i3_deg"])
            if plan is None and term in job.experiments:
                t = next(x for rs in job.tables.values() for x in rs if x["term"] == term)
                mc = job.injection[term]["mc"]
                row.update(R_mc_m=t["R_axis_m"], V_mc_mps=t["V_axis_mps"], theta_mc_deg=t["theta_axis_deg"],
                           hp3_mc_m=3.0 * float(mc.rms["h_perigee"]), i3_mc_deg=3.0 * math.degrees(float(mc.rms["i"])))
            rows.append(row)
        rows.append(dict(base, term="RSS", n_terms=len(c.terms), hp3_cov_m=c.hp3, i3_cov_deg=math.degrees(c.i3)))
    return rows


def _calibration_lines(job: Any) -> list[str]:
    cal = job.calibration
    st, sp = cal["settings"], cal["shortest"]
    rows = calibration_rows(job)

    def mc(r: dict[str, Any], k: str, digits: int = 4) -> str:
        return f" / {_g(r[k], digits)}" if k in r else ""

    L = ["## 11. After calibration (beyond the paper)", "",
         f"The same IMU as it comes (Table 1) and after a {len(cal['cases'][1].plan)}-position and an "
         f"{len(cal['cases'][2].plan)}-position calibration of {st['dwell_s']:g} s per position at {st['site_latitude_deg']:g}° N "
         "(docs/calibration.md: the least-squares residual covariance, sins.calibration.calibrated; the "
         "accelerometer in bias, scale factor and misalignment, the gyro in its bias), flown through the same "
         f"scenario: the bias rows of Tables 2–3 at cutoff (t = {job.t[-1]:g} s, per-axis σ) and the 3σ injection "
         "accuracy (3 × RMS) of the term, then of every active term together (after calibration that includes the "
         "residual accelerometer scale factor and misalignment, which the Table 1 IMU has none of before). "
         "Linear covariance (sins.calibration_flight.through_the_flight); beside the uncalibrated rows, after "
         f"the slash, this job's own Monte Carlo ({job.params['runs']} runs, §5–§6 and §9). The Monte Carlo after "
         "calibration is `python -m sins calibrate`'s (its `flight.md`) and docs/calibration.md §6's.", "",
         "| case | term | σ_R, m | σ_V, m/s | σ_θ, ° | 3σ h_perigee, km | 3σ i, ° |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["term"] == "RSS":
            L.append(f"| {r['case']} | RSS, {r['n_terms']} terms | | | | **{_g(r['hp3_cov_m'] / 1e3)}** | "
                     f"**{_g(r['i3_cov_deg'], 3)}** |")
            continue
        theta = "0 (round-off)" if r["term"].startswith("accel") else f"{_g(r['theta_cov_deg'])}{mc(r, 'theta_mc_deg')}"
        hp_mc = f" / {_g(r['hp3_mc_m'] / 1e3)}" if "hp3_mc_m" in r else ""
        L.append(f"| {r['case']} | `{r['term']}` | {_g(r['R_cov_m'])}{mc(r, 'R_mc_m')} | "
                 f"{_g(r['V_cov_mps'])}{mc(r, 'V_mc_mps')} | {theta} | {_g(r['hp3_cov_m'] / 1e3)}{hp_mc} | "
                 f"{_g(r['i3_cov_deg'], 3)}{mc(r, 'i3_mc_deg', 3)} |")
    un, six = rows[0], next(r for r in rows if r["case"] != rows[0]["case"])
    req = f"3σ h_perigee ≤ {st['h_perigee_3sigma_m'] / 1e3:g} km and 3σ i ≤ {st['inclination_3sigma_deg']:g}°"
    ug = UNITS["accel_rate"]["ug"]
    L += ["", f"- The accelerometer bias σ goes from {_g(un['accel_bias_sigma'] / ug)} µg to "
          f"{_g(six['accel_bias_sigma'] / ug)} µg after the {six['case']} plan; the covariance rows scale by "
          "that ratio exactly (linear in the variance)."]
    if sp.plan is None:
        L.append(f"- Shortest plan meeting {req}: none — {sp.reason}.")
    else:
        L.append(f"- The shortest {len(sp.plan)}-position plan meeting {req} (sins.calibration_flight.shortest_plan, "
                 f"every active term on): **{sp.dwell:g} s per position, {sp.total:g} s in all**, 3σ h_perigee "
                 f"{_g(sp.hp3 / 1e3)} km, i {_g(math.degrees(sp.i3), 3)}° (margin ×{sp.margin:.4g}); one step "
                 f"({sp.dwell - sp.shorter[0]:g} s) shorter gives {_g(sp.shorter[1] / 1e3)} km. The plan-independent "
                 f"terms alone leave {_g(sp.floor[0] / 1e3)} km. A noise-model answer, not a laboratory procedure: the "
                 "turns, settling and the bias's turn-on repeatability are left out (docs/calibration.md §6); the "
                 "18-position search is the calibrate command's (`--require-perigee`).")
    L += [""]
    return L


def _injection_rows(job: Any) -> list[dict[str, Any]]:
    """Per term: the covariance RMS of each element's injection error and the Monte Carlo RMS of
    the same runs (reporting units: a, h [m], e [-], angles [deg])."""
    rows = []
    for term, d in job.injection.items():
        cov = _inj.injection_table({term: d["cov"]})[0]
        row: dict[str, Any] = {"term": term}
        for k, v in cov.items():
            if k != "term":
                row[f"cov_{k}"] = v
        for n in ("a", "e", "i", "raan", "u", "h_perigee", "h_apogee"):
            f = 180.0 / math.pi if _inj.ELEMENT_UNITS[n] == "rad" else 1.0
            row[f"mc_{n}"] = d["mc"].rms[n] * f
        rows.append(row)
    return rows


def _injection_lines(job: Any, figures: dict[str, str]) -> list[str]:
    rows = _injection_rows(job)
    runs = job.params["runs"]
    L = ["## 9. Injection accuracy at cutoff", "",
         "Guidance steers the navigated state onto the target orbit, so the true orbit misses it by the "
         "navigation error at cutoff mapped through the orbit's sensitivities (docs/injection_accuracy.md): "
         "RMS of the element errors (true minus target), covariance prediction and, in brackets, the "
         f"Monte Carlo RMS of the same {runs} runs per term.", "",
         "| term | σ_a, m | σ_e | σ_i, ° | σ_Ω, ° | σ_u, ° | σ_h_perigee, m | σ_h_apogee, m |",
         "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cells = []
        for n, ck in (("a", "cov_a_m"), ("e", "cov_e"), ("i", "cov_i_deg"), ("raan", "cov_raan_deg"),
                      ("u", "cov_u_deg"), ("h_perigee", "cov_h_perigee_m"), ("h_apogee", "cov_h_apogee_m")):
            cells.append(f"{_g(r[ck])} ({_g(r[f'mc_{n}'])})")
        L.append(f"| `{r['term']}` | " + " | ".join(cells) + " |")
    by = {r["term"]: r for r in rows}
    L.append("")
    for kind, word in (("gyro", "gyro"), ("accel", "accelerometer")):
        b = by.get(f"{kind}.bias")
        others = [by[t] for t in by if t.startswith(kind + ".") and not t.endswith(".bias")]
        if b and others:
            fh = b["cov_h_perigee_m"] / max(o["cov_h_perigee_m"] for o in others)
            fi = b["cov_i_deg"] / max(o["cov_i_deg"] for o in others)
            L.append(f"- The {word} bias gives {fh:.0f}× the perigee-height error and {fi:.0f}× the inclination "
                     f"error of the largest other {word} term (covariance).")
    if "injection" in figures:
        L += ["", f"![injection accuracy]({figures['injection']})"]
    L += [""]
    return L


# ---- files ------------------------------------------------------------------------------------------
def _npz_payload(job: Any) -> dict[str, np.ndarray]:
    d: dict[str, np.ndarray] = {"t": job.t, "k_table": np.array(job.k_table),
                                "params_json": np.array(dumps_json(job.params)),
                                "solution_json": np.array(dumps_json(job.solution))}
    for name, arr in job.trajectory.items():
        d[f"trajectory.{name}"] = np.asarray(arr)
    for term, e in job.experiments.items():
        for q in p.QUANTITIES:
            d[f"{term}.{q}.runs"] = e.runs[q]
            for s, arr in e.stats[q].items():
                d[f"{term}.{q}.{s}"] = arr
            if e.cov_axis is not None:
                d[f"{term}.{q}.cov_axis"] = e.cov_axis[q]
    for term, inj in getattr(job, "injection", {}).items():
        for n, arr in inj["mc"].errors.items():
            d[f"{term}.injection.{n}.runs"] = arr          # true minus target, every realization (SI)
            d[f"{term}.injection.{n}.cov_rms"] = np.array(inj["cov"].rms[n])
    for q, arr in job.ideal.items():
        d[f"ideal.{q}"] = arr
    d["eq12.t"] = job.eq12["t"]
    d["eq12.runs_phi_B"] = job.eq12["runs_phi_B"]
    d["eq12.expected"] = job.eq12["expected"]
    for s, arr in job.eq12["stats"].items():
        d[f"eq12.{s}"] = arr
    for tname, rows in job.tables.items():
        for col in table_columns():
            vals = [r[col] for r in rows]
            d[f"{tname}.{col}"] = np.array(vals) if not isinstance(vals[0], str) else np.array(vals, dtype=str)
    return d


def write_all(job: Any, out: str | os.PathLike, traj: Any, t_start: float | None = None,
              pool: Any = None, appendix: Callable[[], str] | None = None) -> list[str]:
    """Write tables, figures, report.md and paper_results.npz into ``out``; returns file names.

    ``t_start`` (time.perf_counter() at the job's start) sets job.timings["total"] just before
    report.md is written, so that the report states the job's wall time. ``pool``: a
    sins.figures.FigurePool already started (the job's figures are submitted to it; else a pool of
    its own). ``appendix``: called while the figures render; returns a Markdown section appended to
    report.md.
    """
    _figures.figure_workers()  # a bad SINS_FIGURE_WORKERS raises before anything is written
    _figures.decimation_enabled()  # (and a bad SINS_FIGURE_DECIMATION)
    out = make_output_dir(out, "out")  # checked before the computation (sins.paper.reproduce)
    rendering = _figures.start_figures(job, out, traj=traj, pool=pool)  # in workers while we write the rest
    extra = appendix() if appendix is not None else ""
    files = []
    for tname, rows in job.tables.items():
        _write_csv(out / f"{tname}.csv", rows)
        _write_text(out / f"{tname}.md", markdown_table(rows))
        files += [f"{tname}.csv", f"{tname}.md"]
    save_npz(out / "paper_results.npz", **_npz_payload(job))
    if job.injection:
        write_csv(out / "injection.csv", _injection_rows(job))
        _write_text(out / "injection.md", "\n".join(_injection_lines(job, {})))
    from scipy.special import fdtri  # noqa: F401  (report.md's F quantiles: 0.3 s to import, while the figures render)

    figures = rendering.wait()
    files += list(figures.values()) + ["paper_results.npz"]
    if job.injection:
        files += ["injection.csv", "injection.md"]
    if t_start is not None:
        job.timings["total"] = time.perf_counter() - t_start
    text = report_markdown(job, figures)
    _write_text(out / "report.md", text.rstrip("\n") + "\n\n" + extra if extra else text)
    files.append("report.md")
    job.files = files
    return files


def write_run_json(job: Any, out: str | os.PathLike) -> None:
    c = conclusions(job)
    payload = {"params": job.params, "timings_s": job.timings, "solution": job.solution,
               "files": job.files + ["run.json"],
               "eq12": {"ratio": job.eq12["ratio"], "in_ci": job.eq12["in_ci"]},
               "conclusions": {k: v for k, v in c.items() if k != "mc_vs_cov"},
               "mc_vs_cov": [{"term": a, "quantity": b, "cov_in_mc_ci": ok, "mc_over_cov": r}
                             for a, b, ok, r in c["mc_vs_cov"]]}
    _write_text(Path(out, "run.json"), dumps_json(payload))
    if "run.json" not in job.files:
        job.files.append("run.json")


def _write_text(path: Path, text: str) -> None:
    write_text(path, text)



def write_alignment(out: str | os.PathLike, rows: list[dict], cmp: dict, alignment: dict, runs: int,
                    figures: Any = None) -> str:
    """The paper job's initial-condition and pad-alignment section (beside, never inside, Tables
    2–3): ``rows`` of :func:`sins.alignment.table_rows` and ``cmp`` of :func:`sins.alignment.comparison`
    written as ``alignment.csv``, ``alignment.md`` and ``fig_alignment.png`` into ``out``; returns
    the Markdown section. ``figures``: a sins.figures.FigurePool to render the figure in (written
    by its ``wait``), else it is drawn here."""
    out = Path(out)
    write_csv(out / "alignment.csv", rows)
    if figures is None:
        plot_comparison(cmp, out / "fig_alignment.png")
    else:
        figures.submit("alignment", "fig_alignment.png", cmp)
    al = alignment
    text = ("## Initial conditions and pad alignment (beyond the paper)\n\n"
            f"σ at t = {rows[0]['t']:g} s, pooled per axis, Table 1 sensors; init.* σ per base axis: attitude "
            f"{DEFAULT_INIT['attitude_arcsec']:g}″, velocity {DEFAULT_INIT['velocity_m_s']:g} m/s, position "
            f"{DEFAULT_INIT['position_m']:g} m; alignment window T_align = {al['time']:g} s, optical azimuth "
            f"σ_az = {DEFAULT_AZIMUTH_SIGMA_ARCSEC:g}″ (docs/alignment.md). Linear covariance (checked against the "
            "Monte Carlo by tests/python/test_alignment.py). The figure: gyro.bias + accel.bias with the optical "
            "alignment vs a perfect initial attitude, covariance lines"
            + (f" and Monte Carlo markers ({runs} runs, per-axis RMS)" if runs >= 2 else "")
            + "; bottom row, the ratio aligned / perfect per base axis: ≈ 0.5 on the horizontal axes early in "
              "flight, the level error cancelling the accelerometer bias at the pad's specific force.\n\n"
            + alignment_markdown(rows) + "\n![alignment](fig_alignment.png)\n")
    write_text(out / "alignment.md", "# Initial conditions and pad alignment\n\n" + text)
    return text

# ---- console -----------------------------------------------------------------------------------------
def console_summary(job: Any) -> str:
    """Tables 2–3 beside the paper's values, the checks and the wall time (plain text)."""
    c = conclusions(job)
    pr = job.params
    inf = job.inference
    lines = []
    hdr = (f"{'term':<18} {'quantity':<17} {'per-axis RMS':>12} {'95% CI':>22} {'3-D RMS':>11} "
           f"{'covariance':>11} {'paper':>10} {'ours/paper':>17}")
    for tname, title in (("table2", "Table 2 - gyro terms"), ("table3", "Table 3 - accelerometer terms")):
        lines += ["", f"{title} at t = {pr['t_table']:g} s ({pr['runs']} runs, seed {pr['seed']}, "
                      f"step {pr['dt']:g} s; covariance = linear covariance, per axis)", hdr, "-" * len(hdr)]
        for r in job.tables[tname]:
            for q, (_a, unit, _s, _sym) in p.QUANTITIES.items():
                u = p.UNIT_SUFFIX[q]
                name = {"R": "sigma_R", "V": "sigma_V", "theta": "sigma_theta"}[q] + f" [{unit}]"
                if r[f"{q}_deterministic"]:
                    ci = "(same every run)"
                else:
                    ci = f"[{_g(r[f'{q}_axis_lo_{u}'], 4)}, {_g(r[f'{q}_axis_hi_{u}'], 4)}]"
                ratio = _ratio_text(r, q)
                lines.append(f"{(r['term'] if q == 'R' else ''):<18} {name:<17} {_g(r[f'{q}_axis_{u}'], 5):>12} "
                             f"{ci:>22} {_g(r[f'{q}_3d_{u}'], 5):>11} {_g(r[f'{q}_cov_axis_{u}'], 5):>11} "
                             f"{_g(r[f'{q}_paper_{u}'], 6):>10} {ratio:>17}")
    n_rv = sum(cl["within_factor"] for cl in c["cells"] if cl["quantity"] != "theta")
    n_rv_axis = sum(cl["within_factor_axis"] for cl in c["cells"] if cl["quantity"] != "theta")
    out_dir = pr.get("out", "")
    lines += ["",
              f"paper's sigma read as: R, V -> {_STAT_SHORT[inf['vector']]}, theta -> {_STAT_SHORT[inf['attitude']]} "
              "(from its own numbers and closed forms; report.md section 3)",
              f"R and V cells within x{p.FACTOR:g} of the paper, whole 95% interval: {c['rv_verdicts']['within']}/12 "
              f"({c['rv_verdicts']['undecided']} undecided, {c['rv_verdicts']['outside']} outside; "
              f"point estimates {n_rv}/12 {_STAT_SHORT[inf['vector']]}, {n_rv_axis}/12 per axis)",
              "verdict: " + ("reproduced" if c["reproduced"] else f"not established by {pr['runs']} runs (report.md §8)"),
              "bias dominance (min over noise / random walk): " + ", ".join(
                  f"{k} {d['min_ours']:.0f}x" for k, d in c["dominance"].items()),
              f"eq. (12) check: sigma_theta(500 s) / (sigma_WN*sqrt(T0*t)) = {job.eq12['ratio']:.3f} "
              f"({'inside' if job.eq12['in_ci'] else 'OUTSIDE'} the 95% interval)",
              f"ideal mode: max |dR| = {_g(c['ideal_max']['R'])} m, max |dV| = {_g(c['ideal_max']['V'])} m/s, "
              f"max |phi| = {_g(c['ideal_max']['theta'] * 180 / math.pi)} deg",
              f"wrote {len(job.files)} files into {out_dir}: " + ", ".join(job.files),
              f"wall time {job.timings.get('total', math.nan):.1f} s"]
    return "\n".join(lines)
