"""Bearing diagnosis of one record: which fault, on which bearing, with its evidence.

The method is the benchmark's (Smith & Randall, "Rolling element bearing diagnostics using
the Case Western Reserve University data: a benchmark study", MSSP 64-65, 2015), each
of its three envelope analyses run and scored alike, the first on the record's random
part, and the strongest one deciding:

- ``drs``: the squared envelope spectrum (SES) of the whole band of the record's random
  part, after discrete/random separation (Antoni & Randall 2004) has removed what repeats
  (the shaft and line harmonics); Smith & Randall's first method, the ``raw`` SES of the
  record as it is, read the discrete content with the bearing's: on the CWRU rig the
  21-mil ball record 222 holds a BPFI series 60 times its background in the raw SES and 4
  times in its random part, and was called an inner race by it (docs/validation.md). A
  bearing's impacts are not phase-locked to the shaft (the elements slip), so they are
  the random part's, and ``raw`` is kept as an option (and as the benchmark's baseline);
- ``cpw``: cepstral pre-whitening (Randall & Sawalhi 2011) and the SES of the whole band;
- ``drs_kurtogram``: discrete/random separation (Antoni & Randall 2004) removes what
  repeats (the shaft and line harmonics), the fast kurtogram (Antoni 2007) picks the most
  impulsive band of the rest, and the SES is that band's.

Each takes one FFT of the whole record, whose ends are faded in and out first
(envelope.taper_ends): untapered, the step from the last sample to the first is an
impulse that floors every SES by where the record happens to end.

Each SES is read in *orders* of a shaft speed refined from the signal: a nominal rpm is off
by 1-2 % and a bearing's own slip shifts its lines by as much, so each fault hypothesis
searches a speed factor within +-``speed_search`` of the nominal speed, its harmonics
moving together (a line that does not scale with its harmonic number is not a fault's).

Scoring, one number per fault type and method: the *line strength* of a line is the SES
power at it over the local background power (a running median of +-``background_hz``,
which for a stationary Gaussian background makes each bin's ratio exponential with mean 1).
A fault's series (its harmonics, and for an inner race the shaft-rate sidebands its
rotation through the load zone makes, for a rolling element the cage-rate lines) is read
as a person reads an SES: its characteristic line must stand in the speed window at the
1 % false-alarm level of that window; it fixes the speed, and the score sums log(1 +
ratio) over the series' lines at their multiples of it. The threshold is the record's own
background: the same reading at ``decoys`` orders that are no bearing's or shaft's line;
the score is reported in robust standard deviations of the decoys (median, 1.4826 MAD,
floored at white noise's spread), and a fault is called when it stands ``threshold_sigma``
of them above their median (5 by default, the project's WARN convention,
indicator_warn_sigma) and above every decoy. Nothing here is fitted to a record.

Pure functions on arrays; no ROS, no files.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage, signal

from gear_sim_ros.analysis.envelope import (
    band_taper,
    envelope_spectrum,
    fast_kurtogram,
    prewhiten,
    squared_envelope,
    tapered,
)
from gear_sim_ros.errors import GearSimError

Array = NDArray[np.float64]
FAULTS = ("outer", "inner", "ball", "cage")
METHODS = ("raw", "drs", "cpw", "drs_kurtogram")     # every method there is
RIG_METHODS = ("drs", "cpw", "drs_kurtogram")        # a machine without a gear mesh
GEARBOX_METHODS = ("cpw", "drs_kurtogram")


@dataclass(frozen=True)
class Settings:
    """How the diagnosis reads a record; defaults as documented in docs/validation.md."""

    harmonics: int = 4               # lines of each fault's series that are scored
    speed_search: float = 0.02       # +- fraction of the nominal speed searched
    background_hz: float = 10.0      # half-width of the running-median background
    # a record's false-alarm rate from its characteristic lines: each of the anchors read
    # (bearings x methods x 5: BPFO, BPFI, BSF, 2 BSF, FTF) stands at this share of it
    # (Bonferroni), so that noise alone passes one with at most this probability
    family_false_alarm: float = 0.01
    decoys: int = 300                # orders of the record's own background
    threshold_sigma: float = 5.0     # robust sd above the decoys' median to call a fault
    drs_window: int = 8192           # samples per segment of the DRS filter estimate
    drs_delay_s: float = 0.1         # the delay beyond which the random part decorrelates
    # what FTF lines with no race or element line beside them are called: "ball" (a
    # rolling element's defect entering the load zone once a cage turn, the usual cause)
    # or "cage" (a cage defect); the lines cannot tell the two apart
    ftf_alone: str = "ball"
    # the methods read: a gearbox leaves out the whole band's SES (the meshes' modulation
    # and the tooth faults' shaft-rate combs dominate it; Smith & Randall's method 1 is for
    # a machine whose bearings dominate it, such as the CWRU rig's motor)
    methods: tuple[str, ...] = RIG_METHODS


@dataclass(frozen=True)
class Ses:
    """A squared envelope spectrum (power), with its running-median background."""

    method: str
    band_hz: tuple[float, float]
    frequency_hz: Array
    power: Array
    background: Array


@dataclass(frozen=True)
class Hypothesis:
    """One fault type of one bearing, as one method reads it."""

    bearing: str
    fault: str
    method: str
    score: float
    sigma: float                     # (score - decoys' median) / decoys' robust sd
    speed_factor: float              # the refined speed over the nominal
    lines: list[dict[str, Any]] = field(default_factory=list)
    threshold: float = 5.0           # what sigma must reach: threshold_sigma, or the top decoy

    @property
    def margin(self) -> float:
        """sigma over its threshold: above 1 the hypothesis stands."""
        return self.sigma / self.threshold


@dataclass(frozen=True)
class BearingDiagnosis:
    """The call and everything behind it."""

    fault: str                       # one of FAULTS, or "none"
    bearing: str
    score: float                     # the deciding hypothesis's sigma
    threshold: float                 # threshold_sigma
    method: str
    speed_hz: float                  # shaft_hz as the deciding hypothesis refines it
    hypotheses: list[Hypothesis]
    spectra: dict[str, Ses]

    def best(self, fault: str, bearing: str | None = None) -> Hypothesis:
        """The strongest method's reading of ``fault`` (on ``bearing``, if named)."""
        pool = [h for h in self.hypotheses if h.fault == fault
                and (bearing is None or h.bearing == bearing)]
        if not pool:
            raise GearSimError(f"no hypothesis for fault {fault!r}")
        return max(pool, key=lambda h: h.sigma)


