"""sins.calibration_flight and the plan files of sins.calibration (docs/calibration.md §6–§7):
the paper scenario flown before and after a calibration, against independent routes — the
covariance's linearity in the bias variance, the 6-position closed form of the residual bias, the
Monte Carlo's χ² band, the injection analysis run by hand on calibrated()'s sensor set — and the
shortest plan, checked by evaluating it and the plan one step shorter from scratch."""
from __future__ import annotations

import math

import numpy as np
import pytest

import sins
from sins import budget, calibration as cal, calibration_flight as cf, injection, stats, trajectory
from sins.commands.common import sensor_set
from sins.sensors import params_from_state

DT = 0.005


@pytest.fixture(scope="module")
def truth():
    return sins.launch_vehicle_trajectory(dt=DT)


@pytest.fixture(scope="module")
def cases(truth):
    # 6-position 60 s and 18-position 20 s per position; 40 Monte Carlo runs, the same seed in every case.
    return cf.through_the_flight([cal.six_position(60.0), cal.eighteen_position(20.0)], truth=truth, runs=40, seed=3)


def test_bias_rows_after_calibration_are_the_uncalibrated_rows_scaled_by_the_bias_sigma_ratio(cases):
    g0, a0 = sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT)
    before = cases[0]
    for after in cases[1:]:
        # The residual bias σ against the closed form (docs/calibration.md §3, continuous limit): for the
        # 6-position plan of dwell T, σ_b² = N²/(6T) + K²·6T/3; the 18-position tumble of the same total
        # time P·T carries the same information, so in both σ_b² = N²/(PT) + K²·PT/3.
        PT = after.plan.duration
        N, K = a0.white_noise_density[0], a0.rate_random_walk[0]
        assert after.accel.bias_sigma[0] == pytest.approx(math.sqrt(N * N / PT + K * K * PT / 3), rel=2e-3)
        for term, s0, s1 in (("accel.bias", a0.bias_sigma, after.accel.bias_sigma),
                             ("gyro.bias", g0.bias_sigma, after.gyro.bias_sigma)):
            assert np.ptp(s1) <= 1e-9 * s1[0]            # the same σ on the three axes (symmetric plans)
            ratio = s1[0] / s0[0]
            qs = ("R", "V") if term == "accel.bias" else ("R", "V", "theta")
            for q in qs:
                # Covariance: linear in the variance, so σ scales by the bias-σ ratio exactly.
                assert after.rows[term][f"{q}_cov_axis"] == pytest.approx(ratio * before.rows[term][f"{q}_cov_axis"],
                                                                          rel=1e-9)
                # Monte Carlo with the same seed: the same unit draws scaled by the ratio; the flight is
                # linear in them up to its second-order terms (measured ≤ 1.5e-5, the gyro bias's R).
                assert after.rows[term][f"{q}_mc_axis"] == pytest.approx(ratio * before.rows[term][f"{q}_mc_axis"],
                                                                         rel=1e-4)
            assert after.rows[term]["hp3_m"] < before.rows[term]["hp3_m"] * ratio * 1.05


def test_monte_carlo_sigma_inside_its_chi_square_band_of_the_covariance(cases):
    # Every cell (3 cases × (accel R, V + gyro R, V, θ) = 15): the covariance σ inside the Monte Carlo's
    # interval at the family-wise level 1 − 0.01/15 (Bonferroni), its dof the sample's Satterthwaite.
    cells = [(c, term, q) for c in cases for term, qs in (("accel.bias", "RV"), ("gyro.bias", ("R", "V", "theta")))
             for q in qs]
    level = 1.0 - 0.01 / len(cells)
    for c, term, q in cells:
        r = c.rows[term]
        lo, hi = stats.rms_interval(r[f"{q}_mc_axis"], r[f"{q}_mc_dof"], level)
        assert lo <= r[f"{q}_cov_axis"] <= hi, (c.name, term, q, r[f"{q}_mc_axis"], r[f"{q}_cov_axis"])


