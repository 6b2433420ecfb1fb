"""A third-party calibration record (issue 27): PSINS's 19-position system calibration.

PSINS (github.com/WangShanpeng/PSINS, BSD-2-Clause) ships ``data/imusysclbt.bin``, a noiseless
simulated record of a 19-position calibration with known injected errors
(tests/data/psins/README.md: provenance, licence). This file rebuilds the 19 attitudes from PSINS's
own definitions (not from sins' code), takes the static segment means of the record's increments,
removes the two injected terms sins does not model (the quadratic ``Ka2`` and the gyro-accelerometer
time asynchrony ``tGA``), estimates the 24 triad parameters with the public ``sins.calibration``
API, and compares them with PSINS's injected values; every difference is predicted, with its
bound derived next to the assertion (docs/calibration.md §12, whose table the last test checks).

References to PSINS are to its files at commit b01d769 (the one that added the record):
base/glvf.m (constants), base/base1/earth.m (gravity), base/base0/a2mat.m, base/base0/rv2m.m,
base/imu/attrottt.m, base/imu/avp2imu.m, base/imu/imuclbt.m, base/imu/imuadderr.m and
demos/test_system_calibration_19pos.m (the script that wrote the record).
"""
from __future__ import annotations

import hashlib
import lzma
import math
import re
from pathlib import Path

import numpy as np
import pytest

from sins import calibration as cal

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "tests" / "data" / "psins" / "imusysclbt.bin.xz"
SHA256 = "7d7ad569bc46d7f3b58dfd57471e89192937ae604ab3e1d982d8332f8de38623"  # the original, uncompressed

# ---- PSINS's constants (base/glvf.m) ------------------------------------------------------------
RE, FLAT, WIE, G0 = 6378137.0, 1.0 / 298.257, 7.2921151467e-5, 9.7803267715
DEG = math.pi / 180.0
SEC = DEG / 3600.0                 # glv.sec, arcsec
DPH = DEG / 3600.0                 # glv.dph, deg/h
PPM = 1e-6                         # glv.ppm
UG = 1e-6 * G0                     # glv.ug: PSINS's µg is 10⁻⁶ of its g0, 9.7803267715e-6 m/s²
UGPG2 = UG / G0**2                 # glv.ugpg2, µg/g²
TS = 0.01                          # the demo's sampling period [s]
LAT = 34.0 * DEG                   # posset(34, 0, 0): latitude 34°, longitude 0, height 0


def psins_gravity(lat: float) -> float:
    """PSINS's gravity magnitude at height 0 (base/base1/earth.m, with glvf.m's beta, beta1)."""
    m = RE * WIE**2 / G0
    beta = 5.0 / 2.0 * m - FLAT - 17.0 / 14.0 * m * FLAT
    beta1 = (5.0 * m * FLAT - FLAT**2) / 8.0
    s, c = math.sin(lat), math.cos(lat)
    return G0 * (1.0 + beta * s**2 - beta1 * (2.0 * s * c) ** 2)


# ---- PSINS's attitudes (ENU navigation frame n, body b; Cnb takes b vectors to n) -----------------
def a2mat(att) -> np.ndarray:
    """base/base0/a2mat.m: att = [pitch; roll; yaw] → Cnb (yaw → pitch → roll: Rz(yaw)·Rx(pitch)·Ry(roll))."""
    (si, sj, sk), (ci, cj, ck) = np.sin(att), np.cos(att)
    return np.array([[cj * ck - si * sj * sk, -ci * sk, sj * ck + si * cj * sk],
                     [cj * sk + si * sj * ck, ci * ck, sj * sk - si * cj * ck],
                     [-ci * sj, si, ci * cj]])


def rv2m(rv) -> np.ndarray:
    """base/base0/rv2m.m: the rotation vector's DCM, I + sin|rv|/|rv|·(rv×) + (1 − cos|rv|)/|rv|²·(rv×)²."""
    n = np.linalg.norm(rv)
    K = np.array([[0.0, -rv[2], rv[1]], [rv[2], 0.0, -rv[0]], [-rv[1], rv[0], 0.0]]) / n
    return np.eye(3) + math.sin(n) * K + (1.0 - math.cos(n)) * K @ K


