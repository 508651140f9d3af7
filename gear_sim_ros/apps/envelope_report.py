"""gear_sim envelope: the kurtogram and the squared envelope spectrum of a recording's
casing acceleration, each bearing's defect frequencies marked.

The last ``window_s`` seconds of gear/acceleration are pre-whitened (cepstral
pre-whitening: the gear meshes out), the band is the indicators' (envelope_band_low_hz ..
envelope_band_high_hz), the one given, or the fast kurtogram's most impulsive
(analysis/envelope.fast_kurtogram, Antoni's 1/3-binary bands), and the SES
of that band is drawn with BPFO, BPFI, BSF (and 2 x BSF) and FTF of each bearing at its
shaft's mean speed in the window, with their first three harmonics.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gear_sim_ros.analysis.envelope import (
    MAX_LEVEL,
    band_taper,
    fast_kurtogram,
    peak_near,
    prewhiten,
    squared_envelope_spectrum,
    tapered,
)
from gear_sim_ros.errors import GearSimError, RecordingError
from gear_sim_ros.io.reader import Recording, topic_prefix
from gear_sim_ros.model import stages
from gear_sim_ros.model.bearings import Geometry, on_shaft

STYLES = ("--", ":", "-.", (0, (1, 3)), (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))
DEFECTS = {"bpfo": ("tab:red", "outer"), "bpfi": ("tab:purple", "inner"),
           "bsf": ("tab:orange", "ball"), "ftf": ("tab:green", "cage")}


def envelope_figure(path: str, output: str, namespace: str = "", window_s: float = 2.0,
                    band_hz: Sequence[float] | None = None) -> dict[str, Any]:
    """Draw the figure; return what it shows (band, SK, each defect line's SES over the
    background) for the command to print. ``band_hz``: None for the recording's
    envelope_band_low_hz/high_hz (the live indicators' band), empty for the kurtogram's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with Recording(path) as rec:
        prefix = topic_prefix(rec, namespace, "gear/acceleration")
        params = rec.parameters(prefix)
        named = rec.measured_bearings(namespace)
        t, a = rec.series(prefix + "gear/acceleration")
        shafts = range(1, stages.count(params) + 2)
        wanted = [prefix + f"gear/shaft{k}_speed" for k in shafts]
        present = rec.topics()
        got = rec.series_of([w for w in wanted if w in present], optional=wanted)
        speeds = {k: got[w] for k, w in zip(shafts, wanted, strict=True) if w in got}
    fs = float(params["accel_rate_hz"])
    keep = t >= t[-1] - window_s
    if keep.sum() < 4096:
        raise RecordingError(f"{path}: {keep.sum()} accelerometer samples in the last "
                             f"{window_s:g} s; the envelope needs at least 4096")
    # tapered before the one FFT of pre-whitening, as the diagnosis's records are
    # (bearing_diagnosis.spectra): its wrap-around step is no impulse of the machine's
    x, taper = tapered(a[keep], band_taper(MAX_LEVEL))
    x = prewhiten(x)
    kg = fast_kurtogram(x, fs)
    given = band_hz if band_hz is not None else (float(params["envelope_band_low_hz"]),
                                                 float(params["envelope_band_high_hz"]))
    band = kg.band_hz if not given else (float(given[0]), float(given[1]))
    f, ses = squared_envelope_spectrum(x, fs, band, taper)
    lines: dict[str, float] = {}
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7.5), constrained_layout=True)
    grid = (np.arange(1024) + 0.5) / 1024          # in parts of fs/2
    image = np.array([np.maximum(k[np.minimum((grid * k.size).astype(int), k.size - 1)], 0.0)
                      for k in kg.kurtosis])
    top.imshow(image, aspect="auto", origin="lower", extent=(0, 0.5 * fs / 1e3, -0.5,
               len(kg.levels) - 0.5), cmap="viridis", interpolation="nearest")
    top.set_yticks(range(len(kg.levels)), [f"{lv:g} ({0.5 * fs / 2 ** lv / 1e3:.2g} kHz)"
                                          for lv in kg.levels])
    top.axvspan(band[0] / 1e3, band[1] / 1e3, fill=False, ec="w", lw=1.5)
    top.set_xlabel("frequency [kHz]")
    top.set_ylabel("level (band width)")
    top.set_title(f"fast kurtogram of the pre-whitened acceleration (last {window_s:g} s): band "
                  f"{band[0]:.0f}-{band[1]:.0f} Hz{' (its largest SK)' if not given else ''}"
                  f"; largest SK {kg.peak:.2f} at {kg.band_hz[0]:.0f}-{kg.band_hz[1]:.0f} Hz",
                  fontsize=9)
    top_f = 0.0
    row = 0
    for shaft, (_, rpm) in speeds.items():
        shaft_hz = float(np.mean(rpm[-max(1, int(window_s * 50)):])) / 60.0
        # the shaft's bearings by geometry: two alike share their lines ("1/1b")
        alike: dict[Geometry, list[str]] = {}
        for b in on_shaft(shaft):
            if named is None or b in named:
                alike.setdefault(Geometry.from_params(params, b), []).append(b)
        for geometry, names in alike.items():
            label, orders = "/".join(names), geometry.orders()
            keep_f = (f > 0.5) & (f < min(4.0 * max(orders.values()) * shaft_hz + 2.0 * shaft_hz,
                                          band[1] - band[0]))   # a band's SES ends at its width
            background = float(np.median(ses[keep_f]))
            for name, (colour, _) in DEFECTS.items():
                hz = orders[name] * shaft_hz
                top_f = max(top_f, 3.3 * hz)
                for k in (1, 2, 3):
                    bottom.axvline(k * hz, color=colour, ls=STYLES[row % len(STYLES)], lw=0.8,
                                   alpha=0.9 if k == 1 else 0.4)
                bottom.text(hz, 1.0 + 0.035 * row, f"{name}{label}", color=colour, fontsize=7,
                            ha="center", va="bottom", transform=bottom.get_xaxis_transform())
                # within slip's 2 %, and at least the resolution of the window
                tolerance = max(0.02, 1.5 * float(f[1] - f[0]) / hz)
                lines[f"bearing{label}_{name}"] = peak_near(f, ses, hz, tolerance)[1] / background
            row += 1
    bottom.plot(f, ses, lw=0.7, color="tab:blue")
    bottom.set_xlim(0, top_f or 500.0)
    bottom.set_xlabel("frequency [Hz]  (each shaft's bearings: dashed shaft 1, dotted 2, "
                      "dash-dot 3 ...; first three harmonics)")
    bottom.set_ylabel("squared envelope spectrum")
    bottom.set_title(f"SES of {band[0]:.0f}-{band[1]:.0f} Hz", fontsize=9, pad=16)
    try:
        fig.savefig(output, dpi=120)
    except (OSError, ValueError) as exc:
        raise GearSimError(f"{output}: cannot write the figure: {exc}") from None
    plt.close(fig)
    return {"band_hz": band, "kurtosis": kg.peak, "kurtogram_band_hz": kg.band_hz,
            "lines": lines}


def cmd_envelope(args: Any) -> int:
    band: list[float] | None = None
    if args.band == "kurtogram":
        band = []
    elif args.band:
        try:
            band = [float(x) for x in args.band.split(",")]
        except ValueError:
            band = []
        if len(band) != 2 or not 0 <= band[0] < band[1]:
            raise GearSimError(f"--band {args.band!r}: expected LOW,HIGH in Hz with "
                               "0 <= LOW < HIGH")
    if not args.window > 0:
        raise GearSimError(f"--window {args.window!r}: expected seconds > 0")
    out = envelope_figure(args.recording, args.output, args.namespace or "", args.window, band)
    lo, hi = out["band_hz"]
    klo, khi = out["kurtogram_band_hz"]
    print(f"band {lo:.0f}-{hi:.0f} Hz (the kurtogram's largest SK: {out['kurtosis']:.2f} at "
          f"{klo:.0f}-{khi:.0f} Hz); SES line over background: "
          + ", ".join(f"{k} {v:.1f}" for k, v in out["lines"].items()))
    print(f"gear_sim: wrote {args.output}", file=__import__("sys").stderr)
    return 0




