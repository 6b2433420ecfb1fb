"""sins.aided / ``python -m sins replay --gnss``: the GNSS-aided filter and the RTS smoother on a
synthetic recorded log whose truth is known exactly (sins.replay.circle_log: a vehicle driving east
on a circle of latitude at 20 m/s, exact increments), corrupted with known constant biases and
white noise drawn at the levels the filter is told, and GNSS fixes simulated from the truth with
known noise (1 m per axis, 1 Hz). Filter model = truth model, so the filter's σ must bound its
error (checked against binomial counts), the observable bias must converge to the injected one
within its σ, the coasting drift through an outage must stay inside its σ, and the smoother must
beat the filter inside the outage (RTS: P^s ≤ P⁺). Bad input: one ValueError naming the line and
field, exit 2 and nothing written from the command."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from sins import _core
from sins.aided import aided_replay
from sins.replay import circle_log

RATE = 100.0            # IMU [Hz]
DURATION = 200.0        # [s]
OUTAGE = (120.0, 140.0)  # [s]: 20 s of coasting
SIG_FIX = 1.0           # GNSS 1σ per N, E, D [m]
ARW = 2.9e-5            # gyro white noise N_g [rad/√s] (0.1 deg/√h)
VRW = 4.9e-4            # accelerometer white noise N_a [m/s/√s] (50 µg/√Hz)
B_G = np.array([3e-5, -2e-5, 4e-5])    # injected gyro bias [rad/s] (≈ 6, 4, 8 deg/h)
B_A = np.array([2e-3, -1e-3, 3e-3])    # injected accelerometer bias [m/s²]
SIG_BG, SIG_BA = 5e-5, 5e-3            # the filter's turn-on bias σ (covers the injected ones)
IMU_MODEL = {"gyro": {"white_noise_density": [ARW] * 3, "bias_sigma": [SIG_BG] * 3},
             "accel": {"white_noise_density": [VRW] * 3, "bias_sigma": [SIG_BA] * 3}}


def _ecef(lat_deg, lon_deg, h):
    return _core.ecef_from_geodetic(np.radians(lat_deg), np.radians(lon_deg), np.asarray(h, dtype=float))


def _ned_error(lat_deg, lon_deg, h, lat_t, lon_t, h_t):
    """Position error (estimate − truth) in the truth's NED axes [m]."""
    d = _ecef(lat_deg, lon_deg, h) - _ecef(lat_t, lon_t, h_t)
    C = _core.ecef_from_ned_matrix(np.radians(lat_t), np.radians(lon_t))
    return np.einsum("kji,kj->ki", C, d)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    d = tmp_path_factory.mktemp("aided")
    c = circle_log(duration_s=DURATION, rate_hz=RATE, speed_mps=20.0)
    log, truth = dict(c["log"]), c["truth"]
    rng = np.random.default_rng(7)
    dt = 1.0 / RATE
    n = len(log["t"])
    for i, ax in enumerate("xyz"):  # increments: bias·dt + white noise N·√dt per sample
        log[f"dtheta_{ax}"] = log[f"dtheta_{ax}"] + B_G[i] * dt + ARW * math.sqrt(dt) * rng.standard_normal(n)
        log[f"dv_{ax}"] = log[f"dv_{ax}"] + B_A[i] * dt + VRW * math.sqrt(dt) * rng.standard_normal(n)
    # 1 Hz fixes from the truth, noise drawn in NED at σ = SIG_FIX.
    k = np.arange(0, n, int(RATE))[1:]
    r_E = _ecef(truth["lat_deg"][k], truth["lon_deg"][k], truth["height_m"][k])
    C = _core.ecef_from_ned_matrix(np.radians(truth["lat_deg"][k]), np.radians(truth["lon_deg"][k]))
    r_E = r_E + np.einsum("kij,kj->ki", C, SIG_FIX * rng.standard_normal((len(k), 3)))
    g = _core.geodetic_from_ecef(r_E)
    rows = np.column_stack([truth["t"][k], np.degrees(g["lat"]), np.degrees(g["lon"]), g["height"],
                            np.full((len(k), 3), SIG_FIX)])
    gnss = d / "fixes.csv"
    np.savetxt(gnss, rows, delimiter=",", fmt="%.12f", comments="",
               header="t,lat_deg,lon_deg,height_m,sigma_n_m,sigma_e_m,sigma_d_m")
    ini = c["initial"]
    res = aided_replay(log, gnss, ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"], ini["rpy_deg"],
                       imu_model=IMU_MODEL, sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0,
                       outages=[OUTAGE], smooth=True, output_rate=10.0)
    si = res["sample_index"]
    err = _ned_error(res["lat_deg"], res["lon_deg"], res["height_m"], truth["lat_deg"][si], truth["lon_deg"][si],
                     truth["height_m"][si])
    sm = res["smoothed"]
    err_s = _ned_error(sm["lat_deg"], sm["lon_deg"], sm["height_m"], truth["lat_deg"][si], truth["lon_deg"][si],
                       truth["height_m"][si])
    return {"dir": d, "log": log, "truth": truth, "gnss": gnss, "res": res, "err": err, "err_s": err_s, "ini": ini}