#: demos/test_system_calibration_19pos.m's ``paras``: body axis, angle [deg], turn time T [s], rest
#: T0 before the turn (attrottt.m: and T1 = T0 after it).
TURNS = [((0, 1, 0), 90, 9, 70), ((0, 1, 0), 90, 9, 20), ((0, 1, 0), 90, 9, 20),
         ((0, 1, 0), -90, 9, 20), ((0, 1, 0), -90, 9, 20), ((0, 1, 0), -90, 9, 20),
         ((0, 0, 1), 90, 9, 20), ((1, 0, 0), 90, 9, 20), ((1, 0, 0), 90, 9, 20), ((1, 0, 0), 90, 9, 20),
         ((-1, 0, 0), 90, 9, 20), ((-1, 0, 0), 90, 9, 20), ((-1, 0, 0), 90, 9, 20),
         ((0, 0, 1), 90, 9, 20), ((0, 0, 1), 90, 9, 20), ((0, 0, -1), 90, 9, 20),
         ((0, 0, -1), 90, 9, 20), ((0, 0, -1), 90, 9, 20)]
ATT0 = np.array([1.0, -91.0, -91.0]) * DEG   # att0 = [1; -91; -91]*glv.deg
TRIM = 3.0  # [s] left out at both ends of each rest: attrottt.m smooths each turn with filtfilt of
#           an AR(1) of time constant 10·ts = 0.1 s, so 3 s (30 time constants) after a turn the
#           attitude is the final one to e⁻³⁰ of 90°, below double rounding; the record's accelerometer
#           increments are the same float32 number over every window (checked below)
ENU_TO_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def psins_attitudes() -> list[np.ndarray]:
    """The 19 rest attitudes Cnb: attrottt.m turns each stage from the previous end attitude Cnb0 by
    Cnb0·rv2m(U·angle), U the unit body axis."""
    C = [a2mat(ATT0)]
    for axis, angle, _T, _T0 in TURNS:
        U = np.array(axis, dtype=float)
        C.append(C[-1] @ rv2m(U / np.linalg.norm(U) * angle * DEG))
    return C


def rest_windows() -> list[tuple[int, int]]:
    """(first, last + 1) row of each rest's window in the record. attrottt.m writes T0 + T + T1 samples
    per stage after the one of att0; avp2imu.m's row i (from 0) is the increment over
    [(i + 1)·ts, (i + 2)·ts] of that history's time, so the turns start at 70, 169, 218, … s."""
    starts, t = [], 0.0
    for _axis, _angle, T, T0 in TURNS:
        starts.append(t + T0)
        t += T0 + T + T0
    rests = [(0.0, starts[0])] + [(starts[k] + TURNS[k][2], starts[k + 1]) for k in range(17)]
    rests.append((starts[17] + TURNS[17][2], t))
    return [(round((a + TRIM) / TS) - 1, round((b - TRIM) / TS) - 1) for a, b in rests]


# ---- PSINS's injected errors (imuclbt.m's defaults), in sins' convention y = (I + diag(k) + M)·x + b
# imuclbt.m hands imuadderr.m eb → −clbt.eb, db → −clbt.db, Ka2 → −clbt.Ka2, dKg = Kg − I,
# dKa = Ka − I; imuadderr.m then gives ω̃ = Kg·ω − eb and f̃ = Ka·(f − Ka2∘f²) − db, and imuclbt.m's
# loop f̃ ← f̃ − fL − tGA·ω̃×f̃ (fL the inner lever arms' term, ~ |ω|²·|r| = 3·10⁻¹⁰ m/s² at rest).
KG = np.eye(3) - np.diag([10.0, 20.0, 30.0]) * PPM + np.array([[0, 10, 20], [30, 0, 40], [50, 60, 0]]) * SEC
EB = np.array([0.1, 0.2, 0.3]) * DPH
KA = np.eye(3) - np.diag([10.0, 20.0, 30.0]) * PPM + np.array([[0, 0, 0], [10, 0, 0], [20, 30, 0]]) * SEC
DB = np.array([10.0, 20.0, 30.0]) * UG
KA2 = np.array([10.0, 20.0, 30.0]) * UGPG2
TGA = 0.001
OFF = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))  # cal.PARAMETER_NAMES' misalignment order