def test_injection_after_calibration_matches_the_injection_analysis_run_on_the_calibrated_sensor_set(cases, truth):
    after = cases[1]
    g2, a2 = cal.calibrated(sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT), cal.six_position(60.0),
                            gyro_parameters=("bias",))
    b = budget.error_budget(truth, g2, a2, terms=budget.MODELLED_TERMS, output_every=25.0, store_covariance=True,
                            **trajectory.truth_gravity(truth))
    acc = injection.budget_injection(b, truth)
    assert after.rows["accel.bias"]["hp3_m"] == pytest.approx(3 * acc["accel.bias"].rms["h_perigee"], rel=1e-9)
    assert after.rows["gyro.bias"]["i3_deg"] == pytest.approx(3 * math.degrees(acc["gyro.bias"].rms["i"]), rel=1e-9)
    # The RSS over the 12 modelled terms (the zero ones contribute nothing) equals the flight's RSS.
    assert after.hp3 == pytest.approx(3 * acc["RSS"].rms["h_perigee"], rel=1e-9)
    assert after.i3 == pytest.approx(3 * acc["RSS"].rms["i"], rel=1e-9)
    # Before calibration the accelerometer bias alone misses 15 km (3σ) by ×14; after it, the RSS meets it.
    assert cases[0].rows["accel.bias"]["hp3_m"] > 14 * 15e3 and after.hp3 < 15e3


def _hp3_i3(truth, dwell):
    g2, a2 = cal.calibrated(sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT), cal.six_position(dwell),
                            gyro_parameters=("bias",))
    b = budget.error_budget(truth, g2, a2, terms=budget.MODELLED_TERMS, output_every=50.0, store_covariance=True,
                            **trajectory.truth_gravity(truth))
    r = injection.budget_injection(b, truth)["RSS"]
    return 3 * r.rms["h_perigee"], 3 * r.rms["i"]


def test_shortest_plan_meets_the_requirement_and_one_step_shorter_does_not(truth):
    req_h, req_i = 15e3, math.radians(0.05)
    res = cf.shortest_plan(req_h, req_i, truth=truth, layouts=("six",), step=0.01)
    assert res.layout == "six" and res.plan is not None and len(res.plan) == 6
    # Re-evaluated from scratch: the plan found meets it, one step (10 ms) shorter does not.
    h, i = _hp3_i3(truth, res.dwell)
    assert h <= req_h and i <= req_i
    assert res.margin == pytest.approx(min(req_h / h, req_i / i), rel=1e-12)
    h_short, _ = _hp3_i3(truth, res.dwell - 0.01)
    assert h_short > req_h
    # The closed route (allocate_requirements, σ ∝ T^(−1/2)) lands within the grid step of it.
    closed = res.candidates["six"]["closed_dwell"]
    assert res.dwell - 0.01 < closed <= res.dwell


def test_no_plan_when_the_plan_independent_terms_alone_break_the_requirement(truth):
    # The flight's own noise terms alone give 3σ h_perigee ≈ 0.67 km: no calibration reaches 0.5 km.
    res = cf.shortest_plan(500.0, math.radians(0.05), truth=truth, layouts=("six", "eighteen"))
    assert res.plan is None and res.floor[0] > 500.0
    assert "no plan meets the requirement" in res.reason and "km" in res.reason


_ALL3 = ("bias", "scale_factor", "misalignment")


def _flight_3sigma(truth, plan, gyro, accel, gyro_parameters):
    """3σ (h_perigee, i) at cutoff of the flight after ``plan``, from calibrated → error budget → injection."""
    g2, a2 = cal.calibrated(gyro, accel, plan, gyro_parameters=gyro_parameters)
    b = budget.error_budget(truth, g2, a2, terms=budget.MODELLED_TERMS, output_every=50.0, store_covariance=True,
                            **trajectory.truth_gravity(truth))
    r = injection.budget_injection(b, truth)["RSS"]
    return 3 * r.rms["h_perigee"], 3 * r.rms["i"]


def _tactical_sf_gyro():
    # The Table 1 gyro with a 300 ppm scale factor and 60″ misalignment, which no static plan calibrates.
    g = sins.gyro_oius1000mm(DT)
    g.scale_factor_sigma = [300e-6] * 3
    g.misalignment_sigma = math.radians(60.0 / 3600.0)
    return g


