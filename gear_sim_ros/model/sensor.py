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
carry across blocks, and the noise of sample k comes from a counter-based
generator keyed by (noise_seed, k // NOISE_PAGE), so the signal does not depend on
how the run is cut into blocks: the same seed gives the same signal live and offline.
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

G0 = 9.80665            # m/s^2 per g
NOISE_PAGE = 8192       # samples of noise drawn per generator key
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
        gen = np.random.Generator(np.random.Philox(key=(page << 64) | seed))
        draw = gen.standard_normal(NOISE_PAGE)
        take = min(NOISE_PAGE - offset, first + n - k)
        out[k - first:k - first + take] = draw[offset:offset + take]
        k += take
    return out


class Accelerometer:
    """Streaming casing accelerometer: fine-grid mesh force in, accel_rate_hz samples out."""

    def __init__(self, params: Mapping[str, Any], fine_rate_hz: float) -> None:
        self.design = ChainDesign.from_params(params)
        self.fine_rate_hz = fine_rate_hz
        self.rate_hz = float(params["accel_rate_hz"])
        self.sos = self.design.sos(fine_rate_hz)
        self.zi: NDArray[np.float64] | None = None
        self.seed = int(params["noise_seed"])
        self.set_params(params)
        self.tail = np.empty(0)       # filtered fine samples kept for interpolation
        self.tail_first = 0           # fine index of tail[0]
        self.next_index = 0           # next accelerometer sample to emit
        self._page_index = -1
        self._page = np.empty(0)

    def set_params(self, params: Mapping[str, Any]) -> None:
        """The live settings: gain, noise, sensitivity and ADC."""
        self.gain = float(params["casing_gain_m_s2_per_n"])
        self.noise_sigma = float(params["accel_noise_density"]) * math.sqrt(0.5 * self.rate_hz)
        self.sensitivity_v_per_ms2 = float(params["accel_sensitivity_mv_per_g"]) * 1e-3 / G0
        self.adc_bits = int(params["accel_adc_bits"])
        self.adc_range_v = float(params["accel_adc_range_v"])

    def process(self, force_n: NDArray[np.float64], first_fine: int) -> tuple[
            int, NDArray[np.float64]]:
        """Feed fine-grid force samples (fine indices first_fine ...); get (first index, a).

        Fine sample f is at t = f / fine_rate_hz; accelerometer sample k at k / rate_hz.
        """
        if self.zi is None:  # start settled on the first force, as if it had always been there
            self.zi = signal.sosfilt_zi(self.sos) * float(force_n[0])
            self.tail = np.zeros(2)  # the settled chain's output for a constant force
            self.tail_first = first_fine - 2
        y, self.zi = signal.sosfilt(self.sos, force_n, zi=self.zi)
        fine = np.concatenate([self.tail, y])
        last = first_fine + force_n.shape[0] - 1       # fine index of fine[-1]
        ratio = self.fine_rate_hz / self.rate_hz
        # Emit every accelerometer sample whose 4 interpolation points are all here.
        stop = math.floor((last - 2) / ratio) + 1
        value = _cubic_at(fine, self.tail_first, self.next_index, max(self.next_index, stop),
                          ratio)
        first = self.next_index
        self.next_index += value.shape[0]
        keep_from = max(0, math.floor(self.next_index * ratio) - 1 - self.tail_first)
        self.tail = fine[keep_from:]
        self.tail_first += keep_from
        a = self.gain * value
        if self.noise_sigma > 0.0 and value.shape[0]:
            a = a + self.noise_sigma * self._noise(first, value.shape[0])
        return first, self._adc(a)

    def _noise(self, first: int, n: int) -> NDArray[np.float64]:
        """noise(), with the last page kept: consecutive blocks mostly share one."""
        page = first // NOISE_PAGE
        if (first + n - 1) // NOISE_PAGE == page:
            if self._page_index != page:
                self._page = noise(self.seed, page * NOISE_PAGE, NOISE_PAGE)
                self._page_index = page
            off = first - page * NOISE_PAGE
            return self._page[off:off + n]
        return noise(self.seed, first, n)

    def _adc(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.adc_bits <= 0:
            return np.asarray(a)
        lsb = 2.0 * self.adc_range_v / 2.0 ** self.adc_bits
        volts = a * self.sensitivity_v_per_ms2
        codes = np.clip(np.rint(volts / lsb), -2.0 ** (self.adc_bits - 1),
                        2.0 ** (self.adc_bits - 1) - 1)
        return np.asarray(codes * lsb / self.sensitivity_v_per_ms2)


@numba.njit(cache=True)
def _cubic_at(fine: NDArray[np.float64], first: int, k0: int, k1: int,
              ratio: float) -> NDArray[np.float64]:
    """4-point cubic (Lagrange) values of ``fine`` (fine[0] is fine index ``first``) at the
    fine positions k * ratio, k = k0 .. k1-1."""
    out = np.empty(k1 - k0)
    last = fine.shape[0] - 1
    for n in range(k1 - k0):
        u = (k0 + n) * ratio - first
        i = math.floor(u)
        x = u - i
        y0 = fine[min(max(i - 1, 0), last)]
        y1 = fine[min(max(i, 0), last)]
        y2 = fine[min(max(i + 1, 0), last)]
        y3 = fine[min(max(i + 2, 0), last)]
        out[n] = (-y0 * x * (x - 1.0) * (x - 2.0) / 6.0 + y1 * (x + 1.0) * (x - 1.0) * (x - 2.0)
                  / 2.0 - y2 * (x + 1.0) * x * (x - 2.0) / 2.0 + y3 * (x + 1.0) * x * (x - 1.0)
                  / 6.0)
    return out


def tacho(shaft_turns: NDArray[np.float64], ppr: int) -> NDArray[np.float64]:
    """TTL pulse train: high while the shaft is in the first TACHO_DUTY of each pulse period.

    ``shaft_turns`` is the shaft angle in revolutions (any offset of whole turns). A
    rising edge is the first sample at or after the angle crosses k / ppr turns, so each
    pulse is exact to the sample grid's resolution, as a real tacho's edges are.
    """
    frac = np.mod(shaft_turns * ppr, 1.0)
    return np.where(frac < TACHO_DUTY, TACHO_HIGH_V, 0.0)
