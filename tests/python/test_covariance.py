"""Tests of sins.covariance / sins.error_budget / ``python -m sins budget``.

The physics of the covariance propagation (closed forms, the mechanization's impulse responses,
PSD, RSS = joint) is tested in tests/cpp/analysis/test_covariance.cpp. Here: the Python API, a closed
form through the bindings, the budget table and CLI, argument validation, and the cross-check
against the Monte Carlo engine (an independent implementation: sensor model + mechanization).

Monte Carlo cross-check, statistics: each realization's error is the mechanization's own
deterministic error (the ideal mode: round-off at T0 = 5 ms, but ~1 cm of position at 100 s at
the coarse T0 = 50 ms used by default, as large as some of the σ's checked) plus a Gaussian
random part with per-axis σ (the linear model makes it exactly Gaussian: a linear function of
Gaussian draws). The per-axis sample std s (ddof = 1) removes the common deterministic part and
obeys (n−1)·s²/σ² ~ χ²_{n−1}, so s/σ lies in [√(χ²_{0.005,n−1}/(n−1)), √(χ²_{0.995,n−1}/(n−1))]
= [0.9426, 1.0578] for n = 1000 with probability 99 % (the "±5.8 %" per-check band). The m checks
of a family are not independent: the 27 ratios of a bias term (3 quantities × 3 times × 3 axes)
are all functions of the same 3 per-axis bias draws of each run, and a noise term's ratios at 100,
250 and 500 s share its accumulated draws. A rule that counts exceedances of the per-check band as
Binomial(m, 0.01) assumes independence (positively correlated checks exceed together, so such a
count fails more often than its stated level); the test therefore uses the family-wise band alone:
every ratio inside the Bonferroni band at family-wise level 99 % (per check 1 − 0.01/m), which
holds under any dependence. For n = 1000 and m = 135 it is [0.9124, 1.0896]: a systematic
deviation of about 9 % or more of any one σ fails it. Seeds are fixed.
"""
import csv
import math

import numpy as np
import pytest

import sins
from sins import chi2_quantile

PAPER = ("gyro.bias", "gyro.white_noise", "gyro.random_walk", "accel.bias", "accel.white_noise", "accel.random_walk")


@pytest.fixture(scope="module")
def lv_coarse():
    """The default launch scenario sampled at T0 = 0.05 s (10 001 samples): the sensors keep
    their physical densities N, K (built at the paper's 0.005 s), so covariance and Monte Carlo
    simulate the same IMU at a coarser rate."""
    return sins.launch_vehicle_trajectory(dt=0.05)


def paper_sensors():
    return sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)


def static_truth(n=2001, dt=0.005):
    """Non-rotating, non-accelerating vehicle (C = I, no increments): for the closed forms with
    gravity_gradient=False."""
    t = np.arange(n) * dt
    return dict(t=t, dt=dt, R_B=np.tile([0.0, 6.4e6, 0.0], (n, 1)), V_B=np.zeros((n, 3)),
                q_B_S=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)), omega_S=np.zeros((n, 3)), f_S=np.zeros((n, 3)),
                dtheta_S=np.zeros((n - 1, 3)), dv_S=np.zeros((n - 1, 3)))


# ---- API and closed forms ----------------------------------------------------------------------

def test_gyro_white_noise_closed_form_and_shapes():
    # Seed paper eq. (12): σ_θ(t) = σ_WN·√(T0·t) per axis for gyro white noise alone (C = I).
    dt, sigma_wn = 0.005, 0.0041
    tr = static_truth(dt=dt)
    gyro = {"white_noise_density": sigma_wn * math.sqrt(dt)}
    r = sins.covariance(tr, gyro=gyro, accel={}, terms="gyro.white_noise", output_every=1.0,
                        gravity_gradient=False, store_covariance=True)
    assert r.t.shape == (11,) and r.sigma_phi_B.shape == (11, 3) and r.covariance.shape == (11, 9, 9)
    assert r.sigma_phi_B.dtype == np.float64
    np.testing.assert_array_equal(r.index, np.arange(11) * 200)
    # n·u accumulation over 2 000 steps, u = 1.1e-16.
    np.testing.assert_allclose(r.sigma_phi_B, sigma_wn * np.sqrt(dt * r.t)[:, None] * np.ones(3), rtol=1e-12)
    np.testing.assert_allclose(r.sigma_phi, sigma_wn * np.sqrt(dt * r.t), rtol=1e-12)
    np.testing.assert_allclose(r.sigma3d_phi, sigma_wn * np.sqrt(3 * dt * r.t), rtol=1e-12)
    np.testing.assert_array_equal(r.sigma_V_B, 0.0)
    # The whole 9×9 covariance (δR, δV, φ) in closed form: with f = 0 and C = I nothing couples φ
    # into δV, so P = diag(0, 0, σ_WN²·T0·t·I₃); a sign or index error in the stored matrix, or a
    # spurious cross-axis term, fails this (same n·u accumulation bound as above).
    expected = np.zeros((11, 9, 9))
    for i in range(6, 9):
        expected[:, i, i] = sigma_wn**2 * dt * r.t
    np.testing.assert_allclose(r.covariance, expected, rtol=1e-12, atol=1e-30)
    assert r.terms == ("gyro.white_noise",)


