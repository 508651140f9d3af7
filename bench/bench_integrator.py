"""Integrator speed: the project's kernel against scipy solve_ivp (RK45, Python RHS).

Run: bash tools/bench.sh integrator    (or python bench/bench_integrator.py)

Both integrate the same model (defaults: set 4.1, 12 W-M terms, drive-side
contact) to the same accuracy target; each one's max error in p against a
DOP853 rtol 1e-12 reference is printed beside its speed. Medians of repeats.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.integrate import solve_ivp

from gear_sim_ros.model.gear_pair import GearPair
from gear_sim_ros.model.integrator import StreamingIntegrator, simulate
from gear_sim_ros.model.reference import reference_solution


def kernel_run(tau_span: float, sensors: bool = False,
               params: dict[str, object] | None = None) -> tuple[float, int]:
    """The gearbox's integrator: bare kernel, or with shafts, tacho and accelerometer."""
    integ = StreamingIntegrator(params, sensors=sensors)  # filter design outside the timing
    n = int(tau_span / integ.sample_step_tau)
    t0 = time.perf_counter()
    integ.step(n)
    return time.perf_counter() - t0, n * integ.substeps


def baseline_run(tau_span: float) -> tuple[float, int]:
    """The kernel before the gearbox (bench/baseline_kernel.py), same model and step."""
    import baseline_kernel

    integ = StreamingIntegrator({"wm_argument": "time"}, sensors=False)
    pair = integ.pair
    n = int(tau_span / integ.sample_step_tau)
    out = np.empty((4, n))
    state = np.array([pair.b0 + pair.fm, 0.0, 0.0])
    t0 = time.perf_counter()
    baseline_kernel.advance(state, 0, n, 0.0, integ.sample_step_tau, integ.substeps,
                            pair.roughness.scales, pair.roughness.coefficients, pair.b0,
                            pair.epsilon, pair.zeta, pair.fm, pair.fah, pair.omega_h,
                            pair.backlash_model, out[0], out[1], out[2], out[3])
    return time.perf_counter() - t0, n * integ.substeps


def scipy_run(tau_span: float, rtol: float, atol: float,
              t_eval: np.ndarray | None = None) -> tuple[float, int, np.ndarray | None]:
    pair = GearPair.from_params({})
    freqs = pair.roughness.tau_frequencies(pair.omega_h)
    coef = pair.roughness.coefficients
    w, eps, zeta, fm, fexc, b0 = (pair.omega_h, pair.epsilon, pair.zeta, pair.fm,
                                  pair.fah * pair.omega_h ** 2, pair.b0)

    def rhs(t: float, y: np.ndarray) -> list[float]:
        b = b0 - float(coef @ np.sin(freqs * t))
        p = y[0]
        f = (p - b if p > b else 0.0) + (p + b if p < -b else 0.0)
        c = np.cos(w * t)
        return [y[1], fm + fexc * c - 2 * zeta * y[1] - (1 - eps * c) * f]

    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, tau_span), [b0 + fm, 0.0], method="RK45", rtol=rtol,
                    atol=atol, t_eval=t_eval)
    return time.perf_counter() - t0, len(sol.t) - 1 if t_eval is None else sol.nfev // 6, (
        sol.y[0] if t_eval is not None else None)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--kernel-tau", type=float, default=20000.0)
    ap.add_argument("--scipy-tau", type=float, default=100.0)
    args = ap.parse_args()
    rtol, atol = 1e-9, 1e-11

    # Accuracy of each at the settings timed below, over 200 tau.
    run = simulate({}, 200.0)
    ref = reference_solution({}, run.tau, (run.p[0], run.velocity[0]))
    err_kernel = float(np.max(np.abs(ref[0] - run.p)))
    _, _, y = scipy_run(200.0, rtol, atol, t_eval=run.tau)
    assert y is not None
    err_scipy = float(np.max(np.abs(ref[0] - y)))

    kernel_run(10.0)  # compile / load the cache
    kernel_run(10.0, sensors=True)
    baseline_run(10.0)
    faults: dict[str, object] = {"crack1_tooth": 7, "crack1_severity": 0.2, "chip2_tooth": 3,
              "chip2_fraction": 0.3, "spall1_tooth": 11, "spall1_depth_um": 10.0}
    kernel_run(10.0, params=faults)
    k, full, base, faulty = [], [], [], []
    for _ in range(args.repeats):  # interleaved, so that machine noise hits all alike
        k.append(kernel_run(args.kernel_tau))
        full.append(kernel_run(args.kernel_tau, sensors=True))
        base.append(baseline_run(args.kernel_tau))
        faulty.append(kernel_run(args.kernel_tau, params=faults))
    s = [scipy_run(args.scipy_tau, rtol, atol)[:2] for _ in range(args.repeats)]
    k_sps = statistics.median(n / t for t, n in k)
    k_tps = statistics.median(args.kernel_tau / t for t, _ in k)
    s_sps = statistics.median(n / t for t, n in s)
    s_tps = statistics.median(args.scipy_tau / t for t, _ in s)
    integ = StreamingIntegrator()
    print(f"model: defaults (set 4.1), wm_terms={integ.params['wm_terms']}, "
          f"RK4 step {integ.step_tau:.4f} tau; scipy RK45 rtol={rtol:g} atol={atol:g}")
    print(f"{'':22}{'steps/s':>14}{'tau/s':>14}{'max |err p|':>14}")
    f_sps = statistics.median(n / t for t, n in full)
    b_sps = statistics.median(n / t for t, n in base)
    # Ratios within each interleaved round, then their median: drift between rounds cancels.
    bare_ratio = statistics.median((nk / tk) / (nb / tb) for (tk, nk), (tb, nb) in zip(
        k, base, strict=True))
    full_ratio = statistics.median((nf / tf) / (nb / tb) for (tf, nf), (tb, nb) in zip(
        full, base, strict=True))
    fault_ratio = statistics.median((nf / tf) / (nk / tk) for (tf, nf), (tk, nk) in zip(
        faulty, k, strict=True))
    print(f"{'gearbox kernel':22}{k_sps:14.3e}{k_tps:14.3e}{err_kernel:14.2e}")
    print(f"{'  + shafts/tacho/accel':22}{f_sps:14.3e}")
    print(f"{'pre-gearbox kernel':22}{b_sps:14.3e}   (baseline_kernel.py, same model)")
    print(f"gearbox/baseline steps/s: bare {bare_ratio:.3f}, with shafts, tacho and "
          f"accelerometer {full_ratio:.3f} (target >= 0.85; median of {args.repeats} "
          "interleaved rounds)")
    print(f"three faults active (crack, chip, spall) / healthy gearbox kernel: {fault_ratio:.3f}"
          " (target >= 0.85)")
    print(f"{'scipy RK45 (Python)':22}{s_sps:14.3e}{s_tps:14.3e}{err_scipy:14.2e}")
    print(f"ratio (kernel/scipy): steps/s {k_sps / s_sps:.0f}x, tau/s {k_tps / s_tps:.0f}x "
          f"(median of {args.repeats})")


if __name__ == "__main__":
    main()
