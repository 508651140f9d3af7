"""The measurement chain: mesh force -> casing -> accelerometer -> ADC, and the tachometer.

The casing accelerometer is a linear model of the dynamic mesh force F (N):

    H(s) = g * s^2 / (s^2 + 2 zc wc s + wc^2)        casing mode (accelerance, -> g above wc)
             * wm^2 / (s^2 + 2 zm wm s + wm^2)      mounted resonance of the accelerometer
             * B4(s / wl)                           4th-order Butterworth anti-alias low-pass

g = casing_gain_m_s2_per_n is 1/(modal mass). The static mesh force does not reach
the accelerometer (s^2). The chain runs on the kernel's fine grid (every few RK4
steps, at least 3 x accel_rate_hz), each second-order section discretised by the
bilinear transform pre-warped at its own frequency, so the digital response equals
H at wc, wm and wl. It is then read at the accelerometer's own sample times by
4-point cubic interpolation (the low-pass has removed what that would alias), and
sensor noise (white, ``accel_noise_density`` (m/s^2)/sqrt(Hz)) and the optional ADC
(sensitivity, range, bits) are applied. Filter state and the interpolation tail
carry across blocks, and the noise of sample k comes from page k // NOISE_PAGE of a
generator keyed by (noise_seed, page) alone (PCG64 from a SeedSequence: each page is
an independent stream, as a counter-based generator's blocks would be, and three
times faster to draw than Philox here), so the signal does not depend on how the run
is cut into blocks: the same seed gives the same signal live and offline.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray
from scipy import signal

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.kernel import layout

G0 = 9.80665            # m/s^2 per g
NOISE_PAGE = 65536      # samples of noise drawn per generator key
SECOND_SENSOR_SEED = 2 ** 32   # gear/acceleration2's noise: seeds no other stream uses
TACHO_HIGH_V = 5.0      # TTL level of the tachometer pulse
TACHO_DUTY = 0.5        # fraction of each pulse period spent high


def _bilinear_sos(b: list[float], a: list[float], fs: float) -> NDArray[np.float64]:
    return np.asarray(signal.tf2sos(*signal.bilinear(b, a, fs=fs)), dtype=np.float64)


def _warp(f_hz: float, fs: float) -> float:
    """Pre-warped analog frequency (rad/s) whose bilinear image lands on f_hz."""
    return 2.0 * fs * math.tan(math.pi * f_hz / fs)


@dataclass(frozen=True)
class ChainDesign:
    """The continuous model's parameters (what :func:`model_response` evaluates)."""

    casing_hz: float
    casing_damping: float
    mount_hz: float
    mount_damping: float
    lowpass_hz: float

    @classmethod
    def from_params(cls, v: Mapping[str, Any]) -> ChainDesign:
        fa = float(v["accel_rate_hz"])
        if float(v["accel_lowpass_hz"]) >= 0.5 * fa:
            raise ParameterError(
                f"'accel_lowpass_hz' = {v['accel_lowpass_hz']!r} must be below half of "
                f"accel_rate_hz ({0.5 * fa:g} Hz): the anti-alias filter has to cut before "
                "the Nyquist frequency")
        return cls(float(v["casing_frequency_hz"]), float(v["casing_damping"]),
                   float(v["accel_mount_frequency_hz"]), float(v["accel_mount_damping"]),
                   float(v["accel_lowpass_hz"]))

    def sos(self, fs: float) -> NDArray[np.float64]:
        """Second-order sections at sample rate ``fs`` (unit casing gain)."""
        if min(self.casing_hz, self.mount_hz, self.lowpass_hz) >= 0.5 * fs:
            raise ParameterError(f"the sensor chain needs a fine grid above twice its "
                                 f"frequencies; {fs:g} Hz is too slow")
        parts = []
        if self.casing_hz < 0.5 * fs:
            wc = _warp(self.casing_hz, fs)
            parts.append(_bilinear_sos([1.0, 0.0, 0.0],
                                       [1.0, 2.0 * self.casing_damping * wc, wc * wc], fs))
        if self.mount_hz < 0.5 * fs:
            wm = _warp(self.mount_hz, fs)
            parts.append(_bilinear_sos([wm * wm], [1.0, 2.0 * self.mount_damping * wm, wm * wm],
                                       fs))
        parts.append(np.asarray(signal.butter(4, self.lowpass_hz, fs=fs, output="sos")))
        return np.vstack(parts)


def model_response(design: ChainDesign, gain: float,
                   f_hz: NDArray[np.float64]) -> NDArray[np.complex128]:
    """H(j 2 pi f) of the continuous model: m/s^2 per N."""
    s = 2j * np.pi * np.asarray(f_hz, dtype=np.float64)
    wc, wm = 2 * np.pi * design.casing_hz, 2 * np.pi * design.mount_hz
    casing = s * s / (s * s + 2 * design.casing_damping * wc * s + wc * wc)
    mount = wm * wm / (s * s + 2 * design.mount_damping * wm * s + wm * wm)
    b, a = signal.butter(4, 2 * np.pi * design.lowpass_hz, analog=True)
    lowpass = np.polyval(b, s) / np.polyval(a, s)
    return np.asarray(gain * casing * mount * lowpass)


