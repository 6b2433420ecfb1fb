"""The shared machinery of the command line ``python -m sins <command>``: one error handler, one
output-path check, one atomic writer — used by every subcommand.

Rules every subcommand gets from here (and must not re-implement):

- **Errors**: a bad argument ends the command with *one line* on stderr,
  ``sins <command>: error: <argument>: <what is wrong>``, exit code 2, no traceback
  (``--debug`` shows it), and nothing written. Arguments are checked while parsing, by the
  ``type=`` checkers below, so no work starts before every argument is known good.
- **Output paths** are checked before any work: a file's parent folder must exist and accept a
  new file (probed, not guessed from permission bits); an output *folder* may be created, with
  its parents, because the user asked for one — but only at write time, and only under an
  existing writable ancestor. A missing suffix is added (``--out /tmp/mc`` writes
  ``/tmp/mc.npz``) and the command prints the path actually written.
- **Writes are atomic**: :func:`atomic_write` writes a temporary file beside the target and
  renames it over the target only when complete, so an interrupted run never leaves a truncated
  file and an earlier result is never half-overwritten.

Adding a subcommand (e.g. ``replay``) takes three steps:

1. a module ``sins/replay.py`` with ``add_arguments(parser)`` and ``run(args) -> int``;
2. in ``add_arguments``, give every argument a checking ``type=`` from this module
   (``int_at_least(2)``, ``nonneg_int``, ``positive_float``, ``output_file(".npz")``,
   ``output_dir``, ``input_file``, ``terms_list(...)``); a check that needs several arguments
   goes in an optional ``validate(args)`` in the same module, raising
   ``ArgumentError("--name", "what is wrong")``; both run before ``run``;
3. one line in :data:`sins.__main__.COMMANDS`: ``"replay": ("sins.replay", "one-line help")``.

In ``run``, write through ``with atomic_write(path) as fh: ...`` (or :func:`save_npz`), create an
output folder with :func:`make_output_dir`, and print the returned paths. Computation errors
(``ValueError``/``TypeError`` naming an argument, ``OSError``) raised from ``run`` reach the
same one-line handler.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import IO, Any, Callable, Iterator

__all__ = [
    "ArgumentError", "Parser", "int_at_least", "nonneg_int", "positive_float", "output_file",
    "output_dir", "input_file", "terms_list", "check_output_file", "check_output_dir",
    "make_output_dir", "atomic_write", "save_npz", "save_figure", "png_kwargs", "PNG_COMPRESS_LEVEL",
    "write_csv", "handle_errors", "add_truth_argument", "load_truth_argument",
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


def positive_float(text: str) -> float:
    """``type=`` for a finite number > 0 (steps, periods [s])."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return v


def _probe_writable(folder: Path) -> str | None:
    """None if a new file can be created in ``folder`` (tried for real: permission bits lie for
    root and for read-only file systems), else the reason."""
    try:
        fd, name = tempfile.mkstemp(prefix=".sins-probe-", dir=folder)
    except OSError as exc:
        return exc.strerror or str(exc)
    os.close(fd)
    os.unlink(name)
    return None


def check_output_file(path: str | os.PathLike, name: str = "out", suffix: str | None = None,
                      suffixes: tuple[str, ...] = ()) -> Path:
    """The output file ``path`` checked before any work (ValueError naming ``name`` if not
    writable); ``suffix`` is appended when the name lacks it (as numpy does for ``.npz``), and a
    name ending in none of ``suffixes`` (when given) is refused. Returns the path to write."""
    p = Path(os.fspath(path)).expanduser()
    if not p.name or os.fspath(path).endswith(os.sep):
        raise ValueError(f"{name}: expected a file name, got the folder {os.fspath(path)!r}")
    if p.is_dir():
        raise ValueError(f"{name}: {os.fspath(p)!r} is a folder, expected a file")
    ext = p.suffix.lower()
    if suffixes and ext not in suffixes:
        if ext or suffix is None:  # a closed set of formats: refuse another one
            raise ValueError(f"{name}: must end in {', '.join(suffixes)}, got {os.fspath(path)!r}")
        p = p.with_name(p.name + suffix)
    elif not suffixes and suffix is not None and ext != suffix:
        p = p.with_name(p.name + suffix)  # as numpy.savez does: mc -> mc.npz, mc.v2 -> mc.v2.npz
    parent = p.parent
    if not parent.is_dir():
        raise ValueError(f"{name}: the folder {os.fspath(parent)!r} does not exist (create it first)")
    if p.is_dir():
        raise ValueError(f"{name}: {os.fspath(p)!r} is a folder, expected a file")
    why = _probe_writable(parent)
    if why is not None:
        raise ValueError(f"{name}: cannot write into {os.fspath(parent)!r}: {why}")
    return p


