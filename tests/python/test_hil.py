"""sins.hil and ``python -m sins emulate`` (docs/hil.md, issue 29): the sins48 frame bit for bit, the
frames of a realization against the offline corrupted increments after the documented rounding,
each fault kind as the frames it makes, the pacing loop on a fake clock (deadlines k·T exactly, no
drift), the command's bad inputs and a loopback run, and the reference flight loop
(examples/cpp/flight_loop.cpp) compiled and run on a file of frames: every injected fault found
by its frame number, and its solution equal bit for bit to the offline SINS on the same increments.
"""
from __future__ import annotations

import shutil
import socket
import struct
import subprocess
import threading
import zlib
from pathlib import Path

import numpy as np
import pytest

import sins
from sins import hil
from sins.commands import main

ROOT = Path(__file__).resolve().parents[2]
T_NS = 5_000_000  # 200 Hz
N = 400


@pytest.fixture(scope="module")
def truth():
    return sins.launch_vehicle_trajectory(0.005)


@pytest.fixture(scope="module")
def sensors_paper():
    return sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)


@pytest.fixture(scope="module")
def frames(truth, sensors_paper):
    return hil.frames_from_realization(truth, *sensors_paper, seed=7, realization=3, count=N)


# ---- the frame --------------------------------------------------------------------------------
def test_layout_is_the_documented_one():
    f = hil.Frame(0x01020304, 0x1122334455667788, 0xA0B0C0D0, (1, -1, hil.INT32_MAX), (hil.INT32_MIN, 0, 7))
    b = hil.encode_frame(f)
    assert len(b) == hil.FRAME_SIZE == 48
    assert b[:4] == b"ISHL"
    assert b[4:8] == bytes([4, 3, 2, 1])
    assert b[8:16] == bytes.fromhex("8877665544332211")
    assert b[16:20] == bytes.fromhex("d0c0b0a0")
    assert struct.unpack("<3i", b[20:32]) == (1, -1, 2 ** 31 - 1)
    assert struct.unpack("<3i", b[32:44]) == (-(2 ** 31), 0, 7)
    assert struct.unpack("<I", b[44:])[0] == zlib.crc32(b[:44])


def test_round_trip_is_bit_exact(frames):
    rng = np.random.default_rng(1)
    extremes = [hil.Frame(2 ** 32 - 1, 2 ** 64 - 1, 2 ** 32 - 1, (hil.INT32_MIN,) * 3, (hil.INT32_MAX,) * 3),
                hil.Frame(0, 0, 0, (0, 0, 0), (0, 0, 0))]
    randoms = [hil.Frame(int(rng.integers(0, 2 ** 32)), int(rng.integers(0, 2 ** 63)), int(rng.integers(0, 2 ** 32)),
                         tuple(int(x) for x in rng.integers(hil.INT32_MIN, hil.INT32_MAX, 3, endpoint=True)),
                         tuple(int(x) for x in rng.integers(hil.INT32_MIN, hil.INT32_MAX, 3, endpoint=True)))
               for _ in range(500)]
    for f in [*extremes, *randoms, *frames]:
        b = hil.encode_frame(f)
        assert hil.decode_frame(b) == f
        assert hil.encode_frame(hil.decode_frame(b)) == b


def test_decoded_increments_are_the_offline_realization_rounded_to_the_lsb(truth, sensors_paper, frames):
    gyro, accel = sensors_paper
    # The offline realization, independently of sins.hil: sins.corrupt with the same seed/index.
    g = sins.corrupt(truth["dtheta_S"][:N], gyro, 0.005, seed=7, realization=3, sensor="gyro")
    a = sins.corrupt(truth["dv_S"][:N], accel, 0.005, seed=7, realization=3, sensor="accel")
    dth = np.array([hil.decode_frame(hil.encode_frame(f)).dtheta_S for f in frames])
    dv = np.array([hil.decode_frame(hil.encode_frame(f)).dv_S for f in frames])
    assert not np.array_equal(g, truth["dtheta_S"][:N])  # the sensor errors are in
    # exactly the documented rounding: n = floor(x/LSB + 1/2), decoded n·LSB
    np.testing.assert_array_equal(dth, np.floor(g / hil.DTHETA_LSB + 0.5) * hil.DTHETA_LSB)
    np.testing.assert_array_equal(dv, np.floor(a / hil.DV_LSB + 0.5) * hil.DV_LSB)
    assert np.abs(dth - g).max() <= hil.DTHETA_LSB / 2
    assert np.abs(dv - a).max() <= hil.DV_LSB / 2
    assert [f.time_ns for f in frames[:3]] == [T_NS, 2 * T_NS, 3 * T_NS]
    assert [f.counter for f in frames] == list(range(N)) and all(f.status == 0 for f in frames)


