"""Baseline for bench_integrator: the kernel as it was before the gearbox (commit a06ea69).

Frozen on purpose, so that the gearbox kernel's speed is measured against it in the
same run (bash tools/bench.sh integrator). Not used by the package.

The compiled hot loop: fixed-step RK4 on Eq. 11 with located dead-zone kinks.

Each output sample is split into ``n_sub`` equal RK4 steps. Within a step the
contact state is frozen, so RK4 sees a smooth right-hand side; when the state
at the end of a step differs from the start, the crossing is found on the
step's cubic Hermite interpolant (Illinois method) and the step is split
there. The W-M terms and the mesh phase are advanced by rotation recurrences
(two per step, no sin() per term per stage) and re-seeded exactly from tau at
every output sample, so a run cut into blocks equals one long run bit for bit.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

MAX_EVENTS_PER_STEP = 16
ROOT_TOL = 1e-13


@numba.njit(cache=True, inline="always")
def _beff(b: float, model: int) -> float:
    if model == 1 and b < 0.0:
        return 0.0
    return b


@numba.njit(cache=True, inline="always")
def flank_signs(p: float, b: float, model: int) -> int:
    """Bit 0: p > b (drive flank closed); bit 1: p < -b (back flank closed)."""
    be = _beff(b, model)
    s = 0
    if p > be:
        s |= 1
    if p < -be:
        s |= 2
    return s


@numba.njit(cache=True, inline="always")
def contact_of(signs: int, model: int) -> int:
    """Flanks in contact from the sign bits; branch_order lets the drive branch win."""
    if model == 2 and signs == 3:
        return 1
    return signs


@numba.njit(cache=True, inline="always")
def _flank(p: float, b: float, code: int, model: int) -> float:
    be = _beff(b, model)
    f = 0.0
    if code & 1:
        f += p - be
    if code & 2:
        f += p + be
    return f


@numba.njit(cache=True, inline="always")
def _acc(p: float, v: float, b: float, cph: float, code: int, model: int,
         eps: float, two_zeta: float, fm: float, fexc: float) -> float:
    return fm + fexc * cph - two_zeta * v - (1.0 - eps * cph) * _flank(p, b, code, model)


@numba.njit(cache=True, inline="always")
def _rk4(p: float, v: float, h: float, ba: float, bm: float, bb: float, ca: float, cm: float,
         cb: float, code: int, model: int, eps: float, two_zeta: float, fm: float,
         fexc: float) -> tuple[float, float]:
    """Classic RK4 with the contact state frozen; b and cos(mesh phase) at 0, h/2, h."""
    k1v = _acc(p, v, ba, ca, code, model, eps, two_zeta, fm, fexc)
    k2p = v + 0.5 * h * k1v
    k2v = _acc(p + 0.5 * h * v, k2p, bm, cm, code, model, eps, two_zeta, fm, fexc)
    k3p = v + 0.5 * h * k2v
    k3v = _acc(p + 0.5 * h * k2p, k3p, bm, cm, code, model, eps, two_zeta, fm, fexc)
    k4p = v + h * k3v
    k4v = _acc(p + h * k3p, k4p, bb, cb, code, model, eps, two_zeta, fm, fexc)
    return (p + h / 6.0 * (v + 2.0 * k2p + 2.0 * k3p + k4p),
            v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))


@numba.njit(cache=True)
def _wm(t: float, freqs: NDArray[np.float64], coef: NDArray[np.float64]) -> float:
    s = 0.0
    for k in range(freqs.shape[0]):
        s += coef[k] * math.sin(freqs[k] * t)
    return s


@numba.njit(cache=True)
def _rk4_direct(p: float, v: float, t: float, ph: float, h: float, code: int,
                freqs: NDArray[np.float64], coef: NDArray[np.float64], b0: float,
                model: int, eps: float, two_zeta: float, fm: float, fexc: float,
                omega_h: float) -> tuple[float, float]:
    """One RK4 step of length h from tau = t (mesh phase ph), sin() evaluated directly."""
    ba = b0 - _wm(t, freqs, coef)
    bm = b0 - _wm(t + 0.5 * h, freqs, coef)
    bb = b0 - _wm(t + h, freqs, coef)
    return _rk4(p, v, h, ba, bm, bb, math.cos(ph), math.cos(ph + 0.5 * h * omega_h),
                math.cos(ph + h * omega_h), code, model, eps, two_zeta, fm, fexc)


@numba.njit(cache=True)
def _g(which: int, s: float, p0: float, v0: float, p1: float, v1: float, h: float,
       t: float, freqs: NDArray[np.float64], coef: NDArray[np.float64], b0: float,
       model: int) -> float:
    """Flank gap on the step's Hermite interpolant: p - b (which 0) or p + b (which 1)."""
    x = s / h
    h00 = (1.0 + 2.0 * x) * (1.0 - x) * (1.0 - x)
    h10 = x * (1.0 - x) * (1.0 - x)
    h01 = x * x * (3.0 - 2.0 * x)
    h11 = x * x * (x - 1.0)
    p = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1
    be = _beff(b0 - _wm(t + s, freqs, coef), model)
    return p - be if which == 0 else p + be


