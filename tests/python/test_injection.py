"""Python API of the injection elements (sins.injection_elements / injection_jacobian / rsw_from_B).
The element function and its Jacobian are tested in depth in tests/cpp/analysis/test_injection.cpp;
here: the binding against an independent numpy construction (Vallado's COE2RV), the vectorised
form, a closed form through the Jacobian, and argument validation."""
import numpy as np
import pytest

import sins

MU = 3.986004418e14
K = np.array([0.0, 0.0, 1.0])
X0 = np.array([1.0, 0.0, 0.0])


def coe2rv(a, e, i, raan, argp, nu):
    """Perifocal state rotated by R3(-raan) R1(-i) R3(-argp) (Vallado alg. 10), in numpy."""
    p = a * (1 - e * e)
    r = p / (1 + e * np.cos(nu))
    r_pf = np.array([r * np.cos(nu), r * np.sin(nu), 0.0])
    v_pf = np.sqrt(MU / p) * np.array([-np.sin(nu), e + np.cos(nu), 0.0])

    def rz(x):
        return np.array([[np.cos(x), -np.sin(x), 0], [np.sin(x), np.cos(x), 0], [0, 0, 1]])

    def rx(x):
        return np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])

    m = rz(raan) @ rx(i) @ rz(argp)
    return m @ r_pf, m @ v_pf


def test_elements_of_a_coe2rv_state_and_vectorised_rows():
    coe = (6378137.0 + 700e3, 0.05, np.radians(98.0), 1.1, 0.7, -0.4)
    R, V = coe2rv(*coe)
    el = sins.injection_elements(R, V, K, X0)
    assert sins.injection_element_names()[:5] == ["a", "e", "i", "raan", "u"]
    # ~60 floating-point operations: a few hundred ulps of each quantity.
    assert el["a"] == pytest.approx(coe[0], rel=1e-13)
    assert el["e"] == pytest.approx(coe[1], abs=1e-13)
    assert el["i"] == pytest.approx(coe[2], abs=1e-13)
    assert el["raan"] == pytest.approx(coe[3], abs=1e-13)
    assert el["u"] == pytest.approx(coe[4] + coe[5], abs=1e-13)
    rows = sins.injection_elements(np.stack([R, 2 * R]), np.stack([V, V / 2]), K, X0)
    assert rows["a"].shape == (2,)
    assert rows["a"][0] == el["a"]


