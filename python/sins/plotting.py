"""Drawing primitives shared by every figure of the package (foundation layer: imports only
:mod:`sins.io`; matplotlib is imported by the callers, on first use).

- :func:`minmax_indices` — min/max decimation of long curves (every peak kept), switched off by
  ``SINS_FIGURE_DECIMATION=0`` (:func:`decimation_enabled`);
- :func:`line`, :func:`band` — ``ax.plot`` / ``ax.fill_between`` of a decimated curve;
- :func:`png_bytes` — a figure as PNG bytes, deflated at :data:`sins.io.PNG_COMPRESS_LEVEL`.

What is drawn lives with the data: the trajectory overview in :mod:`sins.trajectory`, the paper
job's figures in :mod:`sins.figures`.
"""
from __future__ import annotations

import os
from typing import Any

import numpy as np

from .io import png_kwargs

__all__ = ["MAX_CURVE_POINTS", "decimation_enabled", "minmax_indices", "line", "band", "png_bytes"]

#: Most points a curve is drawn with. A panel is at most ~1500 px wide, so 2 000 (min, max) pairs
#: draw every pixel column's range; longer curves are min/max-decimated (:func:`minmax_indices`).
MAX_CURVE_POINTS = 4000
#: "0" draws every sample (no decimation): the reference path of the tests.
DECIMATION_ENV = "SINS_FIGURE_DECIMATION"


def decimation_enabled() -> bool:
    """False when ``SINS_FIGURE_DECIMATION=0`` (ValueError for a value other than 0 or 1)."""
    env = os.environ.get(DECIMATION_ENV, "").strip()
    if env not in ("", "0", "1"):
        raise ValueError(f"{DECIMATION_ENV}: expected 0 or 1, got {env!r}")
    return env != "0"


def minmax_indices(*series: np.ndarray, max_points: int = MAX_CURVE_POINTS) -> np.ndarray:
    """Indices (increasing) of the samples to draw of one or more curves of the same length n:
    every index when n ≤ ``max_points`` (or decimation is off), else the first, the last, and in
    each of max_points // 2 − 1 consecutive buckets the index of each series' minimum and maximum,
    so that no peak is lost: max and min (hence max |y|) of the drawn samples are exactly those of
    the full series. At most ``max_points`` indices per series."""
    n = len(series[0])
    if n <= max_points or not decimation_enabled():
        return np.arange(n)
    size = -(-n // max(1, max_points // 2 - 1))   # bucket length: ceil(n / the most buckets)
    buckets = -(-n // size)                        # so that only the last bucket is padded
    base = np.arange(buckets) * size
    keep = [np.array([0, n - 1])]
    for y in series:
        y = np.asarray(y, dtype=float)
        if len(y) != n:
            raise ValueError(f"series: lengths differ ({len(y)} vs {n})")
        padded = np.concatenate([y, np.full(buckets * size - n, y[-1])]).reshape(buckets, size)  # pad: the last value
        keep += [np.minimum(base + np.argmin(padded, axis=1), n - 1),
                 np.minimum(base + np.argmax(padded, axis=1), n - 1)]
    return np.unique(np.concatenate(keep))


def line(ax: Any, t: np.ndarray, y: np.ndarray, *args: Any, **kw: Any) -> Any:
    """``ax.plot(t, y)`` of a long curve min/max-decimated (:func:`minmax_indices`)."""
    i = minmax_indices(y)
    return ax.plot(t[i], y[i], *args, **kw)


def band(ax: Any, t: np.ndarray, lo: np.ndarray, hi: np.ndarray, **kw: Any) -> Any:
    """``ax.fill_between(t, lo, hi)`` decimated at the minima and maxima of both edges."""
    i = minmax_indices(lo, hi)
    return ax.fill_between(t[i], lo[i], hi[i], **kw)


def png_bytes(fig: Any, **kw: Any) -> bytes:
    """The figure as PNG bytes (written to disk by the caller, atomically: sins.io.atomic_write),
    deflated at sins.io.PNG_COMPRESS_LEVEL."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", **png_kwargs(kw))
    return buf.getvalue()
