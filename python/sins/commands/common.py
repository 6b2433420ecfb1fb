"""The shared machinery of the command line ``python -m sins <command>``: one error handler, the
argument checkers, and the argument groups several subcommands share — used by every subcommand
module of :mod:`sins.commands`.

Rules every subcommand gets from here (and must not re-implement):

- **Errors**: a bad argument ends the command with *one line* on stderr,
  ``sins <command>: error: <argument>: <what is wrong>``, exit code 2, no traceback
  (``--debug`` shows it), and nothing written. Arguments are checked while parsing, by the
  ``type=`` checkers below, so no work starts before every argument is known good.
- **Output paths** are checked before any work (:func:`sins.io.check_output_file`,
  :func:`sins.io.check_output_dir`, through the ``type=`` checkers :func:`output_file` and
  :func:`output_dir`): a file's parent folder must exist and accept a new file (probed, not
  guessed from permission bits); an output *folder* may be created, with its parents, because the
  user asked for one — but only at write time, and only under an existing writable ancestor. A
  missing suffix is added (``--out /tmp/mc`` writes ``/tmp/mc.npz``) and the command prints the
  path actually written.
- **Writes are atomic**: every file goes through :func:`sins.io.atomic_write` (or a writer of
  :mod:`sins.io` built on it), so an interrupted run never leaves a truncated file.

Adding a subcommand (e.g. ``replay``) takes three steps:

1. a module ``sins/commands/replay.py`` with ``add_arguments(parser)`` and ``run(args) -> int``
   (parse → call the library → write; the computing belongs to the library modules);
2. in ``add_arguments``, give every argument a checking ``type=`` from this module
   (``int_at_least(2)``, ``nonneg_int``, ``positive_float``, ``output_file(".npz")``,
   ``output_dir``, ``input_file``, ``terms_list(...)``); a check that needs several arguments
   goes in an optional ``validate(args)`` in the same module, raising
   ``ArgumentError("--name", "what is wrong")``; both run before ``run``;
3. in :mod:`sins.commands` (the dispatcher), import the module and add one line to
   :data:`sins.commands.COMMANDS`: ``"replay": (replay, "one-line help")``; then place the module
   in the layer table of tests/python/test_import_graph.py (layer 7, commands).

Computation errors (``ValueError``/``TypeError`` naming an argument, ``OSError``) raised from
``run`` reach the same one-line handler.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..aiding import GAINS, gnss_settings
from ..alignment import ARCSEC, DEFAULT_ALIGN_TIME, DEFAULT_AZIMUTH_SIGMA_ARCSEC, DEFAULT_INIT
from ..io import check_output_dir, check_output_file
from ..montecarlo import output_stride
from ..study.schema import DEFAULT_SAMPLE_PERIOD, SET_KEYS, SET_PRESETS, StudyError, check_keys, load, table_of
from ..study.units import quantity, resolve_sensor
from ..trajectory import launch_vehicle_params, load_npz, truth_gravity

__all__ = [
    "ArgumentError", "Parser", "int_at_least", "nonneg_int", "number", "nonneg_float", "positive_float", "output_file",
    "output_dir", "input_file", "terms_list", "handle_errors", "add_truth_argument", "load_truth_argument",
    "check_default_scenario_output", "add_alignment_arguments", "validate_alignment", "alignment_options",
    "FORM_HELP", "SCALAR_HELP", "time_window", "add_gnss_arguments", "gnss_options", "GNSS_SIGMA", "sensor_set",
]


class ArgumentError(ValueError):
    """A bad command-line argument: ``ArgumentError("--runs", "must be >= 2, got 1")``."""

    def __init__(self, argument: str, message: str) -> None:
        super().__init__(f"{argument}: {message}" if argument else message)
        self.argument = argument


class Parser(argparse.ArgumentParser):
    """argparse with its errors raised (as :class:`ArgumentError`) instead of printed with the
    usage block and ``sys.exit``: the one handler in :func:`handle_errors` formats them."""

    def error(self, message: str) -> None:  # type: ignore[override]
        # argparse's messages start "argument --runs: ..."; keep the argument, drop the word.
        if message.startswith("argument "):
            message = message[len("argument "):]
        raise ArgumentError("", message)


# ---- argument checkers (argparse ``type=``) ---------------------------------------------------
def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def int_at_least(low: int) -> Callable[[str], int]:
    """``type=`` for an integer >= ``low`` (e.g. ``--runs``: ``int_at_least(2)``)."""
    def check(text: str) -> int:
        v = _int(text)
        if v < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {v}")
        return v
    check.__name__ = f"int_at_least_{low}"
    return check


nonneg_int = int_at_least(0)


def int_in(low: int, high: int) -> Callable[[str], int]:
    """``type=`` for an integer in ``low``..``high`` (e.g. ``emulate --fifo``: ``int_in(1, 99)``)."""
    def check(text: str) -> int:
        v = _int(text)
        if not low <= v <= high:
            raise argparse.ArgumentTypeError(f"must be an integer in {low}..{high}, got {v}")
        return v
    check.__name__ = f"int_in_{low}_{high}"
    return check


def number(text: str, unit: str = "") -> float:
    """``float(text)``, or argparse's "expected a number [unit]" error; the other number types'
    first step."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number{f' [{unit}]' if unit else ''}, got {text!r}") from None


