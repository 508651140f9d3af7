"""RK4 steps with the dead zone's kinks located, and the per-sample loop (advance)."""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.model.kernel import layout
from gear_sim_ros.model.kernel.constants import MAX_EVENTS_PER_STEP, ROOT_TOL, TWO_PI
from gear_sim_ros.model.kernel.contact import _beff, _flank, contact_of, flank_signs
from gear_sim_ros.model.kernel.forcing import _b_at, _forcing_at, _rotated_sum, _weighted_sum
from gear_sim_ros.model.kernel.tooth_faults import _pair_faults, _planned_terms, _tooth_terms


@numba.njit(cache=True, inline="always")
def _acc(p: float, v: float, b: float, stiff: float, exc: float, code: int, model: int,
         two_zeta: float) -> float:
    return exc - two_zeta * v - stiff * _flank(p, b, code, model)


@numba.njit(cache=True, inline="always")
def _rk4(p: float, v: float, h: float, ba: float, bm: float, bb: float, sa: float, sm: float,
         sb: float, ea: float, em: float, eb: float, code: int, model: int,
         two_zeta: float) -> tuple[float, float]:
    """Classic RK4 with the contact state frozen; b, stiffness and forcing at 0, h/2, h."""
    k1v = _acc(p, v, ba, sa, ea, code, model, two_zeta)
    k2p = v + 0.5 * h * k1v
    k2v = _acc(p + 0.5 * h * v, k2p, bm, sm, em, code, model, two_zeta)
    k3p = v + 0.5 * h * k2v
    k3v = _acc(p + 0.5 * h * k2p, k3p, bm, sm, em, code, model, two_zeta)
    k4p = v + h * k3v
    k4v = _acc(p + h * k3p, k4p, bb, sb, eb, code, model, two_zeta)
    return (p + h / 6.0 * (v + 2.0 * k2p + 2.0 * k3p + k4p),
            v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))


@numba.njit(cache=True)
def _rk4_direct(p: float, v: float, t: float, h: float, code: int, arg: NDArray[np.float64],
                scale: NDArray[np.float64], coef: NDArray[np.float64], position: bool,
                ph: float, om: float, alpha: float, fm: float, fm_rate: float, fah: float,
                b0: float, model: int, eps: float, two_zeta: float, faulty: bool, m1: int,
                m2: int, z1: int, z2: int, f1: NDArray[np.float64],
                f2: NDArray[np.float64]) -> tuple[float, float]:
    """One RK4 step of length h from offset t after the sample, sines evaluated directly."""
    ba = _b_at(t, arg, scale, coef, position, om, alpha, b0)
    bm = _b_at(t + 0.5 * h, arg, scale, coef, position, om, alpha, b0)
    bb = _b_at(t + h, arg, scale, coef, position, om, alpha, b0)
    sa, ea = _forcing_at(t, ph, om, alpha, fm, fm_rate, fah, eps, faulty, m1, m2, z1, z2, f1, f2)
    sm, em = _forcing_at(t + 0.5 * h, ph, om, alpha, fm, fm_rate, fah, eps, faulty, m1, m2, z1,
                         z2, f1, f2)
    sb, eb = _forcing_at(t + h, ph, om, alpha, fm, fm_rate, fah, eps,
                         faulty, m1, m2, z1, z2, f1, f2)
    return _rk4(p, v, h, ba, bm, bb, sa, sm, sb, ea, em, eb, code, model, two_zeta)


@numba.njit(cache=True)
def _gap(which: int, s: float, p0: float, v0: float, p1: float, v1: float, h: float,
         t: float, arg: NDArray[np.float64], scale: NDArray[np.float64],
         coef: NDArray[np.float64], position: bool, om: float, alpha: float, b0: float,
         model: int) -> float:
    """Flank gap on the step's Hermite interpolant: p - b (which 0) or p + b (which 1)."""
    x = s / h
    h00 = (1.0 + 2.0 * x) * (1.0 - x) * (1.0 - x)
    h10 = x * (1.0 - x) * (1.0 - x)
    h01 = x * x * (3.0 - 2.0 * x)
    h11 = x * x * (x - 1.0)
    p = h00 * p0 + h10 * h * v0 + h01 * p1 + h11 * h * v1
    be = _beff(_b_at(t + s, arg, scale, coef, position, om, alpha, b0), model)
    return p - be if which == 0 else p + be


