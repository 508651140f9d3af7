"""gear_sim import and diagnose: every format in, bad input refused with nothing written, the
real CWRU records named, and gear_sim quiet when piped into head."""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml

from gear_sim_ros.apps.import_speed import tacho_speed
from gear_sim_ros.apps.importer import (
    ImportFileError,
    ImportOptions,
    import_file,
    measurement_condition,
)
from gear_sim_ros.apps.trend import labels_at
from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.measurement import MeasurementError, clipped_runs, flat_runs, read_channel
from gear_sim_ros.io.reader import Recording
from gear_sim_ros.model.bearings import FAULT_KINDS

from conftest import ROOT, executable, ros_env, run_cli

FS = 12000.0
CWRU = ROOT.parent / "shared" / "cwru"


def _signal(n: int = 24000, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    return 0.3 * np.sin(2 * np.pi * 157.0 * t) + 0.05 * rng.standard_normal(n)


def _import(tmp_path: Path, src: Path, **kw: object) -> Recording:
    opts = ImportOptions(file=str(src), output=str(tmp_path / "rec"), **kw)  # type: ignore[arg-type]
    import_file(opts)
    return Recording(tmp_path / "rec")


def _accel(rec: Recording) -> np.ndarray:
    return rec.series("/gear/acceleration")[1]


def _write_uff(path: Path, function: int, abscissa_type: int, **fields: object) -> None:
    """One UFF 58 set of function type ``function`` (1 a time response, 4 an FRF), the
    abscissa of spec data type ``abscissa_type`` (17 time, 18 frequency), the ordinate an
    acceleration (12)."""
    import pyuff

    dset = pyuff.prepare_58(func_type=function, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3,
                            abscissa_spacing=1, **fields)
    for axis in ("abscissa", "ordinate", "orddenom", "z_axis"):
        dset.setdefault(f"{axis}_spec_data_type", abscissa_type if axis == "abscissa" else 12)
        for key in ("len_unit_exp", "force_unit_exp", "temp_unit_exp"):
            dset.setdefault(f"{axis}_{key}", 0)
        dset.setdefault(f"{axis}_axis_lab", "")
        dset.setdefault(f"{axis}_axis_units_lab", "")
    pyuff.UFF(str(path)).write_sets(dset, mode="add")


@pytest.mark.parametrize("kind", ["csv", "tsv", "txt", "npy", "npz", "mat", "mat73", "hdf5",
                                  "wav", "flac", "tdms", "uff"])
def test_every_format_reads_the_same_samples(tmp_path: Path, kind: str) -> None:
    x = _signal()
    rate: dict[str, object] = {"fs": str(FS)}
    channel: str | None = None
    if kind in ("csv", "tsv", "txt"):
        src = tmp_path / f"m.{kind}"
        sep = {"csv": ",", "tsv": "\t", "txt": " "}[kind]
        with open(src, "w") as fh:
            fh.write(sep.join(["time", "accel"]) + "\n")
            for i, v in enumerate(x):
                fh.write(f"{i / FS:.6f}{sep}{float(v)!r}\n")
        channel = "accel"
    elif kind == "npy":
        src = tmp_path / "m.npy"
        np.save(src, x)
    elif kind == "npz":
        src = tmp_path / "m.npz"
        np.savez(src, accel=x, other=x[:10])
        channel = "accel"
    elif kind == "mat":
        import scipy.io as sio

        src = tmp_path / "m.mat"
        sio.savemat(src, {"rec": {"accel": x[:, None], "fs": FS}, "note": np.array([1.0])})
        channel, rate = "rec.accel", {"fs": "rec.fs"}
    elif kind == "mat73":
        import h5py

        src = tmp_path / "m73.mat"
        with h5py.File(src, "w", userblock_size=512) as f:
            f.create_dataset("rec/accel", data=x[None, :])
            f.create_dataset("rec/fs", data=np.array([[FS]]))
        with open(src, "r+b") as fh:
            fh.write(b"MATLAB 7.3 MAT-file, created by a test".ljust(116))
        channel, rate = "rec.accel", {"fs": "rec.fs"}
    elif kind == "hdf5":
        import h5py

        src = tmp_path / "m.h5"     # a logger's: the rate an attribute of the group
        with h5py.File(src, "w") as f:
            f.create_dataset("run/accel", data=x.astype(np.float32)).attrs["units"] = "g"
            f.create_dataset("run/speed", data=np.full(x.size // 100, 1797.0))
            f["run"].attrs["sample_rate"] = FS
        channel, rate = "/run/accel", {}
    elif kind in ("wav", "flac"):
        import soundfile as sf

        src = tmp_path / f"m.{kind}"
        sf.write(src, np.column_stack([x, -x]), int(FS), subtype="PCM_24")
        channel, rate = "0", {}
    elif kind == "tdms":
        from nptdms import ChannelObject, TdmsWriter

        src = tmp_path / "m.tdms"
        with TdmsWriter(str(src)) as w:
            w.write_segment([ChannelObject("Group", "Accel", x,
                                           properties={"wf_increment": 1.0 / FS}),
                             ChannelObject("Group", "Other", x)])
        channel, rate = "Group/Accel", {}
    else:
        src = tmp_path / "m.uff"
        _write_uff(src, 1, 17, id1="accel", data=x, x=np.arange(x.size) / FS,
                   ordinate_axis_units_lab="g")
        channel, rate = "accel", {}
    rec = _import(tmp_path, src, channel=channel, rpm="1797", units="g", **rate)
    a = _accel(rec)
    tol = 2e-6 if kind in ("wav", "flac") else (1e-6 if kind in ("uff", "hdf5") else 1e-12)
    assert a.shape == x.shape
    assert np.max(np.abs(a / 9.80665 - x)) <= tol * 10 + 1e-15
    params = rec.parameters()
    assert params["accel_rate_hz"] == pytest.approx(FS)
    t, rpm = rec.series("/gear/shaft1_speed")
    assert np.allclose(rpm, 1797.0) and t.shape == x.shape


def test_units_volts_need_a_sensitivity(tmp_path: Path) -> None:
    src = tmp_path / "v.npy"
    np.save(src, _signal())
    with pytest.raises(ImportFileError, match="sensitivity"):
        _import(tmp_path, src, fs=str(FS), rpm="1797", units="V")
    rec = _import(tmp_path, src, fs=str(FS), rpm="1797", units="V", sensitivity_mv_per_g=100.0)
    assert np.allclose(_accel(rec), _signal() * 10.0 * 9.80665)
    rec.close()
    # a WAV's full scale (+-1) standing for +-50 g
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "scaled"),
                                    fs=str(FS), rpm="1797", scale=50.0))
    assert np.allclose(_accel(Recording(got.output)), _signal() * 50.0 * 9.80665)
    with pytest.raises(ImportFileError, match="--scale 0"):
        _import(tmp_path, src, fs=str(FS), rpm="1797", scale=0.0)


