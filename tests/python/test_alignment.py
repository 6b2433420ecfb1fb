"""Initial-condition terms and the pad alignment through the Python API (docs/alignment.md).

The closed forms (levelling −b_h/g, gyrocompass ε_E/(Ω cos L), levelling noise, the in-flight
cancellation, init.velocity = σ_v0·t, the pad-window moments) are tested in
tests/cpp/analysis/test_pad_alignment.cpp. Here: the Monte Carlo against the covariance for every
new term and for the correlated alignment + bias cases (the same statistics and family-wise rule
as tests/python/test_covariance.py: per-axis sample std over 1 000 runs, every ratio inside the
Bonferroni band at family-wise 99 %, which holds however the checks depend on each other; no
count of per-check exceedances, which would assume them independent), the gravity-gradient growth of init.velocity along the
ascent, the API's argument checks and the CLI.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import sins
from test_covariance import bands

ARCSEC = math.pi / 180 / 3600
INIT = {"attitude_sigma_B": 20 * ARCSEC, "velocity_sigma_B": 0.01, "position_sigma_B": 5.0}
OPTICAL = {"time": 60.0, "azimuth": "optical", "azimuth_sigma": 10 * ARCSEC}
GYROCOMPASS = {"time": 60.0, "azimuth": "gyrocompass"}


@pytest.fixture(scope="module")
def lv_coarse():
    """The default scenario at T0 = 0.05 s (as test_covariance.py's fixture)."""
    return sins.launch_vehicle_trajectory(dt=0.05)


def sensors(gyro_bias=None):
    gyro, accel = sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)
    if gyro_bias is not None:
        gyro.bias_sigma = np.full(3, gyro_bias)
    return gyro, accel


# Cases: (label, terms, alignment, gyro bias override [rad/s]). The gyrocompass case uses a
# navigation-grade gyro bias of 0.005 °/h: with the paper's 0.5 °/h the gyrocompass azimuth error is
# ~2.7° (docs/alignment.md §4) and the in-track velocity error's second-order part (|ΔV|·φ²/2 ≈ 10
# m/s) is as large as the linear σ — the linear covariance does not apply there.
NAV_GYRO_BIAS = math.radians(0.005) / 3600
CASES = [
    ("init.attitude", ("init.attitude",), None, None),
    ("init.velocity", ("init.velocity",), None, None),
    ("init.position", ("init.position",), None, None),
    ("init.azimuth (optical)", ("init.azimuth",), OPTICAL, None),
    ("accel.bias + optical alignment", ("accel.bias",), OPTICAL, None),
    ("accel.white_noise + optical alignment", ("accel.white_noise",), OPTICAL, None),
    ("gyro.bias + accel.bias + optical alignment", ("gyro.bias", "accel.bias"), OPTICAL, None),
    ("gyro.bias + gyro.random_walk + gyrocompass", ("gyro.bias", "gyro.random_walk"), GYROCOMPASS, NAV_GYRO_BIAS),
]


