"""Figures of the paper job (PNG, matplotlib's object API: no pyplot state, no display needed).

- ``fig4_ideal_mode.png``    ideal mode errors (paper Fig. 4);
- ``fig5_eq12.png``          30 realizations of one attitude-error axis with σ_WN = 0.0041 rad/s, and
                             σ(t) against σ_WN·√(T0·t) (paper Fig. 5, eq. 12);
- ``fig6_gyro_terms.png``    σ(t) of position, velocity, attitude for each gyro term (paper Fig. 6 a–c);
- ``fig7_accel_terms.png``   the same for the accelerometer terms (not in the paper);
- ``fig_trajectory.png``     the trajectory overview.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["make_figures", "figure_ideal", "figure_eq12", "figure_terms", "figure_trajectory"]

_AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")
_RAD2DEG = 180.0 / math.pi


def _paper():
    from . import paper
    return paper


def _figure(rows: int, cols: int, size: tuple[float, float]):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def figure_ideal(job: Any):
    """Paper Fig. 4: errors of the ideal (error-free) mode, per base-frame axis."""
    p = _paper()
    fig, axes = _figure(1, 3, (13, 3.8))
    t = job.t
    for ax, (q, (_a, unit, scale, sym)) in zip(axes[0], p.QUANTITIES.items()):
        x = job.ideal[q] * scale
        for i, name in enumerate("xyz"):
            ax.plot(t, x[:, i], color=_AXIS_COLORS[i], lw=1.0, label=f"{name}_B")
        word = {"R": "position error δR", "V": "velocity error δV", "theta": "attitude error φ"}[q]
        ax.set_title(f"{word}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(f"{word.split()[-1]} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 4 — ideal mode (error-free IMU fed to the SINS): errors are round-off")
    return fig


def figure_eq12(job: Any, axis: int = 2):
    """Paper Fig. 5: realizations of φ_axis and σ(t) vs eq. (12) σ_WN·√(T0·t)."""
    e = job.eq12
    t = e["t"]
    st = e["stats"]
    fig, axes = _figure(1, 2, (12, 4.2))
    ax = axes[0, 0]
    runs = e["runs_phi_B"][:, :, axis] * _RAD2DEG
    for r in runs:
        ax.plot(t, r, lw=0.6, alpha=0.7)
    ax.set_title(f"{runs.shape[0]} realizations of φ_{'xyz'[axis]} (σ_WN = {e['sigma_wn']} rad/s, T0 = {e['T0']:g} s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"attitude error φ_{'xyz'[axis]} (base frame) [deg]")
    ax.grid(True, alpha=0.3)
    ax = axes[0, 1]
    ax.fill_between(t, st["rms_axis_lo"] * _RAD2DEG, st["rms_axis_hi"] * _RAD2DEG, color="tab:blue", alpha=0.2,
                    label="95 % interval (chi-square)")
    ax.plot(t, st["rms_axis"] * _RAD2DEG, color="tab:blue", lw=1.4, label="Monte Carlo σ_θ (per-axis RMS)")
    single = np.sqrt(np.mean(e["runs_phi_B"][:, :, axis] ** 2, axis=0)) * _RAD2DEG
    ax.plot(t, single, color="tab:cyan", lw=0.8, alpha=0.8, label=f"Monte Carlo RMS of φ_{'xyz'[axis]} only")
    ax.plot(t, e["expected"] * _RAD2DEG, color="tab:red", lw=1.6, ls="--", label="eq. (12): σ_WN·√(T0·t)")
    ax.set_title("σ of the attitude error vs eq. (12)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("σ_θ [deg]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Fig. 5 — check of the gyro white-noise model against eq. (12)")
    return fig


def figure_terms(job: Any, terms: tuple[str, ...], title: str):
    """σ(t) of position, velocity, attitude (columns) for each term (rows): Monte Carlo per-axis RMS
    with its 95 % band, 3-D RMS, covariance σ, and the paper's value at 500 s."""
    p = _paper()
    fig, axes = _figure(len(terms), 3, (14, 3.3 * len(terms)))
    t = job.t
    for i, term in enumerate(terms):
        e = job.experiments[term]
        for j, (q, (_a, unit, scale, sym)) in enumerate(p.QUANTITIES.items()):
            ax = axes[i, j]
            st = e.stats[q]
            ax.fill_between(t, st["rms_axis_lo"] * scale, st["rms_axis_hi"] * scale, color="tab:blue", alpha=0.2,
                            label="95 % interval")
            ax.plot(t, st["rms_axis"] * scale, color="tab:blue", lw=1.4, label="Monte Carlo, per-axis RMS")
            ax.plot(t, st["rms3d"] * scale, color="tab:purple", lw=0.9, ls=":", label="Monte Carlo, 3-D RMS")
            if e.cov_axis is not None:
                ax.plot(t, e.cov_axis[q] * scale, color="black", lw=1.0, ls="--", label="covariance σ (per-axis)")
            paper_v = p.PAPER_SIGMAS[term][j]
            ax.plot([t[job.k_table]], [paper_v], marker="*", ms=11, color="tab:red", ls="none",
                    label="paper, t = 500 s")
            ax.set_xlabel("t [s]")
            ax.set_ylabel(f"{sym} [{unit}]")
            ax.grid(True, alpha=0.3)
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
            letter = "abcdefgh"[i]
            if j == 0:
                ax.set_title(f"{letter}) {p.TERM_LABELS[term]}: position", loc="left", fontsize=10)
            else:
                ax.set_title({"V": "velocity", "theta": "attitude"}[q], loc="left", fontsize=10)
    axes[0, 0].legend(loc="upper left", fontsize=7)
    fig.suptitle(title)
    return fig