@numba.njit(cache=True)
def _root(which: int, p0: float, v0: float, p1: float, v1: float, h: float, t: float,
          arg: NDArray[np.float64], scale: NDArray[np.float64], coef: NDArray[np.float64],
          position: bool, om: float, alpha: float, b0: float, model: int) -> float:
    """First zero of the flank gap in (0, h) by the Illinois method; 0 if not bracketed."""
    a, b = 0.0, h
    ga = _gap(which, a, p0, v0, p1, v1, h, t, arg, scale, coef, position, om, alpha, b0, model)
    gb = _gap(which, b, p0, v0, p1, v1, h, t, arg, scale, coef, position, om, alpha, b0, model)
    if ga == 0.0 or ga * gb > 0.0:
        return 0.0
    side = 0
    c, gc = b, gb
    for _ in range(60):
        c = (a * gb - b * ga) / (gb - ga)
        gc = _gap(which, c, p0, v0, p1, v1, h, t, arg, scale, coef, position, om, alpha, b0,
                  model)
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
def _split_step(p: float, v: float, t: float, h: float, signs: int, arg: NDArray[np.float64],
                scale: NDArray[np.float64], coef: NDArray[np.float64], position: bool,
                ph: float, om: float, alpha: float, fm: float, fm_rate: float, fah: float,
                b0: float, model: int, eps: float, two_zeta: float, faulty: bool, m1: int,
                m2: int, z1: int, z2: int, f1: NDArray[np.float64],
                f2: NDArray[np.float64]) -> tuple[float, float, int]:
    """A step across contact changes: integrate up to each located kink, then on."""
    rem = h
    events = 0
    for _ in range(MAX_EVENTS_PER_STEP):
        code = contact_of(signs, model)
        p1, v1 = _rk4_direct(p, v, t, rem, code, arg, scale, coef, position, ph, om, alpha,
                             fm, fm_rate, fah, b0, model, eps, two_zeta,
                             faulty, m1, m2, z1, z2, f1, f2)
        end = flank_signs(p1, _b_at(t + rem, arg, scale, coef, position, om, alpha, b0), model)
        changed = end ^ signs
        if changed == 0:
            return p1, v1, events
        best = rem
        flip = 0
        for which in range(2):
            if changed & (1 << which):
                s = _root(which, p, v, p1, v1, rem, t, arg, scale, coef, position, om, alpha,
                          b0, model)
                if s < best:
                    best = s
                    flip = 1 << which
        if flip == 0:
            return p1, v1, events
        if best > 0.0:
            p, v = _rk4_direct(p, v, t, best, code, arg, scale, coef, position, ph, om, alpha,
                               fm, fm_rate, fah, b0, model, eps, two_zeta,
                               faulty, m1, m2, z1, z2, f1, f2)
        t += best
        rem -= best
        signs ^= flip
        events += 1
        if rem <= 0.0:
            return p, v, events
    p, v = _rk4_direct(p, v, t, rem, contact_of(signs, model), arg, scale, coef, position, ph,
                       om, alpha, fm, fm_rate, fah, b0, model, eps, two_zeta,
                       faulty, m1, m2, z1, z2, f1, f2)
    return p, v, events


