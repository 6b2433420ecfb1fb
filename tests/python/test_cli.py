"""The command line's shared error handling and output paths (sins.commands, sins.io, sins.__main__).

Every subcommand, with every bad input of issue 11: exit code 2, exactly one line on stderr that
names the argument, no traceback, nothing written — and no work started (the trajectory solver is
replaced by a function that fails the test if it is ever called).
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import io
from sins.__main__ import COMMANDS, main
from sins.commands.common import ArgumentError

# (command line, the argument the one-line error must name). {tmp} is a fresh empty folder.
BAD_INPUTS = [
    ("montecarlo --terms gyro.bogus --out {tmp}/x.npz", "--terms"),
    ("montecarlo --terms= --out {tmp}/x.npz", "--terms"),
    ("montecarlo --runs 1 --out {tmp}/x.npz", "--runs"),
    ("montecarlo --runs 0 --out {tmp}/x.npz", "--runs"),
    ("montecarlo --runs=-5 --out {tmp}/x.npz", "--runs"),
    ("montecarlo --runs -5 --out {tmp}/x.npz", "--runs"),
    ("montecarlo --runs two --out {tmp}/x.npz", "--runs"),
    ("montecarlo --threads -1 --out {tmp}/x.npz", "--threads"),
    ("montecarlo --dt 0 --out {tmp}/x.npz", "--dt"),
    ("montecarlo --gain scheduled --out {tmp}/x.npz", "--gain"),
    ("montecarlo --gnss-outage 10,20 --out {tmp}/x.npz", "--gnss-outage"),
    ("montecarlo --gnss-latency 0.5 --out {tmp}/x.npz", "--gnss-latency"),
    ("montecarlo --gnss-sigma 5,0.2 --out {tmp}/x.npz", "--gnss-sigma"),
    ("montecarlo --gnss-rate 1 --gnss-outage 20,10 --out {tmp}/x.npz", "--gnss-outage"),
    ("montecarlo --gnss-rate 0 --out {tmp}/x.npz", "--gnss-rate"),
    ("montecarlo --gnss-rate 1 --gnss-sigma 3 --out {tmp}/x.npz", "--gnss-sigma"),
    ("montecarlo --gnss-rate 1 --gnss-sigma 3,-1 --out {tmp}/x.npz", "--gnss-sigma"),
    ("montecarlo --gnss-rate 1 --gain shared --out {tmp}/x.npz", "--gain"),
    ("montecarlo --dt 0.007 --out {tmp}/x.npz", "--dt"),
    ("montecarlo --output-every 7 --out {tmp}/x.npz", "--output-every"),
    ("montecarlo --output-every 1000 --out {tmp}/x.npz", "--output-every"),
    ("montecarlo --form euler --out {tmp}/x.npz", "--form"),
    ("montecarlo --out {tmp}/nonexistent/dir/x.npz", "--out"),
    ("montecarlo --out /proc/forbidden.npz", "--out"),
    ("montecarlo --runs 5", "--out"),
    ("montecarlo --alignment optical --align-time 0.0071 --out {tmp}/x.npz", "--align-time"),
    ("montecarlo --alignment optical --align-time 0 --out {tmp}/x.npz", "--align-time"),
    ("montecarlo --alignment sideways --out {tmp}/x.npz", "--alignment"),
    ("montecarlo --terms init.azimuth --out {tmp}/x.npz", "--terms"),
    ("montecarlo --terms init.velocity --init-velocity-sigma=-1 --out {tmp}/x.npz", "--init-velocity-sigma"),
    ("montecarlo --terms init.bogus --out {tmp}/x.npz", "--terms"),
    ("budget --out /proc/forbidden", "--out"),
    ("budget --out {tmp}/b --terms gyro.bogus", "--terms"),
    ("budget --out {tmp}/b --terms=", "--terms"),
    ("budget --out {tmp}/b --terms none", "--terms"),
    ("budget --out {tmp}/b --terms gyro.quantization", "--terms"),
    ("budget --out {tmp}/b --terms init.azimuth --alignment gyrocompass", "--terms"),
    ("budget --out {tmp}/b --alignment optical --align-time 0.0033", "--align-time"),
    ("budget --out {tmp}/b --output-every 7", "--output-every"),
    ("budget --out {tmp}/b --t-table 600", "--t-table"),
    ("budget --out {tmp}/b --scalar half", "--scalar"),
    ("budget --out {tmp}/b --require hp=5km", "--require"),
    ("budget --out {tmp}/b --require h_perigee=5kg", "--require"),
    ("budget --out {tmp}/b --require i=0.05deg --require-sigma 0", "--require-sigma"),
    ("budget --out {tmp}/b --gnss-outage 10,20", "--gnss-outage"),
    ("budget --out {tmp}/b --gnss-latency 0.5", "--gnss-latency"),
    ("budget --out {tmp}/b --gnss-sigma 5,0.2", "--gnss-sigma"),
    ("budget --out {tmp}/b --gnss-rate 0", "--gnss-rate"),
    ("budget --out {tmp}/b --gnss-rate 1 --gnss-sigma 3", "--gnss-sigma"),
    ("budget --out {tmp}/b --gnss-rate 1 --gnss-outage 20,10", "--gnss-outage"),
    ("budget --out {tmp}/b --gnss-rate 1 --gain scheduled", "--gain"),
    ("budget --out {tmp}/b --gnss-rate 1 --scalar float", "--scalar"),
    ("budget --out {tmp}/b --gnss-rate 1 --alignment optical", "--alignment"),
    ("budget --out {tmp}/b --gnss-rate 1 --require i=0.05deg", "--require"),
    ("trajectory --out {tmp}/nonexistent/t.npz", "--out"),
    ("trajectory --out {tmp}/t.npz --dt -1", "--dt"),
    ("trajectory --out {tmp}/t.npz --plot {tmp}/t.jpg", "--plot"),
    ("trajectory --out {tmp}/t.npz --set stage1_thrust", "--set"),
    ("trajectory --out {tmp}/t.npz --set bogus_field=1", "bogus_field"),
    ("trajectory --out {tmp}", "--out"),
    ("paper --out {tmp}/p --runs 1", "--runs"),
    ("paper --out {tmp}/p --runs 0", "--runs"),
    ("paper --out {tmp}/p --runs=-5", "--runs"),
    ("paper --out {tmp}/p --threads -1", "--threads"),
    ("paper --out {tmp}/p --seed -1", "--seed"),
    ("paper --out {tmp}/p --output-every 3", "--output-every"),
    ("paper --out /proc/forbidden", "--out"),
    ("paper --out {tmp}/file.txt/sub", "--out"),
    ("replay --imu {tmp}/missing.csv --out {tmp}/r.npz --lat 45 --lon 10", "--imu"),
    ("replay --imu {tmp}/file.txt --out {tmp}/nonexistent/r.npz --lat 45 --lon 10", "--out"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.txt --lat 45 --lon 10", "--out"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 95 --lon 10", "--lat"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 45 --lon nan", "--lon"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 45 --lon 10 --coning-samples 5", "--coning-samples"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 45 --lon 10 --max-gap 0", "--max-gap"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 45 --lon 10 --reference {tmp}/none.csv", "--reference"),
    ("replay --imu {tmp}/file.txt --out {tmp}/r.npz --lat 45", "--lon"),
    ("truth --poses {tmp}/missing.csv --imu-rate 200 --out {tmp}/t.npz", "--poses"),
    ("truth --poses {tmp}/file.txt --imu-rate 0 --out {tmp}/t.npz", "--imu-rate"),
    ("truth --poses {tmp}/file.txt --imu-rate 200 --out {tmp}/nonexistent/t.npz", "--out"),
    ("truth --poses {tmp}/file.txt --imu-rate 200 --out {tmp}/t.npz --gravity flat", "--gravity"),
    ("truth --poses {tmp}/file.txt --imu-rate 200 --out {tmp}/t.npz --spin-axis 1,2", "--spin-axis"),
    ("truth --poses {tmp}/file.txt --imu-rate 200 --out {tmp}/t.npz --report /proc/forbidden", "--report"),
    ("montecarlo --truth {tmp}/missing.npz --out {tmp}/x.npz", "--truth"),
    ("montecarlo --truth {tmp}/file.txt --out {tmp}/x.npz", "--truth"),
    ("budget --truth {tmp}/file.txt --out {tmp}/b", "--truth"),
    ("study {tmp}/missing.toml", "missing.toml"),
    ("study {tmp}/file.txt --out {tmp}/s", "file.txt: not valid TOML"),
    ("study {tmp}/file.txt --runs 1", "--runs"),
    ("study {tmp}/file.txt --out /proc/forbidden", "--out"),
    ("calibrate --plan six --dwell 0 --out {tmp}/c", "--dwell"),
    ("calibrate --plan six --dwell=-60 --out {tmp}/c", "--dwell"),
    ("calibrate --plan six --dwell 0.0071 --out {tmp}/c", "--dwell"),
    ("calibrate --plan seven --out {tmp}/c", "--plan"),
    ("calibrate --out {tmp}/c", "--plan"),
    ("calibrate --plan {tmp}/file.txt --out {tmp}/c", "file.txt: not valid TOML"),
    ("calibrate --plan {tmp}/file.txt --require-perigee 15 --require-inclination 0.05 --out {tmp}/c", "--plan"),
    ("calibrate --require-perigee 15 --out {tmp}/c", "--require-inclination"),
    ("calibrate --require-perigee 0 --require-inclination 0.05 --out {tmp}/c", "--require-perigee"),
    ("calibrate --require-perigee 15 --require-inclination 0.05 --dwell 1 --out {tmp}/c", "--dwell"),
    ("calibrate --plan six --imu bogus --out {tmp}/c", "--imu"),
    ("calibrate --plan six --runs 1 --out {tmp}/c", "--runs"),
    ("calibrate --plan six --log {tmp}/missing.csv --out {tmp}/c", "--log"),
    ("calibrate --plan six --log-form slope --out {tmp}/c", "--log-form"),
    ("calibrate --require-perigee 15 --require-inclination 0.05 --log {tmp}/x.csv --out {tmp}/c", "--log"),
    ("calibrate --plan six --out /proc/forbidden", "--out"),
    ("calibrate --plan six --out {tmp}/file.txt/sub", "--out"),
    ("calibrate --method svd --plan six --out {tmp}/c", "--method"),
    ("calibrate --method kf --plan eighteen --out {tmp}/c", "--plan"),
    ("calibrate --method kf --plan {tmp}/file.txt --out {tmp}/c", "--plan"),
    ("calibrate --method kf --plan continuous --dwell 10 --out {tmp}/c", "--dwell"),
    ("calibrate --method kf --plan six --rate 7 --out {tmp}/c", "--rate"),
    ("calibrate --method kf --plan six --rate 0 --out {tmp}/c", "--rate"),
    ("calibrate --method kf --plan six --log {tmp}/x.csv --out {tmp}/c", "--log"),
    ("calibrate --method kf --plan six --require-perigee 15 --require-inclination 0.05 --out {tmp}/c",
     "--require-perigee"),
    ("calibrate --plan six --rate 10 --out {tmp}/c", "--rate"),
    ("calibrate --require-perigee 5 --require-inclination 0.05 --rate 7 --out {tmp}/c", "--rate"),
    ("calibrate --require-perigee 5 --require-inclination 0.05 --max-turns 3 --out {tmp}/c", "--max-turns"),
    ("calibrate --require-perigee 5 --require-inclination 0.05 --rate 30 --max-turns 0 --out {tmp}/c",
     "--max-turns"),
    ("calibrate --plan six --max-turns 3 --out {tmp}/c", "--max-turns"),
    ("calibrate --method kf --plan six --max-turns 3 --out {tmp}/c", "--max-turns"),
    ("emulate --to 127.0.0.1:9 --format vn100", "--format"),
    ("emulate --to 127.0.0.1:9 --rate 50", "--rate"),
    ("emulate --to 127.0.0.1:9 --rate 333.333", "--rate"),
    ("emulate --to 127.0.0.1", "--to"),
    ("emulate --to 127.0.0.1:70000", "--to"),
    ("emulate --rate 200", "--to"),
    ("emulate --to 127.0.0.1:9 --bind localhost", "--bind"),
    ("emulate --to 127.0.0.1:9 --fault bogus@3", "--fault"),
    ("emulate --to 127.0.0.1:9 --fault freeze@3:0.5", "--fault"),
    ("emulate --to 127.0.0.1:9 --fault drop@100000", "--fault"),
    ("emulate --to 127.0.0.1:9 --errors e.csv", "--errors"),
    ("emulate --to 127.0.0.1:9 --listen 127.0.0.1:9 --plot e.png", "--plot"),
    ("emulate --to 127.0.0.1:9 --listen nohost", "--listen"),
    ("emulate --to 127.0.0.1:9 --frames 10 --fault drop@10", "--fault"),
    ("emulate --to 127.0.0.1:9 --frames 0", "--frames"),
    ("emulate --to 127.0.0.1:9 --frames 5 --duration 1", "--duration"),
    ("emulate --to 127.0.0.1:9 --truth {tmp}/file.txt", "--truth"),
    ("emulate --to 127.0.0.1:9 --imu bogus", "--imu"),
    ("emulate --to 127.0.0.1:9 --record /proc/forbidden.csv", "--record"),
    ("emulate --to 127.0.0.1:9 --record {tmp}/nonexistent/r.csv", "--record"),
    ("emulate --to 127.0.0.1:9 --pacer rust", "--pacer"),
    ("emulate --to 127.0.0.1:9 --pacer cpp --pacer-exe {tmp}/file.txt", "--pacer-exe"),
    ("emulate --to 127.0.0.1:9 --pacer cpp --fifo 0", "--fifo"),
    ("emulate --pty --pacer cpp", "--pacer"),
    ("emulate --to 127.0.0.1:9 --fifo 10", "--fifo"),
    ("emulate --to 127.0.0.1:9 --spin-us -1", "--spin-us"),
]

#: Plan files the calibrate command refuses (text, the key path the one line must name).
BAD_PLAN_FILES = [
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60\nroll = 3\n', "positions[0].roll: unknown key"),
    ('title = "x"\n[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60\n', "title: unknown key"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60\n[[positions]]\ndwell = 60\n'
     'matrix = [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n', "positions[1].matrix: not a rotation matrix"),
    ('[[positions]]\nmatrix = [[1, 0, 0], [0, 1, 0.1], [0, 0, 1]]\ndwell = 60\n', "positions[0].matrix: not a rotation"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 0\n', "positions[0].dwell: must be > 0"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = "-1 min"\n', "positions[0].dwell: must be > 0"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 0.0071\n', "positions[0].dwell"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\n', "positions[0].dwell: missing"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60\n[site]\nlatitude = "95 deg"\n', "site.latitude"),
    ('[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60\n[fixture]\ntilt_sigma = "-1 arcsec"\n', "fixture.tilt_sigma"),
    ("[[positions]]\neuler_deg = [0, 90, 0]\ndwell = 60 s\n", "line 3, column"),
]


@pytest.fixture()
def no_work(monkeypatch):
    """Fail the test if any subcommand starts solving the trajectory (the first piece of work)."""
    def forbidden(*_a, **_k):
        raise AssertionError("work started before the arguments were checked")

    from sins import trajectory

    monkeypatch.setattr(trajectory, "launch_vehicle_trajectory", forbidden)
    monkeypatch.setattr(sins, "launch_vehicle_trajectory", forbidden)


def _files_under(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*"))


@pytest.mark.parametrize("line,argument", BAD_INPUTS, ids=[b[0].replace("{tmp}", "T") for b in BAD_INPUTS])
def test_bad_input_one_line_exit_2_nothing_written(line, argument, tmp_path, capsys, no_work):
    (tmp_path / "file.txt").write_text("a file, not a folder")
    before = _files_under(tmp_path)
    rc = main(line.format(tmp=tmp_path).split())
    out, err = capsys.readouterr()
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    command = line.split()[0]
    assert lines[0].startswith(f"sins {command}: error: "), err
    assert argument in lines[0], err
    assert "Traceback" not in err and out == ""
    assert _files_under(tmp_path) == before  # nothing written, no folder created
    assert not Path("/proc/forbidden").exists()


@pytest.mark.parametrize("text,key", BAD_PLAN_FILES, ids=[k for _, k in BAD_PLAN_FILES])
def test_calibrate_bad_plan_file_one_line_naming_the_key_exit_2_nothing_written(text, key, tmp_path, capsys, no_work):
    plan = tmp_path / "plan.toml"
    plan.write_text(text)
    before = _files_under(tmp_path)
    rc = main(["calibrate", "--plan", str(plan), "--out", str(tmp_path / "c")])
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sins calibrate: error: {plan}: "), err
    assert key in lines[0], err
    assert _files_under(tmp_path) == before


def test_calibrate_writes_the_residuals_the_sensor_set_and_the_flight(tmp_path, capsys):
    from sins import calibration as cal
    from sins.commands.common import sensor_set
    from sins.sensors import params_from_state

    out = tmp_path / "c"
    assert main(["calibrate", "--plan", "eighteen", "--dwell", "20", "--runs", "4", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["calibration.csv", "calibration.json", "calibration.png",
                                                     "flight.csv", "flight.md", "plan.toml", "residual_sensors.toml",
                                                     "residuals.csv", "residuals.md"]
    g2, a2 = cal.calibrated(sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005), cal.eighteen_position(20.0),
                            gyro_parameters=("bias",))
    back = sensor_set(str(out / "residual_sensors.toml"), "--imu")
    assert np.array_equal(params_from_state(back["accel"]).bias_sigma, a2.bias_sigma)
    assert params_from_state(back["accel"]).misalignment_sigma == a2.misalignment_sigma
    assert np.array_equal(params_from_state(back["gyro"]).bias_sigma, g2.bias_sigma)
    rows = (out / "residuals.csv").read_text().splitlines()
    assert rows[0].startswith("sensor,parameter,unit,before,sigma") and len(rows) == 1 + 3 + 12
    flight = (out / "flight.csv").read_text()
    assert "uncalibrated" in flight and "18-position, 360 s" in flight
    # The plan file written reads back to the plan flown; run again from it, the same residuals.
    assert main(["calibrate", "--plan", str(out / "plan.toml"), "--runs", "2", "--out", str(tmp_path / "again")]) == 0
    assert (tmp_path / "again" / "residuals.csv").read_text() == (out / "residuals.csv").read_text()
    capsys.readouterr()


def test_every_registered_command_is_covered():
    assert {line.split()[0] for line, _ in BAD_INPUTS} == set(COMMANDS)


def test_every_command_is_its_own_module_with_help(capsys):
    # One module per subcommand in the command layer (docs/architecture.md, layer 7), each with a
    # working --help (argparse exits 0 after printing it) that shows the command's one-line help.
    for name, (module, help_text) in COMMANDS.items():
        assert module.__name__ == f"sins.commands.{name}"
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0
        out = capsys.readouterr().out
        assert out.startswith(f"usage: sins {name} "), out[:80]
        assert " ".join(help_text.split()) in " ".join(out.split())


def test_debug_shows_the_traceback(tmp_path, no_work):
    with pytest.raises(ArgumentError, match="--runs"):
        main(["--debug", "montecarlo", "--runs", "1", "--out", str(tmp_path / "x.npz")])
    with pytest.raises(ArgumentError, match="--runs"):
        main(["montecarlo", "--debug", "--runs", "1", "--out", str(tmp_path / "x.npz")])


def test_the_real_entry_point(tmp_path):
    """`python -m sins` as a user runs it: the same one line and exit code, in a fresh process."""
    r = subprocess.run([sys.executable, "-m", "sins", "montecarlo", "--threads", "-1", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, env={**os.environ}, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip() == "sins montecarlo: error: --threads: must be an integer >= 0, got -1"
    assert list(tmp_path.iterdir()) == []


def test_monte_carlo_api_refuses_bad_threads_naming_it():
    # Checked before the truth is even looked at: no pybind11 signature dump.
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match=r"^threads: ") as exc:
            sins.monte_carlo({}, terms="gyro.bias", threads=bad)
        assert len(str(exc.value)) < 120


def test_monte_carlo_api_terms():
    with pytest.raises(ValueError, match=r"^terms: empty"):
        sins.monte_carlo({}, terms="")
    with pytest.raises(ValueError, match=r"^terms: duplicate"):
        sins.monte_carlo({}, terms="gyro.bias,gyro.bias")


def _tiny_truth(n: int, dt: float = 0.01) -> dict:
    z3 = np.zeros((n, 3))
    q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    R = np.tile([0.0, 6.4e6, 0.0], (n, 1))
    return {"t": np.arange(n) * dt, "dt": dt, "R_B": R, "V_B": z3, "q_B_S": q, "omega_S": z3, "f_S": z3,
            "dtheta_S": z3[1:], "dv_S": z3[1:]}


@pytest.mark.parametrize("every,match", [(0.03, "final time"), (2.0, "single output"), (0.015, "multiple")])
def test_output_every_must_keep_the_final_time(every, match):
    # 101 samples at 10 ms: 1 s. 0.03 s leaves out t = 1 s; 2 s gives t = 0 only; 0.015 s is no
    # whole number of samples.
    with pytest.raises(ValueError, match=rf"^output_every: .*{match}"):
        sins.monte_carlo(_tiny_truth(101), terms="none", runs=2, output_every=every, progress=False)


def test_output_every_dividing_the_duration_ends_at_the_final_time():
    truth = _tiny_truth(101)
    res = sins.monte_carlo(truth, terms="none", runs=2, output_every=0.02, progress=False)
    assert res.t[-1] == pytest.approx(1.0, abs=1e-12)  # the last sample, t = (101 − 1)·10 ms
    assert res.t.size == 51


# ---- output paths ---------------------------------------------------------------------------------
def test_check_output_file_adds_the_suffix_and_refuses_missing_folders(tmp_path):
    assert io.check_output_file(tmp_path / "mc", suffix=".npz") == tmp_path / "mc.npz"
    assert io.check_output_file(tmp_path / "mc.v2", suffix=".npz") == tmp_path / "mc.v2.npz"
    assert io.check_output_file(tmp_path / "mc.npz", suffix=".npz") == tmp_path / "mc.npz"
    assert io.check_output_file(tmp_path / "f", suffix=".png", suffixes=(".png", ".pdf")) == tmp_path / "f.png"
    assert io.check_output_file(tmp_path / "f.pdf", suffix=".png", suffixes=(".png", ".pdf")) == tmp_path / "f.pdf"
    with pytest.raises(ValueError, match="^out: must end in"):
        io.check_output_file(tmp_path / "f.jpg", suffix=".png", suffixes=(".png", ".pdf"))
    with pytest.raises(ValueError, match="^out: the folder .* does not exist"):
        io.check_output_file(tmp_path / "no" / "x.npz")
    with pytest.raises(ValueError, match="^out: .* is a folder"):
        io.check_output_file(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_check_output_dir_creates_nothing(tmp_path):
    target = tmp_path / "a" / "b"
    assert io.check_output_dir(target) == target
    assert list(tmp_path.iterdir()) == []
    assert io.make_output_dir(target).is_dir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(ValueError, match="^out: .* is not a folder"):
        io.check_output_dir(tmp_path / "f" / "sub")


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path):
    path = tmp_path / "result.txt"
    path.write_text("old")
    with pytest.raises(RuntimeError):
        with io.atomic_write(path, "w") as fh:
            fh.write("half of the new")
            raise RuntimeError("interrupted")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["result.txt"]  # the temporary file is gone
    with io.atomic_write(path, "w") as fh:
        fh.write("new")
    assert path.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["result.txt"]


def test_montecarlo_gnss_aided_writes_the_filter_consistency(tmp_path, capsys):
    """--gnss-rate runs the aided Monte Carlo: the file holds NEES and NIS and the GNSS settings, the
    line reports them; the fixes of the outage window are absent (their windows' NIS is NaN)."""
    rc = main(["montecarlo", "--runs", "4", "--dt", "0.05", "--output-every", "5", "--terms", "gyro.bias,accel.bias",
               "--gnss-rate", "1", "--gnss-sigma", "5,0.2", "--gnss-outage", "100,150", "--gain", "scheduled",
               "--out", str(tmp_path / "aided")])
    out, _err = capsys.readouterr()
    assert rc == 0 and "GNSS-aided (scheduled gain): NEES/9" in out
    with np.load(tmp_path / "aided.npz") as z:
        assert z["nees"].shape == z["t"].shape == (101,)
        assert float(z["gnss.rate_hz"]) == 1.0 and z["gnss.sigma_r_white_ned"].tolist() == 5.0
        assert z["gnss.outages"].tolist() == [[100.0, 150.0]] and str(z["aided.gain"]) == "scheduled"
        t, nis = z["t"], z["nis"]
        inside = (t > 100) & (t <= 150)  # windows (t - 5, t] entirely in [100, 150)
        assert np.isnan(nis[inside & (t < 150)]).all() and np.isfinite(nis[~inside & (t > 0)]).all()


#: The GNSS options montecarlo and budget share (sins.commands.common.add_gnss_arguments, gnss_options).
SHARED_GNSS_BAD = ["--gnss-outage 10,20", "--gnss-latency 0.5", "--gnss-sigma 5,0.2", "--gnss-rate 0",
                   "--gnss-rate=-1", "--gnss-rate 1 --gnss-sigma 3", "--gnss-rate 1 --gnss-sigma 3,0",
                   "--gnss-rate 1 --gnss-sigma a,b", "--gnss-rate 1 --gnss-outage 20,10",
                   "--gnss-rate 1 --gnss-outage 1,2,3", "--gnss-rate 1 --gnss-latency -1"]


@pytest.mark.parametrize("options", SHARED_GNSS_BAD)
def test_montecarlo_and_budget_refuse_the_gnss_options_alike(options, tmp_path, capsys, no_work):
    """One definition, one check: the same bad --gnss-* option gives the same message from both."""
    msgs = {}
    for command, out in (("montecarlo", "x.npz"), ("budget", "b")):
        rc = main([command, *options.split(), "--out", str(tmp_path / out)])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and len(err.splitlines()) == 1, err
        msgs[command] = err.removeprefix(f"sins {command}: error: ")
    named = [w.split("=")[0] for w in options.split() if w.startswith("--")][-1]  # the option at fault
    assert msgs["montecarlo"] == msgs["budget"] and msgs["budget"].startswith(named), msgs
    assert sorted(tmp_path.iterdir()) == []


def test_montecarlo_prints_the_path_written_and_stores_what_reproduces_it(tmp_path, capsys):
    rc = main(["montecarlo", "--runs", "2", "--dt", "0.05", "--output-every", "5", "--terms", "gyro.bias",
               "--out", str(tmp_path / "mcnoext")])
    out, _err = capsys.readouterr()
    assert rc == 0
    written = tmp_path / "mcnoext.npz"
    assert out.strip().endswith(f"-> {written}")
    assert [p.name for p in tmp_path.iterdir()] == ["mcnoext.npz"]
    with np.load(written) as z:
        assert float(z["dt"]) == 0.05 and float(z["output_every"]) == 5.0
        assert str(z["form"]) == "increments" and str(z["scalar"]) == "double"
        assert str(z["terms"]) == "gyro.bias" and int(z["runs"]) == 2 and int(z["seed"]) == 1
        # The Table 1 gyro preset at the paper's T0 (independent: the datasheet value).
        assert float(np.ravel(z["gyro.bias_sigma"])[0]) == pytest.approx(2.5e-6, rel=1e-12)
        assert "accel.white_noise_density" in z.files


def test_help_texts_of_form_and_scalar():
    import argparse

    from sins.commands import budget, montecarlo

    for mod, names in ((montecarlo, ("--form", "--scalar")), (budget, ("--scalar",))):
        p = argparse.ArgumentParser()
        mod.add_arguments(p)
        for action in p._actions:
            if set(action.option_strings) & set(names):
                assert action.help and len(action.help) > 20, action.option_strings


def test_non_finite_input_is_reported_by_row_and_column():
    n = 10
    dtheta, dv = np.zeros((n, 3)), np.zeros((n, 3))
    dv[7, 2] = np.nan
    with pytest.raises(ValueError, match=r"^dv_S: contains a non-finite value \(NaN or Inf\) at dv_S\[7, 2\]$"):
        sins.integrate_increments(dtheta, dv, dt=0.005, q0_B_S=np.array([1.0, 0, 0, 0]), V0_B=np.zeros(3),
                                  R0_B=np.array([0.0, 6.4e6, 0.0]))
    q0 = np.array([1.0, 0, 0, np.inf])
    with pytest.raises(ValueError, match=r"^q0_B_S: .* at q0_B_S\[3\]$"):
        sins.integrate_increments(dtheta, np.zeros((n, 3)), dt=0.005, q0_B_S=q0, V0_B=np.zeros(3),
                                  R0_B=np.array([0.0, 6.4e6, 0.0]))
