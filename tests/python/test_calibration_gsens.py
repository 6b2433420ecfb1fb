"""sins.calibration: the gyro's g-sensitivity G (ω̃ = A·ω + G·f + b, docs/calibration.md §2): the
names and groups, its estimate from static positions beside a rate table against the means built
here from the model, the 6-position closed form, the white-noise covariance against its closed
form and against a Monte Carlo, the refusals (a rate table alone; the group asked of the
accelerometer), and the calibrate command with G asked in the plan file."""
from __future__ import annotations

import math

import numpy as np
import pytest

import sins
from sins import calibration as cal

DT = 0.01
SITE = cal.Site(math.radians(45.0))
W = math.radians(20.0)
OFF = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))
ALL = ("bias", "scale_factor", "misalignment")
WITH_G = ALL + ("g_sensitivity",)

# Injected gyro errors (θ order): b ~1e-7 rad/s, k and M ~1e-4, G ~5e-7 rad/s per m/s² (≈ 1 °/h/g).
B = np.array([1e-7, -7e-8, 4e-8])
K = np.array([1.2e-4, -0.8e-4, 0.5e-4])
M = np.zeros((3, 3))
for v, (i, j) in zip([1e-4, -2e-4, 0.7e-4, 1.5e-4, -0.6e-4, 0.9e-4], OFF):
    M[i, j] = v
G = np.array([[5e-7, -2e-7, 1e-7], [3e-7, -6e-7, -1.5e-7], [0.8e-7, 2.5e-7, 4e-7]])
THETA = np.r_[B, K, [M[i, j] for i, j in OFF], G.ravel()]


def true_means(plan, site=SITE):
    """The gyro's and accelerometer's true segment means from the plan's exact increments (plan_truth,
    summed per segment here: not nominal_means, the estimator's regressors)."""
    tr = cal.plan_truth(plan, site, DT)
    edges = np.r_[0, np.cumsum(tr["counts"])]
    mean = lambda a: np.array([a[s:e].sum(axis=0) / ((e - s) * DT) for s, e in zip(edges[:-1], edges[1:])])  # noqa: E731
    return mean(tr["dtheta_S"]), mean(tr["dv_S"])


def measured(w, f):
    """ω̄ = (I + diag(k) + M)·ω̄_true + G·f̄ + b, written out."""
    A = np.eye(3) + np.diag(K) + M
    return w @ A.T + f @ G.T + B


def design21(x, f):
    """(3P, 21) regressors built here from §2's equation: 1 at b_i, x_i at k_i, x_j at M[i, j], f_j at G[i, j]."""
    H = np.zeros((3 * len(x), 21))
    for p in range(len(x)):
        for i in range(3):
            H[3 * p + i, i] = 1.0
            H[3 * p + i, 3 + i] = x[p, i]
            for c, (a, j) in enumerate(OFF):
                if a == i:
                    H[3 * p + i, 6 + c] = x[p, j]
            H[3 * p + i, 12 + 3 * i: 15 + 3 * i] = f[p]
    return H


def rounding_bound(plan, w, f, y):
    """Per parameter, the bound on |θ̂_c − θ_c| from noise-free means: the data's rounding δ moves the
    normalised solution by ≤ κ·|δ| (κ the condition number of the column-normalised weighted design,
    built here), i.e. |Δθ_c|·|h_c| ≤ κ·|W^½δ|; the means are sums of n ≤ n_max increments (the truth
    here, the exact closed form in nominal_means), so |δ| ≤ max(64, n_max)·ε·|ȳ|max per row."""
    H = design21(w, f) * np.sqrt(np.repeat([s.duration for s in plan.segments], 3))[:, None]
    norms = np.linalg.norm(H, axis=0)
    kappa = np.linalg.cond(H / norms)
    n_max = max(round(s.duration / DT) for s in plan.segments)
    return max(64, n_max) * np.finfo(float).eps * kappa * np.abs(y).max() * math.sqrt(plan.duration) / norms


