"""Tests of a study's ``[gnss]`` table (sins.study, docs/studies.md): every experiment runs GNSS-aided.

Checked against independent routes, not the study against itself: the study's Monte Carlo equals
``sins.monte_carlo(..., gnss=, aided=)`` called with the settings written out by hand (bit for bit),
its covariance ``sins.aided_covariance`` called directly; the aided position σ at cutoff against the
fixes' σ (a bound of the filter, stated below) and against the same study without ``[gnss]``; the
resolved study re-runs bit for bit; every bad value is refused naming its key, nothing written.
Coarse (0.1 s over the 500 s flight, 4 runs): each test takes about a second.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import study

#: A coarse aided study of the Table 1 sensors: one experiment of three terms together.
AIDED = """
title = "aided mini"
[simulation]
dt = "0.1 s"
output_every = "5 s"
[gnss]
rate = "1 Hz"
sigma_position = "3 m"
sigma_velocity = "0.1 m/s"
latency = "0.2 s"
outages = [["100 s", "160 s"]]
gain = "scheduled"
[sensors.s]
preset = "paper_table1"
[[experiment]]
name = "biases"
terms = ["gyro.bias", "accel.bias", "accel.white_noise"]
runs = 4
seed = 3
[output]
tables = ["experiments", "comparison"]
figures = []
"""
TERMS = ("gyro.bias", "accel.bias", "accel.white_noise")
#: The [gnss] table above as the library's gnss= dict, written out by hand (SI).
GNSS = {"rate_hz": 1.0, "sigma_r_white_ned": 3.0, "sigma_v_white_ned": 0.1, "latency": 0.2,
        "outages": [(100.0, 160.0)]}


def _without_gnss(text: str) -> str:
    head, rest = text.split("[gnss]", 1)
    return head + rest[rest.index("[sensors.s]"):]


def _run(text: str):
    return study.run_plan(study.plan(study.resolve(study.loads(text))), progress=False)


@pytest.fixture(scope="module")
def aided():
    return _run(AIDED)


@pytest.fixture(scope="module")
def truth():
    """The default scenario at the study's step: the study's trajectory, built here on its own."""
    return sins.launch_vehicle_trajectory(dt=0.1)


def test_the_aided_study_is_the_library_called_by_hand(aided, truth):
    """The study's Monte Carlo is sins.monte_carlo with gnss=/aided= written out by hand (its moments and
    the filter's consistency bit for bit), its covariance sins.aided_covariance called directly (Σ bit
    for bit, and the table's `cov` column the pooled per-axis σ of that Σ)."""
    assert np.array_equal(aided.plan.truth["R_B"], truth["R_B"])
    x = aided.experiments["biases"]
    g, a = sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)
    grav = sins.trajectory.truth_gravity(truth)
    mc = sins.monte_carlo(truth, gyro=g, accel=a, terms=TERMS, runs=4, seed=3, output_every=5.0, coning_samples=2,
                          progress=False, keep_runs=True, gnss=GNSS, aided={"gain": "scheduled"}, **grav)
    for k in ("mean", "m2", "consistency"):
        assert np.array_equal(getattr(x.mc, k), getattr(mc, k)), k
    assert np.array_equal(x.runs_x["R"], mc.runs_R_B)
    cov = sins.aided_covariance(truth, GNSS, gyro=g, accel=a, terms=TERMS, output_every=5.0, coning_samples=2)
    assert np.array_equal(x.cov.P_true, cov.P_true)
    row = study.experiment_rows(aided)[0]
    s = np.diagonal(cov.P_true[-1, 0:3, 0:3])
    assert row["R_cov_axis_m"] == pytest.approx(math.sqrt(np.mean(s)), rel=1e-12)
    # The consistency columns: NEES/9 at cutoff, the last window's NIS per dof, the gate's refusals.
    c = mc.consistency
    assert row["nees_per_dof"] == pytest.approx(c[-1, 0] / 9, rel=1e-12)
    assert row["nis_per_dof"] == pytest.approx(c[-1, 4] / c[-1, 5], rel=1e-12)
    assert row["fixes_rejected"] == round(c[:, 6].sum() * 4)
    # A consistent filter (filter model = truth model): N·NEES ~ χ²_{9N}, N = 4: 99.9 % band [0.35, 2.2].
    assert 0.35 < row["nees_per_dof"] < 2.2 and 0.5 < row["nis_per_dof_flight"] < 1.5, row
    md = study.experiments_markdown([row])
    assert "NEES/9" in md and "| rejected |" in md


