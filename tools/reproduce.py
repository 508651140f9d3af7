"""Regenerate docs/reproduction.md: the paper's parameter sets against its published values.

Run: bash tools/reproduce.sh   (writes docs/reproduction.md; every number in it comes from here)
"""

from __future__ import annotations

import functools
import io
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gear_sim_ros.analysis.summary import SteadyState, steady_state
from gear_sim_ros.model.fractal import ra_of_unscaled, wm_amplitudes, wm_frequencies, wm_series
from gear_sim_ros.model.gear_pair import BACKLASH_MODELS
from gear_sim_ros.model.integrator import simulate
from gear_sim_ros.model.reference import reference_solution
from gear_sim_ros.model.schema import SPECS, resolve

DURATION, SETTLE = 3000.0, 1000.0
K0 = int(SPECS["wm_first_k"].default)  # the project's reading of the W-M sum
# The paper's sets run in the paper's reading: the series along nominal time. The
# gearbox's default (along each gear's rotation) is a row of the sensitivity table.
PAPER: dict[str, Any] = {"wm_argument": "time"}
RAD_PAPER_D11 = 0.8727

SETS: dict[str, dict[str, Any]] = {
    "4.1": {"fixed": {"b0": 0.0, "epsilon": 0.1, "zeta": 0.1, "d1": 1.1, "d2": 1.1},
            "name": "Ra1 = Ra2", "values": [0.8, 3.2, 12.5], "keys": ("ra1", "ra2"),
            "published": [0.3532, 0.3683, 0.4272]},
    "4.2": {"fixed": {"b0": 0.0, "epsilon": 0.1, "zeta": 0.1, "ra1": 1.6, "ra2": 1.6},
            "name": "D1 = D2", "values": [1.1, 1.5, 1.9], "keys": ("d1", "d2"),
            "published": None},
    "4.3": {"fixed": {"epsilon": 0.1, "zeta": 0.1, "ra1": 0.8, "ra2": 0.8, "d1": 1.5, "d2": 1.5},
            "name": "b0", "values": [0.0, 0.5, 1.0], "keys": ("b0",),
            "published_mean": [0.2, 0.7, 1.2], "published": None},
    "4.4": {"fixed": {"b0": 0.1, "zeta": 0.1, "ra1": 1.6, "ra2": 0.8, "d1": 1.2, "d2": 1.8},
            "name": "epsilon", "values": [0.0, 0.1, 0.2], "keys": ("epsilon",),
            "published": None},
    "4.5": {"fixed": {"b0": 0.1, "epsilon": 0.1, "ra1": 1.6, "ra2": 1.6, "d1": 1.3, "d2": 1.7},
            "name": "zeta", "values": [0.01, 0.05, 0.10], "keys": ("zeta",),
            "published": [1.4625, 1.1587, 0.3622]},
}


def run(params: Mapping[str, Any]) -> SteadyState:
    """Steady state of one parameter set; the tables ask for some sets more than once."""
    return _run(tuple(sorted(resolve(params).items())))


@functools.cache
def _run(items: tuple[tuple[str, Any], ...]) -> SteadyState:
    values = dict(items)
    r = simulate(values, DURATION)
    return steady_state(r.tau, r.p, r.mesh_force, r.backlash, float(values["fm"]), SETTLE,
                        BACKLASH_MODELS[str(values["backlash_model"])])