def test_shortest_plan_with_a_rate_table_searches_its_turns(truth):
    """The turns of a 60°/s table after the six positions, searched with the dwell (1 s grid): checked
    from scratch — the plan found meets, one dwell step shorter does not, no static plan can (the gyro
    scale-factor term alone, as the IMU comes, misses the requirement: an RSS of independent terms is
    no smaller than one of them, and a static plan leaves that term as it is), and for every other
    number of turns up to 8 the longest grid dwell whose total is below the one found (at most equal,
    for fewer turns: a tie goes to fewer turns) fails."""
    gyro, accel = _tactical_sf_gyro(), sins.accel_ce1940(DT)
    W, step, req_h, req_i = math.radians(60.0), 1.0, 2e3, math.radians(0.05)
    res = cf.shortest_plan(req_h, req_i, gyro, accel, truth, layouts=("six",), step=step, table_rate=W, max_turns=8)
    b = budget.error_budget(truth, gyro, accel, terms=("gyro.scale_factor",), output_every=50.0,
                            store_covariance=True, **trajectory.truth_gravity(truth))
    assert 3 * injection.budget_injection(b, truth)["gyro.scale_factor"].rms["h_perigee"] > req_h
    assert res.plan is not None and res.turns >= 1 and res.table == (W, "xyz")
    assert (res.turns, res.dwell, res.total) == (1, 25.0, 186.0)  # quoted in docs/calibration.md §6
    one_turn = 6 * 2 * math.pi / W  # ±W about each of the three axes: 6 segments of 2π/W per turn (36 s)
    assert res.total == pytest.approx(6 * res.dwell + one_turn * res.turns, rel=1e-12)
    assert cal.rate_table_of(res.plan)[1] == (W, res.turns, "xyz")

    def plan(dwell, turns):
        return cal.six_position(dwell) + cal.rate_table(W, turns)

    h, i = _flight_3sigma(truth, plan(res.dwell, res.turns), gyro, accel, _ALL3)
    assert h <= req_h and i <= req_i
    assert res.margin == pytest.approx(min(req_h / h, req_i / i), rel=1e-12)
    if res.dwell > step:
        assert _flight_3sigma(truth, plan(res.dwell - step, res.turns), gyro, accel, _ALL3)[0] > req_h
    checked = 0
    for turns in range(1, 9):
        n_exact = (res.total - one_turn * turns) / (6 * step)
        n = math.floor(n_exact + 1e-9) if turns < res.turns else math.ceil(n_exact - 1e-9) - 1
        if turns == res.turns or n < 1:
            continue
        h_n, i_n = _flight_3sigma(truth, plan(n * step, turns), gyro, accel, _ALL3)
        assert h_n > req_h or i_n > req_i, (turns, n * step, h_n)
        checked += 1
    assert checked >= 2  # the comparison is not empty: shorter totals with other turns exist and fail


def test_a_table_the_requirement_does_not_need_is_not_flown(truth):
    # The Table 1 IMU (no gyro scale factor or misalignment): one turn of a 10°/s table takes 216 s,
    # more than the 2.76 s static plan the requirement needs, so the search keeps the static plan.
    req_h, req_i = 15e3, math.radians(0.05)
    res = cf.shortest_plan(req_h, req_i, truth=truth, layouts=("six",), table_rate=math.radians(10.0))
    assert res.turns == 0 and len(res.plan) == 6 and sorted(res.candidates["six"]["by_turns"]) == [0]
    h, i = _hp3_i3(truth, res.dwell)
    assert h <= req_h and _hp3_i3(truth, res.dwell - DT)[0] > req_h


def test_calibrate_searches_the_turns_of_a_rate_table(truth, tmp_path, capsys):
    """The command with --rate: the plan written is six positions and a 30°/s table, read back; from
    scratch it meets 5 km and one 5 ms step shorter does not."""
    from sins.__main__ import main

    gyro, accel = _tactical_sf_gyro(), sins.accel_ce1940(DT)
    (tmp_path / "imu.toml").write_text(cf.sensor_set_toml(gyro, accel, DT))
    rc = main(["calibrate", "--require-perigee", "5", "--require-inclination", "0.05", "--rate", "30", "--plan", "six",
               "--imu", str(tmp_path / "imu.toml"), "--out", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err[-2000:]
    back = cal.load_plan(tmp_path / "out" / "plan.toml").plan
    static, table = cal.rate_table_of(back)
    assert table is not None and table[0] == pytest.approx(math.radians(30.0), rel=1e-15) and table[2] == "xyz"
    dwell = static.segments[0].duration
    assert (table[1], dwell) == (1, 1.045)  # quoted in docs/calibration.md §6: 78.27 s in all
    h, i = _flight_3sigma(truth, back, gyro, accel, _ALL3)
    assert h <= 5e3 and i <= math.radians(0.05)
    shorter = cal.six_position(dwell - DT) + cal.rate_table(table[0], table[1])
    assert _flight_3sigma(truth, shorter, gyro, accel, _ALL3)[0] > 5e3
    assert "(chosen)" in (tmp_path / "out" / "shortest_plan.md").read_text()


@pytest.mark.parametrize("kw,name", [({"h_perigee_3sigma": 0.0, "inclination_3sigma": 1e-3}, "h_perigee_3sigma"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3, "layouts": ("nine",)},
                                      "layouts"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3, "step": 0.0071}, "step"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3, "table_rate": 0.0},
                                      "table_rate"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3,
                                       "table_rate": math.radians(7.0)}, "table_rate"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3, "table_rate": 0.5,
                                       "max_turns": 0}, "max_turns"),
                                     ({"h_perigee_3sigma": 1e4, "inclination_3sigma": 1e-3, "table_rate": 0.5,
                                       "table_axes": "q"}, "axes")])