def test_aided_position_sigma_is_the_fixes_and_far_below_free_inertial(aided):
    """With filter model = truth model the aided covariance is the filter's P, and after a position
    fix of σ_r = 3 m per NED axis the position variance summed over the axes is at most 3σ_r² (an
    update never raises P above R; the trace does not depend on the axes), so the pooled per-axis σ
    just after a fix is ≤ 3 m; the last fix applied (t = 499 s, arriving 0.2 s later) is followed by
    under a second of drift at σ_V ≈ 0.02 m/s, far below the margin. It is also above σ_r/10 (of
    the order of 100 fixes averaged at most: the accelerometer errors limit the averaging). Measured:
    covariance 0.53 m, Monte Carlo 0.59 m (4 runs); the same study without [gnss]: 7.1 km
    (covariance), 8.3 km (Monte Carlo), a ratio above 10⁴ where the test asks 10³."""
    free = _run(_without_gnss(AIDED))
    ra, rf = study.experiment_rows(aided)[0], study.experiment_rows(free)[0]
    assert 0.3 < ra["R_cov_axis_m"] <= 3.0 and 0.3 < ra["R_axis_m"] < 3.0, ra
    assert rf["R_cov_axis_m"] > 1000 * ra["R_cov_axis_m"], (rf["R_cov_axis_m"], ra["R_cov_axis_m"])
    assert "nees_per_dof" not in rf  # a free-inertial study keeps its columns
    # The comparison is the aided budget: the GNSS noise a source of its own.
    comp = study.comparison_rows(aided)[0]
    assert comp["R_dominant"].startswith("gnss.") and comp["R_cov_3d_m"] < 3 * math.sqrt(3)


def test_the_written_study_re_runs_bit_for_bit(tmp_path, capsys):
    from sins.__main__ import main

    (tmp_path / "a.toml").write_text(AIDED, encoding="utf-8")
    assert main(["study", str(tmp_path / "a.toml"), "--out", str(tmp_path / "one"), "--no-progress"]) == 0
    text = (tmp_path / "one" / "resolved.toml").read_text()
    assert '[gnss]\nrate = 1.0\nsigma_position = 3.0\nsigma_velocity = 0.1\nlatency = 0.2\n' \
           'outages = [[100.0, 160.0]]\ngain = "scheduled"\n' in text
    res = study.resolve(study.loads(text))
    assert study.resolve(study.loads(study.to_toml(res))) == res
    assert main(["study", str(tmp_path / "one" / "resolved.toml"), "--out", str(tmp_path / "two"), "--no-progress"]) == 0
    capsys.readouterr()
    with np.load(tmp_path / "one" / "study_results.npz") as z1, np.load(tmp_path / "two" / "study_results.npz") as z2:
        assert sorted(z1.files) == sorted(z2.files) and "biases.nees" in z1.files
        for k in z1.files:
            assert np.array_equal(z1[k], z2[k], equal_nan=True), k
    assert (tmp_path / "one" / "experiments.csv").read_bytes() == (tmp_path / "two" / "experiments.csv").read_bytes()


def test_the_gain_key_reaches_the_monte_carlo(truth):
    """gain = "per_realization" (the default) is the library's default gain: a different Monte Carlo."""
    r = _run(AIDED.replace('gain = "scheduled"\n', ""))
    assert r.plan.resolved["gnss"]["gain"] == "per_realization"
    mc = sins.monte_carlo(truth, gyro=sins.gyro_oius1000mm(0.005), accel=sins.accel_ce1940(0.005), terms=TERMS,
                          runs=4, seed=3, output_every=5.0, progress=False, gnss=GNSS,
                          **sins.trajectory.truth_gravity(truth))
    assert np.array_equal(r.experiments["biases"].mc.mean, mc.mean)


BAD = [
    ('rate = "1 kg"', "gnss.rate", 'expected a frequency like "1 Hz", got "1 kg"'),
    ('rate = "0 Hz"', "gnss.rate", "> 0"),
    ("rate = true", "gnss.rate", "expected a frequency"),
    ('rate = "1 Hz"\nrat = 2', "gnss.rat", "unknown key (did you mean 'rate'?)"),
    ('sigma_position = "3 m"', "gnss.rate", "missing"),
    ('rate = "1 Hz"\nsigma_position = "-3 m"', "gnss.sigma_position", 'a length like "3 m" > 0'),
    ('rate = "1 Hz"\nsigma_velocity = "0.1 m"', "gnss.sigma_velocity", 'expected a velocity like "0.1 m/s"'),
    ('rate = "1 Hz"\nlatency = "-0.2 s"', "gnss.latency", "expected a time >= 0"),
    ('rate = "1 Hz"\nlatency = "0.2 m"', "gnss.latency", 'expected a time like "0.2 s"'),
    ('rate = "1 Hz"\noutages = [["160 s", "100 s"]]', "gnss.outages[0]", "start < end"),
    ('rate = "1 Hz"\noutages = [["100 s", "600 s"]]', "gnss.outages[0]", "inside the truth's span [0 s, 500 s]"),
    ('rate = "1 Hz"\noutages = [["100 s", "160 s"], ["150 s", "200 s"]]', "gnss.outages[1]", "sorted and not overlap"),
    ('rate = "1 Hz"\noutages = [["100 s", "160 s"], ["10 s", "20 s"]]', "gnss.outages[1]", "sorted and not overlap"),
    ('rate = "1 Hz"\noutages = ["100 s", "160 s"]', "gnss.outages[0]", "expected [start, end]"),
    ('rate = "1 Hz"\noutages = [["100 s", "1 min 40 s"]]', "gnss.outages[0][1]", "expected a time"),
    ('rate = "1 Hz"\ngain = "shared"', "gnss.gain", "expected one of 'per_realization', 'scheduled'"),
]