def test_names_and_groups():
    assert len(cal.PARAMETER_NAMES) == 21
    assert cal.PARAMETER_NAMES[12:21] == tuple(f"g_sensitivity[{a},{b}]" for a in "xyz" for b in "xyz")
    assert cal.PARAMETER_GROUPS["g_sensitivity"] == slice(12, 21)
    assert cal.GYRO_ONLY_GROUPS == ("g_sensitivity",)


def test_the_accelerometer_asked_for_g_sensitivity_is_refused_naming_the_group(tmp_path):
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    x = cal.nominal_means(plan, SITE, "accel")
    msg = r"^parameters: the group 'g_sensitivity' is the gyro's only"
    with pytest.raises(ValueError, match=msg):
        cal.estimate(plan, SITE, x, "accel", ("bias", "g_sensitivity"))
    with pytest.raises(ValueError, match=msg):
        cal.residual_covariance(plan, SITE, sins.SensorErrorParams(white_noise_density=1e-3), "accel", DT,
                                ("g_sensitivity",))
    with pytest.raises(ValueError, match=msg):
        cal.calibrated(sins.SensorErrorParams(), sins.SensorErrorParams(), plan, SITE, DT,
                       accel_parameters=("bias", "g_sensitivity"))
    # ... and in a plan file, naming the key
    text = cal.plan_to_toml(plan) + '\n[parameters]\ngyro = ["bias"]\naccel = ["bias", "g_sensitivity"]\n'
    with pytest.raises(ValueError, match=r"^p\.toml: parameters\.accel: the group 'g_sensitivity' is the gyro's only"):
        cal.plan_from_toml(text, "p.toml")
    with pytest.raises(ValueError, match=r"parameters\.gyro: unknown group 'g'"):
        cal.plan_from_toml(cal.plan_to_toml(plan) + '\n[parameters]\ngyro = ["g"]\n', "p.toml")


def test_the_gyro_without_g_sensitivity_is_unchanged():
    # The 12-parameter path: θ (12,), the same numbers as before G existed (the same C++ call).
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    w, f = true_means(plan)
    e = cal.estimate(plan, SITE, measured(w, f * 0), "gyro")
    assert e.theta.shape == (12,) and e.estimated.shape == (12,) and not e.g_sensitivity.any()
    r = cal.residual_covariance(plan, SITE, sins.SensorErrorParams(white_noise_density=1e-6), "gyro", DT)
    assert r.covariance.shape == (12, 12)


def test_estimate_recovers_g_sensitivity_and_the_six_position_closed_form_agrees():
    # 6-position (10 s) + ±Ω table (20°/s, one turn): the static positions put ±g along each axis
    # (G's columns against the bias), the table separates k and M. Noise-free means from the model,
    # so θ̂ = θ to the data's rounding (rounding_bound).
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    w, f = true_means(plan)
    y = measured(w, f)
    e = cal.estimate(plan, SITE, y, "gyro", WITH_G)
    assert e.theta.shape == (21,) and e.estimated.all()
    bound = rounding_bound(plan, w, f, y)
    assert np.all(np.abs(e.theta - THETA) <= bound), (np.abs(e.theta - THETA) / bound)
    assert np.all(bound[12:] < 1e-4 * np.abs(G).ravel())           # the bound is far below G (not vacuous)
    assert np.allclose(e.g_sensitivity, G, rtol=0, atol=bound[12:].max())
    # The classic 6-position form with A = I + K + M from the estimate (the table's part):
    # G[:, j] = (ω̄(j up) − ω̄(j down) − A·(ω_e(j up) − ω_e(j down)))/(2g).
    A = e.sensor_matrix()
    g = SITE.gravity
    for j in range(3):
        up, down = 2 * j, 2 * j + 1
        Gj = (y[up] - y[down] - A @ (w[up] - w[down])) / (2 * g)
        # the form takes f(j up) − f(j down) = 2g·e_j; the library's f_N is vertical to δ = 4.7e-8 m/s²
        # (docs §2), which flips sign between the two: its model error is |G|·δ/g = 4.8e-9·|G| (3e-15)
        assert np.allclose(Gj, e.g_sensitivity[:, j], rtol=0, atol=1e-8 * np.abs(G).max() + bound[12:].max())
    # The fit's residuals vanish to the rounding of the means (sums of n ≤ 1800 increments: n·ε·|ω̄|max,
    # 1.4e-13 rad/s, against nominal_means' closed form); without G they do not (G·f̄ is ~5e-6 rad/s).
    n_max = max(round(s.duration / DT) for s in plan.segments)
    assert np.abs(e.residuals).max() <= n_max * np.finfo(float).eps * np.abs(y).max()
    assert np.abs(cal.estimate(plan, SITE, y, "gyro").residuals).max() > 1e-6


