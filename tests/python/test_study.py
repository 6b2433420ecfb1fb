"""Tests of ``python -m sins study`` (sins.study): the paper job as a study, the resolved round
trip, keys that change what they should, every example study, and errors that name the key.

The CI tests run at a coarse step (0.1 s: 5000 steps over the 500 s flight) with a few runs; the
full-size examples run under ``pytest -m slow``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import paper, study

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "studies"
COARSE = ["--set", "simulation.dt=0.1", "--set", "simulation.output_every=5", "--runs", "2", "--no-progress"]

#: A small study of the Table 1 sensors: two bias rows and a white-noise row, each term alone.
MINI = """
title = "mini"
[simulation]
dt = "0.1 s"
output_every = "5 s"
[sensors.s]
preset = "paper_table1"
[[experiment]]
terms = ["gyro.bias", "gyro.white_noise", "accel.bias"]
mode = "each"
runs = 4
seed = 3
[output]
tables = ["experiments", "comparison"]
figures = []
"""


def _run_cli(capsys, *args: str) -> tuple[int, str, str]:
    """``python -m sins ARGS`` in this process (the same entry point, without an interpreter start):
    exit code, stdout, stderr."""
    from sins.__main__ import main

    capsys.readouterr()
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _npz_equal(a: Path, b: Path, skip: tuple[str, ...] = ()) -> list[str]:
    """Names of the arrays that differ (bit for bit; NaN equal to NaN) between two .npz files."""
    with np.load(a) as za, np.load(b) as zb:
        assert sorted(za.files) == sorted(zb.files)
        bad = []
        for k in za.files:
            if k in skip:
                continue
            x, y = za[k], zb[k]
            same = x.shape == y.shape and (np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f"
                                           else np.array_equal(x, y))
            if not same:
                bad.append(k)
        return bad


# --------------------------------------------------------------------------------------------------
# the paper job is the study examples/studies/paper.toml
# --------------------------------------------------------------------------------------------------
def test_paper_toml_holds_table1_and_the_default_scenario():
    # The study file's datasheet values resolve to the C++ presets of Table 1 (bit for bit; the
    # presets are checked against data/seed_paper.json in test_seed_paper_data.py), the eq. (12)
    # gyro to the C++ seed-paper parametrisation of σ_WN = seed_paper.json's 0.0041 rad/s, and the
    # scenario to the library's default LaunchVehicleParams.
    res = study.resolve(study.load(EXAMPLES / "paper.toml"))
    g, a = sins.study.planning.sensor_objects(res["sensors"]["paper"])
    want = {"gyro": sins.gyro_oius1000mm(0.005), "accel": sins.accel_ce1940(0.005)}
    eq12 = sins.paper_params(0.0, sins.data.seed_paper()["eq12_check"]["sigma_wn_rad_s"], 0.0, 0.005)
    g12, _ = sins.study.planning.sensor_objects(res["sensors"]["eq12"])
    for f in sins.montecarlo.PARAM_FIELDS:
        assert np.array_equal(np.asarray(getattr(g, f)), np.asarray(getattr(want["gyro"], f))), f
        assert np.array_equal(np.asarray(getattr(a, f)), np.asarray(getattr(want["accel"], f))), f
    assert np.array_equal(g12.white_noise_density, eq12.white_noise_density)
    default = sins.LaunchVehicleParams().to_dict()
    got = sins.study.resolution.launch_overrides(res)
    assert [k for k in default if not np.array_equal(np.asarray(default[k]), np.asarray(got[k]))] == []


@pytest.fixture(scope="module")
def paper_coarse(tmp_path_factory):
    """`python -m sins study examples/studies/paper.toml` at the coarse CI settings (run once)."""
    from sins.__main__ import main

    out = tmp_path_factory.mktemp("paper_study") / "out"
    assert main(["study", str(EXAMPLES / "paper.toml"), "--out", str(out), *COARSE]) == 0
    return out


def test_paper_command_plumbing_is_the_paper_study(paper_coarse, tmp_path, monkeypatch):
    """A plumbing test, not numeric evidence: ``python -m sins paper`` runs the study
    examples/studies/paper.toml by construction (sins.paper.reproduce resolves that file and calls
    the study's plan and run), so equal numbers here only show that the command's options (seed,
    runs, step, output interval) reach the study and that both write the same tables and arrays.
    The numbers themselves are checked against the paper and closed forms in test_paper.py."""
    # The same Table 2-3 and injection files byte for byte, and every array of paper_results.npz
    # bit for bit (params_json differs only by the command line and folder); then which files
    # each side writes. The paper side's figures are not drawn here, only written empty
    # (test_paper.py draws them; the study side drew them).
    from sins import figures as plots

    monkeypatch.setenv("SINS_FIGURE_WORKERS", "1")  # in this process, where _render is replaced
    monkeypatch.setattr(plots, "_render", lambda key, job, traj: b"")
    a, b = tmp_path / "paper", paper_coarse
    paper.reproduce(a, runs=2, seed=1, dt=0.1, output_every=5.0, progress=False)
    for name in ("table2.csv", "table3.csv", "table2.md", "table3.md", "injection.csv", "injection.md"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert _npz_equal(a / "paper_results.npz", b / "paper_results.npz", skip=("params_json",)) == []
    # The paper job writes its files only; the study adds its own beside them.
    paper_figures = {"fig_trajectory.png", "fig4_ideal_mode.png", "fig5_eq12.png", "fig6_gyro_terms.png",
                     "fig7_accel_terms.png", "fig_injection.png"}
    study_only = {"experiments.csv", "experiments.md", "comparison.csv", "comparison.md", "fig_sigma.png",
                  "fig_comparison.png", "study_results.npz", "resolved.toml", "study.md", "study.json"}
    # ... and the paper job its section beyond the paper (initial conditions and pad alignment, issue 15).
    paper_only = {"alignment.csv", "alignment.md", "fig_alignment.png"}
    assert {f.name for f in b.iterdir()} | paper_only == {f.name for f in a.iterdir()} | paper_figures | study_only


# --------------------------------------------------------------------------------------------------
# resolved.toml: every default filled in, SI, and it reproduces the run bit for bit
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["paper.toml", "trade.toml", "sso.toml"])
def test_resolve_is_idempotent_through_toml(name):
    res = study.resolve(study.load(EXAMPLES / name))
    text = study.to_toml(res)
    again = study.resolve(study.loads(text))
    assert again == res                      # every float read back bit for bit
    assert study.to_toml(again) == text


def test_resolved_round_trip_reproduces_outputs(tmp_path, capsys):
    src = tmp_path / "mini.toml"
    src.write_text(MINI)
    a, b = tmp_path / "a", tmp_path / "b"
    rc, _out, err = _run_cli(capsys, "study", src, "--out", a, "--no-progress")
    assert rc == 0, err[-3000:]
    rc, _out, err = _run_cli(capsys, "study", a / "resolved.toml", "--out", b, "--no-progress")
    assert rc == 0, err[-3000:]
    for name in ("experiments.csv", "experiments.md", "comparison.csv", "comparison.md"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert _npz_equal(a / "study_results.npz", b / "study_results.npz") == []
    # The second resolved.toml differs from the first only by the output folder it names.
    ta, tb = ((d / "resolved.toml").read_text() for d in (a, b))
    assert ta.replace(str(a), "X") == tb.replace(str(b), "X")


# --------------------------------------------------------------------------------------------------
# a changed key changes what it should
# --------------------------------------------------------------------------------------------------
def _mini_result(*sets: str):
    raw = study.loads(MINI)
    for s in sets:
        study.apply_set(raw, s)
    return study.run_plan(study.plan(study.resolve(raw)), progress=False)


def test_doubling_the_biases_doubles_the_bias_rows():
    r1 = _mini_result()
    r2 = _mini_result('sensors.s.gyro.bias="5e-6 rad/s"', 'sensors.s.accel.bias="0.12 m/s^2"')
    x1, x2 = r1.experiments, r2.experiments
    for row, quantities in (("s:gyro.bias", ("R", "V", "theta")), ("s:accel.bias", ("R", "V"))):
        for q in quantities:
            # Covariance: linear in the bias σ, and a factor of 2 is exact in binary floating point
            # (5e-6 and 0.12 are the doubles 2 × 2.5e-6 and 2 × 0.06; every product, sum of
            # squares and square root scales exactly), so bit for bit twice the σ(t).
            c1, c2 = x1[row].cov_axis[q], x2[row].cov_axis[q]
            assert np.array_equal(c2, 2.0 * c1), (row, q, np.max(np.abs(c2 / np.where(c1 > 0, c1, 1) - 2)))
            # Monte Carlo, same seed → same normal draws, so the same realizations scaled by 2 up to
            # what is not linear in the bias: the second-order terms, relative size the attitude
            # error |φ| ≤ 2·2.5e-6 rad/s·500 s = 2.5e-3 rad (gyro) or |δR|/r ≤ 3e4 m/6.7e6 m = 4.5e-3
            # (accelerometer, gravity gradient), plus the ideal mode's truncation (0.1 m against
            # σ_R ≥ 1 km at cutoff). Bound: 5e-3 relative at cutoff (measured ≈ 1e-4). A bias not
            # doubled, or doubled in variance, is off by 30 % or more.
            m1, m2 = x1[row].stats[q]["rms_axis"][-1], x2[row].stats[q]["rms_axis"][-1]
            assert abs(m2 / m1 - 2.0) <= 2.0 * 5e-3, (row, q, m2 / m1)
    # The row whose parameters did not change is the same bit for bit (same seed, same term).
    for q in ("R", "V", "theta"):
        assert np.array_equal(x1["s:gyro.white_noise"].stats[q]["rms_axis"], x2["s:gyro.white_noise"].stats[q]["rms_axis"])
        assert np.array_equal(x1["s:gyro.white_noise"].cov_axis[q], x2["s:gyro.white_noise"].cov_axis[q])


def test_each_experiments_covariance_is_the_joint_covariance_of_its_terms():
    # run_plan takes a one-term experiment's covariance from one error budget per sensor set (the
    # windowed route) and a several-term experiment's from the joint propagation; each must equal
    # the joint sins.covariance of that experiment's own terms and sensors (the independent route).
    # Two sets with different σ, so that a budget of the wrong set or a wrong term's contribution
    # is off by O(1). The routes agree to round-off, ~n·u ≈ 5000 steps × 1e-16 = 5e-13 relative
    # (tests/cpp/analysis/test_covariance.cpp holds them to 1e-6 in general): held to 1e-9.
    raw = study.loads(MINI)
    raw["sensors"]["d"] = {"preset": "paper_table1", "gyro": {"bias": "7e-6 rad/s"},
                           "accel": {"bias": "0.02 m/s^2", "sigma_star": "4e-4 m/s^2"}}
    raw["experiment"][0]["sensors"] = "s"
    raw["experiment"].append({"sensors": "d", "terms": ["accel.random_walk", "gyro.bias"], "mode": "each",
                              "runs": 2})
    raw["experiment"].append({"name": "both", "sensors": "d", "terms": ["gyro.bias", "accel.bias"],
                              "mode": "together", "runs": 2})
    raw["output"]["tables"] = ["experiments"]
    p = study.plan(study.resolve(raw))
    r = study.run_plan(p, progress=False)
    assert set(r.experiments) == {"s:gyro.bias", "s:gyro.white_noise", "s:accel.bias", "d:accel.random_walk",
                                  "d:gyro.bias", "both"}
    grav = sins.trajectory.truth_gravity(p.truth)
    for name, x in r.experiments.items():
        g, a = p.sensors[x.experiment.sensors]
        ref = sins.covariance(p.truth, gyro=g, accel=a, terms=x.experiment.terms, store_covariance=True,
                              output_every=p.resolved["simulation"]["output_every"], **grav)
        assert x.cov.terms == ref.terms, name
        for key in ("sigma_R_B", "sigma_V_B", "sigma_phi_B"):
            np.testing.assert_allclose(getattr(x.cov, key), getattr(ref, key), rtol=1e-9, atol=0, err_msg=name)
        # Full covariance in correlation units |ΔP_ij| / √(P_ii·P_jj) (φ rows of accelerometer-only
        # terms are exactly 0 in both).
        d = np.sqrt(np.einsum("kii->ki", ref.covariance))
        scale = d[:, :, None] * d[:, None, :]
        diff = np.abs(x.cov.covariance - ref.covariance)
        assert np.all(diff <= 1e-9 * scale), (name, float(np.max(diff / np.where(scale > 0, scale, 1))))
    # The two sets' rows really differ (the check above can tell them apart).
    assert r.experiments["d:gyro.bias"].cov_axis["theta"][-1] > 2 * r.experiments["s:gyro.bias"].cov_axis["theta"][-1]


@pytest.mark.parametrize("lat_deg, az_deg", [(30.0, 90.0), (62.93, 341.1)])
def test_site_latitude_sets_the_launch_frame(lat_deg, az_deg):
    # include/sins/truth/launch_site.hpp (spherical site): the Earth's spin axis in the base frame
    # is u_B = (cos φ·cos A, sin φ, −cos φ·sin A) and the pad is at (0, R_E + h, 0).
    raw = study.loads(MINI)
    study.apply_set(raw, f'site.latitude="{lat_deg} deg"')
    study.apply_set(raw, f'site.azimuth="{az_deg} deg"')
    study.apply_set(raw, 'site.height="250 m"')
    study.apply_set(raw, 'orbit.altitude="300 km"')
    p = study.plan(study.resolve(raw))
    phi, az = math.radians(lat_deg), math.radians(az_deg)
    want = [math.cos(phi) * math.cos(az), math.sin(phi), -math.cos(phi) * math.sin(az)]
    np.testing.assert_allclose(p.truth["spin_axis_B"], want, rtol=0, atol=1e-15)
    np.testing.assert_allclose(p.truth["R_B"][0], [0.0, 6378137.0 + 250.0, 0.0], rtol=0, atol=1e-9)
    # The orbit plane contains the pad's radius and the down-range axis before the Earth's rotation
    # bends it: cos i = u_B · z_B ≈ −cos φ·sin A, off by the pad's eastward speed over the orbital
    # speed (Ω_E·R_E·cos φ / 7.7 km/s ≤ 0.06 rad of plane rotation).
    i_deg = p.truth["solution"]["orbit_inclination_deg"]
    i_static = math.degrees(math.acos(-(-math.cos(phi) * math.sin(az))))
    assert abs(i_deg - i_static) < math.degrees(0.06), (i_deg, i_static)


def test_each_expands_over_the_active_terms():
    # Table 1 has bias, white noise and random walk on both sensors and nothing else; the tactical
    # MEMS preset has every term (quantization included: LSB 0.02 arcsec, 1e-5 m/s) but the gyro's
    # g-sensitivity (its datasheet gives none: the term stays off, so the plan leaves it out).
    raw = study.loads(MINI)
    raw["sensors"]["m"] = {"preset": "tactical_mems"}
    raw["experiment"] = [{"sensors": "s", "terms": "all", "mode": "each_then_all", "runs": 2},
                         {"sensors": "m", "terms": "all", "mode": "each", "runs": 2}]
    p = study.plan(study.resolve(raw))
    kinds = ("bias", "white_noise", "random_walk")
    assert set(p.active["s"]) == {f"{s}.{k}" for s in ("gyro", "accel") for k in kinds}
    sensor_terms = {t for t in sins.term_names() if t.split(".")[0] in ("gyro", "accel")}
    assert len(sensor_terms) == 15 and "gyro.g_sensitivity" in sensor_terms
    assert set(p.active["m"]) == sensor_terms - {"gyro.g_sensitivity"}
    names = [e.name for e in p.experiments]
    assert names[:7] == [f"s:{t}" for t in p.active["s"]] + ["s:all"]
    assert names[7:] == [f"m:{t}" for t in p.active["m"]]


def test_comparison_names_the_dominant_terms():
    # Seed paper Tables 2-3 at 500 s: σ_R of the accelerometer bias (10.5 km) dwarfs the gyro
    # bias's (1.3 km), and only gyro terms move the attitude; so in the Table 1 set the
    # accelerometer bias dominates R and the gyro bias θ. The shares are variance fractions.
    r = _mini_result()
    (row,) = study.comparison_rows(r)
    assert row["R_dominant"] == "accel.bias" and row["theta_dominant"] == "gyro.bias"
    assert 0.5 < row["R_dominant_share"] <= 1.0
    # The covariance total is the RSS of the one-term covariances of the experiments (independent terms).
    rss = math.sqrt(sum(3.0 * x.cov_axis["R"][-1] ** 2 for x in r.experiments.values()))
    b = r.plan.budgets["s"]
    rest = sum(float(np.sum(b.contributions[t].rms_R_B[-1] ** 2)) for t in b.contributions
               if t not in ("gyro.bias", "gyro.white_noise", "accel.bias"))
    assert row["R_cov_3d_m"] == pytest.approx(math.sqrt(rss ** 2 + rest), rel=1e-12)


# --------------------------------------------------------------------------------------------------
# every example study runs (coarse in CI, full size under -m slow)
# --------------------------------------------------------------------------------------------------
def _check_outputs(out: Path, paper_mode: bool) -> None:
    files = {f.name for f in out.iterdir()}
    need = {"experiments.csv", "experiments.md", "comparison.csv", "comparison.md", "fig_sigma.png",
            "fig_comparison.png", "study_results.npz", "resolved.toml", "study.json", "fig_trajectory.png"}
    need |= {"study.md", "report.md", "table2.csv", "table3.csv", "paper_results.npz", "run.json"} if paper_mode \
        else {"report.md"}
    assert need <= files, need - files
    for f in files:
        assert (out / f).stat().st_size > 0, f
    with np.load(out / "study_results.npz") as z:
        for k in z.files:
            assert np.all(np.isfinite(z[k])), k
    import csv

    with open(out / "comparison.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert rows and all(math.isfinite(float(r["R_cov_3d_m"])) and float(r["R_cov_3d_m"]) > 0 for r in rows)


def test_paper_example_runs_coarse(paper_coarse):
    _check_outputs(paper_coarse, paper_mode=True)


@pytest.mark.parametrize("name", ["trade.toml", "sso.toml"])
def test_example_runs_coarse(name, tmp_path, capsys):
    out = tmp_path / "out"
    rc, _out, err = _run_cli(capsys, "study", EXAMPLES / name, "--out", out, *COARSE)
    assert rc == 0, err[-3000:]
    _check_outputs(out, paper_mode=False)


def _sso_inclination_deg(altitude_m: float) -> float:
    # Sun-synchronous: the J2 nodal drift −(3/2)·J2·(R_E/a)²·n·cos i equals the Sun's mean motion
    # 2π/365.2422 d (J2 = 1.08263e-3, R_E = 6378.137 km, μ = 398600.4418 km³/s²), for a circular orbit.
    a = 6378.137e3 + altitude_m
    n = math.sqrt(3.986004418e14 / a ** 3)
    return math.degrees(math.acos(-(2 * math.pi / (365.2422 * 86400)) / (1.5 * 1.08263e-3 * (6378.137e3 / a) ** 2 * n)))


def test_sso_example_solves_the_sun_synchronous_orbit():
    # docs/studies.md: "the solved orbit's inclination is 97.40° (tested against the J2
    # sun-synchronous condition, within 0.01°)". Only the trajectory solve is needed (study.plan at
    # the file's own step: ~1 s), so it is checked in CI, not only in the slow full-size run.
    p = study.plan(study.resolve(study.load(EXAMPLES / "sso.toml")))
    sol = p.truth["solution"]
    i_sso = _sso_inclination_deg(500e3)
    assert abs(i_sso - 97.40) < 0.005                                   # the value the file and docs quote
    assert abs(sol["orbit_inclination_deg"] - i_sso) < 0.01, (sol["orbit_inclination_deg"], i_sso)
    assert round(sol["orbit_inclination_deg"], 2) == 97.40              # "97.40°" as written (measured 97.4015)
    assert abs(sol["orbit_altitude"] - 500e3) < 1e3


def test_trade_example_covariance_figures_as_quoted():
    # docs/studies.md, trade.toml: "σ_R 3-D at cutoff 12.2 km (11.3) for Table 1, dominated by the
    # accelerometer bias (99 % of the variance); 21.8 km (19.4) for the MEMS, dominated by its gyro
    # bias (96 %); 5.4 km (4.6) with the 1–2 °/h gyro, … the gyro bias (40 %)". The covariance
    # figures and shares need only the plan's error budgets at the file's own step (~1.5 s), so
    # they are checked here at the digits written (3 digits: ±0.05 km; shares in whole per cent);
    # the Monte Carlo figures in brackets need the 30-run experiments and are checked by the slow
    # run only (test_example_runs_full_size), as the docs say.
    p = study.plan(study.resolve(study.load(EXAMPLES / "trade.toml")))
    assert list(p.budgets) == ["paper", "mems", "mems_1dph"]
    for s, km, dom, share in (("paper", 12.2, "accel.bias", 99), ("mems", 21.8, "gyro.bias", 96),
                              ("mems_1dph", 5.4, "gyro.bias", 40)):
        b = p.budgets[s]
        assert b.total.t[-1] == pytest.approx(500.0)  # at cutoff
        # 3-D RMS of the position error = √(Σ over axes of the per-axis RMS²); the terms'
        # variances add (independent terms), and the share is the dominant term's part of the sum.
        var = {t: float(np.sum(np.asarray(c.rms_R_B)[-1] ** 2)) for t, c in b.contributions.items()}
        total = float(np.sqrt(np.sum(np.asarray(b.total.rms_R_B)[-1] ** 2)))
        assert total == pytest.approx(math.sqrt(sum(var.values())), rel=1e-9), s
        assert abs(total / 1e3 - km) <= 0.05, (s, total)
        top = max(var, key=var.get)
        assert top == dom and round(100 * var[top] / sum(var.values())) == share, (s, top, var[top] / sum(var.values()))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper.toml", "trade.toml", "sso.toml"])
def test_example_runs_full_size(name, tmp_path, capsys):
    out = tmp_path / "out"
    rc, _out, err = _run_cli(capsys, "study", EXAMPLES / name, "--out", out, "--no-progress")
    assert rc == 0, err[-3000:]
    _check_outputs(out, name == "paper.toml")
    if name == "paper.toml":  # full size: the same plumbing check (paper runs this study by construction)
        ref = tmp_path / "paper"
        rc, _out, err = _run_cli(capsys, "paper", "--out", ref, "--no-progress")
        assert rc == 0, err[-3000:]
        for f in ("table2.csv", "table3.csv", "injection.csv"):
            assert (out / f).read_bytes() == (ref / f).read_bytes(), f
        assert _npz_equal(out / "paper_results.npz", ref / "paper_results.npz", skip=("params_json",)) == []
    if name == "trade.toml":  # the figures docs/studies.md quotes (3 digits; shares in whole per cent)
        import csv

        with open(out / "comparison.csv", newline="") as fh:
            rows = {r["sensors"]: r for r in csv.DictReader(fh)}
        for s, cov, mc, dom, share in (("paper", 12.2e3, 11.3e3, "accel.bias", 99), ("mems", 21.8e3, 19.4e3, "gyro.bias", 96),
                                       ("mems_1dph", 5.4e3, 4.6e3, "gyro.bias", 40)):
            r = rows[s]
            assert float(r["R_cov_3d_m"]) == pytest.approx(cov, rel=5e-3 if cov > 1e4 else 1e-2), s
            assert float(r["R_mc_3d_m"]) == pytest.approx(mc, rel=5e-3 if mc > 1e4 else 1e-2), s
            assert r["R_dominant"] == dom and round(100 * float(r["R_dominant_share"])) == share, s
    if name == "sso.toml":  # the orbit the file asks for (also in CI: test_sso_example_solves_the_sun_synchronous_orbit)
        import json

        sol = json.loads((out / "study.json").read_text())["solution"]
        i_sso = _sso_inclination_deg(500e3)
        assert abs(sol["orbit_inclination_deg"] - i_sso) < 0.01, (sol["orbit_inclination_deg"], i_sso)
        assert abs(sol["orbit_altitude"] - 500e3) < 1e3


def test_dry_run_prints_the_plan_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    rc, stdout, err = _run_cli(capsys, "study", EXAMPLES / "sso.toml", "--out", out, "--dry-run",
                               "--set", "simulation.dt=0.1")
    assert rc == 0, err[-3000:]
    # 6 active Table 1 terms alone + all together = 7 experiments × 30 runs × 5200 steps (520 s / 0.1 s).
    assert "7 experiments, 1092000 run-steps" in stdout, stdout
    assert "estimated computing time" in stdout
    assert not out.exists()


# --------------------------------------------------------------------------------------------------
# errors that teach: one message naming the key path, nothing written
# --------------------------------------------------------------------------------------------------
ERRORS = [
    # (override, key path the message starts with, words it must contain)
    ('vehicle.stage2_thrus="120 kN"', "vehicle.stage2_thrus", "did you mean 'stage2_thrust'"),
    ('simulaton.dt=0.1', "simulaton", "unknown key"),
    ('sensors.s.gyro.bais="1 deg/h"', "sensors.s.gyro.bais", "unknown key"),
    ('experiment[0].run=5', "experiment[0].run", "did you mean 'runs'"),
    ('vehicle.stage2_thrust="120 kg"', "vehicle.stage2_thrust", 'expected a force like "120 kN", got "120 kg"'),
    ('vehicle.stage1_dry_mass="5 kN"', "vehicle.stage1_dry_mass", 'expected a mass like "64.6 t"'),
    ('sensors.s.gyro.bias="1 m/s"', "sensors.s.gyro.bias", 'expected an angular rate like "10 deg/h"'),
    ('site.latitude="45 m"', "site.latitude", "expected an angle"),
    ('site.latitude="95 deg"', "site.latitude", "[-90 deg, 90 deg]"),
    ('simulation.coning_samples=7', "simulation.coning_samples", "in 1..4"),
    ('experiment[0].runs=1', "experiment[0].runs", ">= 2"),
    ('sensors.s.accel.bias="-1 mg"', "sensors.s.accel.bias", ">= 0"),
    ('vehicle.stage1_isp="-300 s"', "vehicle.stage1_isp", "out of range"),
    ('simulation.dt="0.07 s"', "simulation.dt", "must divide the flight time"),
    ('experiment[0].terms=["gyro.bais"]', "experiment[0].terms[0]", "did you mean 'gyro.bias'"),
    ('experiment[0].sensors="nope"', "experiment[0].sensors", "no sensor set 'nope'"),
    ('orbit.perigee="300 km"', "orbit.apogee", "go together"),
    ('vehicle.site_latitude=0.5', "vehicle.site_latitude", "site.latitude"),
    ('simulation.gravity="j3"', "simulation.gravity", "'central', 'j2', 'wgs84'"),
    ('vehicle.atmosphere_model="thick"', "vehicle.atmosphere_model", "expected 'none', 'exponential' or 'us_standard_1976'"),
    ('vehicle.stage1_radius_of_gyration=[1, 2]', "vehicle.stage1_radius_of_gyration", "expected 3 values"),
    ('sensors.s.preset="navigation"', "sensors.s.preset", "'paper_table1', 'tactical_mems'"),
    ('experiment[0].mode="alone"', "experiment[0].mode", "'together', 'each', 'each_then_all'"),
]


@pytest.mark.parametrize("override, path, words", ERRORS, ids=[e[1] for e in ERRORS])
def test_error_names_the_key(override, path, words):
    raw = study.loads(MINI)
    with pytest.raises(study.StudyError) as info:
        study.resolve(study.apply_set(raw, override))
    msg = str(info.value)
    assert msg.startswith(path + ":"), msg
    assert words in msg, msg


def test_elliptic_target_is_flown_to_perigee_and_apogee():
    raw = study.loads(MINI)
    raw["orbit"] = {"perigee": "200 km", "apogee": "400 km"}
    res = study.resolve(raw)
    assert res["orbit"] == {"perigee": 200e3, "apogee": 400e3, "cutoff_time": 500.0}
    assert study.resolve(study.loads(study.to_toml(res))) == res   # resolved.toml reads back
    params = study.resolution.launch_params(res)
    assert (params.target_altitude, params.target_apogee_altitude) == (200e3, 400e3)
    # The solved trajectory is on that orbit: elements of the last sample, computed here with
    # Vallado's RV2COE (r_p,a = h²/μ/(1 ∓ e)); tolerances as the C++ test's (10.1 m, 67 m: the solver's
    # convergence plus the 10 m, 0.01 m/s the run at dt may differ from the solver's, asserted first,
    # mapped through ∂r_a/∂r = 3.1, ∂r_a/∂v = 3510 s).
    pl = study.plan(res)
    assert "200 × 400 km orbit" in pl.table()
    sol = pl.truth["solution"]
    assert abs(sol["altitude_error"]) < 10.0 and abs(sol["speed_error"]) < 0.01
    R, V = np.asarray(pl.truth["R_B"])[-1], np.asarray(pl.truth["V_B"])[-1]
    mu, re = 3.986004418e14, 6378137.0
    h = np.cross(R, V)
    e = np.linalg.norm(((V @ V - mu / np.linalg.norm(R)) * R - (R @ V) * V) / mu)
    p = h @ h / mu
    assert abs(p / (1 + e) - re - 200e3) < 10.1
    assert abs(p / (1 - e) - re - 400e3) < 67.0
    # perigee = apogee is the circular target (the original residual, target_apogee_altitude = 0).
    raw["orbit"] = {"perigee": "300 km", "apogee": "300000 m"}
    res = study.resolve(raw)
    assert res["orbit"]["altitude"] == 300e3
    assert study.resolution.launch_params(res).target_apogee_altitude == 0.0
    raw["orbit"] = {"perigee": "300 km", "apogee": "300 km", "altitude": "300 km"}
    with pytest.raises(study.StudyError, match=r"^orbit\.perigee: give either .* not both"):
        study.resolve(raw)


def test_apogee_below_perigee_is_refused_by_key():
    raw = study.loads(MINI)
    raw["orbit"] = {"perigee": "400 km", "apogee": "300 km"}
    with pytest.raises(study.StudyError, match=r"^orbit\.apogee: expected an apogee at or above the perigee"):
        study.resolve(raw)


def test_unreachable_orbit_names_the_key_and_writes_nothing(tmp_path, capsys):
    src = tmp_path / "far.toml"
    src.write_text(MINI + '\n[orbit]\naltitude = "5000 km"\n')
    out = tmp_path / "out"
    rc, stdout, err = _run_cli(capsys, "study", src, "--out", out, "--no-progress")
    assert rc == 2 and stdout == ""
    assert err.startswith("sins study: error: orbit.altitude: the launch solver cannot fly"), err
    assert "unreachable" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("lat_deg", [45.0, 62.93])
def test_geodetic_sites_fly_like_spherical_ones(lat_deg):
    # The launch model measures the air's altitude (and its crash check) over the surface under the
    # pad, LaunchSite::surface_radius (docs/earth_frames.md §1). Measured from R_E = a, as it once
    # was, a WGS 84 pad sits 10.6 km below the sphere at 45° and 16.9 km at 62.93°: the crash
    # check (altitude > −1 km) refused the launch at once, and the atmosphere would have been read
    # 10–17 km too low. With the fix, geodetic and spherical sites at the same latitude differ only
    # by the Earth's shape under the flight (the pad's radius in the gravity): max q within 5 %
    # (measured 0.5 % and 0.8 %).
    common = dict(dt=0.1, site_latitude=math.radians(lat_deg), site_azimuth=math.radians(90.0))
    sph = sins.launch_vehicle_trajectory(**common)
    geo = sins.launch_vehicle_trajectory(site_geodetic=True, **common)
    q_s, q_g = sph["solution"]["max_dynamic_pressure"], geo["solution"]["max_dynamic_pressure"]
    assert abs(q_g / q_s - 1.0) < 0.05, (q_g, q_s)
    # and a study on a geodetic site plans (the solver reaches the orbit)
    raw = study.apply_set(study.apply_set(study.loads(MINI), "site.geodetic=true"),
                          f'site.latitude="{lat_deg} deg"')
    assert study.plan(study.resolve(raw)).truth["solution"]["orbit_altitude"] == pytest.approx(360e3, abs=1e3)


def test_cli_errors_are_one_line_and_write_nothing(tmp_path, capsys):
    src = tmp_path / "bad.toml"
    src.write_text(MINI.replace('dt = "0.1 s"', 'dt = "0.1 s"\nstep = 3'))
    out = tmp_path / "out"
    rc, _o, err = _run_cli(capsys, "study", src, "--out", out)
    assert rc == 2 and err.startswith("sins study: error: simulation.step: unknown key"), err
    # --set goes through the same checks and messages.
    src.write_text(MINI)
    rc, _o, err = _run_cli(capsys, "study", src, "--out", out, "--set", "vehicle.stage2_thrust=120 kg")
    assert rc == 2
    assert 'vehicle.stage2_thrust: expected a force like "120 kN", got "120 kg"' in err
    src.write_text("[site\nlatitude = 3")
    rc, _o, err = _run_cli(capsys, "study", src, "--out", out)
    assert rc == 2 and "bad.toml: not valid TOML" in err
    assert not out.exists()


def test_vehicle_units_are_the_exact_definitions():
    # NIST SP 811: 1 lbf = 4.4482216152605 N, 1 kgf = 9.80665 N, 1 lb = 0.45359237 kg; 1 t = 1000 kg.
    res = study.resolve(study.apply_set(study.apply_set(study.loads(MINI), 'vehicle.stage2_thrust="25000 lbf"'),
                                        'vehicle.stage2_dry_mass="3000 lb"'))
    assert res["vehicle"]["stage2_thrust"] == pytest.approx(25000 * 4.4482216152605, rel=1e-15)
    assert res["vehicle"]["stage2_dry_mass"] == pytest.approx(3000 * 0.45359237, rel=1e-15)
    res = study.resolve(study.apply_set(study.loads(MINI), 'vehicle.stage1_thrust="100 tf"'))
    assert res["vehicle"]["stage1_thrust"] == pytest.approx(100 * 1000 * 9.80665, rel=1e-15)


# --------------------------------------------------------------------------------------------------
# a study on a given truth file ([truth] file = …, e.g. from `python -m sins truth`)
# --------------------------------------------------------------------------------------------------
def _mini_on_truth(truth_file: str) -> str:
    # MINI without its scenario: the same sensors and experiments, the trajectory from the file.
    block = '[simulation]\ndt = "0.1 s"\noutput_every = "5 s"\n'
    assert block in MINI
    return MINI.replace(block, f'[truth]\nfile = "{truth_file}"\n[simulation]\noutput_every = "5 s"\n')


def test_study_on_a_truth_file_equals_the_scenario_study(tmp_path, capsys):
    # The scenario MINI flies, written to an npz by `python -m sins trajectory` and read back as
    # [truth] file: every table and array of the study must be the same bit for bit. A lost spin
    # axis or gravity model, a wrong dt or an off-by-one in the samples would change them.
    rc, _out, err = _run_cli(capsys, "trajectory", "--dt", "0.1", "--out", tmp_path / "t.npz")
    assert rc == 0, err[-3000:]
    (tmp_path / "scenario.toml").write_text(MINI)
    (tmp_path / "on_truth.toml").write_text(_mini_on_truth("t.npz"))  # relative to the study file
    a, b = tmp_path / "a", tmp_path / "b"
    for src, out in (("scenario.toml", a), ("on_truth.toml", b)):
        rc, _out, err = _run_cli(capsys, "study", tmp_path / src, "--out", out, "--no-progress")
        assert rc == 0, err[-3000:]
    for name in ("experiments.csv", "comparison.csv"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert _npz_equal(a / "study_results.npz", b / "study_results.npz") == []
    # The resolved study names the file by its absolute path and reproduces the run from anywhere.
    resolved = (b / "resolved.toml").read_text()
    assert f'file = "{tmp_path / "t.npz"}"' in resolved and "[vehicle]" not in resolved
    c = tmp_path / "c"
    rc, _out, err = _run_cli(capsys, "study", b / "resolved.toml", "--out", c, "--no-progress")
    assert rc == 0, err[-3000:]
    assert (b / "experiments.csv").read_bytes() == (c / "experiments.csv").read_bytes()


@pytest.mark.parametrize("extra, path, words", [
    ('[vehicle]\nstage2_thrust = "120 kN"\n', "vehicle", "remove [vehicle]"),
    ('[orbit]\naltitude = "400 km"\n', "orbit", "remove [orbit]"),
    ("", "truth.file", "cannot read the truth"),
])
def test_truth_file_errors_name_the_key(tmp_path, extra, path, words):
    src = _mini_on_truth("missing.npz" if path == "truth.file" else "t.npz") + extra
    if path != "truth.file":
        np.savez(tmp_path / "t.npz", t=np.arange(3.0))  # never read: the key check comes first
    with pytest.raises(study.StudyError) as e:
        study.resolve(study.loads(src), base=tmp_path)
    assert str(e.value).startswith(f"{path}: ") and words in str(e.value), str(e.value)


def test_truth_file_fixes_the_step_and_must_be_a_truth(tmp_path, capsys):
    rc, _out, err = _run_cli(capsys, "trajectory", "--dt", "0.1", "--out", tmp_path / "t.npz")
    assert rc == 0, err[-3000:]
    src = _mini_on_truth("t.npz").replace('output_every = "5 s"', 'output_every = "5 s"\ndt = "0.05 s"')
    with pytest.raises(study.StudyError, match=r"^simulation\.dt: the truth file fixes it: 0\.1"):
        study.resolve(study.loads(src), base=tmp_path)
    np.savez(tmp_path / "poses.npz", t=np.arange(3.0), R_B=np.zeros((3, 3)))
    with pytest.raises(study.StudyError, match=r"^truth\.file: .* is not a truth file: no V_B"):
        study.resolve(study.loads(_mini_on_truth("poses.npz")), base=tmp_path)
    paper_on_truth = _mini_on_truth("t.npz").replace("figures = []", "figures = []\npaper = true")
    with pytest.raises(study.StudyError, match=r"^output\.paper: "):
        study.resolve(study.loads(paper_on_truth), base=tmp_path)
