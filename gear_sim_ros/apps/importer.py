"""gear_sim import: a user's measurement file made a recording like the ones gear_node writes.

    gear_sim import 105.mat -o rec105 --channel X105_DE_time --fs 12000 --units g \
        --rpm 1797 --bearing 6205

The recording (rosbag2 directory with MCAP, or one .mcap file) holds the topics and
layouts of a gear_node recording: gear/acceleration (m/s^2) on the measurement's own grid,
gear/shaft1_speed (rpm) and gear/tacho (V) on the same grid, /clock, gear/parameters (the
machine: the file's rate, the speed, the bearing geometry, a preset's gears if given) and
gear/condition (the truth: unknown, or the --label given). Its metadata (metadata.yaml's
custom_data and an MCAP metadata record) names the source file, its SHA-256, the channel
and every import option. Nothing is written unless the whole file reads and checks clean:
the recording is written under a temporary name beside its target and renamed at the end.

The options and the error are in import_options, the speed and the stretch kept in
import_speed; this module checks the samples and writes the recording.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Mapping
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from gear_sim_ros.apps.import_options import Imported, ImportFileError, ImportOptions, is_float
from gear_sim_ros.apps.import_speed import span_of, speed_of, synthesized_tacho
from gear_sim_ros.io.bag_writer import STORE, BagWriter, qos_profile
from gear_sim_ros.io.layout import ACCEL_TOPIC, CONDITION_TOPIC, PARAMETERS_TOPIC
from gear_sim_ros.io.measurement import (
    MeasurementError,
    clipped_runs,
    flat_runs,
    read_channel,
    read_rate,
    sha256,
)
from gear_sim_ros.io.offline import CLOCK, FLOAT64_MULTI_ARRAY, STRING, block_cdr, clock_cdr
from gear_sim_ros.io.units import declared
from gear_sim_ros.model.bearing_catalogue import bearing, parse_geometry
from gear_sim_ros.model.bearings import FAULT_KINDS, Geometry
from gear_sim_ros.model.schema import ParameterError, ParamValue, resolve, with_preset

G = 9.80665
UNITS = ("g", "m/s2", "mm/s2", "V")
_TO_M_S2 = {"g": G, "m/s2": 1.0, "mm/s2": 1e-3}
LABELS = ("none", *FAULT_KINDS)
PUBLISH_RATE_HZ = 50.0       # blocks per second, as gear_node's default


def _rate(opts: ImportOptions) -> float | None:
    """--fs: a number, or the name of the file's field holding it or a column of times
    (read_rate); None when not given."""
    if opts.fs is None or opts.fs == "":
        return None
    if is_float(opts.fs):
        return float(opts.fs)
    try:
        return read_rate(opts.file, opts.fs, opts.format)
    except MeasurementError as exc:
        raise ImportFileError(f"--fs {opts.fs!r}: not a number, nor as a field of the file: "
                           f"{exc}") from None


def _units(opts: ImportOptions, channel: str, stated: str) -> tuple[str, float, list[str]]:
    """(--units, the factor the file's declared unit adds, notes): --units as given, or
    the unit the file declares for the channel, or g where it declares none. A channel
    the file declares some other quantity (a velocity, a microphone's pressure, a speed)
    is refused unless --units overrides the file: it is not the accelerometer's."""
    d = declared(stated)
    if opts.units is not None:
        if d.stated and (d.units, d.factor) != (opts.units, 1.0):
            what = f" ({d.quantity})" if d.quantity else ""
            return opts.units, 1.0, [f"the file gives channel {channel!r} the unit "
                                     f"{stated!r}{what}; read as --units {opts.units}, as given"]
        return opts.units, 1.0, []
    if not d.stated:
        if stated == "full scale" and opts.scale == 1.0:
            return "g", 1.0, ["the file's samples are full scale (-1 .. 1), read as g: give "
                              "what full scale stands for with --scale F (and --units)"]
        return "g", 1.0, []
    if d.units is None:
        what = d.quantity or "no unit of acceleration or voltage gear_sim knows"
        raise ImportFileError(
            f"{opts.file}: channel {channel!r} is in {stated!r} ({what}), not an "
            f"acceleration: choose the accelerometer's channel with --channel, or, if the "
            f"file's unit is wrong, say what the samples are with --units "
            f"({', '.join(UNITS)})")
    return d.units, d.factor, []


def _sample_notes(x: NDArray[np.float64], opts: ImportOptions, stated: str) -> list[str]:
    """What the samples themselves say the user may not have meant: whole numbers of
    ADC counts read as g, a DC offset (kept: nothing is changed, the analyses remove the
    mean)."""
    notes = []
    peak = float(np.max(np.abs(x)))
    if (opts.scale == 1.0 and not stated.strip()        # no unit, not a WAV's full scale
            and peak >= 64.0 and bool(np.all(x == np.round(x)))):
        notes.append(f"every sample is a whole number ({x.min():g} .. {x.max():g}), read as "
                     f"{opts.units or 'g'}: ADC counts? give what one count stands for with "
                     "--scale F (and --units)")
    mean, sd = float(np.mean(x)), float(np.std(x))
    if abs(mean) > sd:
        notes.append(f"the channel's mean, {mean:.4g} in the file's units, is "
                     f"{abs(mean) / sd:.3g} times its vibration's RMS: a DC offset (a sensor's "
                     "bias voltage, gravity on a DC-coupled sensor); kept in the recording, "
                     "and removed by every analysis")
    return notes


def _acceleration(x: NDArray[np.float64], units: str, sensitivity: float | None
                  ) -> NDArray[np.float64]:
    """The samples in m/s^2, as gear_node's gear/acceleration."""
    if units not in UNITS:
        raise ImportFileError(f"--units {units!r}: expected one of {', '.join(UNITS)}")
    if units == "V":
        if not sensitivity or not sensitivity > 0:
            raise ImportFileError("--units V needs --sensitivity-mv-per-g N (the accelerometer's "
                               "sensitivity, e.g. 100)")
        return np.asarray(x * (1000.0 / sensitivity) * G, dtype=np.float64)
    return np.asarray(x * _TO_M_S2[units], dtype=np.float64)


def _bearings(opts: ImportOptions) -> tuple[dict[str, Geometry], dict[str, str]]:
    """Bearing name -> geometry, and each one's designation and source, from --bearing
    (``6205`` for bearing 1, ``1b=6203`` for another) and --bearing-geometry."""
    out: dict[str, Geometry] = {}
    names: dict[str, str] = {}
    for item in opts.bearing:
        which, sep, design = item.partition("=")
        b, name = (which.strip(), design.strip()) if sep else ("1", item.strip())
        if not _bearing_name(b):
            raise ImportFileError(f"--bearing {item!r}: the bearing is named 1, 1b, 2, 2b ... "
                               "(shaft k's bearings k and kb)")
        found, geometry, source = bearing(name)
        out[b], names[b] = geometry, f"{found} ({source})"
    if opts.bearing_geometry:
        out["1"] = parse_geometry(opts.bearing_geometry)
        names["1"] = f"geometry {opts.bearing_geometry}"
    return out, names


def _bearing_name(b: str) -> bool:
    return bool(b) and b.rstrip("b").isdigit() and len(b) - len(b.rstrip("b")) <= 1 \
        and 1 <= int(b.rstrip("b")) <= 4


def import_file(opts: ImportOptions) -> Imported:
    """Read, check and write one file; ImportFileError (nothing written) on any problem."""
    src = Path(opts.file)
    try:
        ch = read_channel(src, opts.channel, opts.format)
    except MeasurementError as exc:
        raise ImportFileError(str(exc)) from None
    fs = _rate(opts)
    if fs is None:
        fs = ch.fs_hz
    clock_note = []
    if fs is None and ch.time_column is not None:
        try:
            fs = read_rate(src, ch.time_column, opts.format)
        except MeasurementError as exc:
            raise ImportFileError(f"{src}: no --fs given, and its column {ch.time_column!r} "
                                  f"gives no rate: {str(exc).removeprefix(f'{src}: ')}") from None
        if not (math.isfinite(fs) and 1000.0 <= fs <= 1.0e6):
            raise ImportFileError(f"{src}: no --fs given, and its column {ch.time_column!r}, "
                                  f"read as times in seconds (no unit declared), gives "
                                  f"{fs:g} Hz, outside [1000, 1e6]: declare its unit "
                                  "(time [ms]) or give --fs N")
        clock_note = [f"the sample rate, {fs:.6g} Hz, read from its column "
                      f"{ch.time_column!r} (--fs N overrides it)"]
    if fs is None:
        raise ImportFileError(f"{src}: no sample rate: the format carries none; give --fs N "
                           "(Hz) or --fs FIELD (the field holding it)")
    if not (math.isfinite(fs) and 1000.0 <= fs <= 1.0e6):
        given = "" if opts.fs is None or is_float(opts.fs) else (
            f" (read from the file's {opts.fs!r}: a column of times must be in seconds)")
        raise ImportFileError(f"--fs {fs:g}: expected a sample rate in [1000, 1e6] Hz{given}")
    n_file = ch.samples.shape[0]
    span = span_of(opts, fs, n_file)
    x = ch.samples[span]
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise ImportFileError(f"{src}: channel {ch.name!r} has {bad.size} NaN or infinite samples "
                           f"(the first at {(span.start + int(bad[0])) / fs:.4f} s); clean the "
                           "record, or keep a clean stretch (--start-s, --end-s)")
    if float(np.ptp(x)) == 0.0:
        raise ImportFileError(f"{src}: channel {ch.name!r} holds one value ({x[0]:g}) in all "
                              f"{x.size} samples: a dead or disconnected sensor, or not the "
                              "vibration channel; choose another with --channel")
    if x.shape[0] < int(fs):
        raise ImportFileError(f"{src}: {x.shape[0]} samples are less than one second at "
                           f"{fs:g} Hz; the analyses need several shaft revolutions")
    levels = np.unique(x[:4096])
    if levels.size == 2 and np.unique(x).size == 2:
        raise ImportFileError(f"{src}: channel {ch.name!r} holds two values only ({levels[0]:g} "
                              f"and {levels[1]:g}): a pulse or digital channel, not a "
                              "vibration; a tachometer's pulses go to --tacho, the "
                              "accelerometer's channel to --channel")
    if not (math.isfinite(opts.scale) and opts.scale != 0.0):
        raise ImportFileError(f"--scale {opts.scale:g}: expected a finite factor other than 0 "
                              "(the samples times it are in --units)")
    units, factor, notes = _units(opts, ch.name, ch.units)
    notes += clock_note + _sample_notes(x, opts, ch.units)
    accel = _acceleration(x * (opts.scale * factor), units, opts.sensitivity_mv_per_g)
    ratio = _resampling(opts.resample_hz, fs)
    geometries, designations = _bearings(opts)
    rpm_series, tacho, tacho_kind = speed_of(opts, src, fs, n_file, span)
    clipped = clipped_runs(x)          # on the file's own samples, where the rail is
    flat = flat_runs(x)
    source_fs = fs
    if ratio is not None:
        accel, rpm_series, tacho, fs = _resampled(
            accel, rpm_series, tacho, fs, ratio, tacho_kind == "measured", opts.ppr)
        clipped, flat = (_carried(runs, ratio) for runs in (clipped, flat))
    mean_rpm = float(np.mean(rpm_series))
    _check_speed(mean_rpm, fs, geometries or {"1": Geometry.skf_6205()})
    values = _machine(opts, fs, mean_rpm, geometries)
    truth = measurement_condition(opts, clipped, fs, designations, tacho_kind, flat)
    meta = {"source_file": str(src.resolve()), "source_sha256": sha256(src),
            "source_channel": ch.name, "source_units": ch.units or units, "units": units,
            "tacho": tacho_kind, "import_options": yaml.safe_dump(opts.record(), sort_keys=False),
            "clipped_sections": str(len(clipped)), "flat_sections": str(len(flat)),
            "source_fs_hz": f"{source_fs:g}",
            "imported_by": "gear_sim import"}
    out = Path(opts.output)
    _write(out, values, fs, accel, rpm_series, tacho, truth, meta)
    return Imported(out, int(accel.shape[0]), float(fs), mean_rpm, tacho_kind,
                    [(s / fs, e / fs) for s, e in clipped], designations,
                    [(s / fs, e / fs) for s, e in flat], notes)


def _resampling(new: float | None, fs: float) -> Fraction | None:
    """The rational factor --resample-hz asks of a file sampled at ``fs`` (None: none, or
    the file's own rate); ImportFileError for a rate out of range or no small ratio."""
    if new is None:
        return None
    if not (math.isfinite(new) and 1000.0 <= new <= 1.0e6):
        raise ImportFileError(f"--resample-hz {new:g}: expected a sample rate in [1000, 1e6] Hz")
    ratio = Fraction(repr(new)) / Fraction(repr(float(fs)))
    if ratio == 1:
        return None
    if ratio.numerator > 1000 or ratio.denominator > 1000:
        raise ImportFileError(f"--resample-hz {new:g}: {new:g} / {fs:g} Hz is no ratio of "
                              "integers up to 1000; choose a rate such as "
                              f"{fs / round(fs / new):g} Hz")
    return ratio


def _resampled(accel: NDArray[np.float64], rpm: NDArray[np.float64],
               tacho: NDArray[np.float64], fs: float, ratio: Fraction, measured: bool,
               ppr: int
               ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], float]:
    """Everything of an import on the grid of ``fs`` x ``ratio``: the acceleration by
    polyphase filtering (scipy's resample_poly, its Kaiser anti-alias filter below the new
    Nyquist), the speed and a measured tacho's level interpolated at the new instants (a
    pulse train filtered would ring about its edges), a synthesized tacho made anew (the
    clipped and flat sections: _carried)."""
    from scipy.signal import resample_poly

    new_fs = fs * ratio.numerator / ratio.denominator
    a = np.asarray(resample_poly(accel, ratio.numerator, ratio.denominator), dtype=np.float64)
    t_old = np.arange(accel.shape[0]) / fs
    t_new = np.arange(a.shape[0]) / new_fs
    speed = np.interp(t_new, t_old, rpm)
    tch = (np.interp(t_new, t_old, tacho) if measured
           else synthesized_tacho(speed, new_fs, ppr))
    return a, speed, tch, float(new_fs)


def _carried(runs: list[tuple[int, int]], ratio: Fraction) -> list[tuple[int, int]]:
    """Sections of the file's samples (first, last + 1) on the grid ``ratio`` times as fine,
    each at least one sample."""
    scale = ratio.numerator / ratio.denominator
    return [(int(s * scale), max(int(s * scale) + 1, math.ceil(e * scale))) for s, e in runs]


def _check_speed(rpm: float, fs: float, geometries: Mapping[str, Geometry]) -> None:
    """A speed the bearing frequencies can use: above 0, its BPFI's fourth harmonic and
    sidebands under half the sample rate."""
    if not (math.isfinite(rpm) and rpm > 0.0):
        raise ImportFileError(f"speed {rpm:g} rpm: expected a positive shaft speed")
    top = max(g.orders()["bpfi"] for g in geometries.values())
    if 5.5 * top * rpm / 60.0 >= 0.5 * fs:
        raise ImportFileError(f"speed {rpm:g} rpm: the bearing's defect lines (BPFI "
                           f"{top * rpm / 60.0:.0f} Hz and its harmonics) reach past half the "
                           f"sample rate ({0.5 * fs:g} Hz); is the speed in rpm?")
    if rpm > 1.0e7:
        raise ImportFileError(f"speed {rpm:g} rpm: expected at most 1e7 rpm")


def _outside_the_mesh_regime(over: Mapping[str, Any], rpm: float) -> dict[str, ParamValue]:
    """The machine at a speed where its gear pair's model would leave the regime it is
    valid in (omega_h 0.05-5: the default pair, f_n 6.5 kHz, below about 1 210 rpm). A
    measurement runs no model, so nothing of the recording depends on the pair's natural
    frequency: it is set (configure_by dimensionless) so that omega_h keeps its default at
    the measured speed, the teeth, stages and bearings as given."""
    # the preset's own values spelt out, so that its speed can be left out with the given one
    given = {k: v for k, v in with_preset(over).items()
             if k not in ("preset", "input_speed_rpm")}
    base = resolve(given)
    omega = float(base["omega_h"])
    f_n = int(base["teeth1"]) * rpm / 60.0 / omega
    try:
        out = resolve({**given, "configure_by": "dimensionless", "omega_h": omega,
                       "natural_frequency_hz": f_n})
    except ParameterError as exc:
        raise ImportFileError(f"speed {rpm:g} rpm: no gear pair of the schema turns that slowly "
                              f"or fast ({exc})") from None
    out["input_speed_rpm"] = rpm       # derived as omega_h f_n 60 / z1: the same, to rounding
    if "preset" in over:
        out["preset"] = over["preset"]
    return out


def _machine(opts: ImportOptions, fs: float, rpm: float, geometries: Mapping[str, Geometry]
             ) -> dict[str, ParamValue]:
    """gear/parameters: the preset or params file's gearbox, at the measured speed, with the
    file's rate and the bearings given, the envelope band inside the file's bandwidth."""
    from gear_sim_ros.io.paramfile import load_params

    over: dict[str, Any] = {}
    if opts.preset:
        over["preset"] = opts.preset
    if opts.params:
        over.update(load_params(opts.params))
    over.update({"configure_by": "physical", "input_speed_rpm": rpm, "accel_rate_hz": fs,
                 "sample_rate_hz": fs, "publish_rate_hz": PUBLISH_RATE_HZ,
                 "tacho_ppr": int(opts.ppr), "tacho_shaft": 1})
    for b, g in geometries.items():
        over.update({f"bearing{b}_elements": g.elements,
                     f"bearing{b}_element_diameter_mm": g.element_diameter_mm,
                     f"bearing{b}_pitch_diameter_mm": g.pitch_diameter_mm,
                     f"bearing{b}_contact_angle_deg": g.contact_angle_deg})
    try:
        values = resolve(over)
    except ParameterError as exc:
        if "omega_h" not in str(exc):
            raise
        values = _outside_the_mesh_regime(over, rpm)
    values["envelope_band_high_hz"] = min(float(values["envelope_band_high_hz"]), 0.5 * fs)
    values["envelope_band_low_hz"] = min(float(values["envelope_band_low_hz"]),
                                         0.25 * float(values["envelope_band_high_hz"]))
    return values


def measurement_condition(opts: ImportOptions, clipped: list[tuple[int, int]], fs: float,
                          designations: Mapping[str, str], tacho_kind: str,
                          flat: list[tuple[int, int]] | None = None) -> dict[str, Any]:
    """gear/condition of a measurement: the truth unknown, or the label given; the clipped
    and flat (stuck) sections in seconds."""
    label = opts.label or ""
    if label and label not in LABELS:
        raise ImportFileError(f"--label {label!r}: expected one of {', '.join(LABELS)}")
    faults = [] if label in ("", "none") else [
        {"type": label, "bearing": "1", "shaft": 1, "support": 1, "severity": float("nan"),
         "unit": "unknown"}]
    return {"time_s": 0.0, "scenario_step": "measurement", "truth": label or "unknown",
            "faults": [], "bearing_faults": faults, "measured": True, "tacho": tacho_kind,
            "gears_known": bool(opts.preset or opts.params),
            "bearings": dict(designations),
            "clipped_s": [[round(s / fs, 6), round(e / fs, 6)] for s, e in clipped],
            "flat_s": [[round(s / fs, 6), round(e / fs, 6)] for s, e in flat or []]}


def _write(out: Path, values: Mapping[str, Any], fs: float, accel: NDArray[np.float64],
           rpm: NDArray[np.float64], tacho: NDArray[np.float64], truth: dict[str, Any],
           meta: dict[str, str]) -> None:
    """The recording, written under a temporary name and renamed when whole."""
    if out.exists():
        raise ImportFileError(f"{out} exists already, not overwriting")
    if not out.parent.is_dir():
        raise ImportFileError(f"{out}: directory {out.parent} does not exist")
    # written whole in a private folder beside the target, then renamed into place: a
    # failure or a kill leaves no recording that looks complete
    staging = out.with_name(f".{out.name}.importing")
    if staging.exists():
        shutil.rmtree(staging, ignore_errors=True)
    t = np.arange(accel.shape[0]) / fs
    block = max(1, round(fs / PUBLISH_RATE_HZ))
    start = time.time_ns()
    depth = max(10, math.ceil(2 * PUBLISH_RATE_HZ))
    string = STORE.types[STRING]
    try:
        staging.mkdir()
        with BagWriter(staging / out.name, custom_data=meta) as bag:
            topics = {"/" + ACCEL_TOPIC: accel, "/gear/shaft1_speed": rpm, "/gear/tacho": tacho}
            for name in topics:
                bag.add_topic(name, FLOAT64_MULTI_ARRAY, [qos_profile(depth=depth)])
            bag.add_topic("/clock", CLOCK, [qos_profile(depth=10)])
            for name, payload in (("/" + PARAMETERS_TOPIC, dict(values)),
                                  ("/" + CONDITION_TOPIC, truth)):
                bag.add_topic(name, STRING, [qos_profile(depth=1, transient_local=True)])
                text = yaml.safe_dump(payload, sort_keys=False)
                bag.write(name, bytes(STORE.serialize_cdr(string(data=text), STRING)), start)
            for lo in range(0, accel.shape[0], block):
                hi = min(lo + block, accel.shape[0])
                t_ns = start + round(float(t[hi - 1]) * 1e9)
                for name, series in topics.items():
                    bag.write(name, block_cdr(t[lo:hi], series[lo:hi]), t_ns)
                bag.write("/clock", clock_cdr(float(t[hi - 1])), t_ns)
        (staging / out.name).rename(out)
        staging.rmdir()
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