@numba.njit(cache=True)
def advance(state: NDArray[np.float64], sample0: int, n: int, fpar: NDArray[np.float64],
            ipar: NDArray[np.int64], scale: NDArray[np.float64], coef: NDArray[np.float64],
            out: NDArray[np.float64], col0: int, out_fine: NDArray[np.float64],
            f1: NDArray[np.float64], f2: NDArray[np.float64]) -> tuple[int, int, bool]:
    """Emit n samples from sample index sample0 on and advance ``state`` past them.

    The scalars come packed (kernel/layout.py: F_* in ``fpar``, I_* in ``ipar``), so
    that a call costs one dispatch whatever the model's size. Terms [0, n_gear1) run
    on gear 1's angle, the rest on gear 2's (position reading); in the time reading
    every term runs on tau. Sample k is at tau = k dts.
    Omega_h(tau) = om0 + alpha (tau - k_om dts) and
    F_m(tau) = fm0 + fm_rate (tau - k_fm dts) over the whole call. Sample i goes to
    column col0 + i of ``out``'s rows R_P .. R_DTE (R_DTE: p + F_ah cos(theta_h), the
    dynamic transmission error itself, spalls included). Every ``fine_every``-th RK4
    step end (a divisor of n_sub) also gives the mesh force to ``out_fine``
    (n n_sub / fine_every values), for the sensor path. With ``faulty``, the tooth
    tables f1, f2 (gear_sim_ros/model/faults.py) modify the stiffness and forcing of
    the teeth in mesh at every RK4 stage. Returns (samples written, contact events
    located, finite); when the state turns non-finite the samples written so far are
    valid and ``state`` holds the last finite sample's state.
    """
    lo = layout
    dts, b0, eps, zeta = fpar[lo.F_DTS], fpar[lo.F_B0], fpar[lo.F_EPS], fpar[lo.F_ZETA]
    fah, om0, alpha = fpar[lo.F_FAH], fpar[lo.F_OM0], fpar[lo.F_ALPHA]
    fm0, fm_rate = fpar[lo.F_FM0], fpar[lo.F_FM_RATE]
    n_sub, n_gear1, position = ipar[lo.I_NSUB], ipar[lo.I_NGEAR1], ipar[lo.I_POSITION] != 0
    z1, z2, k_om, k_fm = ipar[lo.I_Z1], ipar[lo.I_Z2], ipar[lo.I_K_OM], ipar[lo.I_K_FM]
    model, fine_every, faulty = ipar[lo.I_MODEL], ipar[lo.I_FINE_EVERY], ipar[lo.I_FAULTY] != 0
    out_p = out[layout.R_P, col0:]
    out_v = out[layout.R_V, col0:]
    out_force = out[layout.R_FORCE, col0:]
    out_b = out[layout.R_B, col0:]
    out_ph = out[layout.R_PH, col0:]
    out_cyc = out[layout.R_CYC, col0:]
    out_om = out[layout.R_OM, col0:]
    out_dte = out[layout.R_DTE, col0:]
    nk = scale.shape[0]
    s = np.empty(nk)
    c = np.empty(nk)
    rs = np.empty(nk)
    rc = np.empty(nk)
    gs = np.empty(nk)
    gc = np.empty(nk)
    arg = np.empty(nk)
    h = dts / n_sub
    chirp = alpha != 0.0
    two_zeta = 2.0 * zeta
    # Rotations per half step: constant at constant speed, themselves rotated in a ramp.
    if not chirp:
        dx = 0.5 * h * om0 if position else 0.5 * h
        for k in range(nk):
            rs[k] = math.sin(scale[k] * dx)
            rc[k] = math.cos(scale[k] * dx)
        mrs = math.sin(0.5 * h * om0)
        mrc = math.cos(0.5 * h * om0)
        gms = 0.0
        gmc = 1.0
    else:
        dd = 0.25 * alpha * h * h   # growth of the mesh-phase step from one half step to the next
        for k in range(nk):
            gs[k] = math.sin(scale[k] * dd) if position else 0.0
            gc[k] = math.cos(scale[k] * dd) if position else 1.0
            if not position:
                rs[k] = math.sin(scale[k] * 0.5 * h)
                rc[k] = math.cos(scale[k] * 0.5 * h)
        gms = math.sin(dd)
        gmc = math.cos(dd)
        mrs = 0.0
        mrc = 1.0
    p, v, ph, cyc = state[0], state[1], state[2], state[3]
    events = 0
    fine = 0
    steady = not chirp and fm_rate == 0.0   # the common case: forcing without ramp terms
    # Completed mesh cycles modulo each tooth count, kept as integers (no fmod per sample).
    m1 = int(cyc % z1)
    m2 = int(cyc % z2)
    # Which teeth carry a fault: a sample whose meshing teeth (and the next ones, if it
    # crosses into the next cycle) are all healthy skips the fault terms.
    bad1 = np.zeros(z1, dtype=np.bool_)
    bad2 = np.zeros(z2, dtype=np.bool_)
    if faulty:
        for j in range(z1):
            bad1[j] = f1[j, 0] != 0.0 or f1[j, 1] != 0.0 or f1[j, 2] != 0.0
        for j in range(z2):
            bad2[j] = f2[j, 0] != 0.0 or f2[j, 1] != 0.0 or f2[j, 2] != 0.0
    # A faulty sample's teeth, looked up once for its RK4 stages: row 0 the cycle it
    # starts in, row 1 the next (a sample spans at most two cycles unless the output
    # rate is below the mesh frequency; then every stage looks its teeth up itself).
    plan = np.zeros((2, 7))
    planned = True
    for i in range(n):
        kabs = sample0 + i
        om = om0 + alpha * (kabs - k_om) * dts
        fm = fm0 + fm_rate * (kabs - k_fm) * dts
        if position:
            x0 = m1 * TWO_PI + ph
            x1 = m2 * TWO_PI + ph
        else:
            x0 = kabs * dts
            x1 = x0
        for k in range(n_gear1):
            a = scale[k] * x0
            arg[k] = a
            s[k] = math.sin(a)
            c[k] = math.cos(a)
        for k in range(n_gear1, nk):
            a = scale[k] * x1
            arg[k] = a
            s[k] = math.sin(a)
            c[k] = math.cos(a)
        ba = b0 - _weighted_sum(coef, s)
        ms = math.sin(ph)
        mc = math.cos(ph)
        ka, fsa, disp = 1.0, 0.0, 0.0
        here = False
        if faulty:
            n1 = m1 + 1 if m1 + 1 < z1 else 0
            n2 = m2 + 1 if m2 + 1 < z2 else 0
            crosses = ph + om * dts + 0.5 * alpha * dts * dts >= TWO_PI
            here = bad1[m1] or bad2[m2] or (crosses and (bad1[n1] or bad2[n2]))
        if here:
            _pair_faults(plan, 0, m1, m2, f1, f2)
            _pair_faults(plan, 1, n1, n2, f1, f2)
            planned = ph + om * dts + 0.5 * alpha * dts * dts < 2.0 * TWO_PI
            ka, fsa, disp = _planned_terms(plan, ph, mc, om, alpha)
        out_dte[i] = p + fah * mc + disp    # DTE = (DTE - STE) + STE, in b_c
        out_p[i] = p
        out_v[i] = v
        out_b[i] = ba
        out_ph[i] = ph
        out_cyc[i] = cyc
        out_om[i] = om
        code0 = contact_of(flank_signs(p, ba, model), model)
        sa = (1.0 - eps * mc) * ka
        out_force[i] = sa * _flank(p, ba, code0, model) + two_zeta * v
        if chirp:
            dx0 = 0.5 * h * om + 0.125 * alpha * h * h   # first half step of this sample
            mrs = math.sin(dx0)
            mrc = math.cos(dx0)
            if position:
                for k in range(nk):
                    rs[k] = math.sin(scale[k] * dx0)
                    rc[k] = math.cos(scale[k] * dx0)
        fexc = fah * om * om
        ea = fm + fexc * mc + fah * alpha * ms + fsa
        countdown = fine_every
        for j in range(n_sub):
            tj = j * h
            bm = b0
            bb = b0
            if chirp and position:
                for k in range(nk):
                    sk = s[k] * rc[k] + c[k] * rs[k]
                    c[k] = c[k] * rc[k] - s[k] * rs[k]
                    s[k] = sk
                    x = rs[k] * gc[k] + rc[k] * gs[k]
                    rc[k] = rc[k] * gc[k] - rs[k] * gs[k]
                    rs[k] = x
                bm -= _weighted_sum(coef, s)
                for k in range(nk):
                    sk = s[k] * rc[k] + c[k] * rs[k]
                    c[k] = c[k] * rc[k] - s[k] * rs[k]
                    s[k] = sk
                    x = rs[k] * gc[k] + rc[k] * gs[k]
                    rc[k] = rc[k] * gc[k] - rs[k] * gs[k]
                    rs[k] = x
                bb -= _weighted_sum(coef, s)
            else:
                bm -= _rotated_sum(s, c, rs, rc, coef)
                bb -= _rotated_sum(s, c, rs, rc, coef)
            x = ms * mrc + mc * mrs
            mc = mc * mrc - ms * mrs
            ms = x
            if chirp:
                x = mrs * gmc + mrc * gms
                mrc = mrc * gmc - mrs * gms
                mrs = x
            cm = mc
            sm = ms
            x = ms * mrc + mc * mrs
            mc = mc * mrc - ms * mrs
            ms = x
            if chirp:
                x = mrs * gmc + mrc * gms
                mrc = mrc * gmc - mrs * gms
                mrs = x
            cb = mc
            if steady:
                em = fm + fexc * cm
                eb = fm + fexc * cb
            else:
                wm = om + alpha * (tj + 0.5 * h)
                wb = om + alpha * (tj + h)
                em = fm + fm_rate * (tj + 0.5 * h) + fah * (wm * wm * cm + alpha * sm)
                eb = fm + fm_rate * (tj + h) + fah * (wb * wb * cb + alpha * ms)
            sm = 1.0 - eps * cm
            sb = 1.0 - eps * cb
            if here:
                t_m = tj + 0.5 * h
                t_b = tj + h
                th_m = ph + om * t_m + 0.5 * alpha * t_m * t_m
                th_b = ph + om * t_b + 0.5 * alpha * t_b * t_b
                if planned:
                    km, fsm, _ = _planned_terms(plan, th_m, cm, om + alpha * t_m, alpha)
                    kb, fsb, _ = _planned_terms(plan, th_b, cb, om + alpha * t_b, alpha)
                else:
                    km, fsm, _ = _tooth_terms(th_m, cm, m1, m2, z1, z2, f1, f2,
                                              om + alpha * t_m, alpha)
                    kb, fsb, _ = _tooth_terms(th_b, cb, m1, m2, z1, z2, f1, f2,
                                              om + alpha * t_b, alpha)
                sm *= km
                sb *= kb
                em += fsm
                eb += fsb
            signs = flank_signs(p, ba, model)
            code = contact_of(signs, model)
            p1, v1 = _rk4(p, v, h, ba, bm, bb, sa, sm, sb, ea, em, eb, code, model, two_zeta)
            end = flank_signs(p1, bb, model)
            if end != signs:
                p1, v1, ev = _split_step(p, v, tj, h, signs, arg, scale, coef, position, ph,
                                         om, alpha, fm, fm_rate, fah, b0, model, eps, two_zeta,
                                         faulty, m1, m2, z1, z2, f1, f2)
                events += ev
                end = flank_signs(p1, bb, model)
            p, v = p1, v1
            ba = bb
            ea = eb
            sa = sb
            countdown -= 1
            if countdown == 0 and fine_every > 0:
                countdown = fine_every
                out_fine[fine] = sb * _flank(p, bb, contact_of(end, model), model) + two_zeta * v
                fine += 1
        if not (math.isfinite(p) and math.isfinite(v)):
            return i + 1, events, False
        ph += om * dts + 0.5 * alpha * dts * dts
        whole = math.floor(ph / TWO_PI)
        cyc += whole
        ph -= whole * TWO_PI
        m1 += whole
        while m1 >= z1:
            m1 -= z1
        m2 += whole
        while m2 >= z2:
            m2 -= z2
        state[0] = p
        state[1] = v
        state[2] = ph
        state[3] = cyc
    return n, events, True