def test_saturation_clamps_to_int32_and_sets_the_status_bit():
    dth = np.array([[2.0, -2.0, 0.1]])
    dv = np.array([[0.0, 40.0, -40.0]])
    (f,) = hil.frames_from_increments(dth, dv, [0.0, 0.005])
    assert f.dtheta == (hil.INT32_MAX, hil.INT32_MIN, round(0.1 / hil.DTHETA_LSB))
    assert f.dv == (0, hil.INT32_MAX, hil.INT32_MIN)
    assert f.status == hil.STATUS_DTHETA_SATURATED | hil.STATUS_DV_SATURATED
    # the edge: the largest word still in range is not flagged
    (g,) = hil.frames_from_increments([[hil.INT32_MAX * hil.DTHETA_LSB, 0, 0]], [[0, 0, 0]], [0.0, 0.005])
    assert g.status == 0 and g.dtheta[0] == hil.INT32_MAX


def test_decode_errors_name_size_sync_and_crc(frames):
    b = hil.encode_frame(frames[5])
    with pytest.raises(ValueError, match="size 47 bytes, expected 48"):
        hil.decode_frame(b[:-1])
    with pytest.raises(ValueError, match="size 49 bytes"):
        hil.decode_frame(b + b"\0")
    with pytest.raises(ValueError, match="sync word 0x4C485348"):
        hil.decode_frame(b"H" + b[1:])
    for i in range(4, 48):  # any other byte changed: the CRC
        bad = bytearray(b)
        bad[i] ^= 0x40
        with pytest.raises(ValueError, match="CRC"):
            hil.decode_frame(bytes(bad))
    with pytest.raises(ValueError, match="frame.counter"):
        hil.encode_frame(hil.Frame(-1, 0, 0, (0, 0, 0), (0, 0, 0)))
    with pytest.raises(ValueError, match="frame.dv"):
        hil.encode_frame(hil.Frame(0, 0, 0, (0, 0, 0), (0, 2 ** 31, 0)))
    with pytest.raises(ValueError, match="increments: must be finite"):
        hil.frames_from_increments([[np.nan, 0, 0]], [[0, 0, 0]], [0, 1])


# ---- faults -----------------------------------------------------------------------------------
def _decoded(sends):
    return [hil.decode_frame(s.data) for s in sends]


def test_each_fault_kind_makes_the_frames_it_should(frames):
    clean = hil.schedule(frames, T_NS)
    assert [s.offset_ns for s in clean] == [k * T_NS for k in range(N)]
    assert [s.data for s in clean] == [hil.encode_frame(f) for f in frames]

    drop = hil.schedule(frames, T_NS, [hil.parse_fault("drop@50")])
    counters = [f.counter for f in _decoded(drop)]
    assert len(drop) == N - 1 and counters[49:51] == [49, 51]  # the gap

    dup = hil.schedule(frames, T_NS, [hil.parse_fault("duplicate@60")])
    assert len(dup) == N + 1 and dup[60].data == dup[61].data and dup[60].offset_ns == dup[61].offset_ns
    assert [f.counter for f in _decoded(dup)][59:63] == [59, 60, 60, 61]

    crc = hil.schedule(frames, T_NS, [hil.parse_fault("crc@70")])
    with pytest.raises(ValueError, match="frame 70: CRC"):
        hil.decode_frame(crc[70].data)
    assert crc[70].fault == "crc" and [s.data for s in crc[:70]] == [s.data for s in clean[:70]]

    frz = hil.schedule(frames, T_NS, [hil.parse_fault("freeze@80:5")])
    dec = _decoded(frz)  # every CRC valid
    for k in range(80, 85):
        assert (dec[k].dtheta, dec[k].dv, dec[k].status) == (frames[79].dtheta, frames[79].dv, frames[79].status)
        assert (dec[k].counter, dec[k].time_ns) == (k, frames[k].time_ns) and frz[k].fault == "freeze"
    assert dec[85] == frames[85] and dec[79] == frames[79]

    late = hil.schedule(frames, T_NS, [hil.parse_fault("late@90:0.012")])  # 2.4 periods late
    order = [s.index for s in late]
    assert order[88:94] == [88, 89, 91, 92, 90, 93]
    assert late[order.index(90)].offset_ns == 90 * T_NS + 12_000_000

    by_time = hil.schedule(frames, T_NS, [hil.parse_fault("drop@0.5s")])  # the frame covering t = 0.5 s
    assert 100 not in [s.index for s in by_time] and len(by_time) == N - 1


