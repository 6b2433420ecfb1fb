"""Allan deviation of sensor records and the IEEE Std 952 coefficients read off the curve.

``allan_deviation(x, dt, taus=None)`` (C++, GIL released, O(N) per τ) returns an
:class:`AllanResult` that unpacks as ``taus, adev, adev_ci`` and also carries ``avar``, ``edf``,
``n_terms`` and ``m``. :func:`read_ieee_coefficients` reads Q, N, B, K (and the rate ramp R) back
off a result; :func:`plot_allan` draws it with its confidence band and optional model lines.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _core
from ._core import AllanResult, allan_deviation  # noqa: F401  (re-exported)

__all__ = ["AllanResult", "allan_deviation", "read_ieee_coefficients", "model_adev", "plot_allan"]


def read_ieee_coefficients(result: Any, adev: Any = None, edf: Any = None, min_edf: float = 30.0):
    """IEEE coefficients of an Allan curve.

    Parameters
    ----------
    result : AllanResult or (M,) array of τ [s]
        A result of :func:`allan_deviation` (its EDF weights the fit and points with
        ``edf < min_edf`` are ignored), or the τ values when ``adev`` is given.
    adev : (M,) array, optional
        Allan deviation [unit] at ``result`` = τ.
    edf : (M,) array, optional
        Its equivalent degrees of freedom (weights); without it all points weigh the same.
    min_edf : float
        Points with fewer degrees of freedom are ignored (default 30, i.e. σ to ±13 %).

    Returns
    -------
    dict or list of dict
        ``Q`` [unit·s], ``N`` [unit·√s], ``B`` [unit], ``K`` [unit/√s], ``R`` [unit/s], ``tau_B``
        [s] and ``avar_coefficients`` (c0…c4 of σ² = c0/τ² + c1/τ + c2 + c3·τ + c4·τ²); a list with
        one dict per column for a multi-column result.
    """
    if isinstance(result, AllanResult):
        tau = np.asarray(result.tau, dtype=float)
        ad = np.asarray(result.adev, dtype=float)
        e = np.asarray(result.edf, dtype=float)
        if ad.ndim == 2:
            return [_core.read_ieee_coefficients(tau, np.ascontiguousarray(ad[:, j]), e, float(min_edf))
                    for j in range(ad.shape[1])]
        return _core.read_ieee_coefficients(tau, ad, e, float(min_edf))
    if adev is None:
        raise TypeError("read_ieee_coefficients: pass an AllanResult, or tau and adev arrays")
    return _core.read_ieee_coefficients(result, adev, edf, float(min_edf if edf is not None else 0.0))


def model_adev(tau: Any, Q: float = 0.0, N: float = 0.0, B: float = 0.0, K: float = 0.0, R: float = 0.0,
               gauss_markov: tuple[float, float] | None = None) -> np.ndarray:
    """Model Allan deviation √(3Q²/τ² + N²/τ + (0.664B)² + K²τ/3 + R²τ²/2) (IEEE Std 952 C.1).

    ``gauss_markov=(sigma_b, Tc)`` adds a first-order Gauss–Markov term instead of the flicker B.
    """
    t = np.asarray(tau, dtype=float)
    v = (_core.allan_variance_quantization(Q, t) + _core.allan_variance_white(N, t)
         + _core.allan_variance_flicker(B, t) + _core.allan_variance_rate_random_walk(K, t)
         + _core.allan_variance_rate_ramp(R, t))
    if gauss_markov is not None:
        v = v + _core.allan_variance_gauss_markov(gauss_markov[0], gauss_markov[1], t)
    return np.sqrt(v)


def plot_allan(result: AllanResult, ax: Any = None, labels: Sequence[str] | None = None, unit: str = "",
               scale: float = 1.0, coefficients: bool = False):
    """Log–log plot of an Allan curve with its confidence band.

    Parameters
    ----------
    result : AllanResult
    ax : matplotlib Axes, optional
    labels : sequence of str, optional
        One label per column.
    unit : str
        Axis label of σ (after ``scale``), e.g. ``"deg/h"``.
    scale : float
        Factor applied to σ before plotting (e.g. ``1/sins.deg_per_hour(1)`` for °/h).
    coefficients : bool
        Also draw the IEEE slope lines fitted by :func:`read_ieee_coefficients`.

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    tau = np.asarray(result.tau)
    ad = np.asarray(result.adev) * scale
    lo = np.asarray(result.ci_low) * scale
    hi = np.asarray(result.ci_high) * scale
    if ad.ndim == 1:
        ad, lo, hi = ad[:, None], lo[:, None], hi[:, None]
    coeffs = read_ieee_coefficients(result) if coefficients else None
    if isinstance(coeffs, dict):
        coeffs = [coeffs]
    for j in range(ad.shape[1]):
        lab = labels[j] if labels is not None else (f"axis {j}" if ad.shape[1] > 1 else None)
        line, = ax.loglog(tau, ad[:, j], label=lab)
        ax.fill_between(tau, lo[:, j], hi[:, j], color=line.get_color(), alpha=0.2, lw=0)
        if coeffs is not None:
            c = coeffs[j]
            for key, slope in (("Q", -1.0), ("N", -0.5), ("K", 0.5), ("R", 1.0)):
                val = c[key]
                if np.isfinite(val) and val > 0:
                    ref = {"Q": np.sqrt(3.0), "N": 1.0, "K": 3.0, "R": np.sqrt(2.0)}[key]
                    ax.loglog(tau, val * scale * (tau / ref) ** slope, ls=":", color=line.get_color(), lw=0.8)
            if np.isfinite(c["B"]):
                ax.axhline(0.664 * c["B"] * scale, ls="--", color=line.get_color(), lw=0.8)
    ax.set_xlabel("averaging time τ [s]")
    ax.set_ylabel(f"Allan deviation{(' [' + unit + ']') if unit else ''}")
    ax.grid(True, which="both", alpha=0.3)
    if labels is not None or ad.shape[1] > 1:
        ax.legend()
    return ax
