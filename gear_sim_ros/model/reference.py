"""A tight-tolerance reference solution of Eq. 11 with scipy's solve_ivp.

Same model and W-M truncation as the kernel, sin() evaluated exactly. The
contact state is frozen between events at the flank gaps p - b and p + b, and
integration restarts at each located event, so the method never steps across
a kink.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from gear_sim_ros.model.gear_pair import GearPair
from gear_sim_ros.model.kernel import contact_of, flank_signs

Event = Callable[[float, NDArray[np.float64]], float]


def reference_solution(params: Mapping[str, Any] | None, tau_out: NDArray[np.float64],
                       y0: tuple[float, float], method: str = "DOP853",
                       rtol: float = 1e-12, atol: float = 1e-12) -> NDArray[np.float64]:
    """p and p' at the times ``tau_out`` (increasing, starting at the initial time).

    Returns an array of shape (2, len(tau_out)).
    """
    pair = GearPair.from_params(params)
    freqs = pair.roughness.tau_frequencies(pair.omega_h)
    coef = pair.roughness.coefficients
    model = pair.backlash_model
    w, eps, two_zeta = pair.omega_h, pair.epsilon, 2.0 * pair.zeta
    fexc = pair.fah * w * w

    def beff(t: float) -> float:
        b = pair.b0 - float(coef @ np.sin(freqs * t))
        return max(b, 0.0) if model == 1 else b

    def rhs_for(code: int) -> Callable[[float, NDArray[np.float64]], list[float]]:
        def rhs(t: float, y: NDArray[np.float64]) -> list[float]:
            b = beff(t)
            f = (y[0] - b if code & 1 else 0.0) + (y[0] + b if code & 2 else 0.0)
            c = np.cos(w * t)
            return [y[1], pair.fm + fexc * c - two_zeta * y[1] - (1.0 - eps * c) * f]
        return rhs

    def gap_drive(t: float, y: NDArray[np.float64]) -> float:
        return float(y[0] - beff(t))

    def gap_back(t: float, y: NDArray[np.float64]) -> float:
        return float(y[0] + beff(t))

    def events_for(signs: int) -> list[Event]:
        # Only the crossing that leaves the current state counts, so the restart
        # at an event cannot see that same event again in round-off noise.
        out: list[Event] = []
        for bit, gap, opening in ((1, gap_drive, -1.0), (2, gap_back, 1.0)):
            def ev(t: float, y: NDArray[np.float64], gap: Event = gap) -> float:
                return gap(t, y)
            ev.terminal = True  # type: ignore[attr-defined]
            ev.direction = opening if signs & bit else -opening  # type: ignore[attr-defined]
            out.append(ev)
        return out

    tau_out = np.asarray(tau_out, dtype=float)
    out = np.empty((2, tau_out.size))
    t, y = float(tau_out[0]), np.array(y0, dtype=float)
    out[:, 0] = y
    # The contact logic is the kernel's own (compiled functions are callable from Python).
    signs = int(flank_signs(float(y[0]), float(pair.backlash(t)), model))
    done = 1
    t_end = float(tau_out[-1])
    max_step = 0.25 * 2.0 * np.pi / float(freqs[-1])
    while t < t_end and done < tau_out.size:
        sol = solve_ivp(rhs_for(int(contact_of(signs, model))), (t, t_end), y, method=method,
                        rtol=rtol, atol=atol, events=events_for(signs), dense_output=True,
                        max_step=max_step)
        t_stop = float(sol.t[-1])
        upto = int(np.searchsorted(tau_out, t_stop, side="right"))
        if upto > done:
            out[:, done:upto] = sol.sol(tau_out[done:upto])
            done = upto
        t, y = t_stop, sol.y[:, -1].copy()
        if sol.status == 1:
            hit = [i for i, te in enumerate(sol.t_events) if te.size]
            signs ^= int(sum(1 << int(i) for i in hit))
        elif sol.status != 0:
            raise RuntimeError(f"reference solver failed at tau={t}: {sol.message}")
    return out
