"""What a record's samples say of its acquisition: clipped sections (an amplifier or ADC
at its rail), its resolution, and stuck (flat) sections."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def clipped_runs(x: NDArray[np.float64], min_samples: int = 2) -> list[tuple[int, int]]:
    """The samples at a rail, as sections: (first, last + 1) sample indices. A level is a
    rail when the record's maximum (or minimum) is reached by ``min_samples`` samples or
    more, and by more samples than the three levels of the record's resolution inside it
    together: a saturated amplifier or ADC piles up at its rail every sample that would
    have passed it, while a signal's own extreme thins out toward it, and repeats only
    where the samples are coarse (a quiet signal's few ADC counts, a sine written with six
    decimals: hundreds of samples on the levels next to it). (CWRU 236 and 237 stop at
    +-6.653 g, record 200 at +-0.665 g, the same rail at a tenth of the range, with no
    sample on the three levels inside; no other of the 61 records repeats its extremes.)
    Consecutive samples at a rail are one section."""
    out: list[tuple[int, int]] = []
    step: float | None = None            # sorted for only where an extreme repeats
    for level in (float(np.max(x)), float(np.min(x))):
        gap = np.abs(x - level)
        at = gap <= 1e-12 * max(abs(level), 1e-300)
        count = int(at.sum())
        if count < min_samples:
            continue
        step = resolution(x) if step is None else step
        if count <= int(np.count_nonzero(~at & (gap <= 3.5 * step))):
            continue
        d = np.diff(np.concatenate(([0], at.astype(np.int8), [0])))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        out += [(int(s), int(e)) for s, e in zip(starts, ends, strict=True)]
    return sorted(out)


def resolution(x: NDArray[np.float64]) -> float:
    """The record's resolution: the smallest step between two of its distinct values (an
    ADC's count, a text file's last decimal; for samples that are not quantized, a step
    far below anything a level is compared with). Steps under 1e-9 of the range are the
    rounding of a scale factor, not levels."""
    values = np.unique(x)
    if values.size < 2:
        return 0.0
    steps = np.diff(values)
    steps = steps[steps > 1e-9 * float(values[-1] - values[0])]
    return float(steps.min()) if steps.size else 0.0


FLAT_SAMPLES = 64   # a run this long of one value, not at a rail, is a stuck signal


def flat_runs(x: NDArray[np.float64], min_samples: int = FLAT_SAMPLES) -> list[tuple[int, int]]:
    """Where the signal stands still, as sections (first, last + 1): ``min_samples`` or more
    consecutive samples of one value that is not a rail (those are clipped_runs). A live
    accelerometer never repeats a sample for long: the longest run in the 119 CWRU records
    is 4 samples; a dropout, a stuck converter or a cable pulled during the record holds
    one value for hundreds."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < min_samples:
        return []
    change = np.flatnonzero(np.diff(x) != 0.0) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [x.size]))
    long = (ends - starts) >= min_samples
    rails = (float(np.max(x)), float(np.min(x)))
    return [(int(s), int(e)) for s, e in zip(starts[long], ends[long], strict=True)
            if float(x[s]) not in rails]
