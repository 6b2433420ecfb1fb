"""Tests of sins.allan_deviation / read_ieee_coefficients: exact closed forms of structured
sequences, the white-noise closed form within the estimate's own interval, the interval against
SciPy's chi-square, shapes, custom τ, the IEEE read-back, validation errors.
(The statistical round trips of every IEEE term are in tests/cpp/analysis/test_allan.cpp.)"""
import math

import numpy as np
import pytest

import sins


def test_exact_closed_forms_of_structured_sequences():
    # Exact values of the overlapping Allan variance (IEEE 952 C.1, σ² = ½·E(ȳ_{j+m} − ȳ_j)²) of
    # two deterministic sequences, derived by hand, not by the estimator's formula:
    #  * y_k = a·(−1)^k + c: an m-average is c ± a/m for odd m (alternating in j) and exactly c
    #    for even m, so σ² = 2a²/m² (odd m) and 0 (even m). An off-by-one in the cluster indexing
    #    swaps the two cases.
    #  * a ramp y_k = R·k·T0: adjacent m-averages differ by R·τ, σ² = (R·τ)²/2 for every m.
    dt, n = 0.01, 20001
    k = np.arange(n)
    a, c = 0.7, 0.3
    taus = [0.01, 0.02, 0.05, 0.3, 7.0, 7.01, 100.0]
    r = sins.allan_deviation(a * (-1.0) ** k + c, dt, taus=taus)
    assert list(r.m) == [1, 2, 5, 30, 700, 701, 10000]
    for m, av in zip(r.m, r.avar):
        # Round-off: the phase is a Kahan-summed cumulative sum of |y| ≤ 1, so each second
        # difference carries ≈ 4 ulps of O(1): 1e-14 relative to 2a²/m², 1e-28 absolute at even m.
        if m % 2:
            assert av == pytest.approx(2 * a * a / (m * m), rel=1e-12)
        else:
            assert abs(av) < 1e-26
    R = 3e-4
    rr = sins.allan_deviation(R * k * dt, dt, taus=taus)
    # The ramp's phase reaches R·T0·n²/8 ≈ 150, whose ulp (3e-14) against the m = 1 second
    # difference R·T0 = 3e-6 is 1e-8 relative per term (×2 in σ²): 1e-7.
    np.testing.assert_allclose(rr.avar, (R * rr.tau) ** 2 / 2, rtol=1e-7)
    np.testing.assert_allclose(rr.tau, rr.m * dt, rtol=1e-15)
    np.testing.assert_array_equal(r.n_terms, n - 2 * r.m + 1)


def test_white_noise_closed_form_within_the_interval():
    # Rate white noise of density N: σ(τ) = N/√τ (IEEE 952 C.1.2). N = 1e-3, 100 Hz, 400 s.
    dt, N = 0.01, 1e-3
    x = sins.NormalStream(1, 0, "gyro", sins.ErrorTerm.white_noise).fill(40000) * (N / math.sqrt(dt))
    r = sins.allan_deviation(x, dt, noise="white_fm", confidence=0.999)
    theory = N / np.sqrt(r.tau)
    assert np.all(r.ci_low <= theory) and np.all(theory <= r.ci_high)
    c = sins.read_ieee_coefficients(r)
    i1 = int(np.argmin(np.abs(r.tau - 1.28)))  # the octave point nearest 1 s
    lo, hi = r.ci_low[i1] / r.adev[i1], r.ci_high[i1] / r.adev[i1]
    assert c["N"] * lo <= N <= c["N"] * hi
    taus, adev, ci = r  # unpacks as a tuple
    assert ci.shape == (len(taus), 2)
    # The interval is edf·σ̂²/χ² (SP 1065 eq. 45) at the requested level: against SciPy's χ²
    # quantiles (an independent implementation) for the EDF the result reports.
    chi2 = pytest.importorskip("scipy.stats").chi2
    np.testing.assert_allclose(ci[:, 0], adev * np.sqrt(r.edf / chi2.ppf(0.9995, r.edf)), rtol=1e-12)
    np.testing.assert_allclose(ci[:, 1], adev * np.sqrt(r.edf / chi2.ppf(0.0005, r.edf)), rtol=1e-12)


def test_columns_rates_and_increments():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((5000, 3))
    r = sins.allan_deviation(x, 0.02)
    assert r.adev.shape == (len(r.tau), 3) and r.adev_ci.shape == (len(r.tau), 3, 2)
    for j in range(3):
        np.testing.assert_allclose(r.adev[:, j], sins.allan_deviation(np.ascontiguousarray(x[:, j]), 0.02).adev, rtol=1e-14)
    ri = sins.allan_deviation(x * 0.02, 0.02, input="increment")
    np.testing.assert_allclose(ri.adev, r.adev, rtol=1e-12)
    coeffs = sins.read_ieee_coefficients(r)
    assert isinstance(coeffs, list) and len(coeffs) == 3


