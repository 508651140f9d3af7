"""Report and sweep: the plotted data are the computed data, labelled with units."""

from __future__ import annotations

import csv
import json
import socket
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pytest

from gear_sim_ros.apps.report import figure, load_run
from gear_sim_ros.apps.sweep import SweepSpec, run_sweep

from conftest import run_cli

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    out = []
    for ra in ("0.8", "12.5"):
        path = tmp_path_factory.mktemp("rec") / f"ra_{ra.replace('.', '_')}"
        res = run_cli("simulate", "--set", f"ra1={ra}", "--set", f"ra2={ra}", "--duration",
                      "12000", "--settle", "100", "-o", str(path))
        assert res.returncode == 0, res.stderr
        out.append(path)
    return out


def test_report_panels_plot_the_analysed_data_with_units(recordings: list[Path]) -> None:
    runs = [load_run(p) for p in recordings]
    fig = figure(runs)
    axes = np.array(fig.axes).reshape(6, 2)
    for c, run in enumerate(runs):
        hist, phase, poinc, spec, casing, casing_spec = axes[:, c]
        t, a = run.casing["acceleration"]
        assert t[0] >= run.time_s[0] and t[-1] <= run.time_s[-1]
        shown = casing.lines[0].get_ydata()
        np.testing.assert_array_equal(shown, a[t >= t[-1] - 60 / run.params["input_speed_rpm"]])
        assert run.casing_spectrum is not None
        np.testing.assert_array_equal(casing_spec.lines[0].get_ydata(),
                                      run.casing_spectrum.amplitude)
        assert "m/s^2" in casing.get_ylabel() and "m/s^2" in casing_spec.get_ylabel()
        assert "[s]" in casing.get_xlabel() and "[Hz]" in casing_spec.get_xlabel()
        assert not casing.patches and "no tooth fault" in casing.get_title()
        np.testing.assert_array_equal(phase.lines[0].get_xdata(), run.signals["p"])
        np.testing.assert_array_equal(phase.lines[0].get_ydata(), run.signals["velocity"])
        np.testing.assert_array_equal(poinc.lines[0].get_xdata(), run.analysis.section.p)
        np.testing.assert_array_equal(spec.lines[0].get_ydata(), run.analysis.spectrum.amplitude)
        shown = hist.lines[0].get_ydata()
        np.testing.assert_array_equal(shown, run.signals["p"][-len(shown):])
        for ax in (hist, phase, poinc, spec):
            assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
        assert run.params["ra1"] == float(recordings[c].name[3:].replace("_", "."))
        assert run.analysis.diagnosis.regime in hist.get_title(loc="left")
    assert runs[0].analysis.diagnosis.contact_state == "no impact"
    assert runs[1].analysis.diagnosis.contact_state == "double-sided impacts"


def test_report_shades_the_cracked_tooth_where_the_crack_changes_the_casing(
        tmp_path: Path) -> None:
    """The casing row: tooth 5 of gear 1 is shaded once per revolution where it meshes,
    and what the crack changes in the acceleration (against the same run healthy, same
    noise seed) is largest in that band or the ringing just after it."""
    runs = []
    for name, sets in (("crack", ["crack1_tooth=5", "crack1_severity=0.4"]), ("healthy", [])):
        path = tmp_path / f"{name}.mcap"
        args = [a for s in sets for a in ("--set", s)]
        res = run_cli("simulate", *args, "--duration-s", "0.5", "-o", str(path))
        assert res.returncode == 0, res.stderr
        runs.append(load_run(path))
    fig = figure(runs)
    casing = fig.axes[8]                        # row 5, first column (axes are row-major)
    spans = list(casing.patches)
    assert len(spans) == 1                      # one revolution shown, one cracked tooth
    assert "crack gear 1 tooth 5 (severity 0.4)" in casing.get_title()
    lo, hi = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
    t1, angle = runs[0].casing["shaft1_angle"]
    tooth = np.floor(angle * 16 / (2 * np.pi)) % 16
    inside = (t1 >= lo) & (t1 <= hi)
    assert set(tooth[inside]) == {5}            # the band is that tooth's time in mesh
    healthy = fig.axes[9]
    assert not healthy.patches and "no tooth fault" in healthy.get_title()
    t = casing.lines[0].get_xdata()
    np.testing.assert_array_equal(t, healthy.lines[0].get_xdata())
    change = np.abs(casing.lines[0].get_ydata() - healthy.lines[0].get_ydata())
    assert lo <= t[np.argmax(change)] <= hi + (hi - lo)   # the band lasts one mesh period


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_report_command_writes_each_format(recordings: list[Path], tmp_path: Path,
                                           suffix: str) -> None:
    out = tmp_path / f"report{suffix}"
    res = run_cli("report", *map(str, recordings), "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert out.stat().st_size > 1000
    assert "period-1" in res.stdout and "double-sided impacts" in res.stdout


def test_report_bad_input_is_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"nope")
    for args, words in ((["report", str(bad), "-o", str(tmp_path / "r.png")], "not an MCAP"),
                        (["report", str(tmp_path / "none"), "-o", str(tmp_path / "r.png")],
                         "no such recording"),
                        (["report", str(bad), "-o", str(tmp_path / "r.gif")], "unknown figure")):
        res = run_cli(*args)
        assert res.returncode == 2 and words in res.stderr and "Traceback" not in res.stderr


