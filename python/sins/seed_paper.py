"""The seed paper's numbers, closed forms and the assembly of its job from a study run (library
layer, docs/architecture.md): the paper's Tables 1-3 (one copy, ``python/sins/data/seed_paper.json``),
the first-order closed forms of the report's explanations, the inference of which statistic the
paper's undefined σ is (:func:`infer_paper_statistics`), and :func:`job_from_study`, the
:class:`PaperJob` of a run of the study ``paper.toml`` (:mod:`sins.study`). Nothing here parses
arguments or writes a file: the main job is :mod:`sins.paper`, its tables and report
:mod:`sins.reports`, its figures :mod:`sins.figures`.
"""
from __future__ import annotations

import dataclasses
import math
import os
import platform
import time
from typing import Any

import numpy as np

from . import _core
from . import budget as _budget
from . import calibration as _cal
from . import calibration_flight as _calflight
from . import injection as _injection
from . import stats as _stats
from . import trajectory as _trajectory
from .data import seed_paper
from .montecarlo import PAPER_T0

__all__ = [
    "PAPER_SIGMAS", "PAPER_TABLE1", "TERMS", "GYRO_TERMS", "ACCEL_TERMS", "TERM_LABELS", "QUANTITIES", "UNIT_SUFFIX",
    "EQ12_SIGMA_WN", "PAPER_RUNS", "T_TABLE", "FACTOR", "DOMINANCE", "LEVEL", "STATISTICS", "STUDY_FILE",
    "PAPER_SET", "IDEAL_EXPERIMENT", "EQ12_EXPERIMENT", "Experiment", "PaperJob", "first_order_references",
    "infer_paper_statistics", "compared_statistic", "paper_study_problem", "job_from_study", "experiment_of",
    "ideal_errors", "eq12_check", "table_index", "inference", "tail_off_params", "PAPER_CALIBRATION",
    "calibration_experiment",
]

# ---- the paper's numbers: one copy, python/sins/data/seed_paper.json ------------------------------
_SEED = seed_paper()
#: Seed paper Tables 2 (gyro) and 3 (accelerometer): σ of the position [m], velocity [m/s] and
#: attitude [deg] error at t = 500 s, 30 realizations, T0 = 0.005 s, one error term at a time.
#: The paper does not define its σ (see docs/paper_reproduction.md).
PAPER_SIGMAS: dict[str, tuple[float, float, float]] = {
    term: tuple(float(x) for x in cells)  # type: ignore[misc]
    for table in ("table2", "table3") for term, cells in _SEED["tables"][table].items()
}
#: Table 1 of the seed paper as datasheet values {sensor: {term: (value, unit)}}, for the report and
#: the closed forms; the sensors themselves come from the presets sins.gyro_oius1000mm /
#: sins.accel_ce1940 (tests/python/test_seed_paper_data.py checks that they agree).
PAPER_TABLE1 = {
    kind: {term: (float(d["value"]), str(d["unit"])) for term, d in _SEED["table1"][kind].items()
           if isinstance(d, dict)}
    for kind in ("gyro", "accel")
}
GYRO_TERMS = ("gyro.bias", "gyro.white_noise", "gyro.random_walk")
ACCEL_TERMS = ("accel.bias", "accel.white_noise", "accel.random_walk")
TERMS = GYRO_TERMS + ACCEL_TERMS
TERM_LABELS = {
    "gyro.bias": "gyro systematic bias (eq. 3, 9)",
    "gyro.white_noise": "gyro white noise",
    "gyro.random_walk": "gyro rate random walk (eq. 4, 10)",
    "accel.bias": "accelerometer systematic bias",
    "accel.white_noise": "accelerometer white noise",
    "accel.random_walk": "accelerometer random walk",
}
#: Quantity key -> (Monte Carlo runs attribute, table unit, factor SI -> table unit, symbol).
QUANTITIES = {
    "R": ("runs_R_B", "m", 1.0, "σ_R"),
    "V": ("runs_V_B", "m/s", 1.0, "σ_V"),
    "theta": ("runs_phi_B", "deg", 180.0 / math.pi, "σ_θ"),
}
#: Column-name suffix per quantity (unit in the name).
UNIT_SUFFIX = {"R": "m", "V": "mps", "theta": "deg"}
#: The eq. (12) check of the paper (Fig. 5): gyro white noise only, σ_WN per sample [rad/s] — the
#: paper's own value for that check, 500× Table 1's 8.2·10⁻⁶ rad/s (a curve well above round-off).
EQ12_SIGMA_WN = float(_SEED["eq12_check"]["sigma_wn_rad_s"])
#: Realizations behind each of the paper's σ (its Monte Carlo size).
PAPER_RUNS = int(_SEED["scenario"]["runs"])
# The paper's sample period PAPER_T0 (sins.montecarlo): the sensors are always built at it, so a
# coarser simulation step --dt simulates the same physical sensors (same N and K densities).
#: Table epoch [s] (cutoff at 500 s).
T_TABLE = float(_SEED["scenario"]["flight_time_s"])
#: Acceptance band ours/paper ∈ [1/FACTOR, FACTOR] for R and V: the paper's trajectory is not
#: published, so a cell is expected within a factor of 2, not equal (docs/conventions.md §4).
FACTOR = 2.0
#: The paper's "two orders of magnitude" of bias dominance, read as ≥ 100/FACTOR = 50×: the same
#: factor-of-2 band as the cells, around 100.
DOMINANCE = 100.0 / FACTOR
LEVEL = 0.95


