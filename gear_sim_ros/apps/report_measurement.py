"""gear_sim report of a recording without the gear pair's signals (an imported measurement):
the accelerometer's last shaft revolution and its spectrum, one column per recording.

The paper's four panels need gear/p, which a measurement does not have; the casing rows
are what it has. The spectrum marks the shaft's orders; a machine whose gears are known
(imported with --preset or --params) also gets its meshes marked, as in the casing rows of
a simulated report, at the speed its mesh line gives where its tacho was synthesized
(apps.measured_speed).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gear_sim_ros.analysis.spectrum import amplitude_spectrum
from gear_sim_ros.apps.measured_speed import tacho_time_scale
from gear_sim_ros.apps.report_casing import mark_orders, plot_history
from gear_sim_ros.errors import GearSimError
from gear_sim_ros.io.reader import Recording, topic_prefix


@dataclass(frozen=True)
class MeasurementRun:
    name: str
    rms: float
    peak: float
    speed_rpm: float
    fs_hz: float


def is_measurement(path: str | Path, namespace: str = "") -> bool:
    """A recording with an accelerometer and no gear/p (what gear_sim import writes)."""
    with Recording(path) as rec:
        topics = rec.topics()
    prefix = f"/{namespace.strip('/')}/" if namespace.strip("/") else "/"
    return prefix + "gear/p" not in topics and prefix + "gear/acceleration" in topics


def measurement_report(paths: Sequence[str | Path], output: str | Path, window_s: float,
                       namespace: str = "") -> list[MeasurementRun]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(paths), figsize=(5.5 * len(paths), 7), squeeze=False,
                             constrained_layout=True)
    runs = []
    for c, path in enumerate(paths):
        with Recording(path) as rec:
            prefix = topic_prefix(rec, namespace, "gear/acceleration")
            params = rec.parameters(prefix)
            conds = rec.conditions(namespace)
            got = rec.series_of([prefix + "gear/acceleration", prefix + "gear/tacho",
                                 prefix + "gear/shaft1_speed"],
                                optional=[prefix + "gear/tacho", prefix + "gear/shaft1_speed"])
            # a synthesized tacho's speed set right by the mesh line, as the averages are
            scale, _ = tacho_time_scale(rec, prefix, namespace, got)
        t, a = got[prefix + "gear/acceleration"]
        keep = t >= t[-1] - window_s
        casing: dict[str, Any] = {"acceleration": (t[keep], a[keep])}
        if prefix + "gear/tacho" in got:
            tt, lv = got[prefix + "gear/tacho"]
            tt = tt * scale
            casing["tacho"] = (tt[tt >= t[keep][0]], lv[tt >= t[keep][0]])
        rpm = float(np.mean(got[prefix + "gear/shaft1_speed"][1])) if (
            prefix + "gear/shaft1_speed" in got) else float(params["input_speed_rpm"])
        rpm /= scale
        params = {**params, "input_speed_rpm": rpm}
        plot_history(axes[0, c], casing, params)
        spec = amplitude_spectrum(a[keep], float(params["accel_rate_hz"]))
        ax = axes[1, c]
        ax.plot(spec.frequency_hz, spec.amplitude, lw=0.6)
        ax.set_yscale("log")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("amplitude [m/s^2]")
        gears_known = not conds or not conds[0].get("measured") or conds[0].get("gears_known")
        top = float(spec.frequency_hz[-1])
        if gears_known:
            mark_orders(ax, params, top)
        for k in range(1, 6):
            ax.axvline(k * rpm / 60.0, color="tab:green", ls=":", lw=0.7)
        ax.set_title(f"{Path(path).name}: spectrum of the last {window_s:g} s (dotted: shaft "
                     f"orders 1-5 at {rpm:.1f} rpm" + ("; meshes marked)" if gears_known
                                                        else ")"), fontsize=8)
        ax.set_xlim(0, min(top, 40 * rpm / 60.0 * 10))
        runs.append(MeasurementRun(Path(path).name, float(np.sqrt(np.mean(a[keep] ** 2))),
                                   float(np.max(np.abs(a[keep]))), rpm,
                                   float(params["accel_rate_hz"])))
    try:
        fig.savefig(output, dpi=110)
    except (OSError, ValueError) as exc:
        raise GearSimError(f"{output}: cannot write the figure: {exc}") from None
    finally:
        plt.close(fig)
    return runs
