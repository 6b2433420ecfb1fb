"""Injection accuracy: what the navigation error at engine cutoff does to the orbit.

Guidance steers the *navigated* state onto the target, so the true state at cutoff is the target
minus the navigation error, x_true = x* − δx (δx = x̂ − x, computed minus true, as everywhere in
``sins``), and the injection error of an element is ``el(x* − δx) − el(x*)`` (true minus target).

The elements are those of :func:`sins.injection_elements` (C++ ``sins/analysis/injection.hpp``).
For the smooth ones (a, i, raan, u, e_x, e_y and the equinoctial set) the first-order error is
``−J·δx`` with the exact Jacobian J, so their mean is ``−J·m`` and their covariance ``J·P·Jᵀ``
for a navigation error of mean m and covariance P. The eccentricity e = |(eq_k, eq_h)| and the
perigee/apogee heights a(1 ∓ e) − R_E are not differentiable at e = 0, which is where a launcher
aims; for them the equinoctial eccentricity-vector error (δk, δh) and δa are kept Gaussian (first
order, as above) and the norm is taken exactly, the moments being integrated by quadrature
(docs/injection_accuracy.md §3). At a circular target this gives, in closed form,
RMS(δe) = √(tr Σ_kh) and RMS(δh_p) = RMS(δh_a) = √(σ_a² + a²·tr Σ_kh). The target state is the
truth's own cutoff state, so an elliptic target (e0 > 0) is analysed at its own elements, where the
same exact-norm quadrature holds (tested against sampled states at a 200 × 400 km perigee).

:func:`allocate_requirements` inverts a budget into sensor requirements: for each term, the
largest multiple of its parameters that still meets every required σ, alone and with the other
terms at their given values.
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._core import normal_quantile
from .io import save_figure
from .sensors import UNITS, normalise_unit, parse_quantity
from .stats import rms_interval

__all__ = [
    "ELEMENTS",
    "ELEMENT_UNITS",
    "InjectionAccuracy",
    "injection_accuracy",
    "allocate_requirements",
    "equator_frame",
    "budget_injection",
    "MonteCarloInjection",
    "monte_carlo_injection",
    "parse_requirements",
    "injection_table",
    "injection_markdown",
    "allocation_rows",
    "allocation_markdown",
    "plot_injection",
]

#: Element names in the order of :func:`sins.injection_jacobian`'s rows.
ELEMENTS: tuple[str, ...] = tuple(_core.injection_element_names())
#: SI unit of each element.
ELEMENT_UNITS = {
    "a": "m", "e": "-", "i": "rad", "raan": "rad", "u": "rad", "h_perigee": "m", "h_apogee": "m",
    "e_x": "-", "e_y": "-", "eq_k": "-", "eq_h": "-", "eq_p": "-", "eq_q": "-", "eq_L": "rad",
}
_NORM_ELEMENTS = ("e", "h_perigee", "h_apogee")
_IDX = {n: i for i, n in enumerate(ELEMENTS)}


@dataclass
class InjectionAccuracy:
    """Moments of the injection error (true minus target) of every element, and the RSW errors."""

    mean: dict[str, float]
    rms: dict[str, float]
    std: dict[str, float]
    #: σ of the radial, along-track, cross-track components of δR [m] and δV [m/s] (nav error).
    sigma_R_rsw: np.ndarray
    sigma_V_rsw: np.ndarray


def _as_cov6(P, name: str) -> np.ndarray:
    P = np.asarray(P, dtype=float)
    if P.shape == (9, 9):
        P = P[:6, :6]
    if P.shape != (6, 6):
        raise ValueError(f"{name}: expected a (6, 6) covariance of [dR_B, dV_B] (or the (9, 9) nav covariance), "
                         f"got shape {P.shape}")
    if not np.all(np.isfinite(P)):
        raise ValueError(f"{name}: contains a non-finite value")
    return 0.5 * (P + P.T)


# ---- quadrature of the moments of the norm elements ---------------------------------------------
_GL_S, _GL_W = np.polynomial.legendre.leggauss(32)
_GL_S, _GL_W = 0.5 * (_GL_S + 1.0), 0.5 * _GL_W  # on [0, 1]
_XI_MAX = 12.0  # standard deviations kept (the tail beyond carries < 1e-32 of the mass)


def _graded_rule(kink: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [−12, 12] for ∫ f(ξ)·φ(ξ) dξ (φ the standard normal density) with f
    smooth except at ξ = kink. The interval is cut at −4, 0, 4 (where the mass is) and at the
    kink; the two pieces touching the kink are mapped by x = c + (b − c)·s³ from the kink c, which
    smooths a |x|- or x²·log|x|-type singularity, the others are plain Gauss–Legendre."""
    cuts = [-_XI_MAX, -4.0, 0.0, 4.0, _XI_MAX]
    inside = -_XI_MAX < kink < _XI_MAX
    if inside:
        cuts = sorted(set(cuts) | {float(kink)})
    xs, ws = [], []
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        if inside and lo == kink:
            x, w = lo + (hi - lo) * _GL_S ** 3, _GL_W * 3.0 * (hi - lo) * _GL_S ** 2
        elif inside and hi == kink:
            x, w = hi - (hi - lo) * _GL_S ** 3, _GL_W * 3.0 * (hi - lo) * _GL_S ** 2
        else:
            x, w = lo + (hi - lo) * _GL_S, _GL_W * (hi - lo)
        xs.append(x)
        ws.append(w)
    x = np.concatenate(xs)
    w = np.concatenate(ws) * np.exp(-0.5 * x * x) / math.sqrt(2.0 * math.pi)
    return x, w