def check_output_dir(path: str | os.PathLike, name: str = "out") -> Path:
    """The output folder ``path`` checked before any work, without creating anything: it is an
    existing writable folder, or its nearest existing ancestor is one (then
    :func:`make_output_dir` creates it at write time). ValueError naming ``name`` otherwise."""
    p = Path(os.fspath(path)).expanduser()
    ancestor = p
    while not ancestor.exists():
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ValueError(f"{name}: {os.fspath(ancestor)!r} exists and is not a folder")
    why = _probe_writable(ancestor)
    if why is not None:
        raise ValueError(f"{name}: cannot create or write {os.fspath(p)!r}: {why} in {os.fspath(ancestor)!r}")
    return p


def make_output_dir(path: str | os.PathLike, name: str = "out") -> Path:
    """Create the (checked) output folder ``path`` with its parents, at write time."""
    p = check_output_dir(path, name)
    p.mkdir(parents=True, exist_ok=True)
    return p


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
    import numpy as np

    from .montecarlo import output_stride
    from .trajectory import load_npz, truth_gravity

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


# ---- writing ------------------------------------------------------------------------------------
@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb", encoding: str | None = None) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on a clean exit rename it over ``path`` (atomic on
    POSIX), on an exception delete it. ``mode`` is "wb" or "w" (text, UTF-8 by default)."""
    if mode not in ("wb", "w"):
        raise ValueError(f"mode: must be 'wb' or 'w', got {mode!r}")
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent)
    try:
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": encoding or "utf-8", "newline": ""})) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def save_npz(path: str | os.PathLike, **arrays: Any) -> Path:
    """``numpy.savez_compressed``'s format (a ZIP of ``.npy`` members, deflated; ``numpy.load`` reads
    it) through :func:`atomic_write`, at zlib level 1: half the time of numpy's level 6 for a file
    within 1 % of its size (the arrays are floating-point: little to gain from a harder level).
    Returns the path written."""
    import zipfile

    import numpy as np

    with atomic_write(path) as fh, zipfile.ZipFile(fh, mode="w", compression=zipfile.ZIP_DEFLATED,
                                                   compresslevel=1, allowZip64=True) as zf:
        for name, value in arrays.items():
            with zf.open(name + ".npy", mode="w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)
    return Path(path)


def write_csv(path: str | os.PathLike, rows: list[dict[str, Any]]) -> Path:
    """Rows (dicts) as a CSV table through :func:`atomic_write`: the columns are the union of the
    rows' keys in first-seen order; floats with 10 significant digits."""
    import csv

    keys = list(dict.fromkeys(k for r in rows for k in r))
    p = Path(path)
    with atomic_write(p, "w") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})
    return p


#: PNGs are deflated at zlib level 1 (Pillow's default: 6): the same pixels (PNG is lossless;
#: tests/python/test_plots.py), files ~8 % larger. Measured on the paper job's seven figures (best
#: of 5 re-encodings each): 0.43 s of encoding instead of 0.68 s, 1.58 MB instead of 1.47 MB.
PNG_COMPRESS_LEVEL = 1


def png_kwargs(kw: dict[str, Any]) -> dict[str, Any]:
    """``savefig`` keywords for a PNG: ``kw`` with Pillow's ``compress_level`` set to
    :data:`PNG_COMPRESS_LEVEL` unless the caller gave one."""
    pil = dict(kw.get("pil_kwargs") or {})
    pil.setdefault("compress_level", PNG_COMPRESS_LEVEL)
    return {**kw, "pil_kwargs": pil}


def save_figure(fig: Any, path: str | os.PathLike | IO[bytes], **kw: Any) -> Path | IO[bytes]:
    """``fig.savefig`` through :func:`atomic_write` (format from the suffix); ``path`` may also be a
    binary file object (PNG written into it, e.g. a figure worker's ``io.BytesIO``). PNGs are
    deflated at :data:`PNG_COMPRESS_LEVEL`."""
    if hasattr(path, "write"):
        fig.savefig(path, format="png", **png_kwargs(kw))
        return path  # type: ignore[return-value]
    p = Path(path)  # type: ignore[arg-type]
    fmt = p.suffix.lstrip(".") or "png"
    with atomic_write(p) as fh:
        fig.savefig(fh, format=fmt, **(png_kwargs(kw) if fmt == "png" else kw))
    return p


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