def test_fix_outcomes(case):
    r = case["res"]
    f = r["fixes"]
    held = (f["t"] >= OUTAGE[0]) & (f["t"] < OUTAGE[1])
    # Every fix outside the outage applied (a correct fix fails the 1e-4 gate once in 1e4: with 180
    # fixes, P(any rejection) ≈ 1.8 %; the realization is fixed by the seed), the 20 inside held out.
    assert np.all(f["outcome"][held] == "held_out") and held.sum() == 20
    assert np.all(f["outcome"][~held] == "applied")
    # Applied fixes: NIS ~ χ²_3; its mean over 179 fixes within the 1e-4 two-sided band of the mean
    # of 179 χ²_3 draws (χ²_{537}/179).
    nis = f["nis"][~held]
    m = len(nis)
    lo, hi = stats.chi2.ppf([5e-5, 1 - 5e-5], 3 * m) / m
    assert lo < nis.mean() < hi, (nis.mean(), lo, hi)
    assert np.all(np.isfinite(r["R_B"])) and np.all(np.isfinite(r["sigma_r_ned"]))


def test_position_error_inside_sigma_with_gnss(case):
    r, err = case["res"], case["err"]
    t = r["t"]
    on = r["updated"]  # the rows of the applied fixes
    sig = r["sigma_r_ned"][on]
    z = np.abs(err[on]) / sig
    n = z.size
    # Consistent filter: P(|e| > 3σ) = 0.0027 per axis and fix; the count of exceedances is bounded
    # by the binomial quantile 1 − 1e-4 (the fixes' errors are treated as independent: the
    # filtered error at 1 Hz decorrelates within a few fixes at these noise levels).
    k_max = stats.binom.ppf(1 - 1e-4, n, 2 * stats.norm.sf(3.0))
    assert np.sum(z > 3.0) <= k_max, (np.sum(z > 3.0), k_max, z.max())
    # And the σ is the GNSS-limited one, not a loose bound: below the fix σ after the first 20 s.
    assert np.all(sig[t[on] > 20.0] < SIG_FIX)


def test_vertical_accel_bias_converges(case):
    r = case["res"]
    # Level, heading east: body z is down, the accelerometer's z bias is observable from the
    # height fixes (the horizontal ones trade against tilt on this trajectory). At the end it is
    # within 3σ of the injected value and its σ has fallen well below the prior.
    b, s = r["accel_bias_S"][-1, 2], r["sigma_accel_bias_S"][-1, 2]
    assert abs(b - B_A[2]) <= 3.0 * s, (b, B_A[2], s)
    assert s < 0.05 * SIG_BA, s


def test_outage_drift_inside_sigma(case):
    r, err = case["res"], case["err"]
    t = r["t"]
    inside = (t > OUTAGE[0]) & (t < OUTAGE[1])
    sig = r["sigma_r_ned"][inside]
    # Coasting: every output row of the outage within 4σ per axis (P(|e| > 4σ) = 6e-5 per value,
    # and the 20 s of rows are one or two independent draws of the drift).
    assert np.all(np.abs(err[inside]) <= 4.0 * sig), np.max(np.abs(err[inside]) / sig)
    # σ grows while coasting (the outage is seen by the filter at all).
    assert r["sigma_r_ned"][inside][-1, 0] > 2.0 * r["sigma_r_ned"][inside][0, 0]


