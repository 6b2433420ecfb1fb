"""Closed-loop ascent realizations per second beside the open-loop Monte Carlo's, measured in the
same run on the same scenario and step: a benchmark, not a test (no time bound is asserted).

    PYTHONPATH=python MPLBACKEND=Agg python benchmarks/python/closed_loop_rate.py [--runs 64] [--dt 0.02] [--threads 0]

The closed loop (sins.closed_loop.run_closed_loop) flies its own truth per realization: the launch
vehicle's dynamics, the guidance re-solved every second and the attitude loop, besides the
sensors and the SINS that the open-loop Monte Carlo (sins.monte_carlo along one shared truth) runs.
Both are timed around the whole call, the faster of two tries each (the first call of a process
pays its warm-up); the closed loop's time includes its open-loop solve and its nominal run (also
printed without them, from a 2-run call), the open loop's excludes the truth it is given (its time
is printed apart).
"""
from __future__ import annotations

import argparse
import os
import time

import sins
from sins import closed_loop


def best_of(fn, tries: int = 2) -> float:
    best = float("inf")
    for _ in range(tries):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--terms", default="accel.bias")
    a = ap.parse_args()
    t0 = time.perf_counter()
    truth = sins.launch_vehicle_trajectory(dt=a.dt)
    t_truth = time.perf_counter() - t0
    t_closed = best_of(lambda: closed_loop.run_closed_loop(a.terms, runs=a.runs, dt=a.dt, threads=a.threads,
                                                           progress=False, trajectory_every=0.0))
    t_fixed = best_of(lambda: closed_loop.run_closed_loop(a.terms, runs=2, dt=a.dt, threads=1, block_size=1,
                                                          progress=False, trajectory_every=0.0))
    t_open = best_of(lambda: sins.monte_carlo(truth, terms=a.terms, runs=a.runs, threads=a.threads,
                                              output_every=float(truth["t"][-1]), progress=False))
    threads = a.threads or os.cpu_count()
    print(f"{a.runs} realizations of {a.terms} at dt = {a.dt:g} s on {threads} thread(s):")
    print(f"  closed loop  {a.runs / t_closed:9.1f} realizations/s  ({t_closed:.3f} s)")
    per = (t_closed - t_fixed * (1.0 - 2.0 / a.runs)) / a.runs  # the 2-run call: the fixed part + 2 realizations
    print(f"  closed loop  {1.0 / per:9.1f} realizations/s  without its fixed part (open-loop solve, nominal run: "
          f"≈ {t_fixed - 2 * per:.3f} s, from a 2-run call of {t_fixed:.3f} s)")
    print(f"  open loop    {a.runs / t_open:9.1f} realizations/s  ({t_open:.3f} s; its truth solved once in "
          f"{t_truth:.3f} s)")
    print(f"  ratio        {t_closed / t_open:9.2f}× the open loop's time per realization")


if __name__ == "__main__":
    main()
