"""Tests of "bring your own trajectory" (sins.poses; C++ truth/pose_spline.hpp, truth_from_poses.hpp,
waypoints.hpp). The interpolant's orders, the ideal mode on a refit and the quadrature are tested
in tests/cpp/truth/test_truth_from_poses.cpp; here: the Python API and the CLI on files, the
refitted launch vehicle against the original in the covariance and the Monte Carlo, the replay
round trip through write_imu_log, and bad input (one message naming the row/line, exit 2,
nothing written)."""
import json
import math

import numpy as np
import pytest

import sins
from sins.__main__ import main
from sins.trajectory import TRUTH_KEYS, load_npz
from test_covariance import PAPER, bands, paper_sensors


@pytest.fixture(scope="module")
def lv():
    return sins.launch_vehicle_trajectory(dt=0.005)


def write_base_csv(path, t, R, q, extra_rows=()):
    with open(path, "w") as fh:
        fh.write("# poses in the base frame\n")
        fh.write("t,R_B_x,R_B_y,R_B_z,q_B_S_w,q_B_S_x,q_B_S_y,q_B_S_z\n")
        for row in zip(t, R, q):
            fh.write(",".join(f"{x:.17g}" for x in (row[0], *row[1], *row[2])) + "\n")
        for line in extra_rows:
            fh.write(line + "\n")
    return path


def car_poses(duration=60.0, rate=10.0):
    """A car on the rotating Earth: a 200 m circle at 45 deg N at 0.1 rad/s (20 m/s), level,
    heading along the track, sampled at `rate` Hz (geodetic + NED roll/pitch/yaw)."""
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    a = 0.1 * t
    north, east = 200.0 * np.sin(a), 200.0 * (1.0 - np.cos(a))
    lat = 45.0 + np.degrees(north / 6.3674e6)
    lon = 10.0 + np.degrees(east / (6.3882e6 * math.cos(math.radians(45.0))))
    rpy = np.column_stack([np.zeros_like(t), np.zeros_like(t), np.degrees(a)])
    return dict(t=t, lat_deg=lat, lon_deg=lon, height_m=np.full_like(t, 100.0), rpy_deg=rpy)


# ---- the truth dict and the CLI -------------------------------------------------------------------
def test_cli_truth_writes_the_trajectory_layout_and_report(tmp_path, lv, capsys):
    k = slice(0, 4001, 20)  # the first 20 s of the ascent at 10 Hz
    csv = write_base_csv(tmp_path / "poses.csv", lv["t"][k], lv["R_B"][k], lv["q_B_S"][k])
    out, rep = tmp_path / "truth.npz", tmp_path / "report"
    assert main(["truth", "--poses", str(csv), "--imu-rate", "200", "--out", str(out), "--report", str(rep)]) == 0
    tr = load_npz(out)
    for key in TRUTH_KEYS + ("dt", "params", "solution"):
        assert key in tr, key
    assert tr["t"].size == 4001 and tr["dtheta_S"].shape == (4000, 3)
    assert tr["dt"] == pytest.approx(0.005, rel=1e-15)
    assert tr["params"]["gravity_model"] == "central" and sins.truth_gravity(tr)["gravity_model"] == "central"
    # Against the library's own truth at the same 200 Hz times (not the samples it was fitted to):
    # over 0–20 s the ascent is smooth except the pitch-over start at 10 s; the C++ test measures
    # ω within 1.1e-4 rad/s and f within 6e-2 m/s² of the 5 ms truth at 10 Hz over the whole ascent.
    n = tr["t"].size
    assert np.max(np.abs(tr["omega_S"] - lv["omega_S"][:n])) < 1.1e-4
    assert np.max(np.abs(tr["f_S"] - lv["f_S"][:n])) < 6e-2
    numbers = json.loads((rep / "validation.json").read_text())
    assert numbers["sample_residual_R_m"] < 8 * 2.2e-16 * 6.4e6  # round-off of |R|
    assert numbers["sample_residual_attitude_rad"] < 1e-14
    assert numbers["peak_f_m_s2"] == pytest.approx(np.max(np.linalg.norm(lv["f_S"][:n], axis=1)), rel=1e-3)
    # The half-rate fit (5 Hz) departs from the omitted samples by far more than the round-off,
    # and by less than the vehicle moves in one sample (~6 m at 20 s).
    assert 1e-9 < numbers["half_rate_fit_departure_R_m"] < 1.0
    assert (rep / "validation.png").stat().st_size > 10_000 and (rep / "validation.md").is_file()
    assert "IMU samples at 200 Hz" in capsys.readouterr().out


