"""The text reader: CSV, TSV and whitespace-separated tables as loggers, DAQs and
spreadsheets export them (a preamble, a header, a units row, a decimal comma, a byte-order
mark, a column of times)."""

from __future__ import annotations

import codecs
import csv
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.io.channel import Channel, MeasurementError, choose, listed


def text_reader(sep: str | None) -> Callable[[Path, str | None], Channel]:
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
            name = choose(path, names, channel, "column", signals or None)
        except MeasurementError as exc:
            if not table.fields:
                raise
            raise MeasurementError(f"{exc}; and in the preamble: {listed(list(table.fields))}"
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