def _gaussian_nodes_2d(m: np.ndarray, S: np.ndarray):
    """Nodes u (k, 2) and weights (k,) integrating E[f(u)], u ~ N(m, S) in 2-D, for f smooth
    except at u = 0 (functions of |u|): nested graded Gauss–Legendre rules in the eigen-coordinates
    ξ of S (u = m + Σ l_i·ξ_i), each split at the kink — the outer one at the ξ₂ of u = 0, the inner
    one, for each outer node, at the closest approach of its line to u = 0. A rank-1 S reduces to
    the inner rule alone."""
    lam, vec = np.linalg.eigh(0.5 * (S + S.T))
    lam = np.clip(lam, 0.0, None)
    if lam[1] == 0.0:
        return m[None, :], np.ones(1)
    l1 = vec[:, 1] * math.sqrt(lam[1])  # the larger axis
    l2 = vec[:, 0] * math.sqrt(lam[0])
    if lam[0] <= 1e-28 * lam[1]:
        outer_x, outer_w = np.zeros(1), np.ones(1)
    else:
        # u = 0 at ξ₂ = −(l2·m)/|l2|² (l1 ⟂ l2).
        outer_x, outer_w = _graded_rule(-float(l2 @ m) / float(l2 @ l2))
    us, ws = [], []
    for x2, w2 in zip(outer_x, outer_w):
        base = m + l2 * x2
        x1, w1 = _graded_rule(-float(l1 @ base) / float(l1 @ l1))
        us.append(base + np.outer(x1, l1))
        ws.append(w2 * w1)
    u = np.concatenate(us)
    w = np.concatenate(ws)
    return u, w / w.sum()


def _expect(w: np.ndarray, f: np.ndarray) -> float:
    """The quadrature sum Σ w_i·f_i. With np.einsum, not ``w @ f``: numpy hands a dot product of
    this length (~4·10⁴ nodes) to OpenBLAS, which wakes its threads for it — 1–4 ms per call
    instead of ~15 µs, longer while the other core is busy (the paper job's figure workers)."""
    return float(np.einsum("i,i->", w, f))


def _norm_moments(a0: float, kh0: np.ndarray, mu_z: np.ndarray, S_z: np.ndarray) -> dict[str, tuple[float, float]]:
    """(mean, mean square) of δe, δh_perigee, δh_apogee for z = (δa, δk, δh) ~ N(mu_z, S_z)."""
    e0 = float(np.linalg.norm(kh0))
    S_w = S_z[1:, 1:]
    m_u = kh0 + mu_z[1:]
    u, w = _gaussian_nodes_2d(m_u, S_w)
    # δa | w ~ N(mu_a + c·(w − mu_w), s²): Gaussian conditioning (pseudo-inverse for rank < 2).
    c = np.linalg.pinv(S_w, rcond=1e-12, hermitian=True) @ S_z[1:, 0]
    s2 = max(float(S_z[0, 0] - S_z[0, 1:] @ c), 0.0)
    da = mu_z[0] + (u - m_u) @ c
    e = np.linalg.norm(u, axis=1)
    out = {"e": (_expect(w, e - e0), _expect(w, (e - e0) ** 2))}
    for name, sgn in (("h_perigee", -1.0), ("h_apogee", 1.0)):
        # h = (a0 + δa)(1 ± e) − R_E; δh = h − (a0(1 ± e0) − R_E); E[δh | w] and E[δh² | w].
        g = 1.0 + sgn * e
        mean_w = (a0 + da) * g - a0 * (1.0 + sgn * e0)
        out[name] = (_expect(w, mean_w), _expect(w, mean_w ** 2 + s2 * g * g))
    return out


