"""A rolling window over several block streams that share one sample grid.

Blocks arrive per signal; each is placed by its time column (sample index
round(t * fs)). A block that does not continue its stream exactly (a gap, a
repeat, out of order, or a time column off the grid) restarts the whole window,
because the signals must stay aligned sample for sample.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


@dataclass
class WindowStats:
    resets: int = 0
    nan_blocks: int = 0
    empty_blocks: int = 0
    bad_layout_blocks: int = 0
    last_problem: str = ""


@dataclass
class _Stream:
    blocks: deque[tuple[int, NDArray[np.float64]]] = field(default_factory=deque)
    next_index: int | None = None
    samples: int = 0


class RollingWindow:
    """The latest ``capacity`` samples common to every stream in ``keys``."""

    def __init__(self, keys: tuple[str, ...], capacity: int, sample_rate_hz: float) -> None:
        self.keys = keys
        self.capacity = capacity
        self.sample_rate_hz = sample_rate_hz
        self.stats = WindowStats()
        self._streams = {k: _Stream() for k in keys}

    def reset(self, why: str = "") -> None:
        self._streams = {k: _Stream() for k in self.keys}
        if why:
            self.stats.resets += 1
            self.stats.last_problem = why

    def add(self, key: str, time_s: NDArray[np.float64], values: NDArray[np.float64]) -> None:
        """Append one block of ``key``; problems are counted in ``stats``, never raised."""
        if time_s.size == 0:
            self.stats.empty_blocks += 1
            self.stats.last_problem = f"empty block on {key}"
            return
        if not (np.all(np.isfinite(values)) and np.all(np.isfinite(time_s))):
            self.stats.nan_blocks += 1
            self.reset(f"non-finite samples on {key} at t = {time_s[0]:.6f} s")
            return
        fs = self.sample_rate_hz
        idx = np.rint(time_s * fs).astype(np.int64)
        if np.any(np.diff(idx) != 1) or np.max(np.abs(time_s - idx / fs)) > 0.25 / fs:
            self.reset(f"{key}: time column not on the {fs:g} Hz grid at t = {time_s[0]:.6f} s")
            return
        stream = self._streams[key]
        if stream.next_index is not None and idx[0] != stream.next_index:
            kind = "gap" if idx[0] > stream.next_index else "out-of-order block"
            self.reset(f"{kind} on {key} at t = {time_s[0]:.6f} s")
            stream = self._streams[key]
        stream.blocks.append((int(idx[0]), np.asarray(values, dtype=np.float64)))
        stream.samples += values.size
        stream.next_index = int(idx[-1]) + 1
        while stream.blocks and stream.samples - stream.blocks[0][1].size >= 2 * self.capacity:
            stream.samples -= stream.blocks.popleft()[1].size

    def common_range(self) -> tuple[int, int]:
        """[first, end) sample indices present in every stream (empty if end <= first)."""
        starts, ends = [], []
        for s in self._streams.values():
            if not s.blocks or s.next_index is None:
                return 0, 0
            starts.append(s.blocks[0][0])
            ends.append(s.next_index)
        return max(starts), min(ends)

    def available(self) -> int:
        first, end = self.common_range()
        return max(0, end - first)

    def arrays(self, n: int | None = None) -> tuple[NDArray[np.float64],
                                                    dict[str, NDArray[np.float64]]]:
        """(time_s, {key: values}) of the latest ``n`` (default capacity) common samples."""
        first, end = self.common_range()
        n = min(n or self.capacity, max(0, end - first))
        lo = end - n
        out = {}
        for key, s in self._streams.items():
            base = s.blocks[0][0]
            data = np.concatenate([b for _, b in s.blocks])
            out[key] = data[lo - base:end - base]
        time_s = np.arange(lo, end, dtype=np.float64) / self.sample_rate_hz
        return time_s, out
