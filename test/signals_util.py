"""Test signals shared by the envelope and diagnosis tests."""

from __future__ import annotations

import numpy as np
from scipy import signal


def band_limited_machine(impacts: np.ndarray, fs: float, strength: float,
                         rng: np.random.Generator) -> np.ndarray:
    """A machine whose signal ends at 4 kHz (its sensor's or converter's filter): Gaussian
    noise and ``impacts`` (a 0/1 train) ringing at 2.5 kHz, both through an 8th-order 4 kHz
    low-pass, over a converter floor 80 dB down, with a slow 7.3 Hz swing of amplitude 5,
    so the record ends far from where it began."""
    n = impacts.shape[0]
    k = np.arange(200)
    ring = np.exp(-k / 20.0) * np.sin(2 * np.pi * 2500.0 * k / fs)
    x = signal.sosfilt(signal.butter(8, 4000.0, fs=fs, output="sos"),
                       rng.standard_normal(n) + strength * np.convolve(impacts, ring)[:n])
    x += 5.0 * np.sin(2 * np.pi * 7.3 * np.arange(n) / fs + 0.4)
    return np.asarray(x + 1e-4 * rng.standard_normal(n))