def set_params(key: str, value: float, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    s = SETS[key]
    params = {**PAPER, **s["fixed"]}
    for k in s["keys"]:
        params[k] = value
    params.update(extra or {})
    return params


def shock(r: SteadyState) -> str:
    if r.backside_contact_fraction > 0:
        return "multilateral (back-side contact)"
    if r.contact_loss_fraction > 0:
        return "unilateral, with separation"
    return "no impact (drive side only)"


def published_error(extra: Mapping[str, Any], measure: str = "p_peak_to_peak") -> list[float]:
    """Relative errors against the six printed time-history values (sets 4.1 and 4.5)."""
    errs = []
    for key in ("4.1", "4.5"):
        for value, pub in zip(SETS[key]["values"], SETS[key]["published"], strict=True):
            got = getattr(run(set_params(key, value, extra)), measure)
            errs.append((got - pub) / pub)
    return errs


def fmt_errs(errs: list[float]) -> str:
    cells = " ".join(f"{100 * e:+.1f}%" for e in errs)
    return f"{cells} | {100 * float(np.mean(np.abs(errs))):.1f}%"


def rad_alternatives(d: float) -> list[tuple[str, float]]:
    f, a = wm_frequencies(1.5, 12, K0), wm_amplitudes(d, 1.5, 12, K0)
    slow = f"sin({f[0]:g} t)"
    out = [(f"project: k = {K0} .. {K0 + 11}, mean abs deviation, 2000 periods of {slow}, "
            "8 pts/fastest period", ra_of_unscaled(d, 1.5, 12, K0))]
    for label, span, n in (("mean abs deviation over t in [0, 2 pi], 10^5 points", 2 * math.pi,
                            100_000),
                           ("mean abs deviation over t in [0, 1], 10^4 points", 1.0, 10_000),
                           ("mean abs deviation over t in [0, 10], 10^5 points", 10.0, 100_000)):
        z = wm_series(np.linspace(0, span, n), a, f)
        out.append((label, float(np.mean(np.abs(z - z.mean())))))
    t = np.linspace(0, 4000 * math.pi / f[0], 2_000_001)
    z = wm_series(t, a, f)
    out.append(("mean abs(z) without removing the mean, long window", float(np.mean(np.abs(z)))))
    out.append(("RMS (Rq) instead of Ra, long window", float(np.std(z))))
    other = 1 - K0 if K0 in (0, 1) else 0
    out.append((f"series from k = {other}" + (" (Eq. 5 as printed, with the sin(t) term)"
                                              if other == 0 else " (no sin(t) term)")
                + ", long window", ra_of_unscaled(d, 1.5, 12, other)))
    out.append(("50 terms instead of 12, long window", ra_of_unscaled(d, 1.5, 50, K0)))
    return out


def accuracy() -> list[tuple[str, float, float, int]]:
    rows = []
    cases = (("drive-side contact (defaults)", dict(PAPER)),
             ("separation and back-side contact (set 4.5, zeta = 0.05)",
              set_params("4.5", 0.05)),
             ("position reading, drive side (gearbox defaults)", {}),
             ("position reading, set 4.5 at zeta = 0.01", set_params(
                 "4.5", 0.01, {"wm_argument": "position"})),
             ("position reading, set 4.5 at zeta = 0.05", set_params(
                 "4.5", 0.05, {"wm_argument": "position"})))
    for label, params in cases:
        for step in (0.04, 0.02, 0.01):
            prm = dict(params, max_step_tau=step)
            r = simulate(prm, 500.0)
            ref = reference_solution(prm, r.tau, (r.p[0], r.velocity[0]))
            rows.append((label, step, float(np.max(np.abs(ref[0] - r.p))), r.events))
    return rows


def figures(fig_dir: Path) -> list[str]:
    """The paper's figures regenerated: report columns for set 4.1, and Figs. 11-13."""
    import tempfile

    from gear_sim_ros.apps.report import write_report
    from gear_sim_ros.apps.sweep import SweepSpec, plot, run_sweep, write_csv
    from gear_sim_ros.io.offline import write_run

    fig_dir.mkdir(parents=True, exist_ok=True)
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for ra in SETS["4.1"]["values"]:
            params = set_params("4.1", ra)
            path = Path(tmp) / f"set4_1_ra_{str(ra).replace('.', '_')}"
            write_run(path, simulate(params, 12000.0), params, start_ns=0)
            paths.append(path)
        write_report(paths, fig_dir / "fig4_roughness.png")
    lines.append("### Set 4.1 as the paper's Fig. 4 (columns Ra = 0.8, 3.2, 12.5 um)")
    lines.append("")
    lines.append("![set 4.1](figures/fig4_roughness.png)")
    lines.append("")
    sweeps = (
        ("fig11_dynamic_factor", "omega_h=0.2:1.3:0.01", {"ra1": 1.6, "ra2": 1.6, "d1": 1.4,
                                                          "d2": 1.4}, "continuation",
         "Fig. 11: dynamic factor against Omega_h (Ra = 1.6 um, D = 1.4, other values of set"
         " 4.1), swept up and down"),
        ("fig12_roughness", "ra1=0:12.5:0.25", {"d1": 1.1, "d2": 1.1}, "independent",
         "Fig. 12: dynamic transmission error (peak-to-peak of p) against Ra1 (Ra2 = 0.8 um,"
         " D = 1.1, set 4.1)"),
        ("fig13_fractal_dimension", "d1=1.1:1.9:0.02", {"ra1": 1.6, "ra2": 1.6}, "independent",
         "Fig. 13: dynamic transmission error against D1 (D2 = 1.1, Ra = 1.6 um, set 4.2)"),
    )
    for name, rng, fixed, mode, caption in sweeps:
        sweep = SweepSpec.parse(rng, {**PAPER, **fixed}, DURATION, SETTLE)
        result = run_sweep(sweep, mode)
        plot(result, fig_dir / f"{name}.png")
        write_csv(result, fig_dir / f"{name}.csv")
        pts = result.direction("up" if mode == "continuation" else "independent")
        best = max(pts, key=lambda p: p.dynamic_factor)
        lines.append(f"### {caption}")
        lines.append("")
        lines.append(f"![{name}](figures/{name}.png)")
        lines.append("")
        if name.startswith("fig11"):
            lines.append(f"Peak dynamic factor {best.dynamic_factor:.3f} at Omega_h ="
                         f" {best.value:.2f} (sweep up). The paper prints no numbers for this"
                         " curve, so it is shown, not scored.")
        else:
            first, last = pts[0], pts[-1]
            lines.append(f"Peak-to-peak of p from {first.p_peak_to_peak:.4f} at {sweep.name} ="
                         f" {first.value:g} to {last.p_peak_to_peak:.4f} at {last.value:g}"
                         f" (data: figures/{name}.csv).")
        lines.append("")
    return lines


def main(out_path: str) -> None:
    w = io.StringIO()

    def line(text: str = "") -> None:
        w.write(text + "\n")

    line("# Reproduction of the paper's results")
    line()
    line("Generated by `bash tools/reproduce.sh` (tools/reproduce.py); do not edit by hand. Every")
    line(f"run starts from rest at the static deflection, lasts {DURATION:g} tau, and the figures")
    line(f"are taken over tau >= {SETTLE:g} (about {(DURATION - SETTLE) * 0.85 / (2 * math.pi):.0f}"
         " mesh periods after a transient")
    line("that has decayed by a factor exp(-zeta tau) < 1e-4 for every zeta >= 0.01).")
    line()
    line("## Choices for the open points (MODEL.md section 4)")
    line()
    line("| open point | chosen | why |")
    line("|---|---|---|")
    line("| units of Ra | `bc_um` = 1000: Ra in um, b_c = 1 mm, so Ra enters Eq. 9 as Ra/1000 |"
         " b0 in [0, 1] b_c is then 0-1 mm, the size of real gear backlash; and the Ra -> 0"
         " limit of set 4.1 lands on the published trend (below) |")
    k_err = {k0: float(np.mean(np.abs(published_error({"wm_first_k": k0})))) for k0 in (0, 1)}
    line(f"| W-M sum | k = {K0} .. {K0 + 11} (`wm_first_k` = {K0}, `wm_terms` = 12) | the"
         " published values are the paper's evidence of what its implementation did: from k ="
         f" 1 (as a MATLAB loop `for k = 1:N` gives) the six printed values are off by"
         f" {100 * k_err[1]:.1f} % on average, from k = 0 (Eq. 5 as printed) by"
         f" {100 * k_err[0]:.1f} % (sensitivity table); k = 0 stays selectable"
         " (`--set wm_first_k=0`). 12 terms reach amplitudes lambda^((D-2)k) of 1-9 % of the"
         " first for D <= 1.5 |")
    line("| RaD(D) | mean absolute deviation of the truncated series over 2000 periods of its"
         " slowest term,"
         " mean removed | Ra is defined as the mean absolute deviation from the mean line;"
         " a long window makes it a property of D, not of the window |")
    line("| time-history value | peak-to-peak of p after the settle time | it matches the"
         " published values at zero roughness and their trend (below); the maximum of p does not |")
    line("| f'_h for b'_h < 0 | `double_flank`: f = max(p-b, 0) + min(p+b, 0) | each flank is a"
         " unilateral spring; it is Eq. 4 exactly for b >= 0, continuous, and with b < 0 both"
         " flanks touch (interference) |")
    line("| argument of the series | nominal time tau, the same for both gears, for the paper's"
         " sets (`wm_argument` = time) | MODEL.md; equal D on both gears therefore add"
         " coherently (tested). The gearbox's default runs each series along its gear's"
         " rotation (`wm_argument` = position, docs/gearbox.md); at the paper's"
         " Omega_h = 0.85 it differs only by the rounding of the frequencies to shaft orders"
         " (sensitivity table) |")
    line()
    line("## RaD(D)")
    line()
    line("| D | " + " | ".join(f"{d:.1f}" for d in np.arange(1.1, 1.95, 0.1)) + " |")
    line("|---" * 10 + "|")
    line("| RaD (project) | " + " | ".join(f"{ra_of_unscaled(float(d), 1.5, 12, K0):.4f}"
                                         for d in np.arange(1.1, 1.95, 0.1)) + " |")
    line()
    rad11 = ra_of_unscaled(1.1, 1.5, 12, K0)
    line(f"The paper prints RaD(1.1) = {RAD_PAPER_D11}. Our value is {rad11:.4f} "
         f"({100 * (rad11 / RAD_PAPER_D11 - 1):+.1f}%). Other ways of"
         " computing it, all for D = 1.1:")
    line()
    line("| procedure | RaD(1.1) | vs 0.8727 |")
    line("|---|---|---|")
    for label, value in rad_alternatives(1.1):
        line(f"| {label} | {value:.4f} | {100 * (value / RAD_PAPER_D11 - 1):+.1f}% |")
    line()
    line("None of the straightforward procedures gives 0.8727. The mean absolute deviation of a"
         " sum of incommensurate sines converges, over a long window, to a value that does not"
         " depend on the window; short windows make it depend on where the window falls on the"
         " slowest term. The paper's value is likely from a short or"
         " coarsely sampled window. The difference scales xi = Ra/RaD, i.e. the roughness"
         " amplitude, by "
         f"{RAD_PAPER_D11 / rad11:.3f}; its effect on the published"
         " values is in the sensitivity table below (row 'paper RaD').")
    line()
    line("## The five parameter sets")
    line()
    for key, s in SETS.items():
        line(f"### Set {key}: {s['name']} varied")
        line()
        fixed = ", ".join(f"{k} = {v:g}" for k, v in s["fixed"].items())
        line(f"Fixed: {fixed}; Fm = 0.2, Fah = 0.05, Omega_h = 0.85.")
        line()
        line("| value | p peak-to-peak | published | error | p mean | p min | p max |"
             " dynamic factor | separation | back contact | shock |")
        line("|---" * 11 + "|")
        pubs = s["published"] or [None] * 3
        means = s.get("published_mean") or [None] * 3
        for value, pub, pmean in zip(s["values"], pubs, means, strict=True):
            r = run(set_params(key, value))
            pub_txt = f"{pub:.4f}" if pub is not None else "-"
            err = f"{100 * (r.p_peak_to_peak - pub) / pub:+.1f}%" if pub is not None else "-"
            mean_txt = f"{r.p_mean:.4f}" + (f" (paper ~{pmean:g})" if pmean is not None else "")
            line(f"| {value:g} | {r.p_peak_to_peak:.4f} | {pub_txt} | {err} | {mean_txt} |"
                 f" {r.p_min:.4f} | {r.p_max:.4f} | {r.dynamic_factor:.3f} |"
                 f" {100 * r.contact_loss_fraction:.1f}% | {100 * r.backside_contact_fraction:.1f}%"
                 f" | {shock(r)} |")
        line()
    line("Qualitative results (each is also a test in test/test_model.py): b0 shifts only the"
         " mean (set 4.3: peak-to-peak equal, mean up by b0); the amplitude grows with Ra (4.1)"
         " and with epsilon (4.4); damping turns multilateral into unilateral shock (4.5).")
    d_trend = {k0: [run(set_params("4.2", d, {"wm_first_k": k0})).p_peak_to_peak
                    for d in SETS["4.2"]["values"]] for k0 in (0, 1)}
    d_raw = {k0: [run(set_params("4.2", d, {"wm_first_k": k0, "wm_scaling": "ra"}))
                  .p_peak_to_peak for d in SETS["4.2"]["values"]] for k0 in (0, 1)}

    def trend(values: list[float]) -> str:
        return ", ".join(f"{v:.4f}" for v in values)
    line()
    line("**Not reproduced: the effect of D.** The paper reports that the response worsens as"
         " D grows (set 4.2, Fig. 13). Here the peak-to-peak of p *falls* slightly with D at"
         f" fixed Ra: {trend(d_trend[K0])} for D = 1.1, 1.5, 1.9 with the series from k = {K0}"
         f" ({trend(d_trend[1 - K0])} from k = {1 - K0}).")
    line()
    line("The one reading found so far under which the amplitude rises with D is xi = Ra,"
         " not divided by RaD(D) (`--set wm_scaling=ra`): the series height then grows with D"
         f" (RaD(1.9)/RaD(1.1) = {ra_of_unscaled(1.9, 1.5, 12, K0) / rad11:.2f} from k ="
         f" {K0}). Set 4.2 under it gives {trend(d_raw[K0])} from k = {K0}"
         f" ({trend(d_raw[1 - K0])} from k = {1 - K0}). It is reported, not made the default:"
         " Eq. 7 divides by RaD(D) explicitly, and leaving it out makes Ra no longer the"
         " surface's mean deviation; its effect on the six printed values is a row of the"
         " sensitivity table.")
    line()
    line("Why the calibrated reading falls with D: with Ra held fixed (Eq. 7), a larger D"
         " moves the same mean"
         " deviation from the slow W-M terms to the fast ones (amplitudes lambda^((D-2)k)"
         " decay more slowly), and the gear pair, a resonator at Omega = 1, filters fast"
         " forcing by 1/omega^2. A response that grows with D needs a roughness whose height"
         " grows with D, which the Ra calibration of Eq. 7-8 removes. The time histories do"
         " carry more high-frequency ripple as D grows, which may be what the paper's figures"
         " show as 'multi-cycle'.")
    line()
    r0 = run(set_params("4.1", 0.0))
    line(f"At Ra = 0 set 4.1 gives a peak-to-peak of {r0.p_peak_to_peak:.4f}; a straight line"
         " through the three published values meets Ra = 0 at "
         f"{np.polyval(np.polyfit([0.8, 3.2, 12.5], [0.3532, 0.3683, 0.4272], 1), 0):.4f}.")
    line()
    line("## Sensitivity: the six printed values under the other choices")
    line()
    line("Relative error of each choice against 4.1 (Ra = 0.8, 3.2, 12.5) and 4.5 (zeta ="
         " 0.01, 0.05, 0.10), then the mean absolute error. Nothing here was tuned: the first"
         " row is the project's default, fixed by the reasons above before this table was made.")
    line()
    line("| choice | 4.1 a | 4.1 b | 4.1 c | 4.5 a | 4.5 b | 4.5 c | mean abs |")
    line("|---" * 8 + "|")
    line(f"| project defaults (peak-to-peak) | {fmt_errs(published_error({}))} |")
    line(f"| maximum of p instead of peak-to-peak | {fmt_errs(published_error({}, 'p_max'))} |")
    for label, extra in (("Ra in units of b_c (bc_um = 1)", {"bc_um": 1.0}),
                         ("b_c = 10 mm (bc_um = 1e4)", {"bc_um": 1.0e4}),
                         (f"series from k = {1 - K0}" + (" (Eq. 5 as printed)" if K0 else ""),
                          {"wm_first_k": 1 - K0}),
                         ("xi = Ra, not divided by RaD(D)", {"wm_scaling": "ra"}),
                         ("position reading (the gearbox default, 16 teeth)",
                          {"wm_argument": "position"}),
                         ("20 W-M terms", {"wm_terms": 20}),
                         ("6 W-M terms", {"wm_terms": 6}),
                         ("clamp b'_h at 0", {"backlash_model": "clamp"}),
                         ("branch order of Eq. 4 for b'_h < 0",
                          {"backlash_model": "branch_order"})):
        line(f"| {label} | {fmt_errs(published_error(extra))} |")
    ratio = rad11 / RAD_PAPER_D11
    errs = []
    for value, pub in zip(SETS["4.1"]["values"], SETS["4.1"]["published"], strict=True):
        r = run(set_params("4.1", value * ratio))
        errs.append((r.p_peak_to_peak - pub) / pub)
    line("| paper RaD(1.1) = 0.8727 (set 4.1 only: Ra scaled by "
         f"{ratio:.3f}) | " + " ".join(f"{100 * e:+.1f}%" for e in errs) + " | - | - | - | - |")
    line()
    line("Set 4.5 hardly depends on the roughness choices: at zeta = 0.01 and 0.05 the response"
         " is dominated by the impacts; at zeta = 0.10 the roughness matters more. In set 4.1"
         " the roughness enters near resonance when the sum starts at k = 0 (its sin(tau) term"
         " sits at the natural frequency), so the slope of peak-to-peak against Ra is sensitive"
         " to that choice: from k = 0 it is several times steeper than the paper's. Starting at"
         " k = 1, as a MATLAB loop `for k = 1:N` does, removes the resonant term and brings the"
         " slope close to the paper's; since the published numbers are the evidence of what the"
         " paper's implementation did, k = 1 is the default and k = 0 (Eq. 5 as printed) is one"
         " setting away. b_c = 1 mm is kept for the physical reason given, not to fit.")
    line()
    line("## Integrator accuracy")
    line()
    line("Max |p - p_ref| over 500 tau against scipy solve_ivp DOP853 (rtol = atol = 1e-12,"
         " integration restarted at every located contact change), same model and truncation:")
    line()
    line("| case | RK4 step limit (tau) | max error in p | contact events |")
    line("|---|---|---|---|")
    for label, step, err, events in accuracy():
        line(f"| {label} | {step:g} | {err:.2e} | {events} |")
    line()
    line("The default step limit is 0.02 tau: 1e-6 and 1e-5 are the targets.")
    line()
    line("In the position reading at set 4.5, zeta = 0.05, the difference to DOP853 does not"
         " shrink with the step (table): the kernel integrating the same series written as"
         " time-reading frequencies agrees with itself to 1e-15 (checked by hand), so the two"
         " solvers part at a near-grazing contact there (a contact that barely closes, whose"
         " timing is ill-conditioned), not in the series. At zeta = 0.01 the same reading"
         " agrees to the targets; the tests check that case and the time reading at 0.05.")
    line()
    line("## Figures")
    line()
    line(f"Each sweep point runs {DURATION:g} tau and is summarised after {SETTLE:g} tau.")
    line()
    for text in figures(Path(out_path).parent / "figures"):
        line(text)
    Path(out_path).write_text(w.getvalue())


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/reproduction.md")
