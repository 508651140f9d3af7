"""The bearing diagnosis's reading of lines near the shaft's harmonics: a bearing whose
defect line lies within the speed search of a shaft order (the CWRU fan end's 6203: BPFI
4.947x, BPFO 3.053x, BSF 1.994x) must not read the shaft's harmonics as its fault, and must
still read its own line beside them."""

from __future__ import annotations

import re

import numpy as np
from signals_util import band_limited_machine

from gear_sim_ros.analysis.bearing_diagnosis import (
    METHODS,
    Settings,
    diagnose_bearings,
    shaft_line_bins,
)
from gear_sim_ros.model.bearing_catalogue import CATALOGUE

FS = 12_000.0
SHAFT_HZ = 1796.0 / 60.0


def _rings(times: np.ndarray, amplitudes: np.ndarray, n: int) -> np.ndarray:
    """Impacts at ``times`` (s) each ringing a 3 kHz resonance (damping 5 %)."""
    t = np.arange(int(0.01 * FS)) / FS
    ring = np.exp(-0.05 * 2 * np.pi * 3000.0 * t) * np.sin(2 * np.pi * 3000.0 * t)
    x = np.zeros(n + ring.shape[0])
    for at, a in zip(times, amplitudes, strict=True):
        i = int(at * FS)
        if i < n:
            x[i:i + ring.shape[0]] += a * ring
    return x[:n]


def _shaft_knocks(rng: np.random.Generator, n: int) -> np.ndarray:
    """Once a revolution, a knock (looseness): every shaft harmonic in the envelope."""
    times = np.arange(0.0, n / FS, 1.0 / SHAFT_HZ)
    return _rings(times, np.ones(times.shape[0]), n)


def test_shaft_harmonics_beside_a_bearing_line_are_not_the_bearing_fault() -> None:
    rng = np.random.default_rng(3)
    n = int(10 * FS)
    x = _shaft_knocks(rng, n) + 0.3 * rng.standard_normal(n)
    orders = CATALOGUE["6203-2RS"][0].orders()
    assert abs(orders["bpfi"] * 1.02 - 5.0) < 0.06     # the 5x is inside BPFI's search
    # every method, the record as it is among them: there the knocks' lines stand
    d = diagnose_bearings(x, FS, SHAFT_HZ, {"1": orders}, Settings(methods=METHODS))
    assert d.fault == "none", (d.fault, d.method, d.score, d.threshold)
    # the shaft's lines are there, and marked
    ses = d.spectra["raw"]
    marked = shaft_line_bins(ses.power / ses.background, float(ses.frequency_hz[1]),
                             SHAFT_HZ, 0.02)
    for k in (1, 3, 4, 5, 6):
        j = round(k * SHAFT_HZ / ses.frequency_hz[1])
        assert marked[j - 1:j + 2].any(), k


def test_a_real_inner_race_line_next_to_the_5x_is_still_named() -> None:
    rng = np.random.default_rng(4)
    n = int(10 * FS)
    orders = CATALOGUE["6203-2RS"][0].orders()
    f_bpfi = orders["bpfi"] * SHAFT_HZ
    # impacts at BPFI with 1 % random spacing, modulated by the shaft's turn through the
    # load zone, over the same shaft knocks
    gaps = (1.0 + 0.01 * rng.standard_normal(int(n / FS * f_bpfi) + 10)) / f_bpfi
    times = np.cumsum(gaps)
    amp = 0.6 * (1.0 + 0.8 * np.cos(2 * np.pi * SHAFT_HZ * times))
    x = _shaft_knocks(rng, n) + _rings(times, amp, n) + 0.3 * rng.standard_normal(n)
    d = diagnose_bearings(x, FS, SHAFT_HZ, {"1": orders})
    assert d.fault == "inner", (d.fault, d.method, d.score, d.threshold)


