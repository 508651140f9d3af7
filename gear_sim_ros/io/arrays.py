"""Plain array outputs of a run: .npz and .csv."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.integrator import Block

COLUMNS = ("time_s", "tau", "p", "velocity", "mesh_force", "backlash", "mesh_phase",
           "omega_h", "dte_um", "mesh_force_n", "shaft1_angle_rad", "shaft1_speed_rpm",
           "shaft2_angle_rad", "shaft2_speed_rpm", "tacho_v")
ACCEL_COLUMNS = ("accel_time_s", "acceleration")  # own grid: in .npz only
ACCEL2_COLUMNS = ("accel2_time_s", "acceleration2")   # the second sensor's (accel2_bearing)


def write_block(block: Block, path: str | Path) -> None:
    """Write a run to ``path`` (.npz or .csv), atomically: no partial file on error."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".npz", ".csv"):
        raise GearSimError(f"{path}: unknown output format '{suffix}'; use .npz, .csv or .mcap")
    cols = {name: getattr(block, name) for name in COLUMNS}
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise GearSimError(f"{path}: directory {directory} does not exist")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=suffix)
    try:
        with os.fdopen(fd, "wb") as fh:
            if suffix == ".npz":
                second = {name: getattr(block, name) for name in ACCEL2_COLUMNS
                          if block.acceleration2.shape[0]}   # with a second sensor only
                np.savez(fh, **cols, **{name: getattr(block, name) for name in ACCEL_COLUMNS},
                         **second)
            else:
                table = np.column_stack([cols[c] for c in COLUMNS])
                np.savetxt(fh, table, delimiter=",", header=",".join(COLUMNS), comments="",
                           fmt="%.17g")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
