"""Sampling statistics for Monte Carlo error tables: RMS confidence intervals and pooled statistics.

The chi-square functions are the C++ ones (``include/sins/analysis/distributions.hpp``, bound as
``sins._core.chi2_cdf``, ``chi2_sf``, ``chi2_quantile``, elementwise over arrays) — one
implementation, tested against mpmath in tests/python/test_distributions.py (quantile relative
error ≤ 3e-14 for p ∈ [1e-12, 1 − 1e-12], dof ∈ [1, 1e6]). Non-integer degrees of freedom are
accepted (needed for the Satterthwaite effective dof below).

Statistics of a 3-vector error δx over ``n`` realizations at one time (all zero-mean terms):

- per-axis pooled RMS  ``sqrt(tr M / 3)``, with M = (1/n)·Σ δx δxᵀ the second-moment matrix;
- 3-D RMS              ``sqrt(tr M)`` (= √3 × the pooled per-axis RMS, exactly);
- pooled sample std    ``sqrt(tr S / 3)``, S the sample covariance (ddof = 1).

Both traces are invariant under a rotation of the frame, so these pooled numbers are the same in
the base frame B and the body frame S. For Gaussian δx ~ N(0, Σ), n·tr M is distributed as
Σ_i λ_i·χ²_n (λ_i the eigenvalues of Σ), which is a scaled χ²_{3n} only when the axes are
independent with equal variance. We use Satterthwaite's (1946) effective degrees of freedom,
``dof = n·(tr Σ)² / tr(Σ²)`` (between n and 3n), with Σ replaced by its estimate; for the
sample covariance n → n − 1.
"""
from __future__ import annotations

import math

import numpy as np

from ._core import chi2_cdf, chi2_quantile, chi2_sf

__all__ = [
    "chi2_cdf",
    "chi2_sf",
    "chi2_quantile",
    "rms_interval",
    "effective_dof",
    "vector_error_statistics",
]


def rms_interval(sigma, dof, level: float = 0.95):
    """Two-sided ``level`` confidence interval (lo, hi) on σ for an RMS estimate from ``dof`` squared samples.

    dof·σ̂²/σ² ~ χ²_dof, so σ ∈ [σ̂·sqrt(dof/χ²_{(1+L)/2}), σ̂·sqrt(dof/χ²_{(1−L)/2})].
    (Per-axis RMS about zero from n runs: dof = n; sample std: dof = n − 1; pooled or 3-D RMS:
    use :func:`effective_dof`; of independent equal axes: 3n.)

    ``sigma`` (≥ 0) and ``dof`` (> 0, real) are scalars or arrays, broadcast against each other;
    the result is a pair of floats for scalar inputs, of arrays otherwise.
    """
    if not (isinstance(level, (int, float, np.floating)) and 0.0 < float(level) < 1.0):
        raise ValueError(f"level: must lie in (0, 1), got {level!r}")
    try:
        s = np.asarray(sigma, dtype=float)
        d = np.asarray(dof, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"sigma, dof: expected numbers or arrays, got {type(sigma).__name__}, {type(dof).__name__}") from None
    if not np.all(np.isfinite(s) & (s >= 0.0)):
        raise ValueError(f"sigma: must be finite and >= 0, got {sigma!r}")
    if not np.all(np.isfinite(d) & (d > 0.0)):
        raise ValueError(f"dof: must be finite and > 0, got {dof!r}")
    level = float(level)
    # The quantiles once per distinct dof (a curve's dof is often one value for all its times).
    d_unique, where = np.unique(d, return_inverse=True)
    upper_q = np.reshape(chi2_quantile(0.5 * (1.0 + level), d_unique)[where], d.shape)
    lower_q = np.reshape(chi2_quantile(0.5 * (1.0 - level), d_unique)[where], d.shape)
    lo, hi = s * np.sqrt(d / upper_q), s * np.sqrt(d / lower_q)
    if lo.ndim == 0:
        return float(lo), float(hi)
    return lo, hi


def effective_dof(second_moment: np.ndarray, n: float) -> np.ndarray:
    """Satterthwaite effective dof ``n·(tr M)²/tr(M²)`` of a pooled 3-axis estimate.

    ``second_moment``: (..., 3, 3) symmetric matrices; ``n``: samples (runs, or runs − 1 for a
    sample covariance). Where tr M = 0 (an error that is identically zero) the result is 3·n.
    """
    m = np.asarray(second_moment, dtype=float)
    tr = np.trace(m, axis1=-2, axis2=-1)
    tr2 = np.einsum("...ij,...ji->...", m, m)
    with np.errstate(invalid="ignore", divide="ignore"):
        dof = np.where(tr2 > 0.0, n * tr * tr / np.where(tr2 > 0.0, tr2, 1.0), 3.0 * n)
    return np.clip(dof, n, 3.0 * n)  # mathematically in [n, 3n]; clip round-off


def vector_error_statistics(runs_x: np.ndarray, level: float = 0.95) -> dict[str, np.ndarray]:
    """Pooled statistics of a 3-vector error over realizations, at every output time.

    Parameters
    ----------
    runs_x : ndarray, shape (runs, n_out, 3)
        The error of each realization (any unit; the results carry it).
    level : float
        Confidence level of the intervals.

    Returns
    -------
    dict of ndarray, each shape (n_out,)
        ``rms_axis`` (pooled per-axis RMS about zero), ``rms3d``, ``std`` (pooled sample std,
        ddof = 1), ``dof_rms``, ``dof_std`` (Satterthwaite), and the interval bounds
        ``rms_axis_lo/hi``, ``rms3d_lo/hi``, ``std_lo/hi``.
    """
    x = np.asarray(runs_x, dtype=float)
    if x.ndim != 3 or x.shape[2] != 3:
        raise ValueError(f"runs_x: expected shape (runs, n_out, 3), got {x.shape}")
    n = x.shape[0]
    if n < 2:
        raise ValueError(f"runs_x: need at least 2 realizations for a sample std, got {n}")
    m2 = np.einsum("rki,rkj->kij", x, x) / n
    xc = x - x.mean(axis=0, keepdims=True)
    cov = np.einsum("rki,rkj->kij", xc, xc) / (n - 1)
    tr_m = np.trace(m2, axis1=1, axis2=2)
    tr_c = np.trace(cov, axis1=1, axis2=2)
    out: dict[str, np.ndarray] = {
        "rms_axis": np.sqrt(tr_m / 3.0),
        "rms3d": np.sqrt(tr_m),
        "std": np.sqrt(tr_c / 3.0),
        "dof_rms": effective_dof(m2, n),
        "dof_std": effective_dof(cov, n - 1),
    }
    for key, dof_key in (("rms_axis", "dof_rms"), ("std", "dof_std")):
        out[key + "_lo"], out[key + "_hi"] = rms_interval(out[key], out[dof_key], level)
    out["rms3d_lo"] = math.sqrt(3.0) * out["rms_axis_lo"]
    out["rms3d_hi"] = math.sqrt(3.0) * out["rms_axis_hi"]
    return out
