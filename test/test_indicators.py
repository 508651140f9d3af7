"""Synchronous averaging and the condition indicators, against their definitions.

Synthetic signals with known answers (Lebold et al. 2000's formulas worked by hand),
then the streaming extractor on signals whose tacho is a sampled square wave, as
the simulator's is.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.ndimage import map_coordinates

from gear_sim_ros.analysis import indicators as ind
from gear_sim_ros.analysis.condition import (
    SPLINE_PULSES,
    GearboxView,
    IndicatorSettings,
    IndicatorStream,
    exceeded,
)
from gear_sim_ros.analysis.tsa import OrderBands, decompose, rising_edges, sample_at
from gear_sim_ros.errors import GearSimError

from conftest import run_cli

N = 1024
Z = 16
THETA = np.arange(N) / N


def mesh_harmonics(amplitudes: tuple[float, ...] = (1.0, 0.5, 0.25)) -> np.ndarray:
    return sum(a * np.cos(2 * np.pi * (k + 1) * Z * THETA + 0.3 * k)
               for k, a in enumerate(amplitudes))


def test_sample_at_is_scipys_cubic_spline_interpolant() -> None:
    x = np.random.default_rng(0).normal(size=500)
    u = np.linspace(-0.9, 499.9, 2000)
    ref = map_coordinates(x, [u], order=3, mode="mirror")
    assert np.max(np.abs(sample_at(0.0, 1.0, x, u) - ref)) < 1e-12


def test_rising_edges_of_a_sampled_square_wave_are_within_one_sample() -> None:
    fs, f = 20000.0, 53.3
    t = np.arange(40000) / fs
    level = np.where((t * f) % 1.0 < 0.5, 5.0, 0.0)
    edges = rising_edges(t, level, 2.5)
    truth = np.arange(1, edges.size + 1) / f
    assert edges.size == int(t[-1] * f)
    assert np.max(np.abs(edges - truth)) <= 1.0 / fs


def test_gaussian_difference_signal_gives_fm4_of_three() -> None:
    rng = np.random.default_rng(1)
    fm4 = []
    for _ in range(40):
        x = mesh_harmonics() + rng.normal(0, 0.2, N)
        fm4.append(ind.one_record(decompose(x, OrderBands(Z)), Z)["fm4"])
    assert np.mean(fm4) == pytest.approx(3.0, abs=0.06)   # sd of one estimate ~ sqrt(24/N)


def test_impulse_raises_fm4_and_m6a_as_the_formulas_predict() -> None:
    """One impulse of size A per revolution on the mesh harmonics: the difference
    signal is the impulse less its mean and its regular orders (worked out here as
    explicit cosines), and FM4, M6A follow from Lebold's sums."""
    a, i0 = 3.0, 300
    x = mesh_harmonics()
    x[i0] += a
    bands = OrderBands(Z, shaft_orders=3, sidebands=1)
    got = ind.one_record(decompose(x, bands), Z)
    regular = [k for k in range(1, N // 2 + 1) if k <= 3 or k % Z in (0, 1, Z - 1)]
    n = np.arange(N)
    d = a * ((n == i0) - 1.0 / N) - sum(   # order N/2 (a mesh harmonic here) counts once
        ((1.0 if k == N // 2 else 2.0) * a / N) * np.cos(2 * np.pi * k * (n - i0) / N)
        for k in regular)
    dev = d - d.mean()
    s2 = np.sum(dev ** 2)
    assert got["fm4"] == pytest.approx(N * np.sum(dev ** 4) / s2 ** 2, rel=1e-9)
    assert got["m6a"] == pytest.approx(N ** 2 * np.sum(dev ** 6) / s2 ** 3, rel=1e-9)
    assert got["m8a"] == pytest.approx(N ** 3 * np.sum(dev ** 8) / s2 ** 4, rel=1e-9)
    assert got["fm4"] > 100          # an impulse is far from Gaussian (FM4 3)
    healthy = ind.one_record(decompose(mesh_harmonics(), bands), Z)
    assert math.isnan(healthy["fm4"]) or healthy["fm4"] < got["fm4"]


def test_sideband_energy_ratio_and_fm0_from_known_amplitudes() -> None:
    side = {1: 0.1, 2: 0.05, 3: 0.02}
    x = 2.0 * np.cos(2 * np.pi * Z * THETA) + 0.5 * np.cos(2 * np.pi * 2 * Z * THETA)
    for j, amp in side.items():
        x += amp * np.cos(2 * np.pi * (Z + j) * THETA) + amp * np.cos(2 * np.pi * (Z - j) * THETA)
    dec = decompose(x, OrderBands(Z))
    assert ind.sideband_ratio(dec, Z, 6) == pytest.approx(2 * sum(side.values()) / 2.0,
                                                          rel=1e-12)
    assert ind.fm0(dec, Z) == pytest.approx(np.ptp(x) / 2.5, rel=1e-12)


def test_regular_residual_and_difference_split_the_orders_as_documented() -> None:
    x = (np.cos(2 * np.pi * 2 * THETA) + np.cos(2 * np.pi * Z * THETA)
         + 0.3 * np.cos(2 * np.pi * (Z + 1) * THETA) + 0.1 * np.cos(2 * np.pi * 7 * THETA))
    dec = decompose(x, OrderBands(Z, shaft_orders=3, sidebands=1))
    assert np.allclose(dec.regular, x - 0.1 * np.cos(2 * np.pi * 7 * THETA), atol=1e-12)
    assert np.allclose(dec.difference, 0.1 * np.cos(2 * np.pi * 7 * THETA), atol=1e-12)
    assert np.allclose(dec.residual, 0.3 * np.cos(2 * np.pi * (Z + 1) * THETA)
                       + 0.1 * np.cos(2 * np.pi * 7 * THETA), atol=1e-12)
    assert ind.one_record(dec, Z)["er"] == pytest.approx(
        0.1 / math.sqrt(1 + 1 + 0.09), rel=1e-9)


def test_na4_uses_the_baseline_variance() -> None:
    r = np.random.default_rng(2).normal(0, 1.0, 100000)
    assert ind.normalised_moment(r, 4) == pytest.approx(3.0, abs=0.1)
    assert ind.normalised_moment(2 * r, 4, variance=float(np.var(r))) == pytest.approx(48, rel=0.05)


# -- the streaming extractor on synthetic tacho and signal -----------------------------


def synthetic(seconds: float, rpm: tuple[float, float], orders: dict[int, float],
              noise: float = 0.0, fs: float = 20000.0, accel_fs: float = 51200.0,
              seed: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A 1-ppr tacho on shaft 1 and a signal of shaft-1 orders, the speed ramping
    linearly from rpm[0] to rpm[1]: angle(t) = f0 t + (f1 - f0) t^2 / (2 T) revs."""
    f0, f1 = rpm[0] / 60, rpm[1] / 60

    def revs(t: np.ndarray) -> np.ndarray:
        return f0 * t + (f1 - f0) * t * t / (2 * seconds)

    t = np.arange(int(seconds * fs)) / fs
    tacho = np.where(revs(t) % 1.0 < 0.5, 5.0, 0.0)
    ta = np.arange(int(seconds * accel_fs)) / accel_fs
    x = sum(a * np.sin(2 * np.pi * k * revs(ta)) for k, a in orders.items())
    x = x + np.random.default_rng(seed).normal(0, noise, ta.size) if noise else x
    return t, tacho, ta, np.asarray(x)


def run_stream(data: tuple, settings: IndicatorSettings, block: int = 997,
               latest: bool = False) -> list:
    t, tacho, ta, x = data
    s = IndicatorStream(settings, GearboxView((Z, 24)))
    out = []
    ratio = ta.size / t.size
    for i in range(0, t.size, block):
        s.add_tacho(t[i:i + block], tacho[i:i + block])
        j0, j1 = round(i * ratio), round(min(i + block, t.size) * ratio)
        s.add_signal(ta[j0:j1], x[j0:j1])
        out += s.latest() if latest else s.windows()
    return out


def test_synchronous_average_keeps_the_component_and_cuts_noise_by_root_n() -> None:
    """An integer-order component plus non-synchronous noise: the average keeps the
    component and the noise falls by sqrt(revolutions)."""
    sigma = 1.0
    for m in (4, 16):
        settings = IndicatorSettings(points=256, revolutions=m)
        data = synthetic(6.0, (3000, 3000), {5: 0.5}, noise=sigma)
        rows = [w for w in run_stream(data, settings) if w.shaft == 1]
        # 299 rising edges (angle 0 is the first): 298 revolutions, of which a window
        # needs SPLINE_PULSES beyond its end
        assert len(rows) == (298 - SPLINE_PULSES) // m
        amp, left = [], []
        for w in rows:
            fit = 0.5 * np.sin(2 * np.pi * 5 * np.arange(256) / 256)
            coeff = 2 * np.mean(w.average * np.sin(2 * np.pi * 5 * np.arange(256) / 256))
            amp.append(coeff)
            left.append(np.std(w.average - fit))
        assert np.mean(amp) == pytest.approx(0.5, rel=0.03)
        # noise in the band the 256 points hold: the 51.2 kHz white noise is first
        # interpolated onto 256 points per revolution (50 Hz -> 12.8 kHz, no filter).
        expected = sigma / math.sqrt(m)
        assert np.median(left) == pytest.approx(expected, rel=0.15)


def test_speed_ramp_is_resampled_by_angle() -> None:
    """2400 -> 3600 rpm in 4 s: each revolution a different length, the order-20
    component stays whole in the average (time averaging would smear it away)."""
    data = synthetic(4.0, (2400, 3600), {20: 1.0})
    rows = [w for w in run_stream(data, IndicatorSettings(points=512, revolutions=10))
            if w.shaft == 1]
    assert rows[0].speed_rpm < 2700 and rows[-1].speed_rpm > 3300
    for w in rows:
        spec = np.fft.rfft(w.average) * 2 / 512
        # order 20 whole, its phase within the 1-ppr tacho's quantisation: an edge is
        # known to +-25 us at 20 kHz (sd 7e-4 rev at 50 Hz, 0.09 rad at order 20), about
        # 0.03 rad over 10 revolutions; 0.12 is four of those
        assert abs(spec[20]) == pytest.approx(1.0, abs=0.01)
        assert abs(np.angle(spec[20] / -1j)) < 0.12
        assert np.sum(np.abs(spec) ** 2) - abs(spec[20]) ** 2 < 1e-3


def test_windows_do_not_depend_on_how_the_stream_is_cut() -> None:
    data = synthetic(2.0, (3000, 3300), {16: 1.0, 3: 0.2}, noise=0.1)
    settings = IndicatorSettings(points=256, revolutions=5)
    a = sorted(run_stream(data, settings, block=400), key=lambda w: (w.shaft, w.time_s))
    b = sorted(run_stream(data, settings, block=1733), key=lambda w: (w.shaft, w.time_s))
    assert [w.shaft for w in a] == [w.shaft for w in b] and len(a) > 10
    for wa, wb in zip(a, b, strict=True):
        assert wa.time_s == pytest.approx(wb.time_s, abs=1e-12)
        assert np.allclose(wa.average, wb.average, atol=1e-9)
        assert wa.values == pytest.approx(wb.values, rel=1e-9, nan_ok=True)


def test_second_shaft_revolutions_follow_the_tooth_ratio() -> None:
    """Shaft 2 (24 teeth) turns 16/24 as fast: its windows are 1.5 times as long and its
    average holds shaft 1's order 3 as order 4.5, which averages away."""
    data = synthetic(3.0, (3000, 3000), {3: 1.0})
    rows = run_stream(data, IndicatorSettings(points=256, revolutions=5))
    s1 = [w for w in rows if w.shaft == 1]
    s2 = [w for w in rows if w.shaft == 2]
    assert s1[0].speed_rpm == pytest.approx(3000, rel=1e-3)
    assert s2[0].speed_rpm == pytest.approx(2000, rel=1e-3)
    assert np.std(s1[0].average) == pytest.approx(1 / math.sqrt(2), rel=0.01)
    assert np.std(s2[0].average) < 0.3


def test_live_latest_window_and_a_lost_block() -> None:
    t, tacho, ta, x = synthetic(2.0, (3000, 3000), {16: 1.0})
    s = IndicatorStream(IndicatorSettings(points=256, revolutions=5), GearboxView((Z, Z)))
    s.add_tacho(t[:20000], tacho[:20000])
    s.add_signal(ta[:51200], x[:51200])
    got = s.latest()
    assert {w.shaft for w in got} == {1, 2}
    assert got[0].time_s <= 1.0 and got[0].time_s > 1.0 - 0.03
    s.add_tacho(t[25000:], tacho[25000:])      # 0.25 s of tacho lost: the count restarts
    assert s.restarts == 1


def test_thresholds_from_the_baseline_and_user_overrides() -> None:
    data = synthetic(4.0, (3000, 3000), {16: 1.0, 17: 0.05}, noise=0.005)
    s = IndicatorStream(IndicatorSettings(points=256, revolutions=5, baseline_s=3.0),
                        GearboxView((Z, Z)))
    t, tacho, ta, x = data
    s.add_tacho(t, tacho)
    s.add_signal(ta, x)
    rows = s.windows()
    assert any(w.baseline for w in rows) and not rows[-1].baseline
    limits = s.thresholds(1, 5.0, 10.0, {"ser": (0.01, 0.02)})
    assert limits["ser"] == (0.01, 0.02)
    ser = [w.values["ser"] for w in rows if w.baseline and w.shaft == 1]
    assert limits["fm4"][0] > limits["fm4"][1] - 1e9 and limits["er"][0] < limits["er"][1]
    assert np.mean(ser) == pytest.approx(0.05, rel=0.2)
    level, names = exceeded(rows[-1].values, limits)
    assert level == 2 and names[0] == "ser"


def test_too_few_points_for_the_mesh_order_is_refused() -> None:
    with pytest.raises(GearSimError, match=r"tsa_points = 24 .* more than 32"):
        IndicatorStream(IndicatorSettings(points=24), GearboxView((Z, Z)))


# -- gear_sim indicators and report --trend on a recording ------------------------------

CRACK = """seed: 1
initial: {configure_by: physical}
events:
  - {at_s: 1.5, set: {crack1_tooth: 5, crack1_severity: 0.3}, label: crack}
"""


@pytest.fixture(scope="module")
def cracked(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("crack")
    (d / "crack.yaml").write_text(CRACK)
    res = run_cli("simulate", "--scenario", str(d / "crack.yaml"), "--duration-s", "3",
                  "-o", str(d / "crack.mcap"))
    assert res.returncode == 0, res.stderr
    return d / "crack.mcap"


def test_indicators_csv_has_the_named_columns_and_the_ground_truth(cracked: Path,
                                                                    tmp_path: Path) -> None:
    out = tmp_path / "ind.csv"
    res = run_cli("indicators", str(cracked), "--signal", "acceleration", "-o", str(out),
                  "--set", "indicator_baseline_s=1")
    assert res.returncode == 0, res.stderr
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    for name in ("time_s", "shaft", "rms", "kurtosis", "crest_factor", "fm0", "fm4", "m6a",
                 "m8a", "na4", "nb4", "er", "ser", "crack1_severity", "scenario_step"):
        assert name in rows[0]
    assert {r["shaft"] for r in rows} == {"1", "2"}
    s1 = [r for r in rows if r["shaft"] == "1"]
    before = [float(r["ser"]) for r in s1 if float(r["crack1_severity"]) == 0]
    after = [float(r["ser"]) for r in s1 if float(r["crack1_severity"]) == 0.3
             and float(r["start_s"]) > 1.5]
    assert before and after and min(after) > 5 * max(before)   # the crack's sidebands
    t = [float(r["time_s"]) for r in s1]
    assert t == sorted(t) and t[-1] > 2.7
    res_p = run_cli("indicators", str(cracked), "--signal", "p")
    assert res_p.returncode == 0, res_p.stderr
    assert res_p.stdout.splitlines()[0].startswith("time_s,shaft,")


def test_trend_report_draws_a_figure(cracked: Path, tmp_path: Path) -> None:
    out = tmp_path / "trend.png"
    res = run_cli("report", "--trend", str(cracked), "-o", str(out))
    assert res.returncode == 0, res.stderr
    assert out.stat().st_size > 20000 and out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(("args", "words"), [
    (["--set", "ra1=2"], ["ra1", "not an analysis parameter"]),
    (["--set", "tsa_points=8"], ["tsa_points", "out of range"]),
    (["-o", "out.txt"], [".csv"]),
])
def test_bad_indicator_requests_are_refused(cracked: Path, args: list[str],
                                            words: list[str]) -> None:
    res = run_cli("indicators", str(cracked), *args)
    assert res.returncode == 2
    for w in words:
        assert w in res.stderr


def test_equal_tooth_counts_give_shaft_two_the_windows_it_would_compute() -> None:
    """16/16 teeth: shaft 2 is not recomputed; its rows equal a full computation of it."""
    data = synthetic(2.0, (3000, 3200), {16: 1.0, 5: 0.1}, noise=0.05)
    settings = IndicatorSettings(points=256, revolutions=5, baseline_s=0.5)
    twin = IndicatorStream(settings, GearboxView((Z, Z)))
    full = IndicatorStream(settings, GearboxView((Z, Z)))
    full.twins = False
    full.ensembles = {1: type(full.ensembles[1])(), 2: type(full.ensembles[1])()}
    for s in (twin, full):
        s.add_tacho(data[0], data[1])
        s.add_signal(data[2], data[3])
    a = sorted(twin.windows(), key=lambda w: (w.shaft, w.time_s))
    b = sorted(full.windows(), key=lambda w: (w.shaft, w.time_s))
    assert [w.shaft for w in a] == [w.shaft for w in b] and {w.shaft for w in a} == {1, 2}
    for wa, wb in zip(a, b, strict=True):
        assert wa.values == pytest.approx(wb.values, rel=1e-12, nan_ok=True)
    ta, tb = twin.thresholds(2, 5, 10), full.thresholds(2, 5, 10)
    for name, limits in ta.items():
        assert limits == pytest.approx(tb[name], rel=1e-12, nan_ok=True)


def test_equal_tooth_counts_with_different_bearings_read_each_bearing() -> None:
    """16/16 teeth but another bearing on shaft 2: shaft 2's bearing indicators are read at
    its own defect orders, not copied from shaft 1."""
    from gear_sim_ros.model.schema import resolve

    data = synthetic(2.0, (3000, 3200), {16: 1.0, 5: 0.1}, noise=0.05)
    settings = IndicatorSettings(points=256, revolutions=5, baseline_s=0.5)
    other = {"bearing2_elements": 12, "bearing2_element_diameter_mm": 10.0,
             "bearing2_pitch_diameter_mm": 60.0}
    view = GearboxView.from_params(resolve(other))
    stream = IndicatorStream(settings, view)
    assert not stream.twins
    stream.add_tacho(data[0], data[1])
    stream.add_signal(data[2], data[3])
    rows = stream.windows()
    one = [w.values for w in rows if w.shaft == 1]
    two = [w.values for w in rows if w.shaft == 2]
    assert one and len(one) == len(two)
    assert one[-1]["fm4"] == pytest.approx(two[-1]["fm4"], rel=1e-12)  # the same average
    assert one[-1]["bpfo"] != two[-1]["bpfo"]                          # another bearing
