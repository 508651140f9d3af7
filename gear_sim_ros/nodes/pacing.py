"""Wall-clock pacing of a block stream: how many blocks are due now, lateness and overruns.

Pure logic (no ROS), so that it is tested on its own. The schedule is anchored
to the wall clock: block k is due at anchor + k * block_period / real_time_factor,
so a late timer is caught up on the next call and nothing drifts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class PacingStats:
    """Counters reported on /diagnostics."""

    late_callbacks: int = 0   # callbacks that had to catch up more than one block
    overruns: int = 0         # times the backlog exceeded max_backlog_s and was dropped
    blocks: int = 0


class Pacer:
    """Blocks due at wall time ``now`` for a stream of ``block_period_s`` simulated seconds."""

    def __init__(self, block_period_s: float, real_time_factor: float, now: float,
                 max_backlog_s: float = 1.0, free_run_budget_s: float = 0.02) -> None:
        self.block_period_s = block_period_s
        self.max_backlog_s = max_backlog_s
        self.free_run_budget_s = free_run_budget_s
        self.stats = PacingStats()
        self._rtf = real_time_factor
        self._anchor_wall = now
        self._anchor_block = 0

    @property
    def real_time_factor(self) -> float:
        return self._rtf

    def set_real_time_factor(self, rtf: float, now: float) -> None:
        """Change the pace from now on, without a burst or a pause."""
        self._rtf = rtf
        self._anchor_wall = now
        self._anchor_block = self.stats.blocks

    def due(self, now: float) -> int:
        """Blocks to produce now (0 or more). With real_time_factor 0 the caller free-runs."""
        if self._rtf <= 0.0:
            return -1
        wall_per_block = self.block_period_s / self._rtf
        target = self._anchor_block + math.floor((now - self._anchor_wall) / wall_per_block)
        n = target - self.stats.blocks
        max_blocks = max(1, math.ceil(self.max_backlog_s / wall_per_block))
        if n > max_blocks:
            # Cannot keep up: drop the backlog from the schedule (never from the data, which
            # stays gap-free in simulation time) and count it.
            self.stats.overruns += 1
            self._anchor_wall = now
            self._anchor_block = self.stats.blocks + 1
            n = 1
        if n > 1:
            self.stats.late_callbacks += 1
        return max(n, 0)

    def produced(self, blocks: int = 1) -> None:
        self.stats.blocks += blocks