def test_truth_file_is_accepted_by_montecarlo_and_budget(tmp_path, lv):
    k = slice(0, 2001, 10)  # 10 s at 20 Hz, refitted at 100 Hz
    csv = write_base_csv(tmp_path / "p.csv", lv["t"][k], lv["R_B"][k], lv["q_B_S"][k])
    truth = tmp_path / "t.npz"
    assert main(["truth", "--poses", str(csv), "--imu-rate", "100", "--out", str(truth)]) == 0
    mc = tmp_path / "mc.npz"
    assert main(["montecarlo", "--truth", str(truth), "--runs", "4", "--output-every", "1", "--out", str(mc)]) == 0
    with np.load(mc) as z:
        assert z["t"][-1] == pytest.approx(10.0)
    bud = tmp_path / "bud"
    assert main(["budget", "--truth", str(truth), "--output-every", "1", "--out", str(bud)]) == 0
    assert (bud / "budget.csv").is_file() and not (bud / "injection.csv").exists()
    # An output period that does not divide the truth's 10 s is refused before any work.
    assert main(["montecarlo", "--truth", str(truth), "--output-every", "3", "--out", str(tmp_path / "x.npz")]) == 2
    assert not (tmp_path / "x.npz").exists()


def test_geodetic_input_gives_the_spin_axis_and_j2(tmp_path):
    p = car_poses(20.0)
    tr = sins.truth_from_poses(imu_rate=100, gravity="j2", **p)
    # Base frame at the first sample, x north, y up (docs/own_trajectories.md §1): the spin axis is
    # (cos φ, sin φ, 0) in B, φ the geodetic latitude of the first sample.
    phi = math.radians(p["lat_deg"][0])
    np.testing.assert_allclose(tr["spin_axis_B"], [math.cos(phi), math.sin(phi), 0.0], atol=1e-15)
    assert sins.truth_gravity(tr)["gravity_model"] == "j2"
    # A car held level by the road on a 200 m circle at 20 m/s: the specific force is the normal
    # gravity at 45° (9.806 m/s², up through the floor: f_S,z < 0 in FRD) plus the centripetal
    # v²/r = 2 m/s² across the car (f_S,y); the Coriolis term 2Ωv = 3e-3 m/s² and J2 vs the normal
    # field (< 0.01 m/s²) are inside the 0.05 m/s² tolerance.
    f = tr["f_S"]
    assert np.all(np.abs(f[:, 2] + 9.806) < 0.05)
    assert np.all(np.abs(np.abs(f[:, 1]) - 2.0) < 0.05)
    assert np.all(np.abs(f[:, 0]) < 0.05)


def test_write_imu_log_round_trips_through_replay(tmp_path):
    """A geodetic car truth (WGS 84 gravity, Earth rotation) → write_imu_log → sins.replay from
    the truth's initial state: the replay returns the truth's track. Bound: the SINS' own
    second-order error over 60 s at 100 Hz (5 cm allowed; measured value printed); replayed with the
    wrong gravity model the same log misses by metres (the check is not blind)."""
    p = car_poses(60.0)
    tr = sins.truth_from_poses(imu_rate=100, gravity="wgs84", **p)
    log = sins.write_imu_log(tmp_path / "imu.csv", tr)
    init = sins.replay_initial_state(tr)
    res = sins.replay(str(log), gravity="wgs84", **init)
    assert res["t"].size == tr["t"].size
    # Compare in Earth terms at the end (independent of each side's base frame).
    end = sins.replay_initial_state(tr, k=tr["t"].size - 1)
    a = np.radians([res["lat_deg"][-1], res["lon_deg"][-1]])
    b = np.radians([end["lat_deg"], end["lon_deg"]])
    horiz = 6.37e6 * math.hypot(a[0] - b[0], (a[1] - b[1]) * math.cos(a[0]))
    assert horiz < 0.05
    assert abs(res["height_m"][-1] - end["height_m"]) < 0.05
    assert np.max(np.abs(res["v_ned"][-1] - np.asarray(end["v_ned"]))) < 0.01
    # Control: the same log replayed with central gravity (the truth has WGS 84) misses by metres.
    bad = sins.replay(str(log), gravity="central", **init)
    horiz_bad = 6.37e6 * math.hypot(math.radians(bad["lat_deg"][-1] - end["lat_deg"]),
                                     math.radians(bad["lon_deg"][-1] - end["lon_deg"]) * math.cos(a[0]))
    assert max(horiz_bad, abs(bad["height_m"][-1] - end["height_m"])) > 1.0
    print(f"replay of the written log: {horiz:.3g} m horizontal, "
          f"{abs(res['height_m'][-1] - end['height_m']):.3g} m vertical at 60 s")


