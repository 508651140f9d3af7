"""Reading a data set written by `gear_sim dataset` (gear_sim_ros/apps/dataset.py).

    from gear_sim_ros.io.dataset import DataSet
    ds = DataSet("fleet/")
    index = ds.index()                     # pandas: one row per unit, its draws
    features = ds.features()               # pandas: one row per window, labels in force
    features = ds.features("polars")       # or polars
    t, a = ds.signal(17, "acceleration")   # one unit's channel as arrays
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gear_sim_ros.errors import RecordingError
from gear_sim_ros.io.reader import Recording

BACKENDS = ("pandas", "polars")


class DataSet:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        manifest = self.path / "manifest.json"
        if not manifest.is_file():
            raise RecordingError(f"{self.path}: no manifest.json; not a gear_sim data set "
                                 "(or its run has not finished a unit yet)")
        self.manifest: dict[str, Any] = json.loads(manifest.read_text())

    def _table(self, name: str, backend: str) -> Any:
        if backend not in BACKENDS:
            raise ValueError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
        if backend == "polars":
            import polars as pl

            return pl.read_parquet(self.path / name)
        import pandas as pd

        return pd.read_parquet(self.path / name)

    def index(self, backend: str = "pandas") -> Any:
        """One row per unit: unit, status, error, every drawn parameter, the fault history."""
        return self._table("index.parquet", backend)

    def features(self, backend: str = "pandas") -> Any:
        """One row per window and shaft: the indicators and the labels in force."""
        return self._table("features.parquet", backend)

    def recording(self, unit: int) -> Recording:
        path = self.path / "units" / f"unit_{unit:05d}.mcap"
        if not path.is_file():
            raise RecordingError(f"{self.path}: unit {unit} has no recording (not run, or failed:"
                                 " see index.parquet)")
        return Recording(path)

    def signal(self, unit: int, channel: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(time_s, values) of one channel of one unit ("acceleration", "tacho", ...)."""
        if channel not in self.manifest.get("channels", {}):
            raise RecordingError(f"{self.path}: channel {channel!r} is not in this data set; it "
                                 "has " + ", ".join(self.manifest.get("channels", {})))
        with self.recording(unit) as rec:
            return rec.series(f"/gear/{channel}")