# A line of a fault's series: (label, harmonic k, family, offset family, offset sign);
# its order is k x orders[family] + sign x orders[offset family] (or the shaft's 1x).
Line = tuple[str, int, str, str, int]
def _noise_line_sd() -> float:
    """The standard deviation of one line's score, log(1 + r) with r the largest of three
    bins of an exponential (white Gaussian) background: the floor of the decoys' spread."""
    x = np.linspace(0.0, 60.0, 200001)
    pdf = 3.0 * np.exp(-x) * (1.0 - np.exp(-x)) ** 2
    y = np.log1p(x)
    w = pdf / np.trapezoid(pdf, x)
    mean = np.trapezoid(y * w, x)
    return float(np.sqrt(np.trapezoid((y - mean) ** 2 * w, x)))


NOISE_LINE_SD = _noise_line_sd()
SHAFT_ORDERS = 10   # the shaft harmonics a fault's line must keep clear of
MAIN = {"outer": "bpfo", "inner": "bpfi", "ball": "bsf", "cage": "ftf"}


def line_series(fault: str, harmonics: int) -> list[Line]:
    """The lines a fault of ``fault`` puts in the SES (after Randall & Antoni, "Rolling
    element bearing diagnostics - a tutorial", MSSP 25, 2011, section 2):

    - outer: BPFO harmonics; a defect fixed in the load zone is struck alike by every
      element, so no modulation.
    - inner: BPFI harmonics with sidebands at +-1x: the defect turns through the load
      zone with the shaft.
    - ball: BSF harmonics (a rolling-element defect strikes both races, once each per
      spin: 2 x BSF and its multiples, the odd ones where the two strikes differ) and
      the first two FTF harmonics: the element carries its defect in and out of the load
      zone at the cage's speed, a smooth modulation whose spectrum is its low harmonics.
    - cage: FTF harmonics 1 .. 4 (from the 7th on they are an outer race's lower
      sidebands, BPFO - 2 FTF, BPFO - FTF, BPFO for 9 elements). The cage carries the
      elements, so these lines say "something turning with the cage": see diagnose_bearings.
    """
    out: list[Line] = []
    if fault == "outer":
        out = [(f"{k}xBPFO", k, "bpfo", "", 0) for k in range(1, harmonics + 1)]
    elif fault == "inner":
        for k in range(1, harmonics + 1):
            out += [(f"{k}xBPFI", k, "bpfi", "", 0), (f"{k}xBPFI-1x", k, "bpfi", "1x", -1),
                    (f"{k}xBPFI+1x", k, "bpfi", "1x", 1)]
    elif fault == "ball":
        out = [(f"{k}xBSF", k, "bsf", "", 0) for k in range(1, harmonics + 1)]
        out += [(f"{k}xFTF", k, "ftf", "", 0) for k in (1, 2)]
    elif fault == "cage":
        out = [(f"{k}xFTF", k, "ftf", "", 0) for k in range(1, 5)]
    else:
        raise GearSimError(f"fault {fault!r}: expected one of {', '.join(FAULTS)}")
    return out


