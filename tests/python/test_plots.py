"""Min/max decimation of long curves in the figures (sins.plots.minmax_indices): every peak is kept.

The reference is always the full series (every sample, or the figure drawn with
SINS_FIGURE_DECIMATION=0), never the decimated one.
"""
from __future__ import annotations

import numpy as np
import pytest

from sins import figures as plots
from sins import plotting, trajectory


def _spiky(n: int, seed: int) -> np.ndarray:
    """A smooth curve with isolated one-sample spikes of both signs (what stride decimation loses)."""
    rng = np.random.default_rng(seed)
    y = np.sin(np.linspace(0.0, 7.0, n)) + 1e-3 * rng.standard_normal(n)
    for k, v in zip(rng.integers(1, n - 1, 5), (9.0, -11.0, 7.5, -3.0, 12.5)):
        y[k] = v
    return y


def test_minmax_indices_keep_every_extreme():
    n = 100_003  # not a multiple of the bucket count: the last bucket is padded
    y, z = _spiky(n, 1), _spiky(n, 2)
    i = plots.minmax_indices(y)
    assert i[0] == 0 and i[-1] == n - 1
    assert np.all(np.diff(i) > 0)                      # increasing, no repeats: a curve in order
    assert len(i) <= plots.MAX_CURVE_POINTS
    # Exact (copies of samples): the drawn series has the full series' max, min and max |y|.
    assert y[i].max() == y.max() and y[i].min() == y.min()
    assert np.max(np.abs(y[i])) == np.max(np.abs(y))
    # Several series (a band's two edges): each one's extremes, at most max_points per series.
    j = plots.minmax_indices(y, z, max_points=1000)
    assert len(j) <= 2 * 1000
    for s in (y, z):
        assert s[j].max() == s.max() and s[j].min() == s.min()
    # No stretch of the curve is skipped: each of the ≥ max_points/2 − 1 buckets of equal length
    # contributes its own samples, so two drawn samples are never more than two bucket lengths apart.
    width = -(-n // (plots.MAX_CURVE_POINTS // 2 - 1))
    assert np.max(np.diff(i)) <= 2 * width


def test_minmax_indices_short_or_disabled(monkeypatch):
    y = _spiky(plots.MAX_CURVE_POINTS, 3)
    assert np.array_equal(plots.minmax_indices(y), np.arange(y.size))  # short: every sample
    long = _spiky(50_000, 4)
    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "0")
    assert np.array_equal(plots.minmax_indices(long), np.arange(long.size))
    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "2")
    with pytest.raises(ValueError, match="SINS_FIGURE_DECIMATION"):
        plots.minmax_indices(long)
    with pytest.raises(ValueError, match="series"):
        monkeypatch.setenv("SINS_FIGURE_DECIMATION", "1")
        plots.minmax_indices(long, long[:-1])


def _truth(n: int) -> dict:
    """A synthetic truth of n samples with one-sample spikes in the body rates and specific force."""
    t = np.linspace(0.0, 500.0, n)
    r = 6378137.0 + 360e3 * (t / 500.0) ** 2
    ang = t / 5000.0
    R = np.stack([r * np.sin(ang), r * np.cos(ang), 10.0 * np.sin(t)], axis=1)
    V = np.gradient(R, t, axis=0)
    f = np.stack([_spiky(n, 5) + 20.0, 0.1 * _spiky(n, 6), 0.1 * _spiky(n, 7)], axis=1)
    w = np.stack([0.01 * _spiky(n, 8), 0.01 * _spiky(n, 9), 0.01 * _spiky(n, 10)], axis=1)
    euler = np.stack([1.5 - t / 400.0, 0.01 * _spiky(n, 11), np.zeros(n)], axis=1)
    return {"t": t, "R_B": R, "V_B": V, "f_S": f, "omega_S": w, "euler": euler}


def _lines(fig) -> list[np.ndarray]:
    return [np.asarray(ln.get_ydata(), dtype=float) for ax in fig.axes for ln in ax.get_lines()]


def test_trajectory_overview_keeps_every_curve_extreme(monkeypatch):
    import matplotlib.pyplot as plt

    traj = _truth(60_001)
    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "0")
    full = _lines(trajectory.plot_trajectory(traj))
    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "1")
    fig = trajectory.plot_trajectory(traj)
    drawn = _lines(fig)
    plt.close("all")
    assert len(drawn) == len(full) >= 10
    for d, f in zip(drawn, full):
        assert f.size == 60_001 and d.size <= plots.MAX_CURVE_POINTS
        assert np.max(np.abs(d)) == np.max(np.abs(f))      # exact: the peaks are drawn
        assert d.max() == f.max() and d.min() == f.min()