def injection_accuracy(P, R_B, V_B, spin_axis_B, node_reference_B, mean=None) -> InjectionAccuracy:
    """Moments of the injection error of every element for a navigation error at cutoff of
    covariance ``P`` ((6, 6) of [dR_B, dV_B] in m, m/s, or the (9, 9) nav covariance) and mean
    ``mean`` ((6,), default 0), at the target state ``R_B``, ``V_B`` (3,) [m, m/s]; the equator by
    ``spin_axis_B`` and ``node_reference_B`` (unit, orthogonal) as in :func:`sins.injection_elements`.
    Returns mean, RMS about zero and std per element (SI, :data:`ELEMENT_UNITS`) and the RSW σ."""
    P6 = _as_cov6(P, "P")
    m6 = np.zeros(6) if mean is None else np.asarray(mean, dtype=float).reshape(6)
    J = _core.injection_jacobian(R_B, V_B, spin_axis_B, node_reference_B)
    el0 = _core.injection_elements(R_B, V_B, spin_axis_B, node_reference_B)
    mu_el = -J @ m6  # injection error = el(x* − δx) − el(x*) ≈ −J·δx
    var_el = np.einsum("ij,jk,ik->i", J, P6, J)
    mean_d, rms_d, std_d = {}, {}, {}
    for n, i in _IDX.items():
        if n in _NORM_ELEMENTS:
            continue
        mean_d[n] = float(mu_el[i])
        std_d[n] = math.sqrt(max(var_el[i], 0.0))
        rms_d[n] = math.hypot(mean_d[n], std_d[n])
    rows = [_IDX["a"], _IDX["eq_k"], _IDX["eq_h"]]
    Jz = J[rows]
    mom = _norm_moments(el0["a"], np.array([el0["eq_k"], el0["eq_h"]]), -Jz @ m6, Jz @ P6 @ Jz.T)
    for n, (m1, m2) in mom.items():
        mean_d[n] = m1
        rms_d[n] = math.sqrt(max(m2, 0.0))
        std_d[n] = math.sqrt(max(m2 - m1 * m1, 0.0))
    M = _core.rsw_from_B(R_B, V_B)
    sR = np.sqrt(np.clip(np.einsum("ij,jk,ik->i", M, P6[:3, :3], M), 0.0, None))
    sV = np.sqrt(np.clip(np.einsum("ij,jk,ik->i", M, P6[3:, 3:], M), 0.0, None))
    return InjectionAccuracy(mean=mean_d, rms=rms_d, std=std_d, sigma_R_rsw=sR, sigma_V_rsw=sV)


def _rms(P6, m6, state, elements):
    acc = injection_accuracy(P6, *state, mean=m6)
    return {n: acc.rms[n] for n in elements}