def test_jacobian_gives_the_vis_viva_sensitivity_at_a_circular_orbit():
    a = 6378137.0 + 360e3
    v = np.sqrt(MU / a)
    R, V = np.array([a, 0.0, 0.0]), np.array([0.0, v * np.cos(0.9), v * np.sin(0.9)])
    J = sins.injection_jacobian(R, V, K, X0)
    M = sins.rsw_from_B(R, V)
    assert J.shape == (14, 6)
    # δa = 2a·δv/v for a tangential δv (vis-viva, first order), to round-off.
    assert J[0, 3:] @ M[1] == pytest.approx(2 * a / v, rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(R_B=np.zeros(3)), "R_B"),
        (dict(R_B=np.array([7e6, 0.0, np.nan])), "R_B"),
        (dict(V_B=np.zeros(2)), "V_B"),
        (dict(spin_axis_B=np.array([0.0, 0.0, 2.0])), "spin_axis_B"),
        (dict(node_reference_B=np.array([0.0, 0.0, 1.0])), "node_reference_B"),
    ],
)
def test_bad_arguments_are_named(kwargs, name):
    args = dict(R_B=np.array([7e6, 0.0, 0.0]), V_B=np.array([0.0, 7.5e3, 0.0]), spin_axis_B=K, node_reference_B=X0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        sins.injection_elements(**args)


# ---- sins.injection: moments of the injection error ----------------------------------------------
from scipy import stats  # noqa: E402  (test-only reference for the Rice distribution)

from sins import injection  # noqa: E402


def _circular_state(inc=0.9, alt=360e3):
    a = 6378137.0 + alt
    v = np.sqrt(MU / a)
    return np.array([a, 0.0, 0.0]), np.array([0.0, v * np.cos(inc), v * np.sin(inc)])


@pytest.mark.parametrize("nu_over_sigma", [0.0, 3.0, 30.0])  # polar rule (≤ 12 σ) and Gauss–Hermite (> 12 σ)
def test_norm_moments_match_the_rice_distribution(nu_over_sigma):
    # z = (δa, δk, δh) ~ N(0, diag(σa², σ², σ²)) about a target eccentricity vector (ν, 0): the
    # injected e = |(ν + δk, δh)| is Rice(ν/σ, scale σ), independent of δa. Then
    #   E[δe] = E[e] − ν,  E[δe²] = E[e²] − 2ν·E[e] + ν², E[e²] = ν² + 2σ²;
    #   δh_p = (a0 + δa)(1 − e) − a0(1 − ν): E[δh_p] = −a0·(E[e] − ν),
    #   E[δh_p²] = σa²·E[(1 − e)²] + a0²·E[(e − ν)²]   (δa independent, zero mean).
    sigma, sigma_a, a0 = 1e-4, 800.0, 6.74e6
    nu = nu_over_sigma * sigma
    S = np.diag([sigma_a ** 2, sigma ** 2, sigma ** 2])
    mom = injection._norm_moments(a0, np.array([nu, 0.0]), np.zeros(3), S)
    Ee = stats.rice.mean(nu / sigma, scale=sigma)
    Ee2 = nu ** 2 + 2 * sigma ** 2
    Ede2 = Ee2 - 2 * nu * Ee + nu ** 2
    # Quadrature error ≲ 1e-12 relative (160 × 256 polar nodes; 48² Gauss–Hermite nodes for a
    # function analytic on ±12 σ); SciPy's Rice mean is good to ~1e-14. Allow 1e-9.
    assert mom["e"][0] == pytest.approx(Ee - nu, rel=1e-9, abs=1e-9 * sigma)
    assert mom["e"][1] == pytest.approx(Ede2, rel=1e-9)
    assert mom["h_perigee"][0] == pytest.approx(-a0 * (Ee - nu), rel=1e-9, abs=1e-9 * a0 * sigma)
    E1me2 = 1 - 2 * Ee + Ee2
    assert mom["h_perigee"][1] == pytest.approx(sigma_a ** 2 * E1me2 + a0 ** 2 * Ede2, rel=1e-9)
    assert mom["h_apogee"][0] == pytest.approx(a0 * (Ee - nu), rel=1e-9, abs=1e-9 * a0 * sigma)


def test_injection_accuracy_matches_sampled_injection_errors_at_a_circular_orbit():
    # Independent route: draw δx ~ N(0, P) and evaluate the exact element function at the guided
    # true state x* − δx (C++ injection_elements, vectorised). Tolerance: 4 standard errors of
    # each sampled RMS (from the sample's own spread of X²), plus the linearisation error of
    # δk, δh, δa ~ |δx|/r ≈ 1e-4 relative, far below it.
    R, V = _circular_state()
    rng = np.random.default_rng(7)
    A = rng.normal(size=(6, 6))
    P = A @ A.T * np.diag([300.0, 300.0, 300.0, 0.3, 0.3, 0.3]) ** 2 / 6.0
    P = 0.5 * (P + P.T)
    n = 200_000
    dx = rng.multivariate_normal(np.zeros(6), P, size=n)
    e_true = sins.injection_elements(R - dx[:, :3], V - dx[:, 3:], K, X0)
    e_star = sins.injection_elements(R, V, K, X0)
    acc = injection.injection_accuracy(P, R, V, K, X0)
    for name in ("a", "i", "eq_k", "eq_h", "e", "h_perigee", "h_apogee"):
        d = e_true[name] - e_star[name]
        ms = np.mean(d * d)
        se = np.std(d * d) / np.sqrt(n)
        assert acc.rms[name] ** 2 == pytest.approx(ms, abs=4 * se), name
    # The mean of the norm elements is not zero (δe ≥ 0 at a circular target).
    d = e_true["h_apogee"] - e_star["h_apogee"]
    assert acc.mean["h_apogee"] == pytest.approx(np.mean(d), abs=4 * np.std(d) / np.sqrt(n))
    assert acc.mean["h_apogee"] > 0 > acc.mean["h_perigee"]


def _rv2coe_apsides(R, V):
    """e, h_perigee, h_apogee of (n, 3) states by Vallado's RV2COE (alg. 9) in numpy, not the library:
    e_vec = ((v² − μ/r)·R − (R·V)·V)/μ, a = −μ/(2ε), h_p,a = a(1 ∓ e) − R_E."""
    r = np.linalg.norm(R, axis=1)
    v2 = np.einsum("ij,ij->i", V, V)
    rv = np.einsum("ij,ij->i", R, V)
    e = np.linalg.norm(((v2 - MU / r)[:, None] * R - rv[:, None] * V) / MU, axis=1)
    a = -MU / (2.0 * (0.5 * v2 - MU / r))
    return {"e": e, "h_perigee": a * (1 - e) - 6378137.0, "h_apogee": a * (1 + e) - 6378137.0}


def test_injection_accuracy_of_the_norm_elements_at_an_elliptic_cutoff():
    # A 200 × 400 km target inserted at perigee (e = 0.015, ν = 0): e, h_perigee, h_apogee are smooth
    # there, and injection_accuracy's exact-norm quadrature must give the sampled RMS of the guided
    # true state x* − δx, δx ~ N(0, P), with the elements from the test's own RV2COE.
    rp, ra = 6378137.0 + 200e3, 6378137.0 + 400e3
    R, V = coe2rv(0.5 * (rp + ra), (ra - rp) / (ra + rp), 0.9, 0.3, 0.5, 0.0)
    rng = np.random.default_rng(11)
    A = rng.normal(size=(6, 6))
    P = A @ A.T * np.diag([300.0, 300.0, 300.0, 0.3, 0.3, 0.3]) ** 2 / 6.0
    P = 0.5 * (P + P.T)
    n = 200_000
    dx = rng.multivariate_normal(np.zeros(6), P, size=n)
    star = _rv2coe_apsides(R[None, :], V[None, :])
    true = _rv2coe_apsides(R - dx[:, :3], V - dx[:, 3:])
    assert star["h_perigee"][0] == pytest.approx(200e3, abs=1e-6) and star["h_apogee"][0] == pytest.approx(400e3, abs=1e-6)
    acc = injection.injection_accuracy(P, R, V, K, X0)
    # The circular closed form RMS(δh) = √(σ_a² + a²·tr Σ_kh), right only at e = 0, for contrast.
    J = sins.injection_jacobian(R, V, K, X0)
    names = list(injection.ELEMENTS)
    Jz = J[[names.index("a"), names.index("eq_k"), names.index("eq_h")]]
    Sz = Jz @ P @ Jz.T
    circ = np.sqrt(Sz[0, 0] + (0.5 * (rp + ra)) ** 2 * (Sz[1, 1] + Sz[2, 2]))
    for name in ("e", "h_perigee", "h_apogee"):
        d = true[name] - star[name]
        ms = np.mean(d * d)
        se = np.std(d * d) / np.sqrt(n)
        # Tolerance: 4 standard errors of the sampled mean square (from its own spread over n draws; one
        # is √(2/n) = 0.32 % of it for a Gaussian δ), plus the first-order model's error ~ |δx|/r ≈ 1e-4
        # relative. Measured: the quadrature's RMS² within 0.3-0.4 % of the sampled one.
        assert acc.rms[name] ** 2 == pytest.approx(ms, abs=4 * se + 1e-4 * ms), name
        if name != "e":
            assert abs(circ ** 2 - ms) > 20 * se, name   # the e = 0 shortcut would fail this test
    # A tangential burn at perigee moves the apogee, not the perigee: σ(h_p) ≪ σ(h_a) here.
    assert acc.rms["h_perigee"] < 0.5 * acc.rms["h_apogee"]


def test_circular_closed_forms_through_the_covariance():
    # A tangential velocity error of σ gives δa = 2a·δv/v; RSW components read back the error.
    R, V = _circular_state()
    a, v = np.linalg.norm(R), np.linalg.norm(V)
    M = sins.rsw_from_B(R, V)
    sig = 0.5
    P = np.zeros((6, 6))
    P[3:, 3:] = sig ** 2 * np.outer(M[1], M[1])
    acc = injection.injection_accuracy(P, R, V, K, X0)
    assert acc.rms["a"] == pytest.approx(2 * a * sig / v, rel=1e-9)
    assert acc.sigma_V_rsw == pytest.approx([0.0, sig, 0.0], abs=1e-12)
    # δh_apogee = 4a·δv/v for δv > 0 and δh_perigee = −4a·|δv|/v for δv < 0: each is hit half the
    # time, so E[δh²] = ½·(4a·σ/v)² for both, to first order: the product δa·e of the exact
    # h = (a + δa)(1 ± e) adds a relative O(σ/v) = 6.5e-5; allow 3σ/v.
    assert acc.rms["h_apogee"] == pytest.approx(np.sqrt(0.5) * 4 * a * sig / v, rel=3 * sig / v)
    assert acc.rms["h_perigee"] == pytest.approx(np.sqrt(0.5) * 4 * a * sig / v, rel=3 * sig / v)


def test_requirement_allocation_meets_the_requirement_with_equality():
    R, V = _circular_state()
    M = sins.rsw_from_B(R, V)
    # Two terms: a along-track velocity error and a cross-track one.
    P1 = np.zeros((6, 6)); P1[3:, 3:] = 0.4 ** 2 * np.outer(M[1], M[1])
    P2 = np.zeros((6, 6)); P2[3:, 3:] = 0.2 ** 2 * np.outer(M[2], M[2])
    P2[:3, :3] = 200.0 ** 2 * np.outer(M[0], M[0])
    req = {"h_perigee": 3000.0, "i": 5e-5}
    out = injection.allocate_requirements({"t1": (P1, None), "t2": (P2, None)}, req, R, V, K, X0)
    for t, (Pt, other) in {"t1": (P1, P2), "t2": (P2, P1)}.items():
        s = out[t]["with_others"]
        acc = injection.injection_accuracy(other + s * s * Pt, R, V, K, X0)
        lim = out[t]["with_others_limited_by"]
        assert acc.rms[lim] == pytest.approx(req[lim], rel=1e-9)
        assert all(acc.rms[n] <= req[n] * (1 + 1e-9) for n in req)
        s = out[t]["alone"]
        acc = injection.injection_accuracy(s * s * Pt, R, V, K, X0)
        assert acc.rms[out[t]["alone_limited_by"]] == pytest.approx(req[out[t]["alone_limited_by"]], rel=1e-9)
    # The others alone already break a requirement: no room for the term.
    tight = {"i": 0.5 * 0.2 / np.linalg.norm(V)}
    out = injection.allocate_requirements({"t1": (P1, None), "t2": (P2, None)}, tight, R, V, K, X0)
    assert out["t1"]["with_others"] == 0.0 and out["t1"]["with_others_limited_by"] == "i"
    # An along-track error leaves i unchanged (its Jacobian entry is zero up to round-off, ~1e-9
    # of 1/v), so alone the term may grow by orders of magnitude.
    assert out["t1"]["alone"] > 1e6
    with pytest.raises(ValueError, match="requirements: unknown element 'h_perigeee'"):
        injection.allocate_requirements({"t1": (P1, None)}, {"h_perigeee": 1.0}, R, V, K, X0)
    with pytest.raises(ValueError, match="requirements: i must be a positive"):
        injection.allocate_requirements({"t1": (P1, None)}, {"i": -1.0}, R, V, K, X0)


# ---- along the launch-vehicle truth: Monte Carlo against the covariance ---------------------------
from scipy.stats import chi2, norm  # noqa: E402


@pytest.fixture(scope="module")
def lv_truth():
    return sins.launch_vehicle_trajectory(dt=0.05)  # coarse step: both routes see the same truth


def test_monte_carlo_element_errors_agree_with_the_covariance(lv_truth):
    # 1000 runs per paper term. Gaussian elements: runs·rms²/σ² ~ χ²_runs; the norm elements
    # (e, h_perigee, h_apogee) are not Gaussian: their mean square is checked with the normal
    # approximation of the sample mean of X² (standard error from the sample's own 4th moment).
    # Family-wise 99 % over the 6 × 14 checks (Bonferroni: per check 1 − 0.01/84).
    runs, m = 1000, 6 * len(injection.ELEMENTS)
    alpha = 0.01 / m
    lo_q, hi_q = chi2.ppf(alpha / 2, runs), chi2.ppf(1 - alpha / 2, runs)
    z = norm.ppf(1 - alpha / 2)
    b = sins.error_budget(lv_truth, terms="paper", output_every=500.0, store_covariance=True)
    cov = injection.budget_injection(b, lv_truth)
    for term in sins.PAPER_TERMS:
        mc = sins.monte_carlo(lv_truth, terms=term, runs=runs, seed=11, output_every=500.0, keep_runs=True,
                              progress=False)
        mi = injection.monte_carlo_injection(mc, lv_truth)
        assert mi.t == 500.0
        for n in injection.ELEMENTS:
            s2 = cov[term].rms[n] ** 2
            x2 = mi.errors[n] ** 2
            if n in ("e", "h_perigee", "h_apogee"):
                se = np.std(x2, ddof=1) / np.sqrt(runs)
                assert abs(np.mean(x2) - s2) <= z * se, (term, n)
            else:
                assert lo_q <= runs * np.mean(x2) / s2 <= hi_q, (term, n, np.sqrt(np.mean(x2) / s2))


def test_monte_carlo_injection_of_a_deterministic_tangential_error_gives_the_closed_form(lv_truth):
    # Every realization's navigation error at cutoff is the same along-track velocity error δv:
    # guidance then leaves the true velocity δv short, so (true minus target) δa = −2a·δv/v and
    # the perigee drops by 4a·δv/v (first order; second order a·(δv/v)² ≈ 1e-4 relative here).
    class Result:
        pass

    R, V = lv_truth["R_B"][-1], lv_truth["V_B"][-1]
    M = sins.rsw_from_B(R, V)
    dv = 0.5
    res = Result()
    res.t = np.array([0.0, 500.0])
    res.runs = 3
    res.curves = np.zeros((3, 2, 12))
    res.runs_R_B = res.curves[:, :, 0:3]
    res.runs_V_B = res.curves[:, :, 3:6]
    res.runs_V_B[:, 1, :] = dv * M[1]
    mi = injection.monte_carlo_injection(res, lv_truth)
    a, v = np.linalg.norm(R), np.linalg.norm(V)  # circular cutoff orbit: a = r to 3e-7
    assert mi.mean["a"] == pytest.approx(-2 * a * dv / v, rel=3e-4)
    assert mi.mean["h_perigee"] == pytest.approx(-4 * a * dv / v, rel=3e-4)
    assert np.all(mi.errors["a"] == mi.errors["a"][0])
    np.testing.assert_allclose(mi.rms_V_rsw, [0.0, dv, 0.0], atol=1e-12)


def test_budget_injection_needs_the_covariance(lv_truth):
    b = sins.error_budget(lv_truth, terms="gyro.bias", output_every=500.0)
    with pytest.raises(ValueError, match="store_covariance"):
        injection.budget_injection(b, lv_truth)
    b = sins.error_budget(lv_truth, terms="gyro.bias", output_every=500.0, store_covariance=True)
    with pytest.raises(ValueError, match="t: 250"):
        injection.budget_injection(b, lv_truth, t=250.0)


def test_allocated_sensor_sigma_meets_the_requirement_when_the_budget_is_recomputed(lv_truth):
    # Scale the term's parameter to its allocated value, recompute the covariance budget from
    # scratch (C++), and the limiting element's RMS equals the requirement: exact in the linear
    # model (P ∝ σ²), so to the bisection's 1e-13 and the budget's round-off; allow 1e-9.
    from sins.montecarlo import default_sensor as _default_sensor

    k, x0 = injection.equator_frame(lv_truth["spin_axis_B"])
    R, V = lv_truth["R_B"][-1], lv_truth["V_B"][-1]
    req = injection.parse_requirements("h_perigee=15km,i=0.05deg", sigma_level=3.0)
    assert req["h_perigee"] == pytest.approx(5000.0) and req["i"] == pytest.approx(np.radians(0.05) / 3)
    b = sins.error_budget(lv_truth, terms="paper", output_every=500.0, store_covariance=True)
    parts = {n: (r.covariance[-1], None) for n, r in b.contributions.items()}
    alloc = injection.allocate_requirements(parts, req, R, V, k, x0)
    for term, key, terms in (("gyro.bias", "alone", "gyro.bias"), ("accel.bias", "with_others", "paper")):
        sensor, kind = term.split(".")
        params = {"gyro": _default_sensor("gyro"), "accel": _default_sensor("accel")}
        p = params[sensor]
        p.bias_sigma = np.asarray(p.bias_sigma) * alloc[term][key]
        b2 = sins.error_budget(lv_truth, gyro=params["gyro"], accel=params["accel"], terms=terms, output_every=500.0,
                               store_covariance=True)
        acc = injection.budget_injection(b2, lv_truth)["RSS"]
        lim = alloc[term][f"{key}_limited_by"]
        assert acc.rms[lim] == pytest.approx(req[lim], rel=1e-9), (term, key, lim)
        assert all(acc.rms[n] <= req[n] * (1 + 1e-9) for n in req)


@pytest.mark.parametrize("text, match", [
    ("h_perigee=5", "h_perigee needs a unit"),
    ("h_perigee=5 kg", "unit 'kg' is not a length unit"),
    ("hp=5km", "unknown element 'hp'"),
    ("i=-0.05deg", "i must be > 0"),
    ("i=0.05deg,i=0.1deg", "i is given twice"),
    ("i:0.05deg", "cannot read"),
])
def test_bad_requirements_name_the_entry(text, match):
    with pytest.raises(ValueError, match=match):
        injection.parse_requirements(text)


@pytest.fixture(scope="module")
def paper_injection_5ms():
    """The README's scenario: the default launch at the paper's T0 = 5 ms, Table 1 sensors, the
    covariance budget of the six paper terms at cutoff, and its injection accuracy per term."""
    tr = sins.launch_vehicle_trajectory()
    b = sins.error_budget(tr, terms="paper", output_every=500.0, store_covariance=True)
    return tr, b, injection.budget_injection(b, tr)


def test_readme_injection_table_regression_pin(paper_injection_5ms):
    # A regression pin, not evidence: the README's table of the paper scenario was written by this
    # code, and this re-checks the README against it (a change of the budget or of the element
    # mapping shows up here). The element mapping itself is tested against closed forms and the
    # Monte Carlo above. Figures rounded to 3–4 significant digits ("49 740"-style to 4): 0.5 %.
    import pathlib
    import re

    readme = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    sec = readme[readme.index("## Injection accuracy"):]
    rows = re.findall(r"^\| (gyro|accel) ([a-z ]+) \| ([^|]+) \| ([^|]+) \| ([^|]+) \| ([^|]+) \|$", sec, re.M)
    assert len(rows) == 6

    def num(s):
        s = s.strip().replace(" ", "").replace("·10⁻⁵", "e-5")
        return float(s)

    _tr, _b, acc = paper_injection_5ms
    for sensor, kind, a, i, hp, ha in rows:
        term = f"{sensor}.{kind.strip().replace(' ', '_')}"
        r = acc[term].rms
        assert r["a"] == pytest.approx(num(a), rel=5e-3), term
        assert np.degrees(r["i"]) == pytest.approx(num(i), rel=2e-2), term  # 2 digits shown
        assert r["h_perigee"] == pytest.approx(num(hp), rel=5e-3), term
        assert r["h_apogee"] == pytest.approx(num(ha), rel=5e-3), term


def test_readme_injection_figures_from_allocate_requirements(paper_injection_5ms):
    # README, "Injection accuracy": "in h_perigee the gyro bias is 79× the larger gyro noise term and
    # the accelerometer bias 418× the larger accelerometer noise term; in i, 60× and 179×. With
    # requirements of 3σ h_perigee ≤ 5 km and i ≤ 0.05°, the gyro bias alone may reach 0.17 °/h and
    # the accelerometer bias 141 µg (the paper's 0.06 m/s² ≈ 6 100 µg alone misses h_perigee by
    # ×43)". Each number derived here from the budget and sins.injection.allocate_requirements and
    # compared at the digits written (measured 79.1, 417.9, 60.5, 178.5; 0.1727 °/h, 141.08 µg,
    # 6118 µg, ×43.4). The allocation's own correctness (recomputing the budget at the allocated σ
    # meets the requirement with equality) is tested above.
    tr, b, acc = paper_injection_5ms
    for element, sensor, written in (("h_perigee", "gyro", 79), ("h_perigee", "accel", 418),
                                     ("i", "gyro", 60), ("i", "accel", 179)):
        noise = max(acc[f"{sensor}.white_noise"].rms[element], acc[f"{sensor}.random_walk"].rms[element])
        ratio = acc[f"{sensor}.bias"].rms[element] / noise
        assert round(ratio) == written, (element, sensor, ratio)

    req = injection.parse_requirements("h_perigee=5km,i=0.05deg", sigma_level=3.0)
    k, x0 = injection.equator_frame(tr["spin_axis_B"])
    # "alone": each bias term by itself (the other terms' values do not enter; one term per call
    # keeps the bisections to the two that are quoted).
    alloc = {}
    for term in ("gyro.bias", "accel.bias"):
        r = b.contributions[term]
        part = {term: (r.covariance[-1], np.concatenate([r.mean_R_B[-1], r.mean_V_B[-1]]))}
        alloc[term] = injection.allocate_requirements(part, req, tr["R_B"][-1], tr["V_B"][-1], k, x0)[term]
    # Table 1's biases (the presets the budget used by default), in datasheet units.
    gyro_bias_dph = float(np.max(sins.gyro_oius1000mm(0.005).bias_sigma)) * 180 / np.pi * 3600
    accel_bias_ug = float(np.max(sins.accel_ce1940(0.005).bias_sigma)) / 9.80665e-6
    assert round(gyro_bias_dph, 1) == 0.5 and round(accel_bias_ug, -2) == 6100  # "0.06 m/s² ≈ 6 100 µg"
    gyro_allowed = gyro_bias_dph * alloc["gyro.bias"]["alone"]
    accel_allowed = accel_bias_ug * alloc["accel.bias"]["alone"]
    assert round(gyro_allowed, 2) == 0.17, gyro_allowed                         # "0.17 °/h"
    assert round(accel_allowed) == 141, accel_allowed                           # "141 µg"
    assert alloc["gyro.bias"]["alone_limited_by"] == alloc["accel.bias"]["alone_limited_by"] == "h_perigee"
    assert round(accel_bias_ug / accel_allowed) == 43                           # "misses h_perigee by ×43"
    assert round(acc["accel.bias"].rms["h_perigee"] / req["h_perigee"]) == 43   # the same, as RMS / requirement


def test_budget_cli_writes_injection_and_requirement_tables(tmp_path):
    import csv
    import subprocess
    import sys

    out = tmp_path / "b"
    r = subprocess.run([sys.executable, "-m", "sins", "budget", "--dt", "0.05", "--out", str(out),
                        "--require", "h_perigee=15km,i=0.05deg", "--require-sigma", "3"],
                       capture_output=True, text=True, env={**__import__("os").environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    for f in ("injection.csv", "injection.md", "injection.png", "requirements.csv", "requirements.md"):
        assert (out / f).stat().st_size > 0, f
    rows = list(csv.DictReader(open(out / "requirements.csv")))
    assert [x["term"] for x in rows] == list(sins.PAPER_TERMS)
    gb = next(x for x in rows if x["term"] == "gyro.bias")
    # The given value is reported in °/h: Table 1 gyro bias 2.5e-6 rad/s = 0.5157 °/h.
    assert gb["unit"] == "deg/h" and gb["limited_by_alone"] in ("h_perigee", "i")
    assert float(gb["given"]) == pytest.approx(2.5e-6 * 180 / np.pi * 3600, rel=1e-9)


def test_paper_job_reports_the_injection_accuracy(tmp_path):
    # The paper job (coarse step, 4 runs) writes the injection table, figure and npz arrays; its
    # covariance column is the budget route's (same truth and sensors), its Monte Carlo column
    # the RMS of the stored realizations.
    import csv

    job = sins.paper.reproduce(tmp_path / "p", runs=4, dt=0.05, progress=False)
    assert {"injection.csv", "injection.md", "fig_injection.png"} <= set(job.files)
    rows = list(csv.DictReader(open(tmp_path / "p" / "injection.csv")))
    assert [r["term"] for r in rows] == list(sins.PAPER_TERMS)
    report = (tmp_path / "p" / "report.md").read_text()
    assert "## 9. Injection accuracy at cutoff" in report and "same 4 runs per term" in report
    z = np.load(tmp_path / "p" / "paper_results.npz")
    runs = z["gyro.bias.injection.h_perigee.runs"]
    assert runs.shape == (4,)
    gb = next(r for r in rows if r["term"] == "gyro.bias")
    assert float(gb["mc_h_perigee"]) == pytest.approx(np.sqrt(np.mean(runs ** 2)), rel=1e-9)
    b = sins.error_budget(sins.launch_vehicle_trajectory(dt=0.05), terms="gyro.bias", output_every=500.0,
                          store_covariance=True)
    tr = sins.launch_vehicle_trajectory(dt=0.05)
    ref = injection.budget_injection(b, tr)["gyro.bias"].rms["h_perigee"]
    assert float(gb["cov_h_perigee_m"]) == pytest.approx(ref, rel=1e-9)


def test_montecarlo_cli_stores_the_injection_errors_with_keep_runs(tmp_path):
    import os
    import subprocess
    import sys

    out = tmp_path / "mc.npz"
    r = subprocess.run([sys.executable, "-m", "sins", "montecarlo", "--terms", "gyro.bias", "--runs", "8", "--dt",
                        "0.05", "--output-every", "500", "--keep-runs", "--out", str(out)],
                       capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    z = np.load(out)
    d = z["injection.h_perigee.runs"]
    assert d.shape == (8,) and float(z["injection.t"]) == 500.0
    # The RMS interval of a Gaussian element is the χ² one, checked against SciPy
    # (dof = runs = 8 at 95 %).
    from scipy.stats import chi2 as _chi2
    rms = float(z["injection.a.rms"])
    assert float(z["injection.a.rms_lo"]) == pytest.approx(rms * np.sqrt(8 / _chi2.ppf(0.975, 8)), rel=1e-12)
    assert float(z["injection.a.rms_hi"]) == pytest.approx(rms * np.sqrt(8 / _chi2.ppf(0.025, 8)), rel=1e-12)
    assert "injection RMS" in r.stdout
