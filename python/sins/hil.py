"""Hardware in the loop: the IMU frame that ``python -m sins emulate`` streams, the frames of one
realization, fault injection as data, and the pacing loop, in Python (:func:`pace`) or handed to
the C++ pacer (:func:`pace_cpp`) (docs/hil.md, issue 29).

Library layer (docs/architecture.md): nothing here parses arguments or prints; the only sockets it
opens are the ones it is asked for: the UDP sender (:func:`udp_sender`) and the solution receiver
(:func:`udp_receiver`), and the pseudo-terminal of :class:`PtyStream` (the byte stream, with its
deframer :class:`StreamDecoder`: docs/hil.md §9). It writes a file only when given its path
(:func:`plot_loop_errors`; the schedule and record of :func:`pace_cpp`, in the folder it is given)
and starts a process only when asked: :func:`pace_cpp` runs the compiled pacer
(examples/cpp/imu_emulator.cpp) it is given.

The frame ``sins48`` (48 bytes, little-endian, no padding)
---------------------------------------------------------

======  ======  ========  ===========================================================================
offset  size    type      field
======  ======  ========  ===========================================================================
0       4       uint32    sync word :data:`SYNC` = 0x4C485349 (the bytes ``"ISHL"`` on the wire)
4       4       uint32    frame counter k (0 for the truth's first interval; wraps at 2³²)
8       8       uint64    time tag [ns]: the end of the increment's interval, t_{k+1} − t_0 of the truth
16      4       uint32    status word (:data:`STATUS_DTHETA_SATURATED`, :data:`STATUS_DV_SATURATED`)
20      12      3×int32   Δθ_S x, y, z, LSB :data:`DTHETA_LSB` = 2⁻³¹ rad (range ±1 rad per frame)
32      12      3×int32   Δv_S x, y, z, LSB :data:`DV_LSB` = 2⁻²⁶ m/s (range ±32 m/s per frame)
44      4       uint32    CRC-32 of bytes 0–43 (IEEE 802.3: polynomial 0x04C11DB7 reflected, init and
                          final XOR 0xFFFFFFFF; ``zlib.crc32``)
======  ======  ========  ===========================================================================

Quantisation and saturation. A word is n = clamp(⌊x / LSB + ½⌋, −2³¹, 2³¹ − 1) (round half up,
the rounding of the library's own quantisation term), with no residual carried from frame to frame;
the decoded value is n·LSB (exact in double: the LSBs are powers of two). So a decoded increment
differs from the corrupted one by at most LSB/2 unless the word saturates, when the status bit of
that triad is set. This is the transport resolution of the message and composes *after* the
sensor error model: the library's range term (|x̃| ≤ range·T0) and quantisation term (step q with
the residual carried, the IMU's own quantiser) act first, in ``sins.corrupt``; the frame then rounds
the result to its LSB. Where q is set it should be a multiple of the LSB (then the second rounding
changes the value by at most one ulp-level amount, far below the LSB).

The vendor frame ``kvh1750`` (36 bytes, big-endian; docs/hil.md §10): the KVH 1750 IMU's normal-mode
message, format A, from the KVH 1775 IMU Technical Manual's Appendix C, Electrical Signaling ICD
56-0298 Rev. B (Tables 5-1, 5-2, 5-8, 5-9): header 0xFE81FF55, Δθ_S x y z [rad] and acceleration
x y z [g] as float32, a status byte, a 7-bit sequence number, an int16 temperature and the
CRC-32/MPEG-2 of bytes 0–31 (:func:`encode_kvh1750_frame`, :func:`decode_kvh1750_frame`). Its
resolution is float32's (relative 2⁻²⁴) and it has no time tag (the loop uses T = 1/rate).

The GNSS frame ``sinsgnss`` (124 bytes, little-endian; docs/hil.md §8): uint32 sync
:data:`GNSS_SYNC` = 0x53534E47 (``"GNSS"``), uint32 the fix counter (the schedule index i of
``simulate_gnss``), uint64 the time tag of validity [ns] on the IMU frames' clock (t_i − t_0 of the
truth), uint32 status (:data:`GNSS_STATUS_POSITION`, :data:`GNSS_STATUS_VELOCITY`), uint32 zero,
twelve float64 r_E x y z [m] (ECEF), v_E x y z [m/s] (relative to the Earth, ECEF), σ_r N E D [m],
σ_v N E D [m/s] (the fields of ``sins::GnssFix``, bit for bit), uint32 CRC-32 of bytes 0–119.

The solution message ``sinsnav100`` (100 bytes, little-endian), what the reference flight loop
sent back before it reported faults (docs/hil.md §6): uint32 sync :data:`SOLUTION_SYNC` =
0x4E534853 (``"SHSN"``), uint32 the counter of the frame just stepped, eleven float64 t [s], R_B x
y z [m], V_B x y z [m/s], q_B_S w x y z (the base frame B of the mechanization's ``NavState``, bit
for bit), uint32 CRC-32 of bytes 0–95. ``sinsnav108`` (what it sends now): sync
:data:`SOLUTION108_SYNC` = 0x324E4853 (``"SHN2"``), the same 96 bytes after it, then uint32 the
fault flags (:data:`LOOP_FAULT_FLAGS`, bit i) and uint32 the count of the loop's ``fault`` lines
since the previous solution, uint32 CRC-32 of bytes 0–103. :func:`decode_solution` reads both.
"""
from __future__ import annotations

import math
import os
import random
import select
import socket
import struct
import subprocess
import time
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from . import _core, sensors
from .io import atomic_write, save_figure
from .replay import compare_reference
from .trajectory import truth_base_frame

__all__ = [
    "FORMATS", "SYNC", "FRAME_SIZE", "DTHETA_LSB", "DV_LSB", "STATUS_DTHETA_SATURATED", "STATUS_DV_SATURATED",
    "INT32_MIN", "INT32_MAX", "FAULT_KINDS", "Frame", "Fault", "Send", "Sent", "crc32", "encode_frame",
    "decode_frame", "quantize", "frames_from_increments", "frames_from_realization", "realization_increments",
    "parse_fault", "faults_by_frame", "schedule", "frame_period_ns", "pace", "udp_sender", "RATE_RANGE", "random_overshoot_clock",
    "SOLUTION_SYNC", "SOLUTION_SIZE", "Solution", "encode_solution", "decode_solution", "udp_receiver",
    "drain", "fault_frames", "loop_errors", "loop_error_rows", "plot_loop_errors",
    "GNSS_FAULT_KINDS", "GNSS_SYNC", "GNSS_FRAME_SIZE", "GNSS_STATUS_POSITION", "GNSS_STATUS_VELOCITY", "GnssFrame",
    "encode_gnss_frame", "decode_gnss_frame", "gnss_frames_from_fixes", "gnss_frames_from_realization",
    "gnss_faults_by_fix", "gnss_fault_frames", "SOLUTION_FORMATS", "SOLUTION108_SYNC", "SOLUTION108_SIZE", "LOOP_FAULT_FLAGS",
    "fault_flag_names", "STREAM_SYNCS", "UART_BITS_PER_BYTE", "Deframed", "StreamDecoder", "deframe", "garbage_bytes",
    "stream_load", "uart_sends", "PtyStream", "STREAM_FAULT_KINDS", "SCHEDULE_MAGIC", "RECORD_MAGIC", "MAX_DATAGRAM", "encode_schedule", "decode_pacer_record",
    "pace_cpp", "PACER_EXE",
    "KVH1750_HEADER", "KVH1750_FRAME_SIZE", "KVH1750_STATUS_VALID", "KVH1750_SEQUENCE_MODULUS", "KVH1750_TEMPERATURE_C",
    "STANDARD_GRAVITY", "Kvh1750Frame", "crc32_mpeg2", "encode_kvh1750_frame", "decode_kvh1750_frame",
    "kvh1750_frames_from_increments", "encode_imu_frame", "frame_size",
]

#: IMU frame formats (``python -m sins emulate --format``): ``sins48`` (this module's own, above)
#: and ``kvh1750`` (the KVH 1750 IMU's normal-mode message, format A: :func:`encode_kvh1750_frame`;
#: docs/hil.md §10).
FORMATS = ("sins48", "kvh1750")
SYNC = 0x4C485349
FRAME_SIZE = 48
DTHETA_LSB = 2.0 ** -31  # rad
DV_LSB = 2.0 ** -26      # m/s
STATUS_DTHETA_SATURATED = 1 << 0
STATUS_DV_SATURATED = 1 << 1
INT32_MIN, INT32_MAX = -(2 ** 31), 2 ** 31 - 1
#: The IMU rates the emulator paces [Hz].
RATE_RANGE = (100.0, 2000.0)
_BODY = struct.Struct("<IIQI3i3i")  # everything but the CRC
_CRC = struct.Struct("<I")
assert _BODY.size + _CRC.size == FRAME_SIZE


@dataclass(frozen=True)
class Frame:
    """One decoded frame: ``counter``, ``time_ns``, ``status`` and the raw words ``dtheta``,
    ``dv`` (3 ints each; the increments are ``np.array(dtheta) * DTHETA_LSB`` [rad] and
    ``np.array(dv) * DV_LSB`` [m/s], or :attr:`dtheta_S` / :attr:`dv_S`)."""

    counter: int
    time_ns: int
    status: int
    dtheta: tuple[int, int, int]
    dv: tuple[int, int, int]

    @property
    def dtheta_S(self) -> np.ndarray:
        return np.array(self.dtheta, dtype=float) * DTHETA_LSB

    @property
    def dv_S(self) -> np.ndarray:
        return np.array(self.dv, dtype=float) * DV_LSB


def crc32(data: bytes) -> int:
    """CRC-32/IEEE 802.3 of ``data`` (``zlib.crc32``)."""
    return zlib.crc32(data) & 0xFFFFFFFF