def allocate_requirements(
    contributions: Mapping[str, tuple],
    requirements: Mapping[str, float],
    R_B,
    V_B,
    spin_axis_B,
    node_reference_B,
) -> dict[str, dict[str, float | str]]:
    """Largest scaling of each error term's parameters that meets every requirement.

    Parameters
    ----------
    contributions : term name -> (P, mean): the term's navigation-error covariance at cutoff
        ((6, 6) or (9, 9)) and mean ((6,) or None) at its given parameters. In the linear model a
        term's error scales with its parameters (σ of a bias, noise density, …), so scaling them
        by s scales P by s² and the mean by s.
    requirements : element name -> largest allowed RMS injection error (SI, e.g. h_perigee [m]).

    Returns
    -------
    term -> {"alone": s, "alone_limited_by": element, "with_others": s, "with_others_limited_by":
    element}: the largest s meeting every requirement with only that term on, and with the other
    terms at their given values (0.0 when the others alone already break a requirement).
    """
    for n, v in requirements.items():
        if n not in _IDX:
            raise ValueError(f"requirements: unknown element {n!r}; known: {', '.join(ELEMENTS)}")
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"requirements: {n} must be a positive finite RMS, got {v!r}")
    state = (R_B, V_B, spin_axis_B, node_reference_B)
    parts = {}
    for t, (P, m) in contributions.items():
        parts[t] = (_as_cov6(P, f"contributions[{t!r}]"), np.zeros(6) if m is None else np.asarray(m, float).reshape(6))
    names = tuple(requirements)

    def meets(P6, m6):
        r = _rms(P6, m6, state, names)
        return all(r[n] <= requirements[n] for n in names), r

    def largest(Pb, mb, Pt, mt):
        """Largest s with rms(Pb + s²Pt, mb + s·mt) ≤ req for all: bisection on s (the RMS of
        every element grows with s), bracketed by doubling; relative 1e-13."""
        ok0, _ = meets(Pb, mb)
        if not ok0:
            return 0.0, min(names, key=lambda n: requirements[n] / max(_rms(Pb, mb, state, names)[n], 1e-300))
        lo, hi = 0.0, 1.0
        while meets(Pb + hi * hi * Pt, mb + hi * mt)[0]:
            lo, hi = hi, 2.0 * hi
            if hi > 1e12:
                return math.inf, ""
        while hi - lo > 1e-13 * hi:
            mid = 0.5 * (lo + hi)
            if meets(Pb + mid * mid * Pt, mb + mid * mt)[0]:
                lo = mid
            else:
                hi = mid
        r = _rms(Pb + hi * hi * Pt, mb + hi * mt, state, names)
        return lo, max(names, key=lambda n: r[n] / requirements[n])

    out = {}
    for t, (Pt, mt) in parts.items():
        Pb = sum((p for u, (p, _) in parts.items() if u != t), np.zeros((6, 6)))
        mb = sum((q for u, (_, q) in parts.items() if u != t), np.zeros(6))
        s_alone, by_alone = largest(np.zeros((6, 6)), np.zeros(6), Pt, mt)
        s_with, by_with = largest(Pb, mb, Pt, mt)
        out[t] = {"alone": s_alone, "alone_limited_by": by_alone, "with_others": s_with,
                  "with_others_limited_by": by_with}
    return out


# ---- along a truth: the equator, the budget and the Monte Carlo ---------------------------------

def equator_frame(spin_axis_B) -> tuple[np.ndarray, np.ndarray]:
    """(spin_axis_B, node_reference_B) for a base frame B: the spin axis as given (from the site,
    e.g. a truth's ``spin_axis_B``), and raan counted from the launch site's meridian at lift-off,
    i.e. from the projection of B's y axis (the site's radius at t = 0) on the equator."""
    k = np.asarray(spin_axis_B, dtype=float).reshape(3)
    if not (np.all(np.isfinite(k)) and abs(np.linalg.norm(k) - 1.0) < 1e-9):
        raise ValueError(f"spin_axis_B: must be a finite unit vector, got {k}")
    y = np.array([0.0, 1.0, 0.0])
    x0 = y - (y @ k) * k
    n = np.linalg.norm(x0)
    if n < 1e-9:
        raise ValueError("spin_axis_B: the launch site is at a pole, where its meridian does not define a node origin")
    return k, x0 / n


def _truth_spin_axis(truth) -> np.ndarray:
    k = truth.get("spin_axis_B") if isinstance(truth, Mapping) else getattr(truth, "spin_axis_B", None)
    if k is None:
        raise ValueError("truth: gives no spin_axis_B (the Earth's spin axis in B, from its site); pass spin_axis_B")
    return np.asarray(k, dtype=float)


def _cutoff_index(t_out: np.ndarray, t: float | None) -> int:
    if t is None:
        return int(t_out.size - 1)
    i = int(np.argmin(np.abs(t_out - t)))
    if abs(t_out[i] - t) > 1e-9 * max(1.0, abs(t)):
        raise ValueError(f"t: {t} s is not an output time (outputs {t_out[0]:g} … {t_out[-1]:g} s)")
    return i


