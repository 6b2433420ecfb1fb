"""Tests of the launch-vehicle trajectory API (sins.trajectory + the _core bindings): the orbit
conditions at cutoff, the array layout, kinematic consistency, the ideal mode through the Python
SINS binding, keyword overrides, errors naming the field, the .npz file and the CLI."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import sins
from sins import trajectory as trj

G0 = 9.80665
R_E = 6378137.0
MU = 3.986004418e14


@pytest.fixture(scope="module")
def default():
    return sins.launch_vehicle_trajectory()


@pytest.fixture(scope="module")
def coarse():
    return sins.launch_vehicle_trajectory(dt=0.05, solve_dt=0.1)


def test_default_reaches_the_circular_orbit(default):
    s = default["solution"]
    # Issue 4, item 3, on the run at T0 = 0.005 s.
    assert abs(s["altitude_error"]) < 1000.0
    assert abs(s["flight_path_angle"]) < math.radians(0.05)
    assert abs(s["speed_error"]) < 1.0
    assert abs(s["orbit_altitude"] - 360e3) < 1000.0
    assert s["orbit_eccentricity"] < 1e-3  # implied by the three conditions (see the C++ test)
    assert s["payload_mass"] > 0
    assert s["integration_dt"] == 0.005
    # The cutoff state in the arrays is the one the solution describes.
    R, V = default["R_B"][-1], default["V_B"][-1]
    assert abs(np.linalg.norm(R) - R_E - s["orbit_altitude"]) < 1e-6
    assert abs(np.linalg.norm(V) - math.sqrt(MU / np.linalg.norm(R))) < 1.0


def test_layout_and_units(default):
    n = 100001
    assert default["t"].shape == (n,)
    assert default["dt"] == 0.005
    for k in ("R_B", "V_B", "omega_S", "f_S", "euler"):
        assert default[k].shape == (n, 3), k
        assert default[k].dtype == np.float64
    assert default["q_B_S"].shape == (n, 4)
    assert default["dtheta_S"].shape == (n - 1, 3)
    assert default["dv_S"].shape == (n - 1, 3)
    np.testing.assert_array_equal(default["t"], np.arange(n) * 0.005)
    np.testing.assert_allclose(np.linalg.norm(default["q_B_S"], axis=1), 1.0, atol=1e-15)
    for k in trj.TRUTH_KEYS:
        assert np.all(np.isfinite(default[k])), k
    # (w, x, y, z) order: at lift-off the nose is up, q = Rz(90°) = (cos 45°, 0, 0, sin 45°).
    np.testing.assert_allclose(default["q_B_S"][0], [math.sqrt(0.5), 0, 0, math.sqrt(0.5)], atol=1e-15)
    np.testing.assert_allclose(default["euler"][0], [math.pi / 2, 0, 0], atol=1e-15)
    # Gyros read the Earth rate at lift-off; pad velocity Ω × R.
    assert abs(np.linalg.norm(default["omega_S"][0]) - 7.292115e-5) < 1e-18
    lat = default["params"]["site_latitude"]
    assert abs(np.linalg.norm(default["V_B"][0]) - 7.292115e-5 * R_E * math.cos(lat)) < 1e-9


def test_position_derivative_is_the_velocity(default):
    # 4th-order central difference of R against V: truncation h⁴/30·|R⁽⁵⁾| < 1e-8 m/s here, round-off
    # 1.5/h·(a few ulps of |R| ≈ 1e-9 m) ≈ 1e-6 m/s; stencils at the events are left out.
    t, R, V, h = default["t"], default["R_B"], default["V_B"], default["dt"]
    D = ((R[:-4] - R[4:]) + 8 * (R[3:-1] - R[1:-3])) / (12 * h)
    err = np.linalg.norm(D - V[2:-2], axis=1)
    tc = t[2:-2]
    events = [10.0, 140.0, 141.0, 143.0, 144.5]
    keep = np.ones_like(tc, dtype=bool)
    for e in events:
        keep &= np.abs(tc - e) > 2.5 * h
    assert err[keep].max() < 2e-6


def test_ideal_mode_through_the_python_sins(default):
    """The SINS binding fed with the exact increments gives back R, V, q at 500 s (the C++
    test_ideal_mode.cpp derives these aims and checks the integration order)."""
    s0 = 0
    out = sins.integrate_increments(default["dtheta_S"], default["dv_S"], dt=default["dt"],
                                    q0_B_S=default["q_B_S"][s0], V0_B=default["V_B"][s0], R0_B=default["R_B"][s0],
                                    coning_samples=2)
    assert out["t"][-1] == pytest.approx(500.0)
    dR = np.linalg.norm(out["R_B"][-1] - default["R_B"][-1])
    dV = np.linalg.norm(out["V_B"][-1] - default["V_B"][-1])
    dth = np.linalg.norm(sins.attitude_error_B(default["q_B_S"][-1], out["q_B_S"][-1]))
    assert dR < 0.01
    assert dV < 1e-4
    assert dth < 1e-8


def test_physics_figures_are_plausible(default):
    s = default["solution"]
    assert 50e3 < s["liftoff_mass"] < 100e3
    assert 1.3 < s["liftoff_thrust_to_weight"] < 1.6
    assert 3 < s["max_axial_load_g"] < 6
    assert 20e3 < s["max_dynamic_pressure"] < 60e3
    assert s["separation_time"] == 141.0
    assert s["min_mass"] > 0
    # Axial load from the arrays agrees with the reported maximum.
    assert abs(default["f_S"][:, 0].max() - s["max_axial_load"]) < 1e-9 * s["max_axial_load"]


def test_overrides_change_the_physics(coarse):
    vac = sins.launch_vehicle_trajectory(dt=0.05, solve_dt=0.1, atmosphere_model="none")
    assert vac["solution"]["max_dynamic_pressure"] == 0.0
    # Without drag the same vehicle carries more payload.
    assert vac["solution"]["payload_mass"] > coarse["solution"]["payload_mass"]
    # Latitude sets the orbit plane: an eastward launch (A = 90°, pad velocity down-range, so the
    # whole ascent stays in the base x–y plane) has cos i = cos φ·sin A = cos φ; the yaw-hold
    # error tilts the plane by < 0.1°.
    lat, az = math.radians(62.0), math.radians(90.0)
    hi = sins.launch_vehicle_trajectory(dt=0.05, solve_dt=0.1, site_latitude=lat, site_azimuth=az)
    assert abs(hi["solution"]["orbit_inclination_deg"] - 62.0) < 0.1
    assert hi["params"]["site_latitude"] == lat
    # The reported inclination is that of the final state (numpy cross product, spin axis
    # u_B = (cos φ cos A, sin φ, −cos φ sin A) from launch_site.hpp).
    u = np.array([math.cos(lat) * math.cos(az), math.sin(lat), -math.cos(lat) * math.sin(az)])
    h = np.cross(hi["R_B"][-1], hi["V_B"][-1])
    i_np = math.degrees(math.acos(h @ u / np.linalg.norm(h)))
    assert abs(hi["solution"]["orbit_inclination_deg"] - i_np) < 1e-9


@pytest.mark.parametrize("kw, exc, field", [
    (dict(bogus=1.0), TypeError, "bogus"),
    (dict(stage1_thrust="big"), TypeError, "stage1_thrust"),
    (dict(stage1_dry_mass=-1.0), ValueError, "stage1_dry_mass"),
    (dict(stage2_thrust=0.0), ValueError, "stage2_thrust"),
    (dict(site_latitude=2.0), ValueError, "site_latitude"),
    (dict(atmosphere_model="martian"), ValueError, "atmosphere_model"),
    (dict(stage1_radius_of_gyration=[1.0, 2.0]), ValueError, "stage1_radius_of_gyration"),
    (dict(dt=0.0), ValueError, "dt"),
    (dict(dt=-0.005), ValueError, "dt"),
    (dict(dt=0.003), ValueError, "dt"),
    (dict(dt=True), TypeError, "dt"),
])
def test_bad_input_names_the_field(kw, exc, field):
    with pytest.raises(exc, match=f"^{field}"):
        sins.launch_vehicle_trajectory(**kw)


def test_unreachable_orbit_is_a_clear_error():
    with pytest.raises(ValueError, match="^target_altitude: target orbit unreachable"):
        sins.launch_vehicle_trajectory(dt=0.05, solve_dt=0.1, target_altitude=5000e3)
    # An elliptic target out of reach is named by its apogee (a GTO: the default vehicle is 625 m/s
    # short of its perigee speed, docs/launch_vehicle.md): converged on a lighter-than-empty vehicle.
    with pytest.raises(ValueError, match="^target_apogee_altitude: target orbit unreachable: it needs a negative "
                                         "payload of -"):
        sins.launch_vehicle_trajectory(dt=0.05, target_altitude=185e3, target_apogee_altitude=35786e3)


def test_params_object():
    p = sins.launch_vehicle_params(stage2_thrust=120e3)
    assert p.stage2_thrust == 120e3
    d = p.to_dict()
    assert set(d) == set(sins.LaunchVehicleParams.fields())
    np.testing.assert_array_equal(d["control_natural_frequency"], [3.0, 2.0, 2.0])
    p.stage1_radius_of_gyration = (1.0, 8.0, 8.0)
    np.testing.assert_array_equal(p.stage1_radius_of_gyration, [1.0, 8.0, 8.0])
    sol = sins.solve_launch(sins.launch_vehicle_params(solve_dt=0.1))
    assert abs(sol["altitude_error"]) < 1000 and sol["iterations"] >= 1


def test_npz_round_trip_and_plot(coarse, tmp_path):
    path = trj.save_npz(coarse, tmp_path / "traj.npz")
    back = trj.load_npz(path)
    for k in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S", "euler"):
        np.testing.assert_array_equal(back[k], coarse[k])
    assert back["dt"] == 0.05
    assert back["solution"]["payload_mass"] == coarse["solution"]["payload_mass"]
    fig = trj.plot_trajectory(back, tmp_path / "traj.png")
    assert len(fig.axes) == 6  # five panels against time and the launch-plane track
    assert (tmp_path / "traj.png").stat().st_size > 10_000
    assert "payload" in trj.summary(back)


def test_cli_writes_the_npz(tmp_path):
    out, png = tmp_path / "cli.npz", tmp_path / "cli.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "sins", "trajectory", "--out", str(out), "--dt", "0.05",
                        "--set", "solve_dt=0.1", "--plot", str(png)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    with np.load(out) as z:
        for k in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S"):
            assert k in z.files, k
        assert z["t"].shape == (10001,)
        assert z["q_B_S"].shape == (10001, 4)
        assert z["dv_S"].shape == (10000, 3)
    assert png.exists()
    assert "cutoff orbit" in r.stdout


def test_building_blocks():
    a = sins.atmosphere_state(np.array([0.0, 10e3, 50e3]))
    # US76 Table I: 1.2250, 0.41351, 1.0269e-3 kg/m³ (one unit in the last printed digit).
    np.testing.assert_allclose(a["density"], [1.2250, 0.41351, 1.0269e-3], rtol=2e-4)
    assert sins.atmosphere_state(1e3, model="none")["density"] == 0.0
    r = R_E + 360e3
    o = sins.orbit_elements(np.array([r, 0, 0]), np.array([0, math.sqrt(MU / r), 0]), np.array([0.0, 0, 1]))
    assert abs(o["altitude"] - 360e3) < 1e-6 and o["eccentricity"] < 1e-12
    pad = sins.pad_imu_truth(sins.launch_vehicle_params())
    assert abs(np.linalg.norm(pad["omega_S"]) - 7.292115e-5) < 1e-18
    assert 9.7 < pad["f_S"][0] < 9.9  # nose up: the accelerometers read ~1 g along x


def test_cli_reports_bad_input_without_a_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "sins", "trajectory", "--out", str(tmp_path / "x.npz"), "--dt", "0.003"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2
    assert "dt:" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x.npz").exists()