def test_smoother_beats_filter_in_outage(case):
    r, err, err_s = case["res"], case["err"], case["err_s"]
    sm = r["smoothed"]
    t = r["t"]
    inside = (t > OUTAGE[0]) & (t < OUTAGE[1])
    # RTS theory: P^s ≤ P⁺ at every row; strictly smaller inside the outage (fixes after it).
    assert np.all(sm["sigma_r_ned"][inside] < r["sigma_r_ned"][inside])
    # The smoothed horizontal error over the outage smaller than the filtered one (RMS), and inside
    # its own σ (4σ per axis).
    h = lambda e: np.sqrt(np.mean(e[inside, 0] ** 2 + e[inside, 1] ** 2))
    assert h(err_s) < h(err), (h(err_s), h(err))
    assert np.all(np.abs(err_s[inside]) <= 4.0 * sm["sigma_r_ned"][inside])
    # The last row is the filtered one (δx^s_N = 0).
    assert np.allclose(sm["R_B"][-1], r["R_B"][-1], rtol=0, atol=1e-9)


def test_smoothed_constant_bias_is_the_final_estimate(case):
    # A random constant without process noise (the accelerometer bias here: no random walk, no
    # Gauss–Markov term in the model): the smoothed estimate at every time is the final filtered
    # one, with the final σ (linear RTS theory, E[b | all fixes] is one value). A sign error in the
    # recursion (δx^s = C(δx^s + δx̂)) or a Φ on the wrong side breaks it at t = 0, where the
    # filtered estimate is still 0. Tolerance: 1e-3 of the final σ (the reset Jacobian's neglected
    # second-order term and round-off in the 2000-row recursion stay far below it).
    r = case["res"]
    sm = r["smoothed"]
    s_end = r["sigma_accel_bias_S"][-1]
    assert np.all(np.abs(sm["accel_bias_S"] - r["accel_bias_S"][-1]) <= 1e-3 * s_end)
    assert np.allclose(sm["sigma_accel_bias_S"], s_end, rtol=1e-3, atol=0)


def _antenna_fixes(case, path, offset_ned, n=100, seed=3):
    """1 Hz fixes of a point offset_ned [m] from the IMU (NED), with N(0, 1 m²) per axis."""
    tr = case["truth"]
    k = np.arange(100, 100 * (n + 1), 100)
    r_E = _ecef(tr["lat_deg"][k], tr["lon_deg"][k], tr["height_m"][k])
    C = _core.ecef_from_ned_matrix(np.radians(tr["lat_deg"][k]), np.radians(tr["lon_deg"][k]))
    noise = np.random.default_rng(seed).standard_normal((len(k), 3))
    r_E = r_E + np.einsum("kij,kj->ki", C, np.asarray(offset_ned) + SIG_FIX * noise)
    g = _core.geodetic_from_ecef(r_E)
    rows = np.column_stack([tr["t"][k], np.degrees(g["lat"]), np.degrees(g["lon"]), g["height"], np.ones((len(k), 3))])
    np.savetxt(path, rows, delimiter=",", fmt="%.12f", comments="",
               header="t,lat_deg,lon_deg,height_m,sigma_n_m,sigma_e_m,sigma_d_m")
    return path


def test_lever_arm_is_applied(case, tmp_path):
    # Antenna at l_S = (3.0, 1.5, -2.0) m in body axes; heading east, level: body x = east, y = south,
    # z = down, so the antenna sits at NED (−1.5, 3.0, −2.0) from the IMU. At constant attitude
    # the fixes cannot tell a lever arm from a position offset (NIS stays χ²_3 either way), so the
    # check is on the IMU's position: with the lever arm its error at the last fix is inside 3σ per
    # axis; without it the solution is the antenna's, off by the offset (inside 3σ of it), which
    # σ (0.39 m E, 0.29 m D) excludes from zero on the east and down axes (4.7σ and 3.8σ beyond
    # the 3σ line).
    lever, off = (3.0, 1.5, -2.0), np.array([-1.5, 3.0, -2.0])
    p = _antenna_fixes(case, tmp_path / "ant.csv", off)
    kw = dict(sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0)
    tr = case["truth"]

    def last_error(r):
        k = np.flatnonzero(r["updated"])[-1]
        si = r["sample_index"][k:k + 1]
        e = _ned_error(r["lat_deg"][k:k + 1], r["lon_deg"][k:k + 1], r["height_m"][k:k + 1], tr["lat_deg"][si],
                       tr["lon_deg"][si], tr["height_m"][si])[0]
        return e, r["sigma_r_ned"][k]

    e, s = last_error(_run(case, p, lever_arm=lever, **kw))
    assert np.all(np.abs(e) <= 3.0 * s), (e, s)
    e, s = last_error(_run(case, p, **kw))
    assert np.all(np.abs(e - off) <= 3.0 * s), (e, s)
    assert np.all(np.abs(e[1:]) > 3.0 * s[1:]), (e, s)
    # The 18-state build (lever arm estimated from a 0.5 m prior around the true one): runs with
    # its own σ, which the fixes cannot raise above the prior.
    est = _run(case, p, lever_arm=lever, sigma_lever_arm=0.5, **kw)
    assert est["n_states"] == 18
    assert np.all(est["sigma_lever_arm_S"][-1] <= 0.5 + 1e-12)
    assert np.all(np.abs(est["lever_arm_S"][-1] - lever) <= 3.0 * est["sigma_lever_arm_S"][-1])