def _truth_state(truth, t_s: float):
    tt = np.asarray(truth["t"])
    k = int(np.argmin(np.abs(tt - t_s)))
    if abs(tt[k] - t_s) > 1e-9 * max(1.0, abs(t_s)):
        raise ValueError(f"t: {t_s} s is not a sample time of the truth")
    return np.asarray(truth["R_B"][k], dtype=float), np.asarray(truth["V_B"][k], dtype=float)


def budget_injection(budget, truth, t: float | None = None, spin_axis_B=None) -> dict[str, InjectionAccuracy]:
    """Injection accuracy of each term of an error budget and of their total, at output time
    ``t`` [s] (default the last output, the cutoff). ``budget`` must come from
    ``sins.error_budget(..., store_covariance=True)`` on ``truth``; the target state is the truth's
    at ``t``. Returns term -> InjectionAccuracy, with ``"RSS"`` for all terms together."""
    if budget.total.covariance is None:
        raise ValueError("budget: computed without store_covariance=True (the element mapping needs the covariance)")
    i = _cutoff_index(budget.total.t, t)
    R, V = _truth_state(truth, float(budget.total.t[i]))
    k, x0 = equator_frame(_truth_spin_axis(truth) if spin_axis_B is None else spin_axis_B)
    out = {}
    for name, res in list(budget.contributions.items()) + [("RSS", budget.total)]:
        mean6 = np.concatenate([res.mean_R_B[i], res.mean_V_B[i]])
        out[name] = injection_accuracy(res.covariance[i], R, V, k, x0, mean=mean6)
    return out


@dataclass
class MonteCarloInjection:
    """Injection errors of every realization and their statistics (SI, :data:`ELEMENT_UNITS`)."""

    t: float
    runs: int
    errors: dict[str, np.ndarray]  # element -> (runs,) true minus target
    mean: dict[str, float]
    rms: dict[str, float]
    std: dict[str, float]
    rms_R_rsw: np.ndarray  # (3,) RMS of δR radial, along-track, cross-track [m]
    rms_V_rsw: np.ndarray  # (3,) [m/s]
    #: 95 % confidence interval of each RMS: χ² with dof = runs for the Gaussian elements; for the
    #: norm elements (e, h_perigee, h_apogee) the normal approximation of a mean of X², its
    #: standard error from the sample's 4th moment.
    rms_lo: dict[str, float] = field(default_factory=dict)
    rms_hi: dict[str, float] = field(default_factory=dict)

    def as_dict(self, prefix: str = "injection.") -> dict[str, np.ndarray]:
        """Flat arrays for ``np.savez``: ``<prefix>t``; per element ``<prefix><el>.runs`` (runs,),
        ``.mean``, ``.rms``, ``.std``, ``.rms_lo``, ``.rms_hi`` (SI); ``<prefix>rms_R_rsw``, ``rms_V_rsw``."""
        out = {f"{prefix}t": np.array(self.t), f"{prefix}rms_R_rsw": self.rms_R_rsw, f"{prefix}rms_V_rsw": self.rms_V_rsw}
        for n, d in self.errors.items():
            out[f"{prefix}{n}.runs"] = d
            for stat in ("mean", "rms", "std", "rms_lo", "rms_hi"):
                out[f"{prefix}{n}.{stat}"] = np.array(getattr(self, stat)[n])
        return out


