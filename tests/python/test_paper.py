"""Tests of the paper job (python -m sins paper) and of its statistics (sins.stats).

Each statistical check states its sampling distribution and the probability of a false alarm;
seeds are fixed, so the tests are deterministic.
"""
from __future__ import annotations

import csv
import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import paper, seed_paper, stats
from sins import reports as report

# --------------------------------------------------------------------------------------------------
# sins.stats: RMS intervals and pooled statistics
# --------------------------------------------------------------------------------------------------

# The chi-square functions themselves (C++, bound) are tested against mpmath in
# tests/python/test_distributions.py.


def test_rms_interval_coverage():
    # 4000 independent experiments, each an RMS of n = 30 N(0, σ²) samples (dof = 30): the number
    # of intervals that contain σ is Binomial(4000, 0.95), mean 3800, sd √(4000·0.95·0.05) = 13.8.
    # Accept 3800 ± 4·13.8 (false alarm 6e-5 for a correct interval; a wrong dof, e.g. 90 instead
    # of 30, covers ~0.69 and fails by 80 sd).
    rng = np.random.default_rng(2024)
    sigma = 3.0
    x = rng.normal(0.0, sigma, size=(4000, 30))
    rel_lo, rel_hi = stats.rms_interval(1.0, 30)
    rms = np.sqrt(np.mean(x * x, axis=1))
    covered = int(np.sum((rms * rel_lo <= sigma) & (sigma <= rms * rel_hi)))
    assert abs(covered - 3800) <= 4 * math.sqrt(4000 * 0.95 * 0.05)


def test_effective_dof_limits():
    n = 30
    assert stats.effective_dof(np.eye(3), n) == pytest.approx(3 * n, rel=1e-15)   # iid axes: 3n
    assert stats.effective_dof(np.diag([1.0, 0, 0]), n) == pytest.approx(n, rel=1e-15)  # one axis: n
    # Two equal axes: (2λ)²/(2λ²) = 2 → 2n.
    assert stats.effective_dof(np.diag([4.0, 4.0, 0]), n) == pytest.approx(2 * n, rel=1e-15)
    # Rotation invariance (a trace formula): any rotation of diag(1, 4, 9).
    c, s = math.cos(0.7), math.sin(0.7)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    d = np.diag([1.0, 4.0, 9.0])
    assert stats.effective_dof(rot @ d @ rot.T, n) == pytest.approx(n * 14.0 ** 2 / 98.0, rel=1e-13)
    assert stats.effective_dof(np.zeros((3, 3)), n) == 3 * n


def test_pooled_interval_coverage_with_unequal_axes():
    # Axes with σ = (1, 0.3, 0.1): the pooled per-axis RMS of n = 30 runs has an effective dof
    # ≈ 33, far from 3n = 90. Over 2000 experiments the Satterthwaite interval's coverage must be
    # 0.95 within 4 binomial sd (±0.0195); the naive 3n interval would cover ~0.70.
    rng = np.random.default_rng(7)
    sig = np.array([1.0, 0.3, 0.1])
    x = rng.normal(size=(30, 2000, 3)) * sig           # (runs, "times" = experiments, 3)
    st = stats.vector_error_statistics(x)
    true_axis = math.sqrt(np.mean(sig ** 2))
    cover = np.mean((st["rms_axis_lo"] <= true_axis) & (true_axis <= st["rms_axis_hi"]))
    assert abs(cover - 0.95) <= 4 * math.sqrt(0.95 * 0.05 / 2000)


def test_vector_statistics_definitions():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(12, 5, 3)) * [1.0, 2.0, 3.0] + [0.5, 0.0, -0.2]
    st = stats.vector_error_statistics(x)
    # Definitions (module docstring), written independently here; agreement to round-off.
    np.testing.assert_allclose(st["rms_axis"], np.sqrt(np.mean(x ** 2, axis=(0, 2))), rtol=1e-13)
    np.testing.assert_allclose(st["rms3d"], np.sqrt(np.mean(np.sum(x ** 2, axis=2), axis=0)), rtol=1e-13)
    np.testing.assert_allclose(st["std"], np.sqrt(np.mean(np.var(x, axis=0, ddof=1), axis=1)), rtol=1e-13)
    # The interval of each time against SciPy's chi-square quantiles (an independent
    # implementation; the C++ one is within 3e-14 of mpmath): σ̂·√(dof/χ²_{0.975}), σ̂·√(dof/χ²_{0.025}).
    chi2 = pytest.importorskip("scipy.stats").chi2
    d = st["dof_rms"]
    np.testing.assert_allclose(st["rms_axis_lo"], st["rms_axis"] * np.sqrt(d / chi2.ppf(0.975, d)), rtol=1e-12)
    np.testing.assert_allclose(st["rms_axis_hi"], st["rms_axis"] * np.sqrt(d / chi2.ppf(0.025, d)), rtol=1e-12)


