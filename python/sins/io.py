"""Files: the package's one way to write (atomically) and to read its tabular inputs.

Foundation layer (docs/architecture.md): imports nothing of the package. Every file the package
writes goes through :func:`atomic_write` — a temporary file beside the target, renamed over it only
when complete, so an interrupted run never leaves a truncated file and an earlier result is never
half-overwritten — and every output path is checked before any work (:func:`check_output_file`,
:func:`check_output_dir`; an output folder is created at write time, :func:`make_output_dir`).

- writing: :func:`atomic_write`, :func:`write_text`, :func:`save_npz`, :func:`write_csv`,
  :func:`save_figure` (and :func:`png_kwargs`, :data:`PNG_COMPRESS_LEVEL`), :func:`dumps_json`;
- reading: :func:`read_table`, the one reader of the comma- (or whitespace-) separated tables
  with a header row that ``sins.read_poses`` and ``sins.read_imu_log`` take.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import IO, Any, Callable, Iterator, Sequence

import numpy as np

__all__ = [
    "check_output_file", "check_output_dir", "make_output_dir", "atomic_write", "write_text", "save_npz",
    "write_csv", "save_figure", "png_kwargs", "PNG_COMPRESS_LEVEL", "dumps_json", "json_default", "read_table",
]


# ---- output paths, checked before any work -----------------------------------------------------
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


def write_text(path: str | os.PathLike, text: str) -> Path:
    """``text`` (UTF-8) into ``path`` through :func:`atomic_write`; returns the path."""
    with atomic_write(path, "w") as fh:
        fh.write(text)
    return Path(path)


def save_npz(path: str | os.PathLike, **arrays: Any) -> Path:
    """``numpy.savez_compressed``'s format (a ZIP of ``.npy`` members, deflated; ``numpy.load`` reads
    it) through :func:`atomic_write`, at zlib level 1: half the time of numpy's level 6 for a file
    within 1 % of its size (the arrays are floating-point: little to gain from a harder level).
    Returns the path written."""
    import zipfile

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


def json_default(o: Any) -> Any:
    """``json.dumps``'s ``default=`` for numpy arrays and scalars (anything else: its str)."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


def dumps_json(obj: Any) -> str:
    """``obj`` as indented JSON, numpy values as lists/numbers, non-ASCII text kept."""
    return json.dumps(obj, indent=2, default=json_default, ensure_ascii=False)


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


# ---- reading ------------------------------------------------------------------------------------
def read_table(path: str | os.PathLike, columns: Callable[[list[str], int], Sequence[tuple[str, int]]],
               whitespace: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """A numeric table with one header row: blank lines and ``#`` comments skipped, fields
    separated by commas (``whitespace``: by whitespace when the header has no comma).

    ``columns(header, line)`` is called once with the header's names and its line number; it
    returns the (label, index in the row) of the columns to read, in order, or raises ValueError
    (its message should name ``FILE:LINE``). Returns (data (n, len(columns)) float64, the file
    line of each row). ValueError ``FILE:LINE: ...`` for a row with another number of fields or a
    field that is not a number (naming the column's label), and ``FILE: no samples`` for a file
    without rows."""
    path = Path(path)
    with open(path, encoding="utf-8", errors="replace") as fh:
        lines = fh.read().splitlines()
    header: list[str] | None = None
    sep: str | None = ","
    picked: Sequence[tuple[str, int]] = ()
    rows: list[list[float]] = []
    line_no: list[int] = []
    for i, raw in enumerate(lines, start=1):
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        if header is None:
            sep = None if whitespace and "," not in s else ","
            header = [h.strip() for h in s.split(sep)]
            picked = columns(header, i)
            continue
        fields = [f.strip() for f in s.split(sep)]
        if len(fields) != len(header):
            raise ValueError(f"{path}:{i}: expected {len(header)} fields, got {len(fields)}")
        vals = []
        for label, j in picked:
            try:
                vals.append(float(fields[j]))
            except ValueError:
                raise ValueError(f"{path}:{i}: field {label}: {fields[j]!r} is not a number") from None
        rows.append(vals)
        line_no.append(i)
    if header is None or not rows:
        raise ValueError(f"{path}: no samples (empty file{' after the header' if header else ''})")
    return np.asarray(rows, dtype=np.float64), np.asarray(line_no)
