"""sins.calibration's systematic route: continuous rotation sequences as exact truth (closed forms,
quadrature, continuity), the 21- and 33-state aided filter with zero-velocity / known-position
updates (round trips, NEES against its χ² band, the static plan's unobservable scale factors, the
misalignment's unobservable common rotation in closed form, the filter against the least-squares
route), the residual sensor set and the bad inputs (docs/calibration.md §10)."""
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


# ---- the systematic calibration (the 21- and 33-state filter at rest) -------------------------------

RATE = math.radians(10.0)
SIG_BG, SIG_BA, SIG_K = math.radians(1.0) / 3600, 1e-3 * 9.80665, 1e-4   # priors: 1 deg/h, 1 mg, 100 ppm
N_G, N_A = math.radians(0.01) / 60, 50e-6 * 9.80665                      # 0.01 deg/√h, 50 µg/√Hz


SIG_M = math.radians(60.0 / 3600.0)                                      # misalignment prior: 60″


def sensors(noise: float = 1.0, misalignment: float = 0.0):
    """A navigation-grade pair: turn-on biases and scale factors drawn per run, white noise (scaled
    by ``noise``); a misalignment σ per off-diagonal of ``misalignment`` [rad] (0: none, so the
    21-state filter runs), no random walk."""
    g, a = sins.SensorErrorParams(), sins.SensorErrorParams()
    g.bias_sigma, g.white_noise_density, g.scale_factor_sigma = [SIG_BG] * 3, [noise * N_G] * 3, [SIG_K] * 3
    a.bias_sigma, a.white_noise_density, a.scale_factor_sigma = [SIG_BA] * 3, [noise * N_A] * 3, [SIG_K] * 3
    g.misalignment_sigma = a.misalignment_sigma = misalignment
    return g, a


def _rotation_rows() -> np.ndarray:
    """(3, 6) the small rotation ε of a triad's axes from its six misalignment off-diagonals (the
    PARAMETER_NAMES order (0,1), (0,2), (1,0), (1,2), (2,0), (2,1)): axes turned by ε read
    x̃ = (I − [ε×])·x, so M's antisymmetric part is −[ε×]: ε_x = (M_12 − M_21)/2, ε_y = (M_20 − M_02)/2,
    ε_z = (M_01 − M_10)/2."""
    J = np.zeros((3, 6))
    J[0, 3], J[0, 5] = 0.5, -0.5     # (1,2), (2,1)
    J[1, 4], J[1, 1] = 0.5, -0.5     # (2,0), (0,2)
    J[2, 0], J[2, 2] = 0.5, -0.5     # (0,1), (1,0)
    return J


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


def test_misalignment_states_of_zero_prior_change_nothing():
    # The 33-state filter on an IMU without misalignment (prior σ 0: those twelve rows and columns of
    # P stay zero, so the gains are the 21-state filter's): the same twelve σ and estimates, to the
    # round-off of compensating through (I + diag(k̂) + M̂)⁻¹ instead of dividing by 1 + k̂ (measured
    # 1.5e-13 relative on σ, 1e-10 σ on the estimates over 12 600 samples).
    g, a = sensors()
    plan = cal.continuous_rotation(RATE)
    r21 = cal.systematic_calibration(plan, g, a, dt=0.01)
    r33 = cal.systematic_calibration(plan, g, a, dt=0.01, misalignment=True)
    assert not r21.misalignment and r33.misalignment and r33.covariance.shape == (24, 24)
    assert np.allclose(r33.sigma[:12], r21.sigma, rtol=1e-11, atol=0)
    assert np.all(np.abs(r33.vector()[:12] - r21.vector()) <= 1e-8 * r21.sigma)
    assert np.all(r33.sigma[12:] == 0) and np.all(r33.vector()[12:] == 0)


def _misalignment_combinations() -> dict[str, np.ndarray]:
    """Rows on the 24 filter states: each triad's symmetric parts M_ij + M_ji (6), the relative
    rotation ε_g − ε_a (3) and the common rotation (ε_g + ε_a)/2 (3) (:func:`_rotation_rows`)."""
    J = _rotation_rows()
    mg, ma = slice(12, 18), slice(18, 24)
    common, relative, sym = np.zeros((3, 24)), np.zeros((3, 24)), np.zeros((6, 24))
    common[:, mg], common[:, ma] = 0.5 * J, 0.5 * J
    relative[:, mg], relative[:, ma] = J, -J
    for t, sl in enumerate((mg, ma)):
        for k, (p, q) in enumerate(((0, 2), (1, 4), (3, 5))):
            sym[3 * t + k, sl.start + p] = sym[3 * t + k, sl.start + q] = 1.0
    return {"symmetric": sym, "relative": relative, "common": common}