def test_shortest_plan_refuses_bad_arguments_naming_them(kw, name):
    with pytest.raises(ValueError, match=name):
        cf.shortest_plan(truth={"t": np.zeros(1)}, **kw)


def test_through_the_flight_refuses_bad_arguments_naming_them():
    with pytest.raises(ValueError, match="runs"):
        cf.through_the_flight([cal.six_position(1.0)], runs=1)
    with pytest.raises(TypeError, match=r"plans\[0\]"):
        cf.through_the_flight(["six"], runs=0)


# ---- plan files and the sensor-set file -----------------------------------------------------------------

def test_six_position_written_as_a_plan_file_reads_back_to_the_same_plan():
    plan = cal.six_position(60.0)
    site, fe = cal.Site(math.radians(52.3), 41.5), cal.FixtureErrors(tilt_sigma=4.8e-5, rate_sigma=1e-5)
    back = cal.plan_from_toml(cal.plan_to_toml(plan, site, fe), "six.toml")
    assert back.plan.name == plan.name and len(back.plan) == 6
    for a, b in zip(plan.segments, back.plan.segments):
        assert np.array_equal(a.C_N_S, b.C_N_S) and a.duration == b.duration and a.name == b.name
    assert back.site == site and back.fixture_errors == fe
    # The same residual through either plan.
    g = sins.accel_ce1940(DT)
    assert np.array_equal(cal.residual_covariance(plan, site, g, "accel", DT).sigma,
                          cal.residual_covariance(back.plan, back.site, g, "accel", DT).sigma)


def test_rate_table_plan_file_round_trips_bit_for_bit():
    # Static positions then a rate table (two of the three axes), with the table rate error as a fixture error.
    plan = cal.Plan(cal.six_position(30.0).segments + cal.rate_table(math.radians(10.0), 2, axes="xz").segments,
                    "six and a table")
    site, fe = cal.Site(math.radians(52.3), 41.5), cal.FixtureErrors(rate_sigma=1e-5)
    text = cal.plan_to_toml(plan, site, fe)
    assert "[rate_table]" in text and 'axes = ["x", "z"]' in text and "turns = 2" in text
    back = cal.plan_from_toml(text, "t.toml")
    assert back.plan.name == plan.name and len(back.plan) == 6 + 4 and back.site == site and back.fixture_errors == fe
    for a, b in zip(plan.segments, back.plan.segments):
        assert (np.array_equal(a.C_N_S, b.C_N_S) and a.duration == b.duration and a.rate == b.rate
                and np.array_equal(a.axis_N, b.axis_N) and a.name == b.name)
    assert cal.plan_to_toml(back.plan, back.site, back.fixture_errors) == text
    # A rate table alone, in datasheet units: 6 segments of 2π/Ω = 36 s.
    alone = cal.plan_from_toml(RT).plan
    assert [s.duration for s in alone.segments] == [2 * math.pi / math.radians(10.0)] * 6
    # Turning segments that are not a rate table after the positions are refused naming the plan.
    with pytest.raises(ValueError, match=r"^plan: its turning segments are not a rate table"):
        cal.plan_to_toml(cal.rate_table(math.radians(10.0), 1) + cal.six_position(1.0))