def test_white_covariance_of_g_is_the_six_position_closed_form():
    # A known (A from a rate table, here zero), only b and G from the six positions of dwell T: the
    # normal equations decouple into the up/down pairs (the G[i, j] column is ±g in pair j, the bias
    # column ones), so Var G[i, j] = N²/(2g²T), Var b_i = N²/(6T), every covariance zero. The
    # library's f_N is vertical to δ/g = 4.8e-9, which couples the G columns of one row (f_j·f_l ≠ 0
    # at first order: the covariances, 1e-8 relative to the diagonal scale) and the variances at
    # second order (1e-12 relative).
    T, N = 30.0, 5e-6
    plan = cal.six_position(T)
    r = cal.residual_covariance(plan, SITE, sins.SensorErrorParams(white_noise_density=N), "gyro", DT,
                                ("bias", "g_sensitivity"))
    g = SITE.gravity
    want = np.zeros((21, 21))
    want[:3, :3] = np.eye(3) * N ** 2 / (6 * T)
    want[12:, 12:] = np.eye(9) * N ** 2 / (2 * g ** 2 * T)
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want))) + (want == 0) * N ** 2 / (2 * g ** 2 * T)
    rel = np.where(np.eye(21, dtype=bool), 1e-12, 1e-8)
    assert np.all(np.abs(r.white - want) <= rel * scale)
    assert np.array_equal(r.covariance, r.white)
    assert r.sigma[12] == pytest.approx(N / (g * math.sqrt(2 * T)), rel=1e-12)


def test_white_covariance_with_a_rate_table_is_n2_inverse_normal_matrix():
    # 6-position + ±Ω, all 21: the white part is N²(HᵀWH)⁻¹ with H built here (numpy's inverse of the
    # normal matrix, W = the dwells). Tolerance 1e-9 relative to the diagonal scale: the inverse
    # squares the weighted design's condition (κ² ~ 1e5 here, times ε and the dimension).
    plan, N = cal.six_position(10.0) + cal.rate_table(W, 1), 5e-6
    w, f = true_means(plan)
    r = cal.residual_covariance(plan, SITE, sins.SensorErrorParams(white_noise_density=N), "gyro", DT, WITH_G)
    H = design21(cal.nominal_means(plan, SITE, "gyro"), cal.nominal_means(plan, SITE, "accel"))
    Wt = np.repeat([s.duration for s in plan.segments], 3)
    want = N ** 2 * np.linalg.inv(H.T @ (H * Wt[:, None]))
    d = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    assert np.all(np.abs(r.white - want) <= 1e-9 * d)
    # The measured σ of G (docs/calibration.md §2 quotes them): below the 6-position form N/(g√(2T))
    # of the statics alone, since the table's segments (f̄ = g·e_j, 18 s each) see G[:, j]·g beside
    # the bias the statics pin; above the form with all the time at ±g, N/(g√(2T + 2·T_table)).
    s6, sall = N / (SITE.gravity * math.sqrt(2 * 10.0)), N / (SITE.gravity * math.sqrt(2 * 10.0 + 2 * 18.0))
    print("σ(G) [rad/s/(m/s²)]", r.sigma[12:].round(12), "6-position form", s6, "all at ±g", sall)
    assert np.all((r.sigma[12:] < s6) & (r.sigma[12:] > sall))


