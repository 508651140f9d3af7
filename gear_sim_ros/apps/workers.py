"""Local worker processes for `gear_sim dataset --jobs N`, started before the heavy imports.

A spawned worker takes about two seconds to become useful: it imports the package
(numpy, scipy, numba, pyarrow) and loads the compiled kernels from numba's cache.
Started first, and warmed by a tiny run, that time overlaps the parent's own imports
and the spec's checks instead of following them. This module imports nothing heavy
so that the parent can start the workers before it does.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor


def warm() -> None:
    """Import what a unit needs and run the kernels once, so the first unit runs warm:
    the integrator with its sensor chain, and the indicators."""
    import gear_sim_ros.apps.dataset  # noqa: F401  (its imports, before the first unit)
    from gear_sim_ros.analysis.condition import warm_up as warm_indicators
    from gear_sim_ros.model.runner import GearboxRun

    GearboxRun(None).step(8)
    warm_indicators()


def start(jobs: int) -> ProcessPoolExecutor:
    """A pool of ``jobs`` spawned processes, each warming up already.

    Spawned, not forked: a fork of a process that has loaded numba, LLVM and the rclpy
    wheels ran each unit 1.5 times slower than a fresh process does.
    """
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
    for _ in range(jobs):  # a spawned pool starts one process per submit, up to ``jobs``
        pool.submit(warm)
    return pool
