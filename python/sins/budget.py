"""Linear covariance analysis and error budgets: ``sins.covariance``, ``sins.error_budget`` (the
command ``python -m sins budget --out DIR`` is :mod:`sins.commands.budget`).

The covariance of the navigation errors is propagated along the truth trajectory in one pass
(C++ core, ``include/sins/analysis/covariance.hpp``; derivation in ``docs/covariance.md``), giving σ(t)
without sampling noise. The errors are the Monte Carlo's (computed minus true, base frame B):
``dR_B = R̂_B − R_B`` [m], ``dV_B = V̂_B − V_B`` [m/s], ``phi_B = log(q_true ∘ q̂*)`` [rad].

Statistics per output time (SI units):

- ``sigma_R_B``, ``sigma_V_B``, ``sigma_phi_B`` (n_out, 3): per-axis σ (random part);
- ``mean_R_B`` … (n_out, 3): the deterministic error of the fixed scale factors / misalignments
  (zero for the paper's terms); ``rms_R_B`` … = √(σ² + mean²), comparable with the Monte Carlo's
  per-axis RMS about zero;
- ``sigma_R`` … (n_out,): pooled per-axis σ √(Σ_axes σ²/3) (the Monte Carlo's ``rms_R``);
  ``sigma3d_R`` … (n_out,): √(Σ_axes σ²) (the 3-D RMS);
- ``covariance`` (n_out, 9, 9) of [dR_B, dV_B, phi_B] when requested.

The error budget computes each term alone (the terms are independent, so the covariances add)
and their root-sum-square ``total``.

:func:`aided_covariance` is the same analysis for the GNSS-aided system (docs/aided_navigation.md §6):
the filter's own covariance P and the true error covariance Σ of a filter whose model may differ
from the truth's, with the same ``gnss=`` / ``aided=`` settings as ``sins.monte_carlo``, and
optionally each truth source's share of Σ.
"""
from __future__ import annotations

import csv
import math
import time
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .io import atomic_write, save_figure
from .aiding import aiding_config, aiding_for_core
from .montecarlo import PAPER_TERMS, default_sensor, plain_mapping, truth_output_stride
from .trajectory import truth_gravity

__all__ = [
    "PAPER_TERMS",
    "MODELLED_TERMS",
    "CovarianceResult",
    "ErrorBudget",
    "covariance",
    "error_budget",
    "parse_terms",
    "AidedCovarianceResult",
    "aided_covariance",
    "AIDED_STATES",
    "AIDED_UNITS",
]

#: Every term the linear covariance analysis models (all but quantization), in budget order
#: (the gyro's g-sensitivity last, as in the C++ budget's term indices).
MODELLED_TERMS = tuple(
    f"{s}.{k}"
    for s in ("gyro", "accel")
    for k in ("bias", "white_noise", "random_walk", "bias_instability", "scale_factor", "misalignment")
) + ("gyro.g_sensitivity",)
#: The initial-condition terms (docs/alignment.md); init.azimuth needs the optical pad alignment.
INIT_TERMS = ("init.attitude", "init.velocity", "init.position", "init.azimuth")
_RAD2DEG = 180.0 / math.pi
_QTY = (("R", "R_B", "m", 1.0), ("V", "V_B", "m/s", 1.0), ("theta", "phi_B", "deg", _RAD2DEG))


