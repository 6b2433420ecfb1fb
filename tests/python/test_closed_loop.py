"""Tests of sins.closed_loop (the closed-loop ascent, python/sins/closed_loop.py), its command
(``python -m sins montecarlo --closed-loop``) and its study mode (``mode = "closed_loop"``).

Coarse on purpose: dt = 0.05 s (10 000 samples over the 500 s flight, ≈ 8 ms per realization) and
at most 32 realizations per run; the 200-realization table at dt = 0.02 s is in
docs/closed_loop.md §5.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import sins
from sins import closed_loop as cl
from sins import injection, study
from sins.stats import chi2_quantile

DT = 0.05


def _main(*args) -> int:
    from sins.__main__ import main

    return main([str(a) for a in args])


@pytest.fixture(scope="module")
def comparison():
    """accel.bias and gyro.bias at the seed paper's σ (Table 1), 32 realizations each."""
    return cl.compare_linear(("accel.bias", "gyro.bias"), runs=32, seed=1, dt=DT, progress=False)


# --------------------------------------------------------------------------------------------------
# (a) reproducible: the records do not depend on the thread count
# --------------------------------------------------------------------------------------------------
def test_same_seed_same_records_bit_for_bit_for_one_and_two_threads():
    kw = dict(terms="accel.bias,gyro.white_noise,vehicle.thrust,vehicle.liftoff_attitude", runs=12, seed=5, dt=DT,
              block_size=2, progress=False, trajectory_every=10.0)
    one = cl.run_closed_loop(threads=1, **kw)
    two = cl.run_closed_loop(threads=2, **kw)
    assert one.records.shape == (12, len(cl.RECORD_NAMES))
    assert np.array_equal(one.records, two.records)
    assert np.array_equal(one.trajectories, two.trajectories)
    assert np.array_equal(one.nominal, two.nominal)
    # ... and the seed matters (a kernel that ignored it would pass the line above).
    other = cl.run_closed_loop(threads=2, **{**kw, "seed": 6})
    assert not np.any(other.records[:, 0] == one.records[:, 0])


@pytest.mark.parametrize("kind", ["threads", "processes"])
def test_an_executor_gives_the_same_records_bit_for_bit(kind):
    # Chunks of blocks through a concurrent.futures executor (the pickled task for processes), the
    # records concatenated in realization order: the same bits as one call (a kernel that numbered
    # realizations within a chunk, or an unordered concatenation, fails this).
    import concurrent.futures as cf

    kw = dict(terms="accel.bias,vehicle.payload_mass", runs=10, seed=3, dt=DT, block_size=2, progress=False,
              trajectory_every=50.0)
    one = cl.run_closed_loop(threads=2, **kw)
    pool = cf.ThreadPoolExecutor(2) if kind == "threads" else cf.ProcessPoolExecutor(2)
    with pool:
        split = cl.run_closed_loop(threads=1, executor=pool, chunk_blocks=2, **kw)
    assert split.records.shape == one.records.shape
    assert np.array_equal(split.records, one.records)
    assert np.array_equal(split.trajectories, one.trajectories)
    assert np.array_equal(split.nominal, one.nominal)