def test_the_unit_a_file_declares_is_read_and_another_quantity_refused(tmp_path: Path
                                                                      ) -> None:
    from nptdms import ChannelObject, TdmsWriter

    x = _signal()
    src = tmp_path / "u.tdms"
    with TdmsWriter(str(src)) as w:
        w.write_segment([ChannelObject("G", name, x * k, properties={
            "wf_increment": 1.0 / FS, "unit_string": unit}) for name, unit, k in (
                ("Accel", "m/s^2", 1.0), ("Sensor", "mV", 100.0), ("Vel", "mm/s", 1.0),
                ("Mic", "Pa", 1.0), ("Odd", "EU", 1.0))])
    out = tmp_path / "rec"
    # m/s^2 read as m/s^2, not as the default g (9.8 times too large)
    got = import_file(ImportOptions(file=str(src), output=str(out), channel="G/Accel",
                                    rpm="1797"))
    assert np.allclose(_accel(Recording(out)), x) and not got.notes
    # mV: volts times 1e-3, through the sensitivity
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "mv"),
                                    channel="G/Sensor", rpm="1797",
                                    sensitivity_mv_per_g=100.0))
    assert np.allclose(_accel(Recording(got.output)), x * 9.80665)
    for channel, word in (("G/Vel", "a velocity"), ("G/Mic", "a pressure"),
                          ("G/Odd", "no unit of acceleration")):
        with pytest.raises(ImportFileError, match=f"'{channel}' is in .*{word}.*--units"):
            import_file(ImportOptions(file=str(src), output=str(tmp_path / "no"),
                                      channel=channel, rpm="1797"))
        assert not (tmp_path / "no").exists()
    # --units given overrides the file, and the import says so
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "given"),
                                    channel="G/Vel", rpm="1797", units="g"))
    assert np.allclose(_accel(Recording(got.output)), x * 9.80665)
    assert got.notes == ["the file gives channel 'G/Vel' the unit 'mm/s' (a velocity); "
                         "read as --units g, as given"]
    # a WAV's full scale read as g unless --scale says what it stands for: noted
    import soundfile as sf

    wav = tmp_path / "w.wav"
    sf.write(wav, x / 2.0, int(FS))
    got = import_file(ImportOptions(file=str(wav), output=str(tmp_path / "w"), rpm="1797"))
    assert len(got.notes) == 1 and "full scale" in got.notes[0] and "--scale" in got.notes[0]
    got = import_file(ImportOptions(file=str(wav), output=str(tmp_path / "w50"), rpm="1797",
                                    scale=50.0))
    assert not got.notes
    # a float WAV beyond +-1 holds its samples as they are (a calibrated export): no note
    calibrated = tmp_path / "c.wav"
    sf.write(calibrated, x * 10.0, int(FS), subtype="FLOAT")
    got = import_file(ImportOptions(file=str(calibrated), output=str(tmp_path / "c"),
                                    rpm="1797"))
    assert not got.notes
    assert np.allclose(_accel(Recording(got.output)), x * 10.0 * 9.80665, rtol=1e-6)


def test_a_spreadsheets_csv_and_a_loggers_units_row_are_read(tmp_path: Path) -> None:
    x = _signal(n=14000)
    # the decimal comma and the semicolon of a spreadsheet's export, and a units row
    eu = tmp_path / "eu.csv"
    eu.write_text("Zeit;Beschleunigung\ns;m/s^2\n" + "".join(
        f"{i / FS:.6f};{v:.9f}\n".replace(".", ",") for i, v in enumerate(x)))
    rec = _import(tmp_path, eu, channel="Beschleunigung", fs="Zeit", rpm="1797")
    assert np.allclose(_accel(rec), x, atol=1e-9)
    assert rec.parameters()["accel_rate_hz"] == pytest.approx(FS)
    rec.close()
    latin = tmp_path / "latin.csv"      # a Windows code page's column name
    latin.write_bytes(("Zeit;Beschleunigung_ä\n" + "".join(
        f"{i / FS:.6f};{v:.9f}\n".replace(".", ",") for i, v in enumerate(x))
                       ).encode("latin-1"))
    assert np.allclose(read_channel(latin, "Beschleunigung_ä").samples, x, atol=1e-9)
    for encoding in ("utf-16", "utf-8-sig"):   # Windows' "Unicode text", Excel's UTF-8
        marked = tmp_path / f"{encoding}.csv"   # both open with a byte-order mark
        marked.write_bytes(("Zeit;Beschleunigung_ä\n" + "".join(
            f"{i / FS:.6f};{v:.9f}\n".replace(".", ",") for i, v in enumerate(x))
                            ).encode(encoding))
        assert np.allclose(read_channel(marked, "Beschleunigung_ä").samples, x, atol=1e-9)
        assert read_channel(marked, "Zeit").samples[1] == pytest.approx(1.0 / FS, abs=1e-6)
    tab = tmp_path / "eu.tsv"           # tab-separated, the decimal comma, no header
    tab.write_text("".join(f"{i / FS:.6f}\t{v:.9f}\n".replace(".", ",")
                           for i, v in enumerate(x)))
    assert np.allclose(read_channel(tab, "1").samples, x, atol=1e-9)
    # a unit in the column's name, a comment line above the header, a units row in g
    br = tmp_path / "br.csv"
    br.write_text("# exported by a logger\ntime [s],accel\ns,g\n" + "".join(
        f"{i / FS:.6f},{v:.9f}\n" for i, v in enumerate(x)))
    got = import_file(ImportOptions(file=str(br), output=str(tmp_path / "br"),
                                    channel="accel", fs="time [s]", rpm="1797"))
    assert np.allclose(_accel(Recording(got.output)), x * 9.80665, atol=1e-8)
    bracket = tmp_path / "bracket.csv"
    bracket.write_text("t,accel [m/s^2],speed [rpm],f [Hz]\n" + "".join(
        f"{i / FS:.6f},{v:.9f},{1797 + i % 3},29.95\n" for i, v in enumerate(x)))
    got = import_file(ImportOptions(file=str(bracket), output=str(tmp_path / "bk"),
                                    channel="accel [m/s^2]", fs="t", rpm="1797"))
    assert np.allclose(_accel(Recording(got.output)), x, atol=1e-9)
    with pytest.raises(ImportFileError, match="'speed \\[rpm\\]' is in 'rpm' \\(a speed\\)"):
        import_file(ImportOptions(file=str(bracket), output=str(tmp_path / "sp"),
                                  channel="speed [rpm]", fs="t", rpm="1797"))
    # a speed column in Hz is 60 times its rpm; an acceleration is no speed
    got = import_file(ImportOptions(file=str(bracket), output=str(tmp_path / "hz"),
                                    channel="accel*", fs="t", rpm="f [Hz]"))
    assert got.speed_rpm == pytest.approx(1797.0)
    with pytest.raises(ImportFileError, match=r"--rpm 'accel \[m/s\^2\]': .*'m/s\^2' "
                                              r"\(an acceleration\), not a speed"):
        import_file(ImportOptions(file=str(bracket), output=str(tmp_path / "no"),
                                  channel="accel*", fs="t", rpm="accel [m/s^2]"))


def test_a_daq_exports_preamble_clock_and_named_units_are_read(tmp_path: Path) -> None:
    """A DAQ's text export as it comes: lines of its device, rate and date before the
    table (the rate given by its key, --fs "Sample rate"), a clock column of ISO 8601
    times for the rate, a column named with its unit (``accel [g]``) named without it,
    the names quoted. Before, the preamble failed in pandas' tokenizer, and the clock
    was "not a number"."""
    x = _signal()
    t0 = np.datetime64("2026-12-23T10:00:00", "us")
    stamps = t0 + np.round(np.arange(x.size) / FS * 1e6).astype("timedelta64[us]")
    src = tmp_path / "export.csv"
    with open(src, "w") as fh:
        fh.write("Device: DAQ-9234\nSample rate: 12 kHz\nStart: 2026-12-23 10:00:00\n\n")
        fh.write('"clock","accel [g]","temp [degC]","time of day"\n')
        for s_, v in zip(stamps, x, strict=True):
            fh.write(f"{s_},{float(v)!r},40.0,{str(s_)[11:]}\n")
    for fs in ("Sample rate", "clock", "time of day"):
        got = import_file(ImportOptions(file=str(src), output=str(tmp_path / fs[:4]),
                                        channel="accel", fs=fs, rpm="1797"))
        assert got.fs_hz == FS and got.notes == []
        assert np.allclose(_accel(Recording(got.output)), x * 9.80665)
    # the same in a whitespace-separated file with '=' in its preamble
    txt = tmp_path / "export.txt"
    with open(txt, "w") as fh:
        fh.write("fs = 12000 Hz\nchannel = accelerometer 1\n")
        fh.write("".join(f"{float(v)!r}\n" for v in x))
    got = import_file(ImportOptions(file=str(txt), output=str(tmp_path / "t"), fs="fs",
                                    rpm="1797"))
    assert np.allclose(_accel(Recording(got.output)), x * 9.80665)
    with pytest.raises(ImportFileError, match=r"no column 'rate'.*in the preamble: 'Sample "
                                              r"rate', 'Start'"):
        import_file(ImportOptions(file=str(src), output=str(tmp_path / "no"),
                                  channel="accel", fs="rate", rpm="1797"))
    with pytest.raises(ImportFileError, match=r"'clock' is in 's' \(a time\)"):
        import_file(ImportOptions(file=str(src), output=str(tmp_path / "no"),
                                  channel="clock", fs="clock", rpm="1797"))


