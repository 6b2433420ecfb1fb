"""sins.calibration's systematic route: continuous rotation sequences as exact truth (closed forms,
quadrature, continuity), the 21-state aided filter with zero-velocity / known-position updates
(round trip, NEES against its χ² band, the static plan's unobservable scale factors, the filter
against the least-squares route), the residual sensor set and the bad inputs (docs/calibration.md §10)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

import sins
from sins import calibration as cal

DT = 0.01
SITE = cal.Site(math.radians(45.0))
W_E = float(sins.wgs84["omega"])


# ---- truth of continuous sequences ------------------------------------------------------------------

def test_continuous_rotation_is_continuous_and_whole_turns_integrate_in_closed_form():
    rate = math.radians(20.0)
    plan = cal.continuous_rotation(rate)
    cal.check_continuous(plan)          # every segment starts where the one before ends (to 1e-9 rad)
    # whole turns, ±90° about x: the sequence ends where it started (the chain of segment ends)
    assert np.max(np.abs(cal.segment_end(plan.segments[-1]) - plan.segments[0].C_N_S)) < 1e-12
    tr = cal.plan_truth(plan, SITE, DT)
    edges = np.concatenate([[0], np.cumsum(tr["counts"])])
    w_N = SITE.omega_ie_N
    for p in (0, 1, 3):                 # the whole-turn segments about x, y, z
        seg = plan.segments[p]
        a_S = seg.C_N_S.T @ seg.axis_N
        # closed form: ∫ω_S dt = a_S·(2π + T·(u_N·ω_ie_N)) (over whole turns the Earth rate's part
        # across the axis averages out); round-off of the half-angle sums ~1e-16·2π per sample
        want = a_S * (2 * math.pi + seg.duration * (seg.axis_N @ w_N))
        got = tr["dtheta_S"][edges[p]:edges[p + 1]].sum(axis=0)
        assert np.max(np.abs(got - want)) < 1e-12, (p, got - want)
        # the accelerometers see gravity turned about the axis: over a whole turn the mean f_S is the
        # part of f_N along the axis (here ~0: a horizontal axis; |f_N|·4.7e-9 rad off vertical)
        mean_f = tr["dv_S"][edges[p]:edges[p + 1]].sum(axis=0) / seg.duration
        assert np.max(np.abs(mean_f - a_S * (seg.axis_N @ SITE.f_N))) < 1e-12
    # at rest on the table's centre |f_S| = g and |ω_S − Ω·u_S| = Ω_E at every sample (rtol: round-off)
    spin = np.concatenate([np.tile(s.C_N_S.T @ s.axis_N * s.rate, (n, 1)) for s, n in zip(plan.segments, tr["counts"])])
    assert np.allclose(np.linalg.norm(tr["f_S"], axis=1), SITE.gravity, rtol=1e-14, atol=0)
    assert np.allclose(np.linalg.norm(tr["omega_S"] - spin, axis=1), W_E, rtol=1e-12, atol=0)


def test_sequence_truth_is_continuous_across_segments_and_matches_quadrature():
    rate = math.radians(30.0)
    plan = cal.six_position_sequence(2.0, rate)
    tr = cal.plan_truth(plan, SITE, DT)
    edges = np.cumsum(tr["counts"])[:-1]
    # f_S at the first sample of segment p+1 against the end of segment p: the rates are sampled at
    # t_k, so the step between consecutive samples is ≤ |ḟ_S|·dt = g·Ω·dt when the attitude is
    # continuous (an instantaneous turn, as six_position's, would jump by up to 2g)
    step = np.linalg.norm(tr["f_S"][edges] - tr["f_S"][edges - 1], axis=1)
    assert np.all(step <= SITE.gravity * rate * DT * (1 + 1e-9)), step
    # the increments against Simpson's rule of the rates sampled at dt/4 (error (dt/4)⁴|f⁗|/180 ~ 1e-15,
    # below round-off); the last coarse sample of each segment needs the rate after its end: skipped
    fine = cal.plan_truth(plan, SITE, DT / 4)
    h = DT / 4
    for key_inc, key_rate, size in (("dtheta_S", "omega_S", DT * rate), ("dv_S", "f_S", DT * 9.81)):
        c0 = f0 = 0
        worst = 0.0
        for n in tr["counts"]:
            r = fine[key_rate][f0:f0 + 4 * n]
            j = np.arange(n - 1) * 4
            simpson = h / 3 * (r[j] + 4 * r[j + 1] + 2 * r[j + 2] + 4 * r[j + 3] + r[j + 4])
            worst = max(worst, float(np.max(np.abs(tr[key_inc][c0:c0 + n - 1] - simpson))))
            c0, f0 = c0 + n, f0 + 4 * n
        assert worst <= 1e-13 * size, (key_inc, worst)
    # the positions: z down, z up, x down, x up, y down, y up (the accelerometer of the axis down reads −g)
    up_S = np.array([s.C_N_S.T @ np.array([0.0, 0.0, -1.0]) for s in plan.segments if s.rate == 0.0])
    want = np.array([[0, 0, -1], [0, 0, 1], [-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]], dtype=float)
    assert np.allclose(up_S, want, atol=1e-15)


def test_rotation_sequence_bad_input():
    with pytest.raises(ValueError, match="rate"):
        cal.rotation_sequence([("x", 1.0)], 0.0)
    with pytest.raises(ValueError, match=r"turns\[0\].axis"):
        cal.rotation_sequence([("w", 1.0)], 1.0)
    with pytest.raises(ValueError, match=r"turns\[1\].angle"):
        cal.rotation_sequence([("x", 1.0), ("y", 0.0)], 1.0)
    with pytest.raises(ValueError, match=r"dwell_s\[1\]"):
        cal.rotation_sequence([("x", 1.0)], 1.0, [1.0, -1.0])
    with pytest.raises(ValueError, match="plan: segment 1"):
        cal.check_continuous(cal.six_position(1.0))


# ---- the systematic calibration (the 21-state filter at rest) --------------------------------------

RATE = math.radians(10.0)
SIG_BG, SIG_BA, SIG_K = math.radians(1.0) / 3600, 1e-3 * 9.80665, 1e-4   # priors: 1 deg/h, 1 mg, 100 ppm
N_G, N_A = math.radians(0.01) / 60, 50e-6 * 9.80665                      # 0.01 deg/√h, 50 µg/√Hz


def sensors(noise: float = 1.0):
    """A navigation-grade pair: turn-on biases and scale factors drawn per run, white noise (scaled
    by ``noise``); no misalignment (the 21-state filter has no such state), no random walk."""
    g, a = sins.SensorErrorParams(), sins.SensorErrorParams()
    g.bias_sigma, g.white_noise_density, g.scale_factor_sigma = [SIG_BG] * 3, [noise * N_G] * 3, [SIG_K] * 3
    a.bias_sigma, a.white_noise_density, a.scale_factor_sigma = [SIG_BA] * 3, [noise * N_A] * 3, [SIG_K] * 3
    return g, a


def test_round_trip_recovers_injected_biases_and_scale_factors():
    # Noise at 1e-3 of the nominal, a known attitude (σ 1e-5 rad), fixed scale factors added to the
    # drawn ones: the filter's error must lie within 5σ of its own σ (its P over-bounds the error:
    # the updates are exact and the noise is what it is told) plus, on the accelerometer scale
    # factors, the single-sample velocity update's sculling residual: over a sample of a turn at Ω
    # the mechanization adds C·(Δv + ½Δθ×Δv) = C·(h·f − h³/12·(ω×)²f), a relative error (Ωh)²/12 of
    # the specific force turning in the body (6.3e-8 here; it scales as h², measured).
    dt = 0.005
    g, a = sensors(1e-3)
    g.scale_factor = [3e-5, -2e-5, 1e-5]
    a.scale_factor = [-1e-4, 2e-4, 3e-4]
    r = cal.systematic_calibration(cal.continuous_rotation(RATE), g, a, dt=dt, sigma_attitude=1e-5)
    assert r.fix_counts["applied"] == 1261 and r.fix_counts["rejected"] == 0   # 126 s at 10 Hz, t = 0 included
    err = r.vector() - r.true_vector()
    floor = np.zeros(12)
    floor[9:12] = (RATE * dt) ** 2 / 12
    assert np.all(np.abs(err) <= 5 * r.sigma + floor), (err, r.sigma)
    # and the test can fail: the tolerance is below 5 % of every injected value (of the prior σ where
    # the draw is smaller)
    truth = np.abs(r.true_vector())
    assert np.all(5 * r.sigma + floor < 0.05 * np.maximum(truth, r.prior_sigma))
    # the estimates land in the triads' own parameter order (PARAMETER_NAMES): bias, scale factor, M = 0
    assert np.array_equal(r.estimates["accel"].theta[3:6], r.estimates["accel"].scale_factor)
    assert not np.any(r.estimates["gyro"].estimated[6:])


def test_nees_of_40_realizations_inside_the_chi2_band():
    # 40 runs through the continuous rotation (126 s, dt 0.01 s: the sculling residual 2.5e-7 is 3 % of
    # the accelerometer scale factor's σ ~8e-6, a 0.1 % change of its NEES), each error normalised by
    # the filter's final P of its 12 sensor states. 13 statistics, family-wise α = 1e-3 (Bonferroni,
    # two-sided α/13 each): the joint NEES Σ eᵀP⁻¹e ~ χ²(12·40), and per state Σ (e/σ)² ~ χ²(40).
    # The updates are exact (σ 1 mm, 1 mm/s told), so the filter is conservative, but little (the next
    # test; told 10 µm, 1 µm/s instead, the mean NEES of 30 runs moved from 10.61 to 10.69, measured
    # once). Measured here: 488.8 in [367.1, 612.4]; per state 26.6-53.8 in [13.9, 85.5].
    g, a = sensors()
    plan = cal.continuous_rotation(RATE)
    runs = 40
    nees, z2 = 0.0, np.zeros(12)
    for k in range(runs):
        r = cal.systematic_calibration(plan, g, a, seed=5, realization=k, dt=0.01)
        e = r.vector() - r.true_vector()
        nees += float(e @ np.linalg.solve(r.covariance, e))
        z2 += (e / r.sigma) ** 2
    alpha = 1e-3 / 13
    lo, hi = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], 12 * runs)
    assert lo <= nees <= hi, (nees, lo, hi)
    lo, hi = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], runs)
    assert np.all((lo <= z2) & (z2 <= hi)), (z2, lo, hi)


def test_the_told_update_sigma_matters_little():
    # The velocity fixes of 1 mm/s at 10 Hz tell the filter far more about a constant acceleration
    # error over T = 126 s than the accelerometer noise does (f·T³/(12σ_v²) = 1.7e12 against T/N² = 5.2e8
    # [s²/m²]), so the sensor states' σ are set by the sensor noise: told 1 mm, 1 mm/s or 10 µm,
    # 1 µm/s, all twelve agree within 5 % (measured 0.1-3.3 %), the tighter never larger.
    g, a = sensors()
    plan = cal.continuous_rotation(RATE)
    loose = cal.systematic_calibration(plan, g, a, dt=0.01)
    tight = cal.systematic_calibration(plan, g, a, dt=0.01, sigma_position=1e-5, sigma_velocity=1e-6)
    ratio = loose.sigma / tight.sigma
    assert np.all((ratio >= 1 - 1e-6) & (ratio <= 1.05)), ratio


def test_static_plan_cannot_observe_the_scale_factors_a_rotation_can():
    # One level position for 120 s. A horizontal accelerometer reads f ≈ 0 and every gyro a constant
    # Earth rate, so b + k·x is all the data hold per axis: the σ of those scale factors stays at the
    # prior. Bound 1e-4 relative: the filter's regressor is the measured increment, noise of σ N√dt per
    # sample, worth ~1 per sample of information on k against the prior's 1/σ_k² = 1e8: a relative fall
    # ≤ ½·n·σ_k² = 6e-5 over n = 12000 samples (the Earth-rate part: ½(σ_k·Ω_E/σ_b)² = 1e-6).
    g, a = sensors()
    r = cal.systematic_calibration(cal.static_plan(np.eye(3), 120.0, "level"), g, a, dt=0.01)
    ratio = r.sigma / r.prior_sigma
    assert np.all(ratio[6:9] >= 1 - 1e-4), ratio[6:9]          # gyro scale factors, all three
    assert np.all(ratio[9:11] >= 1 - 1e-4), ratio[9:11]        # accelerometer x, y (horizontal)
    # the vertical accelerometer reads −g: b_z − g·k_z is known, so k_z falls to the closed form
    # 1/√(1 + (g·σ_k/σ_b)²) = 0.99503 (the sum's own σ N/√T = 4.5e-5 m/s² shifts it by ~1e-7)
    want = 1 / math.sqrt(1 + (SITE.gravity * SIG_K / SIG_BA) ** 2)
    assert abs(ratio[11] - want) <= 1e-4, (ratio[11], want)
    # turning each axis (continuous_rotation, 126 s) takes every scale factor's σ below 0.15 of its prior
    rot = cal.systematic_calibration(cal.continuous_rotation(RATE), g, a, dt=0.01)
    assert np.all(rot.sigma[6:] / rot.prior_sigma[6:] < 0.15), rot.sigma[6:] / rot.prior_sigma[6:]


def _attitude_known_bound(plan, dt, sensor, N):
    """σ of (bias, scale factor) per axis (3, 2) for an estimator that knows the attitude (the
    Cramér–Rao bound of x̃_i = b_i + (1 + k_i)·x_i(t) + white noise N, x_i(t) the exact truth of every
    sample): information Σ_k (1, x_i,k)ᵀ(1, x_i,k)·dt/N²."""
    tr = cal.plan_truth(plan, SITE, dt)
    x = tr["omega_S" if sensor == "gyro" else "f_S"]
    out = np.empty((3, 2))
    for i in range(3):
        H = np.column_stack([np.ones(len(x)), x[:, i]])
        out[i] = np.sqrt(np.diag(np.linalg.inv(H.T @ H * dt / N ** 2)))
    return out


def test_filter_against_the_least_squares_route():
    # The six positions joined by turns (six_position_sequence: 30 s each, turns at 10 deg/s; both
    # routes solve it). The least squares (residual_covariance, bias + scale factor) knows the table's
    # attitude; the filter does not (it starts 1 mrad off and integrates the gyros), so:
    #  * both are bounded below by the attitude-known Cramér–Rao bound (every sample's exact regressor):
    #    σ ≥ CRB (the filter's regressor is the measured increment: 1e-3 slack; the least squares' gyro σ
    #    equal it to 4e-8, their inversions' round-off: 1e-6 slack);
    #  * accelerometer scale factor: the tilt does not enter the vertical axis to first order, so the
    #    filter reaches the bound (≤ 1.02·CRB; measured 1.006-1.013) and beats the least squares of
    #    segment means (which loses the turns' varying regressor);
    #  * accelerometer bias: a horizontal axis' bias is one with the tilt, so the filter keeps at least
    #    the classic pair of the two vertical positions, N/√(2T), and the least squares all six, ~N/√(6T):
    #    LS ≤ KF ≤ N/√(2T) (the classic pair's scale factor N/(g√(2T)) bounds the KF's likewise);
    #  * gyros: seen only through the attitude they integrate, the filter's σ lie above the least
    #    squares' (measured 2.1-2.5x at 30 s dwells), below 3x.
    dt, T = 0.01, 30.0
    plan = cal.six_position_sequence(T, RATE)
    g, a = sensors()
    r = cal.systematic_calibration(plan, g, a, dt=dt)
    for sensor, p, N in (("gyro", g, N_G), ("accel", a, N_A)):
        kf = r.parameter_sigma(sensor)[:6].reshape(2, 3).T                # (3 axes, bias / scale factor)
        ls = cal.residual_covariance(plan, SITE, p, sensor, dt, ("bias", "scale_factor")).sigma[:6].reshape(2, 3).T
        crb = _attitude_known_bound(plan, dt, sensor, N)
        assert np.all(kf >= (1 - 1e-3) * crb), (sensor, kf / crb)
        assert np.all(ls >= (1 - 1e-6) * crb), (sensor, ls / crb)   # (gyros: equal to 4e-8; slack: round-off)
        if sensor == "accel":
            assert np.all(kf[:, 1] <= 1.02 * crb[:, 1]) and np.all(kf[:, 1] < ls[:, 1]), kf[:, 1] / crb[:, 1]
            assert np.all(ls[:, 0] <= kf[:, 0]) and np.all(kf[:, 0] <= N / math.sqrt(2 * T)), (kf[:, 0], ls[:, 0])
            assert np.all(kf[:, 1] <= N / (SITE.gravity * math.sqrt(2 * T)))
        else:
            assert np.all((kf > ls) & (kf < 3 * ls)), kf / ls


def test_calibrated_systematic_is_the_filter_sigma_with_the_misalignment_prior_kept():
    g, a = sensors()
    g.scale_factor = [1e-4, 0.0, 0.0]
    a.misalignment_sigma = 2e-5
    a.misalignment = [[0, 1e-5, 0], [0, 0, 0], [0, 0, 0]]
    plan = cal.continuous_rotation(RATE)
    r = cal.systematic_calibration(plan, g, a, dt=0.01)
    g2, a2 = cal.calibrated_systematic(g, a, plan, dt=0.01, result=r)
    assert np.array_equal(g2.bias_sigma, r.sigma[0:3]) and np.array_equal(a2.bias_sigma, r.sigma[3:6])
    assert np.array_equal(g2.scale_factor_sigma, r.sigma[6:9]) and np.array_equal(a2.scale_factor_sigma, r.sigma[9:12])
    assert np.all(g2.scale_factor == 0) and np.array_equal(g2.white_noise_density, g.white_noise_density)
    # not estimated by the 21-state filter: the misalignment keeps its prior (fixed part and σ)
    assert a2.misalignment_sigma == 2e-5 and np.array_equal(a2.misalignment, a.misalignment)
    # the fixed scale factor is part of the prior the filter starts from: √(k² + σ_k²)
    assert np.isclose(r.prior_sigma[6], math.hypot(1e-4, SIG_K), rtol=1e-15)
    # without result= it runs the filter itself (same seed: the same σ, bit for bit)
    g3, _ = cal.calibrated_systematic(g, a, plan, dt=0.01)
    assert np.array_equal(g3.bias_sigma, g2.bias_sigma)


def test_systematic_calibration_bad_input():
    g, a = sensors()
    plan = cal.continuous_rotation(RATE)
    with pytest.raises(ValueError, match="plan: .* zero duration"):
        cal.systematic_calibration(cal.Plan(()), g, a)
    with pytest.raises(ValueError, match="plan: .* zero duration"):
        cal.systematic_calibration(cal.Plan((cal.Segment(np.eye(3), 0.0),)), g, a)
    for bad in (0.0, -10.0, float("nan")):
        with pytest.raises(ValueError, match="fix_rate"):
            cal.systematic_calibration(plan, g, a, fix_rate=bad)
    with pytest.raises(ValueError, match="sigma_velocity"):
        cal.systematic_calibration(plan, g, a, sigma_velocity=0.0)
    with pytest.raises(ValueError, match="plan: segment 1"):
        cal.systematic_calibration(cal.six_position(10.0), g, a)
    with pytest.raises(TypeError, match="gyro"):
        cal.systematic_calibration(plan, "gyro", a)
    with pytest.raises(TypeError, match="result"):
        cal.calibrated_systematic(g, a, plan, result=object())
    r = cal.systematic_calibration(plan, g, a, dt=0.01)
    for kw in ({"plan": cal.continuous_rotation(2 * RATE), "dt": 0.01}, {"plan": plan, "dt": 0.005},
               {"plan": plan, "dt": 0.01, "fix_rate": 5.0}):
        with pytest.raises(ValueError, match="result: computed for"):
            cal.calibrated_systematic(g, a, result=r, **kw)


def test_command_method_kf_writes_the_library_result(tmp_path, capsys):
    # python -m sins calibrate --method kf: the rows and the residual set are the library's for the
    # same IMU (the Table 1 preset), plan, seed and realization, bit for bit (floats in their shortest
    # round-trip form in the TOML, 10 significant digits in the CSV).
    import csv
    import tomllib

    from sins.__main__ import main
    from sins.calibration_flight import systematic_rows
    from sins.commands.common import sensor_set
    from sins.sensors import params_from_state

    out = tmp_path / "kf"
    rc = main(["calibrate", "--method", "kf", "--plan", "six", "--dwell", "10", "--rate", "15", "--seed", "3",
               "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    imu = sensor_set("paper_table1", "--imu")
    g, a = params_from_state(imu["gyro"]), params_from_state(imu["accel"])
    plan = cal.six_position_sequence(10.0, math.radians(15.0))
    r = cal.systematic_calibration(plan, g, a, seed=3, dt=0.005)
    g2, a2 = cal.calibrated_systematic(g, a, plan, dt=0.005, result=r)
    doc = tomllib.loads((out / "residual_sensors.toml").read_text())
    assert doc["gyro"]["bias_sigma"] == list(g2.bias_sigma) and doc["accel"]["bias_sigma"] == list(a2.bias_sigma)
    with open(out / "systematic.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    want = systematic_rows(r)
    assert [x["parameter"] for x in rows] == [w["parameter"] for w in want]
    for x, w in zip(rows, want):
        assert math.isclose(float(x["sigma"]), w["sigma"], rel_tol=1e-9, abs_tol=1e-300)
        assert math.isclose(float(x["error"]), w["error"], rel_tol=1e-9, abs_tol=1e-300)
    assert (out / "systematic.md").read_text().startswith("# Systematic calibration")


def test_the_measured_table_of_the_docs():
    # docs/calibration.md §10's table, recomputed: every printed σ to its printed digits (half a unit
    # of the last digit, or 5e-3 relative for the 3-4 digit entries); a "refused: NAME" cell: the least
    # squares raises, naming NAME (continuous_rotation's accelerometer x scale factor, whose segment
    # means average gravity out).
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "calibration.md").read_text(encoding="utf-8")
    section = text.split("## 10.", 1)[1]
    rows = [ln for ln in section.splitlines() if ln.startswith("| ") and (" filter |" in ln or " least squares |" in ln)]
    assert len(rows) == 6, rows
    plans = [cal.continuous_rotation(RATE), cal.six_position_sequence(30.0, RATE), cal.six_position_sequence(60.0, RATE)]
    g, a = sensors()
    deg_h, ug, ppm = math.radians(1.0) / 3600, 1e-6 * 9.80665, 1e-6

    def numbers(cell: str):
        out = []
        for v in cell.split("/"):
            v = v.strip().replace("·10⁹", "e9")
            out.append(float(v))
        return np.array(out)

    for k, plan in enumerate(plans):
        r = cal.systematic_calibration(plan, g, a, dt=0.01)
        for row, route in ((rows[2 * k], "filter"), (rows[2 * k + 1], "least squares")):
            cells = [c.strip() for c in row.strip("|").split("|")]
            assert cells[1] == route
            for sensor, p, cols in (("gyro", g, (2, 3)), ("accel", a, (4, 5))):
                if cells[cols[0]].startswith("refused: "):
                    name = cells[cols[0]].removeprefix("refused: ")
                    assert route == "least squares" and cells[cols[1]] == cells[cols[0]]
                    with pytest.raises(ValueError, match=re.escape(f"{sensor} parameters {name} ")):
                        cal.residual_covariance(plan, SITE, p, sensor, 0.01, ("bias", "scale_factor"))
                    continue
                if route == "filter":
                    sig = r.parameter_sigma(sensor)[:6]
                else:
                    sig = cal.residual_covariance(plan, SITE, p, sensor, 0.01, ("bias", "scale_factor")).sigma[:6]
                unit = deg_h if sensor == "gyro" else ug
                for c, got in ((cols[0], sig[:3] / unit), (cols[1], sig[3:6] / ppm)):
                    want = numbers(cells[c])
                    decimals = [len(re.sub(r"^[^.]*\.?", "", v.strip().split("·")[0])) for v in cells[c].split("/")]
                    tol = np.maximum(0.5 * 10.0 ** -np.array(decimals, dtype=float), 5e-3 * np.abs(want))
                    assert np.all(np.abs(got - want) <= tol), (plan.name, route, sensor, c, got, want)


def test_the_residual_set_flies_the_paper_scenario():
    # calibrated_systematic's set through the flight covariance (the default launch vehicle, 500 s),
    # the seed paper's Table 1 IMU after the 126 s continuous rotation: the covariance is linear in each
    # axis' bias variance, P = Σ_i σ_i²·A_i (A_i ⪰ 0), so each bias term's 3-D σ at cutoff shrinks by a
    # factor between the smallest and the largest σ_i(after)/σ(before) (round-off: 1e-9 slack).
    gyro, accel = sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)
    g2, a2 = cal.calibrated_systematic(gyro, accel, cal.continuous_rotation(RATE), dt=0.005)
    truth = sins.launch_vehicle_trajectory(dt=0.005)
    for term, before_sigma, after_sigma in (("accel.bias", accel.bias_sigma, a2.bias_sigma),
                                            ("gyro.bias", gyro.bias_sigma, g2.bias_sigma)):
        before = sins.covariance(truth, gyro, accel, terms=[term], output_every=50.0)
        after = sins.covariance(truth, g2, a2, terms=[term], output_every=50.0)
        for key in ("sigma3d_R", "sigma3d_V"):
            ratio = getattr(after, key)[-1] / getattr(before, key)[-1]
            lo, hi = np.min(after_sigma / before_sigma), np.max(after_sigma / before_sigma)
            assert lo * (1 - 1e-9) <= ratio <= hi * (1 + 1e-9), (term, key, ratio, lo, hi)
        # docs/calibration.md §10's numbers, to their printed digits
        want = {"accel.bias": (12189, 43.4), "gyro.bias": (1103, 531)}[term]
        assert np.allclose([before.sigma3d_R[-1], after.sigma3d_R[-1]], want, rtol=2e-3, atol=0), term
    # the filter sees a gyro bias through the tilt it leaves, read by the accelerometers: their white
    # noise ten times lower takes the gyro-bias σ down by more than 4x (measured 5.6x)
    quiet = accel.copy()
    quiet.white_noise_density = np.asarray(accel.white_noise_density) / 10
    r = cal.systematic_calibration(cal.continuous_rotation(RATE), gyro, quiet, dt=0.005)
    assert np.all(r.sigma[0:3] < g2.bias_sigma / 4), r.sigma[0:3] / g2.bias_sigma