def test_stats_bad_input_names_argument():
    with pytest.raises(ValueError, match="dof"):
        stats.rms_interval(1.0, 0)
    with pytest.raises(ValueError, match="dof"):
        stats.rms_interval(np.ones(3), [3.0, np.nan, 4.0])
    with pytest.raises(ValueError, match="level"):
        stats.rms_interval(1.0, 3, level=1.5)
    with pytest.raises(ValueError, match="sigma"):
        stats.rms_interval(-1.0, 3)
    with pytest.raises(TypeError, match="sigma"):
        stats.rms_interval("one", 3)
    with pytest.raises(ValueError, match="runs_x"):
        stats.vector_error_statistics(np.zeros((3, 4)))


# --------------------------------------------------------------------------------------------------
# the paper's values, in one table
# --------------------------------------------------------------------------------------------------
def test_paper_values_are_spec_tables():
    # docs/conventions.md §4 Tables 2-3, re-typed here independently.
    assert paper.PAPER_SIGMAS["gyro.bias"] == (1338.13, 7.99, 0.064)
    assert paper.PAPER_SIGMAS["gyro.white_noise"] == (15.69, 0.086, 0.00063)
    assert paper.PAPER_SIGMAS["gyro.random_walk"] == (12.57, 0.085, 0.00083)
    assert paper.PAPER_SIGMAS["accel.bias"] == (10510.8, 38.27, 3.65e-11)
    assert paper.PAPER_SIGMAS["accel.white_noise"] == (19.09, 0.069, 3.79e-11)
    assert paper.PAPER_SIGMAS["accel.random_walk"] == (14.76, 0.078, 3.59e-11)
    assert paper.TERMS == tuple(paper.PAPER_SIGMAS)


def test_inference_of_the_papers_statistic():
    # From the paper's numbers and closed forms alone (no simulation): R, V read as 3-D RMS,
    # θ per axis (report.md §3). Deterministic; fails if a bound or the decision rule changes.
    inf = paper.infer_paper_statistics()
    assert inf["vector"] == "3d" and inf["vector_fitting"] == ["3d"]
    assert inf["attitude"] == "axis" and inf["attitude_fitting"] == ["axis"]
    lo, hi = inf["sampling_range"]
    # range of a 30-dof RMS estimate / σ: sqrt(χ²_{0.025,0.975}(30)/30) from the tables above
    assert lo == pytest.approx(math.sqrt(16.7908 / 30), rel=2e-6)
    assert hi == pytest.approx(math.sqrt(46.9792 / 30), rel=2e-6)


def test_inference_bounds_reduce_to_free_space_closed_forms():
    # With gravity → 0 (μ tiny) the bounds become the free-space closed forms: σ_S·T²/2, σ_S·T,
    # N·T^{3/2}/√3, N·√T (N = σ_WN·√T0); the forms are cancellation-free, so to round-off.
    inf = paper.infer_paper_statistics(mu=1.0)
    t = 500.0
    s_a, n_a = 0.06, 0.0283 * math.sqrt(0.005)
    n_g = 8.2e-6 * math.sqrt(0.005)
    want = {"accel.bias σ_R": s_a * t * t / 2, "accel.bias σ_V": s_a * t,
            "accel.white_noise σ_R": n_a * t ** 1.5 / math.sqrt(3), "accel.white_noise σ_V": n_a * math.sqrt(t),
            "gyro.white_noise σ_θ [deg]": math.degrees(n_g * math.sqrt(t))}
    for e in inf["evidence"]:
        factor = 1.0 if e["candidate"] == "axis" else math.sqrt(3)
        assert e["prediction"] == pytest.approx(factor * want[e["cell"]], rel=1e-12), e["cell"]


def test_reproduce_rejects_bad_arguments(tmp_path):
    for kw, name in (({"runs": 1}, "runs"), ({"seed": -1}, "seed"), ({"threads": -2}, "threads"),
                     ({"dt": 0.0}, "dt"), ({"output_every": float("nan")}, "output_every"),
                     ({"level": 1.0}, "level")):
        with pytest.raises(ValueError, match=name):
            paper.reproduce(tmp_path, **kw)
    assert not any(tmp_path.iterdir())  # nothing written


