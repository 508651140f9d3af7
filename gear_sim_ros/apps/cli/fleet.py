"""gear_sim dataset: a labelled population of gearboxes."""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from gear_sim_ros.errors import GearSimError


def cmd_dataset(args: argparse.Namespace) -> int:
    if args.jobs is not None and args.jobs < 1:
        raise GearSimError(f"--jobs {args.jobs}: expected 1 or more")
    pool = None
    if (args.jobs or 1) > 1 and not args.scheduler and args.unit is None:
        from gear_sim_ros.apps import workers

        pool = workers.start(args.jobs)     # warming up while this process loads
    try:
        return _dataset(args, pool)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)


def _dataset(args: argparse.Namespace, pool: ProcessPoolExecutor | None) -> int:
    from tqdm import tqdm

    from gear_sim_ros.apps.cli.common import no_progress_bar
    from gear_sim_ros.apps.dataset import generate, unit_name
    from gear_sim_ros.model.population import Population

    pop = Population.load(args.spec)        # every unit checked before any runs
    out = Path(args.output)
    total = 1 if args.unit is not None else pop.units
    with tqdm(total=total, unit="unit", desc=f"dataset {Path(args.spec).name}",
              file=sys.stderr, disable=no_progress_bar(args.quiet)) as bar:
        manifest = generate(pop, out, args.jobs or 1, args.scheduler, args.unit, bar.update,
                            pool)
    failed = manifest["failed"]
    for f in failed:
        print(f"gear_sim: dataset: unit {f['unit']} (seed {f['seed']}) failed: {f['error']}",
              file=sys.stderr)
    if args.unit is not None:
        print(f"gear_sim: unit {args.unit}: {out / 'units' / unit_name(args.unit)}.mcap "
              f"(scenario {out / 'units' / unit_name(args.unit)}.yaml)", file=sys.stderr)
    print(f"gear_sim: {manifest['finished']} of {pop.units} units in {out} "
          f"({len(failed)} failed){'' if manifest['complete'] else '; run again to finish'}",
          file=sys.stderr)
    return 0