def test_waypoints_derive_a_coordinated_turn():
    p = car_poses(60.0, rate=0.5)  # a waypoint every 2 s (0.2 rad of arc)
    p.pop("rpy_deg")
    tr = sins.truth_from_waypoints(imu_rate=50, gravity="wgs84", **p)
    assert tr["solution"]["max_waypoint_deviation_m"] < 1e-8
    # Coordinated turn: no lateral specific force (f_S,y = 0 to the attitude spline's error) and
    # the bank angle atan(a_lat/f_vertical) ≈ atan(v²/(r·g)) = atan(20²/(200·9.806)) = 11.5°.
    f = tr["f_S"]
    assert np.max(np.abs(f[:, 1]) / np.linalg.norm(f, axis=1)) < 1e-6
    roll = sins.replay_initial_state(tr, k=1500)["rpy_deg"][0]
    assert abs(abs(roll) - math.degrees(math.atan(400.0 / (200.0 * 9.806)))) < 0.2


# ---- the launch vehicle decimated to 50 Hz and refitted -------------------------------------------
@pytest.fixture(scope="module")
def refit_50hz(lv):
    """The built-in truth decimated to 50 Hz, refitted, sampled at T0 = 0.05 s (the coarse T0 of
    tests/python/test_covariance.py, so that 1 000 Monte Carlo runs per term stay fast), and the
    original truth at the same T0."""
    k = slice(0, None, 4)
    refit = sins.truth_from_poses(lv["t"][k], lv["R_B"][k], lv["q_B_S"][k], imu_rate=20.0)
    original = sins.launch_vehicle_trajectory(dt=0.05)
    np.testing.assert_array_equal(refit["t"], original["t"])
    return refit, original


def test_refit_covariance_within_one_percent_of_the_original(refit_50hz):
    # The criterion: every paper term's σ (R, V, φ per axis, at every 50 s) within 1 %.
    # Measured: 3e-8 (the refit's f_S differs from the original's by < 2.3e-3 m/s², only within
    # a second of the staging ramps).
    refit, original = refit_50hz
    gyro, accel = paper_sensors()
    for term in PAPER:
        a = sins.covariance(refit, gyro=gyro, accel=accel, terms=(term,), output_every=50.0)
        b = sins.covariance(original, gyro=gyro, accel=accel, terms=(term,), output_every=50.0)
        for key in ("R_B", "V_B", "phi_B"):
            sa, sb = getattr(a, f"sigma_{key}")[1:], getattr(b, f"sigma_{key}")[1:]
            if term.startswith("accel") and key == "phi_B":
                assert np.all(sa == 0) and np.all(sb == 0)
                continue
            np.testing.assert_allclose(sa, sb, rtol=0.01, err_msg=f"{term} sigma_{key}")


def refit_monte_carlo_check(refit, original, runs, seed):
    """`runs` realizations per paper term on the refit; per-axis sample std against the ORIGINAL
    truth's covariance σ at 100, 250, 500 s, inside the Bonferroni band of test_covariance.py
    (family-wise 99 % over the 135 checks: [0.841, 1.165] for 300 runs, [0.912, 1.090] for 1 000)."""
    gyro, accel = paper_sensors()
    ratios, labels = [], []
    for i, term in enumerate(PAPER):
        mc = sins.monte_carlo(refit, gyro=gyro, accel=accel, terms=(term,), runs=runs, seed=seed + i,
                              output_every=50.0, progress=False)
        cov = sins.covariance(original, gyro=gyro, accel=accel, terms=(term,), output_every=50.0)
        for key in (("R_B", "V_B", "phi_B") if term.startswith("gyro") else ("R_B", "V_B")):
            for t in (100.0, 250.0, 500.0):
                j = int(np.argmin(np.abs(cov.t - t)))
                for axis in range(3):
                    ratios.append(getattr(mc, f"std_{key}")[j, axis] / getattr(cov, f"sigma_{key}")[j, axis])
                    labels.append(f"{term} {key}[{axis}] t={t:g}")
    ratios = np.array(ratios)
    _per, bonf = bands(runs, ratios.size)
    # The family-wise band alone: a term's ratios share its draws (test_covariance.py's docstring).
    assert np.all((ratios >= bonf[0]) & (ratios <= bonf[1])), [
        (lab, r) for lab, r in zip(labels, ratios) if not bonf[0] <= r <= bonf[1]]