def test_a_rate_table_alone_is_refused_naming_the_g_sensitivity():
    site = SITE
    for plan, named in ((cal.rate_table(W, 1, axes="z"), None), (cal.rate_table(W, 1), None)):
        x = cal.nominal_means(plan, site, "gyro")
        with pytest.raises(ValueError) as e:
            cal.estimate(plan, site, x, "gyro", ("bias", "g_sensitivity"))
        msg = str(e.value)
        assert msg.startswith(f"plan: {plan.name!r} cannot separate the gyro parameters bias[x], bias[y], bias[z], "
                              + ", ".join(f"g_sensitivity[{a},{b}]" for a in "xyz" for b in "xyz"))
        assert "static positions with each axis up and down" in msg
    # ... while the 12 are estimated from the three-axis table as before
    plan = cal.rate_table(W, 1)
    cal.estimate(plan, site, cal.nominal_means(plan, site, "gyro"), "gyro")


def test_white_noise_monte_carlo_of_the_means_is_inside_the_chi2_band():
    # 200 realizations of the segment means' white noise (N/√T_p per axis and segment, drawn here from
    # numpy) on the model's noise-free means: θ̂ − θ is zero-mean Gaussian with residual_covariance's
    # white part, so R·mean(e²)/σ² ~ χ²(R) per parameter. Family-wise band over the 21 parameters,
    # two-sided at 1 % overall (Bonferroni: each at 0.01/21).
    R, N = 200, 5e-6
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    w, f = true_means(plan)
    y0 = measured(w, f)
    T = np.array([s.duration for s in plan.segments])
    rng = np.random.default_rng(2027)
    errs = np.array([cal.estimate(plan, SITE, y0 + rng.standard_normal(y0.shape) * (N / np.sqrt(T))[:, None], "gyro",
                                  WITH_G).theta - THETA for _ in range(R)])
    var = cal.residual_covariance(plan, SITE, sins.SensorErrorParams(white_noise_density=N), "gyro", DT,
                                  WITH_G).covariance.diagonal()
    alpha = 0.01 / 21
    lo, hi = sins.chi2_quantile(alpha / 2, R) / R, sins.chi2_quantile(1 - alpha / 2, R) / R
    q = np.mean(errs ** 2, axis=0) / var
    print("ratios", q.round(3), "band", round(lo, 3), round(hi, 3))
    assert np.all((q > lo) & (q < hi)), (q.round(3), lo, hi)


# ---- with the sensor model's g-sensitivity ---------------------------------------------------------------

def _gyro_with_g(white=True):
    g = sins.SensorErrorParams(bias_sigma=1e-6, white_noise_density=5e-6 if white else 0.0, scale_factor_sigma=2e-4,
                               misalignment_sigma=1e-4)
    g.g_sensitivity = G.copy()
    g.g_sensitivity_sigma = 3e-7
    a = sins.SensorErrorParams(bias_sigma=2e-3, white_noise_density=5e-4 if white else 0.0, scale_factor_sigma=2e-4,
                               misalignment_sigma=1e-4)
    return g, a


def test_simulated_calibration_recovers_g_exactly_without_noise():
    # SensorErrorModel with G (fixed + drawn) through the exact truth; noise-free, so the estimate is
    # the realization's 21 parameters to the rounding bound of the means (rounding_bound).
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    g, a = _gyro_with_g(white=False)
    run = cal.simulate_calibration(plan, g, a, seed=3, realization=1, site=SITE, dt=DT, gyro_parameters=WITH_G)
    t = run.truth["gyro"]
    assert t.shape == (21,) and np.all(t[12:] != G.ravel())     # the drawn part is there
    w, f = true_means(plan)
    bound = rounding_bound(plan, w, f, run.means["gyro"])
    assert np.all(np.abs(run.estimates["gyro"].theta - t) <= bound), np.abs(run.estimates["gyro"].theta - t) / bound
    assert np.all(bound[12:] < 1e-4 * np.abs(t[12:]))
    assert run.truth["accel"].shape == (12,)