def positive_float(text: str) -> float:
    """``type=`` for a finite number > 0 (steps, periods [s])."""
    v = number(text)
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return v


def time_window(text: str) -> tuple[float, float]:
    """``type=`` for a window ``START,END`` [s] with START < END, both finite (GNSS outages)."""
    try:
        w = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START,END [s], got {text!r}") from None
    if len(w) != 2 or not (math.isfinite(w[0]) and math.isfinite(w[1]) and w[0] < w[1]):
        raise argparse.ArgumentTypeError(f"expected START,END [s] with START < END, got {text!r}")
    return w


def nonneg_float(text: str) -> float:
    """``type=`` for a finite number >= 0 (standard deviations)."""
    v = number(text)
    if not (math.isfinite(v) and v >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def _type_from(check: Callable[..., Path], **kw: Any) -> Callable[[str], Path]:
    def convert(text: str) -> Path:
        try:
            return check(text, name="", **kw)
        except ValueError as exc:  # argparse prefixes the argument's name
            raise argparse.ArgumentTypeError(str(exc).lstrip(": ")) from None
    convert.__name__ = check.__name__
    return convert


def output_file(suffix: str | None = None, suffixes: tuple[str, ...] = ()) -> Callable[[str], Path]:
    """``type=`` for an output file (see :func:`check_output_file`)."""
    return _type_from(check_output_file, suffix=suffix, suffixes=suffixes)


output_dir = _type_from(check_output_dir)
output_dir.__doc__ = "``type=`` for an output folder (see :func:`check_output_dir`)."


def input_file(text: str) -> Path:
    """``type=`` for an existing readable file."""
    p = Path(text).expanduser()
    if not p.is_file():
        raise argparse.ArgumentTypeError(f"no such file: {text!r}")
    if not os.access(p, os.R_OK):
        raise argparse.ArgumentTypeError(f"cannot read {text!r}")
    return p


def terms_list(parse: Callable[[Any], tuple[str, ...]], aliases: dict[str, Any] | None = None
               ) -> Callable[[str], tuple[str, ...]]:
    """``type=`` for a comma-separated list of error terms, checked by ``parse`` (the API's own
    parser, so the CLI accepts exactly what the function does). ``none`` is the ideal mode; an
    empty value is refused (it is too easily a shell-quoting accident)."""
    aliases = {"none": (), **(aliases or {})}

    def convert(text: str) -> tuple[str, ...]:
        key = text.strip()
        if not key:
            raise argparse.ArgumentTypeError("empty; give comma-separated term names, or 'none' for the ideal mode")
        if key.lower() in aliases:
            return tuple(aliases[key.lower()])
        try:
            return tuple(parse(key))
        except (ValueError, TypeError) as exc:
            msg = str(exc)
            raise argparse.ArgumentTypeError(msg.split(": ", 1)[1] if msg.startswith("terms:") else msg) from None
    convert.__name__ = "terms"
    return convert


# ---- a truth file given to a command (--truth FILE.npz) ----------------------------------------
def add_truth_argument(parser: argparse.ArgumentParser) -> None:
    """``--truth FILE.npz``: a truth written by ``python -m sins trajectory`` or ``python -m sins
    truth`` instead of the built-in launch vehicle (the command's ``--dt`` is then not used)."""
    parser.add_argument("--truth", type=input_file, default=None, metavar="FILE.npz",
                        help="truth .npz (from 'python -m sins trajectory' or 'python -m sins truth'); default: the "
                             "built-in launch vehicle sampled at --dt")


def load_truth_argument(args: argparse.Namespace, output_every: float) -> Any:
    """The truth of ``--truth`` (None when not given), loaded and checked before any work:
    its arrays (the ``python -m sins trajectory`` keys) and the output period against its step
    and duration. ArgumentError naming ``--truth`` / ``--output-every``."""
    path = getattr(args, "truth", None)
    if path is None:
        return None
    try:
        truth = load_npz(path)
    except Exception as exc:  # noqa: BLE001  (not an npz, truncated, ...)
        raise ArgumentError("--truth", f"cannot read {os.fspath(path)!r} as a truth .npz: {exc}") from None
    missing = [k for k in ("t", "R_B", "V_B", "q_B_S", "omega_S", "f_S", "dtheta_S", "dv_S") if k not in truth]
    if missing:
        raise ArgumentError("--truth", f"{os.fspath(path)!r} lacks the truth arrays {missing}")
    try:
        truth_gravity(truth)
        output_stride(float(truth["dt"]), output_every, int(np.asarray(truth["t"]).size))
    except ValueError as exc:
        msg = str(exc)
        arg = "--output-every" if msg.startswith("output_every") else "--truth"
        raise ArgumentError(arg, msg.split(": ", 1)[1] if ": " in msg else msg) from None
    return truth


#: Help texts of --form / --scalar, shared by the subcommands that take them.
FORM_HELP = ("IMU input form: 'increments' (Δθ, Δv per sample, coning/sculling compensated; default) or "
             "'rates' (ω, f samples, the seed paper's eq. 11 by RK4)")
SCALAR_HELP = ("scalar type of the SINS: 'double' (default) or 'float' (a flight build's precision; statistics "
               "are accumulated in double)")


def check_default_scenario_output(dt: float, output_every: float) -> None:
    """ArgumentError unless ``output_every`` fits the default launch-vehicle scenario sampled at
    ``dt`` (its cutoff time / dt samples; see :func:`sins.montecarlo.output_stride`)."""
    t_end = float(launch_vehicle_params().cutoff_time)
    steps = t_end / dt
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ArgumentError("--dt", f"must divide the flight time {t_end:g} s, got {dt:g}")
    try:
        output_stride(dt, output_every, int(round(steps)) + 1)
    except ValueError as exc:
        raise ArgumentError("--output-every", str(exc).split(": ", 1)[1]) from None


# ---- the alignment and init.* options (montecarlo, budget) -------------------------------------
def add_alignment_arguments(p: argparse.ArgumentParser) -> None:
    """The alignment and init.* options (``montecarlo``, ``budget``; docs/alignment.md)."""
    p.add_argument("--alignment", choices=("off", "optical", "gyrocompass"), default="off",
                   help="pad alignment before lift-off: off (start from the true attitude, default), optical "
                        "(levelling + optical azimuth reference) or gyrocompass (levelling + gyrocompassing)")
    p.add_argument("--align-time", type=positive_float, default=DEFAULT_ALIGN_TIME,
                   help=f"alignment window T_align [s], a whole number of --dt (default {DEFAULT_ALIGN_TIME:g})")
    p.add_argument("--azimuth-sigma-arcsec", type=nonneg_float, default=DEFAULT_AZIMUTH_SIGMA_ARCSEC,
                   help="σ of the optical azimuth reference [arcsec], drawn with the term init.azimuth "
                        f"(default {DEFAULT_AZIMUTH_SIGMA_ARCSEC:g})")
    p.add_argument("--init-attitude-sigma-arcsec", type=nonneg_float, default=DEFAULT_INIT["attitude_arcsec"],
                   help=f"σ of init.attitude per base axis [arcsec] (default {DEFAULT_INIT['attitude_arcsec']:g})")
    p.add_argument("--init-velocity-sigma", type=nonneg_float, default=DEFAULT_INIT["velocity_m_s"],
                   help=f"σ of init.velocity per base axis [m/s] (default {DEFAULT_INIT['velocity_m_s']:g})")
    p.add_argument("--init-position-sigma", type=nonneg_float, default=DEFAULT_INIT["position_m"],
                   help=f"σ of init.position per base axis [m] (default {DEFAULT_INIT['position_m']:g})")


def validate_alignment(args: argparse.Namespace, dt: float) -> None:
    """Checks across arguments: T_align a whole number of dt; init.azimuth needs the optical alignment."""
    steps = args.align_time / dt
    if args.alignment != "off" and abs(steps - round(steps)) > 1e-9 * steps:
        raise ArgumentError("--align-time", f"must be a whole number of --dt = {dt:g} s, got {args.align_time:g}")
    if "init.azimuth" in tuple(args.terms or ()) and args.alignment != "optical":
        raise ArgumentError("--terms", "init.azimuth needs --alignment optical (the optical reference's error)")


def alignment_options(args: argparse.Namespace) -> dict[str, Any]:
    """``init=`` and ``alignment=`` keyword arguments from the parsed options."""
    init = {"attitude_sigma_B": args.init_attitude_sigma_arcsec * ARCSEC,
            "velocity_sigma_B": float(args.init_velocity_sigma), "position_sigma_B": float(args.init_position_sigma)}
    alignment = None
    if args.alignment != "off":
        alignment = {"time": float(args.align_time), "azimuth": args.alignment,
                     "azimuth_sigma": args.azimuth_sigma_arcsec * ARCSEC}
    return {"init": init, "alignment": alignment}


# ---- the GNSS aiding options (montecarlo, budget) ------------------------------------------------
#: Default of --gnss-sigma: POSITION,VELOCITY [m, m/s].
GNSS_SIGMA = "3,0.1"


def add_gnss_arguments(p: argparse.ArgumentParser, what: str, gain: bool = False) -> None:
    """``--gnss-rate HZ [--gnss-sigma R,V] [--gnss-latency S] [--gnss-outage S,E ...]`` (and
    ``--gain`` when ``gain``): the GNSS-aided system (docs/aided_navigation.md); ``what`` says what
    --gnss-rate switches to, for its help. :func:`gnss_options` checks them and builds ``gnss=``."""
    g = p.add_argument_group("GNSS-aided (--gnss-rate)")
    g.add_argument("--gnss-rate", type=positive_float, default=None, dest="gnss_rate",
                   help=f"GNSS fix rate [Hz]: {what}")
    g.add_argument("--gnss-sigma", default=GNSS_SIGMA, dest="gnss_sigma",
                   help=f"white 1σ of the fixes per N/E/D axis: POSITION,VELOCITY [m, m/s] (default {GNSS_SIGMA})")
    g.add_argument("--gnss-latency", type=nonneg_float, default=0.0, dest="gnss_latency",
                   help="arrival minus time of validity of each fix [s] (default 0)")
    g.add_argument("--gnss-outage", action="append", default=[], type=time_window, dest="gnss_outage",
                   help="START,END [s]: no fixes inside (repeatable)")
    if gain:
        g.add_argument("--gain", choices=GAINS, default=GAINS[0],
                       help="the filter's gains: each realization's own (default) or those of one filter run along "
                            "the truth, ~10x faster (docs/aided_navigation.md §7.2)")


def gnss_options(args: argparse.Namespace) -> dict[str, Any] | None:
    """The ``gnss=`` dict of the options of :func:`add_gnss_arguments` (:func:`sins.aiding.gnss_settings`),
    or None without --gnss-rate, when any other of them given is an ArgumentError naming it."""
    if args.gnss_rate is None:
        given = [("--gnss-sigma", args.gnss_sigma, GNSS_SIGMA), ("--gnss-latency", args.gnss_latency, 0.0),
                 ("--gnss-outage", args.gnss_outage, [])]
        if hasattr(args, "gain"):
            given.append(("--gain", args.gain, GAINS[0]))
        for name, v, default in given:
            if v != default:
                raise ArgumentError(name, "applies with --gnss-rate only")
        return None
    try:
        sr, sv = (float(x) for x in args.gnss_sigma.split(","))
    except ValueError:
        raise ArgumentError("--gnss-sigma", f"expected POSITION,VELOCITY [m, m/s], got {args.gnss_sigma!r}") from None
    if not (np.isfinite([sr, sv]).all() and sr > 0 and sv > 0):
        raise ArgumentError("--gnss-sigma", f"expected two finite numbers > 0, got {args.gnss_sigma!r}")
    return gnss_settings(args.gnss_rate, sr, sv, args.gnss_latency, args.gnss_outage)


def sensor_set(text: str, option: str) -> dict[str, Any]:
    """A sensor-set argument (``replay --imu-model``, ``calibrate --imu``): a set preset, or a TOML
    sensor set resolved as a study resolves ``[sensors.NAME]`` (a study file with one set, or
    ``FILE.toml:NAME``, or a bare set: ``preset``, ``sample_period``, ``[gyro]``, ``[accel]``).
    Returns {"gyro": fields, "accel": fields} in SI; ArgumentError naming ``option``, StudyError
    naming the key path."""
    if text in SET_PRESETS:
        raw, where = {"preset": text}, f"{option} {text}"
    else:
        name = None
        path = text
        if not Path(text).is_file() and ":" in text:
            path, name = text.rsplit(":", 1)
        if not Path(path).is_file():
            raise ArgumentError(option, f"expected a set preset ({', '.join(SET_PRESETS)}) or a TOML file, "
                                f"got {text!r}")
        doc = load(path)
        if "sensors" in doc:
            sets = table_of(doc["sensors"], "sensors")
            if name is None:
                if len(sets) != 1:
                    raise ArgumentError(option, f"{path} has {len(sets)} sensor sets "
                                        f"({', '.join(sets)}): name one as {path}:NAME")
                name = next(iter(sets))
            if name not in sets:
                raise ArgumentError(option, f"{path} has no [sensors.{name}] (it has {', '.join(sets)})")
            raw, where = table_of(sets[name], f"sensors.{name}"), f"sensors.{name}"
        else:
            raw, where = doc, "set"
        check_keys(raw, where, SET_KEYS)
    preset = raw.get("preset")
    if preset is not None and preset not in SET_PRESETS:
        raise StudyError(f"{where}.preset", f"expected one of {', '.join(SET_PRESETS)}, got {preset!r}")
    period = quantity(raw.get("sample_period", DEFAULT_SAMPLE_PERIOD), "time", f"{where}.sample_period")
    if not period > 0:
        raise StudyError(f"{where}.sample_period", "expected a time > 0")
    return {"gyro": resolve_sensor("gyro", raw.get("gyro"), preset, period, f"{where}.gyro"),
            "accel": resolve_sensor("accel", raw.get("accel"), preset, period, f"{where}.accel")}


# ---- the one error handler ----------------------------------------------------------------------
def handle_errors(command: str, debug: bool, action: Callable[[], int]) -> int:
    """Run ``action``; turn a bad argument or a refused input into one stderr line and exit
    code 2 (``debug``: re-raise, with the traceback). Ctrl-C exits with 130."""
    try:
        return int(action() or 0)
    except (ArgumentError, ValueError, TypeError, OSError) as exc:
        if debug:
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__  # one line, whatever the source
        print(f"sins {command}: error: {msg}" if command else f"sins: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if debug:
            raise
        print(f"sins {command}: interrupted", file=sys.stderr)
        return 130
