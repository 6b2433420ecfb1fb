"""sins.calibration's systematic route: continuous rotation sequences as exact truth (closed forms,
quadrature, continuity), the 21-state aided filter with zero-velocity / known-position updates
(round trip, NEES against its χ² band, the static plan's unobservable scale factors, the filter
against the least-squares route), the residual sensor set and the bad inputs (docs/calibration.md §10)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

import sins
from sins import calibration as cal

DT = 0.01
SITE = cal.Site(math.radians(45.0))
W_E = float(sins.wgs84["omega"])


# ---- truth of continuous sequences ------------------------------------------------------------------

def test_continuous_rotation_is_continuous_and_whole_turns_integrate_in_closed_form():
    rate = math.radians(20.0)
    plan = cal.continuous_rotation(rate)
    cal.check_continuous(plan)          # every segment starts where the one before ends (to 1e-9 rad)
    # whole turns, ±90° about x: the sequence ends where it started (the chain of segment ends)
    assert np.max(np.abs(cal.segment_end(plan.segments[-1]) - plan.segments[0].C_N_S)) < 1e-12
    tr = cal.plan_truth(plan, SITE, DT)
    edges = np.concatenate([[0], np.cumsum(tr["counts"])])
    w_N = SITE.omega_ie_N
    for p in (0, 1, 3):                 # the whole-turn segments about x, y, z
        seg = plan.segments[p]
        a_S = seg.C_N_S.T @ seg.axis_N
        # closed form: ∫ω_S dt = a_S·(2π + T·(u_N·ω_ie_N)) (over whole turns the Earth rate's part
        # across the axis averages out); round-off of the half-angle sums ~1e-16·2π per sample
        want = a_S * (2 * math.pi + seg.duration * (seg.axis_N @ w_N))
        got = tr["dtheta_S"][edges[p]:edges[p + 1]].sum(axis=0)
        assert np.max(np.abs(got - want)) < 1e-12, (p, got - want)
        # the accelerometers see gravity turned about the axis: over a whole turn the mean f_S is the
        # part of f_N along the axis (here ~0: a horizontal axis; |f_N|·4.7e-9 rad off vertical)
        mean_f = tr["dv_S"][edges[p]:edges[p + 1]].sum(axis=0) / seg.duration
        assert np.max(np.abs(mean_f - a_S * (seg.axis_N @ SITE.f_N))) < 1e-12
    # at rest on the table's centre |f_S| = g and |ω_S − Ω·u_S| = Ω_E at every sample (rtol: round-off)
    spin = np.concatenate([np.tile(s.C_N_S.T @ s.axis_N * s.rate, (n, 1)) for s, n in zip(plan.segments, tr["counts"])])
    assert np.allclose(np.linalg.norm(tr["f_S"], axis=1), SITE.gravity, rtol=1e-14, atol=0)
    assert np.allclose(np.linalg.norm(tr["omega_S"] - spin, axis=1), W_E, rtol=1e-12, atol=0)


def test_sequence_truth_is_continuous_across_segments_and_matches_quadrature():
    rate = math.radians(30.0)
    plan = cal.six_position_sequence(2.0, rate)
    tr = cal.plan_truth(plan, SITE, DT)
    edges = np.cumsum(tr["counts"])[:-1]
    # f_S at the first sample of segment p+1 against the end of segment p: the rates are sampled at
    # t_k, so the step between consecutive samples is ≤ |ḟ_S|·dt = g·Ω·dt when the attitude is
    # continuous (an instantaneous turn, as six_position's, would jump by up to 2g)
    step = np.linalg.norm(tr["f_S"][edges] - tr["f_S"][edges - 1], axis=1)
    assert np.all(step <= SITE.gravity * rate * DT * (1 + 1e-9)), step
    # the increments against Simpson's rule of the rates sampled at dt/4 (error (dt/4)⁴|f⁗|/180 ~ 1e-15,
    # below round-off); the last coarse sample of each segment needs the rate after its end: skipped
    fine = cal.plan_truth(plan, SITE, DT / 4)
    h = DT / 4
    for key_inc, key_rate, size in (("dtheta_S", "omega_S", DT * rate), ("dv_S", "f_S", DT * 9.81)):
        c0 = f0 = 0
        worst = 0.0
        for n in tr["counts"]:
            r = fine[key_rate][f0:f0 + 4 * n]
            j = np.arange(n - 1) * 4
            simpson = h / 3 * (r[j] + 4 * r[j + 1] + 2 * r[j + 2] + 4 * r[j + 3] + r[j + 4])
            worst = max(worst, float(np.max(np.abs(tr[key_inc][c0:c0 + n - 1] - simpson))))
            c0, f0 = c0 + n, f0 + 4 * n
        assert worst <= 1e-13 * size, (key_inc, worst)
    # the positions: z down, z up, x down, x up, y down, y up (the accelerometer of the axis down reads −g)
    up_S = np.array([s.C_N_S.T @ np.array([0.0, 0.0, -1.0]) for s in plan.segments if s.rate == 0.0])
    want = np.array([[0, 0, -1], [0, 0, 1], [-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0]], dtype=float)
    assert np.allclose(up_S, want, atol=1e-15)


def test_rotation_sequence_bad_input():
    with pytest.raises(ValueError, match="rate"):
        cal.rotation_sequence([("x", 1.0)], 0.0)
    with pytest.raises(ValueError, match=r"turns\[0\].axis"):
        cal.rotation_sequence([("w", 1.0)], 1.0)
    with pytest.raises(ValueError, match=r"turns\[1\].angle"):
        cal.rotation_sequence([("x", 1.0), ("y", 0.0)], 1.0)
    with pytest.raises(ValueError, match=r"dwell_s\[1\]"):
        cal.rotation_sequence([("x", 1.0)], 1.0, [1.0, -1.0])
    with pytest.raises(ValueError, match="plan: segment 1"):
        cal.check_continuous(cal.six_position(1.0))