@dataclasses.dataclass
class Experiment:
    """One Monte Carlo experiment: statistics in SI units (m, m/s, rad) at the output times."""

    term: str
    stats: dict[str, dict[str, np.ndarray]]      # quantity -> vector_error_statistics(...)
    cov_axis: dict[str, np.ndarray] | None        # quantity -> pooled per-axis covariance σ (n_out,)
    runs: dict[str, np.ndarray]                   # quantity -> (runs, n_out, 3)
    seconds: float


@dataclasses.dataclass
class PaperJob:
    """Everything the paper job computed; written to disk by :mod:`sins.reports` / :mod:`sins.figures`."""

    params: dict[str, Any]
    t: np.ndarray                                  # output times [s], (n_out,)
    k_table: int                                   # index of t = 500 s in ``t``
    solution: dict[str, Any]                       # the trajectory's solved steering / orbit
    trajectory: dict[str, np.ndarray]              # truth decimated to the output times
    experiments: dict[str, Experiment]
    ideal: dict[str, np.ndarray]                   # quantity -> (n_out, 3) errors, SI
    eq12: dict[str, Any]
    references: dict[str, dict[str, float]]        # first-order closed forms (see below)
    scenario_text: str = ""                        # sins.trajectory.summary of the truth
    inference: dict[str, Any] = dataclasses.field(default_factory=dict)  # infer_paper_statistics()
    tables: dict[str, list[dict[str, Any]]] = dataclasses.field(default_factory=dict)
    timings: dict[str, float] = dataclasses.field(default_factory=dict)
    files: list[str] = dataclasses.field(default_factory=list)
    #: term -> {"cov": sins.injection.InjectionAccuracy, "mc": sins.injection.MonteCarloInjection}
    #: at cutoff (the last output): the orbit-element errors when guidance steers the navigated state.
    injection: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)
    #: The same IMU with GNSS aiding (beyond the paper, :func:`aided_experiment`).
    aided: dict[str, Any] = dataclasses.field(default_factory=dict)
    #: The same IMU after a 6- and an 18-position calibration, and the shortest plan meeting
    #: :data:`PAPER_CALIBRATION`'s requirement (beyond the paper, :func:`calibration_experiment`).
    calibration: dict[str, Any] = dataclasses.field(default_factory=dict)


# ---- small adapters over the engine's result objects --------------------------------------------
def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, dict):
        return obj[name]
    return getattr(obj, name)


def _has(obj: Any, name: str) -> bool:
    return (name in obj) if isinstance(obj, dict) else hasattr(obj, name)