def test_simulated_monte_carlo_spread_is_inside_the_chi2_band_of_the_predicted_sigma():
    # 200 realizations through SensorErrorModel (white noise, turn-on bias, k, M and G drawn per run);
    # the errors θ̂ − θ are zero-mean with the predicted white covariance (the only noise), so
    # R·mean(e²)/σ² ~ χ²(R) per parameter; family-wise two-sided band at 1 % over the 21 (each 0.01/21).
    R = 200
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    g, a = _gyro_with_g()
    errs, var = [], None
    for r in range(R):
        run = cal.simulate_calibration(plan, g, a, seed=41, realization=r, site=SITE, dt=DT, gyro_parameters=WITH_G,
                                       accel_parameters=())
        errs.append(run.estimates["gyro"].theta - run.truth["gyro"])
        var = run.predicted["gyro"].covariance.diagonal()
    alpha = 0.01 / 21
    lo, hi = sins.chi2_quantile(alpha / 2, R) / R, sins.chi2_quantile(1 - alpha / 2, R) / R
    q = np.mean(np.square(errs), axis=0) / var
    print("ratios", q.round(3), "band", round(lo, 3), round(hi, 3))
    assert np.all((q > lo) & (q < hi)), (q.round(3), lo, hi)


def test_calibrated_sets_g_sensitivity_sigma_to_the_rms_of_the_nine():
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    g, a = _gyro_with_g()
    g2, a2 = cal.calibrated(g, a, plan, SITE, DT, gyro_parameters=WITH_G)
    s = cal.residual_covariance(plan, SITE, g, "gyro", DT, WITH_G).sigma
    assert g2.g_sensitivity_sigma == pytest.approx(math.sqrt(np.mean(s[12:21] ** 2)), rel=1e-15)
    assert not np.asarray(g2.g_sensitivity).any()
    # not asked: copied unchanged
    g3, _ = cal.calibrated(g, a, plan, SITE, DT, gyro_parameters=ALL)
    assert g3.g_sensitivity_sigma == g.g_sensitivity_sigma and np.array_equal(g3.g_sensitivity, G)


