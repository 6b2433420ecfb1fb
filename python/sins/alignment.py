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

This module holds the layer above: the command-line options shared by ``montecarlo`` and
``budget`` (:func:`add_arguments`, :func:`validate`, :func:`options`), the comparison "sensor
biases with alignment" vs "perfect initial attitude" (:func:`comparison`, :func:`plot_comparison`)
and the paper-style rows of the initial-condition and alignment terms (:func:`table_rows`,
:func:`markdown`, :func:`paper_section`).
"""
from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_ALIGN_TIME", "DEFAULT_AZIMUTH_SIGMA_ARCSEC", "DEFAULT_INIT", "add_arguments", "validate", "options",
    "comparison", "plot_comparison", "table_rows", "markdown", "paper_section",
]

_ARCSEC = math.pi / 180.0 / 3600.0
#: Default alignment window T_align [s].
DEFAULT_ALIGN_TIME = 60.0
#: Default σ_az of the optical azimuth reference [arcsec] (illustrative, docs/alignment.md §4).
DEFAULT_AZIMUTH_SIGMA_ARCSEC = 10.0
#: Default σ of the init.* terms per base axis (illustrative, docs/alignment.md §4): attitude
#: [arcsec], velocity [m/s], position [m].
DEFAULT_INIT = {"attitude_arcsec": 20.0, "velocity_m_s": 0.01, "position_m": 5.0}


# ---- command line -----------------------------------------------------------------------------

def add_arguments(p: argparse.ArgumentParser) -> None:
    """The alignment and init.* options (``montecarlo``, ``budget``)."""
    from . import cli

    p.add_argument("--alignment", choices=("off", "optical", "gyrocompass"), default="off",
                   help="pad alignment before lift-off: off (start from the true attitude, default), optical "
                        "(levelling + optical azimuth reference) or gyrocompass (levelling + gyrocompassing)")
    p.add_argument("--align-time", type=cli.positive_float, default=DEFAULT_ALIGN_TIME,
                   help=f"alignment window T_align [s], a whole number of --dt (default {DEFAULT_ALIGN_TIME:g})")
    p.add_argument("--azimuth-sigma-arcsec", type=_nonneg_float, default=DEFAULT_AZIMUTH_SIGMA_ARCSEC,
                   help="σ of the optical azimuth reference [arcsec], drawn with the term init.azimuth "
                        f"(default {DEFAULT_AZIMUTH_SIGMA_ARCSEC:g})")
    p.add_argument("--init-attitude-sigma-arcsec", type=_nonneg_float, default=DEFAULT_INIT["attitude_arcsec"],
                   help=f"σ of init.attitude per base axis [arcsec] (default {DEFAULT_INIT['attitude_arcsec']:g})")
    p.add_argument("--init-velocity-sigma", type=_nonneg_float, default=DEFAULT_INIT["velocity_m_s"],
                   help=f"σ of init.velocity per base axis [m/s] (default {DEFAULT_INIT['velocity_m_s']:g})")
    p.add_argument("--init-position-sigma", type=_nonneg_float, default=DEFAULT_INIT["position_m"],
                   help=f"σ of init.position per base axis [m] (default {DEFAULT_INIT['position_m']:g})")


def _nonneg_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(v) and v >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def validate(args: argparse.Namespace, dt: float) -> None:
    """Checks across arguments: T_align a whole number of dt; init.azimuth needs the optical alignment."""
    from . import cli

    steps = args.align_time / dt
    if args.alignment != "off" and abs(steps - round(steps)) > 1e-9 * steps:
        raise cli.ArgumentError("--align-time", f"must be a whole number of --dt = {dt:g} s, got {args.align_time:g}")
    if "init.azimuth" in tuple(args.terms or ()) and args.alignment != "optical":
        raise cli.ArgumentError("--terms", "init.azimuth needs --alignment optical (the optical reference's error)")


def options(args: argparse.Namespace) -> dict[str, Any]:
    """``init=`` and ``alignment=`` keyword arguments from the parsed options."""
    init = {"attitude_sigma_B": args.init_attitude_sigma_arcsec * _ARCSEC,
            "velocity_sigma_B": float(args.init_velocity_sigma), "position_sigma_B": float(args.init_position_sigma)}
    alignment = None
    if args.alignment != "off":
        alignment = {"time": float(args.align_time), "azimuth": args.alignment,
                     "azimuth_sigma": args.azimuth_sigma_arcsec * _ARCSEC}
    return {"init": init, "alignment": alignment}


# ---- the comparison and the paper-style rows ----------------------------------------------------

def default_alignment(azimuth: str = "optical", time: float = DEFAULT_ALIGN_TIME,
                      azimuth_sigma_arcsec: float = DEFAULT_AZIMUTH_SIGMA_ARCSEC) -> dict[str, Any]:
    """The ``alignment=`` dict of the defaults above."""
    return {"time": float(time), "azimuth": azimuth, "azimuth_sigma": azimuth_sigma_arcsec * _ARCSEC}


def comparison(truth, terms=("gyro.bias", "accel.bias"), gyro=None, accel=None, alignment=None,
               output_every: float = 1.0, runs: int = 0, seed: int = 1, threads: int = 0, **gravity) -> dict:
    """σ(t) of ``terms`` with the pad alignment (``alignment``, default optical, 60 s) and with a
    perfect initial attitude: ``{"aligned": CovarianceResult, "perfect": CovarianceResult}``, plus
    the Monte Carlo of each (``"aligned_mc"``, ``"perfect_mc"``) when ``runs`` ≥ 2."""
    import sins

    alignment = default_alignment() if alignment is None else dict(alignment)
    out = {
        "terms": tuple(terms), "alignment": alignment,
        "aligned": sins.covariance(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every,
                                   alignment=alignment, **gravity),
        "perfect": sins.covariance(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every, **gravity),
    }
    if runs >= 2:
        kw = dict(gyro=gyro, accel=accel, terms=terms, runs=runs, seed=seed, threads=threads,
                  output_every=output_every, progress=False, **gravity)
        out["aligned_mc"] = sins.monte_carlo(truth, alignment=alignment, **kw)
        out["perfect_mc"] = sins.monte_carlo(truth, **kw)
    return out


def plot_comparison(cmp: dict, path) -> None:
    """Top: σ_R, σ_V, σ_θ (pooled per axis) vs t, aligned vs perfect initial attitude (covariance
    lines, Monte Carlo markers when present). Bottom: the ratio aligned / perfect of σ_R and σ_V per
    base axis (x down-range, y up at the pad, z cross-range) — the horizontal axes show the
    cancellation of the accelerometer bias by the level error — and σ_θ per axis."""
    from matplotlib.figure import Figure

    from . import cli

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
    cli.save_figure(fig, path, dpi=110)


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
    import sins

    init = {"attitude_sigma_B": DEFAULT_INIT["attitude_arcsec"] * _ARCSEC,
            "velocity_sigma_B": DEFAULT_INIT["velocity_m_s"], "position_sigma_B": DEFAULT_INIT["position_m"]} \
        if init is None else dict(init)
    alignment = default_alignment() if alignment is None else dict(alignment)
    spec = _rows_spec(init, alignment)
    budgets = {}
    for key, al, terms in (("perfect", None, ("init.attitude", "init.velocity", "init.position", "gyro.bias", "accel.bias")),
                           ("optical", dict(alignment, azimuth="optical"), ("init.azimuth", "gyro.bias", "accel.bias")),
                           ("gyrocompass", dict(alignment, azimuth="gyrocompass"), ("gyro.bias",))):
        budgets[key] = sins.error_budget(truth, gyro=gyro, accel=accel, terms=terms, output_every=output_every,
                                         init=init, alignment=al, **gravity)
    rows = []
    for i, (label, terms, al) in enumerate(spec):
        b = budgets["perfect" if al is None else al["azimuth"]]
        k = int(np.argmin(np.abs(b.total.t - t)))
        var = {q: sum(getattr(b.contributions[n], f"sigma_{q}")[k] ** 2 for n in terms) for q in ("R", "V", "phi")}
        row = {"case": label, "t": float(b.total.t[k]), "sigma_R_m": float(np.sqrt(var["R"])),
               "sigma_V_m_s": float(np.sqrt(var["V"])), "sigma_theta_deg": float(np.degrees(np.sqrt(var["phi"])))}
        if runs >= 2:
            mc = sins.monte_carlo(truth, gyro=gyro, accel=accel, terms=terms, runs=runs, seed=seed + i, threads=threads,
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


def paper_section(truth, out, runs: int, seed: int, threads: int = 0, output_every: float = 1.0,
                  t: float = 500.0, figures=None, **gravity) -> str:
    """The paper job's extra section (beside, never inside, Tables 2–3): writes ``alignment.csv``,
    ``alignment.md`` and ``fig_alignment.png`` into ``out`` and returns the Markdown section.
    ``figures``: a sins.plots.FigurePool to render the figure in (written by its ``wait``), else
    it is drawn here."""
    from pathlib import Path

    from . import cli

    import sins

    gyro, accel = sins.gyro_oius1000mm(0.005), sins.accel_ce1940(0.005)
    rows = table_rows(truth, t=t, gyro=gyro, accel=accel, output_every=output_every, **gravity)
    cmp = comparison(truth, gyro=gyro, accel=accel, runs=runs, seed=seed + 2000, threads=threads,
                     output_every=output_every, **gravity)
    out = Path(out)
    cli.write_csv(out / "alignment.csv", rows)
    if figures is None:
        plot_comparison(cmp, out / "fig_alignment.png")
    else:
        figures.submit("alignment", "fig_alignment.png", cmp)
    al = default_alignment()
    text = ("## Initial conditions and pad alignment (beyond the paper)\n\n"
            f"σ at t = {rows[0]['t']:g} s, pooled per axis, Table 1 sensors; init.* σ per base axis: attitude "
            f"{DEFAULT_INIT['attitude_arcsec']:g}″, velocity {DEFAULT_INIT['velocity_m_s']:g} m/s, position "
            f"{DEFAULT_INIT['position_m']:g} m; alignment window T_align = {al['time']:g} s, optical azimuth "
            f"σ_az = {DEFAULT_AZIMUTH_SIGMA_ARCSEC:g}″ (docs/alignment.md). Linear covariance (checked against the "
            "Monte Carlo by tests/python/test_alignment.py). The figure: gyro.bias + accel.bias with the optical "
            "alignment vs a perfect initial attitude, covariance lines"
            + (f" and Monte Carlo markers ({runs} runs, per-axis RMS)" if runs >= 2 else "")
            + "; bottom row, the ratio aligned / perfect per base axis: ≈ 0.5 on the horizontal axes early in "
              "flight, the level error cancelling the accelerometer bias at the pad's specific force.\n\n"
            + markdown(rows) + "\n![alignment](fig_alignment.png)\n")
    with cli.atomic_write(out / "alignment.md", "w") as fh:
        fh.write("# Initial conditions and pad alignment\n\n" + text)
    return text
