"""Tests of a study's ``[sensors.NAME.calibration]`` table (sins.study, docs/studies.md): the set
flies as calibrated by the plan, i.e. as the residual sensor set of ``sins.calibration.calibrated``.

Checked against independent routes, not the study against itself: the same study whose sensor set
is the residual set written out by hand — the ``calibrate`` command's ``residual_sensors.toml`` for a
plan file with a site and a fixture, ``sins.calibration_flight.sensor_set_toml(calibrated(...))`` for
a layout — gives the same Monte Carlo and covariance numbers bit for bit; the bias rows fall by the
bias-σ ratio against the uncalibrated study; the resolved study re-runs bit for bit; bad values are
refused naming the key, nothing written. Coarse (0.1 s over the 500 s flight, 4 runs): about a
second each.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import calibration as cal, calibration_flight as cf, study

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

HEAD = """
title = "calibrated mini"
[simulation]
dt = "0.1 s"
output_every = "5 s"
"""
TAIL = """
[[experiment]]
terms = ["gyro.bias", "accel.bias", "accel.scale_factor", "accel.misalignment"]
mode = "each"
runs = 4
seed = 3
[output]
tables = ["experiments", "comparison"]
figures = []
"""
TABLE1 = '[sensors.s]\npreset = "paper_table1"\n'

#: A 6-position plan file with a site and a fixture (docs/calibration.md §7), 30 s per position.
PLAN_FILE = """
name = "tilted six"
dwell = "30 s"
[site]
latitude = "52.3 deg"
height = "40 m"
[fixture]
tilt_sigma = "10 arcsec"
azimuth_sigma = "30 arcsec"
[[positions]]
euler_deg = [0, 90, 0]
[[positions]]
euler_deg = [0, -90, 0]
[[positions]]
euler_deg = [-90, 0, 0]
[[positions]]
euler_deg = [90, 0, 0]
[[positions]]
euler_deg = [180, 0, 0]
[[positions]]
euler_deg = [0, 0, 0]
"""


def _run_cli(capsys, *args):
    from sins.__main__ import main

    capsys.readouterr()
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return rc, out, err


def _run(raw, base=None):
    return study.run_plan(study.plan(study.resolve(raw, base=base)), progress=False)


def _with_set(table: dict) -> dict:
    raw = study.loads(HEAD + TAIL)
    raw["sensors"] = {"s": table}
    return raw


def _same_numbers(ra, rb) -> None:
    assert list(ra.experiments) == list(rb.experiments)
    for name, xa in ra.experiments.items():
        xb = rb.experiments[name]
        for q in ("R", "V", "theta"):
            for s, arr in xa.stats[q].items():
                assert np.array_equal(arr, xb.stats[q][s], equal_nan=True), (name, q, s)
            assert np.array_equal(xa.cov_axis[q], xb.cov_axis[q]), (name, q)
            assert np.array_equal(xa.runs_x[q], xb.runs_x[q]), (name, q)


#: The same positions and a rate table after them (the gyro then calibrated in all three groups).
PLAN_FILE_RT = PLAN_FILE.replace("[fixture]\n", '[fixture]\nrate_sigma = "10 ppm"\n') + \
    '[rate_table]\nrate = "10 deg/s"\nturns = 1\n'


#: The rate-table plan asking for the gyro's g-sensitivity too (docs/calibration.md §7 `[parameters]`).
PLAN_FILE_G = PLAN_FILE_RT + ('[parameters]\ngyro = ["bias", "scale_factor", "misalignment", "g_sensitivity"]\n'
                              'accel = ["bias", "scale_factor", "misalignment"]\n')


@pytest.mark.parametrize("plan_text", [PLAN_FILE, PLAN_FILE_RT, PLAN_FILE_G],
                         ids=["positions", "positions+rate_table", "positions+rate_table+g_sensitivity"])
def test_plan_file_calibration_equals_the_calibrate_commands_residual_set(plan_text, tmp_path, capsys):
    (tmp_path / "plan.toml").write_text(plan_text)
    rc, _out, err = _run_cli(capsys, "calibrate", "--plan", tmp_path / "plan.toml", "--runs", "2", "--threads", "2",
                             "--out", tmp_path / "cal")
    assert rc == 0, err[-2000:]
    residual = tomllib.loads((tmp_path / "cal" / "residual_sensors.toml").read_text(encoding="utf-8"))
    by_key = _with_set({"preset": "paper_table1", "calibration": {"plan": "plan.toml"}})  # relative to the study's folder
    by_hand = _with_set(residual)
    ra, rb = _run(by_key, base=tmp_path), _run(by_hand)
    assert ra.plan.sensors["s"][1].bias_sigma.tolist() == rb.plan.sensors["s"][1].bias_sigma.tolist()
    _same_numbers(ra, rb)
    # Not a no-op: the residual accelerometer bias is far below Table 1's, its misalignment switched on.
    assert np.all(rb.plan.sensors["s"][1].bias_sigma < 1e-2 * sins.accel_ce1940(0.005).bias_sigma)
    assert ra.experiments["s:accel.misalignment"].cov_axis["R"][-1] > 0
    # With the rate table the gyro scale factor is estimated (its residual σ set, the table rate error's
    # 10 ppm and the white noise), without it left as Table 1 has it (none).
    sf = ra.plan.sensors["s"][0].scale_factor_sigma
    assert (np.all((sf > 1e-5) & (sf < 1.1e-5)) if "rate_table" in plan_text else np.all(sf == 0)), sf
    # The file's [parameters] reach the study as they reach the command: with G asked for, the flown
    # gyro carries the residual σ_G the command wrote (Table 1's gyro has no G: the residual is the
    # estimate's own noise, a few 0.01 °/h/g = ~1e-8 rad/s per m/s²); without, none.
    sg = ra.plan.sensors["s"][0].g_sensitivity_sigma
    assert sg == rb.plan.sensors["s"][0].g_sensitivity_sigma
    assert (1e-9 < sg < 1e-7) if "g_sensitivity" in plan_text else sg == 0.0, sg


def test_layout_calibration_equals_the_residual_set_written_out(tmp_path):
    g2, a2 = cal.calibrated(sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005), cal.eighteen_position(20.0),
                            gyro_parameters=("bias",))
    residual = tomllib.loads(cf.sensor_set_toml(g2, a2, 0.005))
    ra = _run(_with_set({"preset": "paper_table1", "calibration": {"plan": "eighteen", "dwell": "20 s"}}))
    rb = _run(_with_set(residual))
    for p, q in zip(ra.plan.sensors["s"], (g2, a2)):
        for f in ("bias_sigma", "scale_factor_sigma", "misalignment_sigma", "white_noise_density", "rate_random_walk"):
            assert np.array_equal(getattr(p, f), getattr(q, f)), f
    _same_numbers(ra, rb)
    # The symmetric tumble leaves the same bias σ on the three axes, so the accelerometer bias row is
    # the uncalibrated study's × σ_b,cal/σ_b (the covariance is linear in the variance).
    r0 = _run(_with_set({"preset": "paper_table1"}))
    ratio = a2.bias_sigma[0] / sins.accel_ce1940(0.005).bias_sigma[0]
    assert np.ptp(a2.bias_sigma) <= 1e-9 * a2.bias_sigma[0] and 1e-4 < ratio < 1e-2
    for q in ("R", "V"):
        np.testing.assert_allclose(ra.experiments["s:accel.bias"].cov_axis[q][-1],
                                   ratio * r0.experiments["s:accel.bias"].cov_axis[q][-1], rtol=1e-9)
    # The residual scale factor is switched on (Table 1 has none: its row is zero uncalibrated).
    assert ra.experiments["s:accel.scale_factor"].cov_axis["R"][-1] > 0 == r0.experiments["s:accel.scale_factor"].cov_axis["R"][-1]


def test_resolved_study_keeps_the_calibration_and_reruns_bit_for_bit(tmp_path, capsys):
    (tmp_path / "plan.toml").write_text(PLAN_FILE)
    src = tmp_path / "study.toml"
    src.write_text(HEAD + TABLE1 + '[sensors.s.calibration]\nplan = "plan.toml"\ndwell = "20 s"\n' + TAIL)
    a, b = tmp_path / "a", tmp_path / "b"
    rc, _out, err = _run_cli(capsys, "study", src, "--out", a, "--no-progress")
    assert rc == 0, err[-2000:]
    text = (a / "resolved.toml").read_text(encoding="utf-8")
    res = study.resolve(study.loads(text))
    # The set's own fields stay those of the IMU as it comes; the calibration is kept (plan file absolute).
    assert res["sensors"]["s"]["calibration"] == {"plan": str((tmp_path / "plan.toml").resolve()), "dwell": 20.0}
    assert res["sensors"]["s"]["accel"]["bias_sigma"] == sins.accel_ce1940(0.005).bias_sigma.tolist()
    assert study.resolve(study.loads(study.to_toml(res))) == res
    rc, _out, err = _run_cli(capsys, "study", a / "resolved.toml", "--out", b, "--no-progress")
    assert rc == 0, err[-2000:]
    for name in ("experiments.csv", "comparison.csv"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


BAD = [
    ({"plan": "seven"}, "sensors.s.calibration.plan", "expected one of 'six', 'twelve', 'eighteen' or a plan file"),
    ({"plan": "sixx"}, "sensors.s.calibration.plan", "did you mean 'six'?"),
    ({"dwell": "60 s"}, "sensors.s.calibration.plan", "missing"),
    ({"plan": 6}, "sensors.s.calibration.plan", "expected a string"),
    ({"plan": "six", "dwell": "-1 s"}, "sensors.s.calibration.dwell", "expected a time > 0"),
    ({"plan": "six", "dwell": "60 m"}, "sensors.s.calibration.dwell", 'expected a time like "60 s"'),
    ({"plan": "six", "dwell": "0.0123 s"}, "sensors.s.calibration.dwell", "not a whole number of samples"),
    ({"plan": "six", "turns": 3}, "sensors.s.calibration.turns", "unknown key"),
    ({"plan": "nope.toml"}, "sensors.s.calibration.plan", "cannot read the plan file"),
    ({"plan": "bad.toml"}, "sensors.s.calibration.plan", "positions[0].roll: unknown key"),
    ("six", "sensors.s.calibration", "expected a table"),
]


@pytest.mark.parametrize("value, path, words", BAD, ids=[f"{b[1]}-{i}" for i, b in enumerate(BAD)])
def test_bad_calibration_is_refused_by_key(value, path, words, tmp_path):
    (tmp_path / "bad.toml").write_text('[[positions]]\nroll = 0\neuler_deg = [0, 0, 0]\ndwell = 1\n')
    raw = _with_set({"preset": "paper_table1", "calibration": value})
    with pytest.raises(study.StudyError) as info:
        study.resolve(raw, base=tmp_path)
    msg = str(info.value)
    assert msg.startswith(path + ":"), msg
    assert words in msg, msg


def test_bad_calibration_cli_one_line_exit_2_nothing_written(tmp_path, capsys):
    src = tmp_path / "study.toml"
    src.write_text(HEAD + TABLE1 + '[sensors.s.calibration]\nplan = "six"\ndwell = "0 s"\n' + TAIL)
    rc, out, err = _run_cli(capsys, "study", src, "--out", tmp_path / "out", "--no-progress")
    assert rc == 2
    assert err.strip().count("\n") == 0 and "sensors.s.calibration.dwell: expected a time > 0" in err, err
    assert not (tmp_path / "out").exists()


def test_paper_outputs_refuse_a_calibrated_paper_set():
    raw = study.load(study.bundled("paper.toml"))
    raw["sensors"]["paper"]["calibration"] = {"plan": "six"}
    with pytest.raises(study.StudyError, match=r"^sensors\.paper\.calibration: not with output\.paper"):
        study.resolve(raw)