def encode_frame(frame: Frame) -> bytes:
    """The 48 bytes of ``frame`` (module docstring); ValueError naming a field out of its range."""
    for name, v, lo, hi in (("counter", frame.counter, 0, 2 ** 32 - 1), ("time_ns", frame.time_ns, 0, 2 ** 64 - 1),
                            ("status", frame.status, 0, 2 ** 32 - 1)):
        if not isinstance(v, (int, np.integer)) or not lo <= int(v) <= hi:
            raise ValueError(f"frame.{name}: expected an integer in [{lo}, {hi}], got {v!r}")
    for name, words in (("dtheta", frame.dtheta), ("dv", frame.dv)):
        if len(words) != 3 or not all(INT32_MIN <= int(w) <= INT32_MAX for w in words):
            raise ValueError(f"frame.{name}: expected 3 int32 words, got {words!r}")
    body = _BODY.pack(SYNC, int(frame.counter), int(frame.time_ns), int(frame.status),
                      *(int(w) for w in frame.dtheta), *(int(w) for w in frame.dv))
    return body + _CRC.pack(crc32(body))


def _checked_fields(data: bytes, what: str, body: struct.Struct, sync_word: int,
                    crc_of: Callable[[bytes], int] = crc32, crc_word: struct.Struct = _CRC, counter_field: int = 1) -> tuple:
    """The fields of a frame whose ``body`` is followed by its CRC (``crc_of`` of the body, packed as
    ``crc_word``), after the checks of §1 in their order (size, then sync, then CRC), each failure a
    ValueError naming it and ``what`` (the CRC failure with the counter, field ``counter_field``)."""
    data = bytes(data)
    size = body.size + crc_word.size
    if len(data) != size:
        raise ValueError(f"{what}: size {len(data)} bytes, expected {size}")
    fields = body.unpack_from(data)
    if fields[0] != sync_word:
        raise ValueError(f"{what}: sync word 0x{fields[0]:08X}, expected 0x{sync_word:08X}")
    (crc,) = crc_word.unpack_from(data, body.size)
    computed = crc_of(data[:body.size])
    if crc != computed:
        raise ValueError(f"{what} {fields[counter_field]}: CRC 0x{crc:08X} does not match the computed 0x{computed:08X}")
    return fields


def decode_frame(data: bytes) -> Frame:
    """The :class:`Frame` of 48 bytes; ValueError naming what is wrong (``size``, ``sync``, ``CRC``)."""
    sync, counter, time_ns, status, *words = _checked_fields(data, "frame", _BODY, SYNC)
    return Frame(counter, time_ns, status, tuple(words[:3]), tuple(words[3:]))  # type: ignore[arg-type]


def quantize(x: Any, lsb: float) -> tuple[np.ndarray, np.ndarray]:
    """Words n = clamp(⌊x/lsb + ½⌋, −2³¹, 2³¹ − 1) (int64 array, shape of ``x``) and the mask of the
    saturated ones; non-finite input is a ValueError."""
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("increments: must be finite to be framed")
    n = np.floor(x / lsb + 0.5)
    sat = (n > INT32_MAX) | (n < INT32_MIN)
    return np.clip(n, INT32_MIN, INT32_MAX).astype(np.int64), sat


def frame_period_ns(dt: float) -> int:
    """The frame period [ns] of a sample period ``dt`` [s] (rounded to the nanosecond)."""
    return int(round(float(dt) * 1e9))


def frames_from_increments(dtheta_S: Any, dv_S: Any, t: Any) -> list[Frame]:
    """The frames of increments ``dtheta_S``, ``dv_S`` (N, 3) [rad, m/s] over the intervals of the
    sample times ``t`` (N + 1,) [s]: frame k has counter k (mod 2³²), time tag round((t[k+1] − t[0])·1e9)."""
    dtheta_S = np.asarray(dtheta_S, dtype=float)
    dv_S = np.asarray(dv_S, dtype=float)
    t = np.asarray(t, dtype=float)
    if dtheta_S.ndim != 2 or dtheta_S.shape[1] != 3 or dv_S.shape != dtheta_S.shape:
        raise ValueError(f"increments: expected two (N, 3) arrays, got {dtheta_S.shape} and {dv_S.shape}")
    if t.shape != (dtheta_S.shape[0] + 1,):
        raise ValueError(f"t: expected shape ({dtheta_S.shape[0] + 1},), got {t.shape}")
    nth, sth = quantize(dtheta_S, DTHETA_LSB)
    nv, sv = quantize(dv_S, DV_LSB)
    tags = np.rint((t[1:] - t[0]) * 1e9).astype(np.int64)
    status = np.where(sth.any(axis=1), STATUS_DTHETA_SATURATED, 0) | np.where(sv.any(axis=1), STATUS_DV_SATURATED, 0)
    return [Frame(k & 0xFFFFFFFF, int(tags[k]), int(status[k]), tuple(int(w) for w in nth[k]),  # type: ignore[arg-type]
                  tuple(int(w) for w in nv[k])) for k in range(dtheta_S.shape[0])]


