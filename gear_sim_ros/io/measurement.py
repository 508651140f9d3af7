"""Readers of users' measurement files: one channel (and a tachometer) as samples and a rate.

    from gear_sim_ros.io.measurement import read_channel
    ch = read_channel("105.mat", "X105_DE_time")     # ch.samples, ch.fs_hz (None: not carried)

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

from collections.abc import Callable
from pathlib import Path

import numpy as np

from gear_sim_ros.io.binary_readers import (
    read_audio,
    read_hdf5,
    read_mat,
    read_npy,
    read_npz,
    read_tdms,
    read_uff,
)
from gear_sim_ros.io.channel import (
    FORMATS,
    MEMORY_SHARE,
    Channel,
    MeasurementError,
    available_memory,
    check_size,
    detect_format,
)
from gear_sim_ros.io.sample_checks import FLAT_SAMPLES, clipped_runs, flat_runs, resolution
from gear_sim_ros.io.text_table import is_time_name, text_reader
from gear_sim_ros.io.units import time_per_unit

__all__ = ["FLAT_SAMPLES", "FORMATS", "MEMORY_SHARE", "Channel", "MeasurementError",
           "available_memory", "check_size", "clipped_runs", "detect_format", "flat_runs",
           "is_time_name", "read_channel", "read_rate", "resolution", "sha256"]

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


_READERS: dict[str, Callable[[Path, str | None], Channel]] = {
    "csv": text_reader(","), "tsv": text_reader("\t"), "txt": text_reader(None),
    "wav": read_audio, "flac": read_audio, "mat": read_mat, "hdf5": read_hdf5,
    "npy": read_npy, "npz": read_npz, "tdms": read_tdms, "uff": read_uff}


def sha256(path: str | Path) -> str:
    """The file's SHA-256, read in chunks."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