def monte_carlo_injection(result, truth, t: float | None = None, spin_axis_B=None) -> MonteCarloInjection:
    """Injection errors from a Monte Carlo run with ``keep_runs=True``: for each realization the
    guided true state x* − δx (δx its navigation error at ``t``, default the last output) and the
    element differences ``el(x* − δx) − el(x*)`` with the exact element function; their mean,
    RMS about zero, sample std, and the RMS's 95 % interval (``rms_lo``/``rms_hi``: χ² with
    dof = runs for the Gaussian elements, the normal approximation of a mean of X² for e,
    h_perigee and h_apogee)."""
    if getattr(result, "curves", None) is None:
        raise ValueError("result: run sins.monte_carlo with keep_runs=True (the element errors need every realization)")
    i = _cutoff_index(result.t, t)
    R, V = _truth_state(truth, float(result.t[i]))
    k, x0 = equator_frame(_truth_spin_axis(truth) if spin_axis_B is None else spin_axis_B)
    dR = result.runs_R_B[:, i, :]
    dV = result.runs_V_B[:, i, :]
    el = _core.injection_elements(np.ascontiguousarray(R - dR), np.ascontiguousarray(V - dV), k, x0)
    el0 = _core.injection_elements(R, V, k, x0)
    errors = {}
    for n in ELEMENTS:
        d = el[n] - el0[n]
        if n in ("raan", "u", "eq_L"):
            d = (d + math.pi) % (2.0 * math.pi) - math.pi
        errors[n] = d
    M = _core.rsw_from_B(R, V)
    runs = int(result.runs)
    rms = {n: float(np.sqrt(np.mean(d * d))) for n, d in errors.items()}
    lo, hi = {}, {}
    z = float(normal_quantile(0.975))
    for n, d in errors.items():
        if n in _NORM_ELEMENTS:
            ms, se = float(np.mean(d * d)), float(np.std(d * d, ddof=1) / math.sqrt(runs))
            lo[n], hi[n] = math.sqrt(max(ms - z * se, 0.0)), math.sqrt(ms + z * se)
        else:
            lo[n], hi[n] = (float(x) for x in rms_interval(rms[n], runs))
    return MonteCarloInjection(
        t=float(result.t[i]), runs=runs, errors=errors,
        mean={n: float(np.mean(d)) for n, d in errors.items()}, rms=rms,
        std={n: float(np.std(d, ddof=1)) for n, d in errors.items()},
        rms_R_rsw=np.sqrt(np.mean((dR @ M.T) ** 2, axis=0)),
        rms_V_rsw=np.sqrt(np.mean((dV @ M.T) ** 2, axis=0)),
        rms_lo=lo, rms_hi=hi,
    )


# ---- requirements, tables and the figure ----------------------------------------------------------

#: Dimension (sins.sensors.UNITS key) of each element, for "<element>=<value><unit>" requirements.
_ELEMENT_DIMENSION = {n: ("length" if ELEMENT_UNITS[n] == "m" else "angle" if ELEMENT_UNITS[n] == "rad"
                          else "relative") for n in ELEMENTS}
#: The parameter of each term that its error scales with (SensorErrorParams field).
_TERM_PARAMETER = {"bias": "bias_sigma", "white_noise": "white_noise_density", "random_walk": "rate_random_walk",
                   "bias_instability": "bias_instability_sigma", "scale_factor": "scale_factor_sigma",
                   "misalignment": "misalignment_sigma"}
#: Datasheet unit in which allowed parameters are reported (sins.sensors.UNITS), per (sensor, field).
_REPORT_UNIT = {
    ("gyro", "bias_sigma"): ("gyro_rate", "deg/h"), ("gyro", "white_noise_density"): ("gyro_density", "deg/sqrt(h)"),
    ("gyro", "rate_random_walk"): ("gyro_rw", "deg/h/sqrt(h)"),
    ("gyro", "bias_instability_sigma"): ("gyro_rate", "deg/h"),
    ("accel", "bias_sigma"): ("accel_rate", "ug"), ("accel", "white_noise_density"): ("accel_density", "ug/sqrt(hz)"),
    ("accel", "rate_random_walk"): ("accel_rw", "ug/sqrt(h)"),
    ("accel", "bias_instability_sigma"): ("accel_rate", "ug"),
}