def noise(seed: int, first: int, n: int) -> NDArray[np.float64]:
    """Standard normal noise of samples first .. first+n-1, independent of how it is cut."""
    out = np.empty(n)
    k = first
    while k < first + n:
        page, offset = divmod(k, NOISE_PAGE)
        gen = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, page])))
        draw = gen.standard_normal(NOISE_PAGE, dtype=np.float32)  # noise needs no more digits
        take = min(NOISE_PAGE - offset, first + n - k)
        out[k - first:k - first + take] = draw[offset:offset + take]
        k += take
    return out


class NoisePages:
    """noise(seed, first, n) for a stream asked for in consecutive pieces, with the last
    page of draws kept: drawing a whole page for every block of a few hundred samples cost
    a third of a data set's unit (its bearings' wear noise), and more than the gearbox's
    physics for a bearing's slips. The sensor noise, the slips and the wear noise use it."""

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self._page_index = -1
        self._page = np.empty(0)

    def take(self, first: int, n: int) -> NDArray[np.float64]:
        page = first // NOISE_PAGE
        if n and (first + n - 1) // NOISE_PAGE == page:
            if self._page_index != page:
                self._page = noise(self.seed, page * NOISE_PAGE, NOISE_PAGE)
                self._page_index = page
            off = first - page * NOISE_PAGE
            return self._page[off:off + n]
        return noise(self.seed, first, n)


