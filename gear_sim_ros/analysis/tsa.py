"""Time-synchronous averaging from a tachometer signal, as a measurement system does it.

The pulse times come from the tacho samples (rising edges through a trigger level,
interpolated between the two samples around each crossing), never from the
simulator's truth. Pulse k (counted from the first one seen) marks k / ppr turns
of the tacho's shaft; the other shaft has turned that times z_tacho / z_other.
Each revolution of the analysed shaft is resampled at ``points`` equally spaced
angles (revolutions of unequal length, in a speed ramp, are resampled by angle:
time at an angle comes from a cubic spline through the pulse times), and the
revolutions are averaged.

The order filters split an average x (one revolution, N points) into
  regular y    = the shaft's orders 1..shaft_orders, every mesh harmonic k z and
                 its first ``sidebands`` sidebands k z +- j  (Lebold et al. 2000);
  residual r   = x minus its shaft orders and mesh harmonics (sidebands kept): the
                 "residual" of Lebold's NA4, not the residual of some later papers,
                 which is our difference signal;
  difference d = x minus the regular signal (what FM4, M6A and M8A use).
The mean (order 0) is part of none of them; every indicator removes it anyway.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import fft as sfft

from gear_sim_ros.errors import GearSimError

Array = NDArray[np.float64]


def rising_edges(time_s: Array, level: Array, threshold: float) -> Array:
    """Times at which ``level`` crosses ``threshold`` upwards, each interpolated
    linearly between the sample below and the sample at or above it."""
    above = level >= threshold
    idx = np.flatnonzero(~above[:-1] & above[1:]) + 1
    l0, l1 = level[idx - 1], level[idx]
    frac = (threshold - l0) / (l1 - l0)
    return np.asarray(time_s[idx - 1] + frac * (time_s[idx] - time_s[idx - 1]))


def shaft_ratio(shaft: int, tacho_shaft: int, teeth: tuple[int, int]) -> float:
    """Turns of ``shaft`` per turn of the tacho's shaft: z_tacho / z_shaft."""
    return 1.0 if shaft == tacho_shaft else teeth[tacho_shaft - 1] / teeth[shaft - 1]


def times_at_angles(pulse_s: Array, first: float, step: float, angles: Array) -> Array:
    """Time at each angle (in revolutions of the analysed shaft) from the pulses.

    Pulse i is at angle ``first + i * step``. Time over angle is the interpolating
    cubic spline through the pulses (it follows a speed ramp within a revolution),
    continued past the first and last pulse at their end speeds.
    """
    if pulse_s.size < 2:
        raise GearSimError("fewer than two tacho pulses: no revolution to resample")
    pad = 8
    lead = pulse_s[0] - (pulse_s[1] - pulse_s[0]) * np.arange(pad, 0, -1)
    tail = pulse_s[-1] + (pulse_s[-1] - pulse_s[-2]) * np.arange(1, pad + 1)
    padded = np.concatenate((lead, pulse_s, tail))
    return sample_at(first - pad * step, 1.0 / step, padded, angles)


def sample_at(t0: float, rate_hz: float, x: Array, times: Array) -> Array:
    """``x`` (uniform samples from ``t0``) at ``times``: interpolating cubic B-spline.

    The same interpolant as scipy.ndimage.map_coordinates(order=3, mode="mirror")
    (checked in the tests), in two compiled loops: the spline prefilter (Unser's
    recursive filter, pole sqrt(3) - 2) and the evaluation of the four basis functions
    at each point; scipy's general loops are several times slower. Give a margin of
    about 16 samples either side: the mirror boundary then has no effect (its
    influence falls by 0.27 per sample).
    """
    coef = np.ascontiguousarray(x, dtype=np.float64).copy()
    _prefilter(coef)
    out = np.empty(times.size)
    _bspline3(coef, (np.asarray(times) - t0) * rate_hz, out)
    return out


_POLE = math.sqrt(3.0) - 2.0


@numba.njit(cache=True)
def _prefilter(c: Array) -> None:  # pragma: no cover - compiled
    """In place: samples -> cubic B-spline coefficients, mirror boundaries."""
    n, z = c.size, _POLE
    if n == 1:
        return
    horizon = min(n, 40)          # z^40 ~ 1e-23: the mirror sum has converged
    zk, acc = z, c[0]
    for k in range(1, horizon):
        acc += zk * c[k]
        zk *= z
    c[0] = acc
    for k in range(1, n):
        c[k] += z * c[k - 1]
    c[n - 1] = z / (z * z - 1.0) * (c[n - 1] + z * c[n - 2])
    for k in range(n - 2, -1, -1):
        c[k] = z * (c[k + 1] - c[k])
    for k in range(n):
        c[k] *= 6.0


