"""Calibrate before you fly: static multi-position and rate-table plans, their exact IMU truth, the
least-squares estimators with their observability check and residual covariance, and the
calibrated sensor set that the flight analyses take like any preset (docs/calibration.md).

Conventions (the simulation's, include/sins/imu/sensor_model.hpp): one triad measures
``x̃ = A·x + b + noise`` with ``A = I + diag(k) + M``, ``k`` the relative scale-factor errors and
``M`` the misalignment, a general matrix with a zero diagonal whose element ``M[i, j]`` is the
sensitivity of sensor axis ``i`` to the true component along body axis ``j`` (not skew-symmetric:
non-orthogonality and misalignment together). The 12 parameters of a triad, in this order
(:data:`PARAMETER_NAMES`): ``bias[x|y|z]`` [unit], ``scale_factor[x|y|z]`` [-] and the six
``misalignment[i,j]`` [rad] in row-major order (0,1), (0,2), (1,0), (1,2), (2,0), (2,1) — the
order in which the C++ model draws them. The gyro has nine more, its g-sensitivity
``ω̃ = A·ω + G·f + b``: ``g_sensitivity[i,j]`` = G[i, j] [rad/s per m/s²] (f the specific force in
the sensor frame; row-major, PARAMETER_NAMES[12:21]), estimated only when asked for (the group
``"g_sensitivity"``). A parameter vector or covariance of this module has the first 12 entries of
PARAMETER_NAMES, or all 21 for a gyro whose g-sensitivity is estimated (so that every result
without it is what it was before G existed).

Frames: NED (N) at the site, body = IMU axes (S); ``C_N_S`` takes S vectors to N. At rest on the
rotating Earth ``f_S = C_S_N·f_N`` with ``f_N = −(g_N + Ω×(Ω×r))`` the WGS84 normal specific force
(``sins.stationary_specific_force_ned``) and ``ω_S = C_S_N·ω_ie_N``, ``ω_ie_N = Ω_E·(cos L, 0, −sin L)``.
A rate-table segment turns the IMU about a table axis ``u_N`` at rate Ω:
``C_N_S(t) = R(u_N, Ωt)·C_N_S0``, so ``ω_S = C_S_N(t)·ω_ie_N + Ω·u_S`` (``u_S = C_S_N0·u_N``, the IMU at
the table's centre: no lever arm).

Continuous rotation sequences (:func:`rotation_sequence`: turns about body axes, each segment
starting where the one before ends) feed the systematic calibration (:func:`systematic_calibration`):
the aided filter of ``flight/error_state_filter.hpp`` (biases, scale factors, misalignments: 33
states) navigating the IMU at rest on the table with zero-velocity and known-position updates;
:func:`calibrated_systematic` turns its final σ into a sensor set as :func:`calibrated` does for
the least squares (docs/calibration.md §10).

The library layer: everything here computes and returns; nothing parses arguments or writes files.
"""
from __future__ import annotations

import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from . import _core
from .aided import FIX_OUTCOMES, aided_replay
from .gnss import GnssSolution
from .io import read_table
from .sensors import parse_quantity

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = [
    "PARAMETER_NAMES", "PARAMETER_GROUPS", "GYRO_ONLY_GROUPS", "FIXTURE_TERMS", "Site", "Segment", "Plan", "Fixture", "FixtureErrors",
    "static_plan", "six_position", "twelve_position", "eighteen_position", "rate_table", "rate_table_of", "plan_truth",
    "rotation_sequence", "continuous_rotation", "six_position_sequence", "segment_end", "check_continuous",
    "segment_means", "nominal_means", "six_position_closed_form", "rate_table_closed_form", "TriadEstimate",
    "estimate", "ResidualCovariance", "residual_covariance", "calibrated", "PLAN_KEYS", "POSITION_KEYS", "SITE_KEYS",
    "FIXTURE_KEYS", "RATE_TABLE_KEYS", "PlanFile", "plan_from_toml", "load_plan", "plan_to_toml",
    "PARAMETERS_KEYS", "CalibrationRun", "estimate_run", "simulate_calibration", "true_parameters", "LOG_COLUMNS",
    "read_calibration_log", "FILTER_SENSOR_STATES", "SystematicCalibration", "systematic_calibration",
    "calibrated_systematic",
]

_AXES = "xyz"
#: Off-diagonal (i, j) of M in the C++ model's draw order.
_OFF = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))
#: The 12 parameters of every triad, then the gyro's nine g-sensitivities G[i, j] (row-major): the
#: order of every vector and covariance of this module.
PARAMETER_NAMES = tuple([f"bias[{a}]" for a in _AXES] + [f"scale_factor[{a}]" for a in _AXES]
                        + [f"misalignment[{_AXES[i]},{_AXES[j]}]" for i, j in _OFF]
                        + [f"g_sensitivity[{_AXES[i]},{_AXES[j]}]" for i in range(3) for j in range(3)])
#: The parameter groups a caller may choose to estimate, with their slices of PARAMETER_NAMES
#: ("g_sensitivity": the gyro's only).
PARAMETER_GROUPS = {"bias": slice(0, 3), "scale_factor": slice(3, 6), "misalignment": slice(6, 12),
                    "g_sensitivity": slice(12, 21)}
#: The groups only the gyro has.
GYRO_ONLY_GROUPS = ("g_sensitivity",)
_N = len(PARAMETER_NAMES)   # 21
_N12 = 12                   # the parameters every triad has
#: The fixture's error sources (one value per plan): tilts of the table about N and E [rad], its
#: azimuth about D [rad], the relative error of the table rate [-].
FIXTURE_TERMS = ("tilt_north", "tilt_east", "azimuth", "rate_scale")
_UP_N = np.array([0.0, 0.0, -1.0])