def test_read_ieee_coefficients_on_model_curves():
    tau = np.logspace(-3, 5, 161)
    ad = sins.model_adev(tau, Q=2e-6, N=3e-5, K=4e-8, R=1e-11)
    c = sins.read_ieee_coefficients(tau, ad)
    for k, v in dict(Q=2e-6, N=3e-5, K=4e-8, R=1e-11).items():
        assert c[k] == pytest.approx(v, rel=1e-6)
    B = 5e-6
    g = sins.model_adev(tau, gauss_markov=(sins.gauss_markov_sigma_from_bias_instability(B), 7.0))
    cg = sins.read_ieee_coefficients(tau, g)
    assert cg["B"] == pytest.approx(B, rel=1e-3)
    assert cg["tau_B"] == pytest.approx(1.8926 * 7.0, rel=0.02)


def test_tactical_mems_gyro_curve_reads_its_datasheet():
    # 200 Hz, 2000 s of the tactical MEMS gyro's noise terms only (ARW 0.1 °/√h, RRW 2 °/h/√h,
    # B 1 °/h as a Gauss–Markov with T_c = 300 s).
    p = sins.gyro_tactical_mems()
    q = sins.SensorErrorParams(white_noise_density=p.white_noise_density, rate_random_walk=p.rate_random_walk,
                               bias_instability_sigma=p.bias_instability_sigma,
                               bias_instability_time=p.bias_instability_time)
    dt = 0.005
    y = sins.corrupt(np.zeros((400000, 3)), q, dt, seed=9, form="rate")[:, 0]
    r = sins.allan_deviation(y, dt, taus=np.logspace(-2, 2, 41), noise="white_fm", confidence=0.999)
    N, K, sb, Tc = p.white_noise_density[0], p.rate_random_walk[0], p.bias_instability_sigma[0], p.bias_instability_time
    # Sum of the terms' Allan variances (continuous forms; the discrete ones differ by O(dt/τ),
    # < 1e-3 of the total at τ ≥ 0.01 s for these terms, far inside the interval).
    theory = np.sqrt(sins.allan_variance_white(N, r.tau) + sins.allan_variance_rate_random_walk(K, r.tau)
                     + sins.allan_variance_gauss_markov(sb, Tc, r.tau))
    assert np.all(r.ci_low <= theory) and np.all(theory <= r.ci_high)
    # White noise dominates here: the read-back N is the ARW within the 1 s point's interval.
    i1 = int(np.argmin(np.abs(r.tau - 1.0)))
    c = sins.read_ieee_coefficients(r)
    assert c["N"] * r.ci_low[i1] / r.adev[i1] <= N <= c["N"] * r.ci_high[i1] / r.adev[i1]


@pytest.mark.parametrize("kwargs, exc, name", [
    (dict(x=np.zeros(100, dtype=np.float32)), TypeError, "x"),
    (dict(x=[1.0, 2.0, 3.0, 4.0]), TypeError, "x"),
    (dict(x=np.zeros((10, 2, 2))), ValueError, "x"),
    (dict(x=np.array([1.0, np.nan, 2.0, 3.0])), ValueError, "x"),
    (dict(x=np.zeros(2)), ValueError, "x"),
    (dict(dt=0.0), ValueError, "dt"),
    (dict(dt=float("nan")), ValueError, "dt"),
    (dict(taus=[-1.0]), ValueError, "taus"),
    (dict(taus=np.ones((2, 2))), ValueError, "taus"),
    (dict(input="phase"), ValueError, "input"),
    (dict(noise="pink"), ValueError, "noise"),
    (dict(confidence=1.5), ValueError, "confidence"),
])
def test_validation(kwargs, exc, name):
    kw = dict(x=np.zeros(100), dt=0.01)
    kw.update(kwargs)
    args = {k: v for k, v in kw.items() if k in ("x", "dt", "taus")}
    extra = {k: v for k, v in kw.items() if k not in args}
    with pytest.raises(exc, match=name):
        sins.allan_deviation(**args, **extra)


def test_octave_taus_of_a_million_samples():
    # The README times 10⁷ samples (23 octave τ); the time is a benchmark (a wall-clock bound is
    # flaky on a shared machine): benchmarks/python/bench_python.py. Here the same call at 10⁶
    # samples: τ = m·dt for m = 1, 2, 4, …, 2^k ≤ (n − 1)/2, i.e. k = 18 and 19 τ.
    x = sins.NormalStream(2, 0, "gyro", sins.ErrorTerm.white_noise).fill(1_000_000)
    r = sins.allan_deviation(x, 0.005)
    np.testing.assert_allclose(r.tau, 0.005 * 2.0 ** np.arange(19), rtol=1e-15)