@numba.njit(cache=True)
def _root(which: int, p0: float, v0: float, p1: float, v1: float, h: float, t: float,
          freqs: NDArray[np.float64], coef: NDArray[np.float64], b0: float,
          model: int) -> float:
    """First zero of the flank gap in (0, h) by the Illinois method; 0 if not bracketed."""
    a, b = 0.0, h
    ga = _g(which, a, p0, v0, p1, v1, h, t, freqs, coef, b0, model)
    gb = _g(which, b, p0, v0, p1, v1, h, t, freqs, coef, b0, model)
    if ga == 0.0 or ga * gb > 0.0:
        return 0.0
    side = 0
    for _ in range(60):
        c = (a * gb - b * ga) / (gb - ga)
        gc = _g(which, c, p0, v0, p1, v1, h, t, freqs, coef, b0, model)
        if gc * gb > 0.0:
            b, gb = c, gc
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = c, gc
            if side == 1:
                gb *= 0.5
            side = 1
        if b - a < ROOT_TOL * (1.0 + h) or gc == 0.0:
            break
    return 0.5 * (a + b) if gc != 0.0 else c


@numba.njit(cache=True)
def _split_step(p: float, v: float, t: float, ph: float, h: float, signs: int,
                freqs: NDArray[np.float64], coef: NDArray[np.float64], b0: float,
                model: int, eps: float, two_zeta: float, fm: float, fexc: float,
                omega_h: float) -> tuple[float, float, int]:
    """A step across contact changes: integrate up to each located kink, then on."""
    rem = h
    events = 0
    for _ in range(MAX_EVENTS_PER_STEP):
        code = contact_of(signs, model)
        p1, v1 = _rk4_direct(p, v, t, ph, rem, code, freqs, coef, b0, model, eps,
                             two_zeta, fm, fexc, omega_h)
        end = flank_signs(p1, b0 - _wm(t + rem, freqs, coef), model)
        changed = end ^ signs
        if changed == 0:
            return p1, v1, events
        best = rem
        flip = 0
        for which in range(2):
            if changed & (1 << which):
                s = _root(which, p, v, p1, v1, rem, t, freqs, coef, b0, model)
                if s < best:
                    best = s
                    flip = 1 << which
        if flip == 0:
            return p1, v1, events
        if best > 0.0:
            p, v = _rk4_direct(p, v, t, ph, best, code, freqs, coef, b0, model, eps,
                               two_zeta, fm, fexc, omega_h)
        t += best
        ph += omega_h * best
        rem -= best
        signs ^= flip
        events += 1
        if rem <= 0.0:
            return p, v, events
    p, v = _rk4_direct(p, v, t, ph, rem, contact_of(signs, model), freqs, coef, b0, model, eps,
                       two_zeta, fm, fexc, omega_h)
    return p, v, events