def test_a_series_locked_to_a_period_is_no_bearing_fault() -> None:
    """Lines at BPFI and its shaft sidebands from a source that repeats exactly (an
    electrical or shaft-driven one: no slip, no scatter) stand in the envelope of the
    record as it is, and an SES read there calls them an inner race (the CWRU 21-mil ball
    record 222's BPFI series: 60 times its background there, 4 times in its random part).
    A bearing's impacts are not locked (the elements slip): the diagnosis reads the random
    part, where such a series is gone, and still names a race whose impacts scatter."""
    rng = np.random.default_rng(8)
    n = int(10 * FS)
    orders = CATALOGUE["6205-2RS"][0].orders()
    f_bpfi = orders["bpfi"] * SHAFT_HZ
    t = np.arange(n) / FS
    # a 3 kHz tone whose amplitude repeats at BPFI, modulated by the shaft's turn
    envelope = (1.0 + np.cos(2 * np.pi * f_bpfi * t)) * (1.0 + 0.5 * np.cos(2 * np.pi
                                                                            * SHAFT_HZ * t))
    locked = 0.4 * envelope * np.sin(2 * np.pi * 3000.0 * t)
    noise = 0.3 * rng.standard_normal(n)
    raw = diagnose_bearings(locked + noise, FS, SHAFT_HZ, {"1": orders},
                            Settings(methods=("raw",)))
    assert raw.fault == "inner", (raw.fault, raw.score, raw.threshold)
    d = diagnose_bearings(locked + noise, FS, SHAFT_HZ, {"1": orders})
    assert d.fault == "none", (d.fault, d.method, d.score, d.threshold)
    # the same lines from impacts that scatter 1 % in their spacing are named
    gaps = (1.0 + 0.01 * rng.standard_normal(int(n / FS * f_bpfi) + 10)) / f_bpfi
    times = np.cumsum(gaps)
    amp = 0.6 * (1.0 + 0.8 * np.cos(2 * np.pi * SHAFT_HZ * times))
    real = diagnose_bearings(_rings(times, amp, n) + noise, FS, SHAFT_HZ, {"1": orders})
    assert real.fault == "inner", (real.fault, real.method, real.score, real.threshold)


def test_the_other_faults_standing_are_listed_beside_the_call() -> None:
    from gear_sim_ros.analysis.bearing_diagnosis import BearingDiagnosis, Hypothesis
    from gear_sim_ros.apps.diagnose import RecordingDiagnosis

    sigmas = {("inner", "raw"): 24.9, ("ball", "cpw"): 7.4, ("ball", "raw"): 4.0,
              ("outer", "raw"): 3.0, ("cage", "raw"): 9.0}
    hyps = [Hypothesis("1", f, m, 0.0, sigmas.get((f, m), 0.0), 1.0, [], 5.0)
            for f in ("outer", "inner", "ball", "cage") for m in ("raw", "cpw")]
    d = BearingDiagnosis("inner", "1", 24.9, 5.0, "raw", 29.9, hyps, {})
    also = RecordingDiagnosis("rec", d, {"1": 29.9}).also_standing()
    # the ball by its strongest method; not the called inner race, not the cage's FTF
    # lines (they come with the other faults), not the outer race under its threshold
    assert also == [{"fault": "ball", "bearing": "1", "method": "cpw", "score": 7.4,
                     "threshold": 5.0}]
    healthy = BearingDiagnosis("none", "", 4.0, 5.0, "raw", 29.9,
                               [Hypothesis("1", f, "raw", 0.0, 4.0, 1.0, [], 5.0)
                                for f in ("outer", "inner", "ball", "cage")], {})
    assert RecordingDiagnosis("rec", healthy, {"1": 29.9}).also_standing() == []


def test_a_speed_given_wrong_is_told_from_the_records_own_1x() -> None:
    from gear_sim_ros.apps.diagnose import speed_notes

    rng = np.random.default_rng(6)
    n = int(10 * FS)
    x = _shaft_knocks(rng, n) + 0.3 * rng.standard_normal(n)      # the shaft at SHAFT_HZ
    orders = CATALOGUE["6205-2RS"][0].orders()
    right = diagnose_bearings(x, FS, SHAFT_HZ, {"1": orders})
    assert speed_notes(right, x, FS, SHAFT_HZ, 0.02) == []
    given = SHAFT_HZ / 1.03                 # a speed field 3 % low, as CWRU 279's is 2.4 %
    wrong = diagnose_bearings(x, FS, given, {"1": orders})
    (note,) = speed_notes(wrong, x, FS, given, 0.02)
    rpm, pct = re.search(r"at (\d+) rpm, ([+-][\d.]+) %", note).groups()
    assert abs(int(rpm) - 60 * SHAFT_HZ) <= 3 and abs(float(pct) - 3.0) <= 0.15, note