def test_round_trip_recovers_injected_misalignments():
    # Fixed misalignments on both triads (12–45″, every off-diagonal), fixed scale factors, noise at
    # 1e-3 of the nominal, the attitude known (σ 1e-6 rad) and the exact updates told as such (σ 1 µm,
    # 1 µm/s: with 1 mm/s the misalignments' small velocity signatures would be lost in the told σ).
    # What the plan observes of the misalignments — each triad's symmetric part and the relative
    # rotation of the two triads (the common rotation is a heading error at rest: the next test) — the
    # 33-state filter recovers within 5σ of its own σ, that tolerance below 2 % of every injected
    # combination (measured ≤ 0.6 %), so a sign, index or triad mix-up fails. (The biases and scale
    # factors have the round trip above; here their error also carries the second order of the
    # misalignments, M·g ~ 2e-4·g against σ's of 1e-6 m/s², which a linearised filter started at M̂ = 0
    # keeps: measured up to 6σ on an accelerometer bias.)
    dt = 0.005
    g, a = sensors(1e-3)
    g.scale_factor = [3e-5, -2e-5, 1e-5]
    a.scale_factor = [-1e-4, 2e-4, 3e-4]
    arcsec = math.radians(1.0 / 3600.0)
    g.misalignment = 0.3 * np.array([[0, 80, -40], [120, 0, 60], [-150, 90, 0]]) * arcsec
    a.misalignment = 0.3 * np.array([[0, -60, 100], [50, 0, -120], [140, -70, 0]]) * arcsec
    r = cal.systematic_calibration(cal.continuous_rotation(RATE), g, a, dt=dt, sigma_attitude=1e-6,
                                   sigma_position=1e-6, sigma_velocity=1e-6)
    assert r.misalignment and r.fix_counts["rejected"] == 0
    err, truth = r.vector() - r.true_vector(), r.true_vector()
    for name in ("symmetric", "relative"):
        T = _misalignment_combinations()[name]
        e, sig, want = T @ err, np.sqrt(np.diag(T @ r.covariance @ T.T)), T @ truth
        assert np.all(np.abs(e) <= 5 * sig), (name, e / sig)
        assert np.all(5 * sig < 0.02 * np.abs(want)), (name, 5 * sig / np.abs(want))
    # the estimates land in each triad's M (zero diagonal) in the PARAMETER_NAMES order
    M = r.estimates["accel"].misalignment
    assert np.all(np.diag(M) == 0) and M[1, 0] == r.estimates["accel"].theta[8] == r.vector()[20]


def test_a_rotation_common_to_both_triads_is_the_unobservable_misalignment():
    # Zero-velocity and position updates see the navigation error only: a rotation ε common to the
    # gyro and the accelerometer axes is a constant attitude error of the IMU, one with the initial
    # one φ0 (prior σ_att). The data fix φ0 + c, c = (ε_g + ε_a)/2, so c keeps the prior conditioned on
    # that sum: σ_c/σ_c,prior = σ_att/√(σ_c² + σ_att²), σ_c,prior = σ_M/2 (each ε is half a difference
    # of two off-diagonals of σ_M: σ_M/√2; the mean of two, σ_M/2), 0.98974 at σ_M = 60″, σ_att = 1 mrad
    # (tolerance 2 %: the rest is observed, not known exactly, measured 0.990). What the plan does
    # observe — each triad's symmetric part and the relative rotation ε_g − ε_a — falls to < 0.2 of
    # its prior (a 6-position sequence; measured ≤ 0.1), so each off-diagonal ends near half its
    # prior σ (σ_M/2 from c alone: measured 0.496–0.505).
    g, a = sensors(misalignment=SIG_M)
    s_att = 1e-3
    r = cal.systematic_calibration(cal.six_position_sequence(30.0, RATE), g, a, dt=0.01, sigma_attitude=s_att)
    P = r.covariance
    combos = _misalignment_combinations()
    common, relative, sym = combos["common"], combos["relative"], combos["symmetric"]
    prior_c, prior_rel, prior_sym = SIG_M / 2, SIG_M, SIG_M * math.sqrt(2)
    c = np.sqrt(np.diag(common @ P @ common.T)) / prior_c
    want = s_att / math.hypot(prior_c, s_att)
    assert np.all(np.abs(c / want - 1) < 0.02), (c, want)
    assert np.all(np.sqrt(np.diag(relative @ P @ relative.T)) / prior_rel < 0.2)
    assert np.all(np.sqrt(np.diag(sym @ P @ sym.T)) / prior_sym < 0.2)
    ratio = r.sigma[12:] / SIG_M
    assert np.all((ratio > 0.45) & (ratio < 0.55)), ratio