def _as_array(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """(n, 4) unit quaternions, w first (q_B_S) -> (n, 3, 3) rotation matrices C_B_S."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    c = np.empty((q.shape[0], 3, 3))
    c[:, 0, 0] = 1 - 2 * (y * y + z * z)
    c[:, 0, 1] = 2 * (x * y - w * z)
    c[:, 0, 2] = 2 * (x * z + w * y)
    c[:, 1, 0] = 2 * (x * y + w * z)
    c[:, 1, 1] = 1 - 2 * (x * x + z * z)
    c[:, 1, 2] = 2 * (y * z - w * x)
    c[:, 2, 0] = 2 * (x * z - w * y)
    c[:, 2, 1] = 2 * (y * z + w * x)
    c[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return c


def _cumtrapz(y: np.ndarray, dt: float) -> np.ndarray:
    """Cumulative trapezoid along axis 0, starting at 0."""
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * dt * (y[1:] + y[:-1]), axis=0)
    return out


def first_order_references(truth: Any, gyro: dict[str, float], accel: dict[str, float],
                           t_end: float) -> dict[str, dict[str, float]]:
    """Sensor-and-time closed forms (pooled per-axis σ at ``t_end``), for the report's explanations.

    First order, gravity feedback neglected (the 2μ/r³ radial and −μ/r³ horizontal couplings
    change the numbers by a few per cent over 500 s), with the true attitude history C_B_S(t):

    - a body-fixed bias b (σ_S per axis) enters the base frame as C_B_S·b, so with
      A(t) = ∫₀ᵗ C_B_S dτ: accel bias σ_V = σ_S‖A(T)‖_F/√3, σ_R = σ_S‖∫₀ᵀA dt‖_F/√3;
      gyro bias σ_θ = σ_S‖A(T)‖_F/√3 (φ̇ = −C·δω, docs/conventions.md §5). Non-rotating: σ_S·T, σ_S·T²/2.
    - white noise (density N = σ_WN·√T0) is isotropic, so rotation drops out exactly:
      accel σ_V = N√T, σ_R = N·T^{3/2}/√3; gyro σ_θ = N√T (seed eq. 12).
    - random walk K = σ*·√T0 (eq. 10), non-rotating: accel σ_V = K·T^{3/2}/√3,
      σ_R = K·T^{5/2}/√20; gyro σ_θ = K·T^{3/2}/√3 (an upper bound: rotation averages it).

    Gyro-driven position/velocity errors (δV̇ = f_B × φ) depend on the specific-force history and
    have no sensor-only closed form; the covariance column gives them.
    ``gyro``/``accel``: dict with ``bias`` (σ_S), ``N``, ``K`` (per-axis, SI).
    """
    t = _as_array(_get(truth, "t"))
    q = _as_array(_get(truth, "q_B_S"))
    dt = float(t[1] - t[0])
    k = int(np.argmin(np.abs(t - t_end)))
    c = _quat_to_matrix(q[: k + 1])
    a_mat = _cumtrapz(c, dt)                # A(t)
    aa_mat = _cumtrapz(a_mat, dt)           # ∫A dt
    big_t = float(t[k] - t[0])
    norm_a = float(np.linalg.norm(a_mat[-1])) / math.sqrt(3.0)
    norm_aa = float(np.linalg.norm(aa_mat[-1])) / math.sqrt(3.0)
    rad2deg = 180.0 / math.pi
    return {
        "accel.bias": {"R": accel["bias"] * norm_aa, "V": accel["bias"] * norm_a},
        "accel.white_noise": {"R": accel["N"] * big_t ** 1.5 / math.sqrt(3.0), "V": accel["N"] * math.sqrt(big_t)},
        "accel.random_walk": {"R": accel["K"] * big_t ** 2.5 / math.sqrt(20.0),
                              "V": accel["K"] * big_t ** 1.5 / math.sqrt(3.0)},
        "gyro.bias": {"theta": gyro["bias"] * norm_a * rad2deg},
        "gyro.white_noise": {"theta": gyro["N"] * math.sqrt(big_t) * rad2deg},
        "gyro.random_walk": {"theta": gyro["K"] * big_t ** 1.5 / math.sqrt(3.0) * rad2deg},
        "_geometry": {"T": big_t, "A_rms": norm_a, "A_int_rms": norm_aa},
    }


#: Candidate readings of the paper's undefined σ, in the order preferred when several fit.
STATISTICS = ("axis", "3d")
_STAT_FACTOR = {"axis": 1.0, "3d": math.sqrt(3.0)}
_STAT_WORDS = {"axis": "per-axis RMS", "3d": "3-D RMS"}


def _sinh_minus_id_over_cube(y: float) -> float:
    """(sinh y − y)/y³, with its Taylor series for |y| < 0.1 (1/6 + y²/120 + y⁴/5040 + y⁶/362880;
    the next term y⁸/39916800 is < 3e-16 there)."""
    if abs(y) < 0.1:
        y2 = y * y
        return 1.0 / 6.0 + y2 * (1.0 / 120.0 + y2 * (1.0 / 5040.0 + y2 / 362880.0))
    return (math.sinh(y) - y) / y ** 3


def infer_paper_statistics(paper_runs: int = PAPER_RUNS, t_end: float = T_TABLE, level: float = LEVEL,
                           mu: float = 3.986004418e14, earth_radius: float = 6378137.0) -> dict[str, Any]:
    """Which of our statistics the paper's σ can be, from its own numbers and closed forms alone.

    Independent of our trajectory and of our Monte Carlo: each check uses Table 1, the flight time
    T and bounds valid for *any* attitude history and any trajectory above the Earth's surface.
    The first-order error equations (docs/conventions.md §5) are δV̇ = f_B×φ + C·δf + G·δR, φ̇ = −C·δω, with the
    gravity gradient G of largest eigenvalue 2μ/r³ ≤ ω² = 2μ/R_E³. Per realization, the comparison
    lemma for ÿ = ω²y + |u| bounds |δR|, |δV| by the scalar solutions, so for a body-fixed
    accelerometer bias (σ_S per axis, |C·b| = |b|) the per-axis pooled RMS obeys
    σ_V ≤ σ_S·sinh(ωT)/ω and σ_R ≤ σ_S·(cosh(ωT) − 1)/ω², and for isotropic white noise of
    density N, σ_V² ≤ N²·(T/2 + sinh(2ωT)/(4ω)), σ_R² ≤ N²·(sinh(2ωT)/(4ω) − T/2)/ω²
    (ω → 0: σ_S·T, σ_S·T²/2, N√T, N·T^{3/2}/√3). Gyro white noise gives exactly
    σ_θ = N√T per axis (rotation drops out; seed eq. 12). The 3-D RMS is √3 × per-axis.

    A paper value from ``paper_runs`` realizations lies, with probability ``level``, within
    [sqrt(χ²_lo/k), sqrt(χ²_hi/k)] × σ for k ≥ paper_runs degrees of freedom; we take the widest
    case k = paper_runs, so a candidate is rejected only if the paper's value is outside even that
    (upper bounds: only the upper side is tested). R and V are read with one statistic (the paper's
    eq. 7 defines both as the σ of a vector's error); θ with the one its eq. (12) check implies.

    Returns
    -------
    dict with ``vector`` (statistic for R and V), ``attitude`` (for θ), each in STATISTICS, and
    ``evidence``: rows (cell, kind, candidate, prediction, plausible_lo, plausible_hi, paper, fits).
    """
    lo_f, hi_f = _stats.rms_interval(1.0, paper_runs, level)   # σ̂/σ range is [1/hi_f, 1/lo_f]
    f_lo, f_hi = 1.0 / hi_f, 1.0 / lo_f
    w = math.sqrt(2.0 * mu / earth_radius ** 3)
    big_t = float(t_end)
    x = w * big_t
    acc_s, acc_n = PAPER_TABLE1["accel"]["bias"][0], PAPER_TABLE1["accel"]["white_noise"][0] * math.sqrt(PAPER_T0)
    gyro_n = PAPER_TABLE1["gyro"]["white_noise"][0] * math.sqrt(PAPER_T0)
    # Cancellation-free forms: cosh x − 1 = 2·sinh²(x/2); sinh(2x)/(4ω) − T/2 = 2·T³·ω²·S(2x)
    # with S(y) = (sinh y − y)/y³ (Taylor branch for small y), so σ_R² ≤ N²·2·T³·S(2x).
    sinhc = math.sinh(x) / x if x > 1e-8 else 1.0
    checks = [  # (cell, quantity group, kind, per-axis value, paper value)
        ("accel.bias σ_R", "vector", "upper bound",
         acc_s * 2.0 * (math.sinh(0.5 * x) / w) ** 2, PAPER_SIGMAS["accel.bias"][0]),
        ("accel.bias σ_V", "vector", "upper bound", acc_s * big_t * sinhc, PAPER_SIGMAS["accel.bias"][1]),
        ("accel.white_noise σ_R", "vector", "upper bound",
         acc_n * math.sqrt(2.0 * big_t ** 3 * _sinh_minus_id_over_cube(2.0 * x)), PAPER_SIGMAS["accel.white_noise"][0]),
        ("accel.white_noise σ_V", "vector", "upper bound",
         acc_n * math.sqrt(big_t / 2 + big_t * math.sinh(2 * x) / (4 * x) if x > 1e-8 else big_t),
         PAPER_SIGMAS["accel.white_noise"][1]),
        ("gyro.white_noise σ_θ [deg]", "attitude", "exact", math.degrees(gyro_n * math.sqrt(big_t)),
         PAPER_SIGMAS["gyro.white_noise"][2]),
    ]
    evidence = []
    for cell, group, kind, axis_value, paper_value in checks:
        for cand in STATISTICS:
            pred = axis_value * _STAT_FACTOR[cand]
            lo = 0.0 if kind == "upper bound" else pred * f_lo
            hi = pred * f_hi
            evidence.append({"cell": cell, "group": group, "kind": kind, "candidate": cand, "prediction": pred,
                             "plausible_lo": lo, "plausible_hi": hi, "paper": paper_value,
                             "fits": bool(lo <= paper_value <= hi)})
    out: dict[str, Any] = {"evidence": evidence, "omega": w, "sampling_range": (f_lo, f_hi), "paper_runs": paper_runs}
    for group in ("vector", "attitude"):
        fitting = [c for c in STATISTICS
                   if all(e["fits"] for e in evidence if e["group"] == group and e["candidate"] == c)]
        out[group] = fitting[0] if fitting else "axis"
        out[group + "_fitting"] = fitting
    return out


def compared_statistic(quantity: str, inference: dict[str, Any]) -> str:
    """The statistic ('axis' or '3d') compared with the paper for quantity R, V or theta."""
    return inference["attitude"] if quantity == "theta" else inference["vector"]


def _const(name: str, default: float) -> float:
    """A constant of include/sins/flight/constants.hpp through the bindings (sins.constants)."""
    c = getattr(_core, "constants", None)
    return float(c[name]) if isinstance(c, dict) and name in c else default


def _sensor_numbers(p: Any) -> dict[str, float]:
    """Per-axis σ_S, N, K (first axis; the presets are isotropic) of a SensorErrorParams."""
    def first(name: str) -> float:
        return float(np.asarray(_get(p, name), dtype=float).reshape(-1)[0])
    return {"bias": first("bias_sigma"), "N": first("white_noise_density"), "K": first("rate_random_walk")}


def _solution_dict(traj: Any) -> dict[str, Any]:
    sol = _get(traj, "solution") if _has(traj, "solution") else {}
    if not isinstance(sol, dict):
        sol = {k: getattr(sol, k) for k in dir(sol) if not k.startswith("_")}
    out = {}
    for k, v in sol.items():
        if callable(v):
            continue
        a = np.asarray(v)
        out[k] = a.tolist() if a.ndim else (a.item() if a.dtype.kind in "fiub" else str(v))
    return out


def _integral_of_specific_force(traj: Any) -> float:
    """∫|f_S| dt over the flight [m/s] (the ideal velocity gain; the lever arm of gyro errors)."""
    t = _as_array(_get(traj, "t"))
    f = np.linalg.norm(_as_array(_get(traj, "f_S")), axis=1)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def _decimated_truth(traj: Any, t_out: np.ndarray) -> dict[str, np.ndarray]:
    t = _as_array(_get(traj, "t"))
    idx = np.clip(np.searchsorted(t, t_out - 1e-9), 0, t.size - 1)
    out = {"t": t[idx]}
    for name in ("R_B", "V_B", "q_B_S", "omega_S", "f_S", "euler"):
        if _has(traj, name):
            out[name] = _as_array(_get(traj, name))[idx]
    return out



#: The paper job's study file (shipped in the package; examples/studies/paper.toml links to it).
STUDY_FILE = "paper.toml"
#: The sensor set of Tables 2-3 and the experiments the paper's outputs are made of.
PAPER_SET = "paper"
IDEAL_EXPERIMENT = "ideal"
EQ12_EXPERIMENT = "eq12"


def paper_study_problem(res: dict[str, Any]) -> str | None:
    """None if a resolved study with ``output.paper = true`` has what the paper's outputs are made
    of — the sensor set ``paper`` alone in each of the six Table 2-3 terms (one runs/seed), the
    ideal mode (``ideal``, no terms) and the eq. (12) check (``eq12``, gyro white noise only) —
    else what is missing (:mod:`sins.study` reports it as an error of ``output.paper``)."""
    if PAPER_SET not in res["sensors"]:
        return f"needs a sensor set [sensors.{PAPER_SET}] (the Table 1 sensors)"
    singles = {}
    for e in res["experiment"]:
        if e["sensors"] != PAPER_SET:
            continue
        terms = e["terms"] if isinstance(e["terms"], list) else []
        if e["mode"] != "together":
            for t in terms:
                singles.setdefault(t, e)
        elif len(terms) == 1:
            singles.setdefault(terms[0], e)
    missing = [t for t in TERMS if t not in singles]
    if missing:
        return f"needs an experiment of sensor set {PAPER_SET!r} with each of {', '.join(missing)} alone"
    if len({(singles[t]["runs"], singles[t]["seed"]) for t in TERMS}) != 1:
        return "the six Table 2-3 experiments must share one runs and one seed"
    by_name = {e["name"]: e for e in res["experiment"]}
    if IDEAL_EXPERIMENT not in by_name or by_name[IDEAL_EXPERIMENT]["terms"] != []:
        return f"needs an experiment named {IDEAL_EXPERIMENT!r} with terms = [] (ideal mode)"
    if EQ12_EXPERIMENT not in by_name or by_name[EQ12_EXPERIMENT]["terms"] != ["gyro.white_noise"]:
        return f'needs an experiment named {EQ12_EXPERIMENT!r} with terms = ["gyro.white_noise"] (the eq. (12) check)'
    return None


#: Not in the paper: the GNSS of the aided experiment (report §10) — a loosely coupled receiver
#: solution at 1 Hz from t = 1 s, white position σ 3 m and velocity σ 0.1 m/s per N/E/D axis.
PAPER_GNSS = {"rate_hz": 1.0, "first_fix_t": 1.0, "sigma_r_white_ned": 3.0, "sigma_v_white_ned": 0.1}
#: The aided filter's initial σ (position [m], velocity [m/s], attitude [rad]); the paper's
#: experiments start from the exact state, so the truth's are zero.
PAPER_AIDED_FILTER = {"sigma_position_B": 1.0, "sigma_velocity_B": 0.01, "sigma_attitude_B": 1e-4}


def aided_experiment(traj: Any, gyro: Any, accel: Any, output_every: float, coning_samples: int,
                     k_eq: np.ndarray, x0_eq: np.ndarray) -> dict[str, Any]:
    """The paper's IMU with GNSS aiding (docs/aided_navigation.md §6): the 15-state filter tuned to the
    six terms of Tables 2-3 together, :data:`PAPER_GNSS` fixes, its true covariance and per-term
    budget along the ascent (``cov``, :func:`sins.aided_covariance`) and the injection accuracy at
    cutoff of each term's share and of the whole (``injection``: term or "total" ->
    InjectionAccuracy). Linear covariance only: about a second."""
    cov = _budget.aided_covariance(traj, PAPER_GNSS, gyro=gyro, accel=accel, terms=TERMS, aided=PAPER_AIDED_FILTER,
                                   output_every=output_every, coning_samples=coning_samples, budget=True)
    R, V = np.asarray(traj["R_B"])[-1], np.asarray(traj["V_B"])[-1]
    inj = {term: _injection.injection_accuracy(C[-1][:9, :9], R, V, k_eq, x0_eq) for term, C in cov.contribution.items()}
    inj["total"] = _injection.injection_accuracy(cov.P_true[-1][:9, :9], R, V, k_eq, x0_eq)
    return {"cov": cov, "injection": inj, "gnss": dict(PAPER_GNSS), "filter": dict(PAPER_AIDED_FILTER)}


#: Not in the paper: the calibrations of report §11 (docs/calibration.md §6) — the 6- and 18-position
#: plans with ``dwell_s`` per position, and the requirement of the shortest plan searched over
#: ``layouts`` (3σ = 3 × RMS, every active term on).
PAPER_CALIBRATION = {"dwell_s": 60.0, "plans": ("six", "eighteen"), "h_perigee_3sigma_m": 15e3,
                     "inclination_3sigma_deg": 0.05, "layouts": ("six",)}


def calibration_experiment(traj: Any, gyro: Any, accel: Any) -> dict[str, Any]:
    """The paper's IMU after the calibrations of :data:`PAPER_CALIBRATION` (docs/calibration.md §6):
    ``cases``, :func:`sins.calibration_flight.through_the_flight` of the plans on the job's truth,
    covariance only (``runs=0``: the bias rows of Tables 2–3 and the injection 3σ, uncalibrated
    first), and ``shortest``, :func:`sins.calibration_flight.shortest_plan` for the requirement over
    the layouts (the 6-position one alone: about 2 s of the search's allocation; the 18-position
    search gives a longer plan, docs/calibration.md §6). The flight's Monte Carlo after calibration is
    ``python -m sins calibrate``'s (its ``flight.md``) and docs/calibration.md §6's."""
    c = PAPER_CALIBRATION
    plans = [_calflight.LAYOUTS[name](float(c["dwell_s"])) for name in c["plans"]]
    cases = _calflight.through_the_flight(plans, gyro=gyro, accel=accel, truth=traj, runs=0)
    shortest = _calflight.shortest_plan(float(c["h_perigee_3sigma_m"]), math.radians(float(c["inclination_3sigma_deg"])),
                                        gyro=gyro, accel=accel, truth=traj, layouts=tuple(c["layouts"]))
    return {"cases": cases, "shortest": shortest,
            "settings": dict(c, site_latitude_deg=math.degrees(_cal.Site().latitude))}


def job_from_study(r: Any, command: str | None = None, out: str | os.PathLike | None = None) -> PaperJob:
    """The paper job (the ideal mode, the eq. (12) check, injection accuracy, the experiments of
    Tables 2-3) from a study run (:func:`sins.study.run_plan`) of a study that passes
    :func:`paper_study_problem`. ``job.tables`` is left empty: the rows of Tables 2-3 are
    :func:`sins.reports.add_tables`' (:func:`sins.paper.job_from_study` does both)."""
    res = r.plan.resolved
    sim = res["simulation"]
    traj = r.plan.truth
    level = sim["level"]
    single = {x.experiment.terms[0]: x for x in r.experiments.values()
              if x.experiment.sensors == PAPER_SET and len(x.experiment.terms) == 1}
    experiments: dict[str, Experiment] = {}
    inj: dict[str, dict[str, Any]] = {}
    timings: dict[str, float] = {"trajectory": r.timings.get("trajectory", math.nan)}
    k_eq, x0_eq = _injection.equator_frame(traj["spin_axis_B"])
    for term in TERMS:
        x = single[term]
        experiments[term] = experiment_of(term, x)
        cov = x.cov
        # Injection accuracy at cutoff: covariance and Monte Carlo routes (sins.injection).
        inj[term] = {
            "cov": _injection.injection_accuracy(cov.covariance[-1], traj["R_B"][-1], traj["V_B"][-1], k_eq, x0_eq,
                                                 mean=np.concatenate([cov.mean_R_B[-1], cov.mean_V_B[-1]])),
            "mc": _injection.monte_carlo_injection(x.mc, traj),
        }
        timings[term] = x.seconds
    t_out = single[TERMS[0]].t
    # Ideal mode: no error term at all -> errors at round-off (paper Fig. 4). Every realization is
    # the same deterministic run; the engine needs >= 2, we show the first.
    ideal_x = r.experiments[IDEAL_EXPERIMENT]
    ideal = ideal_errors(ideal_x)
    timings["ideal mode"] = ideal_x.seconds
    x12 = r.experiments[EQ12_EXPERIMENT]
    eq12 = eq12_check(x12)
    timings["eq. (12) check"] = x12.seconds

    gyro, accel = r.plan.sensors[PAPER_SET]
    t_aided = time.perf_counter()
    aided = aided_experiment(traj, gyro, accel, float(sim["output_every"]), int(sim["coning_samples"]), k_eq, x0_eq)
    aided["free_sigma3d"] = {term: (float(single[term].cov.sigma3d_R[-1]), float(single[term].cov.sigma3d_V[-1]))
                             for term in TERMS}
    timings["GNSS-aided covariance"] = time.perf_counter() - t_aided
    t_cal = time.perf_counter()
    calibration = calibration_experiment(traj, gyro, accel)
    timings["calibration covariance and shortest plan"] = time.perf_counter() - t_cal
    k_table = table_index(t_out)
    refs = first_order_references(traj, _sensor_numbers(gyro), _sensor_numbers(accel), float(t_out[k_table]))
    e0 = single[TERMS[0]].experiment
    params = {
        "command": command or "python -m sins study " + os.fspath(res["output"]["directory"]) + "/resolved.toml",
        "runs": int(e0.runs), "seed": int(e0.seed), "threads": int(sim["threads"]), "dt": float(sim["dt"]),
        "output_every": float(sim["output_every"]), "level": float(level), "t_table": float(t_out[k_table]),
        "T0": PAPER_T0, "int_f": _integral_of_specific_force(traj),
        "out": os.fspath(out) if out is not None else res["output"]["directory"],
        "sins_version": getattr(_core, "__version__", "0.0.0"), "numpy": np.__version__,  # = sins.__version__
        "python": platform.python_version(), "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "gyro": _sensor_numbers(gyro), "accel": _sensor_numbers(accel),
    }
    tp = _get(traj, "params") if _has(traj, "params") else {}
    params.update(tail_off_params(traj))
    if isinstance(tp, dict) and "site_latitude" in tp and "site_azimuth" in tp:
        params["site_latitude_deg"] = math.degrees(float(tp["site_latitude"]))
        params["site_azimuth_deg"] = math.degrees(float(tp["site_azimuth"]))
    return PaperJob(params=params, t=t_out, k_table=k_table, solution=_solution_dict(traj),
                    trajectory=_decimated_truth(traj, t_out), experiments=experiments, ideal=ideal,
                    eq12=eq12, references=refs, scenario_text=_trajectory.summary(traj), timings=timings,
                    inference=inference(), injection=inj, aided=aided,
                    calibration=calibration)


def experiment_of(term: str, x: Any) -> Experiment:
    """One Table 2-3 term's Experiment from its sins.study ExperimentResult."""
    return Experiment(term, x.stats, x.cov_axis, x.runs_x, x.seconds)


def ideal_errors(x: Any) -> dict[str, np.ndarray]:
    """Ideal mode: no error term at all -> errors at round-off (paper Fig. 4). Every realization is
    the same deterministic run; the engine needs >= 2, we show the first."""
    return {qty: v[0] for qty, v in x.runs_x.items()}


def eq12_check(x: Any) -> dict[str, Any]:
    """Eq. (12) check (paper Fig. 5): gyro white noise only, σ_WN = 0.0041 rad/s per sample of
    T0 = 0.005 s, i.e. density N = σ_WN·√T0; expected σ_θ(t) = σ_WN·√(T0·t) on each axis
    (φ̇_B = −C_B_S·δω with isotropic white δω: the rotation C drops out of the covariance)."""
    phi = x.runs_x["theta"]
    t12 = x.t
    st12 = x.stats["theta"]
    k12 = int(np.argmin(np.abs(t12 - T_TABLE)))
    expected = EQ12_SIGMA_WN * np.sqrt(PAPER_T0 * (t12 - t12[0]))
    return {
        "t": t12, "runs_phi_B": phi, "stats": st12, "expected": expected, "sigma_wn": EQ12_SIGMA_WN,
        "T0": PAPER_T0, "k": k12,
        "ratio": float(st12["rms_axis"][k12] / expected[k12]),
        "in_ci": bool(st12["rms_axis_lo"][k12] <= expected[k12] <= st12["rms_axis_hi"][k12]),
    }


def table_index(t_out: np.ndarray) -> int:
    """Index of the table epoch (t = 500 s) in the output times."""
    return int(np.argmin(np.abs(t_out - T_TABLE)))


def inference() -> dict[str, Any]:
    """:func:`infer_paper_statistics` with the bindings' μ and Earth radius."""
    return infer_paper_statistics(mu=_const("mu", 3.986004418e14), earth_radius=_const("earth_radius", 6378137.0))


def tail_off_params(traj: Any) -> dict[str, float]:
    """The stage-1 thrust tail-off's start and duration [s] (Fig. 4 and the report explain its step)."""
    tp = _get(traj, "params") if _has(traj, "params") else {}
    if isinstance(tp, dict) and "stage1_cutoff" in tp and "stage1_tail_off" in tp:
        return {"stage1_cutoff_s": float(tp["stage1_cutoff"]),     # start of the stage-1 thrust tail-off
                "stage1_tail_off_s": float(tp["stage1_tail_off"])}  # its duration
    return {}