@dataclass
class CovarianceResult:
    """σ(t) of the navigation errors from the linear covariance analysis (see module docstring)."""

    t: np.ndarray
    index: np.ndarray
    terms: tuple[str, ...]
    sigma_R_B: np.ndarray
    sigma_V_B: np.ndarray
    sigma_phi_B: np.ndarray
    mean_R_B: np.ndarray = field(repr=False)
    mean_V_B: np.ndarray = field(repr=False)
    mean_phi_B: np.ndarray = field(repr=False)
    covariance: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for short, key in (("R", "R_B"), ("V", "V_B"), ("phi", "phi_B")):
            s = getattr(self, f"sigma_{key}")
            m = getattr(self, f"mean_{key}")
            setattr(self, f"sigma_{short}", np.sqrt(np.mean(s * s, axis=1)))
            setattr(self, f"sigma3d_{short}", np.sqrt(np.sum(s * s, axis=1)))
            setattr(self, f"rms_{key}", np.sqrt(s * s + m * m))

    @classmethod
    def _from_core(cls, d: dict, terms: tuple[str, ...]) -> "CovarianceResult":
        return cls(
            t=d["t"], index=d["index"], terms=terms,
            sigma_R_B=d["sigma_R_B"], sigma_V_B=d["sigma_V_B"], sigma_phi_B=d["sigma_phi_B"],
            mean_R_B=d["mean_R_B"], mean_V_B=d["mean_V_B"], mean_phi_B=d["mean_phi_B"],
            covariance=d["covariance"],
        )

    def as_dict(self) -> dict[str, np.ndarray]:
        """All arrays as a flat dict (for ``np.savez``)."""
        out = {"t": self.t, "index": self.index, "terms": np.array(",".join(self.terms))}
        for key in ("R_B", "V_B", "phi_B"):
            for stat in ("sigma", "mean", "rms"):
                out[f"{stat}_{key}"] = getattr(self, f"{stat}_{key}")
        for short in ("R", "V", "phi"):
            out[f"sigma_{short}"] = getattr(self, f"sigma_{short}")
            out[f"sigma3d_{short}"] = getattr(self, f"sigma3d_{short}")
        if self.covariance is not None:
            out["covariance"] = self.covariance
        return out


def parse_terms(terms) -> tuple[str, ...]:
    if isinstance(terms, str):
        if not terms.strip():
            raise ValueError("terms: empty string; give term names, 'paper' or 'all'")
        if terms == "paper":
            return PAPER_TERMS
        if terms == "all":
            return MODELLED_TERMS
        terms = [t.strip() for t in terms.split(",") if t.strip()]
    terms = tuple(terms)
    for t in terms:
        if not isinstance(t, str):
            raise TypeError(f"terms: expected strings, got {type(t).__name__}")
        if t not in MODELLED_TERMS and t not in INIT_TERMS:
            known = ", ".join(MODELLED_TERMS + INIT_TERMS)
            if t.endswith(".quantization"):
                raise ValueError(f"terms: {t!r} is not modelled by the linear covariance analysis "
                                 f"(non-linear); modelled: {known}")
            raise ValueError(f"terms: unknown error term {t!r}; modelled: {known}")
    if len(set(terms)) != len(terms):
        raise ValueError(f"terms: duplicate term in {terms!r}")
    return terms


def _kwargs(truth, gyro, accel, terms, output_every, gravity_model, spin_axis_B, gravity_gradient, scalar,
            init=None, alignment=None):
    terms = parse_terms(terms)
    if scalar not in ("double", "float"):
        raise ValueError(f"scalar: must be 'double' or 'float', got {scalar!r}")
    gyro = default_sensor("gyro") if gyro is None else gyro
    accel = default_sensor("accel") if accel is None else accel
    return terms, dict(truth=truth, gyro=gyro, accel=accel, terms=list(terms),
                       output_stride=truth_output_stride(truth, output_every),
                       gravity_gradient=bool(gravity_gradient), gravity_model=gravity_model, spin_axis_B=spin_axis_B,
                       scalar=scalar, init=plain_mapping(init, "init"), alignment=plain_mapping(alignment, "alignment"))


