"""Wall-clock figures of the Python package: benchmarks, not tests (a shared or sanitized CI machine
makes any time bound flaky, so the test suite asserts none).

    PYTHONPATH=python MPLBACKEND=Agg python benchmarks/python/bench_python.py

prints, for each figure, the measured time beside its target:
  * the paper job (seed 1, 30 runs, T0 = 0.005 s, 2 threads, every file written): "seconds, not
    minutes" (issue 6; README "Time": 2.7 s wall on a 2-core machine); target < 60 s;
  * sins.allan_deviation of 10⁷ samples (23 octave τ): target about 1 s on one core (< 3 s).
"""
from __future__ import annotations

import tempfile
import time

import sins


def bench_paper_job() -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        sins.paper.reproduce(out, runs=30, seed=1, threads=2, dt=0.005, progress=False)
        return time.perf_counter() - t0


def bench_allan_ten_million() -> float:
    x = sins.NormalStream(2, 0, "gyro", sins.ErrorTerm.white_noise).fill(10_000_000)
    t0 = time.perf_counter()
    r = sins.allan_deviation(x, 0.005)
    elapsed = time.perf_counter() - t0
    assert len(r.tau) == 23  # m = 1, 2, …, 2^22 ≤ (n − 1)/2
    return elapsed


def main() -> None:
    for name, fn, target in (("paper job, 30 runs", bench_paper_job, 60.0),
                             ("allan_deviation, 1e7 samples", bench_allan_ten_million, 3.0)):
        s = fn()
        print(f"{name:<30} {s:8.2f} s   (target < {target:g} s{'' if s < target else ': MISSED'})")


if __name__ == "__main__":
    main()