def test_fixed_scale_factor_gives_a_mean_not_a_sigma():
    # A fixed accelerometer scale factor k on a constant specific force f: δV = k·f·t exactly.
    n, dt, f, k = 1001, 0.01, 20.0, 1e-4
    tr = static_truth(n, dt)
    tr["f_S"][:] = [f, 0, 0]
    tr["dv_S"][:] = [f * dt, 0, 0]
    r = sins.covariance(tr, gyro={}, accel={"scale_factor": [k, 0, 0]}, terms="accel.scale_factor",
                        gravity_gradient=False)
    np.testing.assert_allclose(r.mean_V_B[:, 0], k * f * r.t, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(r.mean_V_B[:, 1:], 0.0)
    # RMS about zero = √(mean² + σ²) = k·f·t on x, 0 elsewhere (closed form, not the mean above).
    np.testing.assert_allclose(r.rms_V_B[:, 0], k * f * r.t, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(r.rms_V_B[:, 1:], 0.0)
    np.testing.assert_array_equal(r.sigma_V_B, 0.0)


def test_output_times_match_the_monte_carlo(lv_coarse):
    gyro, accel = paper_sensors()
    mc = sins.monte_carlo(lv_coarse, gyro=gyro, accel=accel, terms=("gyro.bias",), runs=2, output_every=10.0,
                          progress=False)
    cov = sins.covariance(lv_coarse, gyro=gyro, accel=accel, terms=("gyro.bias",), output_every=10.0)
    np.testing.assert_array_equal(cov.t, mc.t)


def test_budget_rss_equals_joint_and_float(lv_coarse):
    # The six single-term budgets' RSS against the joint propagation of all six (different code:
    # sensitivities / small covariances vs one augmented covariance): 1e-6 relative (measured
    # ~1e-12 in double). Float: ~1e4 steps of ~30 flops per element, ≤ 30·n·ε_f ≈ 0.04 worst
    # case; we hold it to 1e-3 (the errors are random-signed).
    gyro, accel = paper_sensors()
    b = sins.error_budget(lv_coarse, gyro=gyro, accel=accel, terms="paper", output_every=10.0)
    c = sins.covariance(lv_coarse, gyro=gyro, accel=accel, terms="paper", output_every=10.0)
    assert b.terms == PAPER and tuple(b.contributions) == PAPER
    for key in ("R_B", "V_B", "phi_B"):
        rss = np.sqrt(sum(getattr(b.contributions[n], f"sigma_{key}") ** 2 for n in PAPER))
        joint = getattr(c, f"sigma_{key}")
        np.testing.assert_allclose(rss[1:], joint[1:], rtol=1e-6)
        np.testing.assert_allclose(getattr(b.total, f"sigma_{key}")[1:], joint[1:], rtol=1e-6)
    bf = sins.error_budget(lv_coarse, gyro=gyro, accel=accel, terms="paper", output_every=10.0, scalar="float")
    for key in ("R_B", "V_B"):
        np.testing.assert_allclose(getattr(bf.total, f"sigma_{key}")[1:], getattr(b.total, f"sigma_{key}")[1:], rtol=1e-3)
    np.testing.assert_allclose(bf.total.sigma_phi_B[1:], b.total.sigma_phi_B[1:], rtol=1e-3)


def test_budget_contributions_are_by_term_name_whatever_the_order(lv_coarse):
    # study.run_plan takes one-term covariances from a budget by name (python/sins/study/running.py). A
    # budget that paired contributions with terms by position would give reversed terms the wrong
    # sigmas (the paper terms' sigmas differ by orders of magnitude). The per-term passes share the
    # window coordinates in either order: held to 1e-12 relative (round-off of the sums).
    gyro, accel = paper_sensors()
    fwd = sins.error_budget(lv_coarse, gyro=gyro, accel=accel, terms=PAPER, output_every=10.0)
    rev = sins.error_budget(lv_coarse, gyro=gyro, accel=accel, terms=PAPER[::-1], output_every=10.0)
    assert set(rev.contributions) == set(PAPER)
    for n in PAPER:
        for key in ("R_B", "V_B", "phi_B"):
            np.testing.assert_allclose(getattr(rev.contributions[n], f"sigma_{key}")[1:],
                                       getattr(fwd.contributions[n], f"sigma_{key}")[1:], rtol=1e-12)


def test_budget_table_shares_and_cli(tmp_path, lv_coarse):
    out = tmp_path / "budget"
    from sins.__main__ import main

    assert main(["budget", "--out", str(out), "--dt", "0.05", "--output-every", "5"]) == 0
    for name in ("budget.csv", "budget.md", "budget.png", "budget.npz"):
        assert (out / name).stat().st_size > 0
    with open(out / "budget.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["term"] for r in rows] == list(PAPER) + ["RSS"]
    # Against an independent computation: the joint propagation of all six terms (one augmented
    # covariance, not the sum of the rows) at the table's t = 500 s, the same truth and sensors.
    gyro, accel = paper_sensors()
    joint = sins.covariance(lv_coarse, gyro=gyro, accel=accel, terms="paper", output_every=5.0)
    j = int(np.argmin(np.abs(joint.t - 500.0)))
    assert joint.t[j] == pytest.approx(500.0)
    for q, unit, short, scale in (("R", "m", "R", 1.0), ("V", "mps", "V", 1.0), ("theta", "deg", "phi", 180 / math.pi)):
        total = float(getattr(joint, f"sigma3d_{short}")[j]) * scale
        # RSS = joint to 1e-6 (test_budget_rss_equals_joint), the CSV keeps 10 digits.
        assert float(rows[-1][f"{q}_3d_{unit}"]) == pytest.approx(total, rel=1e-6)
        # A term's share is its part of the total *variance* (a share of σ would fail this).
        for r in rows[:-1]:
            assert float(r[f"{q}_share_pct"]) == pytest.approx(100.0 * float(r[f"{q}_3d_{unit}"]) ** 2 / total**2,
                                                               rel=1e-6, abs=1e-9)
    # The paper's conclusion (docs/conventions.md §4): the systematic biases dominate noise and random walk by
    # about two orders of magnitude, in position and velocity.
    by = {r["term"]: r for r in rows}
    for s in ("gyro", "accel"):
        for q, unit in (("R", "m"), ("V", "mps")):
            bias = float(by[f"{s}.bias"][f"{q}_3d_{unit}"])
            for other in ("white_noise", "random_walk"):
                assert bias > 30 * float(by[f"{s}.{other}"][f"{q}_3d_{unit}"])
    md = (out / "budget.md").read_text()
    assert "| **RSS** |" in md and "`accel.bias`" in md
    with np.load(out / "budget.npz") as z:
        assert z["total.sigma_R_B"].shape == (101, 3)


def test_budget_gnss_rows_are_the_aided_budget_and_differ_from_free_inertial(tmp_path, lv_coarse, capsys):
    """``budget --gnss-rate``: budget.csv's rows are sins.aided_covariance(..., budget=True) called
    directly (the gnss= dict written out by hand), each cell from the per-source σ of its Σ by hand
    (pooled per axis, 3-D, share of the variance; °/h and µg from their definitions), to the CSV's 10
    digits; and they are not the free-inertial budget's: the accelerometer bias, 12.2 km of σ_R 3-D
    free-inertial, is 2.5 mm with the fixes (measured; asked: > 1 km, < 0.1 m), and the fixes' own
    noise is 95 % of σ_R's variance (1.57 m 3-D; asked: > 50 %)."""
    from sins.__main__ import main

    out = tmp_path / "aided"
    assert main(["budget", "--out", str(out), "--dt", "0.05", "--output-every", "5", "--gnss-rate", "1",
                 "--gnss-sigma", "5,0.2", "--gnss-outage", "100,160"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in out.iterdir()) == ["budget.csv", "budget.md", "budget.npz"]
    with open(out / "budget.csv") as fh:
        rows = list(csv.DictReader(fh))
    gyro, accel = paper_sensors()
    gnss = {"rate_hz": 1.0, "sigma_r_white_ned": 5.0, "sigma_v_white_ned": 0.2, "latency": 0.0,
            "outages": [(100.0, 160.0)]}
    cov = sins.aided_covariance(lv_coarse, gnss, gyro=gyro, accel=accel, terms=PAPER, output_every=5.0, budget=True)
    assert [r["term"] for r in rows] == list(PAPER) + ["gnss.position_white", "gnss.velocity_white", "RSS"]
    units = {"R_B": ("m", 1.0), "V_B": ("mps", 1.0), "phi_B": ("deg", 180 / math.pi),
             "gyro_bias": ("deg_h", 180 / math.pi * 3600), "accel_bias": ("ug", 1e6 / 9.80665)}
    slices = {"R_B": slice(0, 3), "V_B": slice(3, 6), "phi_B": slice(6, 9), "gyro_bias": slice(9, 12),
              "accel_bias": slice(12, 15)}
    for r in rows:
        P = cov.P_true[-1] if r["term"] == "RSS" else cov.contribution[r["term"]][-1]
        assert float(r["t_s"]) == 500.0
        for key, sl in slices.items():
            u, f = units[key]
            var = float(np.trace(P[sl, sl]))
            total = float(np.trace(cov.P_true[-1][sl, sl]))
            assert float(r[f"{key}_3d_{u}"]) == pytest.approx(math.sqrt(var) * f, rel=1e-9)
            assert float(r[f"{key}_axis_{u}"]) == pytest.approx(math.sqrt(var / 3) * f, rel=1e-9)
            assert float(r[f"{key}_share_pct"]) == pytest.approx(100 * var / total, rel=1e-9, abs=1e-9)
    free = {r["term"]: r for r in sins.error_budget(lv_coarse, gyro=gyro, accel=accel, terms="paper",
                                                    output_every=5.0).table(500.0)}
    by = {r["term"]: r for r in rows}
    assert float(free["accel.bias"]["R_3d_m"]) > 1e3 and float(by["accel.bias"]["R_B_3d_m"]) < 0.1
    assert float(by["gnss.position_white"]["R_B_share_pct"]) + float(by["gnss.velocity_white"]["R_B_share_pct"]) > 50
    assert "# GNSS-aided error budget" in (out / "budget.md").read_text()
    with np.load(out / "budget.npz") as z:
        assert np.array_equal(z["P_true"], cov.P_true) and str(z["terms"]).split(",")[-1] == "gnss.velocity_white"


def test_bad_arguments_raise_naming_the_argument():
    tr = static_truth(201)  # 1 s: the default output_every = 1 s gives the outputs t = 0 and 1 s
    with pytest.raises(ValueError, match="terms: unknown error term 'gyro.bogus'"):
        sins.covariance(tr, terms="gyro.bogus")
    with pytest.raises(ValueError, match="accel.quantization.*not modelled"):
        sins.covariance(tr, terms=("accel.quantization",))
    with pytest.raises(ValueError, match="output_every: must be a multiple"):
        sins.covariance(tr, output_every=0.0123)
    with pytest.raises(ValueError, match="output_every: must be > 0"):
        sins.covariance(tr, output_every=-1.0)
    with pytest.raises(TypeError, match="output_every"):
        sins.covariance(tr, output_every="1")
    with pytest.raises(ValueError, match="gyro.bias_sigma"):
        sins.covariance(tr, gyro={"bias_sigma": -1.0})
    with pytest.raises(ValueError, match="gyro: unknown sensor parameter 'bias'"):
        sins.covariance(tr, gyro={"bias": 1.0})
    with pytest.raises(ValueError, match="scalar"):
        sins.covariance(tr, scalar="half")
    with pytest.raises(ValueError, match="duplicate"):
        sins.covariance(tr, terms=("gyro.bias", "gyro.bias"))
    bad = dict(tr)
    bad["q_B_S"] = bad["q_B_S"] * 2.0
    with pytest.raises(ValueError, match=r"truth\['q_B_S'\]"):
        sins.covariance(bad)
    bad = dict(tr)
    bad["dv_S"] = bad["dv_S"][:-1]
    with pytest.raises(ValueError, match=r"truth\['dv_S'\]"):
        sins.covariance(bad)
    bad = dict(tr)
    bad["R_B"] = bad["R_B"].astype(np.float32)
    with pytest.raises(TypeError, match=r"truth\['R_B'\]"):
        sins.covariance(bad)
    with pytest.raises(ValueError, match="t: 900"):
        sins.error_budget(tr, output_every=0.1).table(900.0)


# ---- cross-check against the Monte Carlo engine ----------------------------------------------

def bands(n_runs, m):
    """Per-check 99 % and Bonferroni (family-wise 99 % over m checks, valid whatever their
    dependence) bands on s/σ for the sample std of n_runs (dof = n_runs − 1)."""
    dof = n_runs - 1
    per = (math.sqrt(chi2_quantile(0.005, dof) / dof), math.sqrt(chi2_quantile(0.995, dof) / dof))
    a = 0.01 / m
    bonf = (math.sqrt(chi2_quantile(a / 2, dof) / dof), math.sqrt(chi2_quantile(1 - a / 2, dof) / dof))
    return per, bonf


def monte_carlo_cross_check(truth, runs, seed):
    gyro, accel = paper_sensors()
    times = (100.0, 250.0, 500.0)
    ratios, labels = [], []
    for i, term in enumerate(PAPER):
        mc = sins.monte_carlo(truth, gyro=gyro, accel=accel, terms=(term,), runs=runs, seed=seed + i,
                              output_every=50.0, progress=False)
        cov = sins.covariance(truth, gyro=gyro, accel=accel, terms=(term,), output_every=50.0)
        np.testing.assert_array_equal(mc.t, cov.t)
        idx = [int(np.argmin(np.abs(cov.t - t))) for t in times]
        quantities = ("R_B", "V_B", "phi_B") if term.startswith("gyro") else ("R_B", "V_B")
        for key in quantities:
            for j, t in zip(idx, times):
                for axis in range(3):
                    ratios.append(getattr(mc, f"std_{key}")[j, axis] / getattr(cov, f"sigma_{key}")[j, axis])
                    labels.append(f"{term} {key}[{axis}] t={t:g}")
        if term.startswith("accel"):
            # Accelerometer errors never reach the attitude: the covariance is exactly 0 and the
            # Monte Carlo's φ is quaternion round-off, ≤ n_steps·u ≈ 1e5·1.1e-16 rad ≪ 1e-9 rad.
            assert np.all(cov.sigma_phi_B == 0.0)
            assert np.max(mc.rms_phi_B) < 1e-9
    ratios = np.array(ratios)
    _per, bonf = bands(runs, ratios.size)
    # The family-wise band alone (module docstring: the checks share their draws, so no count of
    # per-check exceedances is made).
    assert np.all((ratios >= bonf[0]) & (ratios <= bonf[1])), (
        f"outside the Bonferroni band {bonf}:\n" + "\n".join(
            f"  {lab}: {r:.4f}" for lab, r in zip(labels, ratios) if not bonf[0] <= r <= bonf[1]))
    return ratios


def test_monte_carlo_agrees_with_covariance(lv_coarse):
    """1 000 realizations per paper term, T0 = 0.05 s (10 000 steps: ~1e7 steps per term)."""
    ratios = monte_carlo_cross_check(lv_coarse, runs=1000, seed=2024)
    assert ratios.size == 6 * 3 * 3 * 3 - 3 * 3 * 3  # gyro: R, V, φ; accel: R, V (φ ≡ 0)


@pytest.mark.slow
def test_monte_carlo_agrees_with_covariance_at_paper_T0():
    """The same at the paper's T0 = 0.005 s (100 000 steps: 1e8 steps per term, ~1 min)."""
    monte_carlo_cross_check(sins.launch_vehicle_trajectory(dt=0.005), runs=1000, seed=7)


def test_gyro_g_sensitivity_monte_carlo_agrees_with_covariance(lv_coarse):
    """The gyro's g-sensitivity (sensor_model.hpp: ω̃ += G·f, the nine elements of G drawn per run
    with σ_G) through the two independent routes: the Monte Carlo feeds each realization's G·Δv to
    the mechanization, the covariance carries nine constant states with the input Γθ·G_ij·Δv_j
    (covariance.hpp). σ_G = 1 °/h/g, about a navigation-grade FOG's; along the ascent the axial
    specific force reaches ~4 g, so G·f is the size of the gyro bias term. 400 realizations: the
    family-wise 99 % band on s/σ over the 27 checks (R, V, φ × 3 times × 3 axes) is given by
    :func:`bands` (≈ [0.876, 1.128]): a covariance input on the wrong axis of f, or G·Δθ in place of
    G·Δv, moves the ratios by far more."""
    g = sins.sensor_params("gyro", g_sensitivity_sigma="1 deg/h/g")
    assert g.g_sensitivity_sigma == pytest.approx(math.radians(1.0) / 3600.0 / 9.80665, rel=1e-15)
    runs, times = 400, (100.0, 250.0, 500.0)
    mc = sins.monte_carlo(lv_coarse, gyro=g, terms=("gyro.g_sensitivity",), runs=runs, seed=99,
                          output_every=50.0, progress=False)
    cov = sins.covariance(lv_coarse, gyro=g, terms=("gyro.g_sensitivity",), output_every=50.0)
    np.testing.assert_array_equal(mc.t, cov.t)
    idx = [int(np.argmin(np.abs(cov.t - t))) for t in times]
    ratios = np.array([getattr(mc, f"std_{key}")[j, axis] / getattr(cov, f"sigma_{key}")[j, axis]
                       for key in ("R_B", "V_B", "phi_B") for j in idx for axis in range(3)])
    _per, bonf = bands(runs, ratios.size)
    assert np.all((ratios >= bonf[0]) & (ratios <= bonf[1])), (bonf, ratios)
    # The term matters at all: σφ at 500 s well above the ideal mode's round-off.
    assert cov.sigma_phi_B[idx[-1]].max() > 1e-6


def test_g_sensitivity_is_a_gyro_field():
    with pytest.raises(ValueError, match=r"g_sensitivity: the gyro's g-sensitivity; an accelerometer has none \(only 0 is accepted\)"):
        sins.sensor_params("accel", g_sensitivity=np.eye(3) * 1e-7)
    with pytest.raises(ValueError, match="g_sensitivity_sigma: unit 'deg/h' is not a gyro g sensitivity unit"):
        sins.sensor_params("gyro", g_sensitivity_sigma="1 deg/h")
    g = sins.sensor_params("gyro", g_sensitivity=(np.diag([1.0, 2.0, 3.0]), "deg/h/g"))
    np.testing.assert_allclose(np.diag(g.g_sensitivity), np.array([1.0, 2.0, 3.0]) * math.pi / 180 / 3600 / 9.80665,
                               rtol=1e-15)
    # One-sensor corruption: G·f needs the specific force of the same samples, and adds exactly it.
    dth = np.tile([1e-4, -2e-4, 5e-5], (5, 1))
    dv = np.tile([0.01, -0.049, 0.003], (5, 1))
    with pytest.raises(ValueError, match="specific_force: required: the model has a g-sensitivity"):
        sins.corrupt(dth, g, 0.005)
    out = sins.corrupt(dth, g, 0.005, specific_force=dv)
    np.testing.assert_allclose(out, dth + dv @ g.g_sensitivity.T, rtol=0, atol=4e-16 * 5e-4)  # ½ ulp of |Δθ| + G·Δv
    bad = sins.SensorErrorParams()
    bad.g_sensitivity = np.eye(3) * 1e-7
    with pytest.raises(ValueError, match="accel.g_sensitivity"):
        sins.monte_carlo(sins.launch_vehicle_trajectory(dt=0.05), accel=bad, terms=("gyro.bias",), runs=2,
                         progress=False)
    with pytest.raises(ValueError, match="accel.g_sensitivity"):
        sins.covariance(sins.launch_vehicle_trajectory(dt=0.05), accel=bad, terms=("gyro.bias",))
