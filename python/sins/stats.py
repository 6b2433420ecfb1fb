"""Sampling statistics for Monte Carlo error tables: chi-square quantiles and RMS intervals.

numpy/stdlib only (no scipy). The chi-square CDF is the regularised lower incomplete gamma
function P(k/2, x/2), evaluated by its power series for x < a + 1 and by the Legendre continued
fraction (modified Lentz) otherwise (Abramowitz & Stegun 6.5.29 and 6.5.31; the same split as
Numerical Recipes §6.2); both converge to double precision. Quantiles invert the CDF by
bisection to a relative width of 1e-13, so they are accurate to ~1e-12, not an approximation
like Wilson–Hilferty (whose error is ~1e-3 at 30 degrees of freedom). Non-integer degrees of
freedom are accepted (needed for the Satterthwaite effective dof below).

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

import functools
import math

import numpy as np

__all__ = [
    "chi2_cdf",
    "chi2_ppf",
    "rms_interval",
    "effective_dof",
    "vector_error_statistics",
]

_EPS = 1e-15
_MAX_ITER = 10_000


def _gamma_p(a: float, x: float) -> float:
    """Regularised lower incomplete gamma P(a, x) for a > 0, x ≥ 0."""
    if x <= 0.0:
        return 0.0
    log_prefactor = a * math.log(x) - x - math.lgamma(a)
    if x < a + 1.0:
        # Series: P = e^{-x} x^a / Γ(a+1) · Σ_{n≥0} x^n / ((a+1)…(a+n))   (A&S 6.5.29)
        term = 1.0 / a
        total = term
        ap = a
        for _ in range(_MAX_ITER):
            ap += 1.0
            term *= x / ap
            total += term
            if abs(term) < abs(total) * _EPS:
                break
        return min(1.0, total * math.exp(log_prefactor))
    # Continued fraction for Q = 1 − P (A&S 6.5.31), modified Lentz.
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    d = 1.0 / b
    h = d
    for i in range(1, _MAX_ITER):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < _EPS:
            break
    return max(0.0, 1.0 - math.exp(log_prefactor) * h)


def _check_dof(dof: float) -> float:
    dof = float(dof)
    if not (math.isfinite(dof) and dof > 0.0):
        raise ValueError(f"dof: must be a finite number > 0, got {dof!r}")
    return dof


def chi2_cdf(x: float, dof: float) -> float:
    """CDF of the chi-square distribution with ``dof`` (> 0, real) degrees of freedom at ``x``."""
    dof = _check_dof(dof)
    x = float(x)
    if not math.isfinite(x) and x > 0:
        return 1.0
    return _gamma_p(0.5 * dof, 0.5 * x) if x > 0.0 else 0.0


def chi2_ppf(p: float, dof: float) -> float:
    """Quantile x with chi2_cdf(x, dof) = p, for 0 < p < 1 (bisection, relative width 1e-13)."""
    dof = _check_dof(dof)
    p = float(p)
    if not (0.0 < p < 1.0):
        raise ValueError(f"p: must lie in (0, 1), got {p!r}")
    lo, hi = 0.0, max(1.0, dof)
    while chi2_cdf(hi, dof) < p:
        lo, hi = hi, 2.0 * hi
    for _ in range(400):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


def rms_interval(sigma: float, dof: float, level: float = 0.95) -> tuple[float, float]:
    """Two-sided ``level`` confidence interval on σ for an RMS estimate from ``dof`` squared samples.

    dof·σ̂²/σ² ~ χ²_dof, so σ ∈ [σ̂·sqrt(dof/χ²_{(1+L)/2}), σ̂·sqrt(dof/χ²_{(1−L)/2})].
    (Per-axis RMS about zero from n runs: dof = n; sample std: dof = n − 1; pooled or 3-D RMS:
    use :func:`effective_dof`.)
    """
    sigma = float(sigma)
    if not (math.isfinite(sigma) and sigma >= 0.0):
        raise ValueError(f"sigma: must be finite and >= 0, got {sigma!r}")
    if not (0.0 < level < 1.0):
        raise ValueError(f"level: must lie in (0, 1), got {level!r}")
    dof = _check_dof(dof)
    upper_q = chi2_ppf(0.5 * (1.0 + level), dof)
    lower_q = chi2_ppf(0.5 * (1.0 - level), dof)
    return sigma * math.sqrt(dof / upper_q), sigma * math.sqrt(dof / lower_q)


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


@functools.lru_cache(maxsize=32)
def _relative_interval_table(n_eff: float, level: float) -> tuple[np.ndarray, np.ndarray]:
    """rms_interval(1, dof) on 129 points of dof ∈ [n_eff, 3·n_eff] (the range of the effective dof).

    The relative interval is smooth in dof; linear interpolation on this grid is accurate to
    < 1e-5 relative (tested). Cached: it depends only on (n_eff, level).
    """
    grid = np.linspace(n_eff, 3.0 * n_eff, 129)
    rel = np.array([rms_interval(1.0, d, level) for d in grid])
    grid.setflags(write=False)
    rel.setflags(write=False)
    return grid, rel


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
    for key, dof_key, n_eff in (("rms_axis", "dof_rms", n), ("std", "dof_std", n - 1)):
        grid, rel = _relative_interval_table(float(n_eff), float(level))
        out[key + "_lo"] = out[key] * np.interp(out[dof_key], grid, rel[:, 0])
        out[key + "_hi"] = out[key] * np.interp(out[dof_key], grid, rel[:, 1])
    out["rms3d_lo"] = math.sqrt(3.0) * out["rms_axis_lo"]
    out["rms3d_hi"] = math.sqrt(3.0) * out["rms_axis_hi"]
    return out