def test_calibrate_runs_a_rate_table_plan_file(tmp_path, capsys):
    """The calibrate command on a plan file with positions and a rate table: the gyro scale factor and
    misalignment are estimated from the table. Its residual scale factor against the ±Ω closed form
    (docs/calibration.md §3): white noise σ_S = N/(Ω·√(2T)) per axis (the two means of T = 2π·turns/Ω
    each, difference over 2Ω), and the table rate error aliasing one for one, σ = rate_sigma."""
    import csv
    from sins.__main__ import main

    W, turns, rate_sigma = math.radians(10.0), 1, 1e-5
    plan_text = ('dwell = "60 s"\n[fixture]\nrate_sigma = "10 ppm"\n[rate_table]\nrate = "10 deg/s"\nturns = 1\n'
                 + "".join(f"[[positions]]\neuler_deg = {e}\n" for e in ("[0, 90, 0]", "[0, -90, 0]", "[-90, 0, 0]",
                                                                          "[90, 0, 0]", "[180, 0, 0]", "[0, 0, 0]")))
    (tmp_path / "rt.toml").write_text(plan_text)
    rc = main(["calibrate", "--plan", str(tmp_path / "rt.toml"), "--runs", "2", "--threads", "2",
               "--out", str(tmp_path / "out")])
    assert rc == 0, capsys.readouterr().err[-2000:]
    with open(tmp_path / "out" / "residuals.csv", newline="", encoding="utf-8") as f:
        rows = {(r["sensor"], r["parameter"]): r for r in csv.DictReader(f)}
    N = sins.gyro_oius1000mm(DT).white_noise_density[0]
    T = 2 * math.pi * turns / W
    for a in "xyz":
        r = rows[("gyro", f"scale_factor[{a}]")]
        assert r["unit"] == "ppm"
        assert float(r["white"]) == pytest.approx(N / (W * math.sqrt(2 * T)) / 1e-6, rel=1e-3)
        assert float(r["fixture"]) == pytest.approx(rate_sigma / 1e-6, rel=1e-3)
    assert ("gyro", "misalignment[x,y]") in rows and ("accel", "scale_factor[x]") in rows
    g2 = params_from_state(sensor_set(str(tmp_path / "out" / "residual_sensors.toml"), "--imu")["gyro"])
    assert g2.scale_factor_sigma[0] == pytest.approx(float(rows[("gyro", "scale_factor[x]")]["sigma"]) * 1e-6, rel=1e-9)
    # The plan written back is the plan read.
    back = cal.load_plan(tmp_path / "out" / "plan.toml").plan
    assert len(back) == 12 and back.duration == cal.load_plan(tmp_path / "rt.toml").plan.duration