def theta_of(K: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """(b, k, M) of y = K·x + bias in PARAMETER_NAMES order."""
    return np.concatenate([bias, np.diag(K) - 1.0, [K[i, j] for i, j in OFF]])


INJECTED = {"gyro": theta_of(KG, -EB), "accel": theta_of(KA, -DB)}
UNITS = {"gyro": (DPH, "°/h"), "accel": (UG, "µg")}


def scales(sensor: str) -> np.ndarray:
    """Display units of the 12 parameters: bias [°/h or µg], scale factor [ppm], misalignment [″]."""
    return np.array([UNITS[sensor][0]] * 3 + [PPM] * 3 + [SEC] * 6)


# ---- the record ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def record():
    raw = lzma.decompress(RECORD.read_bytes())
    assert hashlib.sha256(raw).hexdigest() == SHA256
    d = np.frombuffer(raw, dtype="<f4").reshape(-1, 7)
    site = cal.Site(LAT)
    C_b = psins_attitudes()
    windows = rest_windows()
    plan = cal.static_plan([ENU_TO_NED @ C for C in C_b], [(b - a) * TS for a, b in windows], name="PSINS 19-position")
    rows = np.concatenate([np.arange(a, b) for a, b in windows])
    means = {"gyro": cal.segment_means(plan, d[rows, 0:3], TS), "accel": cal.segment_means(plan, d[rows, 3:6], TS)}
    # the float32 spacing of the largest |increment| of each window and axis, as a rate (spacing is
    # non-decreasing in |x|): the record rounds every increment of the window to half of it
    ulp = {s: np.array([np.spacing(np.abs(d[a:b, cols]).max(axis=0)).astype(float) / TS for a, b in windows])
           for s, cols in (("gyro", slice(0, 3)), ("accel", slice(3, 6)))}
    return dict(data=d, site=site, C_b=C_b, windows=windows, plan=plan, means=means, ulp=ulp)


def psins_means(C_b) -> dict:
    """PSINS's model of the 19 rest means (double precision), with PSINS's gravity and Earth rate:
    ω_b = Cnbᵀ·ω_ie^n, f_b = Cnbᵀ·(0, 0, g) (at rest avp2imu.m's increments are these times ts, to
    (Ω_E·ts)² ≈ 5·10⁻¹³ relative), through imuclbt.m's errors."""
    w_n = np.array([0.0, WIE * math.cos(LAT), WIE * math.sin(LAT)])
    f_n = np.array([0.0, 0.0, psins_gravity(LAT)])
    out = {"w": [], "f": [], "gyro": [], "accel": []}
    for C in C_b:
        w, f = C.T @ w_n, C.T @ f_n
        yw = KG @ w - EB
        yf = KA @ (f - KA2 * f**2) - DB
        yf = yf - TGA * np.cross(yw, yf)
        for k, v in (("w", w), ("f", f), ("gyro", yw), ("accel", yf)):
            out[k].append(v)
    return {k: np.array(v) for k, v in out.items()}


def corrected_accel(rec, ka2: bool = True, tga: bool = True) -> np.ndarray:
    """The accelerometer means with the two injected terms outside sins' model removed:
    tGA: imuclbt.m's f̃ = f' − tGA·ω̃×f' inverted to first order, f' = f̃ + tGA·ω̃×f̃ (the error,
    tGA²·|ω|²·|f| ≈ 5·10⁻¹⁴ m/s², is nil; ω̃×f̃ is a horizontal vector of tGA·Ω_E·cos L·g
    = 5.9·10⁻⁷ m/s² = 0.061 µg, the same in n for every position);
    Ka2: f' = Ka·(f − Ka2∘f²) − db, so f' + Ka2∘x̄² with x̄ the library's nominal means (what the
    test knows of f) leaves (Ka − I)·(Ka2∘f²) + Ka2∘(f² − x̄²) ≤ 3.5·10⁻⁵·30 µg + 2·1.4·10⁻⁷·30 µg
    ≈ 1.1·10⁻³ µg, counted in the tolerance."""
    F = rec["means"]["accel"].copy()
    if tga:
        F = F + TGA * np.cross(rec["means"]["gyro"], F)
    if ka2:
        x = cal.nominal_means(rec["plan"], rec["site"], "accel")
        F = F + KA2 * x**2
    return F


def gain(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The weighted least squares' gain G (12, 3P), θ̂ = G·(ȳ − x̄), built here from §2's model
    (rows p-major, axis-minor; weights the dwells) — independent of the library's solver."""
    H = np.zeros((3 * len(x), 12))
    for p, xp in enumerate(x):
        for i in range(3):
            r = 3 * p + i
            H[r, i], H[r, 3 + i] = 1.0, xp[i]
            for c, (a, j) in enumerate(OFF):
                if a == i:
                    H[r, 6 + c] = xp[j]
    W = np.repeat(w, 3)
    return np.linalg.solve(H.T @ (W[:, None] * H), H.T * W)


def expected(rec, sensor: str):
    """What sins should estimate from a perfect record, and the bound of the record's departure.

    sins regresses on its own nominal means x̄ (WGS84 normal gravity, Ω_E = 7.292115e-5 rad/s), PSINS
    simulated x_p = ρ·x̄ + h with ρ = g_PSINS/|f_N| (accel) or Ω_PSINS/Ω_E (gyro). With y = A·x_p + b:
    y − x̄ = (ρA − I)·x̄ + b + A·h, so the least squares returns b, k' = ρ(1 + k) − 1, M' = ρ·M (exactly:
    these are in the model) plus G·(A·h + δ), δ the record's departure from its model. Returns
    (θ' (12,), ρ, bound (12,)) with bound = Σ_r |G_cr|·(|A|·|h| + 1 ulp + ε)_r: 1 ulp is half a float32
    spacing for the rounding plus half for PSINS's own double arithmetic (avp2imu.m, imuclbt.m: the
    first test finds every mean within 0.55 spacing of the model), ε the Ka2 correction's 1.1·10⁻³ µg."""
    plan, site = rec["plan"], rec["site"]
    x = cal.nominal_means(plan, site, sensor)
    model = psins_means(rec["C_b"])
    x_p = model["f" if sensor == "accel" else "w"]
    if sensor == "accel":
        rho = psins_gravity(LAT) / site.gravity
        A, eps = KA, 1.1e-3 * UG
    else:
        rho = WIE / float(np.linalg.norm(site.omega_ie_N))
        A, eps = KG, 0.0
    h = x_p - rho * x
    t = INJECTED[sensor]
    want = np.concatenate([t[:3], rho * (1.0 + t[3:6]) - 1.0, rho * t[6:]])
    G = gain(x, np.array([s.duration for s in plan.segments]))
    err = (np.abs(h) @ np.abs(A).T + rec["ulp"][sensor] + eps).reshape(-1)
    return want, rho, np.abs(G) @ err, G


# ---- the tests ----------------------------------------------------------------------------------
def test_the_record_is_the_peer_file_and_its_layout(record):
    d = record["data"]
    assert d.shape == (98200, 7)
    # the time column: 0.02 + 0.01·i [s] (float32: within its spacing at 982 s, 6.1·10⁻⁵ s)
    assert np.max(np.abs(d[:, 6] - (0.02 + TS * np.arange(len(d))))) < 1.2e-4
    # every rest window is really at rest: the accelerometer increments are one float32 number per
    # window and axis (the gyro's at most 3, its 7·10⁻⁷ rad increments jittering across a spacing
    # boundary in PSINS's double arithmetic)
    for a, b in record["windows"]:
        assert all(len(np.unique(d[a:b, c])) == 1 for c in (3, 4, 5))
        assert all(len(np.unique(d[a:b, c])) <= 3 for c in (0, 1, 2))
    assert [b - a for a, b in record["windows"]] == [6400, 8400] + [3400] * 16 + [1400]


def test_the_record_matches_the_psins_model_to_its_float32_rounding(record):
    # The 19 attitudes built here from a2mat/rv2m/attrottt and imuclbt.m's errors with PSINS's
    # gravity and Earth rate reproduce every one of the 114 rest means to the float32 rounding of the
    # increments (half a spacing) plus PSINS's double arithmetic: ≤ 0.55 of a float32 spacing. The
    # ±90° turns being right is what this checks: a wrong attitude is off by ~g, 10⁷ spacings.
    model = psins_means(record["C_b"])
    for sensor in ("gyro", "accel"):
        off = np.abs(record["means"][sensor] - model[sensor]) / record["ulp"][sensor]  # gyro 0.47, accel 0.52
        assert off.max() <= 0.55, (sensor, off.max())


@pytest.mark.parametrize("sensor", ["gyro", "accel"])
def test_sins_recovers_the_injected_errors(record, sensor):
    # All 12 parameters of each triad from the 19 rests (the gyro's too: the Earth rate is enough
    # at this precision on a noiseless record), against PSINS's injected values scaled by ρ (above).
    y = corrected_accel(record) if sensor == "accel" else record["means"]["gyro"]
    e = cal.estimate(record["plan"], record["site"], y, sensor)
    want, rho, bound, _G = expected(record, sensor)
    # ρ − 1: accel +0.1446 ppm, the two gravity models at 34° (PSINS: g0 = 9.7803267715 m/s² and
    # earth.m's series in beta, beta1 = 9.796493808 m/s²; sins: WGS84 normal gravity, |f_N| =
    # 9.796492392 m/s²; Δg = 1.416·10⁻⁶ m/s²); gyro +0.0201 ppm, Ω_E = 7.2921151467e-5 (PSINS) against
    # WGS84's 7.292115e-5 rad/s. Only the scale factors show it (k' − k = (ρ − 1)(1 + k)); M' − M = (ρ − 1)·M
    # ≤ 1·10⁻⁵″ and the bias none.
    if sensor == "accel":
        assert (rho - 1.0) / PPM == pytest.approx(0.14455, abs=5e-5)
    else:
        assert (rho - 1.0) / PPM == pytest.approx(0.020117, abs=1e-5)
    dev = e.theta - want
    assert np.all(np.abs(dev) <= bound), [(n, d / s, b / s) for n, d, b, s in
                                          zip(cal.PARAMETER_NAMES, dev, bound, scales(sensor)) if abs(d) > b]
    # The bounds themselves (so a loosened derivation shows): the float32 spacing of the increments
    # is 2⁻²⁴ to 2⁻²³ of them (6·10⁻⁸ to 1.2·10⁻⁷ relative), so a scale factor is known to ~0.08 ppm
    # at best and a misalignment to ~0.02″ where the gains add up; accel bias ≤ 0.05 µg, k ≤ 0.1 ppm,
    # M ≤ 0.005″; gyro bias ≤ 2·10⁻⁶ °/h, k ≤ 0.1 ppm, M ≤ 0.025″ (measured: 0.032 µg, 0.079 ppm,
    # 0.0039″; 9.8·10⁻⁷ °/h, 0.089 ppm, 0.021″).
    lim = {"accel": (0.05, 0.1, 0.005), "gyro": (2e-6, 0.1, 0.025)}[sensor]
    b = bound / scales(sensor)
    assert b[:3].max() <= lim[0] and b[3:6].max() <= lim[1] and b[6:].max() <= lim[2], b


def test_without_the_ka2_correction_the_accel_estimates_are_off_by_the_predicted_amount(record):
    # Leaving out f + Ka2∘x̄²: the record's means carry −Ka·(Ka2∘f²) (PSINS's quadratic term, 10–30
    # µg/g²), which sins' linear model cannot hold; the least squares puts G·(−Ka2∘x̄²) into the
    # estimates (G the gain built here). Roughly, the up/down pairs read it as a bias: −Ka2_i·g² times
    # the share of the dwell in which axis i is vertical (0.35, 0.29, 0.36: −3.5, −5.8, −10.8 µg); the
    # least squares' exact split, the scale factor taking a part where the up and down dwells differ
    # (z: 186 s up, 68 s down), is −3.80, −6.29, −9.27 µg, over 100 times the bound: the comparison
    # above can fail.
    x = cal.nominal_means(record["plan"], record["site"], "accel")
    with_ka2 = cal.estimate(record["plan"], record["site"], corrected_accel(record), "accel")
    without = cal.estimate(record["plan"], record["site"], corrected_accel(record, ka2=False), "accel")
    want, _rho, bound, G = expected(record, "accel")
    predicted = G @ (-(KA2 * x**2)).reshape(-1)
    assert np.allclose(without.theta - with_ka2.theta, predicted, rtol=1e-9, atol=1e-9 * UG)
    off = (without.theta - want)[:3] / UG
    assert np.allclose(off, [-3.80, -6.29, -9.27], atol=0.01), off
    assert np.all(np.abs(without.theta - want)[:3] > 50 * bound[:3])
    # the gravity model is not what is left: the same without tGA's correction moves the bias by
    # G·(tGA·ω̃×f̃), ≤ 0.03 µg (measured 0.022; docs/calibration.md §12), inside 0.061 µg (the term's size)
    no_tga = cal.estimate(record["plan"], record["site"], corrected_accel(record, tga=False), "accel")
    assert np.all(np.abs(no_tga.theta - with_ka2.theta)[:3] <= 0.03 * UG)


def table(record) -> list[str]:
    """docs/calibration.md §12's table rows: parameter, injected, expected (ρ-scaled), estimated,
    estimated − expected, bound."""
    rows = []
    for sensor in ("gyro", "accel"):
        y = corrected_accel(record) if sensor == "accel" else record["means"]["gyro"]
        e = cal.estimate(record["plan"], record["site"], y, sensor)
        want, _rho, bound, _G = expected(record, sensor)
        s = scales(sensor)
        unit = [UNITS[sensor][1]] * 3 + ["ppm"] * 3 + ["″"] * 6
        for c, name in enumerate(cal.PARAMETER_NAMES[:12]):  # the 12 of every triad (not the gyro's G)
            rows.append(f"| {sensor} | {name} [{unit[c]}] | {INJECTED[sensor][c] / s[c]:.6g} | {want[c] / s[c]:.6f} | "
                        f"{e.theta[c] / s[c]:.6f} | {(e.theta[c] - want[c]) / s[c]:+.2e} | {bound[c] / s[c]:.1e} |")
    return rows


def test_the_table_of_the_docs(record, capsys):
    # docs/calibration.md §12's table, recomputed: every number to half a unit of its last printed
    # digit (the differences to 2 %, the bounds to 6 %: 2–3 significant digits). Run with -s to print it.
    rows = table(record)
    with capsys.disabled():
        print("\n" + "\n".join(rows))
    text = (ROOT / "docs" / "calibration.md").read_text(encoding="utf-8")
    section = text.split("## 12.", 1)[1]
    doc = [ln for ln in section.splitlines() if re.match(r"^\| (gyro|accel) \| ", ln)]
    assert len(doc) == 24, doc

    def cells(line):
        return [c.strip() for c in line.strip().strip("|").split("|")]

    for mine, theirs in zip(rows, doc):
        a, b = cells(mine), cells(theirs)
        assert a[:2] == b[:2], (a, b)
        for k, (x, y) in enumerate(zip(a[2:], b[2:])):
            xv, yv = float(x.replace("−", "-")), float(y.replace("−", "-"))
            digits = y.replace("−", "-").lower().split("e")[0]
            half = 0.5 * 10.0 ** -(len(digits.split(".")[1]) if "." in digits else 0)
            if "e" in y.lower():
                half *= 10.0 ** int(y.lower().split("e")[1])
            assert abs(xv - yv) <= half * 1.0001 + 1e-12, (a[:2], k, x, y)