class Accelerometer:
    """Streaming casing accelerometer: fine-grid mesh force in, accel_rate_hz samples out."""

    def __init__(self, params: Mapping[str, Any], fine_rate_hz: float,
                 seed_offset: int = 0) -> None:
        """``seed_offset``: a second sensor's noise is its own (SECOND_SENSOR_SEED)."""
        self.design = ChainDesign.from_params(params)
        self.fine_rate_hz = fine_rate_hz
        self.rate_hz = float(params["accel_rate_hz"])
        self.sos = self.design.sos(fine_rate_hz)
        self.unit_zi = signal.sosfilt_zi(self.sos)   # settled state for a unit constant input
        self.zi: NDArray[np.float64] | None = None
        self.seed = int(params["noise_seed"]) + seed_offset
        self.set_params(params)
        self.ring = np.zeros(4)       # the last four filtered fine samples
        self.last_fine = 0            # fine index of ring[3]
        self.next_index = 0           # next accelerometer sample to emit
        self._noise = NoisePages(self.seed)   # consecutive blocks mostly share a page

    def set_params(self, params: Mapping[str, Any]) -> None:
        """The live settings: gain, noise, sensitivity and ADC."""
        self.gain = float(params["casing_gain_m_s2_per_n"])
        self.noise_sigma = float(params["accel_noise_density"]) * math.sqrt(0.5 * self.rate_hz)
        self.sensitivity_v_per_ms2 = float(params["accel_sensitivity_mv_per_g"]) * 1e-3 / G0
        self.adc_bits = int(params["accel_adc_bits"])
        self.adc_range_v = float(params["accel_adc_range_v"])

    def process(self, force: NDArray[np.float64], first_fine: int, scale_n: float = 1.0
                ) -> tuple[int, NDArray[np.float64]]:
        """Feed fine-grid force samples (fine indices first_fine ...), in units of ``scale_n``
        newtons; get (index of the first accelerometer sample, accelerations).

        Fine sample f is at t = f / fine_rate_hz; accelerometer sample k at k / rate_hz.
        """
        first, a = self.respond(force, first_fine, scale_n)
        return first, self.finish(first, a)

    def finish(self, first: int, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Sensor noise and the ADC on noise-free accelerations of samples first ...: a
        train's stages each respond through their own casing path, and the one sensor
        reads their sum."""
        if self.noise_sigma > 0.0 and a.shape[0]:
            a = a + self.noise_sigma * self._noise.take(first, a.shape[0])
        return self._adc(a)

    def respond(self, force: NDArray[np.float64], first_fine: int, scale_n: float = 1.0
                ) -> tuple[int, NDArray[np.float64]]:
        """process() without the noise and the ADC: the chain's linear response."""
        if self.zi is None:  # start settled on the first force, as if it had always been there
            self.zi = self.unit_zi * float(force[0])
            dc = float(np.prod(self.sos[:, :3].sum(axis=1) / self.sos[:, 3:].sum(axis=1)))
            self.ring = np.full(4, dc * float(force[0]))   # the settled output (0 with the
            # casing mode, which passes no static force)
            self.last_fine = first_fine - 1  # fine index of ring[3]
        out = np.empty(force.shape[0])
        first = self.next_index
        n, self.last_fine, self.next_index = _run_chain(
            force, self.sos, self.zi, self.ring, self.last_fine, self.next_index,
            self.fine_rate_hz / self.rate_hz, out)
        return first, (self.gain * scale_n) * out[:n]

    def _adc(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.adc_bits <= 0:
            return np.asarray(a)
        lsb = 2.0 * self.adc_range_v / 2.0 ** self.adc_bits
        volts = a * self.sensitivity_v_per_ms2
        codes = np.clip(np.rint(volts / lsb), -2.0 ** (self.adc_bits - 1),
                        2.0 ** (self.adc_bits - 1) - 1)
        return np.asarray(codes * lsb / self.sensitivity_v_per_ms2)


@numba.njit(cache=True)
def _run_chain(x: NDArray[np.float64], sos: NDArray[np.float64], zi: NDArray[np.float64],
               ring: NDArray[np.float64], last: int, k: int, ratio: float,
               out: NDArray[np.float64]) -> tuple[int, int, int]:
    """The filter cascade (direct form II transposed, state ``zi``) over ``x``, read at the
    accelerometer's samples by 4-point cubic (Lagrange) interpolation, in one pass.

    ``ring`` holds the last four filtered values, ring[3] at fine index ``last``; sample
    k sits at fine position k * ratio (ratio >= 1, so at most one per fine sample) and is
    emitted as soon as the fine sample two past it has been filtered. Returns (samples
    written to ``out``, new ``last``, next k).
    """
    n = 0
    u = k * ratio
    need = math.floor(u) + 2   # the fine index whose arrival completes sample k's points
    for j in range(x.shape[0]):
        y = x[j]
        for q in range(sos.shape[0]):
            b0, b1, b2, a1, a2 = sos[q, 0], sos[q, 1], sos[q, 2], sos[q, 4], sos[q, 5]
            o = b0 * y + zi[q, 0]
            zi[q, 0] = b1 * y - a1 * o + zi[q, 1]
            zi[q, 1] = b2 * y - a2 * o
            y = o
        ring[0], ring[1], ring[2], ring[3] = ring[1], ring[2], ring[3], y
        last += 1
        if last >= need:
            t = u - (need - 2)
            out[n] = (-ring[0] * t * (t - 1.0) * (t - 2.0) / 6.0
                      + ring[1] * (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0
                      - ring[2] * (t + 1.0) * t * (t - 2.0) / 2.0
                      + ring[3] * (t + 1.0) * t * (t - 1.0) / 6.0)
            n += 1
            k += 1
            u = k * ratio
            need = math.floor(u) + 2
    return n, last, k


@numba.njit(cache=True)
def shaft_signals(ph: NDArray[np.float64], cyc: NDArray[np.float64], z1: int, z2: int,
                  ppr: int, tacho_shaft: int, angle1: NDArray[np.float64],
                  angle2: NDArray[np.float64], tacho_v: NDArray[np.float64]) -> None:
    """Each shaft's angle in [0, 2 pi) and the tacho level, from the mesh phase and cycles.

    Shaft g has turned (cycles mod z_g + phase / 2 pi) / z_g revolutions; the tacho
    is high while ``ppr`` times the turns of its shaft is in the first TACHO_DUTY of a unit.
    """
    m1 = int(cyc[0] % z1) if ph.shape[0] else 0
    m2 = int(cyc[0] % z2) if ph.shape[0] else 0
    for i in range(ph.shape[0]):
        if i:  # whole cycles completed since the previous sample, kept modulo z (no fmod)
            step = int(cyc[i] - cyc[i - 1])
            m1 = (m1 + step) % z1 if step >= z1 else m1 + step
            m2 = (m2 + step) % z2 if step >= z2 else m2 + step
            if m1 >= z1:
                m1 -= z1
            if m2 >= z2:
                m2 -= z2
        frac = ph[i] / (2.0 * math.pi)
        t1 = (m1 + frac) / z1
        t2 = (m2 + frac) / z2
        angle1[i] = 2.0 * math.pi * t1
        angle2[i] = 2.0 * math.pi * t2
        x = (t1 if tacho_shaft == 1 else t2) * ppr
        tacho_v[i] = TACHO_HIGH_V if x - math.floor(x) < TACHO_DUTY else 0.0


@numba.njit(cache=True)
def gearbox_rows(out: NDArray[np.float64], n: int, k0: int, dts: float, fs: float,
                 bc_um: float, force_scale_n: float, rpm1_per_omega: float,
                 rpm2_per_omega: float, z1: int, z2: int, ppr: int, tacho_shaft: int) -> None:
    """The gearbox's signals of samples k0 .. k0 + n - 1 into ``out``'s rows R_TAU ..
    R_TACHO (kernel/layout.py), from the rows advance() wrote: one pass, one dispatch."""
    for i in range(n):
        k = k0 + i
        out[layout.R_TAU, i] = k * dts
        out[layout.R_TIME, i] = k / fs
        out[layout.R_DTE_UM, i] = bc_um * out[layout.R_DTE, i]
        out[layout.R_FORCE_N, i] = out[layout.R_FORCE, i] * force_scale_n
        out[layout.R_RPM1, i] = out[layout.R_OM, i] * rpm1_per_omega
        out[layout.R_RPM2, i] = out[layout.R_OM, i] * rpm2_per_omega
    shaft_signals(out[layout.R_PH, :n], out[layout.R_CYC, :n], z1, z2, ppr, tacho_shaft,
                  out[layout.R_ANGLE1, :n], out[layout.R_ANGLE2, :n], out[layout.R_TACHO, :n])
