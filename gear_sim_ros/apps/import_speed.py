"""gear_sim import's speed: the shaft speed a sample of a measurement, from its
tachometer's edges, a speed channel or field of the file, or the constant given, and the
tacho level gear_node would have written for it; the stretch of the file kept."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.analysis.tsa import rising_edges
from gear_sim_ros.apps.import_options import ImportFileError, ImportOptions, is_float
from gear_sim_ros.io.measurement import MeasurementError, read_channel
from gear_sim_ros.io.units import declared, rpm_per_unit
from gear_sim_ros.model.sensor import TACHO_DUTY, TACHO_HIGH_V


def tacho_speed(level: NDArray[np.float64], fs: float, ppr: int
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(speed in rpm at every sample, pulse times) from a tachometer's level: the rising
    edges through the level half-way between its low and high (1st and 99th percentiles),
    as the project's synchronous averaging reads gear/tacho; between pulses the speed is
    interpolated, held at the ends."""
    lo, hi = np.percentile(level, [1, 99])
    if not hi > lo:
        raise ImportFileError("the tachometer channel is flat: no pulses")
    t = np.arange(level.shape[0]) / fs
    edges = rising_edges(t, level, 0.5 * (lo + hi))
    if edges.shape[0] < 3:
        raise ImportFileError(f"the tachometer channel has {edges.shape[0]} pulses; at least 3 "
                           "are needed for a speed")
    rev = np.diff(edges) * ppr
    mid = 0.5 * (edges[1:] + edges[:-1])
    return np.asarray(np.interp(t, mid, 60.0 / rev), dtype=np.float64), edges


def span_of(opts: ImportOptions, fs: float, n: int) -> slice:
    """The samples --start-s and --end-s keep of a file of ``n`` at ``fs`` (all by default):
    a stretch without a dropout, a run-up or a clipped burst."""
    duration = n / fs
    start = 0.0 if opts.start_s is None else float(opts.start_s)
    end = duration if opts.end_s is None else float(opts.end_s)
    if not (math.isfinite(start) and math.isfinite(end) and 0.0 <= start < end):
        raise ImportFileError(f"--start-s {start:g} --end-s {end:g}: expected 0 <= start < end "
                              f"(the file holds {duration:.3f} s)")
    if end > duration + 0.5 / fs:
        raise ImportFileError(f"--end-s {end:g}: the file holds {duration:.3f} s")
    return slice(round(start * fs), min(n, round(end * fs)))


def _given_speed(opts: ImportOptions, src: Path, fs: float, n_file: int, span: slice
                 ) -> NDArray[np.float64] | None:
    """The speed --rpm or --shaft-hz gives the stretch ``span`` of a file of ``n_file``
    samples, in rpm a sample: a number, a field of the file holding one, or a channel of
    speeds beside the samples (a logger's rpm column, a drive's speed signal), one a
    sample; None when neither is given."""
    n = span.stop - span.start
    if not opts.rpm:
        return None if opts.shaft_hz is None else np.full(n, 60.0 * float(opts.shaft_hz))
    if is_float(opts.rpm):
        return np.full(n, float(opts.rpm))
    try:
        ch = read_channel(src, opts.rpm, opts.format)
    except MeasurementError as exc:
        raise ImportFileError(f"--rpm {opts.rpm!r}: not a number, nor as a field of the file: "
                              f"{exc}") from None
    per = rpm_per_unit(ch.units)
    if per is None:
        d = declared(ch.units)
        what = f" ({d.quantity})" if d.quantity else ""
        raise ImportFileError(f"--rpm {opts.rpm!r}: the file gives it the unit "
                              f"{ch.units!r}{what}, not a speed (rpm, 1/min, Hz, rad/s)")
    v = ch.samples * per
    if v.size == 1:
        return np.full(n, float(v[0]))
    v = _on_grid(v, ch.fs_hz, fs, n_file, f"--rpm {opts.rpm!r}")[span]
    if not np.all(np.isfinite(v)) or not float(np.min(v)) > 0.0:
        raise ImportFileError(f"--rpm {opts.rpm!r}: speeds must be finite and above 0 rpm "
                              f"(the lowest is {float(np.nanmin(v)):g}); cut the standstill")
    return np.asarray(v, dtype=np.float64)


def synthesized_tacho(rpm: NDArray[np.float64], fs: float, ppr: int) -> NDArray[np.float64]:
    """gear_node's tacho level from a speed: high while ppr x the shaft's turns (from 0 at
    the first sample) is in the first TACHO_DUTY of a unit."""
    turns = np.concatenate(([0.0], np.cumsum(rpm[:-1]) / (60.0 * fs))) * ppr
    return np.where(turns - np.floor(turns) < TACHO_DUTY, TACHO_HIGH_V, 0.0)


def speed_of(opts: ImportOptions, src: Path, fs: float, n_file: int, span: slice
           ) -> tuple[NDArray[np.float64], NDArray[np.float64], str]:
    """(speed in rpm a sample, tacho level a sample, "measured" or "synthesized") of the
    stretch ``span`` of a file of ``n_file`` samples: from its tachometer channel's edges,
    or its speed channel, or the constant speed given (a tacho made from it)."""
    if opts.tacho:
        try:
            tch = read_channel(src, opts.tacho, opts.format)
        except MeasurementError as exc:
            raise ImportFileError(f"--tacho: {exc}") from None
        tacho = np.asarray(_on_grid(tch.samples, tch.fs_hz, fs, n_file,
                                    f"--tacho {opts.tacho!r}")[span],
                           dtype=np.float64)
        if not np.all(np.isfinite(tacho)):
            raise ImportFileError(f"--tacho {opts.tacho!r}: NaN or infinite samples")
        if opts.ppr < 1:
            raise ImportFileError(f"--ppr {opts.ppr}: expected 1 or more pulses per revolution")
        rpm_series, _ = tacho_speed(tacho, fs, opts.ppr)
        return rpm_series, tacho, "measured"
    speed = _given_speed(opts, src, fs, n_file, span)
    if speed is None:
        raise ImportFileError(f"{src}: no speed: give --rpm N, --shaft-hz N or a "
                           "tachometer channel (--tacho NAME --ppr N)")
    return speed, synthesized_tacho(speed, fs, opts.ppr), "synthesized"


def _on_grid(level: NDArray[np.float64], level_fs: float | None, fs: float, n: int,
             name: str) -> NDArray[np.float64]:
    """A tachometer's level or a speed channel on the vibration channel's grid of ``n``
    samples at ``fs``: as it is where it shares that grid; linearly interpolated from its
    own rate where the file gives it one (a DAQ's counter or tacho task at another rate
    than the accelerometer's, as TDMS files hold them), so that each edge keeps its
    crossing time. ``name``: the option that named it, for the messages."""
    if level.shape[0] == n and (level_fs is None or abs(level_fs - fs) <= 1e-9 * fs):
        return level
    if level_fs is None:
        raise ImportFileError(f"{name}: {level.shape[0]} samples, the channel {n}, and the "
                              "file gives it no rate of its own: it must share the channel's "
                              "grid (or hold one number)")
    span_t, span = level.shape[0] / level_fs, n / fs
    if abs(span_t - span) > 2.0 / min(level_fs, fs):
        raise ImportFileError(f"{name}: {span_t:.4f} s at {level_fs:g} Hz, the "
                              f"channel {span:.4f} s at {fs:g} Hz: they must cover the same "
                              "time")
    t = np.arange(n) / fs
    return np.asarray(np.interp(t, np.arange(level.shape[0]) / level_fs, level),
                      dtype=np.float64)
