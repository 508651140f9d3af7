"""A channel read from a user's file, and what every reader shares: the formats, the
error, the choice of a channel by name, index or pattern, and the memory guard."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import GearSimError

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


def choose(path: Path, names: list[str], channel: str | None, what: str = "channel",
            signals: list[str] | None = None) -> str:
    """The name ``channel`` asks for (a name, a 0-based index or a pattern); with none
    given, the file's one signal: of ``signals`` (those holding more than one value: a
    rate or a speed stored beside the samples, as CWRU's ``X105RPM``, is no channel) if
    given, else of ``names``."""
    if channel is None:
        pool = names if signals is None else signals
        if len(pool) == 1:
            return pool[0]
        raise MeasurementError(f"{path}: {len(pool)} {what}s ({listed(pool)}); choose one "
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
                                   f"{len(found)} ({listed(found)}); make it match one")
    raise MeasurementError(f"{path}: no {what} {channel!r}; there are: {listed(names)}")


def listed(names: list[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:40])
    return shown + (f" and {len(names) - 40} more" if len(names) > 40 else "")