def anchor_orders(fault: str, orders: Mapping[str, float]) -> list[float]:
    """The characteristic line(s) a fault's series hangs on: BPFO, BPFI, FTF; a rolling
    element's BSF or 2 x BSF (it strikes both races; one or both show)."""
    main = orders[MAIN[fault]]
    return [main, 2.0 * main] if fault == "ball" else [main]


def series_orders(series: Sequence[Line], orders: Mapping[str, float], fault: str,
                  main: float | None = None) -> list[tuple[str, float]]:
    """(label, order) of each line; with ``main`` given, the fault's characteristic order
    replaced by it and every other family scaled with it (a decoy: the same structure)."""
    scale = 1.0 if main is None else main / orders[MAIN[fault]]
    out = []
    for label, k, family, off, sign in series:
        o = k * orders[family] * scale
        if off:
            o += sign * (1.0 if off == "1x" else orders[off])
        out.append((label, o))
    return out


def ses_power(x: Array, fs: float, band_hz: tuple[float, float], method: str,
              background_hz: float, window: Array | None = None) -> Ses:
    """The SES (power) of ``band_hz`` of x, a record tapered by ``window`` (none: a flat
    one), and its running-median background."""
    se = squared_envelope(x, fs, band_hz)
    n = se.shape[0]
    power = np.abs(envelope_spectrum(se, np.ones(n) if window is None else window)) ** 2
    f = np.asarray(np.fft.rfftfreq(n, 1.0 / fs), dtype=np.float64)
    bg = running_background(power, float(f[1]), background_hz)
    return Ses(method, (float(band_hz[0]), float(band_hz[1])), f, power, bg)


def running_background(power: Array, df: float, half_width_hz: float) -> Array:
    """The mean power of a spectrum's background at each bin: the running median over
    +-``half_width_hz`` (at least 2 bins) over ln 2, the median of an exponential
    variable being ln 2 of its mean; never 0."""
    half = max(2, round(half_width_hz / df))
    bg = ndimage.median_filter(power, size=2 * half + 1, mode="nearest") / np.log(2.0)
    return np.asarray(np.maximum(bg, np.finfo(float).tiny), dtype=np.float64)