def test_scale_factor_layout_with_zero_prior_is_the_15_state_filter(case):
    # scale_factors=True runs ErrorState21. With a zero scale-factor prior (the IMU model's
    # scale_factor_sigma = 0) its scale-factor rows and columns of P stay zero, so its gains, and so
    # the whole solution, are the 15-state filter's: the same numbers up to the round-off of the
    # larger products (1e-9 relative on positions of 6.4e6 m, the errors being metres: 1e-6 m; 1e-12
    # relative on the bias σ). Its extra outputs: P_last (21, 21) whose diagonal is the last row's σ².
    c, ini = case, case["ini"]
    kw = dict(imu_model=IMU_MODEL, sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0)
    a = aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], **kw)
    b = aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], scale_factors=True, **kw)
    assert a["n_states"] == 15 and b["n_states"] == 21 and b["P_last"].shape == (21, 21)
    assert np.max(np.abs(b["R_B"] - a["R_B"])) < 1e-6
    assert np.allclose(b["sigma_accel_bias_S"], a["sigma_accel_bias_S"], rtol=1e-12, atol=0)
    assert np.all(b["sigma_gyro_scale_S"] == 0) and np.all(b["accel_scale_S"] == 0) and np.all(a["gyro_scale_S"] == 0)
    d = np.sqrt(np.diag(b["P_last"]))
    assert np.array_equal(d[9:12], b["sigma_gyro_bias_S"][-1]) and np.array_equal(d[12:15], b["sigma_accel_bias_S"][-1])
    with pytest.raises(ValueError, match="scale_factors"):
        aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], scale_factors=True, sigma_lever_arm=0.1, **kw)
    with pytest.raises(TypeError, match="scale_factors"):
        aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], scale_factors=1, **kw)
    # misalignment=True runs ErrorState33; with the IMU model's zero misalignment prior the same
    # solution again (the compensation through (I + diag(k̂) + M̂)⁻¹, k̂ = M̂ = 0: round-off only).
    m = aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], misalignment=True, **kw)
    assert m["n_states"] == 33 and m["P_last"].shape == (33, 33) and m["gyro_misalignment_S"].shape[1] == 6
    assert np.max(np.abs(m["R_B"] - a["R_B"])) < 1e-6
    assert np.all(m["sigma_accel_misalignment_S"] == 0) and np.all(m["gyro_misalignment_S"] == 0)
    with pytest.raises(ValueError, match="misalignment"):
        aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], misalignment=True, sigma_lever_arm=0.1, **kw)
    with pytest.raises(TypeError, match="misalignment"):
        aided_replay(c["log"], c["gnss"], ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                     ini["rpy_deg"], misalignment="yes", **kw)


def test_rates_log(case, tmp_path):
    # The rate form (one RK4 step per row pair, every row an update instant) on the exact rates of
    # the same circle with 1 Hz fixes: the error at the fix rows inside 3σ per axis (0.27 % per
    # value: the count bounded by the binomial 1 − 1e-4 quantile, as for increments).
    c = circle_log(duration_s=60.0, rate_hz=RATE, speed_mps=20.0, input="rates")
    tr = c["truth"]
    p = _write_fixes(tmp_path / "f.csv", _good_rows({"truth": tr}, n=59))
    ini = c["initial"]
    r = aided_replay(c["log"], p, ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"], ini["rpy_deg"],
                     imu_model=IMU_MODEL, input="rates", sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0)
    assert len(r["t"]) == len(tr["t"]) and r["counts"]["applied"] == 59
    on = r["updated"]
    si = r["sample_index"][on]
    e = _ned_error(r["lat_deg"][on], r["lon_deg"][on], r["height_m"][on], tr["lat_deg"][si], tr["lon_deg"][si],
                   tr["height_m"][si])
    z = np.abs(e) / r["sigma_r_ned"][on]
    assert np.sum(z > 3.0) <= stats.binom.ppf(1 - 1e-4, z.size, 2 * stats.norm.sf(3.0)), z.max()