def test_nees_of_40_realizations_inside_the_chi2_band():
    # 40 runs through the continuous rotation (126 s, dt 0.01 s: the sculling residual 2.5e-7 is 3 % of
    # the accelerometer scale factor's σ ~8e-6, a 0.1 % change of its NEES), the IMU with misalignments
    # drawn (σ 60″), so the 33-state filter runs, each error normalised by the filter's final P of its
    # 24 sensor states. 25 statistics, family-wise α = 1e-3 (Bonferroni, two-sided α/25 each): the joint
    # NEES Σ eᵀP⁻¹e ~ χ²(24·40), and per state Σ (e/σ)² ~ χ²(40). The updates are exact (σ 1 mm,
    # 1 mm/s told), so the filter is conservative, but little (the next test). The 21-state filter is
    # the 33-state one with zero misalignment prior (test_misalignment_states_of_zero_prior_change_nothing).
    # Measured here: 960.6 in [800.9, 1129.6]; per state 20.9-59.6 in [13.1, 87.1].
    g, a = sensors(misalignment=SIG_M)
    plan = cal.continuous_rotation(RATE)
    runs = 40
    nees, z2 = 0.0, np.zeros(24)
    for k in range(runs):
        r = cal.systematic_calibration(plan, g, a, seed=5, realization=k, dt=0.01)
        assert r.misalignment
        e = r.vector() - r.true_vector()
        nees += float(e @ np.linalg.solve(r.covariance, e))
        z2 += (e / r.sigma) ** 2
    alpha = 1e-3 / 25
    lo, hi = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], 24 * runs)
    print("NEES", nees, (lo, hi))
    assert lo <= nees <= hi, (nees, lo, hi)
    lo, hi = stats.chi2.ppf([alpha / 2, 1 - alpha / 2], runs)
    print("per state", z2.min(), z2.max(), (lo, hi))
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


def test_calibrated_systematic_is_the_filter_sigma():
    g, a = sensors()
    g.scale_factor = [1e-4, 0.0, 0.0]
    a.misalignment_sigma = 2e-5
    a.misalignment = [[0, 1e-5, 0], [0, 0, 0], [0, 0, 0]]
    plan = cal.continuous_rotation(RATE)
    r = cal.systematic_calibration(plan, g, a, dt=0.01)
    assert r.misalignment and len(r.states) == 24  # the accelerometer has a misalignment: 33 states
    g2, a2 = cal.calibrated_systematic(g, a, plan, dt=0.01, result=r)
    assert np.array_equal(g2.bias_sigma, r.sigma[0:3]) and np.array_equal(a2.bias_sigma, r.sigma[3:6])
    assert np.array_equal(g2.scale_factor_sigma, r.sigma[6:9]) and np.array_equal(a2.scale_factor_sigma, r.sigma[9:12])
    assert np.all(g2.scale_factor == 0) and np.array_equal(g2.white_noise_density, g.white_noise_density)
    # the misalignment: one σ for the six, the RMS of the filter's six, and the fixed part zeroed
    assert a2.misalignment_sigma == math.sqrt(np.mean(r.sigma[18:24] ** 2)) and np.all(a2.misalignment == 0)
    assert g2.misalignment_sigma == math.sqrt(np.mean(r.sigma[12:18] ** 2)) == 0.0  # the gyro's prior is 0
    # the fixed parts are part of the prior the filter starts from: √(k² + σ_k²), √(mean M_ij² + σ_M²)
    assert np.isclose(r.prior_sigma[6], math.hypot(1e-4, SIG_K), rtol=1e-15)
    assert np.allclose(r.prior_sigma[18:24], math.sqrt(1e-10 / 6 + 4e-10), rtol=1e-15, atol=0)
    # without the misalignment states (misalignment=False, the 21-state filter) it keeps its prior
    r21 = cal.systematic_calibration(plan, g, a, dt=0.01, misalignment=False)
    assert not r21.misalignment and len(r21.states) == 12 and r21.covariance.shape == (12, 12)
    _, a3 = cal.calibrated_systematic(g, a, plan, dt=0.01, result=r21)
    assert a3.misalignment_sigma == 2e-5 and np.array_equal(a3.misalignment, a.misalignment)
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
    assert (out / "systematic.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_figure_systematic_draws_each_state_relative_to_its_prior():
    # 33 states: a 2 × 3 grid (bias, scale factor, misalignment per sensor), one curve per state of
    # nonzero prior, each ending at the final σ / prior σ; the legend carries the final error in σ.
    # 21 states: 2 × 2. A gyro without misalignment prior draws no curve in its panel (and says so).
    from sins import figures

    g, a = sensors(misalignment=SIG_M)
    g.misalignment_sigma = 0.0
    r = cal.systematic_calibration(cal.continuous_rotation(RATE), g, a, dt=0.01)
    fig = figures.figure_systematic(r)
    axes = fig.axes
    assert len(axes) == 6
    curves = [[ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2] for ax in axes]  # not the segment lines
    assert len(curves[2]) == 0 and "zero prior" in axes[2].get_title()    # gyro misalignment
    assert [len(c) for c in curves] == [3, 3, 0, 3, 3, 6]
    acc_mis = curves[5]
    want = r.sigma[18:24] / r.prior_sigma[18:24]
    assert np.allclose([ln.get_ydata()[-1] for ln in acc_mis], want, rtol=1e-12, atol=0)
    z = (r.vector()[18] - r.true_vector()[18]) / r.sigma[18]
    assert acc_mis[0].get_label() == f"x,y ({z:+.2f})"
    g21, a21 = sensors()
    assert len(figures.figure_systematic(cal.systematic_calibration(cal.continuous_rotation(RATE), g21, a21,
                                                                     dt=0.01)).axes) == 4
    with pytest.raises(TypeError, match="result"):
        figures.figure_systematic("run")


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