def drs_random(x: Array, fs: float, window: int, delay_s: float) -> Array:
    """The random part of x by discrete/random separation (Antoni & Randall, MSSP 2004):
    H(f) = S_xy(f) / S_yy(f), y being x delayed by more than the random part's correlation
    length, passes what repeats (shaft and line harmonics, gear meshes) and not what does
    not; x minus its H-filtered self is the random part, which holds the bearing's impacts
    (their slip decorrelates them over the delay). H is estimated by Welch averaging of
    ``window``-sample Hann segments and applied to the whole record's spectrum."""
    n = x.shape[0]
    delay = round(delay_s * fs)
    window = min(window, max(256, (n - delay) // 8))
    if n - delay < 4 * window:
        return np.asarray(x - np.mean(x), dtype=np.float64)
    xd, yd = x[delay:], x[:-delay]
    _, sxy = signal.csd(yd, xd, fs=fs, window="hann", nperseg=window,
                        noverlap=3 * window // 4, detrend="constant")
    _, syy = signal.welch(yd, fs=fs, window="hann", nperseg=window, noverlap=3 * window // 4,
                          detrend="constant")
    h = np.abs(sxy) / np.maximum(syy, np.finfo(float).tiny)
    h = np.clip(h, 0.0, 1.0)
    spec = np.fft.rfft(x - np.mean(x))
    grid = np.linspace(0.0, 1.0, spec.shape[0])
    h_full = np.interp(grid, np.linspace(0.0, 1.0, h.shape[0]), h)
    return np.asarray(np.fft.irfft(spec * (1.0 - h_full), n), dtype=np.float64)


def spectra(x: Array, fs: float, widest_hz: float, settings: Settings = Settings()
            ) -> dict[str, Ses]:
    """The SES of x by each of ``settings.methods``. The kurtogram's band is kept at least
    ``widest_hz`` wide: a band's SES ends at its width, and the fault's harmonics must fit
    in it."""
    nyq = 0.5 * fs
    whole = (0.0, nyq)
    unknown = set(settings.methods) - set(METHODS)
    if unknown or not settings.methods:
        raise GearSimError(f"methods {sorted(unknown) or '(none)'}: expected some of "
                           f"{', '.join(METHODS)}")
    max_level = int(np.clip(np.floor(np.log2(nyq / max(widest_hz, 1.0))), 1, 6))
    # every method takes the whole record's FFT: its ends tapered, or the step from its
    # last sample to its first adds to every SES a floor set by where the record ends
    # (untapered, 5 of the CWRU design set's 60 calls moved when each lost its last 8 ms)
    # (each method's signal is a filter of the tapered record, so about the window times
    # its own, and its squared envelope about window^2 times: envelope.envelope_spectrum)
    x, w = tapered(x, band_taper(max_level))
    bg = settings.background_hz
    out = {}
    if "raw" in settings.methods:
        out["raw"] = ses_power(x, fs, whole, "raw", bg, w)
    if "cpw" in settings.methods:
        out["cpw"] = ses_power(prewhiten(x), fs, whole, "cpw", bg, w)
    if "drs" in settings.methods or "drs_kurtogram" in settings.methods:
        rnd = drs_random(x, fs, settings.drs_window, settings.drs_delay_s)
    if "drs" in settings.methods:
        out["drs"] = ses_power(rnd, fs, whole, "drs", bg, w)
    if "drs_kurtogram" in settings.methods:
        kg = fast_kurtogram(rnd, fs, max_level)
        out["drs_kurtogram"] = ses_power(rnd, fs, kg.band_hz, "drs_kurtogram", bg, w)
    return out


def distinct(series: Sequence[tuple[str, float]], orders: Mapping[str, float], fault: str,
             harmonics: int, search: float) -> list[bool]:
    """Which lines of a series no other source shares: a line within half the speed search of
    one of the shaft's first SHAFT_ORDERS orders or of another fault's characteristic line
    (its first ``harmonics`` multiples) says nothing of this fault (the cage's 5th harmonic,
    1.991x for the 6205, would read the shaft's 2x). Its decoys drop the same lines."""
    own = {family for _, _, family, _, _ in line_series(fault, harmonics)}
    others = [k * o for name, o in orders.items() if name not in own
              for k in range(1, harmonics + 1)]
    keep = []
    for _, o in series:
        tol = 0.5 * search * o
        shaft = abs(o - round(o)) <= tol and 1 <= round(o) <= SHAFT_ORDERS
        keep.append(not shaft and not any(abs(o - x) <= tol for x in others))
    return keep if any(keep) else [True] * len(series)


def anchor_level(bins: int, false_alarm: float = 0.01) -> float:
    """The power ratio that the largest of ``bins`` bins of an exponential (white
    Gaussian) background exceeds with probability ``false_alarm``."""
    return float(-np.log(1.0 - (1.0 - false_alarm) ** (1.0 / max(bins, 1))))


def peak_bin(ratio: Array, j: int) -> float:
    """Where the line of bin ``j`` peaks, to a fraction of a bin: the vertex of the parabola
    through log(1 + ratio) at j - 1, j, j + 1 (j itself where they do not bend down)."""
    y0, y1, y2 = np.log1p(ratio[j - 1:j + 2])
    den = y0 - 2.0 * y1 + y2
    return float(j + (0.5 * (y0 - y2) / den if den < 0 else 0.0))


def shaft_line_bins(ratio: Array, df: float, shaft_hz: float, search: float,
                    orders: int = SHAFT_ORDERS) -> Array:
    """Which bins of an SES hold one of the shaft's first ``orders`` harmonics. The shaft's
    own speed is its 1x line: the largest bin within +-``search`` of the nominal speed, if it
    stands at the 1 % false-alarm level of that window (``anchor_level``; with no 1x
    standing, nothing is marked). Its k-th harmonic is then marked at k times that line,
    within one bin and k quarter-bins (how far the interpolated 1x's error grows), where the
    largest of them stands. A bearing line whose speed window holds a shaft harmonic (the
    6203's BPFI at 4.947x holds the 5x, its BPFO at 3.053x the 3x) must not take that
    harmonic for itself: its 1x sidebands then land on the 4x and 6x too, and a shaft's
    harmonics read as an inner race (the CWRU fan end's normal baseline did)."""
    top = ratio.shape[0] - 2
    out = np.zeros(ratio.shape[0], dtype=bool)
    lo = max(1, int(np.floor((1.0 - search) * shaft_hz / df)))
    hi = min(top, int(np.ceil((1.0 + search) * shaft_hz / df)))
    if hi <= lo:
        return out
    j1 = lo + int(np.argmax(ratio[lo:hi + 1]))
    if ratio[j1] < anchor_level(hi - lo + 1):
        return out
    f1 = peak_bin(ratio, j1) * df
    for k in range(1, orders + 1):
        c = round(k * f1 / df)
        w = 1 + int(np.ceil(0.25 * k))     # the interpolated 1x is good to about 1/4 bin
        if c + w > top:
            break
        if np.max(ratio[c - w:c + w + 1]) >= anchor_level(2 * w + 1):
            out[c - w:c + w + 1] = True
    return out


def comb_speed(ses: Ses, shaft_hz: float, wide: float = 0.05, harmonics: int = 3
               ) -> float | None:
    """The shaft speed an SES's own 1x comb says, searched over +-``wide`` of ``shaft_hz``:
    the speed whose first ``harmonics`` multiples hold the most log(1 + ratio) (each the
    largest of its three bins), if its 1x stands at the 1 % false-alarm level of the window;
    None otherwise. Three harmonics, not ten: a bearing line near a multiple of a speed in
    the window poses as that multiple (the 6203's BPFO at 3.053x is 3 x 1.018x, and a comb
    of ten read the CWRU fan end's outer races as 2 % fast), while the 1x, 2x and 3x are
    the shaft's own. A check on the nominal speed, not a replacement for it: the bearing
    lines are searched about the nominal (tried as their centre on the CWRU records, it
    gained one record and lost another: docs/validation.md)."""
    ratio = ses.power / ses.background
    df = float(ses.frequency_hz[1])
    if df > 0.01 * shaft_hz:
        return None          # too short a record to place the 1x within 1 % of it
    top = ratio.shape[0] - 2
    lo = max(2, int(np.ceil((1.0 - wide) * shaft_hz / df)))
    hi = int(np.floor((1.0 + wide) * shaft_hz / df))
    if hi * harmonics + 1 >= top or hi <= lo:
        return None
    j = np.arange(lo, hi + 1)
    peak = np.maximum(np.maximum(ratio[:-2], ratio[1:-1]), ratio[2:])   # bins c-1 .. c+1
    total = np.zeros(j.shape[0])
    for k in range(1, harmonics + 1):
        total += np.log1p(peak[np.rint(k * j).astype(int) - 1])
    best = int(j[int(np.argmax(total))])
    if peak[best - 1] < anchor_level(hi - lo + 1):
        return None
    c = best - 1 + int(np.argmax(ratio[best - 1:best + 2]))    # the 1x's own bin
    return peak_bin(ratio, c) * df


def _series_score(ratio: Array, df: float, shaft_hz: float, series: Sequence[tuple[str, float]],
                  anchors: Sequence[float], search: float,
                  blocked: Array | None = None, false_alarm: float = 0.01
                  ) -> tuple[float, float, list[int], list[bool]]:
    """(score, speed factor, the bin of each line, whether it counted) of a line series
    read as a person reads
    an SES: first its characteristic line (an ``anchors`` order: the fault frequency) must
    stand in the speed search's window, at the 1 % false-alarm level of that window's
    largest bin; each such peak fixes the speed, and every line of the series then counts
    log(1 + ratio) at its multiple of that speed (within one bin per harmonic of the
    anchor, how far the anchor's own bin leaves it). With no anchor standing, the score is
    the anchor's own largest bin's alone: its harmonics are not searched for, and the
    lines other than the anchor's do not count. ``blocked`` bins (the shaft's harmonics,
    shaft_line_bins) are no anchor's."""
    top = ratio.shape[0] - 2
    best: tuple[float, float, list[int], list[bool]] | None = None
    fallback: tuple[float, float, list[int], list[bool]] | None = None
    for a in anchors:
        lo = max(1, int(np.floor((1.0 - search) * a * shaft_hz / df)))
        hi = min(top, int(np.ceil((1.0 + search) * a * shaft_hz / df)))
        if hi <= lo:
            continue
        window = ratio[lo:hi + 1]
        if blocked is not None:
            window = np.where(blocked[lo:hi + 1], 0.0, window)
        j = lo + int(np.argmax(window))
        if fallback is None or np.log1p(ratio[j]) > fallback[0]:
            factor = j * df / (a * shaft_hz)
            own = [abs(o - a) <= 1e-9 * a for _, o in series]
            fallback = (float(np.log1p(ratio[j])), factor,
                        [j if mine else min(max(round(o * shaft_hz * factor / df), 1), top)
                         for (_, o), mine in zip(series, own, strict=True)], own)
        level = anchor_level(hi - lo + 1, false_alarm)
        peaks = [k for k in range(lo, hi + 1) if ratio[k] >= level
                 and ratio[k] >= ratio[k - 1] and ratio[k] >= ratio[k + 1]
                 and (blocked is None or not blocked[k])]
        for k in peaks:
            factor = k * df / (a * shaft_hz)
            total, at, counted = 0.0, [], []
            for _, o in series:
                c = round(o * shaft_hz * factor / df)
                w = max(1, int(np.ceil(o / a)))
                if c - w < 1 or c + w > top:
                    at.append(min(max(c, 1), top))
                    counted.append(False)
                    continue
                seg = ratio[c - w:c + w + 1]
                i = int(np.argmax(seg))
                total += float(np.log1p(seg[i]))
                at.append(c - w + i)
                counted.append(True)
            if best is None or total > best[0]:
                best = (total, factor, at, counted)
    if best is not None:
        return best
    if fallback is None:
        return 0.0, 1.0, [1] * len(series), [False] * len(series)
    return fallback


def decoy_orders(orders: Mapping[str, float], count: int, harmonics: int,
                 search: float, lo: float = 1.2, hi: float | None = None,
                 sidebands: bool = True) -> Array:
    """``count`` orders in [lo, hi] (default: up to the largest fault order) that stay more
    than twice the speed search away from every bearing line (their windows do not
    overlap), whose next ``harmonics`` multiples stay one search away, and which are no
    shaft order themselves: a decoy shares no line with a fault, and its series is what the
    record's background alone gives such a series."""
    top = max(orders.values()) * 1.05 if hi is None else hi
    centres = [k * o for o in orders.values() for k in range(1, 2 * harmonics + 1)]
    # and the first harmonics' sidebands at the shaft's 1x (an inner race's modulation)
    offsets = (-1.0, 1.0) if sidebands else ()
    sides = [k * o + s for o in orders.values() for k in (1, 2) for s in offsets]
    lines = np.array(centres + sides)
    anchors = np.array(centres)
    grid = np.linspace(lo, top, 20 * count)
    keep = np.ones(grid.shape[0], dtype=bool)
    for k in range(1, harmonics + 1):
        kg = k * grid
        # a decoy's anchor window (its first line +- the search) must not reach a bearing
        # line's window, or it reads the fault's own peak; its harmonics keep one search off
        keep &= np.min(np.abs(kg[:, None] - lines[None, :]), axis=1) > search * kg
        if k == 1:
            keep &= np.min(np.abs(kg[:, None] - anchors[None, :]), axis=1) > 2.0 * search * kg
    keep &= np.abs(grid - np.rint(grid)) > 2.0 * search * grid
    if keep.sum() < count // 4:
        raise GearSimError("the bearing's lines leave no room for the background's decoy "
                           "orders; reduce the speed search")
    kept = grid[keep]
    pick = np.linspace(0, kept.shape[0] - 1, min(count, kept.shape[0])).astype(int)
    return np.asarray(kept[pick], dtype=np.float64)


def anchor_false_alarm(settings: Settings, bearings: int) -> float:
    """The false-alarm level of each characteristic line of a record read for ``bearings``
    bearings: the family's rate shared among every anchor read (Bonferroni). At 1 % for
    one bearing by three methods, 1 % / 15; before, each anchor stood at 1 % alone, and
    white noise passed one in 7 % of records, the healthy simulated rig in 20 %."""
    anchors = sum(len(anchor_orders(f, dict.fromkeys(MAIN.values(), 1.0))) for f in FAULTS)
    methods = len(set(settings.methods))      # a method named twice is read once
    return settings.family_false_alarm / (anchors * methods * max(bearings, 1))


def read_hypotheses(ses: Ses, shaft_hz: float, bearing: str, orders: Mapping[str, float],
                    settings: Settings = Settings(), bearings: int = 1) -> list[Hypothesis]:
    """Every fault type of one bearing, as one SES reads it, against its own decoys: the
    same series of lines at orders that belong to no bearing line and no shaft order."""
    h = settings.harmonics
    decoys = decoy_orders(orders, settings.decoys, h, settings.speed_search)
    # the cage's series lies below 1x: its decoys are orders of the same range
    cage_decoys = decoy_orders(orders, settings.decoys, 3, settings.speed_search, 0.15, 0.95,
                               sidebands=False)
    ratio = ses.power / ses.background
    df = float(ses.frequency_hz[1])
    shaft = shaft_line_bins(ratio, df, shaft_hz, settings.speed_search)
    out = []
    level = anchor_false_alarm(settings, bearings)
    for fault in FAULTS:
        full = series_orders(line_series(fault, h), orders, fault)
        mask = distinct(full, orders, fault, h, settings.speed_search)
        series = [line for line, k in zip(full, mask, strict=True) if k]
        search = settings.speed_search
        score, factor, at, counted = _series_score(ratio, df, shaft_hz, series,
                                          anchor_orders(fault, orders), search, shaft,
                                          level)
        null = []
        for d in cage_decoys if fault == "cage" else decoys:
            ds = [line for line, k in zip(series_orders(line_series(fault, h), orders, fault,
                                                        d), mask, strict=True) if k]
            scale = d / orders[MAIN[fault]]
            null.append(_series_score(ratio, df, shaft_hz, ds,
                                      [o * scale for o in anchor_orders(fault, orders)],
                                      search, shaft, level)[0])
        med = float(np.median(null))
        mad = 1.4826 * float(np.median(np.abs(np.asarray(null) - med)))
        # never narrower than white noise would make it: a record whose decoys all read
        # alike (a clean, flat background) must not turn a small excess into many sd
        spread = max(mad, NOISE_LINE_SD * np.sqrt(len(series)))
        sigma = (score - med) / spread
        # the record's own tail: the fault must also stand above every one of its decoys
        # (an empirical false-alarm rate under 1 in len(null) for this hypothesis)
        threshold = max(settings.threshold_sigma, (max(null) - med) / spread)
        # "counted": in the score; a line not counted was not read (no anchor stood, so
        # only the anchor's bin was, or it lies past the spectrum's end) or is "shared"
        lines = [{"line": label, "order": float(o), "frequency_hz": float(ses.frequency_hz[j]),
                  "over_background": float(ratio[j]), "counted": c,
                  **({} if c else {"not_read": True})}
                 for (label, o), j, c in zip(series, at, counted, strict=True)]
        # the lines left out as shared with another source, where they fall (for the figure)
        top = ratio.shape[0] - 1
        lines += [{"line": label, "order": float(o), "frequency_hz": float(ses.frequency_hz[j]),
                   "over_background": float(ratio[j]), "counted": False}
                  for (label, o), kept in zip(full, mask, strict=True) if not kept
                  for j in [min(top, round(o * shaft_hz * factor / df))]]
        out.append(Hypothesis(bearing, fault, ses.method, score, sigma, factor, lines,
                              threshold))
    return out


def diagnose_bearings(x: Array, fs: float, shaft_hz: float,
                      bearings: Mapping[str, Mapping[str, float]],
                      settings: Settings = Settings(),
                      shafts_hz: Mapping[str, float] | None = None) -> BearingDiagnosis:
    """Diagnose the bearings (name -> defect orders of its shaft, as Geometry.orders())
    of a record ``x`` sampled at ``fs``, each on a shaft turning at about ``shafts_hz[name]``
    (default: every one at ``shaft_hz``). Each is read in its own shaft's orders: its
    inner race's sidebands, its decoys above its own 1x and its cage's below it, its
    shaft's harmonics kept from its anchors (a gearbox's slow output shaft turns at a
    fifth of the input's, and all its bearing's lines lie below the input's 1x)."""
    if not np.all(np.isfinite(x)):
        raise GearSimError("the record has NaN or infinite samples; diagnose a clean record")
    if not bearings:
        raise GearSimError("no bearing geometry: nothing to diagnose")
    own = {name: (shaft_hz if shafts_hz is None else shafts_hz.get(name, shaft_hz))
           for name in bearings}
    for hz in [shaft_hz, *own.values()]:
        if not hz > 0.0 or not np.isfinite(hz):
            raise GearSimError(f"shaft speed {hz!r} Hz: expected a positive speed")
    if settings.ftf_alone not in ("ball", "cage"):
        raise GearSimError(f"ftf_alone {settings.ftf_alone!r}: expected ball or cage")
    top_hz = max(o * own[name] for name, orders in bearings.items() for o in orders.values())
    widest = (settings.harmonics + 1.5) * top_hz * (1.0 + settings.speed_search)
    if widest >= 0.5 * fs:
        raise GearSimError(f"shaft speed {max(own.values()):g} Hz: the bearing's "
                           f"{settings.harmonics} harmonics reach {widest:.0f} Hz, above half "
                           f"the sample rate ({0.5 * fs:g} Hz)")
    low_hz = min(o * own[name] for name, orders in bearings.items() for o in orders.values())
    n_needed = int(5 * fs / low_hz)
    if x.shape[0] < max(4096, n_needed):
        raise GearSimError(f"{x.shape[0]} samples: the diagnosis needs at least "
                           f"{max(4096, n_needed)} (5 periods of the slowest defect line)")
    specs = spectra(x, fs, widest, settings)
    hyps = [hyp for name, orders in bearings.items() for ses in specs.values()
            for hyp in read_hypotheses(ses, own[name], name, orders, settings, len(bearings))]
    # the cage is the diagnosis of exclusion: its FTF lines come with a race or element
    # fault too (unequal elements modulate an outer race's impacts, the load zone a ball's)
    races = [hh for hh in hyps if hh.fault != "cage"]
    best = max(races, key=lambda hh: hh.margin)
    if best.margin <= 1.0:
        best = max(hyps, key=lambda hh: hh.margin)
    # above every decoy, strictly: a hypothesis that ties its top decoy read the same line
    # a decoy did (a chipped tooth's comb through the cage's lines), which is no evidence
    called = best.margin > 1.0
    fault = best.fault if best.fault != "cage" else settings.ftf_alone
    return BearingDiagnosis(fault if called else "none", best.bearing if called else "",
                            best.sigma, best.threshold, best.method,
                            shaft_hz * best.speed_factor, hyps, specs)