def test_sweep_csv_matches_single_simulate_runs(tmp_path: Path) -> None:
    out = tmp_path / "sweep.png"
    res = run_cli("sweep", "zeta=0.05:0.15:0.05", "--set", "ra1=1.6", "--mode", "independent",
                  "--duration", "400", "--settle", "200", "--jobs", "2", "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert out.exists() and (tmp_path / "sweep_poincare.csv").exists()
    rows = list(csv.DictReader(open(tmp_path / "sweep.csv")))
    assert [float(r["zeta"]) for r in rows] == pytest.approx([0.05, 0.10, 0.15])
    for r in rows:
        single = run_cli("simulate", "--set", "ra1=1.6", "--set", f"zeta={r['zeta']}",
                         "--duration", "400", "--settle", "200")
        summary = json.loads(single.stdout)
        for key in ("p_peak_to_peak", "p_mean", "p_max", "p_min", "p_rms", "dynamic_factor",
                    "contact_loss_fraction", "backside_contact_fraction"):
            assert float(r[key]) == summary[key], key


def test_continuation_sweeps_up_and_down_and_starts_from_rest() -> None:
    sweep = SweepSpec.parse("omega_h=0.8:1.0:0.1", {}, 300.0, 150.0)
    res = run_sweep(sweep, "continuation", jobs=1)
    up, down = res.direction("up"), res.direction("down")
    assert [p.value for p in up] == [p.value for p in down] == list(sweep.values)
    fresh = run_sweep(SweepSpec.parse("omega_h=0.8:0.8:0.1", {}, 300.0, 150.0),
                      "independent", jobs=1).points[0]
    assert up[0].p_peak_to_peak == fresh.p_peak_to_peak       # the first point is from rest
    top = run_sweep(SweepSpec.parse("omega_h=1.0:1.0:0.1", {}, 300.0, 150.0), "independent",
                    jobs=1).points[0]
    assert down[-1].p_peak_to_peak == top.p_peak_to_peak      # the down sweep starts from rest
    assert up[1].p_peak_to_peak != run_sweep(
        SweepSpec.parse("omega_h=0.9:0.9:0.1", {}, 300.0, 150.0), "independent",
        jobs=1).points[0].p_peak_to_peak                        # later ones continue


def test_sweep_plot_holds_the_points(tmp_path: Path) -> None:
    from gear_sim_ros.apps.sweep import plot

    sweep = SweepSpec.parse("ra1=0:4:2", {}, 300.0, 150.0)
    res = run_sweep(sweep, "continuation", jobs=1)
    fig = plot(res, tmp_path / "s.svg")
    rms_ax = fig.axes[0]
    np.testing.assert_array_equal(rms_ax.lines[0].get_ydata(), [p.p_rms for p in
                                                                res.direction("up")])
    assert rms_ax.get_xlabel() == "ra1 [um]"
    bif = fig.axes[3].lines[0]
    assert len(bif.get_ydata()) == sum(len(p.poincare_p) for p in res.direction("up"))


@pytest.mark.parametrize("bad, words", [
    ("omega_h=1:0.5:0.1", "gives no points"), ("omega_h=0.2:9:0.1", "out of range"),
    ("nope=0:1:0.1", "unknown parameter"), ("omega_h=0:1", "NAME=START:STOP:STEP"),
    ("publish_clock=0:1:1", "cannot be swept"), ("omega_h=0.5:1:0", "non-zero STEP")])
def test_bad_sweep_is_a_clear_error(bad: str, words: str, tmp_path: Path) -> None:
    res = run_cli("sweep", bad, "-o", str(tmp_path / "x.png"))
    assert res.returncode == 2 and words in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "x.png").exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_dask_cluster_gives_the_same_results_as_local() -> None:
    from dask.distributed import LocalCluster

    sweep = SweepSpec.parse("omega_h=0.7:1.0:0.1", {"ra1": 1.6}, 300.0, 150.0)
    local = run_sweep(sweep, "independent", jobs=1)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      scheduler_port=_free_port(), dashboard_address=None) as cluster:
        remote = run_sweep(sweep, "independent", scheduler=cluster.scheduler_address)
        chained = run_sweep(sweep, "continuation", scheduler=cluster.scheduler_address)
    assert remote.points == local.points
    assert chained.points == run_sweep(sweep, "continuation", jobs=1).points


