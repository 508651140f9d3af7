"""Readers of users' measurement files: one channel (and a tachometer) as samples and a rate.

    from gear_sim_ros.io.measurement import read_channel
    ch = read_channel("105.mat", "X105_DE_time", fs="12000")

Formats (by extension, or named): CSV/TSV and whitespace-separated text (a column by name
or 0-based index), WAV and FLAC (soundfile), MATLAB v5 (scipy.io) and v7.3 (HDF5, h5py),
NumPy .npy/.npz, LabVIEW TDMS (npTDMS) and UFF type 58 (pyuff). A channel of a MATLAB
file is a dotted path into its structs (``rec.accel``); the sample rate is a number, a path
to the field holding it, or what the format carries (WAV, FLAC, TDMS, UFF).

A user's file is untrusted input: nothing in it is unpickled (``allow_pickle=False``) or
executed (MATLAB objects and function handles are refused), and a file whose samples would
not fit in memory is refused with its size before it is read. Every failure is a
MeasurementError naming the file and what was wrong.
"""

from __future__ import annotations

import codecs
import csv
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.units import time_per_unit

FORMATS = ("csv", "tsv", "txt", "wav", "flac", "mat", "hdf5", "npy", "npz", "tdms", "uff")
_EXTENSIONS = {"csv": "csv", "tsv": "tsv", "txt": "txt", "dat": "txt", "asc": "txt",
               "wav": "wav", "flac": "flac", "mat": "mat", "npy": "npy", "npz": "npz",
               "tdms": "tdms", "uff": "uff", "unv": "uff", "h5": "hdf5", "hdf5": "hdf5",
               "hdf": "hdf5", "he5": "hdf5"}
MEMORY_SHARE = 0.25   # a file's samples may take at most this share of the available memory


class MeasurementError(GearSimError):
    """A measurement file that cannot be read as asked."""


@dataclass(frozen=True)
class Channel:
    """One channel read from a file."""

    samples: NDArray[np.float64]
    fs_hz: float | None          # the rate the file carries, or None
    name: str                    # the channel as named in the file
    units: str = ""              # the units the file states, if any
    # a column of the same table holding the samples' times (a logger's ``time,accel``
    # export), from which the rate can be read where nothing else gives it
    time_column: str | None = None


def detect_format(path: str | Path, given: str | None = None) -> str:
    """The format named, or the one the extension says; MeasurementError otherwise."""
    if given:
        if given not in FORMATS:
            raise MeasurementError(f"--format {given!r}: expected one of {', '.join(FORMATS)}")
        return given
    ext = Path(path).suffix.lower().lstrip(".")
    if ext in _EXTENSIONS:
        return _EXTENSIONS[ext]
    raise MeasurementError(f"{path}: unknown format (extension {('.' + ext) if ext else 'none'});"
                           f" name it with --format {'|'.join(FORMATS)}")


def check_size(path: Path, values: int | None = None) -> None:
    """Refuse a file (or its ``values`` samples) too large for this machine's memory."""
    size = path.stat().st_size if values is None else 8 * values
    avail = available_memory()
    if avail and size > MEMORY_SHARE * avail:
        raise MeasurementError(
            f"{path}: {size / 2 ** 20:.0f} MiB of samples, more than {MEMORY_SHARE:.0%} of "
            f"the {avail / 2 ** 20:.0f} MiB of memory available; split the file (e.g. by "
            "time) and import the parts")


def available_memory() -> int:
    """This machine's available memory in bytes (0 where it is not known)."""
    try:
        import psutil

        return int(psutil.virtual_memory().available)
    except Exception:  # no psutil: no limit known
        return 0


def read_channel(path: str | Path, channel: str | None, fmt: str | None = None) -> Channel:
    """The channel ``channel`` of ``path`` (the only one when None and there is one)."""
    path = Path(path)
    if path.is_dir():
        raise MeasurementError(f"{path}: a directory, not a file; name the files in it "
                               f"({path}/*.mat, say), or a manifest with --manifest")
    if not path.is_file():
        raise MeasurementError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise MeasurementError(f"{path}: the file is empty")
    check_size(path)
    kind = detect_format(path, fmt)
    reader = _READERS[kind]
    try:
        ch = reader(path, channel)
    except MeasurementError:
        raise
    except (OSError, ValueError, KeyError, IndexError, TypeError, EOFError,
            RuntimeError) as exc:
        raise MeasurementError(f"{path}: cannot be read as {kind}: {exc} (is it truncated, "
                               "or of another format? --format names it)") from None
    x = np.asarray(ch.samples, dtype=np.float64).ravel()
    if x.size == 0:
        raise MeasurementError(f"{path}: channel {ch.name!r} has no samples")
    return Channel(x, ch.fs_hz, ch.name, ch.units, ch.time_column)


