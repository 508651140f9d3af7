"""gear_sim import's options: one file's import as asked (the command's options, or a
manifest row's), what it wrote, and the error it raises on a file it cannot import."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gear_sim_ros.errors import GearSimError

# the options a manifest's columns may set (named as the options, - as _)
OPTIONS = ("file", "output", "format", "channel", "fs", "units", "sensitivity_mv_per_g",
           "scale", "rpm", "shaft_hz", "tacho", "ppr", "preset", "params", "bearing",
           "bearing_geometry", "label", "resample_hz", "start_s", "end_s")


class ImportFileError(GearSimError):
    """A measurement that cannot be imported as asked."""


@dataclass
class ImportOptions:
    """Every option of one file's import (the command's, or a manifest row's)."""

    file: str
    output: str
    format: str | None = None
    channel: str | None = None
    fs: str | None = None
    units: str | None = None           # None: the file's declared unit, else g
    sensitivity_mv_per_g: float | None = None
    scale: float = 1.0                 # the file's samples times this are in --units
    start_s: float | None = None       # the stretch of the file kept (default: all of it)
    end_s: float | None = None
    rpm: str | None = None
    shaft_hz: float | None = None
    tacho: str | None = None
    ppr: int = 1
    preset: str | None = None
    params: str | None = None
    bearing: list[str] = field(default_factory=list)
    bearing_geometry: str | None = None
    label: str | None = None
    resample_hz: float | None = None

    def record(self) -> dict[str, Any]:
        """The options as given, for the recording's metadata."""
        return {k: v for k, v in self.__dict__.items() if v not in (None, [], "")}


@dataclass(frozen=True)
class Imported:
    """What an import wrote, for the command's report."""

    output: Path
    samples: int
    fs_hz: float
    speed_rpm: float
    tacho: str                      # "measured" or "synthesized"
    clipped: list[tuple[float, float]]
    bearings: dict[str, str]
    flat: list[tuple[float, float]] = field(default_factory=list)   # stuck sections, s
    notes: list[str] = field(default_factory=list)   # what the user should know of it


def is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
