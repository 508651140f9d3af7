"""Compile every numba kernel that a node or a `gear_sim` command runs, into the cache.

    python -m gear_sim_ros.apps.warmup          # tools/setup.sh runs it after each build

numba caches a kernel per source file path (and per argument types), so this must run
the installed copy of the package, the one the nodes import: tools/setup.sh starts it
outside the source tree. It runs the same code paths as the nodes and commands do (a
short offline run of each gearbox mode and fault, its indicators and report, the plot
streams' resampler, diagnostics_node's analysis), so nothing compiles at a node's first
start. ``--manifest FILE`` then lists every cache file with its size and mtime, so a
test can tell that later starts compiled nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path


def run_everything(scratch: Path) -> None:
    """The offline runs and the nodes' analysis paths, short, in this process."""
    import numpy as np

    from gear_sim_ros.analysis.condition import warm_up as warm_condition
    from gear_sim_ros.analysis.diagnosis import analyse
    from gear_sim_ros.analysis.resample import StreamResampler
    from gear_sim_ros.analysis.resample import load_kernel as load_resampler
    from gear_sim_ros.apps.cli import main as gear_sim
    from gear_sim_ros.apps.workers import warm as warm_dataset
    from gear_sim_ros.io.stamped import PLOT_SIGNALS
    from gear_sim_ros.model.gear_pair import BACKLASH_MODELS
    from gear_sim_ros.model.runner import GearboxRun
    from gear_sim_ros.model.schema import NODE_SCOPES, defaults

    runs = {
        "default": [],
        "physical": ["--set", "configure_by=physical", "--set", "input_speed_rpm=3000"],
        "faults": ["--set", "crack1_severity=0.3", "--set", "chip2_fraction=0.3",
                   "--set", "spall1_depth_um=5", "--set", "ramp_s=0.05",
                   "--set", "bearing1_fault=outer", "--set", "bearing1_impulse_ns=0.01",
                   # the shaft-rate sources and the foundation path (model/shaft_forces.py)
                   "--set", "shaft1_unbalance_gmm=100", "--set", "bearing1_looseness=0.1",
                   "--set", "motor_magnetic_force_n=1", "--set", "motor_broken_bars=1"],
    }
    for name, extra in runs.items():
        out = scratch / name
        code = gear_sim(["simulate", "--duration-s", "1.2", *extra, "-o", str(out)])
        if code != 0:
            raise SystemExit(f"warm-up: gear_sim simulate ({name}) exited {code}")
        gear_sim(["indicators", str(out), "-o", str(scratch / f"{name}.csv")])
    gear_sim(["report", str(scratch / "default"), "-o", str(scratch / "report.png")])
    # gear_node: its gearbox at the node's own defaults, and its plot streams' resamplers.
    values = defaults(NODE_SCOPES["gear_node"])
    box = GearboxRun(dict(values))
    fs = float(values["sample_rate_hz"])
    block = box.step(max(1, round(fs / float(values["publish_rate_hz"]))))
    plot_hz = float(values["plot_rate_hz"]) or 1000.0
    load_resampler()
    # A resampler gives output once its filter has input on both sides: a second of blocks.
    sig = StreamResampler(fs, plot_hz, len(PLOT_SIGNALS))
    acc = StreamResampler(float(values["accel_rate_hz"]), plot_hz, 1)
    for blk in [block, *(box.step(block.p.shape[0]) for _ in range(round(fs / block.p.shape[0])))]:
        sig.push(np.vstack([getattr(blk, f) for f in PLOT_SIGNALS]))
        acc.push(blk.acceleration[np.newaxis, :])
    # diagnostics_node: a window's analysis and the condition monitor's kernels.
    blk = box.step(4096)
    analyse(blk.time_s, blk.p, blk.velocity, blk.mesh_force, blk.backlash,
            sample_rate_hz=fs, natural_frequency_hz=float(box.params["natural_frequency_hz"]),
            omega_h=float(box.params["omega_h"]), fm=float(box.params["fm"]),
            backlash_model=BACKLASH_MODELS[str(box.params["backlash_model"])],
            mesh_phase=0.0, teeth1=int(box.params["teeth1"]))
    warm_condition()
    warm_dataset()


def write_manifest(path: Path) -> int:
    """Every file under NUMBA_CACHE_DIR as 'relative-path size mtime_ns'; the count."""
    root = Path(os.environ["NUMBA_CACHE_DIR"])
    rows = sorted(f"{p.relative_to(root)} {p.stat().st_size} {p.stat().st_mtime_ns}"
                  for p in root.rglob("*") if p.is_file())
    path.write_text("\n".join(rows) + "\n")
    return len(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m gear_sim_ros.apps.warmup",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--manifest", type=Path, help="write the cache's file list here")
    args = ap.parse_args(argv)
    if not os.environ.get("NUMBA_CACHE_DIR"):
        print("warm-up: NUMBA_CACHE_DIR is not set (source tools/env.sh)", file=sys.stderr)
        return 2
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="gear_sim_warmup_") as tmp:
        import contextlib
        import io

        said = io.StringIO()
        try:  # the commands' own output is not the set-up's; shown only if one fails
            with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
                run_everything(Path(tmp))
        except BaseException:
            print(said.getvalue(), file=sys.stderr)
            raise
    msg = f"warm-up: kernels compiled or loaded in {time.monotonic() - start:.1f} s"
    if args.manifest is not None:
        msg += f"; {write_manifest(args.manifest)} cache files listed in {args.manifest}"
    print(msg, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