def figure_trajectory(job: Any):
    """Overview of the truth trajectory (decimated to the output times)."""
    tr = job.trajectory
    t = tr["t"]
    fig, axes = _figure(2, 3, (14, 7))
    r = np.linalg.norm(tr["R_B"], axis=1)
    v = np.linalg.norm(tr["V_B"], axis=1)
    # Height above the launch-site radius (the pad radius |R(0)| minus the pad altitude is the
    # Earth model's radius there; the solver's cutoff altitude is in the report).
    ax = axes[0, 0]
    ax.plot(t, (r - r[0]) / 1e3)
    ax.set_ylabel("|R_B| − |R_B(0)| [km]")
    ax.set_title("height above the pad radius")
    ax = axes[0, 1]
    ax.plot(t, v / 1e3, label="|V_B| (inertial)")
    mu = 3.986004418e14
    ax.plot(t, np.sqrt(mu / r) / 1e3, ls="--", label="circular speed √(μ/|R|)")
    ax.set_ylabel("speed [km/s]")
    ax.legend(fontsize=8)
    ax.set_title("speed")
    ax = axes[0, 2]
    ax.plot(tr["R_B"][:, 0] / 1e3, (tr["R_B"][:, 1]) / 1e3)
    ax.set_xlabel("x_B (down-range) [km]")
    ax.set_ylabel("y_B (up at the pad) [km]")
    ax.set_title("ground track in the launch plane (base frame)")
    ax.set_aspect("equal", adjustable="datalim")
    ax = axes[1, 0]
    if "euler" in tr:
        for i, name in enumerate(("pitch ϑ", "yaw ψ", "roll γ")):
            ax.plot(t, tr["euler"][:, i] * _RAD2DEG, color=_AXIS_COLORS[i], label=name)
        ax.legend(fontsize=8)
    ax.set_ylabel("angle [deg]")
    ax.set_title("attitude (base → body)")
    ax = axes[1, 1]
    if "f_S" in tr:
        for i, name in enumerate("xyz"):
            ax.plot(t, tr["f_S"][:, i], color=_AXIS_COLORS[i], label=f"f_S{name}")
        ax.legend(fontsize=8)
    ax.set_ylabel("specific force [m/s²]")
    ax.set_title("accelerometer truth f_S")
    ax = axes[1, 2]
    if "omega_S" in tr:
        for i, name in enumerate("xyz"):
            ax.plot(t, tr["omega_S"][:, i] * _RAD2DEG, color=_AXIS_COLORS[i], label=f"ω_S{name}")
        ax.legend(fontsize=8)
    ax.set_ylabel("angular rate [deg/s]")
    ax.set_title("gyro truth ω_S")
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        if ax is not axes[0, 2]:
            ax.set_xlabel("t [s]")
    fig.suptitle("Default launch-vehicle scenario (truth trajectory, sampled every output interval)")
    return fig


def make_figures(job: Any, out: str | os.PathLike, traj: Any = None) -> dict[str, str]:
    """Write every figure into ``out``; returns {key: file name}."""
    p = _paper()
    out = Path(out)
    figs = {
        "trajectory": ("fig_trajectory.png", lambda: figure_trajectory(job)),
        "fig4": ("fig4_ideal_mode.png", lambda: figure_ideal(job)),
        "fig5": ("fig5_eq12.png", lambda: figure_eq12(job)),
        "fig6": ("fig6_gyro_terms.png", lambda: figure_terms(
            job, p.GYRO_TERMS, "Fig. 6 — gyro error terms: σ(t) of position, velocity, attitude")),
        "fig7": ("fig7_accel_terms.png", lambda: figure_terms(
            job, p.ACCEL_TERMS, "Accelerometer error terms: σ(t) of position, velocity, attitude "
                                "(attitude: round-off, the SINS attitude does not use the accelerometers)")),
    }
    written = {}
    for key, (name, build) in figs.items():
        fig = build()
        fig.savefig(out / name)
        written[key] = name
    return written