def _live_change_recording(path: Path, blocks_after: int, late_ns: int = 0,
                           condition: bool = False) -> list[Any]:
    """A recording as gear_node makes one with a live change: 2 s at the defaults, then
    ``blocks_after`` blocks at Ra = 12.5 um (same state), the change's parameter message
    logged ``late_ns`` after its first sample and, with ``condition``, the gear/condition
    message gear_node publishes with it. Returns the blocks."""
    import yaml

    from gear_sim_ros.io.bag_writer import BagWriter
    from gear_sim_ros.io.offline import (
        CLOCK,
        FLOAT64_MULTI_ARRAY,
        STORE,
        STRING,
        block_cdr,
        parameters_cdr,
    )
    from gear_sim_ros.model.integrator import StreamingIntegrator

    integ = StreamingIntegrator()
    first_params = dict(integ.params)
    blocks = [integ.step(400) for _ in range(100)]          # 2 s at the defaults
    integ.set_params({"ra1": 12.5, "ra2": 12.5})
    blocks += [integ.step(400) for _ in range(blocks_after)]  # rougher, same state
    with BagWriter(path) as bag:
        for key in ("p", "velocity", "mesh_force", "backlash"):
            bag.add_topic(f"/gear/{key}", FLOAT64_MULTI_ARRAY)
        bag.add_topic("/gear/parameters", STRING)
        if condition:
            bag.add_topic("/gear/condition", STRING)
        bag.add_topic("/clock", CLOCK)
        bag.write("/gear/parameters", parameters_cdr(first_params), 0)
        for i, blk in enumerate(blocks):
            if i == 100:
                at = 2_000_000_000 + late_ns
                bag.write("/gear/parameters", parameters_cdr(integ.params), at)
                if condition:
                    text = yaml.safe_dump({"time_s": 2.0, "faults": [], "wear": {}})
                    bag.write("/gear/condition", bytes(STORE.serialize_cdr(
                        STORE.types[STRING](data=text), STRING)), at)
            for key in ("p", "velocity", "mesh_force", "backlash"):
                bag.write(f"/gear/{key}", block_cdr(blk.time_s, getattr(blk, key)),
                          round(float(blk.time_s[0]) * 1e9))
    return blocks


def test_report_segments_follow_live_parameter_changes(tmp_path: Path) -> None:
    from gear_sim_ros.analysis.diagnosis import analyse
    from gear_sim_ros.apps.report import load_segments
    from gear_sim_ros.model.integrator import Block

    path = tmp_path / "live_change"
    blocks = _live_change_recording(path, 100)
    runs = load_segments(path, window_s=1.0)
    assert [r.params["ra1"] for r in runs] == [0.8, 12.5]
    whole = Block.concatenate(blocks)
    for run, (lo, hi) in zip(runs, ((20000, 40000), (60000, 80000)), strict=True):
        np.testing.assert_array_equal(run.time_s, whole.time_s[lo:hi])
        ref = analyse(whole.time_s[lo:hi], whole.p[lo:hi], whole.velocity[lo:hi],
                      whole.mesh_force[lo:hi], whole.backlash[lo:hi], sample_rate_hz=20000.0,
                      natural_frequency_hz=1000.0, omega_h=0.85, fm=0.2)
        assert run.analysis.diagnosis == ref.diagnosis
    assert runs[0].analysis.diagnosis.contact_state == "no impact"
    assert runs[1].analysis.diagnosis.contact_state == "double-sided impacts"


def test_report_segments_start_where_the_condition_says_not_where_the_log_times_do(
        tmp_path: Path) -> None:
    """Live, a parameter message is logged some milliseconds off the samples it starts
    from; the window before a change must still hold none of the change's samples. The
    gear/condition message published with it carries the exact simulation time."""
    from gear_sim_ros.apps.report import load_segments
    from gear_sim_ros.model.integrator import Block

    path = tmp_path / "late_log"
    blocks = _live_change_recording(path, 60, late_ns=30_000_000,   # logged 30 ms late
                                    condition=True)
    runs = load_segments(path, window_s=1.0)
    whole = Block.concatenate(blocks)
    assert [r.params["ra1"] for r in runs] == [0.8, 12.5]
    np.testing.assert_array_equal(runs[0].time_s, whole.time_s[20000:40000])
    assert runs[0].analysis.diagnosis.contact_state == "no impact"
    assert runs[1].time_s[0] >= 2.0
