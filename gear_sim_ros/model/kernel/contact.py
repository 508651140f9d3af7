"""The backlash's dead zone: which flank is in contact, and its restoring term."""

from __future__ import annotations

import numba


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