def test_a_uff_spectrum_is_no_time_record(tmp_path: Path) -> None:
    src = tmp_path / "frf.uff"
    f = np.arange(4096) * 2.0
    _write_uff(src, 4, 18, id1="frf", data=np.exp(1j * f / 500.0), x=f)
    with pytest.raises(ImportFileError, match=r"a frequency response function .*not a time"):
        _import(tmp_path, src, rpm="1797", fs=str(FS))


@pytest.mark.parametrize(("make", "message"), [
    (lambda p: p.with_suffix(".xyz").write_bytes(b"1 2 3"), "unknown format"),
    (lambda p: p.with_suffix(".csv").write_text(""), "empty"),
    (lambda p: np.savez(p.with_suffix(".npz"), a=np.ones(20000), b=np.ones(20000)),
     "2 arrays"),
    (lambda p: np.save(p.with_suffix(".npy"), np.array([1.0, np.nan] * 10000)), "NaN"),
    (lambda p: np.save(p.with_suffix(".npy"), np.array([object(), 1], dtype=object),
                       allow_pickle=True), "unpickled"),
])
def test_bad_files_are_refused_and_nothing_is_written(tmp_path: Path, make: object,
                                                       message: str) -> None:
    base = tmp_path / "bad"
    make(base)  # type: ignore[operator]
    src = next(tmp_path.glob("bad.*"))
    with pytest.raises((ImportFileError, MeasurementError), match=message):
        _import(tmp_path, src, fs=str(FS), rpm="1797")
    assert sorted(p.name for p in tmp_path.iterdir()) == [src.name]


def test_truncated_and_rateless_files_are_refused(tmp_path: Path) -> None:
    import soundfile as sf

    wav = tmp_path / "cut.wav"
    sf.write(wav, _signal(), int(FS))
    data = wav.read_bytes()
    wav.write_bytes(data[: len(data) // 2])
    with pytest.raises((ImportFileError, MeasurementError), match=r"truncated|cannot be read"):
        _import(tmp_path, wav, rpm="1797")
    # cut where what is left is still a record of several seconds: libsndfile reads the
    # frames there are and reports them as the file's length; the header says otherwise
    for subtype in ("PCM_16", "PCM_24", "FLOAT"):
        sf.write(wav, np.tile(0.5 * _signal(), 5), int(FS), subtype=subtype)
        data = wav.read_bytes()
        wav.write_bytes(data[: int(len(data) * 0.6)])
        with pytest.raises(ImportFileError, match=r"truncated: \d+ of the 120000 frames"):
            _import(tmp_path, wav, rpm="1797")
        assert sf.info(str(wav)).frames < 120000 and not (tmp_path / "rec").exists()
    npy = tmp_path / "x.npy"
    np.save(npy, _signal())
    with pytest.raises(ImportFileError, match="no sample rate"):
        _import(tmp_path, npy, rpm="1797")
    with pytest.raises(ImportFileError, match="no speed"):
        _import(tmp_path, npy, fs=str(FS))
    with pytest.raises(ImportFileError, match="half the sample rate"):
        _import(tmp_path, npy, fs=str(FS), rpm="179700")
    assert not (tmp_path / "rec").exists()


def test_an_hdf5_loggers_file_gives_its_rate_and_bad_ones_are_refused(tmp_path: Path
                                                                      ) -> None:
    """A plain HDF5 file (not MATLAB's): the rate from a sample interval the dataset
    holds as an attribute, the channel by its path; a truncated one, one that is no HDF5,
    and a rate attribute that is no number are refused, nothing written."""
    import h5py

    x = _signal()
    src = tmp_path / "log.hdf5"
    with h5py.File(src, "w") as f:
        f.create_dataset("daq/ai0", data=x).attrs["dt"] = 1.0 / FS
        f.create_dataset("daq/ai1", data=-x).attrs["dt"] = 1.0 / FS
    rec = _import(tmp_path, src, channel="daq/ai1", rpm="1797")
    assert np.allclose(_accel(rec), -x * 9.80665)
    assert rec.parameters()["accel_rate_hz"] == pytest.approx(FS)
    rec.close()
    bad = tmp_path / "bad.h5"
    with h5py.File(bad, "w") as f:
        f.create_dataset("acc", data=x).attrs["sample_rate"] = "fast"
    cut = tmp_path / "cut.h5"
    cut.write_bytes(src.read_bytes()[: src.stat().st_size // 2])
    fake = tmp_path / "fake.h5"
    fake.write_text("time,accel\n0,1\n")
    for path, words in ((bad, "'acc''s rate attribute 'fast' is no number"),
                        (cut, "cannot be read as hdf5"), (fake, "not an HDF5 file")):
        with pytest.raises((ImportFileError, MeasurementError), match=words):
            import_file(ImportOptions(file=str(path), output=str(tmp_path / "no"),
                                      rpm="1797"))
        assert not (tmp_path / "no").exists()


def test_the_tools_read_only_the_bearings_an_import_named(tmp_path: Path) -> None:
    from gear_sim_ros.analysis.condition import GearboxView
    from gear_sim_ros.model.bearing_catalogue import bearing

    npy = tmp_path / "x.npy"
    np.save(npy, _signal())
    rec = _import(tmp_path, npy, fs=str(FS), rpm="1797", bearing=["6203"])
    assert rec.measured_bearings() == {"1"}
    view = GearboxView.from_params(rec.parameters(), rec.measured_bearings())
    assert view.bearings[0] == {"1": bearing("6203")[1].orders()}
    assert view.bearings[1] == {}
    # a simulation names none: every bearing of the schema is its own
    assert set(GearboxView.from_params(rec.parameters()).bearings[0]) == {"1", "1b"}


@pytest.mark.parametrize(("rpm", "preset"), [("20", None), ("985", None), ("20", "industrial")])
def test_a_slow_machine_imports_at_its_own_speed(tmp_path: Path, rpm: str,
                                                 preset: str | None) -> None:
    """A 6-pole motor at 985 rpm, a slow shaft at 20: the default gear pair's model would be
    outside its regime there (omega_h < 0.05), which says nothing of a measurement."""
    npy = tmp_path / "x.npy"
    np.save(npy, _signal())
    rec = _import(tmp_path, npy, fs=str(FS), rpm=rpm, preset=preset)
    params = rec.parameters()
    assert float(params["input_speed_rpm"]) == float(rpm)
    _, speed = rec.series("/gear/shaft1_speed")
    assert np.allclose(speed, float(rpm))


def test_a_time_column_gives_the_rate_and_a_gap_in_it_is_refused(tmp_path: Path) -> None:
    """A logger's CSV (time,accel), its times rounded to the microsecond: the rate is the
    grid's, 48 000 Hz; the same file with 10 ms missing is refused, nothing written."""
    n, fs = 48000, 48000.0
    t = np.round(np.arange(n) / fs, 6)
    x = _signal(n)
    src = tmp_path / "log.csv"
    np.savetxt(src, np.c_[t, x], delimiter=",", header="time_s,accel", comments="", fmt="%.6f")
    rec = _import(tmp_path, src, channel="accel", fs="time_s", rpm="1797")
    assert float(rec.parameters()["accel_rate_hz"]) == fs
    rec.close()
    t[20000:] += 0.01
    gap = tmp_path / "gap.csv"
    np.savetxt(gap, np.c_[t, x], delimiter=",", header="time_s,accel", comments="", fmt="%.6f")
    out = tmp_path / "gap_rec"
    with pytest.raises(ImportFileError, match="not a uniform time grid"):
        import_file(ImportOptions(file=str(gap), output=str(out), channel="accel",
                                  fs="time_s", rpm="1797"))
    assert not out.exists()
    # a column of times in milliseconds, as it declares them; one in g is no time
    ms = tmp_path / "ms.csv"
    np.savetxt(ms, np.c_[np.arange(n) / fs * 1e3, x, x], delimiter=",", comments="",
               header="t [ms],accel,odd [g]", fmt="%.6f")
    (tmp_path / "ms").mkdir()
    rec = _import(tmp_path / "ms", ms, channel="accel", fs="t [ms]", rpm="1797")
    assert float(rec.parameters()["accel_rate_hz"]) == fs
    with pytest.raises(ImportFileError, match=r"'odd \[g\]' is in 'g', not a time"):
        import_file(ImportOptions(file=str(ms), output=str(out), channel="accel",
                                  fs="odd [g]", rpm="1797"))
    # a TDMS time channel of timestamps (DAQmx's), as seconds from its first
    from nptdms import ChannelObject, TdmsWriter

    stamps = np.datetime64("2026-12-23T10:00:00", "ns") + (
        np.arange(n) * (1e9 / fs)).astype("timedelta64[ns]")
    tdms = tmp_path / "t.tdms"
    with TdmsWriter(str(tdms)) as w:
        w.write_segment([ChannelObject("G", "Time", stamps), ChannelObject("G", "Accel", x)])
    (tmp_path / "td").mkdir()
    rec = _import(tmp_path / "td", tdms, channel="G/Accel", fs="G/Time", rpm="1797")
    assert float(rec.parameters()["accel_rate_hz"]) == fs


@pytest.mark.parametrize(("header", "scale"), [("time", 1.0), ("Time (s)", 1.0),
                                               ("t_ms", 1e3), ("Zeit [ms]", 1e3)])
def test_a_time_column_gives_the_rate_unasked(tmp_path: Path, header: str,
                                              scale: float) -> None:
    """A table of times and one signal: the signal is the channel and the times give the
    rate, in the unit the name states, with no --channel or --fs; --fs N overrides them."""
    x = _signal()
    src = tmp_path / "log.csv"
    np.savetxt(src, np.c_[np.arange(x.size) / FS * scale, x], delimiter=",", comments="",
               header=f"{header},accel", fmt="%.6f")
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec"), rpm="1797"))
    assert any(f"read from its column {header!r}" in n for n in got.notes)
    rec = Recording(tmp_path / "rec")
    assert float(rec.parameters()["accel_rate_hz"]) == FS
    np.testing.assert_allclose(_accel(rec) / 9.80665, x, atol=1e-6)
    rec.close()
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec2"),
                                    fs="24000", rpm="1797"))
    assert got.fs_hz == 24000.0 and not got.notes
    # times whose unit is not declared and do not make a rate: said, nothing written
    np.savetxt(src, np.c_[np.arange(x.size) / FS * 1e3, x], delimiter=",", comments="",
               header="time,accel", fmt="%.6f")
    with pytest.raises(ImportFileError, match=r"column 'time', read as times in seconds"):
        import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec3"), rpm="1797"))
    assert not (tmp_path / "rec3").exists()


def test_an_existing_recording_or_a_directory_is_refused(tmp_path: Path) -> None:
    """-o naming a recording that is there already is refused (not nested inside it), and
    a directory given as the file to import is named as one."""
    src = tmp_path / "x.npy"
    np.save(src, _signal())
    assert run_cli("import", str(src), "-o", str(tmp_path / "rec"), "--fs", "12000",
                   "--rpm", "1797").returncode == 0
    before = sorted(p.name for p in (tmp_path / "rec").iterdir())
    for out in ("rec", "rec/"):
        r = run_cli("import", str(src), "-o", str(tmp_path / out), "--fs", "12000",
                    "--rpm", "1797")
        assert r.returncode == 2 and "a recording already" in r.stderr, r.stderr
    assert sorted(p.name for p in (tmp_path / "rec").iterdir()) == before
    r = run_cli("import", str(tmp_path), "-o", str(tmp_path / "d"), "--fs", "12000",
                "--rpm", "1797")
    assert r.returncode == 2 and "a directory, not a file" in r.stderr, r.stderr
    assert not (tmp_path / "d").exists()


def test_missing_channel_lists_those_there_are(tmp_path: Path) -> None:
    src = tmp_path / "m.npz"
    np.savez(src, de=_signal(), fe=_signal())
    with pytest.raises(MeasurementError, match=r"no array 'accel'; there are: 'de', 'fe'"):
        read_channel(src, "accel")
    assert read_channel(src, "d*").name == "de"          # a pattern matching one
    with pytest.raises(MeasurementError, match=r"pattern '\?e' matches 2"):
        read_channel(src, "?e")


def test_a_matlab_struct_array_and_cell_array_are_read_element_by_element(tmp_path: Path
                                                                         ) -> None:
    import scipy.io as sio

    x = _signal()
    runs = np.empty((1, 2), dtype=[("accel", "O"), ("fs", "O")])
    runs[0, 0] = (x[:, None], FS)
    runs[0, 1] = (2 * x[:, None], FS)
    cells = np.empty((1, 2), dtype=object)
    cells[0, 0], cells[0, 1] = x, 3 * x
    src = tmp_path / "runs.mat"
    sio.savemat(src, {"rec": runs, "data": cells})
    with pytest.raises(MeasurementError, match=r"4 channels \('rec\(1\).accel', "
                                               r"'rec\(2\).accel', 'data\{1\}', 'data\{2\}'\)"):
        read_channel(src, None)
    assert np.array_equal(read_channel(src, "rec(2).accel").samples, 2 * x)
    assert np.array_equal(read_channel(src, "data{2}").samples, 3 * x)
    with pytest.raises(MeasurementError, match=r"no variable or field 'rec\(3\)'"):
        read_channel(src, "rec(3).accel")
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec"),
                                    channel="rec(2).accel", fs="rec(2).fs", rpm="1797"))
    assert np.allclose(_accel(Recording(got.output)), 2 * x * 9.80665)