def covariance(
    truth,
    gyro=None,
    accel=None,
    terms: str | Iterable[str] = PAPER_TERMS,
    output_every: float = 1.0,
    gravity_model: str = "central",
    spin_axis_B=None,
    gravity_gradient: bool = True,
    store_covariance: bool = False,
    scalar: str = "double",
    init=None,
    alignment=None,
) -> CovarianceResult:
    """Linear covariance of the SINS errors along a truth trajectory, all ``terms`` together.

    Parameters
    ----------
    truth : mapping or object with arrays t (n,), R_B, V_B, omega_S, f_S (n, 3), q_B_S (n, 4)
        (w, x, y, z), dtheta_S, dv_S (n-1, 3) [SI], sampled uniformly at the IMU period T0,
        e.g. ``sins.launch_vehicle_trajectory()``.
    gyro, accel : SensorErrorParams (SI) or a dict of its fields; default the seed paper's
        Table 1 sensors (built at T0 = 0.005 s).
    terms : error terms, e.g. ``"gyro.bias"``, ``("gyro.bias", "accel.bias")``, ``"paper"`` (the
        six of Tables 2-3, default) or ``"all"`` (the 12 modelled terms: bias, white_noise,
        random_walk, bias_instability, scale_factor, misalignment of each triad), and the
        initial-condition terms ``init.attitude``, ``init.velocity``, ``init.position``,
        ``init.azimuth`` (:data:`INIT_TERMS`, initial covariance blocks).
    output_every : output period [s], a multiple of T0; outputs at t[0], t[0] + output_every, …
        (the Monte Carlo's output times for the same value).
    gravity_model, spin_axis_B : gravity model of the SINS by name ('central', 'j2', 'wgs84'; each
        adds its own gravity gradient); j2/wgs84 need spin_axis_B (no default).
    gravity_gradient : False sets G = 0 (a SINS without gravity, free space).
    store_covariance : also return the (n_out, 9, 9) covariance of [dR_B, dV_B, phi_B].
    scalar : ``"double"`` or ``"float"`` (the propagation's arithmetic; results float64).
    init, alignment : as for :func:`sins.monte_carlo` (docs/alignment.md): the init.* σ, and the
        pad alignment, modelled exactly to first order (φ_B(0) a linear function of the window
        means of the sensor states, with its cross-covariance to them at lift-off).

    Returns
    -------
    CovarianceResult (σ per axis (n_out, 3) in m, m/s, rad; see the module docstring).

    Raises
    ------
    ValueError / TypeError naming the argument (unknown term, bad truth array, negative σ, …).

    Notes
    -----
    The model is the exact first-order linearisation of the single-subsample increment
    mechanization (docs/covariance.md §2); with 2–4 coning subsamples it differs from the
    mechanization by O(N·|Δθ|) relative, far below Monte Carlo resolution. Cost O(n·(9 + m)²)
    with m ≤ 36 sensor states; :func:`error_budget` is faster per term.
    """
    terms, kw = _kwargs(truth, gyro, accel, terms, output_every, gravity_model, spin_axis_B, gravity_gradient, scalar,
                        init, alignment)
    d = _core._covariance(budget=False, store_covariance=bool(store_covariance), **kw)
    return CovarianceResult._from_core(d, terms)


