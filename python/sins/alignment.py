"""Pre-launch (pad) alignment and initial-condition errors (docs/alignment.md).

The computation is C++ (``include/sins/analysis/pad_alignment.hpp``, ``initial_errors.hpp``),
reached through the ``init=`` and ``alignment=`` arguments of :func:`sins.monte_carlo`,
:func:`sins.covariance` and :func:`sins.error_budget`:

- ``init = {"attitude_sigma_B": [rad], "velocity_sigma_B": [m/s], "position_sigma_B": [m]}`` —
  the σ of the terms ``init.attitude``, ``init.velocity``, ``init.position`` (per base axis);
- ``alignment = {"time": T_align [s], "azimuth": "optical" | "gyrocompass", "azimuth_sigma": [rad]}``
  — the realization's own sensor errors corrupt the pad (at rest at the truth's first sample) over
  T_align; levelling from the mean accelerometers, azimuth from an optical reference (true +
  ``init.azimuth`` error of σ_az) or gyrocompassed from the mean gyros; the flight starts from that
  attitude and the sensor errors continue into it.

This module holds the layer above: the comparison "sensor biases with alignment" vs "perfect
initial attitude" (:func:`comparison`, :func:`plot_comparison`) and the paper-style rows of the
initial-condition and alignment terms (:func:`table_rows`, :func:`markdown`). The command-line
options shared by ``montecarlo`` and ``budget`` are in :mod:`sins.commands.common`, the paper
job's section in :func:`sins.paper.alignment_section` (written by :func:`sins.reports.write_alignment`).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .budget import covariance, error_budget
from .io import save_figure
from .montecarlo import monte_carlo

__all__ = [
    "ARCSEC", "DEFAULT_ALIGN_TIME", "DEFAULT_AZIMUTH_SIGMA_ARCSEC", "DEFAULT_INIT",
    "comparison", "plot_comparison", "table_rows", "markdown",
]

#: One arcsecond [rad].
ARCSEC = math.pi / 180.0 / 3600.0
#: Default alignment window T_align [s].
DEFAULT_ALIGN_TIME = 60.0
#: Default σ_az of the optical azimuth reference [arcsec] (illustrative, docs/alignment.md §4).
DEFAULT_AZIMUTH_SIGMA_ARCSEC = 10.0
#: Default σ of the init.* terms per base axis (illustrative, docs/alignment.md §4): attitude
#: [arcsec], velocity [m/s], position [m].
DEFAULT_INIT = {"attitude_arcsec": 20.0, "velocity_m_s": 0.01, "position_m": 5.0}


# ---- the comparison and the paper-style rows ----------------------------------------------------

def default_alignment(azimuth: str = "optical", time: float = DEFAULT_ALIGN_TIME,
                      azimuth_sigma_arcsec: float = DEFAULT_AZIMUTH_SIGMA_ARCSEC) -> dict[str, Any]:
    """The ``alignment=`` dict of the defaults above."""
    return {"time": float(time), "azimuth": azimuth, "azimuth_sigma": azimuth_sigma_arcsec * ARCSEC}


def comparison(truth, terms=("gyro.bias", "accel.bias"), gyro=None, accel=None, alignment=None,
               output_every: float = 1.0, runs: int = 0, seed: int = 1, threads: int = 0, **gravity) -> dict:
    """σ(t) of ``terms`` with the pad alignment (``alignment``, default optical, 60 s) and with a
    perfect initial attitude: ``{"aligned": CovarianceResult, "perfect": CovarianceResult}``, plus
    the Monte Carlo of each (``"aligned_mc"``, ``"perfect_mc"``) when ``runs`` ≥ 2."""
    alignment = default_alignment() if alignment is None else dict(alignment)
    out = {
        "terms": tuple(terms), "alignment": alignment,
        "aligned": covariance(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every,
                                   alignment=alignment, **gravity),
        "perfect": covariance(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every, **gravity),
    }
    if runs >= 2:
        kw = dict(gyro=gyro, accel=accel, terms=terms, runs=runs, seed=seed, threads=threads,
                  output_every=output_every, progress=False, **gravity)
        out["aligned_mc"] = monte_carlo(truth, alignment=alignment, **kw)
        out["perfect_mc"] = monte_carlo(truth, **kw)
    return out


def plot_comparison(cmp: dict, path) -> None:
    """Top: σ_R, σ_V, σ_θ (pooled per axis) vs t, aligned vs perfect initial attitude (covariance
    lines, Monte Carlo markers when present). Bottom: the ratio aligned / perfect of σ_R and σ_V per
    base axis (x down-range, y up at the pad, z cross-range) — the horizontal axes show the
    cancellation of the accelerometer bias by the level error — and σ_θ per axis."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.5, 8.0))  # matplotlib's object API: no pyplot state, no display needed
    axes = fig.subplots(2, 3)
    az = cmp["alignment"]["azimuth"]
    labels = {"perfect": "perfect initial attitude",
              "aligned": f"pad alignment ({az} azimuth, {cmp['alignment']['time']:g} s)"}
    colors = {"perfect": "tab:blue", "aligned": "tab:red"}
    qty = (("R", "R_B", "m", 1.0, "position σ_R"), ("V", "V_B", "m/s", 1.0, "velocity σ_V"),
           ("phi", "phi_B", "deg", 180.0 / math.pi, "attitude σ_θ"))
    for ax, (short, _key, unit, scale, title) in zip(axes[0], qty):
        for key in ("perfect", "aligned"):
            c = cmp[key]
            ax.plot(c.t, getattr(c, f"sigma_{short}") * scale, color=colors[key], label=labels[key] + " (covariance)")
            mc = cmp.get(key + "_mc")
            if mc is not None:
                every = max(1, len(mc.t) // 25)
                ax.plot(mc.t[::every], getattr(mc, f"rms_{short}")[::every] * scale, "o", ms=3.5, mfc="none",
                        color=colors[key], label=labels[key] + f" (Monte Carlo, {mc.runs} runs)")
        ax.set_yscale("log")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{title} [{unit}], pooled per axis")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="lower right")
    axis_names = ("x (down-range)", "y (up at the pad)", "z (cross-range)")
    styles = ("-", "--", ":")
    a, p = cmp["aligned"], cmp["perfect"]
    for ax, (short, key, unit, scale, title) in zip(axes[1, :2], qty[:2]):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = getattr(a, f"sigma_{key}") / getattr(p, f"sigma_{key}")
        for i in range(3):
            ax.plot(a.t[1:], ratio[1:, i], styles[i], color="k", label=axis_names[i])
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{title}: aligned / perfect, per base axis")
        ax.set_ylim(0.0, max(2.0, float(np.nanmax(ratio[1:])) * 1.05))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    ax = axes[1, 2]
    for key in ("perfect", "aligned"):
        s = getattr(cmp[key], "sigma_phi_B") * (180.0 / math.pi)
        for i in range(3):
            ax.plot(cmp[key].t, np.maximum(s[:, i], 1e-12), styles[i], color=colors[key],
                    label=f"{key}: {axis_names[i]}")
    ax.set_yscale("log")
    ax.set_ylim(1e-5, None)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("attitude σ_θ per base axis [deg]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    fig.suptitle(f"Sensor biases ({' + '.join(cmp['terms'])}): with pad alignment vs perfect initial attitude")
    # Fixed margins, those tight_layout finds for this figure (tight_layout would draw it once more).
    fig.subplots_adjust(left=0.0575, right=0.989, bottom=0.073, top=0.941, wspace=0.211, hspace=0.202)
    save_figure(fig, path, dpi=110)


def _rows_spec(init: dict, alignment: dict) -> list[tuple[str, tuple[str, ...], dict | None]]:
    opt = dict(alignment, azimuth="optical")
    gc = dict(alignment, azimuth="gyrocompass")
    return [
        ("init.attitude", ("init.attitude",), None),
        ("init.velocity", ("init.velocity",), None),
        ("init.position", ("init.position",), None),
        ("init.azimuth (optical alignment)", ("init.azimuth",), opt),
        ("gyro.bias, perfect initial attitude", ("gyro.bias",), None),
        ("gyro.bias, optical alignment", ("gyro.bias",), opt),
        ("gyro.bias, gyrocompass alignment", ("gyro.bias",), gc),
        ("accel.bias, perfect initial attitude", ("accel.bias",), None),
        ("accel.bias, optical alignment", ("accel.bias",), opt),
        ("gyro.bias + accel.bias, perfect initial attitude", ("gyro.bias", "accel.bias"), None),
        ("gyro.bias + accel.bias, optical alignment", ("gyro.bias", "accel.bias"), opt),
    ]


def table_rows(truth, t: float = 500.0, gyro=None, accel=None, init=None, alignment=None, runs: int = 0,
               seed: int = 1, threads: int = 0, output_every: float = 1.0, **gravity) -> list[dict]:
    """Paper-style rows (σ_R [m], σ_V [m/s], σ_θ [deg] at ``t``, pooled per axis) of the init.*
    terms and of the bias terms with and without the pad alignment, from the linear covariance
    (three error budgets: perfect attitude, optical, gyrocompass; a sum of terms is the RSS of their
    contributions, the terms being independent); with ``runs`` ≥ 2 also the Monte Carlo's per-axis
    RMS of each row (seed + row index)."""
    init = {"attitude_sigma_B": DEFAULT_INIT["attitude_arcsec"] * ARCSEC,
            "velocity_sigma_B": DEFAULT_INIT["velocity_m_s"], "position_sigma_B": DEFAULT_INIT["position_m"]} \
        if init is None else dict(init)
    alignment = default_alignment() if alignment is None else dict(alignment)
    spec = _rows_spec(init, alignment)
    budgets = {}
    for key, al, terms in (("perfect", None, ("init.attitude", "init.velocity", "init.position", "gyro.bias", "accel.bias")),
                           ("optical", dict(alignment, azimuth="optical"), ("init.azimuth", "gyro.bias", "accel.bias")),
                           ("gyrocompass", dict(alignment, azimuth="gyrocompass"), ("gyro.bias",))):
        budgets[key] = error_budget(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every,
                                         init=init, alignment=al, **gravity)
    rows = []
    for i, (label, terms, al) in enumerate(spec):
        b = budgets["perfect" if al is None else al["azimuth"]]
        k = int(np.argmin(np.abs(b.total.t - t)))
        var = {q: sum(getattr(b.contributions[n], f"sigma_{q}")[k] ** 2 for n in terms) for q in ("R", "V", "phi")}
        row = {"case": label, "t": float(b.total.t[k]), "sigma_R_m": float(np.sqrt(var["R"])),
               "sigma_V_m_s": float(np.sqrt(var["V"])), "sigma_theta_deg": float(np.degrees(np.sqrt(var["phi"])))}
        if runs >= 2:
            mc = monte_carlo(truth, gyro=gyro, accel=accel, terms=terms, runs=runs, seed=seed + i, threads=threads,
                                  output_every=output_every, progress=False, init=init, alignment=al, **gravity)
            row.update(mc_rms_R_m=float(mc.rms_R[k]), mc_rms_V_m_s=float(mc.rms_V[k]),
                       mc_rms_theta_deg=float(np.degrees(mc.rms_phi[k])), runs=int(runs))
        rows.append(row)
    return rows


def markdown(rows: list[dict]) -> str:
    """The rows as a Markdown table."""
    mc = "mc_rms_R_m" in rows[0] if rows else False
    head = "| case | σ_R, m | σ_V, m/s | σ_θ, ° |" + (" MC σ_R, m | MC σ_V, m/s | MC σ_θ, ° |" if mc else "")
    sep = "|---|---|---|---|" + ("---|---|---|" if mc else "")
    lines = [head, sep]
    for r in rows:
        s = f"| {r['case']} | {r['sigma_R_m']:.4g} | {r['sigma_V_m_s']:.4g} | {r['sigma_theta_deg']:.3g} |"
        if mc:
            s += f" {r['mc_rms_R_m']:.4g} | {r['mc_rms_V_m_s']:.4g} | {r['mc_rms_theta_deg']:.3g} |"
        lines.append(s)
    return "\n".join(lines) + "\n"