def read_rate(path: str | Path, field: str, fmt: str | None = None) -> float:
    """The sample rate a field of the file gives: the number it holds, or, for a column of
    times (a logger's CSV export: ``time_s,accel``), the rate of that uniform grid,
    (n - 1) / (t[-1] - t[0]). A time column is taken only where every time lies within
    half a sample period of that grid (a logger's rounding of the times is well within
    it); one that is not uniform is refused, not averaged."""
    ch = read_channel(path, field, fmt)
    per = time_per_unit(ch.units, ch.samples.size == 1)
    if per is None:
        what = "a rate (Hz, kHz)" if ch.samples.size == 1 else "a time (s, ms, us)"
        raise MeasurementError(f"{path}: {field!r} is in {ch.units!r}, not {what}")
    t = ch.samples * per
    if t.size == 1:
        return float(t[0])
    if t.size < 3 or not np.all(np.isfinite(t)) or not t[-1] > t[0]:
        raise MeasurementError(f"{path}: {field!r} holds {t.size} values, neither one number "
                               "(the rate) nor a column of increasing times")
    fs = (t.size - 1) / float(t[-1] - t[0])
    off = np.max(np.abs(t - (t[0] + np.arange(t.size) / fs))) * fs
    if off > 0.5 or np.any(np.diff(t) <= 0.0):
        raise MeasurementError(f"{path}: {field!r} is not a uniform time grid (a time lies "
                               f"{off:.3g} sample periods from the grid of {fs:.6g} Hz its "
                               "ends give): resample the file, or give --fs N")
    # the ends are good to the grid's largest miss: the rate to 2 off / (n - 1) of itself;
    # a whole number of Hz within that is the logger's own rate, its times rounded
    whole = round(fs)
    if whole > 0 and abs(fs - whole) <= fs * (2.0 * max(off, 1e-9) / (t.size - 1)):
        return float(whole)
    return fs


def _choose(path: Path, names: list[str], channel: str | None, what: str = "channel",
            signals: list[str] | None = None) -> str:
    """The name ``channel`` asks for (a name, a 0-based index or a pattern); with none
    given, the file's one signal: of ``signals`` (those holding more than one value: a
    rate or a speed stored beside the samples, as CWRU's ``X105RPM``, is no channel) if
    given, else of ``names``."""
    if channel is None:
        pool = names if signals is None else signals
        if len(pool) == 1:
            return pool[0]
        raise MeasurementError(f"{path}: {len(pool)} {what}s ({_listing(pool)}); choose one "
                               "with --channel")
    if channel in names:
        return channel
    if channel.isdigit() and int(channel) < len(names):
        return names[int(channel)]
    if any(c in channel for c in "*?["):     # a pattern: the one name it matches
        import fnmatch

        found = fnmatch.filter(names, channel)
        if len(found) == 1:
            return found[0]
        if found:
            raise MeasurementError(f"{path}: {what} pattern {channel!r} matches "
                                   f"{len(found)} ({_listing(found)}); make it match one")
    raise MeasurementError(f"{path}: no {what} {channel!r}; there are: {_listing(names)}")


def _listing(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:40])
    return shown + (f" and {len(names) - 40} more" if len(names) > 40 else "")


# -- text -------------------------------------------------------------------------------

def _text(sep: str | None) -> Callable[[Path, str | None], Channel]:
    def read(path: Path, channel: str | None) -> Channel:
        import pandas as pd

        encoding = _encoding(path)
        delimiter, decimal = _dialect(path, sep, encoding)
        opts: dict[str, Any] = {"sep": r"\s+" if delimiter is None else delimiter,
                                "comment": "#", "encoding": encoding}
        table = _table(path, delimiter, decimal, encoding)
        skip = list(range(table.header if table.header is not None else table.data))
        if table.units is not None:
            skip.append(table.units)
        frame = pd.read_csv(path, header=0 if table.header is not None else None,
                            decimal=decimal, skiprows=skip or None, **opts)
        names = [str(c) for c in frame.columns]
        if channel is not None and channel not in names:
            if channel in table.fields:           # a number of the file's preamble
                value, unit = table.fields[channel]
                return Channel(np.array([value]), None, channel, unit)
            # a column named with its unit (accel [g]) may be named without it
            bare = [n for n in names if _bracketed(n) and n[:n.rindex("[")].strip() == channel]
            channel = bare[0] if len(bare) == 1 else channel
        clocks = [n for n in names if is_time_name(n)]
        # a table of times and one signal: the signal is the channel
        signals = [n for n in names if n not in clocks] if len(clocks) == 1 else None
        try:
            name = _choose(path, names, channel, "column", signals or None)
        except MeasurementError as exc:
            if not table.fields:
                raise
            raise MeasurementError(f"{exc}; and in the preamble: {_listing(list(table.fields))}"
                                   ) from None
        j = names.index(name)
        units = _bracketed(name)
        if table.units is not None and j < len(table.unit_names) and table.unit_names[j]:
            units = table.unit_names[j]
        if not units:
            units = _time_suffix(name)
        col = frame.iloc[:, j]
        values = pd.to_numeric(col, errors="coerce").to_numpy(dtype=np.float64)
        bad = np.flatnonzero(np.isnan(values) & ~col.isna().to_numpy())
        if bad.size and bad.size == int(col.notna().sum()):
            times = _timestamps(col)            # a logger's clock: 2026-12-23T10:00:00.000083
            if times is not None:
                return Channel(times, None, name, "s")
        if bad.size:
            raise MeasurementError(f"{path}: column {name!r} row {int(bad[0]) + 1}: "
                                   f"{col.iloc[int(bad[0])]!r} is not a number")
        clock = clocks[0] if len(clocks) == 1 and clocks[0] != name else None
        return Channel(values, None, name, units, clock)
    return read


