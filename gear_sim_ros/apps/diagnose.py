"""gear_sim diagnose: the fault a recording's accelerometer shows, with its evidence.

Reads gear/acceleration, each shaft's recorded speed and the machine (gear/parameters) of
a recording, simulated or imported alike, and runs analysis/bearing_diagnosis on every
bearing of every shaft with a recorded speed (bearings of the same geometry on one shaft
share their lines and are read once, named "1/1b").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gear_sim_ros.analysis.bearing_diagnosis import (
    GEARBOX_METHODS,
    METHODS,
    RIG_METHODS,
    BearingDiagnosis,
    Hypothesis,
    Settings,
    comb_speed,
    diagnose_bearings,
    ses_power,
)
from gear_sim_ros.analysis.envelope import ses_taper, tapered
from gear_sim_ros.analysis.severity import iso_band_hz, iso_zone, velocity_rms_mm_s
from gear_sim_ros.analysis.shaft_faults import ShaftReading, one_x_phase_spread, read_shaft
from gear_sim_ros.analysis.tsa import rising_edges
from gear_sim_ros.errors import GearSimError, RecordingError
from gear_sim_ros.io.measurement import available_memory, clipped_runs, flat_runs
from gear_sim_ros.io.reader import (
    Recording,
    gears_known,
    named_bearings,
    tacho_synthesized,
    topic_prefix,
)
from gear_sim_ros.model import stages
from gear_sim_ros.model.bearings import Geometry, on_shaft

COLOURS = {"outer": "tab:red", "inner": "tab:purple", "ball": "tab:orange",
           "cage": "tab:green"}


# The gears' indicators read on a single record, and what they are held against: a localized
# tooth fault makes the synchronous average's difference signal (FM4) and residual (NA4,
# normalised by its own variance when the record is its own baseline) impulsive; a healthy
# one is near Gaussian (kurtosis 3) or below (tones). The threshold is 3 plus
# threshold_sigma sampling standard deviations of a kurtosis estimated from tsa_points
# independent points, sqrt(24 / N): no baseline is needed, and small faults that only a
# trend against a baseline shows (gear_sim indicators, diagnostics_node) are not called.
GEAR_INDICATORS = ("fm4", "na4")


@dataclass
class RecordingDiagnosis:
    path: str
    diagnosis: BearingDiagnosis
    shafts_hz: dict[str, float]          # bearing label -> nominal shaft speed
    notes: list[str] = field(default_factory=list)
    gears: list[dict[str, Any]] = field(default_factory=list)
    severity: dict[str, Any] = field(default_factory=dict)   # ISO 20816-3 velocity RMS
    shaft: ShaftReading | None = None    # unbalance, misalignment, looseness

    def gear_call(self) -> dict[str, Any] | None:
        """The gear reading furthest over its threshold, if any is."""
        over = [g for g in self.gears if g["call"] != "none"]
        return max(over, key=lambda g: g["score"]) if over else None

    def deciding(self) -> Hypothesis:
        d = self.diagnosis
        pool = [h for h in d.hypotheses if h.method == d.method]
        key = d.fault if d.fault != "none" else max(pool, key=lambda h: h.sigma).fault
        return max((h for h in pool if h.fault == key), key=lambda h: h.sigma)

    def also_standing(self) -> list[dict[str, Any]]:
        """The other race and rolling-element faults (any bearing) that stand above their
        thresholds too, each by its strongest method: a record can hold two faults (a
        ball's defect marking a race), and the call names only the strongest. The cage is
        not listed: its FTF lines come with the other faults (diagnose_bearings)."""
        d = self.diagnosis
        out = []
        for bearing in sorted({x.bearing for x in d.hypotheses}):
            for fault in ("outer", "inner", "ball"):
                if bearing == d.bearing and fault == d.fault:
                    continue
                best = max((x for x in d.hypotheses
                            if x.fault == fault and x.bearing == bearing),
                           key=lambda x: x.margin)
                if best.margin > 1.0:
                    out.append({"fault": fault, "bearing": bearing, "method": best.method,
                                "score": round(best.sigma, 2),
                                "threshold": round(best.threshold, 2)})
        return sorted(out, key=lambda a: -a["score"] / a["threshold"])

    def summary(self) -> dict[str, Any]:
        d = self.diagnosis
        h = self.deciding()
        also = self.also_standing()
        gear = self.gear_call() if d.fault == "none" else None
        evidence = sorted((ln for ln in h.lines if ln["counted"]),
                          key=lambda ln: -ln["over_background"])[:6]
        per_fault = {f: {x.method: {"score": round(x.sigma, 2),
                                    "threshold": round(x.threshold, 2)}
                         for x in d.hypotheses if x.fault == f and x.bearing == h.bearing}
                     for f in ("outer", "inner", "ball", "cage")}
        shaft = self.shaft.summary() if self.shaft is not None else {}
        if d.fault == "none" and gear is None and shaft.get("call", "none") != "none":
            return {"fault": shaft["call"], "bearing": "",
                    "score": round(float(self.severity["velocity_rms_mm_s"]), 4),
                    "threshold": self.severity["iso_zone_ab_mm_s"],
                    "evidence": shaft["evidence"], "method": "velocity_spectrum",
                    "speed_hz": shaft["speed_hz"], "nominal_speed_hz": round(d.speed_hz, 4),
                    "scores": per_fault, "also_standing": also, "gears": self.gears,
                    "shaft_faults": shaft, **self.severity, "notes": self.notes,
                    "units": "score: the velocity RMS (mm/s, ISO 20816-3's band); threshold: "
                             "the zone A/B boundary, above which a shaft fault is called"}
        if gear is not None:
            return {"fault": "gear", "bearing": "", "shaft": gear["shaft"],
                    "score": gear["score"], "threshold": gear["threshold"],
                    "evidence": [{k: gear[k] for k in ("shaft", *GEAR_INDICATORS, "windows")}],
                    "method": "tsa_kurtosis", "speed_hz": round(d.speed_hz, 4),
                    "nominal_speed_hz": round(d.speed_hz, 4), "scores": per_fault,
                    "also_standing": also, "gears": self.gears, "shaft_faults": shaft,
                    **self.severity, "notes": self.notes,
                    "units": "score and threshold in sampling standard deviations of a "
                             "Gaussian difference signal's kurtosis"}
        return {"fault": d.fault, "bearing": d.bearing if d.fault != "none" else "",
                "score": round(d.score, 3), "threshold": round(d.threshold, 3),
                "evidence": [{k: (round(v, 3) if isinstance(v, float) else v)
                              for k, v in ln.items()} for ln in evidence],
                "method": d.method,
                "speed_hz": round(self.shafts_hz.get(h.bearing, 0.0) * h.speed_factor, 4),
                "nominal_speed_hz": round(self.shafts_hz.get(h.bearing, 0.0), 4),
                "scores": per_fault, "also_standing": also, "gears": self.gears,
                "shaft_faults": shaft, **self.severity, "notes": self.notes,
                "units": "score and threshold in robust standard deviations of the record's "
                         "own background (decoy orders)"}

    def report(self) -> list[str]:
        s = self.summary()
        if s["fault"] == "gear":
            lines = [f"{self.path}: gear fault on shaft {s['shaft']} (score {s['score']:.1f} "
                     f"against threshold {s['threshold']:g}, by the synchronous average's "
                     "kurtosis)"]
            lines += [f"  shaft {g['shaft']}: FM4 {g['fm4']:.2f}, NA4 {g['na4']:.2f} (median of "
                      f"{g['windows']} windows; threshold {g['kurtosis_threshold']:.2f}): "
                      f"{g['call']}" for g in self.gears]
            return lines
        head = (f"{self.path}: {s['fault']}" + (f" on bearing {s['bearing']}" if s["bearing"]
                                                else "")
                + f" (score {s['score']:.1f} against threshold {s['threshold']:g}, by "
                  f"{s['method']}; shaft {s['speed_hz']:.3f} Hz, nominal "
                  f"{s['nominal_speed_hz']:.3f} Hz)")
        if s["method"] == "velocity_spectrum":
            lines = [f"{self.path}: {s['fault']} ({s['score']:.2f} mm/s RMS, over zone A's "
                     f"{s['threshold']:g}; by the velocity spectrum's shaft orders)"]
            lines += [f"  {e}" for e in s["evidence"]]
        else:
            lines = [head, "  strongest lines of the deciding hypothesis (SES power over its "
                     "background):"]
            lines += [f"    {e['line']:>12} {e['frequency_hz']:9.2f} Hz  "
                      + (f"{e['over_background']:8.1f}x" if e["over_background"] < 1e5
                         else f"{e['over_background']:8.1e}x")   # a background of ~0
                      for e in s["evidence"]]
        lines += [f"  gears, shaft {g['shaft']}: FM4 {g['fm4']:.2f}, NA4 {g['na4']:.2f} "
                  f"(threshold {g['kurtosis_threshold']:.2f}): {g['call']}" for g in self.gears]
        if self.shaft is not None:
            sh = self.shaft
            lines.append("  shaft orders (velocity, mm/s RMS): " + ", ".join(
                f"{k} {v:.3g}" for k, v in sh.lines.items() if sh.present[k])
                + f"; {sh.call}" + (f" ({'; '.join(sh.evidence)})" if sh.evidence else ""))
        if self.severity:
            lo, hi = self.severity["iso_band_hz"]
            lines.append(f"  ISO 20816-3: zone {self.severity['iso_zone']}: "
                         f"{self.severity['velocity_rms_mm_s']:.2f} mm/s RMS, {lo:g}-{hi:g} Hz "
                         "(group 2, rigid foundation)")
        for a in s["also_standing"]:
            lines.append(f"  also above its threshold: {a['fault']} on bearing {a['bearing']} "
                         f"(score {a['score']:.1f} against {a['threshold']:g}, by "
                         f"{a['method']})")
        lines.append("  each fault type's score / threshold by method:")
        for fault, by in s["scores"].items():
            lines.append(f"    {fault:6} " + "  ".join(
                f"{m} {v['score']:6.1f}/{v['threshold']:<5.1f}" for m, v in by.items()))
        return lines


def speed_notes(result: BearingDiagnosis, x: np.ndarray, fs: float, shaft_hz: float,
                search: float) -> list[str]:
    """A note when the record's own 1x comb puts the shaft more than three quarters of the
    speed search from the speed given (a nominal rpm, or a file's speed field, that is
    off): the bearing lines are sought within +-search of the speed given."""
    # the record as it is: the 1x and its harmonics are what discrete/random separation
    # and pre-whitening take out
    ses = result.spectra.get("raw")
    if ses is None:
        whole = (0.0, 0.5 * fs)
        xt, w = tapered(x, ses_taper(fs, whole))
        ses = ses_power(xt, fs, whole, "raw", Settings().background_hz, w)
    seen = comb_speed(ses, shaft_hz)
    if seen is None or abs(seen / shaft_hz - 1.0) <= 0.75 * search:
        return []
    return [f"the record's 1x line and its harmonics put the shaft at {60.0 * seen:.0f} rpm, "
            f"{100.0 * (seen / shaft_hz - 1.0):+.1f} % from the {60.0 * shaft_hz:.0f} rpm "
            f"given; the bearing lines are sought within +-{100.0 * search:g} % of the speed "
            "given: if that speed is wrong, import again with the measured one (--rpm)"]


def diagnose_recording(path: str, namespace: str = "", window_s: float = 0.0,
                       line_hz: float | None = None,
                       family_false_alarm: float = Settings.family_false_alarm,
                       methods: tuple[str, ...] | None = None) -> RecordingDiagnosis:
    if methods is not None and (not methods or set(methods) - set(METHODS)):
        raise GearSimError(f"--methods {','.join(methods) or '(none)'}: expected some of "
                           f"{', '.join(METHODS)}, comma separated")
    with Recording(path) as rec:
        prefix = topic_prefix(rec, namespace, "gear/acceleration")
        params = rec.parameters(prefix)
        present = rec.topics()
        shafts = range(1, stages.count(params) + 2)
        wanted = {k: prefix + f"gear/shaft{k}_speed" for k in shafts}
        conditions = rec.conditions(namespace)
        # the tacho only where it was measured (or simulated): a synthesized one says
        # nothing of the 1x's phase, and reading it costs as much as the signal
        tacho_topic = prefix + "gear/tacho"
        own_tacho = tacho_topic in present and not tacho_synthesized(conditions)
        got = rec.series_of([prefix + "gear/acceleration",
                             *[w for w in wanted.values() if w in present],
                             *([tacho_topic] if own_tacho else [])],
                            optional=[*wanted.values(), tacho_topic])
    t, a = got[prefix + "gear/acceleration"]
    notes: list[str] = []
    if window_s > 0:
        keep = t >= t[-1] - window_s
        t, a = t[keep], a[keep]
    fs = float(params["accel_rate_hz"])
    check_memory(path, a.shape[0], fs, window_s)
    clipped = clipped_runs(a)
    if clipped:
        notes.append(f"{len(clipped)} clipped sections in the analysed samples (the first at "
                     f"{t[clipped[0][0]]:.3f} s, {sum(e - s for s, e in clipped)} samples): "
                     "the saturated samples are analysed as recorded")
    flat = flat_runs(a)
    if flat:
        notes.append(f"{len(flat)} flat sections in the analysed samples, the signal standing "
                     f"still (the first at {t[flat[0][0]]:.3f} s, "
                     f"{sum(e - s for s, e in flat)} samples): a dropout or a stuck sensor; "
                     "they are analysed as recorded; import a stretch without them (--start-s, "
                     "--end-s)")
    for c in conditions:
        if c.get("clipped_s"):
            notes.append(f"the import marked {len(c['clipped_s'])} clipped sections")
            break
    # an imported measurement names its bearings; the schema's defaults for the others
    # are not the machine's, so only those named are read
    named = named_bearings(conditions)
    if named is not None and not conditions[0].get("bearings"):
        notes.append("no bearing was named at import: bearing 1 read as the default "
                     "geometry (SKF 6205-2RS); give --bearing at import")
    bearings: dict[str, dict[str, float]] = {}
    speeds: dict[str, float] = {}
    reference = None
    for k, topic in wanted.items():
        if topic not in got:
            continue
        ts, rpm = got[topic]
        sel = (ts >= t[0]) & (ts <= t[-1])
        shaft_rpm = rpm[sel] if sel.any() else rpm
        hz = float(np.mean(shaft_rpm)) / 60.0
        if hz <= 0:
            continue
        if reference is None and float(np.ptp(shaft_rpm)) > Settings().speed_search * 60.0 * hz:
            # the search allows a steady speed off by up to its +-2 %; a run-up smears
            # every line over its whole range
            notes.append(f"shaft {k}'s speed varies over the analysed samples, "
                         f"{float(np.min(shaft_rpm)):.0f}-{float(np.max(shaft_rpm)):.0f} rpm "
                         f"({100 * float(np.ptp(shaft_rpm)) / (60.0 * hz):.0f} % of its mean): "
                         "its bearing lines smear over that range; read a steady stretch "
                         "(--window S)")
        reference = reference or hz
        alike: dict[tuple[float, ...], list[str]] = {}
        for b in on_shaft(k):
            if named is not None and b not in named:
                continue
            g = Geometry.from_params(params, b)
            key = (g.elements, round(g.element_diameter_mm, 3),
                   round(g.pitch_diameter_mm, 3), round(g.contact_angle_deg, 3))
            alike.setdefault(key, []).append(b)
        for names in alike.values():
            geometry = Geometry.from_params(params, names[0])
            label = "/".join(names)
            # in orders of its own shaft, read at that shaft's speed (diagnose_bearings)
            bearings[label] = dict(geometry.orders())
            speeds[label] = hz
    if not bearings or reference is None:
        raise RecordingError(f"{path}: no shaft speed recorded (gear/shaft<k>_speed): the "
                             "bearing lines cannot be placed")
    measured = bool(conditions and conditions[0].get("measured"))
    # a machine without a mesh (stages 0, the cwru_rig preset) has no mesh modulation in
    # its raw envelope: it is read by all three methods, as a measurement without gears is
    geared = gears_known(conditions)
    has_gears = stages.count(params) >= 1 and geared
    settings = Settings(methods=methods or (GEARBOX_METHODS if has_gears else RIG_METHODS),
                        family_false_alarm=family_false_alarm)
    x = a - np.mean(a)
    result = diagnose_bearings(x, fs, reference, bearings, settings, speeds)
    notes += speed_notes(result, x, fs, reference, settings.speed_search)
    gears: list[dict[str, Any]] = []
    if not geared:
        notes.append("the machine's gears are not known (no --preset or --params at "
                     "import): the gears are not diagnosed")
    elif prefix + "gear/tacho" in present and stages.count(params) >= 1:
        gears = gear_readings(path, namespace, Settings().threshold_sigma, notes)
    band = iso_band_hz(60.0 * reference)
    velocity = velocity_rms_mm_s(a, fs, band)
    zones = (float(params["iso_zone_ab_mm_s"]), float(params["iso_zone_bc_mm_s"]),
             float(params["iso_zone_cd_mm_s"]))
    severity = {"velocity_rms_mm_s": round(velocity, 4), "iso_zone": iso_zone(velocity, zones),
                "iso_band_hz": list(band), "iso_zone_ab_mm_s": zones[0]}
    spread = float("nan")
    tacho = got.get(tacho_topic)
    if tacho is not None and int(params["tacho_shaft"]) == 1:
        tt, tv = tacho
        if window_s > 0:
            keep_t = tt >= tt[-1] - window_s
            tt, tv = tt[keep_t], tv[keep_t]
        pulses = rising_edges(tt, tv, 0.5 * (float(np.min(tv)) + float(np.max(tv))))
        spread, _ = one_x_phase_spread(a, fs, pulses - t[0], int(params["tacho_ppr"]))
    shaft = read_shaft(a, fs, reference, velocity, zones[0], phase_spread_deg=spread,
                       line_hz=line_hz if line_hz is not None else (
                           float(params["motor_line_frequency_hz"])
                           if float(params.get("motor_magnetic_force_n", 0.0)) > 0.0
                           and not measured else 0.0))
    return RecordingDiagnosis(path, result, speeds, notes, gears, severity, shaft)


# what the diagnosis holds at its peak per sample analysed, measured: 219 bytes for a
# record of 7.68 million samples (the three methods' spectra, the DRS residual, the
# kurtogram's bands, the recording's series), with headroom
BYTES_PER_SAMPLE = 256
MEMORY_SHARE = 0.5


def check_memory(path: str, n: int, fs: float, window_s: float) -> None:
    """Refuse to diagnose more samples than half this machine's free memory holds, naming
    the longest --window that fits: a file import accepted (a quarter of the memory for its
    samples) would need several times the memory to diagnose whole."""
    avail = available_memory()
    need = BYTES_PER_SAMPLE * n
    if avail and need > MEMORY_SHARE * avail:
        fits = MEMORY_SHARE * avail / BYTES_PER_SAMPLE / fs
        what = f"its last {window_s:g} s" if window_s > 0 else f"all of it, {n / fs:.0f} s"
        raise RecordingError(
            f"{path}: diagnosing {what} ({n} samples at {fs:g} Hz) needs about "
            f"{_size(need)}, more than {MEMORY_SHARE:.0%} of the {_size(avail)} of memory "
            f"available: diagnose a stretch with --window S (S up to {int(fits)})")


def _size(n: float) -> str:
    return f"{n / 2 ** 30:.1f} GiB" if n >= 2 ** 30 else f"{n / 2 ** 20:.0f} MiB"


def gear_readings(path: str, namespace: str, sigma: float, notes: list[str]
                  ) -> list[dict[str, Any]]:
    """Each shaft's median FM4 and NA4 over the recording's indicator windows, against
    3 + sigma sqrt(24 / tsa_points) (GEAR_INDICATORS' note)."""
    from gear_sim_ros.apps.trend import extract
    from gear_sim_ros.model.schema import defaults

    try:
        ex = extract(path, "acceleration", namespace)
    except GearSimError as exc:
        notes.append(f"the gears are not diagnosed: {exc}")
        return []
    notes.extend(ex.notes)
    points = int(defaults(["diagnostics"])["tsa_points"])
    sd = float(np.sqrt(24.0 / points))
    limit = 3.0 + sigma * sd
    out = []
    for shaft in sorted({int(r["shaft"]) for r in ex.rows}):
        values = {}
        for name in GEAR_INDICATORS:
            x = ex.column(name, shaft)
            x = x[np.isfinite(x)]
            values[name] = float(np.median(x)) if x.size else float("nan")
        top = max(v for v in values.values() if np.isfinite(v)) if any(
            np.isfinite(v) for v in values.values()) else float("nan")
        score = (top - 3.0) / sd if np.isfinite(top) else float("nan")
        out.append({"shaft": shaft, **{k: round(v, 4) for k, v in values.items()},
                    "windows": int(ex.column("fm4", shaft).size),
                    "kurtosis_threshold": round(limit, 4), "score": round(score, 3),
                    "threshold": sigma, "call": "tooth" if np.isfinite(top) and top >= limit
                    else "none"})
    return out


def plot_diagnosis(result: RecordingDiagnosis, output: str) -> None:
    """The SES that decided, the deciding fault's lines marked, each over its background."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = result.diagnosis
    h = result.deciding()
    ses = d.spectra[d.method]
    top = max(ln["frequency_hz"] for ln in h.lines) * 1.15
    # dashed: the lines the score counts; dotted grey: those it leaves out as shared with
    # another source (a shaft order, another fault's line)
    keep = ses.frequency_hz <= top
    fig, ax = plt.subplots(figsize=(10, 4.8), constrained_layout=True)
    ax.plot(ses.frequency_hz[keep], ses.power[keep] / ses.background[keep], lw=0.6,
            color="tab:blue", label="SES power over its running-median background")
    for ln in h.lines:
        colour = COLOURS.get(h.fault, "k") if ln["counted"] else "0.55"
        ax.axvline(ln["frequency_hz"], color=colour, ls="--" if ln["counted"] else ":",
                   lw=0.8, alpha=0.7)
        aside = "" if ln["counted"] else " (not read)" if ln.get("not_read") else " (shared)"
        ax.text(ln["frequency_hz"], 0.99, ln["line"] + aside,
                rotation=90, fontsize=7, va="top", ha="right", color=colour,
                transform=ax.get_xaxis_transform())
    ax.set_yscale("log")
    ax.set_xlim(0, top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("SES power / background")
    lo, hi = ses.band_hz
    call = d.fault if d.fault != "none" else f"none (the strongest: {h.fault})"
    ax.set_title(f"{result.path}: {call}, score {d.score:.1f} (threshold {d.threshold:.1f}) "
                 f"by {d.method}, band {lo:.0f}-{hi:.0f} Hz, shaft "
                 f"{d.speed_hz:.3f} Hz", fontsize=9)
    ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    ax.set_ylim(top=max(10.0, float(np.max(ses.power[keep] / ses.background[keep]))) * 30)
    try:
        fig.savefig(output, dpi=120)
    except (OSError, ValueError) as exc:
        raise GearSimError(f"{output}: cannot write the figure: {exc}") from None
    plt.close(fig)