@pytest.mark.parametrize("text,match", [
    ("bogus@1", "KIND one of drop"), ("drop", "KIND@FRAME"), ("drop@x", "frame number"), ("drop@-1", "frame number"),
    ("drop@1:3", "drop takes no :VALUE"), ("freeze@3:2.5", "whole number"), ("late@3:0", "delay"),
    ("late@-1s", "frame number"),
])
def test_parse_fault_errors_name_the_fault(text, match):
    with pytest.raises(ValueError, match=f"fault: .*{match}"):
        hil.parse_fault(text)


def test_schedule_refuses_faults_outside_or_stacked(frames):
    with pytest.raises(ValueError, match="fault: drop at frame 400 is outside"):
        hil.schedule(frames, T_NS, [hil.parse_fault("drop@400")])
    with pytest.raises(ValueError, match="fault: frame 3 has two faults"):
        hil.schedule(frames, T_NS, [hil.parse_fault("drop@3"), hil.parse_fault("crc@3")])
    with pytest.raises(ValueError, match="freeze needs a frame before"):
        hil.schedule(frames, T_NS, [hil.parse_fault("freeze@0")])


# ---- pacing -----------------------------------------------------------------------------------
@pytest.mark.parametrize("period_ns,overshoot_ns,spin_ns", [(5_000_000, 3_000_000, 200_000),
                                                              (1_000_000, 2_500_000, 0),
                                                              (500_000, 100_000, 200_000)])
def test_pacing_sends_frame_k_at_t0_plus_kT_and_never_drifts(period_ns, overshoot_ns, spin_ns):
    n = 2000
    sends = [hil.Send(k, k * period_ns, struct.pack("<I", k)) for k in range(n)]
    clock, sleep = hil.random_overshoot_clock(seed=3, max_overshoot_ns=overshoot_ns, tick_ns=1_000)
    sink: list[bytes] = []
    sent = hil.pace(sends, sink.append, clock=clock, sleep=sleep, spin_ns=spin_ns, lead_ns=0)
    assert sink == [s.data for s in sends]
    t0 = sent[0].deadline_ns
    assert [s.deadline_ns - t0 for s in sent] == [k * period_ns for k in range(n)]  # exactly k·T
    lateness = np.array([s.sent_ns - s.deadline_ns for s in sent])
    assert lateness.min() >= 0
    # one wake-up's overshoot (plus a clock tick), never a sum of them: bounded over the whole run
    assert lateness.max() <= overshoot_ns + 1_000
    # and no trend: the last 500 frames are no later than the first 500, on average (within a tick)
    assert lateness[-500:].mean() <= lateness[:500].mean() + max(1_000, 0.1 * overshoot_ns)


def test_pacing_stops_when_asked():
    sends = [hil.Send(k, k * 1000, b"x") for k in range(10)]
    clock, sleep = hil.random_overshoot_clock(0, 0)
    sent_box: list[bytes] = []
    sent = hil.pace(sends, sent_box.append, clock, sleep, stop=lambda: len(sent_box) >= 4, lead_ns=0)
    assert len(sent) == 4 and len(sent_box) == 4


# ---- the command ------------------------------------------------------------------------------
def _small_truth(path: Path, dt: float = 0.001, n: int = 60) -> Path:
    rng = np.random.default_rng(5)
    np.savez(path, t=np.arange(n + 1) * dt, dt=dt, dtheta_S=rng.normal(size=(n, 3)) * 1e-4,
             dv_S=rng.normal(size=(n, 3)) * 1e-2)
    return path


def _listener():
    r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    r.bind(("127.0.0.1", 0))
    r.settimeout(1.0)
    return r


