"""A small catalogue of common rolling-element bearings, for ``--bearing NAME``.

Each entry's geometry is from the source named beside it (the makers' drawings as the data
sets that use them publish them). A designation matches with or without its suffix:
``6205``, ``6205-2RS`` and ``6205-2RS JEM`` are the same bearing.
"""

from __future__ import annotations

import re

from gear_sim_ros.errors import GearSimError
from gear_sim_ros.model.bearings import MM_PER_INCH, Geometry

_IN = MM_PER_INCH
# designation -> (geometry, where the numbers come from)
CATALOGUE: dict[str, tuple[Geometry, str]] = {
    "6205-2RS": (Geometry(9, 0.3126 * _IN, 1.537 * _IN, 0.0),
                 "SKF 6205-2RS JEM, CWRU Bearing Data Center, drive end"),
    "6203-2RS": (Geometry(8, 0.2656 * _IN, 1.122 * _IN, 0.0),
                 "SKF 6203-2RS JEM, CWRU Bearing Data Center, fan end"),
    "ER-10K": (Geometry(8, 0.3125 * _IN, 1.319 * _IN, 0.0),
               "Rexnord ER-10K, SpectraQuest machinery fault simulator (MAFAULDA)"),
    "ER-16K": (Geometry(9, 0.3125 * _IN, 1.516 * _IN, 0.0),
               "Rexnord ER-16K, SpectraQuest machinery fault simulator"),
    "ZA-2115": (Geometry(16, 0.331 * _IN, 2.815 * _IN, 15.17),
                "Rexnord ZA-2115, IMS/NASA bearing run-to-failure data (Qiu et al. 2006)"),
    "UER204": (Geometry(8, 7.92, 34.55, 0.0),
               "LDK UER204, XJTU-SY bearing data sets (Wang et al. 2018)"),
}


def _key(name: str) -> str:
    """The designation's base: upper case, the sealing/cage suffix (-2RS, -2Z, JEM ...)
    dropped."""
    base = re.split(r"[\s/]", name.strip().upper())[0]
    for suffix in ("-2RSH", "-2RS1", "-2RS", "-2Z", "-ZZ", "-RS", "-Z", "2RS", "ZZ"):
        if base.endswith(suffix) and len(base) > len(suffix):
            return base[: -len(suffix)]
    return base


_BY_KEY = {_key(k): k for k in CATALOGUE}


def bearing(name: str) -> tuple[str, Geometry, str]:
    """(designation, geometry, source) of ``name``; GearSimError listing the catalogue."""
    found = _BY_KEY.get(_key(name))
    if found is None:
        raise GearSimError(f"bearing {name!r}: not in the catalogue ({', '.join(CATALOGUE)}); "
                           "give its geometry with --bearing-geometry n,d_mm,D_mm,alpha_deg")
    geometry, source = CATALOGUE[found]
    return found, geometry, source


def parse_geometry(text: str) -> Geometry:
    """``n,d_mm,D_mm,alpha_deg`` (alpha may be left out: 0)."""
    parts = [p.strip() for p in text.split(",")]
    try:
        if len(parts) not in (3, 4):
            raise ValueError
        n = int(parts[0])
        d, pitch = float(parts[1]), float(parts[2])
        alpha = float(parts[3]) if len(parts) == 4 else 0.0
    except ValueError:
        raise GearSimError(f"--bearing-geometry {text!r}: expected n,d_mm,D_mm,alpha_deg "
                           "(e.g. 9,7.94,39.04,0)") from None
    return Geometry(n, d, pitch, alpha)