@dataclass
class ErrorBudget:
    """Per-term covariance results and their root-sum-square (``total``)."""

    terms: tuple[str, ...]
    contributions: dict[str, CovarianceResult]
    total: CovarianceResult
    wall_time: float = 0.0

    @property
    def t(self) -> np.ndarray:
        return self.total.t

    def index_at(self, t: float) -> int:
        """Index of the output time nearest to ``t`` [s] (ValueError if beyond half a period)."""
        return _nearest_output(self.total.t, t)

    def table(self, t: float = 500.0) -> list[dict]:
        """Budget rows at time ``t`` [s]: one per term, then the RSS.

        Columns: ``term``; ``R_axis_m``, ``V_axis_mps``, ``theta_axis_deg`` (pooled per-axis σ,
        √(Σ_axes σ²/3)); ``R_3d_m``, ``V_3d_mps``, ``theta_3d_deg`` (√(Σ_axes σ²)); and
        ``R_share_pct`` … (the term's share of the total variance, %, summing to 100).
        """
        i = self.index_at(t)
        rows = []
        tot = {q: getattr(self.total, f"sigma3d_{'phi' if q == 'theta' else q}")[i] ** 2 for q, *_ in _QTY}
        for name, res in list(self.contributions.items()) + [("RSS", self.total)]:
            row: dict = {"term": name, "t_s": float(self.total.t[i])}
            for q, key, unit, f in _QTY:
                short = "phi" if q == "theta" else q
                suffix = {"m": "m", "m/s": "mps", "deg": "deg"}[unit]
                row[f"{q}_axis_{suffix}"] = float(getattr(res, f"sigma_{short}")[i] * f)
                row[f"{q}_3d_{suffix}"] = float(getattr(res, f"sigma3d_{short}")[i] * f)
                v = getattr(res, f"sigma3d_{short}")[i] ** 2
                row[f"{q}_share_pct"] = float(100.0 * v / tot[q]) if tot[q] > 0 else 0.0
            rows.append(row)
        return rows

    def write_csv(self, path, t: float = 500.0) -> None:
        """The table at ``t`` as CSV into ``path`` (written atomically) or an open text file."""
        _write_table_csv(self.table(t), path)

    def markdown(self, t: float = 500.0) -> str:
        rows = self.table(t)
        ts = rows[0]["t_s"]
        lines = [
            f"Error budget at t = {ts:g} s (linear covariance analysis; σ per axis pooled as "
            f"√(Σσ²/3), 3-D as √(Σσ²); share = the term's part of the total variance).",
            "",
            "| term | σ_R per axis, m | σ_R 3-D, m | σ_V per axis, m/s | σ_V 3-D, m/s | σ_θ per axis, ° "
            "| σ_θ 3-D, ° | share R | share V | share θ |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            name = f"**{r['term']}**" if r["term"] == "RSS" else f"`{r['term']}`"
            lines.append(
                f"| {name} | {r['R_axis_m']:.4g} | {r['R_3d_m']:.4g} | {r['V_axis_mps']:.4g} | {r['V_3d_mps']:.4g} "
                f"| {r['theta_axis_deg']:.3g} | {r['theta_3d_deg']:.3g} | {r['R_share_pct']:.1f} % "
                f"| {r['V_share_pct']:.1f} % | {r['theta_share_pct']:.1f} % |"
            )
        return "\n".join(lines) + "\n"

    def plot(self, path) -> None:
        """Two rows × three columns (R, V, θ): σ(t) of each term and the RSS on a log axis, and the
        stacked share of the total variance per term over time."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 3, figsize=(15, 8), sharex=True)
        t = self.total.t
        colors = plt.get_cmap("tab10" if len(self.terms) <= 10 else "tab20")
        for col, (q, key, unit, f) in enumerate(_QTY):
            short = "phi" if q == "theta" else q
            ax, ax2 = axes[0, col], axes[1, col]
            var = np.array([getattr(self.contributions[n], f"sigma3d_{short}") ** 2 for n in self.terms])
            tot = getattr(self.total, f"sigma3d_{short}") ** 2
            for j, n in enumerate(self.terms):
                s = getattr(self.contributions[n], f"sigma_{short}") * f
                if np.any(s > 0):
                    ax.plot(t, s, color=colors(j), lw=1.2, label=n)
            ax.plot(t, getattr(self.total, f"sigma_{short}") * f, color="black", lw=1.5, ls="--", label="RSS")
            ax.set_yscale("log")
            ax.set_title(f"σ per axis of δ{q if q != 'theta' else 'θ'} [{unit}]")
            ax.grid(True, which="both", alpha=0.3)
            with np.errstate(invalid="ignore", divide="ignore"):
                share = np.where(tot > 0, 100.0 * var / np.where(tot > 0, tot, 1.0), 0.0)
            ax2.stackplot(t, share, colors=[colors(j) for j in range(len(self.terms))], labels=list(self.terms))
            ax2.set_ylim(0, 100)
            ax2.set_ylabel("share of variance [%]")
            ax2.set_xlabel("t [s]")
            ax2.grid(True, alpha=0.3)
        axes[0, 0].legend(fontsize=8, loc="lower right")
        fig.suptitle("Linear covariance error budget (per term, and root-sum-square)")
        fig.tight_layout()
        save_figure(fig, path, dpi=110)
        plt.close(fig)

    def as_dict(self) -> dict[str, np.ndarray]:
        out = {f"total.{k}": v for k, v in self.total.as_dict().items()}
        for n, r in self.contributions.items():
            out.update({f"{n}.{k}": v for k, v in r.as_dict().items()})
        out["terms"] = np.array(",".join(self.terms))
        return out


def error_budget(
    truth,
    gyro=None,
    accel=None,
    terms: str | Iterable[str] = PAPER_TERMS,
    output_every: float = 1.0,
    gravity_model: str = "central",
    spin_axis_B=None,
    gravity_gradient: bool = True,
    store_covariance: bool = False,
    scalar: str = "double",
    init=None,
    alignment=None,
) -> ErrorBudget:
    """Error budget: each term's σ(t) on its own and their root-sum-square, in one pass.

    Same parameters as :func:`covariance`. Each term is propagated with the cheapest exact scheme
    for its structure (a 9×3 sensitivity for constant biases, a 9×9 covariance for white noise,
    augmented 12×12 blocks for random walks and Gauss–Markov states); ``total`` is the per-axis
    RSS (equal to the joint :func:`covariance` of all the terms, as the terms are independent).

    Returns
    -------
    ErrorBudget with ``contributions[name]`` and ``total`` (CovarianceResult each), and
    ``table(t)``, ``write_csv``, ``markdown``, ``plot`` for reports.
    """
    t0 = time.perf_counter()
    terms, kw = _kwargs(truth, gyro, accel, terms, output_every, gravity_model, spin_axis_B, gravity_gradient, scalar,
                        init, alignment)
    d = _core._covariance(budget=True, store_covariance=bool(store_covariance), **kw)
    contributions = {n: CovarianceResult._from_core(r, (n,)) for n, r in zip(d["terms"], d["contributions"])}
    total = CovarianceResult._from_core(d["total"], terms)
    return ErrorBudget(terms, contributions, total, time.perf_counter() - t0)


#: The aided error state's layout (flight/error_state_layout.hpp, 15 states): slices of P and Σ.
AIDED_STATES = {"R_B": slice(0, 3), "V_B": slice(3, 6), "phi_B": slice(6, 9), "gyro_bias": slice(9, 12),
                "accel_bias": slice(12, 15)}


#: Table units of the aided states: state -> (unit, column suffix, factor SI -> unit).
AIDED_UNITS = {"R_B": ("m", "m", 1.0), "V_B": ("m/s", "mps", 1.0), "phi_B": ("°", "deg", _RAD2DEG),
               "gyro_bias": ("°/h", "deg_h", 1.0 / float(_core.deg_per_hour(1.0))),
               "accel_bias": ("µg", "ug", 1.0 / float(_core.micro_g(1.0)))}


def _write_table_csv(rows: list[dict], path) -> None:
    """Budget rows as CSV (floats to 10 significant digits) into ``path`` (written atomically) or an
    open text file."""
    if not hasattr(path, "write"):
        with atomic_write(path, "w") as fh:
            _write_table_csv(rows, fh)
        return
    w = csv.DictWriter(path, fieldnames=list(rows[0].keys()))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})


def _nearest_output(tt: np.ndarray, t: float) -> int:
    """Index of the output time nearest to ``t`` [s] (ValueError naming t if beyond half a period)."""
    i = int(np.argmin(np.abs(tt - t)))
    step = tt[1] - tt[0] if tt.size > 1 else 0.0
    if abs(tt[i] - t) > 0.5 * step + 1e-9:
        raise ValueError(f"t: {t} s is outside the output times [{tt[0]}, {tt[-1]}] s")
    return i


@dataclass
class AidedCovarianceResult:
    """P (the filter's) and Σ (the truth's) of the GNSS-aided system, (n_out, 15, 15) in the layout of
    :data:`AIDED_STATES` (SI: m, m/s, rad, rad/s, m/s²). ``sigma_X`` (n_out, 3) is the true σ of
    state X (``R_B``, ``V_B``, ``phi_B``, ``gyro_bias``, ``accel_bias``), ``sigma_X_filter`` the
    filter's; with ``budget=True``, ``terms`` and ``contribution`` (term → (n_out, 15, 15), adding up
    to ``P_true``) and ``sigma_term[term][X]`` (n_out, 3).

    ``rms_R_B``, ``rms_V_B``, ``rms_phi_B`` (n_out, 3) are the true per-axis RMS about zero, what a
    Monte Carlo's ``rms_*`` estimates (the names of :class:`CovarianceResult`): Σ is the mean square
    about zero (the aided covariance models no fixed, deterministic error), so they equal
    ``sigma_R_B`` …. :meth:`table`, :meth:`write_csv`, :meth:`markdown` give the per-term budget as
    :class:`ErrorBudget` does, one column group per aided state."""

    t: np.ndarray
    P_filter: np.ndarray = field(repr=False)
    P_true: np.ndarray = field(repr=False)
    fixes_applied: int = 0
    terms: tuple[str, ...] = ()
    contribution: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        def diag_sigma(P: np.ndarray, sl: slice) -> np.ndarray:
            return np.sqrt(np.clip(np.diagonal(P[:, sl, sl], axis1=1, axis2=2), 0.0, None))

        for key, sl in AIDED_STATES.items():
            setattr(self, f"sigma_{key}", diag_sigma(self.P_true, sl))
            setattr(self, f"sigma_{key}_filter", diag_sigma(self.P_filter, sl))
        for key in ("R_B", "V_B", "phi_B"):
            setattr(self, f"rms_{key}", getattr(self, f"sigma_{key}"))
        self.sigma_term = {name: {key: diag_sigma(C, sl) for key, sl in AIDED_STATES.items()}
                           for name, C in self.contribution.items()}

    def index_at(self, t: float) -> int:
        """Index of the output time nearest to ``t`` [s] (ValueError if beyond half a period)."""
        return _nearest_output(self.t, t)

    def table(self, t: float | None = None) -> list[dict]:
        """Budget rows at time ``t`` [s] (default the last output): one per term of the budget
        (``budget=True``; none without), then ``RSS`` (Σ itself, the terms' sum).

        Columns: ``term``, ``t_s``; per aided state X of :data:`AIDED_STATES` with its unit suffix u
        of :data:`AIDED_UNITS` (m, mps, deg, deg_h, ug): ``X_axis_u`` (pooled per-axis σ,
        √(Σ_axes σ²/3)), ``X_3d_u`` (√(Σ_axes σ²)) and ``X_share_pct`` (the term's share of Σ's
        variance of X, %, summing to 100), e.g. ``R_B_axis_m``, ``gyro_bias_3d_deg_h``."""
        i = len(self.t) - 1 if t is None else self.index_at(t)
        total = {key: float(np.sum(getattr(self, f"sigma_{key}")[i] ** 2)) for key in AIDED_STATES}
        rows = []
        for name, sig in list(self.sigma_term.items()) + [("RSS", {k: getattr(self, f"sigma_{k}") for k in AIDED_STATES})]:
            row: dict = {"term": name, "t_s": float(self.t[i])}
            for key, (_unit, suffix, f) in AIDED_UNITS.items():
                v = float(np.sum(sig[key][i] ** 2))
                row[f"{key}_axis_{suffix}"] = math.sqrt(v / 3.0) * f
                row[f"{key}_3d_{suffix}"] = math.sqrt(v) * f
                row[f"{key}_share_pct"] = 100.0 * v / total[key] if total[key] > 0 else 0.0
            rows.append(row)
        return rows

    def write_csv(self, path, t: float | None = None) -> None:
        """The table at ``t`` as CSV into ``path`` (written atomically) or an open text file."""
        _write_table_csv(self.table(t), path)

    def markdown(self, t: float | None = None) -> str:
        """The table at ``t`` as Markdown: the 3-D σ and the share of each aided state per term."""
        rows = self.table(t)
        head = " | ".join(f"σ_{k} 3-D, {u} | share" for k, (u, _s, _f) in AIDED_UNITS.items())
        lines = [f"Aided error budget at t = {rows[0]['t_s']:g} s (GNSS-aided linear covariance: the true error "
                 f"covariance Σ split by source; 3-D as √(Σσ²); share = the source's part of Σ's variance; "
                 f"{self.fixes_applied} fixes applied).", "",
                 f"| term | {head} |", "|---|" + "---|---|" * len(AIDED_UNITS)]
        for r in rows:
            name = f"**{r['term']}**" if r["term"] == "RSS" else f"`{r['term']}`"
            cells = [f"{r[f'{k}_3d_{s}']:.4g} | {r[f'{k}_share_pct']:.1f} %" for k, (_u, s, _f) in AIDED_UNITS.items()]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    def as_dict(self) -> dict[str, np.ndarray]:
        """All arrays as a flat dict (for ``np.savez``): t, P_filter, P_true, fixes_applied, terms,
        sigma_X and sigma_X_filter per aided state, and per budget term ``TERM.P`` and ``TERM.sigma_X``."""
        out = {"t": self.t, "P_filter": self.P_filter, "P_true": self.P_true,
               "fixes_applied": np.array(self.fixes_applied), "terms": np.array(",".join(self.terms))}
        for key in AIDED_STATES:
            out[f"sigma_{key}"] = getattr(self, f"sigma_{key}")
            out[f"sigma_{key}_filter"] = getattr(self, f"sigma_{key}_filter")
        for name, C in self.contribution.items():
            out[f"{name}.P"] = C
            out.update({f"{name}.sigma_{key}": v for key, v in self.sigma_term[name].items()})
        return out


def aided_covariance(
    truth,
    gnss,
    gyro=None,
    accel=None,
    terms: str | Iterable[str] = PAPER_TERMS,
    aided=None,
    init=None,
    output_every: float = 1.0,
    coning_samples: int = 2,
    budget: bool = False,
) -> AidedCovarianceResult:
    """Linear covariance of the GNSS-aided system along a truth (docs/aided_navigation.md §6): the
    15-state filter run along the truth, its own P and the true Σ of its errors.

    The truth model and the filter model are given exactly as to :func:`sins.monte_carlo` (whose
    Monte Carlo of the same settings Σ predicts): ``gyro``, ``accel``, ``terms``, ``init`` the truth
    (the sensors of the terms that are on, the σ of the init terms that are on), ``gnss`` the fixes
    (schedule, outages, latency, their white σ), ``aided`` the filter (default: the truth's model).
    The gravity model is the truth's (:func:`sins.trajectory.truth_gravity`). Truth terms the 15-state
    filter has no state for — scale-factor σ's, a Gauss–Markov GNSS position error, a lever arm the
    filter is wrong about (``aided={"lever_arm_S": ...}`` differing from ``gnss["lever_arm_S"]``) —
    are appended to the truth as states of their own (docs/aided_navigation.md §6.2). Not modelled
    (refused, ValueError naming the field): fixed scale factors, misalignments, quantization,
    init.azimuth.

    ``budget=True`` adds each truth source's share of Σ (``terms``, ``contribution``): the initial
    errors, each sensor term, the GNSS position and velocity noise, the GNSS Gauss–Markov error, the
    lever-arm error, adding up to Σ.
    """
    terms = parse_terms(terms)
    gyro = default_sensor("gyro") if gyro is None else gyro
    accel = default_sensor("accel") if accel is None else accel
    aid = aiding_config(truth, gnss, aided, terms, init)
    if aid is None:
        raise ValueError("gnss: the aided covariance needs the GNSS (a dict of simulate_gnss's keywords)")
    g = truth_gravity(truth)
    d = _core._aided_covariance(truth, gyro, accel, list(terms), plain_mapping(init, "init"), aiding_for_core(aid),
                                output_stride=truth_output_stride(truth, output_every),
                                coning_samples=int(coning_samples), gravity_model=g["gravity_model"],
                                spin_axis_B=g["spin_axis_B"], budget=bool(budget))
    contribution = dict(zip(d["terms"], d["contribution"])) if budget else {}
    return AidedCovarianceResult(t=d["t"], P_filter=d["P_filter"], P_true=d["P_true"],
                                 fixes_applied=int(d["fixes_applied"]), terms=tuple(d.get("terms", ())),
                                 contribution=contribution)