def test_emulate_streams_the_realization_over_loopback_and_records_it(tmp_path, capsys):
    tr = _small_truth(tmp_path / "tr.npz")
    rx = _listener()
    got: list[bytes] = []

    def receive():
        try:
            while True:
                got.append(rx.recv(256))
        except socket.timeout:
            pass

    th = threading.Thread(target=receive)
    th.start()
    rc = main(["emulate", "--to", f"127.0.0.1:{rx.getsockname()[1]}", "--rate", "1000", "--truth", str(tr),
               "--imu", "tactical_mems", "--seed", "4", "--realization", "2", "--fault", "drop@10",
               "--fault", "duplicate@20", "--record", str(tmp_path / "rec")])
    th.join()
    rx.close()
    assert rc == 0
    out = capsys.readouterr().out
    assert "60 datagrams (60 frames, 2 faults)" in out  # one dropped, one doubled
    imu = sins.commands.common.sensor_set("tactical_mems", "--imu")
    truth = sins.trajectory.load_npz(tr)
    want = hil.schedule(hil.frames_from_realization(truth, sins.sensors.params_from_state(imu["gyro"]),
                                                    sins.sensors.params_from_state(imu["accel"]), 4, 2),
                        1_000_000, [hil.parse_fault("drop@10"), hil.parse_fault("duplicate@20")])
    assert got == [s.data for s in want]  # loopback: nothing lost, in order
    rows = (tmp_path / "rec.csv").read_text().splitlines()
    assert rows[0] == "frame,counter,deadline_ns,sent_ns,fault,kind" and len(rows) == 61
    cells = [r.split(",") for r in rows[1:]]
    assert [int(c[2]) for c in cells] == [s.offset_ns for s in want]
    assert [c[4] for c in cells if c[4]] == ["duplicate", "duplicate"] and "10" not in [c[0] for c in cells]


def _one_line_exit_2(argv, tmp_path, capsys, name):
    before = sorted(tmp_path.rglob("*"))
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sins emulate: error: ") and name in lines[0], err
    assert sorted(tmp_path.rglob("*")) == before


def test_emulate_refuses_a_rate_the_truth_cannot_supply(tmp_path, capsys):
    tr = _small_truth(tmp_path / "tr.npz")
    _one_line_exit_2(["emulate", "--to", "127.0.0.1:9", "--rate", "200", "--truth", str(tr), "--record",
                      str(tmp_path / "r.csv")], tmp_path, capsys, "--rate: the truth is sampled at 1000 Hz")


def test_emulate_refuses_a_port_in_use(tmp_path, capsys):
    tr = _small_truth(tmp_path / "tr.npz")
    busy = _listener()
    try:
        port = busy.getsockname()[1]
        _one_line_exit_2(["emulate", "--to", "127.0.0.1:9", "--bind", f"127.0.0.1:{port}", "--rate", "1000",
                          "--truth", str(tr), "--record", str(tmp_path / "r.csv")], tmp_path, capsys,
                         f"--bind: cannot use 127.0.0.1:{port}: Address already in use")
    finally:
        busy.close()


def test_emulate_refuses_a_fault_outside_its_truth(tmp_path, capsys):
    tr = _small_truth(tmp_path / "tr.npz")
    _one_line_exit_2(["emulate", "--to", "127.0.0.1:9", "--rate", "1000", "--truth", str(tr), "--fault", "crc@60"],
                     tmp_path, capsys, "--fault: crc at frame 60 is outside the stream's 60 frames")


