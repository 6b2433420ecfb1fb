"""One calibration run (sins.calibration.simulate_calibration / estimate_run, calibrate's
calibration.json/.csv/.png and --log): the estimates against the realization's truth inside the
predicted covariance, exact without noise, the files against the library, and a recorded log of the
same realization giving the same estimates (docs/calibration.md §9)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sins
from sins import calibration as cal
from sins import calibration_flight as calflight
from sins.__main__ import main
from sins.sensors import corrupt

DT = 0.005
SITE = cal.Site()


def plan_with_table() -> cal.Plan:
    """6 positions of 10 s and a one-turn ±20 °/s table about each axis: every group of both triads."""
    return cal.six_position(10.0) + cal.rate_table(math.radians(20.0), 1)


def imu(white=True):
    g = sins.SensorErrorParams(bias_sigma=5e-6, white_noise_density=2e-6 if white else 0.0, scale_factor_sigma=2e-4,
                               misalignment_sigma=1e-4)
    a = sins.SensorErrorParams(bias_sigma=2e-3, white_noise_density=5e-4 if white else 0.0, scale_factor_sigma=2e-4,
                               misalignment_sigma=1e-4)
    return g, a


def test_estimates_minus_truth_inside_the_predicted_covariance():
    # NEES per sensor eᵀC⁻¹e over its 12 parameters (C the predicted covariance: white noise only
    # here, so the errors are exactly Gaussian with it, to first order), gyro and accel independent:
    # the sum ~ χ²(24). Family-wise band 1 % over 3 realizations × (the NEES + 24 per-parameter
    # |e|/σ tests): the NEES two-sided at 0.01/75 each, each |e|/σ < z(1 − 0.01/150).
    plan = plan_with_table()
    g, a = imu()
    n_tests = 3 * 25
    alpha = 0.01 / n_tests
    lo, hi = sins.chi2_quantile(alpha / 2, 24), sins.chi2_quantile(1 - alpha / 2, 24)
    z = math.sqrt(sins.chi2_quantile(1 - alpha, 1))
    for r in range(3):
        run = cal.simulate_calibration(plan, g, a, seed=5, realization=r, site=SITE, dt=DT)
        nees, worst = 0.0, 0.0
        for s in ("gyro", "accel"):
            e = run.estimates[s].theta - run.truth[s]
            C = run.predicted[s].covariance
            nees += float(e @ np.linalg.solve(C, e))
            worst = max(worst, float(np.max(np.abs(e) / run.predicted[s].sigma)))
        print(r, round(nees, 2), round(worst, 2), (round(lo, 2), round(hi, 2), round(z, 2)))
        assert lo < nees < hi
        assert worst < z


def test_a_noise_free_imu_is_estimated_exactly():
    plan = plan_with_table()
    g, a = imu(white=False)
    run = cal.simulate_calibration(plan, g, a, seed=5, realization=1, site=SITE, dt=DT)
    for s in ("gyro", "accel"):
        scale = np.abs(run.truth[s]).max()
        err = np.abs(run.estimates[s].theta - run.truth[s]).max()
        print(s, err, scale)
        assert err <= 1e-12 * max(scale, 1.0) and np.all(run.truth[s] != 0.0)


def test_same_increments_as_sensors_corrupt_and_estimate_direct():
    plan = plan_with_table()
    g, a = imu()
    run = cal.simulate_calibration(plan, g, a, seed=2, realization=3, site=SITE, dt=DT)
    tr = cal.plan_truth(plan, SITE, DT)
    for s, p, key in (("gyro", g, "dtheta_S"), ("accel", a, "dv_S")):
        means = cal.segment_means(plan, corrupt(tr[key], p, DT, 2, 3, s), DT)
        assert np.array_equal(cal.estimate(plan, SITE, means, s).theta, run.estimates[s].theta)


def write_log(path, plan, gyro, accel, seed, realization, form="increment", t0=100.0):
    tr = cal.plan_truth(plan, SITE, DT)
    yg = corrupt(tr["dtheta_S"], gyro, DT, seed, realization, "gyro")
    ya = corrupt(tr["dv_S"], accel, DT, seed, realization, "accel")
    if form == "rate":
        yg, ya = yg / DT, ya / DT
    t = t0 + np.arange(len(yg)) * DT
    lines = ["# a calibration log", ",".join(cal.LOG_COLUMNS)]
    lines += [",".join(repr(float(v)) for v in row) for row in np.column_stack([t, yg, ya])]
    path.write_text("\n".join(lines) + "\n")
    return lines


def test_calibrate_writes_the_calibration_file_equal_to_the_library(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["calibrate", "--plan", "six", "--dwell", "10", "--runs", "2", "--seed", "3", "--realization", "2",
                 "--out", str(out)]) == 0
    for n in ("calibration.json", "calibration.csv", "calibration.png"):
        assert (out / n).is_file()
    doc = json.loads((out / "calibration.json").read_text())
    plan = cal.six_position(10.0)
    g, a = sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT)
    groups = calflight.plan_parameters(plan)
    run = cal.simulate_calibration(plan, g, a, 3, 2, SITE, DT, None, None, *groups)
    tr = cal.plan_truth(plan, SITE, DT)
    n = 0
    for s, p, key, grp in (("gyro", g, "dtheta_S", groups[0]), ("accel", a, "dv_S", groups[1])):
        est = cal.estimate(plan, SITE, cal.segment_means(plan, corrupt(tr[key], p, DT, 3, 2, s), DT), s, grp)
        for name, entry in doc["sensors"][s].items():
            f, unit = calflight.parameter_unit(s, name)
            i = cal.PARAMETER_NAMES.index(name)
            assert entry["unit"] == unit
            assert entry["estimate"] == est.theta[i] / f
            assert entry["true"] == run.truth[s][i] / f
            assert entry["sigma"] == run.predicted[s].sigma[i] / f
            n += 1
    assert n == 3 + 12
    rows = (out / "calibration.csv").read_text().splitlines()
    assert rows[0] == "sensor,parameter,unit,estimate,true,error,sigma" and len(rows) == 1 + n
    capsys.readouterr()


@pytest.mark.parametrize("form", ["increment", "rate"])
def test_a_log_of_a_realization_gives_the_simulated_estimates(form, tmp_path, capsys):
    plan = cal.six_position(10.0)
    g, a = sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT)
    write_log(tmp_path / "log.csv", plan, g, a, 3, 2, form)
    out = tmp_path / "fromlog"
    assert main(["calibrate", "--plan", "six", "--dwell", "10", "--log", str(tmp_path / "log.csv"),
                 "--log-form", form, "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["calibration.csv", "calibration.json", "calibration.png",
                                                     "plan.toml", "residuals.csv", "residuals.md"]
    doc = json.loads((out / "calibration.json").read_text())
    run = cal.simulate_calibration(plan, g, a, 3, 2, SITE, DT, None, None, *calflight.plan_parameters(plan))
    for s in ("gyro", "accel"):
        for name, entry in doc["sensors"][s].items():
            assert "true" not in entry and "error" not in entry
            f, _ = calflight.parameter_unit(s, name)
            want = run.estimates[s].theta[cal.PARAMETER_NAMES.index(name)] / f
            if form == "increment":   # the log's repr() digits round-trip: bit for bit
                assert entry["estimate"] == want
            else:                     # rates = increments/dt, averaged: round-off of the division
                assert entry["estimate"] == pytest.approx(want, rel=1e-9, abs=1e-9)
    capsys.readouterr()


def bad_log(lines, kind):
    body = list(lines)
    h = 2  # index of the first data row (line 3 of the file)
    if kind == "gap":
        del body[h + 100]          # sample 100 missing: the row on line 103 has sample 101's time
        return body, h + 101, "expected"
    if kind == "short_duration":
        return body[:-5], len(body) - 5, "the log ends after"
    if kind == "long_duration":
        t = float(body[-1].split(",")[0]) + DT
        return body + [",".join([repr(t)] + body[-1].split(",")[1:])], len(body) + 1, "past the plan's end"
    if kind == "nan":
        f = body[h + 7].split(",")
        f[4] = "nan"
        body[h + 7] = ",".join(f)
        return body, h + 8, "accel_x"
    if kind == "short_row":
        body[h + 9] = ",".join(body[h + 9].split(",")[:5])
        return body, h + 10, "expected 7 fields"
    raise AssertionError(kind)


@pytest.mark.parametrize("kind", ["gap", "short_duration", "long_duration", "nan", "short_row"])
def test_a_bad_log_is_refused_naming_its_line_exit_2_nothing_written(kind, tmp_path, capsys):
    plan = cal.six_position(10.0)
    lines = write_log(tmp_path / "good.csv", plan, sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT), 1, 0)
    body, line, words = bad_log(lines, kind)
    log = tmp_path / "bad.csv"
    log.write_text("\n".join(body) + "\n")
    capsys.readouterr()
    out = tmp_path / "c"
    rc = main(["calibrate", "--plan", "six", "--dwell", "10", "--log", str(log), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and not out.exists()
    assert len(err) == 1 and err[0].startswith(f"sins calibrate: error: --log: {log}:{line}: ") and words in err[0], err


def test_read_calibration_log_errors_name_the_argument(tmp_path):
    with pytest.raises(ValueError, match="^dt: "):
        cal.read_calibration_log(tmp_path / "x.csv", cal.six_position(10.0), 0.003)
    with pytest.raises(TypeError, match="^plan: "):
        cal.read_calibration_log(tmp_path / "x.csv", "six", DT)
    with pytest.raises(TypeError, match="^run: "):
        calflight.calibration_rows(None)


def test_a_log_reads_by_column_name_in_any_order_with_others_ignored(tmp_path):
    # docs/calibration.md §9: the columns are found by name. The same samples written with the
    # columns reversed and an extra column in front must read to the same arrays, bit for bit
    # (a reader taking the columns by position would swap gyro and accel, or read the extra one).
    plan = cal.six_position(1.0)
    g, a = imu()
    lines = write_log(tmp_path / "a.csv", plan, g, a, 5, 0)
    ref = cal.read_calibration_log(tmp_path / "a.csv", plan, DT)
    rows = [ln.split(",") for ln in lines[1:]]
    shuffled = ["# the same log, columns reversed, an extra one", ",".join(["temperature_C"] + rows[0][::-1])]
    shuffled += [",".join(["21.5"] + r[::-1]) for r in rows[1:]]
    (tmp_path / "b.csv").write_text("\n".join(shuffled) + "\n")
    got = cal.read_calibration_log(tmp_path / "b.csv", plan, DT)
    for key in ("t", "gyro", "accel"):
        assert np.array_equal(got[key], ref[key]), key