def parse_requirements(text: str, sigma_level: float = 1.0) -> dict[str, float]:
    """``"h_perigee=5km,i=0.05deg"`` → {element: required RMS (1σ) in SI}. Units from
    ``sins.sensors.UNITS`` (length: m, km, …; angle: rad, deg, arcmin, …; none for e); values are
    divided by ``sigma_level`` (3 when they are 3σ figures). Raises ValueError naming the entry."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("require: expected 'element=value[unit],…', e.g. 'h_perigee=5km,i=0.05deg'")
    if not (isinstance(sigma_level, (int, float)) and math.isfinite(sigma_level) and sigma_level > 0):
        raise ValueError(f"require-sigma: must be a positive number, got {sigma_level!r}")
    out: dict[str, float] = {}
    for item in text.split(","):
        mt = re.fullmatch(r"\s*([A-Za-z_]+)\s*=\s*([-+0-9.eE]+)\s*(\S*)\s*", item)
        if not mt:
            raise ValueError(f"require: cannot read {item.strip()!r} (expected element=value[unit])")
        name, number, unit = mt.groups()
        if name not in _IDX:
            raise ValueError(f"require: unknown element {name!r}; known: {', '.join(ELEMENTS)}")
        dim = _ELEMENT_DIMENSION[name]
        if unit == "" and dim != "relative":
            raise ValueError(f"require: {name} needs a unit ({', '.join(k for k in UNITS[dim] if k)})")
        try:
            value = float(parse_quantity((float(number), unit), dim, f"require: {name}"))
        except ValueError as exc:
            raise ValueError(str(exc)) from None
        if not value > 0:
            raise ValueError(f"require: {name} must be > 0, got {number}{unit}")
        if name in out:
            raise ValueError(f"require: {name} is given twice")
        out[name] = value / float(sigma_level)
    return out


_TABLE_ELEMENTS = ("a", "e", "i", "raan", "u", "h_perigee", "h_apogee")
_SHOW = {"a": ("a", "m", 1.0), "e": ("e", "-", 1.0), "i": ("i", "deg", 180.0 / math.pi),
         "raan": ("Ω", "deg", 180.0 / math.pi), "u": ("u", "deg", 180.0 / math.pi),
         "h_perigee": ("h_p", "m", 1.0), "h_apogee": ("h_a", "m", 1.0)}


def injection_table(acc: Mapping[str, InjectionAccuracy]) -> list[dict]:
    """Rows (one per term, in order, "RSS" last): RMS of each element's injection error in
    reporting units (a, h [m], e [-], angles [deg]) and the RSW σ of δR [m] and δV [m/s]."""
    rows = []
    for term, a in acc.items():
        row: dict = {"term": term}
        for n in _TABLE_ELEMENTS:
            _, unit, f = _SHOW[n]
            row[f"{n}_{'deg' if unit == 'deg' else unit if unit != '-' else ''}".rstrip("_")] = a.rms[n] * f
        for j, c in enumerate("RSW"):
            row[f"R_{c}_m"] = float(a.sigma_R_rsw[j])
        for j, c in enumerate("RSW"):
            row[f"V_{c}_mps"] = float(a.sigma_V_rsw[j])
        rows.append(row)
    return rows


def injection_markdown(acc: Mapping[str, InjectionAccuracy], t_s: float) -> str:
    rows = injection_table(acc)
    keys = [k for k in rows[0] if k != "term"]
    head = ("| term | σ_a, m | σ_e | σ_i, ° | σ_Ω, ° | σ_u, ° | σ_hp, m | σ_ha, m | δR radial, m | δR along, m "
            "| δR cross, m | δV radial, m/s | δV along, m/s | δV cross, m/s |")
    lines = [f"Injection accuracy at cutoff (t = {t_s:g} s): RMS of the orbit-element error, true minus target, "
             "when guidance steers the navigated state onto the target; RSW = radial / along-track / cross-track "
             "σ of the navigation error.", "", head, "|" + "---|" * (len(keys) + 1)]
    for r in rows:
        name = "**RSS**" if r["term"] == "RSS" else f"`{r['term']}`"
        lines.append(f"| {name} | " + " | ".join(f"{r[k]:.4g}" for k in keys) + " |")
    return "\n".join(lines) + "\n"


def allocation_rows(allocation: Mapping[str, Mapping], imu_params: Mapping[str, object]) -> list[dict]:
    """Rows of the requirement allocation: the scale factors of :func:`allocate_requirements` and,
    where the term has a datasheet parameter, the allowed value of that parameter (given value ×
    factor) in datasheet units. ``imu_params``: {"gyro": SensorErrorParams, "accel": …}."""
    rows = []
    for term, al in allocation.items():
        sensor, kind = term.split(".", 1)
        field = _TERM_PARAMETER.get(kind)
        row = {"term": term, "factor_alone": al["alone"], "limited_by_alone": al["alone_limited_by"],
               "factor_with_others": al["with_others"], "limited_by_with_others": al["with_others_limited_by"]}
        if field is not None and (sensor, field) in _REPORT_UNIT and sensor in imu_params:
            dim, unit = _REPORT_UNIT[(sensor, field)]
            value = np.asarray(getattr(imu_params[sensor], field), dtype=float)
            scale = UNITS[dim][normalise_unit(unit)]
            given = float(np.max(value)) / scale
            row.update(parameter=field, unit=unit, given=given, allowed_alone=given * al["alone"],
                       allowed_with_others=given * al["with_others"])
        rows.append(row)
    return rows


def plot_injection(acc: Mapping[str, InjectionAccuracy], path, title: str = "",
                   monte_carlo: Mapping[str, "MonteCarloInjection"] | None = None) -> None:
    """Element RMS per term on a log axis, one panel per element, the RSS marked; with
    ``monte_carlo`` (term -> MonteCarloInjection) its RMS as black diamonds beside each bar."""
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    terms = [t for t in acc if t != "RSS"]
    fig = Figure(figsize=(17, 4.6))
    axes = fig.subplots(1, len(_TABLE_ELEMENTS), sharey=False)
    colors = colormaps["tab10" if len(terms) <= 10 else "tab20"]
    for ax, n in zip(axes, _TABLE_ELEMENTS):
        sym, unit, f = _SHOW[n]
        vals = np.array([acc[t].rms[n] * f for t in terms])
        ax.bar(range(len(terms)), np.where(vals > 0, vals, np.nan), color=[colors(j) for j in range(len(terms))],
               label="covariance")
        if "RSS" in acc:
            ax.axhline(acc["RSS"].rms[n] * f, color="black", ls="--", lw=1.2, label="RSS")
        if monte_carlo:
            mc = [monte_carlo[t].rms[n] * f if t in monte_carlo else np.nan for t in terms]
            ax.plot(range(len(terms)), mc, "kD", ms=4, label=f"Monte Carlo ({next(iter(monte_carlo.values())).runs} runs)")
        ax.set_yscale("log")
        # y=1.0: where the automatic placement puts it (log ticks have no offset text), without
        # measuring every tick label.
        ax.set_title(f"σ_{sym}" + (f" [{unit}]" if unit != "-" else ""), y=1.0)
        ax.set_xticks(range(len(terms)))
        ax.set_xticklabels(terms, rotation=70, ha="right", fontsize=7)
        ax.grid(True, which="both", axis="y", alpha=0.3)
    fig.suptitle(title or "Injection accuracy per error term (RMS of true minus target elements at cutoff)")
    if "RSS" in acc or monte_carlo:
        fig.legend(*axes[0].get_legend_handles_labels(), loc="upper right", fontsize=9)
    # Fixed margins (tight_layout would draw the figure once more): room for the rotated term names.
    longest = max((len(t) for t in terms), default=10)
    fig.subplots_adjust(left=0.035, right=0.995, top=0.80, bottom=min(0.5, 0.06 + 0.013 * longest), wspace=0.32)
    save_figure(fig, path, dpi=110)


def allocation_markdown(rows: list[dict], requirements: dict[str, float]) -> str:
    """The rows of :func:`allocation_rows` for ``requirements`` (element -> RMS, SI) as Markdown."""
    req = ", ".join(f"{n} ≤ {v:.4g} {('m' if n in ('a', 'h_perigee', 'h_apogee') else 'rad' if n in ('i', 'raan', 'u', 'eq_L') else '')}"
                    .rstrip() for n, v in requirements.items())
    lines = [f"Requirements (RMS): {req}. Per term: the largest multiple of its σ that meets every requirement "
             "alone, and with the other terms at their Table 1 values (0 = the others already break it); the "
             "element that limits it; the allowed σ in datasheet units.", "",
             "| term | factor alone | limited by | allowed alone | factor with others | limited by | allowed with others |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        unit = r.get("unit", "")
        fa = lambda x: "∞" if x == float("inf") else f"{x:.4g}"  # noqa: E731
        aa = f"{fa(r['allowed_alone'])} {unit}" if "allowed_alone" in r else "—"
        aw = f"{fa(r['allowed_with_others'])} {unit}" if "allowed_with_others" in r else "—"
        lines.append(f"| `{r['term']}` | {fa(r['factor_alone'])} | {r['limited_by_alone']} | {aa} "
                     f"| {fa(r['factor_with_others'])} | {r['limited_by_with_others']} | {aw} |")
    return "\n".join(lines) + "\n"