def test_with_no_characteristic_line_standing_only_its_bin_is_evidence() -> None:
    """Where no anchor stands, the score is the anchor's largest bin alone: the evidence
    must say so, not list the harmonics at the anchor's frequency as if read there."""
    rng = np.random.default_rng(11)
    x = rng.standard_normal(int(4 * FS))
    orders = CATALOGUE["6205-2RS"][0].orders()
    d = diagnose_bearings(x, FS, SHAFT_HZ, {"1": orders})
    assert d.fault == "none"
    outer = next(h for h in d.hypotheses if h.fault == "outer" and h.method == "drs")
    counted = [ln for ln in outer.lines if ln["counted"]]
    unread = [ln for ln in outer.lines if ln.get("not_read")]
    assert [ln["line"] for ln in counted] == ["1xBPFO"]
    assert unread and all(not ln["counted"] for ln in unread)
    f1 = counted[0]["frequency_hz"]
    for ln in unread:                       # each where its multiple of the speed lies
        k = int(ln["line"].split("x")[0])
        assert abs(ln["frequency_hz"] - k * f1) <= 1.0, (ln, f1)


def test_a_method_named_twice_is_read_once() -> None:
    """`--methods drs,drs` must not halve each anchor's false-alarm share (Bonferroni over
    the methods read, not over the names given)."""
    from gear_sim_ros.analysis.bearing_diagnosis import anchor_false_alarm

    once = anchor_false_alarm(Settings(methods=("drs",)), 1)
    assert anchor_false_alarm(Settings(methods=("drs", "drs")), 1) == once
    assert anchor_false_alarm(Settings(methods=("drs", "cpw")), 1) == once / 2


def test_a_bearing_on_a_slow_shaft_is_read_in_its_own_orders() -> None:
    """A gearbox's output bearing turns at a fifth of the input (phm09_two_stage's third
    shaft): every line of it lies below the input's 1x, where the decoys, read in the
    input's orders, had no room (`gear_sim diagnose` refused every phm09 recording). Each
    bearing is read at its own shaft's speed: an outer race there is named, on it."""
    rng = np.random.default_rng(13)
    n = int(10 * FS)
    orders = CATALOGUE["6205-2RS"][0].orders()
    slow = SHAFT_HZ / 5.0
    f_bpfo = orders["bpfo"] * slow
    times = np.cumsum((1.0 + 0.01 * rng.standard_normal(int(n / FS * f_bpfo) + 10)) / f_bpfo)
    x = _rings(times, np.full(times.shape[0], 0.8), n) + 0.3 * rng.standard_normal(n)
    d = diagnose_bearings(x, FS, SHAFT_HZ, {"1": orders, "3": orders},
                          shafts_hz={"1": SHAFT_HZ, "3": slow})
    assert (d.fault, d.bearing) == ("outer", "3"), (d.fault, d.bearing, d.method, d.score)
    healthy = diagnose_bearings(0.3 * rng.standard_normal(n), FS, SHAFT_HZ,
                                {"1": orders, "3": orders},
                                shafts_hz={"1": SHAFT_HZ, "3": slow})
    assert healthy.fault == "none"


def test_a_band_limited_record_is_read_wherever_it_ends() -> None:
    """A machine whose signal ends at 4 kHz of the 6 kHz recorded (its sensor's or
    converter's filter), an outer race's impacts ringing at 2.5 kHz, a converter floor
    80 dB down and a slow swing, so the record ends far from where it began. Pre-whitening
    weights every frequency alike: untapered, the bins above 4 kHz held the step from the
    record's last sample to its first, an impulse whose flat SES buried the BPFO line
    (0.8 of its background, at every end); tapered, the line stands."""
    from gear_sim_ros.analysis.bearing_diagnosis import spectra

    rng = np.random.default_rng(5)
    n = int(10 * FS)
    orders = CATALOGUE["6205-2RS"][0].orders()
    f = orders["bpfo"] * SHAFT_HZ
    times = np.cumsum((1.0 + 0.01 * rng.standard_normal(int(10 * f) + 10)) / f)
    impacts = np.zeros(n)
    impacts[(times[times < n / FS - 0.02] * FS).astype(int)] = 1.0
    x = band_limited_machine(impacts, FS, 0.6, rng)
    for cut in (0, 400, 800, 1200):               # steps at the wrap of -6 .. +3
        ses = spectra(x[:n - cut], FS, 1000.0, Settings(methods=("cpw",)))["cpw"]
        near = np.abs(ses.frequency_hz - f) < 0.02 * f
        line = float(np.max(ses.power[near] / ses.background[near]))
        assert line > 5.0, (cut, line)