def cross_check(truth, runs, seed, times=(100.0, 250.0, 500.0)):
    ratios, labels = [], []
    for i, (label, terms, al, gb) in enumerate(CASES):
        gyro, accel = sensors(gb)
        mc = sins.monte_carlo(truth, gyro=gyro, accel=accel, terms=terms, runs=runs, seed=seed + i, output_every=50.0,
                              progress=False, init=INIT, alignment=al)
        cov = sins.covariance(truth, gyro=gyro, accel=accel, terms=terms, output_every=50.0, init=INIT, alignment=al)
        np.testing.assert_array_equal(mc.t, cov.t)
        idx = [int(np.argmin(np.abs(cov.t - t))) for t in times]
        # init.velocity / init.position never reach the attitude: the covariance's φ is exactly 0
        # and the Monte Carlo's is quaternion round-off.
        attitude = not (terms[0] in ("init.velocity", "init.position"))
        if not attitude:
            assert np.all(cov.sigma_phi_B == 0.0)
            assert np.max(mc.rms_phi_B) < 1e-9
        for key in ("R_B", "V_B") + (("phi_B",) if attitude else ()):
            for j, t in zip(idx, times):
                sig = getattr(cov, f"sigma_{key}")[j]
                for axis in range(3):
                    # A component whose linear σ is below 1 % of the largest one is not checked: the
                    # Monte Carlo carries the second-order terms, of relative size |φ0| ≤ 6e-3 of the
                    # largest σ (e.g. the vertical attitude error of the optical alignment, ~|φ_h|²/2,
                    # 2× its linear value 1.1e-5 rad from the plumb line's 0.1° deflection from B's y).
                    if sig[axis] < 0.01 * sig.max():
                        continue
                    ratios.append(getattr(mc, f"std_{key}")[j, axis] / getattr(cov, f"sigma_{key}")[j, axis])
                    labels.append(f"{label} {key}[{axis}] t={t:g}")
    ratios = np.array(ratios)
    per, bonf = bands(runs, ratios.size)
    assert np.all((ratios >= bonf[0]) & (ratios <= bonf[1])), (
        f"outside the Bonferroni band {bonf}:\n" + "\n".join(
            f"  {lab}: {r:.4f}" for lab, r in zip(labels, ratios) if not bonf[0] <= r <= bonf[1]))
    outside = int(np.sum((ratios < per[0]) | (ratios > per[1])))  # shown, not tested (checks share draws)
    print(f"MC std / covariance σ: {ratios.size} checks, {ratios.min():.4f} … {ratios.max():.4f}, "
          f"{outside} outside the per-check band {per[0]:.4f} … {per[1]:.4f}, Bonferroni {bonf[0]:.4f} … {bonf[1]:.4f}")
    return ratios


def test_monte_carlo_agrees_with_covariance_for_the_new_terms(lv_coarse):
    """1 000 realizations per case at T0 = 0.05 s (the alignment window: 1 200 pad samples)."""
    ratios = cross_check(lv_coarse, runs=1000, seed=4100)
    # 162 of the (8·3 − 2)·9 = 198 components are checked; the rest are below 1 % of their vector.
    assert ratios.size >= 150


@pytest.mark.slow
def test_monte_carlo_agrees_with_covariance_for_the_new_terms_at_paper_T0():
    """The same at the paper's T0 = 0.005 s (12 000 pad samples, 100 000 flight steps per run)."""
    cross_check(sins.launch_vehicle_trajectory(dt=0.005), runs=1000, seed=77)


def test_init_velocity_gravity_gradient_growth(lv_coarse):
    """init.velocity alone along the ascent. Without a gravity gradient σ_R = σ_v0·t exactly (to
    n·u). With it the up component grows faster (+2μ/r³ along the radius: σ ≈ σ_v0·sinh(√(2μ/r³)·t)/
    √(2μ/r³), +10 % at 500 s for a fixed radius; the covariance along the ascent gives +12 %) and the
    horizontal ones slower (−μ/r³, −6 %). The Monte Carlo (1 000 runs, the mechanization's own
    gravity) must agree with the covariance's growth within the per-check 99 % band and lie outside
    that band around σ_v0·t in the up component: the gradient is resolved, not assumed."""
    cov0 = sins.covariance(lv_coarse, terms=("init.velocity",), output_every=50.0, init=INIT, gravity_gradient=False)
    np.testing.assert_allclose(cov0.sigma_R_B, INIT["velocity_sigma_B"] * cov0.t[:, None] * np.ones(3), rtol=1e-12)
    cov = sins.covariance(lv_coarse, terms=("init.velocity",), output_every=50.0, init=INIT)
    mc = sins.monte_carlo(lv_coarse, terms=("init.velocity",), runs=1000, seed=515, output_every=50.0, progress=False,
                          init=INIT)
    per, _ = bands(1000, 1)
    up = 1  # B's y axis: up at the pad
    growth = cov.sigma_R_B[-1, up] / cov0.sigma_R_B[-1, up]
    assert growth > 1.1, f"covariance growth of the up component at 500 s: {growth:.4f}"
    r_cov = mc.std_R_B[-1, up] / cov.sigma_R_B[-1, up]
    r_free = mc.std_R_B[-1, up] / cov0.sigma_R_B[-1, up]
    assert per[0] <= r_cov <= per[1], f"MC / covariance (with gradient) = {r_cov:.4f}, band {per}"
    assert r_free > per[1], f"MC / (σ_v0·t) = {r_free:.4f} should be above the band {per}"