# --------------------------------------------------------------------------------------------------
# (b) the exact-sensor closed loop flies the open-loop orbit
# --------------------------------------------------------------------------------------------------
def test_exact_sensor_closed_loop_reaches_the_open_loop_orbit():
    r = cl.run_closed_loop((), runs=2, dt=DT, progress=False, trajectory_every=0.0)
    # No term, no dispersion: every realization is the nominal closed loop, bit for bit.
    for el in ("a", "h_perigee", "i", "raan"):
        assert np.all(r.errors[el] == 0.0)
    truth = sins.launch_vehicle_trajectory(dt=DT)
    k, x0 = injection.equator_frame(truth["spin_axis_B"])
    el = sins.injection_elements(truth["R_B"][-1], truth["V_B"][-1], k, x0)
    nominal = dict(zip(cl.RECORD_NAMES, r.nominal))
    # Measured at dt = 0.05 s: Δa = −0.72 m, Δh_p = −3.03 m, Δh_a = +1.60 m, Δi = −1.8e-8 rad (at
    # dt = 0.02 s the C++ tests measured 0.1 m and 2.3 m); the bounds are those values with a margin
    # of about 1.6×. A cutoff taken at a sample instead of at the energy crossing would miss a by
    # ~1 km (a 2.2 m/s velocity step of the last 0.05 s of stage-2 burn), a nominal column read
    # from the wrong place by far more.
    assert abs(nominal["true.a"] - el["a"]) < 2.0
    assert abs(nominal["true.h_perigee"] - el["h_perigee"]) < 5.0
    assert abs(nominal["true.h_apogee"] - el["h_apogee"]) < 5.0
    assert abs(nominal["true.i"] - el["i"]) < 1e-6
    assert abs(nominal["cutoff_time"] - 500.0) < DT
    assert nominal["burnout"] == 0.0


# --------------------------------------------------------------------------------------------------
# (c) against the open-loop linear prediction
# --------------------------------------------------------------------------------------------------
def _chi2_bounds(runs: int, level: float = 0.999) -> tuple[float, float]:
    """(lo, hi) of RMS²/σ² for an RMS about zero of ``runs`` zero-mean Gaussian samples of σ:
    runs·RMS²/σ² ~ χ²_runs, two-sided at ``level``."""
    a = 0.5 * (1.0 - level)
    return float(chi2_quantile(a, runs)) / runs, float(chi2_quantile(1.0 - a, runs)) / runs


def test_accel_bias_in_plane_elements_agree_with_the_linear_prediction(comparison):
    res, lin = comparison.results["accel.bias"], comparison.linear["accel.bias"]
    lo, hi = _chi2_bounds(res.runs)  # χ²_32 at 99.9 %: RMS/σ in [0.64, 1.40]
    rms = res.rms()
    for el in ("a", "h_perigee"):
        q = rms[el] ** 2 / lin.rms[el] ** 2
        assert lo < q < hi, (el, rms[el], lin.rms[el])
    # The planar guidance does not steer the plane: the true inclination error of an accelerometer
    # bias is a small fraction of the linear −J·δx (C++: ratio 0.015 over its own sample; the
    # 200-run table: 0.0055). The bound 0.1 leaves that an order of magnitude.
    assert rms["i"] / lin.rms["i"] < 0.1
    rows = {r["element"]: r for r in comparison.rows if r["term"] == "accel.bias"}
    assert rows["i"]["verdict"] == "differs" and rows["i"]["reason"] == "planar_guidance"
    assert rows["a"]["verdict"] == "agrees" and rows["a"]["reason"] == ""


def test_gyro_bias_moves_the_plane_as_predicted(comparison):
    # Attitude errors tilt the true thrust: the true plane moves as −J·δx says.
    res, lin = comparison.results["gyro.bias"], comparison.linear["gyro.bias"]
    lo, hi = _chi2_bounds(res.runs)
    for el in ("i", "a", "h_perigee"):
        q = res.rms()[el] ** 2 / lin.rms[el] ** 2
        assert lo < q < hi, (el, res.rms()[el], lin.rms[el])
    row = next(r for r in comparison.rows if r["term"] == "gyro.bias" and r["element"] == "i")
    assert row["verdict"] == "agrees"