def test_velocity_fixes(case, tmp_path):
    # Position + velocity fixes (the truth's, exact, reported σ 1 m and 0.05 m/s): 6-dimensional
    # updates. An exact fix with a σ that over-bounds its (zero) error gives NIS below χ²_6 on
    # average, so only the upper side is a test: the mean of 59 fixes (after the first) below the
    # 1 − 1e-4 quantile of χ²_{6·59}/59.
    tr = case["truth"]
    k = np.arange(100, 6001, 100)
    rows = np.column_stack([tr["t"][k], tr["lat_deg"][k], tr["lon_deg"][k], tr["height_m"][k], np.ones((len(k), 3)),
                            tr["v_ned"][k], np.full((len(k), 3), 0.05)])
    p = tmp_path / "pv.csv"
    np.savetxt(p, rows, delimiter=",", fmt="%.12f", comments="",
               header="t,lat_deg,lon_deg,height_m,sigma_n_m,sigma_e_m,sigma_d_m,v_n,v_e,v_d,sigma_vn,sigma_ve,sigma_vd")
    r = _run(case, p, sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0)
    f = r["fixes"]
    assert np.all(f["dim"] == 6) and r["counts"]["applied"] == len(k)
    assert np.all(f["sigma"][:, 3:] > 0)
    nis = f["nis"][1:]
    hi = stats.chi2.ppf(1 - 1e-4, 6 * len(nis)) / len(nis)
    assert nis.mean() < hi, nis.mean()
    # The velocity rows carry information: without them (use_velocity=False) the velocity σ at the
    # last fix is larger on every axis (measured 0.019, 0.011, 0.019 vs 0.060, 0.028, 0.060 m/s).
    r3 = _run(case, p, use_velocity=False, sigma_attitude_deg=0.05, sigma_velocity=0.1, sigma_position=2.0)
    assert np.all(r3["fixes"]["dim"] == 3)
    last = lambda x: x["sigma_V_B"][np.flatnonzero(x["updated"])[-1]]
    assert np.all(last(r) < last(r3)), (last(r), last(r3))


def test_smoother_memory_bound_refused(case):
    # 200 s at 10 Hz: 2001 rows + 180 fix rows of 3·15² + 15 doubles = 11.9 MB; a 1 MiB bound refuses
    # it before any work, naming output_rate.
    with pytest.raises(ValueError, match="output_rate.*max_smoother_bytes"):
        _run(case, case["gnss"], smooth=True, output_rate=10.0, max_smoother_bytes=2**20)


def _write_fixes(path, rows, header="t,lat_deg,lon_deg,height_m,sigma_n_m,sigma_e_m,sigma_d_m"):
    path.write_text(header + "\n" + "\n".join(",".join(str(x) for x in r) for r in rows) + "\n")
    return path


def _good_rows(case, n=30):
    tr = case["truth"]
    k = np.arange(100, 100 * (n + 1), 100)
    return [[float(tr["t"][i]), float(tr["lat_deg"][i]), float(tr["lon_deg"][i]), float(tr["height_m"][i]), 1.0, 1.0,
             1.0] for i in k]


def _run(case, gnss, **kw):
    ini = case["ini"]
    return aided_replay(case["log"], gnss, ini["lat_deg"], ini["lon_deg"], ini["height_m"], ini["v_ned"],
                        ini["rpy_deg"], imu_model=IMU_MODEL, **kw)


@pytest.mark.parametrize("edit, line, field", [
    (lambda r: r[4].__setitem__(3, float("nan")), 6, "height_m"),
    (lambda r: r[6].__setitem__(0, r[5][0] - 0.5), 8, "t"),
    (lambda r: r[2].__setitem__(5, 0.0), 4, "sigma_e_m"),
    (lambda r: r[-1].__setitem__(0, DURATION + 5.0), 31, "t"),
])
def test_bad_fix_file_names_line_and_field(case, tmp_path, edit, line, field):
    rows = _good_rows(case)
    edit(rows)
    p = _write_fixes(tmp_path / "bad.csv", rows)
    with pytest.raises(ValueError) as e:
        _run(case, p)
    msg = str(e.value)
    assert f"bad.csv:{line}:" in msg and f"field {field}" in msg, msg