@pytest.mark.parametrize("kind", ["mat", "mat73", "npz", "npy"])
def test_a_matrix_of_channels_gives_the_column_named(tmp_path: Path, kind: str) -> None:
    # a logger's matrix: accelerometers and a tacho side by side (MATLAB's N x k, which
    # HDF5 stores k x N); read whole it would interleave them
    n = 24000
    t = np.arange(n) / FS
    tacho = np.where((t * 29.95) % 1.0 < 0.25, 5.0, 0.0)
    data = np.column_stack([_signal(n, 1), _signal(n, 2), tacho])
    src = tmp_path / ("m73.mat" if kind == "mat73" else f"m.{kind}")
    name = {"mat": "data", "mat73": "rec.data", "npz": "data", "npy": ""}[kind]
    if kind == "mat":
        import scipy.io as sio

        sio.savemat(src, {"data": data, "fs": FS})
    elif kind == "mat73":
        import h5py

        with h5py.File(src, "w", userblock_size=512) as f:
            f.create_dataset("rec/data", data=data.T)
    elif kind == "npz":
        np.savez(src, data=data.T)
    else:
        np.save(src, data)
    col = (lambda k: f"{name}:{k}") if name else str
    assert np.array_equal(read_channel(src, col(1)).samples, data[:, 1])
    with pytest.raises(MeasurementError, match=r"3 channels side by side; name one with "
                                               r"--channel, .*0 \.\. .*2 \(0-based\)"):
        read_channel(src, name or None)
    with pytest.raises(MeasurementError, match="no column 3"):
        read_channel(src, col(3))
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec"),
                                    channel=col(0), tacho=col(2), fs=str(FS), ppr=1))
    assert got.tacho == "measured" and got.speed_rpm == pytest.approx(60 * 29.95, rel=1e-3)
    assert np.allclose(_accel(Recording(got.output)), data[:, 0] * 9.80665)


@pytest.mark.parametrize("kind", ["mat", "mat73", "npz"])
def test_a_number_beside_the_samples_is_no_channel(tmp_path: Path, kind: str) -> None:
    """As CWRU's files keep X105RPM beside X105_DE_time: the one signal is taken without
    --channel; two signals still ask for one, listing the signals."""
    import scipy.io as sio

    x = _signal()
    one, two = tmp_path / f"one.{kind[:3]}", tmp_path / f"two.{kind[:3]}"
    if kind == "mat":
        sio.savemat(one, {"X105_DE_time": x[:, None], "X105RPM": np.array([[1797.0]])})
        sio.savemat(two, {"de": x, "fe": x, "rpm": 1797.0})
    elif kind == "mat73":
        import h5py

        for path, names in ((one, ("rec/accel",)), (two, ("rec/de", "rec/fe"))):
            with h5py.File(path, "w") as f:
                for n in names:
                    f[n] = x[None, :]
                f["rec/fs"] = np.array([[FS]])
    else:
        np.savez(one, accel=x, fs=np.array(FS))
        np.savez(two, de=x, fe=x, fs=np.array(FS))
    got = read_channel(one, None)
    assert got.samples.size == x.size and np.allclose(got.samples, x)
    with pytest.raises(MeasurementError, match=r"2 (channel|array)s \('[^)]*'\); choose"):
        read_channel(two, None)