def test_alignment_arguments_name_the_field(lv_coarse):
    tr = lv_coarse
    with pytest.raises(ValueError, match=r"alignment.time \(must be a whole number"):
        sins.monte_carlo(tr, terms=("accel.bias",), runs=2, progress=False, alignment={"time": 0.07})
    with pytest.raises(ValueError, match=r"alignment.time \(must be > 0\)"):
        sins.covariance(tr, terms=("accel.bias",), alignment={"time": -1.0})
    with pytest.raises(ValueError, match="alignment.time: missing"):
        sins.covariance(tr, terms=("accel.bias",), alignment={"azimuth": "optical"})
    with pytest.raises(ValueError, match="alignment.azimuth"):
        sins.covariance(tr, terms=("accel.bias",), alignment={"time": 1.0, "azimuth": "compass"})
    with pytest.raises(ValueError, match="alignment.azimuth_sigma"):
        sins.covariance(tr, terms=("accel.bias",), alignment={"time": 1.0, "azimuth_sigma": -1.0})
    with pytest.raises(ValueError, match="alignment: unknown field 'tim'"):
        sins.covariance(tr, terms=("accel.bias",), alignment={"tim": 1.0})
    with pytest.raises(ValueError, match="init.velocity_sigma_B"):
        sins.monte_carlo(tr, terms=("init.velocity",), runs=2, progress=False, init={"velocity_sigma_B": -0.1})
    with pytest.raises(ValueError, match="init.position_sigma_B"):
        sins.covariance(tr, terms=("init.position",), init={"position_sigma_B": [1.0, float("nan"), 1.0]})
    with pytest.raises(ValueError, match="init: unknown field"):
        sins.covariance(tr, terms=("init.position",), init={"position": 1.0})
    with pytest.raises(ValueError, match=r"terms \(init.azimuth needs"):
        sins.covariance(tr, terms=("init.azimuth",), alignment=GYROCOMPASS)
    with pytest.raises(ValueError, match=r"terms \(init.azimuth needs"):
        sins.monte_carlo(tr, terms=("init.azimuth",), runs=2, progress=False)
    with pytest.raises(TypeError, match="alignment: expected a dict"):
        sins.covariance(tr, terms=("accel.bias",), alignment=60.0)
    assert {"init.attitude", "init.velocity", "init.position", "init.azimuth"} <= set(sins.term_names())


def test_cli_montecarlo_and_budget_with_alignment(tmp_path):
    from sins.__main__ import main

    out = tmp_path / "mc.npz"
    assert main(["montecarlo", "--terms", "init.velocity,accel.bias", "--runs", "2", "--dt", "0.05",
                 "--output-every", "50", "--alignment", "optical", "--align-time", "10", "--out", str(out)]) == 0
    d = np.load(out)
    assert str(d["terms"]) == "init.velocity,accel.bias"
    assert float(d["alignment.time"]) == 10.0 and str(d["alignment.azimuth"]) == "optical"
    assert d["init.velocity_sigma_B"].item() == 0.01
    b = tmp_path / "b"
    assert main(["budget", "--terms", "init.attitude,init.azimuth,accel.bias", "--dt", "0.05", "--output-every", "50",
                 "--alignment", "optical", "--out", str(b)]) == 0
    text = (b / "budget.md").read_text()
    assert "init.attitude" in text and "init.azimuth" in text


def test_float_covariance_with_alignment_matches_double(lv_coarse):
    """The float propagation (scalar="float") of the aligned, correlated case: its σ at every output
    equal the double ones to the float accumulation bound n·u_f = 10⁴·6e-8 = 6e-4 (tolerance 2e-3)."""
    kw = dict(terms=("gyro.bias", "accel.bias", "init.velocity"), output_every=50.0, init=INIT, alignment=OPTICAL)
    d = sins.covariance(lv_coarse, **kw)
    f = sins.covariance(lv_coarse, scalar="float", **kw)
    for key in ("sigma_R_B", "sigma_V_B", "sigma_phi_B"):
        np.testing.assert_allclose(getattr(f, key)[1:], getattr(d, key)[1:], rtol=2e-3)
