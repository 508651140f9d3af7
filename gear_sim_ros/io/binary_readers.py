"""The readers of binary files: WAV and FLAC (soundfile), MATLAB v5 (scipy.io) and v7.3
(HDF5, h5py), NumPy .npy/.npz, LabVIEW TDMS (npTDMS) and UFF type 58 (pyuff). Nothing in a
file is unpickled or executed."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.io.channel import Channel, MeasurementError, check_size, choose, listed

# -- audio ------------------------------------------------------------------------------

def read_audio(path: Path, channel: str | None) -> Channel:
    import soundfile as sf

    try:
        info = sf.info(str(path))
    except RuntimeError as exc:
        raise MeasurementError(f"{path}: not a readable sound file: {exc}") from None
    names = [str(i) for i in range(info.channels)]
    name = choose(path, names, channel)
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


def read_mat(path: Path, channel: str | None) -> Channel:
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
    target = choose(path, leaves, channel, signals=signals) if (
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
                                   f"there are: {listed(leaves)}")
    if hasattr(value, "_fieldnames"):
        raise MeasurementError(f"{path}: {target!r} is a struct; name one of its fields: "
                               + listed([f"{target}.{f}" for f in value._fieldnames]))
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


def read_hdf5(path: Path, channel: str | None) -> Channel:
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
        name = choose(path, leaves, channel, signals=signals) if (
            channel is None or channel in leaves or any(c in channel for c in "*?[")
        ) else channel
        key = name.replace(sep, "/")
        if key not in f or not isinstance(f[key], h5py.Dataset):
            what = "variable or field" if matlab else "dataset"
            raise MeasurementError(f"{path}: no {what} {name!r}; there are: "
                                   f"{listed(leaves)}")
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

def read_npy(path: Path, channel: str | None) -> Channel:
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


def read_npz(path: Path, channel: str | None) -> Channel:
    try:
        with np.load(path, allow_pickle=False) as z:
            names = list(z.files)
            channel, column = _split_column(channel, names)
            signals = None if channel is not None else [n for n in names if z[n].size > 1]
            name = choose(path, names, channel, "array", signals)
            arr = z[name]
    except ValueError as exc:
        raise MeasurementError(f"{path}: {exc} (object arrays are not read: they would be "
                               "unpickled)") from None
    if arr.dtype.kind not in "biuf":
        raise MeasurementError(f"{path}: array {name!r} holds {arr.dtype} values, not numbers")
    return Channel(_column(path, name, arr, column), None, _named(name, column))


# -- LabVIEW TDMS -----------------------------------------------------------------------

def read_tdms(path: Path, channel: str | None) -> Channel:
    from nptdms import TdmsFile

    with TdmsFile.open(str(path)) as f:
        chans = {f"{g.name}/{c.name}": c for g in f.groups() for c in g.channels()}
        name = choose(path, list(chans), channel)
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


def read_uff(path: Path, channel: str | None) -> Channel:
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
    name = choose(path, names, channel)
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
