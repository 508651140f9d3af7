"""Wall-clock pacing: blocks due, catch-up after a late timer, overruns, no drift."""

from __future__ import annotations

from gear_sim_ros.nodes.pacing import Pacer


def run_until(pacer: Pacer, now: float) -> int:
    n = pacer.due(now)
    pacer.produced(n)
    return n


def test_blocks_follow_the_wall_clock_without_drift() -> None:
    pacer = Pacer(0.02, 1.0, now=100.0)
    total = 0
    t = 100.0
    for _ in range(5000):          # a timer at 10 ms with jitter never accumulates error
        t += 0.01 + (0.003 if _ % 7 == 0 else -0.0004)
        total += run_until(pacer, t)
    assert total == int((t - 100.0) / 0.02)
    assert pacer.stats.overruns == 0


def test_a_late_timer_is_caught_up_and_counted() -> None:
    pacer = Pacer(0.02, 1.0, now=0.0)
    assert run_until(pacer, 0.019) == 0
    assert run_until(pacer, 0.021) == 1
    assert run_until(pacer, 0.205) == 9       # 200 ms late: nine blocks at once
    assert pacer.stats.late_callbacks == 1 and pacer.stats.overruns == 0


def test_a_backlog_beyond_the_limit_is_an_overrun_and_re_anchors() -> None:
    pacer = Pacer(0.02, 1.0, now=0.0, max_backlog_s=1.0)
    assert run_until(pacer, 3.0) == 1         # three seconds behind: counted, not bursted
    assert pacer.stats.overruns == 1
    assert run_until(pacer, 3.019) == 0 and run_until(pacer, 3.021) == 1


def test_real_time_factor_scales_and_changes_without_a_burst() -> None:
    pacer = Pacer(0.02, 2.0, now=0.0)
    assert run_until(pacer, 1.0) == 100       # twice as fast: 100 blocks of 20 ms per second
    pacer.set_real_time_factor(0.5, now=1.0)
    assert run_until(pacer, 1.039) == 0 and run_until(pacer, 1.041) == 1
    assert Pacer(0.02, 0.0, now=0.0).due(5.0) == -1   # 0: free-running, the caller decides