def test_clipped_sections_are_found_and_marked(tmp_path: Path) -> None:
    x = _signal()
    x[5000:5010] = 1.0      # the rails, beyond anything the signal reaches
    x[9000:9004] = -1.0
    assert clipped_runs(x) == [(5000, 5010), (9000, 9004)]
    # coarse samples repeat their own extremes: a quiet signal of a few ADC counts, a sine
    # written with six decimals (a calibrator's, 159.2 Hz); they are not rails ...
    counts = np.round(3.0 * np.random.default_rng(1).standard_normal(10 ** 6))
    sine = np.round(0.1 * np.sin(2 * np.pi * 159.2 * np.arange(24000) / FS), 6)
    assert np.sum(counts == counts.max()) >= 2 and np.sum(sine == sine.max()) >= 2
    assert clipped_runs(counts) == [] and clipped_runs(sine) == []
    # ... but a loud one at its ADC's rail (a full scale of thousands of counts) and the
    # sine saturated are
    z = np.random.default_rng(2).standard_normal(10 ** 6)
    loud = np.clip(np.round(3000.0 * z), -8000, 8000)
    assert len(clipped_runs(loud)) > 10
    assert len(clipped_runs(np.clip(sine, -0.09, 0.09))) > 10
    src = tmp_path / "clip.npy"
    np.save(src, x)
    rec = _import(tmp_path, src, fs=str(FS), rpm="1797")
    (cond,) = rec.conditions()
    assert cond["truth"] == "unknown" and len(cond["clipped_s"]) == 2
    assert cond["clipped_s"][0][0] == pytest.approx(5000 / FS)


def test_a_speed_column_gives_the_speed_sample_by_sample(tmp_path: Path) -> None:
    """A logger's rpm column beside the samples (a run-up, 1200 to 1800 rpm): the recorded
    speed is that column; diagnose says the lines smear over the range; a column of
    another length or a standstill in it is refused."""
    from gear_sim_ros.apps.diagnose import diagnose_recording

    n = int(6 * FS)
    rpm = 1200.0 + 100.0 * np.arange(n) / FS
    src = tmp_path / "runup.npz"
    np.savez(src, accel=_signal(n), rpm=rpm, short=rpm[:100], stop=rpm - 1200.0)
    rec = _import(tmp_path, src, fs=str(FS), channel="accel", rpm="rpm", bearing=["6205"])
    _, speed = rec.series("/gear/shaft1_speed")
    assert speed[0] == pytest.approx(1200.0, abs=1.0)
    assert speed[-1] == pytest.approx(1800.0, abs=1.0)
    rec.close()
    notes = diagnose_recording(str(tmp_path / "rec")).notes
    assert any("1200-1800 rpm" in note for note in notes), notes
    for column, message in (("short", "100 samples, the channel 72000, and the file gives it "
                                      "no rate"), ("stop", "above 0 rpm")):
        with pytest.raises(ImportFileError, match=message):
            import_file(ImportOptions(file=str(src), output=str(tmp_path / column),
                                      fs=str(FS), channel="accel", rpm=column))
        assert not (tmp_path / column).exists()


def test_a_stretch_of_the_file_is_kept(tmp_path: Path) -> None:
    """--start-s/--end-s keep the part of a file worth reading: around a NaN dropout, and
    the speed column cut alike; a span outside the file is refused."""
    n = int(6 * FS)
    x = _signal(n)
    x[100:200] = np.nan
    rpm = 1200.0 + 100.0 * np.arange(n) / FS
    src = tmp_path / "log.npz"
    np.savez(src, accel=x, rpm=rpm)
    with pytest.raises(ImportFileError, match="NaN"):
        _import(tmp_path, src, fs=str(FS), channel="accel", rpm="1500")
    rec = _import(tmp_path, src, fs=str(FS), channel="accel", rpm="rpm", start_s=2.0,
                  end_s=4.0)
    assert np.allclose(_accel(rec), x[int(2 * FS):int(4 * FS)] * 9.80665)
    _, speed = rec.series("/gear/shaft1_speed")
    assert speed[0] == pytest.approx(1400.0, abs=1.0) and speed[-1] == pytest.approx(1600.0,
                                                                                    abs=1.0)
    rec.close()
    for span, message in (((3.0, 2.0), "start < end"), ((0.0, 7.0), "holds 6.000 s")):
        with pytest.raises(ImportFileError, match=message):
            import_file(ImportOptions(file=str(src), output=str(tmp_path / "bad"), fs=str(FS),
                                      channel="accel", rpm="1500", start_s=span[0],
                                      end_s=span[1]))
    assert not (tmp_path / "bad").exists()


def test_a_dead_channel_is_refused_and_a_stuck_section_marked(tmp_path: Path) -> None:
    """A channel of one value (a disconnected sensor, the wrong column) is refused, nothing
    written; a signal that stands still for a while (a dropout) is found, reported and
    marked, as a clipped one is, also on a resampled import."""
    dead = tmp_path / "dead.npy"
    np.save(dead, np.full(24000, 0.25))
    with pytest.raises(ImportFileError, match=r"holds one value .* in all 24000 samples"):
        _import(tmp_path, dead, fs=str(FS), rpm="1797")
    assert not (tmp_path / "rec").exists()
    x = _signal()
    x[12000:12600] = x[12000]                  # 50 ms standing still
    assert flat_runs(x) == [(12000, 12600)] and flat_runs(_signal()) == []
    src = tmp_path / "stuck.npy"
    np.save(src, x)
    rec = _import(tmp_path, src, fs=str(FS), rpm="1797")
    (cond,) = rec.conditions()
    assert cond["flat_s"] == [[1.0, 1.05]] and cond["clipped_s"] == []
    rec.close()
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "half"), fs=str(FS),
                                    rpm="1797", resample_hz=6000.0))
    assert got.flat == [(1.0, 1.05)]


def test_counts_and_an_offset_are_noted_and_a_two_level_channel_refused(tmp_path: Path
                                                                        ) -> None:
    """What the samples say the user may not have meant: whole numbers (an ADC's counts
    read as g) and a DC offset (an ICP sensor's bias in volts) are noted, the samples kept
    as they are; a channel of two values (a digital or tacho channel) is refused."""
    x = _signal()
    counts = tmp_path / "counts.npy"
    np.save(counts, np.round(x * 4000.0).astype(np.int16))
    got = import_file(ImportOptions(file=str(counts), output=str(tmp_path / "c"), fs=str(FS),
                                    rpm="1797"))
    assert len(got.notes) == 1 and "whole number" in got.notes[0] and "--scale" in got.notes[0]
    got = import_file(ImportOptions(file=str(counts), output=str(tmp_path / "c2"),
                                    fs=str(FS), rpm="1797", scale=1.0 / 4000.0))
    assert got.notes == []
    bias = tmp_path / "bias.npy"
    np.save(bias, 12.0 + 0.1 * x)
    got = import_file(ImportOptions(file=str(bias), output=str(tmp_path / "b"), fs=str(FS),
                                    rpm="1797", units="V", sensitivity_mv_per_g=100.0))
    assert len(got.notes) == 1 and "DC offset" in got.notes[0]
    kept = _accel(Recording(got.output))
    assert np.allclose(kept, (12.0 + 0.1 * x) * 10.0 * 9.80665)     # nothing removed
    pulses = tmp_path / "pulses.npy"
    np.save(pulses, x > 0.0)
    with pytest.raises(ImportFileError, match=r"holds two values only \(0 and 1\).*--tacho"):
        import_file(ImportOptions(file=str(pulses), output=str(tmp_path / "p"), fs=str(FS),
                                  rpm="1797"))
    assert not (tmp_path / "p").exists()


