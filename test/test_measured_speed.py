"""A measurement's synthesized tacho set right by its mesh line: the gears' synchronous
averages of a gearbox imported at a nominal speed 1 % off read as at its true speed."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from gear_sim_ros.analysis.mesh_speed import HeldUntilPlaced, mesh_speed
from gear_sim_ros.apps.diagnose import diagnose_recording
from gear_sim_ros.apps.gear_table import gear_rows
from gear_sim_ros.apps.importer import ImportOptions, import_file

from conftest import executable, ros_env

FS = 51200.0


def test_the_mesh_line_places_the_speed() -> None:
    rng = np.random.default_rng(4)
    t = np.arange(int(8 * FS)) / FS
    shaft = 1480.0 / 60.0
    mesh = sum(a * np.cos(2 * np.pi * h * 23 * shaft * t + h)
               for h, a in ((1, 1.0), (2, 0.5), (3, 0.3)))
    x = mesh + 2.0 * rng.standard_normal(t.size)
    got = mesh_speed(x, FS, 1500.0 / 60.0, 23)
    assert got is not None and abs(got / shaft - 1.0) < 2e-5
    assert mesh_speed(rng.standard_normal(t.size), FS, shaft, 23) is None   # no mesh line
    assert mesh_speed(x, FS, 1440.0 / 60.0, 23) is None     # the line 2.8 % away: not searched


def test_a_live_stream_is_held_until_the_mesh_line_places_the_speed() -> None:
    t = np.arange(int(3 * FS)) / FS
    x = np.cos(2 * np.pi * 23 * (1480.0 / 60.0) * t) + 0.1 * np.sin(2 * np.pi * 5.0 * t)
    hold = HeldUntilPlaced(1495.0 / 60.0, 23, seconds=2.0)
    out = []
    block = int(FS / 10)
    for i in range(0, t.size, block):
        s = slice(i, i + block)
        ready = hold.add(True, t[s], x[s]) + hold.add(False, t[s], x[s])
        out += [(k, tt.copy()) for k, tt, _ in ready]
        if t[s][-1] < 2.0 - 1.0 / FS:
            assert not out and hold.scale is None      # held
    # slower than given: its pulses come later, the times 1495/1480 of the synthesized ones
    assert hold.scale == pytest.approx(1495.0 / 1480.0, rel=2e-5)
    tacho = [tt for k, tt in out if k]
    signal = [tt for k, tt in out if not k]
    assert len(tacho) == len(signal) == t.size // block     # none lost, in order
    assert np.array_equal(np.concatenate(signal), t)
    assert np.allclose(np.concatenate(tacho), t * hold.scale)


@pytest.fixture(scope="module")
def chipped(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A chipped pinion of the industrial preset at 1480 rpm, 6 s, simulated."""
    d = tmp_path_factory.mktemp("chip")
    subprocess.run([executable("gear_sim"), "simulate", "--preset", "industrial", "--set",
                    "chip1_fraction=0.5", "--duration-s", "6", "-o", str(d / "s.npz")],
                   check=True, capture_output=True, env=ros_env(), timeout=300)
    with np.load(d / "s.npz") as z:
        assert float(np.mean(z["shaft1_speed_rpm"])) == pytest.approx(1480.0)
        np.save(d / "accel.npy", z["acceleration"])
    return d / "accel.npy"


def test_gears_read_at_the_mesh_lines_speed_not_a_nominal_one_off(chipped: Path) -> None:
    out = chipped.parent
    for rpm in ("1480", "1495"):       # the true speed, and a nameplate's 1 % off
        import_file(ImportOptions(file=str(chipped), output=str(out / rpm), fs=str(FS),
                                  units="m/s2", rpm=rpm, preset="industrial"))
    true, off = (diagnose_recording(str(out / r)).summary() for r in ("1480", "1495"))
    assert true["fault"] == "gear" and off["fault"] == "gear"
    for a, b in zip(true["gears"], off["gears"], strict=True):
        assert b["fm4"] == pytest.approx(a["fm4"], rel=0.02), (a, b)
        assert b["call"] == a["call"]
    assert [g["call"] for g in off["gears"]] == ["tooth", "none"]
    assert any("the mesh line gives, 1480.0 rpm (-1.00 % from the 1495.0 rpm" in n
               for n in off["notes"]), off["notes"]
    assert not any("mesh line" in n for n in true["notes"]), true["notes"]
    from gear_sim_ros.apps.report_measurement import measurement_report

    (run,) = measurement_report([out / "1495"], out / "r.png", 1.0)
    assert run.speed_rpm == pytest.approx(1480.0, rel=2e-4)     # the orders marked there
    notes: list[str] = []
    rows_true, rows_off = gear_rows(str(out / "1480")), gear_rows(str(out / "1495"), notes=notes)
    assert notes and "1480.0 rpm" in notes[0]
    for a, b in zip(rows_true, rows_off, strict=True):
        assert b["fm4"] == pytest.approx(a["fm4"], rel=0.05), (a, b)


def test_diagnostics_node_fed_the_replay_places_the_speed_too(chipped: Path) -> None:
    """Live as offline: diagnostics_node, fed `gear_sim replay` of the gearbox imported at
    1495 rpm (true 1480), holds the synthesized tacho until the mesh line places the
    speed, and its windows read the shafts at 1480 rpm, not at the speed given."""
    import time

    from diagnostic_msgs.msg import DiagnosticArray

    from rosutil import NodeProcess, ros_node, spin_until

    rec = chipped.parent / "live1495"
    import_file(ImportOptions(file=str(chipped), output=str(rec), fs=str(FS), units="m/s2",
                              rpm="1495", preset="industrial", resample_hz=25600.0))
    speeds: dict[str, list[float]] = {}
    gen = ros_node("test_measured_speed_probe")
    probe = next(gen)
    try:
        probe.create_subscription(DiagnosticArray, "/diagnostics", lambda m: [
            speeds.setdefault(s.name.rsplit(": ", 1)[1], []).append(float(kv.value))
            for s in m.status if " condition" in s.name
            for kv in s.values if kv.key == "speed_rpm"], 50)
        with NodeProcess("diagnostics_node"):
            time.sleep(2.0)
            replay = NodeProcess("gear_sim", "replay", str(rec), "--rate", "2", "--delay", "2")
            spin_until(probe, lambda: replay.proc.poll() is not None, 120, "the replay to end")
            assert replay.proc.returncode == 0, replay.proc.communicate()[1]
            spin_until(probe, lambda: len(speeds.get("shaft 1 condition", [])) >= 3, 20,
                       "condition reports of shaft 1")
    finally:
        next(gen, None)
    shaft1 = speeds["shaft 1 condition"]
    assert all(abs(v / 1480.0 - 1.0) < 5e-4 for v in shaft1), shaft1