def test_refit_monte_carlo_within_the_chi2_band_of_the_original_covariance(refit_50hz):
    """300 runs per term in CI (per-check band ±11 %); 1 000 behind the slow marker."""
    refit_monte_carlo_check(*refit_50hz, runs=300, seed=3100)


@pytest.mark.slow
def test_refit_monte_carlo_1000_runs(refit_50hz):
    refit_monte_carlo_check(*refit_50hz, runs=1000, seed=3100)


# ---- bad input: one message naming the row (and the file line), exit 2, nothing written -----------
@pytest.mark.parametrize("edit, expected", [
    ("dup", r"poses.csv:8 \(row 5\): t: duplicate time"),
    ("unsorted", r"poses.csv:8 \(row 5\): t: time not increasing"),
    ("nan", r"poses.csv:6 \(row 3\): R_B: non-finite value"),
    ("nonunit", r"poses.csv:9 \(row 6\): q_B_S: not a unit quaternion"),
    ("sparse", r"poses.csv:7 \(row 4\): q_B_S: rotation from the previous row above pi/2"),
    ("few", r"poses.csv: t: too few samples for the quintic spline \(at least 6 needed\)"),
])
def test_cli_bad_poses_name_the_line(tmp_path, capsys, edit, expected):
    import re

    t = np.arange(10) * 0.1
    R = np.tile([0.0, 6.4e6, 0.0], (10, 1)) + np.outer(t, [100.0, 10.0, 0.0])
    q = np.array([[math.cos(0.05 * i), 0.0, 0.0, math.sin(0.05 * i)] for i in range(10)])
    if edit == "dup":
        t[5] = t[4]
    elif edit == "unsorted":
        t[5] = t[4] - 0.05
    elif edit == "nan":
        R[3, 1] = np.nan
    elif edit == "nonunit":
        q[6] *= 1.01
    elif edit == "sparse":
        q[4] = [math.cos(0.15 + 0.9), 0.0, 0.0, math.sin(0.15 + 0.9)]  # 2·0.9 rad = 103° from row 3
    elif edit == "few":
        t, R, q = t[:5], R[:5], q[:5]
    csv = write_base_csv(tmp_path / "poses.csv", t, R, q)
    out, rep = tmp_path / "truth.npz", tmp_path / "rep"
    assert main(["truth", "--poses", str(csv), "--imu-rate", "200", "--out", str(out), "--report", str(rep)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sins truth: error: "), err
    assert re.search(expected, err[0]), err[0]
    assert not out.exists() and not rep.exists()


def test_api_bad_arguments_name_the_argument(lv):
    k = slice(0, 200, 20)
    t, R, q = lv["t"][k], lv["R_B"][k], lv["q_B_S"][k]
    with pytest.raises(ValueError, match="imu_rate"):
        sins.truth_from_poses(t, R, q, imu_rate=0.0)
    with pytest.raises(TypeError, match="imu_rate"):
        sins.truth_from_poses(t, R, q, imu_rate="200")
    with pytest.raises(ValueError, match="gravity: 'j2' needs the Earth's spin axis"):
        sins.truth_from_poses(t, R, q, imu_rate=200, gravity="j2")
    with pytest.raises(ValueError, match="gravity"):
        sins.truth_from_poses(t, R, q, imu_rate=200, gravity="flat")
    with pytest.raises(TypeError, match="q_B_S"):
        sins.truth_from_poses(t, R, imu_rate=200)
    with pytest.raises(TypeError, match="rpy_deg"):
        sins.truth_from_poses(t, R, rpy_deg=np.zeros((t.size, 3)), imu_rate=200)
    with pytest.raises(ValueError, match="R_B: expected"):
        sins.truth_from_poses(t, R[:-1], q, imu_rate=200)
    with pytest.raises(ValueError, match="R_B: row 0: within 1000 km"):
        sins.truth_from_poses(t, R - R[0], q, imu_rate=200)
    # Signs flipped on every other row: the same rotations, the same truth (double cover).
    q2 = q.copy()
    q2[1::2] *= -1
    a = sins.truth_from_poses(t, R, q, imu_rate=200)
    b = sins.truth_from_poses(t, R, q2, imu_rate=200)
    np.testing.assert_allclose(b["omega_S"], a["omega_S"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(b["dtheta_S"], a["dtheta_S"], rtol=0, atol=1e-17)