# ---- the site -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Site:
    """The calibration site: geodetic latitude, longitude [rad], height [m] (WGS84)."""

    latitude: float = math.radians(45.0)
    height: float = 0.0
    longitude: float = 0.0

    def __post_init__(self) -> None:
        for name in ("latitude", "height", "longitude"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
                raise ValueError(f"{name}: expected a finite number, got {v!r}")
        if abs(self.latitude) > math.pi / 2:
            raise ValueError(f"latitude: must be within ±π/2 rad, got {self.latitude!r}")

    @property
    def f_N(self) -> np.ndarray:
        """Specific force at rest [m/s²] (3,), NED: the library's WGS84 normal gravity and centrifugal term."""
        return np.asarray(_core.stationary_specific_force_ned(self.latitude, self.longitude, self.height, "wgs84"))

    @property
    def gravity(self) -> float:
        """|f_N| [m/s²]: the local normal gravity the closed forms use."""
        return float(np.linalg.norm(self.f_N))

    @property
    def omega_ie_N(self) -> np.ndarray:
        """Earth rate in NED [rad/s] (3,): Ω_E·(cos L, 0, −sin L), Ω_E = wgs84['omega']."""
        w = float(_core.wgs84["omega"])
        return w * np.array([math.cos(self.latitude), 0.0, -math.sin(self.latitude)])


# ---- plans --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Segment:
    """One segment of a plan: the IMU at attitude ``C_N_S`` (3, 3) for ``duration`` [s], at rest
    (``rate`` = 0) or turning about the table axis ``axis_N`` (unit, NED; default up) at ``rate``
    [rad/s] from ``C_N_S`` on; ``name`` labels it in tables."""

    C_N_S: np.ndarray
    duration: float
    rate: float = 0.0
    axis_N: np.ndarray = field(default_factory=lambda: _UP_N.copy())
    name: str = ""


@dataclass(frozen=True)
class Plan:
    """A calibration plan: segments flown back to back (the IMU stays powered; the turns between
    static positions are taken as instantaneous and their data are not used)."""

    segments: tuple
    name: str = "plan"

    def __add__(self, other: "Plan") -> "Plan":
        if not isinstance(other, Plan):
            return NotImplemented
        return Plan(self.segments + other.segments, f"{self.name} + {other.name}")

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(sum(s.duration for s in self.segments))

    def __len__(self) -> int:
        return len(self.segments)


def _rotations(orientations, name: str) -> np.ndarray:
    """(P, 3, 3) rotation matrices C_N_S from matrices (P, 3, 3) or quaternions q_N_S (P, 4) w, x, y, z;
    ValueError naming the argument and index of one that is not a rotation."""
    if isinstance(orientations, (str, bytes)) or orientations is None:
        raise TypeError(f"{name}: expected (P, 3, 3) rotation matrices or (P, 4) quaternions, got {orientations!r}")
    a = np.asarray(orientations)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected real numbers, got dtype {a.dtype}")
    a = a.astype(float)
    if a.ndim == 2 and a.shape == (3, 3):
        a = a[None]
    if a.ndim == 1 and a.shape == (4,):
        a = a[None]
    if a.ndim == 2 and a.shape[1] == 4:
        for p, q in enumerate(a):
            if not np.all(np.isfinite(q)) or abs(np.linalg.norm(q) - 1.0) > 1e-9:
                raise ValueError(f"{name}[{p}]: not a unit quaternion (|q| = {np.linalg.norm(q)!r})")
        return Rotation.from_quat(a[:, [1, 2, 3, 0]]).as_matrix()
    if a.ndim != 3 or a.shape[1:] != (3, 3) or a.shape[0] == 0:
        raise ValueError(f"{name}: expected (P, 3, 3) rotation matrices or (P, 4) quaternions, got shape {a.shape}")
    for p, C in enumerate(a):
        err = np.max(np.abs(C.T @ C - np.eye(3))) if np.all(np.isfinite(C)) else np.inf
        if not err <= 1e-9 or not np.linalg.det(C) > 0:
            raise ValueError(f"{name}[{p}]: not a rotation matrix (|CᵀC − I| = {err:.3g}, det = {np.linalg.det(C):.3g})")
    return a


def _positive(value, name: str, n: int) -> np.ndarray:
    if isinstance(value, (bool, str)) or value is None:
        raise TypeError(f"{name}: expected a number of seconds or one per position, got {value!r}")
    v = np.asarray(value, dtype=float)
    v = np.full(n, float(v)) if v.ndim == 0 else v
    if v.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or {n} values, got shape {v.shape}")
    for p, x in enumerate(v):
        if not (math.isfinite(x) and x > 0):
            raise ValueError(f"{name}[{p}]: must be finite and > 0, got {x!r}")
    return v


def static_plan(orientations, dwell_s, name: str = "static", labels: Sequence[str] | None = None) -> Plan:
    """A static multi-position plan: ``orientations`` (P, 3, 3) C_N_S or (P, 4) quaternions q_N_S
    (w, x, y, z), each held ``dwell_s`` [s] (a scalar or (P,)). ValueError naming the argument and
    index of a rotation that is not one or of a dwell ≤ 0."""
    C = _rotations(orientations, "orientations")
    T = _positive(dwell_s, "dwell_s", len(C))
    labels = list(labels) if labels is not None else [f"{name}[{p}]" for p in range(len(C))]
    return Plan(tuple(Segment(C[p].copy(), float(T[p]), name=labels[p]) for p in range(len(C))), name)


def _axis_up(j: int, down: bool = False) -> np.ndarray:
    """C_N_S with sensor axis j pointing up (reads +g) or down; docs/calibration.md §1 lists them."""
    N, E, D = np.eye(3)
    cols = {(0, False): (-D, E, N), (0, True): (D, E, -N), (1, False): (N, -D, E), (1, True): (N, D, -E),
            (2, False): (N, -E, -D), (2, True): (N, E, D)}[(j, down)]
    return np.column_stack(cols)


def six_position(dwell_s: float) -> Plan:
    """The 6-position test: x up, x down, y up, y down, z up, z down, ``dwell_s`` each ("up": the
    axis along −D, its accelerometer reads +g)."""
    C = [_axis_up(j, d) for j in range(3) for d in (False, True)]
    return static_plan(C, dwell_s, "6-position", [f"{a} {'down' if d else 'up'}" for a in _AXES for d in (False, True)])


def _tumble(dwell_s: float, extra_deg: Sequence[float], name: str) -> Plan:
    """The 6 positions, each followed by the same position turned about the vertical by each angle of
    ``extra_deg`` (a tumble test in azimuth: the Earth rate and any tilt then seen in other axes)."""
    C, labels = [], []
    for j in range(3):
        for d in (False, True):
            base = _axis_up(j, d)
            for a in (0.0, *extra_deg):
                C.append(Rotation.from_rotvec(math.radians(a) * _UP_N).as_matrix() @ base)
                labels.append(f"{_AXES[j]} {'down' if d else 'up'} @{a:g}°")
    return static_plan(C, dwell_s, name, labels)


def twelve_position(dwell_s: float) -> Plan:
    """A 12-position tumble: each of the 6 positions at azimuths 0° and 90°."""
    return _tumble(dwell_s, (90.0,), "12-position")


def eighteen_position(dwell_s: float) -> Plan:
    """An 18-position tumble: each of the 6 positions at azimuths 0°, 120° and 240°."""
    return _tumble(dwell_s, (120.0, 240.0), "18-position")


def rate_table(rate: float, turns: int, name: str = "rate table", axes: str = "xyz") -> Plan:
    """A rate-table plan: each sensor axis of ``axes`` (a selection of "x", "y", "z", in that order)
    in turn along the (vertical, upward) table axis, turning +``rate`` then −``rate`` [rad/s] for
    ``turns`` whole turns each (2 segments of 2π·turns/rate s per axis)."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"rate: must be a finite number > 0 [rad/s], got {rate!r}")
    if isinstance(turns, bool) or not isinstance(turns, (int, np.integer)) or turns < 1:
        raise ValueError(f"turns: must be an integer ≥ 1, got {turns!r}")
    if not isinstance(axes, str) or not axes or any(a not in _AXES for a in axes) or len(set(axes)) != len(axes) \
            or sorted(axes) != list(axes):
        raise ValueError(f"axes: expected one or more of 'x', 'y', 'z' in that order, each once, got {axes!r}")
    T = 2.0 * math.pi * int(turns) / float(rate)
    segs = [Segment(_axis_up(j), T, s * float(rate), _UP_N.copy(), f"{_AXES[j]} up {'+' if s > 0 else '−'}Ω")
            for j in range(3) if _AXES[j] in axes for s in (1.0, -1.0)]
    return Plan(tuple(segs), name)


def rate_table_of(plan: Plan) -> tuple[Plan, tuple[float, int, str] | None]:
    """A plan split into its static positions (a Plan) and its rate table, read back as
    ``(rate [rad/s], turns, axes)`` of :func:`rate_table` (None without turning segments). ValueError
    naming ``plan`` when the turning segments are not such a table after the positions."""
    plan = _check_plan(plan)
    n_static = next((i for i, sg in enumerate(plan.segments) if sg.rate != 0.0), len(plan.segments))
    static, turning = plan.segments[:n_static], plan.segments[n_static:]
    if not turning:
        return Plan(static, plan.name), None
    rate = abs(float(turning[0].rate))
    turns = round(turning[0].duration * rate / (2.0 * math.pi))
    axes = "".join(_AXES[j] for j in range(3) if any(np.array_equal(sg.C_N_S, _axis_up(j)) for sg in turning[::2]))
    if turns < 1 or len(turning) % 2 or not axes:
        raise ValueError("plan: its turning segments are not a rate table (±rate pairs of whole turns about the "
                         "vertical, each axis up, after the static positions)")
    want = rate_table(rate, turns, "", axes).segments
    same = len(want) == len(turning) and all(
        a.duration == b.duration and a.rate == b.rate and a.name == b.name and np.array_equal(a.C_N_S, b.C_N_S)
        and np.array_equal(a.axis_N, b.axis_N) for a, b in zip(want, turning))
    if not same:
        raise ValueError("plan: its turning segments are not a rate table (±rate pairs of whole turns about the "
                         "vertical, each axis up, after the static positions)")
    return Plan(static, plan.name), (rate, turns, axes)



def _body_axis(axis, name: str) -> np.ndarray:
    """A unit body-axis vector from 'x', 'y', 'z' (optionally signed, '-y') or a (3,) vector."""
    if isinstance(axis, str):
        sign = -1.0 if axis.startswith("-") else 1.0
        a = axis.lstrip("+-")
        if a not in _AXES or len(axis) > 2:
            raise ValueError(f"{name}: expected 'x', 'y', 'z' (optionally signed, e.g. '-y') or a 3-vector, got {axis!r}")
        return sign * np.eye(3)[_AXES.index(a)]
    v = np.asarray(axis, dtype=float) if not isinstance(axis, (bool, bytes)) else None
    if v is None or v.shape != (3,) or not np.all(np.isfinite(v)) or not np.linalg.norm(v) > 0:
        raise ValueError(f"{name}: expected 'x', 'y', 'z' (optionally signed, e.g. '-y') or a finite non-zero 3-vector, "
                         f"got {axis!r}")
    return v / np.linalg.norm(v)


def rotation_sequence(turns, rate: float, dwell_s=0.0, start=None, name: str = "rotation sequence") -> Plan:
    """A continuous rotation sequence: from the attitude ``start`` (C_N_S (3, 3); default level, the
    body axes along N, E, D), each of ``turns`` — ``(axis, angle)`` pairs, ``axis`` a body axis ('x',
    'y', 'z', optionally signed, or a (3,) vector in body axes) and ``angle`` [rad] (its sign the
    sense) — flown at ``rate`` [rad/s], each segment starting where the one before ends, so the
    attitude is continuous through the whole plan (the table axis of segment p is the body axis
    fixed in N: ``u_N = C_N_S,p·a_S``, C_N_S(t) = R(u_N, ±rate·t)·C_N_S,p; :func:`plan_truth`'s turning
    segment). ``dwell_s`` [s] (a scalar, or one per position: len(turns) + 1) holds the IMU at rest
    before the first turn and after each (0: no dwell, the default: rotation without a pause).
    ValueError naming the argument (and index) of a bad axis, angle, rate or dwell."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"rate: must be a finite number > 0 [rad/s], got {rate!r}")
    try:
        turns = [tuple(t) for t in turns]
    except TypeError:
        raise TypeError(f"turns: expected a sequence of (axis, angle) pairs, got {turns!r}") from None
    if not turns or any(len(t) != 2 for t in turns):
        raise ValueError(f"turns: expected one or more (axis, angle [rad]) pairs, got {turns!r}")
    d = np.asarray(dwell_s, dtype=float) if not isinstance(dwell_s, (bool, str)) else None
    if d is None or d.ndim > 1 or (d.ndim == 1 and d.shape != (len(turns) + 1,)):
        raise ValueError(f"dwell_s: expected a scalar or {len(turns) + 1} values (before the first turn and after "
                         f"each) [s], got {dwell_s!r}")
    d = np.full(len(turns) + 1, float(d)) if d.ndim == 0 else d
    for p, x in enumerate(d):
        if not (math.isfinite(x) and x >= 0):
            raise ValueError(f"dwell_s[{p}]: must be finite and >= 0, got {x!r}")
    C = np.eye(3) if start is None else _rotations(start, "start")[0]
    segs = []

    def dwell(p: int) -> None:
        if d[p] > 0:
            segs.append(Segment(C.copy(), float(d[p]), name=f"{name}: rest {p}"))

    dwell(0)
    for p, (axis, angle) in enumerate(turns):
        a_S = _body_axis(axis, f"turns[{p}].axis")
        if isinstance(angle, bool) or not isinstance(angle, (int, float, np.floating, np.integer)) \
                or not (math.isfinite(angle) and angle != 0):
            raise ValueError(f"turns[{p}].angle: must be a finite non-zero number [rad], got {angle!r}")
        u_N = C @ a_S
        sense = 1.0 if angle > 0 else -1.0
        label = axis if isinstance(axis, str) else "axis"
        segs.append(Segment(C.copy(), abs(float(angle)) / float(rate), sense * float(rate), u_N,
                            f"{name}: {label} {math.degrees(angle):+g}°"))
        C = Rotation.from_rotvec(float(angle) * u_N).as_matrix() @ C
        dwell(p + 1)
    return Plan(tuple(segs), name)


def continuous_rotation(rate: float, turns: int = 1, name: str = "continuous rotation") -> Plan:
    """A continuous multi-axis rotation sequence without a pause (the systematic calibration's,
    docs/calibration.md §10): from level, ``turns`` whole turns about body x (horizontal: the y and z
    accelerometers see ±g, the x gyro turns), then about body y (x and z see ±g), then 90° about x
    (z horizontal), ``turns`` whole turns about z (x and y see ±g) and 90° back about x: each gyro
    turned about while its axis is horizontal, each accelerometer through +g and −g; 2π·(3·turns +
    0.5)/rate s in all."""
    if isinstance(turns, bool) or not isinstance(turns, (int, np.integer)) or turns < 1:
        raise ValueError(f"turns: must be an integer ≥ 1, got {turns!r}")
    n = 2.0 * math.pi * int(turns)
    return rotation_sequence([("x", n), ("y", n), ("x", math.pi / 2), ("z", n), ("x", -math.pi / 2)], rate,
                             name=name)


def six_position_sequence(dwell_s: float, rate: float, name: str = "6-position sequence") -> Plan:
    """The six positions joined by turns (a continuous plan: what a filter can follow): from level
    (z down), π about x → z up, π/2 about y → x down, π about y → x up, π/2 about z → y down, π about
    z → y up, each position held ``dwell_s`` [s] and each turn flown at ``rate`` [rad/s]; each gyro is
    turned about while its axis is horizontal."""
    return rotation_sequence([("x", math.pi), ("y", math.pi / 2), ("y", math.pi), ("z", math.pi / 2),
                              ("z", math.pi)], rate, dwell_s, name=name)


def segment_end(seg: Segment) -> np.ndarray:
    """C_N_S at the end of a segment: R(u_N, rate·duration)·C_N_S (the nominal plan)."""
    return Rotation.from_rotvec(seg.rate * seg.duration * np.asarray(seg.axis_N, dtype=float)).as_matrix() @ seg.C_N_S


def check_continuous(plan: Plan, tol: float = 1e-9) -> Plan:
    """``plan`` if each segment starts at the attitude where the one before ends (to ``tol`` [rad]),
    else ValueError naming ``plan`` and the segment: a navigation filter follows the attitude, so the
    instantaneous turns between static positions (:func:`static_plan`, :func:`rate_table`) are refused;
    build the plan with :func:`rotation_sequence`."""
    plan = _check_plan(plan)
    for p in range(1, len(plan.segments)):
        jump = Rotation.from_matrix(segment_end(plan.segments[p - 1]).T @ plan.segments[p].C_N_S).magnitude()
        if not jump <= tol:
            raise ValueError(f"plan: segment {p} ({plan.segments[p].name}) starts {jump:.3g} rad from where segment "
                             f"{p - 1} ends: the attitude must be continuous (build the plan with rotation_sequence)")
    return plan


# ---- fixture errors ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Fixture:
    """Actual fixture errors of one plan run (to simulate): tilts of the table about N and E and its
    azimuth error about D [rad] (the whole assembly rotated by that small rotation, table axis
    included), and the relative error of the table rate (true rate = (1 + rate_scale)·nominal)."""

    tilt_north: float = 0.0
    tilt_east: float = 0.0
    azimuth: float = 0.0
    rate_scale: float = 0.0

    def vector(self) -> np.ndarray:
        return np.array([self.tilt_north, self.tilt_east, self.azimuth, self.rate_scale], dtype=float)


@dataclass(frozen=True)
class FixtureErrors:
    """σ of the fixture's error sources (:data:`FIXTURE_TERMS`), zero-mean, one draw per plan:
    ``tilt_sigma`` [rad] per horizontal axis, ``azimuth_sigma`` [rad], ``rate_sigma`` [-]."""

    tilt_sigma: float = 0.0
    azimuth_sigma: float = 0.0
    rate_sigma: float = 0.0

    def __post_init__(self) -> None:
        for name in ("tilt_sigma", "azimuth_sigma", "rate_sigma"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be a finite number ≥ 0, got {v!r}")

    def variances(self) -> np.ndarray:
        return np.array([self.tilt_sigma, self.tilt_sigma, self.azimuth_sigma, self.rate_sigma]) ** 2


# ---- truth ---------------------------------------------------------------------------------------

def _check_plan(plan) -> Plan:
    if not isinstance(plan, Plan):
        raise TypeError(f"plan: expected a sins.calibration.Plan, got {type(plan).__name__}")
    return plan


def _check_dt(dt, plan: Plan) -> list[int]:
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: must be a finite number > 0 [s], got {dt!r}")
    counts = []
    for p, s in enumerate(plan.segments):
        n = round(s.duration / dt)
        if n < 1 or abs(n * dt - s.duration) > 1e-6 * dt:
            raise ValueError(f"dt: segment {p} ({s.name}) lasts {s.duration!r} s, not a whole number of samples of {dt!r} s")
        counts.append(int(n))
    return counts


def _integral(seg: Segment, v_N: np.ndarray, t0: np.ndarray, t1: np.ndarray, eps: np.ndarray, scale: float):
    """∫_{t0}^{t1} C_S_N(t)·v_N dt (n, 3) in closed form for a segment (t from its start), with the
    fixture rotation exp(eps×) and rate (1 + scale)·rate: C_S_N(t) = C_S_N0·R(u_N, −Ωt)·exp(eps×)ᵀ."""
    v = Rotation.from_rotvec(eps).as_matrix().T @ v_N
    C_S_N0 = seg.C_N_S.T
    W = seg.rate * (1.0 + scale)
    if W == 0.0:
        return np.outer(t1 - t0, C_S_N0 @ v)
    u = np.asarray(seg.axis_N, dtype=float)
    par = u * (u @ v)
    # R(u, β)v = par + (v − par) cos β + (u × v) sin β, β = −W t; integrals by the half-angle forms.
    b0, b1 = -W * t0, -W * t1
    ds = 2.0 * np.cos(0.5 * (b0 + b1)) * np.sin(0.5 * (b1 - b0))      # sin β1 − sin β0
    dc = -2.0 * np.sin(0.5 * (b0 + b1)) * np.sin(0.5 * (b1 - b0))     # cos β1 − cos β0
    I_N = np.outer(t1 - t0, par) + (np.outer(ds, v - par) - np.outer(dc, np.cross(u, v))) / (-W)
    return I_N @ C_S_N0.T


def plan_truth(plan: Plan, site: Site, dt: float, fixture: Fixture | None = None) -> dict:
    """The exact IMU truth of a plan at sample period ``dt`` [s]: dict ``t`` (n,) sample start
    times [s], ``dtheta_S``, ``dv_S`` (n, 3) exact increments over (t_k, t_k + dt] [rad, m/s],
    ``omega_S``, ``f_S`` (n, 3) rates at t_k [rad/s, m/s²], ``segment`` (n,) the segment index,
    ``counts`` (P,) samples per segment. ``fixture`` (:class:`Fixture`) perturbs the true attitude and
    table rate (the estimators keep the nominal plan). Every duration must be a whole number of samples."""
    plan = _check_plan(plan)
    if not isinstance(site, Site):
        raise TypeError(f"site: expected a sins.calibration.Site, got {type(site).__name__}")
    if fixture is not None and not isinstance(fixture, Fixture):
        raise TypeError(f"fixture: expected a sins.calibration.Fixture, got {type(fixture).__name__}")
    counts = _check_dt(dt, plan)
    fx = (fixture or Fixture()).vector()
    eps, scale = fx[:3], fx[3]
    f_N, w_N = site.f_N, site.omega_ie_N
    out = {k: [] for k in ("t", "dtheta_S", "dv_S", "omega_S", "f_S", "segment")}
    start = 0.0
    for p, (seg, n) in enumerate(zip(plan.segments, counts)):
        tk = np.arange(n) * dt
        u_S = seg.C_N_S.T @ np.asarray(seg.axis_N, dtype=float)
        spin = seg.rate * (1.0 + scale) * u_S
        out["dtheta_S"].append(_integral(seg, w_N, tk, tk + dt, eps, scale) + np.outer(np.full(n, dt), spin))
        out["dv_S"].append(_integral(seg, f_N, tk, tk + dt, eps, scale))
        # rates at t_k: the derivative of the integral from 0, evaluated by the same rotation
        R = Rotation.from_rotvec(np.outer(-seg.rate * (1.0 + scale) * tk, seg.axis_N)).as_matrix()
        Re = Rotation.from_rotvec(eps).as_matrix().T
        C = np.einsum("ij,njk->nik", seg.C_N_S.T, R @ Re)
        out["omega_S"].append(C @ w_N + spin)
        out["f_S"].append(C @ f_N)
        out["t"].append(start + tk)
        out["segment"].append(np.full(n, p))
        start += n * dt
    res = {k: np.concatenate(v) for k, v in out.items()}
    res["counts"] = np.array(counts)
    return res


def segment_means(plan: Plan, samples, dt: float, form: str = "increment") -> np.ndarray:
    """Per-segment mean rate (P, 3) [unit] of measured (or true) ``samples`` (n, 3): increments
    [unit·s] summed over the segment and divided by its duration (``form='increment'``), or rates
    averaged (``form='rate'``)."""
    plan = _check_plan(plan)
    counts = _check_dt(dt, plan)
    if form not in ("increment", "rate"):
        raise ValueError(f"form: must be 'increment' or 'rate', got {form!r}")
    x = np.asarray(samples, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3 or x.shape[0] != sum(counts):
        raise ValueError(f"samples: expected shape ({sum(counts)}, 3) for this plan at dt = {dt}, got {x.shape}")
    edges = np.concatenate([[0], np.cumsum(counts)])
    means = np.array([x[a:b].sum(axis=0) / (b - a) for a, b in zip(edges[:-1], edges[1:])])
    return means / dt if form == "increment" else means


def nominal_means(plan: Plan, site: Site, sensor: str, fixture: Fixture | None = None) -> np.ndarray:
    """The exact mean true rate (P, 3) of every segment [rad/s for 'gyro', m/s² for 'accel'], closed
    form over the whole segment (the regressors of the estimators)."""
    plan = _check_plan(plan)
    if sensor not in ("gyro", "accel"):
        raise ValueError(f"sensor: must be 'gyro' or 'accel', got {sensor!r}")
    fx = (fixture or Fixture()).vector()
    rows = []
    for seg in plan.segments:
        T = np.array([seg.duration])
        if sensor == "accel":
            rows.append(_integral(seg, site.f_N, np.zeros(1), T, fx[:3], fx[3])[0] / seg.duration)
        else:
            u_S = seg.C_N_S.T @ np.asarray(seg.axis_N, dtype=float)
            rows.append(_integral(seg, site.omega_ie_N, np.zeros(1), T, fx[:3], fx[3])[0] / seg.duration
                        + seg.rate * (1.0 + fx[3]) * u_S)
    return np.array(rows)


# ---- closed forms --------------------------------------------------------------------------------

def _unpack(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(bias, scale_factor, misalignment, g_sensitivity) of a (21,) θ."""
    M = np.zeros((3, 3))
    for v, (i, j) in zip(theta[6:12], _OFF):
        M[i, j] = v
    return theta[:3].copy(), theta[3:6].copy(), M, theta[12:21].reshape(3, 3).copy()


def six_position_closed_form(means, g: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Classic 6-position estimates from the (6, 3) accelerometer means of :func:`six_position`
    (rows x up, x down, y up, y down, z up, z down): per axis i, b_i = (f_up + f_down)/2,
    k_i = (f_up − f_down − 2g)/(2g); and M[i, j] = (f_i(j up) − f_i(j down))/(2g). Returns (bias (3,),
    scale_factor (3,), misalignment (3, 3))."""
    m = np.asarray(means, dtype=float)
    if m.shape != (6, 3):
        raise ValueError(f"means: expected shape (6, 3) (the rows of six_position), got {m.shape}")
    b, k, M = _core.triad_six_position_closed_form(np.ascontiguousarray(m), float(g))  # sins::six_position_closed_form
    return b, k, M


def rate_table_closed_form(means, rate: float, site: Site) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Classic ±Ω estimates from the (6, 3) gyro means of :func:`rate_table` (rows x +Ω, x −Ω, y +Ω,
    …; whole turns, axis j up): with w = Ω_E·sin L the Earth rate along the upward table axis,
    k_j = (ω₊ − ω₋)/(2Ω) − 1, b_j = (ω₊ + ω₋)/2 − (1 + k_j)·w, and M[i, j] = (ω_i(+) − ω_i(−))/(2Ω)."""
    m = np.asarray(means, dtype=float)
    if m.shape != (6, 3):
        raise ValueError(f"means: expected shape (6, 3) (the rows of rate_table), got {m.shape}")
    w = float(-site.omega_ie_N[2])
    b, k, M = _core.triad_rate_table_closed_form(np.ascontiguousarray(m), float(rate), w)  # sins::rate_table_closed_form
    return b, k, M


# ---- the general least squares --------------------------------------------------------------------

def _columns(parameters, sensor: str | None = None) -> np.ndarray:
    """The θ indices (PARAMETER_NAMES order) of the groups ``parameters``; ValueError naming an unknown
    group, and a gyro-only group (g_sensitivity) asked of the accelerometer."""
    if isinstance(parameters, str):
        parameters = (parameters,)
    try:
        groups = tuple(parameters)
    except TypeError:
        raise TypeError(f"parameters: expected names of {tuple(PARAMETER_GROUPS)}, got {parameters!r}") from None
    for g in groups:
        if g not in PARAMETER_GROUPS:
            raise ValueError(f"parameters: unknown group {g!r}; known: {', '.join(PARAMETER_GROUPS)}")
        if g in GYRO_ONLY_GROUPS and sensor == "accel":
            raise ValueError(f"parameters: the group {g!r} is the gyro's only (its sensitivity to the specific "
                             f"force); the accelerometer's groups are {', '.join(k for k in PARAMETER_GROUPS if k not in GYRO_ONLY_GROUPS)}")
    if not groups:
        raise ValueError("parameters: nothing to estimate")
    return np.array(sorted({i for g in groups for i in range(_N)[PARAMETER_GROUPS[g]]}))


def _needs_force(cols: np.ndarray) -> bool:
    """Whether the columns include the gyro's g-sensitivity (the 21-parameter model)."""
    return bool(np.any(np.asarray(cols) >= _N12))


def _design(x_means: np.ndarray, f_means: np.ndarray | None = None) -> np.ndarray:
    """(3P, 21) Jacobian of the stacked means y[p, i] − x[p, i] = b_i + k_i·x[p, i] + Σ_j M[i, j]·x[p, j]
    (+ Σ_j G[i, j]·f[p, j] with the mean specific forces ``f_means``; zero columns without them)
    w.r.t. the 21 parameters (rows p-major, axis-minor): the C++ core's regressors
    (``sins::triad_regressors``, include/sins/analysis/triad_calibration.hpp)."""
    x = np.ascontiguousarray(x_means, dtype=float)
    if f_means is not None:
        return _core.triad_design(x, np.ascontiguousarray(f_means, dtype=float))
    H = np.zeros((3 * len(x), _N))
    H[:, :_N12] = _core.triad_design(x)
    return H


def _solve(plan: Plan, x_means: np.ndarray, y_means: np.ndarray, cols: np.ndarray, sensor: str,
           f_means: np.ndarray | None = None) -> dict:
    """The weighted least squares of the C++ core (``sins::TriadLeastSquares``: weights = the dwell
    times, the white-noise GLS; docs/calibration.md §11) for the parameters ``cols``: a dict with
    ``theta`` (21,) and ``covariance`` (21, 21) = (HᵀWH)⁻¹ on the estimated block. Without the
    g-sensitivity among ``cols`` it is the 12-parameter core (``f_means`` unused); with it, the gyro's
    21 (``TriadLeastSquares<double, 21>``) with the segments' mean specific forces ``f_means``.
    Refuses a plan that cannot separate the parameters, naming them (the core's observability rule)."""
    w = np.array([s.duration for s in plan.segments], dtype=float)
    x = np.ascontiguousarray(x_means, dtype=float)
    y = np.ascontiguousarray(y_means, dtype=float)
    if _needs_force(cols):
        if f_means is None:
            raise ValueError("f_means: the g-sensitivity needs the segments' mean specific force")
        mask = np.zeros(_N, dtype=bool)
        mask[cols] = True
        r = dict(_core.triad_least_squares(x, y, w, mask, np.ascontiguousarray(f_means, dtype=float)))
        n = len(cols)
    else:
        mask = np.zeros(_N12, dtype=bool)
        mask[cols] = True
        r = dict(_core.triad_least_squares(x, y, w, mask))
        theta, cov, bad = np.zeros(_N), np.zeros((_N, _N)), np.zeros(_N, dtype=bool)
        theta[:_N12], cov[:_N12, :_N12], bad[:_N12] = r["theta"], r["covariance"], r["unobservable"]
        r.update(theta=theta, covariance=cov, unobservable=bad)
        n = len(cols)
    if r["status"] != "ok":
        names = [PARAMETER_NAMES[c] for c in cols if r["unobservable"][c]]
        hint = (" (the g-sensitivity needs static positions with each axis up and down — the specific force "
                "along ±each axis — beside what separates the scale factor and misalignment, e.g. a rate table)"
                if any(c >= _N12 for c in cols if r["unobservable"][c]) else "")
        raise ValueError(f"plan: {plan.name!r} cannot separate the {sensor} parameters {', '.join(names)} "
                         f"(rank {r['rank']} of {n}); add positions that excite them "
                         f"(e.g. the inverted positions) or estimate fewer (parameters=...){hint}")
    return r


def _gain(plan: Plan, x_means: np.ndarray, cols: np.ndarray, sensor: str,
          f_means: np.ndarray | None = None) -> np.ndarray:
    """G (n_cols, 3P): θ̂ = G·(ȳ − x̄), G = (HᵀWH)⁻¹HᵀW with the core's (HᵀWH)⁻¹ (:func:`_solve`: the
    weights ∝ the dwell times; refuses a plan that cannot separate the parameters, naming them)."""
    C = _solve(plan, x_means, x_means, cols, sensor, f_means)["covariance"][np.ix_(cols, cols)]
    w = np.repeat([s.duration for s in plan.segments], 3)
    return C @ (_design(x_means, f_means if _needs_force(cols) else None)[:, cols].T * w)


@dataclass
class TriadEstimate:
    """Estimated errors of one triad: ``bias`` (3,) [unit], ``scale_factor`` (3,) [-],
    ``misalignment`` (3, 3) [rad], for a gyro ``g_sensitivity`` (3, 3) [rad/s per m/s²] (all zero
    where not estimated), ``theta`` (n,) in :data:`PARAMETER_NAMES` order, ``estimated`` (n,)
    bool — n = 12, or 21 when the g-sensitivity is estimated — and the fit's ``residuals`` (P, 3)."""

    sensor: str
    bias: np.ndarray
    scale_factor: np.ndarray
    misalignment: np.ndarray
    theta: np.ndarray
    estimated: np.ndarray
    residuals: np.ndarray
    g_sensitivity: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def sensor_matrix(self) -> np.ndarray:
        """I + diag(k) + M."""
        return np.eye(3) + np.diag(self.scale_factor) + self.misalignment

    def compensate(self, x, f=None) -> np.ndarray:
        """Measured rates or increments (n, 3) corrected: A⁻¹(x̃ − b − G·f) with the specific force
        ``f`` (n, 3) [m/s², or m/s for increments] when given (a gyro's g-sensitivity; increments:
        give b·dt yourself)."""
        y = np.asarray(x, dtype=float) - self.bias
        if f is not None:
            y = y - np.asarray(f, dtype=float) @ np.asarray(self.g_sensitivity, dtype=float).T
        return y @ np.linalg.inv(self.sensor_matrix()).T


def estimate(plan: Plan, site: Site, means, sensor: str, parameters=("bias", "scale_factor", "misalignment"),
             fixture: Fixture | None = None) -> TriadEstimate:
    """The general linear least squares of one triad's errors from the measured segment ``means``
    (P, 3) (:func:`segment_means`) of ``plan`` at ``site``; ``parameters`` picks the groups of
    :data:`PARAMETER_GROUPS` (the others taken as zero; ``"g_sensitivity"`` the gyro's only). The
    regressors are the nominal plan's exact mean rates, and for the g-sensitivity its exact mean
    specific forces (``nominal_means(plan, site, "accel")``; ``fixture`` only to test an estimator
    that knows it). ValueError naming the parameters a plan cannot separate, and naming the group
    g_sensitivity asked of the accelerometer."""
    plan = _check_plan(plan)
    cols = _columns(parameters, sensor)
    x = nominal_means(plan, site, sensor, fixture)
    f = nominal_means(plan, site, "accel", fixture) if _needs_force(cols) else None
    y = np.asarray(means, dtype=float)
    if y.shape != x.shape:
        raise ValueError(f"means: expected shape {x.shape} (one row per segment), got {y.shape}")
    n = _N if f is not None else _N12
    theta = _solve(plan, x, y, cols, sensor, f)["theta"][:n]
    est = np.zeros(n, dtype=bool)
    est[cols] = True
    fit = x + (_design(x, f)[:, :n] @ theta).reshape(x.shape)
    b, k, M, G = _unpack(np.r_[theta, np.zeros(_N - n)])
    return TriadEstimate(sensor, b, k, M, theta, est, y - fit, G)


# ---- residual covariance ----------------------------------------------------------------------------

@dataclass
class ResidualCovariance:
    """The analytic covariance of one triad's estimation errors θ̂ − θ (n, n; n = 12, or 21 for a gyro
    with its g-sensitivity estimated) in
    :data:`PARAMETER_NAMES` order (zero rows/columns for parameters not estimated), and its parts:
    ``white`` (white noise), ``random_walk`` (the rate random walk during the plan), ``fixture``
    (the fixture errors mapped through the observation equations)."""

    sensor: str
    covariance: np.ndarray
    white: np.ndarray
    random_walk: np.ndarray
    fixture: np.ndarray
    estimated: np.ndarray

    @property
    def sigma(self) -> np.ndarray:
        """(n,) residual σ."""
        return np.sqrt(np.diag(self.covariance))

    def as_dict(self) -> dict[str, float]:
        return {n: float(s) for n, s, e in zip(PARAMETER_NAMES, self.sigma, self.estimated) if e}


def _rw_covariance(counts: Sequence[int], dt: float) -> np.ndarray:
    """(P, P) covariance /K² of the segment means of the model's discrete random walk
    ε[k] = ε[k−1] + K√T0·w (ε[−1] = 0, updated before use): Cov(ε[k], ε[l]) = K²·T0·(min(k, l) + 1),
    averaged over the sample ranges of the segments (exact sums, docs/calibration.md §4)."""
    s = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(float)
    n = np.asarray(counts, dtype=float)
    P = len(n)
    C = np.empty((P, P))
    for p in range(P):
        for q in range(P):
            if p == q:
                C[p, p] = s[p] + 1 + (n[p] - 1) * (2 * n[p] - 1) / (6 * n[p])
            else:
                a = min(p, q)
                C[p, q] = s[a] + (n[a] - 1) / 2 + 1
    return dt * C


def _fixture_jacobian(plan: Plan, site: Site, sensor: str, h: float = 1e-6) -> np.ndarray:
    """(3P, 4) ∂x̄/∂(tilt_north, tilt_east, azimuth, rate_scale) of the exact segment means, by central
    differences of step h (truncation O(h²) relative: the means are smooth in the fixture errors)."""
    J = np.zeros((3 * len(plan), 4))
    for c, term in enumerate(FIXTURE_TERMS):
        plus = nominal_means(plan, site, sensor, Fixture(**{term: h}))
        minus = nominal_means(plan, site, sensor, Fixture(**{term: -h}))
        J[:, c] = ((plus - minus) / (2 * h)).ravel()
    return J


def residual_covariance(plan: Plan, site: Site, params, sensor: str, dt: float,
                        parameters=("bias", "scale_factor", "misalignment"),
                        fixture_errors: FixtureErrors | None = None) -> ResidualCovariance:
    """The covariance of :func:`estimate`'s errors for a triad with error parameters ``params``
    (SensorErrorParams, SI) sampled at ``dt`` [s]: θ̂ − θ = G·(n̄ + J·φ) to first order, with n̄ the
    segment means of the noise (white: N_i²/T_p on the diagonal; rate random walk K_i²: the exact
    covariance of the means of the model's discrete walk) and φ the fixture errors (σ from
    ``fixture_errors``), J their Jacobian. Not modelled: the Gauss–Markov bias instability, the
    quantisation, the saturation, and the second-order effect of the errors themselves on the fixture
    terms (docs/calibration.md §4). With the gyro's ``"g_sensitivity"`` the gain is the 21-parameter
    one (the regressors G·f̄ with the nominal mean specific forces); the fixture then still enters
    through x̄ only: its effect through f̄ (G·J_f·φ) is left out: like k·J_x·φ it is a product of two small quantities
    (an argument, not a tested bound)."""
    plan = _check_plan(plan)
    if not isinstance(params, _core.SensorErrorParams):
        raise TypeError(f"params: expected a SensorErrorParams, got {type(params).__name__}")
    if fixture_errors is not None and not isinstance(fixture_errors, FixtureErrors):
        raise TypeError(f"fixture_errors: expected a sins.calibration.FixtureErrors, got {type(fixture_errors).__name__}")
    counts = _check_dt(dt, plan)
    cols = _columns(parameters, sensor)
    x = nominal_means(plan, site, sensor)
    f = nominal_means(plan, site, "accel") if _needs_force(cols) else None
    G = _gain(plan, x, cols, sensor, f)
    P = len(plan)
    T = np.array([n * dt for n in counts])
    N2 = np.asarray(params.white_noise_density, dtype=float) ** 2
    K2 = np.asarray(params.rate_random_walk, dtype=float) ** 2
    Rw = np.zeros((3 * P, 3 * P))
    Rk = np.zeros((3 * P, 3 * P))
    C = _rw_covariance(counts, dt)
    for i in range(3):
        idx = np.arange(P) * 3 + i
        Rw[idx, idx] = N2[i] / T
        Rk[np.ix_(idx, idx)] = K2[i] * C
    fe = fixture_errors or FixtureErrors()
    J = _fixture_jacobian(plan, site, sensor) if np.any(fe.variances() > 0) else np.zeros((3 * P, 4))
    F = G @ J * np.sqrt(fe.variances())          # the fixture part as F·Fᵀ: PSD by construction
    n = _N if f is not None else _N12
    full = lambda R: _embed(G @ R @ G.T, cols, n)  # noqa: E731
    w, k, fx = full(Rw), full(Rk), _embed(F @ F.T, cols, n)
    est = np.zeros(n, dtype=bool)
    est[cols] = True
    return ResidualCovariance(sensor, w + k + fx, w, k, fx, est)


def _embed(S: np.ndarray, cols: np.ndarray, n: int = _N12) -> np.ndarray:
    out = np.zeros((n, n))
    out[np.ix_(cols, cols)] = S
    return out


# ---- residuals → a sensor set -------------------------------------------------------------------------

def calibrated(gyro, accel, plan: Plan, site: Site | None = None, dt: float = 0.005,
               fixture_errors: FixtureErrors | None = None,
               gyro_parameters=("bias", "scale_factor", "misalignment"),
               accel_parameters=("bias", "scale_factor", "misalignment")):
    """The sensor set after calibrating ``gyro`` and ``accel`` (SensorErrorParams, SI) with ``plan``
    at ``site`` (default 45° N, 0 m) sampled at ``dt`` [s]: a (gyro, accel) pair of copies whose
    estimated groups carry the calibration's residual σ — ``bias_sigma`` (3,), ``scale_factor_sigma``
    (3,), ``misalignment_sigma`` — with the fixed parts (``scale_factor``, ``misalignment``) zeroed:
    after calibration the systematic error is what the estimator leaves. Groups not estimated
    (``gyro_parameters`` / ``accel_parameters``) and the noise terms (white noise, random walk, bias
    instability, quantisation, range) are copied unchanged.

    ``misalignment_sigma`` is one σ for the six off-diagonals (the C++ model draws each with it):
    it is the RMS of the six residual σ, so the summed variance of the six is kept while their
    spread is not (docs/calibration.md §5 lists both). The gyro's ``"g_sensitivity"`` (when asked in
    ``gyro_parameters``) follows the same rule: ``g_sensitivity_sigma`` (one σ, each of the nine
    elements drawn with it) is the RMS of the nine residual σ of G, and the fixed ``g_sensitivity``
    is zeroed. The residuals of different parameters are
    correlated (and, through a fixture error, across the triads); a SensorErrorParams holds
    independent σ only, so those correlations are dropped. The calibrated bias is the turn-on bias
    of the run flown (a calibration in the same power-on, or a bias that repeats between turn-ons).
    """
    site = Site() if site is None else site
    out = []
    for name, p, groups in (("gyro", gyro, gyro_parameters), ("accel", accel, accel_parameters)):
        if not isinstance(p, _core.SensorErrorParams):
            raise TypeError(f"{name}: expected a SensorErrorParams, got {type(p).__name__}")
        q = p.copy()
        if groups:
            r = residual_covariance(plan, site, p, name, dt, groups, fixture_errors)
            s = r.sigma
            cols = set(_columns(groups, name))
            if 0 in cols:
                q.bias_sigma = s[0:3]
            if 3 in cols:
                q.scale_factor_sigma = s[3:6]
                q.scale_factor = np.zeros(3)
            if 6 in cols:
                q.misalignment_sigma = float(np.sqrt(np.mean(s[6:12] ** 2)))
                q.misalignment = np.zeros((3, 3))
            if 12 in cols:
                q.g_sensitivity_sigma = float(np.sqrt(np.mean(s[12:21] ** 2)))
                q.g_sensitivity = np.zeros((3, 3))
        out.append(q)
    return tuple(out)



# ---- one calibration run: estimates, their predicted σ and (simulated) the realization's truth ---------

_ALL = ("bias", "scale_factor", "misalignment")


@dataclass
class CalibrationRun:
    """One calibration estimated: per sensor (``'gyro'``, ``'accel'``) the :class:`TriadEstimate`
    (``estimates``; a sensor with no groups estimated is absent), the measured segment ``means``
    (P, 3) [unit], the predicted :class:`ResidualCovariance` (``predicted``; absent without the
    sensor's SensorErrorParams) and, for a simulated run, the realization's true parameters
    (``truth``, :data:`PARAMETER_NAMES` order, as many as the sensor's estimate has: 12, or 21 with
    the gyro's g-sensitivity; empty for a recorded log)."""

    plan: Plan
    site: Site
    dt: float
    estimates: dict[str, TriadEstimate]
    means: dict[str, np.ndarray]
    predicted: dict[str, ResidualCovariance] = field(default_factory=dict)
    truth: dict[str, np.ndarray] = field(default_factory=dict)


def true_parameters(model) -> np.ndarray:
    """The 21 true parameters (:data:`PARAMETER_NAMES` order) of the realization a started
    ``SensorErrorModel`` draws: its turn-on bias, scale factor, the six misalignment elements and its
    g-sensitivity G (``model.g_sensitivity``, row-major; zero for an accelerometer)."""
    if not isinstance(model, _core.SensorErrorModel):
        raise TypeError(f"model: expected a SensorErrorModel, got {type(model).__name__}")
    M = np.asarray(model.misalignment, dtype=float)
    G = np.asarray(model.g_sensitivity, dtype=float)
    return np.concatenate([np.asarray(model.turn_on_bias, dtype=float), np.asarray(model.scale_factor, dtype=float),
                           [M[i, j] for i, j in _OFF], G.reshape(9)])


def estimate_run(plan: Plan, site: Site, dt: float, samples: dict, form: str = "increment", params: dict | None = None,
                 parameters: dict | None = None, fixture_errors: FixtureErrors | None = None) -> CalibrationRun:
    """Estimate a calibration from measured ``samples`` {'gyro': (n, 3), 'accel': (n, 3)} (increments
    [unit·s] or rates [unit] per ``form``) of ``plan`` at ``site`` sampled at ``dt`` [s]: the segment
    means (:func:`segment_means`), :func:`estimate` per sensor with the groups ``parameters``
    {sensor: groups} (default all three; empty: not estimated) and, for the sensors whose
    SensorErrorParams ``params`` gives, the predicted :func:`residual_covariance` (with
    ``fixture_errors``)."""
    plan = _check_plan(plan)
    params = params or {}
    parameters = {"gyro": _ALL, "accel": _ALL} if parameters is None else parameters
    run = CalibrationRun(plan, site, float(dt), {}, {})
    for sensor in ("gyro", "accel"):
        groups = parameters.get(sensor, ())
        if not groups:
            continue
        if sensor not in samples:
            raise ValueError(f"samples: no {sensor!r} samples")
        means = segment_means(plan, samples[sensor], dt, form)
        run.means[sensor] = means
        run.estimates[sensor] = estimate(plan, site, means, sensor, groups)
        if sensor in params:
            run.predicted[sensor] = residual_covariance(plan, site, params[sensor], sensor, dt, groups, fixture_errors)
    return run


def _simulate_samples(plan: Plan, gyro, accel, seed: int, realization: int, site: Site, dt: float,
                      fixture: Fixture | None = None) -> tuple[dict, dict]:
    """The measured increments {'gyro', 'accel': (n, 3)} of one realization through ``plan`` (the
    exact truth of :func:`plan_truth` corrupted by ``SensorErrorModel`` with the streams (``seed``,
    ``realization``, sensor); the gyro's g-sensitivity sees the true specific-force increments
    ``dv_S``, fixture-perturbed as the rest of the truth) and the realization's true 21 parameters
    per sensor."""
    truth = plan_truth(plan, site, dt, fixture)
    samples, true = {}, {}
    for sensor, p, key in (("gyro", gyro, "dtheta_S"), ("accel", accel, "dv_S")):
        if not isinstance(p, _core.SensorErrorParams):
            raise TypeError(f"{sensor}: expected a SensorErrorParams, got {type(p).__name__}")
        m = _core.SensorErrorModel(p, dt)
        m.start_run(seed, realization, sensor)
        samples[sensor] = m.corrupt_increments(truth[key], truth["dv_S"] if sensor == "gyro" else None)
        true[sensor] = true_parameters(m)
    return samples, true


def simulate_calibration(plan: Plan, gyro, accel, seed: int = 1, realization: int = 0, site: Site | None = None,
                         dt: float = 0.005, fixture: Fixture | None = None, fixture_errors: FixtureErrors | None = None,
                         gyro_parameters=_ALL, accel_parameters=_ALL) -> CalibrationRun:
    """One realization of the IMU (``gyro``, ``accel``: SensorErrorParams, SI) through ``plan``: the
    exact truth (:func:`plan_truth`, the true attitude perturbed by ``fixture``) corrupted by
    ``SensorErrorModel`` with the streams (``seed``, ``realization``, sensor) — the same increments as
    ``sins.sensors.corrupt`` — then :func:`estimate_run`, with the realization's true parameters
    (:func:`true_parameters`) and the predicted σ (``fixture_errors``: the σ the prediction assumes)."""
    site = Site() if site is None else site
    samples, true = _simulate_samples(plan, gyro, accel, seed, realization, site, dt, fixture)
    groups = {"gyro": gyro_parameters, "accel": accel_parameters}
    run = estimate_run(plan, site, dt, samples, "increment", {"gyro": gyro, "accel": accel}, groups, fixture_errors)
    run.truth = {s: true[s][:len(run.estimates[s].theta)] for s in run.estimates}
    return run



# ---- the systematic calibration: a Kalman filter on the navigation errors at rest ----------------------

#: The sensor states of the 33-state aided filter (flight/error_state_layout.hpp ErrorState33, indices
#: 9..32) in its order: gyro bias [rad/s], accelerometer bias [m/s²], gyro and accelerometer scale
#: factors [-], then the six off-diagonals of the gyro's and of the accelerometer's misalignment [rad]
#: (the :data:`PARAMETER_NAMES` order (0,1), (0,2), (1,0), (1,2), (2,0), (2,1)). Without the misalignment
#: states (the 21-state filter) the first twelve.
FILTER_SENSOR_STATES = tuple([f"gyro.bias[{a}]" for a in _AXES] + [f"accel.bias[{a}]" for a in _AXES]
                             + [f"gyro.scale_factor[{a}]" for a in _AXES] + [f"accel.scale_factor[{a}]" for a in _AXES]
                             + [f"{s}.misalignment[{_AXES[i]},{_AXES[j]}]" for s in ("gyro", "accel") for i, j in _OFF])
#: Where each sensor's bias, scale factor and misalignment sit in FILTER_SENSOR_STATES.
_FILTER_INDEX = {"gyro": (slice(0, 3), slice(6, 9), slice(12, 18)),
                 "accel": (slice(3, 6), slice(9, 12), slice(18, 24))}


@dataclass
class SystematicCalibration:
    """One systematic calibration (:func:`systematic_calibration`): per sensor the filter's final
    :class:`TriadEstimate` (``estimates``: bias, scale factor and, with ``misalignment``, the
    misalignment (else zero, not estimated); no residuals: shape (0, 3)); ``covariance`` (s, s) the
    filter's final covariance of its s sensor states (:attr:`states`: the 24 of
    :data:`FILTER_SENSOR_STATES`, or its first 12 without the misalignment states) and
    ``prior_sigma`` (s,) their initial σ; ``t`` (m,) [s] and ``sigma_history`` (m, s) the σ along the
    plan; ``truth`` the
    realization's true 12 parameters per sensor (:data:`PARAMETER_NAMES` order); ``fix_counts`` the
    outcome of the zero-velocity / known-position updates (:data:`sins.aided.FIX_OUTCOMES`);
    ``misalignment`` whether the filter estimated the misalignments (33 states) or not (21)."""

    plan: Plan
    site: Site
    dt: float
    estimates: dict[str, TriadEstimate]
    covariance: np.ndarray
    prior_sigma: np.ndarray
    t: np.ndarray
    sigma_history: np.ndarray
    truth: dict[str, np.ndarray]
    fix_counts: dict[str, int]
    misalignment: bool = True

    @property
    def states(self) -> tuple[str, ...]:
        """The filter's sensor states: :data:`FILTER_SENSOR_STATES`, its first 12 without the misalignment."""
        return FILTER_SENSOR_STATES if self.misalignment else FILTER_SENSOR_STATES[:12]

    @property
    def sigma(self) -> np.ndarray:
        """(s,) the filter's final σ of its sensor states (:attr:`states` order)."""
        return np.sqrt(np.diag(self.covariance))

    def vector(self) -> np.ndarray:
        """(s,) the final estimates in :attr:`states` order."""
        e = self.estimates
        v = [e["gyro"].bias, e["accel"].bias, e["gyro"].scale_factor, e["accel"].scale_factor]
        return np.concatenate(v + ([e["gyro"].theta[6:12], e["accel"].theta[6:12]] if self.misalignment else []))

    def true_vector(self) -> np.ndarray:
        """(s,) the realization's true values of the filter's states (:attr:`states` order)."""
        g, a = self.truth["gyro"], self.truth["accel"]
        v = [g[0:3], a[0:3], g[3:6], a[3:6]]
        return np.concatenate(v + ([g[6:12], a[6:12]] if self.misalignment else []))

    def parameter_sigma(self, sensor: str) -> np.ndarray:
        """(12,) σ of one triad's parameters in :data:`PARAMETER_NAMES` order (as
        :attr:`ResidualCovariance.sigma`): bias, scale factor and (estimated) the six misalignments
        from the filter; without the misalignment states those six are zero (not estimated: their σ
        is the prior's, which the filter does not change; nor is a gyro's g-sensitivity)."""
        if sensor not in _FILTER_INDEX:
            raise ValueError(f"sensor: must be 'gyro' or 'accel', got {sensor!r}")
        b, k, m = _FILTER_INDEX[sensor]
        return np.concatenate([self.sigma[b], self.sigma[k], self.sigma[m] if self.misalignment else np.zeros(6)])


def _filter_prior(p):
    """The filter's tuning for one triad: ``p`` with the scale factor's prior σ = √(k² + σ_k²) per
    axis and the misalignment's √(mean of M_ij² + σ_M²) over the six off-diagonals (one σ for all six,
    as the model draws them; the filter starts at k̂ = 0, M̂ = 0, so the fixed part is part of the
    error it must find) and the fixed parts zeroed (the filter reads neither)."""
    q = p.copy()
    q.scale_factor_sigma = np.sqrt(np.asarray(p.scale_factor, dtype=float) ** 2
                                   + np.asarray(p.scale_factor_sigma, dtype=float) ** 2)
    M = np.asarray(p.misalignment, dtype=float)
    q.misalignment_sigma = float(np.sqrt(np.mean([M[i, j] ** 2 for i, j in _OFF]) + p.misalignment_sigma ** 2))
    q.scale_factor = np.zeros(3)
    q.misalignment = np.zeros((3, 3))
    return q


def _has_misalignment(p) -> bool:
    return bool(p.misalignment_sigma > 0 or np.any(np.asarray(p.misalignment, dtype=float) != 0))


def _positive_number(v, name: str, unit: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
            or not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name}: must be a finite number > 0 [{unit}], got {v!r}")
    return float(v)


def systematic_calibration(plan: Plan, gyro, accel, seed: int = 1, realization: int = 0, site: Site | None = None,
                           dt: float = 0.005, fix_rate: float = 10.0, sigma_position: float = 1e-3,
                           sigma_velocity: float = 1e-3, sigma_attitude: float = 1e-3,
                           output_rate: float = 1.0, misalignment: bool | None = None) -> SystematicCalibration:
    """The systematic calibration: a Kalman filter on the navigation errors of the IMU at rest on a
    table turned through a continuous ``plan`` (docs/calibration.md §10).

    One realization of the IMU (``gyro``, ``accel``: SensorErrorParams, SI) is simulated through the
    plan exactly as :func:`simulate_calibration` does (the exact truth of :func:`plan_truth`, the same
    ``SensorErrorModel`` streams (``seed``, ``realization``, sensor)) and navigated from its start by
    the aided filter (``flight/error_state_filter.hpp``: ``ErrorState33`` with the misalignment
    states, ``ErrorState21`` without; through :func:`sins.aided.aided_replay` with
    ``scale_factors=True`` and ``misalignment``) with, at ``fix_rate`` [Hz],
    zero-velocity and known-position updates at the ``site``: the IMU sits at the table's centre, so
    v = 0 relative to the Earth and r = the site hold exactly; ``sigma_position`` [m] and
    ``sigma_velocity`` [m/s] are the σ the filter gives them (the updates themselves are exact, so the
    filter is conservative by that much). The filter starts at the true position and velocity and at
    the true attitude rotated by an error drawn from N(0, ``sigma_attitude``² I) [rad] (isotropic: a
    coarse alignment; the draw's stream is (``seed``, ``realization``)), with the sensor errors'
    priors from ``gyro``/``accel``: bias σ = ``bias_sigma``, scale-factor σ = √(k² + ``scale_factor_sigma``²),
    misalignment σ = √(mean M_ij² + ``misalignment_sigma``²) (:func:`_filter_prior`).
    ``misalignment``: estimate the six off-diagonals of each triad's misalignment too (33 states);
    None (default) does so when either triad has a misalignment (fixed or σ), else runs the 21
    states (the same result: states of zero prior σ change nothing).

    What the filter can observe: its sensor states are the three gyro and three accelerometer biases
    and scale factors and (33 states) the twelve misalignments (constants; the biases also walk with
    the rate random walk K). A static plan
    sees only the combination b + k·x of each axis at a constant x — a horizontal axis' scale factor
    (x ≈ 0) not at all; a plan that turns each gyro about its axis while that axis is horizontal
    (the tilt it leaves shows in the velocity) and takes each accelerometer through +g and −g
    separates the biases and scale factors (:func:`continuous_rotation`, :func:`six_position_sequence`).
    Of the misalignments, the rotation common to both triads (the mean of their antisymmetric parts
    (M − Mᵀ)/2) is a constant attitude error of the IMU, which zero-velocity and position updates do
    not tell from the initial one: those three combinations stay near their prior
    (docs/calibration.md §10). With
    ``misalignment=False`` a true misalignment is mismodelled. Not estimated: the bias instability
    (Gauss–Markov, taken by the filter as an extra walk), quantisation and saturation.

    Returns a :class:`SystematicCalibration`. ValueError naming the argument: a plan of zero duration
    or with a discontinuous attitude (:func:`check_continuous`), a non-positive ``fix_rate``,
    ``dt``, ``sigma_*`` or ``output_rate``."""
    plan = _check_plan(plan)
    if not plan.segments or not plan.duration > 0:
        raise ValueError(f"plan: {plan.name!r} has zero duration: nothing to calibrate from")
    check_continuous(plan)
    site = Site() if site is None else site
    if not isinstance(site, Site):
        raise TypeError(f"site: expected a sins.calibration.Site, got {type(site).__name__}")
    fix_rate = _positive_number(fix_rate, "fix_rate", "Hz")
    s_r = _positive_number(sigma_position, "sigma_position", "m")
    s_v = _positive_number(sigma_velocity, "sigma_velocity", "m/s")
    s_a = _positive_number(sigma_attitude, "sigma_attitude", "rad")
    output_rate = _positive_number(output_rate, "output_rate", "Hz")
    for name, p in (("gyro", gyro), ("accel", accel)):
        if not isinstance(p, _core.SensorErrorParams):
            raise TypeError(f"{name}: expected a SensorErrorParams, got {type(p).__name__}")
    if misalignment is None:
        misalignment = _has_misalignment(gyro) or _has_misalignment(accel)
    elif not isinstance(misalignment, (bool, np.bool_)):
        raise TypeError(f"misalignment: expected a bool or None, got {type(misalignment).__name__}")
    misalignment = bool(misalignment)
    counts = _check_dt(dt, plan)
    samples, true = _simulate_samples(plan, gyro, accel, seed, realization, site, dt)
    n = sum(counts)
    # The log: row 0 at t = 0 (no increment; the replay starts there), row k the increment over ((k−1)dt, k·dt].
    t = np.arange(n + 1) * dt
    zero = np.zeros((1, 3))
    log = {"t": t, "dtheta": np.vstack([zero, samples["gyro"]]), "dv": np.vstack([zero, samples["accel"]])}
    phi_N = np.random.default_rng([int(seed), int(realization), 27]).standard_normal(3) * s_a
    C0 = Rotation.from_rotvec(-phi_N).as_matrix() @ plan.segments[0].C_N_S    # Ĉ = (I − [φ×])·C, to first order
    q0 = Rotation.from_matrix(C0).as_quat()[[3, 0, 1, 2]]
    rpy0 = np.asarray(_core.rpy_from_quat(q0.reshape(1, 4)))[0]
    # The fixes: v = 0 (Earth-relative) and r = the site, at k/fix_rate within the log.
    tf = np.arange(0, int(math.floor(t[-1] * fix_rate * (1 + 1e-12))) + 1) / fix_rate
    m = len(tf)
    lat, lon, h = np.full(m, site.latitude), np.full(m, site.longitude), np.full(m, site.height)
    r_E = np.asarray(_core.ecef_from_geodetic(lat, lon, h))
    z3 = np.zeros((m, 3))
    gnss = GnssSolution(t=tf, lat_deg=np.degrees(lat), lon_deg=np.degrees(lon), height_m=h, r_E=r_E,
                        sigma_r_ned=np.full((m, 3), s_r), cov_r_ned=None, v_ned=z3, v_E=z3.copy(),
                        sigma_v_ned=np.full((m, 3), s_v), cov_v_ned=None, quality=None, ns=None, age_s=None,
                        ratio=None, line=np.arange(1, m + 1), path="<zero-velocity updates>", fmt="csv",
                        time_system="file", t_reference="the plan's start")
    params = {"gyro": _filter_prior(gyro), "accel": _filter_prior(accel)}
    res = aided_replay(log, gnss, math.degrees(site.latitude), math.degrees(site.longitude), site.height,
                       (0.0, 0.0, 0.0), np.degrees(rpy0), imu_model=_core.ImuErrorParams(params["gyro"], params["accel"]),
                       sigma_attitude_deg=math.degrees(s_a), sigma_velocity=s_v, sigma_position=s_r,
                       output_rate=output_rate, scale_factors=True, misalignment=misalignment)
    n_est = 24 if misalignment else 12
    prior = np.concatenate([np.sqrt(params[s].bias_sigma ** 2 + params[s].bias_instability_sigma ** 2)
                            for s in ("gyro", "accel")]
                           + [np.asarray(params[s].scale_factor_sigma, dtype=float) for s in ("gyro", "accel")]
                           + [np.full(6, params[s].misalignment_sigma) for s in ("gyro", "accel")])[:n_est]
    P = np.asarray(res["P_last"])[9:9 + n_est, 9:9 + n_est]
    est = {}
    for sensor in ("gyro", "accel"):
        b = np.asarray(res[f"{sensor}_bias_S"][-1], dtype=float)
        k = np.asarray(res[f"{sensor}_scale_S"][-1], dtype=float)
        m6 = np.asarray(res[f"{sensor}_misalignment_S"][-1], dtype=float)
        M = np.zeros((3, 3))
        for v, (i, j) in zip(m6, _OFF):
            M[i, j] = v
        theta = np.concatenate([b, k, m6])
        mask = np.zeros(_N12, dtype=bool)
        mask[0:n_est // 2] = True
        est[sensor] = TriadEstimate(sensor, b, k, M, theta, mask, np.zeros((0, 3)))
    hist = np.hstack([res["sigma_gyro_bias_S"], res["sigma_accel_bias_S"], res["sigma_gyro_scale_S"],
                      res["sigma_accel_scale_S"]]
                     + ([res["sigma_gyro_misalignment_S"], res["sigma_accel_misalignment_S"]] if misalignment else []))
    return SystematicCalibration(plan, site, float(dt), est, 0.5 * (P + P.T), prior, np.asarray(res["t"]), hist,
                                 {k: v[:_N12] for k, v in true.items()}, {k: int(res["counts"][k]) for k in FIX_OUTCOMES},
                                 misalignment)


def calibrated_systematic(gyro, accel, plan: Plan, site: Site | None = None, dt: float = 0.005,
                          result: SystematicCalibration | None = None, **options):
    """The sensor set after a systematic calibration (:func:`systematic_calibration`) of ``gyro``
    and ``accel`` (SensorErrorParams, SI) with the continuous ``plan``, as :func:`calibrated` gives
    it for the least-squares route: copies whose ``bias_sigma`` and ``scale_factor_sigma`` are the
    filter's final σ, with the fixed ``scale_factor`` zeroed; with the misalignment states (the
    33-state filter) ``misalignment_sigma`` is the RMS of the six off-diagonals' final σ (one σ for
    all six, as :func:`calibrated` sets it) with ``misalignment`` zeroed, without them both keep
    their prior (unchanged); the noise terms are unchanged. The σ are those of the filter's P after
    one simulated run (``result``,
    else :func:`systematic_calibration` with ``options``: seed, fix_rate, sigma_* …); the filter's P
    depends on the data only through the linearisation (the measured increments in Φ), not on the
    realization's errors to first order. The filter's correlations (bias with scale factor, across
    the triads) are dropped: a SensorErrorParams holds independent σ. ValueError naming ``result``
    when it was computed for another plan, site or ``dt`` (or with ``options``, which only a new run
    takes)."""
    for name, p in (("gyro", gyro), ("accel", accel)):
        if not isinstance(p, _core.SensorErrorParams):
            raise TypeError(f"{name}: expected a SensorErrorParams, got {type(p).__name__}")
    if result is None:
        result = systematic_calibration(plan, gyro, accel, site=site, dt=dt, **options)
    elif not isinstance(result, SystematicCalibration):
        raise TypeError(f"result: expected a SystematicCalibration, got {type(result).__name__}")
    else:
        site = Site() if site is None else site
        same = _check_plan(plan) is result.plan or (
            len(plan) == len(result.plan) and all(
                a.duration == b.duration and a.rate == b.rate and np.array_equal(a.C_N_S, b.C_N_S)
                and np.array_equal(a.axis_N, b.axis_N) for a, b in zip(plan.segments, result.plan.segments)))
        if not same or result.site != site or result.dt != dt or options:
            raise ValueError(f"result: computed for the plan {result.plan.name!r} at {result.site} and dt = {result.dt!r} "
                             f"s, not for the plan {plan.name!r} at {site} and dt = {dt!r} s"
                             + (f" (and options {sorted(options)} apply to a new run only)" if options else ""))
    out = []
    for name, p in (("gyro", gyro), ("accel", accel)):
        q = p.copy()
        b, k, m = _FILTER_INDEX[name]
        q.bias_sigma = result.sigma[b]
        q.scale_factor_sigma = result.sigma[k]
        q.scale_factor = np.zeros(3)
        if result.misalignment:
            q.misalignment_sigma = float(np.sqrt(np.mean(result.sigma[m] ** 2)))
            q.misalignment = np.zeros((3, 3))
        out.append(q)
    return tuple(out)


#: The columns of a recorded calibration log (any order; others ignored): time [s] and the gyro and
#: accelerometer increments [rad, m/s] or rates [rad/s, m/s²] in the IMU axes.
LOG_COLUMNS = ("t", "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


def read_calibration_log(path: str | os.PathLike, plan: Plan, dt: float) -> dict[str, np.ndarray]:
    """A recorded calibration log (CSV with a header naming :data:`LOG_COLUMNS`; ``#`` comments and
    blank lines skipped) checked against the time base of ``plan`` sampled at ``dt`` [s]: the rows
    are the samples t_k = t_0 + k·dt (within 10⁻³·dt), one per sample of the plan (Σ dwell / dt).
    Returns {'t' (n,), 'gyro' (n, 3), 'accel' (n, 3)}. ValueError ``FILE:LINE: ...`` naming the line
    (and what was expected) for a missing column, a short row, a field not a finite number, a time
    off the grid and a log longer or shorter than the plan."""
    plan = _check_plan(plan)
    counts = _check_dt(dt, plan)
    n_plan = sum(counts)

    def columns(header: list[str], line: int):
        missing = [c for c in LOG_COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{path}:{line}: the header lacks the column(s) {', '.join(missing)} "
                             f"(expected {', '.join(LOG_COLUMNS)})")
        return [(c, header.index(c)) for c in LOG_COLUMNS]

    data, lines = read_table(path, columns)
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ValueError(f"{path}:{lines[r]}: field {LOG_COLUMNS[c]}: {float(data[r, c])!r} is not a finite number")
    t = data[:, 0]
    off = np.abs(t - t[0] - np.arange(len(t)) * dt) > 1e-3 * dt
    if off.any():
        r = int(np.argmax(off))
        raise ValueError(f"{path}:{lines[r]}: t = {float(t[r]):.9g} s, expected {float(t[0] + r * dt):.9g} s (sample {r} "
                         f"of the {dt:g} s period from t = {float(t[0]):.9g} s): a gap or a different sample period")
    if len(t) > n_plan:
        raise ValueError(f"{path}:{lines[n_plan]}: sample {n_plan} (t = {float(t[n_plan]):.9g} s) past the plan's end: "
                         f"the plan {plan.name!r} lasts {plan.duration:g} s = {n_plan} samples of {dt:g} s")
    if len(t) < n_plan:
        raise ValueError(f"{path}:{lines[-1]}: the log ends after {len(t)} samples (t = {float(t[-1]):.9g} s); the plan "
                         f"{plan.name!r} lasts {plan.duration:g} s = {n_plan} samples of {dt:g} s")
    return {"t": t, "gyro": data[:, 1:4], "accel": data[:, 4:7]}


# ---- plan files (TOML) ---------------------------------------------------------------------------------

#: Keys of a plan file: its top level, each ``[[positions]]`` entry, ``[rate_table]``, ``[site]`` and ``[fixture]``.
PLAN_KEYS = ("name", "dwell", "positions", "rate_table", "site", "fixture", "parameters")
#: Keys of a plan file's optional ``[parameters]``: the groups estimated per sensor.
PARAMETERS_KEYS = ("gyro", "accel")
RATE_TABLE_KEYS = ("rate", "turns", "axes")
POSITION_KEYS = ("name", "euler_deg", "matrix", "dwell")
SITE_KEYS = ("latitude", "height", "longitude")
FIXTURE_KEYS = ("tilt_sigma", "azimuth_sigma", "rate_sigma")


@dataclass(frozen=True)
class PlanFile:
    """A plan file read: the static ``plan``, its ``site`` and ``fixture_errors`` (the defaults
    where the file has no ``[site]`` / ``[fixture]``), and ``parameters`` {sensor: groups} from its
    ``[parameters]`` (None without it: the caller's default, e.g.
    ``sins.calibration_flight.plan_parameters``; a sensor the table leaves out: not estimated)."""

    plan: Plan
    site: Site
    fixture_errors: FixtureErrors
    parameters: dict | None = None


def _where(source: str, key: str) -> str:
    return f"{source}: {key}" if source else key


def _check_keys(d: Any, known: Sequence[str], source: str, path: str) -> dict:
    if not isinstance(d, dict):
        raise ValueError(_where(source, f"{path}: expected a table, got {d!r}"))
    for k in d:
        if k not in known:
            key = f"{path}.{k}" if path else k
            raise ValueError(_where(source, f"{key}: unknown key; expected one of: {', '.join(known)}"))
    return d


def _quantity(v: Any, dim: str, source: str, key: str, what: str) -> float:
    """A number (SI) or a '<value> <unit>' string of dimension ``dim`` (sins.sensors.UNITS)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise ValueError(_where(source, f"{key}: expected {what}, got {v!r}"))
    try:
        x = float(parse_quantity(v, dim, key))
    except (TypeError, ValueError) as exc:
        raise ValueError(_where(source, f"{key}: expected {what} ({str(exc).split(': ', 1)[-1]})")) from None
    return x


def _numbers(v: Any, shape: tuple, source: str, key: str) -> np.ndarray:
    ok = isinstance(v, list) and all(not isinstance(x, bool) for x in np.ravel(np.asarray(v, dtype=object)))
    try:
        a = np.asarray(v, dtype=float) if ok else None
    except (TypeError, ValueError):
        a = None
    if a is None or a.shape != shape or not np.all(np.isfinite(a)):
        raise ValueError(_where(source, f"{key}: expected {'×'.join(map(str, shape))} finite numbers, got {v!r}"))
    return a


def _plan_section(doc: dict, key: str, known, cls, source, special: dict, default: tuple[str, str]):
    """The plan file's [key] table as ``cls(**values)`` (``cls()`` without it): each value a quantity
    of the dimension ``special[name]`` gives, else ``default`` ((dimension, what the error says is
    expected)); errors name ``key.name`` (and the file)."""
    if key not in doc:
        return cls()
    t = _check_keys(doc[key], known, source, key)
    kw = {k: _quantity(v, special.get(k, default)[0], source, f"{key}.{k}", special.get(k, default)[1])
          for k, v in t.items()}
    try:
        return cls(**kw)
    except ValueError as exc:
        raise ValueError(_where(source, f"{key}.{exc}")) from None


def plan_from_toml(text: str, source: str = "", dwell: float | None = None) -> PlanFile:
    """A plan from TOML text (docs/calibration.md §7): ``[[positions]]`` entries, each with
    an orientation — ``euler_deg = [roll, pitch, yaw]`` (C_N_S = R_z(yaw)·R_y(pitch)·R_x(roll)) or
    ``matrix`` (3×3 C_N_S, rows) — and a ``dwell`` (seconds, or a time such as ``"60 s"``; default the
    file's top-level ``dwell``, else ``dwell``); optional ``name``, ``[site]`` (latitude, longitude
    as angles, e.g. ``"45 deg"``; height as a length) and ``[fixture]`` (``tilt_sigma``,
    ``azimuth_sigma`` angles, ``rate_sigma`` relative: the table rate error), and ``[rate_table]``
    (``rate`` an angular rate such as ``"10 deg/s"``, ``turns`` ≥ 1 whole turns per direction, ``axes``
    a list of ``"x"``, ``"y"``, ``"z"``, default all: :func:`rate_table`, flown after the positions;
    with it the positions may be left out), and ``[parameters]`` (``gyro``, ``accel``: lists of
    :data:`PARAMETER_GROUPS` names, e.g. ``gyro = ["bias", "scale_factor", "misalignment",
    "g_sensitivity"]``; "g_sensitivity" for the gyro only; a sensor left out is not estimated).
    ``source`` (the file name) prefixes every
    error; an error names the key path (``positions[2].matrix``), or line and column for bad TOML."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(_where(source, f"not valid TOML: {exc}")) from None
    _check_keys(doc, PLAN_KEYS, source, "")
    default = dwell
    if "dwell" in doc:
        default = _quantity(doc["dwell"], "time", source, "dwell", "a time > 0 (seconds, or e.g. \"60 s\")")
        if not default > 0:
            raise ValueError(_where(source, f"dwell: must be > 0, got {doc['dwell']!r}"))
    positions = doc.get("positions", [] if "rate_table" in doc else None)
    if not isinstance(positions, list) or not (positions or "rate_table" in doc):
        raise ValueError(_where(source, "positions: expected one or more [[positions]] tables (or a [rate_table])"))
    C, T, labels = [], [], []
    for p, pos in enumerate(positions):
        key = f"positions[{p}]"
        _check_keys(pos, POSITION_KEYS, source, key)
        given = [k for k in ("euler_deg", "matrix") if k in pos]
        if len(given) != 1:
            raise ValueError(_where(source, f"{key}: give exactly one of euler_deg, matrix (got {len(given)})"))
        if given[0] == "euler_deg":
            e = _numbers(pos["euler_deg"], (3,), source, f"{key}.euler_deg")
            m = Rotation.from_euler("ZYX", np.radians(e[::-1])).as_matrix()
        else:
            m = _numbers(pos["matrix"], (3, 3), source, f"{key}.matrix")
            err = float(np.max(np.abs(m.T @ m - np.eye(3))))
            if not (err <= 1e-9 and np.linalg.det(m) > 0):
                raise ValueError(_where(source, f"{key}.matrix: not a rotation matrix (|CᵀC − I| = {err:.3g}, "
                                                f"det = {np.linalg.det(m):.3g})"))
        if "dwell" in pos:
            d = _quantity(pos["dwell"], "time", source, f"{key}.dwell", "a time > 0 (seconds, or e.g. \"60 s\")")
        elif default is not None:
            d = float(default)
        else:
            raise ValueError(_where(source, f"{key}.dwell: missing (and no top-level dwell or --dwell given)"))
        if not (math.isfinite(d) and d > 0):
            raise ValueError(_where(source, f"{key}.dwell: must be > 0, got {pos.get('dwell', d)!r}"))
        name = pos.get("name", f"position {p}")
        if not isinstance(name, str):
            raise ValueError(_where(source, f"{key}.name: expected a string, got {name!r}"))
        C.append(m)
        T.append(d)
        labels.append(name)
    name = doc.get("name", Path(source).stem if source else "plan file")
    if not isinstance(name, str):
        raise ValueError(_where(source, f"name: expected a string, got {name!r}"))
    site = _plan_section(doc, "site", SITE_KEYS, Site, source,
                         {"height": ("length", "a length (e.g. \"120 m\")")}, ("angle", "an angle (e.g. \"45 deg\")"))
    fe = _plan_section(doc, "fixture", FIXTURE_KEYS, FixtureErrors, source,
                       {"rate_sigma": ("relative", "a relative σ (e.g. \"10 ppm\")")},
                       ("angle", "an angle (e.g. \"10 arcsec\")"))
    segments = static_plan(np.array(C), np.array(T), name, labels).segments if C else ()
    if "rate_table" in doc:
        rt = _check_keys(doc["rate_table"], RATE_TABLE_KEYS, source, "rate_table")
        if "rate" not in rt or "turns" not in rt:
            raise ValueError(_where(source, f"rate_table.{'rate' if 'rate' not in rt else 'turns'}: missing"))
        rate = _quantity(rt["rate"], "gyro_rate", source, "rate_table.rate", "an angular rate > 0 (e.g. \"10 deg/s\")")
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(_where(source, f"rate_table.rate: must be > 0, got {rt['rate']!r}"))
        turns = rt["turns"]
        if isinstance(turns, bool) or not isinstance(turns, int) or turns < 1:
            raise ValueError(_where(source, f"rate_table.turns: expected an integer ≥ 1, got {turns!r}"))
        axes = rt.get("axes", list(_AXES))
        if not isinstance(axes, list) or not all(isinstance(a, str) for a in axes):
            raise ValueError(_where(source, f"rate_table.axes: expected a list of \"x\", \"y\", \"z\", got {axes!r}"))
        if not axes or sorted(set(axes)) != list(axes) or any(a not in _AXES for a in axes):
            raise ValueError(_where(source, f"rate_table.axes: expected one or more of \"x\", \"y\", \"z\" in that "
                                            f"order, each once, got {axes!r}"))
        segments += rate_table(rate, turns, "", "".join(axes)).segments
    parameters = None
    if "parameters" in doc:
        t = _check_keys(doc["parameters"], PARAMETERS_KEYS, source, "parameters")
        parameters = {}
        for sensor in PARAMETERS_KEYS:
            groups = t.get(sensor, [])
            if not isinstance(groups, list) or not all(isinstance(g, str) for g in groups):
                raise ValueError(_where(source, f"parameters.{sensor}: expected a list of group names "
                                                f"({', '.join(PARAMETER_GROUPS)}), got {groups!r}"))
            if groups:
                try:
                    _columns(groups, sensor)
                except ValueError as exc:
                    raise ValueError(_where(source, f"parameters.{sensor}: {str(exc).split(': ', 1)[-1]}")) from None
            parameters[sensor] = tuple(groups)
    return PlanFile(Plan(segments, name), site, fe, parameters)


def load_plan(path: str | os.PathLike, dwell: float | None = None) -> PlanFile:
    """:func:`plan_from_toml` of the file at ``path`` (its name prefixes every error)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"{os.fspath(path)}: cannot read the plan file: {exc.strerror or exc}") from None
    return plan_from_toml(text, os.fspath(path), dwell)


def plan_to_toml(plan: Plan, site: Site | None = None, fixture_errors: FixtureErrors | None = None,
                 parameters: dict | None = None) -> str:
    """A plan as plan-file TOML: its static positions as ``[[positions]]`` and a rate table after them
    (:func:`rate_table_of`) as ``[rate_table]``; :func:`plan_from_toml` reads it back to the same
    matrices, dwells, rates and names, bit for bit (floats in their shortest round-trip form, angles,
    rates and lengths SI), and ``parameters`` {sensor: groups} (a :attr:`PlanFile.parameters`) as
    ``[parameters]``. ValueError naming ``plan`` for turning segments that are not a rate table."""
    plan = _check_plan(plan)
    q = lambda v: json.dumps(v, ensure_ascii=False)  # noqa: E731  (a TOML basic string: JSON's escaping is valid TOML)
    lines = [f"name = {q(plan.name)}", ""]
    if site is not None:
        lines += ["[site]", f"latitude = {site.latitude!r}", f"longitude = {site.longitude!r}",
                  f"height = {site.height!r}", ""]
    if fixture_errors is not None:
        lines += ["[fixture]", f"tilt_sigma = {fixture_errors.tilt_sigma!r}",
                  f"azimuth_sigma = {fixture_errors.azimuth_sigma!r}", f"rate_sigma = {fixture_errors.rate_sigma!r}", ""]
    if parameters is not None:
        lines += ["[parameters]"] + [f"{s} = [" + ", ".join(q(g) for g in parameters.get(s, ())) + "]"
                                      for s in PARAMETERS_KEYS] + [""]
    static, table = rate_table_of(plan)
    if table is not None:
        rate, turns, axes = table
        lines += ["[rate_table]", f"rate = {rate!r}", f"turns = {turns}",
                  "axes = [" + ", ".join(q(a) for a in axes) + "]", ""]
    for seg in static.segments:
        rows = ", ".join("[" + ", ".join(repr(float(x)) for x in r) + "]" for r in seg.C_N_S)
        lines += ["[[positions]]", f"name = {q(seg.name)}", f"matrix = [{rows}]", f"dwell = {float(seg.duration)!r}", ""]
    return "\n".join(lines)