def test_tacho_gives_the_speed_and_metadata_names_the_source(tmp_path: Path) -> None:
    n = int(4 * FS)
    t = np.arange(n) / FS
    rpm = 1500.0 + 60.0 * t               # a run-up of 60 rpm/s
    turns = np.cumsum(rpm) / (60.0 * FS)
    tach = np.where((turns * 2) % 1.0 < 0.5, 5.0, 0.0)   # 2 pulses a revolution
    speed, _ = tacho_speed(tach, FS, 2)
    mid = (t > 0.5) & (t < 3.5)
    # a square pulse's edge is known to a sample: 1/(fs dt) of the speed, 0.5 % here
    assert np.max(np.abs(speed[mid] / rpm[mid] - 1.0)) < 0.006
    src = tmp_path / "run.npz"
    np.savez(src, accel=_signal(n), tacho=tach)
    opts = ImportOptions(file=str(src), output=str(tmp_path / "run.mcap"), channel="accel",
                         fs=str(FS), tacho="tacho", ppr=2, label="outer")
    import_file(opts)
    rec = Recording(tmp_path / "run.mcap")
    _, got = rec.series("/gear/tacho")
    assert np.array_equal(got, tach)
    (cond,) = rec.conditions()
    assert cond["tacho"] == "measured" and cond["bearing_faults"][0]["type"] == "outer"
    from mcap.reader import make_reader

    with open(tmp_path / "run.mcap", "rb") as fh:
        meta = {m.name: m.metadata for m in make_reader(fh).iter_metadata()}
    custom = meta["custom_data"]
    assert custom["source_channel"] == "accel" and len(custom["source_sha256"]) == 64
    assert yaml.safe_load(custom["import_options"])["ppr"] == 2