def test_missing_sigma_needs_gnss_sigma(case, tmp_path):
    rows = [r[:4] for r in _good_rows(case)]
    p = _write_fixes(tmp_path / "nosig.csv", rows, header="t,lat_deg,lon_deg,height_m")
    with pytest.raises(ValueError, match="gnss_sigma"):
        _run(case, p)
    r = _run(case, p, gnss_sigma=1.0)  # given: runs
    assert r["counts"]["applied"] == 30


def test_diverging_filter_stops_with_the_line(case, tmp_path):
    # From fix 10 on the fixes jump 500 m north (σ 1 m): every later one fails the gate; the 10th
    # rejection in a row (fix index 9 + 9 = 18: file line 20, after the header) stops the run.
    rows = _good_rows(case)
    for r in rows[9:]:
        r[1] += 500.0 / 111_000.0
    p = _write_fixes(tmp_path / "jump.csv", rows)
    with pytest.raises(ValueError) as e:
        _run(case, p)
    msg = str(e.value)
    assert "jump.csv:20:" in msg and "rejected" in msg and "diverges" in msg, msg


SENSOR_SET_TOML = """
# one sensor set as a study file writes it (docs/studies.md): datasheet values in datasheet units
[sensors.tuned]
sample_period = "10 ms"
[sensors.tuned.gyro]
arw = "0.1 deg/sqrt(h)"
bias = "10 deg/h"
[sensors.tuned.accel]
vrw = "50 ug/sqrt(Hz)"
bias = "0.5 mg"
"""


def test_command_writes_outputs_and_refuses_bad_input(case, tmp_path, capsys):
    from sins.commands import main
    from sins.replay import write_imu_csv

    imu = write_imu_csv(tmp_path / "imu.csv", case["log"])
    model = tmp_path / "imu.toml"
    model.write_text(SENSOR_SET_TOML)
    ini = case["ini"]
    base = ["replay", "--imu", str(imu), "--lat", str(ini["lat_deg"]), "--lon", str(ini["lon_deg"]), "--height",
            str(ini["height_m"]), "--v-ned", "0,20,0", "--rpy", "0,0,90", "--imu-model", str(model),
            "--sigma-attitude", "0.05", "--sigma-velocity", "0.1", "--sigma-position", "2"]
    out = tmp_path / "run.npz"
    assert main(base + ["--gnss", str(case["gnss"]), "--outage", f"{OUTAGE[0]},{OUTAGE[1]}", "--smooth",
                        "--out", str(out)]) == 0, capsys.readouterr().err
    for suffix in ("_solution.csv", "_smoothed.csv", "_innovations.csv", "_aided.png"):
        assert (tmp_path / f"run{suffix}").is_file(), suffix
    # The TOML's datasheet values reached the filter in SI: the initial accelerometer-bias σ is
    # 0.5 mg = 0.5e-3 · 9.80665 m/s² (sins.sensors' g), the first row of the solution CSV.
    import csv
    with open(tmp_path / "run_solution.csv") as fh:
        row0 = next(csv.DictReader(fh))
    assert abs(float(row0["sigma_accel_bias_x_m_s2"]) - 0.5e-3 * 9.80665) < 1e-12
    z = np.load(out)
    assert "smoothed_R_B" in z.files and np.all(np.isfinite(z["smoothed_R_B"]))
    capsys.readouterr()
    # Bad input: one line, exit 2, nothing written.
    rows = _good_rows(case)
    rows[4][3] = float("nan")
    bad = _write_fixes(tmp_path / "bad.csv", rows)
    out2 = tmp_path / "bad_run.npz"
    assert main(base + ["--gnss", str(bad), "--out", str(out2)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.csv:6:" in err[0] and "height_m" in err[0], err
    assert not list(tmp_path.glob("bad_run*"))
    # --imu-model missing with --gnss, and a sensor-set key misspelt: named.
    assert main([a for a in base if a not in ("--imu-model", str(model))] + ["--gnss", str(case["gnss"]), "--out",
                                                                              str(out2)]) == 2
    assert "--imu-model" in capsys.readouterr().err
    model.write_text(SENSOR_SET_TOML.replace("bias = \"0.5 mg\"", "bais = \"0.5 mg\""))
    assert main(base + ["--gnss", str(case["gnss"]), "--out", str(out2)]) == 2
    assert "sensors.tuned.accel" in capsys.readouterr().err
    assert not list(tmp_path.glob("bad_run*"))
