"""Send-time jitter of the HIL emulator's pacing loop on loopback: a benchmark, not a test (the
figures depend on the machine and its load; docs/hil.md §3 quotes a run with its conditions).

    PYTHONPATH=python python benchmarks/python/hil_jitter.py [--seconds 10] [--rates 200,1000]
        [--pacer cpp [--pacer-exe PATH] [--cpp-spin-us 200,0] [--fifo PRIO]]

For each rate it streams sins48 frames of a synthetic truth with :func:`sins.hil.pace` (the real
monotonic clock, the default spin of 200 µs) to a receiver in another process on 127.0.0.1, and
prints the lateness of each send after its deadline (p50, p99, max [µs]), the spread of the
intervals between sends against the period, and the frames lost (sent − received).

``--pacer cpp``: at each rate the Python pacer runs first (the same-run baseline: the machine is
shared), then the C++ pacer (examples/cpp/imu_emulator.cpp through :func:`sins.hil.pace_cpp`;
``--pacer-exe``, default sins_example_imu_emulator on the PATH) once per ``--cpp-spin-us`` value,
on the same schedule and receiver.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from sins import hil

RECEIVER = r"""
import socket, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
s.bind(("127.0.0.1", 0))
print(s.getsockname()[1], flush=True)
s.settimeout(float(sys.argv[1]))
n = 0
try:
    while True:
        s.recv(256)
        n += 1
        s.settimeout(1.0)
except socket.timeout:
    pass
print(n, flush=True)
"""


def one_rate(rate: float, seconds: float, exe: str | None = None, spin_us: int = 200, fifo: int | None = None) -> dict:
    """One run at ``rate``: the Python pacer, or with ``exe`` the C++ one at ``spin_us`` (and ``fifo``)."""
    n = int(round(rate * seconds))
    dt = 1.0 / rate
    rng = np.random.default_rng(1)
    frames = hil.frames_from_increments(rng.normal(size=(n, 3)) * 1e-5, rng.normal(size=(n, 3)) * 1e-3,
                                        np.arange(n + 1) * dt)
    sends = hil.schedule(frames, hil.frame_period_ns(dt))
    rx = subprocess.Popen([sys.executable, "-c", RECEIVER, "30"], stdout=subprocess.PIPE, text=True)
    port = int(rx.stdout.readline())
    sock = hil.udp_sender("127.0.0.1", port)
    try:
        if exe is None:
            sent = hil.pace(sends, sock.send, spin_ns=spin_us * 1000)
        else:
            with tempfile.TemporaryDirectory(prefix="hil-jitter-") as work:
                sent = hil.pace_cpp(sends, sock, exe, work, spin_ns=spin_us * 1000, fifo=fifo)
    finally:
        sock.close()
    received = int(rx.stdout.readline())
    rx.wait()
    late_us = np.array([s.sent_ns - s.deadline_ns for s in sent]) * 1e-3
    gaps_us = np.diff([s.sent_ns for s in sent]) * 1e-3 - dt * 1e6
    return {"pacer": "python" if exe is None else f"C++, spin {spin_us} µs" + (f", SCHED_FIFO {fifo}" if fifo else ""),
            "rate": rate, "frames": n, "p50": np.percentile(late_us, 50), "p99": np.percentile(late_us, 99),
            "max": late_us.max(), "gap_p99": np.percentile(np.abs(gaps_us), 99), "lost": n - received}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rates", default="200,1000")
    ap.add_argument("--pacer", choices=("python", "cpp"), default="python")
    ap.add_argument("--pacer-exe", default=None)
    ap.add_argument("--cpp-spin-us", default="200,0")
    ap.add_argument("--fifo", type=int, default=None)
    a = ap.parse_args()
    runs: list[tuple[str | None, int]] = [(None, 200)]
    if a.pacer == "cpp":
        exe = a.pacer_exe or shutil.which(hil.PACER_EXE)
        if exe is None:
            ap.error(f"--pacer-exe: {hil.PACER_EXE} is not on the PATH")
        runs += [(exe, int(s)) for s in a.cpp_spin_us.split(",")]
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.2f} at start, {a.seconds:g} s per rate and pacer, loopback")
    print("| pacer | rate [Hz] | frames | late p50 [µs] | late p99 [µs] | late max [µs] | |interval − T| p99 [µs] | lost |")
    print("|---|---|---|---|---|---|---|---|")
    for r in (float(x) for x in a.rates.split(",")):
        for exe, spin in runs:
            t0 = time.perf_counter()
            m = one_rate(r, a.seconds, exe, spin, a.fifo if exe is not None else None)
            print(f"| {m['pacer']} | {m['rate']:g} | {m['frames']} | {m['p50']:.2f} | {m['p99']:.2f} | {m['max']:.0f} | "
                  f"{m['gap_p99']:.1f} | {m['lost']} |", flush=True)
            assert time.perf_counter() - t0 < a.seconds + 60
    print(f"# load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