def test_calibrate_with_g_asked_writes_the_new_rows(tmp_path, capsys):
    import csv
    import json

    from sins.__main__ import main

    plan_text = ('dwell = "60 s"\n[rate_table]\nrate = "10 deg/s"\nturns = 1\n'
                 '[parameters]\ngyro = ["bias", "scale_factor", "misalignment", "g_sensitivity"]\n'
                 'accel = ["bias", "scale_factor", "misalignment"]\n'
                 + "".join(f"[[positions]]\neuler_deg = {e}\n" for e in ("[0, 90, 0]", "[0, -90, 0]", "[-90, 0, 0]",
                                                                          "[90, 0, 0]", "[180, 0, 0]", "[0, 0, 0]")))
    (tmp_path / "g.toml").write_text(plan_text)
    rc = main(["calibrate", "--plan", str(tmp_path / "g.toml"), "--runs", "2", "--out", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err[-2000:]
    with open(tmp_path / "out" / "residuals.csv", newline="", encoding="utf-8") as fh:
        rows = {(r["sensor"], r["parameter"]): r for r in csv.DictReader(fh)}
    N = sins.gyro_oius1000mm(0.005).white_noise_density[0]
    dpg = math.pi / 180 / 3600 / 9.80665                       # deg/h/g in rad/s per m/s²
    for a in "xyz":
        for b in "xyz":
            r = rows[("gyro", f"g_sensitivity[{a},{b}]")]
            assert r["unit"] == "deg/h/g"
            assert float(r["sigma"]) > 0
    # the rows are the library's residual covariance in deg/h/g (the white part: between the statics'
    # 6-position form N/(g√(2T)) and the form with the table's time at ±g too, as above)
    pf = cal.load_plan(tmp_path / "g.toml")
    r = cal.residual_covariance(pf.plan, pf.site, sins.gyro_oius1000mm(0.005), "gyro", 0.005, pf.parameters["gyro"])
    for c in range(12, 21):
        row = rows[("gyro", cal.PARAMETER_NAMES[c])]
        # the CSV's 10 significant digits: 5e-10 relative
        assert float(row["sigma"]) * dpg == pytest.approx(r.sigma[c], rel=1e-9)
        assert float(row["white"]) * dpg == pytest.approx(math.sqrt(r.white[c, c]), rel=1e-9)
    T6, Tt = 60.0, 2 * math.pi / math.radians(10.0)
    white = float(rows[("gyro", "g_sensitivity[x,x]")]["white"]) * dpg
    assert N / (SITE.gravity * math.sqrt(2 * T6 + 2 * Tt)) < white < N / (SITE.gravity * math.sqrt(2 * T6))
    assert not any(k[0] == "accel" and k[1].startswith("g_sensitivity") for k in rows)
    doc = json.loads((tmp_path / "out" / "calibration.json").read_text())
    assert doc["sensors"]["gyro"]["g_sensitivity[z,y]"]["unit"] == "deg/h/g"
    back = cal.load_plan(tmp_path / "out" / "plan.toml")
    assert back.parameters["gyro"][-1] == "g_sensitivity"


def test_the_binding_takes_the_21_with_f_means_and_refuses_by_name():
    # sins._core.triad_least_squares / triad_design: f_means switches to the gyro's 21 parameters.
    f = sins._core.triad_least_squares
    plan = cal.six_position(10.0)
    w, fm = true_means(plan)
    y, T = measured(w, fm), np.full(6, 10.0)
    bg = np.zeros(21, dtype=bool)
    bg[:3] = bg[12:] = True
    r = f(w, y, T, bg, fm)
    assert r["status"] == "ok" and r["theta"].shape == (21,) and r["covariance"].shape == (21, 21)
    with pytest.raises(ValueError, match=r"^mask: a \(21,\) mask \(the gyro's g-sensitivity\) needs f_means"):
        f(w, y, T, bg)
    with pytest.raises(ValueError, match=r"^mask: expected a \(21,\) bool array .* with f_means"):
        f(w, y, T, np.ones(12, dtype=bool), fm)
    with pytest.raises(ValueError, match=r"f_means"):
        f(w, y, T, bg, fm[:5])
    with pytest.raises(ValueError, match=r"f_means"):
        f(w, y, T, bg, np.where(fm == 0.0, np.nan, fm))
    H = sins._core.triad_design(w, fm)
    assert H.shape == (18, 21) and np.array_equal(H, design21(w, fm))
    assert np.array_equal(sins._core.triad_design(w), design21(w, fm)[:, :12])


def test_the_plan_files_parameters_round_trip():
    plan = cal.six_position(10.0) + cal.rate_table(W, 1)
    chosen = {"gyro": WITH_G, "accel": ("bias", "scale_factor")}
    back = cal.plan_from_toml(cal.plan_to_toml(plan, parameters=chosen))
    assert back.parameters == chosen
    assert cal.plan_from_toml(cal.plan_to_toml(plan)).parameters is None
    # a sensor the table leaves out is not estimated
    only = cal.plan_from_toml(cal.plan_to_toml(plan) + '\n[parameters]\ngyro = ["bias", "g_sensitivity"]\n')
    assert only.parameters == {"gyro": ("bias", "g_sensitivity"), "accel": ()}