@numba.njit(cache=True)
def advance(state: NDArray[np.float64], sample0: int, n: int, tau_origin: float,
            dts: float, n_sub: int, freqs: NDArray[np.float64], coef: NDArray[np.float64],
            b0: float, eps: float, zeta: float, fm: float, fah: float, omega_h: float,
            model: int, out_p: NDArray[np.float64], out_v: NDArray[np.float64],
            out_force: NDArray[np.float64], out_b: NDArray[np.float64]) -> tuple[int, int, bool]:
    """Emit n samples starting at sample index sample0 and advance ``state`` past them.

    state = [p, p', mesh phase]. Sample i is at tau = tau_origin + (sample0 + i) dts.
    Returns (samples written, contact events located, finite). When the state
    turns non-finite, ``finite`` is False, the samples written so far are valid and
    ``state`` holds the last finite sample's state.
    """
    nk = freqs.shape[0]
    s = np.empty(nk)
    c = np.empty(nk)
    rs = np.empty(nk)
    rc = np.empty(nk)
    h = dts / n_sub
    for k in range(nk):
        rs[k] = math.sin(0.5 * h * freqs[k])
        rc[k] = math.cos(0.5 * h * freqs[k])
    mrs = math.sin(0.5 * h * omega_h)
    mrc = math.cos(0.5 * h * omega_h)
    two_zeta = 2.0 * zeta
    fexc = fah * omega_h * omega_h
    p, v, ph = state[0], state[1], state[2]
    events = 0
    two_pi = 2.0 * math.pi
    for i in range(n):
        t = tau_origin + (sample0 + i) * dts
        acc_s = 0.0
        for k in range(nk):
            s[k] = math.sin(freqs[k] * t)
            c[k] = math.cos(freqs[k] * t)
            acc_s += coef[k] * s[k]
        ba = b0 - acc_s
        ms = math.sin(ph)
        mc = math.cos(ph)
        out_p[i] = p
        out_v[i] = v
        out_b[i] = ba
        code0 = contact_of(flank_signs(p, ba, model), model)
        out_force[i] = (1.0 - eps * mc) * _flank(p, ba, code0, model) + two_zeta * v
        for j in range(n_sub):
            tj = t + j * h
            bm = b0
            for k in range(nk):
                sk = s[k] * rc[k] + c[k] * rs[k]
                c[k] = c[k] * rc[k] - s[k] * rs[k]
                s[k] = sk
                bm -= coef[k] * sk
            bb = b0
            for k in range(nk):
                sk = s[k] * rc[k] + c[k] * rs[k]
                c[k] = c[k] * rc[k] - s[k] * rs[k]
                s[k] = sk
                bb -= coef[k] * sk
            ca = mc
            x = ms * mrc + mc * mrs
            mc = mc * mrc - ms * mrs
            ms = x
            cm = mc
            x = ms * mrc + mc * mrs
            mc = mc * mrc - ms * mrs
            ms = x
            cb = mc
            signs = flank_signs(p, ba, model)
            code = contact_of(signs, model)
            p1, v1 = _rk4(p, v, h, ba, bm, bb, ca, cm, cb, code, model, eps, two_zeta, fm,
                          fexc)
            if flank_signs(p1, bb, model) != signs:
                p1, v1, ev = _split_step(p, v, tj, ph + omega_h * j * h, h, signs, freqs,
                                         coef, b0, model, eps, two_zeta, fm, fexc, omega_h)
                events += ev
            p, v = p1, v1
            ba = bb
        if not (math.isfinite(p) and math.isfinite(v)):
            return i + 1, events, False
        ph = (ph + omega_h * dts) % two_pi
        state[0] = p
        state[1] = v
        state[2] = ph
    return n, events, True