def test_paper_figures_keep_every_curve_and_band_extreme(monkeypatch):
    from types import SimpleNamespace

    from matplotlib.collections import PolyCollection

    n = 20_001  # e.g. --output-every 0.025
    t = np.linspace(0.0, 500.0, n)
    ideal = {q: np.stack([_spiky(n, 20 + 3 * k + i) for i in range(3)], axis=1)
             for k, q in enumerate(("R", "V", "theta"))}
    runs = np.stack([np.stack([_spiky(n, 40 + 3 * r + i) for i in range(3)], axis=1) for r in range(4)])
    rms = np.abs(_spiky(n, 60)) + 0.1
    st = {"rms_axis": rms, "rms_axis_lo": 0.8 * rms - 0.05 * np.abs(_spiky(n, 61)),
          "rms_axis_hi": 1.3 * rms + 0.05 * np.abs(_spiky(n, 62))}
    eq12 = {"t": t, "runs_phi_B": runs, "stats": st, "expected": 0.5 * rms, "sigma_wn": 0.0041, "T0": 0.005}
    job = SimpleNamespace(t=t, ideal=ideal, params={}, eq12=eq12)

    def draw():
        figs = (plots.figure_ideal(job), plots.figure_eq12(job))
        lines = [y for fig in figs for y in _lines(fig)]
        bands = [np.concatenate([p.vertices[:, 1] for p in c.get_paths()])
                 for fig in figs for ax in fig.axes for c in ax.collections if isinstance(c, PolyCollection)]
        return lines, bands

    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "0")
    full_lines, full_bands = draw()
    monkeypatch.setenv("SINS_FIGURE_DECIMATION", "1")
    lines, bands = draw()
    assert len(lines) == len(full_lines) >= 9 and len(bands) == len(full_bands) == 1
    for d, f in zip(lines, full_lines):
        assert f.size == n and d.size <= plots.MAX_CURVE_POINTS
        assert d.max() == f.max() and d.min() == f.min()
    # The band's outline: both edges' extremes (the polygon's vertices are the edges' samples).
    assert bands[0].size < full_bands[0].size
    assert bands[0].max() == full_bands[0].max() and bands[0].min() == full_bands[0].min()


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except OSError:
        return False
    try:  # a zombie (ended, not yet reaped by its parent) counts as ended
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def _ended(pids: list[int], timeout: float = 60.0) -> bool:
    """True once no pid is alive (a SIGTERMed process takes a moment to exit); False at timeout.
    The timeout only turns a process that never ends into a failure instead of a hang: the exit
    takes milliseconds, so no load or sanitizer comes near it (not a timing assertion)."""
    import time

    t_end = time.monotonic() + timeout
    while any(_alive(p) for p in pids):
        if time.monotonic() > t_end:
            return False
        time.sleep(0.02)
    return True


@pytest.mark.skipif("fork" not in __import__("multiprocessing").get_all_start_methods(), reason="needs fork")
def test_figure_pool_error_and_shutdown(tmp_path):
    # A worker's error reaches the caller's wait(), with nothing written; close() ends every worker.
    pool = plots.FigurePool(2)
    pool.submit("no such figure", "x.png", None)
    with pytest.raises(KeyError):
        pool.wait(tmp_path)
    assert list(tmp_path.iterdir()) == []
    server = pool._server
    pool.close()
    pids = pool._pids  # the siblings' pids: read by wait() or, if the error came first, by close()
    assert not server.is_alive() and pids and _ended(pids)
    # Closed while busy (an error elsewhere in the job): the workers are stopped, not left running.
    # Gate, not a sleep: wait for the first worker's message that it has forked its sibling (sent
    # before it takes a task), so that close() meets every worker process alive with figures
    # queued and not waited for (its "busy" branch: terminate and SIGTERM).
    pool = plots.FigurePool(2)
    traj = _truth(60_001)
    for k in range(4):
        pool.submit("trajectory", f"t{k}.png", traj=traj)
    while not pool._pids:
        tid, payload, _exc = pool._results.get(timeout=60.0)  # a hang guard only (the fork takes ms)
        if tid == "pids":
            pool._pids = list(payload)
    assert pool._server.is_alive() and all(_alive(p) for p in pool._pids)
    server = pool._server
    pool.close()
    assert not server.is_alive() and pool._pids and _ended(pool._pids)
    assert list(tmp_path.iterdir()) == []


def _png_idat_flevel(png: bytes) -> int:
    """FLEVEL of the zlib stream in a PNG's first IDAT chunk (RFC 1950: bits 6-7 of its second byte;
    0 = the fastest levels 0-1, 2 = the default level 6)."""
    import struct

    pos = 8  # after the PNG signature: chunks of length, type, data, CRC
    while pos < len(png):
        (length,) = struct.unpack(">I", png[pos:pos + 4])
        if png[pos + 4:pos + 8] == b"IDAT":
            return png[pos + 9] >> 6
        pos += 12 + length
    raise AssertionError("no IDAT chunk")


def test_pngs_are_deflated_fast_with_the_same_pixels(tmp_path):
    # Every PNG the package writes goes through io.save_figure or plotting.png_bytes, which ask Pillow for
    # zlib level io.PNG_COMPRESS_LEVEL (1) instead of its default 6: the zlib header of the image
    # data says so (FLEVEL 0, where level 6 writes 2), and the decoded pixels equal those of a
    # default-level save of the same figure (PNG is lossless).
    import io

    from matplotlib.figure import Figure
    from PIL import Image

    from sins import io as cli

    fig = Figure(figsize=(3, 2), dpi=80)
    ax = fig.subplots()
    ax.plot(np.arange(50.0), np.sin(np.arange(50.0) / 7.0), label="x_B")
    ax.set_title("σ(t)")
    ax.legend()
    ref = io.BytesIO()
    fig.savefig(ref, format="png")
    fast = plotting.png_bytes(fig)
    cli.save_figure(fig, tmp_path / "f.png")
    via_file = (tmp_path / "f.png").read_bytes()
    buf = io.BytesIO()
    cli.save_figure(fig, buf)
    assert _png_idat_flevel(ref.getvalue()) == 2
    want = np.asarray(Image.open(io.BytesIO(ref.getvalue())))
    for png in (fast, via_file, buf.getvalue()):
        assert _png_idat_flevel(png) == 0
        assert np.array_equal(np.asarray(Image.open(io.BytesIO(png))), want)
    # A caller's own level wins.
    slow = plotting.png_bytes(fig, pil_kwargs={"compress_level": 9})
    assert _png_idat_flevel(slow) == 3
