"""The analysis core on signals with known answers, and on the model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gear_sim_ros.analysis.diagnosis import ERROR, OK, analyse
from gear_sim_ros.analysis.poincare import poincare_section
from gear_sim_ros.analysis.regime import classify, zero_one_test
from gear_sim_ros.analysis.spectrum import amplitude_spectrum
from gear_sim_ros.analysis.window import RollingWindow
from gear_sim_ros.io.layout import LayoutError, pack_pairs, unpack_pairs
from gear_sim_ros.model.integrator import simulate

FS, FN, W = 20000.0, 1000.0, 0.85


def test_sinusoid_peaks_within_one_bin_with_its_amplitude() -> None:
    n = 16384
    t = np.arange(n) / FS
    for f in (123.4, 850.0, 3210.7):
        spec = amplitude_spectrum(0.3 * np.sin(2 * np.pi * f * t) + 1.0, FS)
        f_peak, amp = spec.dominant()
        assert abs(f_peak - f) <= FS / n
        assert amp == pytest.approx(0.3, rel=0.16)  # Hann scalloping is at most 15 %
    on_bin = 100 * FS / n
    assert amplitude_spectrum(0.3 * np.sin(2 * np.pi * on_bin * t), FS).dominant()[1] == (
        pytest.approx(0.3, rel=1e-6))


def _section_of(p_of_tau, v_of_tau, n_periods: int = 600):  # type: ignore[no-untyped-def]
    tau = np.arange(0.0, n_periods * 2 * np.pi / W, 0.05)
    return poincare_section(tau, p_of_tau(tau), v_of_tau(tau), W), tau


def test_period_two_signal_is_period_two() -> None:
    sec, tau = _section_of(lambda t: np.cos(W * t / 2) + 0.3 * np.cos(W * t),
                           lambda t: -W / 2 * np.sin(W * t / 2) - 0.3 * W * np.sin(W * t))
    p = np.cos(W * tau / 2) + 0.3 * np.cos(W * tau)
    r = classify(sec.p, sec.velocity, float(np.ptp(p)), 1.0)
    assert r.label == "period-2"


def test_period_one_and_interpolation_is_accurate() -> None:
    sec, _ = _section_of(lambda t: np.sin(W * t + 0.4), lambda t: W * np.cos(W * t + 0.4))
    np.testing.assert_allclose(sec.p, np.sin(0.4), atol=1e-6)
    np.testing.assert_allclose(sec.velocity, W * np.cos(0.4), atol=1e-5)
    assert classify(sec.p, sec.velocity, 2.0, 2 * W).label == "period-1"


def test_two_tone_quasi_periodic_signal_is_quasi_periodic() -> None:
    w2 = W * (math.sqrt(5) - 1) / 2
    sec, _ = _section_of(lambda t: np.sin(W * t) + 0.8 * np.sin(w2 * t),
                         lambda t: W * np.cos(W * t) + 0.8 * w2 * np.cos(w2 * t))
    r = classify(sec.p, sec.velocity, 3.6, 3.0)
    assert r.kind == "quasi-periodic" and r.k_01 < 0.2


def test_logistic_map_is_chaotic() -> None:
    x = np.empty(1000)
    x[0] = 0.3
    for i in range(999):
        x[i + 1] = 3.99 * x[i] * (1 - x[i])
    r = classify(x, np.roll(x, 1), 1.0, 1.0)
    assert r.kind == "chaotic" and r.k_01 > 0.9
    assert zero_one_test(np.tile([0.2, 0.7, 0.4], 300)) < 0.2


def _analyse(params: dict[str, float], n: int = 16384):  # type: ignore[no-untyped-def]
    run = simulate(params, 12000.0)
    s = slice(-n, None)
    return analyse(run.time_s[s], run.p[s], run.velocity[s], run.mesh_force[s],
                   run.backlash[s], sample_rate_hz=FS, natural_frequency_hz=FN,
                   omega_h=params.get("omega_h", W), fm=0.2)


def test_model_defaults_are_period_one_at_the_mesh_frequency() -> None:
    d = _analyse({}).diagnosis
    assert d.regime == "period-1" and d.contact_state == "no impact" and d.level == OK
    assert abs(d.dominant_frequency_hz - W * FN) <= FS / 16384
    assert d.dominant_mesh_order == pytest.approx(1.0, abs=0.002)
    assert d.dynamic_factor > 1.0 and d.crest_factor > 1.0 and d.kurtosis > 1.0


def test_double_sided_impacts_are_an_error() -> None:
    d = _analyse({"ra1": 1.6, "ra2": 1.6, "d1": 1.3, "d2": 1.7, "b0": 0.1,
                  "zeta": 0.05}).diagnosis
    assert d.contact_state == "double-sided impacts" and d.level == ERROR
    assert d.backside_fraction > 0 and d.separation_fraction > 0


def _blocks(n_blocks: int, start: int = 0, size: int = 400):  # type: ignore[no-untyped-def]
    for b in range(n_blocks):
        idx = np.arange(start + b * size, start + (b + 1) * size)
        yield idx / FS, np.sin(idx * 0.01)


def test_window_aligns_streams_and_keeps_the_latest_samples() -> None:
    win = RollingWindow(("a", "b"), 1000, FS)
    for t, x in _blocks(5):
        win.add("a", t, x)
    for t, x in _blocks(4):
        win.add("b", t, 2 * x)
    time_s, sig = win.arrays()
    assert time_s.size == 1000 and time_s[-1] == pytest.approx(1599 / FS)
    np.testing.assert_allclose(sig["b"], 2 * sig["a"])


@pytest.mark.parametrize("problem", ["gap", "out_of_order", "nan", "off_grid"])
def test_bad_blocks_reset_the_window_and_are_counted(problem: str) -> None:
    win = RollingWindow(("a",), 1000, FS)
    for t, x in _blocks(3):
        win.add("a", t, x)
    t, x = next(_blocks(1, start={"gap": 2000, "out_of_order": 400}.get(problem, 1200)))
    if problem == "nan":
        x = x.copy()
        x[5] = np.nan
    if problem == "off_grid":
        t = t + 0.4 / FS
    win.add("a", t, x)
    assert win.stats.resets == 1 and win.stats.last_problem
    assert win.available() <= 400
    assert (win.stats.nan_blocks == 1) == (problem == "nan")


def test_empty_blocks_and_wrong_layouts_are_reported_not_raised() -> None:
    win = RollingWindow(("a",), 1000, FS)
    win.add("a", np.empty(0), np.empty(0))
    assert win.stats.empty_blocks == 1 and win.stats.resets == 0
    msg = pack_pairs(np.arange(3.0), np.arange(3.0))
    msg.layout.dim[1].label = "value,time_s"
    with pytest.raises(LayoutError, match="labels"):
        unpack_pairs(msg)
    msg = pack_pairs(np.arange(3.0), np.arange(3.0))
    msg.layout.dim[0].size = 10
    with pytest.raises(LayoutError):
        unpack_pairs(msg)


@pytest.mark.parametrize("n", [0, 1, 3, 400, 1025])
def test_block_bytes_are_the_message_rclpy_reads_back(n: int) -> None:
    """What gear_node publishes as bytes (and recordings hold) is a Float64MultiArray of the
    block layout that rclpy deserializes to the same columns, the same bytes every time,
    whatever the block size or labels (the cached prefix is per size and labels)."""
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import Float64MultiArray

    from gear_sim_ros.io.layout import SPECTRUM_LABELS, pairs_cdr

    rng = np.random.default_rng(n)
    a, b = rng.standard_normal(n), rng.standard_normal(n)
    for labels in (("sample", "time_s,value"), SPECTRUM_LABELS):
        raw = pairs_cdr(a, b, labels)
        msg = deserialize_message(raw, Float64MultiArray)
        back = unpack_pairs(msg, labels)
        np.testing.assert_array_equal(back.first, a)
        np.testing.assert_array_equal(back.second, b)
        assert pairs_cdr(a.copy(), b.copy(), labels) == raw
        # rclpy's own serialization differs only in padding it leaves uninitialised
        again = deserialize_message(serialize_message(msg), Float64MultiArray)
        assert again.layout == msg.layout
        np.testing.assert_array_equal(np.asarray(again.data), np.asarray(msg.data))


def test_harmonic_marks_sit_on_the_bins_of_each_harmonic_at_the_spectrum_peak() -> None:
    from gear_sim_ros.analysis.spectrum import amplitude_spectrum, harmonic_marks

    fs, n = 20000.0, 4000
    t = np.arange(n) / fs
    spec = amplitude_spectrum(np.sin(2 * np.pi * 850.0 * t) + 0.1 * np.sin(2 * np.pi * 1700 * t),
                              fs)
    marks = harmonic_marks(spec, 850.0)
    at = np.flatnonzero(np.isfinite(marks))
    assert np.allclose(spec.frequency_hz[at], 850.0 * np.arange(1, at.size + 1))
    assert at.size == int(spec.frequency_hz[-1] // 850.0)
    assert np.all(marks[at] == spec.amplitude.max())
    assert np.all(np.isnan(harmonic_marks(spec, 0.0)))
