"""Envelope analysis: a bearing fault's line in the squared envelope spectrum under gear-mesh
masking, where the raw spectrum shows nothing, and agreement with scipy's Hilbert route."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from gear_sim_ros.analysis.envelope import (
    kurtogram,
    peak_near,
    spectral_kurtosis,
    squared_envelope,
    squared_envelope_spectrum,
)
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.bearings import Geometry, ImpactTrain, impact_times

FS = 51200.0
SHAFT_HZ = 25.0
RESONANCE_HZ = 6000.0


def _masked_fault(kind: str, seconds: float = 4.0, seed: int = 1) -> np.ndarray:
    """Impacts of a ``kind`` fault ringing a 6 kHz resonance (2 % damping), under a mesh
    tone of 32 x shaft speed and its harmonic 100 times stronger, and broadband noise eight
    times stronger."""
    t = np.arange(0.0, seconds, 1.0 / FS)
    turns = SHAFT_HZ * t
    g = Geometry.skf_6205()
    _, u = ImpactTrain(g.impact_order(kind), 0.015, seed).until(float(turns[-1]))
    impulses = np.zeros_like(t)
    np.add.at(impulses, np.rint(impact_times(turns, t, u) * FS).astype(int), 1.0)
    w, zeta = 2 * np.pi * RESONANCE_HZ, 0.02
    ring = np.exp(-zeta * w * t[:400]) * np.sin(w * np.sqrt(1 - zeta ** 2) * t[:400])
    fault = np.convolve(impulses, ring)[:t.size]
    mesh = 32 * SHAFT_HZ
    gear = 100 * np.std(fault) * (np.sin(2 * np.pi * mesh * t) + 0.5 * np.sin(4 * np.pi * mesh * t))
    noise = np.random.default_rng(seed).standard_normal(t.size) * 8 * np.std(fault)
    return np.asarray(fault + gear + noise)


@pytest.mark.parametrize("kind", ["outer", "inner", "ball", "cage"])
def test_the_ses_shows_the_defect_line_the_raw_spectrum_hides(kind: str) -> None:
    x = _masked_fault(kind)
    f_defect = Geometry.skf_6205().impact_order(kind) * SHAFT_HZ   # the cage's: 10 Hz
    freqs, ses = squared_envelope_spectrum(x, FS, (4000.0, 8000.0))
    f_peak, a_peak = peak_near(freqs, ses, f_defect)
    background = np.median(ses[(freqs > 5.0) & (freqs < 500.0)])
    assert abs(f_peak - f_defect) < 0.02 * f_defect and a_peak > 5 * background
    if kind == "ball":   # this synthetic ball fault lacks its cage-rate modulation (issue 22,
        return           # next), and its line at 2 BSF stays visible in the raw spectrum
    raw = np.abs(np.fft.rfft(x))
    rf = np.fft.rfftfreq(x.size, 1.0 / FS)
    _, a_raw = peak_near(rf, raw, f_defect)
    # Masked: at the defect line the raw spectrum is no higher than its noise is anywhere
    # (below the 99th percentile of its 20-500 Hz bins).
    assert a_raw < np.percentile(raw[(rf > 20.0) & (rf < 500.0)], 99)


def test_agrees_with_scipys_hilbert_route() -> None:
    # Independent implementation: scipy 1.17's signal.hilbert on a zero-phase band-pass
    # (a 6th-order Butterworth, sosfiltfilt) against the one-FFT-pair band of ours.
    x = _masked_fault("outer")
    band = (4000.0, 8000.0)
    sos = signal.butter(6, band, btype="bandpass", fs=FS, output="sos")
    theirs = np.abs(signal.hilbert(signal.sosfiltfilt(sos, x - np.mean(x)))) ** 2
    ours = squared_envelope(x, FS, band)
    edge = 2000   # the filters' edges differ: compare away from the ends
    r = np.corrcoef(ours[edge:-edge], theirs[edge:-edge])[0, 1]
    assert r > 0.97
    f_defect = Geometry.skf_6205().impact_order("outer") * SHAFT_HZ
    freqs = np.fft.rfftfreq(theirs.size, 1.0 / FS)
    their_ses = np.abs(np.fft.rfft(theirs - theirs.mean())) * 2 / theirs.size
    f1, a1 = peak_near(freqs, their_ses, f_defect)
    f2, a2 = peak_near(*squared_envelope_spectrum(x, FS, band), f_defect)
    assert f1 == f2 and a2 == pytest.approx(a1, rel=0.15)


def test_a_band_outside_the_signal_is_refused() -> None:
    with pytest.raises(GearSimError, match="band"):
        squared_envelope(np.zeros(100), 1000.0, (400.0, 600.0))


def test_the_kurtogram_finds_the_band_the_impacts_ring() -> None:
    x = _masked_fault("outer")
    k = kurtogram(x, FS)
    lo, hi = k.band_hz
    assert lo <= RESONANCE_HZ <= hi and hi - lo <= 0.5 * FS / 16
    freqs, ses = squared_envelope_spectrum(x, FS, k.band_hz)
    f_defect = Geometry.skf_6205().impact_order("outer") * SHAFT_HZ
    f_peak, peak = peak_near(freqs, ses, f_defect)
    assert abs(f_peak - f_defect) < 0.02 * f_defect
    assert peak > 5 * np.median(ses[(freqs > 20.0) & (freqs < 500.0)])
    # Gaussian noise alone: SK about 0 everywhere; a steady tone: about -1 at its bin.
    noise = np.random.default_rng(0).standard_normal(x.size)
    _, sk = spectral_kurtosis(noise, FS, 256)
    assert np.all(np.abs(sk[5:-5]) < 0.5)
    t = np.arange(x.size) / FS
    f, sk_tone = spectral_kurtosis(np.sin(2 * np.pi * 5000.0 * t), FS, 256)
    assert sk_tone[int(np.argmin(np.abs(f - 5000.0)))] == pytest.approx(-1.0, abs=0.05)


def test_prewhitening_takes_the_mesh_out_and_leaves_the_impacts() -> None:
    from gear_sim_ros.analysis.envelope import prewhiten

    x = _masked_fault("outer")
    white = prewhiten(x)
    mag = np.abs(np.fft.rfft(white))
    assert np.allclose(mag[1:-1], mag[1], rtol=1e-6)      # a flat spectrum: no tone stands out
    bpfo = Geometry.skf_6205().orders()["bpfo"] * SHAFT_HZ
    f, ses = squared_envelope_spectrum(white, FS, (4000.0, 8000.0))
    _, line = peak_near(f, ses, bpfo)
    assert line > 5.0 * np.median(ses[(f > 1.0) & (f < 500.0)])


def test_gear_sim_envelope_marks_the_line_of_the_fault(tmp_path: object) -> None:
    from pathlib import Path

    from conftest import run_cli

    d = Path(str(tmp_path))
    res = run_cli("simulate", "--preset", "industrial", "--set", "bearing1_fault=outer",
                  "--set", "bearing1_impulse_ns=0.05", "--duration-s", "2.2", "-o",
                  str(d / "outer.mcap"))
    assert res.returncode == 0, res.stderr
    res = run_cli("envelope", str(d / "outer.mcap"), "-o", str(d / "ses.png"))
    assert res.returncode == 0, res.stderr
    assert (d / "ses.png").stat().st_size > 10000 and "band 2000-10000 Hz" in res.stdout
    tail = res.stdout.split("background: ", 1)[1]
    lines = dict(item.rsplit(" ", 1) for item in tail.split(", "))
    values = {k: float(v) for k, v in lines.items()}
    # shaft 1's two bearings are alike: their lines are one, named by both
    assert max(values, key=lambda k: values[k]) == "bearing1/1b_bpfo", values
    bad = run_cli("envelope", str(d / "outer.mcap"), "-o", str(d / "x.png"), "--band", "9,3")
    assert bad.returncode == 2 and "LOW,HIGH" in bad.stderr


def test_the_fast_kurtogram_finds_the_ringing_band_and_reads_noise_and_tones() -> None:
    from gear_sim_ros.analysis.envelope import fast_kurtogram

    x = _masked_fault("outer")
    fk = fast_kurtogram(x, FS)
    lo, hi = fk.band_hz
    assert lo <= RESONANCE_HZ <= hi and fk.peak > 0.2
    assert fk.levels[:4] == (0.0, 1.0, 1.6, 2.0) and [v.size for v in fk.kurtosis[:4]] == [
        1, 2, 3, 4]
    # the band it picks shows the defect in the SES as the STFT kurtogram's does
    freqs, ses = squared_envelope_spectrum(x, FS, fk.band_hz)
    f_defect = Geometry.skf_6205().impact_order("outer") * SHAFT_HZ
    _, peak = peak_near(freqs, ses, f_defect)
    assert peak > 5 * np.median(ses[(freqs > 20.0) & (freqs < 500.0)])
    # the STFT kurtogram's band overlaps it (the same map, other filters)
    s_lo, s_hi = kurtogram(x, FS).band_hz
    assert s_lo < hi and lo < s_hi
    noise = np.random.default_rng(0).standard_normal(x.size)
    assert np.all(np.abs(np.concatenate(fast_kurtogram(noise, FS).kurtosis)) < 0.2)
    t = np.arange(x.size) / FS
    tone = fast_kurtogram(np.sin(2 * np.pi * 5000.0 * t), FS)
    assert tone.kurtosis[-1].min() == pytest.approx(-1.0, abs=0.05)   # the tone's own band
    with pytest.raises(GearSimError, match="too few"):
        fast_kurtogram(x[:100], FS)


def test_the_fast_kurtogram_reads_the_machine_not_where_the_record_ends() -> None:
    """A machine whose signal ends at 4 kHz (its sensor's or converter's filter), its
    impacts ringing at 2.5 kHz, over a converter floor 80 dB down, and a slow swing that
    leaves the record ending far from where it began: one FFT sees that step as an impulse
    once a record, the most impulsive thing in the empty band at Nyquist (kurtosis in the
    thousands untapered, as on the real CWRU records)."""
    from signals_util import band_limited_machine

    from gear_sim_ros.analysis.envelope import fast_kurtogram

    rng = np.random.default_rng(3)
    n = 120_000
    impacts = np.zeros(n)
    impacts[np.arange(200, n, 113)] = 1.0
    x = band_limited_machine(impacts, FS, 3.0, rng)
    assert abs(x[0] - x[-1]) > 0.5
    fk = fast_kurtogram(x, FS)
    lo, hi = fk.band_hz
    assert lo <= 2500.0 <= hi and hi <= 4000.0, fk.band_hz
    assert fk.peak < 100.0


def test_gear_sim_envelope_reads_a_band_limited_record_wherever_it_ends(tmp_path: object
                                                                        ) -> None:
    """`gear_sim envelope` pre-whitens the record before its kurtogram and SES, one FFT that
    sees the record as periodic. A machine whose signal ends at 4 kHz of the 6 kHz recorded
    (signals_util.band_limited_machine), an outer race's impacts ringing at 2.5 kHz: the
    record untapered, its wrap-around step filled the whitened bins above 4 kHz and buried
    the BPFO line of the whole band's SES (1.5 and 1.3 times the SES's median at the two ends
    below, as the noise's largest bins read); tapered, it stands wherever the record ends
    (4.7 and 5.4, the other lines under 2.8)."""
    from pathlib import Path

    from signals_util import band_limited_machine

    from gear_sim_ros.model.bearing_catalogue import CATALOGUE

    from conftest import run_cli

    fs, shaft_hz = 12_000.0, 1797.0 / 60.0
    d = Path(str(tmp_path))
    rng = np.random.default_rng(5)
    n = int(10 * fs)
    f = CATALOGUE["6205-2RS"][0].orders()["bpfo"] * shaft_hz
    times = np.cumsum((1.0 + 0.01 * rng.standard_normal(int(10 * f) + 10)) / f)
    impacts = np.zeros(n)
    impacts[(times[times < n / fs - 0.02] * fs).astype(int)] = 1.0
    x = band_limited_machine(impacts, fs, 1.0, rng)
    for cut in (0, 800):                          # steps at the wrap of -6 and +3
        np.save(d / f"x{cut}.npy", x[:n - cut])
        res = run_cli("import", str(d / f"x{cut}.npy"), "-o", str(d / f"r{cut}"), "--fs",
                      str(fs), "--rpm", "1797", "--bearing", "6205", "--units", "m/s2")
        assert res.returncode == 0, res.stderr
        res = run_cli("envelope", str(d / f"r{cut}"), "-o", str(d / f"ses{cut}.png"),
                      "--band", f"0,{0.5 * fs:g}", "--window", "10")
        assert res.returncode == 0, res.stderr
        tail = res.stdout.split("background: ", 1)[1]
        values = {k: float(v) for k, v in (item.rsplit(" ", 1) for item in tail.split(", "))}
        others = max(v for k, v in values.items() if k != "bearing1_bpfo")
        assert values["bearing1_bpfo"] > max(4.0, 1.5 * others), (cut, values)


def test_the_ses_of_a_tapered_segment_reads_noise_as_theory_does_at_low_frequencies() -> None:
    """The SES of white noise band-passed to a width B falls as 1 - f / B (the band's
    spectrum correlated with itself). Its segments' ends tapered, the squared envelope
    fades to 0 there: its mean taken out flat, each faded end was a dip of the mean's
    depth, a line-free floor reaching fs / (2 x taper) that read the 20-200 Hz of 4096-
    sample segments 7 % above the theory; taken out in proportion to the window^2, as
    theory."""
    from gear_sim_ros.analysis.envelope import squared_envelope_spectrum

    fs, n, band = 12_000.0, 4096, (500.0, 5400.0)
    rng = np.random.default_rng(1)
    power = np.zeros(n // 2 + 1)
    for _ in range(200):
        f, amp = squared_envelope_spectrum(rng.standard_normal(n), fs, band)
        power += amp * amp
    width = band[1] - band[0]
    low, high = (f > 20.0) & (f < 200.0), (f > 1000.0) & (f < 2000.0)
    theory = np.mean(1.0 - f[low] / width) / np.mean(1.0 - f[high] / width)
    assert np.mean(power[low]) / np.mean(power[high]) == pytest.approx(theory, rel=0.035)