def _study_file(tmp_path: Path, gnss_lines: str, rest: str = "") -> Path:
    text = AIDED.split("[gnss]", 1)[0] + "[gnss]\n" + gnss_lines + "\n" + AIDED[AIDED.index("[sensors.s]"):] + rest
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    return p


def _refused(tmp_path: Path, capsys, path: Path, *extra: str) -> str:
    from sins.__main__ import main

    out = tmp_path / "out"
    capsys.readouterr()
    rc = main(["study", str(path), "--out", str(out), "--no-progress", *extra])
    stdout, err = capsys.readouterr()
    assert rc == 2 and stdout == "" and len(err.strip().splitlines()) == 1, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # nothing written
    return err.strip()


@pytest.mark.parametrize("lines, key, words", BAD, ids=[b[0].splitlines()[-1] for b in BAD])
def test_a_bad_gnss_value_is_refused_by_key_and_nothing_written(tmp_path, capsys, lines, key, words):
    err = _refused(tmp_path, capsys, _study_file(tmp_path, lines))
    assert err.startswith(f"sins study: error: {key}: ") and words in err, err


@pytest.mark.parametrize("sensors, terms, key, term", [
    ('preset = "tactical_mems"', '["gyro.bias", "accel.misalignment"]', "experiment[0].terms[1]", "accel.misalignment"),
    ('preset = "tactical_mems"', '["gyro.quantization"]', "experiment[0].terms[0]", "gyro.quantization"),
    ('preset = "tactical_mems"', '"all"', "experiment[0].terms", "gyro.misalignment"),
    ('preset = "paper_table1"\n[sensors.s.accel]\nscale_factor = 1e-4', '["accel.scale_factor"]',
     "experiment[0].terms[0]", "accel.scale_factor"),
])
def test_a_term_the_aided_covariance_does_not_model_is_refused(tmp_path, capsys, sensors, terms, key, term):
    """Named by the experiment and the term, with the sensor field that makes it refused; the same
    terms with zero fields (Table 1: no misalignment, quantization, fixed scale factor) are accepted."""
    text = AIDED.replace('preset = "paper_table1"', sensors).replace(
        'terms = ["gyro.bias", "accel.bias", "accel.white_noise"]', f"terms = {terms}")
    p = tmp_path / "bad.toml"
    p.write_text(text, encoding="utf-8")
    err = _refused(tmp_path, capsys, p)
    assert err.startswith(f"sins study: error: {key}: experiment 'biases': the term '{term}'"), err
    assert "not modelled by the aided covariance" in err


def test_table1_terms_all_with_gnss_are_accepted():
    """Table 1 has no misalignment, quantization or fixed scale factor: terms = "all" resolves."""
    res = study.resolve(study.loads(AIDED.replace('terms = ["gyro.bias", "accel.bias", "accel.white_noise"]',
                                                  'terms = "all"')))
    assert res["experiment"][0]["terms"] == "all" and res["gnss"]["rate"] == 1.0


def test_gnss_with_the_paper_outputs_is_refused(tmp_path, capsys):
    err = _refused(tmp_path, capsys, _study_file(tmp_path, 'rate = "1 Hz"'), "--set", "output.paper=true")
    assert err.startswith("sins study: error: output.paper: ") and "[gnss]" in err


def test_the_dry_run_plans_the_aided_study(tmp_path, capsys):
    from sins.__main__ import main

    p = tmp_path / "a.toml"
    p.write_text(AIDED, encoding="utf-8")
    capsys.readouterr()
    assert main(["study", str(p), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "biases" in out and "estimated computing time" in out and "dry run: nothing written" in out
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.toml"]