_TIME_NAMES = {"time", "t", "timestamp", "times", "zeit", "tiempo", "temps", "tempo",
               "seconds", "sec"}


_TIME_SUFFIX = re.compile(r"(?:_|\s*\()(s|ms|us|sec|seconds)\)?$")


def is_time_name(name: str) -> bool:
    """Whether a column's name says it holds times: time, t, timestamp (and in German,
    Spanish, French, Italian), with or without a unit (``time [ms]``, ``time_s``,
    ``Time (s)``)."""
    base = name[:name.rindex("[")] if _bracketed(name) else name
    base = _TIME_SUFFIX.sub("", base.strip().lower()).strip()
    return base in _TIME_NAMES


def _time_suffix(name: str) -> str:
    """The unit a time column's name ends in without brackets (``t_ms``, ``Time (s)``)."""
    found = _TIME_SUFFIX.search(name.strip().lower())
    return found.group(1) if found and is_time_name(name) else ""


def _timestamps(col: Any) -> NDArray[np.float64] | None:
    """A column of ISO 8601 date-times, or of times of day (10:00:00.000083), as seconds
    from its first; None if it is neither."""
    import pandas as pd

    for parse in (lambda c: pd.to_datetime(c, format="ISO8601", errors="coerce"),
                  lambda c: pd.to_timedelta(c, errors="coerce")):
        try:
            stamps = parse(col)
        except (ValueError, TypeError):
            continue
        if not stamps.isna().any():
            return np.asarray((stamps - stamps.iloc[0]).dt.total_seconds(), dtype=np.float64)
    return None


@dataclass
class _Table:
    """Where a text file's table lies (file line numbers, 0-based): the lines before its
    header are a preamble (a DAQ's export opens with its device, rate and date)."""

    data: int                                   # the first row of numbers
    header: int | None = None                   # the column names' line
    units: int | None = None                    # a units row under the header
    unit_names: list[str] = field(default_factory=list)
    fields: dict[str, tuple[float, str]] = field(default_factory=dict)   # the preamble's


