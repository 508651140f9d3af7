"""The kernel's vector W-M sums give the bits of the scalar loops they replaced.

The sums are the kernel's hottest code: at the default setting they run twice per RK4
step. kernel/lanes.py writes them as LLVM <4 x double> code; the samples a unit, a
recording or a data set holds must not change with that, on any CPU. These are the
scalar loops the kernel ran before, in the same order, compiled by numba itself.
"""

from __future__ import annotations

import numba
import numpy as np
import pytest
from numba.core.errors import TypingError

from gear_sim_ros.model.kernel.forcing import _rotated_sum, _weighted_sum
from gear_sim_ros.model.kernel.lanes import lane_sums


@numba.njit
def scalar_weighted_sum(coef: np.ndarray, x: np.ndarray) -> float:
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    a3 = 0.0
    n = x.shape[0]
    k = 0
    while k + 4 <= n:
        a0 += coef[k] * x[k]
        a1 += coef[k + 1] * x[k + 1]
        a2 += coef[k + 2] * x[k + 2]
        a3 += coef[k + 3] * x[k + 3]
        k += 4
    while k < n:
        a0 += coef[k] * x[k]
        k += 1
    return (a0 + a1) + (a2 + a3)


@numba.njit
def scalar_rotate(s: np.ndarray, c: np.ndarray, rs: np.ndarray, rc: np.ndarray) -> None:
    for k in range(s.shape[0]):
        sk = s[k] * rc[k] + c[k] * rs[k]
        c[k] = c[k] * rc[k] - s[k] * rs[k]
        s[k] = sk


@numba.njit
def vector_sum(coef: np.ndarray, x: np.ndarray) -> float:
    return _weighted_sum(coef, x)


@numba.njit
def vector_rotated(s: np.ndarray, c: np.ndarray, rs: np.ndarray, rc: np.ndarray,
                   coef: np.ndarray) -> float:
    return _rotated_sum(s, c, rs, rc, coef)


@numba.njit
def raw_lanes(coef: np.ndarray, x: np.ndarray) -> tuple[float, float, float, float]:
    return lane_sums(x, coef)


def _terms(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    """W-M-like terms: amplitudes over 16 decades, unit sines, some exact signed zeros."""
    coef = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)
    phase = rng.uniform(0.0, 2 * np.pi, n)
    s, c = np.sin(phase), np.cos(phase)
    step = rng.uniform(0.0, 0.5, n)
    rs, rc = np.sin(step), np.cos(step)
    if n:
        s[rng.integers(n)] = -0.0
        coef[rng.integers(n)] = 0.0
    return coef, s, c, rs, rc


def _same(a: float, b: float) -> bool:
    return np.float64(a).tobytes() == np.float64(b).tobytes()


@pytest.mark.parametrize("n", range(0, 31))
def test_weighted_sum_has_the_scalar_loops_bits(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(50):
        coef, s, _, _, _ = _terms(rng, n)
        assert _same(vector_sum(coef, s), scalar_weighted_sum(coef, s))


@pytest.mark.parametrize("n", [1, 3, 4, 7, 12, 13, 24, 30])
def test_rotated_sum_rotates_and_sums_as_the_scalar_loops_did(n: int) -> None:
    rng = np.random.default_rng(100 + n)
    coef, s, c, rs, rc = _terms(rng, n)
    s_ref, c_ref = s.copy(), c.copy()
    for _ in range(40):              # a run of half steps, as within a sample
        got = vector_rotated(s, c, rs, rc, coef)
        scalar_rotate(s_ref, c_ref, rs, rc)
        assert _same(got, scalar_weighted_sum(coef, s_ref))
        assert s.tobytes() == s_ref.tobytes() and c.tobytes() == c_ref.tobytes()


def test_lanes_are_the_four_partial_sums() -> None:
    coef = np.arange(1.0, 11.0)
    x = np.full(10, 2.0)
    # lane l: terms l and l + 4 (8 and 9 are the remainder, added by the caller)
    assert raw_lanes(coef, x) == (2 * (1 + 5), 2 * (2 + 6), 2 * (3 + 7), 2 * (4 + 8))


def test_lanes_refuse_strided_arrays() -> None:
    coef = np.ones(24)
    with pytest.raises(TypingError):
        raw_lanes(coef[::2], coef[::2])