def test_guidance_puts_the_navigated_state_on_target(comparison):
    # In plane, the true error is minus the navigation error of the element (x_true = x* − δx):
    # measured RMS(true + nav_minus_true)/RMS(true) = 1.2e-4 (a), 1.3e-3 (h_p), 1.2e-3 (h_a) at
    # dt = 0.05 s for accel.bias; bounded at 0.02. Out of plane it is not (the plane is not steered:
    # measured 190).
    r = comparison.results["accel.bias"]
    for el in ("a", "h_perigee", "h_apogee"):
        x, y = r.errors[el], r.nav_minus_true[el]
        assert math.sqrt(np.mean((x + y) ** 2)) < 0.02 * math.sqrt(np.mean(x * x)), el
    x, y = r.errors["i"], r.nav_minus_true["i"]
    assert math.sqrt(np.mean((x + y) ** 2)) > 10.0 * math.sqrt(np.mean(x * x))


def test_vehicle_terms_have_no_linear_prediction_and_the_markdown_says_why():
    c = cl.compare_linear("vehicle.payload_mass", runs=4, dt=DT, progress=False)
    assert {r["verdict"] for r in c.rows} == {"no prediction"}
    assert all(math.isnan(r["linear_rms"]) for r in c.rows)
    assert "no_linear_prediction" in c.markdown()
    # 20 kg of payload: the guidance flies it to the target energy (a within metres, not km)
    assert 0.0 < c.results["vehicle.payload_mass"].rms()["a"] < 100.0


# --------------------------------------------------------------------------------------------------
# (d) bad input, named, before any realization
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, match", [
    ({"terms": "accel.bais"}, r"^terms: unknown error term 'accel.bais'"),
    ({"terms": "vehicle.thrust", "dispersions": {"thrust": -0.01}}, r"^dispersions.thrust: σ must be"),
    ({"terms": "vehicle.thrust", "dispersions": {"mass": 1.0}}, r"^dispersions: unknown key 'mass'"),
    ({"runs": 1}, r"^runs: must be >= 2"),
    ({"dt": 0.03}, r"^dt: must divide the flight time"),
    ({"target_altitude": 185e3, "target_apogee_altitude": 35786e3}, r"^target_apogee_altitude: "),
    ({"terminal_time": 60.0}, r"^guidance \("),
    ({"reserve_time": 0.0}, r"^reserve_time"),
])
def test_bad_input_is_named_before_any_realization(kw, match):
    calls = []
    with pytest.raises(ValueError, match=match):
        cl.run_closed_loop(**{"terms": "accel.bias", "runs": 4, "dt": DT, "progress": False,
                              "callback": lambda done, total: calls.append(done), **kw})
    assert calls == []


# --------------------------------------------------------------------------------------------------
# (e) the command
# --------------------------------------------------------------------------------------------------
def test_cli_writes_npz_and_png(tmp_path, capsys):
    out = tmp_path / "cl.npz"
    rc = _main("montecarlo", "--closed-loop", "--terms", "accel.bias,vehicle.isp", "--runs", 4, "--dt", DT,
               "--output-every", 10, "--out", out)
    assert rc == 0, capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cl.npz", "cl.png"]
    with np.load(out) as z:
        assert z["records"].shape == (4, len(cl.RECORD_NAMES))
        assert tuple(z["names"]) == cl.RECORD_NAMES
        assert str(z["terms"]) == "accel.bias,vehicle.isp"
        assert z["envelope.t"][1] == 10.0 and z["envelope.altitude"].shape == (4, z["envelope.t"].size)
        assert z["config.dispersions.isp"] == cl.VEHICLE_SIGMA["vehicle.isp"]
    assert (tmp_path / "cl.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("extra, argument", [
    (("--gnss-rate", "1"), "--gnss-rate"),
    (("--form", "rates"), "--form"),
    (("--alignment", "optical"), "--alignment"),
])
def test_cli_refuses_what_the_closed_loop_has_no_use_for(tmp_path, capsys, extra, argument):
    rc = _main("montecarlo", "--closed-loop", "--terms", "accel.bias", "--runs", 4, "--dt", DT, *extra,
               "--out", tmp_path / "cl.npz")
    err = capsys.readouterr().err
    assert rc == 2 and f"error: {argument}:" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_cli_vehicle_term_needs_closed_loop(tmp_path, capsys):
    rc = _main("montecarlo", "--terms", "vehicle.thrust", "--runs", 4, "--out", tmp_path / "mc.npz")
    assert rc == 2 and "--terms: vehicle.thrust is a vehicle dispersion" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------------------------------