_PREAMBLE_NUMBER = re.compile(r"^\s*([-+]?(?:\d+[.,]?\d*|[.,]\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _table(path: Path, delimiter: str | None, decimal: str, encoding: str) -> _Table:
    """The table of a text file: its first row of numbers, the header over it (a line of
    as many fields that is not numbers), a units row between them (``time,accel`` /
    ``s,g``), and before the header a preamble, whose ``key: number unit`` lines (``Sample
    rate: 12800 Hz``) --fs and --rpm may name."""
    lines: list[tuple[int, list[str]]] = []
    with open(path, encoding=encoding, errors="replace", newline="") as fh:
        for i, ln in enumerate(fh):
            if ln.strip() and not ln.lstrip().startswith("#"):
                lines.append((i, _fields(ln.rstrip("\r\n"), delimiter)))
                if len(lines) > 200 and _numeric(lines[-1][1], decimal):
                    break

    # the table's first row: a row of numbers beginning a run of three of one width (a
    # lone number in the preamble is none)
    data = [_numeric(f, decimal) for _, f in lines]
    first = next((k for k in range(len(lines)) if all(
        data[j] and len(lines[j][1]) == len(lines[k][1])
        for j in range(k, min(k + 3, len(lines))))), None)
    if first is None:
        return _Table(0, 0 if lines else None)
    width = len(lines[first][1])
    above = [k for k in (first - 1, first - 2) if k >= 0 and len(lines[k][1]) == width
             and not _numeric(lines[k][1], decimal)]
    table = _Table(lines[first][0])
    if len(above) == 2 and not any(_is_number(v, decimal) for v in lines[above[0]][1]):
        # a header, and a units row under it: no number in it
        table.header, table.units = lines[above[1]][0], lines[above[0]][0]
        table.unit_names = lines[above[0]][1]
        start = above[1]
    elif above and above[0] == first - 1:
        table.header, start = lines[above[0]][0], above[0]
    else:
        start = first
    for _, f in lines[:start]:
        key, value = _preamble_field(f, delimiter)
        if key:
            table.fields[key] = value
    return table


def _fields(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None:
        return line.split()
    return [f.strip() for f in next(csv.reader([line], delimiter=delimiter))]


_STAMP = re.compile(r"^(\d{4}-\d\d-\d\d[T ])?\d\d?:\d\d:\d\d")


def _numeric(fields: list[str], decimal: str) -> bool:
    """A row of numbers (a missing value left empty; a logger's clock, a date-time, among
    them)."""
    return any(fields) and all(f == "" or _is_number(f, decimal) or bool(_STAMP.match(f))
                               for f in fields)


def _preamble_field(fields: list[str], delimiter: str | None
                    ) -> tuple[str, tuple[float, str]]:
    """(key, (number, unit)) of a preamble line ``Sample rate: 12800 Hz``, ``fs = 12800``
    or ``Sample rate,12800,Hz`` (a decimal comma read as the point); ('', ...) where it
    holds no such pair."""
    text = " ".join(fields) if delimiter is None else (delimiter + " ").join(fields)
    for mark in (":", "=", *([delimiter] if delimiter else [])):
        if mark in text:
            key, _, rest = text.partition(mark)
            rest = rest.replace(delimiter, " ") if delimiter else rest
            m = _PREAMBLE_NUMBER.match(rest)
            if key.strip() and m:
                return key.strip(), (float(m.group(1).replace(",", ".")), m.group(2))
    return "", (0.0, "")


def _dialect(path: Path, sep: str | None, encoding: str) -> tuple[str | None, str]:
    """(delimiter, decimal mark) of a text file of format separator ``sep`` (None:
    whitespace): ``sep`` and '.', or, as spreadsheets and loggers export where the decimal
    mark is a comma, ',' for the mark (and ';' for a CSV's delimiter). Read on the file's
    rows from its 20th on where it has them, past a DAQ's preamble."""
    with open(path, encoding=encoding, errors="replace") as fh:
        lines = [ln for ln in (fh.readline() for _ in range(60)) if ln.strip()
                 and not ln.lstrip().startswith("#")]
    lines = lines[20:] or lines
    if sep == ",":
        semi = [ln.count(";") for ln in lines]
        if not semi or min(semi) == 0 or len(set(semi)) > 1:
            return ",", "."
        sep = ";"
    fields = [f.strip() for ln in lines for f in (ln.split(sep) if sep else ln.split())]
    comma = any("," in f and _is_number(f, ",") for f in fields)
    point = any("." in f and _is_number(f) for f in fields)
    return sep, "," if comma and not point else "."


def _encoding(path: Path) -> str:
    """UTF-8; UTF-16 where the file opens with its byte-order mark (Windows programs
    export "Unicode text" so); or, for a file that is neither (a Windows program's export
    with a column named 'Beschleunigung_ä' in its code page), Latin-1, which decodes any
    byte."""
    with open(path, "rb") as fh:
        head = fh.read(1 << 16)
    if head.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        return "utf-16"
    if head.startswith(codecs.BOM_UTF8):
        return "utf-8-sig"
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as exc:
        if exc.start < len(head) - 3:       # not merely a character cut by the read
            return "latin-1"
    return "utf-8"


def _bracketed(name: str) -> str:
    """The unit a column name carries in square brackets (``accel [g]``), or ''."""
    name = name.strip()
    if name.endswith("]") and "[" in name:
        return name[name.rindex("[") + 1:-1].strip()
    return ""


def _is_number(v: Any, decimal: str = ".") -> bool:
    try:
        float(v.replace(decimal, ".") if isinstance(v, str) and decimal != "." else v)
        return True
    except (TypeError, ValueError):
        return False


# -- audio ------------------------------------------------------------------------------

def _audio(path: Path, channel: str | None) -> Channel:
    import soundfile as sf

    try:
        info = sf.info(str(path))
    except RuntimeError as exc:
        raise MeasurementError(f"{path}: not a readable sound file: {exc}") from None
    names = [str(i) for i in range(info.channels)]
    name = _choose(path, names, channel)
    check_size(path, info.frames * info.channels)
    data, rate = sf.read(str(path), dtype="float64", always_2d=True)
    if data.shape[0] < info.frames:
        raise MeasurementError(f"{path}: truncated: {data.shape[0]} of the {info.frames} "
                               "frames its header announces")
    declared = _wav_declared_frames(path, info.channels, info.subtype)
    if declared is not None and data.shape[0] < declared:
        raise MeasurementError(f"{path}: truncated: {data.shape[0]} of the {declared} "
                               "frames its header announces (the file ends early)")
    x = data[:, int(name)]
    # a float WAV may hold its samples in physical units (a collector's calibrated export),
    # not a fraction of full scale: beyond +-1 it says so itself
    beyond = info.subtype in ("FLOAT", "DOUBLE") and float(np.max(np.abs(x))) > 1.0
    return Channel(x, float(rate), name, "" if beyond else "full scale")


_WAV_BYTES = {"PCM_U8": 1, "PCM_S8": 1, "PCM_16": 2, "PCM_24": 3, "PCM_32": 4,
              "FLOAT": 4, "DOUBLE": 8, "ULAW": 1, "ALAW": 1}


def _wav_declared_frames(path: Path, channels: int, subtype: str) -> int | None:
    """The frames a RIFF WAVE file's data chunk declares, or None where it is no plain
    RIFF/PCM file or declares no size (0 or 0xFFFFFFFF: a stream never finalized).
    libsndfile reads what is there and reports that as the file's length, so a file cut
    short (a copy interrupted, a logger losing power) would pass as a shorter record."""
    width = _WAV_BYTES.get(subtype)
    if width is None:
        return None
    size = path.stat().st_size
    with path.open("rb") as f:
        head = f.read(12)
        if len(head) < 12 or head[:4] != b"RIFF" or head[8:12] != b"WAVE":
            return None
        pos = 12
        while pos + 8 <= size:
            f.seek(pos)
            chunk = f.read(8)
            length = int.from_bytes(chunk[4:8], "little")
            if chunk[:4] == b"data":
                if length in (0, 0xFFFFFFFF):
                    return None
                return length // (width * channels)
            pos += 8 + length + (length & 1)
    return None


# -- arrays of several channels --------------------------------------------------------

def _split_column(channel: str | None, names: list[str]) -> tuple[str | None, str | None]:
    """``NAME:K`` (column K of the matrix NAME, 0-based) as (NAME, K); a name the file has
    as it is."""
    if channel is None or channel in names or ":" not in channel:
        return channel, None
    base, _, k = channel.rpartition(":")
    return (base, k) if k.isdigit() else (channel, None)


def _column(path: Path, name: str, arr: Any, column: str | None) -> NDArray[np.float64]:
    """A vector as it is; of a matrix, the channel ``column`` names, along its shorter
    axis (channels side by side, whichever way round the file stores them: MATLAB's N x k
    is k x N in HDF5). A matrix read whole would interleave its channels."""
    arr = np.asarray(arr)
    if arr.ndim > 2:
        raise MeasurementError(f"{path}: {name!r} is an array of shape {arr.shape}: a vector "
                               "or a matrix of channels is read")
    if arr.ndim < 2 or min(arr.shape) == 1:
        if column is not None and column != "0":
            what = f"{name!r}" if name else "the array"
            raise MeasurementError(f"{path}: {what} is one channel; it has no column {column}")
        return np.asarray(arr, dtype=np.float64).ravel()
    axis = int(np.argmin(arr.shape))
    count = int(arr.shape[axis])
    shape = " x ".join(str(n) for n in arr.shape)
    if column is None or int(column) >= count:
        given = "" if column is None else f"no column {column}: "
        what, first, last = ((f"{name!r}", f"{name}:0", f"{name}:{count - 1}") if name
                             else ("the array", "0", str(count - 1)))
        raise MeasurementError(f"{path}: {given}{what} is a {shape} matrix, {count} "
                               f"channels side by side; name one with --channel, {first} .. "
                               f"{last} (0-based)")
    return np.asarray(np.take(arr, int(column), axis=axis), dtype=np.float64)


def _named(name: str, column: str | None) -> str:
    return name if column is None else f"{name}:{column}"


# -- MATLAB -----------------------------------------------------------------------------

def _is_hdf5(path: Path) -> bool:
    with open(path, "rb") as fh:
        head = fh.read(1024)
    return b"\x89HDF\r\n\x1a\n" in head[:8] or head[512:520] == b"\x89HDF\r\n\x1a\n"


def _mat(path: Path, channel: str | None) -> Channel:
    if _is_hdf5(path):
        return _h5(path, channel, matlab=True)
    import scipy.io as sio

    try:
        listing = sio.whosmat(str(path))
    except Exception as exc:
        raise MeasurementError(f"{path}: not a MATLAB file scipy can read: {exc}") from None
    for name, _, cls in listing:
        if cls in ("object", "function_handle", "opaque"):
            raise MeasurementError(f"{path}: variable {name!r} is a MATLAB {cls}; objects are "
                                   "not read from untrusted files: save plain arrays")
    total = sum(math.prod(shape) for _, shape, _ in listing)
    check_size(path, int(total))
    data = sio.loadmat(str(path), squeeze_me=True, struct_as_record=False,
                       mat_dtype=False, verify_compressed_data_integrity=True)
    top = {k: v for k, v in data.items() if not k.startswith("__")}
    sizes = _mat_leaves(top)
    leaves = list(sizes)
    signals = [k for k, n in sizes.items() if n > 1]
    channel, column = _split_column(channel, leaves)
    target = _choose(path, leaves, channel, signals=signals) if (
        channel is None or channel in leaves or any(c in channel for c in "*?[")) else channel
    value: Any = top
    steps = _mat_steps(target)
    for i, (kind, key) in enumerate(steps):
        if kind == "." and isinstance(value, dict) and key in value:
            value = value[key]
        elif kind == "." and hasattr(value, "_fieldnames") and key in value._fieldnames:
            value = getattr(value, key)
        elif kind in "({" and isinstance(value, np.ndarray) and value.dtype == object and (
                1 <= int(key) <= value.size):
            value = value.flat[int(key) - 1]
        else:
            so_far = "".join(f"{k}{v}" + {"(": ")", "{": "}"}.get(k, "")
                             for k, v in steps[:i + 1]).lstrip(".")
            raise MeasurementError(f"{path}: no variable or field {so_far!r}; "
                                   f"there are: {_listing(leaves)}")
    if hasattr(value, "_fieldnames"):
        raise MeasurementError(f"{path}: {target!r} is a struct; name one of its fields: "
                               + _listing([f"{target}.{f}" for f in value._fieldnames]))
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise MeasurementError(f"{path}: {target!r} holds {arr.dtype} values, not numbers")
    return Channel(_column(path, target, arr, column), None, _named(target, column))


def _mat_leaves(node: Any, prefix: str = "") -> dict[str, int]:
    """Every variable and struct field of a loaded MATLAB file, by its MATLAB path
    (``rec.accel``; an element of a struct array ``rec(2).accel`` and of a cell array
    ``data{2}``, 1-based as MATLAB writes them), with the number of values it holds."""
    out: dict[str, int] = {}
    items = node.items() if isinstance(node, dict) else (
        (f, getattr(node, f)) for f in node._fieldnames)
    for key, value in items:
        out.update(_mat_leaf(f"{prefix}{key}", value))
    return out


def _mat_leaf(name: str, value: Any) -> dict[str, int]:
    if hasattr(value, "_fieldnames"):
        return _mat_leaves(value, name + ".")
    if isinstance(value, np.ndarray) and value.dtype == object and value.size:
        if all(hasattr(v, "_fieldnames") for v in value.flat):      # a struct array
            return {k: n for i, v in enumerate(value.flat)
                    for k, n in _mat_leaves(v, f"{name}({i + 1}).").items()}
        if all(isinstance(v, np.ndarray) or hasattr(v, "_fieldnames")
               for v in value.flat):                                 # a cell array
            out: dict[str, int] = {}
            for i, v in enumerate(value.flat):
                out.update(_mat_leaf(f"{name}{{{i + 1}}}", v))
            return out
    return {name: int(np.size(value))}


def _mat_steps(target: str) -> list[tuple[str, str]]:
    """A MATLAB path as steps: ('.', field), ('(', struct array index), ('{', cell index)."""
    import re

    steps = []
    for m in re.finditer(r"([^.(){}]+)|\((\d+)\)|\{(\d+)\}", target):
        field_, paren, brace = m.groups()
        steps.append((".", field_) if field_ else ("(", paren) if paren else ("{", brace))
    return steps


# the attributes an HDF5 logger keeps a dataset's rate, its sample interval and its unit in
# (its own, or its group's): a rate in Hz, an interval in s
_H5_RATE = ("sample_rate", "sampling_rate", "samplerate", "sample_rate_hz", "fs", "rate")
_H5_INTERVAL = ("dt", "wf_increment", "sample_interval", "increment", "time_increment")
_H5_UNITS = ("units", "unit", "unit_string", "si_unit")


def _hdf5(path: Path, channel: str | None) -> Channel:
    if not _is_hdf5(path):
        raise MeasurementError(f"{path}: not an HDF5 file (no HDF5 signature)")
    return _h5(path, channel, matlab=False)


def _h5(path: Path, channel: str | None, matlab: bool) -> Channel:
    """A dataset of an HDF5 file: MATLAB v7.3's variables and fields as ``rec.accel``, any
    other HDF5 file's datasets by their path, ``group/accel``; of the latter its rate and
    unit where an attribute of the dataset or its group holds them."""
    import h5py

    sep = "." if matlab else "/"
    with h5py.File(path, "r") as f:
        sizes: dict[str, int] = {}

        def visit(name: str, obj: Any) -> None:
            if isinstance(obj, h5py.Dataset) and not name.startswith("#"):
                sizes[name.replace("/", sep)] = int(obj.size)
        f.visititems(visit)
        leaves = list(sizes)
        signals = [k for k, n in sizes.items() if n > 1]
        if channel is not None and not matlab:
            channel = channel.lstrip("/")
        channel, column = _split_column(channel, leaves)
        name = _choose(path, leaves, channel, signals=signals) if (
            channel is None or channel in leaves or any(c in channel for c in "*?[")
        ) else channel
        key = name.replace(sep, "/")
        if key not in f or not isinstance(f[key], h5py.Dataset):
            what = "variable or field" if matlab else "dataset"
            raise MeasurementError(f"{path}: no {what} {name!r}; there are: "
                                   f"{_listing(leaves)}")
        ds = f[key]
        cls = ds.attrs.get("MATLAB_class", b"")
        cls = cls.decode() if isinstance(cls, bytes) else str(cls)
        if cls in ("function_handle", "object") or ds.dtype.kind not in "biuf":
            kind = f"a MATLAB {cls or ds.dtype}" if matlab else f"of {ds.dtype} values"
            raise MeasurementError(f"{path}: {name!r} is {kind}; only numeric arrays are read")
        check_size(path, int(ds.size))
        samples = _column(path, name, ds[()], column)
        fs, units = (None, "") if matlab else _h5_rate_units(path, name, ds)
    return Channel(samples, fs, _named(name, column), units)


def _h5_rate_units(path: Path, name: str, ds: Any) -> tuple[float | None, str]:
    def attr(keys: tuple[str, ...]) -> Any:
        for node in (ds, ds.parent):
            found = {k.lower(): v for k, v in node.attrs.items()}
            for k in keys:
                if k in found:
                    v = found[k]
                    return v.decode() if isinstance(v, bytes) else v
        return None

    def number(v: Any, what: str) -> float:
        try:
            x = float(np.asarray(v, dtype=np.float64).ravel()[0])
        except (TypeError, ValueError, IndexError):
            raise MeasurementError(f"{path}: {name!r}'s {what} attribute {v!r} is no "
                                   "number") from None
        if not (math.isfinite(x) and x > 0.0):
            raise MeasurementError(f"{path}: {name!r}'s {what} attribute is {x:g}")
        return x

    rate, interval, units = attr(_H5_RATE), attr(_H5_INTERVAL), attr(_H5_UNITS)
    fs = (number(rate, "rate") if rate is not None
          else 1.0 / number(interval, "sample interval") if interval is not None else None)
    return fs, "" if units is None else str(units)


# -- NumPy ------------------------------------------------------------------------------

def _npy(path: Path, channel: str | None) -> Channel:
    try:
        arr = np.load(path, allow_pickle=False, mmap_mode="r")
    except ValueError as exc:
        raise MeasurementError(f"{path}: {exc} (object arrays are not read: they would be "
                               "unpickled)") from None
    if arr.dtype.kind not in "biuf":
        raise MeasurementError(f"{path}: holds {arr.dtype} values, not numbers")
    column = channel[1:] if channel is not None and channel.startswith(":") else channel
    if column is not None and not column.isdigit():
        raise MeasurementError(f"{path}: --channel {channel!r}: a .npy holds one array; "
                               "name its column by a 0-based index")
    return Channel(_column(path, "", arr, column), None, column or "0")


def _npz(path: Path, channel: str | None) -> Channel:
    try:
        with np.load(path, allow_pickle=False) as z:
            names = list(z.files)
            channel, column = _split_column(channel, names)
            signals = None if channel is not None else [n for n in names if z[n].size > 1]
            name = _choose(path, names, channel, "array", signals)
            arr = z[name]
    except ValueError as exc:
        raise MeasurementError(f"{path}: {exc} (object arrays are not read: they would be "
                               "unpickled)") from None
    if arr.dtype.kind not in "biuf":
        raise MeasurementError(f"{path}: array {name!r} holds {arr.dtype} values, not numbers")
    return Channel(_column(path, name, arr, column), None, _named(name, column))


# -- LabVIEW TDMS -----------------------------------------------------------------------

def _tdms(path: Path, channel: str | None) -> Channel:
    from nptdms import TdmsFile

    with TdmsFile.open(str(path)) as f:
        chans = {f"{g.name}/{c.name}": c for g in f.groups() for c in g.channels()}
        name = _choose(path, list(chans), channel)
        c = chans[name]
        check_size(path, len(c))
        raw = np.asarray(c[:])
        units = str(c.properties.get("unit_string", ""))
        if np.issubdtype(raw.dtype, np.datetime64):      # a time channel of timestamps
            data = np.asarray((raw - raw[0]) / np.timedelta64(1, "s"), dtype=np.float64)
            units = "s"
        else:
            data = np.asarray(raw, dtype=np.float64)
        inc = c.properties.get("wf_increment")
    fs = 1.0 / float(inc) if inc else None
    return Channel(data, fs, name, units)


# -- UFF type 58 ------------------------------------------------------------------------

# UFF 58's function types that are not a time record (its field 'func_type')
_UFF_FUNCTIONS = {2: "an auto spectrum", 3: "a cross spectrum", 4: "a frequency response "
                  "function", 5: "a transmissibility", 6: "a coherence", 7: "an auto "
                  "correlation", 8: "a cross correlation", 9: "a power spectral density",
                  12: "a spectrum", 24: "a shock response spectrum", 27: "an order function"}


def _uff(path: Path, channel: str | None) -> Channel:
    import pyuff

    u = pyuff.UFF(str(path))
    types = list(u.get_set_types())
    idx = [i for i, t in enumerate(types) if int(t) == 58]
    if not idx:
        raise MeasurementError(f"{path}: no UFF type 58 (function at nodal DOF) data set; "
                               f"the file has types {sorted({int(t) for t in types})}")
    sets = u.read_sets(idx)
    sets = sets if isinstance(sets, list) else [sets]
    names = [str(s.get("id1", "")).strip() or str(i) for i, s in enumerate(sets)]
    if len(set(names)) < len(names):
        names = [f"{i}:{n}" for i, n in enumerate(names)]
    name = _choose(path, names, channel)
    s = sets[names.index(name)]
    function = int(s.get("func_type", 0))
    if function not in (0, 1):
        what = _UFF_FUNCTIONS.get(function, f"function of type {function}")
        raise MeasurementError(f"{path}: UFF set {name!r} is {what} (function type "
                               f"{function}), not a time response (type 1): import the "
                               "time record it was computed from")
    inc = float(s.get("abscissa_inc", 0.0))
    values = np.asarray(s["data"])
    if np.iscomplexobj(values) and np.any(values.imag != 0.0):
        raise MeasurementError(f"{path}: UFF set {name!r} holds complex values: not a "
                               "time record")
    data = np.real(values)
    return Channel(data.astype(np.float64), 1.0 / inc if inc > 0 else None, name,
                   str(s.get("ordinate_axis_units_lab", "")).strip())


_READERS: dict[str, Callable[[Path, str | None], Channel]] = {
    "csv": _text(","), "tsv": _text("\t"), "txt": _text(None), "wav": _audio, "flac": _audio,
    "mat": _mat, "hdf5": _hdf5, "npy": _npy, "npz": _npz, "tdms": _tdms, "uff": _uff}


def sha256(path: str | Path) -> str:
    """The file's SHA-256, read in chunks."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def clipped_runs(x: NDArray[np.float64], min_samples: int = 2) -> list[tuple[int, int]]:
    """The samples at a rail, as sections: (first, last + 1) sample indices. A level is a
    rail when the record's maximum (or minimum) is reached by ``min_samples`` samples or
    more, and by more samples than the three levels of the record's resolution inside it
    together: a saturated amplifier or ADC piles up at its rail every sample that would
    have passed it, while a signal's own extreme thins out toward it, and repeats only
    where the samples are coarse (a quiet signal's few ADC counts, a sine written with six
    decimals: hundreds of samples on the levels next to it). (CWRU 236 and 237 stop at
    +-6.653 g, record 200 at +-0.665 g, the same rail at a tenth of the range, with no
    sample on the three levels inside; no other of the 61 records repeats its extremes.)
    Consecutive samples at a rail are one section."""
    out: list[tuple[int, int]] = []
    step: float | None = None            # sorted for only where an extreme repeats
    for level in (float(np.max(x)), float(np.min(x))):
        gap = np.abs(x - level)
        at = gap <= 1e-12 * max(abs(level), 1e-300)
        count = int(at.sum())
        if count < min_samples:
            continue
        step = resolution(x) if step is None else step
        if count <= int(np.count_nonzero(~at & (gap <= 3.5 * step))):
            continue
        d = np.diff(np.concatenate(([0], at.astype(np.int8), [0])))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        out += [(int(s), int(e)) for s, e in zip(starts, ends, strict=True)]
    return sorted(out)


def resolution(x: NDArray[np.float64]) -> float:
    """The record's resolution: the smallest step between two of its distinct values (an
    ADC's count, a text file's last decimal; for samples that are not quantized, a step
    far below anything a level is compared with). Steps under 1e-9 of the range are the
    rounding of a scale factor, not levels."""
    values = np.unique(x)
    if values.size < 2:
        return 0.0
    steps = np.diff(values)
    steps = steps[steps > 1e-9 * float(values[-1] - values[0])]
    return float(steps.min()) if steps.size else 0.0


FLAT_SAMPLES = 64   # a run this long of one value, not at a rail, is a stuck signal


def flat_runs(x: NDArray[np.float64], min_samples: int = FLAT_SAMPLES) -> list[tuple[int, int]]:
    """Where the signal stands still, as sections (first, last + 1): ``min_samples`` or more
    consecutive samples of one value that is not a rail (those are clipped_runs). A live
    accelerometer never repeats a sample for long: the longest run in the 119 CWRU records
    is 4 samples; a dropout, a stuck converter or a cable pulled during the record holds
    one value for hundreds."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < min_samples:
        return []
    change = np.flatnonzero(np.diff(x) != 0.0) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [x.size]))
    long = (ends - starts) >= min_samples
    rails = (float(np.max(x)), float(np.min(x)))
    return [(int(s), int(e)) for s, e in zip(starts[long], ends[long], strict=True)
            if float(x[s]) not in rails]