def test_a_tacho_at_its_own_rate_is_read_on_the_channels_grid(tmp_path: Path) -> None:
    """A DAQ's tacho task at another rate than the accelerometer's (TDMS holds each
    channel's own wf_increment): its edges carried onto the channel's grid."""
    from nptdms import ChannelObject, TdmsWriter

    n, fs_t = int(4 * FS), 5000.0
    t_t = np.arange(int(4 * fs_t)) / fs_t
    tach = np.where((t_t * 29.95) % 1.0 < 0.3, 5.0, 0.0)
    src = tmp_path / "two.tdms"
    with TdmsWriter(str(src)) as w:
        w.write_segment([
            ChannelObject("G", "Accel", _signal(n), properties={"wf_increment": 1.0 / FS}),
            ChannelObject("G", "Tacho", tach, properties={"wf_increment": 1.0 / fs_t}),
            ChannelObject("G", "Short", tach[: tach.size // 2],
                          properties={"wf_increment": 1.0 / fs_t}),
            ChannelObject("G", "Speed", np.linspace(1790.0, 1800.0, 400),    # 100 Hz
                          properties={"wf_increment": 0.01, "unit_string": "rpm"})])
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "rec"),
                                    channel="G/Accel", tacho="G/Tacho", ppr=1, units="g"))
    assert got.tacho == "measured" and got.speed_rpm == pytest.approx(60 * 29.95, rel=2e-3)
    _, level = Recording(got.output).series("/gear/tacho")
    assert level.shape == (n,)
    with pytest.raises(ImportFileError, match=r"'G/Short': 2.0000 s at 5000 Hz, the channel "
                                              r"4.0000 s at 12000 Hz"):
        import_file(ImportOptions(file=str(src), output=str(tmp_path / "no"),
                                  channel="G/Accel", tacho="G/Short", units="g"))
    got = import_file(ImportOptions(file=str(src), output=str(tmp_path / "speed"),
                                    channel="G/Accel", rpm="G/Speed", units="g"))
    _, rpm = Recording(got.output).series("/gear/shaft1_speed")
    assert rpm.shape == (n,) and rpm[0] == pytest.approx(1790.0)
    assert rpm[n // 2] == pytest.approx(1795.0, abs=0.05)
    np.savez(tmp_path / "two.npz", accel=_signal(n), tacho=tach)    # no rate of its own
    with pytest.raises(ImportFileError, match="no rate of its own"):
        import_file(ImportOptions(file=str(tmp_path / "two.npz"), output=str(tmp_path / "no"),
                                  channel="accel", tacho="tacho", fs=str(FS)))


def test_resampling_keeps_the_band_drops_what_would_alias_and_keeps_the_speed(
        tmp_path: Path) -> None:
    fs, n = 48000.0, 48000 * 3
    t = np.arange(n) / fs
    # a 1 kHz line to keep and a 20 kHz one that 12 kHz would fold onto 4 kHz; a tacho of
    # one pulse a turn at 1500 rpm; a clipped run in the middle
    x = (np.sin(2 * np.pi * 1000.0 * t) + 0.5 * np.sin(2 * np.pi * 20000.0 * t)
         + 0.001 * np.random.default_rng(5).standard_normal(n))
    x[60000:60040] = 1.6
    tach = np.where((t * 25.0) % 1.0 < 0.5, 5.0, 0.0)
    src = tmp_path / "fast.npz"
    np.savez(src, accel=x, tacho=tach)
    opts = ImportOptions(file=str(src), output=str(tmp_path / "slow.mcap"), channel="accel",
                         fs=str(fs), tacho="tacho", units="m/s2", resample_hz=12000.0)
    got = import_file(opts)
    assert got.fs_hz == 12000.0 and got.samples == n // 4
    rec = Recording(tmp_path / "slow.mcap")
    _, a = rec.series("/gear/acceleration")
    assert a.shape[0] == n // 4
    spec = np.abs(np.fft.rfft(a[3000:-3000] * np.hanning(a.shape[0] - 6000)))
    f = np.fft.rfftfreq(a.shape[0] - 6000, 1 / 12000.0)
    kept = spec[np.argmin(np.abs(f - 1000.0))]
    folded = spec[np.argmin(np.abs(f - 4000.0))]
    assert folded < 1e-3 * kept                          # the 20 kHz line filtered out
    _, speed = rec.series("/gear/shaft1_speed")
    assert np.median(speed) == pytest.approx(1500.0, rel=0.005)
    assert float(rec.parameters()["accel_rate_hz"]) == 12000.0
    (cond,) = rec.conditions()
    start, end = cond["clipped_s"][0]                    # where it was, on the new grid
    assert start == pytest.approx(60000 / fs, abs=2 / 12000.0)
    assert end == pytest.approx(60040 / fs, abs=2 / 12000.0)
    # a rate with no small ratio to the file's is refused, naming both; nothing written
    bad = ImportOptions(file=str(src), output=str(tmp_path / "bad.mcap"), channel="accel",
                        fs=str(fs), rpm="1500", resample_hz=12345.6)
    with pytest.raises(ImportFileError, match=r"12345\.6 / 48000"):
        import_file(bad)
    assert not (tmp_path / "bad.mcap").exists()

def test_a_directory_recording_reads_in_rosbags(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    src = tmp_path / "m.npy"
    np.save(src, _signal())
    _import(tmp_path, src, fs=str(FS), rpm="1797")
    with AnyReader([tmp_path / "rec"]) as r:
        topics = {c.topic for c in r.connections}
        n = sum(1 for _ in r.messages())
    assert {"/gear/acceleration", "/gear/shaft1_speed", "/gear/tacho", "/gear/parameters",
            "/gear/condition", "/clock"} <= topics
    assert n == 4 * 100 + 2
    meta = yaml.safe_load((tmp_path / "rec" / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["custom_data"]["source_file"].endswith("m.npy")


def test_a_batch_imports_each_file_by_its_manifest_row(tmp_path: Path) -> None:
    """Several files at once: each row's options, a bad file reported and the rest
    imported, and two files that would write one recording refused before any is."""
    for d, seed in (("a", 1), ("b", 2)):
        (tmp_path / d).mkdir()
        np.save(tmp_path / d / "run.npy", _signal(seed=seed))
    np.save(tmp_path / "nan.npy", np.array([0.0, np.nan] * 12000))
    sources = [str(tmp_path / "a" / "run.npy"), str(tmp_path / "b" / "run.npy")]
    out = tmp_path / "out"
    p = run_cli("import", *sources, "-o", f"{out}/", "--fs", str(FS), "--rpm", "1797")
    assert p.returncode != 0 and "would both be written to" in p.stderr, p.stderr
    assert not out.exists()
    manifest = tmp_path / "m.csv"
    with open(manifest, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["file", "output", "rpm", "units", "label", "comment"])
        w.writerow([sources[0], "a_run", "1797", "g", "outer", "x"])
        w.writerow([sources[1], "b_run", "1500", "m/s2", "", "y"])
        w.writerow([str(tmp_path / "nan.npy"), "", "1797", "", "", ""])
    p = run_cli("import", "--manifest", str(manifest), "-o", str(out), "--fs", str(FS),
                "--bearing", "6205")
    assert p.returncode == 2, p.stderr
    assert "columns that are no option, not used: comment" in p.stderr, p.stderr
    assert "nan.npy" in p.stderr and "NaN" in p.stderr and "1 of 3 files" in p.stderr
    # standard error is a pipe here, no terminal: each file's line, no bar between them
    assert "\r" not in p.stderr and "file/s" not in p.stderr, p.stderr
    assert all(ln.startswith("gear_sim: ") for ln in p.stderr.splitlines()), p.stderr
    assert sorted(q.name for q in out.iterdir()) == ["a_run", "b_run"]
    a, b = Recording(out / "a_run"), Recording(out / "b_run")
    assert np.allclose(_accel(a), _signal(seed=1) * 9.80665)
    assert np.allclose(_accel(b), _signal(seed=2))          # the row's m/s2
    assert np.allclose(b.series("/gear/shaft1_speed")[1], 1500.0)
    assert a.conditions()[0]["truth"] == "outer" and b.conditions()[0]["truth"] != "outer"


def test_a_batch_draws_its_progress_bar_on_a_terminal(tmp_path: Path) -> None:
    """On a terminal (a pseudo-terminal as standard error) the batch draws its bar."""
    import fcntl
    import pty
    import struct
    import termios

    sources = []
    for k in range(2):
        sources.append(str(tmp_path / f"run{k}.npy"))
        np.save(sources[-1], _signal(seed=k))
    leader, follower = pty.openpty()
    # a terminal of 30 x 100: one of no size (a bare pty's 0 x 0) gets no bar from tqdm
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    try:
        try:
            p = subprocess.run([str(executable("gear_sim")), "import", *sources, "-o",
                                f"{tmp_path / 'out'}/", "--fs", str(FS), "--rpm", "1797"],
                               stdout=subprocess.PIPE, stderr=follower, env=ros_env(),
                               timeout=300, check=False)
        finally:
            os.close(follower)
        seen = b""
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:        # the terminal's other end closed: all of it read
                break
            if not chunk:
                break
            seen += chunk
    finally:
        os.close(leader)
    text = seen.decode(errors="replace")
    assert p.returncode == 0, text
    assert "import: 100%" in text and "2/2" in text, text
    assert text.count("gear_sim: imported ") == 2, text


def test_diagnose_refuses_a_record_too_large_for_memory_and_names_the_window(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A record the import accepted (its samples a quarter of the memory) needs many
    times that to diagnose whole: where it would take more than half the memory free,
    diagnose refuses, naming the longest --window that fits, and that window is read."""
    import gear_sim_ros.apps.diagnose as diagnose

    src = tmp_path / "long.npy"
    np.save(src, _signal(int(20 * FS)))
    rec = tmp_path / "rec"
    import_file(ImportOptions(file=str(src), output=str(rec), fs=str(FS), rpm="1797",
                              bearing=["6205"]))
    # 240 000 samples need about 61 MB; 80 MB free holds 40 MB of diagnosis, 13 s
    monkeypatch.setattr(diagnose, "available_memory", lambda: 80 * 2 ** 20)
    with pytest.raises(RecordingError, match=r"all of it, 20 s \(240000 samples.*"
                                             r"--window S \(S up to 13\)"):
        diagnose.diagnose_recording(str(rec))
    assert diagnose.diagnose_recording(str(rec), window_s=13.0).diagnosis.spectra


def test_every_tool_reads_an_imported_recording(tmp_path: Path) -> None:
    """info, envelope, indicators, report, gears and diagnose on a measurement."""
    src = tmp_path / "m.npy"
    rng = np.random.default_rng(5)
    np.save(src, 0.05 * rng.standard_normal(int(6 * FS)))
    rec = tmp_path / "rec"
    assert run_cli("import", str(src), "-o", str(rec), "--fs", str(FS), "--rpm", "1500",
                   "--bearing", "6205", "--label", "none").returncode == 0
    p = run_cli("info", str(rec))
    assert p.returncode == 0 and "[measurement]  truth none" in p.stdout, p.stdout
    assert "m.npy (SHA-256 " in p.stdout and "at 12000 Hz, read as g" in p.stdout, p.stdout
    commands = (["envelope", str(rec), "-o", str(tmp_path / "e.png")],
                ["indicators", str(rec), "-o", str(tmp_path / "i.csv")],
                ["report", str(rec), "-o", str(tmp_path / "r.png")],
                ["report", "--trend", str(rec), "-o", str(tmp_path / "t.png")],
                ["diagnose", str(rec), "--json"])
    with ThreadPoolExecutor(2) as pool:          # two at a time: the machine's two cores
        done = list(pool.map(lambda args: run_cli(*args), commands))
    for args, p in zip(commands, done, strict=True):
        assert p.returncode == 0, (args, p.stderr)
    assert "measurement, 12000 Hz, 1500.0 rpm" in done[2].stdout, done[2].stdout
    # gears: none known without --preset/--params, said so; with the gearbox, one row a gear
    p = run_cli("gears", str(rec))
    assert p.returncode != 0 and "gears are not known" in p.stderr, p.stderr
    geared = tmp_path / "geared"
    assert run_cli("import", str(src), "-o", str(geared), "--fs", str(FS), "--rpm", "1500",
                   "--preset", "industrial").returncode == 0
    p = run_cli("gears", str(geared))
    assert p.returncode == 0 and len(p.stdout.strip().splitlines()) == 3, (p.stdout, p.stderr)
    # the envelope reads the bearing the import named, not the schema's default others
    assert "bearing1_bpfo" in done[0].stdout and "bearing1b" not in done[0].stdout, done[0]
    # the label says bearing 1 is healthy; of the gears and other bearings nothing is known
    row = next(csv.DictReader(open(tmp_path / "i.csv")))
    assert [float(row[f"bearing1_{k}_ns"]) for k in FAULT_KINDS] == [0.0] * 4, row
    assert math.isnan(float(row["crack1_severity"])), row
    assert math.isnan(float(row["bearing2_outer_ns"])), row
    # no gears given: one shaft and no gear indicator, not the schema's default pair's
    rows = list(csv.DictReader(open(tmp_path / "i.csv")))
    assert {r["shaft"] for r in rows} == {"1"} and math.isnan(float(row["fm4"])), row
    assert math.isfinite(float(row["bpfo"])) and math.isfinite(float(row["raw_kurtosis"]))
    assert row["scenario_step"] == "measurement"


@pytest.mark.parametrize("label", ["", "none", "outer"])
def test_a_measurements_labels_say_only_what_is_known(label: str) -> None:
    """Truth unknown: every label NaN, none of them 0 (a real record is no evidence that
    its gears are healthy); a label: bearing 1's four kinds, the named one's size unknown."""
    opts = ImportOptions(file="m.npy", output="rec", label=label)
    cond = measurement_condition(opts, [], FS, {"1": "6205-2RS"}, "synthesized")
    got = labels_at(1.0, [cond])
    assert got["scenario_step"] == "measurement"
    known = {k: v for k, v in got.items() if k != "scenario_step" and not math.isnan(v)}
    if not label:
        assert known == {}
    elif label == "none":
        assert known == {f"bearing1_{k}_ns": 0.0 for k in FAULT_KINDS}
    else:
        assert known == {f"bearing1_{k}_ns": 0.0 for k in FAULT_KINDS if k != label}
        assert math.isnan(got["bearing1_outer_ns"])


def test_piped_into_head_exits_quietly() -> None:
    cmd = f"{executable('gear_sim')} params --markdown | head -n 2"
    p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=ros_env(),
                       check=False, timeout=120)
    assert p.returncode == 0 and len(p.stdout.splitlines()) == 2
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr


CASES = {"97": ("X097_DE_time", 48000, 1797, "none"), "105": ("X105_DE_time", 12000, 1797,
                                                              "inner"),
         "130": ("X130_DE_time", 12000, 1797, "outer"),
         "3007": ("X3007_DE_time", 12000, 1750, "ball")}


@pytest.mark.skipif(not (CWRU / "records.csv").is_file(),
                    reason="../shared/cwru is not here (the CWRU records are not shipped)")
@pytest.mark.parametrize("record", list(CASES))
def test_cwru_records_through_import_and_diagnose(tmp_path: Path, record: str) -> None:
    import json

    channel, fs, rpm, truth = CASES[record]
    out = tmp_path / f"rec{record}"
    p = run_cli("import", str(CWRU / f"{record}.mat"), "-o", str(out), "--channel", channel,
                "--fs", str(fs), "--units", "g", "--rpm", str(rpm), "--bearing", "6205")
    assert p.returncode == 0, p.stderr
    p = run_cli("diagnose", str(out), "--json", "-o", str(tmp_path / "d.png"))
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    assert got["fault"] == truth, got
    # a call stands strictly above its threshold: 97's FTF series ties its top decoy
    assert (got["score"] > got["threshold"]) == (truth != "none")
    assert (tmp_path / "d.png").stat().st_size > 10000
    if truth != "none":
        assert got["bearing"] == "1" and got["evidence"]     # the one named at import


@pytest.mark.skipif(not (CWRU / "222.mat").is_file(),
                    reason="../shared/cwru is not here (the CWRU records are not shipped)")
def test_a_real_ball_record_is_read_in_its_random_part(tmp_path: Path) -> None:
    """CWRU 222 (a 21-mil ball) holds a BPFI series in the record as it is and not in its
    random part: Smith & Randall's first method (--methods raw) calls it an inner race, the
    diagnosis, which reads the random part, its ball. An unknown method is refused."""
    import json

    out = tmp_path / "rec222"
    p = run_cli("import", str(CWRU / "222.mat"), "-o", str(out), "--channel", "X222_DE_time",
                "--fs", "12000", "--units", "g", "--rpm", "X222RPM", "--bearing", "6205")
    assert p.returncode == 0, p.stderr
    p = run_cli("diagnose", str(out), "--json", "--methods", "raw")
    assert p.returncode == 0, p.stderr
    raw = json.loads(p.stdout)
    assert raw["fault"] == "inner" and raw["method"] == "raw", raw
    assert set(raw["scores"]["inner"]) == {"raw"}
    p = run_cli("diagnose", str(out), "--json")
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    assert got["fault"] == "ball", got
    assert set(got["scores"]["inner"]) == {"drs", "cpw", "drs_kurtogram"}
    assert got["scores"]["inner"]["drs"]["score"] < got["scores"]["inner"]["drs"]["threshold"]
    p = run_cli("diagnose", str(out), "--methods", "raw,envelope")
    assert p.returncode != 0 and "--methods raw,envelope: expected some of raw, drs, cpw, " \
        "drs_kurtogram" in p.stderr, p.stderr
    assert not p.stdout


def test_diagnose_reads_a_two_stage_gearbox_with_its_slow_shaft(tmp_path: Path) -> None:
    """phm09_two_stage's output shaft turns at a fifth of its input: its bearings' lines
    all lie below the input's 1x, and the diagnosis refused every such recording ("the
    bearing's lines leave no room for the background's decoy orders") until each bearing
    was read in its own shaft's orders."""
    import json

    out = tmp_path / "phm"
    p = run_cli("simulate", "--preset", "phm09_two_stage", "--duration-s", "4", "--set",
                "bearing1_fault=outer", "--set", "bearing1_impulse_ns=0.03", "-o", str(out))
    assert p.returncode == 0, p.stderr
    p = run_cli("diagnose", str(out), "--json")
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    assert got["fault"] == "outer" and got["bearing"].split("/")[0] == "1", got
    assert {b for b in got["scores"]} == {"outer", "inner", "ball", "cage"}


def test_diagnose_names_simulated_bearing_and_tooth_faults(tmp_path: Path) -> None:
    """The industrial preset healthy, with an outer race fault, and with a missing tooth:
    simulated side by side (two cores), then diagnosed."""
    import json

    runs = {"healthy": [], "outer": ["--set", "bearing1_fault=outer", "--set",
                                     "bearing1_impulse_ns=0.1"],
            "chipped": ["--set", "chip1_tooth=3", "--set", "chip1_fraction=1.0"]}
    procs = {name: subprocess.Popen([executable("gear_sim"), "simulate", "--preset",
                                     "industrial", "--duration-s", "1.6", *extra, "-o",
                                     str(tmp_path / name)], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, env=ros_env())
             for name, extra in runs.items()}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, (name, err)

    def diagnose(name: str) -> dict[str, object]:
        p = run_cli("diagnose", str(tmp_path / name), "--json")
        assert p.returncode == 0, p.stderr
        return dict(json.loads(p.stdout))

    got = diagnose("outer")
    assert got["fault"] == "outer", got
    got = diagnose("healthy")
    assert got["fault"] == "none", got
    assert all(g["call"] == "none" for g in got["gears"]), got["gears"]   # type: ignore
    got = diagnose("chipped")                      # a missing tooth on the input pinion
    assert got["fault"] == "gear" and got["shaft"] == 1, got
    assert got["evidence"][0]["fm4"] > got["gears"][0]["kurtosis_threshold"]  # type: ignore


def test_an_imported_recording_replays_into_diagnostics_node(tmp_path: Path) -> None:
    """A measurement made a recording feeds diagnostics_node live as a gear_node stream
    does: its condition indicators read the replayed accelerometer at the recorded speed."""
    import time

    from diagnostic_msgs.msg import DiagnosticArray

    from rosutil import NodeProcess, ros_node, spin_until

    n = int(25 * FS)
    rng = np.random.default_rng(7)
    src = tmp_path / "long.npy"
    np.save(src, 0.05 * rng.standard_normal(n))
    rec = tmp_path / "long"
    assert run_cli("import", str(src), "-o", str(rec), "--fs", str(FS), "--rpm", "1500",
                   "--bearing", "6203").returncode == 0
    seen: list[dict[str, str]] = []
    shafts: set[str] = set()
    gen = ros_node("test_import_probe")
    probe = next(gen)
    try:
        probe.create_subscription(DiagnosticArray, "/diagnostics", lambda m: (seen.extend(
            {kv.key: kv.value for kv in s.values} for s in m.status
            if "shaft 1 condition" in s.name), shafts.update(
            s.name for s in m.status if " condition" in s.name)), 50)
        with NodeProcess("diagnostics_node"):
            time.sleep(2.0)
            replay = NodeProcess("gear_sim", "replay", str(rec), "--rate", "4", "--delay", "2")
            spin_until(probe, lambda: replay.proc.poll() is not None, 120, "the replay to end")
            assert replay.proc.returncode == 0, replay.proc.communicate()[1]
            spin_until(probe, lambda: any("speed_rpm" in v for v in seen), 20,
                       "a condition report")
    finally:
        next(gen, None)
    speeds = [float(v["speed_rpm"]) for v in seen if "speed_rpm" in v]
    assert speeds and abs(speeds[-1] - 1500.0) < 2.0
    # the bearing the import named, the 6203, not bearing 1b at the schema's default 6205
    named = {v[f"{n}_bearing"] for v in seen for n in ("bpfo", "bpfi", "bsf", "ftf")
             if f"{n}_bearing" in v}
    assert named == {"1"}, named
    # imported without its gearbox: one shaft, not the schema's default pair's two
    assert {n.rsplit(": ", 1)[1] for n in shafts} == {"shaft 1 condition"}, shafts



@pytest.mark.skipif(not (CWRU / "records.csv").is_file(),
                    reason="../shared/cwru is not here (the CWRU records are not shipped)")
@pytest.mark.parametrize(("record", "sections"), [("236", 4), ("237", 2), ("200", 8),
                                                  ("105", 0)])
def test_cwru_clipped_records_are_marked(tmp_path: Path, record: str, sections: int) -> None:
    """236 and 237 (clipped, says the data set) and 200 (not said) hold a rail."""
    rec = _import(tmp_path, CWRU / f"{record}.mat", channel=f"X{int(record):03d}_DE_time",
                  fs="12000", rpm="1797", bearing=["6205"])
    (cond,) = rec.conditions()
    assert len(cond["clipped_s"]) == sections
    assert cond["flat_s"] == []        # a live accelerometer never stands still


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