def test_reproduce_rejects_unusable_out(tmp_path, monkeypatch):
    # "Rejected before any computation", checked without a clock: the computation's entry point
    # (sins.study.plan, which solves the trajectory) is replaced by a gate that records its calls
    # and raises. The gate is first shown to be on the job's path (a usable folder reaches it), so
    # a job that computed through another entry point would fail here instead of passing unseen.
    class Gate(Exception):
        pass

    calls = []

    def gate(*args, **kwargs):
        calls.append(args)
        raise Gate

    monkeypatch.setattr(sins.study, "plan", gate)
    with pytest.raises(Gate):
        paper.reproduce(tmp_path / "usable", runs=2, progress=False)
    assert len(calls) == 1
    calls.clear()
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    with pytest.raises(ValueError, match="out"):
        paper.reproduce(blocker / "sub", runs=2, progress=False)
    assert calls == []   # rejected before any computation


def test_cli_bad_argument_exit_code(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.run([sys.executable, "-m", "sins", "paper", "--out", str(out), "--runs", "0",
                           "--no-progress"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "runs" in proc.stderr
    assert not out.exists()


# --------------------------------------------------------------------------------------------------
# end to end: few runs, coarse step
# --------------------------------------------------------------------------------------------------
E2E_RUNS = 4
E2E_DT = 0.02


@pytest.fixture(scope="module")
def quick_job(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_quick")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "sins", "paper", "--out", str(out), "--runs", str(E2E_RUNS),
                           "--dt", str(E2E_DT), "--seed", "5", "--threads", "2"],
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr[-4000:]
    return out, proc, wall


EXPECTED_FILES = ["table2.csv", "table3.csv", "table2.md", "table3.md", "report.md", "paper_results.npz",
                  "run.json", "fig4_ideal_mode.png", "fig5_eq12.png", "fig6_gyro_terms.png",
                  "fig7_accel_terms.png", "fig_trajectory.png"]


def test_e2e_every_file_exists(quick_job):
    out, _proc, _wall = quick_job
    for name in EXPECTED_FILES:
        assert (out / name).is_file(), name
        assert (out / name).stat().st_size > 0, name


def _read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="", encoding="utf-8") as f:
        r = csv.DictReader(f)
        return list(r.fieldnames or []), list(r)


# The only cells allowed to be non-finite: MC/covariance of an accelerometer term's attitude,
# where the covariance is exactly 0 (the attitude solution does not use the accelerometers).
_MAY_BE_NAN = {"theta_mc_over_cov"}
_TEXT_COLUMNS = {f"{q}_{c}" for q in paper.QUANTITIES for c in ("compared", "deterministic")}


@pytest.mark.parametrize("table,terms", [("table2", paper.GYRO_TERMS), ("table3", paper.ACCEL_TERMS)])
def test_e2e_csv_tables(quick_job, table, terms):
    out, _proc, _wall = quick_job
    cols, rows = _read_csv(out / f"{table}.csv")
    assert cols == report.table_columns()
    npz = np.load(out / "paper_results.npz")
    k = int(np.argmin(np.abs(npz["t"] - 500.0)))
    assert [r["term"] for r in rows] == list(terms)
    for r in rows:
        assert int(r["runs"]) == E2E_RUNS
        assert float(r["t_s"]) == pytest.approx(500.0, abs=1e-6)
        for c in cols[4:]:
            if c in _TEXT_COLUMNS:
                continue
            v = float(r[c])
            if not (c in _MAY_BE_NAN and r["term"].startswith("accel")):
                assert math.isfinite(v), (r["term"], c, r[c])
        for qi, (q, u) in enumerate(paper.UNIT_SUFFIX.items()):
            # The statistics from their definitions on the raw curves the engine wrote to the npz
            # (not report.py's formulas): per-axis pooled RMS √(mean over runs and axes of x²),
            # 3-D RMS √(mean over runs of |x|²), and the ratios to the paper's cell.
            x = npz[f"{r['term']}.{q}.runs"][:, k, :] * paper.QUANTITIES[q][2]
            axis, rms3d = math.sqrt(np.mean(x**2)), math.sqrt(np.mean(np.sum(x**2, axis=1)))
            paper_cell = paper.PAPER_SIGMAS[r["term"]][qi]   # = the paper's Tables 2-3 (python/sins/data/seed_paper.json)
            assert float(r[f"{q}_axis_{u}"]) == pytest.approx(axis, rel=1e-9)
            assert float(r[f"{q}_3d_{u}"]) == pytest.approx(rms3d, rel=1e-9)
            assert float(r[f"{q}_ratio_axis"]) == pytest.approx(axis / paper_cell, rel=1e-9)
            assert float(r[f"{q}_ratio_3d"]) == pytest.approx(rms3d / paper_cell, rel=1e-9)
            # The compared statistic is the one the paper's numbers imply (3-D for R and V, per
            # axis for θ: test_inference_of_the_papers_statistic).
            want = "axis" if q == "theta" else "3d"
            assert r[f"{q}_compared"] == want
            assert float(r[f"{q}_ratio"]) == pytest.approx((axis if want == "axis" else rms3d) / paper_cell, rel=1e-9)
            # only the accelerometer rows' attitude (round-off, same in every run) is deterministic
            assert r[f"{q}_deterministic"] == str(q == "theta" and r["term"].startswith("accel"))
        # R and V are errors driven by a switched-on term: strictly positive
        for q in ("R", "V"):
            assert float(r[f"{q}_axis_{paper.UNIT_SUFFIX[q]}"]) > 0


@pytest.mark.parametrize("table", ["table2", "table3"])
def test_e2e_markdown_tables(quick_job, table):
    out, _proc, _wall = quick_job
    lines = [ln for ln in (out / f"{table}.md").read_text(encoding="utf-8").splitlines() if ln.startswith("|")]
    assert len(lines) == 2 + 3 * 3            # header, rule, 3 terms × 3 quantities
    assert all(ln.count("|") == 9 for ln in lines)


def test_e2e_report_md(quick_job):
    out, _proc, _wall = quick_job
    text = (out / "report.md").read_text(encoding="utf-8")
    for name in EXPECTED_FILES:
        if name.endswith(".png"):
            assert f"]({name})" in text, name
    for heading in ("## 1. Scenario", "## 5. Table 2", "## 6. Table 3", "## 7. Comparison", "## 8. Conclusions"):
        assert heading in text
    assert f"--runs {E2E_RUNS}" in text and "--seed 5" in text
    assert "nan" not in text.lower().replace("nano", "")


def test_e2e_npz_and_json(quick_job):
    out, _proc, _wall = quick_job
    d = np.load(out / "paper_results.npz")
    t = d["t"]
    assert t.ndim == 1 and t[0] == pytest.approx(0.0) and t[-1] == pytest.approx(500.0)
    n_out = t.size
    for term in paper.TERMS:
        for q in paper.QUANTITIES:
            assert d[f"{term}.{q}.runs"].shape == (E2E_RUNS, n_out, 3)
            assert d[f"{term}.{q}.rms_axis"].shape == (n_out,)
            assert d[f"{term}.{q}.cov_axis"].shape == (n_out,)
            assert np.all(np.isfinite(d[f"{term}.{q}.runs"]))
    for q in paper.QUANTITIES:
        assert d[f"ideal.{q}"].shape == (n_out, 3)
    assert d["eq12.runs_phi_B"].shape[0] == E2E_RUNS
    meta = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert meta["params"]["runs"] == E2E_RUNS and meta["params"]["seed"] == 5
    assert meta["params"]["dt"] == pytest.approx(E2E_DT)
    assert set(EXPECTED_FILES) <= set(meta["files"])
    # the table columns in the npz equal the CSV
    _cols, rows = _read_csv(out / "table2.csv")
    np.testing.assert_allclose(d["table2.R_axis_m"], [float(r["R_axis_m"]) for r in rows], rtol=1e-9)


@pytest.mark.parametrize("name", [n for n in EXPECTED_FILES if n.endswith(".png")])
def test_e2e_figures_not_blank(quick_job, name):
    from matplotlib import image

    out, _proc, _wall = quick_job
    img = image.imread(out / name)
    assert img.ndim == 3 and img.shape[0] >= 300 and img.shape[1] >= 600
    gray = img[..., :3].mean(axis=2)
    # A blank (all-white) or flat image has zero variance; a labelled multi-panel plot has a few
    # per cent of dark pixels (text, axes, lines) and a clearly non-zero pixel std.
    assert gray.std() > 0.05
    assert np.mean(gray < 0.5) > 0.01


def _masked_report(path, out) -> str:
    # report.md states the output folder (in the command line) and the wall time: mask both.
    text = path.read_text(encoding="utf-8").replace(str(out), "OUT")
    return re.sub(r"Wall time [0-9.]+ s", "Wall time ? s", text)


def test_e2e_outputs_same_as_the_serial_undecimated_path(quick_job, tmp_path):
    # The reference: figures rendered one after the other in this process after the computation
    # (SINS_FIGURE_WORKERS=1) with every sample drawn (SINS_FIGURE_DECIMATION=0). The job (workers
    # started before the computation, figures handed over as their data exist, long curves min/max
    # decimated) must write the same set of files, byte-identical CSV and Markdown tables, the same
    # report (up to the folder and the wall time), and byte-identical PNGs for every figure whose
    # curves are short enough not to be decimated (all but the trajectory overview at this step:
    # 500 s / 0.02 s > plots.MAX_CURVE_POINTS samples; its extremes: tests/python/test_plots.py).
    # A figure drawn from another figure's data, or from data not complete yet, would differ here.
    from sins import plotting as plots

    out, _proc, _wall = quick_job
    one = tmp_path / "one"
    env = {**os.environ, "SINS_FIGURE_WORKERS": "1", "SINS_FIGURE_DECIMATION": "0"}
    proc = subprocess.run([sys.executable, "-m", "sins", "paper", "--out", str(one), "--runs", str(E2E_RUNS),
                           "--dt", str(E2E_DT), "--seed", "5", "--threads", "2"],
                          capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    names = sorted(f.name for f in out.iterdir())
    assert sorted(f.name for f in one.iterdir()) == names
    assert 500.0 / E2E_DT + 1 > plots.MAX_CURVE_POINTS  # the overview is decimated in the job
    for name in names:
        if name.endswith((".csv", ".md")) and name != "report.md" or name.endswith(".png") and name != "fig_trajectory.png":
            assert (one / name).read_bytes() == (out / name).read_bytes(), name
    assert _masked_report(one / "report.md", one) == _masked_report(out / "report.md", out)
    bad = subprocess.run([sys.executable, "-m", "sins", "paper", "--out", str(tmp_path / "bad"), "--runs", "2",
                          "--dt", "0.05"], capture_output=True, text=True,
                         env={**os.environ, "SINS_FIGURE_WORKERS": "two"})
    assert bad.returncode == 2 and "SINS_FIGURE_WORKERS" in bad.stderr, bad.stderr
    assert not (tmp_path / "bad").exists()  # nothing written
    bad = subprocess.run([sys.executable, "-m", "sins", "paper", "--out", str(tmp_path / "bad"), "--runs", "2",
                          "--dt", "0.05"], capture_output=True, text=True,
                         env={**os.environ, "SINS_FIGURE_DECIMATION": "yes"})
    assert bad.returncode == 2 and "SINS_FIGURE_DECIMATION" in bad.stderr, bad.stderr
    assert not (tmp_path / "bad").exists()


def test_e2e_console_summary(quick_job):
    _out, proc, _wall = quick_job
    text = proc.stdout
    assert "Table 2" in text and "Table 3" in text
    for term in paper.TERMS:
        assert term in text
    # the paper's values are printed beside ours
    for vals in paper.PAPER_SIGMAS.values():
        assert f"{vals[0]:.6g}" in text
    assert "wall time" in text


# --------------------------------------------------------------------------------------------------
# the acceptance criteria, at the paper's settings (30 runs, T0 = 0.005 s)
# --------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper_job(tmp_path_factory):
    """The default job (seed 1, 30 runs, T0 = 0.005 s), run once for every test below: the job
    whose numbers README.md ("The paper job") and docs/paper_reproduction.md quote."""
    out = tmp_path_factory.mktemp("paper_default")
    job = paper.reproduce(out, runs=30, seed=1, threads=2, dt=0.005, progress=False)
    return job, out


def _chi2_factors(dof: float) -> tuple[float, float]:
    # The 95 % interval of an RMS estimate with `dof` degrees of freedom, over the estimate:
    # σ̂·√(dof/χ²_{0.975}) … σ̂·√(dof/χ²_{0.025}), from SciPy (independent of sins.stats).
    chi2 = pytest.importorskip("scipy.stats").chi2
    return math.sqrt(dof / chi2.ppf(0.975, dof)), math.sqrt(dof / chi2.ppf(0.025, dof))


def test_default_verdict_is_reproduced_as_the_readme_says(paper_job):
    # README ("The paper job") and docs/paper_reproduction.md ("Results") on this job: "All 12 R/V
    # cells are within ×2 of the paper, each with its whole 95 % interval (10 of 12 read per axis:
    # the gyro bias and random-walk σ_R are ×0.48 and ×0.50)"; "biases dominate … by ≥ 65× (gyro)
    # and ≥ 414× (accelerometer) in σ_R and σ_V (one-sided 95 % lower bound 53×)"; the report's
    # verdict "reproduced". Each is recomputed here from the tables' estimates and dof with SciPy's
    # χ² and F quantiles (not report.py's code), then the report's own words are checked.
    f_dist = pytest.importorskip("scipy.stats").f
    job, out = paper_job
    assert job.inference["vector"] == "3d"  # the compared statistic for R and V (test_inference_…)
    rows = {r["term"]: r for t in ("table2", "table3") for r in job.tables[t]}
    within = point_axis = 0
    for term, r in rows.items():
        assert r["runs"] == 30
        for q, u in (("R", "m"), ("V", "mps")):
            assert r[f"{q}_compared"] == "3d"
            lo_f, hi_f = _chi2_factors(r[f"{q}_dof"])
            value, ref = r[f"{q}_3d_{u}"], r[f"{q}_paper_{u}"]
            assert ref == paper.PAPER_SIGMAS[term][0 if q == "R" else 1]
            # the whole 95 % interval inside [paper/2, 2·paper]: the claim itself, cell by cell
            assert 0.5 <= value * lo_f / ref and value * hi_f / ref <= 2.0, (term, q, value * lo_f / ref,
                                                                               value * hi_f / ref)
            within += 1
            point_axis += 0.5 <= r[f"{q}_axis_{u}"] / ref <= 2.0
    assert within == 12
    # "10 of 12 read per axis: the gyro bias and random-walk σ_R are ×0.48 and ×0.50" (2 digits:
    # ±0.005); per axis = 3-D / √3 for the pooled statistic.
    assert point_axis == 10
    assert rows["gyro.bias"]["R_axis_m"] / rows["gyro.bias"]["R_paper_m"] == pytest.approx(0.48, abs=0.005)
    assert rows["gyro.random_walk"]["R_axis_m"] / rows["gyro.random_walk"]["R_paper_m"] == pytest.approx(0.50, abs=0.005)
    # Dominance σ_bias/σ_term (per axis) over noise and random walk, R and V, and its one-sided 95 %
    # lower bound (σ̂_b/σ̂_t)/√F_{0.95}(k_b, k_t) (independent estimates: docs/paper_reproduction.md,
    # "Verdicts").
    dom, dom_lo = {"gyro": [], "accel": []}, []
    for kind in ("gyro", "accel"):
        b = rows[f"{kind}.bias"]
        for other in ("white_noise", "random_walk"):
            o = rows[f"{kind}.{other}"]
            for q, u in (("R", "m"), ("V", "mps")):
                ratio = b[f"{q}_axis_{u}"] / o[f"{q}_axis_{u}"]
                dom[kind].append(ratio)
                dom_lo.append(ratio / math.sqrt(f_dist.ppf(0.95, b[f"{q}_dof"], o[f"{q}_dof"])))
    assert min(dom["gyro"]) >= 65.0, dom["gyro"]       # measured 65.4 (gyro white noise, σ_R)
    assert min(dom["accel"]) >= 414.0, dom["accel"]    # measured 414.9 (accel random walk, σ_V)
    assert round(min(dom_lo)) == 53, dom_lo             # "lower bound 53×" (measured 52.8)
    assert min(dom_lo) >= paper.DOMINANCE               # ≥ 50×: the dominance is established
    # The report says so, in the words the README quotes.
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "with their whole 95 % interval: 12 of 12 (0 undecided, 0 outside)" in md
    assert "**Verdict: the paper's Tables 2–3 and its conclusion are reproduced**" in md
    assert f"lower bound {min(dom_lo):.0f}×" in md
    meta = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert meta["conclusions"]["reproduced"] is True
    assert meta["conclusions"]["rv_verdicts"] == {"within": 12, "undecided": 0, "outside": 0}


def test_default_gyro_attitude_cells_within_factor_two(paper_job):
    # The gyro θ cells are sensor-and-time closed forms (φ̇ = −C·δω), per axis as the paper's
    # eq. (12): they must agree with the paper within the same factor.
    job, _out = paper_job
    assert job.inference["attitude"] == "axis"
    for r in job.tables["table2"]:
        assert 0.5 <= r["theta_ratio"] <= 2.0, (r["term"], r["theta_axis_deg"], r["theta_paper_deg"])


def test_default_upper_bounds_hold_for_our_trajectory(paper_job):
    # infer_paper_statistics bounds the per-axis σ of the accelerometer bias / white-noise rows for
    # ANY trajectory above the Earth's surface. Our covariance (no sampling noise) must respect them,
    # and so must our Monte Carlo up to its 95 % sampling range — otherwise the derivation is wrong.
    job, _out = paper_job
    rows = {r["term"]: r for r in job.tables["table3"]}
    for e in job.inference["evidence"]:
        if e["kind"] != "upper bound" or e["candidate"] != "axis":
            continue
        term, sym = e["cell"].split()
        q = {"σ_R": "R", "σ_V": "V"}[sym]
        u = paper.UNIT_SUFFIX[q]
        assert rows[term][f"{q}_cov_axis_{u}"] <= e["prediction"], e["cell"]
        assert rows[term][f"{q}_axis_lo_{u}"] <= e["prediction"], e["cell"]


def test_default_accel_attitude_is_round_off(paper_job):
    # The SINS attitude (eq. 11, first line) uses only the gyros: accelerometer terms leave φ at
    # the ideal mode's round-off, < 1e-8 deg (docs/conventions.md §4).
    job, _out = paper_job
    for r in job.tables["table3"]:
        assert r["theta_axis_deg"] < 1e-8, r["term"]
        assert r["theta_3d_deg"] < 1e-8, r["term"]


def test_default_eq12_check(paper_job):
    # Eq. (12): σ_θ(t) = σ_WN·√(T0·t) for white gyro noise. The 30-run pooled per-axis RMS at 500 s
    # has dof ≈ 90 (isotropic noise: three independent equal axes), so the formula must lie in its
    # 95 % chi-square interval (false alarm 5 %, fixed seed: deterministic); and over the whole
    # flight the RMS stays within ±35 % of the formula (≈ 4.5 sd of a dof-90 RMS at each of 500
    # correlated times).
    job, _out = paper_job
    e = job.eq12
    assert e["in_ci"], e["ratio"]
    st = e["stats"]
    k = slice(10, None)
    rel = st["rms_axis"][k] / e["expected"][k]
    assert np.all(np.abs(rel - 1.0) < 0.35)


def test_default_ideal_mode_round_off(paper_job):
    # Ideal mode (Fig. 4): the error-free IMU fed to the SINS gives back the truth. README: "ideal
    # mode: |δR| ≤ 1.23 mm, |δV| ≤ 3.4 µm/s, |φ| ≤ 3·10⁻¹¹°". Measured (seed-independent: no
    # error term) max |δR| = 1.222 mm (the stage-1 tail-off: truncation of the 2-sample scheme),
    # max |δV| = 3.348 µm/s, max |φ| = 2.785·10⁻¹¹° (round-off); each is bounded at about twice
    # its measured value, so a change of the algorithm that doubles the error fails while another
    # compiler's round-off does not. The derived requirement stays too: below 1 % of the smallest
    # R, V and gyro-θ cell, so that the ideal-mode error moves no table cell by 1 %.
    job, _out = paper_job
    r = np.max(np.linalg.norm(job.ideal["R"], axis=1))
    v = np.max(np.linalg.norm(job.ideal["V"], axis=1))
    phi_deg = np.max(np.linalg.norm(job.ideal["theta"], axis=1)) * 180 / math.pi
    assert r <= 2.5e-3, r            # measured 1.222e-3 m (×2.05)
    assert v <= 7.0e-6, v            # measured 3.348e-6 m/s (×2.09)
    assert phi_deg <= 6.0e-11, phi_deg  # measured 2.785e-11 deg (×2.15)
    rows = job.tables["table2"] + job.tables["table3"]
    assert r < 0.01 * min(x["R_axis_m"] for x in rows)
    assert v < 0.01 * min(x["V_axis_mps"] for x in rows)
    assert phi_deg < 0.01 * min(x["theta_axis_deg"] for x in job.tables["table2"])


def test_default_gnss_aided_section(paper_job):
    """Report §10, the paper's IMU with 1 Hz GNSS (sins.seed_paper.aided_experiment). With filter
    model = truth model Σ = P, and right after a fix P⁺ = (P⁻⁻¹ + HᵀR⁻¹H)⁻¹ is at most R in the
    measured directions: the aided position and velocity σ at cutoff (a fix at 500 s) are bounded
    by the fixes' own, √3·3 m and √3·0.1 m/s (3-D), a bound the free-inertial numbers exceed by
    orders of magnitude (a fix not applied, or a wrong R, fails it). Every sensor term's share
    with GNSS is below its free-inertial σ; the report prints the rows the library computed."""
    job, out = paper_job
    rows = {r["term"]: r for r in report.aided_rows(job)}
    total = rows["total"]
    assert total["aided_R_m"] <= math.sqrt(3) * 3.0
    assert total["aided_V_mps"] <= math.sqrt(3) * 0.1
    for term in seed_paper.TERMS:
        assert rows[term]["aided_R_m"] < rows[term]["free_R_m"], term
        assert rows[term]["aided_V_mps"] < rows[term]["free_V_mps"], term
    assert set(rows) == set(seed_paper.TERMS) | {"gnss.position_white", "gnss.velocity_white", "total"}
    # README ("GNSS-aided navigation") quotes these at its rounding: the accelerometer bias's
    # perigee-height share 72 km → 3 cm, the aided total 38 m.
    assert 71.5e3 <= rows["accel.bias"]["free_h_perigee_m"] < 72.5e3
    assert 0.025 <= rows["accel.bias"]["aided_h_perigee_m"] < 0.035
    assert 37.5 <= total["aided_h_perigee_m"] < 38.5
    text = (out / "report.md").read_text(encoding="utf-8")
    assert "## 10. With GNSS aiding (beyond the paper)" in text and "## 12. Files" in text
    assert f"| **total (aided)** | – | {report._g(total['aided_R_m'])} |" in text


def test_default_calibration_section(paper_job):
    """Report §11, the paper's IMU after a 6- and an 18-position calibration of 60 s per position
    (sins.seed_paper.calibration_experiment, through sins.calibration_flight). Against routes the
    section does not take: its bias rows against this job's own Tables 2–3 covariance column (the
    study's covariance, not calibration_flight's budget) × σ_b,cal/σ_b with σ_b,cal from
    sins.calibration.calibrated() called here (the covariance is linear in the bias variance), its
    uncalibrated injection 3σ against the job's §9 covariance and its Monte Carlo cells against the
    Tables' and §9's; the shortest plan re-evaluated from scratch (calibrated → error budget →
    injection: it meets 3σ h_perigee ≤ 15 km and i ≤ 0.05°, one 5 ms step shorter does not)."""
    from sins import budget, calibration as cal, injection, trajectory

    job, out = paper_job
    rows = report.calibration_rows(job)
    table = {r["term"]: r for rs in job.tables.values() for r in rs}
    g0, a0 = sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)
    by = {(r["positions"], r["term"]): r for r in rows}
    for term in ("gyro.bias", "accel.bias"):
        un = by[(0, term)]
        # Uncalibrated: the calibration_flight budget equals the study's covariance of the Tables (two
        # code paths), and the Monte Carlo cells are the Tables' and §9's own.
        assert un["R_cov_m"] == pytest.approx(table[term]["R_cov_axis_m"], rel=1e-6)
        assert un["V_cov_mps"] == pytest.approx(table[term]["V_cov_axis_mps"], rel=1e-6)
        assert un["R_mc_m"] == table[term]["R_axis_m"] and un["V_mc_mps"] == table[term]["V_axis_mps"]
        assert un["hp3_cov_m"] == pytest.approx(3 * job.injection[term]["cov"].rms["h_perigee"], rel=1e-6)
        assert un["hp3_mc_m"] == pytest.approx(3 * job.injection[term]["mc"].rms["h_perigee"], rel=1e-12)
    for plan in (cal.six_position(60.0), cal.eighteen_position(60.0)):
        g2, a2 = cal.calibrated(g0, a0, plan, gyro_parameters=("bias",))
        for term, s0, s1, qs in (("accel.bias", a0.bias_sigma, a2.bias_sigma, (("R", "R_cov_m"), ("V", "V_cov_mps"))),
                                 ("gyro.bias", g0.bias_sigma, g2.bias_sigma,
                                  (("R", "R_cov_m"), ("V", "V_cov_mps"), ("theta", "theta_cov_deg")))):
            r = by[(len(plan), term)]
            ratio = s1[0] / s0[0]
            assert r["plan_s"] == plan.duration
            for q, k in qs:
                u = {"R": "m", "V": "mps", "theta": "deg"}[q]
                assert r[k] == pytest.approx(ratio * table[term][f"{q}_cov_axis_{u}"], rel=1e-6), (plan.name, term, q)
            assert "R_mc_m" not in r  # no Monte Carlo after calibration in the paper job (the section says whose it is)
    # The shortest plan, evaluated here from scratch, meets the requirement and one step shorter fails.
    sp = job.calibration["shortest"]
    truth = sins.launch_vehicle_trajectory(dt=0.005)

    def hp3_i3(dwell):
        g2, a2 = cal.calibrated(g0, a0, cal.six_position(dwell), gyro_parameters=("bias",))
        b = budget.error_budget(truth, g2, a2, terms=budget.MODELLED_TERMS, output_every=50.0, store_covariance=True,
                                **trajectory.truth_gravity(truth))
        acc = injection.budget_injection(b, truth)["RSS"]
        return 3 * acc.rms["h_perigee"], 3 * math.degrees(acc.rms["i"])

    hp, i = hp3_i3(sp.dwell)
    assert hp <= 15e3 and i <= 0.05 and hp == pytest.approx(sp.hp3, rel=1e-9)
    assert hp3_i3(sp.dwell - 0.005)[0] > 15e3
    # Regression pin (not a check of correctness): the numbers README.md, docs/calibration.md §6 and
    # docs/paper_reproduction.md quote from this job's report, at their rounding.
    rss = {r["positions"]: r["hp3_cov_m"] for r in rows if r["term"] == "RSS"}
    assert (round(rss[0] / 1e3, 1), round(rss[6] / 1e3, 3), round(rss[18] / 1e3, 3)) == (216.2, 1.555, 1.339)
    assert (len(sp.plan), round(sp.dwell, 3), round(sp.total, 2)) == (6, 0.46, 2.76)
    text = (out / "report.md").read_text(encoding="utf-8")
    assert text.index("## 10. With GNSS") < text.index("## 11. After calibration (beyond the paper)") < text.index("## 12. Files")
    assert "**0.46 s per position, 2.76 s in all**" in text and "| 6-position, 360 s | RSS, 8 terms | | | | **1.555** |" in text