# ---- the reference flight loop (C++) ----------------------------------------------------------
@pytest.fixture(scope="module")
def flight_loop(tmp_path_factory):
    gxx = shutil.which("g++")
    if gxx is None:
        pytest.skip("g++ not found: the reference flight loop is not compiled")
    exe = tmp_path_factory.mktemp("flight_loop") / "flight_loop"
    r = subprocess.run([gxx, "-std=c++17", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{ROOT / 'include'}",
                        "-isystem", "/usr/include/eigen3", str(ROOT / "examples" / "cpp" / "flight_loop.cpp"),
                        "-o", str(exe)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return exe


def _init_arg(truth) -> str:
    x = [truth["t"][0], *truth["q_B_S"][0], *truth["V_B"][0], *truth["R_B"][0]]
    return ",".join(repr(float(v)) for v in x)


def _run_loop(exe, path, truth, every):
    r = subprocess.run([str(exe), "--file", str(path), "--init", _init_arg(truth), "--every", str(every)],
                       capture_output=True, text=True, timeout=60)
    return r


def test_flight_loop_reports_every_injected_fault_by_frame_number(flight_loop, frames, truth, tmp_path):
    faults = ["drop@50", "duplicate@100", "crc@150", "freeze@200:5", "late@250:0.012", "drop@300"]
    sends = hil.schedule(frames, T_NS, [hil.parse_fault(f) for f in faults])
    path = tmp_path / "frames.bin"
    path.write_bytes(b"".join(s.data for s in sends))
    r = _run_loop(flight_loop, path, truth, 100)
    assert r.returncode == 0, r.stderr
    found = [line.split()[1:3] for line in r.stdout.splitlines() if line.startswith("fault")]
    assert found == [["drop", "frame=50"], ["duplicate", "frame=100"], ["crc", "frame=150"], ["drop", "frame=150"],
                     ["frozen", "frame=200"], ["drop", "frame=250"], ["out_of_order", "frame=250"],
                     ["drop", "frame=300"]]
    summary = r.stdout.splitlines()[-1]
    assert summary == "summary frames=396 held=4 rejected=1 duplicate=1 out_of_order=1 late=0 frozen=1"


def _nav_rows(stdout):
    rows = [line.split()[1:] for line in stdout.splitlines() if line.startswith("nav ")]
    return np.array([int(r[0]) for r in rows]), np.array([[float(x) for x in r[1:]] for r in rows])


def _offline(truth, dth, dv):
    dt = float(T_NS) * 1e-9  # the loop's dt: the tag difference in ns × 1e-9
    return sins.integrate_increments(np.ascontiguousarray(dth), np.ascontiguousarray(dv), dt, truth["q_B_S"][0],
                                     truth["V_B"][0], truth["R_B"][0], t0=float(truth["t"][0]))


def test_flight_loop_solution_equals_the_offline_sins_bit_for_bit(flight_loop, frames, truth, tmp_path):
    path = tmp_path / "clean.bin"
    path.write_bytes(b"".join(hil.encode_frame(f) for f in frames))
    r = _run_loop(flight_loop, path, truth, 2)  # every update (2 coning subsamples)
    assert r.returncode == 0, r.stderr
    k, nav = _nav_rows(r.stdout)
    assert list(k) == list(range(1, N, 2))
    dth = np.array([f.dtheta_S for f in frames])
    dv = np.array([f.dv_S for f in frames])
    off = _offline(truth, dth, dv)
    want = np.column_stack([off["t"][1:], off["R_B"][1:], off["V_B"][1:], off["q_B_S"][1:]])
    np.testing.assert_array_equal(nav, want)


def test_flight_loop_holds_a_dropped_frame_as_documented(flight_loop, frames, truth, tmp_path):
    path = tmp_path / "drop.bin"
    path.write_bytes(b"".join(s.data for s in hil.schedule(frames, T_NS, [hil.parse_fault("drop@51")])))
    r = _run_loop(flight_loop, path, truth, 2)
    assert r.returncode == 0, r.stderr
    _, nav = _nav_rows(r.stdout)
    dth = np.array([f.dtheta_S for f in frames])
    dv = np.array([f.dv_S for f in frames])
    dth[51], dv[51] = dth[50], dv[50]  # the policy: the missing increment is the last good one's
    off = _offline(truth, dth, dv)
    np.testing.assert_array_equal(nav[:, 4:7], off["V_B"][1:])
    np.testing.assert_array_equal(nav[:, 1:4], off["R_B"][1:])


# ---- closing the loop: the returned solution and the errors against the truth -----------------
def test_solution_message_is_the_documented_100_bytes_and_checks_itself():
    sol = hil.Solution(2 ** 32 - 1, 0.1 + 0.2, (1.0, -2.5, 6.4e6), (np.pi, -0.0, 1e-300), (0.5, -0.5, 0.5, -0.5))
    b = hil.encode_solution(sol, "sinsnav100")
    assert len(b) == hil.SOLUTION_SIZE == 100 and b[:4] == b"SHSN"
    assert struct.unpack("<I", b[4:8])[0] == 2 ** 32 - 1
    assert struct.unpack("<11d", b[8:96]) == (0.1 + 0.2, 1.0, -2.5, 6.4e6, np.pi, -0.0, 1e-300, 0.5, -0.5, 0.5, -0.5)
    assert struct.unpack("<I", b[96:])[0] == zlib.crc32(b[:96])
    assert hil.decode_solution(b) == sol
    with pytest.raises(ValueError, match=r"solution: size 99 bytes, expected 100 \(sinsnav100\) or 108"):
        hil.decode_solution(b[:99])
    with pytest.raises(ValueError, match="solution: sync word"):
        hil.decode_solution(b"XXXX" + b[4:])
    with pytest.raises(ValueError, match="solution 4294967295: CRC"):
        hil.decode_solution(b[:10] + bytes([b[10] ^ 1]) + b[11:])


def _solutions_of(off, every, n_steps, fault_counts=None):
    """The Solutions the loop would send every ``every`` (even) steps, from an offline run (one row
    per 2-sample coning update: row r after frame 2r − 1), as sinsnav108 with no fault reported
    (or ``fault_counts[i]`` fault lines, flags not compared, for solution i)."""
    return [hil.Solution(k, float(off["t"][(k + 1) // 2]), tuple(off["R_B"][(k + 1) // 2]),
                         tuple(off["V_B"][(k + 1) // 2]), tuple(off["q_B_S"][(k + 1) // 2]), 0,
                         0 if fault_counts is None else fault_counts[i])
            for i, k in enumerate(range(every - 1, n_steps, every))]


def _run_loop_sending(exe, path, truth, every):
    rx = _listener()
    try:
        r = subprocess.run([str(exe), "--file", str(path), "--init", _init_arg(truth), "--every", str(every),
                            "--send", f"127.0.0.1:{rx.getsockname()[1]}"], capture_output=True, text=True, timeout=60)
        got = []
        rx.settimeout(0.2)
        try:
            while True:
                got.append(rx.recv(2048))
        except socket.timeout:
            pass
    finally:
        rx.close()
    return r, [hil.decode_solution(b) for b in got]


def test_returned_solutions_equal_the_offline_sins_bit_for_bit_and_so_do_their_errors(flight_loop, frames, truth,
                                                                                       tmp_path):
    path = tmp_path / "clean.bin"
    path.write_bytes(b"".join(hil.encode_frame(f) for f in frames))
    r, sols = _run_loop_sending(flight_loop, path, truth, 10)
    assert r.returncode == 0, r.stderr
    dth = np.array([f.dtheta_S for f in frames])
    dv = np.array([f.dv_S for f in frames])
    want = _solutions_of(_offline(truth, dth, dv), 10, N)
    assert sols == want  # every double, bit for bit (dataclass equality of the floats)
    err = hil.loop_errors(sols, truth)
    ref = hil.loop_errors(want, truth)
    for key in ("err_north_m", "err_east_m", "err_down_m", "err_horizontal_m", "err_vertical_m", "err_v_ned",
                "err_rpy_deg", "phi_B_rad"):
        np.testing.assert_array_equal(err[key], ref[key])
    # against the truth, as the replay reports it: the same numbers through sins.compare_reference directly
    assert list(err["counter"]) == list(range(9, N, 10)) and not err["faulted"].any()
    assert 0 < err["err_horizontal_m"].max() < 1.0 and 0 < np.abs(err["phi_B_rad"]).max() < 1e-5


def test_the_fault_column_marks_a_dropped_frame_at_the_next_solution(flight_loop, frames, truth, tmp_path):
    faults = [hil.parse_fault("drop@51"), hil.parse_fault("freeze@200:3")]
    path = tmp_path / "drop.bin"
    path.write_bytes(b"".join(s.data for s in hil.schedule(frames, T_NS, faults)))
    r, sols = _run_loop_sending(flight_loop, path, truth, 10)
    assert r.returncode == 0, r.stderr
    err = hil.loop_errors(sols, truth, faults, T_NS)
    assert list(err["counter"]) == list(range(9, N, 10))  # a held frame is a step: the cadence is kept
    marked = {int(k): (int(n), s) for k, n, s in zip(err["counter"], err["faulted"], err["faults"]) if n}
    assert marked == {59: (1, "drop@51"), 209: (3, "freeze@200 freeze@201 freeze@202")}
    # what the loop itself reported (sinsnav108): the drop at 51, the freeze at its first repeat
    detected = {int(k): (int(n), s) for k, n, s in zip(err["counter"], err["detected"], err["detected_faults"]) if n}
    assert detected == {59: (1, "drop"), 209: (1, "frozen")}
    rows = hil.loop_error_rows(err)
    assert list(rows[0]) == ["t", "counter", "err_north_m", "err_east_m", "err_down_m", "err_horizontal_m",
                             "err_vertical_m", "err_v_n", "err_v_e", "err_v_d", "err_roll_deg", "err_pitch_deg",
                             "err_yaw_deg", "phi_B_x_rad", "phi_B_y_rad", "phi_B_z_rad", "faulted", "faults",
                             "detected", "detected_faults"]
    png = hil.plot_loop_errors(err, tmp_path / "loop.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_loop_errors_refuse_solutions_off_the_truth(truth):
    sol = hil.Solution(5, 123.0, (0.0,) * 3, (0.0,) * 3, (1.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="solutions: counter 5 has t = 123.0"):
        hil.loop_errors([sol], truth)
    with pytest.raises(ValueError, match="solutions: none received"):
        hil.loop_errors([], truth)


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_closed_loop_over_loopback_at_1khz_writes_the_offline_errors(flight_loop, tmp_path, capsys):
    n, every = 300, 10
    truth = sins.launch_vehicle_trajectory(0.001)
    to, back = _free_udp_port(), _free_udp_port()
    loop = subprocess.Popen([str(flight_loop), "--udp", f"127.0.0.1:{to}", "--init", _init_arg(truth), "--every",
                             str(every), "--send", f"127.0.0.1:{back}", "--frames", str(n), "--idle-timeout", "20"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        rc = main(["emulate", "--to", f"127.0.0.1:{to}", "--rate", "1000", "--frames", str(n), "--listen",
                   f"127.0.0.1:{back}", "--errors", str(tmp_path / "err.csv"), "--linger", "0.5"])
        out_loop, err_loop = loop.communicate(timeout=30)
    finally:
        if loop.poll() is None:
            loop.kill()
    assert rc == 0 and loop.returncode == 0, err_loop
    assert "30 solutions received" in capsys.readouterr().out
    assert out_loop.splitlines()[-1].startswith(f"summary frames={n} held=0 rejected=0")
    imu = sins.commands.common.sensor_set("paper_table1", "--imu")
    frames = hil.frames_from_realization(truth, sins.sensors.params_from_state(imu["gyro"]),
                                         sins.sensors.params_from_state(imu["accel"]), 1, 0, count=n)
    dt = 1_000_000 * 1e-9
    off = sins.integrate_increments(np.array([f.dtheta_S for f in frames]), np.array([f.dv_S for f in frames]), dt,
                                    truth["q_B_S"][0], truth["V_B"][0], truth["R_B"][0], t0=float(truth["t"][0]))
    # the loop may find frames late on a loaded host (UDP): its own fault lines before each nav line
    counts, c = [], 0
    for line in out_loop.splitlines():
        c += line.startswith("fault ")
        if line.startswith("nav "):
            counts.append(c)
            c = 0
    want = _solutions_of(off, every, n, counts)
    _, nav = _nav_rows(out_loop)  # the loop's own print (%.17g): bit for bit the offline run
    np.testing.assert_array_equal(nav, [[s.t, *s.R_B, *s.V_B, *s.q_B_S] for s in want])
    rows = (tmp_path / "err.csv").read_text().splitlines()
    expect = hil.loop_error_rows(hil.loop_errors(want, truth))
    assert rows[0].split(",") == list(expect[0])
    cut = [",".join(r.split(",")[:-1]) for r in rows[1:]]  # detected_faults: the flags, not compared
    assert cut == [",".join(f"{v:.10g}" if isinstance(v, float) else str(v) for v in list(r.values())[:-1])
                   for r in expect]
    assert (tmp_path / "err.png").read_bytes()[:4] == b"\x89PNG"


def test_emulate_errors_need_listen_and_listen_needs_a_free_port(tmp_path, capsys):
    tr = _small_truth(tmp_path / "tr.npz")
    _one_line_exit_2(["emulate", "--to", "127.0.0.1:9", "--rate", "1000", "--truth", str(tr), "--errors",
                      str(tmp_path / "e.csv")], tmp_path, capsys, "--errors: needs --listen")
    busy = _listener()
    try:
        port = busy.getsockname()[1]
        _one_line_exit_2(["emulate", "--to", "127.0.0.1:9", "--rate", "1000", "--truth", str(tr), "--listen",
                          f"127.0.0.1:{port}", "--record", str(tmp_path / "r.csv")], tmp_path, capsys,
                         f"--listen: cannot use 127.0.0.1:{port}: Address already in use")
    finally:
        busy.close()