@numba.njit(cache=True)
def _bspline3(coef: Array, u: Array, out: Array) -> None:  # pragma: no cover - compiled
    top = coef.size - 1
    for j in range(u.size):
        fl = math.floor(u[j])
        f = u[j] - fl
        i = int(fl)
        g = 1.0 - f
        w0 = g * g * g / 6.0
        w3 = f * f * f / 6.0
        w1 = 2.0 / 3.0 - 0.5 * f * f * (2.0 - f)
        w2 = 1.0 - w0 - w1 - w3
        if 1 <= i < top - 1:
            out[j] = w0 * coef[i - 1] + w1 * coef[i] + w2 * coef[i + 1] + w3 * coef[i + 2]
        else:
            out[j] = (w0 * coef[_mirror(i - 1, top)] + w1 * coef[_mirror(i, top)]
                      + w2 * coef[_mirror(i + 1, top)] + w3 * coef[_mirror(i + 2, top)])


@numba.njit(cache=True)
def _mirror(i: int, top: int) -> int:  # pragma: no cover - compiled
    """Index i reflected into 0..top about the end samples (scipy's "mirror")."""
    if i < 0:
        i = -i
    if i > top:
        i = 2 * top - i
    return min(max(i, 0), top)


def synchronous_average(resampled: Array) -> Array:
    """Mean over revolutions of an (revolutions, points) array."""
    return np.asarray(resampled.mean(axis=0))


@dataclass(frozen=True)
class OrderBands:
    """Which orders of one shaft's average are regular: what the filters keep."""

    mesh_order: int         # teeth of the gear on this shaft (0: a shaft without gears)
    shaft_orders: int = 3   # orders 1..shaft_orders of the shaft itself
    sidebands: int = 1      # first sidebands of each mesh harmonic in the regular signal
    # Teeth of the other gears on this shaft (an intermediate shaft of a train carries two):
    # their meshes are as synchronous with the shaft as this gear's, so regular too.
    other_meshes: tuple[int, ...] = ()

    def masks(self, points: int) -> tuple[NDArray[np.bool_], NDArray[np.bool_],
                                          NDArray[np.bool_]]:
        """(shaft orders, mesh harmonics, their sidebands) over the rfft orders 0..N/2."""
        return _masks(self, points)


@functools.cache
def _masks(bands: OrderBands, points: int) -> tuple[NDArray[np.bool_], NDArray[np.bool_],
                                                     NDArray[np.bool_]]:
    orders = np.arange(points // 2 + 1)
    shaft = (orders >= 1) & (orders <= bands.shaft_orders)
    mesh = np.zeros(orders.shape, dtype=bool)
    side = np.zeros(orders.shape, dtype=bool)
    for z in (z for z in (bands.mesh_order, *bands.other_meshes) if z > 0):
        mesh |= (orders > 0) & (orders % z == 0)
        nearest = np.rint(orders / z) * z
        offset = np.abs(orders - nearest)
        side |= (nearest > 0) & (offset >= 1) & (offset <= bands.sidebands)
    return shaft, mesh, side & ~mesh


@dataclass(frozen=True)
class Decomposition:
    """An average and the signals the order filters make of it."""

    average: Array
    regular: Array
    residual: Array
    difference: Array
    amplitude: Array        # single-sided amplitude of each order 0..N/2
    spectrum: NDArray[np.complex128]   # rfft of the average

    def order_amplitude(self, order: int) -> float:
        return float(self.amplitude[order]) if 0 <= order < self.amplitude.size else 0.0


def decompose(average: Array, bands: OrderBands) -> Decomposition:
    """Split a one-revolution average into regular, residual and difference signals."""
    n = average.size
    if bands.mesh_order >= n // 2:     # 0: a shaft without gears
        raise GearSimError(f"{n} points per revolution cannot hold mesh order "
                           f"{bands.mesh_order}: use more than {2 * bands.mesh_order}")
    spec = sfft.rfft(average)
    shaft, mesh, side = bands.masks(n)

    def keep(mask: NDArray[np.bool_]) -> Array:
        return sfft.irfft(np.where(mask, spec, 0.0), n)

    regular = keep(shaft | mesh | side)
    harmonic = keep(shaft | mesh)
    ac = average - average.mean()
    amplitude = np.abs(spec) * (2.0 / n)
    amplitude[0] /= 2.0
    if n % 2 == 0:
        amplitude[-1] /= 2.0
    return Decomposition(average, regular, ac - harmonic, ac - regular, amplitude, spec)


def band_envelope(spectrum: NDArray[np.complex128], n: int, centre: int,
                  half_width: int) -> Array:
    """Envelope of the n-point signal whose rfft is ``spectrum``, band-passed to orders
    centre +- half_width: the magnitude of its analytic signal (those orders, doubled)."""
    lo, hi = max(1, centre - half_width), min((n - 1) // 2, centre + half_width)
    analytic = np.zeros(n, dtype=np.complex128)
    analytic[lo:hi + 1] = 2.0 * spectrum[lo:hi + 1]
    return np.asarray(np.abs(sfft.ifft(analytic)))