def realization_increments(truth: Any, gyro: Any, accel: Any, seed: int = 0, realization: int = 0,
                           count: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One realization's corrupted increments (Δθ̃_S, Δṽ_S), (N, 3) [rad, m/s]: the truth's
    ``dtheta_S``/``dv_S`` through :func:`sins.sensors.corrupt` with ``sensor="gyro"``/``"accel"``,
    ``seed`` and ``realization`` (the first ``count`` samples only, when given: the streams are
    sequential, so they are the first ``count`` of the full run)."""
    dt = float(truth["dt"])
    dth = np.asarray(truth["dtheta_S"], dtype=float)
    dv = np.asarray(truth["dv_S"], dtype=float)
    if count is not None:
        dth, dv = dth[:count], dv[:count]
    g = (sensors.corrupt(dth, gyro, dt, seed=seed, realization=realization, sensor="gyro", specific_force=dv)
         if gyro is not None else dth)
    a = sensors.corrupt(dv, accel, dt, seed=seed, realization=realization, sensor="accel") if accel is not None else dv
    return np.asarray(g), np.asarray(a)


def frames_from_realization(truth: Any, gyro: Any, accel: Any, seed: int = 0, realization: int = 0,
                            count: int | None = None, fmt: str = "sins48") -> list[Any]:
    """The frames of one realization (:func:`realization_increments`, quantised by
    :func:`frames_from_increments`, or with ``fmt="kvh1750"`` rounded to float32 by
    :func:`kvh1750_frames_from_increments` at the truth's ``dt``): what the offline Monte Carlo
    realization ``(seed, realization)`` would see, after the frame's quantisation.
    ``gyro``/``accel``: SensorErrorParams, a dict of datasheet fields, or None (exact increments).
    ``count``: the first frames only."""
    frame_size(fmt)
    g, a = realization_increments(truth, gyro, accel, seed, realization, count)
    if fmt == "kvh1750":
        return kvh1750_frames_from_increments(g, a, float(truth["dt"]))  # type: ignore[return-value]
    t = np.asarray(truth["t"], dtype=float)[:g.shape[0] + 1]
    return frames_from_increments(g, a, t)


# ---- the vendor frame kvh1750 (docs/hil.md §10) ------------------------------------------------
# The KVH 1750 IMU's normal-mode message, format A (KVH 1775 IMU Technical Manual 54-0938, Appendix C
# "Electrical Signaling ICD" 56-0298 Rev. B, Tables 5-1, 5-2, 5-8, 5-9; the 1750 sends the same
# 36-byte message). Big-endian ("MSB is output first"), no padding:
#   bytes 0-3   header 0xFE81FF55 (0xFE first)                                   Table 5-1
#   bytes 4-15  X, Y, Z rotational data, IEEE-754 float32 (here: Δθ_S [rad])   Table 5-2
#   bytes 16-27 X, Y, Z acceleration, float32 [g] (here: Δv_S / (g0·T))        Table 5-2
#   byte 28     status: bits 0-2 gyro x/y/z valid, 4-6 accelerometer x/y/z valid, 3 and 7 always 0
#                                                                              Table 5-8
#   byte 29     sequence number 0-127, +1 per message, back to 0 after 127     Table 5-2
#   bytes 30-31 temperature, int16 (°C, 1/100 °C, °F or 1/100 °F, selectable)    Table 5-2
#   bytes 32-35 CRC-32 of bytes 0-31: polynomial 0x04C11DB7, not reflected in or out, initial value
#               0xFFFFFFFF, no final XOR (CRC-32/MPEG-2)                        Table 5-9
KVH1750_HEADER = 0xFE81FF55
KVH1750_FRAME_SIZE = 36
#: Table 5-8: every sensor's valid bit set (bits 0-2 the gyros, 4-6 the accelerometers).
KVH1750_STATUS_VALID = 0x77
#: Table 5-2: the sequence number counts 0 … 127 and wraps.
KVH1750_SEQUENCE_MODULUS = 128
#: The temperature word the emulator sends (°C; the temperature is not modelled).
KVH1750_TEMPERATURE_C = 25
#: g0 [m/s²] of the acceleration words [g] (the standard gravity of ISO 80000-3).
STANDARD_GRAVITY = 9.80665
_KVH_BODY = struct.Struct(">I3f3fBBh")  # everything but the CRC (Table 5-2)
_KVH_CRC = struct.Struct(">I")
assert _KVH_BODY.size + _KVH_CRC.size == KVH1750_FRAME_SIZE
_BIT_REVERSED = bytes(int(f"{i:08b}"[::-1], 2) for i in range(256))


def crc32_mpeg2(data: bytes) -> int:
    """CRC-32/MPEG-2 of ``data`` (Table 5-9: polynomial 0x04C11DB7, no reflection, init 0xFFFFFFFF,
    no final XOR). Computed with zlib's reflected CRC-32 on the bit-reversed bytes: that register
    is the bit reversal of the unreflected one, and its final XOR 0xFFFFFFFF is undone here."""
    r = (zlib.crc32(bytes(data).translate(_BIT_REVERSED)) ^ 0xFFFFFFFF) & 0xFFFFFFFF
    return int(f"{r:032b}"[::-1], 2)


@dataclass(frozen=True)
class Kvh1750Frame:
    """One KVH 1750 format-A message as transported (Table 5-2): ``sequence`` (0 … 127), ``status``
    (Table 5-8), ``temperature`` (int16, °C here), ``gyro`` Δθ_S x, y, z [rad] and ``accel`` the mean
    specific force x, y, z over the sample interval [g], 3 float32 values each (held as Python floats
    that are exactly float32). The increments are :meth:`dtheta_S` and :meth:`dv_S` (the interval T
    is not in the message: the loop takes it from the rate, T = 1/rate)."""

    sequence: int
    status: int
    temperature: int
    gyro: tuple[float, float, float]
    accel: tuple[float, float, float]

    @property
    def dtheta_S(self) -> np.ndarray:
        return np.array(self.gyro, dtype=float)

    def dv_S(self, dt: float) -> np.ndarray:
        """Δv_S [m/s] = (a [g] · g0) · T, in that order (the flight loop's arithmetic, bit for bit)."""
        return np.array(self.accel, dtype=float) * STANDARD_GRAVITY * float(dt)


def _float32_words(name: str, x: Any) -> list[float]:
    if len(x) != 3 or not all(math.isfinite(float(c)) for c in x):
        raise ValueError(f"kvh1750 frame.{name}: expected 3 finite floats, got {x!r}")
    with np.errstate(over="ignore"):
        out = [float(np.float32(c)) for c in x]
    if not all(math.isfinite(c) for c in out):
        raise ValueError(f"kvh1750 frame.{name}: {x!r} overflows float32")
    return out


def encode_kvh1750_frame(frame: Kvh1750Frame) -> bytes:
    """The 36 bytes of ``frame`` (Tables 5-1/5-2; the floats rounded to float32 to nearest, even);
    ValueError naming a field out of its range."""
    for name, v, lo, hi in (("sequence", frame.sequence, 0, KVH1750_SEQUENCE_MODULUS - 1),
                            ("status", frame.status, 0, 255), ("temperature", frame.temperature, -2 ** 15, 2 ** 15 - 1)):
        if not isinstance(v, (int, np.integer)) or not lo <= int(v) <= hi:
            raise ValueError(f"kvh1750 frame.{name}: expected an integer in [{lo}, {hi}], got {v!r}")
    body = _KVH_BODY.pack(KVH1750_HEADER, *_float32_words("gyro", frame.gyro), *_float32_words("accel", frame.accel),
                          int(frame.status), int(frame.sequence), int(frame.temperature))
    return body + _KVH_CRC.pack(crc32_mpeg2(body))


def decode_kvh1750_frame(data: bytes) -> Kvh1750Frame:
    """The :class:`Kvh1750Frame` of 36 bytes; ValueError naming what is wrong, in the order size,
    header (``sync word``), CRC (``kvh1750 frame 61: CRC 0x… does not match the computed 0x…``, 61 the
    sequence number the bytes claim)."""
    header, *x = _checked_fields(data, "kvh1750 frame", _KVH_BODY, KVH1750_HEADER, crc32_mpeg2, _KVH_CRC,
                                 counter_field=8)
    return Kvh1750Frame(x[7], x[6], x[8], tuple(x[0:3]), tuple(x[3:6]))  # type: ignore[arg-type]


def kvh1750_frames_from_increments(dtheta_S: Any, dv_S: Any, dt: float) -> list[Kvh1750Frame]:
    """The kvh1750 frames of increments ``dtheta_S``, ``dv_S`` (N, 3) [rad, m/s] at the sample period
    ``dt`` [s]: frame k has sequence k mod 128, status :data:`KVH1750_STATUS_VALID`, temperature
    :data:`KVH1750_TEMPERATURE_C`, gyro float32(Δθ) [rad] and accel float32(Δv / (g0·dt)) [g]
    (round to nearest: a relative error of at most 2⁻²⁴ per word). ValueError for a non-finite value
    or one beyond float32's range."""
    dtheta_S = np.asarray(dtheta_S, dtype=float)
    dv_S = np.asarray(dv_S, dtype=float)
    if dtheta_S.ndim != 2 or dtheta_S.shape[1] != 3 or dv_S.shape != dtheta_S.shape:
        raise ValueError(f"increments: expected two (N, 3) arrays, got {dtheta_S.shape} and {dv_S.shape}")
    if not (math.isfinite(float(dt)) and float(dt) > 0):
        raise ValueError(f"dt: expected a sample period > 0 [s], got {dt!r}")
    if not (np.all(np.isfinite(dtheta_S)) and np.all(np.isfinite(dv_S))):
        raise ValueError("increments: must be finite to be framed")
    with np.errstate(over="ignore"):
        g = dtheta_S.astype(np.float32)
        a = (dv_S / (STANDARD_GRAVITY * float(dt))).astype(np.float32)
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(a))):
        raise ValueError("increments: beyond float32's range")
    return [Kvh1750Frame(k % KVH1750_SEQUENCE_MODULUS, KVH1750_STATUS_VALID, KVH1750_TEMPERATURE_C,
                         tuple(float(c) for c in g[k]), tuple(float(c) for c in a[k]))  # type: ignore[arg-type]
            for k in range(dtheta_S.shape[0])]


def frame_size(fmt: str) -> int:
    """The bytes of one IMU frame of ``fmt`` (:data:`FORMATS`); ValueError naming ``fmt``."""
    sizes = {"sins48": FRAME_SIZE, "kvh1750": KVH1750_FRAME_SIZE}
    if fmt not in sizes:
        raise ValueError(f"fmt: expected one of {', '.join(FORMATS)}, got {fmt!r}")
    return sizes[fmt]


def encode_imu_frame(frame: Frame | Kvh1750Frame) -> bytes:
    """The bytes of an IMU frame of either format (:func:`encode_frame`, :func:`encode_kvh1750_frame`)."""
    return encode_kvh1750_frame(frame) if isinstance(frame, Kvh1750Frame) else encode_frame(frame)


# ---- the GNSS frame ----------------------------------------------------------------------------
GNSS_SYNC = 0x53534E47
GNSS_FRAME_SIZE = 124
GNSS_STATUS_POSITION = 1 << 0
GNSS_STATUS_VELOCITY = 1 << 1
_GNSS_BODY = struct.Struct("<IIQII12d")  # everything but the CRC
assert _GNSS_BODY.size + _CRC.size == GNSS_FRAME_SIZE


@dataclass(frozen=True)
class GnssFrame:
    """One GNSS fix on the wire (module docstring): ``counter`` (the schedule index i), ``time_ns``
    the time tag of validity [ns] on the IMU frames' clock, ``status`` (:data:`GNSS_STATUS_POSITION`,
    :data:`GNSS_STATUS_VELOCITY`), ``r_E`` [m] and ``v_E`` [m/s] in ECEF, ``sigma_r_ned`` [m] and
    ``sigma_v_ned`` [m/s] per north/east/down axis (3 floats each): ``sins::GnssFix``'s fields."""

    counter: int
    time_ns: int
    status: int
    r_E: tuple[float, float, float]
    v_E: tuple[float, float, float]
    sigma_r_ned: tuple[float, float, float]
    sigma_v_ned: tuple[float, float, float]


def encode_gnss_frame(frame: GnssFrame) -> bytes:
    """The 124 bytes of ``frame``; ValueError naming a field out of its range (integers) or not
    three finite floats."""
    for name, v, lo, hi in (("counter", frame.counter, 0, 2 ** 32 - 1), ("time_ns", frame.time_ns, 0, 2 ** 64 - 1),
                            ("status", frame.status, 0, 2 ** 32 - 1)):
        if not isinstance(v, (int, np.integer)) or not lo <= int(v) <= hi:
            raise ValueError(f"gnss frame.{name}: expected an integer in [{lo}, {hi}], got {v!r}")
    values = []
    for name in ("r_E", "v_E", "sigma_r_ned", "sigma_v_ned"):
        x = getattr(frame, name)
        if len(x) != 3 or not all(math.isfinite(float(c)) for c in x):
            raise ValueError(f"gnss frame.{name}: expected 3 finite floats, got {x!r}")
        values.extend(float(c) for c in x)
    body = _GNSS_BODY.pack(GNSS_SYNC, int(frame.counter), int(frame.time_ns), int(frame.status), 0, *values)
    return body + _CRC.pack(crc32(body))


def decode_gnss_frame(data: bytes) -> GnssFrame:
    """The :class:`GnssFrame` of 124 bytes; ValueError naming what is wrong (``size``, ``sync``,
    ``CRC``), as :func:`decode_frame`."""
    sync, counter, time_ns, status, _, *x = _checked_fields(data, "gnss frame", _GNSS_BODY, GNSS_SYNC)
    return GnssFrame(counter, time_ns, status, tuple(x[0:3]), tuple(x[3:6]), tuple(x[6:9]),  # type: ignore[arg-type]
                     tuple(x[9:12]))  # type: ignore[arg-type]


def gnss_frames_from_fixes(fixes: Any, t0: float) -> tuple[list[GnssFrame], np.ndarray]:
    """The frames of ``fixes`` (the dict of ``sins._core.simulate_gnss``) on the clock of the IMU frames
    whose truth starts at ``t0`` [s]: fix j has counter index[j], tag round((t[j] − t0)·1e9) [ns];
    returned with the arrival tags round((t_arrival[j] − t0)·1e9) (int64, (m,))."""
    t = np.asarray(fixes["t"], dtype=float)
    tags = np.rint((t - t0) * 1e9).astype(np.int64)
    arrival = np.rint((np.asarray(fixes["t_arrival"], dtype=float) - t0) * 1e9).astype(np.int64)
    if t.size and tags.min() < 0:
        raise ValueError("fixes: a time of validity before the truth's start")
    status = (GNSS_STATUS_POSITION if fixes["has_position"] else 0) | (GNSS_STATUS_VELOCITY if fixes["has_velocity"] else 0)
    r, v = np.asarray(fixes["r_E"], dtype=float), np.asarray(fixes["v_E"], dtype=float)
    sr, sv = np.asarray(fixes["sigma_r_ned"], dtype=float), np.asarray(fixes["sigma_v_ned"], dtype=float)
    frames = [GnssFrame(int(fixes["index"][j]) & 0xFFFFFFFF, int(tags[j]), status, tuple(map(float, r[j])),  # type: ignore[arg-type]
                        tuple(map(float, v[j])), tuple(map(float, sr[j])), tuple(map(float, sv[j])))  # type: ignore[arg-type]
              for j in range(t.size)]
    return frames, arrival


def gnss_frames_from_realization(truth: Any, gnss: Any, seed: int = 0, realization: int = 0,
                                 count: int | None = None) -> tuple[list[GnssFrame], np.ndarray]:
    """The GNSS frames of one realization and their arrival tags [ns] (:func:`gnss_frames_from_fixes`):
    ``sins._core.simulate_gnss`` on ``truth`` in its base frame (:func:`sins.trajectory.truth_base_frame`)
    with the ``gnss=`` dict of :func:`sins.monte_carlo` (:func:`sins.aiding.gnss_settings`) and the
    streams (``seed``, ``realization``) the aided Monte Carlo's realization draws (gnss_simulation.hpp).
    ``count``: only the fixes that arrive by the end of the first ``count`` IMU frames."""
    fixes = _core.simulate_gnss(truth, truth_base_frame(truth), **dict(gnss), seed=int(seed),
                                realization=int(realization))
    t = np.asarray(truth["t"], dtype=float)
    frames, arrival = gnss_frames_from_fixes(fixes, float(t[0]))
    if count is not None:
        end = int(np.rint((t[min(int(count), t.size - 1)] - t[0]) * 1e9))
        keep = [j for j in range(len(frames)) if arrival[j] <= end]
        frames, arrival = [frames[j] for j in keep], arrival[keep]
    return frames, arrival


def gnss_faults_by_fix(faults: Iterable[Fault], counters: Iterable[int]) -> dict[int, Fault]:
    """The GNSS faults among ``faults`` by the fix counter each hits; ValueError naming ``fault`` for
    a counter not among ``counters`` (the fixes sent: an outage removes some) or two faults on one fix."""
    have = set(int(c) for c in counters)
    by_fix: dict[int, Fault] = {}
    for f in faults:
        if f.kind not in GNSS_FAULT_KINDS:
            continue
        k = int(f.frame)  # type: ignore[arg-type]
        if k not in have:
            raise ValueError(f"fault: {f.kind} at fix {k}: no such fix in the stream ({len(have)} fixes)")
        if k in by_fix:
            raise ValueError(f"fault: fix {k} has two faults ({by_fix[k].kind}, {f.kind})")
        by_fix[k] = f
    return by_fix


def _jumped(fr: GnssFrame, metres: float) -> GnssFrame:
    r = np.asarray(fr.r_E, dtype=float)
    r = r + metres * r / np.linalg.norm(r)  # along the geocentric vertical
    return GnssFrame(fr.counter, fr.time_ns, fr.status, tuple(map(float, r)), fr.v_E, fr.sigma_r_ned,  # type: ignore[arg-type]
                     fr.sigma_v_ned)


# ---- faults, as data ---------------------------------------------------------------------------
#: Fault kinds: drop (not sent), duplicate (sent twice, same bytes), late (sent ``value`` s after
#: its slot), freeze (this and the next ``value`` − 1 frames carry the payload of the frame before,
#: with their own counter, tag and a valid CRC), crc (one payload bit flipped after the CRC), and
#: on a byte stream only (docs/hil.md §9) garbage (``value`` random bytes, default 16, before the frame).
FAULT_KINDS = ("drop", "duplicate", "late", "freeze", "crc", "garbage")
#: The faults that exist on a byte stream only (a datagram has no bytes between frames).
STREAM_FAULT_KINDS = ("garbage",)
#: Faults of the GNSS frames (``KIND@FIX[:VALUE]``, FIX the fix counter): gnss_drop (not sent),
#: gnss_crc (one bit of r_E x flipped after the CRC), gnss_jump (r_E moved ``value`` m, default 100,
#: along the local vertical before encoding: a valid frame with a grossly wrong position).
GNSS_FAULT_KINDS = ("gnss_drop", "gnss_crc", "gnss_jump")


@dataclass(frozen=True)
class Fault:
    """A fault at frame ``frame`` (or at the frame whose interval contains ``time`` [s] since the
    truth's start, when ``frame`` is None); ``value``: the delay [s] of ``late``, the length
    [frames] of ``freeze``, the byte count of ``garbage``."""

    kind: str
    frame: int | None = None
    time: float | None = None
    value: float | None = None

    def frame_index(self, period_ns: int) -> int:
        if self.frame is not None:
            return int(self.frame)
        return int(math.floor(float(self.time) * 1e9 / period_ns))  # type: ignore[arg-type]


_DEFAULT_VALUE = {"late": 0.002, "freeze": 10, "gnss_jump": 100.0, "garbage": 16}


def parse_fault(text: str) -> Fault:
    """``KIND@FRAME[:VALUE]`` or ``KIND@TIMEs[:VALUE]`` → :class:`Fault`, e.g. ``drop@120``,
    ``late@3.5s:0.004`` (4 ms late), ``freeze@200:50`` (50 frames); a GNSS fault
    (:data:`GNSS_FAULT_KINDS`) takes a fix counter, ``gnss_jump@3:500``. ValueError naming ``fault``."""
    kind, at, rest = text.partition("@")
    kinds = FAULT_KINDS + GNSS_FAULT_KINDS
    if not at or kind not in kinds:
        raise ValueError(f"fault: expected KIND@FRAME[:VALUE] with KIND one of {', '.join(kinds)}, got {text!r}")
    where, _, value_text = rest.partition(":")
    if kind in GNSS_FAULT_KINDS and where.endswith("s"):
        raise ValueError(f"fault: {kind} takes a fix counter after '@', not a time, got {text!r}")
    frame = time_s = value = None
    try:
        if where.endswith("s"):
            time_s = float(where[:-1])
            if not (math.isfinite(time_s) and time_s >= 0):
                raise ValueError
        else:
            frame = int(where)
            if frame < 0:
                raise ValueError
    except ValueError:
        raise ValueError(f"fault: expected a frame number >= 0 or a time like 1.5s after '@', got {text!r}") from None
    if value_text:
        if kind not in _DEFAULT_VALUE:
            raise ValueError(f"fault: {kind} takes no :VALUE, got {text!r}")
        try:
            value = float(value_text)
        except ValueError:
            value = math.nan
        ok = value > 0 and math.isfinite(value) and (kind not in ("freeze", "garbage") or value == int(value))
        if not ok:
            what = {"freeze": "a whole number of frames", "gnss_jump": "a distance [m]",
                    "garbage": "a whole number of bytes"}.get(kind, "a delay [s]")
            raise ValueError(f"fault: {kind}'s :VALUE must be {what} > 0, got {text!r}")
    elif kind in _DEFAULT_VALUE:
        value = float(_DEFAULT_VALUE[kind])
    return Fault(kind, frame, time_s, value)


@dataclass(frozen=True)
class Send:
    """One datagram of the schedule: frame ``index`` (its counter), ``offset_ns`` after the stream's
    start, the ``data``, the ``fault`` label ('' when clean) and the ``kind`` ('imu' for a sins48
    frame, 'gnss' for a sinsgnss frame, whose ``index`` is the fix counter, 'garbage' for the bytes
    of a garbage fault)."""

    index: int
    offset_ns: int
    data: bytes
    fault: str = ""
    kind: str = "imu"


def faults_by_frame(faults: Iterable[Fault], period_ns: int, n: int) -> dict[int, Fault]:
    """``faults`` by the frame index each hits in a stream of ``n`` frames of period ``period_ns``
    (a fault given by time placed with it). ValueError naming ``fault`` for a frame outside the
    stream, a freeze at frame 0 (nothing to repeat) or two faults on one frame."""
    by_frame: dict[int, Fault] = {}
    for f in faults:
        if f.kind in GNSS_FAULT_KINDS:  # placed by gnss_faults_by_fix
            continue
        k = f.frame_index(period_ns)
        if not 0 <= k < n:
            raise ValueError(f"fault: {f.kind} at frame {k} is outside the stream's {n} frames")
        if f.kind == "freeze" and k == 0:
            raise ValueError("fault: freeze needs a frame before it (frame >= 1)")
        if k in by_frame:
            raise ValueError(f"fault: frame {k} has two faults ({by_frame[k].kind}, {f.kind})")
        by_frame[k] = f
    return by_frame


def schedule(frames: Sequence[Any], period_ns: int, faults: Iterable[Fault] = (),
             gnss: tuple[Sequence[GnssFrame], Any] | None = None, seed: int = 0) -> list[Send]:
    """The datagrams of ``frames`` with ``faults`` applied, in sending order: frame k at offset
    tag_k − tag_0 (its time tag from the first frame's: k·T for a uniform truth, without rounding the
    period to the nanosecond; ``period_ns`` only places a fault given by time) — a duplicate right
    after its original, a late frame at its offset plus the delay, which may put it after later
    frames. ``gnss``: (GNSS frames, their arrival tags [ns]) (:func:`gnss_frames_from_realization`),
    each sent at its arrival tag − tag_0, before the IMU frames of the same offset (a fix arriving
    at the end of frame k's interval precedes frame k, so that a loop applying fixes at the end of
    an update interval applies it there: the aided Monte Carlo's "at or after its arrival"), with
    the GNSS faults applied. ``garbage@k:N``: N bytes (:func:`garbage_bytes` of ``seed``, k, N) sent
    at frame k's offset before it (a Send of kind 'garbage'; for a byte stream, docs/hil.md §9).
    ValueError naming ``fault`` for a frame or fix outside the stream or two faults on one.

    ``frames`` may be :class:`Kvh1750Frame` s (docs/hil.md §10): that message has no time tag, so
    frame k goes at k·``period_ns`` (its interval's end is the truth's t_{k+1}, tag (k + 1)·period
    on the clock of the GNSS tags); a freeze repeats its status, temperature, gyro and accel words
    with its own sequence number; ``crc`` flips the lowest bit of gyro x (byte 7)."""
    faults = list(faults)
    kvh = bool(frames) and isinstance(frames[0], Kvh1750Frame)
    n = len(frames)
    by_frame = faults_by_frame(faults, period_ns, n)
    frozen: dict[int, Any] = {}
    for k, f in by_frame.items():
        if f.kind == "freeze":
            src = frames[k - 1]
            for j in range(k, min(n, k + int(f.value or 1))):
                frozen[j] = src
    out: list[tuple[int, int, Send]] = []
    for k, fr in enumerate(frames):
        f = by_frame.get(k)
        label = ""
        if k in frozen:
            src = frozen[k]
            fr = (Kvh1750Frame(fr.sequence, src.status, src.temperature, src.gyro, src.accel) if kvh else
                  Frame(fr.counter, fr.time_ns, src.status, src.dtheta, src.dv))
            label = "freeze"
        data = encode_imu_frame(fr)
        offset = k * int(period_ns) if kvh else int(fr.time_ns) - int(frames[0].time_ns)
        if f is None or f.kind == "freeze":
            out.append((offset, 0, Send(k, offset, data, label)))
        elif f.kind == "garbage":
            out.append((offset, -2, Send(k, offset, garbage_bytes(seed, k, int(f.value or 1)), "garbage", "garbage")))
            out.append((offset, 0, Send(k, offset, data)))
        elif f.kind == "drop":
            continue
        elif f.kind == "duplicate":
            out.append((offset, 0, Send(k, offset, data, "duplicate")))
            out.append((offset, 1, Send(k, offset, data, "duplicate")))
        elif f.kind == "late":
            late = offset + int(round(float(f.value) * 1e9))  # type: ignore[arg-type]
            out.append((late, 0, Send(k, late, data, "late")))
        elif f.kind == "crc":
            bad = bytearray(data)
            bad[7 if kvh else 20] ^= 0x01  # the lowest bit of Δθ_x (gyro x): the CRC no longer matches
            out.append((offset, 0, Send(k, offset, bytes(bad), "crc")))
    if gnss is not None:
        gframes, arrival = gnss
        by_fix = gnss_faults_by_fix(faults, [g.counter for g in gframes])
        tag0 = int(period_ns) if kvh else int(frames[0].time_ns) if frames else 0
        for g, a in zip(gframes, arrival):
            f = by_fix.get(int(g.counter))
            label = "" if f is None else f.kind
            if f is not None and f.kind == "gnss_drop":
                continue
            if f is not None and f.kind == "gnss_jump":
                g = _jumped(g, float(f.value))  # type: ignore[arg-type]
            data = encode_gnss_frame(g)
            if f is not None and f.kind == "gnss_crc":
                bad = bytearray(data)
                bad[24] ^= 0x01  # the lowest bit of r_E x: the CRC no longer matches
                data = bytes(bad)
            offset = int(a) - tag0
            out.append((offset, -1, Send(int(g.counter), offset, data, label, "gnss")))
    out.sort(key=lambda e: (e[0], e[1]))
    return [s for _, _, s in out]


# ---- pacing ----------------------------------------------------------------------------------
@dataclass
class Sent:
    """What :func:`pace` (or :func:`pace_cpp`) did for one datagram: the frame ``index``, its
    ``deadline_ns`` and the clock's reading ``sent_ns`` just before the send (both on the injected
    clock; CLOCK_MONOTONIC for :func:`pace_cpp`), the ``fault``, the ``kind`` ('imu' or 'gnss', as
    :class:`Send`) and ``error``: the errno of the send as :func:`pace_cpp` records it (0 when it
    went; :func:`pace` leaves 0, its ``send`` callable handles errors)."""

    index: int
    deadline_ns: int
    sent_ns: int
    fault: str = ""
    kind: str = "imu"
    error: int = 0


def pace(sends: Sequence[Send], send: Callable[[bytes], Any], clock: Callable[[], int] = time.monotonic_ns,
         sleep: Callable[[float], Any] = time.sleep, spin_ns: int = 200_000, lead_ns: int = 10_000_000,
         stop: Callable[[], bool] | None = None) -> list[Sent]:
    """Send each datagram at its absolute deadline t0 + ``offset_ns`` (t0 = the clock at the call
    + ``lead_ns``): sleep until ``spin_ns`` before the deadline, then spin on the clock; a datagram
    whose deadline has passed goes at once. Deadlines come from the schedule, never from the
    previous send, so a late wake-up delays one datagram and never the ones after it (no drift).
    ``clock`` returns integer ns (monotonic), ``sleep`` takes seconds, ``send`` takes the bytes;
    ``stop`` (called before each datagram) ends the stream early. Returns one :class:`Sent` each."""
    if spin_ns < 0 or lead_ns < 0:
        raise ValueError(f"spin_ns, lead_ns: must be >= 0, got {spin_ns}, {lead_ns}")
    t0 = int(clock()) + int(lead_ns)
    out: list[Sent] = []
    for s in sends:
        if stop is not None and stop():
            break
        deadline = t0 + s.offset_ns
        while True:
            now = int(clock())
            remaining = deadline - now
            if remaining <= 0:
                break
            if remaining > spin_ns:
                sleep((remaining - spin_ns) * 1e-9)
        send(s.data)
        out.append(Sent(s.index, deadline, now, s.fault, s.kind))
    return out


def udp_sender(host: str, port: int, bind: tuple[str, int] | None = None) -> socket.socket:
    """A UDP socket connected to ``host:port`` (bound first to ``bind`` when given); OSError
    (e.g. ``EADDRINUSE`` for a bound port in use) is the caller's to report."""
    infos = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    family, _, _, _, addr = infos[0]
    sock = socket.socket(family, socket.SOCK_DGRAM)
    try:
        if bind is not None:
            sock.bind(bind)
        sock.connect(addr)
    except OSError:
        sock.close()
        raise
    return sock


def random_overshoot_clock(seed: int, max_overshoot_ns: int, tick_ns: int = 1_000) -> tuple[Callable[[], int], Callable[[float], None]]:
    """A fake (clock, sleep) pair for tests and dry runs: the clock advances ``tick_ns`` per
    reading, and each sleep lasts the asked time plus a uniform random overshoot in
    [0, ``max_overshoot_ns``] (seeded), as an OS scheduler's wake-up would."""
    state = {"t": 0}
    rng = random.Random(seed)

    def clock() -> int:
        state["t"] += tick_ns
        return state["t"]

    def sleep(seconds: float) -> None:
        state["t"] += int(math.ceil(seconds * 1e9)) + rng.randint(0, max_overshoot_ns)

    return clock, sleep



# ---- the byte stream: deframing, UART pacing, the pseudo-terminal (docs/hil.md §9) -------------
#: The sync words a deframer hunts for, as they are on the wire, with the frame length each says.
_IMU_SYNC_BYTES, _GNSS_SYNC_BYTES = struct.pack("<I", SYNC), struct.pack("<I", GNSS_SYNC)
STREAM_SYNCS = {_IMU_SYNC_BYTES: ("imu", FRAME_SIZE), _GNSS_SYNC_BYTES: ("gnss", GNSS_FRAME_SIZE)}
_KVH_SYNC_BYTES = struct.pack(">I", KVH1750_HEADER)  # FE 81 FF 55, as Table 5-1 sends it
#: Bits on the line per byte with 8N1 framing (a start bit, 8 data bits, a stop bit).
UART_BITS_PER_BYTE = 10


@dataclass(frozen=True)
class Deframed:
    """One whole frame found in a byte stream by :class:`StreamDecoder`: its ``kind`` ('imu' for
    sins48, 'gnss' for sinsgnss), its ``data`` (the frame's bytes, CRC verified), the ``offset`` of
    its first byte in the stream, and ``skipped``/``bad_crc``: the bytes discarded since the previous
    frame (0 when the stream was in sync) and, of them, the sync candidates whose CRC failed."""

    kind: str
    data: bytes
    offset: int
    skipped: int = 0
    bad_crc: int = 0
    fmt: str = "sins48"

    @property
    def frame(self) -> Frame | Kvh1750Frame | GnssFrame:
        """The decoded :class:`Frame` (:class:`Kvh1750Frame` when ``fmt`` is kvh1750) or :class:`GnssFrame`."""
        if self.kind == "gnss":
            return decode_gnss_frame(self.data)
        return decode_kvh1750_frame(self.data) if self.fmt == "kvh1750" else decode_frame(self.data)


class StreamDecoder:
    """The deframer of a serial-like byte stream of sins48 and sinsgnss frames (docs/hil.md §9):
    :meth:`feed` it chunks of any size, split anywhere; it returns the whole frames found so far, in
    order. The resync policy, a UART receiver's (and ``Deframer`` in flight_loop.cpp's, byte for byte):

    1. *hunt*: find the first sync word (sins48 ``ISHL`` or sinsgnss ``GNSS``) in the bytes not yet
       used; every byte before it is skipped (the last 3 bytes are kept while no sync is found: a sync
       word may straddle two reads);
    2. *length by kind*: the sync word says the frame's length (48 or 124 bytes); wait for that many;
    3. *CRC*: verified, the frame is yielded and the hunt resumes after its last byte (so bytes inside
       a good frame are never searched); failed, *one* byte (the sync's first) is skipped, counted in
       ``bad_crc``, and the hunt resumes at the next byte — so a frame hidden behind a false sync in
       line noise is still found, and a corrupted frame costs exactly its own bytes.

    ``skipped`` counts every byte not part of a yielded frame (garbage, a corrupted frame's bytes,
    and with :meth:`finish` a partial frame at the end); ``bad_crc`` the CRC failures; ``frames``
    the frames yielded. No frame is yielded twice and none is reordered."""

    def __init__(self, fmt: str = "sins48") -> None:
        """``fmt``: the IMU frames' format (:data:`FORMATS`): with ``kvh1750`` the hunt is for the
        header FE 81 FF 55 and its 36 bytes (CRC-32/MPEG-2), the GNSS frames' rules unchanged."""
        frame_size(fmt)
        self.fmt = fmt
        self._imu_sync = _KVH_SYNC_BYTES if fmt == "kvh1750" else _IMU_SYNC_BYTES
        self._syncs = {self._imu_sync: ("imu", frame_size(fmt)), _GNSS_SYNC_BYTES: ("gnss", GNSS_FRAME_SIZE)}
        self._buf = bytearray()
        self._base = 0  # stream offset of self._buf[0]
        self._skip = 0  # bytes skipped since the previous frame
        self._bad = 0
        self.skipped = 0
        self.bad_crc = 0
        self.frames = 0

    def _discard(self, n: int) -> None:
        del self._buf[:n]
        self._base += n
        self._skip += n
        self.skipped += n

    def feed(self, chunk: bytes) -> list[Deframed]:
        """The frames completed by ``chunk`` (bytes of the stream that follow the previous chunk)."""
        self._buf += chunk
        out: list[Deframed] = []
        while True:
            i = self._buf.find(self._imu_sync)
            j = self._buf.find(_GNSS_SYNC_BYTES, 0, len(self._buf) if i < 0 else i + 3)  # only before i
            first = min(k for k in (i, j, len(self._buf)) if k >= 0)
            if first == len(self._buf):  # 1: no sync here; keep what may be the start of one
                self._discard(max(0, len(self._buf) - 3))
                return out
            self._discard(first)
            kind, size = self._syncs[bytes(self._buf[:4])]
            if len(self._buf) < size:  # 2: wait for the rest
                return out
            data = bytes(self._buf[:size])
            try:  # 3: the frame's own decoder (size and sync hold here: it is the CRC)
                (decode_gnss_frame if kind == "gnss" else decode_kvh1750_frame if self.fmt == "kvh1750" else
                 decode_frame)(data)
            except ValueError:  # one byte, and hunt again
                self._bad += 1
                self.bad_crc += 1
                self._discard(1)
                continue
            out.append(Deframed(kind, data, self._base, self._skip, self._bad, self.fmt))
            del self._buf[:size]
            self._base += size
            self._skip = self._bad = 0
            self.frames += 1

    def finish(self) -> int:
        """End of stream: the bytes left (a partial frame, or a tail of garbage) are skipped;
        returns how many."""
        n = len(self._buf)
        self._discard(n)
        return n


def deframe(data: bytes, chunks: Iterable[int] | None = None, fmt: str = "sins48") -> tuple[list[Deframed], StreamDecoder]:
    """All the frames of a whole byte stream ``data`` (fed in pieces of the sizes ``chunks``, the
    rest in one, when given) and the :class:`StreamDecoder` of ``fmt``, finished, with its counts."""
    dec = StreamDecoder(fmt)
    out: list[Deframed] = []
    pos = 0
    for n in chunks or ():
        out.extend(dec.feed(data[pos:pos + n]))
        pos += n
    out.extend(dec.feed(data[pos:]))
    dec.finish()
    return out, dec


def garbage_bytes(seed: int, frame: int, n: int) -> bytes:
    """The ``n`` bytes of ``garbage@frame:n`` (uniform, keyed by (``seed``, ``frame``): the same
    bytes for the same keys)."""
    return np.random.default_rng((int(seed), int(frame))).integers(0, 256, int(n), dtype=np.uint8).tobytes()


def stream_load(rate_hz: float, gnss_rate_hz: float | None = None, fmt: str = "sins48") -> float:
    """The bytes per second of a stream of IMU frames of ``fmt`` (sins48: 48 bytes, kvh1750: 36) at
    ``rate_hz`` and sinsgnss frames at ``gnss_rate_hz`` [Hz]; × :data:`UART_BITS_PER_BYTE` it is the
    lowest baud that carries it."""
    return float(rate_hz) * frame_size(fmt) + float(gnss_rate_hz or 0.0) * GNSS_FRAME_SIZE


def uart_sends(sends: Sequence[Send], baud: int, chunk_bytes: int = 1) -> list[Send]:
    """``sends`` as a UART at ``baud`` (8N1: :data:`UART_BITS_PER_BYTE` bits a byte) delivers them:
    byte j starts on the line at max(its frame's offset, the end of byte j − 1) and is received when
    its stop bit ends, T_b = 10/``baud`` s later; the bytes go in pieces of ``chunk_bytes``, each at
    the time its last byte is received [ns, rounded], with the send's index, fault and kind. A burst
    faster than the line (a duplicate, garbage, a fix) queues, as in a UART's FIFO."""
    if baud <= 0 or chunk_bytes < 1:
        raise ValueError(f"baud, chunk_bytes: must be > 0, got {baud}, {chunk_bytes}")
    bit_ns = 1e9 * UART_BITS_PER_BYTE / float(baud)  # one byte's time on the line
    out: list[Send] = []
    free = -math.inf  # when the line is free again [ns]
    for s in sends:
        start = max(float(s.offset_ns), free)
        for i in range(0, len(s.data), chunk_bytes):
            piece = s.data[i:i + chunk_bytes]
            done = start + (i + len(piece)) * bit_ns
            out.append(Send(s.index, int(round(done)), piece, s.fault, s.kind))
        free = start + len(s.data) * bit_ns
    return out


class PtyStream:
    """The master side of a pseudo-terminal pair, for a serial-like stream (docs/hil.md §9): the
    slave is set raw (``tty.setraw``: 8 bits, no echo, no line editing or CR/LF mapping) and
    :attr:`path` names it (``/dev/pts/N``) for the reader to open. :meth:`wait_for_reader` waits
    until a process has it open (the master polls POLLHUP until then, as socat's ``wait-slave``),
    then opens it once more itself and sets it raw again before anything is written (and holds it,
    so that :meth:`close` sees when the reader has taken every byte). :meth:`write` writes every byte or
    raises OSError (after ``timeout`` s with the reader not reading); :meth:`close` first lets the
    reader take what is buffered (a pty's hangup discards it). POSIX only."""

    def __init__(self, timeout: float = 5.0) -> None:
        import fcntl  # POSIX only: imported here so that the rest of sins.hil imports everywhere
        import termios
        import tty

        self._tty, self._fcntl, self._termios = tty, fcntl, termios
        self.timeout = float(timeout)
        self.master, slave = os.openpty()
        self.path = os.ttyname(slave)
        tty.setraw(slave)
        os.close(slave)  # until a reader opens it, the master sees POLLHUP
        os.set_blocking(self.master, False)
        self._held = -1

    def wait_for_reader(self, timeout: float, poll_s: float = 0.005) -> bool:
        """True once a process has the slave open (within ``timeout`` s), the line raw again."""
        p = select.poll()
        p.register(self.master, select.POLLOUT)
        end = time.monotonic() + float(timeout)
        while True:
            ev = dict(p.poll(0)).get(self.master, 0)
            if ev and not ev & select.POLLHUP:
                self._held = os.open(self.path, os.O_RDWR | os.O_NOCTTY)
                self._tty.setraw(self._held)
                return True
            if time.monotonic() >= end:
                return False
            time.sleep(poll_s)

    def write(self, data: bytes) -> None:
        view = memoryview(data)
        p = select.poll()
        p.register(self.master, select.POLLOUT)
        while view:
            if not p.poll(int(self.timeout * 1000)):
                raise TimeoutError(f"pty {self.path}: the reader took nothing for {self.timeout:g} s")
            try:
                n = os.write(self.master, view)
            except BlockingIOError:
                continue
            view = view[n:]

    def close(self, drain_timeout: float = 1.0) -> None:
        """Wait (up to ``drain_timeout`` s) until the reader has taken every byte, then close both ends."""
        if self._held >= 0:
            end = time.monotonic() + float(drain_timeout)
            buf = bytearray(4)
            empty = 0  # twice, 20 ms apart: bytes still in the kernel's flip buffer show only once pushed
            while time.monotonic() < end and empty < 2:
                self._fcntl.ioctl(self._held, self._termios.FIONREAD, buf)
                empty = empty + 1 if struct.unpack("i", buf)[0] == 0 else 0
                time.sleep(0.02)
            os.close(self._held)
            self._held = -1
        if self.master >= 0:
            os.close(self.master)
            self.master = -1

    def __enter__(self) -> "PtyStream":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close(0.0 if exc[0] is not None else self.timeout)
# ---- the C++ pacer (examples/cpp/imu_emulator.cpp; docs/hil.md §3) ---------------------------
#: The compiled pacer's name (the CMake target of examples/cpp/imu_emulator.cpp).
PACER_EXE = "sins_example_imu_emulator"
SCHEDULE_MAGIC = b"SINSSCH1"
RECORD_MAGIC = b"SINSREC1"
#: The largest datagram a schedule holds [bytes] (the largest UDP payload over IPv4).
MAX_DATAGRAM = 65507
_FILE_HEADER = struct.Struct("<8sII")   # magic, count, 0
_SCHEDULE_ENTRY = struct.Struct("<qI")  # offset_ns, length (then the bytes)
_RECORD_ENTRY = struct.Struct("<qqiI")  # deadline_ns, sent_ns, errno, 0
_MAX_OFFSET = 2 ** 62


def encode_schedule(sends: Sequence[Send]) -> bytes:
    """The ``sinssched1`` bytes of ``sends`` (docs/hil.md §3, little-endian): "SINSSCH1", uint32
    n, uint32 0, then per datagram int64 ``offset_ns``, uint32 its length L (1 … :data:`MAX_DATAGRAM`)
    and its L bytes. What the C++ pacer reads; ValueError naming ``sends[i]``."""
    if len(sends) >= 2 ** 32:
        raise ValueError(f"sends: {len(sends)} datagrams, at most 2^32 - 1 in a schedule")
    parts = [_FILE_HEADER.pack(SCHEDULE_MAGIC, len(sends), 0)]
    for i, s in enumerate(sends):
        data = bytes(s.data)
        if not 1 <= len(data) <= MAX_DATAGRAM:
            raise ValueError(f"sends[{i}]: {len(data)} bytes, expected 1..{MAX_DATAGRAM}")
        if not -_MAX_OFFSET <= int(s.offset_ns) <= _MAX_OFFSET:
            raise ValueError(f"sends[{i}]: offset {s.offset_ns} ns, expected |offset| <= 2^62")
        parts += [_SCHEDULE_ENTRY.pack(int(s.offset_ns), len(data)), data]
    return b"".join(parts)


def decode_pacer_record(data: bytes, sends: Sequence[Send]) -> list[Sent]:
    """The :class:`Sent` of each datagram in the C++ pacer's ``sinsrec1`` record ``data`` of the
    schedule ``sends`` (docs/hil.md §3): "SINSREC1", uint32 m (the datagrams sent, in schedule
    order), uint32 0, then per datagram int64 deadline_ns, int64 sent_ns (CLOCK_MONOTONIC),
    int32 errno, uint32 0; index, fault and kind from ``sends``. ValueError naming ``pacer record``."""
    data = bytes(data)
    if len(data) < _FILE_HEADER.size:
        raise ValueError(f"pacer record: {len(data)} bytes, shorter than its {_FILE_HEADER.size}-byte header")
    magic, m, _ = _FILE_HEADER.unpack_from(data)
    if magic != RECORD_MAGIC:
        raise ValueError(f"pacer record: byte 0: magic {magic!r}, expected {RECORD_MAGIC!r}")
    if m > len(sends):
        raise ValueError(f"pacer record: byte 8: {m} datagrams sent, the schedule has {len(sends)}")
    want = _FILE_HEADER.size + m * _RECORD_ENTRY.size
    if len(data) != want:
        raise ValueError(f"pacer record: {len(data)} bytes, expected {want} for {m} datagrams")
    return [Sent(s.index, deadline, sent, s.fault, s.kind, err)
            for s, (deadline, sent, err, _) in zip(sends, _RECORD_ENTRY.iter_unpack(data[_FILE_HEADER.size:]))]


def pace_cpp(sends: Sequence[Send], sock: socket.socket, exe: str | os.PathLike, workdir: str | os.PathLike,
             spin_ns: int = 200_000, lead_ns: int = 10_000_000, fifo: int | None = None,
             between: Callable[[], Any] | None = None, poll_s: float = 0.05) -> list[Sent]:
    """:func:`pace` in C++: the compiled ``exe`` (examples/cpp/imu_emulator.cpp) sends ``sends``
    on the connected UDP socket ``sock`` (inherited: its file descriptor is passed) at t0 +
    ``offset_ns`` on CLOCK_MONOTONIC, t0 = its clock at the start + ``lead_ns``, sleeping with
    clock_nanosleep (absolute) until ``spin_ns`` before each deadline and spinning for the rest;
    ``fifo``: its SCHED_FIFO priority. The schedule (:func:`encode_schedule`) and the record
    (:func:`decode_pacer_record`) are files in ``workdir`` (the caller's folder; nothing else is
    written). ``between`` is called every ``poll_s`` seconds while the pacer runs, and once after
    (``emulate --listen`` drains the solutions there). Returns one :class:`Sent` per datagram.
    ValueError with the pacer's one line (it names its option, e.g. ``--fifo``) if it fails."""
    for name, v in (("spin_ns", spin_ns), ("lead_ns", lead_ns)):
        if int(v) < 0 or int(v) % 1000:
            raise ValueError(f"{name}: must be a whole number of microseconds >= 0, got {v} ns")
    workdir = Path(workdir)
    schedule_path, record_path = workdir / "schedule.sinssched1", workdir / "record.sinsrec1"
    with atomic_write(schedule_path, "wb") as fh:
        fh.write(encode_schedule(sends))
    fd = sock.fileno()
    argv = [os.fspath(exe), "--schedule", os.fspath(schedule_path), "--fd", str(fd), "--record",
            os.fspath(record_path), "--spin-us", str(int(spin_ns) // 1000), "--lead-us", str(int(lead_ns) // 1000)]
    if fifo is not None:
        argv += ["--fifo", str(int(fifo))]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, pass_fds=(fd,))
    try:
        while True:
            try:
                proc.wait(timeout=poll_s if between is not None else None)
                break
            except subprocess.TimeoutExpired:
                between()  # type: ignore[misc]
        if between is not None:
            between()
        err = proc.stderr.read().decode(errors="replace")  # type: ignore[union-attr]
    finally:
        if proc.poll() is None:  # interrupted: end the pacer this call started
            proc.kill()
            proc.wait()
        proc.stderr.close()  # type: ignore[union-attr]
    if proc.returncode != 0:
        lines = err.strip().splitlines()
        why = lines[-1].removeprefix("imu_emulator: error: ") if lines else f"exit status {proc.returncode}"
        raise ValueError(why if proc.returncode == 2 else f"the C++ pacer {os.fspath(exe)!r} failed: {why}")
    return decode_pacer_record(record_path.read_bytes(), sends)


# ---- closing the loop: the returned solution ---------------------------------------------------
#: Solution messages :func:`decode_solution` reads; the reference loop sends the last.
SOLUTION_FORMATS = ("sinsnav100", "sinsnav108")
SOLUTION_SYNC = 0x4E534853
SOLUTION_SIZE = 100
SOLUTION108_SYNC = 0x324E4853
SOLUTION108_SIZE = 108
#: The fault flags of sinsnav108, bit i for name i: what the loop reported since the previous
#: solution (docs/hil.md §6): bad_frame (size/sync/crc of a sins48 frame), drop (held), duplicate,
#: out_of_order, late, frozen, saturated, bad_gnss_frame (gnss_size/gnss_sync/gnss_crc),
#: gnss_rejected (χ² gate), gnss_out_of_sequence (refused by the filter's latency check), resync
#: (bytes skipped by the byte-stream deframer, docs/hil.md §9).
LOOP_FAULT_FLAGS = ("bad_frame", "drop", "duplicate", "out_of_order", "late", "frozen", "saturated", "bad_gnss_frame",
                    "gnss_rejected", "gnss_out_of_sequence", "resync")
_SOLUTION = struct.Struct("<II11d")
_SOLUTION108 = struct.Struct("<II11dII")
assert _SOLUTION.size + _CRC.size == SOLUTION_SIZE
assert _SOLUTION108.size + _CRC.size == SOLUTION108_SIZE


@dataclass(frozen=True)
class Solution:
    """One decoded solution message: the ``counter`` of the last frame the loop stepped, its time
    ``t`` [s] and state ``R_B`` [m], ``V_B`` [m/s] (3 floats each), ``q_B_S`` (w, x, y, z) in the
    base frame B (module docstring); ``fault_flags`` (:data:`LOOP_FAULT_FLAGS`) and ``fault_count``
    (the loop's ``fault`` lines since its previous solution): None from a sinsnav100 message."""

    counter: int
    t: float
    R_B: tuple[float, float, float]
    V_B: tuple[float, float, float]
    q_B_S: tuple[float, float, float, float]
    fault_flags: int | None = None
    fault_count: int | None = None


def fault_flag_names(flags: int | None) -> str:
    """The :data:`LOOP_FAULT_FLAGS` set in ``flags``, space-separated ('' for none or None)."""
    if not flags:
        return ""
    return " ".join(n for i, n in enumerate(LOOP_FAULT_FLAGS) if flags >> i & 1)


def encode_solution(sol: Solution, fmt: str = "sinsnav108") -> bytes:
    """The bytes of ``sol`` as ``fmt`` (:data:`SOLUTION_FORMATS`; the loop sends sinsnav108, whose
    fault words are 0 where ``sol``'s are None); for tests and other loops."""
    x = (float(sol.t), *map(float, sol.R_B), *map(float, sol.V_B), *map(float, sol.q_B_S))
    if fmt == "sinsnav100":
        body = _SOLUTION.pack(SOLUTION_SYNC, int(sol.counter) & 0xFFFFFFFF, *x)
    elif fmt == "sinsnav108":
        body = _SOLUTION108.pack(SOLUTION108_SYNC, int(sol.counter) & 0xFFFFFFFF, *x, int(sol.fault_flags or 0),
                                 int(sol.fault_count or 0))
    else:
        raise ValueError(f"fmt: expected one of {', '.join(SOLUTION_FORMATS)}, got {fmt!r}")
    return body + _CRC.pack(crc32(body))


def decode_solution(data: bytes) -> Solution:
    """The :class:`Solution` of a sinsnav100 (100 bytes) or sinsnav108 (108 bytes) message, told
    apart by size and then sync; ValueError naming ``solution`` (size, sync or CRC)."""
    data = bytes(data)
    layouts = {SOLUTION_SIZE: (_SOLUTION, SOLUTION_SYNC), SOLUTION108_SIZE: (_SOLUTION108, SOLUTION108_SYNC)}
    if len(data) not in layouts:
        raise ValueError(f"solution: size {len(data)} bytes, expected {SOLUTION_SIZE} (sinsnav100) or "
                         f"{SOLUTION108_SIZE} (sinsnav108)")
    body, want = layouts[len(data)]
    sync, counter, *x = body.unpack_from(data)
    if sync != want:
        raise ValueError(f"solution: sync word 0x{sync:08X}, expected 0x{want:08X}")
    (crc,) = _CRC.unpack_from(data, body.size)
    if crc != crc32(data[:body.size]):
        raise ValueError(f"solution {counter}: CRC 0x{crc:08X} does not match")
    flags, count = (x[11], x[12]) if body is _SOLUTION108 else (None, None)
    return Solution(counter, x[0], tuple(x[1:4]), tuple(x[4:7]), tuple(x[7:11]), flags, count)  # type: ignore[arg-type]


def udp_receiver(host: str, port: int) -> socket.socket:
    """A non-blocking UDP socket bound to ``host:port`` (for the returned solutions; :func:`drain`
    reads it between frames); OSError (e.g. ``EADDRINUSE``) is the caller's to report."""
    infos = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
    family, _, _, _, addr = infos[0]
    sock = socket.socket(family, socket.SOCK_DGRAM)
    try:
        sock.bind(addr)
    except OSError:
        sock.close()
        raise
    sock.setblocking(False)
    return sock


def drain(sock: socket.socket, into: list[bytes], max_bytes: int = 2048) -> int:
    """Append every datagram waiting on the non-blocking ``sock`` to ``into`` without waiting;
    returns how many were read. Decoding is left for after the stream."""
    n = 0
    while True:
        try:
            into.append(sock.recv(max_bytes))
        except (BlockingIOError, InterruptedError):
            return n
        except ConnectionRefusedError:  # an ICMP error queued on the socket: nothing to read
            continue
        n += 1


def fault_frames(faults: Iterable[Fault], period_ns: int) -> list[tuple[int, str]]:
    """(frame, label) of every frame a fault touches, in frame order: ``drop@k``, ``duplicate@k``,
    ``late@k``, ``crc@k`` one frame each, ``freeze@k:N`` the frames k … k+N−1 (label ``freeze@j``)."""
    out = []
    for f in faults:
        if f.kind in GNSS_FAULT_KINDS:  # a fix, not a frame: the loop's own report marks it
            continue
        k = f.frame_index(period_ns)
        span = int(f.value or 1) if f.kind == "freeze" else 1
        out.extend((j, f"{f.kind}@{j}") for j in range(k, k + span))
    return sorted(out)


def _earth(frame: Any, R_B: Any, V_B: Any, q_B_S: Any, t: Any) -> dict[str, np.ndarray]:
    e = frame.earth_from_base(np.asarray(R_B, dtype=float), np.asarray(V_B, dtype=float),
                              np.asarray(q_B_S, dtype=float), np.asarray(t, dtype=float))
    return {"t": np.asarray(t, dtype=float), "lat_deg": np.degrees(e["lat"]),
            "lon_deg": (np.degrees(e["lon"]) + 180.0) % 360.0 - 180.0, "height_m": e["height"],
            "v_ned": e["v_ned"], "rpy_deg": np.degrees(e["rpy"])}


def gnss_fault_frames(faults: Iterable[Fault], truth: Any, gnss: tuple[Sequence[GnssFrame], Any]) -> list[tuple[int, str]]:
    """(frame, label) of every GNSS fault among ``faults``, in frame order: the fix's arrival tag
    placed among the IMU frames of ``truth`` (frame k's tag round((t[k+1] − t[0])·1e9), as
    :func:`frames_from_increments`) — the first frame whose tag is at or after the arrival, the
    frame :func:`schedule` sends right after the fix (at an equal offset the fix goes first), so the
    first one the loop reads with the fix in hand. Labels ``gnss_drop@fix3``, ``gnss_crc@fix3``,
    ``gnss_jump@fix3``. ``gnss``: (GNSS frames, arrival tags [ns]) of
    :func:`gnss_frames_from_realization`; ValueError naming ``fault`` as :func:`gnss_faults_by_fix`."""
    gframes, arrival = gnss
    by_fix = gnss_faults_by_fix(faults, [g.counter for g in gframes])
    t = np.asarray(truth["t"], dtype=float)
    tags = np.rint((t[1:] - t[0]) * 1e9).astype(np.int64)
    at = {int(g.counter): int(a) for g, a in zip(gframes, np.asarray(arrival, dtype=np.int64))}
    return sorted((int(np.searchsorted(tags, at[c], side="left")), f"{f.kind}@fix{c}") for c, f in by_fix.items())


def loop_errors(solutions: Sequence[Solution], truth: Any, faults: Iterable[Fault] = (),
                period_ns: int | None = None, time_tolerance: float = 1e-6,
                gnss: tuple[Sequence[GnssFrame], Any] | None = None) -> dict[str, Any]:
    """Navigation errors of the returned ``solutions`` against ``truth``, as ``python -m sins
    replay`` reports them (:func:`sins.replay.compare_reference`: err_north_m, err_east_m,
    err_down_m, err_horizontal_m, err_vertical_m, err_v_ned (n, 3) [m/s], err_rpy_deg (n, 3)) and
    phi_B_rad (n, 3), the attitude error as a small rotation in B (``attitude_error_B``),
    both states taken to Earth terms through the truth's base frame
    (:func:`sins.trajectory.truth_base_frame`) at the solution's time. The truth sample of solution
    counter k is k + 1 (frame k ends at t[k+1]); its time must equal the solution's within
    ``time_tolerance`` [s]. Also: ``counter`` (n,), ``faulted`` (n,) the number of injected faults
    in (previous counter, counter] — frames touched by an IMU fault and, with ``gnss`` (the stream's
    GNSS frames and arrival tags), the GNSS faults at the frame the loop reads next after the fix's
    arrival (:func:`gnss_fault_frames`) — ``faults`` (n,) their labels joined by spaces, and what the loop itself reported in the solution
    (sinsnav108): ``detected`` (n,) its fault count since its previous solution (−1 from a
    sinsnav100 message, which carries none) and ``detected_faults`` (n,) the names of its flags
    (:func:`fault_flag_names`). Solutions are taken in counter order (a repeat of a counter is
    dropped). ValueError naming ``solutions``."""
    sols = sorted({int(s.counter): s for s in solutions}.values(), key=lambda s: s.counter)
    if not sols:
        raise ValueError("solutions: none received")
    t_truth = np.asarray(truth["t"], dtype=float)
    k = np.array([s.counter for s in sols], dtype=np.int64)
    if k.max() + 1 >= t_truth.size:
        raise ValueError(f"solutions: counter {int(k.max())} is beyond the truth's {t_truth.size - 1} intervals")
    j = k + 1
    t = np.array([s.t for s in sols])
    bad = np.abs(t - t_truth[j]) > time_tolerance
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"solutions: counter {int(k[i])} has t = {float(t[i])!r} s, the truth's t[{int(j[i])}] is "
                         f"{float(t_truth[j[i]])!r} s")
    frame = truth_base_frame(truth)
    nav = _earth(frame, [s.R_B for s in sols], [s.V_B for s in sols], [s.q_B_S for s in sols], t)
    ref = _earth(frame, np.asarray(truth["R_B"])[j], np.asarray(truth["V_B"])[j], np.asarray(truth["q_B_S"])[j], t)
    err = compare_reference(nav, ref, time_tolerance)
    # the attitude error as a small rotation in B as well: Euler-angle errors are ill-conditioned
    # near pitch ±90° (the launch vehicle's vertical rise), this is not
    q_true = np.asarray(truth["q_B_S"], dtype=float)[j]
    err["phi_B_rad"] = np.array([_core.attitude_error_B(q_true[i], np.array(s.q_B_S, dtype=float))
                                 for i, s in enumerate(sols)]).reshape(-1, 3)
    if period_ns is None:
        period_ns = frame_period_ns(float(truth["dt"]))
    faults = list(faults)
    marks = fault_frames(faults, period_ns)
    if gnss is not None:
        marks = sorted(marks + gnss_fault_frames(faults, truth, gnss))
    faulted, labels, i = [], [], 0
    for kk in k:
        here = []
        while i < len(marks) and marks[i][0] <= kk:
            here.append(marks[i][1])
            i += 1
        faulted.append(len(here))
        labels.append(" ".join(here))
    err.update(counter=k, faulted=np.array(faulted, dtype=np.int64), faults=labels,
               detected=np.array([-1 if s.fault_count is None else int(s.fault_count) for s in sols], dtype=np.int64),
               detected_faults=[fault_flag_names(s.fault_flags) for s in sols])
    return err


def loop_error_rows(err: dict[str, Any]) -> list[dict[str, Any]]:
    """The rows of the errors CSV (``python -m sins emulate --errors``): t, counter, the replay's
    error columns (err_v_n/e/d, err_roll/pitch/yaw_deg), phi_B_x/y/z_rad, faulted, faults (injected),
    detected, detected_faults (the loop's own report)."""
    rows = []
    for i in range(len(err["t"])):
        r: dict[str, Any] = {"t": float(err["t"][i]), "counter": int(err["counter"][i])}
        for key in ("err_north_m", "err_east_m", "err_down_m", "err_horizontal_m", "err_vertical_m"):
            r[key] = float(err[key][i])
        for a, n in enumerate("ned"):
            r[f"err_v_{n}"] = float(err["err_v_ned"][i, a])
        for a, n in enumerate(("roll", "pitch", "yaw")):
            r[f"err_{n}_deg"] = float(err["err_rpy_deg"][i, a])
        for a, n in enumerate("xyz"):
            r[f"phi_B_{n}_rad"] = float(err["phi_B_rad"][i, a])
        r["faulted"] = int(err["faulted"][i])
        r["faults"] = err["faults"][i]
        r["detected"] = int(err["detected"][i])
        r["detected_faults"] = err["detected_faults"][i]
        rows.append(r)
    return rows


def plot_loop_errors(err: dict[str, Any], path: Any, title: str = "closed-loop navigation errors") -> Any:
    """Figure of :func:`loop_errors` (horizontal and vertical position, NED velocity, the attitude
    error φ in B — not roll/pitch/yaw, ill-conditioned near pitch ±90° — vs time), each solution row with faulted frames marked by a dashed red line; written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(err["t"])
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(t, err["err_horizontal_m"], label="horizontal", color="C0")
    axes[0].plot(t, err["err_vertical_m"], label="vertical |Δh|", color="C1")
    axes[0].set_ylabel("position [m]")
    for a, n in enumerate("NED"):
        axes[1].plot(t, err["err_v_ned"][:, a], label=f"v_{n}")
    axes[1].set_ylabel("velocity [m/s]")
    for a, n in enumerate("xyz"):
        axes[2].plot(t, np.degrees(err["phi_B_rad"][:, a]) * 3600.0, label=f"φ_{n} (B)")
    axes[2].set_ylabel("attitude error φ [arcsec]")
    axes[3].step(t, err["faulted"], where="post", color="C3", label="frames faulted since the previous solution")
    if (np.asarray(err["detected"]) >= 0).any():
        axes[3].step(t, np.maximum(err["detected"], 0), where="post", color="C2", ls=":",
                     label="faults the loop reported")
    axes[3].set_ylabel("faulted frames")
    hit = np.asarray(err["faulted"]) > 0
    for ax in axes[:3]:
        for x in t[hit]:
            ax.axvline(x, color="C3", ls="--", lw=0.8, alpha=0.7)
    if hit.any():
        axes[0].plot([], [], color="C3", ls="--", lw=0.8, label="solution after a fault")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", ncol=3, fontsize=8)
    axes[-1].set_xlabel("time [s] (truth time of the returned solution)")
    fig.suptitle(title)
    fig.tight_layout()
    out = save_figure(fig, path, dpi=110)
    plt.close(fig)
    return out