# (f) the study mode
# --------------------------------------------------------------------------------------------------
STUDY = """
title = "closed loop"
[simulation]
dt = "0.05 s"
output_every = "10 s"
[sensors.s]
preset = "paper_table1"
[[experiment]]
terms = ["accel.bias", "vehicle.payload_mass"]
mode = "closed_loop"
runs = 4
[output]
tables = []
figures = []
"""


def test_study_closed_loop_mode_writes_its_table_and_figure(tmp_path):
    res = study.resolve(study.loads(STUDY))
    res["output"]["directory"] = str(tmp_path / "out")
    r, files = study.execute(res, progress=False)
    stem = "closed_loop_s_closed_loop"
    assert {f"{stem}.csv", f"{stem}.md", f"fig_{stem}.png"} <= set(files)
    c = r.closed_loop["s:closed_loop"]
    assert [x["term"] for x in c.comparison.rows[::len(cl.COMPARED_ELEMENTS)]] == ["accel.bias", "vehicle.payload_mass"]
    assert c.together.terms == ("accel.bias", "vehicle.payload_mass") and c.together.runs == 4
    md = (tmp_path / "out" / f"{stem}.md").read_text()
    assert "planar_guidance" in md  # 4 runs suffice: the i of accel.bias is 100× below its prediction
    assert "Closed-loop ascent: `s:closed_loop`" in (tmp_path / "out" / "report.md").read_text()


@pytest.mark.parametrize("edit, path", [
    (lambda t: t.replace('mode = "closed_loop"', 'mode = "each"'), "experiment[0].terms[1]"),
    (lambda t: t + '[gnss]\nrate = "1 Hz"\n', "experiment[0].mode"),
    (lambda t: t.replace('"vehicle.payload_mass"', '"vehicle.mass"'), "experiment[0].terms[1]"),
])
def test_study_closed_loop_bad_keys_are_named(edit, path):
    with pytest.raises(study.StudyError) as exc:
        study.resolve(study.loads(edit(STUDY)))
    assert exc.value.path == path


# --------------------------------------------------------------------------------------------------
# The docs' 200-realization table (docs/closed_loop.md §5), opt-in: scripts/test.sh --slow
# --------------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_paper_terms_200_runs_agree_in_plane_and_differ_only_in_the_unsteered_plane():
    # The claims of docs/closed_loop.md §5 at its size (24–50 s on 2 cores): every in-plane element of
    # the six paper terms inside the 99 % interval of the closed-loop RMS (36 rows), the plane (i,
    # raan) agreeing for the gyro terms and differing with reason planar_guidance, by more than 100×,
    # for the accelerometer terms; no burnout with the default 10 s reserve.
    comp = cl.compare_linear(sins.PAPER_TERMS, runs=200, seed=1, dt=0.02, progress=False)
    in_plane = [r for r in comp.rows if r["element"] in cl.IN_PLANE_ELEMENTS]
    assert len(in_plane) == 36
    assert all(r["verdict"] == "agrees" for r in in_plane), [(r["term"], r["element"], r["ratio"]) for r in in_plane
                                                             if r["verdict"] != "agrees"]
    for r in comp.rows:
        if r["element"] in ("i", "raan"):
            if r["term"].startswith("gyro."):
                assert r["verdict"] == "agrees", (r["term"], r["element"], r["ratio"])
            else:
                assert r["verdict"] == "differs" and r["reason"] == "planar_guidance"
                assert r["ratio"] < 0.01, (r["term"], r["element"], r["ratio"])
        assert r["burnouts"] == 0