@pytest.mark.parametrize("text,where", [
    ('[rate_table]\nrate = "10 deg/s"\nturns = 1\naxes = ["z"]\n', "cannot separate the gyro parameters"),
    ('[rate_table]\nrate = "7 deg/s"\nturns = 1\n', "rate_table (2π·turns/rate): 51.4286 s is not a whole number"),
])
def test_calibrate_refuses_a_rate_table_it_cannot_use(text, where, tmp_path, capsys):
    from sins.__main__ import main

    (tmp_path / "p.toml").write_text(text)
    capsys.readouterr()
    rc = main(["calibrate", "--plan", str(tmp_path / "p.toml"), "--runs", "2", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and where in err and err.strip().count("\n") == 0, err
    assert not (tmp_path / "out").exists()


def test_plan_file_euler_angles_give_the_six_position_matrices():
    # x up = pitch +90°; z up = roll 180°; z down = level (NED): C_N_S = R_z(yaw)·R_y(pitch)·R_x(roll).
    text = """
    dwell = "1 min"
    [[positions]]
    euler_deg = [0, 90, 0]
    [[positions]]
    euler_deg = [180, 0, 0]
    [[positions]]
    euler_deg = [0, 0, 0]
    dwell = 30
    """
    p = cal.plan_from_toml(text).plan
    six = cal.six_position(60.0).segments
    for got, want in zip(p.segments, (six[0], six[4], six[5])):
        assert np.allclose(got.C_N_S, want.C_N_S, atol=1e-15, rtol=0)
    assert [s.duration for s in p.segments] == [60.0, 60.0, 30.0]


BAD_PLANS = [
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 1\nbogus = 3\n', "positions[0].bogus"),
    ('colour = "red"\n[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 1\n', "colour"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 1\n[[positions]]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\n'
     'dwell = 1\n', "positions[1].matrix: not a rotation"),
    ('[[positions]]\nmatrix = [[1, 0, 0], [0, 0, 1], [0, 1, 0]]\ndwell = 1\n', "positions[0].matrix: not a rotation"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 0\n', "positions[0].dwell"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = "-2 s"\n', "positions[0].dwell"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\n', "positions[0].dwell"),
    ('dwell = 0\n[[positions]]\neuler_deg = [0, 0, 0]\n', "dwell"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\ndwell = 1\n', "positions[0]"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 1\n[site]\nlatitude = "45 kg"\n', "site.latitude"),
    ('[[positions]]\neuler_deg = [0, 0, 0]\ndwell = 1\n[fixture]\ntilt = 1\n', "fixture.tilt"),
    ('[[positions]\neuler_deg = [0, 0, 0]\n', "line 1, column"),
]


RT = '[rate_table]\nrate = "10 deg/s"\nturns = 1\n'
BAD_PLANS += [
    ('[rate_table]\nrate = "10 deg/s"\n', "rate_table.turns: missing"),
    ('[rate_table]\nturns = 1\n', "rate_table.rate: missing"),
    ('[rate_table]\nrate = "10 m"\nturns = 1\n', "rate_table.rate: expected an angular rate"),
    ('[rate_table]\nrate = "-10 deg/s"\nturns = 1\n', "rate_table.rate: must be > 0"),
    ('[rate_table]\nrate = "10 deg/s"\nturns = 1.5\n', "rate_table.turns: expected an integer"),
    ('[rate_table]\nrate = "10 deg/s"\nturns = 0\n', "rate_table.turns: expected an integer"),
    (RT + 'axes = ["z", "x"]\n', "rate_table.axes: expected one or more"),
    (RT + 'axes = ["w"]\n', "rate_table.axes: expected one or more"),
    (RT + 'speed = 1\n', "rate_table.speed: unknown key"),
    ('name = "empty"\n', "positions: expected one or more [[positions]] tables (or a [rate_table])"),
]


@pytest.mark.parametrize("text,key", BAD_PLANS, ids=[k for _, k in BAD_PLANS])
def test_bad_plan_files_are_refused_naming_the_key(text, key):
    with pytest.raises(ValueError) as exc:
        cal.plan_from_toml(text, "plan.toml")
    msg = str(exc.value)
    assert msg.startswith("plan.toml: ") and key in msg and "\n" not in msg


def test_residual_sensor_set_file_reads_back_through_the_sensor_set_reader(tmp_path):
    g2, a2 = cal.calibrated(sins.gyro_oius1000mm(DT), sins.accel_ce1940(DT), cal.eighteen_position(10.0),
                            gyro_parameters=("bias",))
    path = tmp_path / "set.toml"
    path.write_text(cf.sensor_set_toml(g2, a2, DT, "a comment\nover two lines"))
    back = sensor_set(str(path), "--imu")
    for want, got in ((g2, params_from_state(back["gyro"])), (a2, params_from_state(back["accel"]))):
        for f in ("bias_sigma", "white_noise_density", "rate_random_walk", "scale_factor_sigma", "misalignment_sigma",
                  "scale_factor", "misalignment", "bias_instability_time"):
            assert np.array_equal(np.asarray(getattr(want, f)), np.asarray(getattr(got, f))), f
    assert a2.scale_factor_sigma[0] > 0 and g2.scale_factor_sigma[0] == 0   # accel k estimated, gyro k not


def test_residual_rows_are_in_datasheet_units():
    rows = cf.residual_rows(None, None, cal.six_position(60.0))
    by = {(r["sensor"], r["parameter"]): r for r in rows}
    # 6-position, 60 s: the accelerometer bias 6118 µg (0.06 m/s²) → 16.0 µg; the gyro bias 0.516 °/h → 0.00857 °/h.
    assert by[("accel", "bias[x]")]["before"] == pytest.approx(0.06 / 9.80665e-6, rel=1e-12)
    assert by[("accel", "bias[x]")]["sigma"] == pytest.approx(16.0, abs=0.05)
    assert by[("gyro", "bias[z]")]["sigma"] == pytest.approx(0.00857, abs=5e-6)
    r = by[("accel", "bias[y]")]
    assert r["sigma"] == pytest.approx(math.hypot(r["white"], r["random_walk"]), rel=1e-9)
    assert ("gyro", "scale_factor[x]") not in by and by[("accel", "misalignment[z,y]")]["unit"] == "arcsec"
